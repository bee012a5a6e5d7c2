//! The built-in suite: 22 synthetic far-field ground motions by Boore's stochastic method
//! (Boore 2003, "Simulation of ground motion using the stochastic method", PAGEOPH
//! 160:635-676; the time-domain procedure of SMSIM) with the Atkinson & Silva (2000,
//! BSSA 90:255-274) source and path model for California.
//!
//! # Target Fourier amplitude spectrum of acceleration (Boore 2003 eqs. 2-5)
//! ```text
//! A(f) = C M0 S(f) G(R) exp(−π f R / (Q(f) β)) A_site(f) exp(−π κ0 f) (2π f)² L(f)
//! C    = R_Θφ V F / (4π ρ β³ R0)                              (cgs, R0 = 1 km)
//! M0   = 10^(1.5 M + 16.05) dyne·cm                           (Hanks & Kanamori 1979)
//! S(f) = (1−ε)/(1+(f/f_a)²) + ε/(1+(f/f_b)²)                  (Atkinson & Silva 2000)
//! log f_a = 2.181 − 0.496 M,  log f_b = 2.41 − 0.408 M,  log ε = 0.605 − 0.255 M
//! R    = √(R_rup² + h²),  h = 10^(−0.05 + 0.15 M) km           (AS00, as coded in SMSIM)
//! G(R) = 1/R (R <= 40 km), (1/40)(40/R)^0.5 beyond            (AS00)
//! Q(f) = 180 f^0.45                                           (Raoof et al. 1999; AS00)
//! A_site(f) = A_B16(f) · exp(c(T = 1/f) ln(V_S30/760))
//! L(f) = 1/√(1 + (f_c/f)^4)                                   (low-cut, see Baseline)
//! ```
//! A_B16 is the generic western-North-America crustal amplification for V_S30 = 760 m/s of
//! Boore (2016, BSSA 106:316-320, the update of Boore & Joyner 1997), log-log interpolated and
//! constant beyond 0.01-80 Hz; c(T) is the linear site coefficient of Boore, Stewart, Seyhan &
//! Atkinson (2014, Earthquake Spectra 30:1057-1085, "BSSA14"), interpolated in ln T and constant
//! beyond 0.01-10 s. The FEMA stations are mostly NEHRP D (V_S30 192-724 m/s in the scenarios),
//! so the rock model alone would not describe them; BSSA14's term is a published V_S30 scaling
//! relative to exactly the 760 m/s reference of A_B16. It is a response-spectral factor used
//! here on the Fourier spectrum at f = 1/T (an approximation), and only its linear part is used
//! (no soil nonlinearity).
//!
//! | parameter | value | source |
//! |---|---|---|
//! | ρ, β at the source | 2.8 g/cm³, 3.5 km/s | AS00; Boore 2003 Table 3 (B16's table assumes ρ = 2.72: 1.5 % in amplitude) |
//! | R_Θφ, V, F | 0.55, 1/√2, 2 | Boore 2003 |
//! | source | two-corner f_a, f_b, ε | AS00 (California) |
//! | spreading | 1/R to 40 km, R^-0.5 beyond | AS00 |
//! | Q(f) | 180 f^0.45 | Raoof et al. 1999, used by AS00 |
//! | finite-fault depth h | 10^(−0.05+0.15 M) km | AS00 (SMSIM `numsource = 9`) |
//! | duration T_gm | 1/f_a + 0.05 R | source 1/f_a; path 0.05 R (AS00) |
//! | κ0 | 0.04 s | AS00 / Boore 2003 WNA |
//! | site | B16 760 m/s × BSSA14 linear V_S30 term | see above |
//! | window | Saragoni-Hart, ε = 0.2, η = 0.05, t_η = 2 T_gm | Boore 2003 eq. 27 |
//!
//! # Time series (Boore 2003 §3)
//! Gaussian white noise (zero mean, unit variance) is multiplied by the Saragoni-Hart window
//! w(t) = a (t/t_η)^b e^(−c t/t_η), b = −ε ln η / (1 + ε(ln ε − 1)), c = b/ε, a = (e/ε)^b (peak 1
//! at ε t_η, η at t_η, zero after t_η), transformed (`realfft`), divided by the square root of
//! its mean square amplitude over the one-sided spectrum, multiplied by A(f) (zero at f = 0) and
//! transformed back, X(f) = Δt·DFT(x). Random-vibration check: the mean |X|² of 200
//! realisations matches A² within 5 % (measured: 1.3 %) in every octave 0.2-25.6 Hz (unit
//! test). dt = 0.01 s. Each motion has its own ChaCha20 stream, seed `SEED_BASE + i`, with our own Box-Muller transform, so the bytes
//! depend on nothing but this file (and the FFT's arithmetic, which is deterministic).
//!
//! # Baseline policy
//! A(f) ∝ f² at low frequency leaves no residual velocity in the circular signal but a random
//! displacement offset; we apply SMSIM's optional acausal low-cut, a Butterworth amplitude
//! response of order n = 2 at f_c = 0.1 Hz (0.4 % at 3 s, the longest compared period), with
//! the zero pads 1.5 n / f_c = 30 s in total that an acausal filter needs (Converse & Brady
//! 1992; Boore 2005): 2 s before the window (the filter's precursor before that wraps
//! circularly into the end pad) and >= 28 s after it, rounded up to a multiple of 1024 samples.
//! Long quiet before the motion would look like a dead sensor to a device replaying it, hence
//! the short front pad. Half-cosine tapers of 1 s at both ends make the record start and end at
//! exactly 0; the small residual velocity and displacement they leave are removed by Hann
//! pulses in the quiet second half of the end pad (one of area −Δv, then a ± pair for the
//! displacement). Measured: residual velocity and displacement below 1e-15 of PGV and PGD.
//!
//! # Scenarios
//! One scenario per FEMA P695 far-field record (same order): its magnitude (the manifest's
//! rounded values), fault type and the rupture distance and V_S30 of its station as we recall
//! FEMA P695 Table A-4 (not re-read; they only set the scenario). The fault type is kept in the
//! metadata; the model does not use it.
//!
//! # Against the FEMA P695 far-field set (test `foundations_suite`, 44 components)
//! No parameter was adjusted to this comparison; the model above was chosen first.
//!
//! | statistic | FEMA min | p16 | median | p84 | max | suite median | suite in FEMA range |
//! |---|---|---|---|---|---|---|---|
//! | PGV/PGA (s) | 0.065 | 0.083 | 0.102 | 0.157 | 0.304 | 0.108 | 22/22 |
//! | D5-95 (s) | 4.2 | 8.2 | 11.3 | 26.7 | 51.4 | 18.2 | 22/22 |
//! | PSA(0.1)/PGA | 1.01 | 1.24 | 1.51 | 2.18 | 3.04 | 2.03 | 22/22 |
//! | PSA(0.2)/PGA | 1.16 | 1.71 | 2.21 | 3.06 | 3.63 | 2.59 | 22/22 |
//! | PSA(0.3)/PGA | 1.17 | 1.77 | 2.22 | 2.90 | 3.82 | 2.51 | 22/22 |
//! | PSA(0.5)/PGA | 1.03 | 1.54 | 2.12 | 2.87 | 4.52 | 1.93 | 22/22 |
//! | PSA(1)/PGA | 0.48 | 0.68 | 0.97 | 1.44 | 2.44 | 1.19 | 22/22 |
//! | PSA(2)/PGA | 0.125 | 0.25 | 0.44 | 0.74 | 1.30 | 0.57 | 22/22 |
//! | PSA(3)/PGA | 0.068 | 0.11 | 0.23 | 0.47 | 1.11 | 0.31 | 22/22 |
//! | SI/PGA (s²) | 0.17 | 0.27 | 0.38 | 0.53 | 0.67 | 0.41 | 22/22 |
//!
//! Remaining differences: the suite is richer at short periods (PSA(0.1 s)/PGA 2.03 against
//! 1.51, PSA(0.2 s)/PGA 2.59 against 2.21), consistent with the linear site term (soft-soil
//! nonlinearity, which reduces short-period amplification at these PGAs, is left out) and with
//! κ0 = 0.04 s being a rock value; durations are longer than FEMA's (median 18.2 s against
//! 11.3 s) because the source duration 1/f_a grows to 39 s at M 7.6; the suite's scatter is
//! narrower than FEMA's (PGV/PGA 0.079-0.148 against 0.065-0.304): a point-source model has no
//! directivity or basin pulses. Earlier layouts of the pads during development (15 s + 15 s)
//! gave other realisations with the same medians within ~10 % and 20/22 motions inside the
//! PGV/PGA range: single-motion membership depends on the noise draw. The suite is a stand-in
//! for a fresh machine, not a replacement for the real records.

