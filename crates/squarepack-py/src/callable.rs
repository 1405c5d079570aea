//! Size and direction fields that only Python can evaluate: the core picks the grids and
//! checks the values by the rules of its expressions; Python only answers "the values at the
//! nodes of this grid".

use crate::errors::{guarded, InputError};
use numpy::{PyReadonlyArrayDyn, PyUntypedArrayMethods};
use pyo3::prelude::*;
use squarepack_core::Case;
use squarepack_core::{angles_from_vectors, caller_grid, sample_by_caller};
use squarepack_core::{Domain, Grid, GridValues, SizeField};
use std::sync::Mutex;

/// The size grid of `case` with its values from `evaluate`.
pub(crate) fn size_grid(py: Python<'_>, case: &Case, evaluate: &Py<PyAny>) -> PyResult<GridValues> {
    let failure = Mutex::new(None);
    let values = |grid: &Grid| caller_values(evaluate, grid, 1, &failure);
    let result = py.detach(|| {
        guarded(|| {
            let domain = Domain::build(&case.domain)?;
            sample_by_caller(&domain, &values, "size callable")
        })
    });
    first_failure(failure, result)
}

/// The cross angles of `case` on the core's direction grid, from `evaluate`'s vectors.
pub(crate) fn direction_grid(
    py: Python<'_>,
    case: &Case,
    evaluate: &Py<PyAny>,
) -> PyResult<GridValues> {
    let failure = Mutex::new(None);
    let result = py.detach(|| {
        guarded(|| {
            let domain = Domain::build(&case.domain)?;
            // As `pipeline::prepare` builds the direction: on a grid for the smallest size.
            let d_min = SizeField::build(&domain, &case.size, 1.0)?.min();
            let grid = caller_grid(&domain, d_min);
            let flat = caller_values(evaluate, &grid, 2, &failure);
            let v = flat.chunks_exact(2).map(|c| [c[0], c[1]]).collect();
            angles_from_vectors(&domain, grid, v, "the callable's vector")
        })
    });
    first_failure(failure, result)
}

/// `evaluate(x0, y0, h, nx, ny)` as `per_node` numbers a node, row by row; on a Python error,
/// the error is kept in `failure` and the values are NaN (which the core refuses).
fn caller_values(
    evaluate: &Py<PyAny>,
    grid: &Grid,
    per_node: usize,
    failure: &Mutex<Option<PyErr>>,
) -> Vec<f64> {
    let args = (grid.origin[0], grid.origin[1], grid.h, grid.nx, grid.ny);
    let answer = Python::attach(|py| -> PyResult<Vec<f64>> {
        let out = evaluate.call1(py, args)?;
        let array: PyReadonlyArrayDyn<f64> = out.extract(py)?;
        let mut want = vec![grid.ny, grid.nx];
        if per_node > 1 {
            want.push(per_node);
        }
        if array.shape() != want.as_slice() {
            return Err(InputError::new_err(format!(
                "internal: the field evaluator returned shape {:?} for a grid of shape {want:?}",
                array.shape()
            )));
        }
        Ok(array.as_array().iter().copied().collect())
    });
    answer.unwrap_or_else(|e| {
        failure.lock().expect("not poisoned").get_or_insert(e);
        vec![f64::NAN; grid.len() * per_node]
    })
}

/// The Python error raised while the core sampled, if any, before the core's own verdict.
fn first_failure<T>(failure: Mutex<Option<PyErr>>, result: PyResult<T>) -> PyResult<T> {
    match failure.into_inner().expect("not poisoned") {
        Some(e) => Err(e),
        None => result,
    }
}
