//! Verification of the baked table against full simulations (docs/METHOD.md section 8.6): motions
//! that are not in the campaign set, at several PGAs and bridge frequencies, simulated with the
//! vehicle model; each run's derailment (max wheel lift >= 28 mm) is set beside the p_f that the
//! table gives for the run's deck SI.
//!
//! The summary groups the runs by p_f band and gives the observed derailment rate per band and
//! the Brier score `mean (p_f - outcome)²` (0 is perfect, 0.25 is what p_f = 0.5 everywhere
//! scores on a balanced set).

use crate::bridge::{deck_motion, ims16, Sdof};
use crate::campaign::bake::BakedTable;
use crate::campaign::run::RunError;
use crate::contact::NonlinearContact;
use crate::products::assess::fit_at;
use crate::records::Record;
use crate::track::TrackParams;
use crate::vehicle::{Outcome, Prepared, SimConfig, Vehicle};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;

/// Settings of a verification.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct VerifyConfig {
    /// Bridge frequencies (Hz).
    pub freqs: Vec<f64>,
    /// PGAs (m/s²); `None` runs each record as recorded.
    pub pgas: Option<Vec<f64>>,
    /// Train speed (km/h).
    pub speed_kmh: f64,
    /// Bridge damping ratio.
    pub zeta: f64,
    /// Derailment criterion (m).
    pub criterion: f64,
}

/// One verification run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct VerifyRow {
    /// Record name.
    pub record: String,
    /// Bridge frequency (Hz).
    pub f_hz: f64,
    /// PGA of the run (m/s²).
    pub pga: f64,
    /// Deck SI of the run (m).
    pub deck_si_m: f64,
    /// p_f read from the table (none: frequency outside the table).
    pub p_f: Option<f64>,
    /// Maximum wheel lift (m).
    pub max_lift_m: f64,
    /// Derailed (lift criterion reached, or the run diverged).
    pub derailed: bool,
    /// Outcome of the simulation as text.
    pub outcome: String,
}

/// Run every (record, frequency, PGA) combination, in parallel, rows in input order.
pub fn verify(
    records: &[Record],
    table: &BakedTable,
    vehicle: &Vehicle,
    contact: &NonlinearContact,
    cfg: &VerifyConfig,
) -> Result<Vec<VerifyRow>, RunError> {
    let speed = cfg.speed_kmh / 3.6;
    let prepared = Prepared::new(vehicle, &TrackParams::default(), contact, speed)?;
    let sim = SimConfig {
        speed,
        stop_at_lift: Some(cfg.criterion),
        ..SimConfig::default()
    };
    let mut jobs = Vec::new();
    for (ri, r) in records.iter().enumerate() {
        let pgas = cfg.pgas.clone().unwrap_or_else(|| vec![r.pga()]);
        for &f in &cfg.freqs {
            for &pga in &pgas {
                jobs.push((ri, f, pga));
            }
        }
    }
    let rows = jobs
        .par_iter()
        .with_max_len(1)
        .map(|&(ri, f, pga)| {
            let r = &records[ri];
            let scale = if r.pga() > 0.0 { pga / r.pga() } else { 0.0 };
            let acc: Vec<f64> = r.acc.iter().map(|a| a * scale).collect();
            let sdof = Sdof::from_frequency(f, cfg.zeta);
            let si = ims16(&sdof, &acc, r.dt).deck.si;
            let res = prepared.run(Some(&deck_motion(&sdof, &acc, r.dt)), &sim);
            let diverged = matches!(res.outcome, Outcome::Diverged { .. });
            VerifyRow {
                record: r.name.clone(),
                f_hz: f,
                pga,
                deck_si_m: si,
                p_f: fit_at(table, f).map(|t| t.p_f(si)),
                max_lift_m: res.max_lift,
                derailed: res.max_lift >= cfg.criterion || diverged,
                outcome: format!("{:?}", res.outcome),
            }
        })
        .collect();
    Ok(rows)
}

