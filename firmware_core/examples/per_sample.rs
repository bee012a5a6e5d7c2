//! Host harness for counting instructions per sample with callgrind.
//!
//! ```text
//! cargo build -p firmware_core --release --example per_sample
//! valgrind --tool=callgrind --toggle-collect='*run_samples*' --callgrind-out-file=/tmp/cg.%p \
//!     target/release/examples/per_sample deck-event 20000
//! ```
//! Run with two sample counts and subtract the `Ir` totals (callgrind_annotate prints them):
//! fixed costs cancel. Modes: `deck-event` (a stream inside an event, maxima growing now and
//! then like a record), `deck-grow` (amplitude growing linearly: maxima grow every cycle),
//! `deck-ramp` (worst case: a ramp, every maximum grows on nearly every sample),
//! `deck-idle` (no event), `ground2` (ground mode, 2 bridges, in an event).
//!
//! The table used here is built explicitly (flat α = 0.3 m, β = 0.4): invented values for
//! measuring cost only.
use firmware_core::alarm::Levels;
use firmware_core::table::Table;
use firmware_core::{BridgeSpec, Config, Evaluator, Mode, DEFAULT_PERIODS};
use std::hint::black_box;

const N: usize = DEFAULT_PERIODS;

fn table() -> Table {
    Table::invented_flat(0.3, 0.4)
}

/// Levels no motion here reaches, an event that never ends and a wide offset limit: the cost
/// of the evaluation itself, without alarms.
fn config<const B: usize>(mode: Mode, trigger: f64) -> Config<B> {
    let bridge = BridgeSpec {
        freq_hz: 2.0,
        damping: 0.05,
    };
    let mut c = Config::new(mode, 100.0, 1e-3, 20_000, [bridge; B]);
    c.levels = Levels {
        caution_pf: 0.999_998,
        stop_pf: 0.999_999,
    };
    c.detector.trigger_mps2 = trigger;
    c.detector.quiet_s = 1.0e6;
    c.detector.offset_limit_mps2 = 5.0;
    c
}

#[inline(never)]
fn run_samples<const B: usize>(ev: &mut Evaluator<N, B>, signal: &[i32]) -> u32 {
    let mut acc = 0u32;
    for &s in signal {
        let o = ev.push(black_box(s));
        acc = acc.wrapping_add(u32::from(o.pending));
    }
    acc
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let mode = args.get(1).map(String::as_str).unwrap_or("deck-event");
    let n: usize = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(10_000);
    // deterministic record-like signal: a few incommensurate sines with a slow envelope
    let signal: Vec<i32> = (0..n)
        .map(|i| {
            if mode == "deck-ramp" {
                // worst case: a ramp makes every |x̃| grow on (nearly) every sample
                return (i as i32).min(19_999);
            }
            let t = i as f64 / 100.0;
            let env = 1.0 - (-t / 5.0).exp();
            let v = (2.1 * t).sin() + 0.7 * (7.3 * t).sin() + 0.4 * (17.9 * t).sin();
            let grow = if mode == "deck-grow" {
                0.0005 * i as f64
            } else {
                1.0
            };
            (1500.0 * env * v * grow).round().clamp(-19_999.0, 19_999.0) as i32
        })
        .collect();
    let t = table();
    let out = match mode {
        "ground2" => {
            let mut ev = Evaluator::<N, 2>::new(&config(Mode::Ground, 0.001), &t).unwrap();
            run_samples(&mut ev, &signal)
        }
        "deck-idle" => {
            let mut ev = Evaluator::<N, 1>::new(&config(Mode::Deck, 19.0), &t).unwrap();
            run_samples(&mut ev, &signal)
        }
        _ => {
            let mut ev = Evaluator::<N, 1>::new(&config(Mode::Deck, 0.001), &t).unwrap();
            run_samples(&mut ev, &signal)
        }
    };
    println!(
        "{mode} {n} samples, checksum {out}, size_of Evaluator<{N},1> = {} bytes, Evaluator<{N},2> = {} bytes \
         (SpectrumDesign {} B, SpectrumState {} B, Message {} B, Table {} B)",
        core::mem::size_of::<Evaluator<N, 1>>(),
        core::mem::size_of::<Evaluator<N, 2>>(),
        core::mem::size_of::<firmware_core::SpectrumDesign<N>>(),
        core::mem::size_of::<firmware_core::SpectrumState<N>>(),
        core::mem::size_of::<firmware_core::Message>(),
        core::mem::size_of::<Table>(),
    );
}
