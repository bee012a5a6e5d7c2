//! Sensitivity of the fragility to the campaign's settings (`generator campaign compare`).
//!
//! Reads the per-frequency fragility (`fragility.csv`, as written by `generator campaign run`) of
//! several campaign output folders, the first one being the reference, and puts them side by
//! side: the mean critical deck SI (SI_L), the baked median alpha (moment fit over the
//! uncensored records), the censored maximum-likelihood median, the dispersion beta and the
//! number of censored records, each with its ratio to the reference at the same frequency. The
//! comparison is written as a CSV, an aligned text table with each run's piecewise-linear rule
//! for the mean SI_L, and a plot (mean SI_L with the reference's bootstrap band of alpha; the
//! change of alpha against the reference in per cent; beta).
//!
//! Frequencies are matched exactly (the campaigns' grids are decimal steps written by the same
//! code); a frequency missing from a run is left empty in that run's columns.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use crate::campaign::report::{opt, read_fragility_csv, FragilityRow};
use crate::files::FileError;
use crate::fragility::{fit_piecewise_linear, PiecewiseLinear};
use crate::plots::{grid_charts, Chart, PlotError, Series, PALETTE};

/// Why a comparison could not be made.
#[derive(Debug, thiserror::Error)]
pub enum SensitivityError {
    /// A file could not be read or written, or a malformed `fragility.csv`.
    #[error(transparent)]
    File(#[from] FileError),
    /// Nothing to compare.
    #[error("{0}")]
    Invalid(String),
    /// The plot failed.
    #[error(transparent)]
    Plot(#[from] PlotError),
}

/// One campaign of the comparison.
#[derive(Debug, Clone, PartialEq)]
pub struct Run {
    /// Legend label.
    pub label: String,
    /// Its fragility, by frequency.
    pub rows: Vec<FragilityRow>,
}

/// Reads `DIR/fragility.csv` of each `(label, DIR)`; the first is the reference.
pub fn read_runs(specs: &[(String, PathBuf)]) -> Result<Vec<Run>, SensitivityError> {
    if specs.len() < 2 {
        return Err(SensitivityError::Invalid(
            "a comparison needs at least two campaign folders (the first is the reference)".into(),
        ));
    }
    specs
        .iter()
        .map(|(label, dir)| {
            let file = if dir.is_dir() {
                dir.join("fragility.csv")
            } else {
                dir.clone()
            };
            Ok(Run {
                label: label.clone(),
                rows: read_fragility_csv(&file)?,
            })
        })
        .collect()
}

/// Frequency key for exact matching (the grids are written by the same decimal code).
fn key(f: f64) -> u64 {
    f.to_bits()
}

/// All frequencies of all runs, ascending.
fn frequencies(runs: &[Run]) -> Vec<f64> {
    let mut m: BTreeMap<u64, f64> = BTreeMap::new();
    for r in runs {
        for row in &r.rows {
            m.insert(key(row.freq_hz), row.freq_hz);
        }
    }
    let mut f: Vec<f64> = m.into_values().collect();
    f.sort_by(f64::total_cmp);
    f
}

fn row_at(run: &Run, f: f64) -> Option<&FragilityRow> {
    run.rows.iter().find(|r| key(r.freq_hz) == key(f))
}

fn ratio(a: Option<f64>, b: Option<f64>) -> Option<f64> {
    match (a, b) {
        (Some(a), Some(b)) if b > 0.0 && a.is_finite() && b.is_finite() => Some(a / b),
        _ => None,
    }
}

fn finite(v: f64) -> Option<f64> {
    v.is_finite().then_some(v)
}

/// Ratio of `run`'s alpha to the reference's at each frequency the two share.
pub fn alpha_ratios(reference: &Run, run: &Run) -> Vec<(f64, f64)> {
    reference
        .rows
        .iter()
        .filter_map(|r0| {
            let r = ratio(row_at(run, r0.freq_hz)?.alpha(), r0.alpha())?;
            Some((r0.freq_hz, r))
        })
        .collect()
}

/// The comparison as CSV: one row per frequency; per run (columns prefixed `r<k>_`, the labels
/// in a leading comment line) mean SI_L, alpha, MLE alpha, beta, censored count and the ratios
/// of mean SI_L and alpha to the reference (run 0).
pub fn comparison_csv(runs: &[Run]) -> String {
    let mut s = String::from("# runs:");
    for (k, r) in runs.iter().enumerate() {
        let _ = write!(s, " r{k}={}", r.label.replace(['\n', ','], " "));
    }
    s.push_str("\nfreq_hz");
    for k in 0..runs.len() {
        let _ = write!(
            s,
            ",r{k}_mean_si_l_m,r{k}_alpha_m,r{k}_mle_alpha_m,r{k}_beta,r{k}_n_censored,r{k}_si_l_ratio,r{k}_alpha_ratio"
        );
    }
    s.push('\n');
    let reference = &runs[0];
    for f in frequencies(runs) {
        let _ = write!(s, "{f}");
        let r0 = row_at(reference, f);
        for run in runs {
            match row_at(run, f) {
                Some(r) => {
                    let _ = write!(
                        s,
                        ",{},{},{},{},{},{},{}",
                        opt(finite(r.mean_si_l_m)),
                        opt(r.alpha()),
                        opt(r.mle_alpha()),
                        opt(r.beta()),
                        r.n_censored,
                        opt(ratio(
                            finite(r.mean_si_l_m),
                            r0.and_then(|x| finite(x.mean_si_l_m))
                        )),
                        opt(ratio(r.alpha(), r0.and_then(|x| x.alpha()))),
                    );
                }
                None => s.push_str(",,,,,,,"),
            }
        }
        s.push('\n');
    }
    s
}

/// Each run's piecewise-linear rule of the mean SI_L (frequencies with a fit only).
pub fn rule(run: &Run) -> Option<PiecewiseLinear> {
    let (x, y): (Vec<f64>, Vec<f64>) = run
        .rows
        .iter()
        .filter(|r| r.mean_si_l_m.is_finite() && r.alpha().is_some())
        .map(|r| (r.freq_hz, r.mean_si_l_m))
        .unzip();
    (x.len() >= 2).then(|| fit_piecewise_linear(&x, &y, 3))
}

fn fmt_opt(v: Option<f64>, width: usize, prec: usize) -> String {
    match v {
        Some(x) => format!("{x:>width$.prec$}"),
        None => format!("{:>width$}", "-"),
    }
}

/// The comparison as an aligned text table with per-run summaries and rules.
pub fn comparison_text(runs: &[Run]) -> String {
    let mut s = String::from("Sensitivity of the derailment fragility (reference: run 0)\n");
    for (k, r) in runs.iter().enumerate() {
        let _ = writeln!(s, "  run {k}: {}", r.label);
    }
    s.push_str("\nalpha [m] (moment fit, baked) and, in brackets, the ratio to run 0; c = censored records\n");
    let _ = write!(s, "{:>7}", "f [Hz]");
    for k in 0..runs.len() {
        let _ = write!(s, "  {:>22}", format!("run {k}: alpha (ratio) c"));
    }
    s.push('\n');
    let reference = &runs[0];
    for f in frequencies(runs) {
        let _ = write!(s, "{f:>7.2}");
        let a0 = row_at(reference, f).and_then(|r| r.alpha());
        for run in runs {
            match row_at(run, f) {
                Some(r) => {
                    let _ = write!(
                        s,
                        "  {} ({}) {:>2}",
                        fmt_opt(r.alpha(), 8, 3),
                        fmt_opt(ratio(r.alpha(), a0), 5, 2),
                        r.n_censored
                    );
                }
                None => {
                    let _ = write!(s, "  {:>22}", "-");
                }
            }
        }
        s.push('\n');
    }
    s.push('\n');
    for (k, run) in runs.iter().enumerate() {
        let _ = writeln!(s, "run {k}: {}", run.label);
        if k > 0 {
            let r = alpha_ratios(reference, run);
            if !r.is_empty() {
                let v: Vec<f64> = r.iter().map(|p| p.1).collect();
                let geo = (v.iter().map(|x| x.ln()).sum::<f64>() / v.len() as f64).exp();
                let (lo, hi) = r.iter().fold((r[0], r[0]), |(lo, hi), p| {
                    (
                        if p.1 < lo.1 { *p } else { lo },
                        if p.1 > hi.1 { *p } else { hi },
                    )
                });
                let _ = writeln!(
                    s,
                    "  alpha / alpha_ref: geometric mean {geo:.3} over {} frequencies, lowest {:.3} at {:.2} Hz, highest {:.3} at {:.2} Hz",
                    v.len(),
                    lo.1,
                    lo.0,
                    hi.1,
                    hi.0
                );
            }
        }
        let cens: usize = run.rows.iter().map(|r| r.n_censored).sum();
        let tot: usize = run.rows.iter().map(|r| r.n_records).sum();
        let _ = writeln!(s, "  censored pairs: {cens} of {tot}");
        match rule(run) {
            Some(p) => {
                for l in p.equation("SI_L [m]", "f [Hz]").lines() {
                    let _ = writeln!(s, "  {l}");
                }
            }
            None => s.push_str("  (no rule: fewer than two fitted frequencies)\n"),
        }
    }
    s
}

/// The comparison plot: mean SI_L (with the reference's alpha band), alpha / alpha_ref - 1 in
/// per cent, beta.
pub fn comparison_plot(runs: &[Run], path: &Path) -> Result<(), SensitivityError> {
    // the reference in black, the other runs in the plots' palette
    let color = |k: usize| match k {
        0 => (0, 0, 0),
        _ => PALETTE[(k - 1) % PALETTE.len()],
    };
    let mut si = Vec::new();
    let mut ratio_s = Vec::new();
    let mut beta = Vec::new();
    let reference = &runs[0];
    for (k, run) in runs.iter().enumerate() {
        let f: Vec<f64> = run.rows.iter().map(|r| r.freq_hz).collect();
        let m: Vec<f64> = run.rows.iter().map(|r| r.mean_si_l_m).collect();
        let b: Vec<f64> = run
            .rows
            .iter()
            .map(|r| r.beta().unwrap_or(f64::NAN))
            .collect();
        // one legend, on the first panel: the colours are the same in all three
        si.push(Series::new(run.label.clone(), &f, &m).styled(color(k), 2));
        beta.push(Series::new("", &f, &b).styled(color(k), 2));
        let (rf, rv): (Vec<f64>, Vec<f64>) = alpha_ratios(reference, run)
            .into_iter()
            .map(|(f, r)| (f, 100.0 * (r - 1.0)))
            .unzip();
        ratio_s.push(Series::new("", &rf, &rv).styled(color(k), 2));
    }
    let (bf, (lo, hi)): (Vec<f64>, (Vec<f64>, Vec<f64>)) = reference
        .rows
        .iter()
        .filter_map(|r| r.alpha_band().map(|b| (r.freq_hz, b)))
        .unzip();
    if !bf.is_empty() {
        let label = "bootstrap band of alpha, reference".to_string();
        si.push(Series::new(label, &bf, &lo).styled((150, 150, 150), 1));
        si.push(Series::new("", &bf, &hi).styled((150, 150, 150), 1));
    }
    let charts = [
        Chart {
            title: "Mean critical deck SI".into(),
            x_label: "bridge frequency f [Hz]".into(),
            y_label: "mean SI_L [m]".into(),
            log_x: false,
            log_y: false,
            series: si,
            colorbar: None,
        },
        Chart {
            title: "Change of the median alpha against the reference".into(),
            x_label: "bridge frequency f [Hz]".into(),
            y_label: "alpha / alpha_ref - 1 [%]".into(),
            log_x: false,
            log_y: false,
            series: ratio_s,
            colorbar: None,
        },
        Chart {
            title: "Dispersion beta".into(),
            x_label: "bridge frequency f [Hz]".into(),
            y_label: "beta".into(),
            log_x: false,
            log_y: false,
            series: beta,
            colorbar: None,
        },
    ];
    grid_charts(path, &charts, (760, 520))?;
    Ok(())
}

/// Reads the runs and writes `sensitivity.csv`, `sensitivity.txt` and `sensitivity.svg` into
/// `out`; returns the text table.
pub fn compare(specs: &[(String, PathBuf)], out: &Path) -> Result<String, SensitivityError> {
    let runs = read_runs(specs)?;
    std::fs::create_dir_all(out).map_err(|e| FileError::io(out, e))?;
    let write = |name: &str, text: &str| {
        let p = out.join(name);
        std::fs::write(&p, text).map_err(|e| SensitivityError::from(FileError::io(&p, e)))
    };
    let text = comparison_text(&runs);
    write("sensitivity.csv", &comparison_csv(&runs))?;
    write("sensitivity.txt", &text)?;
    comparison_plot(&runs, &out.join("sensitivity.svg"))?;
    Ok(text)
}

#[cfg(test)]
mod tests {
    use super::*;

    use crate::campaign::report::FRAGILITY_CSV_HEADER as HEADER;

    fn csv(rows: &[(f64, usize, f64, f64, f64)]) -> String {
        let mut s = format!("{HEADER}\n");
        for (f, c, m, a, b) in rows {
            let la = a.ln();
            s.push_str(&format!(
                "{f},22,{c},0,0,{m},{la},{b},{a},{la},{b},{},{},0.1,0.3,0.9\n",
                la - 0.1,
                la + 0.1
            ));
        }
        s
    }

    fn run(label: &str, rows: &[(f64, usize, f64, f64, f64)]) -> Run {
        Run {
            label: label.into(),
            rows: crate::campaign::report::parse_fragility_csv(&csv(rows), Path::new("x.csv"))
                .unwrap(),
        }
    }

    #[test]
    fn parses_by_column_name_and_exponentiates_logs() {
        let r = run("a", &[(0.5, 3, 7.0, 6.5, 0.2), (1.0, 0, 4.0, 3.9, 0.15)]);
        assert_eq!(r.rows.len(), 2);
        assert_eq!(r.rows[0].n_censored, 3);
        assert!((r.rows[0].alpha().unwrap() - 6.5).abs() < 1e-12);
        let (lo, hi) = r.rows[1].alpha_band().unwrap();
        assert!((lo - 3.9 * (-0.1f64).exp()).abs() < 1e-12);
        assert!((hi - 3.9 * 0.1f64.exp()).abs() < 1e-12);
    }

    #[test]
    fn a_malformed_run_is_named_by_file_and_line() {
        let d = std::env::temp_dir().join(format!("sensitivity-{}-bad", std::process::id()));
        std::fs::create_dir_all(&d).unwrap();
        let text = csv(&[(0.5, 0, 4.0, 4.0, 0.2)]).replacen("0.5,22,", "0.5,x,", 1);
        std::fs::write(d.join("fragility.csv"), text).unwrap();
        let specs = [("a".to_string(), d.clone()), ("b".to_string(), d.clone())];
        match read_runs(&specs) {
            Err(SensitivityError::File(FileError::Format { path, line, reason })) => {
                assert_eq!((path, line), (d.join("fragility.csv"), 2));
                assert!(reason.contains("n_records"), "{reason}");
            }
            other => panic!("expected a format error, got {other:?}"),
        }
        let _ = std::fs::remove_dir_all(&d);
    }

    #[test]
    fn ratios_are_taken_at_shared_frequencies() {
        let a = run("ref", &[(0.5, 0, 8.0, 8.0, 0.2), (1.0, 0, 4.0, 4.0, 0.2)]);
        let b = run("alt", &[(1.0, 0, 6.0, 6.0, 0.2), (1.5, 0, 3.0, 3.0, 0.2)]);
        let r = alpha_ratios(&a, &b);
        assert_eq!(r.len(), 1);
        assert_eq!(r[0].0, 1.0);
        assert!((r[0].1 - 1.5).abs() < 1e-12);
        let c = comparison_csv(&[a, b]);
        let lines: Vec<&str> = c.lines().collect();
        // comment, header, then 0.5, 1.0, 1.5
        assert_eq!(lines.len(), 5);
        assert!(lines[0].contains("r0=ref") && lines[0].contains("r1=alt"));
        let row1: Vec<&str> = lines[3].split(',').collect();
        assert_eq!(row1[0], "1");
        assert_eq!(row1[1 + 7 + 6].parse::<f64>().unwrap(), 1.5); // r1_alpha_ratio
        assert_eq!(row1[1 + 6].parse::<f64>().unwrap(), 1.0); // r0_alpha_ratio
                                                              // 0.5 Hz exists only in the reference: run 1's columns are empty
        let row0: Vec<&str> = lines[2].split(',').collect();
        assert!(row0[8..].iter().all(|f| f.is_empty()));
    }

    #[test]
    fn text_reports_geometric_mean_ratio_and_rules() {
        let a = run(
            "300 km/h",
            &[
                (1.0, 0, 4.0, 4.0, 0.2),
                (2.0, 0, 3.0, 3.0, 0.2),
                (3.0, 1, 5.0, 5.0, 0.2),
            ],
        );
        let b = run(
            "150 km/h",
            &[
                (1.0, 0, 8.0, 8.0, 0.2),
                (2.0, 0, 6.0, 6.0, 0.2),
                (3.0, 0, 5.0, 5.0, 0.2),
            ],
        );
        let t = comparison_text(&[a, b]);
        // ratios 2, 2, 1: geometric mean 4^(1/3)
        let g = format!("{:.3}", 4f64.powf(1.0 / 3.0));
        assert!(
            t.contains(&format!("geometric mean {g} over 3 frequencies")),
            "{t}"
        );
        assert!(t.contains("lowest 1.000 at 3.00 Hz"), "{t}");
        assert!(t.contains("censored pairs: 1 of 66"), "{t}");
        assert!(t.matches("SI_L [m] =").count() >= 2, "{t}");
    }

    #[test]
    fn one_run_is_not_a_comparison() {
        let e = read_runs(&[("a".into(), PathBuf::from("nowhere"))]).unwrap_err();
        assert!(e.to_string().contains("at least two"));
    }
}
