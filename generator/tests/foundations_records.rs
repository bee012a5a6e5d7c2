//! Readers against the real records of `../shared/records/` and against malformed files.

use crate::common;

use std::path::{Path, PathBuf};

use generator::records::{self, ComponentChoice, RecordError, Unit};

fn shared_dir() -> Option<PathBuf> {
    common::shared_dir("the real records")
}

/// Minimal CSV split honouring quotes (manifest rows).
fn csv(line: &str) -> Vec<String> {
    let mut out = vec![String::new()];
    let mut q = false;
    for c in line.chars() {
        match c {
            '"' => q = !q,
            ',' if !q => out.push(String::new()),
            _ => out.last_mut().unwrap().push(c),
        }
    }
    out
}

/// Every row of a MANIFEST.csv as (file, dt_s, npts, pga_g, component).
fn manifest_rows(dir: &Path) -> Vec<(String, f64, usize, f64, String)> {
    let text = std::fs::read_to_string(dir.join("MANIFEST.csv")).unwrap();
    let mut lines = text.lines();
    let head = csv(lines.next().unwrap());
    let col = |n: &str| head.iter().position(|h| h == n).unwrap();
    let (f, d, n, p, c) = (
        col("file"),
        col("dt_s"),
        col("npts"),
        col("pga_g"),
        col("component"),
    );
    lines
        .filter(|l| !l.trim().is_empty())
        .map(|l| {
            let r = csv(l);
            (
                r[f].clone(),
                r[d].parse().unwrap(),
                r[n].parse().unwrap(),
                r[p].parse().unwrap(),
                r[c].clone(),
            )
        })
        .collect()
}

#[test]
fn all_44_fema_components_read_and_match_the_manifest() {
    let Some(shared) = shared_dir() else { return };
    let dir = shared.join("records/fema-p695-far-field");
    let rows = manifest_rows(&dir);
    assert_eq!(rows.len(), 44);
    for (file, dt, npts, pga_g, _) in &rows {
        let r = records::read_record(&dir.join(file)).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(r.acc.len(), *npts, "{file}");
        assert!((r.dt - dt).abs() < 5e-5, "{file}: dt {} vs {dt}", r.dt);
        let pga = r.pga() / generator::units::G;
        assert!(
            (pga - pga_g).abs() < 1e-5,
            "{file}: pga {pga} g vs {pga_g} g"
        );
        assert_eq!(r.meta.unit, Some(Unit::G));
    }
}

#[test]
fn nga_west1_and_extra_records_read() {
    let Some(shared) = shared_dir() else { return };
    let dir = shared.join("records/fema-p695-far-field-nga-west1");
    let rows = manifest_rows(&dir);
    assert_eq!(rows.len(), 44);
    for (file, dt, npts, pga_g, _) in &rows {
        let r = records::read_record(&dir.join(file)).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(r.acc.len(), *npts, "{file}");
        assert_eq!(r.acc[0], 0.0, "{file}: inserted zero sample at t = 0");
        assert!((r.dt - dt).abs() < 5e-5, "{file}: dt {} vs {dt}", r.dt);
        assert!(
            (r.pga() / generator::units::G - pga_g).abs() < 1e-5,
            "{file}"
        );
    }
    let dir = shared.join("records/extra");
    for (file, dt, npts, pga_g, comp) in &manifest_rows(&dir) {
        let all = records::read_components(&dir.join(file)).unwrap_or_else(|e| panic!("{e}"));
        let r = all
            .iter()
            .find(|r| all.len() == 1 || r.meta.component.as_deref() == Some(comp.as_str()))
            .unwrap_or_else(|| panic!("{file}: component {comp}"));
        assert_eq!(r.acc.len(), *npts, "{file}");
        assert!((r.dt - dt).abs() < 1e-9, "{file}");
        // JMA manifest PGA was computed as max|a| in gal / 980.665.
        assert!(
            (r.pga() / generator::units::G - pga_g).abs() < 1e-5,
            "{file} {comp}"
        );
    }
}

#[test]
fn rio_dell_two_column_equals_west1_copy_without_leading_zero() {
    let Some(shared) = shared_dir() else { return };
    let a = records::read_record(
        &shared.join("records/fema-p695-far-field/RSN829_CAPEMEND_RIO270.txt"),
    )
    .unwrap();
    let b = records::read_record(
        &shared.join("records/fema-p695-far-field-nga-west1/SortedEQFile_(121321).txt"),
    )
    .unwrap();
    assert_eq!(b.acc.len(), a.acc.len() + 1);
    for (x, y) in a.acc.iter().zip(&b.acc[1..]) {
        assert!((x - y).abs() < 1e-9);
    }
}

