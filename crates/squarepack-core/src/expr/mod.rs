//! Expressions in x and y, as data: the small grammar of the case format (numbers, `x`, `y`,
//! `pi`, `+ - * / ^`, parentheses, `sqrt exp log sin cos tan atan2 abs min max`). Parsed once
//! into a flat postfix program, evaluated without allocation.
//!
//! The grammar, loosest binding first:
//!
//! ```text
//! expr    := term (('+' | '-') term)*
//! term    := unary (('*' | '/') unary)*
//! unary   := ('-' | '+') unary | power
//! power   := primary ('^' unary)?          right-associative, tighter than unary minus
//! primary := number | 'x' | 'y' | 'pi' | func '(' expr (',' expr)* ')' | '(' expr ')'
//! ```
//!
//! so `-x^2` is `-(x^2)`, `2^3^2` is `2^9` and `2^-1` is `0.5`.

mod parse;

use crate::error::Result;
use rayon::prelude::*;

/// One instruction of the postfix program. Operands are popped from the stack, the result
/// pushed; `Powi` keeps its integer exponent inline because `x^2` is by far the most common
/// power in size fields and `powi` is both faster and exact there.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Op {
    Const(f64),
    X,
    Y,
    Neg,
    Add,
    Sub,
    Mul,
    Div,
    Pow,
    Powi(i32),
    Sqrt,
    Exp,
    Log,
    Sin,
    Cos,
    Tan,
    Abs,
    Atan2,
    Min,
    Max,
}

impl Op {
    /// How many values the instruction pops.
    pub(crate) fn arity(self) -> usize {
        match self {
            Op::Const(_) | Op::X | Op::Y => 0,
            Op::Add | Op::Sub | Op::Mul | Op::Div | Op::Pow | Op::Atan2 | Op::Min | Op::Max => 2,
            _ => 1,
        }
    }

    #[inline(always)]
    fn apply1(self, a: f64) -> f64 {
        match self {
            Op::Neg => -a,
            // x^2 as one multiply (what powi(2) computes, without its out-of-line call: the
            // call was a tenth of graded_square's size-field sampling).
            Op::Powi(2) => a * a,
            Op::Powi(n) => a.powi(n),
            Op::Sqrt => a.sqrt(),
            Op::Exp => a.exp(),
            Op::Log => a.ln(),
            Op::Sin => a.sin(),
            Op::Cos => a.cos(),
            Op::Tan => a.tan(),
            Op::Abs => a.abs(),
            // Unreachable for a validated program; NaN rather than a panic keeps eval total.
            _ => f64::NAN,
        }
    }

    #[inline(always)]
    fn apply2(self, a: f64, b: f64) -> f64 {
        match self {
            Op::Add => a + b,
            Op::Sub => a - b,
            Op::Mul => a * b,
            Op::Div => a / b,
            Op::Pow => a.powf(b),
            Op::Atan2 => a.atan2(b),
            // f64::min/max would silently drop a NaN operand; a size field that is undefined
            // somewhere must stay visibly undefined so the fields module can report it.
            Op::Min => {
                if a.is_nan() || b.is_nan() {
                    f64::NAN
                } else {
                    a.min(b)
                }
            }
            Op::Max => {
                if a.is_nan() || b.is_nan() {
                    f64::NAN
                } else {
                    a.max(b)
                }
            }
            _ => f64::NAN,
        }
    }
}

/// Deepest stack a program may need. The parser's nesting limit keeps real programs far below
/// this; the bound exists so evaluation can use a fixed array instead of a heap stack.
pub(crate) const MAX_STACK: usize = 512;

/// A parsed expression in `x` and `y`.
#[derive(Clone, Debug, PartialEq)]
pub struct Expr {
    source: String,
    program: Vec<Op>,
    /// Largest number of values on the stack while running `program`.
    stack: usize,
}

impl Expr {
    /// Parse `text`; the error names the column (1-based, in characters) and what was found there.
    pub fn parse(text: &str) -> Result<Expr> {
        let (program, stack) = parse::compile(text)?;
        Ok(Expr {
            source: text.to_string(),
            program,
            stack,
        })
    }

