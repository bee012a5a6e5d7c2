//! The `generator` binary: outputs and error chains of the foundation commands.

use crate::common;
use common::generator;

#[test]
fn bridge_command_gives_2_9_hz_at_20_m() {
    let (ok, out, _) = generator(&["bridge", "sdof", "--pier-height", "20", "--json"]);
    assert!(ok);
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let f = v[0]["sdof"]["freq_hz"].as_f64().unwrap();
    assert!((f - 2.90).abs() < 0.005, "{f}");
}

#[test]
fn ims_of_a_suite_motion_as_json_scale_linearly() {
    let (ok, a, _) = generator(&[
        "ims",
        "suite:4",
        "--pga",
        "1",
        "--bridge-freq",
        "2.5",
        "--json",
    ]);
    assert!(ok);
    let (ok2, b, _) = generator(&[
        "ims",
        "suite:4",
        "--pga",
        "2",
        "--bridge-freq",
        "2.5",
        "--json",
    ]);
    assert!(ok2);
    let a: serde_json::Value = serde_json::from_str(&a).unwrap();
    let b: serde_json::Value = serde_json::from_str(&b).unwrap();
    assert!((a["ground"]["pga"].as_f64().unwrap() - 1.0).abs() < 1e-12);
    for k in ["pga", "pgv", "pgd", "psa", "psv", "psd", "si", "asi"] {
        let (x, y) = (
            a["deck"][k].as_f64().unwrap(),
            b["deck"][k].as_f64().unwrap(),
        );
        assert!((y - 2.0 * x).abs() < 1e-9 * y, "{k}");
    }
}

#[test]
fn errors_print_a_chain_and_exit_non_zero() {
    let dir = std::env::temp_dir().join(format!("cli-err-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let bad = dir.join("bad.AT2");
    std::fs::write(
        &bad,
        "PEER NGA STRONG MOTION DATABASE RECORD\nx, d, s, c\n\
         ACCELERATION TIME SERIES IN UNITS OF G\nNPTS=  5, DT= .01 SEC\n .1 .2\n",
    )
    .unwrap();
    let (ok, _, err) = generator(&["ims", bad.to_str().unwrap()]);
    assert!(!ok);
    assert!(
        err.contains("error: cannot read the ground motion"),
        "{err}"
    );
    assert!(
        err.contains("caused by:") && err.contains("bad.AT2:4"),
        "{err}"
    );
    let (ok, _, err) = generator(&["ims", "suite:99"]);
    assert!(!ok && err.contains("suite:1 .. suite:22"), "{err}");
    let (ok, _, err) = generator(&["bridge", "sdof"]);
    assert!(!ok && err.contains("--pier-height"), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn help_explains_every_command_with_an_example() {
    for cmd in [&["ims"][..], &["bridge", "sdof"], &["spectrum"], &["suite"]] {
        let (ok, out, _) = generator(&[cmd, &["--help"]].concat());
        assert!(ok);
        assert!(out.contains("Example:\n  generator "), "{cmd:?}: {out}");
    }
}

#[test]
fn suite_files_read_back_as_the_builtin_suite_and_spectrum_writes_csv_and_svg() {
    let dir = std::env::temp_dir().join(format!("cli-suite-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let (ok, out, err) = generator(&["suite", "--out", dir.to_str().unwrap()]);
    assert!(ok, "{err}");
    assert!(out.contains("SYN22"));
    let back =
        generator::records::read_folder(&dir, generator::records::ComponentChoice::First).unwrap();
    let suite = generator::records::synthetic::builtin_suite();
    assert_eq!(back.len(), 22);
    for (a, b) in back.iter().zip(&suite) {
        assert_eq!(a.name, b.name);
        assert_eq!(a.acc.len(), b.acc.len());
        assert!((a.dt - b.dt).abs() < 1e-12);
        let pga = b.pga();
        for (x, y) in a.acc.iter().zip(&b.acc) {
            assert!((x - y).abs() <= 1e-9 * pga);
        }
    }
    let csv = dir.join("s.csv");
    let svg = dir.join("s.svg");
    let (ok, _, err) = generator(&[
        "spectrum",
        "suite:2",
        "--bridge-freq",
        "2.9",
        "--csv",
        csv.to_str().unwrap(),
        "--plot",
        svg.to_str().unwrap(),
    ]);
    assert!(ok, "{err}");
    let text = std::fs::read_to_string(&csv).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 497);
    assert_eq!(lines[0].split(',').count(), 7);
    assert!(lines[1].starts_with("0.0500,"));
    assert!(lines[496].starts_with("5.0000,"));
    assert!(std::fs::read_to_string(&svg).unwrap().starts_with("<svg"));
    let (ok, _, err) = generator(&[
        "spectrum",
        "suite:2",
        "--plot",
        dir.join("x.png").to_str().unwrap(),
    ]);
    assert!(!ok && err.contains("only .svg"), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}
