//! Response spectra (Nigam-Jennings) and the intensity measures of a motion.
//!
//! # Oscillator
//! Relative displacement x of a linear SDOF of circular frequency ω = 2π/T and damping ratio ξ
//! under base acceleration a_g: ẍ + 2ξωẋ + ω²x = −a_g(t), at rest at t = 0. With a_g linear
//! between samples the step is exact for any Δt (Nigam & Jennings, BSSA 59(2), 1969;
//! coefficients in docs/PARAMETERS.md section 7):
//!
//! ```text
//! [x, ẋ]_{i+1} = A [x, ẋ]_i + B [a_g,i, a_g,i+1]
//! ```
//!
//! Sd(T) = max_i |x_i| (m), PSV = ω Sd (m/s), PSA = ω² Sd (m/s²). The peak is taken over the
//! samples (no inter-sample peak search), as in every standard code.
//!
//! # Cost
//! The recursion is sequential in time, so periods are processed in chunks of [`LANES`]
//! oscillators held as a structure of arrays and advanced together at each time step; the
//! compiler vectorises the lane loop and overlaps the dependency chains of the lanes. Measured
//! with `cargo bench -p generator --bench spectra` (see the crate report for the figure).
//!
//! # Precision
//! The closed-form B coefficients contain differences of terms of size 2ξ/(ω³Δt), which
//! cancel as ωΔt → 0 (relative error 6e-6 at T = 5 s, Δt = 1e-4 s). For ωΔt < 1 B is therefore
//! computed by 16-point Gauss-Legendre quadrature of the same exact integrals (error
//! ~ (ωΔt)^32/32!), so the recursion stays exact to rounding at any step, including the
//! vehicle's 1e-4 s.
//!
//! # Intensity measures (docs/METHOD.md section 7.2)
//! PSA, PSV, PSD = max over T = 0.05..5.00 s step 0.01 s (496 periods); SI = ∫ PSV dT and
//! ASI = ∫ PSA dT over T = 0.10..2.50 s by the trapezoid with step 0.01 s (241 periods, no 1/2.4
//! factor; SI in m, ASI in m/s); 5 % damping.
//!
//! This SI is **not** the SI that Japanese SI sensors report. Katayama's SI (Katayama, Sato
//! and Saito, 9th WCEE 1988) is (1/2.4 s) ∫_{0.1}^{2.5} Sv(T, h = 0.2) dT, a band-averaged
//! velocity at 20 % damping, in kine (cm/s). [`si_katayama`] computes it with the same
//! oscillator and period grid, Sv taken as the pseudo-velocity ω Sd; [`si_mean_kine`] puts
//! this module's SI on the same footing (SI / 2.4 s in kine), still at 5 % damping. At 20 %
//! damping the peaks are lower: the two numbers differ for the same motion and are not to be
//! compared or thresholded against each other.
//!
//! # Integration and baseline policy (PGV, PGD)
//! Velocity and displacement are cumulative trapezoids of the acceleration from rest,
//! v_0 = d_0 = 0, **without baseline correction**: the FEMA records are PEER-processed
//! (filtered, baseline-corrected) and the synthetic suite is high-pass filtered at generation, so
//! a further correction would only change the numbers against PEER's own integration; and the
//! deck IMs (PDV, PDD) use the same v_g, y_g as the deck motion (docs/METHOD.md section 2.2), so
//! ground and deck peaks stay comparable. For raw records (K-NET) a drift in PGD is the user's to
//! remove.

/// Number of oscillators advanced together (structure-of-arrays chunk width).
pub const LANES: usize = 8;

/// Default damping ratio of the IMs (5 %).
pub const ZETA_DEFAULT: f64 = 0.05;

/// Peak absolute value max_i |x_i| (0 for an empty slice).
pub fn peak_abs(x: &[f64]) -> f64 {
    x.iter().fold(0.0_f64, |m, v| m.max(v.abs()))
}

/// Below this ωΔt the B coefficients come from quadrature instead of the closed form, whose
/// terms of size 2ξ/(ω³Δt) cancel.
const SMALL_WDT: f64 = 1.0;

