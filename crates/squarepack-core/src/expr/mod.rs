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

mod anchor;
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
            // x^2 as one multiply (what powi(2) computes, without its out-of-line call).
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
    /// grids at once. Bit for bit what `eval` gives, point by point.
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
                self.eval_blocks(o, |start, xl, yl| {
                    let n = (xs.len() - start).min(LANES);
                    xl[..n].copy_from_slice(&xs[start..start + n]);
                    yl[..n].copy_from_slice(&ys[start..start + n]);
                });
            });
    }

    /// `out[m] = eval` at node `first + m` of the lattice with `nx` nodes a row and node (i, j)
    /// at `origin + (i·h, j·h)` (the layout and rounding of [`Grid::node`]), on the calling
    /// thread; bit for bit what `eval` gives. Whole rows or not: blocks run across row ends.
    ///
    /// [`Grid::node`]: crate::grid::Grid::node
    pub fn eval_lattice(&self, origin: [f64; 2], h: f64, nx: usize, first: usize, out: &mut [f64]) {
        if nx == 0 {
            return;
        }
        // One row's x values, computed once and copied: filling a block costs less than a
        // conversion and a multiply per lane.
        let row: Vec<f64> = (0..nx).map(|i| origin[0] + i as f64 * h).collect();
        let (mut i, mut j) = (first % nx, first / nx);
        self.eval_blocks(out, |_, xl, yl| {
            let mut l = 0;
            while l < LANES {
                let n = (nx - i).min(LANES - l);
                xl[l..l + n].copy_from_slice(&row[i..i + n]);
                yl[l..l + n].fill(origin[1] + j as f64 * h);
                l += n;
                i += n;
                if i == nx {
                    (i, j) = (0, j + 1);
                }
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

    /// Fill `out` block by block: `coords(start, xs, ys)` writes the coordinates of points
    /// `start..start + LANES` (lanes past the end of `out` may hold anything; their values are
    /// dropped).
    #[inline(always)]
    fn eval_blocks(&self, out: &mut [f64], mut coords: impl FnMut(usize, &mut Lanes, &mut Lanes)) {
        if let Some(c) = self.constant_value() {
            out.fill(c);
            return;
        }
        let (mut xs, mut ys) = ([0.0; LANES], [0.0; LANES]);
        let mut stack = vec![[0.0; LANES]; self.stack];
        for (b, o) in out.chunks_mut(LANES).enumerate() {
            coords(b * LANES, &mut xs, &mut ys);
            self.run_block(&mut stack, &xs, &ys);
            o.copy_from_slice(&stack[0][..o.len()]);
        }
    }

    /// `run` over a block of points: each instruction is decoded once and applied lane by
    /// lane with the very operation `run` applies (`apply1`/`apply2` for everything but the
    /// four arithmetic operators, which `run` also writes inline), so every lane gets `eval`'s
    /// bits; the result is left in `st[0]`.
    fn run_block(&self, st: &mut [Lanes], x: &Lanes, y: &Lanes) {
        let mut sp = 0usize;
        for &op in &self.program {
            match op {
                Op::Const(c) => {
                    st[sp] = [c; LANES];
                    sp += 1;
                }
                Op::X => {
                    st[sp] = *x;
                    sp += 1;
                }
                Op::Y => {
                    st[sp] = *y;
                    sp += 1;
                }
                Op::Add | Op::Sub | Op::Mul | Op::Div | Op::Pow | Op::Atan2 | Op::Min | Op::Max => {
                    sp -= 1;
                    let (lo, hi) = st.split_at_mut(sp);
                    let (a, b) = (&mut lo[sp - 1], &hi[0]);
                    match op {
                        Op::Add => lanes2(a, b, |a, b| a + b),
                        Op::Sub => lanes2(a, b, |a, b| a - b),
                        Op::Mul => lanes2(a, b, |a, b| a * b),
                        Op::Div => lanes2(a, b, |a, b| a / b),
                        Op::Pow => lanes2(a, b, |a, b| Op::Pow.apply2(a, b)),
                        Op::Atan2 => lanes2(a, b, |a, b| Op::Atan2.apply2(a, b)),
                        Op::Min => lanes2(a, b, |a, b| Op::Min.apply2(a, b)),
                        _ => lanes2(a, b, |a, b| Op::Max.apply2(a, b)),
                    }
                }
                _ => {
                    let a = &mut st[sp - 1];
                    match op {
                        Op::Neg => lanes1(a, |a| Op::Neg.apply1(a)),
                        Op::Powi(2) => lanes1(a, |a| Op::Powi(2).apply1(a)),
                        Op::Powi(n) => lanes1(a, |a| a.powi(n)),
                        Op::Sqrt => lanes1(a, |a| Op::Sqrt.apply1(a)),
                        Op::Exp => lanes1(a, |a| Op::Exp.apply1(a)),
                        Op::Log => lanes1(a, |a| Op::Log.apply1(a)),
                        Op::Sin => lanes1(a, |a| Op::Sin.apply1(a)),
                        Op::Cos => lanes1(a, |a| Op::Cos.apply1(a)),
                        Op::Tan => lanes1(a, |a| Op::Tan.apply1(a)),
                        Op::Abs => lanes1(a, |a| Op::Abs.apply1(a)),
                        _ => lanes1(a, |a| op.apply1(a)),
                    }
                }
            }
        }
    }
}

/// Points per block of the batch interpreter, so decoding an instruction is paid once per
/// block and the lane loops vectorise (the libm calls of `sin`, `exp`, ... stay per point);
/// fewer lanes pay the decoding more often, more gain nothing.
const LANES: usize = 64;
type Lanes = [f64; LANES];

#[inline(always)]
fn lanes1(a: &mut Lanes, f: impl Fn(f64) -> f64) {
    for v in a.iter_mut() {
        *v = f(*v);
    }
}

#[inline(always)]
fn lanes2(a: &mut Lanes, b: &Lanes, f: impl Fn(f64, f64) -> f64) {
    for (v, &w) in a.iter_mut().zip(b) {
        *v = f(*v, w);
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
