//! Alarm scenarios on real records, through `generator::products::replay` (record resampled to the
//! 100 Hz device rate, sensor 1e-4 m/s² per count, frames decoded back as a gateway would).
//!
//! For the chosen bridge (2.9 Hz, 5 %) the sample at which each alarm level latches (from the
//! decoded `Alarm` frames) is the first sample at which the float64 running SI crosses the
//! level's threshold `SI_p = α exp(β Φ⁻¹(p))`, within one sample. The float64 running SI is the
//! generator's Nigam-Jennings recursion on the firmware's 33-period grid, on the sensor's
//! values, maxima from the event start; α, β are interpolated in f64 by the test; Φ⁻¹(0.1) and
//! Φ⁻¹(0.5) are tabulated constants. Each record is scaled so that its final SI is 1.5 times
//! the stop threshold, so that both levels are crossed.
//!
//! "Within one sample" is what the fixed-point bound implies when the running SI passes the
//! threshold briskly. Where it creeps past (SI_f64 within the stated relative bound `b` of the
//! threshold for several samples), the bound only places the latch between the first samples at
//! which SI_f64 reaches `SI_p (1 - b)` and `SI_p (1 + b)`; the test asserts that weaker window
//! there and counts such cases.

use firmware_core::spectrum::SI_FIXED_POINT_REL_BOUND;
use firmware_core::{AlarmLevel, Faults, Message, Mode};
use generator::bridge::{deck_motion, Sdof};
use generator::products::replay::{self, ReplayConfig};
use generator::records::Record;

use super::e2e_common::{all_records, inside, ln_alpha_beta, running_si_f64, table};

/// Φ⁻¹(0.1) (tables); Φ⁻¹(0.5) = 0.
const Z_CAUTION: f64 = -1.281_551_565_544_600_4;
const GROUND_FIXED_POINT_REL_BOUND: f64 = 2e-3;

/// The float64 running SI the device should see: the sensor's values (counts × LSB), through
/// the generator's f64 bridge in ground mode.
fn reference(r: &replay::Replay, cfg: &ReplayConfig, start: usize) -> Vec<f64> {
    let dt = 1.0 / cfg.rate_hz;
    let q: Vec<f64> = r
        .counts
        .iter()
        .map(|&c| f64::from(c) * cfg.sensor.lsb_mps2)
        .collect();
    let deck = match cfg.mode {
        Mode::Deck => q,
        Mode::Ground => {
            let s = Sdof::from_frequency(cfg.bridge.freq_hz, cfg.bridge.damping);
            deck_motion(&s, &q, dt).lateral_acc
        }
    };
    running_si_f64(&deck, dt, start)
}

fn first_at_least(si: &[f64], x: f64) -> Option<usize> {
    si.iter().position(|&s| s >= x)
}

#[test]
fn alarm_latches_at_the_first_sample_the_f64_running_si_crosses_each_threshold() {
    let Some(recs) = all_records() else { return };
    let (t, real) = table();
    let f = inside(&t, &[2.9])[0];
    let (la, beta) = ln_alpha_beta(&t, f);
    let thr = [(la + beta * Z_CAUTION).exp(), la.exp()];
    let (mut exact, mut within1, mut creeping, mut cases) = (0, 0, 0, 0);
    for mode in [Mode::Deck, Mode::Ground] {
        let b = match mode {
            Mode::Deck => SI_FIXED_POINT_REL_BOUND,
            Mode::Ground => GROUND_FIXED_POINT_REL_BOUND,
        };
        let mut cfg = ReplayConfig::defaults(mode, f, 0.05);
        cfg.detector.stuck_s = 1e5; // longer than any record: no stuck or frozen check
        for r in recs {
            // scale: final f64 SI = 1.5 x stop threshold
            let unit = Record::new(r.name.clone(), r.dt, r.acc.clone());
            let probe = replay::replay_record(&unit, &cfg, &t).unwrap();
            let start = first_event_start(&probe).expect("an event");
            let si1 = *reference(&probe, &cfg, start).last().unwrap();
            let rec = unit.scaled(1.5 * thr[1] / si1);
            let rep = replay::replay_record(&rec, &cfg, &t).unwrap();
            assert_eq!(rep.dropped, 0);
            let start = first_event_start(&rep).expect("an event");
            let si = reference(&rep, &cfg, start);
            let latched = latches(&rep);
            for (lv, &th) in thr.iter().enumerate() {
                cases += 1;
                let k64 = first_at_least(&si, th).expect("the f64 SI crosses") as i64;
                let kfw = latched[lv]
                    .unwrap_or_else(|| panic!("{} {mode:?}: level {lv} never latched", r.name))
                    as i64;
                let d = (kfw - k64).abs();
                if d == 0 {
                    exact += 1;
                }
                if d <= 1 {
                    within1 += 1;
                    continue;
                }
                let lo = first_at_least(&si, th * (1.0 - b)).unwrap() as i64;
                let hi = first_at_least(&si, th * (1.0 + b)).unwrap_or(si.len()) as i64;
                assert!(
                    hi - lo > 1 && kfw >= lo - 1 && kfw <= hi + 1,
                    "{} {mode:?} level {lv}: latched at {kfw}, f64 crosses at {k64} \
                     (window {lo}..{hi} for ±{b})",
                    r.name
                );
                creeping += 1;
            }
        }
    }
    eprintln!(
        "alarm latch vs f64 crossing, {} records x 2 modes x 2 levels ({} table), bridge {f} Hz: \
         {exact} of {cases} at the same sample, {within1} within one sample, {creeping} where SI crept \
         past the threshold (latch inside the window of the stated bound)",
        recs.len(),
        if real { "baked" } else { "TEST (invented)" },
    );
    assert!(
        within1 * 10 >= cases * 9,
        "fewer than 90 % within one sample"
    );
}

