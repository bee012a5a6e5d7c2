//! One station: its channels' records aligned sample by sample, one evaluator per configured
//! bridge, every message turned into a JSON line.
//!
//! Each channel keeps the samples received and not yet evaluated as runs of consecutive
//! samples, indexed from the first record's start time at the configured rate. The station
//! evaluates index `next` once every channel holds it; a channel whose next run starts later
//! leaves a gap, reported to every evaluator as [`Evaluator::report_gap`] (raising
//! `Faults::GAP`); a channel that sends nothing while another is more than the allowed skew
//! ahead is declared missing up to that point (a dead channel is a gap, never a wait without
//! end). Samples at an index already received or already evaluated (an overlap, or a record
//! the server sends again after a reconnect) are dropped and counted.

use std::collections::VecDeque;

use firmware_core::{Azimuth, Evaluator, Message, Table, DEFAULT_PERIODS};
use serde_json::{json, Value};

use crate::products::decode::{self, JsonLines};
use crate::products::replay::{self, ReplayConfig, ReplayError};
use crate::records::mseed::CountsRecord;

use super::{BridgeRef, StreamSpec};

/// A message ready to publish.
#[derive(Debug, Clone, PartialEq)]
pub struct Outgoing {
    /// `NET.STA`.
    pub station: String,
    /// Bridge identifier.
    pub bridge: String,
    /// The message.
    pub message: Message,
    /// UTC of the message's sample, µs since the epoch (after the time base).
    pub utc_us: Option<i128>,
    /// The JSON line: `{"bridge", "message", "station"}`, `message` as `generator device decode`
    /// and `generator device replay --json` print it.
    pub line: String,
}

/// What a record did to the station.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Accepted {
    /// Samples taken.
    pub samples: usize,
    /// Samples dropped because their index was already received or evaluated.
    pub overlap: usize,
}

/// Why a record was refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Refused {
    /// The record's channel is not one of the station's.
    #[error("{id} is not a configured stream of station {station}")]
    UnknownStream {
        /// The record's identifier.
        id: String,
        /// The station.
        station: String,
    },
    /// Another sample rate than the configured one.
    #[error("{id}: {rate_hz} Hz, the station is configured at --rate {expected_hz} Hz")]
    Rate {
        /// The record's identifier.
        id: String,
        /// Its rate.
        rate_hz: f64,
        /// The configured rate.
        expected_hz: f64,
    },
}

/// Counters of one station.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct StationStats {
    /// Records taken.
    pub records: u64,
    /// Records refused.
    pub refused: u64,
    /// Samples evaluated (index steps with every channel present).
    pub samples: u64,
    /// Samples reported as a gap.
    pub gap_samples: u64,
    /// Samples dropped as overlaps or repeats.
    pub overlap_samples: u64,
}

/// What a channel holds at an index.
enum At {
    Sample(i32),
    /// Nothing until this index (later data arrived).
    MissingUntil(i64),
    /// Nothing received at or after the index yet.
    Unknown,
}

/// One channel's received samples not yet evaluated.
#[derive(Debug, Default)]
struct Lane {
    /// Runs of consecutive samples: (index of the first, samples), in index order.
    runs: VecDeque<(i64, VecDeque<i32>)>,
    /// Index after the last sample received or evaluated.
    end: Option<i64>,
}

impl Lane {
    /// Appends a record starting at index `k`; returns the samples dropped as already held.
    fn add(&mut self, k: i64, v: &[i32]) -> usize {
        let skip = match self.end {
            Some(e) if k < e => ((e - k) as usize).min(v.len()),
            _ => 0,
        };
        let (k, v) = (k + skip as i64, &v[skip..]);
        if v.is_empty() {
            return skip;
        }
        match self.runs.back_mut() {
            Some((s, run)) if *s + run.len() as i64 == k => run.extend(v),
            _ => self.runs.push_back((k, v.iter().copied().collect())),
        }
        self.end = Some(k + v.len() as i64);
        skip
    }

    fn first(&self) -> Option<i64> {
        self.runs.front().map(|(s, _)| *s)
    }

    fn at(&self, k: i64) -> At {
        match self.runs.front() {
            None => At::Unknown,
            Some((s, run)) if *s <= k => match run.get((k - s) as usize) {
                Some(&c) => At::Sample(c),
                // runs are discarded below `k` before every look: not reached
                None => At::Unknown,
            },
            Some((s, _)) => At::MissingUntil(*s),
        }
    }