use rand::{RngCore, SeedableRng};
use rand_chacha::ChaCha20Rng;
use realfft::num_complex::Complex;
use realfft::RealFftPlanner;

use super::{Format, Record, RecordMeta};

/// Base of the per-motion seeds (motion i uses the ChaCha20 stream `SEED_BASE + i`).
pub const SEED_BASE: u64 = 0x5EED_2003_0000;

/// Time step of the suite (s).
pub const DT: f64 = 0.01;

/// Crustal density at the source ρ (g/cm³).
pub const RHO: f64 = 2.8;
/// Crustal shear-wave velocity at the source β (km/s).
pub const BETA: f64 = 3.5;
/// Average radiation pattern R_Θφ (S waves).
pub const RADIATION: f64 = 0.55;
/// Partition of the energy onto two horizontal components V = 1/√2.
pub const PARTITION: f64 = std::f64::consts::FRAC_1_SQRT_2;
/// Free-surface amplification F.
pub const FREE_SURFACE: f64 = 2.0;
/// Q(f) = Q0 f^η_Q.
pub const Q0: f64 = 180.0;
/// Exponent of Q(f).
pub const Q_ETA: f64 = 0.45;
/// Distance (km) at which geometric spreading changes from 1/R to R^-0.5.
pub const R_SPREAD_KM: f64 = 40.0;
/// Path duration per km of distance (s/km).
pub const PATH_DURATION_PER_KM: f64 = 0.05;
/// Site diminution κ0 (s).
pub const KAPPA0: f64 = 0.04;
/// Saragoni-Hart window: ε (time of the peak as a fraction of t_η).
pub const WINDOW_EPS: f64 = 0.2;
/// Saragoni-Hart window: η (value of the window at t_η).
pub const WINDOW_ETA: f64 = 0.05;
/// Saragoni-Hart window: t_η = f_Tgm T_gm.
pub const WINDOW_F_TGM: f64 = 2.0;
/// Quiet time before the window starts (s). The signal is circular (FFT): the precursor of
/// the zero-phase low-cut before this time wraps into the end pad.
pub const PAD_BEFORE: f64 = 2.0;
/// Minimum quiet time after the window ends (s): the two pads together are the 1.5 n / f_c
/// that an acausal Butterworth low-cut of order n needs (Converse & Brady 1992; Boore 2005).
pub const PAD_AFTER: f64 = 1.5 * LOW_CUT_ORDER as f64 / LOW_CUT_HZ - PAD_BEFORE;
/// Corner of the acausal low-cut filter applied with the target spectrum (Hz).
pub const LOW_CUT_HZ: f64 = 0.1;
/// Order of the low-cut filter |H(f)| = 1/√(1 + (f_c/f)^(2n)).
pub const LOW_CUT_ORDER: i32 = 2;
/// Length of the half-cosine tapers at the two ends of the padded record (s).
pub const END_TAPER: f64 = 1.0;

