//! Lognormal fragility of the critical intensity measure (docs/METHOD.md section 8).
//!
//! For one bridge frequency the campaign yields, per record, the deck SI at the critical state
//! (`SI_L,i`), or, when a record never derails up to the PGA cap, a right-censored value (the
//! SI at the cap: the true critical SI is larger). The fragility is
//! `p_f(SI) = Phi((ln SI - ln alpha) / beta)`.
//!
//! * Moment estimate (the paper's): `ln alpha = mean(ln SI_L,i)`,
//!   `beta = std_{n-1}(ln SI_L,i)` over the uncensored records.
//! * Maximum likelihood with right censoring: maximise
//!   `sum_obs [ln phi(z_i) - ln beta - ln x_i] + sum_cens ln(1 - Phi(z_j))`,
//!   `z = (ln x - ln alpha)/beta`, over `(ln alpha, ln beta)` with Nelder-Mead started at the
//!   moment estimate. Without censored records it equals the moment estimate except that beta
//!   uses the `n` (not `n-1`) denominator, the ML value.
//! * Bootstrap: records resampled with replacement (censoring status kept), refitted
//!   `n_boot` times with a ChaCha8 generator seeded from the caller's seed, percentile bands.

pub mod stats;

use crate::fragility::stats::{
    ln_norm_cdf, mean, nelder_mead_2d, norm_cdf, percentile, sample_std,
};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

/// One record's critical intensity at one bridge frequency.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Observation {
    /// The intensity (SI in m) at the critical state, or at the cap if censored.
    pub value: f64,
    /// True when the record did not derail up to the cap (the critical value is larger).
    pub censored: bool,
}

/// A lognormal fragility `p_f(x) = Phi((ln x - ln_alpha)/beta)`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Lognormal {
    /// ln of the median alpha (alpha in the intensity's unit, m for SI).
    pub ln_alpha: f64,
    /// Logarithmic standard deviation.
    pub beta: f64,
}

impl Lognormal {
    /// Median alpha.
    pub fn alpha(&self) -> f64 {
        self.ln_alpha.exp()
    }

    /// Probability of derailment at intensity `x` (0 for x <= 0).
    pub fn p_f(&self, x: f64) -> f64 {
        if x <= 0.0 {
            return 0.0;
        }
        norm_cdf((x.ln() - self.ln_alpha) / self.beta)
    }

    /// The intensity at which `p_f` equals `p`: `alpha exp(beta Phi^-1(p))`.
    pub fn quantile(&self, p: f64) -> f64 {
        (self.ln_alpha + self.beta * crate::fragility::stats::norm_ppf(p)).exp()
    }
}

/// Why a fit could not be made.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FitError {
    /// Fewer than two uncensored observations.
    #[error(
        "need at least 2 uncensored observations, have {uncensored} (and {censored} censored)"
    )]
    TooFew {
        /// Uncensored count.
        uncensored: usize,
        /// Censored count.
        censored: usize,
    },
    /// A value was not finite and positive.
    #[error("observation {index} is not a finite positive number: {value}")]
    BadValue {
        /// Index in the input.
        index: usize,
        /// The value.
        value: f64,
    },
    /// All uncensored values are equal: beta would be zero.
    #[error("all uncensored observations are equal: zero dispersion")]
    ZeroDispersion,
}

fn check(obs: &[Observation]) -> Result<(Vec<f64>, Vec<f64>), FitError> {
    let mut ln_obs = Vec::new();
    let mut ln_cens = Vec::new();
    for (index, o) in obs.iter().enumerate() {
        if !(o.value.is_finite() && o.value > 0.0) {
            return Err(FitError::BadValue {
                index,
                value: o.value,
            });
        }
        if o.censored {
            ln_cens.push(o.value.ln());
        } else {
            ln_obs.push(o.value.ln());
        }
    }
    if ln_obs.len() < 2 {
        return Err(FitError::TooFew {
            uncensored: ln_obs.len(),
            censored: ln_cens.len(),
        });
    }
    Ok((ln_obs, ln_cens))
}

/// The paper's moment estimate over the uncensored observations (censored ones are ignored).
pub fn fit_moments(obs: &[Observation]) -> Result<Lognormal, FitError> {
    let (ln_obs, _) = check(obs)?;
    let beta = sample_std(&ln_obs);
    if beta.is_nan() || beta <= 0.0 {
        return Err(FitError::ZeroDispersion);
    }
    Ok(Lognormal {
        ln_alpha: mean(&ln_obs),
        beta,
    })
}

