//! Everything outside the grammar is refused with a message naming the column and the cause;
//! nothing, however hostile, panics.

use proptest::prelude::*;
use squarepack_core::Error;
use squarepack_core::Expr;

#[track_caller]
fn refused(src: &str, col: usize, needles: &[&str]) {
    let msg = match Expr::parse(src) {
        Ok(e) => panic!("{src:?} should be refused, parsed as {e:?}"),
        Err(Error::Input(m)) => m,
        Err(e) => panic!("{src:?}: wrong error kind {e:?}"),
    };
    let at = format!("at column {col}:");
    assert!(msg.contains(&at), "{src:?}: {msg:?} should contain {at:?}");
    for n in needles {
        assert!(msg.contains(n), "{src:?}: {msg:?} should contain {n:?}");
    }
}

#[test]
fn empty() {
    refused("", 1, &["empty expression"]);
    refused("   ", 1, &["empty expression"]);
}

#[test]
fn unknown_function_lists_the_allowed_ones() {
    refused(
        "1 + foo(x)",
        5,
        &[
            "unknown function 'foo'",
            "allowed: sqrt exp log sin cos tan atan2 abs min max",
        ],
    );
    refused("__import__('os')", 1, &["unknown function '__import__'"]);
    refused("ln(x)", 1, &["unknown function 'ln'", "'log'"]);
    refused("Sqrt(x)", 1, &["unknown function 'Sqrt'", "lower case"]);
}

#[test]
fn unknown_names() {
    refused("2*e", 3, &["unknown name 'e'", "exp(1)", "allowed: x y pi"]);
    refused("z + 1", 1, &["unknown name 'z'"]);
    refused("a.b", 1, &["unknown name 'a'"]);
    refused("PI", 1, &["unknown name 'PI'", "lower case"]);
    refused("x(2)", 1, &["'x' is not a function"]);
    refused("sqrt + 1", 1, &["function 'sqrt' must be followed by '('"]);
}

#[test]
fn wrong_arity() {
    refused("atan2(y)", 1, &["'atan2' takes 2 arguments, got 1"]);
    refused("min(1, 2, 3)", 1, &["'min' takes 2 arguments, got 3"]);
    refused("sqrt(1, 2)", 1, &["'sqrt' takes 1 argument, got 2"]);
    refused("x + sin()", 5, &["'sin' takes 1 argument, got 0"]);
}

#[test]
fn trailing_garbage_and_bad_characters() {
    refused("x y", 3, &["expected an operator or the end", "found 'y'"]);
    refused("x;y", 2, &["unexpected character ';'"]);
    refused("\"abc\"", 1, &["unexpected character '\"'", "strings"]);
    refused("'abc'", 1, &["unexpected character"]);
    refused("x ** 2", 4, &["found '*'"]);
    refused("x)", 2, &["unmatched ')'"]);
    refused("x = 1", 3, &["unexpected character '='"]);
    refused("x @ 1", 3, &["unexpected character '@'"]);
    refused("x + é", 5, &["unexpected character 'é'"]);
    refused("x\0", 2, &["unexpected character '\\0' (U+0000)"]);
}

#[test]
fn incomplete_expressions() {
    refused("1 +", 4, &["found the end of the expression"]);
    refused("(x + 1", 7, &["expected ')' to close the '(' at column 1"]);
    refused("min(x, ", 8, &["found the end"]);
    refused(
        "max(x y)",
        7,
        &["expected ',' or ')' in the arguments of 'max'"],
    );
    refused("()", 2, &["found ')'"]);
    refused("x + ,", 5, &["found ','"]);
    refused("^2", 1, &["found '^'"]);
}

#[test]
fn malformed_numbers() {
    refused("1e", 1, &["malformed number '1e'"]);
    refused("1.2.3", 1, &["malformed number '1.2.3'"]);
    refused(".", 1, &["malformed number '.'"]);
    refused("2x", 1, &["malformed number '2x'", "2*x"]);
    refused("x + 1e999", 5, &["number '1e999' is too large"]);
}

