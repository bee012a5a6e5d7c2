//! Lognormal derailment fragility at one bridge frequency, and the standard normal helpers.
//!
//! `p_f(SI) = Φ((ln SI - ln α)/β)` (docs/METHOD.md section 8.1), with `ln α`, `β` interpolated
//! linearly in the bridge frequency `f` between the two neighbouring table entries
//! ([`Fragility::at`]); a frequency outside the table's range is an error, never an extrapolation.
//!
//! Per-sample alarms do not evaluate `Φ`: a level `p` becomes, once, the SI threshold
//! `SI_p = α exp(β Φ⁻¹(p))` ([`Fragility::si_at_probability`]), and the stream compares integer
//! SI sums with it. `Φ` (libm `erfc`, f64) runs only at a crossing or a report.
//!
//! Accuracy: `Φ` via `erfc` is good to ~1e-16; `Φ⁻¹` (Acklam's rational approximation,
//! relative error 1.15e-9, refined by one Halley step) to ~1e-15. The p_f error is then
//! dominated by the SI error: `|Δp_f| <= φ(0) |Δ ln SI| / β ≈ 0.4 |ΔSI/SI| / β`, i.e. below
//! 0.001 whenever the SI error is below 0.25 % · β. Tested on the 44 real records against
//! `Φ((ln SI_f64 - ln α)/β)` with α, β interpolated in f64: worst 5e-6 ([`PF_ABS_BOUND`] =
//! 0.001).

use crate::error::Error;
use crate::table::Table;

/// Tested bound on |p_f(firmware) - p_f(f64)|.
pub const PF_ABS_BOUND: f64 = 1e-3;

/// Standard normal CDF `Φ(z) = erfc(-z/√2)/2`.
pub fn normal_cdf(z: f64) -> f64 {
    0.5 * libm::erfc(-z * core::f64::consts::FRAC_1_SQRT_2)
}

/// Standard normal quantile `Φ⁻¹(p)` for 0 < p < 1 (NaN outside): Acklam's algorithm plus
/// one Halley refinement step.
pub fn normal_quantile(p: f64) -> f64 {
    if !(p > 0.0 && p < 1.0) {
        return f64::NAN;
    }
    const A: [f64; 6] = [
        -3.969683028665376e+01,
        2.209460984245205e+02,
        -2.759285104469687e+02,
        1.383_577_518_672_69e2,
        -3.066479806614716e+01,
        2.506628277459239e+00,
    ];
    const B: [f64; 5] = [
        -5.447609879822406e+01,
        1.615858368580409e+02,
        -1.556989798598866e+02,
        6.680131188771972e+01,
        -1.328068155288572e+01,
    ];
    const C: [f64; 6] = [
        -7.784894002430293e-03,
        -3.223964580411365e-01,
        -2.400758277161838e+00,
        -2.549732539343734e+00,
        4.374664141464968e+00,
        2.938163982698783e+00,
    ];
    const D: [f64; 4] = [
        7.784695709041462e-03,
        3.224671290700398e-01,
        2.445134137142996e+00,
        3.754408661907416e+00,
    ];
    let [a0, a1, a2, a3, a4, a5] = A;
    let [b0, b1, b2, b3, b4] = B;
    let [c0, c1, c2, c3, c4, c5] = C;
    let [d0, d1, d2, d3] = D;
    let p_low = 0.02425;
    let x = if p < p_low {
        let q = libm::sqrt(-2.0 * libm::log(p));
        (((((c0 * q + c1) * q + c2) * q + c3) * q + c4) * q + c5)
            / ((((d0 * q + d1) * q + d2) * q + d3) * q + 1.0)
    } else if p <= 1.0 - p_low {
        let q = p - 0.5;
        let r = q * q;
        (((((a0 * r + a1) * r + a2) * r + a3) * r + a4) * r + a5) * q
            / (((((b0 * r + b1) * r + b2) * r + b3) * r + b4) * r + 1.0)
    } else {
        let q = libm::sqrt(-2.0 * libm::log(1.0 - p));
        -(((((c0 * q + c1) * q + c2) * q + c3) * q + c4) * q + c5)
            / ((((d0 * q + d1) * q + d2) * q + d3) * q + 1.0)
    };
    // Halley step on Φ(x) - p.
    let e = normal_cdf(x) - p;
    let u = e * libm::sqrt(2.0 * core::f64::consts::PI) * libm::exp(0.5 * x * x);
    x - u / (1.0 + 0.5 * x * u)
}

