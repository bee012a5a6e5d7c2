//! Property tests: decoders refuse random and damaged bytes without panicking, tables
//! round-trip byte for byte, SI is linear in the input, zero in gives zero out, and the
//! running SI never decreases within an event.
//!
//! Tables here are built explicitly from generated values; they are not campaign results.

use firmware_core::alarm::{AlarmLevel, DetectorConfig, Faults, Levels};
use firmware_core::message::{self, FrameDecoder, MAX_FRAME};
use firmware_core::table::{
    Campaign, Entry, FitMethod, SiDefinition, Table, MAX_ENTRIES, MAX_TABLE_BYTES,
};
use firmware_core::{
    BridgeSpec, Config, Evaluator, Message, Mode, SpectrumDesign, SpectrumState, DEFAULT_PERIODS,
};
use heapless::{String, Vec as HVec};
use proptest::prelude::*;

const N: usize = DEFAULT_PERIODS;

fn name() -> impl Strategy<Value = String<32>> {
    "[a-z0-9-]{0,32}".prop_map(|s| String::try_from(s.as_str()).unwrap())
}

fn table() -> impl Strategy<Value = Table> {
    (
        name(),
        name(),
        name(),
        any::<[u8; 32]>(),
        0.0f32..400.0,
        prop::collection::vec(
            (
                0.01f32..0.3,
                -5.0f32..2.0,
                0.01f32..2.0,
                2u16..500,
                0u16..500,
                0.01f32..5.0,
            ),
            1..MAX_ENTRIES,
        ),
        any::<bool>(),
    )
        .prop_map(|(v, t, g, hash, speed, raw, mle)| {
            let mut entries = HVec::new();
            let mut f = 0.1f32;
            for (df, la, b, n, c, m) in raw {
                entries
                    .push(Entry {
                        f_hz: f,
                        ln_alpha: la,
                        beta: b,
                        n_records: n,
                        n_censored: c % n,
                        mean_si_l_m: m,
                    })
                    .unwrap();
                f += df;
            }
            Table {
                definition: SiDefinition::REFERENCE,
                vehicle: v,
                track: t,
                speed_kmh: speed,
                wheel_lift_m: 0.028,
                campaign: Campaign {
                    ground_set: g,
                    components: 1,
                    bridge_damping: 0.05,
                    pga_start_mps2: 1.0,
                    pga_step_mps2: 0.1,
                    pga_cap_mps2: 20.0,
                    bisection_steps: 3,
                    dt_s: 1e-4,
                    fit: if mle {
                        FitMethod::CensoredMle
                    } else {
                        FitMethod::Moments
                    },
                },
                records_sha256: hash,
                entries,
            }
        })
}

fn encode(t: &Table) -> Vec<u8> {
    let mut buf = [0u8; MAX_TABLE_BYTES];
    let n = t.encode(&mut buf).unwrap();
    buf[..n].to_vec()
}

