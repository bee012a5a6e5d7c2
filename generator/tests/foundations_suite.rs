//! The built-in synthetic suite against the real FEMA P695 far-field set (44 components of the
//! 22 records in `../shared/records/fema-p695-far-field`).
//!
//! Criteria, fixed from the FEMA set's own scatter (not from the suite's output), for each
//! statistic (PGV/PGA, D5-95, PSA/PGA at 7 periods, SI/PGA):
//! * the suite's median lies inside the FEMA [min, max];
//! * the suite's median lies inside the FEMA 16-84 % range (one log-standard deviation of the
//!   real set about its median), i.e. within the record-to-record scatter of FEMA itself;
//! * at least 18 of the 22 motions lie inside the FEMA [min, max]. For a suite drawn from the
//!   FEMA population, a motion falls inside the range of 44 samples with probability
//!   43/45 = 96 %; 18/22 (82 %) leaves room for a 22-motion sample.

use crate::common;

use std::path::PathBuf;

use generator::records::{self, synthetic, ComponentChoice, Record};
use generator::spectra;

fn shared_dir() -> Option<PathBuf> {
    common::shared_dir("the real records")
}

/// Periods (s) at which normalised spectral shapes PSA/PGA are compared.
const SHAPE_T: [f64; 7] = [0.1, 0.2, 0.3, 0.5, 1.0, 2.0, 3.0];

/// Per-record statistics: PGV/PGA (s), D5-95 (s), PSA/PGA at SHAPE_T, SI/PGA (s²).
fn stats(r: &Record) -> Vec<f64> {
    let pga = r.pga();
    let ims = spectra::ims(&r.acc, r.dt);
    let sd = spectra::sd_spectrum(&r.acc, r.dt, &SHAPE_T, 0.05);
    let mut v = vec![ims.pgv / pga, spectra::significant_duration(&r.acc, r.dt)];
    for (t, d) in SHAPE_T.iter().zip(&sd) {
        let w = 2.0 * std::f64::consts::PI / t;
        v.push(w * w * d / pga);
    }
    v.push(ims.si / pga);
    v
}

fn names() -> Vec<String> {
    let mut n = vec!["PGV/PGA s".to_string(), "D5-95 s".into()];
    n.extend(SHAPE_T.iter().map(|t| format!("PSA({t})/PGA")));
    n.push("SI/PGA s2".into());
    n
}

/// Quantile p of a sample (Hyndman-Fan type 7, the crate's own `stats::percentile`).
fn quantile(v: &[f64], p: f64) -> f64 {
    generator::fragility::stats::percentile(v, p)
}

#[test]
fn quantile_of_a_known_sample() {
    let v = [4.0, 1.0, 3.0, 2.0, 5.0];
    assert_eq!(quantile(&v, 0.5), 3.0);
    assert_eq!(quantile(&v, 0.0), 1.0);
    assert_eq!(quantile(&v, 1.0), 5.0);
    assert!((quantile(&v, 0.16) - 1.64).abs() < 1e-12);
}

#[test]
fn suite_falls_within_the_ranges_of_the_fema_set() {
    let Some(shared) = shared_dir() else { return };
    let fema = records::read_folder(
        &shared.join("records/fema-p695-far-field"),
        ComponentChoice::Both,
    )
    .unwrap();
    assert_eq!(fema.len(), 44);
    let suite = synthetic::builtin_suite();
    assert_eq!(suite.len(), 22);
    let sf: Vec<Vec<f64>> = fema.iter().map(stats).collect();
    let ss: Vec<Vec<f64>> = suite.iter().map(stats).collect();
    let mut failures = Vec::new();
    for (j, name) in names().iter().enumerate() {
        let col = |s: &Vec<Vec<f64>>| s.iter().map(|r| r[j]).collect::<Vec<f64>>();
        let (f, s) = (col(&sf), col(&ss));
        let (fmin, f16, fmed, f84, fmax) = (
            quantile(&f, 0.0),
            quantile(&f, 0.16),
            quantile(&f, 0.5),
            quantile(&f, 0.84),
            quantile(&f, 1.0),
        );
        let (smin, smed, smax) = (quantile(&s, 0.0), quantile(&s, 0.5), quantile(&s, 1.0));
        let inside = s.iter().filter(|v| **v >= fmin && **v <= fmax).count();
        eprintln!(
            "{name:>14}: FEMA min {fmin:8.4} p16 {f16:8.4} med {fmed:8.4} p84 {f84:8.4} max {fmax:8.4} | suite min {smin:8.4} med {smed:8.4} max {smax:8.4} | inside {inside}/22"
        );
        if !(fmin..=fmax).contains(&smed) {
            failures.push(format!("{name}: suite median {smed} outside FEMA range"));
        }
        if !(f16..=f84).contains(&smed) {
            failures.push(format!(
                "{name}: suite median {smed} outside FEMA 16-84 % [{f16}, {f84}]"
            ));
        }
        if inside < 18 {
            failures.push(format!(
                "{name}: only {inside}/22 motions inside FEMA range"
            ));
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
    // Magnitudes 6.5-7.6, finite, at rest at both ends, no residual velocity.
    for r in &suite {
        let m = r.meta.magnitude.unwrap();
        assert!((6.5..=7.6).contains(&m));
        assert!(r.acc.iter().all(|a| a.is_finite()));
        assert!(r.acc[0].abs() < 1e-9 * r.pga());
        assert!(r.acc.last().unwrap().abs() < 1e-9 * r.pga());
        let v = spectra::integrate(&r.acc, r.dt);
        let residual = v.last().unwrap().abs();
        assert!(
            residual < 0.02 * spectra::peak_abs(&v),
            "{}: residual velocity {residual}",
            r.name
        );
    }
}

#[test]
fn each_motion_follows_its_target_fourier_spectrum() {
    // Band-averaged |FAS|² of each realisation against its target over 0.2-10 Hz. Neighbouring
    // bins of one realisation are correlated (the window is shorter than the record) and the
    // band sum is dominated by the strongest bins, so a single motion scatters by tens of %;
    // the bound catches unit or scaling errors (factors of 2 or more), and the unit test
    // `mean_fourier_spectrum_of_many_realisations_matches_the_target` checks the mean to 5 %.
    for i in 0..22 {
        let r = synthetic::suite_motion(i);
        let s = synthetic::SCENARIOS[i];
        let p = synthetic::suite_params(i);
        let n = r.acc.len();
        let df = 1.0 / (n as f64 * r.dt);
        let (mut num, mut den) = (0.0, 0.0);
        let k0 = (0.2 / df).ceil() as usize;
        let k1 = (10.0 / df).floor() as usize;
        for k in k0..=k1 {
            // Direct DFT at bin k (slow but independent of the FFT used by the generator).
            let w = -2.0 * std::f64::consts::PI * k as f64 / n as f64;
            let (mut re, mut im) = (0.0, 0.0);
            for (m, a) in r.acc.iter().enumerate() {
                let (sn, cs) = (w * m as f64).sin_cos();
                re += a * cs;
                im += a * sn;
            }
            let x2 = (re * re + im * im) * r.dt * r.dt;
            num += x2;
            den += synthetic::target_fas(&s, &p, k as f64 * df).powi(2);
        }
        let ratio = num / den;
        assert!((0.5..2.0).contains(&ratio), "motion {i}: {ratio}");
    }
}