/// 16-point Gauss-Legendre nodes and weights on [-1, 1] (Newton on P_16, computed once).
fn gauss_legendre_16() -> &'static ([f64; 16], [f64; 16]) {
    static GL: std::sync::OnceLock<([f64; 16], [f64; 16])> = std::sync::OnceLock::new();
    GL.get_or_init(|| {
        const N: usize = 16;
        let mut x = [0.0; N];
        let mut wts = [0.0; N];
        for i in 0..N {
            let mut z = (std::f64::consts::PI * (i as f64 + 0.75) / (N as f64 + 0.5)).cos();
            let mut dp = 1.0;
            for _ in 0..100 {
                let (mut p0, mut p1) = (1.0, z);
                for k in 2..=N {
                    let kf = k as f64;
                    let p2 = ((2.0 * kf - 1.0) * z * p1 - (kf - 1.0) * p0) / kf;
                    p0 = p1;
                    p1 = p2;
                }
                dp = N as f64 * (z * p1 - p0) / (z * z - 1.0);
                let dz = p1 / dp;
                z -= dz;
                if dz.abs() < 1e-16 {
                    break;
                }
            }
            x[i] = z;
            wts[i] = 2.0 / ((1.0 - z * z) * dp * dp);
        }
        (x, wts)
    })
}

/// B coefficients as the integrals of the step's impulse response against the two linear
/// shape functions (u = time since the input sample, h = Δt):
/// B11 = −∫₀ʰ g(u) u/h du, B12 = −∫₀ʰ g(u)(1 − u/h) du, B21, B22 likewise with g'(u), where
/// g(u) = e^{−ξωu} sin(ω_d u)/ω_d. 16-point Gauss-Legendre: error ~ (ωh)^32/32! for ωh < 1.
fn b_by_quadrature(w: f64, xi: f64, h: f64) -> (f64, f64, f64, f64) {
    let wd = w * (1.0 - xi * xi).sqrt();
    let (nodes, weights) = gauss_legendre_16();
    let (mut b11, mut b12, mut b21, mut b22) = (0.0, 0.0, 0.0, 0.0);
    for (z, wt) in nodes.iter().zip(weights) {
        let u = 0.5 * h * (z + 1.0);
        let wq = 0.5 * h * wt;
        let e = (-xi * w * u).exp();
        let (sn, cs) = (wd * u).sin_cos();
        let g = e * sn / wd;
        let dg = e * (cs - xi * w / wd * sn);
        let (s1, s0) = (u / h, 1.0 - u / h);
        b11 -= wq * g * s1;
        b12 -= wq * g * s0;
        b21 -= wq * dg * s1;
        b22 -= wq * dg * s0;
    }
    (b11, b12, b21, b22)
}

/// Coefficients of one exact Nigam-Jennings step (docs/PARAMETERS.md section 7).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NjCoefficients {
    /// A11 = e (r s + c).
    pub a11: f64,
    /// A12 = e s / ω_d.
    pub a12: f64,
    /// A21 = −(ω/√(1−ξ²)) e s.
    pub a21: f64,
    /// A22 = e (c − r s).
    pub a22: f64,
    /// B11 (multiplies a_g,i in x).
    pub b11: f64,
    /// B12 (multiplies a_g,i+1 in x).
    pub b12: f64,
    /// B21 (multiplies a_g,i in ẋ).
    pub b21: f64,
    /// B22 (multiplies a_g,i+1 in ẋ).
    pub b22: f64,
}

impl NjCoefficients {
    /// Coefficients for circular frequency `omega` (rad/s, > 0), damping `zeta` (0 <= ξ < 1)
    /// and step `dt` (s, > 0).
    pub fn new(omega: f64, zeta: f64, dt: f64) -> NjCoefficients {
        let w = omega;
        let xi = zeta;
        let sq = (1.0 - xi * xi).sqrt();
        let wd = w * sq;
        let e = (-xi * w * dt).exp();
        let s = (wd * dt).sin();
        let c = (wd * dt).cos();
        let r = xi / sq;
        let crs = c - r * s;
        let (a11, a12, a21, a22) = (e * (r * s + c), e * s / wd, -(w / sq) * e * s, e * crs);
        if w * dt < SMALL_WDT {
            let (b11, b12, b21, b22) = b_by_quadrature(w, xi, dt);
            return NjCoefficients {
                a11,
                a12,
                a21,
                a22,
                b11,
                b12,
                b21,
                b22,
            };
        }
        let t1 = (2.0 * xi * xi - 1.0) / (w * w * dt);
        let t2 = 2.0 * xi / (w * w * w * dt);
        let wsc = wd * s + xi * w * c;
        NjCoefficients {
            a11,
            a12,
            a21,
            a22,
            b11: e * ((t1 + xi / w) * s / wd + (t2 + 1.0 / (w * w)) * c) - t2,
            b12: -e * (t1 * s / wd + t2 * c) - 1.0 / (w * w) + t2,
            b21: e * ((t1 + xi / w) * crs - (t2 + 1.0 / (w * w)) * wsc) + 1.0 / (w * w * dt),
            b22: -e * (t1 * crs - t2 * wsc) - 1.0 / (w * w * dt),
        }
    }