/// A test table of invented values: ln α = -1 (α = 0.37 m), β = 0.4 at 0.5 and 5 Hz.
fn flat_table() -> Table {
    let mut entries = HVec::new();
    for f_hz in [0.5, 5.0] {
        let e = Entry {
            f_hz,
            ln_alpha: -1.0,
            beta: 0.4,
            n_records: 2,
            n_censored: 0,
            mean_si_l_m: 0.4,
        };
        entries.push(e).unwrap();
    }
    Table::invented(entries)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    #[test]
    fn random_bytes_are_refused(bytes in prop::collection::vec(any::<u8>(), 0..2100)) {
        prop_assert!(Table::decode(&bytes).is_err());
    }

    #[test]
    fn random_body_behind_a_good_header_is_refused(body in prop::collection::vec(any::<u8>(), 0..600)) {
        let mut bytes = b"DRFT".to_vec();
        bytes.extend_from_slice(&1u16.to_le_bytes());
        bytes.extend_from_slice(&(body.len() as u32).to_le_bytes());
        bytes.extend_from_slice(&body);
        bytes.extend_from_slice(&[0, 0, 0, 0]);
        prop_assert!(Table::decode(&bytes).is_err());
    }

    #[test]
    fn tables_round_trip_byte_for_byte(t in table()) {
        let bytes = encode(&t);
        let d = Table::decode(&bytes).unwrap();
        prop_assert_eq!(&d, &t);
        prop_assert_eq!(encode(&d), bytes);
    }

    #[test]
    fn damaged_tables_are_refused(t in table(), bit in any::<prop::sample::Index>(), cut in any::<prop::sample::Index>()) {
        let bytes = encode(&t);
        let mut flipped = bytes.clone();
        let i = bit.index(bytes.len() * 8);
        flipped[i / 8] ^= 1 << (i % 8);
        prop_assert!(Table::decode(&flipped).is_err());
        let n = cut.index(bytes.len());
        prop_assert!(Table::decode(&bytes[..n]).is_err());
    }

    #[test]
    fn frame_decoder_survives_random_bytes(bytes in prop::collection::vec(any::<u8>(), 0..500)) {
        let mut d = FrameDecoder::new();
        for b in bytes {
            let _ = d.push(b);
        }
    }

    #[test]
    fn messages_round_trip(sample in any::<u64>(), si in any::<f32>(), p in 0.0f32..1.0, ch in any::<u8>(), f in any::<u8>()) {
        let msgs = [
            Message::Alarm { channel: ch, level: AlarmLevel::Caution, sample, si_m: si, p_f: p },
            Message::Fault { sample, raised: Faults(f), active: Faults(f) },
            Message::EventEnd { sample, started: sample / 2, max_level: AlarmLevel::Stop, faults: Faults(f) },
            Message::FaultCleared { sample, cleared: Faults(f), active: Faults(!f) },
        ];
        for m in msgs {
            let mut buf = [0u8; MAX_FRAME];
            let n = message::encode(&m, &mut buf).unwrap();
            let back = message::decode(&mut buf[..n]).unwrap();
            // compare through the bytes: NaN payloads make PartialEq useless
            let mut again = [0u8; MAX_FRAME];
            let k = message::encode(&back, &mut again).unwrap();
            let mut first = [0u8; MAX_FRAME];
            let j = message::encode(&m, &mut first).unwrap();
            prop_assert_eq!(&again[..k], &first[..j]);
        }
    }
}

fn si_of(d: &SpectrumDesign<N>, x: &[i32]) -> f64 {
    let mut s = SpectrumState::<N>::new();
    for &a in x {
        s.push(d, a, true);
    }
    s.si_m(d)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    /// SI(k x) = k SI(x) up to rounding: each oscillator step rounds by ±0.5 LSB, so allow
    /// 1e-4 relative plus 64 LSB of pseudo-acceleration on every oscillator.
    #[test]
    fn scaling_the_input_scales_si(
        x in prop::collection::vec(-30_000i32..30_000, 50..400),
        k in 2i32..64,
        rate in prop::sample::select(vec![50.0, 100.0, 200.0, 1000.0]),
    ) {
        let lsb = 1e-3;
        let d = SpectrumDesign::<N>::new(rate, lsb).unwrap();
        let kx: Vec<i32> = x.iter().map(|&a| a * k).collect();
        let s1 = si_of(&d, &x);
        let sk = si_of(&d, &kx);
        let lsb_si = 64.0 * lsb * (0..N).map(|i| {
            let t = d.period_s(i).unwrap();
            t / (2.0 * std::f64::consts::PI) * 0.1
        }).sum::<f64>();
        let tol = 1e-4 * sk.abs() + f64::from(k) * lsb_si;
        prop_assert!((sk - f64::from(k) * s1).abs() <= tol, "SI(kx) {} vs k SI(x) {}", sk, f64::from(k) * s1);
    }

    #[test]
    fn zero_in_gives_zero_out(n in 0usize..2000, rate in 50.0f64..1000.0) {
        let d = SpectrumDesign::<N>::new(rate, 1e-3).unwrap();
        let mut s = SpectrumState::<N>::new();
        for _ in 0..n {
            s.push(&d, 0, true);
        }
        prop_assert_eq!(s.si_raw(), 0);
        prop_assert_eq!(s.psa_peak_mps2(&d), 0.0);
    }

    /// Any i32 stream with gaps: no panic; SI never decreases between an event's start and end.
    #[test]
    fn running_si_never_decreases_within_an_event(
        x in prop::collection::vec((any::<i32>(), 0u8..4, 0u32..3), 1..800),
        ground in any::<bool>(),
    ) {
        let table = flat_table();
        let mode = if ground { Mode::Ground } else { Mode::Deck };
        let mut cfg = Config::new(mode, 100.0, 1e-3, 1 << 19, [BridgeSpec { freq_hz: 1.7, damping: 0.05 }]);
        cfg.detector = DetectorConfig { quiet_s: 0.5, stuck_s: 0.2, offset_limit_mps2: 1.0, offset_tau_s: 5.0, fault_hold_s: 0.5, ..DetectorConfig::default() };
        let mut ev = Evaluator::<N, 1>::new(&cfg, &table).unwrap();
        let mut last = 0.0f64;
        let mut was_in = false;
        for (v, shift, gap) in x {
            // mix small and huge values
            let raw = v >> (8 * u32::from(shift));
            if gap > 1 {
                ev.report_gap(gap);
            }
            let out = ev.push(raw);
            let si = ev.si_m(0).unwrap();
            let mut started = false;
            while let Some(m) = ev.next_message() {
                started |= matches!(m, Message::EventStart { .. });
            }
            if out.in_event && was_in && !started {
                prop_assert!(si >= last, "SI fell from {} to {}", last, si);
            }
            if !out.in_event {
                prop_assert_eq!(si, 0.0);
            }
            last = si;
            was_in = out.in_event;
        }
    }
}

