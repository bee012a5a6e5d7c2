//! The campaign end to end with the real physics on a reduced set (2 built-in records, 2 bridge
//! frequencies, records cut to 6 s, a coarse PGA grid): the outputs are byte-identical for 1 and
//! 2 threads, for a sharded run merged, and for a run killed midway and resumed; the baked table
//! decodes in firmware_core and agrees with its JSON mirror.

use std::path::{Path, PathBuf};
use std::process::Command;

const ARGS: &[&str] = &[
    "campaign",
    "run",
    "--max-records",
    "2",
    "--bridge-freq",
    "1,2.5",
    "--max-duration",
    "6",
    "--pga-start",
    "4",
    "--pga-step",
    "1",
    "--pga-cap",
    "24",
    "--stride",
    "4",
    "--bootstrap",
    "50",
    "--no-progress",
];

const COMPARED: &[&str] = &[
    "pairs.csv",
    "ida.csv",
    "cv.csv",
    "fragility.csv",
    "cloud.csv",
    "rule.txt",
    "tables/derailment_fragility.drft",
    "tables/derailment_fragility.json",
    "tables/derailment_fragility.csv",
    "tables/manifest.json",
];

fn bin() -> &'static str {
    env!("CARGO_BIN_EXE_generator")
}

fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("campaign-e2e-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn run(extra: &[&str], out: &Path) -> std::process::Output {
    Command::new(bin())
        .args(ARGS)
        .args(extra)
        .arg("--out")
        .arg(out)
        .output()
        .expect("generator runs")
}

fn same(a: &Path, b: &Path) {
    for f in COMPARED {
        let x = std::fs::read(a.join(f)).unwrap_or_else(|e| panic!("{}/{f}: {e}", a.display()));
        let y = std::fs::read(b.join(f)).unwrap_or_else(|e| panic!("{}/{f}: {e}", b.display()));
        assert!(
            x == y,
            "{f} differs between {} and {}",
            a.display(),
            b.display()
        );
    }
}

#[test]
fn reduced_campaign_is_deterministic_resumable_and_mergeable() {
    let one = dir("t1");
    let o = run(&["--threads", "1"], &one);
    assert!(
        o.status.success(),
        "campaign failed: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    let summary = String::from_utf8_lossy(&o.stdout);
    assert!(summary.contains("4 pairs"), "{summary}");

    let two = dir("t2");
    assert!(run(&["--threads", "2"], &two).status.success());
    same(&one, &two);

    // shards 0/2 and 1/2, merged
    let (s0, s1, merged) = (dir("s0"), dir("s1"), dir("merged"));
    assert!(run(&["--shard", "0/2"], &s0).status.success());
    assert!(run(&["--shard", "1/2"], &s1).status.success());
    assert!(
        !s0.join("tables").exists(),
        "a shard must not bake a partial table"
    );
    let m = Command::new(bin())
        .args(["campaign", "merge", "--out"])
        .arg(&merged)
        .arg(&s0)
        .arg(&s1)
        .output()
        .unwrap();
    assert!(
        m.status.success(),
        "merge failed: {}",
        String::from_utf8_lossy(&m.stderr)
    );
    same(&one, &merged);
    // a merge with a shard missing is refused
    let bad = Command::new(bin())
        .args(["campaign", "merge", "--out"])
        .arg(dir("bad"))
        .arg(&s0)
        .output()
        .unwrap();
    assert!(!bad.status.success());
    assert!(
        String::from_utf8_lossy(&bad.stderr).contains("missing"),
        "{}",
        String::from_utf8_lossy(&bad.stderr)
    );

    // killed after 2 of 4 pairs, then resumed in the same folder
    let killed = dir("killed");
    let k = run(&["--threads", "1", "--fail-after-pairs", "2"], &killed);
    assert!(!k.status.success(), "the failure hook must fail the run");
    let lines = std::fs::read_to_string(killed.join("checkpoint.jsonl"))
        .unwrap()
        .lines()
        .count();
    assert_eq!(
        lines,
        1 + 2,
        "header and two finished pairs survive the kill"
    );
    let r = run(&["--threads", "2"], &killed);
    assert!(
        r.status.success(),
        "resume failed: {}",
        String::from_utf8_lossy(&r.stderr)
    );
    same(&one, &killed);
    // the resumed run must not redo finished pairs: the checkpoint holds each pair once
    let text = std::fs::read_to_string(killed.join("checkpoint.jsonl")).unwrap();
    assert_eq!(text.lines().count(), 1 + 4);

    // a different campaign into the same folder is refused instead of mixed in
    let clash = Command::new(bin())
        .args(ARGS)
        .args(["--speed", "150", "--out"])
        .arg(&one)
        .output()
        .unwrap();
    assert!(!clash.status.success());

    // the baked table decodes in firmware_core and matches its JSON mirror
    let bytes = std::fs::read(one.join("tables/derailment_fragility.drft")).unwrap();
    let t = firmware_core::Table::decode(&bytes).expect("firmware decodes the generator's table");
    let j = generator::campaign::bake::read_table(&one.join("tables/derailment_fragility.json"))
        .expect("json mirror reads");
    assert_eq!(t.entries.len(), j.entries.len());
    for (e, b) in t.entries.iter().zip(&j.entries) {
        assert!((e.f_hz as f64 - b.f_hz).abs() < 1e-6);
        assert!((e.ln_alpha as f64 - b.ln_alpha).abs() < 1e-6 * b.ln_alpha.abs().max(1.0));
        assert!((e.beta as f64 - b.beta).abs() < 1e-6);
    }
    // `generator replot` redraws every plot from the saved CSVs, byte for byte
    let plots = [
        "cv.svg",
        "fragility.svg",
        "cloud.svg",
        "ida.svg",
        "si_critical.svg",
    ];
    let replotted = dir("replotted");
    std::fs::create_dir_all(&replotted).unwrap();
    for f in [
        "fragility.csv",
        "cv.csv",
        "pairs.csv",
        "ida.csv",
        "campaign.json",
    ] {
        std::fs::copy(one.join(f), replotted.join(f)).unwrap();
    }
    let rp = Command::new(bin())
        .args(["campaign", "replot"])
        .arg(&replotted)
        .output()
        .unwrap();
    assert!(
        rp.status.success(),
        "replot failed: {}",
        String::from_utf8_lossy(&rp.stderr)
    );
    for f in plots {
        let a = std::fs::read(one.join(f)).unwrap_or_else(|e| panic!("{f}: {e}"));
        assert!(a.starts_with(b"<svg"), "{f}");
        let b = std::fs::read(replotted.join(f)).unwrap_or_else(|e| panic!("replot {f}: {e}"));
        assert!(a == b, "{f}: the replot differs from the campaign's plot");
    }
    for d in [one, two, s0, s1, merged, killed, replotted] {
        let _ = std::fs::remove_dir_all(d);
    }
}