    /// Forgets everything below index `k`.
    fn discard_below(&mut self, k: i64) {
        while let Some((s, run)) = self.runs.front_mut() {
            let len = run.len() as i64;
            if *s + len <= k {
                self.runs.pop_front();
            } else {
                if *s < k {
                    run.drain(..(k - *s) as usize);
                    *s = k;
                }
                break;
            }
        }
        self.end = Some(self.end.map_or(k, |e| e.max(k)));
    }
}

/// One evaluator of the station.
struct BridgeRun {
    id: String,
    ev: Box<Evaluator<DEFAULT_PERIODS, 1>>,
    json: JsonLines,
}

/// A station and its evaluators.
pub struct Station {
    spec: StreamSpec,
    rate_hz: f64,
    /// Second component's sign: +1, or -1 for a pair given as axis 1 - 90°.
    sign2: i32,
    lanes: Vec<Lane>,
    bridges: Vec<BridgeRun>,
    /// UTC of index 0 (the first record's start), ns.
    anchor_ns: Option<i128>,
    /// Next index to evaluate (set once every channel has sent a record).
    next: Option<i64>,
    max_skew: i64,
    stats: StationStats,
}

impl Station {
    /// The station `spec` with one evaluator per bridge, each built by
    /// [`replay::device_evaluator`] from `cfgs` (one configuration per bridge, at the
    /// station's rate) and `table`. With two channels the bridge's azimuth is taken relative
    /// to the first channel's axis, the pair made right-handed as `generator device replay` does.
    pub fn new(
        spec: StreamSpec,
        bridges: &[(BridgeRef, ReplayConfig)],
        table: &Table,
        max_skew_s: f64,
    ) -> Result<Station, ReplayError> {
        let mut sign2 = 1;
        let mut runs = Vec::with_capacity(bridges.len());
        for (b, cfg) in bridges {
            let az = match spec.axes {
                None => None,
                Some((az1, az2)) => {
                    let diff = (az2 - az1).rem_euclid(360.0);
                    sign2 = if (diff - 90.0).abs() < 1e-6 {
                        1
                    } else if (diff - 270.0).abs() < 1e-6 {
                        -1
                    } else {
                        return Err(ReplayError::NotPerpendicular { az1, az2 });
                    };
                    Some(match b.azimuth {
                        Some(t) => Azimuth::Degrees(t - az1),
                        None if cfg.mode == firmware_core::Mode::Deck => {
                            return Err(ReplayError::DeckNeedsAzimuth)
                        }
                        None => Azimuth::Unknown,
                    })
                }
            };
            runs.push(BridgeRun {
                id: b.id.clone(),
                ev: Box::new(replay::device_evaluator(cfg, table, az)?),
                json: JsonLines::new(Some(cfg.rate_hz)),
            });
        }
        let rate_hz = bridges.first().map_or(100.0, |(_, c)| c.rate_hz);
        Ok(Station {
            lanes: spec.channels.iter().map(|_| Lane::default()).collect(),
            spec,
            rate_hz,
            sign2,
            bridges: runs,
            anchor_ns: None,
            next: None,
            max_skew: (max_skew_s * rate_hz).round().max(1.0) as i64,
            stats: StationStats::default(),
        })
    }

    /// `NET.STA`.
    pub fn key(&self) -> String {
        self.spec.key()
    }

    /// The stream specification.
    pub fn spec(&self) -> &StreamSpec {
        &self.spec
    }

    /// Counters so far.
    pub fn stats(&self) -> StationStats {
        self.stats
    }

    /// Messages the evaluators' queues dropped (a full queue; counted by firmware_core and
    /// carried in the heartbeats).
    pub fn dropped_messages(&self) -> u64 {
        self.bridges
            .iter()
            .map(|b| u64::from(b.ev.dropped_messages()))
            .sum()
    }

    /// Takes a record of one of the station's channels and evaluates every index now
    /// complete, appending the messages to `out`.
    pub fn accept(
        &mut self,
        rec: &CountsRecord,
        out: &mut Vec<Outgoing>,
    ) -> Result<Accepted, Refused> {
        let Some(lane) = self.spec.channel_index(&rec.id) else {
            self.stats.refused += 1;
            return Err(Refused::UnknownStream {
                id: rec.id.clone(),
                station: self.key(),
            });
        };
        if ((rec.rate_hz - self.rate_hz) / self.rate_hz).abs() > 1e-6 {
            self.stats.refused += 1;
            return Err(Refused::Rate {
                id: rec.id.clone(),
                rate_hz: rec.rate_hz,
                expected_hz: self.rate_hz,
            });
        }
        let anchor = *self.anchor_ns.get_or_insert(rec.start_ns);
        let k = ((rec.start_ns - anchor) as f64 * self.rate_hz / 1e9).round() as i64;
        let overlap = self.lanes[lane].add(k, &rec.counts);
        self.stats.records += 1;
        self.stats.overlap_samples += overlap as u64;
        self.evaluate(out);
        Ok(Accepted {
            samples: rec.counts.len() - overlap,
            overlap,
        })
    }