#[test]
fn pathological_nesting_is_an_error_not_a_stack_overflow() {
    for src in [
        format!("{}x{}", "(".repeat(10_000), ")".repeat(10_000)),
        format!("{}x", "-".repeat(10_000)),
        format!("{}x", "+".repeat(10_000)),
        format!("{}x{}", "sqrt(".repeat(10_000), ")".repeat(10_000)),
        vec!["x"; 10_000].join("^"),
        "(".repeat(1_000_000),
    ] {
        let msg = Expr::parse(&src).unwrap_err().to_string();
        assert!(msg.contains("nested too deeply"), "{msg}");
    }
}

/// Random well-formed expressions, built from the grammar itself.
fn well_formed() -> impl Strategy<Value = String> {
    let leaf = prop_oneof![
        Just("x".to_string()),
        Just("y".to_string()),
        Just("pi".to_string()),
        (0.0f64..1e6).prop_map(|v| format!("{v}")),
        (0u32..100).prop_map(|v| v.to_string()),
        (1u32..9, -30i32..30).prop_map(|(m, e)| format!("{m}e{e}")),
    ];
    leaf.prop_recursive(8, 64, 3, |inner| {
        let bin = prop_oneof![Just("+"), Just("-"), Just("*"), Just("/"), Just("^")];
        let f1 = prop_oneof![
            Just("sqrt"),
            Just("exp"),
            Just("log"),
            Just("sin"),
            Just("cos"),
            Just("tan"),
            Just("abs")
        ];
        let f2 = prop_oneof![Just("atan2"), Just("min"), Just("max")];
        prop_oneof![
            (inner.clone(), bin, inner.clone()).prop_map(|(a, o, b)| format!("{a} {o} {b}")),
            inner.clone().prop_map(|a| format!("-{a}")),
            inner.clone().prop_map(|a| format!("+{a}")),
            inner.clone().prop_map(|a| format!("({a})")),
            (f1, inner.clone()).prop_map(|(f, a)| format!("{f}({a})")),
            (f2, inner.clone(), inner).prop_map(|(f, a, b)| format!("{f}({a}, {b})")),
        ]
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(512))]

    #[test]
    fn parse_never_panics_on_strings(s in "\\PC{0,60}") {
        let _ = Expr::parse(&s);
    }

    #[test]
    fn parse_never_panics_on_grammar_soup(
        s in "[-+*/^(),. 0-9xyepisqrtminax]{0,80}"
    ) {
        if let Ok(e) = Expr::parse(&s) {
            let _ = e.eval(0.3, -0.7);
        }
    }

    #[test]
    fn parse_never_panics_on_bytes(b in proptest::collection::vec(any::<u8>(), 0..80)) {
        let _ = Expr::parse(&String::from_utf8_lossy(&b));
    }

    #[test]
    fn batch_evaluation_matches_eval_on_random_expressions(
        s in well_formed(),
        pts in proptest::collection::vec((-10.0f64..10.0, -10.0f64..10.0), 1..150),
    ) {
        let e = Expr::parse(&s).map_err(|e| TestCaseError::fail(format!("{s:?}: {e}")))?;
        let (xs, ys): (Vec<f64>, Vec<f64>) = pts.into_iter().unzip();
        let mut out = vec![0.0; xs.len()];
        e.eval_many(&xs, &ys, &mut out);
        for k in 0..xs.len() {
            let v = e.eval(xs[k], ys[k]);
            // Identical bits; a NaN's payload may differ (operands of + and * commute).
            prop_assert!(
                v.to_bits() == out[k].to_bits() || (v.is_nan() && out[k].is_nan()),
                "{:?} at ({}, {}): eval {} vs eval_many {}", s, xs[k], ys[k], v, out[k]
            );
        }
    }

    #[test]
    fn well_formed_expressions_parse_and_evaluate(
        s in well_formed(),
        x in -10.0f64..10.0,
        y in -10.0f64..10.0,
    ) {
        let e = Expr::parse(&s).map_err(|e| TestCaseError::fail(format!("{s:?}: {e}")))?;
        let v = e.eval(x, y);
        let mut out = [0.0];
        e.eval_many(&[x], &[y], &mut out);
        // Folding must use the same arithmetic as evaluation: identical bits, NaN included.
        prop_assert!(v.to_bits() == out[0].to_bits() || (v.is_nan() && out[0].is_nan()));
        let mut sum = 0.0;
        for (xx, yy) in [(0.0, 0.0), (-1.0, 1e300), (f64::INFINITY, f64::NAN)] {
            sum += e.eval(xx, yy);
        }
        let _ = sum;
    }
}
