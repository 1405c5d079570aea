//! Values of well-formed expressions against hand-computed ones.

use squarepack_core::Expr;
use std::f64::consts::PI;

fn ev(src: &str, x: f64, y: f64) -> f64 {
    Expr::parse(src)
        .unwrap_or_else(|e| panic!("{src:?} should parse: {e}"))
        .eval(x, y)
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-12 * (1.0 + b.abs())
}

#[track_caller]
fn check(src: &str, x: f64, y: f64, want: f64) {
    let got = ev(src, x, y);
    assert!(
        close(got, want),
        "{src:?} at ({x}, {y}): got {got}, want {want}"
    );
}

#[test]
fn numbers() {
    check("1", 0.0, 0.0, 1.0);
    check("1e-3", 0.0, 0.0, 1e-3);
    check("2.5E+2", 0.0, 0.0, 250.0);
    check(".5", 0.0, 0.0, 0.5);
    check("5.", 0.0, 0.0, 5.0);
    check("1.e2", 0.0, 0.0, 100.0);
    check(".5e1", 0.0, 0.0, 5.0);
    check("  0012.50  ", 0.0, 0.0, 12.5);
}

#[test]
fn variables_and_pi() {
    check("x", 3.0, 4.0, 3.0);
    check("y", 3.0, 4.0, 4.0);
    check("pi", 0.0, 0.0, PI);
    check("2*pi*x", 0.5, 0.0, PI);
}

#[test]
fn precedence() {
    check("1 + 2 * 3", 0.0, 0.0, 7.0);
    check("(1 + 2) * 3", 0.0, 0.0, 9.0);
    check("2 * 3 ^ 2", 0.0, 0.0, 18.0);
    check("1 - 2 - 3", 0.0, 0.0, -4.0);
    check("8 / 4 / 2", 0.0, 0.0, 1.0);
    check("x - y * 2", 5.0, 1.0, 3.0);
    check("x / y * 2", 6.0, 3.0, 4.0);
}

#[test]
fn power_is_right_associative_and_tighter_than_unary_minus() {
    check("2^3^2", 0.0, 0.0, 512.0);
    check("-x^2", 3.0, 0.0, -9.0);
    check("-2^2", 0.0, 0.0, -4.0);
    check("(-2)^2", 0.0, 0.0, 4.0);
    check("2^-1", 0.0, 0.0, 0.5);
    check("x^-2", 2.0, 0.0, 0.25);
    check("2^-x^2", 1.0, 0.0, 0.5);
    check("x^0.5", 9.0, 0.0, 3.0);
    check("x^y", 2.0, 10.0, 1024.0);
    check("x^3", -2.0, 0.0, -8.0);
}

#[test]
fn unary_signs() {
    check("--x", 3.0, 0.0, 3.0);
    check("+x", 3.0, 0.0, 3.0);
    check("-+-x", 3.0, 0.0, 3.0);
    check("1 - -x", 2.0, 0.0, 3.0);
    check("x * -y", 2.0, 3.0, -6.0);
    check("-x * y", 2.0, 3.0, -6.0);
}

#[test]
fn functions() {
    check("sqrt(x)", 16.0, 0.0, 4.0);
    check("exp(1)", 0.0, 0.0, std::f64::consts::E);
    check("log(exp(2))", 0.0, 0.0, 2.0);
    check("sin(pi/2)", 0.0, 0.0, 1.0);
    check("cos(pi)", 0.0, 0.0, -1.0);
    check("tan(pi/4)", 0.0, 0.0, 1.0);
    // atan2(y, x): first argument is the ordinate, as in C and numpy.
    check("atan2(1, 0)", 0.0, 0.0, PI / 2.0);
    check("atan2(y, x)", -1.0, 0.0, PI);
    check("abs(x)", -2.5, 0.0, 2.5);
    check("min(x, y)", 1.0, 2.0, 1.0);
    check("max(x, y)", 1.0, 2.0, 2.0);
    check("max(0, max(-x, x - 1))", 0.5, 0.0, 0.0);
    check("max(0, max(-x, x - 1))", 1.5, 0.0, 0.5);
}

#[test]
fn shared_case_expressions() {
    let r = (0.3f64 * 0.3 + 0.4 * 0.4).sqrt();
    check("0.012 + 0.08*sqrt(x^2 + y^2)", 0.3, 0.4, 0.012 + 0.08 * r);
    let a = "min(0.12, 0.008 + 0.15*sqrt(max(0, max(-x, x - 1))^2 + y^2))";
    check(a, 0.5, 0.1, 0.008 + 0.15 * 0.1);
    check(a, 2.5, 0.0, 0.12);
    check(a, -0.2, 0.0, 0.008 + 0.15 * 0.2);
}

#[test]
fn constant_folding_and_queries() {
    let e = Expr::parse("2*pi + sqrt(4)").unwrap();
    assert_eq!(e.constant_value(), Some(2.0 * PI + 2.0));
    assert!(!e.uses_xy());
    assert_eq!(e.source(), "2*pi + sqrt(4)");
    let e = Expr::parse("0*x").unwrap();
    // Not folded: 0*x is NaN at x = inf, and folding must never change a value.
    assert_eq!(e.constant_value(), None);
    assert!(e.uses_xy());
    assert_eq!(Expr::parse("-(1)").unwrap().constant_value(), Some(-1.0));
}

