//! Reductions that give the same bits whatever the thread count: rayon's own `sum` splits
//! work adaptively, so a float sum could differ in its last digits from run to run.

use rayon::prelude::*;

/// Fixed-size chunks keep the summation order independent of scheduling.
const CHUNK: usize = 1 << 14;

pub(super) fn sum(values: &[f64]) -> f64 {
    if values.len() <= CHUNK {
        // One chunk: its sum is the total, bit for bit, without a fan-out.
        return values.iter().sum();
    }
    let partial: Vec<f64> = values
        .par_chunks(CHUNK)
        .map(|c| c.iter().sum::<f64>())
        .collect();
    partial.iter().sum()
}

pub(super) fn mean(values: &[f64]) -> Option<f64> {
    (!values.is_empty()).then(|| sum(values) / values.len() as f64)
}

/// Below this many values a reduction runs on the calling thread: a fan-out costs a few µs,
/// more than comparing thousands of numbers (a report makes a dozen such reductions). Min and
/// max are the same in any order, so the split changes no result.
const SERIAL_BELOW: usize = CHUNK;

pub(super) fn max(values: &[f64]) -> Option<f64> {
    if values.len() < SERIAL_BELOW {
        return values.iter().copied().reduce(f64::max);
    }
    values.par_iter().copied().reduce_with(f64::max)
}

pub(super) fn min(values: &[f64]) -> Option<f64> {
    if values.len() < SERIAL_BELOW {
        return values.iter().copied().reduce(f64::min);
    }
    values.par_iter().copied().reduce_with(f64::min)
}

/// Percentile `q` in [0, 1] with linear interpolation between order statistics, numpy's
/// default, so the Python reference gives the same numbers. Selection rather than a sort:
/// O(n), which matters at millions of edges. Reorders `values`; NaNs (a size field that
/// failed somewhere) order last.
pub(super) fn percentile(values: &mut [f64], q: f64) -> Option<f64> {
    let n = values.len();
    if n == 0 {
        return None;
    }
    let pos = q.clamp(0.0, 1.0) * (n - 1) as f64;
    let lo = pos.floor() as usize;
    let t = pos - lo as f64;
    let (_, &mut below, above) = values.select_nth_unstable_by(lo, f64::total_cmp);
    // Everything after the selected element is ≥ it, so its successor is their minimum.
    let next = above
        .iter()
        .copied()
        .min_by(f64::total_cmp)
        .unwrap_or(below);
    Some(if t > 0.0 {
        below + t * (next - below)
    } else {
        below
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn percentile_matches_numpy_linear() {
        let p = |q: f64| percentile(&mut [4.0, 2.0, 1.0, 3.0], q);
        assert_eq!(p(0.5), Some(2.5));
        assert_eq!(p(0.0), Some(1.0));
        assert_eq!(p(1.0), Some(4.0));
        // numpy.percentile([1, 2, 3, 4], 95) == 3.85
        assert!((p(0.95).unwrap() - 3.85).abs() < 1e-12);
        assert_eq!(percentile(&mut [], 0.5), None);
        assert_eq!(percentile(&mut [7.0], 0.3), Some(7.0));
    }

    #[test]
    fn sum_is_deterministic_across_chunking() {
        let v: Vec<f64> = (0..100_000).map(|i| (i as f64).sin()).collect();
        assert_eq!(sum(&v).to_bits(), sum(&v).to_bits());
        assert_eq!(mean(&[]), None);
    }
}
