//! Bad files and flags end with a clear message and exit code 1, before any work is sized by
//! them: never an allocation failure, a backtrace, or inf/NaN printed with exit code 0.

use std::path::{Path, PathBuf};
use std::process::Command;

/// Runs the generator: (exit code, stdout, stderr).
fn run(args: &[&str]) -> (Option<i32>, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_generator"))
        .args(args)
        .output()
        .expect("binary runs");
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// Asserts a refusal: exit code 1, no panic or abort, and every one of `needles` in stderr.
fn refused(args: &[&str], needles: &[&str]) {
    let (code, out, err) = run(args);
    assert_eq!(
        code,
        Some(1),
        "{args:?}: expected exit code 1\nstdout: {out}\nstderr: {err}"
    );
    assert!(
        !err.contains("panicked") && !err.contains("backtrace") && !err.contains("memory"),
        "{args:?}: {err}"
    );
    for n in needles {
        assert!(err.contains(n), "{args:?}: `{n}` not in stderr:\n{err}");
    }
}

fn tmp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("bounded-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn write(dir: &Path, name: &str, text: &str) -> String {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p.to_string_lossy().into_owned()
}

/// A NGA-West2 AT2 file with the given NPTS and DT fields and data lines.
fn at2(npts: &str, dt: &str, data: &str) -> String {
    format!(
        "PEER NGA STRONG MOTION DATABASE RECORD\nEv, 1/1/2000, Sta, HNE\n\
         ACCELERATION TIME SERIES IN UNITS OF G\n\
         NPTS={npts}, DT={dt} SEC\n{data}\n"
    )
}

#[test]
fn an_at2_header_count_does_not_size_an_allocation() {
    let d = tmp_dir("npts");
    let f = write(&d, "big.AT2", &at2("999999999999", "0.01", "0.1 0.2 0.05"));
    refused(
        &["ims", &f],
        &[
            "big.AT2:4",
            "header declares 999999999999 points but the data hold 3",
        ],
    );
}

#[test]
fn a_time_step_of_a_million_seconds_is_refused_before_any_resample() {
    let d = tmp_dir("dt");
    let f = write(&d, "slow.AT2", &at2("3", "1e6", "0.1 0.2 0.05"));
    refused(&["ims", &f], &["slow.AT2:4", "bad time step 1000000 s"]);
    refused(
        &["device", "replay", &f, "--bridge-freq", "2.9"],
        &["slow.AT2:4", "bad time step"],
    );
    // the same in the other readers: a two-column file, K-NET (1e-6 Hz), JMA (1e-6 Hz)
    let t = write(&d, "slow.csv", "time_s,acc_g\n0,0.1\n1e6,0.2\n2e6,0.1\n");
    refused(&["ims", &t], &["slow.csv:3", "bad time step"]);
    let k = write(
        &d,
        "slow.NS",
        &knet("0.000001Hz", "3920(gal)/6182761", "1 2 3"),
    );
    refused(&["ims", &k], &["slow.NS:11", "bad time step"]);
    let j = write(&d, "slow_jma.csv", &jma("0.000001Hz", "0.1,0.2,0.3"));
    refused(&["ims", &j], &["slow_jma.csv:4", "bad time step"]);
}

#[test]
fn a_record_longer_than_half_an_hour_is_refused() {
    let d = tmp_dir("long");
    // 2 samples 0.5 s apart per line... 4000 samples at 1 s: 3999 s
    let data: String = (0..4000)
        .map(|i| format!("{}\n", (i % 7) as f64 * 0.01))
        .collect();
    let f = write(&d, "long.AT2", &at2("4000", "1.0", &data));
    refused(&["ims", &f], &["long.AT2:4", "3999 s", "1800 s"]);
}

#[test]
fn values_that_overflow_after_unit_conversion_are_refused_with_file_and_line() {
    let d = tmp_dir("inf");
    // 1e308 g is infinite in m/s2 (and read as "scaled by 0.0000" before)
    let f = write(&d, "huge.AT2", &at2("3", "0.01", "0.1\n1e308\n0.05"));
    refused(&["ims", &f, "--pga", "3"], &["huge.AT2:6", "`1e308`"]);
    // finite but beyond 100 g: a unit error
    let f = write(&d, "unit.AT2", &at2("3", "0.01", "0.1 250.0 0.05"));
    refused(&["ims", &f], &["unit.AT2:5", "100 g"]);
    // K-NET: counts times the scale factor beyond 100 g
    let k = write(&d, "huge.NS", &knet("100Hz", "3920(gal)/1", "1 2\n3 40000"));
    refused(&["ims", &k], &["huge.NS:19", "`40000`"]);
    // JMA in gal
    let j = write(&d, "huge_jma.csv", &jma("100Hz", "0.1,0.2,0.3\n1e306,0,0"));
    refused(&["ims", &j], &["huge_jma.csv:9", "`1e306`"]);
    // two-column in g, the unit known only from the header
    let t = write(
        &d,
        "huge.csv",
        "time_s,acc_g\n0,0.1\n0.01,1e308\n0.02,0.1\n",
    );
    refused(&["ims", &t], &["huge.csv:3", "1e308"]);
    // single-column declared in g
    let s = write(&d, "huge.txt", "0.1\n0.2\n1e308\n");
    refused(
        &["ims", &s, "--unit", "g", "--dt", "0.01"],
        &["huge.txt:3", "1e308"],
    );
    // ELCENTRO.DAT layout
    let e = write(
        &d,
        "EL.DAT",
        "El Centro\n3 points at equal spacing of 0.02 sec\nThe units are (g)\n\
         *** Begin data ***\n 0.1 1e308 0.2\n*** End Data ***\n",
    );
    refused(&["ims", &e], &["EL.DAT:5", "1e308"]);
}

#[test]
fn ims_refuses_an_absurd_bridge_frequency_and_pga() {
    refused(
        &["ims", "suite:1", "--bridge-freq", "1e308"],
        &["--bridge-freq", "1e308"],
    );
    refused(&["ims", "suite:1", "--pga", "1e308"], &["--pga", "1e308"]);
    refused(&["ims", "suite:1", "--pga", "NaN"], &["--pga", "NaN"]);
    refused(
        &["spectrum", "suite:1", "--bridge-freq", "inf"],
        &["--bridge-freq"],
    );
    let d = tmp_dir("flags");
    let s = write(&d, "one.txt", "0.1\n0.2\n0.1\n");
    refused(
        &["ims", &s, "--unit", "g", "--dt", "1e6"],
        &["--dt", "1000000"],
    );
}

#[test]
fn replay_bounds_are_checked_before_the_signal_is_built() {
    let base = ["device", "replay", "suite:1", "--bridge-freq", "2.9"];
    let with = |extra: &[&'static str]| -> Vec<&'static str> {
        base.iter().copied().chain(extra.iter().copied()).collect()
    };
    refused(&with(&["--rate", "1e7"]), &["--rate", "10000000", "1000"]);
    refused(&with(&["--rate", "NaN"]), &["--rate", "NaN"]);
    refused(&with(&["--quiet", "1e300"]), &["--quiet", "1e300"]);
    refused(&with(&["--tail", "1e12"]), &["--tail", "1000000000000"]);
    refused(&with(&["--tail=-1"]), &["--tail"]);
    refused(&with(&["--stuck", "inf"]), &["--stuck"]);
    refused(&with(&["--trigger", "1e308"]), &["--trigger"]);
    refused(&with(&["--caution", "NaN"]), &["--caution"]);
    refused(&with(&["--pga", "1e308"]), &["--pga"]);
    refused(
        &["device", "replay", "suite:1", "--bridge-freq", "1e308"],
        &["--bridge-freq"],
    );
    refused(&with(&["--heartbeat", "1e9"]), &["--heartbeat"]);
    refused(&with(&["--heartbeat", "0.001"]), &["--heartbeat"]);
    refused(&with(&["--start-utc", "yesterday"]), &["--start-utc"]);
    refused(
        &with(&["--azimuth", "30"]),
        &["--azimuth", "--second-component"],
    );
    refused(
        &with(&["--second-component", "suite:2", "--azimuth", "NaN"]),
        &["--azimuth", "NaN"],
    );
    refused(
        &with(&["--second-component", "suite:2", "--azimuth", "unknown"]),
        &["deck mode", "azimuth"],
    );
    refused(
        &with(&["--second-component", "pair", "--azimuth", "0"]),
        &["pair"],
    );
    refused(
        &["device", "decode", "no-such-file.bin", "--max-silence=-1"],
        &["--max-silence"],
    );
}

#[test]
fn campaign_grids_and_durations_are_bounded_before_any_work() {
    let d = tmp_dir("campaign");
    let out = d.join("out");
    let out = out.to_str().unwrap();
    let c = |extra: &[&'static str]| -> Vec<String> {
        ["campaign", "run", "--no-progress", "--out", out]
            .iter()
            .map(|s| s.to_string())
            .chain(extra.iter().map(|s| s.to_string()))
            .collect()
    };
    let go = |extra: &[&'static str], needles: &[&str]| {
        let a = c(extra);
        let a: Vec<&str> = a.iter().map(String::as_str).collect();
        refused(&a, needles);
    };
    go(&["--bridge-freq", "1:1e9:1e-9"], &["more than the 1000"]);
    go(&["--bridge-freq", "1:inf:1"], &["frequencies `1:inf:1`"]);
    go(
        &["--bridge-freq", "1,1e308"],
        &["bridge frequency 1e308 Hz"],
    );
    go(&["--max-duration", "NaN"], &["--max-duration = NaN"]);
    go(&["--max-duration=-3"], &["--max-duration = -3"]);
    go(&["--pga-cap", "1e308"], &["PGA grid"]);
    go(&["--pga-step", "1e-300"], &["PGA grid", "steps"]);
    go(&["--pga-start", "NaN"], &["PGA grid"]);
    go(&["--refine", "1e-300"], &["--refine"]);
    go(&["--speed", "inf"], &["speed inf km/h"]);
    go(&["--tail", "1e12"], &["tail"]);
    go(&["--dt", "1e-300"], &["integration step"]);
    go(&["--stride", "0"], &["--stride"]);
    go(&["--max-records", "0"], &["--max-records"]);
    go(&["--bootstrap", "1000000000"], &["--bootstrap"]);
    go(&["--threads", "0"], &["--threads"]);
    // nothing was started: no checkpoint in the output folder
    assert!(!Path::new(out).join("checkpoint.jsonl").exists());
}

#[test]
fn the_other_commands_check_their_numbers_before_any_work() {
    refused(
        &["vehicle", "simulate", "suite:1", "--speed", "inf"],
        &["--speed", "inf"],
    );
    refused(
        &["vehicle", "simulate", "suite:1", "--pga", "1e308"],
        &["--pga"],
    );
    refused(
        &["vehicle", "sweep", "--amplitude", "1e308"],
        &["--amplitude"],
    );
    refused(&["vehicle", "sweep", "--speed", "NaN"], &["--speed", "NaN"]);
    refused(&["vehicle", "modes", "--speed=-300"], &["--speed"]);
    refused(
        &["vehicle", "hunting", "--duration", "1e12"],
        &["--duration"],
    );
    refused(
        &["vehicle", "hunting", "--speed", "200:1e9:1"],
        &["200:1e9:1"],
    );
    refused(
        &["vehicle", "hunting", "--speed", "200,900"],
        &["--speed", "900"],
    );
    refused(
        &[
            "bridge",
            "vbi-check",
            "--record",
            "x.AT2",
            "--duration",
            "1e12",
        ],
        &["--duration"],
    );
    refused(
        &[
            "bridge",
            "vbi-check",
            "--record",
            "x.AT2",
            "--pga",
            "1,1e308",
        ],
        &["--pga"],
    );
    refused(
        &[
            "bridge",
            "vbi-check",
            "--record",
            "x.AT2",
            "--cars",
            "1000000",
        ],
        &["--cars"],
    );
    refused(
        &[
            "campaign",
            "verify",
            "--records",
            "x.AT2",
            "--pga",
            "1,1e308",
        ],
        &["--pga"],
    );
    refused(
        &["campaign", "verify", "--records", "x.AT2", "--speed", "inf"],
        &["--speed"],
    );
}

/// A K-NET ASCII file (17 header lines) with the given sampling frequency, scale factor and
/// count lines (line 18 onwards).
fn knet(freq: &str, scale: &str, counts: &str) -> String {
    format!(
        "Origin Time       2011/03/11 14:46:00\nLat.              38.103\nLong.             142.860\n\
         Depth. (km)       24\nMag.              9.0\nStation Code      MYG004\n\
         Station Lat.      38.7312\nStation Long.     141.0218\nStation Height(m) 237\n\
         Record Time       2011/03/11 14:46:15\nSampling Freq(Hz) {freq}\n\
         Duration Time(s)  300\nDir.              N-S\nScale Factor      {scale}\n\
         Max. Acc. (gal)   2700.325\nLast Correction   2011/03/11 14:46:00\nMemo.\n{counts}\n"
    )
}

/// A JMA CSV file (column line 7, data from line 8) with the given rate and data lines.
fn jma(rate: &str, rows: &str) -> String {
    format!(
        "SITE CODE= 9CF\n LAT.=   32.6476\n LON.=  130.6842\n SAMPLING RATE= {rate}\n \
         UNIT  = gal(cm/s/s)\nINITIAL TIME = 2016 04 14 21 26 20\n NS,EW,UD\n{rows}\n"
    )
}
