//! Bank of fixed-point oscillators -> running Sd, PSV, PSA per period, SI, ASI, peak input.
//!
//! # Definitions (docs/METHOD.md section 7.2, 5 % damping)
//!
//! `Sd_i = max_t |x_i(t)|`, `PSV_i = ω_i Sd_i`, `PSA_i = ω_i² Sd_i`,
//! `SI = ∫ PSV dT ≈ Σ w_i PSV_i` and `ASI = ∫ PSA dT ≈ Σ w_i PSA_i` over T = 0.10..2.50 s, with
//! trapezoid weights `w_i` on the bank's period grid. The grid has `N` periods spaced evenly in
//! `√T` ([`grid_period`]), denser at short periods where the 5 %-damped spectrum varies faster.
//!
//! # Fixed point
//!
//! Each oscillator keeps `m_i = max |x̃_i|`, `x̃ = ω² x / q` (u32, input LSB; q = m/s² per input
//! LSB), so `Sd_i = q m_i / ω_i²`, `PSV_i = q m_i / ω_i`, `PSA_i = q m_i` and
//!
//! ```text
//! SI  = q Σ (w_i/ω_i) m_i = q · s_si  · Σ k_i m_i,   k_i = round((w_i/ω_i) / s_si),  s_si  = max(w/ω) / 2^24  [s²]
//! ASI = q Σ  w_i      m_i = q · s_asi · Σ g_i m_i,   g_i = round(w_i / s_asi),        s_asi = max(w) / 2^24    [s]
//! ```
//!
//! `k_i, g_i <= 2^24` (u32), `m_i < 2^31`, `N <= 256`: the u64 sums stay below 2^63. When a
//! running max grows by `δ`, the sums grow by `k_i δ` and `g_i δ`: SI is updated incrementally,
//! exactly (integer arithmetic), and never decreases until [`SpectrumState::reset_peaks`]. The
//! weight rounding error is below 2^-24 relative (k_min/k_max ≈ 0.03 -> < 2e-6).
//!
//! # Accuracy (tested)
//!
//! * Sd of every oscillator, and SI, within 0.1 % of the f64 exact recursion on the same grid
//!   and sample rate ([`SI_FIXED_POINT_REL_BOUND`]).
//! * The default grid ([`DEFAULT_PERIODS`] = 33) against the 241-period reference SI
//!   (0.10..2.50 s, step 0.01 s): see [`GRID_REL_BOUND`].

use crate::axes::isqrt_ceil;
use crate::error::Error;
use crate::oscillator::{Coefficients, OscillatorState, INPUT_LIMIT};

/// Default number of periods of the bank.
pub const DEFAULT_PERIODS: usize = 33;
/// Shortest period of the SI band, s.
pub const T_MIN_S: f64 = 0.10;
/// Longest period of the SI band, s.
pub const T_MAX_S: f64 = 2.50;
/// Damping ratio of the SI oscillators.
pub const SI_DAMPING: f64 = 0.05;
/// Bound on |SI_fixed / SI_f64 - 1| (and on each Sd) on the same grid and rate: 0.1 %.
pub const SI_FIXED_POINT_REL_BOUND: f64 = 1e-3;
/// Bound on |SI_grid / SI_241 - 1| of the default 33-period grid against the 241-period
/// trapezoid reference (both f64, same record and rate): 1.5 %. Measured maxima on the 44
/// FEMA P695 far-field components at native rates: ground motions 0.73 %, absolute deck
/// motions of 5 %-damped bridges at f = 0.5, 1, 2, 3, 3.5, 5 Hz 1.22 % (at 3 Hz; workspace
/// test `firmware_records`). The error is a quadrature error of the spectrum's peaks between
/// grid nodes, of either sign (mean over the records within ±0.1 %). For comparison (same
/// records, √T spacing): 29 periods up to 1.8 %, 31 up to 1.5 %, 41 up to 0.7 %; even
/// spacing in T and log spacing in T were worse at equal count.
pub const GRID_REL_BOUND: f64 = 1.5e-2;

