//! Domains with holes from structured bytes (polygons, circles, short SVG paths): building
//! either succeeds or refuses with an input error, and a built domain answers every query.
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

#[derive(Arbitrary, Debug)]
struct Input {
    outer: LoopGen,
    holes: Vec<LoopGen>,
    query: (Coord, Coord),
}

fuzz_target!(|inp: Input| {
    let spec = DomainSpec {
        outer: inp.outer.spec(),
        holes: inp.holes.iter().take(4).map(LoopGen::spec).collect(),
    };
    let d = match Domain::build(&spec) {
        Ok(d) => d,
        Err(Error::Input(_)) => return,
        Err(e) => panic!("not an input error: {e:?}"),
    };
    let area = d.area();
    assert!(area.is_finite() && area > 0.0, "built domain with area {area}");
    let p = [inp.query.0.value(), inp.query.1.value()];
    let _ = (d.contains(p), d.distance_to_boundary(p), d.closest_boundary(p));
    for (k, l) in d.loops.iter().enumerate() {
        let pos = BoundaryPos { loop_id: k as u32, s: p[0] };
        let _ = (l.point_at(p[0]), l.tangent_at(p[1]), l.corners(), d.curve_at(pos));
        let _ = d.midpoint(pos, BoundaryPos { loop_id: k as u32, s: p[1] });
    }
});