fn first_event_start(r: &replay::Replay) -> Option<usize> {
    replay::messages(r).iter().find_map(|m| match m {
        Message::EventStart { sample } => Some(*sample as usize),
        _ => None,
    })
}

/// Sample of the first caution and stop latch in the decoded frames.
fn latches(r: &replay::Replay) -> [Option<u64>; 2] {
    let mut out = [None; 2];
    for m in replay::messages(r) {
        if let Message::Alarm { level, sample, .. } = m {
            let i = match level {
                AlarmLevel::Caution => 0,
                AlarmLevel::Stop => 1,
                AlarmLevel::Normal => continue,
            };
            out[i].get_or_insert(sample);
        }
    }
    out
}

/// `--clip` and `--counts-scale`: a low clip level raises clipping, a coarse LSB a stuck
/// signal in the quiet tail; both come out as fault frames and the output is never "safe".
#[test]
fn sensor_range_and_resolution_faults_show_in_the_replay() {
    let Some(recs) = all_records() else { return };
    let (t, _) = table();
    let r = recs
        .iter()
        .find(|r| r.name.contains("RSN1111_KOBE_NIS000"))
        .expect("Kobe NIS000 in the FEMA folder");
    let rec = Record::new(r.name.clone(), r.dt, r.acc.clone());
    let f = inside(&t, &[2.9])[0];
    // clip at 1 m/s²: the Kobe record (PGA 5 m/s²) clips
    let mut cfg = ReplayConfig::defaults(Mode::Ground, f, 0.05);
    cfg.sensor = replay::Sensor::new(1e-4, 1.0).unwrap();
    let rep = replay::replay_record(&rec, &cfg, &t).unwrap();
    let raised: Vec<Faults> = replay::messages(&rep)
        .iter()
        .filter_map(|m| match m {
            Message::Fault { raised, .. } => Some(*raised),
            _ => None,
        })
        .collect();
    assert!(
        raised.iter().any(|f| f.contains(Faults::CLIPPING)),
        "{raised:?}"
    );
    let first_clip = rep
        .faults
        .iter()
        .position(|f| f.contains(Faults::CLIPPING))
        .unwrap();
    assert!(rep.counts[first_clip].unsigned_abs() >= cfg.sensor.full_scale_counts as u32);
    let fs = cfg.sensor.full_scale_counts.unsigned_abs();
    for (i, (&c, f)) in rep.counts.iter().zip(&rep.faults).enumerate() {
        if c.unsigned_abs() >= fs {
            assert!(
                f.contains(Faults::CLIPPING),
                "sample {i} at full scale without the flag"
            );
        }
    }
    // a coarse sensor (0.05 m/s² per count): the quiet tail (±1 count) is fine, but a 3 s flat
    // stretch is appended to emulate a dead sensor, and it must be flagged stuck
    let mut cfg = ReplayConfig::defaults(Mode::Deck, f, 0.05);
    cfg.sensor = replay::Sensor::new(0.05, 39.2266).unwrap();
    let mut acc = rec.acc.clone();
    acc.extend(std::iter::repeat_n(0.3, (3.0 / rec.dt) as usize));
    let rep = replay::replay_record(&Record::new("kobe+flat", rec.dt, acc), &cfg, &t).unwrap();
    let stuck = replay::messages(&rep)
        .iter()
        .any(|m| matches!(m, Message::Fault { raised, .. } if raised.contains(Faults::STUCK)));
    assert!(stuck, "a 3 s flat signal is a stuck fault (stuck time 2 s)");
    let text = replay::timeline_text(&rep);
    assert!(text.contains("fault") && text.contains("stuck"), "{text}");
}

