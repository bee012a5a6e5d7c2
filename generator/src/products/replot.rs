//! `generator campaign replot DIR`: redraws a finished campaign's plots from the CSV files it saved,
//! without running a simulation.
//!
//! | plot | drawn from |
//! |---|---|
//! | `cv.svg` | `cv.csv` (frequencies of `fragility.csv`) |
//! | `fragility.svg`, `cloud.svg` | `fragility.csv` (the moment fits, `ln_alpha` and `beta`) |
//! | `si_critical.svg` | `pairs.csv` (column `SI_d`, `censored`) and `fragility.csv` (mean SI_L; the rule is refitted to it as the campaign does) |
//! | `ida.svg` | `ida.csv` and `campaign.json` (the criterion) |
//! | `critical_si.svg` | `comparison.csv` (a campaign's `criteria/` folder) |
//! | `NAME.svg` | `NAME.csv` of `generator campaign verify` (header `record,f_hz,pga_mps2,deck_si_m,...`) and the table given with `--table` |
//!
//! The CSVs hold every value with its shortest round-trip decimal, so the plots redrawn from a
//! campaign's folder are those the campaign drew. A plot whose files are missing is skipped
//! and named in [`Replotted::skipped`].

use std::path::{Path, PathBuf};

use crate::campaign::plots::{self as cp, CriterionAlphas, IdaCurve, PairPoint};
use crate::campaign::report::read_fragility_csv;
use crate::campaign::FrequencyStats;
use crate::files::{read_text, FileError};
use crate::plots::PlotError;

