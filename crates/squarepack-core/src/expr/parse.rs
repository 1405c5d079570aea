//! Text to postfix program: a hand-written lexer and recursive-descent parser that emits
//! instructions as it goes (no syntax tree, so no recursion after parsing and nothing deep to
//! drop), folding constant operands on the spot.

use super::{fold, Op, MAX_STACK};
use crate::error::{Error, Result};

/// Most nested signs, parentheses, function calls and exponents. Each level costs a few
/// parser frames; the limit keeps hostile input (10k `(`) from overflowing the thread stack
/// while being far beyond any real size field.
pub(crate) const MAX_DEPTH: usize = 100;

const FUNCTIONS: [(&str, usize, Op); 10] = [
    ("sqrt", 1, Op::Sqrt),
    ("exp", 1, Op::Exp),
    ("log", 1, Op::Log),
    ("sin", 1, Op::Sin),
    ("cos", 1, Op::Cos),
    ("tan", 1, Op::Tan),
    ("atan2", 2, Op::Atan2),
    ("abs", 1, Op::Abs),
    ("min", 2, Op::Min),
    ("max", 2, Op::Max),
];
const ALLOWED_FUNCTIONS: &str = "sqrt exp log sin cos tan atan2 abs min max";
const ALLOWED_NAMES: &str = "x y pi";

#[derive(Clone, Debug, PartialEq)]
enum Tok {
    Num(f64),
    Name(String),
    Plus,
    Minus,
    Star,
    Slash,
    Caret,
    LParen,
    RParen,
    Comma,
    End,
    /// Where lexing failed; everything after it is unread.
    Bad(Error),
}

#[derive(Clone, Debug)]
struct Token {
    tok: Tok,
    /// 1-based column of the first character.
    col: usize,
    /// The characters as written, for messages.
    text: String,
}

impl Token {
    fn found(&self) -> String {
        match self.tok {
            Tok::End => "the end of the expression".to_string(),
            _ => format!("'{}'", self.text),
        }
    }
}

fn err(col: usize, msg: impl std::fmt::Display) -> Error {
    Error::input(format!("expression error at column {col}: {msg}"))
}

fn is_name_start(c: char) -> bool {
    c.is_ascii_alphabetic() || c == '_'
}

fn is_name_char(c: char) -> bool {
    c.is_ascii_alphanumeric() || c == '_'
}

/// Tokenise `text`. A lexical error becomes a final `Bad` token instead of failing at once, so
/// that the parser reports problems left to right (`a.b` is about the unknown name `a`, not
/// the stray `.b` after it).
fn lex(text: &str) -> Vec<Token> {
    let chars: Vec<char> = text.chars().collect();
    let mut toks = Vec::new();
    let end_col = chars.len() + 1;
    let tok = match lex_into(&chars, &mut toks) {
        Ok(()) => Tok::End,
        Err(e) => Tok::Bad(e),
    };
    toks.push(Token {
        tok,
        col: end_col,
        text: String::new(),
    });
    toks
}

fn lex_into(chars: &[char], toks: &mut Vec<Token>) -> Result<()> {
    let mut i = 0;
    while i < chars.len() {
        let c = chars[i];
        let col = i + 1;
        if c.is_whitespace() {
            i += 1;
            continue;
        }
        let start = i;
        let tok = if c.is_ascii_digit() || c == '.' {
            i = lex_number(chars, i);
            // A number glued to letters, digits or another dot (`2x`, `1e`, `1.2.3`) is a typo,
            // not two tokens: reporting the whole run names what the user actually wrote.
            let mut end = i;
            while end < chars.len() && (is_name_char(chars[end]) || chars[end] == '.') {
                end += 1;
            }
            let word: String = chars[start..end].iter().collect();
            if end > i || !word.bytes().any(|b| b.is_ascii_digit()) {
                let glued_name = chars[i..end]
                    .first()
                    .is_some_and(|&c| is_name_start(c) && c != 'e' && c != 'E');
                let hint = if glued_name {
                    " (write '*' for a product, e.g. 2*x)"
                } else {
                    ""
                };
                return Err(err(col, format!("malformed number '{word}'{hint}")));
            }
            match word.parse::<f64>() {
                Ok(v) if v.is_finite() => Tok::Num(v),
                Ok(_) => return Err(err(col, format!("number '{word}' is too large"))),
                Err(_) => return Err(err(col, format!("malformed number '{word}'"))),
            }
        } else if is_name_start(c) {
            while i < chars.len() && is_name_char(chars[i]) {
                i += 1;
            }
            Tok::Name(chars[start..i].iter().collect())
        } else {
            i += 1;
            match c {
                '+' => Tok::Plus,
                '-' => Tok::Minus,
                '*' => Tok::Star,
                '/' => Tok::Slash,
                '^' => Tok::Caret,
                '(' => Tok::LParen,
                ')' => Tok::RParen,
                ',' => Tok::Comma,
                _ => {
                    let hint = if c == '"' || c == '\'' {
                        " (strings are not part of expressions)"
                    } else {
                        ""
                    };
                    return Err(err(
                        col,
                        format!("unexpected character {}{hint}", show_char(c)),
                    ));
                }
            }
        };
        toks.push(Token {
            tok,
            col,
            text: chars[start..i].iter().collect(),
        });
    }
    Ok(())
}

