//! The data of a format-2 case: named curves, and regions whose loops are chains of them. The
//! topology is worked out here, from the names alone: which curves two regions share, and the
//! loops of the union's boundary (the curves only one region uses, chained end to end). Where
//! the curves lie is the geometry's business.

use super::{DirectionSpec, DomainSpec, LoopSpec, SizeSpec};
use crate::error::{Error, Result};
use crate::mesh::Point;

/// A named curve as written (`"curves": {"left": {...}}`).
#[derive(Clone, Debug, PartialEq)]
pub enum CurveSpec {
    /// Straight sides through the points, in order (open: first and last are its ends).
    Polyline(Vec<Point>),
    /// A whole circle, a closed curve that forms a loop on its own.
    Circle {
        /// Centre.
        center: Point,
        /// Radius, > 0.
        radius: f64,
    },
    /// SVG path data of one subpath, y up: open (its ends are the curve's ends) or closed
    /// with `Z` (a loop on its own).
    Svg(String),
}

impl CurveSpec {
    /// A closed curve makes a loop alone; an open one joins others at its ends.
    pub fn is_closed(&self) -> bool {
        match self {
            CurveSpec::Polyline(_) => false,
            CurveSpec::Circle { .. } => true,
            CurveSpec::Svg(d) => d.trim_end().ends_with(['z', 'Z']),
        }
    }
}

/// One use of a named curve in a loop: as written, or backwards (`"-name"`).
#[derive(Clone, Debug, PartialEq)]
pub struct CurveUse {
    /// The curve's name (its output group).
    pub name: String,
    /// Index of the curve in [`RegionsSpec::curves`].
    pub curve: usize,
    /// Run from the curve's last point to its first.
    pub reversed: bool,
    /// The curve itself (copied, so that a loop can be built on its own).
    pub spec: CurveSpec,
}

/// One region: a face of its own material and fields.
#[derive(Clone, Debug, PartialEq)]
pub struct RegionSpec {
    /// Its name (its output group).
    pub name: String,
    /// Its outer loop and holes, as chains of curves ([`LoopSpec::Chain`]).
    pub domain: DomainSpec,
    /// Its own size field, else the case's.
    pub size: Option<SizeSpec>,
    /// Its own direction field, else the case's.
    pub direction: Option<DirectionSpec>,
}

/// The regions of a case and the curves they are built from.
#[derive(Clone, Debug, PartialEq)]
pub struct RegionsSpec {
    /// The named curves, by name (the JSON object's keys, sorted).
    pub curves: Vec<(String, CurveSpec)>,
    /// The regions, in the order written.
    pub regions: Vec<RegionSpec>,
    /// Curves inside a region that the mesh must follow (indices into `curves`).
    pub embedded_curves: Vec<usize>,
    /// Named points inside a region that must be mesh nodes, by name.
    pub embedded_points: Vec<(String, Point)>,
}

impl RegionsSpec {
    /// How many region loops use each curve.
    pub fn uses(&self) -> Vec<usize> {
        let mut uses = vec![0; self.curves.len()];
        for r in &self.regions {
            for lp in loops(&r.domain) {
                for u in lp {
                    uses[u.curve] += 1;
                }
            }
        }
        uses
    }

