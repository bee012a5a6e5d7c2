//! Text outputs of a campaign: CSV tables a person or a spreadsheet reads, and the fitted
//! rule as an equation. Every number is printed with Rust's shortest round-trip formatting,
//! so the files are byte-identical for identical results.

use crate::campaign::{cv_ranking, FrequencyStats, PairKey, PairResult, IM_NAMES};
use crate::files::{read_text, FileError};
use crate::fragility::{fit_piecewise_linear, Lognormal, PiecewiseLinear};
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::Path;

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

/// Header of [`fragility_csv`] (read back by [`read_fragility_csv`]).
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

/// The bootstrap bands of one frequency of a `fragility.csv`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FragilityBand {
    /// Confidence level of the bands.
    pub level: f64,
    /// Lower and upper band of ln alpha.
    pub ln_alpha: [f64; 2],
    /// Lower and upper band of beta.
    pub beta: [f64; 2],
}

/// One frequency of a `fragility.csv`: what [`fragility_csv`] wrote of its statistics.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FragilityRow {
    /// Bridge frequency (Hz).
    pub freq_hz: f64,
    /// Records at this frequency.
    pub n_records: usize,
    /// Right-censored records (no derailment up to the cap).
    pub n_censored: usize,
    /// Records with non-monotonic IDA behaviour.
    pub n_non_monotonic: usize,
    /// Records with a diverged run.
    pub n_diverged: usize,
    /// Mean critical deck SI over the uncensored records (m); NaN without any.
    pub mean_si_l_m: f64,
    /// The moment fit (the baked one), if defined.
    pub moments: Option<Lognormal>,
    /// The censored maximum-likelihood fit, if defined.
    pub mle: Option<Lognormal>,
    /// The bootstrap bands, if computed.
    pub band: Option<FragilityBand>,
}

impl FragilityRow {
    /// Median alpha of the moment fit (m).
    pub fn alpha(&self) -> Option<f64> {
        self.moments.map(|m| m.alpha())
    }

    /// Dispersion beta of the moment fit.
    pub fn beta(&self) -> Option<f64> {
        self.moments.map(|m| m.beta)
    }

    /// Median alpha of the maximum-likelihood fit (m).
    pub fn mle_alpha(&self) -> Option<f64> {
        self.mle.map(|m| m.alpha())
    }

    /// Bootstrap band of alpha (m): (low, high).
    pub fn alpha_band(&self) -> Option<(f64, f64)> {
        self.band
            .map(|b| (b.ln_alpha[0].exp(), b.ln_alpha[1].exp()))
    }
}

/// Reads a campaign's `fragility.csv` ([`parse_fragility_csv`]).
pub fn read_fragility_csv(path: &Path) -> Result<Vec<FragilityRow>, FileError> {
    parse_fragility_csv(&read_text(path)?, path)
}