/// Why a folder could not be replotted.
#[derive(Debug, thiserror::Error)]
pub enum ReplotError {
    /// A file could not be read, or a malformed CSV or JSON file.
    #[error(transparent)]
    File(#[from] FileError),
    /// The table given for a verify plot could not be read.
    #[error("{0}")]
    Table(#[from] crate::campaign::bake::BakeError),
    /// A verify plot failed.
    #[error(transparent)]
    Assess(#[from] crate::products::assess::AssessError),
    /// A plot failed.
    #[error(transparent)]
    Plot(#[from] PlotError),
}

/// The plots `replot` can draw.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum PlotKind {
    /// `cv.svg`.
    Cv,
    /// `fragility.svg`.
    Fragility,
    /// `cloud.svg`.
    Cloud,
    /// `si_critical.svg`.
    SiCritical,
    /// `ida.svg`.
    Ida,
    /// `critical_si.svg` of a `criteria/` folder.
    Criteria,
    /// The cloud map of each `generator campaign verify` CSV.
    Verify,
}

/// What [`replot`] did.
#[derive(Debug, Default)]
pub struct Replotted {
    /// The files written.
    pub written: Vec<PathBuf>,
    /// The plots left out, with the reason.
    pub skipped: Vec<(PlotKind, String)>,
}

/// A CSV file: its header and rows (fields split at commas; a quoted last field may hold
/// commas, it is never read).
struct Csv {
    path: PathBuf,
    header: Vec<String>,
    rows: Vec<(usize, Vec<String>)>,
}

impl Csv {
    fn read(path: &Path) -> Result<Csv, ReplotError> {
        let text = read_text(path)?;
        let mut lines = text
            .lines()
            .enumerate()
            .filter(|(_, l)| !l.trim().is_empty() && !l.starts_with('#'));
        let header = match lines.next() {
            Some((_, h)) => h.split(',').map(|c| c.trim().to_string()).collect(),
            None => return Err(FileError::format(path, 1, "empty file (expected a header)").into()),
        };
        let rows = lines
            .map(|(i, l)| (i + 1, l.split(',').map(|c| c.trim().to_string()).collect()))
            .collect();
        Ok(Csv {
            path: path.to_path_buf(),
            header,
            rows,
        })
    }

    fn err(&self, line: usize, reason: String) -> ReplotError {
        FileError::format(&self.path, line, reason).into()
    }

    fn col(&self, name: &str) -> Result<usize, ReplotError> {
        self.header
            .iter()
            .position(|h| h == name)
            .ok_or_else(|| self.err(1, format!("no column `{name}`")))
    }

    fn field<'a>(&self, line: usize, row: &'a [String], c: usize) -> Result<&'a str, ReplotError> {
        row.get(c).map(String::as_str).ok_or_else(|| {
            self.err(
                line,
                format!("{} fields, expected at least {}", row.len(), c + 1),
            )
        })
    }

    /// A number; an empty field reads `None`.
    fn opt(&self, line: usize, row: &[String], c: usize) -> Result<Option<f64>, ReplotError> {
        let f = self.field(line, row, c)?;
        if f.is_empty() {
            return Ok(None);
        }
        f.parse::<f64>().map(Some).map_err(|_| {
            self.err(
                line,
                format!("`{f}` in column `{}` is not a number", self.header[c]),
            )
        })
    }

    fn num(&self, line: usize, row: &[String], c: usize) -> Result<f64, ReplotError> {
        self.opt(line, row, c)?
            .ok_or_else(|| self.err(line, format!("empty column `{}`", self.header[c])))
    }

    fn flag(&self, line: usize, row: &[String], c: usize) -> Result<bool, ReplotError> {
        match self.field(line, row, c)? {
            "true" => Ok(true),
            "false" => Ok(false),
            f => Err(self.err(
                line,
                format!("`{f}` in column `{}` is not true/false", self.header[c]),
            )),
        }
    }
}

/// The per-frequency statistics of a `fragility.csv` (with the CVs of `cv`, NaN without):
/// everything the plots use; the maximum-likelihood fit and the bootstrap are left out.
fn read_stats(fragility: &Path, cv: Option<&Csv>) -> Result<Vec<FrequencyStats>, ReplotError> {
    let mut stats: Vec<FrequencyStats> = read_fragility_csv(fragility)?
        .into_iter()
        .map(|r| FrequencyStats {
            freq_hz: r.freq_hz,
            n_records: r.n_records,
            n_censored: r.n_censored,
            n_non_monotonic: r.n_non_monotonic,
            n_diverged: r.n_diverged,
            mean_si_l: r.mean_si_l_m,
            cv: [f64::NAN; 16],
            moments: r.moments,
            mle: None,
            bootstrap: None,
        })
        .collect();
    if let Some(cv) = cv {
        let cols: Vec<usize> = crate::campaign::IM_NAMES
            .iter()
            .map(|n| cv.col(n))
            .collect::<Result<_, _>>()?;
        let c_f = cv.col("freq_hz")?;
        if cv.rows.len() != stats.len() {
            return Err(cv.err(
                0,
                format!(
                    "{} rows, {} has {}",
                    cv.rows.len(),
                    fragility.display(),
                    stats.len()
                ),
            ));
        }
        for ((line, row), st) in cv.rows.iter().zip(stats.iter_mut()) {
            let f = cv.num(*line, row, c_f)?;
            if f != st.freq_hz {
                return Err(cv.err(
                    *line,
                    format!("frequency {f} where fragility.csv has {}", st.freq_hz),
                ));
            }
            for (j, &c) in cols.iter().enumerate() {
                st.cv[j] = cv.opt(*line, row, c)?.unwrap_or(f64::NAN);
            }
        }
    }
    Ok(stats)
}

/// The frequency index of `f` in `freqs` (exact: both files print the same values).
fn freq_index(csv: &Csv, line: usize, freqs: &[f64], f: f64) -> Result<usize, ReplotError> {
    freqs
        .iter()
        .position(|&x| x == f)
        .ok_or_else(|| csv.err(line, format!("frequency {f} is not in fragility.csv")))
}

/// The index of `name` among `names`, appended when new (records in order of appearance).
fn record_index(names: &mut Vec<String>, name: &str) -> usize {
    match names.iter().position(|n| n == name) {
        Some(i) => i,
        None => {
            names.push(name.to_string());
            names.len() - 1
        }
    }
}

fn read_pairs(csv: &Csv, freqs: &[f64]) -> Result<Vec<PairPoint>, ReplotError> {
    let (c_r, c_f, c_c, c_si) = (
        csv.col("record")?,
        csv.col("freq_hz")?,
        csv.col("censored")?,
        csv.col("SI_d")?,
    );
    let mut names = Vec::new();
    let mut out = Vec::new();
    for (line, row) in &csv.rows {
        let f = csv.num(*line, row, c_f)?;
        out.push(PairPoint {
            record: record_index(&mut names, csv.field(*line, row, c_r)?),
            freq: freq_index(csv, *line, freqs, f)?,
            censored: csv.flag(*line, row, c_c)?,
            deck_si: csv.num(*line, row, c_si)?,
        });
    }
    Ok(out)
}

fn read_ida(csv: &Csv, freqs: &[f64]) -> Result<Vec<IdaCurve>, ReplotError> {
    let (c_r, c_f, c_p, c_l) = (
        csv.col("record")?,
        csv.col("freq_hz")?,
        csv.col("pga")?,
        csv.col("max_lift_m")?,
    );
    let mut out: Vec<IdaCurve> = Vec::new();
    let mut last: Option<(String, usize)> = None;
    for (line, row) in &csv.rows {
        let name = csv.field(*line, row, c_r)?.to_string();
        let fi = freq_index(csv, *line, freqs, csv.num(*line, row, c_f)?)?;
        let point = (csv.num(*line, row, c_p)?, csv.num(*line, row, c_l)?);
        let key = Some((name, fi));
        match out.last_mut() {
            Some(c) if key == last => c.points.push(point),
            _ => out.push(IdaCurve {
                freq: fi,
                points: vec![point],
            }),
        }
        last = key;
    }
    Ok(out)
}

/// The criterion (m) of a campaign's `campaign.json`.
fn read_criterion(path: &Path) -> Result<f64, ReplotError> {
    let text = read_text(path)?;
    let v: serde_json::Value = serde_json::from_str(&text)
        .map_err(|e| FileError::format(path, e.line(), e.to_string()))?;
    v["settings"]["criterion"]
        .as_f64()
        .ok_or_else(|| FileError::format(path, 0, "no settings.criterion").into())
}

/// The per-criterion median alpha of a `comparison.csv` (columns `NAME_alpha_m`).
fn read_comparison(csv: &Csv) -> Result<Vec<CriterionAlphas>, ReplotError> {
    let c_f = csv.col("freq_hz")?;
    let mut per = Vec::new();
    for (c, h) in csv.header.iter().enumerate() {
        let Some(name) = h.strip_suffix("_alpha_m") else {
            continue;
        };
        let mut pts = Vec::new();
        for (line, row) in &csv.rows {
            if let Some(a) = csv.opt(*line, row, c)? {
                pts.push((csv.num(*line, row, c_f)?, a));
            }
        }
        per.push((name.to_string(), pts));
    }
    if per.is_empty() {
        return Err(csv.err(1, "no column NAME_alpha_m".into()));
    }
    Ok(per)
}

/// The points of a `generator campaign verify` CSV on the table's cloud map (D: derailed). A row whose
/// p_f differs from the table's at its (f, SI) means the table is not the one verified: an
/// error.
fn verify_points(
    csv: &Csv,
    table: &crate::campaign::bake::BakedTable,
) -> Result<Vec<crate::products::assess::MapPoint>, ReplotError> {
    let (c_f, c_si, c_p, c_d) = (
        csv.col("f_hz")?,
        csv.col("deck_si_m")?,
        csv.col("p_f")?,
        csv.col("derailed")?,
    );
    let mut out = Vec::new();
    for (line, row) in &csv.rows {
        let (f, si) = (csv.num(*line, row, c_f)?, csv.num(*line, row, c_si)?);
        if let (Some(p), Some(fit)) = (
            csv.opt(*line, row, c_p)?,
            crate::products::assess::fit_at(table, f),
        ) {
            let q = fit.p_f(si);
            if (p - q).abs() > 1e-9 * p.abs().max(1e-12) + 1e-15 {
                return Err(csv.err(
                    *line,
                    format!("p_f {p} where the table gives {q}: not the table that was verified"),
                ));
            }
        }
        out.push(crate::products::assess::MapPoint {
            label: if csv.flag(*line, row, c_d)? {
                "D".into()
            } else {
                String::new()
            },
            f_hz: f,
            si_m: si,
        });
    }
    Ok(out)
}

/// Is `path` a `generator campaign verify` CSV (by its header)?
fn is_verify_csv(path: &Path) -> bool {
    path.extension().is_some_and(|e| e == "csv")
        && std::fs::read_to_string(path)
            .map(|t| t.starts_with("record,f_hz,pga_mps2,deck_si_m,p_f,"))
            .unwrap_or(false)
}

/// Redraws the plots of `dir` (all it has the files for, or those of `only`). `table`: the
/// baked table (JSON) of the verify CSVs.
pub fn replot(
    dir: &Path,
    only: &[PlotKind],
    table: Option<&Path>,
) -> Result<Replotted, ReplotError> {
    let want = |k: PlotKind| only.is_empty() || only.contains(&k);
    let mut done = Replotted::default();
    let has = |name: &str| dir.join(name).is_file();
    let mut skip = |k: PlotKind, why: &str| {
        if want(k) {
            done.skipped.push((k, why.to_string()));
        }
    };
    let stats = if has("fragility.csv") {
        let cv = if has("cv.csv") {
            Some(Csv::read(&dir.join("cv.csv"))?)
        } else {
            None
        };
        Some(read_stats(&dir.join("fragility.csv"), cv.as_ref())?)
    } else {
        // a criteria/ or verify folder has none: only a plot asked for by name is reported
        if !only.is_empty() {
            for k in [
                PlotKind::Cv,
                PlotKind::Fragility,
                PlotKind::Cloud,
                PlotKind::SiCritical,
                PlotKind::Ida,
            ] {
                skip(k, "no fragility.csv");
            }
        }
        None
    };
    let mut wrote = |p: PathBuf, drawn: bool| {
        if drawn {
            done.written.push(p);
        }
    };
    if let Some(stats) = &stats {
        let freqs: Vec<f64> = stats.iter().map(|s| s.freq_hz).collect();
        let si = crate::campaign::report::si_grid(stats);
        if want(PlotKind::Cv) {
            let p = dir.join("cv.svg");
            wrote(p.clone(), has("cv.csv") && cp::cv_plot(&p, stats)?);
        }
        if want(PlotKind::Fragility) {
            let p = dir.join("fragility.svg");
            wrote(p.clone(), cp::fragility_plot(&p, stats, &si)?);
        }
        if want(PlotKind::Cloud) && stats.iter().any(|s| s.moments.is_some()) {
            let p = dir.join("cloud.svg");
            cp::cloud_map(&p, stats, &si, &[])?;
            wrote(p, true);
        }
        if want(PlotKind::SiCritical) && has("pairs.csv") {
            let pairs = read_pairs(&Csv::read(&dir.join("pairs.csv"))?, &freqs)?;
            let rule = crate::campaign::report::mean_si_rule(stats);
            let p = dir.join("si_critical.svg");
            wrote(
                p.clone(),
                cp::si_critical_plot(&p, stats, &pairs, rule.as_ref())?,
            );
        }
        if want(PlotKind::Ida) && has("ida.csv") && has("campaign.json") {
            let ida = read_ida(&Csv::read(&dir.join("ida.csv"))?, &freqs)?;
            let criterion = read_criterion(&dir.join("campaign.json"))?;
            if !ida.is_empty() {
                let p = dir.join("ida.svg");
                cp::ida_plot(&p, &freqs, &ida, criterion)?;
                wrote(p, true);
            }
        }
    }
    if want(PlotKind::Criteria) && has("comparison.csv") {
        let per = read_comparison(&Csv::read(&dir.join("comparison.csv"))?)?;
        let p = dir.join("critical_si.svg");
        wrote(p.clone(), cp::criteria_plot(&p, &per)?);
    }
    let mut verify_csvs: Vec<PathBuf> = if want(PlotKind::Verify) {
        std::fs::read_dir(dir)
            .map_err(|e| FileError::io(dir, e))?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| is_verify_csv(p))
            .collect()
    } else {
        Vec::new()
    };
    verify_csvs.sort();
    if !verify_csvs.is_empty() {
        match table {
            Some(t) => {
                let table = crate::campaign::bake::read_table(t)?;
                for csv in &verify_csvs {
                    let points = verify_points(&Csv::read(csv)?, &table)?;
                    let p = csv.with_extension("svg");
                    crate::products::assess::plot_cloud_map(&p, &table, &points)?;
                    wrote(p, true);
                }
            }
            None => done.skipped.push((
                PlotKind::Verify,
                "verify CSVs need the table they were verified against (--table)".into(),
            )),
        }
    }
    if stats.is_some() {
        if want(PlotKind::SiCritical) && !has("pairs.csv") {
            done.skipped
                .push((PlotKind::SiCritical, "no pairs.csv".into()));
        }
        if want(PlotKind::Cv) && !has("cv.csv") {
            done.skipped.push((PlotKind::Cv, "no cv.csv".into()));
        }
        if want(PlotKind::Ida) && !(has("ida.csv") && has("campaign.json")) {
            done.skipped.push((
                PlotKind::Ida,
                "no ida.csv and campaign.json (the runs of each IDA are not in pairs.csv)".into(),
            ));
        }
    }
    if only.contains(&PlotKind::Criteria) && !has("comparison.csv") {
        done.skipped
            .push((PlotKind::Criteria, "no comparison.csv".into()));
    }
    Ok(done)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fragility::Lognormal;

