//! The `boundary_layers` key of a one-face case: rows of thin quads along a wall loop.

use super::parse::{array, at, check_keys, number, object, required, string};
use crate::error::Result;
use serde_json::Value;

/// The most rows a layer may ask for: 1.2¹⁰⁰ is 8·10⁷ first heights, far past any wall's room.
pub const MAX_LAYERS: usize = 100;

/// How many rows a boundary layer has.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum LayerRows {
    /// This many rows.
    Count(usize),
    /// As many as it takes for the next row to reach the smallest target size d along the wall
    /// (`"until isotropic"`).
    UntilIsotropic,
}

/// One boundary layer as written: `{"loop": "hole_1", "first": h0, "growth": r, "layers": n}`.
#[derive(Clone, Debug, PartialEq)]
pub struct LayerSpec {
    /// The wall loop: `outer` or `hole_N`.
    pub loop_name: String,
    /// The first row's height h0, in the case's units (> 0).
    pub first: f64,
    /// The ratio of each row's height to the one below it (≥ 1).
    pub growth: f64,
    /// The number of rows.
    pub rows: LayerRows,
}

/// The name of loop `k` (0 the outer loop, 1.. the holes in case order): `outer`, `hole_1`, …,
/// the name its output group gets and a layer's `loop` gives.
pub fn loop_name(k: usize) -> String {
    if k == 0 {
        "outer".to_string()
    } else {
        format!("hole_{k}")
    }
}

/// The loop names of a case with `holes` holes, in loop order.
pub fn loop_names(holes: usize) -> Vec<String> {
    (0..=holes).map(loop_name).collect()
}

/// The `boundary_layers` array of a case whose domain has `holes` holes.
pub(super) fn boundary_layers(v: &Value, holes: usize) -> Result<Vec<LayerSpec>> {
    let names = loop_names(holes);
    let items = array(v, "boundary_layers")?;
    let mut specs: Vec<LayerSpec> = Vec::with_capacity(items.len());
    for (i, item) in items.iter().enumerate() {
        let path = format!("boundary_layers[{i}]");
        let m = object(item, &path)?;
        check_keys(m, &path, &["loop", "first", "growth", "layers"])?;
        let loop_name = string(required(m, &path, "loop")?, &format!("{path}.loop"))?;
        if !names.iter().any(|n| n == loop_name) {
            return Err(at(
                &format!("{path}.loop"),
                format!(
                    "no loop named '{loop_name}'; this case's loops are {}",
                    names.join(", ")
                ),
            ));
        }
        if specs.iter().any(|s| s.loop_name == loop_name) {
            return Err(at(
                &format!("{path}.loop"),
                format!("'{loop_name}' has a boundary layer already"),
            ));
        }
        let first = number(required(m, &path, "first")?, &format!("{path}.first"))?;
        if first <= 0.0 {
            return Err(at(
                &format!("{path}.first"),
                format!("the first row's height must be > 0, got {first}"),
            ));
        }
        let growth = number(required(m, &path, "growth")?, &format!("{path}.growth"))?;
        if growth < 1.0 {
            return Err(at(
                &format!("{path}.growth"),
                format!("the growth ratio must be >= 1 (each row at least as high as the one below), got {growth}"),
            ));
        }
        let rows = rows(
            required(m, &path, "layers")?,
            &format!("{path}.layers"),
            growth,
        )?;
        specs.push(LayerSpec {
            loop_name: loop_name.to_string(),
            first,
            growth,
            rows,
        });
    }
    Ok(specs)
}

fn rows(v: &Value, path: &str, growth: f64) -> Result<LayerRows> {
    if let Some(s) = v.as_str() {
        return match s {
            "until isotropic" if growth > 1.0 => Ok(LayerRows::UntilIsotropic),
            "until isotropic" => Err(at(
                path,
                "\"until isotropic\" needs a growth ratio > 1, or the rows never reach the size",
            )),
            _ => Err(at(
                path,
                format!("expected a number of rows or \"until isotropic\", got \"{s}\""),
            )),
        };
    }
    let n = number(v, path)?;
    if n.fract() != 0.0 || n < 1.0 || n > MAX_LAYERS as f64 {
        return Err(at(
            path,
            format!("the number of rows must be a whole number in 1..={MAX_LAYERS}, got {n}"),
        ));
    }
    Ok(LayerRows::Count(n as usize))
}
