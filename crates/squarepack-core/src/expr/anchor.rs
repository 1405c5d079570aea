//! An expression in coordinates relative to an anchor a (issue 20): the pipeline evaluates the
//! caller's fields at a + w, w the offset from the frame's anchor, and far from the origin the
//! sum a + w keeps only the bits the magnitude of a leaves (1e-9 of a unit part at 10⁷). A
//! field written about a point of the part, `x - c` with c near a, loses nothing if computed
//! as w + (a − c) wherever a − c is exact, and the same part with its numbers moved back to
//! the origin (c − t, a − t) then sees the very same values.

use super::{Expr, Op, MAX_STACK};

impl Expr {
    /// This expression in the offsets (x − a₀, y − a₁): `x - c`, `x + c`, `c + x` and `c - x`
    /// (and the same in y) take the anchor into their constant where that sum is exact, every
    /// other x becomes (x − a₀) + a₀. Mathematically the same function; None if the program
    /// would outgrow the evaluation stack.
    pub fn anchored(&self, a: [f64; 2]) -> Option<Expr> {
        let p = &self.program;
        let mut out = Vec::with_capacity(p.len() + 4);
        let axis = |op: Op| match op {
            Op::X => Some(0),
            Op::Y => Some(1),
            _ => None,
        };
        let mut i = 0;
        while i < p.len() {
            if let (Some(k), Some(&Op::Const(c)), Some(&sum)) =
                (axis(p[i]), p.get(i + 1), p.get(i + 2))
            {
                // v − c = w + (a − c);  v + c = w + (a + c).
                let folded = match sum {
                    Op::Sub => exact_sum(a[k], -c),
                    Op::Add => exact_sum(a[k], c),
                    _ => None,
                };
                if let Some(s) = folded {
                    out.extend([p[i], Op::Const(s), Op::Add]);
                    i += 3;
                    continue;
                }
            }
            if let (Op::Const(c), Some(k), Some(&sum)) =
                (p[i], p.get(i + 1).and_then(|&o| axis(o)), p.get(i + 2))
            {
                // c + v = w + (c + a);  c − v = (c − a) − w.
                let folded = match sum {
                    Op::Add => exact_sum(c, a[k]).map(|s| [p[i + 1], Op::Const(s), Op::Add]),
                    Op::Sub => exact_sum(c, -a[k]).map(|s| [Op::Const(s), p[i + 1], Op::Sub]),
                    _ => None,
                };
                if let Some(ops) = folded {
                    out.extend(ops);
                    i += 3;
                    continue;
                }
            }
            match axis(p[i]) {
                Some(k) if a[k] != 0.0 => out.extend([p[i], Op::Const(a[k]), Op::Add]),
                _ => out.push(p[i]),
            }
            i += 1;
        }
        let stack = stack_depth(&out);
        (stack <= MAX_STACK).then(|| Expr {
            source: self.source.clone(),
            program: out,
            stack,
        })
    }
}

/// u + v if it is exact in double precision (Knuth's two-sum leaves no error).
fn exact_sum(u: f64, v: f64) -> Option<f64> {
    let s = u + v;
    let vv = s - u;
    let error = (u - (s - vv)) + (v - vv);
    (s.is_finite() && error == 0.0).then_some(s)
}

/// The deepest stack `program` reaches.
fn stack_depth(program: &[Op]) -> usize {
    let (mut depth, mut deepest) = (0usize, 0usize);
    for op in program {
        depth = depth + 1 - op.arity();
        deepest = deepest.max(depth);
    }
    deepest
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_anchored_expression_is_the_same_function() {
        let a = [5e6 + 0.25, -3e6];
        for text in [
            "x - 5e6",
            "0.1 + (x - 5000000.3)^2 + (y + 3e6)^2",
            "2 - y",
            "x*y",
            "x",
        ] {
            let e = Expr::parse(text).unwrap();
            let z = e.anchored(a).unwrap();
            for w in [[0.0, 0.0], [0.125, -0.5], [-0.3, 0.7]] {
                let (x, y) = (a[0] + w[0], a[1] + w[1]);
                let (u, v) = (e.eval(x, y), z.eval(w[0], w[1]));
                assert!(
                    (u - v).abs() <= 1e-9 * u.abs().max(1.0),
                    "{text} at {w:?}: {u} {v}"
                );
            }
        }
    }

    #[test]
    fn a_difference_about_the_anchor_keeps_every_bit() {
        // At 10⁷ the sum a + w is rounded to 2⁻²⁹; x − c computed as w + (a − c) is not.
        let a = [1e7, 0.0];
        let z = Expr::parse("x - 9999999.5").unwrap().anchored(a).unwrap();
        let w = 1e-12;
        assert_eq!(z.eval(w, 0.0), 0.5 + w);
        // The same part at the origin: the same value, bit for bit.
        let back = Expr::parse("x - (-0.5)")
            .unwrap()
            .anchored([0.0, 0.0])
            .unwrap();
        assert_eq!(back.eval(w, 0.0), z.eval(w, 0.0));
    }
}
