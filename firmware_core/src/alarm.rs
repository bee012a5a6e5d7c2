//! Alarm levels, latched crossings, event start/end and sensor faults.
//!
//! # Events
//!
//! A sample is *active* when `|raw - offset| >= trigger` (counts; `offset` the running mean
//! below). An event starts at the first active sample and ends after `quiet` consecutive
//! inactive samples; at the end the evaluator reports and resets its maxima and latches.
//!
//! # Faults (never a silent "safe")
//!
//! Each check has a *condition* evaluated per sample; the fault flag is raised at the first
//! sample of the condition and then *latched*: every flag stays set until all of
//!
//! * no fault condition has been seen for `fault_hold` consecutive samples,
//! * no event is running, and the hold counts only samples after the end of any event during
//!   which a flag was set (the end of an event restarts it),
//! * the end message of that event has left the evaluator's queue (taken or counted as
//!   dropped), so the receiver has been sent the status and end messages carrying the flag,
//!
//! and then all flags are released together (the evaluator queues a
//! [`crate::Message::FaultCleared`]). The checks:
//!
//! * [`Faults::STUCK`]: the raw value has not changed for `stuck` samples (a live sensor always
//!   shows noise). `stuck_s` must be > 0.
//! * [`Faults::FROZEN`]: the raw values repeat exactly with a period of 2..=8 samples for
//!   `stuck` samples (a frozen ADC toggling between two codes, a DMA buffer replayed in a
//!   loop). Noise never repeats exactly for seconds; a variance or code-coverage test would
//!   need the sensor's noise floor and would flag a healthy sensor whose noise is below a few
//!   LSB, so the test is exact repetition. Loops longer than 8 samples, or a fault that
//!   outputs noise-like values, are not detected.
//! * [`Faults::CLIPPING`]: `|raw| >= saturation` (the sensor's saturation level, which may be
//!   below the ADC's full scale); the SI is then a lower bound, and during an event the
//!   evaluator raises the level (see [`crate::evaluator`]).
//! * [`Faults::GAP`]: the caller reported missing samples.
//! * [`Faults::OFFSET`]: `|offset| > offset limit`, with `offset` the running mean
//!   `m += (raw·2^8 - m) >> k` (Q8 counts in `i64`, time constant `2^k` samples ≈ `offset_tau_s`).
//!   An offset of `Δ` (present at start or appearing later) is flagged after
//!   `τ ln(Δ / (Δ - limit))`, a few per cent more from the truncated Q8 increments: 45 s for
//!   0.3 m/s² against a 0.2 m/s² limit with τ = 30 s (rounded to 2^12 samples = 41 s at
//!   100 Hz). It is not made faster: a mean started fast (cumulative over the first samples,
//!   then growing to τ) flags a start-up offset within a second, but it also read a false
//!   offset 5 s into Kobe NIS000 scaled to 10 m/s² (the long-period deck motion pulls a short
//!   mean past 0.2 m/s²), and an offset cannot be told from long-period motion in less than a
//!   few of its periods. Meanwhile an offset at start opens an event (the mean starts at 0),
//!   so the unit tracks SI rather than idling. A shorter `offset_tau_s` is the setting that
//!   trades false offsets in long-period motion for a faster flag.
//! * [`Faults::AXES`]: the caller pushed one component into an evaluator configured for two,
//!   or two into one configured for one ([`crate::Evaluator::push2`]): the evaluation does
//!   not see the signal it was configured for.
//! * [`Faults::RATE`]: the caller's clock says the samples arrive at a rate other than the
//!   configured one ([`crate::Evaluator::report_clock`]). Without a clock the stream of counts
//!   carries no time, and a rate mismatch cannot be detected: a 100 Hz stream into an
//!   evaluator configured for 200 Hz reads every period twice as long and the SI about 60 %
//!   low.
//!
//! The offset is monitored, not subtracted from the signal the oscillators see: a constant
//! acceleration `a0` adds about `a0 ∫ T/(2π) dT ≈ 0.5 s² · a0` to SI (5 mm for 0.01 m/s²),
//! which is why a large offset is a fault rather than something corrected silently.

