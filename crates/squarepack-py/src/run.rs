//! `prepare` and `generate`: the pipeline runs, with their warm-start arguments checked.

use crate::arrays::points_array;
use crate::case::PyCase;
use crate::errors::{guarded, params_from, InputError};
use crate::prepared::PyPrepared;
use crate::progress::{in_pool, PyProgress};
use crate::result::PyResult_;
use numpy::{PyArray1, PyArray2, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::prelude::*;
use squarepack_core::Warm;
use squarepack_core::WarmStart;
use std::sync::atomic::AtomicBool;

/// Validate a case and build its fields.
#[pyfunction]
#[pyo3(signature = (case, params=None))]
pub(crate) fn prepare(py: Python<'_>, case: &PyCase, params: Option<&str>) -> PyResult<PyPrepared> {
    let params = params_from(params)?;
    let case = case.inner.clone();
    py.detach(|| guarded(|| squarepack_core::prepare(&case, &params)))
        .map(|inner| PyPrepared { inner })
}

/// Run the whole pipeline; `warm_start` (n, 2) are face cells of a previous packing,
/// `warm_sides` (n,) the spacing and `warm_angles` (n,) the cross angle each was packed at; or
/// `previous`, a whole previous result (its cells, and its fields where the case left them
/// unchanged).
#[pyfunction]
#[pyo3(signature = (case, params=None, progress=None, check=true, warm_start=None, warm_sides=None, previous=None, warm_angles=None))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn generate(
    py: Python<'_>,
    case: &PyCase,
    params: Option<&str>,
    progress: Option<Py<PyAny>>,
    check: bool,
    warm_start: Option<PyReadonlyArray2<f64>>,
    warm_sides: Option<PyReadonlyArray1<f64>>,
    previous: Option<Py<PyResult_>>,
    warm_angles: Option<PyReadonlyArray1<f64>>,
) -> PyResult<PyResult_> {
    if previous.is_some() && warm_start.is_some() {
        return Err(InputError::new_err(
            "give either previous (a result) or warm_start (cells), not both",
        ));
    }
    let params = params_from(params)?;
    let case = case.inner.clone();
    let warm = match warm_start {
        None => None,
        Some(a) => Some(warm_points(a)?),
    };
    let per_cell = |a: Option<PyReadonlyArray1<f64>>, what: &str, positive: bool| match (&warm, a) {
        (_, None) => Ok(None),
        (None, Some(_)) => Err(InputError::new_err(format!(
            "{what} given without warm_start"
        ))),
        (Some(cells), Some(a)) => warm_cell_values(a, cells.len(), what, positive).map(Some),
    };
    let sides = per_cell(warm_sides, "warm_sides", true)?;
    let angles = per_cell(warm_angles, "warm_angles", false)?;
    let warm = match (&previous, warm.as_deref()) {
        (Some(p), _) => Some(Warm::Result(&p.get().inner)),
        (None, Some(cells)) => Some(Warm::Cells(WarmStart {
            cells,
            sides: sides.as_deref(),
            angles: angles.as_deref(),
        })),
        (None, None) => None,
    };
    let hook = PyProgress {
        callback: progress,
        stop: AtomicBool::new(false),
    };
    let result = in_pool(py, &hook.stop, || {
        guarded(|| {
            if check {
                squarepack_core::generate_from(&case, &params, warm, &hook)
            } else {
                squarepack_core::generate_unchecked(&case, &params, warm, &hook)
            }
        })
    })?;
    Ok(PyResult_ { inner: result })
}

fn warm_cell_values(
    a: PyReadonlyArray1<f64>,
    n: usize,
    what: &str,
    positive: bool,
) -> PyResult<Vec<f64>> {
    let values: Vec<f64> = a.as_array().iter().copied().collect();
    if values.len() != n {
        return Err(InputError::new_err(format!(
            "{what} has {} values for {n} warm_start cells",
            values.len()
        )));
    }
    if values
        .iter()
        .any(|v| !v.is_finite() || (positive && *v <= 0.0))
    {
        let need = if positive { "finite and > 0" } else { "finite" };
        return Err(InputError::new_err(format!("{what} must be {need}")));
    }
    Ok(values)
}

fn warm_points(a: PyReadonlyArray2<f64>) -> PyResult<Vec<[f64; 2]>> {
    let a = a.as_array();
    if a.ncols() != 2 {
        return Err(InputError::new_err(format!(
            "warm_start must be an (n, 2) array, got {} columns",
            a.ncols()
        )));
    }
    let pts: Vec<[f64; 2]> = a.rows().into_iter().map(|r| [r[0], r[1]]).collect();
    if pts.iter().any(|p| !(p[0].is_finite() && p[1].is_finite())) {
        return Err(InputError::new_err("warm_start has non-finite coordinates"));
    }
    Ok(pts)
}

/// The face cells of a packing given as arrays (a packing file): `centres` (n, 2), `sides`,
/// `angles` and `is_boundary` (n,), boundary cells left out as the core leaves them out of a
/// previous result.
#[pyfunction]
#[allow(clippy::type_complexity)]
pub(crate) fn face_cells<'py>(
    py: Python<'py>,
    centres: PyReadonlyArray2<f64>,
    sides: PyReadonlyArray1<f64>,
    angles: PyReadonlyArray1<f64>,
    is_boundary: PyReadonlyArray1<bool>,
) -> PyResult<(
    Bound<'py, PyArray2<f64>>,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<f64>>,
)> {
    let points = warm_points(centres)?;
    let n = points.len();
    let column = |a: &PyReadonlyArray1<f64>, what: &str| -> PyResult<Vec<f64>> {
        let v: Vec<f64> = a.as_array().iter().copied().collect();
        if v.len() != n {
            return Err(InputError::new_err(format!(
                "{what} has {} values for {n} cells",
                v.len()
            )));
        }
        Ok(v)
    };
    let (sides, angles) = (column(&sides, "sides")?, column(&angles, "angles")?);
    let flags: Vec<bool> = is_boundary.as_array().iter().copied().collect();
    if flags.len() != n {
        return Err(InputError::new_err(format!(
            "is_boundary has {} values for {n} cells",
            flags.len()
        )));
    }
    let (cells, sides, angles) =
        squarepack_core::face_cells(&points, &sides, &angles, |i| flags[i]);
    Ok((
        points_array(py, &cells),
        PyArray1::from_vec(py, sides),
        PyArray1::from_vec(py, angles),
    ))
}
