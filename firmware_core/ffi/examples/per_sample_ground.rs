//! Host harness for instructions per sample in ground mode with 1, 4 or 16 bridges, counted by
//! callgrind (`bench/callgrind_ground.sh`). Mirrors the Cortex-M4 count of
//! `firmware_core/m4-example` (same signal, configuration and sample counts):
//!
//! ```text
//! per_sample_ground TABLE.drft COUNTS.txt BRIDGES(1|4|16) SAMPLES
//! ```
//!
//! Runs the first SAMPLES counts through `Evaluator<33, B>` inside `run_samples` (the function
//! callgrind collects); the script subtracts the totals of two sample counts.
use std::hint::black_box;

use firmware_core::evaluator::{
    DEFAULT_BRIDGE_DAMPING, DEFAULT_FULL_SCALE_COUNTS, DEFAULT_LSB_MPS2, DEFAULT_RATE_HZ,
};
use firmware_core::{BridgeSpec, Config, Evaluator, Table, DEFAULT_PERIODS};

const N: usize = DEFAULT_PERIODS;

/// As the M4 example: one bridge at 2.9 Hz, several spread over the table's range.
fn config<const B: usize>(table: &Table) -> Config<B> {
    let lo = table.entries.first().map_or(0.5, |e| f64::from(e.f_hz));
    let hi = table.entries.last().map_or(5.0, |e| f64::from(e.f_hz));
    let mut freqs = [2.9f64.clamp(lo, hi); B];
    if B > 1 {
        for (i, f) in freqs.iter_mut().enumerate() {
            *f = lo + (hi - lo) * i as f64 / (B - 1) as f64;
        }
    }
    let bridges = freqs.map(|f| BridgeSpec {
        freq_hz: f,
        damping: DEFAULT_BRIDGE_DAMPING,
    });
    let mut c = Config::ground(
        DEFAULT_RATE_HZ,
        DEFAULT_LSB_MPS2,
        DEFAULT_FULL_SCALE_COUNTS,
        bridges,
    );
    c.detector.trigger_mps2 = 1e-3;
    c
}

#[inline(never)]
fn run_samples<const B: usize>(ev: &mut Evaluator<N, B>, signal: &[i32]) -> u32 {
    let mut acc = 0u32;
    for &s in signal {
        let o = ev.push(black_box(s));
        acc = acc.wrapping_add(u32::from(o.pending));
        while ev.next_message().is_some() {}
    }
    acc
}

fn go<const B: usize>(t: &Table, signal: &[i32]) -> u32 {
    let mut ev = Evaluator::<N, B>::new(&config::<B>(t), t).expect("configuration");
    run_samples(&mut ev, signal)
}

fn main() {
    let a: Vec<String> = std::env::args().collect();
    if a.len() < 5 {
        eprintln!("usage: per_sample_ground TABLE.drft COUNTS.txt BRIDGES(1|4|16) SAMPLES");
        std::process::exit(1);
    }
    let t = Table::decode(&std::fs::read(&a[1]).expect("table")).expect("valid table");
    let counts: Vec<i32> = std::fs::read_to_string(&a[2])
        .expect("counts")
        .split_whitespace()
        .map(|w| w.parse().expect("integer"))
        .collect();
    let n: usize = a[4].parse().expect("samples");
    let s = &counts[..n.min(counts.len())];
    let out = match a[3].as_str() {
        "1" => go::<1>(&t, s),
        "4" => go::<4>(&t, s),
        "16" => go::<16>(&t, s),
        other => panic!("bridges must be 1, 4 or 16, not {other}"),
    };
    println!("{} samples, checksum {out}", s.len());
}