/// Mostly plausible values, sometimes anything (NaN, infinities, extremes).
fn maybe(r: core::ops::Range<f64>) -> impl Strategy<Value = f64> {
    prop_oneof![12 => r, 1 => prop::num::f64::ANY]
}

/// Re-frames `body` as a table with a correct header and CRC, so decoding reaches the
/// postcard body and the validation (the CRC no longer shields them).
fn frame(body: &[u8]) -> Vec<u8> {
    let mut bytes = b"DRFT".to_vec();
    bytes.extend_from_slice(&1u16.to_le_bytes());
    bytes.extend_from_slice(&(body.len() as u32).to_le_bytes());
    bytes.extend_from_slice(body);
    let crc = crc::Crc::<u32>::new(&crc::CRC_32_ISO_HDLC).checksum(&bytes);
    bytes.extend_from_slice(&crc.to_le_bytes());
    bytes
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 512, ..ProptestConfig::default() })]

    /// Mutated bodies behind a valid frame: never a panic; whatever decodes is valid.
    #[test]
    fn mutated_bodies_with_a_good_crc_never_panic(
        t in table(),
        edits in prop::collection::vec((any::<prop::sample::Index>(), any::<u8>()), 1..8),
        cut in any::<prop::sample::Index>(),
    ) {
        let bytes = encode(&t);
        let mut body = bytes[10..bytes.len() - 4].to_vec();
        for (i, v) in edits {
            let k = i.index(body.len());
            body[k] = v;
        }
        let n = cut.index(body.len() + 1);
        for b in [&body[..], &body[..n]] {
            if let Ok(d) = Table::decode(&frame(b)) {
                prop_assert!(d.validate().is_ok());
                prop_assert_eq!(d.definition, SiDefinition::REFERENCE);
            }
        }
    }

    /// Any configuration values (NaN, infinities, out of range): `new` returns, never panics.
    #[test]
    fn any_configuration_is_an_error_or_an_evaluator(
        rate in maybe(45.0..1050.0),
        lsb in maybe(1e-5..1e-2),
        fs in prop_oneof![9 => 1000i32..(1 << 26), 1 => any::<i32>()],
        sat in prop_oneof![9 => 500i32..(1 << 26), 1 => any::<i32>()],
        f in maybe(0.4..5.2),
        xi in maybe(0.02..0.55),
        c in maybe(0.01..0.5),
        s in maybe(0.45..1.0),
        trig in maybe(0.01..1.0),
        quiet in maybe(0.5..60.0),
        ground in any::<bool>(),
    ) {
        let table = flat_table();
        let mode = if ground { Mode::Ground } else { Mode::Deck };
        let mut cfg = Config::new(mode, rate, lsb, fs, [BridgeSpec { freq_hz: f, damping: xi }]);
        cfg.saturation_counts = sat;
        cfg.levels = Levels { caution_pf: c, stop_pf: s };
        cfg.detector = DetectorConfig { trigger_mps2: trig, quiet_s: quiet, stuck_s: quiet, offset_limit_mps2: trig, offset_tau_s: quiet, fault_hold_s: quiet };
        if let Ok(mut ev) = Evaluator::<N, 1>::new(&cfg, &table) {
            for x in [i32::MIN, -1, 0, 1, i32::MAX, 7, 7, 7] {
                ev.push(x);
            }
            ev.report_gap(u32::MAX);
            ev.push(0);
            let _ = ev.status(0);
        }
    }
}