    /// The text the expression was parsed from, as written.
    pub fn source(&self) -> &str {
        &self.source
    }

    /// The value at (x, y). Never panics; domain errors (`sqrt(-1)`, `log(0)`, `1/0`) give NaN
    /// or ±inf as in IEEE arithmetic, for the caller to judge.
    #[inline]
    pub fn eval(&self, x: f64, y: f64) -> f64 {
        if let [Op::Const(c)] = self.program[..] {
            return c;
        }
        // Monomorphised stack sizes: zeroing a 512-slot array per call would cost more than
        // evaluating a typical size field.
        if self.stack <= 8 {
            self.run::<8>(x, y)
        } else if self.stack <= 32 {
            self.run::<32>(x, y)
        } else {
            self.run::<MAX_STACK>(x, y)
        }
    }

    /// `out[i] = eval(xs[i], ys[i])`, in parallel: the fields module samples whole background
    /// grids at once.
    ///
    /// # Panics
    /// If the three slices differ in length (a caller bug, not an input error).
    pub fn eval_many(&self, xs: &[f64], ys: &[f64], out: &mut [f64]) {
        assert!(
            xs.len() == out.len() && ys.len() == out.len(),
            "eval_many: xs ({}), ys ({}) and out ({}) must have the same length",
            xs.len(),
            ys.len(),
            out.len()
        );
        if let Some(c) = self.constant_value() {
            out.fill(c);
            return;
        }
        // Chunks big enough that rayon's per-task overhead vanishes next to the evaluation.
        const CHUNK: usize = 4096;
        out.par_chunks_mut(CHUNK)
            .zip(xs.par_chunks(CHUNK))
            .zip(ys.par_chunks(CHUNK))
            .for_each(|((o, xs), ys)| {
                for ((o, &x), &y) in o.iter_mut().zip(xs).zip(ys) {
                    *o = self.eval(x, y);
                }
            });
    }

    /// The value if the expression does not depend on x or y (after constant folding), so
    /// callers can treat `{"expr": "0.05"}` like the number 0.05.
    pub fn constant_value(&self) -> Option<f64> {
        match self.program[..] {
            [Op::Const(c)] => Some(c),
            _ => None,
        }
    }

    /// Whether the value depends on x or y at all.
    pub fn uses_xy(&self) -> bool {
        self.program.iter().any(|op| matches!(op, Op::X | Op::Y))
    }

    #[inline(always)]
    fn run<const N: usize>(&self, x: f64, y: f64) -> f64 {
        let mut st = [0.0f64; N];
        let mut sp = 0usize;
        // The compiler checked that every instruction finds its operands and that the stack
        // never exceeds `self.stack` <= N, so the indexing below cannot go out of bounds.
        for &op in &self.program {
            match op {
                Op::Const(c) => {
                    st[sp] = c;
                    sp += 1;
                }
                Op::X => {
                    st[sp] = x;
                    sp += 1;
                }
                Op::Y => {
                    st[sp] = y;
                    sp += 1;
                }
                Op::Add => {
                    sp -= 1;
                    st[sp - 1] += st[sp];
                }
                Op::Sub => {
                    sp -= 1;
                    st[sp - 1] -= st[sp];
                }
                Op::Mul => {
                    sp -= 1;
                    st[sp - 1] *= st[sp];
                }
                Op::Div => {
                    sp -= 1;
                    st[sp - 1] /= st[sp];
                }
                Op::Pow | Op::Atan2 | Op::Min | Op::Max => {
                    sp -= 1;
                    st[sp - 1] = op.apply2(st[sp - 1], st[sp]);
                }
                _ => st[sp - 1] = op.apply1(st[sp - 1]),
            }
        }
        st[0]
    }
}

/// Evaluate one instruction on constants, for folding at compile time with exactly the
/// arithmetic `eval` uses.
pub(crate) fn fold(op: Op, args: &[f64]) -> f64 {
    match *args {
        [a] => op.apply1(a),
        [a, b] => op.apply2(a, b),
        _ => f64::NAN,
    }
}