/// Negative log-likelihood of a right-censored lognormal sample (constant terms dropped).
pub fn neg_log_likelihood(ln_obs: &[f64], ln_cens: &[f64], ln_alpha: f64, beta: f64) -> f64 {
    let mut nll = 0.0;
    for &x in ln_obs {
        let z = (x - ln_alpha) / beta;
        nll += 0.5 * z * z + beta.ln();
    }
    for &c in ln_cens {
        let z = (c - ln_alpha) / beta;
        nll -= ln_norm_cdf(-z);
    }
    nll
}

/// Maximum-likelihood estimate with right-censored observations.
pub fn fit_mle(obs: &[Observation]) -> Result<Lognormal, FitError> {
    let (ln_obs, ln_cens) = check(obs)?;
    let beta0 = sample_std(&ln_obs);
    if beta0.is_nan() || beta0 <= 0.0 {
        return Err(FitError::ZeroDispersion);
    }
    let mu0 = mean(&ln_obs);
    let (x, _) = nelder_mead_2d(
        |p| neg_log_likelihood(&ln_obs, &ln_cens, p[0], p[1].exp()),
        [mu0, beta0.ln()],
        [0.1 * beta0.max(0.05), 0.1],
        1e-13,
        4000,
    );
    Ok(Lognormal {
        ln_alpha: x[0],
        beta: x[1].exp(),
    })
}

/// Which estimator to use.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
pub enum Estimator {
    /// The paper's moment formulas (censored records ignored).
    Moments,
    /// Maximum likelihood with right censoring.
    #[value(name = "mle")]
    MaxLikelihood,
}

/// Fit with the chosen estimator.
pub fn fit(obs: &[Observation], est: Estimator) -> Result<Lognormal, FitError> {
    match est {
        Estimator::Moments => fit_moments(obs),
        Estimator::MaxLikelihood => fit_mle(obs),
    }
}

/// Percentile bands of a bootstrap.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Bootstrap {
    /// Number of resamples that produced a fit.
    pub n_fits: usize,
    /// Confidence level of the bands (e.g. 0.90).
    pub level: f64,
    /// Lower and upper band of ln alpha.
    pub ln_alpha: [f64; 2],
    /// Lower and upper band of beta.
    pub beta: [f64; 2],
    /// All resampled fits, in resampling order (for p_f bands at any intensity).
    pub fits: Vec<Lognormal>,
}

impl Bootstrap {
    /// Lower and upper band of p_f at intensity `x` over the resampled fits.
    pub fn p_f_band(&self, x: f64) -> [f64; 2] {
        let p: Vec<f64> = self.fits.iter().map(|f| f.p_f(x)).collect();
        let t = (1.0 - self.level) / 2.0;
        [percentile(&p, t), percentile(&p, 1.0 - t)]
    }
}

/// Nonparametric bootstrap of the fit: `n_boot` resamples with replacement, deterministic for a
/// given `seed`. Resamples without two distinct uncensored values are skipped (counted out).
pub fn bootstrap(
    obs: &[Observation],
    est: Estimator,
    n_boot: usize,
    level: f64,
    seed: u64,
) -> Bootstrap {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut fits = Vec::with_capacity(n_boot);
    let mut sample = Vec::with_capacity(obs.len());
    for _ in 0..n_boot {
        sample.clear();
        for _ in 0..obs.len() {
            sample.push(obs[rng.gen_range(0..obs.len())]);
        }
        if let Ok(f) = fit(&sample, est) {
            fits.push(f);
        }
    }
    let t = (1.0 - level) / 2.0;
    let la: Vec<f64> = fits.iter().map(|f| f.ln_alpha).collect();
    let be: Vec<f64> = fits.iter().map(|f| f.beta).collect();
    Bootstrap {
        n_fits: fits.len(),
        level,
        ln_alpha: [percentile(&la, t), percentile(&la, 1.0 - t)],
        beta: [percentile(&be, t), percentile(&be, 1.0 - t)],
        fits,
    }
}

/// A continuous piecewise-linear function `y(x)` given by its breakpoints (x ascending).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PiecewiseLinear {
    /// Breakpoint abscissae, ascending, first and last = data range.
    pub x: Vec<f64>,
    /// Values at the breakpoints.
    pub y: Vec<f64>,
    /// Root-mean-square residual of the fit.
    pub rms: f64,
}

impl PiecewiseLinear {
    /// Evaluate (linear extrapolation beyond the ends).
    pub fn eval(&self, x: f64) -> f64 {
        let n = self.x.len();
        let mut i = 0;
        while i + 2 < n && x > self.x[i + 1] {
            i += 1;
        }
        let (x0, x1, y0, y1) = (self.x[i], self.x[i + 1], self.y[i], self.y[i + 1]);
        y0 + (y1 - y0) * (x - x0) / (x1 - x0)
    }

