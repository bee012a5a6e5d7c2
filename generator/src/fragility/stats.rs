//! Small statistics kit: the standard normal distribution, sample moments, a Nelder-Mead
//! minimiser and percentiles. Everything is deterministic and allocation-light.

use std::f64::consts::{PI, SQRT_2};

/// Standard normal cumulative distribution Phi(x) = erfc(-x/sqrt 2)/2 (libm, full f64 accuracy).
pub fn norm_cdf(x: f64) -> f64 {
    0.5 * libm::erfc(-x / SQRT_2)
}

/// Natural log of Phi(x), accurate far in the lower tail (asymptotic series below x = -30).
pub fn ln_norm_cdf(x: f64) -> f64 {
    if x > -30.0 {
        norm_cdf(x).ln()
    } else {
        // Mills ratio: Phi(x) ~ phi(x)/|x| (1 - 1/x² + 3/x⁴)
        let x2 = x * x;
        -0.5 * x2 - (-x).ln() - 0.5 * (2.0 * PI).ln() + (1.0 - 1.0 / x2 + 3.0 / (x2 * x2)).ln()
    }
}

/// Standard normal density phi(x).
pub fn norm_pdf(x: f64) -> f64 {
    (-0.5 * x * x).exp() / (2.0 * PI).sqrt()
}

/// Inverse of the standard normal CDF, Phi^-1(p) for 0 < p < 1.
///
/// Acklam's rational approximation (relative error 1.15e-9) refined by one Halley step on
/// `norm_cdf`, which brings it to about 1e-15. Returns -inf/+inf at 0/1 and NaN outside [0, 1].
pub fn norm_ppf(p: f64) -> f64 {
    if !(0.0..=1.0).contains(&p) {
        return f64::NAN;
    }
    if p == 0.0 {
        return f64::NEG_INFINITY;
    }
    if p == 1.0 {
        return f64::INFINITY;
    }
    const A: [f64; 6] = [
        -3.969_683_028_665_376e1,
        2.209_460_984_245_205e2,
        -2.759_285_104_469_687e2,
        1.383_577_518_672_69e2,
        -3.066_479_806_614_716e1,
        2.506_628_277_459_239,
    ];
    const B: [f64; 5] = [
        -5.447_609_879_822_406e1,
        1.615_858_368_580_409e2,
        -1.556_989_798_598_866e2,
        6.680_131_188_771_972e1,
        -1.328_068_155_288_572e1,
    ];
    const C: [f64; 6] = [
        -7.784_894_002_430_293e-3,
        -3.223_964_580_411_365e-1,
        -2.400_758_277_161_838,
        -2.549_732_539_343_734,
        4.374_664_141_464_968,
        2.938_163_982_698_783,
    ];
    const D: [f64; 4] = [
        7.784_695_709_041_462e-3,
        3.224_671_290_700_398e-1,
        2.445_134_137_142_996,
        3.754_408_661_907_416,
    ];
    let p_low = 0.02425;
    let x = if p < p_low {
        let q = (-2.0 * p.ln()).sqrt();
        (((((C[0] * q + C[1]) * q + C[2]) * q + C[3]) * q + C[4]) * q + C[5])
            / ((((D[0] * q + D[1]) * q + D[2]) * q + D[3]) * q + 1.0)
    } else if p <= 1.0 - p_low {
        let q = p - 0.5;
        let r = q * q;
        (((((A[0] * r + A[1]) * r + A[2]) * r + A[3]) * r + A[4]) * r + A[5]) * q
            / (((((B[0] * r + B[1]) * r + B[2]) * r + B[3]) * r + B[4]) * r + 1.0)
    } else {
        let q = (-2.0 * (1.0 - p).ln()).sqrt();
        -(((((C[0] * q + C[1]) * q + C[2]) * q + C[3]) * q + C[4]) * q + C[5])
            / ((((D[0] * q + D[1]) * q + D[2]) * q + D[3]) * q + 1.0)
    };
    // one Halley step
    let e = norm_cdf(x) - p;
    let u = e * (2.0 * PI).sqrt() * (0.5 * x * x).exp();
    x - u / (1.0 + 0.5 * x * u)
}

/// Arithmetic mean; NaN for an empty slice.
pub fn mean(x: &[f64]) -> f64 {
    x.iter().sum::<f64>() / x.len() as f64
}

/// Sample standard deviation with the n-1 denominator; NaN for fewer than two values.
pub fn sample_std(x: &[f64]) -> f64 {
    if x.len() < 2 {
        return f64::NAN;
    }
    let m = mean(x);
    (x.iter().map(|v| (v - m) * (v - m)).sum::<f64>() / (x.len() - 1) as f64).sqrt()
}

/// Coefficient of variation: sample standard deviation (n-1) over the mean.
pub fn cv(x: &[f64]) -> f64 {
    sample_std(x) / mean(x)
}

/// Percentile by linear interpolation between order statistics (the "type 7" definition of
/// Hyndman & Fan 1996, the default of R and numpy). `q` in [0, 1]. Sorts a copy.
pub fn percentile(x: &[f64], q: f64) -> f64 {
    if x.is_empty() {
        return f64::NAN;
    }
    let mut v: Vec<f64> = x.to_vec();
    v.sort_by(f64::total_cmp);
    let h = (v.len() - 1) as f64 * q.clamp(0.0, 1.0);
    let lo = h.floor() as usize;
    let hi = h.ceil() as usize;
    v[lo] + (h - lo as f64) * (v[hi] - v[lo])
}

