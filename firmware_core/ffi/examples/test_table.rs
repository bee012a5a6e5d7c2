//! Writes a clearly labelled TEST fragility table (invented values, NOT campaign results) for
//! exercising the C and Cortex-M4 examples before the campaign has baked
//! `tables/derailment_fragility.drft`:
//!
//! ```text
//! cargo run -p firmware_ffi --example test_table -- target/e2e/test_table.drft
//! ```
//!
//! Invented values (`Table::invented_sloped`): ln α(f) = ln(0.25 + 0.04 f) m,
//! β(f) = 0.35 + 0.05 sin f at f = 0.5..5.0 Hz step 0.25 Hz; vehicle and track names
//! `TEST-invented`, record hash all zero.
use firmware_core::table::{Table, MAX_TABLE_BYTES};

fn main() {
    let path = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "target/e2e/test_table.drft".into());
    let t = Table::invented_sloped();
    let mut buf = [0u8; MAX_TABLE_BYTES];
    let n = t.encode(&mut buf).expect("valid table");
    if let Some(dir) = std::path::Path::new(&path).parent() {
        std::fs::create_dir_all(dir).expect("create the output folder");
    }
    std::fs::write(&path, &buf[..n]).expect("write the table");
    eprintln!("wrote a TEST table with invented values (not results): {path} ({n} bytes)");
}
