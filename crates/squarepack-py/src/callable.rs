//! Size and direction fields that only Python can evaluate: the core picks the grids and
//! checks the values by the rules of its expressions; Python only answers "the values at the
//! nodes of this grid".
//!
//! The grids are picked on the domain in its local frame (issue 20), so that a part far from
//! the origin is sampled as at the origin, and the callable is asked at their nodes in the
//! caller's coordinates. The answer is kept as a grid of the caller's (`SizeSpec::Grid`,
//! `DirectionSpec::Grid`: axis-aligned, in the caller's coordinates and units), which the
//! pipeline then samples in its own frame like any grid the caller gives. An axis-aligned grid
//! of the caller's is a grid of the local frame only if the frame is not turned, so the local
//! frame here is the domain's with φ = 0: the same centre c and scale k, which are what
//! keep far and tiny parts in double precision; T(p) = c + k·p maps local nodes onto the
//! caller's grid, sizes are divided by k and angles stay on the caller's axes.

use crate::errors::{guarded, InputError};
use numpy::{PyReadonlyArrayDyn, PyUntypedArrayMethods};
use pyo3::prelude::*;
use squarepack_core::{angles_from_vectors, caller_grid, principal, sample_by_caller};
use squarepack_core::{Case, Result};
use squarepack_core::{Domain, Frame, Grid, GridValues, SizeField};
use std::sync::Mutex;

/// The size grid of `case` with its values from `evaluate`.
pub(crate) fn size_grid(py: Python<'_>, case: &Case, evaluate: &Py<PyAny>) -> PyResult<GridValues> {
    // As `SizeField::build_in_frame` treats an expression's values: what is not a size is
    // refused as it came, in the caller's numbers.
    let local_size = |frame: &Frame, v: &[f64]| {
        if v[0].is_finite() && v[0] > 0.0 {
            frame.size_to_local(v[0])
        } else {
            v[0]
        }
    };
    let (grid, values) = sampled_by_size(py, case, evaluate, 1, "size callable", &local_size)?;
    Ok(GridValues { grid, values })
}

/// The metric components (xx, yy, xy) of `case` from `evaluate`, on the grid the core picks
/// for the geometric mean of their two spacings (as `fields::metric` sizes its grid), as they
/// came.
pub(crate) fn metric_grid(
    py: Python<'_>,
    case: &Case,
    evaluate: &Py<PyAny>,
) -> PyResult<[GridValues; 3]> {
    // Where the tensor is not positive definite, a spacing that cannot pick the grid: the
    // tensors go to the core as they came, and `fields::metric` refuses the first one inside
    // the domain that fails, naming the point and the tensor, as for an expression.
    let local_size = |frame: &Frame, m: &[f64]| {
        let (h1, h2, _) = principal([m[0], m[1], m[2]]);
        let mean = (h1 * h2).sqrt();
        if mean.is_finite() {
            frame.length_to_local(mean)
        } else {
            f64::MAX
        }
    };
    let what = "metric callable (its mean spacing)";
    let (grid, flat) = sampled_by_size(py, case, evaluate, 3, what, &local_size)?;
    Ok([0, 1, 2].map(|c| GridValues {
        grid,
        values: flat.iter().skip(c).step_by(3).copied().collect(),
    }))
}

/// `evaluate`'s `per_node` values a node on the grid the core picks for the size
/// `local_size(frame, values of a node)` (in the local frame), as they came, with that grid in
/// the caller's coordinates.
fn sampled_by_size(
    py: Python<'_>,
    case: &Case,
    evaluate: &Py<PyAny>,
    per_node: usize,
    what: &str,
    local_size: &(dyn Fn(&Frame, &[f64]) -> f64 + Sync),
) -> PyResult<(Grid, Vec<f64>)> {
    let failure = Mutex::new(None);
    // The caller's values on the last grid asked for (the one the field ends on), as they came.
    let last = Mutex::new(None);
    let result = py.detach(|| {
        guarded(|| {
            let domain = domain_on_caller_axes(case)?;
            let frame = domain.frame;
            let local_values = |grid: &Grid| {
                let values =
                    caller_values(evaluate, &caller_grid_of(&frame, grid), per_node, &failure);
                let local = values
                    .chunks_exact(per_node)
                    .map(|v| local_size(&frame, v))
                    .collect();
                *last.lock().expect("not poisoned") = Some((*grid, values));
                local
            };
            let sampled =
                sample_by_caller(&domain, &local_values, what).map_err(|e| frame.user_error(e))?;
            let (grid, values) = last
                .lock()
                .expect("not poisoned")
                .take()
                .expect("a sampled size field asked for a grid");
            debug_assert_eq!(grid, sampled.grid);
            Ok((caller_grid_of(&frame, &grid), values))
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
            let domain = domain_on_caller_axes(case)?;
            let frame = domain.frame;
            // As `pipeline::prepare` builds the direction: on a grid for the smallest size.
            let d_min = SizeField::build_in_frame(&domain, &case.size, 1.0)?.min();
            let grid = caller_grid(&domain, d_min);
            let flat = caller_values(evaluate, &caller_grid_of(&frame, &grid), 2, &failure);
            let v = flat
                .chunks_exact(2)
                .map(|c| frame.vector_to_local([c[0], c[1]]))
                .collect();
            let angles = angles_from_vectors(&domain, grid, v, "the callable's vector")
                .map_err(|e| frame.user_error(e))?;
            // On the caller's axes (φ = 0): the local angles are the caller's.
            Ok(GridValues {
                grid: caller_grid_of(&frame, &angles.grid),
                values: angles.values,
            })
        })
    });
    first_failure(failure, result)
}

/// The domain of `case` in its local frame turned back to the caller's axes (φ = 0; see the
/// module's comment), with the local frame's checks and messages.
fn domain_on_caller_axes(case: &Case) -> Result<Domain> {
    let frame = Frame {
        angle: 0.0,
        ..Frame::of_domain(&case.domain)?
    };
    Domain::build_in(&case.domain, frame)
}

/// A grid of the (unturned) local frame as the caller's grid: its nodes at T(p) = c + k·p.
fn caller_grid_of(frame: &Frame, grid: &Grid) -> Grid {
    Grid {
        origin: frame.to_user(grid.origin),
        h: frame.length_to_user(grid.h),
        ..*grid
    }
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