/// Parses the text of a `fragility.csv` as [`fragility_csv`] writes it: the columns of
/// [`FRAGILITY_CSV_HEADER`] found by name (`alpha_m` is derived and not read), as many fields
/// in every row as in the header, positive ascending frequencies, each fit and the bootstrap
/// bands either complete or empty, numbers finite (`mean_si_l_m` may be NaN: no record
/// derailed). Blank lines are skipped. Every error names `path` and the 1-based line.
pub fn parse_fragility_csv(text: &str, path: &Path) -> Result<Vec<FragilityRow>, FileError> {
    let err = |line: usize, reason: String| FileError::format(path, line, reason);
    let mut lines = text.lines().enumerate();
    let header: Vec<&str> = match lines.next() {
        Some((_, h)) => h.split(',').map(str::trim).collect(),
        None => {
            return Err(err(
                1,
                "empty file (expected a fragility.csv header)".into(),
            ))
        }
    };
    let col = |name: &str| {
        header.iter().position(|h| *h == name).ok_or_else(|| {
            err(
                1,
                format!("no column `{name}` (not a campaign fragility.csv?)"),
            )
        })
    };
    let c_f = col("freq_hz")?;
    let c_counts = [
        col("n_records")?,
        col("n_censored")?,
        col("n_non_monotonic")?,
        col("n_diverged")?,
    ];
    let c_m = col("mean_si_l_m")?;
    let c_fit = [col("ln_alpha")?, col("beta")?];
    let c_mle = [col("mle_ln_alpha")?, col("mle_beta")?];
    let c_band = [
        col("boot_level")?,
        col("boot_ln_alpha_lo")?,
        col("boot_ln_alpha_hi")?,
        col("boot_beta_lo")?,
        col("boot_beta_hi")?,
    ];
    let mut rows: Vec<FragilityRow> = Vec::new();
    for (i, line) in lines {
        let ln = i + 1;
        if line.trim().is_empty() {
            continue;
        }
        let fields: Vec<&str> = line.split(',').map(str::trim).collect();
        if fields.len() != header.len() {
            return Err(err(
                ln,
                format!("{} fields, the header has {}", fields.len(), header.len()),
            ));
        }
        // a number: empty is None; NaN only where `nan_ok`
        let num = |c: usize, nan_ok: bool| -> Result<Option<f64>, FileError> {
            let s = fields[c];
            if s.is_empty() {
                return Ok(None);
            }
            match s.parse::<f64>() {
                Ok(v) if v.is_finite() || (nan_ok && v.is_nan()) => Ok(Some(v)),
                _ => Err(err(ln, format!("`{}`: `{s}` is not a number", header[c]))),
            }
        };
        let count = |c: usize| -> Result<usize, FileError> {
            fields[c].parse::<usize>().map_err(|_| {
                err(
                    ln,
                    format!("`{}`: `{}` is not a count", header[c], fields[c]),
                )
            })
        };
        // a group of columns: all filled or all empty
        let group = |cols: &[usize]| -> Result<Option<Vec<f64>>, FileError> {
            let v = cols
                .iter()
                .map(|&c| num(c, false))
                .collect::<Result<Vec<_>, _>>()?;
            match v.iter().filter(|x| x.is_some()).count() {
                0 => Ok(None),
                n if n == v.len() => Ok(Some(v.into_iter().flatten().collect())),
                _ => Err(err(
                    ln,
                    format!(
                        "columns {} must be all filled or all empty",
                        cols.iter()
                            .map(|&c| header[c])
                            .collect::<Vec<_>>()
                            .join(", ")
                    ),
                )),
            }
        };
        let freq_hz = num(c_f, false)?
            .filter(|f| *f > 0.0)
            .ok_or_else(|| err(ln, "freq_hz must be a positive number".into()))?;
        if rows.last().is_some_and(|r| r.freq_hz >= freq_hz) {
            return Err(err(ln, "frequencies must ascend".into()));
        }
        let fit = |v: Vec<f64>| Lognormal {
            ln_alpha: v[0],
            beta: v[1],
        };
        rows.push(FragilityRow {
            freq_hz,
            n_records: count(c_counts[0])?,
            n_censored: count(c_counts[1])?,
            n_non_monotonic: count(c_counts[2])?,
            n_diverged: count(c_counts[3])?,
            mean_si_l_m: num(c_m, true)?.unwrap_or(f64::NAN),
            moments: group(&c_fit)?.map(fit),
            mle: group(&c_mle)?.map(fit),
            band: group(&c_band)?.map(|v| FragilityBand {
                level: v[0],
                ln_alpha: [v[1], v[2]],
                beta: [v[3], v[4]],
            }),
        });
    }
    if rows.is_empty() {
        return Err(err(text.lines().count().max(1), "no frequency rows".into()));
    }
    Ok(rows)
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fragility::Bootstrap;

    fn stats() -> Vec<FrequencyStats> {
        let fit = Lognormal {
            ln_alpha: 0.9,
            beta: 0.2,
        };
        let row = |freq_hz: f64, fitted: bool| FrequencyStats {
            freq_hz,
            n_records: 22,
            n_censored: if fitted { 1 } else { 22 },
            n_non_monotonic: 2,
            n_diverged: 3,
            mean_si_l: if fitted { 2.5 } else { f64::NAN },
            cv: [0.3; 16],
            moments: fitted.then_some(fit),
            mle: fitted.then_some(Lognormal {
                ln_alpha: 0.95,
                beta: 0.25,
            }),
            bootstrap: fitted.then(|| Bootstrap {
                n_fits: 2,
                level: 0.9,
                ln_alpha: [0.8, 1.0],
                beta: [0.15, 0.3],
                fits: vec![fit, fit],
            }),
        };
        vec![row(0.5, true), row(0.75, false)]
    }

    #[test]
    fn what_the_writer_writes_reads_back() {
        let rows = parse_fragility_csv(&fragility_csv(&stats()), Path::new("f.csv")).unwrap();
        assert_eq!(rows.len(), 2);
        let r = rows[0];
        assert_eq!(r.freq_hz, 0.5);
        assert_eq!(
            (r.n_records, r.n_censored, r.n_non_monotonic, r.n_diverged),
            (22, 1, 2, 3)
        );
        assert_eq!(r.mean_si_l_m, 2.5);
        assert_eq!(r.alpha(), Some(0.9f64.exp()));
        assert_eq!(r.beta(), Some(0.2));
        assert_eq!(r.mle_alpha(), Some(0.95f64.exp()));
        assert_eq!(
            r.band,
            Some(FragilityBand {
                level: 0.9,
                ln_alpha: [0.8, 1.0],
                beta: [0.15, 0.3]
            })
        );
        let e = rows[1];
        assert!(e.moments.is_none() && e.mle.is_none() && e.band.is_none());
        assert!(e.mean_si_l_m.is_nan());
    }

    #[test]
    fn malformed_files_name_file_and_line() {
        let p = Path::new("runs/v150/fragility.csv");
        let good = fragility_csv(&stats());
        let line2 = good.lines().nth(1).unwrap();
        let with = |row: &str| format!("{FRAGILITY_CSV_HEADER}\n{row}\n");
        let fails = |text: &str| parse_fragility_csv(text, p).unwrap_err().to_string();
        let e = fails(&with(&line2.replacen(",0.9,", ",x,", 1)));
        assert!(e.starts_with("runs/v150/fragility.csv:2:"), "{e}");
        assert!(e.contains("`ln_alpha`") && e.contains("`x`"), "{e}");
        let e = fails(&with("0.5,22,0"));
        assert!(e.contains(":2:") && e.contains("3 fields"), "{e}");
        let e = fails("a,b\n1,2\n");
        assert!(e.contains(":1:") && e.contains("freq_hz"), "{e}");
        let e = fails(&format!("{good}{line2}\n"));
        assert!(e.contains(":4:") && e.contains("ascend"), "{e}");
        let e = fails(&with(&line2.replacen(",0.2,", ",,", 1)));
        assert!(
            e.contains(":2:") && e.contains("all filled or all empty"),
            "{e}"
        );
        let e = fails(&with(&line2.replacen(",0.9,", ",inf,", 1)));
        assert!(e.contains(":2:") && e.contains("`inf`"), "{e}");
        let e = fails(&with(&line2.replacen("0.5,22,", "0.5,-1,", 1)));
        assert!(e.contains(":2:") && e.contains("not a count"), "{e}");
        let e = fails(&format!("{FRAGILITY_CSV_HEADER}\n"));
        assert!(e.contains(":1:") && e.contains("no frequency rows"), "{e}");
    }
}