/// End of the longest number starting at `i`: digits, an optional fraction, an optional
/// exponent. An `e` not followed by digits is left for the caller to reject.
fn lex_number(chars: &[char], mut i: usize) -> usize {
    while i < chars.len() && chars[i].is_ascii_digit() {
        i += 1;
    }
    if i < chars.len() && chars[i] == '.' {
        i += 1;
        while i < chars.len() && chars[i].is_ascii_digit() {
            i += 1;
        }
    }
    if i < chars.len() && (chars[i] == 'e' || chars[i] == 'E') {
        let mut j = i + 1;
        if j < chars.len() && (chars[j] == '+' || chars[j] == '-') {
            j += 1;
        }
        if j < chars.len() && chars[j].is_ascii_digit() {
            while j < chars.len() && chars[j].is_ascii_digit() {
                j += 1;
            }
            i = j;
        }
    }
    i
}

struct Parser {
    toks: Vec<Token>,
    pos: usize,
    depth: usize,
    prog: Vec<Op>,
}

/// Parse `text` into a postfix program and the stack depth it needs.
pub(crate) fn compile(text: &str) -> Result<(Vec<Op>, usize)> {
    let toks = lex(text);
    if toks.len() == 1 && toks[0].tok == Tok::End {
        return Err(err(1, "empty expression"));
    }
    let mut p = Parser {
        toks,
        pos: 0,
        depth: 0,
        prog: Vec::new(),
    };
    p.expr()?;
    let t = p.peek();
    match t.tok {
        Tok::End => {}
        Tok::RParen => return Err(err(t.col, "unmatched ')'")),
        _ => {
            return Err(Parser::unexpected(t, |f| {
                format!("expected an operator or the end of the expression, found {f}")
            }))
        }
    }
    let stack = stack_need(&p.prog)
        .ok_or_else(|| err(1, "internal error: malformed program (please report)"))?;
    if stack > MAX_STACK {
        return Err(err(1, "expression too complex"));
    }
    Ok((p.prog, stack))
}

/// Simulate the stack: `None` unless every instruction finds its operands and exactly one value
/// is left. This is what lets evaluation index its fixed array without further checks.
fn stack_need(prog: &[Op]) -> Option<usize> {
    let (mut sp, mut max) = (0usize, 0usize);
    for op in prog {
        sp = sp.checked_sub(op.arity())? + 1;
        max = max.max(sp);
    }
    (sp == 1).then_some(max)
}

impl Parser {
    /// The error for meeting `t` where something else was expected: a lexical error at that
    /// spot explains more than "found X" would.
    fn unexpected(t: &Token, msg: impl FnOnce(String) -> String) -> Error {
        match &t.tok {
            Tok::Bad(e) => e.clone(),
            _ => err(t.col, msg(t.found())),
        }
    }

    fn peek(&self) -> &Token {
        // lex() always ends the list with End and the parser never steps past it.
        &self.toks[self.pos.min(self.toks.len() - 1)]
    }

    fn bump(&mut self) -> Token {
        let t = self.peek().clone();
        if self.pos < self.toks.len() - 1 {
            self.pos += 1;
        }
        t
    }

    /// Append `op`, folding it into a constant when all its operands are constants. In postfix
    /// the operands of the new instruction are the trailing sub-programs, so "the last k
    /// instructions are all `Const`" means exactly "every operand is a constant".
    fn emit(&mut self, op: Op) {
        let k = op.arity();
        let n = self.prog.len();
        if k > 0 && n >= k {
            let tail = &self.prog[n - k..];
            if tail.iter().all(|o| matches!(o, Op::Const(_))) {
                let mut args = [0.0; 2];
                for (a, o) in args.iter_mut().zip(tail) {
                    if let Op::Const(c) = o {
                        *a = *c;
                    }
                }
                let v = fold(op, &args[..k]);
                self.prog.truncate(n - k);
                self.prog.push(Op::Const(v));
                return;
            }
        }
        if op == Op::Pow {
            if let Some(&Op::Const(e)) = self.prog.last() {
                if e.fract() == 0.0 && e.abs() <= 64.0 {
                    self.prog.pop();
                    self.prog.push(Op::Powi(e as i32));
                    return;
                }
            }
        }
        self.prog.push(op);
    }

    fn expr(&mut self) -> Result<()> {
        self.term()?;
        loop {
            let op = match self.peek().tok {
                Tok::Plus => Op::Add,
                Tok::Minus => Op::Sub,
                _ => return Ok(()),
            };
            self.bump();
            self.term()?;
            self.emit(op);
        }
    }