const WEIGHT_BITS: u32 = 24;

/// Period `i` (0-based) of an `n`-period grid spaced evenly in `√T` over `T_MIN_S..=T_MAX_S`:
/// `T_i = (√T_min + (√T_max - √T_min) i/(n-1))²`, s. `None` if `i >= n` or `n < 2`.
pub fn grid_period(i: usize, n: usize) -> Option<f64> {
    if n < 2 || i >= n {
        return None;
    }
    let a = libm::sqrt(T_MIN_S);
    let b = libm::sqrt(T_MAX_S);
    let u = i as f64 / n.saturating_sub(1) as f64;
    let s = a + (b - a) * u;
    Some(s * s)
}

/// Trapezoid weight (s) of node `i` on the grid `periods`: half the span of its neighbours.
pub fn trapezoid_weight(periods: &[f64], i: usize) -> f64 {
    let t = |k: usize| periods.get(k).copied();
    let left = i.checked_sub(1).and_then(t);
    let here = t(i);
    let right = i.checked_add(1).and_then(t);
    match (left, here, right) {
        (_, None, _) => 0.0,
        (Some(l), Some(h), Some(r)) => 0.5 * ((h - l) + (r - h)),
        (None, Some(h), Some(r)) => 0.5 * (r - h),
        (Some(l), Some(h), None) => 0.5 * (h - l),
        (None, Some(_), None) => 0.0,
    }
}

/// One oscillator of the design: Q30 coefficients and its two Q24 quadrature weights.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
struct Tap {
    c: Coefficients,
    k_si: u32,
    k_asi: u32,
}

/// Immutable design of an `N`-period bank at one sample rate and input scale.
///
/// Shared by every channel ([`SpectrumState`]) that runs at that rate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpectrumDesign<const N: usize> {
    taps: [Tap; N],
    omega: [f32; N],
    si_unit_m: f64,
    asi_unit_mps: f64,
    input_lsb_mps2: f64,
    rate_hz: f64,
}

impl<const N: usize> SpectrumDesign<N> {
    const VALID_N: () = assert!(N >= 2 && N <= 256, "the bank needs 2..=256 periods");

    /// Designs the bank for `rate_hz` (50..=1000 Hz) and an input LSB of `input_lsb_mps2`
    /// (m/s² per count of the value passed to [`SpectrumState::push`]).
    pub fn new(rate_hz: f64, input_lsb_mps2: f64) -> Result<Self, Error> {
        #[allow(clippy::let_unit_value)]
        let () = Self::VALID_N;
        if !(input_lsb_mps2.is_finite() && input_lsb_mps2 > 0.0) {
            return Err(Error::InputScaleOutOfRange);
        }
        let mut periods = [0.0f64; N];
        for (i, p) in periods.iter_mut().enumerate() {
            *p = grid_period(i, N).ok_or(Error::PeriodOutOfRange)?;
        }
        let mut taps = [Tap::default(); N];
        let mut omega = [0.0f32; N];
        let (mut max_k, mut max_g) = (0.0f64, 0.0f64);
        for (i, &t) in periods.iter().enumerate() {
            let w = 2.0 * core::f64::consts::PI / t;
            let wt = trapezoid_weight(&periods, i);
            max_k = max_k.max(wt / w);
            max_g = max_g.max(wt);
        }
        let si_unit = max_k / f64::from(1u32 << WEIGHT_BITS);
        let asi_unit = max_g / f64::from(1u32 << WEIGHT_BITS);
        for (i, ((tap, om), &t)) in taps
            .iter_mut()
            .zip(omega.iter_mut())
            .zip(periods.iter())
            .enumerate()
        {
            let w = 2.0 * core::f64::consts::PI / t;
            let wt = trapezoid_weight(&periods, i);
            tap.c = Coefficients::design(t, SI_DAMPING, rate_hz)?;
            // >= 1 so that a growing maximum always changes the SI sum (see `push`)
            tap.k_si = (libm::round(wt / w / si_unit) as u32).max(1);
            tap.k_asi = (libm::round(wt / asi_unit) as u32).max(1);
            *om = w as f32;
        }
        Ok(Self {
            taps,
            omega,
            si_unit_m: si_unit * input_lsb_mps2,
            asi_unit_mps: asi_unit * input_lsb_mps2,
            input_lsb_mps2,
            rate_hz,
        })
    }