#[test]
fn ieee_results_not_panics() {
    assert!(ev("sqrt(x)", -1.0, 0.0).is_nan());
    assert_eq!(ev("1/x", 0.0, 0.0), f64::INFINITY);
    assert_eq!(ev("log(x)", 0.0, 0.0), f64::NEG_INFINITY);
    // NaN is not swallowed by min/max: an undefined size must stay visible.
    assert!(ev("min(sqrt(x), 1)", -1.0, 0.0).is_nan());
    assert!(ev("max(1, sqrt(x))", -1.0, 0.0).is_nan());
}

#[test]
fn eval_many_matches_eval() {
    let e = Expr::parse("sin(3*x) * cos(2*y) + x^2").unwrap();
    let n = 10_007;
    let xs: Vec<f64> = (0..n).map(|i| i as f64 * 1e-3).collect();
    let ys: Vec<f64> = (0..n).map(|i| 1.0 - i as f64 * 7e-4).collect();
    let mut out = vec![0.0; n];
    e.eval_many(&xs, &ys, &mut out);
    for i in 0..n {
        assert_eq!(out[i], e.eval(xs[i], ys[i]));
    }
    let c = Expr::parse("0.25").unwrap();
    c.eval_many(&xs, &ys, &mut out);
    assert!(out.iter().all(|&v| v == 0.25));
}

/// Same bits, or NaN on both sides: the payload of a NaN is not part of the contract (the
/// compiler may commute the operands of `+` or `*`, which picks which NaN survives).
fn same(a: f64, b: f64) -> bool {
    a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan())
}

/// The batch interpreter behind `eval_many` and `eval_row` against `eval`, bit for bit: every
/// instruction, integer and real powers, signed zeros through min/max, IEEE specials, and
/// lengths around the block size.
#[test]
fn batch_evaluation_matches_eval_bit_for_bit() {
    let sources = [
        "0.012 + 0.08*sqrt(x^2 + y^2)",
        "0.9*(0.012 + 0.08*sqrt(x^2 + y^2))",
        "min(0.12, 0.008 + 0.15*sqrt(max(0, max(-x, x - 1))^2 + y^2))",
        "x^3 - y^5 + x^-2 + y^0 + x^1 + (x*y)^7 + x^-7",
        "x^2.5 + abs(y)^0.3 + 2^x + x^y",
        "exp(x) + log(y) - sqrt(x - y)",
        "sin(3*x) * cos(2*y) + tan(x*y)",
        "atan2(y, x) + atan2(-x, y) + atan2(0, x)",
        "min(x, -x) + max(y, -y) + min(x, y) - max(x, y)",
        "min(0*x, -0*x)",
        "max(-0*y, 0*y)",
        "-x",
        "-(x*y) / (x - y)",
        "1/x + 1/y",
        "x",
        "y",
        "pi",
        "0.25",
        "0.01 + 0.04*abs(sin(3*x))*exp(-y) + 0.002*atan2(y, x+2)^2",
        "((((x+1)*(y+2)+3)*(x-4)+5)*(y-6)+7)/(x*x+y*y+1)",
    ];
    let specials = [
        0.0,
        -0.0,
        1.0,
        -1.0,
        0.5,
        -2.75,
        1e-310,
        -1e-310,
        1e300,
        -1e300,
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::NAN,
        std::f64::consts::PI,
    ];
    let mut xs = vec![];
    let mut ys = vec![];
    for &a in &specials {
        for &b in &specials {
            xs.push(a);
            ys.push(b);
        }
    }
    for k in 0..1000 {
        xs.push(-3.0 + k as f64 * 0.0071);
        ys.push(2.0 - k as f64 * 0.0043);
    }
    for src in sources {
        let e = Expr::parse(src).unwrap();
        for n in [0, 1, 63, 64, 65, 129, xs.len()] {
            let mut out = vec![f64::NAN; n];
            e.eval_many(&xs[..n], &ys[..n], &mut out);
            for k in 0..n {
                let want = e.eval(xs[k], ys[k]);
                assert!(
                    same(out[k], want),
                    "{src:?} at ({}, {}): eval_many {} ({:#x}), eval {want} ({:#x})",
                    xs[k],
                    ys[k],
                    out[k],
                    out[k].to_bits(),
                    want.to_bits()
                );
            }
        }
        for (origin, h, nx) in [
            ([-0.024, 0.37], 0.0123, 87),
            ([0.0, -0.0], 1.0, 1),
            ([-1e-3, 1e3], 1e-5, 64),
        ] {
            for (first, n) in [(0, 1), (0, 64), (5, 87), (100, 300), (3 * nx + 2, 129)] {
                let mut out = vec![f64::NAN; n];
                e.eval_lattice(origin, h, nx, first, &mut out);
                for (m, &v) in out.iter().enumerate() {
                    let (i, j) = ((first + m) % nx, (first + m) / nx);
                    let want = e.eval(origin[0] + i as f64 * h, origin[1] + j as f64 * h);
                    assert!(
                        same(v, want),
                        "{src:?} lattice node ({i}, {j}): {v} vs {want}"
                    );
                }
            }
        }
    }
}

#[test]
fn deep_but_legal_nesting_evaluates() {
    let depth = 60;
    let src = format!("{}x{}", "(1+".repeat(depth), ")".repeat(depth));
    check(&src, 0.5, 0.0, depth as f64 + 0.5);
    // Long flat chains are not nesting: any length is fine.
    let src = vec!["x"; 5000].join(" + ");
    check(&src, 1.0, 0.0, 5000.0);
    let src = vec!["x"; 5000].join(" - ");
    check(&src, 1.0, 0.0, -4998.0);
}