    fn folder(name: &str, files: &[(&str, &str)]) -> PathBuf {
        let d = std::env::temp_dir().join(format!("replot-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        for (f, text) in files {
            std::fs::write(d.join(f), text).unwrap();
        }
        d
    }

    const FRAGILITY: &str = "freq_hz,n_records,n_censored,n_non_monotonic,n_diverged,mean_si_l_m,ln_alpha,beta,alpha_m,mle_ln_alpha,mle_beta,boot_ln_alpha_lo,boot_ln_alpha_hi,boot_beta_lo,boot_beta_hi,boot_level\n\
        1,2,0,0,0,2.5,0.9,0.2,2.4596031111569494,,,,,,,\n\
        2,2,1,0,0,,,,,,,,,,,\n";

    #[test]
    fn fragility_rows_read_back_with_their_fits() {
        let d = folder("read", &[("fragility.csv", FRAGILITY)]);
        let stats = read_stats(&d.join("fragility.csv"), None).unwrap();
        assert_eq!(stats.len(), 2);
        assert_eq!(stats[0].freq_hz, 1.0);
        assert_eq!(stats[0].mean_si_l, 2.5);
        assert_eq!(
            stats[0].moments,
            Some(Lognormal {
                ln_alpha: 0.9,
                beta: 0.2
            })
        );
        assert_eq!(stats[1].n_censored, 1);
        assert!(stats[1].moments.is_none() && stats[1].mean_si_l.is_nan());
        // only the fitted frequency makes a curve; no cv.csv, no pairs.csv: skipped, named
        let done = replot(&d, &[], None).unwrap();
        let names: Vec<String> = done
            .written
            .iter()
            .map(|p| p.file_name().unwrap().to_string_lossy().into_owned())
            .collect();
        assert_eq!(names, ["fragility.svg", "cloud.svg"]);
        let skipped: Vec<PlotKind> = done.skipped.iter().map(|s| s.0).collect();
        assert_eq!(skipped, [PlotKind::SiCritical, PlotKind::Cv, PlotKind::Ida]);
        let _ = std::fs::remove_dir_all(&d);
    }

    #[test]
    fn a_bad_number_is_named_by_file_and_line() {
        let bad = FRAGILITY.replace("2.5,0.9", "2.5,zero");
        let d = folder("bad", &[("fragility.csv", &bad)]);
        match replot(&d, &[], None) {
            Err(ReplotError::File(FileError::Format { path, line, reason })) => {
                assert!(path.ends_with("fragility.csv"));
                assert_eq!(line, 2);
                assert!(
                    reason.contains("`zero`") && reason.contains("ln_alpha"),
                    "{reason}"
                );
            }
            other => panic!("expected a format error, got {other:?}"),
        }
        let _ = std::fs::remove_dir_all(&d);
    }

    #[test]
    fn rows_out_of_order_or_short_are_refused_by_file_and_line() {
        let swapped = {
            let l: Vec<&str> = FRAGILITY.lines().collect();
            format!("{}\n{}\n{}\n", l[0], l[2], l[1])
        };
        let short = FRAGILITY.replace(",2.4596031111569494,,,,,,,", ",2.4596031111569494");
        for (name, text, want) in [("swapped", swapped, "ascend"), ("short", short, "9 fields")] {
            let d = folder(name, &[("fragility.csv", &text)]);
            let e = replot(&d, &[], None).unwrap_err().to_string();
            assert!(e.contains("fragility.csv:") && e.contains(want), "{e}");
            let line = if name == "swapped" { ":3:" } else { ":2:" };
            assert!(e.contains(line), "{e}");
            let _ = std::fs::remove_dir_all(&d);
        }
    }

    #[test]
    fn pairs_at_a_frequency_the_fragility_lacks_are_refused() {
        let pairs = "record,freq_hz,censored,SI_d\nA,1,false,2.4\nA,3,false,2.6\n";
        let d = folder(
            "pairs",
            &[("fragility.csv", FRAGILITY), ("pairs.csv", pairs)],
        );
        let e = replot(&d, &[PlotKind::SiCritical], None).unwrap_err();
        let text = e.to_string();
        assert!(
            text.contains("pairs.csv:3") && text.contains("frequency 3"),
            "{text}"
        );
        let _ = std::fs::remove_dir_all(&d);
    }

    #[test]
    fn comparison_columns_are_found_by_name() {
        let text = "freq_hz,lift_n_censored,lift_mean_si_l_m,lift_alpha_m,lift_beta,yq_n_censored,yq_mean_si_l_m,yq_alpha_m,yq_beta\n\
            0.5,0,2.9,2.8,0.1,0,2.2,2.1,0.2\n\
            1,0,4.9,4.8,0.1,3,,,\n";
        let d = folder("cmp", &[("comparison.csv", text)]);
        let per = read_comparison(&Csv::read(&d.join("comparison.csv")).unwrap()).unwrap();
        assert_eq!(
            per,
            vec![
                ("lift".to_string(), vec![(0.5, 2.8), (1.0, 4.8)]),
                ("yq".to_string(), vec![(0.5, 2.1)]),
            ]
        );
        let done = replot(&d, &[], None).unwrap();
        assert!(done.written[0].ends_with("critical_si.svg"));
        let _ = std::fs::remove_dir_all(&d);
    }

    #[test]
    fn verify_rows_are_checked_against_the_table() {
        let t = Path::new(env!("CARGO_MANIFEST_DIR")).join("../tables/derailment_fragility.json");
        let table = crate::campaign::bake::read_table(&t).unwrap();
        // at an entry's median alpha p_f is 0.5 whatever beta is (the device's alpha: the
        // binary table's f32 ln alpha)
        let e = &table.entries[1];
        let alpha = (e.ln_alpha as f32 as f64).exp();
        let head = "record,f_hz,pga_mps2,deck_si_m,p_f,max_lift_m,derailed,outcome\n";
        let good = format!(
            "{head}A,{},2,{alpha},0.5,0.03,true,\"Completed\"\nB,{},1,1,,0.001,false,\"Completed\"\n",
            e.f_hz, e.f_hz
        );
        let d = folder("verify", &[("v.csv", &good)]);
        let done = replot(&d, &[], Some(&t)).unwrap();
        assert_eq!(done.written, [d.join("v.svg")]);
        let pts = verify_points(&Csv::read(&d.join("v.csv")).unwrap(), &table).unwrap();
        assert_eq!(pts[0].label, "D");
        assert_eq!(pts[1].label, "");
        // the same run with another p_f was verified against another table: refused
        let bad = good.replace(",0.5,", ",0.9,");
        std::fs::write(d.join("v.csv"), bad).unwrap();
        let e = replot(&d, &[], Some(&t)).unwrap_err().to_string();
        assert!(e.contains("v.csv:2") && e.contains("not the table"), "{e}");
        // without a table the verify plot is skipped and said so
        let done = replot(&d, &[], None).unwrap();
        assert_eq!(done.skipped[0].0, PlotKind::Verify);
        let _ = std::fs::remove_dir_all(&d);
    }
}
