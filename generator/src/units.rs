//! Physical constants and how numbers are shown in messages.

/// Standard gravity (m/s²), the conversion factor of records in g.
pub const G: f64 = 9.80665;

/// Gravitational acceleration of the vehicle and bridge models (m/s²), the paper's value.
pub const GRAVITY: f64 = 9.81;

/// A number as a person reads it in a message: plain decimals for moderate magnitudes,
/// exponent notation otherwise (1e308, not 309 digits).
pub fn num(v: f64) -> String {
    if v == 0.0 || !v.is_finite() || (1e-4..1e15).contains(&v.abs()) {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}