    /// One step: returns (x_{i+1}, ẋ_{i+1}) from (x_i, ẋ_i) and a_g,i, a_g,i+1.
    #[inline]
    pub fn step(&self, x: f64, v: f64, a0: f64, a1: f64) -> (f64, f64) {
        (
            self.a11 * x + self.a12 * v + self.b11 * a0 + self.b12 * a1,
            self.a21 * x + self.a22 * v + self.b21 * a0 + self.b22 * a1,
        )
    }
}

/// Relative response x_i, ẋ_i (m, m/s) of one SDOF (ω rad/s, ξ) at rest at t = 0 under a_g.
pub fn sdof_response(acc: &[f64], dt: f64, omega: f64, zeta: f64) -> (Vec<f64>, Vec<f64>) {
    let c = NjCoefficients::new(omega, zeta, dt);
    let n = acc.len();
    let mut x = Vec::with_capacity(n);
    let mut v = Vec::with_capacity(n);
    if n == 0 {
        return (x, v);
    }
    let (mut xi, mut vi) = (0.0, 0.0);
    x.push(xi);
    v.push(vi);
    for w in acc.windows(2) {
        (xi, vi) = c.step(xi, vi, w[0], w[1]);
        x.push(xi);
        v.push(vi);
    }
    (x, v)
}

/// One chunk of `L` oscillators, coefficients as a structure of arrays.
#[derive(Debug, Clone)]
struct Chunk<const L: usize> {
    a11: [f64; L],
    a12: [f64; L],
    a21: [f64; L],
    a22: [f64; L],
    b11: [f64; L],
    b12: [f64; L],
    b21: [f64; L],
    b22: [f64; L],
}

/// A plan of chunks `L` oscillators wide. [`SpectrumPlan`] is the `L` = [`LANES`] one; other
/// widths exist for the benchmark's width sweep.
#[doc(hidden)]
#[derive(Debug, Clone)]
pub struct LanePlan<const L: usize> {
    n: usize,
    chunks: Vec<Chunk<L>>,
}

impl<const L: usize> LanePlan<L> {
    /// Plan for `periods` (s, > 0) at step `dt` (s) and damping `zeta`.
    pub fn new(dt: f64, periods: &[f64], zeta: f64) -> Self {
        let mut chunks = Vec::with_capacity(periods.len().div_ceil(L));
        for group in periods.chunks(L) {
            let mut ch = Chunk {
                a11: [0.0; L],
                a12: [0.0; L],
                a21: [0.0; L],
                a22: [0.0; L],
                b11: [0.0; L],
                b12: [0.0; L],
                b21: [0.0; L],
                b22: [0.0; L],
            };
            for l in 0..L {
                // Padding lanes repeat the last period; their results are dropped.
                let t = group[l.min(group.len() - 1)];
                let c = NjCoefficients::new(2.0 * std::f64::consts::PI / t, zeta, dt);
                ch.a11[l] = c.a11;
                ch.a12[l] = c.a12;
                ch.a21[l] = c.a21;
                ch.a22[l] = c.a22;
                ch.b11[l] = c.b11;
                ch.b12[l] = c.b12;
                ch.b21[l] = c.b21;
                ch.b22[l] = c.b22;
            }
            chunks.push(ch);
        }
        LanePlan {
            n: periods.len(),
            chunks,
        }
    }

    /// Sd for each period of the plan.
    pub fn sd(&self, acc: &[f64]) -> Vec<f64> {
        let mut out = Vec::with_capacity(self.chunks.len() * L);
        for ch in &self.chunks {
            out.extend_from_slice(&run_chunk(ch, acc));
        }
        out.truncate(self.n);
        out
    }
}

