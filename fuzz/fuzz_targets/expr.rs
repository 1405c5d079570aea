//! The expression parser on arbitrary UTF-8, then evaluation at a few points: parsing either
//! succeeds or refuses with an input error; evaluation, also of the program about an anchor
//! (`Expr::anchored`), never panics.
#![no_main]

use libfuzzer_sys::fuzz_target;
use squarepack_core::Expr;
use squarepack_core::Error;

const POINTS: [[f64; 2]; 6] = [
    [0.0, 0.0],
    [1.0, -2.5],
    [-0.3, 0.7],
    [1e300, -1e300],
    [f64::NAN, 1.0],
    [f64::INFINITY, f64::NEG_INFINITY],
];

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    match Expr::parse(text) {
        Ok(e) => {
            assert_eq!(e.source(), text);
            for [x, y] in POINTS {
                let _ = e.eval(x, y);
            }
            let xs: Vec<f64> = POINTS.iter().map(|p| p[0]).collect();
            let ys: Vec<f64> = POINTS.iter().map(|p| p[1]).collect();
            let mut out = vec![0.0; xs.len()];
            e.eval_many(&xs, &ys, &mut out);
            for (k, [x, y]) in POINTS.iter().enumerate() {
                let v = e.eval(*x, *y);
                assert!(
                    v.to_bits() == out[k].to_bits() || (v.is_nan() && out[k].is_nan()),
                    "eval and eval_many differ at ({x}, {y}): {v} vs {}",
                    out[k]
                );
            }
            let _ = (e.constant_value(), e.uses_xy());
            // The program about an anchor (the local frame's) runs as the original does.
            for a in [[0.0, 0.0], [5e6, -1e7], [f64::MAX, 1e-300]] {
                if let Some(z) = e.anchored(a) {
                    assert_eq!(z.source(), text);
                    for [x, y] in POINTS {
                        let _ = z.eval(x, y);
                    }
                }
            }
        }
        Err(Error::Input(msg)) => assert!(!msg.is_empty()),
        Err(e) => panic!("not an input error: {e:?}"),
    }
});
