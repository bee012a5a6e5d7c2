//! Writes a clearly labelled TEST fragility table (invented values, NOT campaign results) for
//! exercising the C and Cortex-M4 examples before the campaign has baked
//! `tables/derailment_fragility.drft`:
//!
//! ```text
//! cargo run -p firmware_ffi --example test_table -- target/e2e/test_table.drft
//! ```
//!
//! Invented values: ln α(f) = ln(0.25 + 0.04 f) m, β = 0.35 at f = 0.5..5.0 Hz step 0.25 Hz;
//! vehicle and track names `TEST-invented`, record hash all zero.
use firmware_core::heapless;
use firmware_core::table::{Entry, Table, MAX_TABLE_BYTES};

fn main() {
    let path = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "target/e2e/test_table.drft".into());
    let mut entries = heapless::Vec::new();
    for i in 0..19u8 {
        let f = 0.5 + 0.25 * f64::from(i);
        let alpha = 0.25 + 0.04 * f;
        entries
            .push(Entry {
                f_hz: f as f32,
                ln_alpha: alpha.ln() as f32,
                beta: 0.35,
                n_records: 2, // the fewest the table bounds accept (values invented)
                n_censored: 0,
                mean_si_l_m: alpha as f32,
            })
            .expect("19 entries fit");
    }
    let t = Table::invented(entries);
    let mut buf = [0u8; MAX_TABLE_BYTES];
    let n = t.encode(&mut buf).expect("valid table");
    if let Some(dir) = std::path::Path::new(&path).parent() {
        std::fs::create_dir_all(dir).expect("create the output folder");
    }
    std::fs::write(&path, &buf[..n]).expect("write the table");
    eprintln!("wrote a TEST table with invented values (not results): {path} ({n} bytes)");
}
