//! Domains with holes from structured bytes (polygons, circles, short SVG paths): building
//! either succeeds or refuses with an input error, and a built domain answers every query.
//! Each is also built moved, scaled and turned by a random similarity (polygons and circles
//! transformed, SVG paths as they are) in its local frame (issue 20): that build too succeeds
//! or refuses, and where both succeed the caller's area is the first area times the scale².
#![no_main]

use libfuzzer_sys::arbitrary::{self, Arbitrary};
use libfuzzer_sys::fuzz_target;
use squarepack_core::{DomainSpec, LoopSpec};
use squarepack_core::Domain;
use squarepack_core::{BoundaryPos, Error};

/// A coordinate: mostly small grid values (so loops touch, cross and nest often), sometimes raw.
#[derive(Arbitrary, Debug)]
enum Coord {
    Grid(i8),
    Raw(f64),
}

impl Coord {
    fn value(&self) -> f64 {
        match *self {
            Coord::Grid(k) => k as f64 / 8.0,
            Coord::Raw(x) => x,
        }
    }
}

#[derive(Arbitrary, Debug)]
enum LoopGen {
    Polygon(Vec<(Coord, Coord)>),
    Circle(Coord, Coord, Coord),
    Svg(String),
}

impl LoopGen {
    fn spec(&self) -> LoopSpec {
        match self {
            LoopGen::Polygon(p) => {
                LoopSpec::Polygon(p.iter().take(64).map(|(x, y)| [x.value(), y.value()]).collect())
            }
            LoopGen::Circle(x, y, r) => LoopSpec::Circle {
                center: [x.value(), y.value()],
                radius: r.value(),
            },
            LoopGen::Svg(s) => LoopSpec::Svg(s.clone()),
        }
    }
}

/// T(p) = shift + scale·R(angle)·p: a turn in 1/65536ths, a scale 2^(k/4), a shift in scales.
#[derive(Arbitrary, Debug)]
struct SimilarityGen {
    turn: u16,
    log2_scale: i8,
    shift: (Coord, Coord),
}

impl SimilarityGen {
    fn scale(&self) -> f64 {
        (self.log2_scale as f64 / 4.0).exp2()
    }
    fn point(&self, p: [f64; 2]) -> [f64; 2] {
        let (s, c) = (self.turn as f64 / 65536.0 * std::f64::consts::TAU).sin_cos();
        let k = self.scale();
        let t = [k * self.shift.0.value(), k * self.shift.1.value()];
        [t[0] + k * (c * p[0] - s * p[1]), t[1] + k * (s * p[0] + c * p[1])]
    }
    fn loop_spec(&self, l: LoopSpec) -> LoopSpec {
        match l {
            LoopSpec::Polygon(p) => LoopSpec::Polygon(p.into_iter().map(|q| self.point(q)).collect()),
            LoopSpec::Circle { center, radius } => LoopSpec::Circle {
                center: self.point(center),
                radius: self.scale() * radius,
            },
            svg => svg,
        }
    }
}

#[derive(Arbitrary, Debug)]
struct Input {
    outer: LoopGen,
    holes: Vec<LoopGen>,
    query: (Coord, Coord),
    similarity: SimilarityGen,
}

fuzz_target!(|inp: Input| {
    let spec = DomainSpec {
        outer: inp.outer.spec(),
        holes: inp.holes.iter().take(4).map(LoopGen::spec).collect(),
        corners: Default::default(),
    };
    let t = &inp.similarity;
    let moved = DomainSpec {
        outer: t.loop_spec(spec.outer.clone()),
        holes: spec.holes.iter().cloned().map(|h| t.loop_spec(h)).collect(),
        corners: Default::default(),
    };
    let framed = match Domain::build_in_frame(&moved) {
        Ok(f) => Some(f),
        Err(Error::Input(_)) => None,
        Err(e) => panic!("framed: not an input error: {e:?}"),
    };
    if let Some(f) = &framed {
        let area = f.user_area();
        assert!(area.is_finite() && area > 0.0, "built framed domain with area {area}");
        let p = t.point([inp.query.0.value(), inp.query.1.value()]);
        // The tolerance relative to the domain, as a caller would ask: a fixed one below the
        // floor of `polylines` (1e-12 of the diagonal) asks for millions of points of a vast
        // circle (fuzz/regressions/domain_vast_circle_polylines_at_a_fixed_tolerance).
        let (lo, hi) = f.user_bbox();
        let tolerance = 1e-3 * (hi[0] - lo[0]).max(hi[1] - lo[1]);
        let _ = (f.user_contains(p), f.user_polylines(tolerance));
    }
    let d = match Domain::build(&spec) {
        Ok(d) => d,
        Err(Error::Input(_)) => return,
        Err(e) => panic!("not an input error: {e:?}"),
    };
    let area = d.area();
    assert!(area.is_finite() && area > 0.0, "built domain with area {area}");
    let svg = std::iter::once(&spec.outer)
        .chain(&spec.holes)
        .any(|l| matches!(l, LoopSpec::Svg(_)));
    if let (Some(f), false) = (&framed, svg) {
        let expected = area * t.scale() * t.scale();
        let moved_area = f.user_area();
        assert!(
            (moved_area - expected).abs() <= 1e-6 * expected,
            "area {area} moved to {moved_area}, expected {expected}"
        );
    }
    let p = [inp.query.0.value(), inp.query.1.value()];
    let _ = (d.contains(p), d.distance_to_boundary(p), d.closest_boundary(p));
    for (k, l) in d.loops.iter().enumerate() {
        let pos = BoundaryPos { loop_id: k as u32, s: p[0] };
        let _ = (l.point_at(p[0]), l.tangent_at(p[1]), l.corners(), d.curve_at(pos));
        let _ = d.midpoint(pos, BoundaryPos { loop_id: k as u32, s: p[1] });
    }
});