#[test]
fn folder_readers_follow_manifest_order() {
    let Some(shared) = shared_dir() else { return };
    let dir = shared.join("records/fema-p695-far-field");
    let first = records::read_folder(&dir, ComponentChoice::First).unwrap();
    assert_eq!(first.len(), 22);
    assert_eq!(first[0].name, "RSN953_NORTHR_MUL009");
    assert_eq!(first[17].name, "RSN829_CAPEMEND_RIO270");
    assert_eq!(first[21].meta.number.as_deref(), Some("22"));
    assert_eq!(first[0].meta.magnitude, Some(6.7));
    let both = records::read_manifest(&dir.join("MANIFEST.csv"), ComponentChoice::Both).unwrap();
    assert_eq!(both.len(), 44);
    assert_eq!(both[1].name, "RSN953_NORTHR_MUL279");
    let extra = records::read_folder(&shared.join("records/extra"), ComponentChoice::Both).unwrap();
    // E1, E2 and the two horizontal JMA components (UD left out).
    assert_eq!(extra.len(), 4);
    assert_eq!(extra[3].meta.component.as_deref(), Some("EW"));
}

// ---------------------------------------------------------------- malformed files

struct TempDir(PathBuf);
impl TempDir {
    fn new(tag: &str) -> TempDir {
        let p = std::env::temp_dir().join(format!(
            "foundations-{tag}-{}-{:?}",
            std::process::id(),
            std::thread::current().id()
        ));
        std::fs::create_dir_all(&p).unwrap();
        TempDir(p)
    }
    fn file(&self, name: &str, body: &str) -> PathBuf {
        let p = self.0.join(name);
        std::fs::write(&p, body).unwrap();
        p
    }
}
impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

const AT2_HEAD: &str = "PEER NGA STRONG MOTION DATABASE RECORD\nEv, 1/1/2000, Sta, X\n\
                        ACCELERATION TIME SERIES IN UNITS OF G\n";

fn err_text(e: &RecordError) -> String {
    e.to_string()
}