    fn term(&mut self) -> Result<()> {
        self.unary()?;
        loop {
            let op = match self.peek().tok {
                Tok::Star => Op::Mul,
                Tok::Slash => Op::Div,
                _ => return Ok(()),
            };
            self.bump();
            self.unary()?;
            self.emit(op);
        }
    }

    /// Every path into a sub-expression passes here, so this is where nesting is counted.
    fn unary(&mut self) -> Result<()> {
        self.depth += 1;
        if self.depth > MAX_DEPTH {
            return Err(err(
                self.peek().col,
                format!(
                    "expression nested too deeply (more than {MAX_DEPTH} levels of \
                     parentheses, signs, powers or function calls)"
                ),
            ));
        }
        let r = match self.peek().tok {
            Tok::Minus => {
                self.bump();
                self.unary().map(|()| self.emit(Op::Neg))
            }
            Tok::Plus => {
                self.bump();
                self.unary()
            }
            _ => self.power(),
        };
        self.depth -= 1;
        r
    }

    fn power(&mut self) -> Result<()> {
        self.primary()?;
        if self.peek().tok == Tok::Caret {
            self.bump();
            // The exponent is a full unary: this gives 2^-1 and, through recursion, right
            // associativity (2^3^2 = 2^(3^2)).
            self.unary()?;
            self.emit(Op::Pow);
        }
        Ok(())
    }

    fn primary(&mut self) -> Result<()> {
        let t = self.bump();
        match &t.tok {
            Tok::Num(v) => self.emit(Op::Const(*v)),
            Tok::LParen => {
                self.expr()?;
                self.expect_close(&t, None)?;
            }
            Tok::Name(name) => self.name(&t, name)?,
            _ => {
                return Err(Self::unexpected(&t, |f| {
                    format!("expected a number, x, y, pi, a function or '(', found {f}")
                }))
            }
        }
        Ok(())
    }

    fn name(&mut self, t: &Token, name: &str) -> Result<()> {
        let called = self.peek().tok == Tok::LParen;
        let var = match name {
            "x" => Some(Op::X),
            "y" => Some(Op::Y),
            "pi" => Some(Op::Const(std::f64::consts::PI)),
            _ => None,
        };
        if let Some(op) = var {
            if called {
                return Err(err(t.col, format!("'{name}' is not a function")));
            }
            self.emit(op);
            return Ok(());
        }
        let Some(&(_, arity, op)) = FUNCTIONS.iter().find(|f| f.0 == name) else {
            return Err(unknown_name(t, name, called));
        };
        if !called {
            return Err(err(
                t.col,
                format!("function '{name}' must be followed by '(' and its arguments"),
            ));
        }
        let open = self.bump();
        let mut args = 0;
        if self.peek().tok != Tok::RParen {
            loop {
                self.expr()?;
                args += 1;
                if self.peek().tok != Tok::Comma {
                    break;
                }
                self.bump();
            }
        }
        self.expect_close(&open, Some(name))?;
        if args != arity {
            let plural = if arity == 1 { "argument" } else { "arguments" };
            return Err(err(
                t.col,
                format!("function '{name}' takes {arity} {plural}, got {args}"),
            ));
        }
        self.emit(op);
        Ok(())
    }

    fn expect_close(&mut self, open: &Token, func: Option<&str>) -> Result<()> {
        let t = self.bump();
        if t.tok == Tok::RParen {
            return Ok(());
        }
        Err(Self::unexpected(&t, |found| match func {
            Some(f) => format!(
                "expected ',' or ')' in the arguments of '{f}' (opened at column {}), \
                 found {found}",
                open.col
            ),
            None => format!(
                "expected ')' to close the '(' at column {}, found {found}",
                open.col
            ),
        }))
    }
}

fn unknown_name(t: &Token, name: &str, called: bool) -> Error {
    // A hint for the usual near-misses from other expression languages.
    let hint = match name {
        "e" | "E" => " (there is no constant e: write exp(1))",
        "ln" => " (the natural logarithm is 'log')",
        "pow" => " (write a^b for a power)",
        "atan" | "arctan" => " (use atan2(y, x))",
        _ if name.to_ascii_lowercase() != name => " (names are lower case)",
        _ => "",
    };
    if called {
        err(
            t.col,
            format!("unknown function '{name}'{hint}; allowed: {ALLOWED_FUNCTIONS}"),
        )
    } else {
        err(
            t.col,
            format!("unknown name '{name}'{hint}; allowed: {ALLOWED_NAMES} (and functions {ALLOWED_FUNCTIONS})"),
        )
    }
}

/// A character for a message: control and invisible characters as escapes, so an error about
/// a stray NUL or tab is readable.
fn show_char(c: char) -> String {
    if c.is_control() || c.is_whitespace() {
        format!("'{}' (U+{:04X})", c.escape_debug(), c as u32)
    } else {
        format!("'{c}'")
    }
}