use serde::{Deserialize, Serialize};

use crate::error::Error;

/// Alarm level of a channel, ordered.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Default, Serialize, Deserialize)]
pub enum AlarmLevel {
    /// No level crossed in this event.
    #[default]
    Normal,
    /// p_f reached the caution level.
    Caution,
    /// p_f reached the stop level.
    Stop,
}

/// What a receiver may conclude from the unit: only [`UnitState::Normal`] is safe.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum UnitState {
    /// No level latched, no fault: safe.
    Normal,
    /// The caution level is latched (no fault).
    Caution,
    /// The stop level is latched (no fault).
    Stop,
    /// A fault is set: the evaluation is unknown, at least as severe as the level reported
    /// with it, possibly worse. Never safe.
    Fault,
}

/// Sensor fault flags (bit set, u8).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct Faults(pub u8);

impl Faults {
    /// No fault.
    pub const NONE: Self = Self(0);
    /// Signal stuck at one value.
    pub const STUCK: Self = Self(1);
    /// Signal at full scale.
    pub const CLIPPING: Self = Self(2);
    /// Samples missing (reported by the caller).
    pub const GAP: Self = Self(4);
    /// Large offset of the running mean.
    pub const OFFSET: Self = Self(8);
    /// Signal repeating exactly with a short period (frozen or looping ADC).
    pub const FROZEN: Self = Self(16);
    /// Sample rate measured by the caller's clock differs from the configured one.
    pub const RATE: Self = Self(32);
    /// The samples given do not match the configured components (one component pushed into
    /// a two-component evaluator, or two into a one-component one).
    pub const AXES: Self = Self(64);

    /// Whether no flag is set.
    pub const fn is_empty(self) -> bool {
        self.0 == 0
    }

    /// Whether all flags of `other` are set.
    pub const fn contains(self, other: Self) -> bool {
        self.0 & other.0 == other.0
    }

    /// Union.
    pub const fn with(self, other: Self) -> Self {
        Self(self.0 | other.0)
    }

    /// Difference.
    pub const fn without(self, other: Self) -> Self {
        Self(self.0 & !other.0)
    }
}

/// A latched level crossing: sample index, SI (m) and p_f at that sample.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Crossing {
    /// Index of the sample at which SI reached the level's threshold (0-based, gaps counted).
    pub sample: u64,
    /// SI at that sample, m.
    pub si_m: f32,
    /// p_f at that sample.
    pub p_f: f32,
}

/// Alarm probability levels: `0 < caution <= stop < 1`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Levels {
    /// Caution level on p_f (default 0.1).
    pub caution_pf: f64,
    /// Stop level on p_f (default 0.5).
    pub stop_pf: f64,
}

impl Default for Levels {
    /// Caution at p_f = 0.1, stop at 0.5.
    fn default() -> Self {
        Levels {
            caution_pf: 0.1,
            stop_pf: 0.5,
        }
    }
}

impl Levels {
    /// Checks `0 < caution <= stop < 1`.
    pub fn validate(&self) -> Result<(), Error> {
        let ok = self.caution_pf > 0.0 && self.caution_pf <= self.stop_pf && self.stop_pf < 1.0;
        if ok {
            Ok(())
        } else {
            Err(Error::AlarmLevelOutOfRange)
        }
    }
}

/// Event and fault detector settings in physical units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DetectorConfig {
    /// Event trigger on |acceleration - offset|, m/s² (default 0.05).
    pub trigger_mps2: f64,
    /// Quiet time that ends an event, s (default 10).
    pub quiet_s: f64,
    /// Unchanged-value (and exact-repetition) time that flags a stuck or frozen sensor, s
    /// (> 0, at least 16 samples; default 2).
    pub stuck_s: f64,
    /// Largest tolerated running-mean offset, m/s² (default 0.2).
    pub offset_limit_mps2: f64,
    /// Time constant of the running mean, s (default 30; rounded to a power of two of
    /// samples).
    pub offset_tau_s: f64,
    /// Time without any fault condition (and after the end of a faulted event) before latched
    /// faults are released, s (> 0; default 10, the quiet time).
    pub fault_hold_s: f64,
}

