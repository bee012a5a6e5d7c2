//! Fixed-point SDOF oscillator: the exact piecewise-linear (Nigam-Jennings) recursion.
//!
//! For `x'' + 2 ξ ω x' + ω² x = -a(t)` with `a` linear between samples (step `Δt`), the state
//! `[x, x']` advances exactly by `[x, x']_{i+1} = A [x, x']_i + B [a_i, a_{i+1}]` (Nigam &
//! Jennings, BSSA 59(2), 1969; coefficients as in docs/PARAMETERS.md section 7). The recursion is
//! exact for any `Δt`: no sub-stepping.
//!
//! # Normalised fixed-point form
//!
//! The integer state is the pair `z = [x̃, ṽ] = [ω² x, ω x'] / q`, where `q` is the m/s² value of
//! one input LSB. Both components are in input LSB (pseudo-accelerations), so every coefficient is
//! of order one whatever the period:
//!
//! ```text
//! x̃' = A11 x̃ + (ω A12) ṽ + (ω² B11) a_i + (ω² B12) a_{i+1}
//! ṽ' = (A21/ω) x̃ + A22 ṽ + (ω B21) a_i + (ω B22) a_{i+1}
//! ```
//!
//! * Coefficients: `i32`, Q30 (LSB 2^-30 ≈ 9.3e-10), designed in f64 and rounded once. The design
//!   refuses (error [`Error::CoefficientRange`]) unless the four state coefficients have
//!   |c| <= 1 and the four input coefficients |c| < 2.
//! * Input: `i32` in input LSB, |a| <= [`INPUT_LIMIT`] = 2^26 (callers clamp).
//! * State: `i32` in input LSB. Each row sums four `i32 x i32` products in `i64`:
//!   |sum| <= 2·2^30·2^31 + 2·2^31·2^26 < 2^63, so the `i64` sums cannot overflow; the result is
//!   rounded to nearest (`+2^29 >> 30`) and narrowed to `i32`. No saturation is needed, and
//!   none is spent per step: for |a| <= 2^26 both state components are bounded by the
//!   ℓ1 norm of their impulse responses times the input peak, ≈ 2/(π ξ) ≈ 12.7 · 2^26 < 2^29.7
//!   for ξ = 5 % ([`state_bound`]; the fields are private, so only `step` writes them), far
//!   from 2^31. The worst-case input (the sign of the time-reversed impulse response) is tested.
//!   Damping below [`MIN_DAMPING`] is refused so the bound holds with margin (2/(π·0.03) = 21).
//! * Accuracy: coefficient rounding is the dominant error. The worst case in range (T = 2.5 s at
//!   1000 Hz, `ω Δt` = 2.5e-3) has `ω² B` ≈ 2e-6, rounded to 9.3e-10: a gain error below 5e-4.
//!   At the rates of the campaign records (50-256 Hz) it is below 1e-5. State rounding noise
//!   (±0.5 LSB a step, variance gain ≈ 1/(2 ξ ω Δt)) stays below 30 LSB rms.
//!   Tested: Sd within 0.1 % of the f64 recursion on all 44 FEMA P695 far-field components.
//! * Cost: 8 multiply-accumulates, 2 shifts, 2 clamps per step.

use crate::error::Error;

/// Fractional bits of the Q30 coefficients.
pub const COEF_FRAC_BITS: u32 = 30;
/// Largest |input| (in input LSB) the recursion accepts without risk of `i64` overflow: 2^26.
pub const INPUT_LIMIT: i32 = 1 << 26;
/// Lowest supported sample rate, Hz.
pub const MIN_RATE_HZ: f64 = 50.0;
/// Highest supported sample rate, Hz.
pub const MAX_RATE_HZ: f64 = 1000.0;
/// Lowest damping ratio accepted (keeps the state bound of the module docs below 2^31).
pub const MIN_DAMPING: f64 = 0.03;
/// Shortest period an oscillator may be designed for, s.
pub const MIN_PERIOD_S: f64 = 0.05;
/// Longest period an oscillator may be designed for, s.
pub const MAX_PERIOD_S: f64 = 10.0;