/// Boore (2016) generic western-North-America crustal amplification for V_S30 = 760 m/s
/// (relative to β = 3.5 km/s, ρ = 2.72 g/cm³ at the source): (f Hz, amplification).
const B16_F: [f64; 25] = [
    0.010, 0.015, 0.021, 0.031, 0.045, 0.065, 0.095, 0.138, 0.200, 0.291, 0.423, 0.615, 0.894,
    1.301, 1.892, 2.751, 4.000, 5.817, 8.459, 12.301, 17.889, 26.014, 37.830, 55.012, 80.000,
];
const B16_A: [f64; 25] = [
    1.00, 1.01, 1.02, 1.02, 1.04, 1.06, 1.09, 1.13, 1.18, 1.25, 1.32, 1.41, 1.51, 1.64, 1.80, 1.99,
    2.18, 2.38, 2.56, 2.75, 2.95, 3.17, 3.42, 3.68, 3.96,
];
/// Linear site coefficient c(T) of Boore, Stewart, Seyhan & Atkinson (2014),
/// F_lin = c ln(V_S30/760): (T s, c).
const BSSA14_T: [f64; 21] = [
    0.01, 0.02, 0.03, 0.05, 0.075, 0.1, 0.15, 0.2, 0.25, 0.3, 0.4, 0.5, 0.75, 1.0, 1.5, 2.0, 3.0,
    4.0, 5.0, 7.5, 10.0,
];
const BSSA14_C: [f64; 21] = [
    -0.60372, -0.57388, -0.53414, -0.45795, -0.44411, -0.48724, -0.57962, -0.68762, -0.77177,
    -0.84165, -0.91092, -0.96930, -1.0154, -1.0500, -1.0454, -1.0392, -1.0112, -0.96938, -0.91954,
    -0.77665, -0.65575,
];
/// Reference V_S30 of the two site tables (m/s).
const VS30_REF: f64 = 760.0;

/// One earthquake scenario of the suite.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Scenario {
    /// Moment magnitude.
    pub magnitude: f64,
    /// Closest distance to the rupture (km).
    pub r_rup: f64,
    /// Time-averaged shear-wave velocity of the top 30 m (m/s).
    pub vs30: f64,
    /// Fault type: 1 reverse / reverse-oblique, 0 strike-slip.
    pub reverse: bool,
}