impl Default for DetectorConfig {
    /// Trigger 0.05 m/s², quiet 10 s, stuck 2 s, offset limit 0.2 m/s² over a 30 s running
    /// mean, fault hold 10 s.
    fn default() -> Self {
        DetectorConfig {
            trigger_mps2: 0.05,
            quiet_s: 10.0,
            stuck_s: 2.0,
            offset_limit_mps2: 0.2,
            offset_tau_s: 30.0,
            fault_hold_s: 10.0,
        }
    }
}

/// What one sample did to the event state.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Transition {
    /// Nothing changed.
    None,
    /// This sample started an event.
    Started,
    /// This sample ended the event.
    Ended,
}

/// Result of [`Detector::push`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct DetectorStep {
    /// Event transition at this sample.
    pub transition: Transition,
    /// Fault flags newly raised at this sample.
    pub raised: Faults,
    /// Fault flags released at this sample (all that were set).
    pub cleared: Faults,
    /// Whether this sample is at or beyond the saturation level.
    pub clipped: bool,
}

const OFFSET_FRAC: u32 = 8;
/// Longest repetition period the frozen-ADC check looks for, samples.
pub const LOOP_PERIODS: usize = 8;
/// Shortest stuck/frozen window, samples (twice the longest loop period).
pub const MIN_STUCK_SAMPLES: u32 = 2 * LOOP_PERIODS as u32;

fn samples(seconds: f64, rate_hz: f64) -> Result<u32, Error> {
    let n = libm::round(seconds * rate_hz);
    if n.is_finite() && (0.0..=f64::from(u32::MAX)).contains(&n) {
        Ok(n as u32)
    } else {
        Err(Error::DetectorSettingOutOfRange)
    }
}

/// round(log2 n) for n >= 1: the smallest k with 2^k >= n/√2, at most 24 (no libm log2 in
/// the image).
fn log2_round(n: f64) -> u32 {
    let mut k = 0u32;
    while k < 24 && f64::from(1u32 << k) < n * core::f64::consts::FRAC_1_SQRT_2 {
        k = k.saturating_add(1);
    }
    k
}

/// The per-component part of the detector: repetition history and running mean.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct Component {
    hist: [i32; LOOP_PERIODS],
    pos: usize,
    runs: [u32; LOOP_PERIODS],
    mean_q8: i64,
}

/// The per-component thresholds, in counts and samples.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct Limits {
    saturation: u32,
    trigger: i64,
    stuck: u32,
    offset_limit_q8: i64,
    offset_shift: u32,
}

/// One component's fault conditions and activity at a sample.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct Checked {
    cond: Faults,
    clipped: bool,
    active: bool,
}

impl Component {
    const NEW: Self = Self {
        hist: [0; LOOP_PERIODS],
        pos: 0,
        runs: [0; LOOP_PERIODS],
        mean_q8: 0,
    };