/// Lognormal fragility parameters at one bridge frequency.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Fragility {
    /// ln α, α the median critical SI in m.
    pub ln_alpha: f64,
    /// β, the logarithmic standard deviation (> 0).
    pub beta: f64,
}

/// Where a frequency lies in a table: the entries around it and the weight of the upper one.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bracket {
    /// Index of the lower entry.
    pub lower: usize,
    /// Index of the upper entry (equal to `lower` at the first entry).
    pub upper: usize,
    /// Weight of the upper entry, `u = (f - f_lower)/(f_upper - f_lower)` (0 at the first entry).
    pub u: f64,
}

/// Tolerance (Hz) within which a frequency equals the table's first frequency.
pub const FIRST_ENTRY_TOL_HZ: f64 = 1e-9;

impl Fragility {
    /// The entries around `f_hz`: the first entry within [`FIRST_ENTRY_TOL_HZ`], else the first
    /// interval `[f_i, f_i+1]` (inclusive) holding it; `FrequencyOutsideTable` outside
    /// `[f_first, f_last]` or for a non-finite `f_hz`.
    pub fn bracket(table: &Table, f_hz: f64) -> Result<Bracket, Error> {
        let e = &table.entries;
        let first = e.first().ok_or(Error::TableEntries)?;
        if !f_hz.is_finite() {
            return Err(Error::FrequencyOutsideTable);
        }
        if (f_hz - f64::from(first.f_hz)).abs() <= FIRST_ENTRY_TOL_HZ {
            return Ok(Bracket {
                lower: 0,
                upper: 0,
                u: 0.0,
            });
        }
        for (i, pair) in e.windows(2).enumerate() {
            if let [lo, hi] = pair {
                let (f0, f1) = (f64::from(lo.f_hz), f64::from(hi.f_hz));
                if f_hz >= f0 && f_hz <= f1 {
                    return Ok(Bracket {
                        lower: i,
                        upper: i.saturating_add(1),
                        u: (f_hz - f0) / (f1 - f0),
                    });
                }
            }
        }
        Err(Error::FrequencyOutsideTable)
    }

    /// Interpolates `ln α` and `β` linearly in `f_hz` between the table entries around it
    /// ([`Fragility::bracket`]). Exact at a table frequency; `FrequencyOutsideTable` outside
    /// `[f_first, f_last]`.
    pub fn at(table: &Table, f_hz: f64) -> Result<Self, Error> {
        let b = Self::bracket(table, f_hz)?;
        let e = &table.entries;
        let lo = e.get(b.lower).ok_or(Error::TableEntries)?;
        if b.upper == b.lower {
            return Ok(Self::from_entry(lo.ln_alpha, lo.beta));
        }
        let hi = e.get(b.upper).ok_or(Error::TableEntries)?;
        let u = b.u;
        let la = f64::from(lo.ln_alpha) + u * f64::from(hi.ln_alpha - lo.ln_alpha);
        let beta = f64::from(lo.beta) + u * (f64::from(hi.beta) - f64::from(lo.beta));
        Ok(Self { ln_alpha: la, beta })
    }

    fn from_entry(ln_alpha: f32, beta: f32) -> Self {
        Self {
            ln_alpha: f64::from(ln_alpha),
            beta: f64::from(beta),
        }
    }

    /// `p_f = Φ((ln SI - ln α)/β)`; 0 for SI <= 0 (or NaN).
    pub fn probability(&self, si_m: f64) -> f64 {
        if si_m.is_nan() || si_m <= 0.0 {
            return 0.0;
        }
        normal_cdf((libm::log(si_m) - self.ln_alpha) / self.beta)
    }