/// The 22 scenarios (FEMA P695 far-field order: M, R_rup km, V_s30 m/s, reverse).
pub const SCENARIOS: [Scenario; 22] = {
    const fn s(m: f64, r: f64, v: f64, rev: bool) -> Scenario {
        Scenario {
            magnitude: m,
            r_rup: r,
            vs30: v,
            reverse: rev,
        }
    }
    [
        s(6.7, 17.2, 356.0, true),  // Northridge, Beverly Hills Mulhol
        s(6.7, 12.4, 309.0, true),  // Northridge, Canyon Country WLC
        s(7.1, 12.0, 326.0, false), // Duzce, Bolu
        s(7.1, 11.7, 685.0, false), // Hector Mine, Hector
        s(6.5, 22.0, 275.0, false), // Imperial Valley, Delta
        s(6.5, 12.5, 196.0, false), // Imperial Valley, El Centro #11
        s(6.9, 7.1, 609.0, false),  // Kobe, Nishi-Akashi
        s(6.9, 19.2, 256.0, false), // Kobe, Shin-Osaka
        s(7.5, 15.4, 276.0, false), // Kocaeli, Duzce
        s(7.5, 13.5, 523.0, false), // Kocaeli, Arcelik
        s(7.3, 23.6, 354.0, false), // Landers, Yermo
        s(7.3, 19.7, 271.0, false), // Landers, Coolwater
        s(6.9, 15.2, 289.0, true),  // Loma Prieta, Capitola
        s(6.9, 12.8, 350.0, true),  // Loma Prieta, Gilroy #3
        s(7.4, 12.6, 724.0, false), // Manjil, Abbar
        s(6.5, 18.2, 192.0, false), // Superstition Hills, El Centro Imp. Co.
        s(6.5, 11.2, 208.0, false), // Superstition Hills, Poe Road
        s(7.0, 14.3, 312.0, true),  // Cape Mendocino, Rio Dell
        s(7.6, 10.0, 259.0, true),  // Chi-Chi, CHY101
        s(7.6, 26.0, 705.0, true),  // Chi-Chi, TCU045
        s(6.6, 22.8, 316.0, true),  // San Fernando, LA Hollywood
        s(6.5, 15.8, 425.0, true),  // Friuli, Tolmezzo
    ]
};

/// The derived source, path and duration parameters of one motion.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ModelParams {
    /// Seismic moment M0 (dyne·cm).
    pub m0_dyne_cm: f64,
    /// Lower corner frequency f_a of the Atkinson & Silva (2000) source (Hz).
    pub fa_hz: f64,
    /// Upper corner frequency f_b (Hz).
    pub fb_hz: f64,
    /// Weight ε of the upper corner.
    pub eps: f64,
    /// Brune stress parameter (bar) with the same high-frequency source level (diagnostic).
    pub equivalent_stress_bar: f64,
    /// Effective point-source distance R = √(R_rup² + h²) (km).
    pub r_eff_km: f64,
    /// Ground-motion duration T_gm = 1/f_a + 0.05 R (s).
    pub t_gm: f64,
    /// End of the Saragoni-Hart window after its start, t_η = 2 T_gm (s).
    pub t_eta: f64,
}

/// Seismic moment (dyne·cm) from moment magnitude: log10 M0 = 1.5 M + 16.05 (Hanks & Kanamori
/// 1979, as in Boore 2003 eq. 5).
pub fn moment_dyne_cm(magnitude: f64) -> f64 {
    10f64.powf(1.5 * magnitude + 16.05)
}

/// Brune corner frequency f0 = 4.906e6 β (Δσ/M0)^(1/3) (Hz; β km/s, Δσ bar, M0 dyne·cm;
/// Boore 2003 eq. 4).
pub fn brune_corner_hz(m0_dyne_cm: f64, stress_bar: f64, beta_km_s: f64) -> f64 {
    4.906e6 * beta_km_s * (stress_bar / m0_dyne_cm).cbrt()
}

/// The stress parameter (bar) for which [`brune_corner_hz`] gives `f0`.
pub fn brune_stress_bar(m0_dyne_cm: f64, f0_hz: f64, beta_km_s: f64) -> f64 {
    (f0_hz / (4.906e6 * beta_km_s)).powi(3) * m0_dyne_cm
}

/// Atkinson & Silva (2000) two-corner source for California: (f_a, f_b, ε) with
/// log f_a = 2.181 − 0.496 M, log f_b = 2.41 − 0.408 M, log ε = 0.605 − 0.255 M.
pub fn as00_corners(magnitude: f64) -> (f64, f64, f64) {
    (
        10f64.powf(2.181 - 0.496 * magnitude),
        10f64.powf(2.41 - 0.408 * magnitude),
        10f64.powf(0.605 - 0.255 * magnitude),
    )
}

/// Source displacement-spectrum shape S(f) = (1−ε)/(1+(f/f_a)²) + ε/(1+(f/f_b)²) (S(0) = 1).
fn source_shape(p: &ModelParams, f: f64) -> f64 {
    (1.0 - p.eps) / (1.0 + (f / p.fa_hz).powi(2)) + p.eps / (1.0 + (f / p.fb_hz).powi(2))
}

/// Finite-fault depth term h(M) = 10^(−0.05 + 0.15 M) km of Atkinson & Silva (2000), as used by
/// SMSIM for their model (R = √(R_rup² + h²)).
pub fn as00_h_km(magnitude: f64) -> f64 {
    10f64.powf(-0.05 + 0.15 * magnitude)
}