    /// Stuck, frozen, clipping and offset conditions of `raw`, and whether it is active
    /// (`|raw - offset| >= trigger`), with the thresholds `d`.
    #[inline(always)]
    fn check(&mut self, raw: i32, d: &Limits) -> Checked {
        let mut cond = Faults::NONE;
        // repetition with period p = 1..=8: x[i] == x[i - p]
        let pos = self.pos;
        let mut stuck = false;
        let mut frozen = false;
        for (k, run) in self.runs.iter_mut().enumerate() {
            let back = pos.wrapping_sub(k).wrapping_sub(1) & (LOOP_PERIODS - 1);
            let same = self.hist.get(back).is_some_and(|&h| h == raw);
            *run = if same { run.saturating_add(1) } else { 0 };
            if *run >= d.stuck {
                if k == 0 {
                    stuck = true;
                } else {
                    frozen = true;
                }
            }
        }
        if let Some(slot) = self.hist.get_mut(pos) {
            *slot = raw;
        }
        self.pos = pos.wrapping_add(1) & (LOOP_PERIODS - 1);
        if stuck {
            cond = cond.with(Faults::STUCK);
        } else if frozen {
            cond = cond.with(Faults::FROZEN);
        }
        // clipping
        let clipped = raw.unsigned_abs() >= d.saturation;
        if clipped {
            cond = cond.with(Faults::CLIPPING);
        }
        // offset: m += (raw·2^8 - m) >> k
        let x = i64::from(raw) << OFFSET_FRAC;
        self.mean_q8 = self
            .mean_q8
            .wrapping_add(x.wrapping_sub(self.mean_q8) >> d.offset_shift);
        if self.mean_q8.unsigned_abs() > d.offset_limit_q8.unsigned_abs() {
            cond = cond.with(Faults::OFFSET);
        }
        let dev = i64::from(raw).wrapping_sub(self.mean_q8 >> OFFSET_FRAC);
        let active = dev.unsigned_abs() >= d.trigger.unsigned_abs();
        Checked {
            cond,
            clipped,
            active,
        }
    }
}

/// Event and fault detector on the raw sensor counts.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Detector {
    lim: Limits,
    quiet: u32,
    hold: u32,
    in_event: bool,
    quiet_run: u32,
    first: Component,
    second: Component,
    rate_bad: bool,
    clean_run: u32,
    faults: Faults,
}

impl Detector {
    /// Converts the settings to counts and samples (`lsb_mps2` m/s² per count, `saturation`
    /// the clipping level in counts, rate in Hz).
    pub fn new(
        cfg: &DetectorConfig,
        lsb_mps2: f64,
        saturation: i32,
        rate_hz: f64,
    ) -> Result<Self, Error> {
        let bad = Error::DetectorSettingOutOfRange;
        if saturation < 1 {
            return Err(Error::InputScaleOutOfRange);
        }
        let trig = libm::ceil(cfg.trigger_mps2 / lsb_mps2);
        if !(trig.is_finite() && trig >= 1.0 && trig <= f64::from(saturation)) {
            return Err(bad);
        }
        let quiet = samples(cfg.quiet_s, rate_hz)?;
        let stuck = samples(cfg.stuck_s, rate_hz)?;
        let hold = samples(cfg.fault_hold_s, rate_hz)?;
        if quiet == 0 || stuck < MIN_STUCK_SAMPLES || hold == 0 {
            return Err(bad);
        }
        let lim = libm::round(cfg.offset_limit_mps2 / lsb_mps2 * f64::from(1u32 << OFFSET_FRAC));
        if !(lim.is_finite() && lim > 0.0 && lim < 1e15) {
            return Err(bad);
        }
        let tau = cfg.offset_tau_s * rate_hz;
        if !(tau.is_finite() && tau >= 1.0) {
            return Err(bad);
        }
        let shift = log2_round(tau);
        Ok(Self {
            lim: Limits {
                saturation: saturation.unsigned_abs(),
                trigger: trig as i64,
                stuck,
                offset_limit_q8: lim as i64,
                offset_shift: shift,
            },
            quiet,
            hold,
            in_event: false,
            quiet_run: 0,
            first: Component::NEW,
            second: Component::NEW,
            rate_bad: false,
            clean_run: 0,
            faults: Faults::NONE,
        })
    }

    /// Whether an event is running.
    pub fn in_event(&self) -> bool {
        self.in_event
    }

    /// Current (latched) fault flags.
    pub fn faults(&self) -> Faults {
        self.faults
    }

    /// Running mean (offset estimate), counts.
    pub fn offset_counts(&self) -> f64 {
        self.first.mean_q8 as f64 / f64::from(1u32 << OFFSET_FRAC)
    }