    /// `SI_p = α exp(β Φ⁻¹(p))`, m: the SI at which `p_f` reaches `p` (0 < p < 1).
    pub fn si_at_probability(&self, p: f64) -> f64 {
        libm::exp(self.ln_alpha + self.beta * normal_quantile(p))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Known values of Φ (Abramowitz & Stegun table 26.1).
    #[test]
    fn cdf_and_quantile_known_values() {
        assert!((normal_cdf(0.0) - 0.5).abs() < 1e-15);
        assert!((normal_cdf(1.0) - 0.841_344_746_068_543).abs() < 1e-12);
        assert!((normal_cdf(-1.959_963_984_540_054) - 0.025).abs() < 1e-12);
        assert!((normal_quantile(0.975) - 1.959_963_984_540_054).abs() < 1e-12);
        assert!((normal_quantile(0.1) + 1.281_551_565_544_6).abs() < 1e-9);
        assert!(normal_quantile(0.0).is_nan());
        assert!(normal_quantile(1.0).is_nan());
        for i in 1..1000 {
            let p = i as f64 / 1000.0;
            assert!((normal_cdf(normal_quantile(p)) - p).abs() < 1e-14, "p={p}");
        }
        for &p in &[1e-10, 1e-5, 1.0 - 1e-5] {
            assert!(
                (normal_cdf(normal_quantile(p)) / p - 1.0).abs() < 1e-9,
                "p={p}"
            );
        }
    }

    #[test]
    fn bracket_finds_the_entries_around_f_and_at_interpolates_there() {
        use crate::table::Entry;
        let mut entries = crate::heapless::Vec::new();
        for (f_hz, ln_alpha, beta) in [(1.0f32, -1.0f32, 0.3f32), (2.0, -0.5, 0.4), (4.0, 0.5, 0.2)]
        {
            let e = Entry {
                f_hz,
                ln_alpha,
                beta,
                n_records: 22,
                n_censored: 0,
                mean_si_l_m: 1.0,
            };
            entries.push(e).unwrap();
        }
        let t = Table::invented(entries);
        let br = |lower, upper, u| Ok(Bracket { lower, upper, u });
        assert_eq!(Fragility::bracket(&t, 1.0), br(0, 0, 0.0));
        assert_eq!(Fragility::bracket(&t, 1.0 + 1e-10), br(0, 0, 0.0));
        assert_eq!(Fragility::bracket(&t, 2.0), br(0, 1, 1.0));
        assert_eq!(Fragility::bracket(&t, 3.0), br(1, 2, 0.5));
        assert_eq!(Fragility::bracket(&t, 4.0), br(1, 2, 1.0));
        // halfway between 2 and 4 Hz: the means of the two entries
        let fr = Fragility::at(&t, 3.0).unwrap();
        assert_eq!(fr.ln_alpha, 0.0);
        assert!((fr.beta - 0.3).abs() < 1e-7, "{}", fr.beta);
        assert_eq!(Fragility::at(&t, 2.0).unwrap().ln_alpha, -0.5);
        for f in [0.999, 4.001, f64::NAN, f64::INFINITY] {
            assert_eq!(Fragility::bracket(&t, f), Err(Error::FrequencyOutsideTable));
            assert_eq!(Fragility::at(&t, f), Err(Error::FrequencyOutsideTable));
        }
    }

    #[test]
    fn threshold_and_probability_are_inverse() {
        let fr = Fragility {
            ln_alpha: (0.35f64).ln(),
            beta: 0.4,
        };
        assert!((fr.probability(0.35) - 0.5).abs() < 1e-15);
        for &p in &[0.01, 0.1, 0.5, 0.9] {
            assert!((fr.probability(fr.si_at_probability(p)) - p).abs() < 1e-12);
        }
        assert_eq!(fr.probability(0.0), 0.0);
        assert_eq!(fr.probability(f64::NAN), 0.0);
    }
}