const Q30_ONE: f64 = (1u64 << COEF_FRAC_BITS) as f64;
const ROUND_HALF: i64 = 1 << (COEF_FRAC_BITS - 1);

/// Nigam-Jennings coefficients in f64, physical units (A dimensionless or s, 1/s; B in s² and s).
///
/// `[x, x']_{i+1} = [[a11, a12], [a21, a22]] [x, x']_i + [[b11, b12], [b21, b22]] [a_i, a_{i+1}]`
/// for `x'' + 2 ξ ω x' + ω² x = -a`, x in m, x' in m/s, a in m/s².
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ExactCoefficients {
    /// A11 = e (r s + c), dimensionless.
    pub a11: f64,
    /// A12 = e s / ω_d, s.
    pub a12: f64,
    /// A21 = -(ω / √(1-ξ²)) e s, 1/s.
    pub a21: f64,
    /// A22 = e (c - r s), dimensionless.
    pub a22: f64,
    /// B11, s².
    pub b11: f64,
    /// B12, s².
    pub b12: f64,
    /// B21, s.
    pub b21: f64,
    /// B22, s.
    pub b22: f64,
    /// Natural circular frequency ω = 2π/T, rad/s.
    pub omega: f64,
    /// Damping ratio ξ.
    pub damping: f64,
}

impl ExactCoefficients {
    /// Designs the recursion for period `period_s` (0.05..=10 s), damping ratio `damping`
    /// (0.03 <= ξ <= 0.5) and sample rate `rate_hz` (50..=1000 Hz).
    ///
    /// With ω_d = ω√(1-ξ²), e = exp(-ξωΔt), s = sin ω_dΔt, c = cos ω_dΔt, r = ξ/√(1-ξ²),
    /// t1 = (2ξ²-1)/(ω²Δt), t2 = 2ξ/(ω³Δt) (docs/PARAMETERS.md section 7).
    pub fn design(period_s: f64, damping: f64, rate_hz: f64) -> Result<Self, Error> {
        if !(MIN_PERIOD_S..=MAX_PERIOD_S).contains(&period_s) {
            return Err(Error::PeriodOutOfRange);
        }
        if !(MIN_DAMPING..=0.5).contains(&damping) {
            return Err(Error::DampingOutOfRange);
        }
        if !(MIN_RATE_HZ..=MAX_RATE_HZ).contains(&rate_hz) {
            return Err(Error::RateOutOfRange);
        }
        let dt = 1.0 / rate_hz;
        let xi = damping;
        let w = 2.0 * core::f64::consts::PI / period_s;
        let sq = libm::sqrt(1.0 - xi * xi);
        let wd = w * sq;
        let e = libm::exp(-xi * w * dt);
        let (s, c) = sin_cos(wd * dt);
        let r = xi / sq;
        let t1 = (2.0 * xi * xi - 1.0) / (w * w * dt);
        let t2 = 2.0 * xi / (w * w * w * dt);
        let inv_w2 = 1.0 / (w * w);
        Ok(Self {
            a11: e * (r * s + c),
            a12: e * s / wd,
            a21: -(w / sq) * e * s,
            a22: e * (c - r * s),
            b11: e * ((t1 + xi / w) * s / wd + (t2 + inv_w2) * c) - t2,
            b12: -e * (t1 * s / wd + t2 * c) - inv_w2 + t2,
            b21: e * ((t1 + xi / w) * (c - r * s) - (t2 + inv_w2) * (wd * s + xi * w * c))
                + inv_w2 / dt,
            b22: -e * (t1 * (c - r * s) - t2 * (wd * s + xi * w * c)) - inv_w2 / dt,
            omega: w,
            damping: xi,
        })
    }

    /// The eight coefficients of the normalised form (state `[ω² x, ω x']`), in the order
    /// `[A11, ω A12, A21/ω, A22, ω² B11, ω² B12, ω B21, ω B22]`, dimensionless.
    pub fn normalised(&self) -> [f64; 8] {
        let w = self.omega;
        [
            self.a11,
            self.a12 * w,
            self.a21 / w,
            self.a22,
            self.b11 * w * w,
            self.b12 * w * w,
            self.b21 * w,
            self.b22 * w,
        ]
    }
}