    fn raise(&mut self, f: Faults) -> Faults {
        let new = Faults(f.0 & !self.faults.0);
        self.faults = self.faults.with(f);
        if !f.is_empty() {
            self.clean_run = 0;
        }
        new
    }

    /// Updates with one raw sample (counts, clamped to ±full scale by the caller or not: the
    /// clip test is `|raw| >= saturation`). `may_release`: the caller has no end-of-event
    /// message carrying the current faults waiting to be sent, so latched faults may be
    /// released once the hold time has passed.
    #[inline]
    pub fn push(&mut self, raw: i32, may_release: bool) -> DetectorStep {
        let c = self.first.check(raw, &self.lim);
        self.step(c, may_release)
    }

    /// Updates with the two horizontal components of one sample: every check runs on each
    /// component (its own repetition history and running mean), a fault condition of
    /// either is the sample's, and the sample is active when either component is.
    #[inline]
    pub fn push2(&mut self, a1: i32, a2: i32, may_release: bool) -> DetectorStep {
        let c1 = self.first.check(a1, &self.lim);
        let c2 = self.second.check(a2, &self.lim);
        let c = Checked {
            cond: c1.cond.with(c2.cond),
            clipped: c1.clipped || c2.clipped,
            active: c1.active || c2.active,
        };
        self.step(c, may_release)
    }

    #[inline(always)]
    fn step(&mut self, c: Checked, may_release: bool) -> DetectorStep {
        let Checked {
            mut cond,
            clipped,
            active,
        } = c;
        if self.rate_bad {
            cond = cond.with(Faults::RATE);
        }
        // event
        let mut transition = Transition::None;
        if self.in_event {
            if active {
                self.quiet_run = 0;
            } else {
                self.quiet_run = self.quiet_run.saturating_add(1);
                if self.quiet_run >= self.quiet {
                    self.in_event = false;
                    self.quiet_run = 0;
                    transition = Transition::Ended;
                }
            }
        } else if active {
            self.in_event = true;
            self.quiet_run = 0;
            transition = Transition::Started;
        }
        // latch, hold, release
        let raised = self.raise(cond);
        if cond.is_empty() {
            self.clean_run = self.clean_run.saturating_add(1);
        }
        if transition == Transition::Ended {
            // the hold counts from the end of the event, whose messages carry the faults
            self.clean_run = 0;
        }
        let mut cleared = Faults::NONE;
        if may_release && !self.in_event && !self.faults.is_empty() && self.clean_run >= self.hold {
            cleared = self.faults;
            self.faults = Faults::NONE;
        }
        DetectorStep {
            transition,
            raised,
            cleared,
            clipped,
        }
    }

    /// A fault condition found outside the detector (the evaluator's [`Faults::AXES`]) at
    /// this sample: raised and latched like every fault, and the hold restarts.
    pub fn condition(&mut self, f: Faults) -> Faults {
        self.raise(f)
    }

    /// The caller lost `missing` samples: raises [`Faults::GAP`] (latched like every fault).
    pub fn gap(&mut self, missing: u32) -> Faults {
        if missing == 0 {
            return Faults::NONE;
        }
        self.raise(Faults::GAP)
    }

