//! Onboard derailment-risk evaluator: streaming fixed-point spectrum intensity (SI),
//! lognormal fragility lookup and latched alarms. `#![no_std]`, no heap, no `unsafe`, no
//! panics on any input (clippy `indexing_slicing`, `unwrap_used`, `expect_used`, `panic` and
//! `arithmetic_side_effects` are denied in non-test code).
//!
//! ```text
//! sensor counts (declared m/s² per LSB, full scale, 50..1000 Hz), one component or two
//!   -> [two components: per channel the Q30 rotation to its bridge's azimuth, or the
//!       peak response vector when the azimuth is unknown]        axes.rs
//!   -> [ground mode: fixed-point bridge SDOF per channel]        bridge.rs
//!   -> bank of fixed-point Nigam-Jennings oscillators, 5 %       oscillator.rs, spectrum.rs
//!   -> running Sd -> PSV = ω Sd -> SI = Σ w PSV (integer, incremental)
//!   -> SI >= α exp(β Φ⁻¹(p)) ? latch crossing, p_f = Φ((ln SI - ln α)/β)   fragility.rs
//!   -> alarms, events, faults                                    alarm.rs
//!   -> postcard + COBS frames (format v3: time base, heartbeats)  message.rs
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
//! | executed instructions/sample, Cortex-M4F under QEMU `-icount` (not cycles) | 1 523 (1 260 outside events; ramp worst case 2 378); before the two-component path existed, same toolchain: 1 547, 1 278, 2 404 | `cd firmware_core/m4-count && cargo run --release` |
//! | the same, other paths | one component with a heartbeat round every second 1 650; two components, azimuth 30°: 1 816 (1 538 outside events); azimuth unknown (two banks, peak vector): 4 005 | same command |
//! | `size_of::<Evaluator<33, 1>>()` | 4 400 B on thumbv7em (3 432 B before the second component and the heartbeats: the 53-message queue, 17 × 32 B more; per channel the second-axis oscillators and bridge state, 284 B; the detector's second component) | printed by the m4-count command |
//! | flash of a minimal Cortex-M4F image linking decode + evaluator (one and two components) + heartbeats + time base + messages + gap/clock reports | 44 952 B text, 0 data, 0 bss (opt-level "s", LTO; 30 876 B for the one-component image before), no panic path (the release build does not link if one is left) | `cd firmware_core/size-check && cargo build --release && arm-none-eabi-size target/thumbv7em-none-eabihf/release/size-check` |
//!
//! # Fail-safe semantics
//!
//! **States.** The unit is in one of four states ([`UnitState`], from [`Output::state`]):
//!
//! | state | meaning | safe? |
//! |---|---|---|
//! | `Normal` | no p_f level latched, no fault | yes, the only safe state |
//! | `Caution` | p_f reached the caution level in this event (or clipping/a gap raised it) | no |
//! | `Stop` | p_f reached the stop level (or clipping above the caution threshold) | no |
//! | `Fault` | a fault flag is set: the evaluation is unknown, at least as severe as the level beside it | no |
//!
//! A receiver may treat the unit as safe only when the last [`Output`] reads `level` normal
//! and `faults` empty ([`Output::is_safe`]); from the message stream: no event running with a
//! level above normal, and no fault raised since the last [`Message::FaultCleared`] whose
//! `active` set is empty. A gap in the message stream ([`Evaluator::dropped_messages`] > 0 or
//! a missing frame) is itself a reason not to treat the unit as safe.
//!
//! **Latching.** A fault never clears inside an event. It stays set through the event's end,
//! is carried by every channel's end-of-event [`Message::Status`] and by
//! [`Message::EventEnd`] (`faults`), and all flags are released together, with one
//! [`Message::FaultCleared`], only when the end message has left the queue and no fault
//! condition has been seen for `fault_hold_s` after the end. Until then the level of the
//! faulted event is held too: a clipped stop reads `Fault` with level `Stop`.
//!
//! **Clipping raises the level.** At a clipped sample (or a gap) during an event every channel
//! goes to stop if its SI already reached the caution threshold, else to at least caution (the
//! argument is in [`evaluator`]: once clipped the SI is a lower bound, and the unmeasured part
//! is the strongest motion).
//!
//! **What each fault means to a receiver, and its limits:**
//!
//! | fault | meaning | limits of the check |
//! |---|---|---|
//! | `STUCK` (1) | the counts did not change for `stuck_s` | a sensor whose noise is below one LSB reads stuck; a stuck value that still toggles one LSB at random is not caught |
//! | `CLIPPING` (2) | a count reached the sensor's saturation level: SI is a lower bound | the saturation level must be configured (`saturation_counts`); a sensor that saturates softly (compresses before clipping) is not seen |
//! | `GAP` (4) | the caller reported missing samples: the oscillators missed them, SI is a lower bound | only gaps the caller detects and reports exist for the evaluator |
//! | `OFFSET` (8) | the running mean exceeds `offset_limit_mps2`: SI is biased by about 0.5 s² per m/s² | an offset `Δ` is flagged after `τ ln(Δ/(Δ-limit))`, at start too (45 s for 0.3 m/s² against 0.2 m/s² at τ = 30 s); a shorter τ flags sooner but reads long-period strong motion as offset |
//! | `FROZEN` (16) | the counts repeat exactly with a period of 2..=8 samples for `stuck_s` (frozen or looping ADC) | loops longer than 8 samples, or a failure that outputs noise-like values, are not detected |
//! | `RATE` (32) | the caller's clock ([`Evaluator::report_clock`]) measured a rate more than 2 % from the configured one: periods and SI are wrong | without clock reports a wrong rate cannot be seen: counts carry no time (a 100 Hz stream into a 200 Hz evaluator reads SI 61 % low) |
//!
//! Configuration refuses `stuck_s` below 16 samples (0 would disable the stuck and frozen
//! checks), a zero `fault_hold_s` or `quiet_s`, a saturation level above the full scale, and
//! alarm thresholds above [`evaluator::MAX_THRESHOLD_M`]. Tables that pass their CRC are also
//! checked against physical bounds ([`table::Table::check_bounds`]).
//!
//! **Messages.** Every message that cannot be queued is counted
//! ([`Evaluator::dropped_messages`], and in every [`Message::Heartbeat`]); the queue holds the
//! most one sample can produce with [`evaluator::MAX_BRIDGES`] = 16 channels and a heartbeat
//! round every sample, plus a clock report and a time base
//! ([`evaluator::QUEUE_CAPACITY`] = 53), so a caller that drains after every call loses none.
//!
//! **Liveness.** A silent unit must never read as safe. With [`Evaluator::set_heartbeat`] the
//! unit sends a heartbeat round (the time base and one heartbeat per channel: level, faults,
//! SI, p_f, dropped count) every period; the receiver treats **no heartbeat of a channel for
//! two periods (plus its link's latency) as a fault** ([`message`] has the rule and why two).
//! [`Evaluator::set_time_base`] carries the stream's UTC start into the frames
//! ([`Message::TimeBase`]), so the receiver derives the UTC of every sample index.
//!
//! # Two horizontal components
//!
//! [`Evaluator::new_two_axis`] and [`Evaluator::push2`] take both horizontal components and,
//! per bridge channel, the azimuth of its transverse direction ([`Azimuth`]): ground mode,
//! one sensor and each bridge its own azimuth; deck mode, the sensor's orientation on the
//! deck. The rotation is Q30 fixed point, within `0.5 + (|a1| + |a2|) 2^-31` LSB of f64
//! ([`axes`]). An unknown azimuth evaluates the SI of the peak response vector, which bounds
//! the SI at every azimuth (the larger of the two axes does not; [`axes`] has the argument).
//! Every fault check runs on both components. The one-component API
//! ([`Evaluator::new`], [`Evaluator::push`]) is unchanged and bit-identical.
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
pub mod axes;
pub mod bridge;
pub mod error;
pub mod evaluator;
pub mod fragility;
pub mod message;
pub mod oscillator;
pub mod spectrum;
pub mod table;

pub use alarm::{AlarmLevel, Crossing, DetectorConfig, Faults, Levels, UnitState};
pub use axes::{Azimuth, Rotation};
pub use bridge::{BridgeDesign, BridgeState};
pub use error::{Error, TableField};
pub use evaluator::{BridgeSpec, Config, DeckEvaluator, Evaluator, Mode, Output};
pub use fragility::{normal_cdf, normal_quantile, Bracket, Fragility};
pub use message::{Message, Status};
#[cfg(any(test, feature = "testing"))]
pub use oscillator::ReferenceSdof;
pub use oscillator::{Coefficients, ExactCoefficients, OscillatorState};
#[cfg(any(test, feature = "testing"))]
pub use spectrum::reference_si;
pub use spectrum::{SpectrumDesign, SpectrumState, DEFAULT_PERIODS};
pub use table::{Entry, SiDefinition, Table};
