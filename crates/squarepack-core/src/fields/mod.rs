//! The two input fields of the method on a background grid (paper §4.1): node spacing d(x) and
//! the direction cross v(x). Every field kind (number, expression, samples, Python callables,
//! files) is sampled once onto the grid here, so later steps only do bilinear lookups.

pub mod grid;

pub use grid::{Grid, GridValues};