    /// The caller's clock found the sample rate wrong (`true`) or right (`false`): sets or
    /// ends the [`Faults::RATE`] condition; returns the flags newly raised.
    pub fn rate_check(&mut self, wrong: bool) -> Faults {
        self.rate_bad = wrong;
        if wrong {
            self.raise(Faults::RATE)
        } else {
            Faults::NONE
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cfg() -> DetectorConfig {
        DetectorConfig {
            trigger_mps2: 0.1,
            quiet_s: 1.0,
            stuck_s: 0.5,
            offset_limit_mps2: 0.2,
            offset_tau_s: 2.0,
            fault_hold_s: 1.0,
        }
    }

    fn det() -> Detector {
        Detector::new(&cfg(), 0.001, 20_000, 100.0).unwrap()
    }

    /// Deterministic sensor noise of -1, 0, +1 counts (xorshift32), never periodic.
    struct Noise(u32);
    impl Noise {
        fn next(&mut self) -> i32 {
            let mut x = self.0;
            x ^= x << 13;
            x ^= x >> 17;
            x ^= x << 5;
            self.0 = x;
            (x % 3) as i32 - 1
        }
    }

    #[test]
    fn stuck_sensor_raises_and_is_released_after_the_hold() {
        let mut d = det();
        let mut raised_at = None;
        for i in 0..100 {
            let s = d.push(7, true);
            if s.raised.contains(Faults::STUCK) && raised_at.is_none() {
                raised_at = Some(i);
            }
        }
        // first push (7 after initial 0) is a change; 50 equal samples later it is stuck
        assert_eq!(raised_at, Some(50));
        assert!(d.faults().contains(Faults::STUCK));
        // live again: still latched for the 1 s hold (100 samples), released at the 100th
        let mut n = Noise(1);
        let mut cleared_at = None;
        for i in 0..300 {
            let s = d.push(7 + 3 * n.next(), true);
            if !s.cleared.is_empty() && cleared_at.is_none() {
                assert_eq!(s.cleared, Faults::STUCK);
                cleared_at = Some(i);
            }
        }
        assert!(
            cleared_at.is_some_and(|c| (99..110).contains(&c)),
            "{cleared_at:?}"
        );
        assert!(d.faults().is_empty());
    }

    #[test]
    fn frozen_toggle_and_loop_raise_a_fault_and_noise_does_not() {
        let patterns: [&[i32]; 3] = [&[0, 1], &[3, -2, 5, 0, 1], &[1, 1, 0, 0, 0, 2, 2, 1]];
        for pat in patterns {
            let mut d = det();
            let mut raised_at = None;
            for i in 0..1000 {
                let s = d.push(pat[i % pat.len()], true);
                if s.raised.contains(Faults::FROZEN) && raised_at.is_none() {
                    raised_at = Some(i);
                }
            }
            // 50-sample window after the first full period
            assert!(
                raised_at.is_some_and(|r| r <= 50 + pat.len()),
                "{pat:?}: {raised_at:?}"
            );
            assert!(!d.faults().contains(Faults::STUCK), "{pat:?}");
        }
        // 1000 s of live noise: no fault at all
        let mut d = det();
        let mut n = Noise(0x1234_5678);
        for _ in 0..100_000 {
            let s = d.push(n.next(), true);
            assert!(s.raised.is_empty(), "{:?}", s.raised);
        }
    }

    #[test]
    fn clipping_at_a_saturation_below_full_scale() {
        let mut d = Detector::new(&cfg(), 0.001, 15_000, 100.0).unwrap();
        assert!(!d.push(14_999, true).raised.contains(Faults::CLIPPING));
        let s = d.push(15_000, true);
        assert!(s.raised.contains(Faults::CLIPPING) && s.clipped);
        assert!(d.push(-15_001, true).raised.is_empty(), "already raised");
        assert!(d.faults().contains(Faults::CLIPPING));
    }

    #[test]
    fn faults_are_not_released_with_the_end_of_their_event_nor_while_reports_wait() {
        // saturation 1000 counts, offset limit 5 m/s²: the clip alone is the fault
        let mut c = cfg();
        c.offset_limit_mps2 = 5.0;
        let det = || Detector::new(&c, 0.001, 1000, 100.0).unwrap();
        let mut d = det();
        assert_eq!(d.push(1000, true).transition, Transition::Started);
        let mut n = Noise(9);
        let mut end = None;
        for i in 0..400 {
            let s = d.push(n.next(), false);
            assert!(s.cleared.is_empty(), "released while the end report waits");
            if s.transition == Transition::Ended {
                end = Some(i);
            }
        }
        assert_eq!(end, Some(99));
        assert!(d.faults().contains(Faults::CLIPPING));
        // reports sent: released one hold (100 samples) after the end, not before
        let mut cleared_at = None;
        for i in 0..200 {
            if !d.push(n.next(), true).cleared.is_empty() && cleared_at.is_none() {
                cleared_at = Some(i);
            }
        }
        assert_eq!(
            cleared_at,
            Some(0),
            "the hold since the end has long passed"
        );
        let mut d = det();
        d.push(1000, true);
        let mut rel = None;
        for i in 0..400 {
            let s = d.push(n.next(), true);
            assert!(s.transition != Transition::Ended || s.cleared.is_empty());
            if !s.cleared.is_empty() {
                rel = Some(i);
            }
        }
        // end at 99, then 100 clean samples
        assert_eq!(rel, Some(199));
    }

    #[test]
    fn quiet_time_ends_event() {
        let mut d = det();
        assert_eq!(d.push(150, true).transition, Transition::Started);
        let mut ended = None;
        let mut n = Noise(5);
        for i in 0..200 {
            if d.push(3 * n.next(), true).transition == Transition::Ended {
                ended = Some(i);
            }
        }
        assert_eq!(ended, Some(99), "quiet 1 s at 100 Hz = 100 samples");
        assert!(!d.in_event());
    }

    #[test]
    fn offset_is_flagged() {
        let mut d = det();
        // 0.3 m/s² constant offset with a little noise: above the 0.2 m/s² limit after ~tau
        let mut seen = false;
        for i in 0..2000 {
            let v = 300 + (i % 3);
            seen |= d.push(v, true).raised.contains(Faults::OFFSET);
        }
        assert!(seen);
        assert!((d.offset_counts() - 301.0).abs() < 2.0);
    }

    /// The documented limit: an offset of 0.3 m/s² against 0.2 m/s² with τ = 30 s (2^12
    /// samples at 100 Hz) is flagged after τ ln 3, up to 10 % more, at start or later.
    #[test]
    fn offset_takes_tau_ln_3_against_a_two_thirds_limit() {
        let mut c = cfg();
        c.offset_tau_s = 30.0;
        let mut n = Noise(77);
        let tau = 4096.0 / 100.0;
        for onset in [0usize, 6000] {
            let mut d = Detector::new(&c, 0.001, 20_000, 100.0).unwrap();
            let mut at = None;
            for i in 0..20_000 {
                let v = if i < onset { 0 } else { 300 } + 5 * n.next();
                if d.push(v, true).raised.contains(Faults::OFFSET) && at.is_none() {
                    at = Some(i - onset);
                }
            }
            let t = at.unwrap() as f64 / 100.0;
            assert!(t >= tau * 3f64.ln() && t <= 1.1 * tau * 3f64.ln(), "{t} s");
        }
    }

    #[test]
    fn settings_are_checked() {
        let mut c = cfg();
        assert!(Detector::new(&c, 0.001, 20_000, 100.0).is_ok());
        c.stuck_s = 0.0;
        assert_eq!(
            Detector::new(&c, 0.001, 20_000, 100.0),
            Err(Error::DetectorSettingOutOfRange),
            "stuck_s = 0 would disable the stuck and frozen checks"
        );
        c.stuck_s = 0.15;
        assert_eq!(
            Detector::new(&c, 0.001, 20_000, 100.0),
            Err(Error::DetectorSettingOutOfRange),
            "15 samples, below the 16-sample minimum"
        );
        c = cfg();
        c.fault_hold_s = 0.0;
        assert!(Detector::new(&c, 0.001, 20_000, 100.0).is_err());
        c = cfg();
        c.quiet_s = 0.0;
        assert_eq!(
            Detector::new(&c, 0.001, 20_000, 100.0),
            Err(Error::DetectorSettingOutOfRange)
        );
        c.quiet_s = 1.0;
        c.trigger_mps2 = f64::NAN;
        assert!(Detector::new(&c, 0.001, 20_000, 100.0).is_err());
    }
}