    /// The rule as text, one segment per line: `y = a + b x   for x0 <= x <= x1`.
    pub fn equation(&self, y_name: &str, x_name: &str) -> String {
        let mut s = String::new();
        for i in 0..self.x.len() - 1 {
            let b = (self.y[i + 1] - self.y[i]) / (self.x[i + 1] - self.x[i]);
            let a = self.y[i] - b * self.x[i];
            let sign = if b < 0.0 { '-' } else { '+' };
            s.push_str(&format!(
                "{y_name} = {a:.5} {sign} {:.5} {x_name}   for {:.2} <= {x_name} <= {:.2}\n",
                b.abs(),
                self.x[i],
                self.x[i + 1]
            ));
        }
        s
    }
}

/// Least-squares continuous piecewise-linear fit with at most `max_segments` segments, the
/// breakpoints chosen among the data abscissae by exhaustive search; the number of segments
/// minimises the Bayesian information criterion `n ln(SSE/n) + k ln n` (k = segments + 1
/// breakpoint values + interior breakpoints), so a segment is added only when it pays.
/// `x` must be ascending with at least 2 points.
pub fn fit_piecewise_linear(x: &[f64], y: &[f64], max_segments: usize) -> PiecewiseLinear {
    let n = x.len();
    assert!(n >= 2 && n == y.len(), "piecewise fit needs >= 2 points");
    // SSE floor: rounding noise of an exact fit must not decide the segment count
    let floor = 1e-20 * y.iter().map(|v| v * v).sum::<f64>() + 1e-300;
    let mut best: Option<(f64, PiecewiseLinear)> = None;
    let mut combos: Vec<Vec<usize>> = Vec::new();
    for segs in 1..=max_segments.max(1).min(n - 1) {
        combos.clear();
        interior_combinations(1, n - 1, segs - 1, &mut Vec::new(), &mut combos);
        for idx in &combos {
            let mut knots = vec![x[0]];
            knots.extend(idx.iter().map(|&i| x[i]));
            knots.push(x[n - 1]);
            let (vals, sse) = lsq_hat(x, y, &knots);
            let k = (knots.len() + idx.len()) as f64;
            let bic = n as f64 * (sse.max(floor) / n as f64).ln() + k * (n as f64).ln();
            if best.as_ref().is_none_or(|(b, _)| bic < *b) {
                best = Some((
                    bic,
                    PiecewiseLinear {
                        x: knots,
                        y: vals,
                        rms: (sse / n as f64).sqrt(),
                    },
                ));
            }
        }
    }
    best.map(|(_, p)| p)
        .expect("at least one segment is always fitted")
}

/// All strictly increasing index sets of size `k` drawn from `lo..hi`.
fn interior_combinations(
    lo: usize,
    hi: usize,
    k: usize,
    cur: &mut Vec<usize>,
    out: &mut Vec<Vec<usize>>,
) {
    if k == 0 {
        out.push(cur.clone());
        return;
    }
    for i in lo..hi {
        cur.push(i);
        interior_combinations(i + 1, hi, k - 1, cur, out);
        cur.pop();
    }
}

