//! Thin PyO3 binding over squarepack-core: cases in, numpy arrays out. No meshing logic lives
//! here; errors become `InputError` (a `ValueError`) or `MeshError`, and a panic in the core
//! becomes a `MeshError` instead of crossing into Python.

use numpy::{PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::exceptions::{PyKeyboardInterrupt, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use squarepack_core::Domain;
use squarepack_core::Progress;
use squarepack_core::WarmStart;
use squarepack_core::{grid_over, Grid, GridValues, MAX_GRID_NODES};
use squarepack_core::{Case, Error, Mesh, Params};
use squarepack_core::{DirectionSpec, SizeSpec};
use squarepack_core::{MeshResult, Prepared, Warm};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::atomic::{AtomicBool, Ordering};

pyo3::create_exception!(
    _core,
    InputError,
    PyValueError,
    "The input is wrong; the message names the place."
);
pyo3::create_exception!(
    _core,
    MeshError,
    PyRuntimeError,
    "No valid mesh could be made."
);

fn to_py(e: Error) -> PyErr {
    match e {
        Error::Input(m) => InputError::new_err(m),
        Error::Mesh(m) => MeshError::new_err(m),
        Error::Cancelled => PyKeyboardInterrupt::new_err("cancelled"),
    }
}

/// Run core code; a panic becomes a MeshError with its message.
fn guarded<T>(f: impl FnOnce() -> squarepack_core::Result<T>) -> PyResult<T> {
    match catch_unwind(AssertUnwindSafe(f)) {
        Ok(r) => r.map_err(to_py),
        Err(payload) => {
            let msg = payload
                .downcast_ref::<String>()
                .cloned()
                .or_else(|| payload.downcast_ref::<&str>().map(|s| s.to_string()))
                .unwrap_or_else(|| "unknown".into());
            Err(MeshError::new_err(format!(
                "internal error (please report it with the case): {msg}"
            )))
        }
    }
}

fn params_from(json: Option<&str>) -> PyResult<Params> {
    match json {
        None => Ok(Params::default()),
        Some(text) => {
            serde_json::from_str(text).map_err(|e| InputError::new_err(format!("parameters: {e}")))
        }
    }
}

fn points_array<'py>(py: Python<'py>, pts: &[[f64; 2]]) -> Bound<'py, PyArray2<f64>> {
    let flat: Vec<f64> = pts.iter().flat_map(|p| *p).collect();
    PyArray1::from_vec(py, flat)
        .reshape([pts.len(), 2])
        .expect("shape matches length")
}

fn index_array<'py, const N: usize>(
    py: Python<'py>,
    cells: &[[u32; N]],
) -> Bound<'py, PyArray2<i64>> {
    let flat: Vec<i64> = cells.iter().flat_map(|c| c.map(|v| v as i64)).collect();
    PyArray1::from_vec(py, flat)
        .reshape([cells.len(), N])
        .expect("shape matches length")
}

fn to_points(x: &[f64], y: &[f64]) -> PyResult<Vec<[f64; 2]>> {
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
fn query<'py, T: numpy::Element>(
    py: Python<'py>,
    x: PyReadonlyArray1<f64>,
    y: PyReadonlyArray1<f64>,
    f: impl Fn([f64; 2]) -> T,
) -> PyResult<Bound<'py, PyArray1<T>>> {
    let pts = to_points(x.as_slice()?, y.as_slice()?)?;
    Ok(PyArray1::from_vec(py, pts.into_iter().map(f).collect()))
}

/// A case as the core reads it.
#[pyclass(name = "CoreCase", module = "squarepack._core", frozen)]
#[derive(Clone)]
struct PyCase {
    inner: Case,
}

