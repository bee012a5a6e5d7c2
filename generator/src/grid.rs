//! Lookup on uniform grids, shared by the sampled profiles, the deck motion and the track
//! irregularity.

/// `f as usize` (truncation; negative and NaN give 0) through `i64`, cheaper than the
/// saturating `u64` conversion and the same below `2^63` (larger values saturate and fail the
/// callers' range checks either way).
#[inline(always)]
pub fn index_of(f: f64) -> usize {
    (f as i64).max(0) as usize
}
