//! `generator bridge-modes` prints the lowest lateral frequency of the viaduct.

use std::process::Command;

#[test]
fn bridge_modes_command_prints_lowest_lateral_frequency() {
    let dir = std::env::temp_dir().join(format!("fem_modes_cli_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let csv = dir.join("modes.csv");
    let out = Command::new(env!("CARGO_BIN_EXE_generator"))
        .args([
            "bridge",
            "modes",
            "--spans",
            "9",
            "--elements-per-span",
            "4",
        ])
        .args(["--pier-elements", "2", "--count", "2", "--csv"])
        .arg(&csv)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8(out.stdout).unwrap();
    let line = text
        .lines()
        .find(|l| l.starts_with("lowest lateral frequency:"))
        .unwrap_or_else(|| panic!("no frequency line in\n{text}"));
    let f: f64 = line.split_whitespace().nth(3).unwrap().parse().unwrap();
    // The decoupled SDOF estimate of the 20 m Table 1 bridge is 2.90 Hz.
    assert!((f - 2.90).abs() < 0.04 * 2.90, "{line}");
    let table = std::fs::read_to_string(&csv).unwrap();
    assert_eq!(table.lines().count(), 1 + 2 * 2, "{table}");
    assert!(table.starts_with("class,mode,freq_hz"));
    let _ = std::fs::remove_dir_all(&dir);
}