    /// Period `i` of the grid, s.
    pub fn period_s(&self, i: usize) -> Option<f64> {
        grid_period(i, N)
    }

    /// ω_i = 2π / T_i, rad/s (stored as f32).
    pub fn omega(&self, i: usize) -> Option<f64> {
        self.omega.get(i).map(|&w| f64::from(w))
    }

    /// m/s² per input LSB.
    pub fn input_lsb_mps2(&self) -> f64 {
        self.input_lsb_mps2
    }

    /// Sample rate, Hz.
    pub fn rate_hz(&self) -> f64 {
        self.rate_hz
    }

    /// Metres of SI per unit of the raw SI sum ([`SpectrumState::si_raw`]).
    pub fn si_unit_m(&self) -> f64 {
        self.si_unit_m
    }

    /// Raw SI sum (rounded up) that corresponds to `si_m` metres, saturating; used to turn SI
    /// thresholds into integers once.
    pub fn si_to_raw(&self, si_m: f64) -> u64 {
        let r = libm::ceil(si_m / self.si_unit_m);
        if r.is_nan() || r <= 0.0 {
            0
        } else if r >= u64::MAX as f64 {
            u64::MAX
        } else {
            r as u64
        }
    }
}

/// One oscillator of a channel: its state and running max |x̃| (input LSB).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
struct Cell {
    osc: OscillatorState,
    peak: u32,
}

/// A running maximum grew from `*peak` to `x`: add `k δ` to the SI and ASI sums. Kept out of
/// line (`cold`): after the first seconds of an event maxima rarely grow.
#[cold]
#[inline(never)]
fn grow(si: &mut u64, asi: &mut u64, peak: &mut u32, x: u32, tap: &Tap) {
    let delta = u64::from(x.wrapping_sub(*peak));
    *si = si.wrapping_add(delta.wrapping_mul(u64::from(tap.k_si)));
    *asi = asi.wrapping_add(delta.wrapping_mul(u64::from(tap.k_asi)));
    *peak = x;
}

/// The second-axis oscillators of a channel evaluated on two components
/// ([`SpectrumState::push_vector`]): states and previous input only, the running maxima are
/// the vector's and live in the [`SpectrumState`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SecondAxis<const N: usize> {
    osc: [OscillatorState; N],
    prev: i32,
}

impl<const N: usize> Default for SecondAxis<N> {
    fn default() -> Self {
        Self::new()
    }
}

impl<const N: usize> SecondAxis<N> {
    /// At rest, previous input zero.
    pub const fn new() -> Self {
        Self {
            osc: [OscillatorState::ZERO; N],
            prev: 0,
        }
    }
}

/// One channel's running spectrum: oscillator states and running maxima.
///
/// RAM: 12 bytes per period (state and running max) plus 32 bytes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SpectrumState<const N: usize> {
    cells: [Cell; N],
    si: u64,
    asi: u64,
    peak_input: u32,
    prev: i32,
}

impl<const N: usize> Default for SpectrumState<N> {
    fn default() -> Self {
        Self::new()
    }
}

impl<const N: usize> SpectrumState<N> {
    /// At rest, maxima zero, previous input zero.
    pub const fn new() -> Self {
        Self {
            cells: [Cell {
                osc: OscillatorState::ZERO,
                peak: 0,
            }; N],
            si: 0,
            asi: 0,
            peak_input: 0,
            prev: 0,
        }
    }

