//! Onboard derailment-risk evaluator: streaming fixed-point spectrum intensity (SI),
//! lognormal fragility lookup and latched alarms. `#![no_std]`, no heap, no `unsafe`, no
//! panics on any input (clippy `indexing_slicing`, `unwrap_used`, `expect_used`, `panic` and
//! `arithmetic_side_effects` are denied in non-test code).
//!
//! ```text
//! sensor counts (declared m/s² per LSB, full scale, 50..1000 Hz)
//!   -> [ground mode: fixed-point bridge SDOF per channel]        bridge.rs
//!   -> bank of fixed-point Nigam-Jennings oscillators, 5 %       oscillator.rs, spectrum.rs
//!   -> running Sd -> PSV = ω Sd -> SI = Σ w PSV (integer, incremental)
//!   -> SI >= α exp(β Φ⁻¹(p)) ? latch crossing, p_f = Φ((ln SI - ln α)/β)   fragility.rs
//!   -> alarms, events, faults                                    alarm.rs
//!   -> postcard + COBS frames                                    message.rs
//! table bytes (magic, version, SI definition, entries, CRC32)  table.rs, tables/FORMAT.md
//! one per-sample entry point                                   evaluator.rs
//! ```
//!
//! Measured (default 33 periods, deck mode, one bridge, 100 Hz, a record-like stream inside an
//! event; benchmarks, not tests):
//!
//! | figure | value | command |
//! |---|---|---|
//! | instructions/sample, x86-64 host (callgrind `Ir`) | 1 452 (1 276 outside events; worst case, a ramp growing every maximum every sample, 2 089; ground mode with 2 bridges 2 903) | `bash firmware_core/bench/callgrind.sh` |
//! | executed instructions/sample, Cortex-M4F under QEMU `-icount` (not cycles) | 1 375 (1 110 outside events; ramp worst case 2 231) | `cd firmware_core/m4-count && cargo run --release` |
//! | `size_of::<Evaluator<33, 1>>()` | 2 448 B host, 2 440 B thumbv7em (1 488 B shared bank design, 576 B per channel of which 424 B oscillator states and maxima, 8 × 32 B message queue); +576 B per extra bridge channel | printed by both commands above |
//! | flash of a minimal Cortex-M4F image linking decode + evaluator + messages | 29 532 B text, 0 data, 0 bss (opt-level "s", LTO); reset-handler stack frame 10 KiB (table decode and construction temporaries) | `cd firmware_core/size-check && cargo build --release && arm-none-eabi-size target/thumbv7em-none-eabihf/release/size-check` |
#![no_std]
#![forbid(unsafe_code)]
#![cfg_attr(
    not(test),
    deny(
        clippy::indexing_slicing,
        clippy::unwrap_used,
        clippy::expect_used,
        clippy::panic,
        clippy::arithmetic_side_effects
    )
)]

/// Re-exported so that table builders (the generator, tests) use the same `heapless` types.
pub use heapless;

pub mod alarm;
pub mod bridge;
pub mod error;
pub mod evaluator;
pub mod fragility;
pub mod message;
pub mod oscillator;
pub mod spectrum;
pub mod table;

pub use alarm::{AlarmLevel, Crossing, DetectorConfig, Faults, Levels, UnitState};
pub use bridge::{BridgeDesign, BridgeState};
pub use error::{Error, TableField};
pub use evaluator::{BridgeSpec, Config, DeckEvaluator, Evaluator, Mode, Output};
pub use fragility::{normal_cdf, normal_quantile, Fragility};
pub use message::{Message, Status};
pub use oscillator::{Coefficients, ExactCoefficients, OscillatorState, ReferenceSdof};
pub use spectrum::{reference_si, SpectrumDesign, SpectrumState, DEFAULT_PERIODS};
pub use table::{Entry, SiDefinition, Table};