/// CSV of the rows.
pub fn rows_csv(rows: &[VerifyRow]) -> String {
    let mut s = String::from("record,f_hz,pga_mps2,deck_si_m,p_f,max_lift_m,derailed,outcome\n");
    for r in rows {
        let _ = writeln!(
            s,
            "{},{},{},{},{},{},{},\"{}\"",
            r.record,
            r.f_hz,
            r.pga,
            r.deck_si_m,
            r.p_f.map(|p| p.to_string()).unwrap_or_default(),
            r.max_lift_m,
            r.derailed,
            r.outcome.replace('"', "'")
        );
    }
    s
}

/// Observed derailment rate per p_f band and the Brier score, as text.
pub fn summary(rows: &[VerifyRow]) -> String {
    let bands = [(0.0, 0.1), (0.1, 0.5), (0.5, 0.9), (0.9, 1.0 + 1e-12)];
    let mut s = String::from("p_f band      runs  derailed  observed rate  mean p_f\n");
    for (lo, hi) in bands {
        let sel: Vec<&VerifyRow> = rows
            .iter()
            .filter(|r| r.p_f.is_some_and(|p| p >= lo && p < hi))
            .collect();
        let n = sel.len();
        let d = sel.iter().filter(|r| r.derailed).count();
        let mp = if n > 0 {
            sel.iter().filter_map(|r| r.p_f).sum::<f64>() / n as f64
        } else {
            f64::NAN
        };
        let rate = if n > 0 { d as f64 / n as f64 } else { f64::NAN };
        let _ = writeln!(
            s,
            "[{lo:.1}, {:.1})  {n:>6}  {d:>8}  {rate:>13.3}  {mp:>8.3}",
            hi.min(1.0)
        );
    }
    let scored: Vec<(f64, f64)> = rows
        .iter()
        .filter_map(|r| r.p_f.map(|p| (p, if r.derailed { 1.0 } else { 0.0 })))
        .collect();
    let brier =
        scored.iter().map(|(p, o)| (p - o) * (p - o)).sum::<f64>() / scored.len().max(1) as f64;
    let _ = writeln!(
        s,
        "Brier score {brier:.4} over {} runs ({} outside the table's frequencies)",
        scored.len(),
        rows.len() - scored.len()
    );
    s
}

/// Horizontal component along azimuth `az_deg` (clockwise from north) from north and east
/// components: `a = a_N cos az + a_E sin az`.
pub fn rotate(north: &Record, east: &Record, az_deg: f64, name: &str) -> Record {
    let (s, c) = az_deg.to_radians().sin_cos();
    let acc = north
        .acc
        .iter()
        .zip(&east.acc)
        .map(|(n, e)| n * c + e * s)
        .collect();
    Record::new(name, north.dt, acc)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rotation_and_summary() {
        let n = Record::new("n", 0.01, vec![1.0, 0.0]);
        let e = Record::new("e", 0.01, vec![0.0, 1.0]);
        let r = rotate(&n, &e, 90.0, "t");
        assert!((r.acc[0]).abs() < 1e-15 && (r.acc[1] - 1.0).abs() < 1e-15);
        let rows = vec![
            VerifyRow {
                record: "a".into(),
                f_hz: 1.0,
                pga: 1.0,
                deck_si_m: 1.0,
                p_f: Some(0.95),
                max_lift_m: 0.03,
                derailed: true,
                outcome: String::new(),
            },
            VerifyRow {
                record: "a".into(),
                f_hz: 1.0,
                pga: 0.5,
                deck_si_m: 0.5,
                p_f: Some(0.05),
                max_lift_m: 0.001,
                derailed: false,
                outcome: String::new(),
            },
        ];
        let s = summary(&rows);
        // Brier = (0.05² + 0.05²)/2 = 0.0025
        assert!(s.contains("Brier score 0.0025"), "{s}");
        assert_eq!(rows_csv(&rows).lines().count(), 3);
    }
}