    fn start(&mut self, out: &mut Vec<Outgoing>) -> Option<i64> {
        if let Some(n) = self.next {
            return Some(n);
        }
        let firsts: Vec<i64> = self.lanes.iter().filter_map(Lane::first).collect();
        let next = *firsts.iter().max()?;
        if firsts.len() < self.lanes.len() {
            // a channel silent from the start: begin without it once another is the skew ahead
            let lead = self.lanes.iter().filter_map(|l| l.end).max()?;
            if lead - firsts.iter().min()? <= self.max_skew {
                return None;
            }
        }
        for l in &mut self.lanes {
            l.discard_below(next);
        }
        let anchor = self.anchor_ns.unwrap_or_default();
        let utc_ns = anchor + (next as f64 * 1e9 / self.rate_hz).round() as i128;
        let utc_us = u64::try_from(utc_ns.div_euclid(1000)).unwrap_or(0);
        for b in 0..self.bridges.len() {
            self.bridges[b].ev.set_time_base(utc_us);
            self.drain(b, out);
        }
        self.next = Some(next);
        Some(next)
    }

    fn evaluate(&mut self, out: &mut Vec<Outgoing>) {
        let Some(mut next) = self.start(out) else {
            return;
        };
        loop {
            let mut sample = [0i32; 2];
            let mut missing_until: Option<i64> = None;
            let mut unknown = false;
            for (i, l) in self.lanes.iter().enumerate() {
                match l.at(next) {
                    At::Sample(c) => sample[i] = c,
                    At::MissingUntil(u) => {
                        missing_until = Some(missing_until.map_or(u, |m: i64| m.min(u)))
                    }
                    At::Unknown => unknown = true,
                }
            }
            if unknown {
                // a silent channel: missing once another is more than the skew ahead
                let lead = self
                    .lanes
                    .iter()
                    .filter_map(|l| l.end)
                    .max()
                    .unwrap_or(next);
                if lead - next <= self.max_skew {
                    break;
                }
                let u = lead - self.max_skew;
                missing_until = Some(missing_until.map_or(u, |m| m.min(u)));
            }
            match missing_until {
                None => {
                    for b in 0..self.bridges.len() {
                        let ev = &mut self.bridges[b].ev;
                        if self.lanes.len() == 2 {
                            ev.push2(sample[0], sample[1].saturating_mul(self.sign2));
                        } else {
                            ev.push(sample[0]);
                        }
                        self.drain(b, out);
                    }
                    self.stats.samples += 1;
                    next += 1;
                }
                Some(u) => {
                    let missing = u32::try_from(u - next).unwrap_or(u32::MAX);
                    for b in 0..self.bridges.len() {
                        self.bridges[b].ev.report_gap(missing);
                        self.drain(b, out);
                    }
                    self.stats.gap_samples += u64::from(missing);
                    next += i64::from(missing);
                }
            }
            for l in &mut self.lanes {
                l.discard_below(next);
            }
        }
        self.next = Some(next);
    }

