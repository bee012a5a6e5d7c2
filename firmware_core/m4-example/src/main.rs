//! Minimal Cortex-M4F application of firmware_core (QEMU mps2-an386, semihosting output).
//!
//! 1. Decodes the built-in table (`include_bytes!`, prepared by `build.rs`: the baked table, or
//!    a TEST table with invented values before the campaign has baked one; printed first).
//! 2. Streams the embedded test signal (sensor counts, 1e-4 m/s² per count, full scale
//!    392 266 counts, 100 Hz) through a ground-mode evaluator for one 2.9 Hz, 5 % bridge with
//!    the defaults of `generator device replay` (caution 0.1, stop 0.5, trigger 0.05 m/s², quiet
//!    10 s, stuck 2 s, offset 0.2 m/s² over 30 s), draining the queue after every sample, and
//!    prints each message (`msg ...`) and its COBS frame in hex (`frame ...`): `.ci/e2e-m4.sh`
//!    compares the frames byte for byte with `generator device replay --mode ground --frames`.
//! 3. Executed instructions per sample in ground mode for 1, 4 and 16 bridges: SysTick at
//!    25 MHz under `-icount shift=0` (1 instruction = 1 ns = 1/40 tick), N1 = 1000 and
//!    N2 = 3000 samples of the signal, difference over 2000 samples (fixed costs cancel), inside
//!    an event (trigger 1e-3 m/s²). Executed instructions, not cycles (QEMU has no timing model).
//!
//! Measured (`bash .ci/e2e-m4.sh`: Kobe NIS000 at PGA 4 m/s², 5 196 samples, TEST table until
//! the campaign bakes one; instructions are the same with any table of the same range):
//!
//! | figure | value |
//! |---|---|
//! | frames vs `generator device replay --mode ground` on the host | byte-identical (72 bytes, 5 messages) |
//! | executed instructions/sample, ground mode, 1 / 4 / 16 bridges | 1 436 / 5 236 / 20 361 |
//! | host (x86-64, callgrind `Ir`), same counts and configuration | 1 519 / 5 624 / 22 064 |
//! | flash, application alone (`--no-default-features`) | 87 944 B text (of which signal 20 784 B, table 487 B; f32 `Display` for the semihosting lines ~14 KB), 0 data, 12 bss |
//! | flash with the instruction counts (default) | 116 900 B text |
//! | stack high-water: table decode + one-bridge evaluator | 6 964 B (`Evaluator<33,1>` 2 440 B) |
//! | stack high-water including the 16-bridge count | 37 196 B (`Evaluator<33,16>` 11 080 B) |
#![no_std]
#![no_main]

use core::fmt::Write as _;

use cortex_m::peripheral::syst::SystClkSource;
#[cfg(feature = "count")]
use cortex_m::peripheral::SYST;
use cortex_m_rt::entry;
use cortex_m_semihosting::{debug, hprintln};
use firmware_core::evaluator::{
    DEFAULT_BRIDGE_DAMPING, DEFAULT_FULL_SCALE_COUNTS, DEFAULT_LSB_MPS2, DEFAULT_RATE_HZ,
};
use firmware_core::message::{self, MAX_FRAME};
use firmware_core::{BridgeSpec, Config, Evaluator, Message, Table, DEFAULT_PERIODS};
use panic_semihosting as _;

const N: usize = DEFAULT_PERIODS;
static TABLE: &[u8] = include_bytes!(concat!(env!("OUT_DIR"), "/table.drft"));
static SIGNAL: &[u8] = include_bytes!(concat!(env!("OUT_DIR"), "/signal.bin"));
#[cfg(feature = "count")]
const N1: usize = 1000;
#[cfg(feature = "count")]
const N2: usize = 3000;

fn sample(i: usize) -> i32 {
    match SIGNAL.get(4 * i..4 * i + 4) {
        Some(&[a, b, c, d]) => i32::from_le_bytes([a, b, c, d]),
        _ => 0,
    }
}

fn samples() -> usize {
    SIGNAL.len() / 4
}

