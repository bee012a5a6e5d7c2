//! Puts `memory.x` on the linker search path and prepares the two embedded inputs in OUT_DIR:
//!
//! * `table.drft`: `$M4_TABLE` if set, else the baked `../../tables/derailment_fragility.drft`,
//!   else a TEST table with invented values (`Table::invented_sloped`, as `firmware_ffi`'s
//!   `test_table` example) — the binary prints which (`M4_TABLE_KIND`).
//! * `signal.bin`: little-endian i32 sensor counts (1e-4 m/s² per count, 100 Hz) from
//!   `$M4_SIGNAL` (one integer per line, as `generator device replay --counts` writes), else a
//!   deterministic synthetic signal (three sines under a growing envelope, then a ±1 count tail).
use std::path::{Path, PathBuf};

use firmware_core::table::{Table, MAX_TABLE_BYTES};

fn test_table() -> Vec<u8> {
    let t = Table::invented_sloped();
    let mut buf = [0u8; MAX_TABLE_BYTES];
    let n = t.encode(&mut buf).expect("valid test table");
    buf[..n].to_vec()
}

fn synthetic_signal() -> Vec<i32> {
    let mut s: Vec<i32> = (0..4000)
        .map(|i| {
            let t = f64::from(i) / 100.0;
            let env = (t / 20.0).min(1.0) * (1.0 - (-t / 5.0).exp());
            let v = (2.1 * t).sin() + 0.7 * (7.3 * t).sin() + 0.4 * (17.9 * t).sin();
            (30_000.0 * env * v).round() as i32
        })
        .collect();
    s.extend((0..1100).map(|i| if i % 2 == 0 { 1 } else { -1 }));
    s
}

fn main() {
    let dir = std::env::var("CARGO_MANIFEST_DIR").unwrap_or_default();
    println!("cargo:rustc-link-search={dir}");
    println!("cargo:rerun-if-changed=memory.x");
    println!("cargo:rerun-if-env-changed=M4_TABLE");
    println!("cargo:rerun-if-env-changed=M4_SIGNAL");
    let out = PathBuf::from(std::env::var("OUT_DIR").expect("OUT_DIR"));
    let baked = Path::new(&dir).join("../../tables/derailment_fragility.drft");
    println!("cargo:rerun-if-changed={}", baked.display());
    let (table, kind) = match std::env::var("M4_TABLE") {
        Ok(p) => {
            println!("cargo:rerun-if-changed={p}");
            (
                std::fs::read(&p).expect("read $M4_TABLE"),
                "file given in M4_TABLE",
            )
        }
        Err(_) if baked.is_file() => (
            std::fs::read(&baked).expect("read the baked table"),
            "baked tables/derailment_fragility.drft",
        ),
        Err(_) => (
            test_table(),
            "TEST table with invented values (no baked table yet)",
        ),
    };
    Table::decode(&table).expect("firmware_core refuses the table");
    std::fs::write(out.join("table.drft"), &table).expect("write table");
    println!("cargo:rustc-env=M4_TABLE_KIND={kind}");
    let (signal, skind) = match std::env::var("M4_SIGNAL") {
        Ok(p) => {
            println!("cargo:rerun-if-changed={p}");
            let text = std::fs::read_to_string(&p).expect("read $M4_SIGNAL");
            let v: Vec<i32> = text
                .split_whitespace()
                .map(|w| w.parse().expect("an integer per line"))
                .collect();
            (v, "counts file given in M4_SIGNAL")
        }
        Err(_) => (synthetic_signal(), "built-in synthetic signal"),
    };
    let bytes: Vec<u8> = signal.iter().flat_map(|c| c.to_le_bytes()).collect();
    std::fs::write(out.join("signal.bin"), bytes).expect("write signal");
    println!("cargo:rustc-env=M4_SIGNAL_KIND={skind}");
}