/// Geometric spreading: 1/R for R <= 40 km, (1/40)(40/R)^0.5 beyond (R km, R0 = 1 km).
pub fn geometric_spreading(r_km: f64) -> f64 {
    if r_km <= R_SPREAD_KM {
        1.0 / r_km
    } else {
        (1.0 / R_SPREAD_KM) * (R_SPREAD_KM / r_km).sqrt()
    }
}

/// Anelastic attenuation exp(−π f R / (Q(f) β)), Q = 180 f^0.45.
pub fn anelastic(f: f64, r_km: f64) -> f64 {
    if f <= 0.0 {
        return 1.0;
    }
    (-std::f64::consts::PI * f * r_km / (Q0 * f.powf(Q_ETA) * BETA)).exp()
}

/// Site diminution exp(−π κ0 f).
pub fn kappa_filter(f: f64) -> f64 {
    (-std::f64::consts::PI * KAPPA0 * f).exp()
}

/// Low-cut (high-pass) Butterworth amplitude response 1/√(1 + (f_c/f)^(2n)), zero phase, as the
/// optional low-cut filter of SMSIM (0 at f = 0).
pub fn low_cut(f: f64) -> f64 {
    if f <= 0.0 {
        return 0.0;
    }
    1.0 / (1.0 + (LOW_CUT_HZ / f).powi(2 * LOW_CUT_ORDER)).sqrt()
}

/// Linear interpolation of `y` against ln x, constant beyond the ends.
fn interp_log(xs: &[f64], ys: &[f64], x: f64) -> f64 {
    if x <= xs[0] {
        return ys[0];
    }
    let n = xs.len();
    if x >= xs[n - 1] {
        return ys[n - 1];
    }
    let j = xs.partition_point(|v| *v <= x) - 1;
    let w = (x / xs[j]).ln() / (xs[j + 1] / xs[j]).ln();
    ys[j] + w * (ys[j + 1] - ys[j])
}

/// Site amplification: Boore (2016) generic 760 m/s crust (log-log interpolation in f) times
/// the linear site term of BSSA14, exp(c(T = 1/f) ln(V_S30/760)).
pub fn site_amplification(f: f64, vs30: f64) -> f64 {
    let ln_a = interp_log(&B16_F, &B16_A.map(f64::ln), f);
    let c = if f > 0.0 {
        interp_log(&BSSA14_T, &BSSA14_C, 1.0 / f)
    } else {
        BSSA14_C[BSSA14_C.len() - 1]
    };
    (ln_a + c * (vs30 / VS30_REF).ln()).exp()
}

/// Source, path and duration parameters of a scenario.
pub fn model_params(s: &Scenario) -> ModelParams {
    let m0 = moment_dyne_cm(s.magnitude);
    let (fa, fb, eps) = as00_corners(s.magnitude);
    // Same high-frequency level M0 f0² as M0 [(1−ε) f_a² + ε f_b²].
    let f_eq = ((1.0 - eps) * fa * fa + eps * fb * fb).sqrt();
    let r = (s.r_rup.powi(2) + as00_h_km(s.magnitude).powi(2)).sqrt();
    let t_gm = 1.0 / fa + PATH_DURATION_PER_KM * r;
    ModelParams {
        m0_dyne_cm: m0,
        fa_hz: fa,
        fb_hz: fb,
        eps,
        equivalent_stress_bar: brune_stress_bar(m0, f_eq, BETA),
        r_eff_km: r,
        t_gm,
        t_eta: WINDOW_F_TGM * t_gm,
    }
}

/// Target Fourier amplitude spectrum of acceleration (m/s) at f (Hz) (Boore 2003 eqs. 2-3):
/// A(f) = C M0 S(f) G(R) exp(−πfR/(Qβ)) A_site(f) exp(−πκ0 f) (2πf)²,
/// C = R_Θφ V F / (4π ρ β³ R0) in cgs units.
pub fn target_fas(s: &Scenario, p: &ModelParams, f: f64) -> f64 {
    let beta_cm = BETA * 1e5;
    let c = RADIATION * PARTITION * FREE_SURFACE
        / (4.0 * std::f64::consts::PI * RHO * beta_cm.powi(3) * 1e5);
    let w = 2.0 * std::f64::consts::PI * f;
    let cm_per_s = c
        * p.m0_dyne_cm
        * source_shape(p, f)
        * geometric_spreading(p.r_eff_km)
        * anelastic(f, p.r_eff_km)
        * site_amplification(f, s.vs30)
        * kappa_filter(f)
        * w
        * w;
    cm_per_s * 0.01
}

/// Saragoni-Hart window w(t) = a (t/t_η)^b exp(−c t/t_η) with the peak 1 at t = ε t_η and
/// w(t_η) = η (Boore 2003 eq. 27); 0 outside [0, t_η].
pub fn saragoni_hart(t: f64, t_eta: f64) -> f64 {
    if t <= 0.0 || t > t_eta {
        return 0.0;
    }
    let (eps, eta) = (WINDOW_EPS, WINDOW_ETA);
    let b = -eps * eta.ln() / (1.0 + eps * (eps.ln() - 1.0));
    let c = b / eps;
    let a = (std::f64::consts::E / eps).powf(b);
    let x = t / t_eta;
    a * x.powf(b) * (-c * x).exp()
}

