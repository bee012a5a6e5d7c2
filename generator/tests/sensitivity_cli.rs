//! `generator compare`: the sensitivity comparison of campaign folders, end to end.

use crate::common;
use common::generator;

use std::path::{Path, PathBuf};

use generator::campaign::report::FRAGILITY_CSV_HEADER as HEADER;

fn temp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("compare-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A campaign folder whose fragility has median `alpha(f)` and beta 0.2 at 1, 2, 3 Hz.
fn campaign(dir: &Path, alpha: impl Fn(f64) -> f64) {
    std::fs::create_dir_all(dir).unwrap();
    let mut s = format!("{HEADER}\n");
    for f in [1.0, 2.0, 3.0] {
        let la = alpha(f).ln();
        s.push_str(&format!(
            "{f},22,0,0,0,{},{la},0.2,{},{la},0.2,{},{},0.15,0.25,0.9\n",
            alpha(f) * 1.02,
            alpha(f),
            la - 0.05,
            la + 0.05
        ));
    }
    std::fs::write(dir.join("fragility.csv"), s).unwrap();
}

#[test]
fn compare_writes_ratios_table_and_plot() {
    let d = temp_dir("ok");
    campaign(&d.join("ref"), |f| 2.0 + f);
    campaign(&d.join("slow"), |f| 2.0 * (2.0 + f));
    let out = d.join("sens");
    let (ok, stdout, stderr) = generator(&[
        "campaign",
        "compare",
        "--run",
        &format!("300 km/h={}", d.join("ref").display()),
        "--run",
        &format!("150 km/h={}", d.join("slow").display()),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(ok, "{stderr}");
    assert!(
        stdout.contains("geometric mean 2.000 over 3 frequencies"),
        "{stdout}"
    );
    let csv = std::fs::read_to_string(out.join("sensitivity.csv")).unwrap();
    let header: Vec<&str> = csv.lines().nth(1).unwrap().split(',').collect();
    let col = header.iter().position(|h| *h == "r1_alpha_ratio").unwrap();
    for line in csv.lines().skip(2) {
        let v: f64 = line.split(',').nth(col).unwrap().parse().unwrap();
        assert!((v - 2.0).abs() < 1e-12, "{line}");
    }
    let svg = std::fs::read_to_string(out.join("sensitivity.svg")).unwrap();
    assert!(svg.contains("150 km/h") && svg.contains("<svg"));
    assert!(std::fs::read_to_string(out.join("sensitivity.txt"))
        .unwrap()
        .contains("SI_L [m] ="));
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn a_corrupt_fragility_file_is_refused_with_file_and_line() {
    let d = temp_dir("bad");
    campaign(&d.join("ref"), |f| 2.0 + f);
    std::fs::create_dir_all(d.join("bad")).unwrap();
    std::fs::write(
        d.join("bad/fragility.csv"),
        format!("{HEADER}\n1,22,0,0,0,3,1.1,0.2,3,1.1,0.2,1,1.2,0.1,0.3,0.9\n2,22,0,0\n"),
    )
    .unwrap();
    let out = d.join("sens");
    let (ok, _, stderr) = generator(&[
        "campaign",
        "compare",
        "--run",
        &format!("a={}", d.join("ref").display()),
        "--run",
        &format!("b={}", d.join("bad").display()),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(!ok);
    assert!(stderr.contains("fragility.csv:3:"), "{stderr}");
    assert!(
        !out.join("sensitivity.csv").exists(),
        "nothing written on error"
    );
    let _ = std::fs::remove_dir_all(&d);
}
