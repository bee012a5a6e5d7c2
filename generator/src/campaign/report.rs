//! Text outputs of a campaign: CSV tables a person or a spreadsheet reads, and the fitted
//! rule as an equation. Every number is printed with Rust's shortest round-trip formatting,
//! so the files are byte-identical for identical results.

use crate::campaign::{cv_ranking, FrequencyStats, PairKey, PairResult, IM_NAMES};
use crate::fragility::{fit_piecewise_linear, PiecewiseLinear};
use std::collections::BTreeMap;
use std::fmt::Write as _;

/// An optional number as CSV text (empty when absent).
pub(crate) fn opt(v: Option<f64>) -> String {
    v.map(|x| x.to_string()).unwrap_or_default()
}

/// One row per (record, frequency): critical PGA, flags and the 16 IMs at the critical state.
pub fn pairs_csv(
    results: &BTreeMap<PairKey, PairResult>,
    records: &[String],
    freqs: &[f64],
) -> String {
    let mut s = String::from("record,freq_hz,critical_pga,last_safe_pga,censored,non_monotonic,derails_at_start,diverged,runs");
    for n in IM_NAMES {
        let _ = write!(s, ",{n}");
    }
    s.push('\n');
    for (k, p) in results {
        let _ = write!(
            s,
            "{},{},{},{},{},{},{},{},{}",
            records[k.record as usize],
            freqs[k.freq as usize],
            opt(p.ida.critical_pga),
            opt(p.ida.last_safe_pga),
            p.ida.censored(),
            p.ida.non_monotonic,
            p.ida.derails_at_start,
            p.ida.any_diverged,
            p.ida.points.len()
        );
        for v in p.critical_ims() {
            let _ = write!(s, ",{v}");
        }
        s.push('\n');
    }
    s
}

/// Every IDA point: record, frequency, PGA, max wheel lift, derailed, diverged.
pub fn ida_csv(
    results: &BTreeMap<PairKey, PairResult>,
    records: &[String],
    freqs: &[f64],
) -> String {
    let mut s = String::from("record,freq_hz,pga,max_lift_m,derailed,diverged\n");
    for (k, p) in results {
        for pt in &p.ida.points {
            let _ = writeln!(
                s,
                "{},{},{},{},{},{}",
                records[k.record as usize],
                freqs[k.freq as usize],
                pt.pga,
                pt.run.max_lift,
                pt.run.derailed,
                pt.run.diverged
            );
        }
    }
    s
}

/// CV of every IM per frequency (columns IM_NAMES).
pub fn cv_csv(stats: &[FrequencyStats]) -> String {
    let mut s = String::from("freq_hz");
    for n in IM_NAMES {
        let _ = write!(s, ",{n}");
    }
    s.push('\n');
    for st in stats {
        let _ = write!(s, "{}", st.freq_hz);
        for v in st.cv {
            let _ = write!(s, ",{v}");
        }
        s.push('\n');
    }
    s
}

/// The IMs ranked by CV per frequency, and by mean rank over all frequencies.
pub fn cv_ranking_text(stats: &[FrequencyStats]) -> String {
    let mut s = String::from("IM efficiency: coefficient of variation of the critical IM over the records (lower is better)\n\n");
    let mut rank_sum = [0.0f64; 16];
    for st in stats {
        let r = cv_ranking(&st.cv);
        let _ = write!(s, "f = {:>5.2} Hz:", st.freq_hz);
        for (pos, (im, cv)) in r.iter().enumerate() {
            rank_sum[*im] += (pos + 1) as f64;
            if pos < 5 {
                let _ = write!(s, "  {}. {} ({:.3})", pos + 1, IM_NAMES[*im], cv);
            }
        }
        s.push('\n');
    }
    let mut mean_rank: Vec<(usize, f64)> = rank_sum
        .iter()
        .map(|v| v / stats.len().max(1) as f64)
        .enumerate()
        .collect();
    mean_rank.sort_by(|a, b| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0)));
    s.push_str("\nMean rank over all frequencies:\n");
    for (pos, (im, r)) in mean_rank.iter().enumerate() {
        let _ = writeln!(s, "{:>2}. {:<6} mean rank {:.2}", pos + 1, IM_NAMES[*im], r);
    }
    s
}