// ------------------------------------------------------------------ random numbers

/// Standard normal deviates by Box-Muller from a ChaCha20 stream (53-bit uniforms).
struct Normal {
    rng: ChaCha20Rng,
    spare: Option<f64>,
}

impl Normal {
    fn new(seed: u64) -> Normal {
        Normal {
            rng: ChaCha20Rng::seed_from_u64(seed),
            spare: None,
        }
    }
    fn uniform(&mut self) -> f64 {
        // (0, 1]: never 0, so ln is finite.
        ((self.rng.next_u64() >> 11) as f64 + 1.0) * (1.0 / (1u64 << 53) as f64)
    }
    fn sample(&mut self) -> f64 {
        if let Some(s) = self.spare.take() {
            return s;
        }
        let r = (-2.0 * self.uniform().ln()).sqrt();
        let th = 2.0 * std::f64::consts::PI * self.uniform();
        self.spare = Some(r * th.sin());
        r * th.cos()
    }
}

// ------------------------------------------------------------------ synthesis

/// Number of samples of a motion with window length `t_eta`: pads before and after, rounded up
/// to a multiple of 1024 (fast FFT sizes; the rounding adds quiet time at the end).
fn record_len(t_eta: f64) -> usize {
    let n = ((PAD_BEFORE + t_eta + PAD_AFTER) / DT).ceil() as usize;
    n.div_ceil(1024) * 1024
}

/// One realisation of the stochastic method (Boore 2003 §"Time-domain simulations"): windowed
/// Gaussian white noise → FFT → normalised to unit mean-square amplitude → times the target
/// spectrum → inverse FFT; zero at f = 0 and half-cosine end tapers of [`END_TAPER`].
fn simulate(s: &Scenario, p: &ModelParams, normal: &mut Normal) -> Vec<f64> {
    let n = record_len(p.t_eta);
    let mut x: Vec<f64> = (0..n)
        .map(|k| {
            let w = normal.sample();
            w * saragoni_hart(k as f64 * DT - PAD_BEFORE, p.t_eta)
        })
        .collect();
    let mut planner = RealFftPlanner::<f64>::new();
    let fwd = planner.plan_fft_forward(n);
    let inv = planner.plan_fft_inverse(n);
    let mut spec = fwd.make_output_vec();
    fwd.process(&mut x, &mut spec).expect("FFT sizes match");
    // Mean square amplitude over the one-sided spectrum (Boore 2003 eq. 28 normalisation).
    let ms = spec.iter().map(|z| z.norm_sqr()).sum::<f64>() / spec.len() as f64;
    let norm = 1.0 / ms.sqrt();
    let df = 1.0 / (n as f64 * DT);
    for (k, z) in spec.iter_mut().enumerate() {
        let f = k as f64 * df;
        *z *= if k == 0 {
            0.0
        } else {
            norm * target_fas(s, p, f) * low_cut(f)
        };
    }
    // The Nyquist bin of a real signal must be real.
    if let Some(last) = spec.last_mut() {
        *last = Complex::new(last.re, 0.0);
    }
    let mut acc = inv.make_output_vec();
    inv.process(&mut spec, &mut acc).expect("FFT sizes match");
    // X(f) = Δt · DFT(x), and the inverse DFT is unnormalised: x = IDFT(X)/(N Δt).
    let scale = 1.0 / (n as f64 * DT);
    let m = n;
    let mut acc: Vec<f64> = acc.iter().map(|a| a * scale).collect();
    let nt = (END_TAPER / DT).round() as usize;
    for (k, a) in acc.iter_mut().enumerate() {
        let edge = k.min(m - 1 - k);
        if edge < nt {
            *a *= 0.5 * (1.0 - (std::f64::consts::PI * edge as f64 / nt as f64).cos());
        }
    }
    // The tapers cut the tails of the circular signal (which has no residual velocity) and
    // leave a residual velocity Δv and displacement Δd: remove them in the quiet second half of
    // the end pad with Hann pulses h1, h2 of unit area, −Δv h1 (velocity) and then
    // a (h1 − h2) with a = −Δd'/τ (τ the distance of their centres: zero net velocity, a
    // displacement step of a τ).
    let end = m - nt;
    let len = ((0.25 * PAD_AFTER) / DT).round() as usize;
    let area = 0.5 * len as f64 * DT;
    let hann =
        |j: usize| 0.5 * (1.0 - (2.0 * std::f64::consts::PI * j as f64 / len as f64).cos()) / area;
    let (s1, s2) = (end - 2 * len, end - len);
    let dv = crate::spectra::integrate(&acc, DT)
        .last()
        .copied()
        .unwrap_or(0.0);
    for j in 0..len {
        acc[s1 + j] -= dv * hann(j);
    }
    let v = crate::spectra::integrate(&acc, DT);
    let dd = crate::spectra::integrate(&v, DT)
        .last()
        .copied()
        .unwrap_or(0.0);
    let a = -dd / (len as f64 * DT);
    for j in 0..len {
        acc[s1 + j] += a * hann(j);
        acc[s2 + j] -= a * hann(j);
    }
    acc
}