/// Coefficients for a set of periods at one (dt, ξ), computed once and reused for every motion
/// of that time step.
#[derive(Debug, Clone)]
pub struct SpectrumPlan {
    dt: f64,
    zeta: f64,
    periods: Vec<f64>,
    lanes: LanePlan<LANES>,
}

impl SpectrumPlan {
    /// Plan for `periods` (s, > 0) at step `dt` (s) and damping `zeta`.
    pub fn new(dt: f64, periods: &[f64], zeta: f64) -> SpectrumPlan {
        SpectrumPlan {
            dt,
            zeta,
            periods: periods.to_vec(),
            lanes: LanePlan::new(dt, periods, zeta),
        }
    }

    /// Time step (s) the plan was built for.
    pub fn dt(&self) -> f64 {
        self.dt
    }

    /// Damping ratio.
    pub fn zeta(&self) -> f64 {
        self.zeta
    }

    /// Periods (s).
    pub fn periods(&self) -> &[f64] {
        &self.periods
    }

    /// Sd(T) = max_i |x_i(T)| (m) for each period of the plan; `acc` sampled at the plan's dt.
    pub fn sd(&self, acc: &[f64]) -> Vec<f64> {
        self.lanes.sd(acc)
    }
}

/// Advances one chunk through the whole record and returns its peaks.
#[inline(never)]
fn run_chunk<const L: usize>(ch: &Chunk<L>, acc: &[f64]) -> [f64; L] {
    let mut x = [0.0_f64; L];
    let mut v = [0.0_f64; L];
    let mut m = [0.0_f64; L];
    let c = ch.clone();
    for w in acc.windows(2) {
        let (a0, a1) = (w[0], w[1]);
        for l in 0..L {
            let nx = c.a11[l] * x[l] + c.a12[l] * v[l] + (c.b11[l] * a0 + c.b12[l] * a1);
            let nv = c.a21[l] * x[l] + c.a22[l] * v[l] + (c.b21[l] * a0 + c.b22[l] * a1);
            x[l] = nx;
            v[l] = nv;
            let ax = nx.abs();
            m[l] = if ax > m[l] { ax } else { m[l] };
        }
    }
    m
}

/// Peak |relative displacement| Sd(T) (m) for each period (exact piecewise-linear recursion).
pub fn sd_spectrum(acc: &[f64], dt: f64, periods: &[f64], zeta: f64) -> Vec<f64> {
    SpectrumPlan::new(dt, periods, zeta).sd(acc)
}

/// Period grid T_k = (k0 + k)/100 s, k = 0..=k1-k0 (exact hundredths, no accumulated rounding).
pub fn period_grid(k0: u32, k1: u32) -> Vec<f64> {
    (k0..=k1).map(|k| k as f64 / 100.0).collect()
}

/// The 241 SI periods, T = 0.10..2.50 s step 0.01 s.
pub fn si_periods() -> Vec<f64> {
    period_grid(10, 250)
}

/// The 496 peak-spectrum periods, T = 0.05..5.00 s step 0.01 s.
pub fn peak_periods() -> Vec<f64> {
    period_grid(5, 500)
}

/// Trapezoid ∫ y dT on a uniform grid of step `h`.
fn trapezoid(y: &[f64], h: f64) -> f64 {
    if y.len() < 2 {
        return 0.0;
    }
    h * (y.iter().sum::<f64>() - 0.5 * (y[0] + y[y.len() - 1]))
}

/// Step of the SI period grid, s.
pub const SI_STEP_S: f64 = 0.01;

/// How the values on a period grid are integrated over the period.
#[derive(Debug, Clone, PartialEq)]
pub enum Quadrature {
    /// Trapezoid on a uniform grid of step `h` (s): `h (Σ y − (y_0 + y_last)/2)`.
    Uniform(f64),
    /// `Σ w_j y_j` with one weight (s) per period, e.g. the trapezoid weights of a
    /// non-uniform grid.
    Weights(Vec<f64>),
}

