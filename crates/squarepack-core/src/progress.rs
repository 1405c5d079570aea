//! How a long run reports back (the CLI's progress bar, a Python hook) and learns to stop.
//! Polled between iterations only: the inner loops never call out.

/// Hooks a run calls between iterations: what stage it is in, how the packing goes, and whether to stop.
pub trait Progress: Sync {
    /// A pipeline step starts ("fields", "packing", "triangulate", ...).
    fn stage(&self, _name: &str) {}
    /// One report every few packing iterations: iteration, cells, mean movement / spacing.
    fn packing(&self, _iteration: usize, _max_iterations: usize, _cells: usize, _residual: f64) {}
    /// True asks the run to stop with `Error::Cancelled` at the next check.
    fn cancelled(&self) -> bool {
        false
    }
}

/// Reports nothing, never cancels.
pub struct Silent;
impl Progress for Silent {}
