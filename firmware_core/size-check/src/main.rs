//! Minimal image linking the whole firmware_core path: table decode, evaluator construction
//! (coefficient design, libm), the per-sample push (one component, and two with a rotated
//! and an unknown azimuth), gap and clock reports, heartbeats and the time base, statuses,
//! p_f at crossings and COBS message encoding. Its release build links only if no panic path is
//! left (see the panic handler).
//! The table bytes are zeros behind `black_box` (no values are shipped); the compiler cannot
//! see that decoding fails, so every path stays linked.
#![no_std]
#![no_main]

use core::hint::black_box;
use firmware_core::alarm::Levels;
use firmware_core::{message, Azimuth, BridgeSpec, Config, DeckEvaluator, Table};

static TABLE_BYTES: [u8; 16] = [0; 16];

// Link-time proof that the image holds no panic path: the release panic handler calls a
// symbol that is defined nowhere. The handler is linked only if some code can panic (an
// index, a slice, an assertion, `clamp`, an unwrap, postcard's serializer), so the release
// build fails at link time naming `firmware_core_image_has_a_panic_path` as soon as one
// survives. Find the call site with `arm-none-eabi-objdump -dC` after switching to the loop.
#[cfg(not(debug_assertions))]
extern "C" {
    fn firmware_core_image_has_a_panic_path() -> !;
}

#[cfg(not(debug_assertions))]
#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    // SAFETY: never runs: the symbol is undefined, so an image that could reach this does
    // not link.
    unsafe { firmware_core_image_has_a_panic_path() }
}

// Debug builds keep overflow checks and assertions: a plain loop.
#[cfg(debug_assertions)]
#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    loop {}
}

/// Reset handler: decode, configure, then stream samples forever.
#[no_mangle]
pub extern "C" fn Reset() -> ! {
    let bytes: &[u8] = black_box(&TABLE_BYTES[..]);
    let bridge = BridgeSpec {
        freq_hz: black_box(2.0),
        damping: 0.05,
    };
    let mut cfg = Config::deck(
        black_box(100.0),
        black_box(1e-3),
        black_box(20_000),
        bridge,
    );
    cfg.saturation_counts = black_box(20_000);
    cfg.levels = Levels {
        caution_pf: black_box(0.1),
        stop_pf: black_box(0.5),
    };
    let az = if black_box(true) {
        Azimuth::Degrees(black_box(30.0))
    } else {
        Azimuth::Unknown
    };
    let ev = Table::decode(bytes).and_then(|t| {
        if black_box(false) {
            DeckEvaluator::new_two_axis(&cfg, &t, &[az])
        } else {
            DeckEvaluator::new(&cfg, &t)
        }
    });
    let mut frame = [0u8; message::MAX_FRAME];
    match ev {
        Ok(mut ev) => loop {
            ev.set_heartbeat(black_box(100));
            black_box(ev.set_time_base(black_box(0)));
            let out = ev.push(black_box(0));
            black_box(out);
            black_box(ev.push2(black_box(0), black_box(0)));
            black_box(ev.report_gap(black_box(0)));
            black_box(ev.report_clock(black_box(0)));
            black_box(ev.status(black_box(0)));
            while let Some(m) = ev.next_message() {
                let n = message::encode(&m, &mut frame).ok();
                black_box((n, &frame));
            }
        },
        Err(e) => loop {
            black_box(e);
        },
    }
}