/// Header of [`fragility_csv`] (read back by [`crate::products::sensitivity`]).
pub const FRAGILITY_CSV_HEADER: &str = "freq_hz,n_records,n_censored,n_non_monotonic,n_diverged,mean_si_l_m,ln_alpha,beta,alpha_m,mle_ln_alpha,mle_beta,boot_ln_alpha_lo,boot_ln_alpha_hi,boot_beta_lo,boot_beta_hi,boot_level";

/// The fragility per frequency: moment fit (baked), MLE, bootstrap bands, counts.
pub fn fragility_csv(stats: &[FrequencyStats]) -> String {
    let mut s = format!("{FRAGILITY_CSV_HEADER}\n");
    for st in stats {
        let (la, b, a) = st
            .moments
            .map(|m| (Some(m.ln_alpha), Some(m.beta), Some(m.alpha())))
            .unwrap_or((None, None, None));
        let (mla, mb) = st
            .mle
            .map(|m| (Some(m.ln_alpha), Some(m.beta)))
            .unwrap_or((None, None));
        let bo = st.bootstrap.as_ref();
        let _ = writeln!(
            s,
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
            st.freq_hz,
            st.n_records,
            st.n_censored,
            st.n_non_monotonic,
            st.n_diverged,
            st.mean_si_l,
            opt(la),
            opt(b),
            opt(a),
            opt(mla),
            opt(mb),
            opt(bo.map(|b| b.ln_alpha[0])),
            opt(bo.map(|b| b.ln_alpha[1])),
            opt(bo.map(|b| b.beta[0])),
            opt(bo.map(|b| b.beta[1])),
            opt(bo.map(|b| b.level)),
        );
    }
    s
}

/// The SI axis of the cloud map: `n` values from `lo` to `hi` (m), logarithmic.
pub fn si_axis(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| lo * (hi / lo).powf(i as f64 / (n - 1).max(1) as f64))
        .collect()
}

/// The SI axis of the cloud map and the p_f bands (60 log-spaced values): from p_f = 0.001
/// of the lowest fit to p_f = 0.999 of the highest, widened by 1.5 either way (0.005-2 m if
/// nothing was fitted).
pub fn si_grid(stats: &[FrequencyStats]) -> Vec<f64> {
    let fits: Vec<_> = stats.iter().filter_map(|s| s.moments).collect();
    let (lo, hi) = if fits.is_empty() {
        (0.005, 2.0)
    } else {
        let lo = fits
            .iter()
            .map(|m| m.quantile(0.001))
            .fold(f64::INFINITY, f64::min)
            / 1.5;
        let hi = fits.iter().map(|m| m.quantile(0.999)).fold(0.0, f64::max) * 1.5;
        (lo, hi)
    };
    si_axis(lo, hi, 60)
}

/// The cloud map p_f(f, SI) as a CSV grid: one row per frequency, one column per SI value.
pub fn cloud_csv(stats: &[FrequencyStats], si: &[f64]) -> String {
    let mut s = String::from("freq_hz\\si_m");
    for v in si {
        let _ = write!(s, ",{v}");
    }
    s.push('\n');
    for st in stats {
        let _ = write!(s, "{}", st.freq_hz);
        for &x in si {
            let _ = write!(s, ",{}", opt(st.moments.map(|m| m.p_f(x))));
        }
        s.push('\n');
    }
    s
}

/// The simplified rule: mean SI_L against f, fitted by a continuous piecewise-linear function
/// of at most three segments (frequencies with fewer than two uncensored records are left out).
pub fn mean_si_rule(stats: &[FrequencyStats]) -> Option<PiecewiseLinear> {
    let pts: Vec<(f64, f64)> = stats
        .iter()
        .filter(|s| s.mean_si_l.is_finite() && s.moments.is_some())
        .map(|s| (s.freq_hz, s.mean_si_l))
        .collect();
    if pts.len() < 2 {
        return None;
    }
    let x: Vec<f64> = pts.iter().map(|p| p.0).collect();
    let y: Vec<f64> = pts.iter().map(|p| p.1).collect();
    Some(fit_piecewise_linear(&x, &y, 3))
}
