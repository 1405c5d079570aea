//! The domain's validity checks on the fine polyline: each loop simple, each hole strictly
//! inside the outer loop and apart from the other holes. Done on the indexed chords, so a
//! polygon of many thousand vertices is checked in O(n log n).

use crate::error::{Error, Result};
use crate::geometry::index::{Seg, SegIndex};
use crate::mesh::Point;
use crate::vec2::{
    cross, dot, lerp, norm, point_segment, segment_segment, segments_intersect, sub,
};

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
    match self_crossing(index, k as u32, segs, |_| true) {
        Some(c) => Err(self_crossing_error(&loop_label(k), c)),
        None => Ok(()),
    }
}

/// Where a loop meets itself: two of its chords cross (or touch), or two consecutive ones run
/// back over each other (a spike).
#[derive(Clone, Copy, Debug)]
pub(crate) enum SelfCrossing {
    /// Two chords cross (or one ends on the other) at this point.
    Crosses(Point),
    /// Two collinear chords overlap, here.
    Overlaps(Point),
    /// The loop turns back on itself at this vertex.
    Folds(Point),
}

/// The first place where loop `loop_id` (its chords `segs`, in loop order, in `index`) meets
/// itself in a way `accept` takes, if it does.
pub(crate) fn self_crossing(
    index: &SegIndex,
    loop_id: u32,
    segs: &[Seg],
    accept: impl Fn(&SelfCrossing) -> bool,
) -> Option<SelfCrossing> {
    let n = segs.len() as u32;
    let mut found = None;
    for s in segs {
        let lo = [s.a[0].min(s.b[0]), s.a[1].min(s.b[1])];
        let hi = [s.a[0].max(s.b[0]), s.a[1].max(s.b[1])];
        index.visit_box(lo, hi, |j| {
            let o = &index.segs[j];
            if o.loop_id != loop_id || o.seq <= s.seq {
                return true;
            }
            let next = o.seq == s.seq + 1;
            let wrap = s.seq == 0 && o.seq == n - 1;
            found = if next {
                folds(s.a, s.b, o.b).then_some(SelfCrossing::Folds(s.b))
            } else if wrap {
                folds(o.a, o.b, s.b).then_some(SelfCrossing::Folds(s.a))
            } else if segments_intersect(s.a, s.b, o.a, o.b) {
                Some(meeting(s.a, s.b, o.a, o.b))
            } else {
                None
            }
            .filter(&accept);
            found.is_none()
        });
        if found.is_some() {
            return found;
        }
    }
    None
}

/// The error for loop `label` meeting itself.
pub(crate) fn self_crossing_error(label: &str, c: SelfCrossing) -> Error {
    match c {
        SelfCrossing::Crosses(p) => {
            Error::input(format!("{label} crosses itself at {}", fmt_point(p)))
        }
        SelfCrossing::Overlaps(p) => {
            Error::input(format!("{label} runs over itself at {}", fmt_point(p)))
        }
        SelfCrossing::Folds(p) => {
            Error::input(format!("{label} turns back on itself at {}", fmt_point(p)))
        }
    }
}

/// How segments ab and cd, which meet, meet: where they cross, or for collinear overlapping
/// segments an end point of one that lies on the other.
fn meeting(a: Point, b: Point, c: Point, d: Point) -> SelfCrossing {
    let (r, q) = (sub(b, a), sub(d, c));
    let den = cross(r, q);
    if den != 0.0 {
        let t = (cross(sub(c, a), q) / den).clamp(0.0, 1.0);
        return SelfCrossing::Crosses(lerp(a, b, t));
    }
    let on = [c, d, a]
        .into_iter()
        .zip([(a, b), (a, b), (c, d)])
        .find(|&(p, (u, v))| point_segment(p, u, v).0 == 0.0)
        .map_or(b, |(p, _)| p);
    SelfCrossing::Overlaps(on)
}

/// `(x, y)` with up to 9 decimals and no trailing zeros: `(1.5, 0.5)`, `(2, -0.25)`.
fn fmt_point(p: Point) -> String {
    let coord = |v: f64| {
        let s = format!("{v:.9}");
        let s = s.trim_end_matches('0').trim_end_matches('.');
        if s == "-0" {
            "0".to_string()
        } else {
            s.to_string()
        }
    };
    format!("({}, {})", coord(p[0]), coord(p[1]))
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
