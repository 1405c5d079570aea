//! One exact curve piece, parametrised by t ∈ [0, 1], with an arc-length table so that
//! positions along it can be given by length.

use crate::mesh::Point;

/// The shape of one boundary piece.
#[derive(Clone, Debug, PartialEq)]
pub enum CurveShape {
    Line { a: Point, b: Point },
    /// Elliptical arc in centre form: point(φ) = c + R(rotation)·(rx cos φ, ry sin φ),
    /// φ = start + t·sweep (sweep signed).
    Arc { center: Point, radii: [f64; 2], rotation: f64, start: f64, sweep: f64 },
    Quadratic { p: [Point; 3] },
    Cubic { p: [Point; 4] },
}

/// A curve piece with its arc-length table.
#[derive(Clone, Debug)]
pub struct Curve {
    pub shape: CurveShape,
}

impl Curve {
    pub fn new(shape: CurveShape) -> Curve {
        Curve { shape }
    }
    /// Point at parameter t ∈ [0, 1].
    pub fn point(&self, t: f64) -> Point {
        let _ = t;
        todo!()
    }
    /// d point / dt.
    pub fn derivative(&self, t: f64) -> Point {
        let _ = t;
        todo!()
    }
    pub fn length(&self) -> f64 {
        todo!()
    }
    /// Arc length from t = 0 to t.
    pub fn length_at(&self, t: f64) -> f64 {
        let _ = t;
        todo!()
    }
    /// The parameter at arc length `s` from the start (clamped to [0, length]).
    pub fn param_at_length(&self, s: f64) -> f64 {
        let _ = s;
        todo!()
    }
    /// Nearest point of the curve to `p`: (t, distance).
    pub fn closest(&self, p: Point) -> (f64, f64) {
        let _ = p;
        todo!()
    }
    /// The same curve run backwards.
    pub fn reversed(&self) -> Curve {
        todo!()
    }
}
