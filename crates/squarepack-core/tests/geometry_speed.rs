//! Rough throughput of the hot queries (run with `--ignored --nocapture`): the packing asks
//! them for up to 10^6 points.

/// Named so that `cargo test geometry` selects these tests.
mod geometry {
    use squarepack_core::case::{DomainSpec, LoopSpec};
    use squarepack_core::geometry::Domain;
    use std::time::Instant;

    #[test]
    #[ignore]
    fn query_throughput() {
        let path = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../cases/airfoil_channel.json"
        );
        let v: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
        let svg = v["domain"]["holes"][0]["svg"].as_str().unwrap().to_string();
        let t = Instant::now();
        let d = Domain::build(&DomainSpec {
            outer: LoopSpec::Polygon(vec![[-1.0, -1.0], [3.0, -1.0], [3.0, 1.0], [-1.0, 1.0]]),
            holes: vec![LoopSpec::Svg(svg)],
        })
        .unwrap();
        println!("build: {:?}", t.elapsed());
        let n = 1_000_000;
        let pts: Vec<[f64; 2]> = (0..n)
            .map(|i| {
                let u = (i as f64 * 0.618_033_988_749_895).fract();
                let w = (i as f64 * 0.754_877_666_246_693).fract();
                [-1.0 + 4.0 * u, -1.0 + 2.0 * w]
            })
            .collect();
        let t = Instant::now();
        let inside = pts.iter().filter(|&&p| d.contains(p)).count();
        println!("contains x{n}: {:?} ({inside} inside)", t.elapsed());
        let t = Instant::now();
        let s: f64 = pts.iter().map(|&p| d.closest_boundary(p).distance).sum();
        println!(
            "closest_boundary x{n}: {:?} (mean {})",
            t.elapsed(),
            s / n as f64
        );
    }
}