/// `(sin x, cos x)` for |x| <= 4 (here x = ω_d Δt <= 2.6 rad), f64, |error| < 1e-14.
///
/// Taylor series to x^17 at x/8 (truncation < 1e-25), then three double-angle steps
/// (`sin 2a = 2 sin a cos a`, `cos 2a = 1 - 2 sin² a`). Used instead of libm's `sin`/`cos`,
/// whose general argument reduction costs ≈ 5 KiB of flash on Cortex-M4; tested against them.
pub fn sin_cos(x: f64) -> (f64, f64) {
    let a = x * 0.125;
    let a2 = a * a;
    // sin a = a (1 - a²/3! (1 - a²/(4·5) (1 - ...)))
    let mut s = 1.0;
    let mut c = 1.0;
    let mut k = 17.0f64;
    while k > 1.5 {
        s = 1.0 - a2 / (k * (k - 1.0)) * s;
        k -= 2.0;
    }
    let mut k = 16.0f64;
    while k > 1.5 {
        c = 1.0 - a2 / (k * (k - 1.0)) * c;
        k -= 2.0;
    }
    let mut s = s * a;
    for _ in 0..3 {
        let s2 = 2.0 * s * c;
        c = 1.0 - 2.0 * s * s;
        s = s2;
    }
    (s, c)
}

/// Quantised Q30 coefficients of the normalised recursion (see the module docs).
///
/// Immutable once designed; many [`OscillatorState`]s can share one set.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Coefficients {
    a11: i32,
    a12: i32,
    a21: i32,
    a22: i32,
    b11: i32,
    b12: i32,
    b21: i32,
    b22: i32,
}

fn q30(v: f64, limit: f64) -> Result<i32, Error> {
    if !v.is_finite() || libm::fabs(v) > limit {
        return Err(Error::CoefficientRange);
    }
    let q = libm::round(v * Q30_ONE);
    if q > i32::MAX as f64 || q < i32::MIN as f64 {
        return Err(Error::CoefficientRange);
    }
    Ok(q as i32)
}

impl Coefficients {
    /// Designs in f64 ([`ExactCoefficients::design`]) and quantises once to Q30.
    pub fn design(period_s: f64, damping: f64, rate_hz: f64) -> Result<Self, Error> {
        Self::quantise(&ExactCoefficients::design(period_s, damping, rate_hz)?)
    }

    /// Rounds the normalised coefficients of `exact` to Q30; refuses |state coefficient| > 1
    /// and |input coefficient| >= 2.
    pub fn quantise(exact: &ExactCoefficients) -> Result<Self, Error> {
        let [a11, a12, a21, a22, b11, b12, b21, b22] = exact.normalised();
        let input_limit = 2.0 - 1.0 / Q30_ONE;
        Ok(Self {
            a11: q30(a11, 1.0)?,
            a12: q30(a12, 1.0)?,
            a21: q30(a21, 1.0)?,
            a22: q30(a22, 1.0)?,
            b11: q30(b11, input_limit)?,
            b12: q30(b12, input_limit)?,
            b21: q30(b21, input_limit)?,
            b22: q30(b22, input_limit)?,
        })
    }

    /// The quantised coefficients as f64 values (Q30 / 2^30), same order as
    /// [`ExactCoefficients::normalised`].
    pub fn to_f64(&self) -> [f64; 8] {
        [
            self.a11, self.a12, self.a21, self.a22, self.b11, self.b12, self.b21, self.b22,
        ]
        .map(|c| f64::from(c) / Q30_ONE)
    }
}

/// Saturates an `i64` to the `i32` range.
#[inline(always)]
pub(crate) fn sat_i32(v: i64) -> i32 {
    if v > i64::from(i32::MAX) {
        i32::MAX
    } else if v < i64::from(i32::MIN) {
        i32::MIN
    } else {
        v as i32
    }
}

/// Rounds a Q30-scaled `i64` sum to nearest and saturates it to `i32` (used where no bound
/// proof applies, e.g. the bridge output).
#[inline(always)]
#[allow(dead_code)]
pub(crate) fn round_q30_sat(acc: i64) -> i32 {
    sat_i32(acc.wrapping_add(ROUND_HALF) >> COEF_FRAC_BITS)
}