/// Parameters of motion `i` (0-based) of the suite.
pub fn suite_params(i: usize) -> ModelParams {
    model_params(&SCENARIOS[i])
}

/// Motion `i` (0..22) of the built-in suite.
pub fn suite_motion(i: usize) -> Record {
    let s = SCENARIOS[i];
    let p = model_params(&s);
    let mut normal = Normal::new(SEED_BASE + i as u64);
    let acc = simulate(&s, &p, &mut normal);
    Record {
        name: format!("SYN{:02}", i + 1),
        dt: DT,
        acc,
        meta: RecordMeta {
            source: None,
            format: Format::Synthetic,
            unit: None,
            component: Some("H".into()),
            event: Some(format!(
                "Boore (2003) stochastic method, Atkinson & Silva (2000) model: M {}, R_rup {} km, Vs30 {} m/s, {}",
                s.magnitude,
                s.r_rup,
                s.vs30,
                if s.reverse { "reverse" } else { "strike-slip" }
            )),
            station: None,
            magnitude: Some(s.magnitude),
            number: Some(format!("{}", i + 1)),
            notes: vec![format!(
                "seed {:#x}; fa {:.4} Hz, fb {:.4} Hz, eps {:.4}, equivalent Brune stress {:.0} bar, R {:.1} km, Tgm {:.2} s",
                SEED_BASE + i as u64,
                p.fa_hz,
                p.fb_hz,
                p.eps,
                p.equivalent_stress_bar,
                p.r_eff_km,
                p.t_gm
            )],
        },
    }
}

