//! How the rows of a boundary layer came out: the first row's height along the wall against
//! its target, the growth from row to row, how parallel the rows run to the wall, the aspect
//! ratio.

use super::shape::aspect_ratio;
use super::stats;
use crate::mesh::{LayerColumns, Point};
use crate::vec2::{cross, dot, norm, sub};
use serde::Serialize;

/// A first-row quad is on target within this share of the first height (issue 18's 10%).
pub const FIRST_HEIGHT_TOLERANCE: f64 = 0.1;

/// The first-row figures on target leave out the quads this many columns from a fan's
/// corner: the fan's own quads, and the ones beside it whose columns lean into it.
pub const FAN_EXEMPT_COLUMNS: usize = 2;

/// One wall loop's rows (the `boundary_layers` key of the report). Lengths in the caller's
/// units; `None` (null) where there is nothing to measure.
#[derive(Clone, Debug, Default, Serialize)]
pub struct LayerReport {
    /// The wall loop.
    #[serde(rename = "loop")]
    pub loop_name: String,
    /// Rows.
    pub rows: usize,
    /// The first row's target height.
    pub first: f64,
    /// The target growth ratio.
    pub growth: f64,
    /// The layer's thickness, the sum of the target row heights.
    pub thickness: f64,
    /// Columns of nodes from the wall to the layer's inner edge.
    pub columns: usize,
    /// Elements in the layer.
    pub elements: usize,
    /// Of them, in the fans around reflex corners.
    pub fan_elements: usize,
    /// The first row's height (a quad's: the mean distance of its two upper nodes from the wall
    /// chord beneath), mean over the first-row quads outside the fans.
    pub first_height_mean: Option<f64>,
    /// Smallest first-row height.
    pub first_height_min: Option<f64>,
    /// Largest first-row height.
    pub first_height_max: Option<f64>,
    /// Largest |height / first − 1| over the first-row quads more than
    /// [`FAN_EXEMPT_COLUMNS`] columns from a fan.
    pub first_height_error_max: Option<f64>,
    /// Share of those within [`FIRST_HEIGHT_TOLERANCE`] of `first`.
    pub first_height_within_10pct: Option<f64>,
    /// The ratio of each row's height to the one below along the columns outside the fans:
    /// mean.
    pub growth_mean: Option<f64>,
    /// Smallest such ratio.
    pub growth_min: Option<f64>,
    /// Largest such ratio.
    pub growth_max: Option<f64>,
    /// Angle of each row edge outside the fans to the wall chord beneath it, degrees: mean.
    pub wall_alignment_mean_deg: Option<f64>,
    /// Largest such angle.
    pub wall_alignment_max_deg: Option<f64>,
    /// Aspect ratio of the layer's quads between two columns: mean.
    pub aspect_ratio_mean: Option<f64>,
    /// Largest.
    pub aspect_ratio_max: Option<f64>,
}

/// The report of one layer of a mesh whose nodes are `points`.
pub fn layer_report(points: &[Point], layer: &LayerColumns) -> LayerReport {
    let cols = &layer.columns;
    let m = cols.len();
    let n = cols.first().map_or(0, |c| c.len().saturating_sub(1));
    let p = |i: u32| points[i as usize];
    let wedge = |j: usize| cols[j][0] == cols[(j + 1) % m][0];
    let in_fan = |j: usize| wedge(j) || wedge((j + m - 1) % m);
    let fan_columns: Vec<usize> = (0..m).filter(|&j| in_fan(j)).collect();
    let near_fan = |j: usize| {
        fan_columns.iter().any(|&f| {
            let d = (j + m - f) % m;
            d.min(m - d) <= FAN_EXEMPT_COLUMNS
        })
    };
    let (mut first, mut error, mut ratios, mut angles, mut aspect) =
        (Vec::new(), Vec::new(), Vec::new(), Vec::new(), Vec::new());
    let mut fan_elements = 0;
    for j in 0..m {
        let (a, b) = (&cols[j], &cols[(j + 1) % m]);
        if wedge(j) {
            fan_elements += n.saturating_sub(1);
            continue;
        }
        let (wa, wb) = (p(a[0]), p(b[0]));
        let wall = sub(wb, wa);
        let height = |q: Point| cross(wall, sub(q, wa)).abs() / norm(wall);
        if n >= 1 {
            let h = 0.5 * (height(p(a[1])) + height(p(b[1])));
            first.push(h);
            if !near_fan(j) && !near_fan((j + 1) % m) {
                error.push((h / layer.first - 1.0).abs());
            }
        }
        for k in 1..=n {
            let row = sub(p(b[k]), p(a[k]));
            let c = (dot(row, wall).abs() / (norm(row) * norm(wall))).min(1.0);
            angles.push(c.acos().to_degrees());
        }
        for k in 0..n {
            aspect.push(aspect_ratio(&[p(a[k]), p(b[k]), p(b[k + 1]), p(a[k + 1])]));
        }
    }
    // The wedge pairs' first-row quads (and a lone wedge's triangle).
    let wedges = (0..m).filter(|&j| wedge(j)).count();
    fan_elements += wedges.div_ceil(2);
    for j in (0..m).filter(|&j| !in_fan(j)) {
        let c = &cols[j];
        for k in 1..n {
            let (lo, hi) = (
                norm(sub(p(c[k]), p(c[k - 1]))),
                norm(sub(p(c[k + 1]), p(c[k]))),
            );
            if lo > 0.0 {
                ratios.push(hi / lo);
            }
        }
    }
    let elements = (m - wedges) * n + fan_elements;
    let within = error
        .iter()
        .filter(|&&e| e <= FIRST_HEIGHT_TOLERANCE)
        .count();
    LayerReport {
        loop_name: layer.loop_name.clone(),
        rows: n,
        first: layer.first,
        growth: layer.growth,
        thickness: layer.thickness,
        columns: m,
        elements,
        fan_elements,
        first_height_mean: stats::mean(&first),
        first_height_min: stats::min(&first),
        first_height_max: stats::max(&first),
        first_height_error_max: stats::max(&error),
        first_height_within_10pct: (!error.is_empty()).then(|| within as f64 / error.len() as f64),
        growth_mean: stats::mean(&ratios),
        growth_min: stats::min(&ratios),
        growth_max: stats::max(&ratios),
        wall_alignment_mean_deg: stats::mean(&angles),
        wall_alignment_max_deg: stats::max(&angles),
        aspect_ratio_mean: stats::mean(&aspect),
        aspect_ratio_max: stats::max(&aspect),
    }
}
