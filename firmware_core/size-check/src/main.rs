//! Minimal image linking the whole firmware_core path: table decode, evaluator construction
//! (coefficient design, libm), the per-sample push, p_f at crossings and COBS message encoding.
//! The table bytes are zeros behind `black_box` (no values are shipped); the compiler cannot
//! see that decoding fails, so every path stays linked.
#![no_std]
#![no_main]

use core::hint::black_box;
use firmware_core::alarm::{DetectorConfig, Levels};
use firmware_core::{message, BridgeSpec, Config, DeckEvaluator, Mode, Table};

static TABLE_BYTES: [u8; 16] = [0; 16];

#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    loop {}
}

/// Reset handler: decode, configure, then stream samples forever.
#[no_mangle]
pub extern "C" fn Reset() -> ! {
    let bytes: &[u8] = black_box(&TABLE_BYTES[..]);
    let cfg = Config {
        rate_hz: black_box(100.0),
        lsb_mps2: black_box(1e-3),
        full_scale_counts: black_box(20_000),
        saturation_counts: black_box(20_000),
        mode: Mode::Deck,
        bridges: [BridgeSpec {
            freq_hz: black_box(2.0),
            damping: 0.05,
        }],
        levels: Levels {
            caution_pf: black_box(0.1),
            stop_pf: black_box(0.5),
        },
        detector: DetectorConfig {
            trigger_mps2: 0.1,
            quiet_s: 10.0,
            stuck_s: 2.0,
            offset_limit_mps2: 0.2,
            offset_tau_s: 30.0,
            fault_hold_s: 10.0,
        },
    };
    let ev = Table::decode(bytes).and_then(|t| DeckEvaluator::new(&cfg, &t));
    let mut frame = [0u8; message::MAX_FRAME];
    match ev {
        Ok(mut ev) => loop {
            let out = ev.push(black_box(0));
            black_box(out);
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
