//! Executed instructions per sample of the deck-mode evaluator (33 periods, one bridge) on
//! QEMU's Cortex-M4F with `-icount shift=0`: one instruction = 1 ns of virtual time, SysTick at
//! 25 MHz = 40 instructions a tick (docs/EMBEDDED.md). Runs N1 and N2 samples and subtracts, so
//! fixed costs cancel. These are executed instructions, not cycles (QEMU has no timing model).
//!
//! Variants: one component (`push`), one component with a heartbeat round every second, and
//! two components (`push2`) with the bridge at a known azimuth (the fixed-point rotation) or
//! an unknown one (both axes through the bank, the peak response vector).
//!
//! The table is built here with invented values (flat α = 0.3 m, β = 0.4), for measuring only.
#![no_std]
#![no_main]

use cortex_m::peripheral::{syst::SystClkSource, SYST};
use cortex_m_rt::entry;
use cortex_m_semihosting::{debug, hprintln};
use firmware_core::alarm::Levels;
use firmware_core::table::Table;
use firmware_core::{Azimuth, BridgeSpec, Config, DeckEvaluator};
use panic_semihosting as _;

const N1: usize = 1000;
const N2: usize = 3000;

fn table() -> Table {
    Table::invented_flat(0.3, 0.4)
}

/// As the host harness: levels no motion here reaches, an event that never ends and a wide
/// offset limit.
fn config(trigger: f64) -> Config<1> {
    let bridge = BridgeSpec {
        freq_hz: 2.0,
        damping: 0.05,
    };
    let mut c = Config::deck(100.0, 1e-3, 20_000, bridge);
    c.levels = Levels {
        caution_pf: 0.999_998,
        stop_pf: 0.999_999,
    };
    c.detector.trigger_mps2 = trigger;
    c.detector.quiet_s = 1.0e6;
    c.detector.offset_limit_mps2 = 5.0;
    c
}

/// Deterministic record-like signal (same formula as the host harness), counts.
fn sample(i: usize) -> i32 {
    let t = i as f32 / 100.0;
    let env = 1.0 - libm_exp(-t / 5.0);
    let v = libm_sin(2.1 * t) + 0.7 * libm_sin(7.3 * t) + 0.4 * libm_sin(17.9 * t);
    (1500.0 * env * v) as i32
}

fn libm_sin(x: f32) -> f32 {
    // adequate for a test signal: reduce to [-π, π] and use a short series
    let pi = core::f32::consts::PI;
    let mut y = x % (2.0 * pi);
    if y > pi {
        y -= 2.0 * pi;
    }
    let y2 = y * y;
    y * (1.0
        - y2 / 6.0 * (1.0 - y2 / 20.0 * (1.0 - y2 / 42.0 * (1.0 - y2 / 72.0 * (1.0 - y2 / 110.0)))))
}

fn libm_exp(x: f32) -> f32 {
    let mut r = 1.0;
    let mut term = 1.0;
    for k in 1..20 {
        term *= x / k as f32;
        r += term;
    }
    r
}

/// How the samples go in.
#[derive(Clone, Copy)]
enum Variant {
    /// `push` of one component.
    One,
    /// `push`, and a heartbeat round every 100 samples (1 s).
    OneHeartbeat,
    /// `push2` of two components, the channel at this azimuth.
    Two(Azimuth),
}

fn ticks_for(signal: &[i32], second: &[i32], trigger: f64, v: Variant, syst: &mut SYST) -> u32 {
    let t = table();
    let built = match v {
        Variant::Two(az) => DeckEvaluator::new_two_axis(&config(trigger), &t, &[az]),
        _ => DeckEvaluator::new(&config(trigger), &t),
    };
    let mut ev = match built {
        Ok(ev) => ev,
        Err(_) => return 0,
    };
    if let Variant::OneHeartbeat = v {
        ev.set_heartbeat(100);
    }
    syst.clear_current();
    let start = SYST::get_current();
    match v {
        Variant::Two(_) => {
            for (&s, &s2) in signal.iter().zip(second) {
                let out = ev.push2(s, s2);
                core::hint::black_box(out);
                while ev.next_message().is_some() {}
            }
        }
        _ => {
            for &s in signal {
                let out = ev.push(s);
                core::hint::black_box(out);
                while ev.next_message().is_some() {}
            }
        }
    }
    let end = SYST::get_current();
    start.wrapping_sub(end) & 0x00FF_FFFF
}

#[entry]
fn main() -> ! {
    let mut p = match cortex_m::Peripherals::take() {
        Some(p) => p,
        None => loop {
            cortex_m::asm::wfi();
        },
    };
    p.SYST.set_clock_source(SystClkSource::Core);
    p.SYST.set_reload(0x00FF_FFFF);
    p.SYST.clear_current();
    p.SYST.enable_counter();
    let mut signal = [0i32; N2];
    for (i, s) in signal.iter_mut().enumerate() {
        *s = sample(i);
    }
    let mut ramp = [0i32; N2];
    for (i, s) in ramp.iter_mut().enumerate() {
        *s = (i as i32).wrapping_mul(6);
    }
    // the second horizontal component: the same kind of signal, shifted by 3.37 s
    let mut second = [0i32; N2];
    for (i, s) in second.iter_mut().enumerate() {
        *s = sample(i + 337);
    }
    let one = Variant::One;
    for (name, trigger, sig, v) in [
        ("deck-event", 0.001, &signal, one),
        (
            "deck-ramp (worst case: maxima grow every sample)",
            0.001,
            &ramp,
            one,
        ),
        ("deck-idle", 19.0, &signal, one),
        (
            "deck-event, heartbeat every 1 s",
            0.001,
            &signal,
            Variant::OneHeartbeat,
        ),
        (
            "deck-event, two components, azimuth 30 deg",
            0.001,
            &signal,
            Variant::Two(Azimuth::Degrees(30.0)),
        ),
        (
            "deck-event, two components, azimuth unknown",
            0.001,
            &signal,
            Variant::Two(Azimuth::Unknown),
        ),
        (
            "deck-idle, two components, azimuth 30 deg",
            19.0,
            &signal,
            Variant::Two(Azimuth::Degrees(30.0)),
        ),
    ] {
        let a = ticks_for(&sig[..N1], &second[..N1], trigger, v, &mut p.SYST);
        let b = ticks_for(&sig[..N2], &second[..N2], trigger, v, &mut p.SYST);
        let per = (b.wrapping_sub(a) as u64 * 40) / (N2 - N1) as u64;
        hprintln!(
            "{}: {} executed instructions/sample (Cortex-M4F, QEMU -icount; ticks {} / {})",
            name,
            per,
            a,
            b
        );
    }
    hprintln!(
        "size_of Evaluator<33,1> on thumbv7em = {} bytes",
        core::mem::size_of::<DeckEvaluator>()
    );
    debug::exit(debug::EXIT_SUCCESS);
    loop {
        cortex_m::asm::wfi();
    }
}