/// Ground mode with the defaults of `generator device replay` (the host side of the comparison),
/// the trigger given.
fn config<const B: usize>(freqs: [f64; B], trigger: f64) -> Config<B> {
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
    c.detector.trigger_mps2 = trigger;
    c
}

fn level(l: firmware_core::AlarmLevel) -> &'static str {
    match l {
        firmware_core::AlarmLevel::Normal => "normal",
        firmware_core::AlarmLevel::Caution => "caution",
        firmware_core::AlarmLevel::Stop => "stop",
    }
}

fn print_message(m: &Message) {
    match *m {
        Message::EventStart { sample } => hprintln!("msg event_start sample={}", sample),
        Message::Alarm {
            channel,
            level: l,
            sample,
            si_m,
            p_f,
        } => hprintln!(
            "msg alarm channel={} level={} sample={} t_s={} si_m={} p_f={}",
            channel,
            level(l),
            sample,
            sample as f32 / 100.0,
            si_m,
            p_f
        ),
        Message::Fault {
            sample,
            raised,
            active,
        } => hprintln!(
            "msg fault sample={} raised={} active={}",
            sample,
            raised.0,
            active.0
        ),
        Message::Status(s) => hprintln!(
            "msg status channel={} sample={} level={} si_m={} p_f={} faults={}",
            s.channel,
            s.sample,
            level(s.level),
            s.si_m,
            s.p_f,
            s.faults.0
        ),
        Message::EventEnd {
            sample,
            started,
            max_level,
            faults,
        } => hprintln!(
            "msg event_end sample={} started={} max_level={} faults={}",
            sample,
            started,
            level(max_level),
            faults.0
        ),
        Message::FaultCleared {
            sample,
            cleared,
            active,
        } => hprintln!(
            "msg fault_cleared sample={} cleared={} active={}",
            sample,
            cleared.0,
            active.0
        ),
        Message::TimeBase {
            sample,
            utc_us,
            rate_mhz,
            version,
        } => hprintln!(
            "msg time_base sample={} utc_us={} rate_mhz={} version={}",
            sample,
            utc_us,
            rate_mhz,
            version
        ),
        Message::Heartbeat {
            sample,
            channel,
            level: l,
            faults,
            si_m,
            p_f,
            dropped,
            ..
        } => hprintln!(
            "msg heartbeat channel={} sample={} level={} si_m={} p_f={} faults={} dropped={}",
            channel,
            sample,
            level(l),
            si_m,
            p_f,
            faults.0,
            dropped
        ),
    }
}

/// The alarm run: every message and its frame.
fn alarm_run(table: &Table) {
    let mut ev = match Evaluator::<N, 1>::new(&config([2.9], 0.05), table) {
        Ok(ev) => ev,
        Err(e) => {
            hprintln!("evaluator refused: {}", e);
            return;
        }
    };
    let mut buf = [0u8; MAX_FRAME];
    let mut frames = 0u32;
    for i in 0..samples() {
        ev.push(sample(i));
        while let Some(m) = ev.next_message() {
            print_message(&m);
            if let Ok(n) = message::encode(&m, &mut buf) {
                let mut hex: heapless_string::S = heapless_string::S::new();
                for b in buf.iter().take(n) {
                    let _ = write!(hex, "{:02x}", b);
                }
                hprintln!("frame {}", hex.as_str());
                frames = frames.wrapping_add(1);
            }
        }
    }
    hprintln!(
        "alarm run: {} samples, {} frames, {} dropped",
        samples(),
        frames,
        ev.dropped_messages()
    );
}

mod heapless_string {
    /// A 2 x MAX_FRAME character hex line.
    pub type S = firmware_core::heapless::String<{ 2 * firmware_core::message::MAX_FRAME }>;
}

/// Stack high-water mark: the words below the stack pointer at entry are painted with
/// [`PAINT`] for [`PAINT_BYTES`] bytes, and after the work the lowest overwritten word gives the
/// deepest stack use (bytes below `main`'s frame; the reset handler's few words above are not
/// counted).
const PAINT: u32 = 0xDEAD_BEEF;
const PAINT_BYTES: usize = 64 * 1024;