/// Least squares on the hat-function basis of `knots`: returns the values at the knots and SSE.
fn lsq_hat(x: &[f64], y: &[f64], knots: &[f64]) -> (Vec<f64>, f64) {
    let m = knots.len();
    let mut a = nalgebra::DMatrix::<f64>::zeros(x.len(), m);
    for (r, &xi) in x.iter().enumerate() {
        let mut j = 0;
        while j + 2 < m && xi > knots[j + 1] {
            j += 1;
        }
        let w = (xi - knots[j]) / (knots[j + 1] - knots[j]);
        a[(r, j)] += 1.0 - w;
        a[(r, j + 1)] += w;
    }
    let b = nalgebra::DVector::from_column_slice(y);
    let svd = a.clone().svd(true, true);
    let sol = svd
        .solve(&b, 1e-12)
        .unwrap_or_else(|_| nalgebra::DVector::zeros(m));
    let r = &a * &sol - &b;
    (sol.iter().copied().collect(), r.norm_squared())
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand_distr::{Distribution, Normal};

    fn obs(v: &[f64]) -> Vec<Observation> {
        v.iter()
            .map(|&value| Observation {
                value,
                censored: false,
            })
            .collect()
    }

    #[test]
    fn moments_match_hand_computation() {
        // ln values 0, ln 2, ln 4 -> mean ln 2, std_{n-1} = ln 2
        let f = fit_moments(&obs(&[1.0, 2.0, 4.0])).unwrap();
        assert!((f.alpha() - 2.0).abs() < 1e-12);
        assert!((f.beta - 2f64.ln()).abs() < 1e-12);
        assert!((f.p_f(2.0) - 0.5).abs() < 1e-15);
        assert!((f.quantile(0.5) - 2.0).abs() < 1e-12);
        assert!((f.p_f(f.quantile(0.1)) - 0.1).abs() < 1e-12);
    }

    #[test]
    fn mle_without_censoring_is_the_ml_closed_form() {
        let v = [0.11, 0.2, 0.15, 0.31, 0.09, 0.22, 0.18];
        let f = fit_mle(&obs(&v)).unwrap();
        let l: Vec<f64> = v.iter().map(|x: &f64| x.ln()).collect();
        let mu = mean(&l);
        let s_ml = (l.iter().map(|x| (x - mu).powi(2)).sum::<f64>() / l.len() as f64).sqrt();
        assert!((f.ln_alpha - mu).abs() < 1e-6, "{} vs {mu}", f.ln_alpha);
        assert!((f.beta - s_ml).abs() < 1e-6, "{} vs {s_ml}", f.beta);
    }

    #[test]
    fn mle_recovers_parameters_of_a_censored_sample() {
        // 4000 lognormal draws, ln alpha = ln 0.3, beta = 0.4, censored above 0.45
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let n = Normal::new(0.3f64.ln(), 0.4).unwrap();
        let cap = 0.45;
        let sample: Vec<Observation> = (0..4000)
            .map(|_| {
                let x: f64 = n.sample(&mut rng).exp();
                if x > cap {
                    Observation {
                        value: cap,
                        censored: true,
                    }
                } else {
                    Observation {
                        value: x,
                        censored: false,
                    }
                }
            })
            .collect();
        let censored = sample.iter().filter(|o| o.censored).count();
        assert!(censored > 500, "the test needs real censoring ({censored})");
        let f = fit_mle(&sample).unwrap();
        assert!((f.alpha() - 0.3).abs() < 0.01, "alpha {}", f.alpha());
        assert!((f.beta - 0.4).abs() < 0.02, "beta {}", f.beta);
        // the moment estimate on uncensored values is biased low: censoring matters
        let m = fit_moments(&sample).unwrap();
        assert!(m.alpha() < 0.29 && m.beta < 0.37, "{m:?}");
    }

    #[test]
    fn errors_are_reported() {
        assert!(matches!(
            fit_moments(&obs(&[1.0])),
            Err(FitError::TooFew { .. })
        ));
        assert!(matches!(
            fit_moments(&obs(&[1.0, -2.0])),
            Err(FitError::BadValue { index: 1, .. })
        ));
        assert_eq!(
            fit_moments(&obs(&[3.0, 3.0])),
            Err(FitError::ZeroDispersion)
        );
    }

    #[test]
    fn bootstrap_is_deterministic_and_brackets_the_estimate() {
        let v = obs(&[0.11, 0.2, 0.15, 0.31, 0.09, 0.22, 0.18, 0.25, 0.13, 0.4]);
        let a = bootstrap(&v, Estimator::Moments, 500, 0.9, 42);
        let b = bootstrap(&v, Estimator::Moments, 500, 0.9, 42);
        assert_eq!(a, b);
        let f = fit_moments(&v).unwrap();
        assert!(a.ln_alpha[0] < f.ln_alpha && f.ln_alpha < a.ln_alpha[1]);
        assert!(a.beta[0] < f.beta && f.beta < a.beta[1]);
        let band = a.p_f_band(f.alpha());
        assert!(band[0] < 0.5 && 0.5 < band[1], "{band:?}");
        let c = bootstrap(&v, Estimator::Moments, 500, 0.9, 43);
        assert_ne!(a.fits, c.fits);
    }

    #[test]
    fn piecewise_fit_finds_a_known_kink() {
        let x: Vec<f64> = (0..19).map(|i| 0.5 + 0.25 * i as f64).collect();
        let y: Vec<f64> = x
            .iter()
            .map(|&f| {
                if f < 2.0 {
                    0.1 + 0.05 * f
                } else {
                    0.2 - 0.02 * (f - 2.0)
                }
            })
            .collect();
        let p = fit_piecewise_linear(&x, &y, 3);
        assert_eq!(p.x.len(), 3, "{p:?}");
        assert!((p.x[1] - 2.0).abs() < 1e-12);
        assert!(p.rms < 1e-10);
        for (&xi, &yi) in x.iter().zip(&y) {
            assert!((p.eval(xi) - yi).abs() < 1e-9);
        }
        let eq = p.equation("SI_L", "f");
        assert_eq!(eq.lines().count(), 2, "{eq}");
        // a straight line stays one segment
        let y2: Vec<f64> = x.iter().map(|&f| 0.3 - 0.01 * f).collect();
        assert_eq!(fit_piecewise_linear(&x, &y2, 3).x.len(), 2);
    }
}