    /// Advances every oscillator by one input sample `a` (input LSB, clamped to ±2^26).
    /// If `track` is set, updates the running maxima, SI and ASI; returns whether SI grew.
    #[inline]
    pub fn push(&mut self, d: &SpectrumDesign<N>, a: i32, track: bool) -> bool {
        let a = a.clamp(-INPUT_LIMIT, INPUT_LIMIT);
        let a0 = self.prev;
        self.prev = a;
        if track {
            self.peak_input = self.peak_input.max(a.unsigned_abs());
            let si0 = self.si;
            let (cells, si, asi) = (&mut self.cells, &mut self.si, &mut self.asi);
            for (cell, tap) in cells.iter_mut().zip(d.taps.iter()) {
                let x = cell.osc.step(&tap.c, a0, a).unsigned_abs();
                if x > cell.peak {
                    grow(si, asi, &mut cell.peak, x, tap);
                }
            }
            // every k_i >= 1, so SI changed iff some maximum grew
            self.si != si0
        } else {
            for (cell, tap) in self.cells.iter_mut().zip(d.taps.iter()) {
                cell.osc.step(&tap.c, a0, a);
            }
            false
        }
    }

    /// Two components at once, for a channel whose azimuth is unknown ([`crate::axes`]):
    /// the oscillators of `self` run on `a1`, those of `second` on `a2`, and each period's
    /// running maximum is `ceil(sqrt(x1² + x2²))`, the peak of its response vector, which
    /// bounds the response along every horizontal direction. The peak input is the peak of
    /// `ceil(sqrt(a1² + a2²))`. Returns whether SI grew.
    #[inline]
    pub fn push_vector(
        &mut self,
        d: &SpectrumDesign<N>,
        a1: i32,
        a2: i32,
        second: &mut SecondAxis<N>,
        track: bool,
    ) -> bool {
        let a1 = a1.clamp(-INPUT_LIMIT, INPUT_LIMIT);
        let a2 = a2.clamp(-INPUT_LIMIT, INPUT_LIMIT);
        let (p1, p2) = (self.prev, second.prev);
        self.prev = a1;
        second.prev = a2;
        let sq = |v: i32| {
            let u = u64::from(v.unsigned_abs());
            u.wrapping_mul(u)
        };
        if track {
            // the square root only when the peak grows
            let r2_in = sq(a1).wrapping_add(sq(a2));
            let p = u64::from(self.peak_input);
            if r2_in > p.wrapping_mul(p) {
                self.peak_input = isqrt_ceil(r2_in);
            }
            let si0 = self.si;
            let (cells, si, asi) = (&mut self.cells, &mut self.si, &mut self.asi);
            for ((cell, osc2), tap) in cells
                .iter_mut()
                .zip(second.osc.iter_mut())
                .zip(d.taps.iter())
            {
                let x1 = cell.osc.step(&tap.c, p1, a1);
                let x2 = osc2.step(&tap.c, p2, a2);
                // |x| < 2^30: the sum of squares is below 2^61
                let r2 = sq(x1).wrapping_add(sq(x2));
                let m = u64::from(cell.peak);
                if r2 > m.wrapping_mul(m) {
                    grow(si, asi, &mut cell.peak, isqrt_ceil(r2), tap);
                }
            }
            self.si != si0
        } else {
            for ((cell, osc2), tap) in self
                .cells
                .iter_mut()
                .zip(second.osc.iter_mut())
                .zip(d.taps.iter())
            {
                cell.osc.step(&tap.c, p1, a1);
                osc2.step(&tap.c, p2, a2);
            }
            false
        }
    }

    /// Clears the running maxima, SI, ASI and peak input (the oscillators keep moving).
    pub fn reset_peaks(&mut self) {
        for c in self.cells.iter_mut() {
            c.peak = 0;
        }
        self.si = 0;
        self.asi = 0;
        self.peak_input = 0;
    }

