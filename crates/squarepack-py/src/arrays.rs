//! Numpy arrays to and from the core's points and index lists.

use crate::errors::InputError;
use numpy::{PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray1};
use pyo3::prelude::*;

pub(crate) fn points_array<'py>(py: Python<'py>, pts: &[[f64; 2]]) -> Bound<'py, PyArray2<f64>> {
    let flat: Vec<f64> = pts.iter().flat_map(|p| *p).collect();
    PyArray1::from_vec(py, flat)
        .reshape([pts.len(), 2])
        .expect("shape matches length")
}

pub(crate) fn index_array<'py, const N: usize>(
    py: Python<'py>,
    cells: &[[u32; N]],
) -> Bound<'py, PyArray2<i64>> {
    let flat: Vec<i64> = cells.iter().flat_map(|c| c.map(|v| v as i64)).collect();
    PyArray1::from_vec(py, flat)
        .reshape([cells.len(), N])
        .expect("shape matches length")
}

pub(crate) fn to_points(x: &[f64], y: &[f64]) -> PyResult<Vec<[f64; 2]>> {
    if x.len() != y.len() {
        return Err(InputError::new_err(format!(
            "x and y differ in length ({} and {})",
            x.len(),
            y.len()
        )));
    }
    Ok(x.iter().zip(y).map(|(a, b)| [*a, *b]).collect())
}

/// `f` at every point (x[k], y[k]).
pub(crate) fn query<'py, T: numpy::Element>(
    py: Python<'py>,
    x: PyReadonlyArray1<f64>,
    y: PyReadonlyArray1<f64>,
    f: impl Fn([f64; 2]) -> T,
) -> PyResult<Bound<'py, PyArray1<T>>> {
    let pts = to_points(x.as_slice()?, y.as_slice()?)?;
    Ok(PyArray1::from_vec(py, pts.into_iter().map(f).collect()))
}