#[pymethods]
impl PyCase {
    /// Read a case from JSON text; `source` names it in error messages.
    #[staticmethod]
    fn from_json(text: &str, source: &str) -> PyResult<PyCase> {
        guarded(|| Case::from_json(text, source)).map(|inner| PyCase { inner })
    }
    #[getter]
    fn name(&self) -> String {
        self.inner.name.clone()
    }
    #[getter]
    fn description(&self) -> String {
        self.inner.description.clone()
    }
    #[getter]
    fn mesh(&self) -> &'static str {
        self.inner.mesh.name()
    }
    /// `(path, array)` of a size given by a file, for the Python layer to resolve.
    fn size_file(&self) -> Option<(String, String)> {
        match &self.inner.size {
            SizeSpec::File { path, array } => Some((path.clone(), array.clone())),
            _ => None,
        }
    }
    fn direction_file(&self) -> Option<(String, String)> {
        match &self.inner.direction {
            DirectionSpec::File { path, array } => Some((path.clone(), array.clone())),
            _ => None,
        }
    }
    /// A grid over the domain with spacing near `h`: (x0, y0, h, nx, ny), for sampling callables.
    fn field_grid(&self, h: f64) -> PyResult<(f64, f64, f64, usize, usize)> {
        if !(h.is_finite() && h > 0.0) {
            return Err(InputError::new_err(format!(
                "grid spacing must be > 0, got {h}"
            )));
        }
        let domain = guarded(|| Domain::build(&self.inner.domain))?;
        let g = grid_over(&domain, h, MAX_GRID_NODES);
        Ok((g.origin[0], g.origin[1], g.h, g.nx, g.ny))
    }
    /// This case with d given as values (ny, nx) on the grid (x0, y0, h).
    fn with_size_grid(
        &self,
        x0: f64,
        y0: f64,
        h: f64,
        values: PyReadonlyArray2<f64>,
    ) -> PyResult<PyCase> {
        let g = grid_values(x0, y0, h, values)?;
        let mut inner = self.inner.clone();
        inner.size = SizeSpec::Grid(g);
        Ok(PyCase { inner })
    }
    /// This case with the cross angle (radians) given on the grid (x0, y0, h).
    fn with_direction_grid(
        &self,
        x0: f64,
        y0: f64,
        h: f64,
        values: PyReadonlyArray2<f64>,
    ) -> PyResult<PyCase> {
        let g = grid_values(x0, y0, h, values)?;
        let mut inner = self.inner.clone();
        inner.direction = DirectionSpec::Grid(g);
        Ok(PyCase { inner })
    }
}

fn grid_values(x0: f64, y0: f64, h: f64, values: PyReadonlyArray2<f64>) -> PyResult<GridValues> {
    let view = values.as_array();
    let (ny, nx) = view.dim();
    if nx < 2 || ny < 2 || h.is_nan() || h <= 0.0 {
        return Err(InputError::new_err(
            "a field grid needs at least 2×2 nodes and a spacing > 0",
        ));
    }
    let values: Vec<f64> = view.iter().copied().collect();
    Ok(GridValues {
        grid: Grid {
            origin: [x0, y0],
            h,
            nx,
            ny,
        },
        values,
    })
}

/// The validated domain and fields of a case.
#[pyclass(name = "Prepared", module = "squarepack._core", frozen)]
struct PyPrepared {
    inner: Prepared,
}

#[pymethods]
impl PyPrepared {
    #[getter]
    fn estimated_elements(&self) -> f64 {
        self.inner.fields.size.estimated_elements()
    }
    #[getter]
    fn size_range(&self) -> (f64, f64) {
        (self.inner.fields.size.min(), self.inner.fields.size.max())
    }
    #[getter]
    fn area(&self) -> f64 {
        self.inner.domain.area()
    }
    #[getter]
    fn kind(&self) -> &'static str {
        self.inner.kind.name()
    }
    #[getter]
    fn bbox(&self) -> ([f64; 2], [f64; 2]) {
        self.inner.domain.bbox()
    }
    #[getter]
    fn loop_names(&self) -> Vec<String> {
        self.inner
            .domain
            .loops
            .iter()
            .map(|l| l.name.clone())
            .collect()
    }
    fn size_at<'py>(
        &self,
        py: Python<'py>,
        x: PyReadonlyArray1<f64>,
        y: PyReadonlyArray1<f64>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        query(py, x, y, |p| self.inner.fields.size_at(p))
    }
    /// Cross angle (radians, in (−π/4, π/4]) at the points.
    fn angle_at<'py>(
        &self,
        py: Python<'py>,
        x: PyReadonlyArray1<f64>,
        y: PyReadonlyArray1<f64>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        query(py, x, y, |p| self.inner.fields.angle_at(p))
    }
    fn contains<'py>(
        &self,
        py: Python<'py>,
        x: PyReadonlyArray1<f64>,
        y: PyReadonlyArray1<f64>,
    ) -> PyResult<Bound<'py, PyArray1<bool>>> {
        query(py, x, y, |p| self.inner.domain.contains(p))
    }
    /// Each loop as a closed polyline within `tolerance` of the true curves.
    fn polylines<'py>(&self, py: Python<'py>, tolerance: f64) -> Vec<Bound<'py, PyArray2<f64>>> {
        self.inner
            .domain
            .polylines(tolerance)
            .iter()
            .map(|p| points_array(py, p))
            .collect()
    }
    /// The quality report (JSON) of any mesh against this case.
    fn quality(
        &self,
        points: PyReadonlyArray2<f64>,
        quads: PyReadonlyArray2<i64>,
        triangles: PyReadonlyArray2<i64>,
    ) -> PyResult<String> {
        let mesh = mesh_from_arrays(points, quads, triangles)?;
        let report = guarded(|| {
            Ok(squarepack_core::quality_of(
                &mesh,
                &self.inner.domain,
                &self.inner.fields,
            ))
        })?;
        Ok(serde_json::to_string(&report).expect("report serialises"))
    }
}

