//! The domain's validity checks on the fine polyline: each loop simple, each hole strictly
//! inside the outer loop and apart from the other holes. Done on the indexed chords, so a
//! polygon of many thousand vertices is checked in O(n log n).

use crate::error::{Error, Result};
use crate::geometry::index::{Seg, SegIndex};
use crate::vec2::{cross, dot, norm, segment_segment, segments_intersect, sub};

/// How loop `k` is named in error messages.
pub(crate) fn loop_label(k: usize) -> String {
    if k == 0 {
        "outer loop".to_string()
    } else {
        format!("hole {k}")
    }
}

/// Two chords meeting at a vertex fold back onto each other (a spike) when the sine of their
/// angle is below this and they point the same way from the vertex.
const FOLD_SIN: f64 = 1e-12;

/// `per_loop[k]`: loop k's chords in loop order. `gap`: the distance below which two loops touch.
pub fn check(index: &SegIndex, per_loop: &[Vec<Seg>], gap: f64) -> Result<()> {
    for (k, segs) in per_loop.iter().enumerate() {
        self_intersection(index, k, segs)?;
        if k == 0 {
            continue;
        }
        touching(index, k, segs, gap)?;
        let p = segs[0].a;
        if index.crossings(p, Some(0)).is_multiple_of(2) {
            return Err(Error::input(format!(
                "{} is not inside the outer loop",
                loop_label(k)
            )));
        }
        for (l, other) in per_loop.iter().enumerate().take(k).skip(1) {
            if index.crossings(p, Some(l as u32)) % 2 == 1 {
                return Err(Error::input(format!(
                    "{} lies inside {}",
                    loop_label(k),
                    loop_label(l)
                )));
            }
            if index.crossings(other[0].a, Some(k as u32)) % 2 == 1 {
                return Err(Error::input(format!(
                    "{} lies inside {}",
                    loop_label(l),
                    loop_label(k)
                )));
            }
        }
    }
    Ok(())
}

fn self_intersection(index: &SegIndex, k: usize, segs: &[Seg]) -> Result<()> {
    let n = segs.len() as u32;
    let mut found = None;
    for s in segs {
        let lo = [s.a[0].min(s.b[0]), s.a[1].min(s.b[1])];
        let hi = [s.a[0].max(s.b[0]), s.a[1].max(s.b[1])];
        index.visit_box(lo, hi, |j| {
            let o = &index.segs[j];
            if o.loop_id as usize != k || o.seq <= s.seq {
                return true;
            }
            let next = o.seq == s.seq + 1;
            let wrap = s.seq == 0 && o.seq == n - 1;
            let bad = if next {
                folds(s.a, s.b, o.b)
            } else if wrap {
                folds(o.a, o.b, s.b)
            } else {
                segments_intersect(s.a, s.b, o.a, o.b)
            };
            if bad {
                found = Some(s.b);
            }
            found.is_none()
        });
        if let Some(p) = found {
            return Err(Error::input(format!(
                "{} intersects itself near ({:.6}, {:.6})",
                loop_label(k),
                p[0],
                p[1]
            )));
        }
    }
    Ok(())
}

/// Chords a→v and v→b run back over each other.
fn folds(a: [f64; 2], v: [f64; 2], b: [f64; 2]) -> bool {
    let (u, w) = (sub(a, v), sub(b, v));
    cross(u, w).abs() <= FOLD_SIN * norm(u) * norm(w) && dot(u, w) > 0.0
}

fn touching(index: &SegIndex, k: usize, segs: &[Seg], gap: f64) -> Result<()> {
    let mut found = None;
    for s in segs {
        let lo = [s.a[0].min(s.b[0]) - gap, s.a[1].min(s.b[1]) - gap];
        let hi = [s.a[0].max(s.b[0]) + gap, s.a[1].max(s.b[1]) + gap];
        index.visit_box(lo, hi, |j| {
            let o = &index.segs[j];
            if (o.loop_id as usize) < k && segment_segment(s.a, s.b, o.a, o.b) < gap {
                found = Some(o.loop_id as usize);
            }
            found.is_none()
        });
        match found {
            Some(0) => {
                return Err(Error::input(format!(
                    "{} crosses or touches the outer loop",
                    loop_label(k)
                )))
            }
            Some(l) => {
                return Err(Error::input(format!(
                    "{} and {} overlap or touch",
                    loop_label(l),
                    loop_label(k)
                )))
            }
            None => {}
        }
    }
    Ok(())
}