/// The periods of a spectrum intensity and the quadrature over them.
#[derive(Debug, Clone, PartialEq)]
pub struct SiGrid {
    /// Periods, s (> 0, increasing).
    pub periods: Vec<f64>,
    /// The integral over the periods.
    pub quadrature: Quadrature,
}

impl SiGrid {
    /// The SI of the IMs: the 241 periods 0.10..2.50 s, trapezoid of step 0.01 s.
    pub fn housner() -> SiGrid {
        SiGrid {
            periods: si_periods(),
            quadrature: Quadrature::Uniform(SI_STEP_S),
        }
    }

    /// ∫ y dT of the values `y` on the grid's periods.
    pub fn integral(&self, y: &[f64]) -> f64 {
        match &self.quadrature {
            Quadrature::Uniform(h) => trapezoid(y, *h),
            Quadrature::Weights(w) => w.iter().zip(y).map(|(w, y)| w * y).sum(),
        }
    }
}

/// Running spectrum intensity on `grid` after each sample k of `acc` (m/s², step `dt` s):
/// SI_k = ∫ ω Sd_k(T) dT (m) with Sd_k(T) = max |x(T)| over the samples `start..=k` (0 before
/// `start`; the oscillators run from rest at sample 0), damping `zeta`. Non-decreasing; one
/// value per sample.
///
/// On [`SiGrid::housner`] with `start` = 0 its last value is [`si`], the SI of the IMs,
/// bit for bit: the recursion groups its terms as the spectrum's oscillator loop does, so
/// the peaks are the same bits, and the integral is the same trapezoid.
pub fn running_si(acc: &[f64], dt: f64, grid: &SiGrid, zeta: f64, start: usize) -> Vec<f64> {
    let w: Vec<f64> = grid
        .periods
        .iter()
        .map(|t| 2.0 * std::f64::consts::PI / t)
        .collect();
    let c: Vec<NjCoefficients> = w
        .iter()
        .map(|&w| NjCoefficients::new(w, zeta, dt))
        .collect();
    let n = w.len();
    let (mut x, mut v, mut m) = (vec![0.0; n], vec![0.0; n], vec![0.0_f64; n]);
    let mut psv = vec![0.0; n];
    let mut out = Vec::with_capacity(acc.len());
    for k in 0..acc.len() {
        if k > 0 {
            let (a0, a1) = (acc[k - 1], acc[k]);
            for (j, c) in c.iter().enumerate() {
                // the grouping of `run_chunk`, so that the peaks are the same bits
                let nx = c.a11 * x[j] + c.a12 * v[j] + (c.b11 * a0 + c.b12 * a1);
                let nv = c.a21 * x[j] + c.a22 * v[j] + (c.b21 * a0 + c.b22 * a1);
                x[j] = nx;
                v[j] = nv;
            }
        }
        if k >= start {
            for j in 0..n {
                let ax = x[j].abs();
                if ax > m[j] {
                    m[j] = ax;
                }
                psv[j] = w[j] * m[j];
            }
        }
        out.push(grid.integral(&psv));
    }
    out
}

/// Housner spectrum intensity SI = ∫_{0.1}^{2.5} PSV(T, ξ) dT (m), trapezoid on the 241-period
/// grid, no 1/2.4 factor: the last value of [`running_si`] on [`SiGrid::housner`].
pub fn si(acc: &[f64], dt: f64, zeta: f64) -> f64 {
    running_si(acc, dt, &SiGrid::housner(), zeta, 0)
        .last()
        .copied()
        .unwrap_or(0.0)
}

/// Damping ratio of Katayama's SI, the SI of Japanese SI sensors: h = 0.2.
pub const KATAYAMA_ZETA: f64 = 0.2;

/// Width of the SI period band, 2.5 s - 0.1 s = 2.4 s: Katayama's SI divides the integral by it.
pub const SI_BAND_S: f64 = 2.4;

/// Katayama's SI in **kine** (cm/s): (1/2.4 s) ∫_{0.1}^{2.5} PSV(T, h = 0.2) dT × 100, with the
/// oscillator, the 241-period grid and the trapezoid of [`si`].
pub fn si_katayama(acc: &[f64], dt: f64) -> f64 {
    si(acc, dt, KATAYAMA_ZETA) / SI_BAND_S * 100.0
}