    /// Check the topology and give the union's boundary: the curves one region uses, chained
    /// into loops (in no particular order; the geometry takes the largest as the outer one).
    pub(crate) fn union(&self) -> Result<DomainSpec> {
        let uses = self.uses();
        let embedded = |c: usize| self.embedded_curves.contains(&c);
        for (c, (name, _)) in self.curves.iter().enumerate() {
            match (uses[c], embedded(c)) {
                (0, false) => {
                    return Err(Error::input(format!(
                        "curve '{name}' is used by no region and not embedded; \
                         use it in a region's loop or list it in embedded.curves"
                    )))
                }
                (n, true) if n > 0 => {
                    return Err(Error::input(format!(
                        "curve '{name}' is embedded but also bounds a region"
                    )))
                }
                (n, _) if n > 2 => {
                    return Err(Error::input(format!(
                        "curve '{name}' is used by {n} region loops; a curve bounds at most \
                         two regions, one on each side"
                    )))
                }
                _ => {}
            }
        }
        // Curve ends (2·curve + 0 for its first point, + 1 for its last) that the loops join.
        let mut joins = UnionFind::new(2 * self.curves.len());
        let first = |u: &CurveUse| 2 * u.curve + usize::from(u.reversed);
        let last = |u: &CurveUse| 2 * u.curve + usize::from(!u.reversed);
        for r in &self.regions {
            for lp in loops(&r.domain) {
                for (k, u) in lp.iter().enumerate() {
                    let next = &lp[(k + 1) % lp.len()];
                    joins.join(last(u), first(next));
                }
            }
        }
        // The once-used curves, each once, chained end to end through the joins.
        let once: Vec<&CurveUse> = {
            let mut seen = vec![false; self.curves.len()];
            let mut v = Vec::new();
            for r in &self.regions {
                for u in loops(&r.domain).flatten() {
                    if uses[u.curve] == 1 && !std::mem::replace(&mut seen[u.curve], true) {
                        v.push(u);
                    }
                }
            }
            v
        };
        let mut at_vertex: std::collections::BTreeMap<usize, Vec<(usize, bool)>> =
            Default::default();
        for (i, u) in once.iter().enumerate() {
            if u.spec.is_closed() {
                continue;
            }
            at_vertex
                .entry(joins.find(2 * u.curve))
                .or_default()
                .push((i, false));
            at_vertex
                .entry(joins.find(2 * u.curve + 1))
                .or_default()
                .push((i, true));
        }
        for ends in at_vertex.values() {
            if ends.len() != 2 {
                let names: Vec<&str> = ends.iter().map(|&(i, _)| once[i].name.as_str()).collect();
                return Err(Error::input(format!(
                    "the outer boundary of the regions meets itself at the point where curves \
                     {} end: regions must touch along curves, not at single points",
                    quoted(&names)
                )));
            }
        }
        let mut done = vec![false; once.len()];
        let mut union_loops = Vec::new();
        for start in 0..once.len() {
            if done[start] {
                continue;
            }
            let mut chain = Vec::new();
            // Walk from `start` as written; at each end, on to the other curve meeting there.
            let (mut i, mut reversed) = (start, false);
            loop {
                done[i] = true;
                let u = once[i];
                chain.push(CurveUse {
                    reversed,
                    ..u.clone()
                });
                if u.spec.is_closed() {
                    break;
                }
                let end = joins.find(2 * u.curve + usize::from(!reversed));
                let &(j, at_last) = at_vertex[&end]
                    .iter()
                    .find(|&&(j, at_last)| !(j == i && at_last != reversed))
                    .expect("two ends at every vertex");
                if j == start {
                    break;
                }
                if done[j] {
                    return Err(Error::input(format!(
                        "the boundary of the regions does not close through curve '{}'",
                        once[j].name
                    )));
                }
                (i, reversed) = (j, at_last);
            }
            union_loops.push(LoopSpec::Chain(chain));
        }
        if union_loops.is_empty() {
            return Err(Error::input(
                "every curve is used by two region loops, so the regions have no outer \
                 boundary: two regions cover the same ground",
            ));
        }
        let outer = union_loops.remove(0);
        Ok(DomainSpec {
            outer,
            holes: union_loops,
            corners: super::CornerRule::default(),
        })
    }
}

/// The loops of a region's domain, as chains.
fn loops(d: &DomainSpec) -> impl Iterator<Item = &[CurveUse]> {
    std::iter::once(&d.outer)
        .chain(&d.holes)
        .filter_map(|l| match l {
            LoopSpec::Chain(c) => Some(c.as_slice()),
            _ => None,
        })
}

fn quoted(names: &[&str]) -> String {
    names
        .iter()
        .map(|n| format!("'{n}'"))
        .collect::<Vec<_>>()
        .join(", ")
}

struct UnionFind(Vec<usize>);

impl UnionFind {
    fn new(n: usize) -> Self {
        UnionFind((0..n).collect())
    }
    fn find(&mut self, mut x: usize) -> usize {
        while self.0[x] != x {
            self.0[x] = self.0[self.0[x]];
            x = self.0[x];
        }
        x
    }
    fn join(&mut self, a: usize, b: usize) {
        let (a, b) = (self.find(a), self.find(b));
        self.0[a.max(b)] = a.min(b);
    }
}
