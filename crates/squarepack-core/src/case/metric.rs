//! Anisotropic sizes of a one-face case: two spacings at every point, as `"size": {"along": A,
//! "across": B}` beside a direction, or as a metric tensor `"metric": [mxx, myy, mxy]` (numbers
//! or expressions, or `{"file": ..., "array": ...}`) that gives the direction too.

use super::parse::{array, at, check_keys, describe, expr_at, file_ref, size};
use super::{DirectionSpec, SizeSpec};
use crate::error::Result;
use crate::expr::Expr;
use crate::grid::GridValues;
use serde_json::{Map, Value};

/// Two spacings at every point: the metric M whose eigenvectors are the mesh directions and
/// whose eigenvalues are 1/h² for the edge length h wanted along each (an edge e is on target
/// when √(eᵀ M e) = 1, the convention of Gmsh and MMG). Components in the caller's coordinates.
#[derive(Clone, Debug, PartialEq)]
pub enum MetricSpec {
    /// h along the direction field's vector (the direction as given, not folded to a cross) and
    /// across it: numbers or expressions (`SizeSpec::Constant` or `SizeSpec::Expr`).
    AlongAcross {
        /// The spacing along the direction.
        along: SizeSpec,
        /// The spacing across it.
        across: SizeSpec,
    },
    /// The components (xx, yy, xy) as expressions (a number is a constant expression).
    Tensor([Expr; 3]),
    /// A tensor array of a mesh file (resolved by the Python layer into `Grid` values).
    File {
        /// The mesh file, relative to the case file.
        path: String,
        /// The name of the point or cell array in it.
        array: String,
    },
    /// The components (xx, yy, xy) on one grid (Python callables, resolved files).
    Grid([GridValues; 3]),
}

/// The case's size, direction and metric from its `size`, `direction` and `metric` keys: a
/// metric replaces both fields (they must be absent), two spacings replace the size. `size`
/// and `direction` are then placeholders the pipeline never reads for the mesh.
pub(super) fn fields(
    top: &Map<String, Value>,
) -> Result<(SizeSpec, DirectionSpec, Option<MetricSpec>)> {
    if let Some(m) = top.get("metric") {
        for key in ["size", "direction"] {
            if top.contains_key(key) {
                return Err(at(
                    key,
                    "a case with a 'metric' gives no 'size' or 'direction': the metric's \
                     eigenvalues are the sizes and its eigenvectors the direction",
                ));
            }
        }
        return Ok((
            SizeSpec::Constant(1.0),
            DirectionSpec::Boundary,
            Some(metric(m)?),
        ));
    }
    let size_v = super::parse::required(top, "", "size")?;
    let direction =
        super::parse::direction(super::parse::required(top, "", "direction")?, "direction")?;
    match size_v {
        Value::Object(m) if m.contains_key("along") || m.contains_key("across") => {
            check_keys(m, "size", &["along", "across"])?;
            let along = spacing(m, "along")?;
            let across = spacing(m, "across")?;
            if !matches!(
                direction,
                DirectionSpec::Angle(_) | DirectionSpec::VectorExpr(..)
            ) {
                return Err(at(
                    "direction",
                    "spacings along and across need the direction as an angle or a \
                     vector_expr, whose vector is 'along' (a cross from the boundary or a file \
                     has no such arm); give a 'metric' instead",
                ));
            }
            Ok((
                along.clone(),
                direction,
                Some(MetricSpec::AlongAcross { along, across }),
            ))
        }
        v => Ok((size(v, "size")?, direction, None)),
    }
}

fn spacing(m: &Map<String, Value>, key: &str) -> Result<SizeSpec> {
    let path = format!("size.{key}");
    let v = super::parse::required(m, "size", key)?;
    match size(v, &path)? {
        s @ (SizeSpec::Constant(_) | SizeSpec::Expr(_)) => Ok(s),
        _ => Err(at(
            &path,
            "a spacing along or across is a number or an expression; for sizes from a file give \
             the 'metric' from the file instead",
        )),
    }
}

fn metric(v: &Value) -> Result<MetricSpec> {
    if let Value::Object(m) = v {
        check_keys(m, "metric", &["file", "array"])?;
        let (path, array) = file_ref(m, "metric")?;
        return Ok(MetricSpec::File { path, array });
    }
    let items = array(v, "metric").map_err(|_| {
        at(
            "metric",
            format!(
                "expected [mxx, myy, mxy] (numbers or expressions) or {{\"file\": ..., \
                 \"array\": ...}}, got {}",
                describe(v)
            ),
        )
    })?;
    let [xx, yy, xy] = items.as_slice() else {
        return Err(at(
            "metric",
            format!(
                "expected three components [mxx, myy, mxy], got {} items",
                items.len()
            ),
        ));
    };
    let component = |v: &Value, k: usize| -> Result<Expr> {
        let path = format!("metric[{k}]");
        match v {
            Value::Number(n) => {
                let x = n.as_f64().unwrap_or(f64::NAN);
                Expr::parse(&format!("{x:?}")).map_err(|e| e.context(&path))
            }
            _ => expr_at(v, &path),
        }
    };
    let tensor = [component(xx, 0)?, component(yy, 1)?, component(xy, 2)?];
    // Cheap to catch here, and a constant bad metric is surely a typo, not data.
    if let [Some(a), Some(b), Some(c)] = tensor.each_ref().map(Expr::constant_value) {
        if !positive_definite([a, b, c]) {
            return Err(at(
                "metric",
                format!(
                    "[{a}, {b}, {c}] is not positive definite (it needs mxx > 0 and \
                     mxx·myy − mxy² > 0)"
                ),
            ));
        }
    }
    Ok(MetricSpec::Tensor(tensor))
}

/// Whether (xx, yy, xy) is a finite positive definite symmetric tensor.
pub fn positive_definite(m: [f64; 3]) -> bool {
    m.iter().all(|v| v.is_finite()) && m[0] > 0.0 && m[0] * m[1] - m[2] * m[2] > 0.0
}