/// This module's SI (m, 5 % damping) as a band-averaged pseudo-velocity in **kine**:
/// SI / 2.4 s × 100. Same damping as the SI: not Katayama's SI (see the module docs).
pub fn si_mean_kine(si_m: f64) -> f64 {
    si_m / SI_BAND_S * 100.0
}

/// The 8 intensity measures of one motion (SI units). Applied to ground motion they are PGA,
/// PGV, PGD, PSA, PSV, PSD, SI, ASI; applied to absolute deck motion, PDA, PDV, PDD and the
/// deck spectral values: the paper's 16 IMs.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct Ims {
    /// Peak acceleration (m/s²).
    pub pga: f64,
    /// Peak velocity (m/s).
    pub pgv: f64,
    /// Peak displacement (m).
    pub pgd: f64,
    /// Peak pseudo-spectral acceleration over T = 0.05..5.00 s (m/s²).
    pub psa: f64,
    /// Peak pseudo-spectral velocity over T = 0.05..5.00 s (m/s).
    pub psv: f64,
    /// Peak spectral displacement over T = 0.05..5.00 s (m).
    pub psd: f64,
    /// Spectrum intensity ∫ PSV dT over 0.10..2.50 s (m).
    pub si: f64,
    /// Acceleration spectrum intensity ∫ PSA dT over 0.10..2.50 s (m/s).
    pub asi: f64,
}

