//! Numbers to text for the ASCII mesh writers (`python/squarepack/_text.py`): Python formats
//! one number in about 0.3 µs (an integer) to 1.5 µs (a float's shortest repr), so a 10⁶-element
//! file took seconds; here (itoa, zmij) a number costs some nanoseconds. No mesh logic: rows in,
//! bytes out.

use numpy::{PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyBytes;
use rayon::prelude::*;

use crate::errors::InputError;

/// Rows one thread formats at a time: a few hundred kB of text.
const ROWS_PER_BLOCK: usize = 8192;

/// Each row as its integer columns, then its float columns, separated by `sep`, and a newline.
///
/// Floats are written as the shortest text that reads back as the same double (`0.1`, `1.0`,
/// `1e-7`; zmij, as Python's repr), so files are exact. `ints` or `floats` may have
/// no columns; both must have the same number of rows.
#[pyfunction]
pub(crate) fn format_rows<'py>(
    py: Python<'py>,
    ints: PyReadonlyArray2<'py, i64>,
    floats: PyReadonlyArray2<'py, f64>,
    sep: &str,
) -> PyResult<Bound<'py, PyBytes>> {
    let (rows, ni) = (ints.shape()[0], ints.shape()[1]);
    let nf = floats.shape()[1];
    if floats.shape()[0] != rows && ni > 0 && nf > 0 {
        return Err(InputError::new_err(format!(
            "format_rows: {} integer rows but {} float rows",
            rows,
            floats.shape()[0]
        )));
    }
    let rows = if ni == 0 { floats.shape()[0] } else { rows };
    let ints = ints.as_array();
    let floats = floats.as_array();
    // Blocks of rows formatted in parallel and joined in order: the same bytes as one pass.
    let block = |rows: std::ops::Range<usize>| {
        // About 8 bytes an integer and 20 a float, plus separators.
        let mut out: Vec<u8> = Vec::with_capacity(rows.len() * (ni * 9 + nf * 21 + 1));
        let mut int_text = itoa::Buffer::new();
        let mut float_text = zmij::Buffer::new();
        for r in rows {
            let mut first = true;
            for c in 0..ni {
                if !first {
                    out.extend_from_slice(sep.as_bytes());
                }
                first = false;
                out.extend_from_slice(int_text.format(ints[[r, c]]).as_bytes());
            }
            for c in 0..nf {
                if !first {
                    out.extend_from_slice(sep.as_bytes());
                }
                first = false;
                out.extend_from_slice(float_text.format(floats[[r, c]]).as_bytes());
            }
            out.push(b'\n');
        }
        out
    };
    let blocks: Vec<Vec<u8>> = (0..rows.div_ceil(ROWS_PER_BLOCK))
        .into_par_iter()
        .map(|b| block(b * ROWS_PER_BLOCK..((b + 1) * ROWS_PER_BLOCK).min(rows)))
        .collect();
    // Copied once, straight into the bytes object (a joined Vec first would be a second
    // copy of tens of MB).
    let len = blocks.iter().map(Vec::len).sum();
    PyBytes::new_with(py, len, |buffer: &mut [u8]| {
        let mut at = 0;
        for b in &blocks {
            buffer[at..at + b.len()].copy_from_slice(b);
            at += b.len();
        }
        Ok(())
    })
}