    /// Clears everything, oscillators included.
    pub fn reset(&mut self) {
        *self = Self::new();
    }

    /// Raw SI sum `Σ k_i m_i` (multiply by [`SpectrumDesign::si_unit_m`] for metres).
    pub fn si_raw(&self) -> u64 {
        self.si
    }

    /// Running SI, m.
    pub fn si_m(&self, d: &SpectrumDesign<N>) -> f64 {
        self.si as f64 * d.si_unit_m
    }

    /// Running ASI, m/s.
    pub fn asi_mps(&self, d: &SpectrumDesign<N>) -> f64 {
        self.asi as f64 * d.asi_unit_mps
    }

    /// Running spectral displacement Sd of oscillator `i`, m: `q m_i / ω_i²`.
    pub fn sd_m(&self, d: &SpectrumDesign<N>, i: usize) -> Option<f64> {
        let m = f64::from(self.cells.get(i)?.peak);
        let w = d.omega(i)?;
        Some(m * d.input_lsb_mps2 / (w * w))
    }

    /// Peak PSA over the grid, m/s²: `q max_i m_i`.
    pub fn psa_peak_mps2(&self, d: &SpectrumDesign<N>) -> f64 {
        let m = self.cells.iter().map(|c| c.peak).max().unwrap_or(0);
        f64::from(m) * d.input_lsb_mps2
    }

    /// Peak PSV over the grid, m/s: `q max_i m_i / ω_i`.
    pub fn psv_peak_mps(&self, d: &SpectrumDesign<N>) -> f64 {
        self.cells
            .iter()
            .zip(d.omega.iter())
            .map(|(c, &w)| f64::from(c.peak) / f64::from(w))
            .fold(0.0, f64::max)
            * d.input_lsb_mps2
    }

    /// Peak PSD (= Sd) over the grid, m: `q max_i m_i / ω_i²`.
    pub fn psd_peak_m(&self, d: &SpectrumDesign<N>) -> f64 {
        self.cells
            .iter()
            .zip(d.omega.iter())
            .map(|(c, &w)| f64::from(c.peak) / (f64::from(w) * f64::from(w)))
            .fold(0.0, f64::max)
            * d.input_lsb_mps2
    }

    /// Running peak |input|, m/s² (peak deck acceleration in deck mode).
    pub fn peak_input_mps2(&self, d: &SpectrumDesign<N>) -> f64 {
        f64::from(self.peak_input) * d.input_lsb_mps2
    }
}

/// f64 reference SI (m) of the acceleration `acc` (m/s², sampled at `rate_hz`) on the period
/// grid `periods` (s, increasing), trapezoid rule, 5 % damping, exact recursion from rest.
///
/// The reference against which the fixed-point bank is tested; with the 241 periods
/// 0.10..2.50 s step 0.01 s it is the SI of docs/METHOD.md section 10.2 (feature `testing`).
#[cfg(any(test, feature = "testing"))]
pub fn reference_si(periods: &[f64], rate_hz: f64, acc: &[f64]) -> Result<f64, Error> {
    let mut si = 0.0;
    for (i, &t) in periods.iter().enumerate() {
        let c = crate::oscillator::ExactCoefficients::design(t, SI_DAMPING, rate_hz)?;
        let sd = crate::oscillator::ReferenceSdof::peak_displacement(c, acc);
        si += trapezoid_weight(periods, i) * c.omega * sd;
    }
    Ok(si)
}

#[cfg(test)]
mod tests {
    use super::*;
    use core::f64::consts::PI;

    #[test]
    fn grid_is_increasing_and_spans_the_band() {
        let n = DEFAULT_PERIODS;
        assert!((grid_period(0, n).unwrap() - 0.10).abs() < 1e-12);
        assert!((grid_period(n - 1, n).unwrap() - 2.50).abs() < 1e-12);
        for i in 1..n {
            assert!(grid_period(i, n).unwrap() > grid_period(i - 1, n).unwrap());
        }
        assert_eq!(grid_period(n, n), None);
        let p: [f64; 5] = [0.1, 0.2, 0.4, 0.8, 1.6];
        let total: f64 = (0..5).map(|i| trapezoid_weight(&p, i)).sum();
        assert!((total - 1.5).abs() < 1e-12);
    }