/// The 22 synthetic far-field motions (deterministic, independent of thread count).
pub fn builtin_suite() -> Vec<Record> {
    (0..SCENARIOS.len()).map(suite_motion).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn moment_from_magnitude_is_hanks_kanamori() {
        // In SI, M0 = 10^(1.5 M + 9.05) N·m; 1 N·m = 1e7 dyne·cm.
        for m in [5.0, 6.5, 7.6] {
            let si = 10f64.powf(1.5 * m + 9.05) * 1e7;
            assert!((moment_dyne_cm(m) / si - 1.0).abs() < 1e-12);
        }
        assert!((moment_dyne_cm(7.0) / 3.548_133_892e26 - 1.0).abs() < 1e-9);
    }

    #[test]
    fn brune_corner_frequency_at_m7_and_70_bar() {
        // Brune (1970) in SI: f0 = 0.4906 β (Δσ/M0)^(1/3), β in m/s, Δσ in Pa, M0 in N·m.
        let m0_si = 10f64.powf(1.5 * 7.0 + 9.05);
        let f0_si = 0.4906 * 3500.0 * (70.0e5 / m0_si).cbrt();
        let f0 = brune_corner_hz(moment_dyne_cm(7.0), 70.0, 3.5);
        assert!((f0 / f0_si - 1.0).abs() < 1e-12, "{f0} vs {f0_si}");
        assert!((f0 - 0.0999).abs() < 5e-4, "{f0}");
        // and back
        assert!((brune_stress_bar(moment_dyne_cm(7.0), f0, 3.5) - 70.0).abs() < 1e-9);
    }

    #[test]
    fn atkinson_silva_corners_and_equivalent_stress() {
        let (fa, fb, eps) = as00_corners(7.0);
        assert!((fa - 0.051_17).abs() < 1e-4, "{fa}");
        assert!((fb - 0.3581).abs() < 1e-3, "{fb}");
        assert!((eps - 0.066_07).abs() < 1e-4, "{eps}");
        for s in SCENARIOS {
            let p = model_params(&s);
            assert!(p.fa_hz < p.fb_hz && p.eps < 1.0);
            // The high-frequency level of the two-corner source is a Brune source of a few
            // tens to ~100 bar (Atkinson & Silva 2000 discuss ~80-100 bar equivalents).
            assert!(
                (20.0..200.0).contains(&p.equivalent_stress_bar),
                "{}",
                p.equivalent_stress_bar
            );
        }
    }

    #[test]
    fn kappa_spreading_attenuation_and_site() {
        assert!(
            (kappa_filter(1.0 / (std::f64::consts::PI * KAPPA0)) - (-1.0f64).exp()).abs() < 1e-15
        );
        assert!((kappa_filter(10.0) - 0.284_609_5).abs() < 1e-6);
        assert_eq!(kappa_filter(0.0), 1.0);
        // Spreading continuous at 40 km and R^-0.5 beyond.
        assert!((geometric_spreading(40.0) - 0.025).abs() < 1e-15);
        assert!((geometric_spreading(160.0) / geometric_spreading(40.0) - 0.5).abs() < 1e-12);
        // Q: at f = 1 Hz, R = 63 km: exp(−π·63/(180·3.5)) = exp(−π/10).
        assert!((anelastic(1.0, 63.0) - (-std::f64::consts::PI / 10.0).exp()).abs() < 1e-12);
        // Site: at 760 m/s the Boore (2016) table itself; at 380 m/s and T = 1 s the BSSA14 factor
        // 0.5^−1.05.
        assert!((site_amplification(0.894, 760.0) - 1.51).abs() < 1e-12);
        let ratio = site_amplification(1.0, 380.0) / site_amplification(1.0, 760.0);
        assert!((ratio - 0.5f64.powf(-1.05)).abs() < 1e-12, "{ratio}");
    }

    #[test]
    fn saragoni_hart_window_peaks_at_eps_and_ends_at_eta() {
        let te = 30.0;
        assert!((saragoni_hart(WINDOW_EPS * te, te) - 1.0).abs() < 1e-12);
        assert!((saragoni_hart(te, te) - WINDOW_ETA).abs() < 1e-12);
        let peak = (1..3000)
            .map(|k| saragoni_hart(k as f64 * 0.01, te))
            .fold(0.0, f64::max);
        assert!(peak <= 1.0 + 1e-12);
        assert_eq!(saragoni_hart(0.0, te), 0.0);
        assert_eq!(saragoni_hart(te + 0.01, te), 0.0);
    }

    #[test]
    fn mean_fourier_spectrum_of_many_realisations_matches_the_target() {
        // Random vibration: E|X(f)|² = A(f)² for the normalised windowed noise. 200 realisations
        // of scenario 1, |X|² averaged over them and over octave bands from 0.2 Hz.
        let s = SCENARIOS[0];
        let p = model_params(&s);
        let n = simulate(&s, &p, &mut Normal::new(1)).len();
        let mut planner = RealFftPlanner::<f64>::new();
        let fwd = planner.plan_fft_forward(n);
        let nsim = 200;
        let mut mean = vec![0.0; n / 2 + 1];
        for j in 0..nsim {
            let mut acc = simulate(&s, &p, &mut Normal::new(0xABCD_0000 + j));
            let mut spec = fwd.make_output_vec();
            fwd.process(&mut acc, &mut spec).unwrap();
            for (m, z) in mean.iter_mut().zip(&spec) {
                *m += z.norm_sqr() * DT * DT / nsim as f64;
            }
        }
        let df = 1.0 / (n as f64 * DT);
        let mut f_lo = 0.2;
        while f_lo * 2.0 <= 30.0 {
            let f_hi = f_lo * 2.0;
            let (k0, k1) = ((f_lo / df).ceil() as usize, (f_hi / df).floor() as usize);
            let sim: f64 = mean[k0..=k1].iter().sum();
            let target: f64 = (k0..=k1)
                .map(|k| (target_fas(&s, &p, k as f64 * df) * low_cut(k as f64 * df)).powi(2))
                .sum();
            let r = (sim / target).sqrt();
            eprintln!("{f_lo:.2}-{f_hi:.2} Hz: {r:.4}");
            assert!((r - 1.0).abs() < 0.05, "{f_lo:.2}-{f_hi:.2} Hz: {r}");
            f_lo = f_hi;
        }
    }

    #[test]
    fn motions_end_at_rest() {
        // Zero spectrum at f = 0: no residual velocity; the residual displacement of the
        // omega-squared spectrum stays small against the peak.
        for i in 0..22 {
            let r = suite_motion(i);
            let v = crate::spectra::integrate(&r.acc, DT);
            let d = crate::spectra::integrate(&v, DT);
            let pv = crate::spectra::peak_abs(&v);
            let pd = crate::spectra::peak_abs(&d);
            eprintln!(
                "{i}: v_end/PGV {:.2e} d_end/PGD {:.2e}",
                v.last().unwrap() / pv,
                d.last().unwrap() / pd
            );
            assert!(
                v.last().unwrap().abs() < 1e-2 * pv,
                "{i}: v_end {}",
                v.last().unwrap()
            );
            assert!(
                d.last().unwrap().abs() < 0.3 * pd,
                "{i}: d_end {}",
                d.last().unwrap()
            );
        }
    }

    #[test]
    fn the_suite_is_deterministic() {
        let a = suite_motion(3);
        let b = suite_motion(3);
        assert_eq!(a.acc, b.acc);
        assert_ne!(suite_motion(4).acc[1000..1100], a.acc[1000..1100]);
        // Same bytes from another thread (no thread-dependent state).
        let c = std::thread::spawn(|| suite_motion(3)).join().unwrap();
        assert_eq!(
            a.acc.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
            c.acc.iter().map(|v| v.to_bits()).collect::<Vec<_>>()
        );
    }
}