/// A value of a table field: mostly inside a wide plausible range, sometimes anything.
fn field(r: core::ops::Range<f32>) -> impl Strategy<Value = f32> {
    prop_oneof![8 => r, 1 => prop::num::f32::ANY, 1 => prop::sample::select(vec![0.0f32, -0.0, 60.0, 1e-45, -1.0, f32::MAX])]
}

/// Tables whose fields go well beyond the physical bounds (and to NaN, infinities).
fn wild_table() -> impl Strategy<Value = Table> {
    (
        table(),
        prop::collection::vec(
            (
                field(-10.0..10.0),
                field(-0.5..5.0),
                0u16..4,
                field(-1.0..200.0),
            ),
            1..4,
        ),
        field(-10.0..1000.0),
    )
        .prop_map(|(mut t, wild, speed)| {
            for (e, (la, b, n, m)) in t.entries.iter_mut().zip(wild) {
                e.ln_alpha = la;
                e.beta = b;
                e.n_records = n;
                e.n_censored = e.n_censored.min(n);
                e.mean_si_l_m = m;
            }
            t.speed_kmh = speed;
            t
        })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 512, ..ProptestConfig::default() })]

    /// Every table that is accepted (validated, and decoded from a correctly framed body)
    /// has fields inside the physical bounds and yields, for any bridge frequency it covers
    /// and any levels, either a typed refusal or finite SI thresholds with
    /// 0 < caution <= stop <= 1000 m at which p_f equals the level.
    #[test]
    fn every_accepted_table_yields_finite_thresholds_in_range(
        t in wild_table(),
        u in 0.0f64..=1.0,
        c in 0.001f64..0.5,
        s in 0.5f64..0.999,
    ) {
        let mut body = [0u8; MAX_TABLE_BYTES];
        let n = postcard::to_slice(&t, &mut body).unwrap().len();
        let decoded = Table::decode(&frame(&body[..n]));
        prop_assert_eq!(decoded.is_ok(), t.validate().is_ok());
        let Ok(t) = decoded else { return Ok(()); };
        for e in &t.entries {
            prop_assert!(e.ln_alpha.is_finite() && (-6.91..=4.61).contains(&e.ln_alpha));
            prop_assert!((0.01..=3.0).contains(&e.beta));
            prop_assert!(e.n_records >= 2 && e.n_censored < e.n_records);
            prop_assert!((1e-3..=100.0).contains(&e.mean_si_l_m));
        }
        prop_assert!((0.0..=600.0).contains(&t.speed_kmh));
        let lo = f64::from(t.entries.first().unwrap().f_hz).max(0.5);
        let hi = f64::from(t.entries.last().unwrap().f_hz).min(5.0);
        if lo > hi {
            return Ok(());
        }
        let f = lo + u * (hi - lo);
        let mut cfg = Config::deck(100.0, 1e-3, 20_000, BridgeSpec { freq_hz: f, damping: 0.05 });
        cfg.levels = Levels { caution_pf: c, stop_pf: s };
        match Evaluator::<N, 1>::new(&cfg, &t) {
            Ok(ev) => {
                let [tc, ts] = ev.thresholds_m(0).unwrap();
                prop_assert!(tc.is_finite() && ts.is_finite());
                prop_assert!(tc > 0.0 && tc <= ts && ts <= 1000.0 * (1.0 + 1e-9), "{} {}", tc, ts);
                let fr = ev.fragility(0).unwrap();
                // thresholds are rounded up to the integer SI unit: p_f there is the level
                // or a hair above
                for (thr, p) in [(tc, c), (ts, s)] {
                    let q = fr.probability(thr);
                    prop_assert!(q >= p - 1e-9 && q <= p + 1e-3, "p_f {} at level {}", q, p);
                }
            }
            Err(e) => prop_assert_eq!(e, firmware_core::Error::ThresholdOutOfRange),
        }
    }
}
