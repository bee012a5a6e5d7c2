//! What every record a reader accepts must satisfy (the bounds of `generator::records`).

use generator::records::{Record, MAX_ABS_ACC_MPS2, MAX_DT_S, MAX_DURATION_S};

/// Asserts the bounds; `acc_factor` widens the acceleration bound (K-NET removes the mean
/// after the check, which can at most double a value).
pub fn check(r: &Record, acc_factor: f64) {
    assert!(r.dt > 0.0 && r.dt <= MAX_DT_S, "dt {}", r.dt);
    assert!(!r.acc.is_empty(), "an accepted record has samples");
    assert!(r.duration() <= MAX_DURATION_S, "duration {}", r.duration());
    for a in &r.acc {
        assert!(
            a.is_finite() && a.abs() <= acc_factor * MAX_ABS_ACC_MPS2,
            "acceleration {a}"
        );
    }
}