/// Nelder-Mead simplex minimisation of `f` in two dimensions, standard coefficients
/// (reflection 1, expansion 2, contraction 1/2, shrink 1/2). Stops when the simplex's function
/// spread falls below `ftol` or after `max_iter` iterations. Returns the best point and value.
pub fn nelder_mead_2d(
    mut f: impl FnMut([f64; 2]) -> f64,
    start: [f64; 2],
    step: [f64; 2],
    ftol: f64,
    max_iter: usize,
) -> ([f64; 2], f64) {
    let mut s = [
        start,
        [start[0] + step[0], start[1]],
        [start[0], start[1] + step[1]],
    ];
    let mut v = [f(s[0]), f(s[1]), f(s[2])];
    let order = |s: &mut [[f64; 2]; 3], v: &mut [f64; 3]| {
        let mut idx = [0usize, 1, 2];
        idx.sort_by(|&a, &b| v[a].total_cmp(&v[b]));
        *s = [s[idx[0]], s[idx[1]], s[idx[2]]];
        *v = [v[idx[0]], v[idx[1]], v[idx[2]]];
    };
    for _ in 0..max_iter {
        order(&mut s, &mut v);
        if (v[2] - v[0]).abs() <= ftol * (1.0 + v[0].abs()) {
            break;
        }
        let c = [(s[0][0] + s[1][0]) / 2.0, (s[0][1] + s[1][1]) / 2.0];
        let at = |t: f64| [c[0] + t * (s[2][0] - c[0]), c[1] + t * (s[2][1] - c[1])];
        let xr = at(-1.0);
        let fr = f(xr);
        if fr < v[0] {
            let xe = at(-2.0);
            let fe = f(xe);
            if fe < fr {
                s[2] = xe;
                v[2] = fe;
            } else {
                s[2] = xr;
                v[2] = fr;
            }
        } else if fr < v[1] {
            s[2] = xr;
            v[2] = fr;
        } else {
            let (xc, fc) = if fr < v[2] {
                let x = at(-0.5);
                (x, f(x))
            } else {
                let x = at(0.5);
                (x, f(x))
            };
            if fc < v[2].min(fr) {
                s[2] = xc;
                v[2] = fc;
            } else {
                for i in 1..3 {
                    s[i] = [(s[0][0] + s[i][0]) / 2.0, (s[0][1] + s[i][1]) / 2.0];
                    v[i] = f(s[i]);
                }
            }
        }
    }
    order(&mut s, &mut v);
    (s[0], v[0])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cdf_matches_tabulated_values() {
        // Abramowitz & Stegun table 26.1
        assert!((norm_cdf(0.0) - 0.5).abs() < 1e-15);
        assert!((norm_cdf(1.0) - 0.841_344_746_068_543).abs() < 1e-12);
        assert!((norm_cdf(-1.96) - 0.024_997_895_148_220).abs() < 1e-12);
        assert!((norm_cdf(3.0) - 0.998_650_101_968_370).abs() < 1e-12);
    }

    #[test]
    fn ppf_inverts_cdf_everywhere() {
        for i in 1..2000 {
            let p = i as f64 / 2000.0;
            let x = norm_ppf(p);
            assert!(
                (norm_cdf(x) - p).abs() < 1e-14 * p.max(1e-3) * 1e3,
                "p = {p}"
            );
        }
        for p in [1e-12, 1e-8, 1e-5, 1.0 - 1e-9] {
            let x = norm_ppf(p);
            assert!(
                ((norm_cdf(x) - p) / p.min(1.0 - p)).abs() < 1e-6,
                "tail p = {p}"
            );
        }
        assert!((norm_ppf(0.975) - 1.959_963_984_540_054).abs() < 1e-12);
        assert!(norm_ppf(-0.1).is_nan());
    }

    #[test]
    fn ln_cdf_is_continuous_across_the_switch() {
        let a = ln_norm_cdf(-30.0 + 1e-9);
        let b = ln_norm_cdf(-30.0 - 1e-9);
        assert!((a - b).abs() < 1e-6 * a.abs(), "{a} vs {b}");
        assert!(ln_norm_cdf(-40.0).is_finite());
    }

    #[test]
    fn sample_moments() {
        let x = [2.0, 4.0, 4.0, 4.0, 5.0, 5.0, 7.0, 9.0];
        assert!((mean(&x) - 5.0).abs() < 1e-15);
        // population sd is 2; sample sd = 2 sqrt(8/7)
        assert!((sample_std(&x) - 2.0 * (8.0f64 / 7.0).sqrt()).abs() < 1e-14);
        assert!(sample_std(&[1.0]).is_nan());
        assert!((percentile(&[1.0, 2.0, 3.0, 4.0], 0.5) - 2.5).abs() < 1e-15);
        assert!((percentile(&[4.0, 1.0, 3.0, 2.0], 1.0) - 4.0).abs() < 1e-15);
    }

    #[test]
    fn nelder_mead_finds_rosenbrock_minimum() {
        let (x, v) = nelder_mead_2d(
            |p| (1.0 - p[0]).powi(2) + 100.0 * (p[1] - p[0] * p[0]).powi(2),
            [-1.2, 1.0],
            [0.1, 0.1],
            1e-14,
            5000,
        );
        assert!(v < 1e-8, "{v}");
        assert!(
            (x[0] - 1.0).abs() < 1e-3 && (x[1] - 1.0).abs() < 1e-3,
            "{x:?}"
        );
    }
}