/// Rounds a Q30-scaled `i64` sum to nearest and narrows it to `i32` (wrapping cast; the state
/// bound of the module docs keeps it in range).
#[inline(always)]
fn round_q30(acc: i64) -> i32 {
    (acc.wrapping_add(ROUND_HALF) >> COEF_FRAC_BITS) as i32
}

/// Bound on |x̃| and |ṽ| (input LSB) for inputs |a| <= `input_peak`: the ℓ1 norm estimate
/// `2/(π ξ)` of the continuous impulse responses, plus one to cover the discrete (hat-input)
/// responses and rounding; tested to hold for the worst-case input.
pub fn state_bound(damping: f64, input_peak: f64) -> f64 {
    (2.0 / (core::f64::consts::PI * damping) + 1.0) * input_peak
}

#[inline(always)]
fn mul(c: i32, z: i32) -> i64 {
    i64::from(c).wrapping_mul(i64::from(z))
}

/// State of one fixed-point oscillator: `x̃ = ω² x / q` and `ṽ = ω x' / q`, both `i32` in input
/// LSB (q = m/s² per input LSB), |x̃|, |ṽ| < [`state_bound`] (< 2^29.7 for ξ = 5 %).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct OscillatorState {
    x: i32,
    v: i32,
}

impl OscillatorState {
    /// The zero (at-rest) state.
    pub const ZERO: Self = Self { x: 0, v: 0 };

    /// Pseudo-acceleration `x̃ = ω² x / q`, input LSB.
    pub fn x(&self) -> i32 {
        self.x
    }

    /// Scaled velocity `ṽ = ω x' / q`, input LSB.
    pub fn v(&self) -> i32 {
        self.v
    }

    /// Advances one sample with input `a0 = a_i`, `a1 = a_{i+1}` (input LSB, |a| <= 2^26) and
    /// returns the new pseudo-acceleration `x̃ = ω² x / q`.
    #[inline(always)]
    pub fn step(&mut self, c: &Coefficients, a0: i32, a1: i32) -> i32 {
        let x = mul(c.a11, self.x)
            .wrapping_add(mul(c.a12, self.v))
            .wrapping_add(mul(c.b11, a0))
            .wrapping_add(mul(c.b12, a1));
        let v = mul(c.a21, self.x)
            .wrapping_add(mul(c.a22, self.v))
            .wrapping_add(mul(c.b21, a0))
            .wrapping_add(mul(c.b22, a1));
        self.x = round_q30(x);
        self.v = round_q30(v);
        self.x
    }
}

/// The f64 reference of the same exact recursion, in physical units (m, m/s, m/s²).
///
/// Used by tests and by the host to check the fixed-point bank; not used on the device path
/// (feature `testing`).
#[cfg(any(test, feature = "testing"))]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReferenceSdof {
    /// The f64 coefficients.
    pub coefficients: ExactCoefficients,
    /// Relative displacement x, m.
    pub x: f64,
    /// Relative velocity x', m/s.
    pub v: f64,
    /// Previous input sample a_i, m/s².
    pub a_prev: f64,
}

#[cfg(any(test, feature = "testing"))]
impl ReferenceSdof {
    /// At rest, previous input zero (the record starts from rest).
    pub fn new(coefficients: ExactCoefficients) -> Self {
        Self {
            coefficients,
            x: 0.0,
            v: 0.0,
            a_prev: 0.0,
        }
    }

    /// Advances one sample to input `a` (m/s²) and returns the relative displacement x (m).
    pub fn step(&mut self, a: f64) -> f64 {
        let c = &self.coefficients;
        let x = c.a11 * self.x + c.a12 * self.v + c.b11 * self.a_prev + c.b12 * a;
        let v = c.a21 * self.x + c.a22 * self.v + c.b21 * self.a_prev + c.b22 * a;
        self.x = x;
        self.v = v;
        self.a_prev = a;
        x
    }

