//! The evaluator with an arbitrary configuration and an arbitrary count stream, on the
//! committed fragility table: `Evaluator::new` refuses or accepts, `push`, `report_gap` and the
//! message queue never panic. The first 64 bytes make the configuration (half of the inputs
//! map them into the documented ranges so that the stream gets exercised, half use them raw,
//! NaN and infinities included); the rest is the stream of i32 counts.
#![no_main]

use firmware_core::alarm::{DetectorConfig, Levels};
use firmware_core::{Azimuth, BridgeSpec, Config, Evaluator, Message, Mode, Table, DEFAULT_PERIODS};
use libfuzzer_sys::fuzz_target;

const TABLE: &[u8] = include_bytes!("../../../tables/derailment_fragility.drft");

fn f64_at(d: &[u8], i: usize) -> f64 {
    let mut b = [0u8; 8];
    b.copy_from_slice(&d[i..i + 8]);
    f64::from_le_bytes(b)
}

/// `lo + (hi - lo) * u` for a fraction u taken from a byte pair.
fn ranged(d: &[u8], i: usize, lo: f64, hi: f64) -> f64 {
    let u = f64::from(u16::from_le_bytes([d[i], d[i + 1]])) / 65535.0;
    lo + (hi - lo) * u
}

fuzz_target!(|data: &[u8]| {
    if data.len() < 64 {
        return;
    }
    let (c, stream) = data.split_at(64);
    let table = Table::decode(TABLE).expect("the committed table decodes");
    let mode = if c[0] & 1 == 0 {
        Mode::Deck
    } else {
        Mode::Ground
    };
    let cfg = if c[0] & 2 == 0 {
        let bridge = BridgeSpec {
            freq_hz: ranged(c, 10, 0.5, 5.0),
            damping: ranged(c, 12, 0.0, 0.2),
        };
        let mut cfg = Config::new(
            mode,
            ranged(c, 2, 50.0, 1000.0),
            10f64.powf(ranged(c, 4, -6.0, -1.0)),
            1 + (u32::from_le_bytes([c[6], c[7], c[8], 0]) % (1 << 23)) as i32,
            [bridge],
        );
        cfg.saturation_counts =
            1 + (u32::from_le_bytes([c[28], c[29], c[30], 0]) % (1 << 23)) as i32;
        cfg.levels = Levels {
            caution_pf: ranged(c, 14, 0.01, 0.5),
            stop_pf: ranged(c, 16, 0.5, 0.99),
        };
        cfg.detector = DetectorConfig {
            trigger_mps2: ranged(c, 18, 0.001, 1.0),
            quiet_s: ranged(c, 20, 0.1, 30.0),
            stuck_s: ranged(c, 22, 0.0, 10.0),
            offset_limit_mps2: ranged(c, 24, 0.01, 1.0),
            offset_tau_s: ranged(c, 26, 1.0, 60.0),
            fault_hold_s: ranged(c, 32, 0.0, 30.0),
        };
        cfg
    } else {
        let bridge = BridgeSpec {
            freq_hz: f64_at(c, 21),
            damping: f64_at(c, 29),
        };
        let mut cfg = Config::new(
            mode,
            f64_at(c, 1),
            f64_at(c, 9),
            i32::from_le_bytes([c[17], c[18], c[19], c[20]]),
            [bridge],
        );
        cfg.saturation_counts = i32::from_le_bytes([c[18], c[19], c[20], c[21]]);
        cfg.levels = Levels {
            caution_pf: f64_at(c, 37),
            stop_pf: f64_at(c, 45),
        };
        // the offset limit stays the default
        cfg.detector.trigger_mps2 = f64_at(c, 53);
        cfg.detector.quiet_s = f64::from(c[61]);
        cfg.detector.stuck_s = f64::from(c[62]) / 8.0;
        cfg.detector.offset_tau_s = f64::from(c[63]);
        cfg.detector.fault_hold_s = f64::from(c[60]) / 4.0;
        cfg
    };
    // c[0] bit 2: two components, the azimuth from c[34..36] (0xFFFF: unknown; bit 3 of c[0]
    // with raw bits: any f64, NaN included); c[36]: heartbeat period (0 = none); c[37] bit 0: a
    // time base from c[38..46]
    let two = c[0] & 4 != 0;
    let built = if two {
        let az = match u16::from_le_bytes([c[34], c[35]]) {
            0xFFFF => Azimuth::Unknown,
            v if c[0] & 8 == 0 => Azimuth::Degrees(f64::from(v) / 65535.0 * 720.0 - 360.0),
            _ => Azimuth::Degrees(f64_at(c, 38)),
        };
        Evaluator::<DEFAULT_PERIODS, 1>::new_two_axis(&cfg, &table, &[az])
    } else {
        Evaluator::<DEFAULT_PERIODS, 1>::new(&cfg, &table)
    };
    let Ok(mut ev) = built else {
        return;
    };
    ev.set_heartbeat(u32::from(c[36]));
    if c[37] & 1 != 0 {
        ev.set_time_base(u64::from_le_bytes([
            c[38], c[39], c[40], c[41], c[42], c[43], c[44], c[45],
        ]));
    }
    let width = if two { 8 } else { 4 };
    let mut dropped = 0;
    for (k, w) in stream.chunks_exact(width).enumerate() {
        let raw = i32::from_le_bytes([w[0], w[1], w[2], w[3]]);
        let out = if k % 97 == 96 {
            ev.report_gap((raw as u32) % 1000)
        } else if k % 89 == 88 {
            // the other form: an axes fault, never safe
            let out = if two { ev.push(raw) } else { ev.push2(raw, raw) };
            assert!(!out.is_safe(), "a mismatched push reads safe");
            out
        } else if two {
            ev.push2(raw, i32::from_le_bytes([w[4], w[5], w[6], w[7]]))
        } else {
            ev.push(raw)
        };
        if !out.faults.is_empty() {
            assert!(!out.is_safe(), "a fault reads safe");
        }
        while let Some(m) = ev.next_message() {
            if let Message::Heartbeat { dropped: d, .. } = m {
                assert!(d >= dropped, "the dropped count went down");
                dropped = d;
            }
        }
        assert_eq!(ev.dropped_messages(), 0, "drained after every call, nothing is lost");
    }
});