fn mesh_from_arrays(
    points: PyReadonlyArray2<f64>,
    quads: PyReadonlyArray2<i64>,
    triangles: PyReadonlyArray2<i64>,
) -> PyResult<Mesh> {
    let p = points.as_array();
    if p.ncols() != 2 && p.ncols() != 3 {
        return Err(InputError::new_err("points must have 2 (or 3) columns"));
    }
    let n = p.nrows() as i64;
    let pts: Vec<[f64; 2]> = p.rows().into_iter().map(|r| [r[0], r[1]]).collect();
    fn cells<const N: usize>(
        a: PyReadonlyArray2<i64>,
        n: i64,
        what: &str,
    ) -> PyResult<Vec<[u32; N]>> {
        let a = a.as_array();
        if a.nrows() > 0 && a.ncols() != N {
            return Err(InputError::new_err(format!("{what} must have {N} columns")));
        }
        a.rows()
            .into_iter()
            .map(|r| {
                let mut c = [0u32; N];
                for k in 0..N {
                    if r[k] < 0 || r[k] >= n {
                        return Err(InputError::new_err(format!(
                            "{what}: node index {} out of range",
                            r[k]
                        )));
                    }
                    c[k] = r[k] as u32;
                }
                Ok(c)
            })
            .collect()
    }
    Ok(Mesh {
        quads: cells(quads, n, "quads")?,
        triangles: cells(triangles, n, "triangles")?,
        boundary: vec![None; pts.len()],
        points: pts,
    })
}

/// Reports to a Python callable (if any) and turns Ctrl-C or a `False` answer into a stop.
struct PyProgress {
    callback: Option<Py<PyAny>>,
    stop: AtomicBool,
}

impl PyProgress {
    fn call(&self, args: (&str, usize, usize, usize, f64)) {
        Python::attach(|py| {
            if py.check_signals().is_err() {
                self.stop.store(true, Ordering::Relaxed);
                return;
            }
            if let Some(cb) = &self.callback {
                match cb.call1(py, args) {
                    Ok(v) => {
                        if v.bind(py).is_instance_of::<pyo3::types::PyBool>()
                            && !v.extract::<bool>(py).unwrap_or(true)
                        {
                            self.stop.store(true, Ordering::Relaxed);
                        }
                    }
                    Err(e) => {
                        e.print(py);
                        self.stop.store(true, Ordering::Relaxed);
                    }
                }
            }
        })
    }
}

impl Progress for PyProgress {
    fn stage(&self, name: &str) {
        self.call((name, 0, 0, 0, 0.0));
    }
    fn packing(&self, iteration: usize, max_iterations: usize, cells: usize, residual: f64) {
        self.call(("packing", iteration, max_iterations, cells, residual));
    }
    fn cancelled(&self) -> bool {
        self.stop.load(Ordering::Relaxed)
    }
}