    /// Absolute acceleration of the mass, `-(2 ξ ω x' + ω² x)`, m/s².
    pub fn absolute_acceleration(&self) -> f64 {
        let c = &self.coefficients;
        -(2.0 * c.damping * c.omega * self.v + c.omega * c.omega * self.x)
    }

    /// Peak |x| (m) over the samples `acc` (m/s²), starting from rest: the spectral
    /// displacement Sd.
    pub fn peak_displacement(coefficients: ExactCoefficients, acc: &[f64]) -> f64 {
        let mut r = Self::new(coefficients);
        acc.iter()
            .fold(0.0, |m: f64, &a| m.max(libm::fabs(r.step(a))))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use core::f64::consts::PI;
    extern crate std;

    /// Closed form: steady-state harmonic response of `x'' + 2ξωx' + ω²x = -A sin(Ωt)`
    /// has amplitude A / sqrt((ω²-Ω²)² + (2ξωΩ)²). The recursion is exact for piecewise-linear
    /// input, so with 1000 samples a cycle the interpolation error of a sine is ~1e-6.
    #[test]
    fn f64_recursion_matches_harmonic_closed_form() {
        for &(t, f_in) in &[(0.5, 1.0), (1.0, 1.0), (2.0, 0.7), (0.1, 3.0)] {
            let rate = 1000.0;
            let c = ExactCoefficients::design(t, 0.05, rate).unwrap();
            let w = c.omega;
            let om = 2.0 * PI * f_in;
            let amp = 1.0 / (((w * w - om * om).powi(2)) + (2.0 * 0.05 * w * om).powi(2)).sqrt();
            let mut r = ReferenceSdof::new(c);
            // 200 s, peaks over the last 50 s: the start transient has decayed by e^{-ξω·150 s}.
            let n = (rate * 200.0) as usize;
            let mut peak: f64 = 0.0;
            for i in 1..=n {
                let x = r.step((om * i as f64 / rate).sin());
                if i > 3 * n / 4 {
                    peak = peak.max(x.abs());
                }
            }
            assert!(
                (peak / amp - 1.0).abs() < 1e-4,
                "T={t} peak {peak} closed {amp}"
            );
        }
    }

    /// Closed form: free vibration from x0 with zero input, x(t) = x0 e^{-ξωt}(cos ω_d t +
    /// r sin ω_d t).
    #[test]
    fn f64_recursion_matches_free_vibration() {
        let c = ExactCoefficients::design(0.8, 0.05, 200.0).unwrap();
        let mut r = ReferenceSdof::new(c);
        r.x = 0.01; // free vibration from 1 cm
        let wd = c.omega * (1.0f64 - 0.0025).sqrt();
        for i in 1..=400 {
            let t = i as f64 / 200.0;
            let x = r.step(0.0);
            let exact = 0.01
                * (-0.05 * c.omega * t).exp()
                * ((wd * t).cos() + 0.05 / (1.0f64 - 0.0025).sqrt() * (wd * t).sin());
            assert!((x - exact).abs() < 1e-12, "step {i}: {x} vs {exact}");
        }
    }

    #[test]
    fn design_covers_the_whole_range_in_q30() {
        for &rate in &[50.0, 100.0, 200.0, 256.0, 1000.0] {
            for &t in &[0.05, 0.1, 0.2, 1.0, 2.5, 10.0] {
                for &xi in &[0.03, 0.05, 0.2] {
                    assert!(
                        Coefficients::design(t, xi, rate).is_ok(),
                        "T={t} xi={xi} rate={rate}"
                    );
                }
            }
        }
        assert_eq!(
            Coefficients::design(0.01, 0.05, 100.0),
            Err(Error::PeriodOutOfRange)
        );
        assert_eq!(
            Coefficients::design(1.0, 0.0, 100.0),
            Err(Error::DampingOutOfRange)
        );
        assert_eq!(
            Coefficients::design(1.0, 0.05, 2000.0),
            Err(Error::RateOutOfRange)
        );
        assert_eq!(
            Coefficients::design(f64::NAN, 0.05, 100.0),
            Err(Error::PeriodOutOfRange)
        );
    }

    #[test]
    fn sin_cos_matches_libm() {
        for i in 0..=4000 {
            let x = -4.0 + 8.0 * f64::from(i) / 4000.0;
            let (s, c) = sin_cos(x);
            assert!((s - x.sin()).abs() < 1e-14, "sin {x}: {s} vs {}", x.sin());
            assert!((c - x.cos()).abs() < 1e-14, "cos {x}: {c} vs {}", x.cos());
        }
    }

    #[test]
    fn quantisation_error_is_below_half_an_lsb() {
        let e = ExactCoefficients::design(1.0, 0.05, 100.0).unwrap();
        let q = Coefficients::quantise(&e).unwrap().to_f64();
        for (a, b) in e.normalised().iter().zip(q.iter()) {
            assert!((a - b).abs() <= 0.5 / Q30_ONE + 1e-18);
        }
    }

    /// Fixed point vs f64 on a 2 Hz sine at 100 Hz into a T = 0.5 s oscillator (resonance).
    #[test]
    fn fixed_point_tracks_f64_on_resonant_sine() {
        let (t, rate, lsb) = (0.5, 100.0, 1e-5);
        let e = ExactCoefficients::design(t, 0.05, rate).unwrap();
        let c = Coefficients::quantise(&e).unwrap();
        let mut s = OscillatorState::ZERO;
        let mut r = ReferenceSdof::new(e);
        let mut prev = 0;
        let (mut mf, mut mr) = (0u32, 0.0f64);
        for i in 1..3000 {
            let a = (1_000_000.0 * (2.0 * PI * 2.0 * i as f64 / rate).sin()).round() as i32;
            let x = s.step(&c, prev, a);
            prev = a;
            mf = mf.max(x.unsigned_abs());
            mr = mr.max(r.step(f64::from(a) * lsb).abs());
        }
        let sd_fixed = f64::from(mf) * lsb / (e.omega * e.omega);
        assert!((sd_fixed / mr - 1.0).abs() < 1e-4, "{sd_fixed} vs {mr}");
    }

    /// Worst case for the state bound: the input that maximises |x̃| (resp. |ṽ|) at the last
    /// step is ±2^26 with the sign of the time-reversed impulse response. The fixed-point state
    /// must match the f64 run (no wrap) and stay below `state_bound`.
    #[test]
    fn worst_case_input_stays_in_range() {
        for &(t, xi, rate) in &[(0.1, 0.05, 50.0), (1.0, 0.05, 100.0), (2.5, 0.03, 200.0)] {
            let e = ExactCoefficients::design(t, xi, rate).unwrap();
            let c = Coefficients::quantise(&e).unwrap();
            for comp in 0..2 {
                // impulse response of the normalised component to a unit input at one sample
                let m = (rate * 40.0 * t) as usize;
                let mut r = ReferenceSdof::new(e);
                let mut h = std::vec::Vec::with_capacity(m);
                for k in 0..m {
                    r.step(if k == 0 { 1.0 } else { 0.0 });
                    h.push(if comp == 0 {
                        r.x * e.omega * e.omega
                    } else {
                        r.v * e.omega
                    });
                }
                let l1: f64 = h.iter().map(|v| v.abs()).sum();
                assert!(
                    l1 < state_bound(xi, 1.0),
                    "discrete l1 {l1} above the bound"
                );
                let mut s = OscillatorState::ZERO;
                let mut r = ReferenceSdof::new(e);
                let mut prev = 0;
                for k in 0..m {
                    let a = if h[m - 1 - k] >= 0.0 {
                        INPUT_LIMIT
                    } else {
                        -INPUT_LIMIT
                    };
                    s.step(&c, prev, a);
                    prev = a;
                    r.step(f64::from(a));
                }
                let (fx, rx) = if comp == 0 {
                    (f64::from(s.x()), r.x * e.omega * e.omega)
                } else {
                    (f64::from(s.v()), r.v * e.omega)
                };
                assert!(fx.abs() > 0.5 * state_bound(xi, f64::from(INPUT_LIMIT)));
                assert!(fx.abs() < state_bound(xi, f64::from(INPUT_LIMIT)));
                assert!(
                    (fx / rx - 1.0).abs() < 1e-4,
                    "T={t} comp {comp}: {fx} vs {rx}"
                );
            }
        }
    }
}