/// The reported case: Kobe NIS000 scaled to PGA 10 m/s², 2.9 Hz bridge, deck mode, sensor
/// 1e-3 m/s² per count, 30 s quiet tail (`generator device replay RSN1111_KOBE_NIS000.AT2 --pga 10
/// --bridge-freq 2.9 [--clip 5] --counts-scale 0.001 --tail 30`). With the 4 g sensor range it
/// reaches STOP; with a 5 m/s² range it clips and its measured SI stays low, and it must never
/// end "normal, no faults": the level rises at the clip, the end messages carry the clipping
/// fault, and the unit is not safe from the first clip until one fault hold after the end.
#[test]
fn clipped_kobe_at_10_mps2_never_ends_safe() {
    let Some(recs) = all_records() else { return };
    let (t, _) = table();
    let Some(r) = recs.iter().find(|r| r.name.contains("RSN1111_KOBE_NIS000")) else {
        panic!("RSN1111_KOBE_NIS000 not among the shared records");
    };
    let rec = Record::new(r.name.clone(), r.dt, r.acc.clone()).scaled_to_pga(10.0);
    let run = |clip: f64| {
        let mut cfg = ReplayConfig::defaults(Mode::Deck, 2.9, 0.05);
        cfg.sensor = replay::Sensor::new(1e-3, clip).unwrap();
        cfg.tail_s = 30.0;
        let rep = replay::replay_record(&rec, &cfg, &t).unwrap();
        let msgs = replay::messages(&rep);
        (cfg, rep, msgs)
    };
    let (_, _, unclipped) = run(39.2266);
    assert!(
        unclipped.iter().any(|m| matches!(
            m,
            Message::Alarm {
                level: AlarmLevel::Stop,
                ..
            }
        )),
        "the unclipped motion reaches STOP"
    );
    let (cfg, rep, msgs) = run(5.0);
    assert_eq!(rep.dropped, 0);
    let first_clip = rep
        .faults
        .iter()
        .position(|f| f.contains(Faults::CLIPPING))
        .expect("a 5 m/s² range clips a 10 m/s² motion");
    let (end, max_level, faults) = msgs
        .iter()
        .find_map(|m| match *m {
            Message::EventEnd {
                sample,
                max_level,
                faults,
                ..
            } => Some((sample as usize, max_level, faults)),
            _ => None,
        })
        .expect("the event ends in the tail");
    assert!(faults.contains(Faults::CLIPPING), "{faults:?}");
    assert!(max_level >= AlarmLevel::Caution, "{max_level:?}");
    for m in &msgs {
        if let Message::Status(s) = m {
            assert!(s.faults.contains(Faults::CLIPPING) && s.level >= AlarmLevel::Caution);
        }
    }
    let safe = |i: usize| rep.level[i] == AlarmLevel::Normal && rep.faults[i].is_empty();
    let hold = (cfg.detector.fault_hold_s * cfg.rate_hz) as usize;
    let last = rep.level.len() - 1;
    for i in first_clip..=(end + hold - 1).min(last) {
        assert!(
            !safe(i),
            "safe at sample {i} (clip {first_clip}, end {end})"
        );
    }
    // released only with a message, at least one hold after the end
    if let Some(i) = (first_clip..=last).find(|&i| safe(i)) {
        assert!(i >= end + hold - 1);
        assert!(msgs
            .iter()
            .any(|m| matches!(m, Message::FaultCleared { sample, .. } if *sample as usize == i)));
    }
}
