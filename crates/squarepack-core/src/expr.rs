//! Expressions in x and y, as data: the small grammar of the case format (numbers, `x`, `y`,
//! `pi`, `+ - * / ^`, parentheses, `sqrt exp log sin cos tan atan2 abs min max`). Parsed once
//! into a flat program, evaluated without allocation.

use crate::error::{Error, Result};

#[derive(Clone, Debug, PartialEq)]
pub struct Expr {
    source: String,
}

impl Expr {
    /// Parse `text`; the error names the position and what was found there.
    pub fn parse(text: &str) -> Result<Expr> {
        let _ = text;
        Err(Error::input("expressions not written yet"))
    }
    pub fn source(&self) -> &str {
        &self.source
    }
    pub fn eval(&self, x: f64, y: f64) -> f64 {
        let _ = (x, y);
        f64::NAN
    }
}
