//! The SVG path reader on arbitrary UTF-8, then the domain built from the path as outer loop,
//! as given and in its local frame (issue 20): each step either succeeds or refuses with an
//! input error, and a built domain answers queries.
#![no_main]

use libfuzzer_sys::fuzz_target;
use squarepack_core::{DomainSpec, LoopSpec};
use squarepack_core::parse_svg_loop;
use squarepack_core::Domain;
use squarepack_core::Error;

fn input_only<T>(r: Result<T, Error>, what: &str) -> Option<T> {
    match r {
        Ok(v) => Some(v),
        Err(Error::Input(_)) => None,
        Err(e) => panic!("{what}: not an input error: {e:?}"),
    }
}

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    if input_only(parse_svg_loop(text), "parse_svg_loop").is_none() {
        return;
    }
    let spec = DomainSpec {
        outer: LoopSpec::Svg(text.to_string()),
        holes: vec![],
        corners: Default::default(),
    };
    if let Some(f) = input_only(Domain::build_in_frame(&spec), "Domain::build_in_frame") {
        let area = f.user_area();
        assert!(area.is_finite() && area > 0.0, "framed domain with area {area}");
        let (lo, hi) = f.user_bbox();
        let c = [0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1])];
        let _ = (f.user_contains(c), f.user_polylines((hi[0] - lo[0]).max(hi[1] - lo[1]) * 1e-3));
    }
    let Some(d) = input_only(Domain::build(&spec), "Domain::build") else {
        return;
    };
    let area = d.area();
    assert!(
        area.is_finite() && area > 0.0,
        "built domain with area {area}"
    );
    let (lo, hi) = d.bbox();
    let c = [0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1])];
    let _ = d.contains(c);
    let _ = d.distance_to_boundary(c);
    let _ = d.closest_boundary(c);
    let diag = (hi[0] - lo[0]).hypot(hi[1] - lo[1]);
    let _ = d.polylines(1e-3 * diag);
    for p in [lo, hi, [lo[0], hi[1]]] {
        let _ = (d.contains(p), d.closest_boundary(p));
    }
});