/// Validate a case and build its fields.
#[pyfunction]
#[pyo3(signature = (case, params=None))]
fn prepare(py: Python<'_>, case: &PyCase, params: Option<&str>) -> PyResult<PyPrepared> {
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
fn generate(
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

/// How often the waiting main thread looks for Ctrl-C while a run is on the pool.
const SIGNAL_POLL: std::time::Duration = std::time::Duration::from_millis(20);

/// Run `job` on one of rayon's worker threads, with the GIL released, while this thread (the
/// caller's, Python's main thread) turns Ctrl-C into `stop`: Python delivers signals to its main
/// thread only.
///
/// On a worker, every parallel step of the run starts on an awake pool; called from outside,
/// each of the hundreds of steps of a small run was handed over to the pool and waited for, and
/// the short stages ran as if on one thread: plate_hole warm remesh 12.5 → 9.2 ms, from scratch
/// 29.9 → 25.0 ms (per-stage medians of 41 runs, `generate_from` in Rust).
fn in_pool<T: Send>(
    py: Python<'_>,
    stop: &AtomicBool,
    job: impl FnOnce() -> PyResult<T> + Send,
) -> PyResult<T> {
    py.detach(|| {
        // The job is spawned onto the pool from a scope on this thread, which stays free to
        // poll (a thread of its own per call, as before, cost a thread start each run). A panic
        // is caught in the job: the scope would rethrow it here, across the binding.
        let (done, finished) = std::sync::mpsc::channel::<PyResult<T>>();
        rayon::in_place_scope(|scope| {
            scope.spawn(move |_| {
                let result = catch_unwind(AssertUnwindSafe(job)).unwrap_or_else(|_| {
                    Err(MeshError::new_err(
                        "internal error (please report it with the case): the meshing thread stopped",
                    ))
                });
                let _ = done.send(result);
            });
            loop {
                match finished.recv_timeout(SIGNAL_POLL) {
                    Ok(result) => return result,
                    Err(std::sync::mpsc::RecvTimeoutError::Timeout) => {
                        if Python::attach(|py| py.check_signals().is_err()) {
                            stop.store(true, Ordering::Relaxed);
                        }
                    }
                    Err(std::sync::mpsc::RecvTimeoutError::Disconnected) => {
                        return Err(MeshError::new_err(
                            "internal error (please report it with the case): the meshing thread stopped",
                        ))
                    }
                }
            }
        })
    })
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

/// Every stage of one run, as arrays.
#[pyclass(name = "MeshResult", module = "squarepack._core", frozen)]
struct PyResult_ {
    inner: MeshResult,
}

#[pymethods]
impl PyResult_ {
    #[getter]
    fn kind(&self) -> &'static str {
        self.inner.kind.name()
    }
    #[getter]
    fn points<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        points_array(py, &self.inner.mesh.points)
    }
    #[getter]
    fn quads<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<i64>> {
        index_array(py, &self.inner.mesh.quads)
    }
    #[getter]
    fn triangles<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<i64>> {
        index_array(py, &self.inner.mesh.triangles)
    }
    /// Loop index of each node (−1 inside).
    #[getter]
    fn node_loop<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<i64>> {
        PyArray1::from_vec(
            py,
            self.inner
                .mesh
                .boundary
                .iter()
                .map(|b| b.map_or(-1, |b| b.loop_id as i64))
                .collect(),
        )
    }
    /// Arc length along its loop of each boundary node (NaN inside).
    #[getter]
    fn node_arclength<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_vec(
            py,
            self.inner
                .mesh
                .boundary
                .iter()
                .map(|b| b.map_or(f64::NAN, |b| b.s))
                .collect(),
        )
    }
    #[getter]
    fn loop_names(&self) -> Vec<String> {
        self.inner
            .domain
            .loops
            .iter()
            .map(|l| l.name.clone())
            .collect()
    }
    #[getter]
    fn cell_centres<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        points_array(py, &self.inner.packing.points)
    }
    #[getter]
    fn cell_sides<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_vec(py, self.inner.packing.side.clone())
    }
    #[getter]
    fn cell_angles<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_vec(py, self.inner.packing.angle.clone())
    }
    #[getter]
    fn cell_is_boundary<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<bool>> {
        PyArray1::from_vec(
            py,
            self.inner
                .packing
                .boundary
                .iter()
                .map(|b| b.is_some())
                .collect(),
        )
    }
    /// Step 5: the triangles over the cell centres.
    #[getter]
    fn delaunay_triangles<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<i64>> {
        index_array(py, &self.inner.triangulation.triangles)
    }
    /// Step 6: quads and triangles over the cell centres.
    #[getter]
    fn quad_dominant<'py>(
        &self,
        py: Python<'py>,
    ) -> (Bound<'py, PyArray2<i64>>, Bound<'py, PyArray2<i64>>) {
        (
            index_array(py, &self.inner.quad_dominant.quads),
            index_array(py, &self.inner.quad_dominant.triangles),
        )
    }
    #[getter]
    fn report_json(&self) -> String {
        serde_json::to_string(&self.inner.report).expect("report serialises")
    }
    #[getter]
    fn packing_json(&self) -> String {
        serde_json::to_string(&self.inner.packing_stats).expect("stats serialise")
    }
    #[getter]
    fn timings(&self) -> Vec<(&'static str, f64)> {
        self.inner.timings.clone()
    }
    fn polylines<'py>(&self, py: Python<'py>, tolerance: f64) -> Vec<Bound<'py, PyArray2<f64>>> {
        self.inner
            .domain
            .polylines(tolerance)
            .iter()
            .map(|p| points_array(py, p))
            .collect()
    }
    fn size_at<'py>(
        &self,
        py: Python<'py>,
        x: PyReadonlyArray1<f64>,
        y: PyReadonlyArray1<f64>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        query(py, x, y, |p| self.inner.fields.size_at(p))
    }
    /// Cross angle (radians, in (−π/4, π/4]) at the points.
    fn angle_at<'py>(
        &self,
        py: Python<'py>,
        x: PyReadonlyArray1<f64>,
        y: PyReadonlyArray1<f64>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        query(py, x, y, |p| self.inner.fields.angle_at(p))
    }
}

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("InputError", m.py().get_type::<InputError>())?;
    m.add("MeshError", m.py().get_type::<MeshError>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_class::<PyCase>()?;
    m.add_class::<PyPrepared>()?;
    m.add_class::<PyResult_>()?;
    m.add_function(wrap_pyfunction!(prepare, m)?)?;
    m.add_function(wrap_pyfunction!(generate, m)?)?;
    Ok(())
}