fn paint_stack() -> usize {
    let sp = cortex_m::register::msp::read() as usize;
    let top = sp - 256; // leave this function's own frame alone
    let mut a = top - PAINT_BYTES;
    while a < top {
        // SAFETY: RAM below the live stack (4 MiB at 0x2000_0000, stack at its top), not yet
        // used by any frame; written before the frames that will use it exist.
        unsafe { core::ptr::write_volatile(a as *mut u32, PAINT) };
        a += 4;
    }
    top
}

fn stack_used(top: usize) -> usize {
    let mut a = top - PAINT_BYTES;
    while a < top {
        // SAFETY: the same painted RAM, read back.
        if unsafe { core::ptr::read_volatile(a as *const u32) } != PAINT {
            return top - a;
        }
        a += 4;
    }
    0
}

/// Bridge frequencies of the count: one bridge at 2.9 Hz, several spread evenly over the
/// table's frequency range (0.5..5 Hz for a full table); both clamped into the range.
#[cfg(feature = "count")]
fn spread<const B: usize>(table: &Table) -> [f64; B] {
    let lo = table.entries.first().map_or(0.5, |e| f64::from(e.f_hz));
    let hi = table.entries.last().map_or(5.0, |e| f64::from(e.f_hz));
    let mut freqs = [2.9f64.clamp(lo, hi); B];
    if B > 1 {
        for (i, f) in freqs.iter_mut().enumerate() {
            *f = lo + (hi - lo) * i as f64 / (B - 1) as f64;
        }
    }
    freqs
}

#[cfg(feature = "count")]
fn ticks<const B: usize>(table: &Table, n: usize, syst: &mut SYST) -> u32 {
    let freqs = spread::<B>(table);
    let mut ev = match Evaluator::<N, B>::new(&config(freqs, 1e-3), table) {
        Ok(ev) => ev,
        Err(e) => {
            hprintln!("{} bridges refused: {}", B, e);
            return 0;
        }
    };
    syst.clear_current();
    let start = SYST::get_current();
    for i in 0..n {
        let out = ev.push(sample(i));
        core::hint::black_box(out);
        while ev.next_message().is_some() {}
    }
    let end = SYST::get_current();
    start.wrapping_sub(end) & 0x00FF_FFFF
}

#[cfg(feature = "count")]
fn count<const B: usize>(table: &Table, syst: &mut SYST) {
    if samples() < N2 {
        hprintln!("signal shorter than {} samples: no count", N2);
        return;
    }
    let a = ticks::<B>(table, N1, syst);
    let b = ticks::<B>(table, N2, syst);
    let per = (u64::from(b.wrapping_sub(a)) * 40) / (N2 - N1) as u64;
    hprintln!(
        "ground mode, {} bridge(s): {} executed instructions/sample (Cortex-M4F, QEMU -icount; ticks {} / {}); size_of Evaluator<33,{}> = {} bytes",
        B,
        per,
        a,
        b,
        B,
        core::mem::size_of::<Evaluator<N, B>>()
    );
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
    let top = paint_stack();
    hprintln!("table: {} ({} bytes)", env!("M4_TABLE_KIND"), TABLE.len());
    hprintln!("signal: {} ({} samples)", env!("M4_SIGNAL_KIND"), samples());
    let table = match Table::decode(TABLE) {
        Ok(t) => t,
        Err(e) => {
            hprintln!("table refused: {}", e);
            debug::exit(debug::EXIT_FAILURE);
            loop {
                cortex_m::asm::wfi();
            }
        }
    };
    hprintln!(
        "table vehicle={} track={} entries={}",
        table.vehicle.as_str(),
        table.track.as_str(),
        table.entries.len()
    );
    alarm_run(&table);
    hprintln!(
        "stack used by the table decode and the alarm run (one bridge): {} bytes",
        stack_used(top)
    );
    #[cfg(feature = "count")]
    {
        count::<1>(&table, &mut p.SYST);
        count::<4>(&table, &mut p.SYST);
        count::<16>(&table, &mut p.SYST);
        hprintln!(
            "stack used including the 16-bridge count: {} bytes",
            stack_used(top)
        );
    }
    debug::exit(debug::EXIT_SUCCESS);
    loop {
        cortex_m::asm::wfi();
    }
}