    fn drain(&mut self, b: usize, out: &mut Vec<Outgoing>) {
        let station = self.spec.key();
        let run = &mut self.bridges[b];
        while let Some(m) = run.ev.next_message() {
            let v = run.json.line(&m);
            let utc_us = run
                .json
                .time_base()
                .map(|tb| tb.utc_us_of(decode::message_sample(&m)));
            let line = json!({"station": station, "bridge": run.id, "message": v});
            out.push(Outgoing {
                station: station.clone(),
                bridge: run.id.clone(),
                message: m,
                utc_us,
                line: Value::to_string(&line),
            });
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::records::Record;
    use firmware_core::{Faults, Mode};

    const RATE: f64 = 100.0;

    fn table() -> Table {
        replay::load_table(None).unwrap().0
    }

    fn cfg() -> ReplayConfig {
        ReplayConfig::defaults(Mode::Ground, 2.0, 0.05)
    }

    fn spec(channels: &[&str]) -> StreamSpec {
        StreamSpec {
            network: "XX".into(),
            station: "BR01".into(),
            location: "00".into(),
            channels: channels.iter().map(|c| c.to_string()).collect(),
            axes: (channels.len() == 2).then_some((0.0, 90.0)),
        }
    }

    fn bridge(azimuth: Option<f64>) -> BridgeRef {
        BridgeRef {
            id: "b1".into(),
            freq_hz: 2.0,
            azimuth,
            azimuth_given: azimuth.is_some(),
        }
    }

    /// Record of channel `cha` starting at sample `k` (10 ms each after 2027-01-15T08:00Z).
    fn rec(cha: &str, k: i64, counts: Vec<i32>) -> CountsRecord {
        CountsRecord {
            id: format!("XX.BR01.00.{cha}"),
            start_ns: 1_800_000_000_000_000_000 + i128::from(k) * 10_000_000,
            rate_hz: RATE,
            counts,
        }
    }

    fn noise(k: i64, n: usize) -> Vec<i32> {
        (0..n).map(|i| replay::tail_noise(k as usize + i)).collect()
    }

    #[test]
    fn a_record_lost_is_a_gap_fault_at_its_first_sample() {
        let t = table();
        let mut s = Station::new(spec(&["HNE"]), &[(bridge(None), cfg())], &t, 10.0).unwrap();
        let mut out = Vec::new();
        s.accept(&rec("HNE", 0, noise(0, 100)), &mut out).unwrap();
        assert!(out
            .iter()
            .all(|o| !matches!(o.message, Message::Fault { .. })));
        // samples 100..199 never arrive
        s.accept(&rec("HNE", 200, noise(200, 100)), &mut out)
            .unwrap();
        let faults: Vec<&Message> = out
            .iter()
            .map(|o| &o.message)
            .filter(|m| matches!(m, Message::Fault { .. }))
            .collect();
        assert_eq!(faults.len(), 1, "{faults:?}");
        let Message::Fault { sample, raised, .. } = *faults[0] else {
            unreachable!()
        };
        assert_eq!(sample, 100, "the gap's first sample");
        assert!(raised.contains(Faults::GAP), "{raised:?}");
        let st = s.stats();
        assert_eq!(
            (st.samples, st.gap_samples, st.overlap_samples),
            (200, 100, 0)
        );
    }

    #[test]
    fn a_record_sent_again_is_dropped_by_index_and_changes_no_message() {
        let t = table();
        let b = [(bridge(None), cfg())];
        let mut once = Station::new(spec(&["HNE"]), &b, &t, 10.0).unwrap();
        let mut twice = Station::new(spec(&["HNE"]), &b, &t, 10.0).unwrap();
        let (mut o1, mut o2) = (Vec::new(), Vec::new());
        for k in 0..5 {
            once.accept(&rec("HNE", k * 100, noise(k * 100, 100)), &mut o1)
                .unwrap();
            twice
                .accept(&rec("HNE", k * 100, noise(k * 100, 100)), &mut o2)
                .unwrap();
            // the server's resend after a reconnect, and an overlap of half a record
            let a = twice
                .accept(&rec("HNE", k * 100, noise(k * 100, 100)), &mut o2)
                .unwrap();
            assert_eq!((a.samples, a.overlap), (0, 100));
        }
        let a = twice
            .accept(&rec("HNE", 450, noise(450, 100)), &mut o2)
            .unwrap();
        assert_eq!((a.samples, a.overlap), (50, 50));
        once.accept(&rec("HNE", 500, noise(500, 50)), &mut o1)
            .unwrap();
        assert_eq!(o1, o2);
        assert_eq!(twice.stats().overlap_samples, 550);
        assert_eq!(twice.stats().samples, 550);
    }

    #[test]
    fn two_channels_wait_for_each_other_and_a_silent_one_becomes_a_gap() {
        let t = table();
        let b = [(bridge(Some(30.0)), cfg())];
        // one second of skew
        let mut s = Station::new(spec(&["HN1", "HN2"]), &b, &t, 1.0).unwrap();
        let mut out = Vec::new();
        s.accept(&rec("HN1", 0, noise(0, 100)), &mut out).unwrap();
        assert_eq!(s.stats().samples, 0, "waits for the other channel");
        assert!(out.is_empty(), "no time base before both channels: {out:?}");
        s.accept(&rec("HN2", 0, noise(7, 100)), &mut out).unwrap();
        assert_eq!(s.stats().samples, 100);
        // HN2 falls silent; HN1 runs 2 s ahead: beyond the 1 s skew, 100..199 become a gap
        s.accept(&rec("HN1", 100, noise(100, 100)), &mut out)
            .unwrap();
        assert_eq!(s.stats().gap_samples, 0, "within the skew");
        s.accept(&rec("HN1", 200, noise(200, 100)), &mut out)
            .unwrap();
        assert_eq!(s.stats().gap_samples, 100);
        assert!(out.iter().any(|o| matches!(
            o.message,
            Message::Fault { sample: 100, raised, .. } if raised.contains(Faults::GAP)
        )));
        // HN2's late record for 100..199 comes after the gap was declared: dropped
        let a = s
            .accept(&rec("HN2", 100, noise(107, 100)), &mut out)
            .unwrap();
        assert_eq!(a.overlap, 100);
        // HN2 back: 200..299 evaluated with HN1's
        s.accept(&rec("HN2", 200, noise(207, 100)), &mut out)
            .unwrap();
        assert_eq!(s.stats().samples, 200);
    }

    #[test]
    fn records_of_another_channel_or_rate_are_refused() {
        let t = table();
        let mut s = Station::new(spec(&["HNE"]), &[(bridge(None), cfg())], &t, 10.0).unwrap();
        let mut out = Vec::new();
        assert!(matches!(
            s.accept(&rec("HNN", 0, noise(0, 10)), &mut out),
            Err(Refused::UnknownStream { .. })
        ));
        let mut r = rec("HNE", 0, noise(0, 10));
        r.rate_hz = 200.0;
        assert!(matches!(s.accept(&r, &mut out), Err(Refused::Rate { .. })));
        assert_eq!(s.stats().refused, 2);
        assert!(out.is_empty());
    }

    /// The station fed the counts of `replay_pair` in uneven, interleaved records gives the
    /// replay's messages, one for one, and the same JSON objects.
    #[test]
    fn the_pair_in_records_gives_the_messages_of_replay() {
        let t = table();
        let dt = 0.01;
        let burst = |phase: f64| -> Vec<f64> {
            (0..3000)
                .map(|i| {
                    let x = i as f64 * dt;
                    let env = if (2.0..12.0).contains(&x) { 4.0 } else { 0.0 };
                    env * (2.0 * std::f64::consts::PI * 1.7 * x + phase).sin()
                })
                .collect()
        };
        let r1 = Record::new("S_HN1", dt, burst(0.0));
        let r2 = Record::new("S_HN2", dt, burst(1.0));
        let mut c = cfg();
        c.heartbeat_samples = 100;
        c.start_utc_us = Some(1_800_000_000_000_000);
        let axes = replay::PairAxes {
            az1: 0.0,
            az2: 90.0,
            bridge: Some(30.0),
        };
        let r = replay::replay_pair(&r1, &r2, axes, &c, &t).unwrap();
        let want = replay::messages(&r);
        assert!(
            want.iter().any(|m| matches!(m, Message::Alarm { .. })),
            "the burst raises an alarm: {want:?}"
        );
        let mut s =
            Station::new(spec(&["HN1", "HN2"]), &[(bridge(Some(30.0)), c)], &t, 10.0).unwrap();
        let mut out = Vec::new();
        let n = r.counts.len();
        let (mut i1, mut i2) = (0usize, 0usize);
        let mut step = 0usize;
        while i1 < n || i2 < n {
            step += 1;
            let len = 37 + (step * 53) % 211;
            // the channel behind sends next (within the skew), in records of uneven length
            if i1 < n && (i1 <= i2 || i2 >= n) {
                let e = (i1 + len).min(n);
                s.accept(&rec("HN1", i1 as i64, r.counts[i1..e].to_vec()), &mut out)
                    .unwrap();
                i1 = e;
            } else {
                let e = (i2 + len).min(n);
                s.accept(&rec("HN2", i2 as i64, r.counts2[i2..e].to_vec()), &mut out)
                    .unwrap();
                i2 = e;
            }
        }
        let got: Vec<Message> = out.iter().map(|o| o.message).collect();
        assert_eq!(got, want);
        let lines: Vec<String> = out
            .iter()
            .map(|o| serde_json::from_str::<Value>(&o.line).unwrap()["message"].to_string())
            .collect();
        let (json, _) = decode::stream_json(&r.decoded, Some(c.rate_hz));
        let json: Vec<String> = json.iter().map(Value::to_string).collect();
        assert_eq!(lines, json);
    }
}