impl Ims {
    /// Names of the 8 fields in order, for tables.
    pub const NAMES: [&'static str; 8] = ["pga", "pgv", "pgd", "psa", "psv", "psd", "si", "asi"];
    /// Units of the 8 fields in order.
    pub const UNITS: [&'static str; 8] = ["m/s2", "m/s", "m", "m/s2", "m/s", "m", "m", "m/s"];

    /// The 8 values in the order of [`Ims::NAMES`].
    pub fn values(&self) -> [f64; 8] {
        [
            self.pga, self.pgv, self.pgd, self.psa, self.psv, self.psd, self.si, self.asi,
        ]
    }

    /// Every IM multiplied by `c` (the IMs of a linear system scale with the input).
    pub fn scaled(&self, c: f64) -> Ims {
        let v = self.values().map(|x| x * c.abs());
        Ims {
            pga: v[0],
            pgv: v[1],
            pgd: v[2],
            psa: v[3],
            psv: v[4],
            psd: v[5],
            si: v[6],
            asi: v[7],
        }
    }
}

/// Spectral IMs (PSA, PSV, PSD, SI, ASI) of an acceleration history; the peaks are left 0.
fn spectral_ims(acc: &[f64], dt: f64, zeta: f64) -> Ims {
    let t = peak_periods();
    let sd = sd_spectrum(acc, dt, &t, zeta);
    let mut out = Ims::default();
    let mut psv = Vec::with_capacity(t.len());
    let mut psa = Vec::with_capacity(t.len());
    for (ti, d) in t.iter().zip(&sd) {
        let w = 2.0 * std::f64::consts::PI / ti;
        psv.push(w * d);
        psa.push(w * w * d);
    }
    out.psd = peak_abs(&sd);
    out.psv = peak_abs(&psv);
    out.psa = peak_abs(&psa);
    // SI grid T = 0.10..2.50 is indices 5..=245 of the 0.05..5.00 grid.
    out.si = trapezoid(&psv[5..=245], SI_STEP_S);
    out.asi = trapezoid(&psa[5..=245], SI_STEP_S);
    out
}

/// Cumulative trapezoid y_i = Σ (x_{k-1} + x_k) dt / 2, y_0 = 0.
pub fn integrate(x: &[f64], dt: f64) -> Vec<f64> {
    let mut y = Vec::with_capacity(x.len());
    let mut s = 0.0;
    if let Some(&x0) = x.first() {
        y.push(0.0);
        let mut prev = x0;
        for &xi in &x[1..] {
            s += 0.5 * (prev + xi) * dt;
            y.push(s);
            prev = xi;
        }
    }
    y
}

/// The 8 IMs of a ground acceleration history (m/s², step dt s) at 5 % damping; PGV and PGD by
/// the integration policy of the module docs.
pub fn ims(acc: &[f64], dt: f64) -> Ims {
    ims_with_zeta(acc, dt, ZETA_DEFAULT)
}

/// [`ims`] at another damping ratio.
pub fn ims_with_zeta(acc: &[f64], dt: f64, zeta: f64) -> Ims {
    let v = integrate(acc, dt);
    let d = integrate(&v, dt);
    let mut out = spectral_ims(acc, dt, zeta);
    out.pga = peak_abs(acc);
    out.pgv = peak_abs(&v);
    out.pgd = peak_abs(&d);
    out
}

/// The 8 deck IMs (PDA, PDV, PDD and the spectral values of the absolute deck acceleration),
/// from absolute deck acceleration, velocity and displacement at step dt, 5 % damping.
pub fn ims_deck(acc: &[f64], vel: &[f64], disp: &[f64], dt: f64) -> Ims {
    let mut out = spectral_ims(acc, dt, ZETA_DEFAULT);
    out.pga = peak_abs(acc);
    out.pgv = peak_abs(vel);
    out.pgd = peak_abs(disp);
    out
}

/// Arias intensity I_a = π/(2g) ∫ a² dt (m/s), trapezoid.
pub fn arias_intensity(acc: &[f64], dt: f64) -> f64 {
    let sq: Vec<f64> = acc.iter().map(|a| a * a).collect();
    std::f64::consts::PI / (2.0 * crate::units::G) * trapezoid(&sq, dt)
}

/// Time (s) at which the normalised cumulative Arias intensity first reaches each fraction
/// `p` (0..1), linear interpolation between samples.
pub fn arias_times(acc: &[f64], dt: f64, fractions: &[f64]) -> Vec<f64> {
    let sq: Vec<f64> = acc.iter().map(|a| a * a).collect();
    let cum = integrate(&sq, dt);
    let total = cum.last().copied().unwrap_or(0.0);
    fractions
        .iter()
        .map(|&p| {
            if total <= 0.0 {
                return 0.0;
            }
            let target = p * total;
            match cum.iter().position(|&c| c >= target) {
                Some(0) | None => 0.0,
                Some(i) => {
                    let (c0, c1) = (cum[i - 1], cum[i]);
                    let w = if c1 > c0 {
                        (target - c0) / (c1 - c0)
                    } else {
                        0.0
                    };
                    (i as f64 - 1.0 + w) * dt
                }
            }
        })
        .collect()
}

/// Significant duration D5-95 = t(95 % I_a) − t(5 % I_a) (s).
pub fn significant_duration(acc: &[f64], dt: f64) -> f64 {
    let t = arias_times(acc, dt, &[0.05, 0.95]);
    t[1] - t[0]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grids_have_the_specified_sizes() {
        assert_eq!(si_periods().len(), 241);
        assert_eq!(peak_periods().len(), 496);
        assert_eq!(peak_periods()[5], si_periods()[0]);
        assert_eq!(peak_periods()[245], si_periods()[240]);
    }

    #[test]
    fn chunked_plan_matches_single_oscillator() {
        let dt = 0.01;
        let acc: Vec<f64> = (0..500)
            .map(|i| ((i as f64) * 0.37).sin() * (i % 7) as f64)
            .collect();
        let periods = [0.1, 0.33, 0.5, 0.77, 1.0, 1.5, 2.0, 3.0, 4.0, 5.0, 0.05];
        let sd = sd_spectrum(&acc, dt, &periods, 0.05);
        for (t, s) in periods.iter().zip(&sd) {
            let (x, _) = sdof_response(&acc, dt, 2.0 * std::f64::consts::PI / t, 0.05);
            assert!((peak_abs(&x) - s).abs() <= 1e-14 * s.max(1e-30), "T = {t}");
        }
    }

    #[test]
    fn trapezoid_and_integrate() {
        assert!((trapezoid(&[1.0, 2.0, 3.0], 0.5) - 2.0).abs() < 1e-15);
        let y = integrate(&[1.0, 1.0, 1.0], 0.1);
        assert!((y[2] - 0.2).abs() < 1e-15);
    }

    #[test]
    fn arias_of_constant_signal() {
        let a = vec![2.0; 1001];
        let ia = arias_intensity(&a, 0.01);
        assert!((ia - std::f64::consts::PI / (2.0 * 9.80665) * 4.0 * 10.0).abs() < 1e-9);
        let d = significant_duration(&a, 0.01);
        assert!((d - 9.0).abs() < 0.011, "{d}");
    }
}