#[test]
fn malformed_files_name_file_and_line() {
    let t = TempDir::new("bad");
    // Truncated AT2: NPTS 6, 4 values.
    let p = t.file(
        "trunc.AT2",
        &format!("{AT2_HEAD}NPTS=      6, DT=   .0100 SEC\n .1 .2 .3\n .4\n"),
    );
    let e = records::read_record(&p).unwrap_err();
    assert!(
        matches!(
            e,
            RecordError::NptsMismatch {
                line: 4,
                declared: 6,
                found: 4,
                ..
            }
        ),
        "{e}"
    );
    assert!(err_text(&e).contains("trunc.AT2:4"), "{e}");
    // Too many values is also a mismatch.
    let p = t.file(
        "long.AT2",
        &format!("{AT2_HEAD}NPTS=      2, DT=   .0100 SEC\n .1 .2 .3\n"),
    );
    assert!(matches!(
        records::read_record(&p).unwrap_err(),
        RecordError::NptsMismatch { found: 3, .. }
    ));
    // NaN on line 6.
    let p = t.file(
        "nan.AT2",
        &format!("{AT2_HEAD}NPTS=      4, DT=   .0100 SEC\n .1 .2\n NaN .3\n"),
    );
    let e = records::read_record(&p).unwrap_err();
    assert!(matches!(e, RecordError::NonFinite { line: 6, .. }), "{e}");
    assert!(err_text(&e).contains("nan.AT2:6"), "{e}");
    // dt <= 0.
    let p = t.file(
        "dt0.AT2",
        &format!("{AT2_HEAD}NPTS=      2, DT=   .0000 SEC\n .1 .2\n"),
    );
    let e = records::read_record(&p).unwrap_err();
    assert!(matches!(e, RecordError::BadDt { line: 4, .. }), "{e}");
    let p = t.file(
        "dtneg.AT2",
        &format!("{AT2_HEAD}NPTS=      2, DT=  -.0100 SEC\n .1 .2\n"),
    );
    assert!(matches!(
        records::read_record(&p).unwrap_err(),
        RecordError::BadDt { line: 4, .. }
    ));
    // Unknown unit.
    let p = t.file(
        "unit.AT2",
        "PEER NGA STRONG MOTION DATABASE RECORD\nEv, d, S, X\n\
         ACCELERATION TIME SERIES IN UNITS OF FURLONG/FORTNIGHT2\nNPTS=  1, DT= .01 SEC\n .1\n",
    );
    let e = records::read_record(&p).unwrap_err();
    assert!(matches!(e, RecordError::UnknownUnit { line: 3, .. }), "{e}");
    assert!(err_text(&e).contains("unit.AT2:3"), "{e}");
    // A garbage token names its line.
    let p = t.file(
        "tok.AT2",
        &format!("{AT2_HEAD}NPTS=      2, DT=   .0100 SEC\n .1\n abc\n"),
    );
    assert!(matches!(
        records::read_record(&p).unwrap_err(),
        RecordError::Malformed { line: 6, .. }
    ));
    // Two-column text: unknown unit in the header, NaN, non-uniform time, a line with 3 fields.
    let p = t.file("u.csv", "time_s,acc_furlongs\n0,1\n0.01,2\n");
    assert!(matches!(
        records::read_record(&p).unwrap_err(),
        RecordError::UnknownUnit { line: 1, .. }
    ));
    let p = t.file("RSN1_nan.txt", "0 0.1\n0.01 nan\n");
    let e = records::read_record(&p).unwrap_err();
    assert!(matches!(e, RecordError::NonFinite { line: 2, .. }), "{e}");
    let p = t.file("RSN2_dt.txt", "0 0.1\n0 0.2\n0 0.3\n");
    assert!(matches!(
        records::read_record(&p).unwrap_err(),
        RecordError::BadDt { .. }
    ));
    let p = t.file("RSN3_cols.txt", "0 0.1\n0.01 0.2 9\n");
    assert!(matches!(
        records::read_record(&p).unwrap_err(),
        RecordError::Malformed { line: 2, .. }
    ));
    // ELCENTRO.DAT layout with a declared count that does not match.
    let p = t.file(
        "E.DAT",
        "title\n3 points at equal spacing of 0.02 sec\nThe units are (g)\n*** Begin data ***\n\
         0.1 0.2\n*** End Data ***\n",
    );
    assert!(matches!(
        records::read_record(&p).unwrap_err(),
        RecordError::NptsMismatch {
            line: 2,
            declared: 3,
            found: 2,
            ..
        }
    ));
    // Missing file.
    assert!(matches!(
        records::read_record(&t.0.join("missing.AT2")).unwrap_err(),
        RecordError::Io { .. }
    ));
}

#[test]
fn knet_ascii_reads_with_scale_and_mean_removal() {
    let t = TempDir::new("knet");
    let body = "Origin Time       2011/03/11 14:46:00\nLat.              38.103\n\
Long.             142.860\nDepth. (km)       24\nMag.              9.0\n\
Station Code      MYG004\nStation Lat.      38.7294\nStation Long.     141.0218\n\
Station Height(m) 230\nRecord Time       2011/03/11 14:46:23\nSampling Freq(Hz) 100Hz\n\
Duration Time(s)  300\nDir.              N-S\nScale Factor      3920(gal)/6182761\n\
Max. Acc. (gal)   2700.325\nLast Correction   2011/03/11 14:46:08\nMemo.\n\
  100  200  300  100  100  100  100  100\n  100  100\n";
    let p = t.file("MYG0041103111446.NS", body);
    let r = records::read_record(&p).unwrap();
    assert_eq!(r.acc.len(), 10);
    assert!((r.dt - 0.01).abs() < 1e-15);
    let s = 3920.0 / 6182761.0 * 0.01; // m/s² per count
    let mean = 1300.0 / 10.0;
    assert!((r.acc[2] - (300.0 - mean) * s).abs() < 1e-12);
    assert!(r.acc.iter().sum::<f64>().abs() < 1e-12);
    assert_eq!(r.meta.component.as_deref(), Some("N-S"));
    assert_eq!(r.meta.magnitude, Some(9.0));
    // A broken scale factor names its line (14).
    let p = t.file(
        "bad.NS",
        &body.replace("3920(gal)/6182761", "3920(gal)6182761"),
    );
    assert!(matches!(
        records::read_record(&p).unwrap_err(),
        RecordError::Malformed { line: 14, .. }
    ));
}