    /// Closed form: a unit-amplitude sine is piecewise linear to O(Δt²); the steady peak of
    /// every oscillator is A/sqrt((ω²-Ω²)² + (2ξωΩ)²). Peaks are tracked after 90 s only, when
    /// the start transient has decayed by e^{-ξωt} <= e^{-11} for T <= 2.5 s.
    #[test]
    fn sine_gives_closed_form_sd_and_si() {
        const N: usize = DEFAULT_PERIODS;
        let rate = 200.0;
        let lsb = 1e-6;
        let d = SpectrumDesign::<N>::new(rate, lsb).unwrap();
        let mut s = SpectrumState::<N>::new();
        let (amp, f_in) = (1.0, 1.3);
        let om = 2.0 * PI * f_in;
        let n = (rate * 120.0) as usize;
        for i in 0..n {
            let a = (amp * (om * i as f64 / rate).sin() / lsb).round() as i32;
            s.push(&d, a, i > 3 * n / 4);
        }
        let mut si_closed = 0.0;
        let mut asi_closed = 0.0;
        let (mut psa, mut psv, mut psd) = (0.0f64, 0.0f64, 0.0f64);
        let periods: [f64; N] = core::array::from_fn(|i| grid_period(i, N).unwrap());
        for i in 0..N {
            let w = 2.0 * PI / periods[i];
            let sd = amp / ((w * w - om * om).powi(2) + (2.0 * 0.05 * w * om).powi(2)).sqrt();
            asi_closed += trapezoid_weight(&periods, i) * w * w * sd;
            psa = psa.max(w * w * sd);
            psv = psv.max(w * sd);
            psd = psd.max(sd);
            let got = s.sd_m(&d, i).unwrap();
            assert!(
                (got / sd - 1.0).abs() < 2e-3,
                "T={} got {got} closed {sd}",
                periods[i]
            );
            si_closed += trapezoid_weight(&periods, i) * w * sd;
        }
        assert!((s.si_m(&d) / si_closed - 1.0).abs() < 2e-3);
        assert!((s.asi_mps(&d) / asi_closed - 1.0).abs() < 2e-3);
        assert!((s.psa_peak_mps2(&d) / psa - 1.0).abs() < 2e-3);
        assert!((s.psv_peak_mps(&d) / psv - 1.0).abs() < 2e-3);
        assert!((s.psd_peak_m(&d) / psd - 1.0).abs() < 2e-3);
        assert!((s.peak_input_mps2(&d) / amp - 1.0).abs() < 1e-3);
    }

    #[test]
    fn zero_input_gives_zero() {
        let d = SpectrumDesign::<DEFAULT_PERIODS>::new(100.0, 1e-4).unwrap();
        let mut s = SpectrumState::new();
        for _ in 0..1000 {
            s.push(&d, 0, true);
        }
        assert_eq!(s.si_raw(), 0);
        assert_eq!(s.asi_mps(&d), 0.0);
        assert_eq!(s.psa_peak_mps2(&d), 0.0);
    }

    #[test]
    fn si_to_raw_inverts_si_unit() {
        let d = SpectrumDesign::<DEFAULT_PERIODS>::new(100.0, 1e-4).unwrap();
        let r = d.si_to_raw(0.25);
        assert!(r as f64 * d.si_unit_m() >= 0.25);
        assert!((r - 1) as f64 * d.si_unit_m() < 0.25);
        assert_eq!(d.si_to_raw(-1.0), 0);
        assert_eq!(d.si_to_raw(f64::NAN), 0);
        assert_eq!(d.si_to_raw(f64::INFINITY), u64::MAX);
    }
}
