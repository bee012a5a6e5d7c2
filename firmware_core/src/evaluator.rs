//! The one per-sample entry point: raw counts in, alarm level and faults out.
//!
//! # Data flow per sample
//!
//! ```text
//! raw counts --clamp ±full scale--> detector (event, stuck/frozen, clipping at saturation,
//!            offset; latched faults)
//!            --shift to the bank range--> [ground mode: bridge SDOF per channel -> deck accel]
//!            --> oscillator bank per channel (maxima only inside an event) --> SI sum (integer)
//!            --> SI >= SI_caution / SI_stop ? latch crossing, p_f via libm, queue a message
//! ```
//!
//! With two horizontal components ([`Evaluator::push2`]) the detector checks each, and each
//! channel evaluates its bridge's transverse component (Q30 rotation) or, its azimuth
//! unknown, both components through two banks and the peak of the response vector
//! ([`crate::axes`]). A heartbeat round and the time base ([`Evaluator::set_heartbeat`],
//! [`Evaluator::set_time_base`]) go through the same counting queue.
//!
//! # Input scaling
//!
//! The sensor delivers counts with `lsb_mps2` m/s² per count and full scale `F` counts
//! (1..=2^26). Counts are shifted by `s = R - bits(F)` (arithmetic shift right if negative),
//! `R = 26` in deck mode, `R = 21` in ground mode (5 bits of headroom for the bridge's
//! resonant amplification, see [`crate::bridge`]), one less with two components (a rotated
//! component reaches √2 full scale). The bank then sees `|a| < 2^R` in units of
//! `lsb_mps2 · 2^-s` m/s².
//!
//! # Alarm thresholds without libm per sample
//!
//! At configuration, each level `p` becomes the integer threshold
//! `ceil(α exp(β Φ⁻¹(p)) / si_unit)` of the raw SI sum ([`crate::fragility`]); per sample the
//! stream compares `u64`s, and only when SI has grown. At a crossing `p_f = Φ((ln SI - ln α)/β)`
//! is evaluated once (f64, libm) and latched with the sample index and SI.
//!
//! # Modes
//!
//! * Deck: the sensor is on the deck of the one bridge (`B = 1`); its signal is the absolute
//!   deck acceleration.
//! * Ground: the sensor measures ground acceleration; each of the `B` channels runs the
//!   fixed-point SDOF of its bridge (frequency, damping) to get that bridge's deck acceleration.
//!
//! # Fail-safe semantics
//!
//! The unit is in one of four states ([`Output::state`], [`UnitState`]): `Normal`,
//! `Caution`, `Stop` (a p_f level latched in the current event) and `Fault` (a fault flag is
//! set: the evaluation is unknown, at least as severe as the level reported with it). A
//! receiver may treat only `Normal` as safe ([`Output::is_safe`]).
//!
//! * Faults are latched ([`crate::alarm`]): a fault raised during an event stays set through
//!   the event's end, is carried by the end-of-event [`Message::Status`] of every channel and
//!   by [`Message::EventEnd`], and is released (one [`Message::FaultCleared`]) only after
//!   that end message has left the queue and no fault condition has been seen for
//!   `fault_hold_s` after the end. While a fault is latched the level of the faulted event is
//!   held too, so a clipped STOP reads `Fault` with level `Stop` until the release.
//! * Clipping during an event raises every channel's level at the clipped sample: to stop if
//!   the channel's SI already reached its caution threshold, else to at least caution (a
//!   reported gap during an event does the same). Once the sensor saturates the SI is a lower
//!   bound of the true SI, and the part that is missing belongs to the strongest samples of
//!   the record (the ones above the sensor's range); the SI increment they would have added
//!   is not bounded by anything the unit measured. Below the caution threshold the measured
//!   motion has not yet made derailment likely, so the unit asks for caution, not a stop;
//!   once the caution threshold is reached, the measured SI alone already puts p_f at the
//!   caution level and an unbounded, unmeasured increment can take it past stop, so the
//!   fail-safe reading is stop. The crossings ([`Evaluator::crossings`]) stay those the
//!   measured SI made; the raised level shows in [`Output::level`], the statuses and
//!   [`Message::EventEnd`]'s `max_level`, with the clipping fault beside it.

use heapless::Deque;

use crate::alarm::{
    AlarmLevel, Crossing, Detector, DetectorConfig, DetectorStep, Faults, Levels, Transition,
    UnitState,
};
use crate::axes::{Azimuth, Rotation};
use crate::bridge::{BridgeDesign, BridgeState, GROUND_HEADROOM_BITS};
use crate::error::Error;
use crate::fragility::Fragility;
use crate::message::{Message, Status, MESSAGE_FORMAT_VERSION};
use crate::oscillator::INPUT_LIMIT;
use crate::spectrum::{SecondAxis, SpectrumDesign, SpectrumState};
use crate::table::Table;

/// Most bridge channels of one evaluator.
pub const MAX_BRIDGES: usize = 16;

/// Messages the evaluator holds until [`Evaluator::next_message`] takes them; when full, the
/// oldest is dropped and counted ([`Evaluator::dropped_messages`], also carried by every
/// heartbeat); no message is ever lost uncounted. One sample queues at most `3 B + 3`
/// messages: `2 B + 2` from the evaluation (an event start, a fault, two crossings per
/// channel; or a status per channel, the event end and a fault; or a fault and a release)
/// and `B + 1` from a heartbeat round (a time base and a heartbeat per channel, with the
/// shortest period, one sample). [`Evaluator::report_gap`] queues at most `B + 2` (a fault and
/// a round), [`Evaluator::report_clock`] and [`Evaluator::set_time_base`] one each. With the
/// queue drained after every call, and a clock report and a time base left in it on top,
/// `3 · 16 + 5` = 53 lose nothing for up to [`MAX_BRIDGES`] channels (tested with 16
/// channels, every alarm at one sample and a heartbeat every sample). Latched crossings stay
/// readable through [`Evaluator::crossings`] whatever happens to the queue.
pub const QUEUE_CAPACITY: usize = 3 * MAX_BRIDGES + 5;

/// Shortest clock interval [`Evaluator::report_clock`] measures the rate over, µs.
pub const RATE_WINDOW_US: u64 = 1_000_000;
/// Largest tolerated relative difference between the measured and the configured rate.
pub const RATE_TOLERANCE: f64 = 0.02;
/// Largest alarm threshold accepted, m of SI: no ground motion reaches it (the SI of a
/// pseudo-velocity of 100 m/s over the whole 0.1..2.5 s band is 240 m), so a threshold above
/// would be an alarm that can never fire.
pub const MAX_THRESHOLD_M: f64 = 1000.0;

/// Where the sensor is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mode {
    /// On the bridge deck: the signal is the absolute deck acceleration.
    Deck,
    /// On the ground: each channel filters it through its bridge SDOF.
    Ground,
}

/// One bridge channel: its lateral frequency and damping.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BridgeSpec {
    /// Bridge frequency f, Hz (0.5..=5); also selects α, β from the table.
    pub freq_hz: f64,
    /// Bridge damping ratio (used by the ground-mode filter; e.g. 0.05).
    pub damping: f64,
}

/// Evaluator configuration in physical units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Config<const B: usize> {
    /// Sample rate, Hz (50..=1000).
    pub rate_hz: f64,
    /// m/s² per sensor count.
    pub lsb_mps2: f64,
    /// Full scale, counts (1..=2^26): samples are clamped to ±full scale.
    pub full_scale_counts: i32,
    /// Saturation level of the sensor, counts (1..=full scale); |raw| >= saturation is
    /// clipping. Equal to the full scale unless the sensor saturates below the ADC's range.
    pub saturation_counts: i32,
    /// Deck or ground mode.
    pub mode: Mode,
    /// The bridge channels.
    pub bridges: [BridgeSpec; B],
    /// p_f alarm levels.
    pub levels: Levels,
    /// Event and fault detection.
    pub detector: DetectorConfig,
}

/// Default sample rate, Hz: a strong-motion accelerometer's 100 Hz.
pub const DEFAULT_RATE_HZ: f64 = 100.0;
/// Default sensor resolution, m/s² per count.
pub const DEFAULT_LSB_MPS2: f64 = 1e-4;
/// Default full scale, counts: 4 g (39.2266 m/s²) at [`DEFAULT_LSB_MPS2`].
pub const DEFAULT_FULL_SCALE_COUNTS: i32 = 392_266;
/// Default bridge damping ratio.
pub const DEFAULT_BRIDGE_DAMPING: f64 = 0.05;

impl<const B: usize> Config<B> {
    /// The sensor and bridges given, the rest defaults: saturation at the full scale,
    /// [`Levels::default`] and [`DetectorConfig::default`].
    pub fn new(
        mode: Mode,
        rate_hz: f64,
        lsb_mps2: f64,
        full_scale_counts: i32,
        bridges: [BridgeSpec; B],
    ) -> Self {
        Config {
            rate_hz,
            lsb_mps2,
            full_scale_counts,
            saturation_counts: full_scale_counts,
            mode,
            bridges,
            levels: Levels::default(),
            detector: DetectorConfig::default(),
        }
    }

    /// Ground mode (each channel filters the ground motion through its bridge), defaults as
    /// [`Config::new`].
    pub fn ground(
        rate_hz: f64,
        lsb_mps2: f64,
        full_scale_counts: i32,
        bridges: [BridgeSpec; B],
    ) -> Self {
        Self::new(Mode::Ground, rate_hz, lsb_mps2, full_scale_counts, bridges)
    }
}

impl Config<1> {
    /// Deck mode (the sensor on the deck of `bridge`), defaults as [`Config::new`].
    pub fn deck(rate_hz: f64, lsb_mps2: f64, full_scale_counts: i32, bridge: BridgeSpec) -> Self {
        Self::new(Mode::Deck, rate_hz, lsb_mps2, full_scale_counts, [bridge])
    }
}

/// What [`Evaluator::push`] returns: small and `Copy`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Output {
    /// Highest level latched over the channels in the current event.
    pub level: AlarmLevel,
    /// Fault flags now set.
    pub faults: Faults,
    /// Whether an event is running.
    pub in_event: bool,
    /// Messages waiting in the queue.
    pub pending: u8,
}

impl Output {
    /// The unit's state: `Fault` whenever a fault is set, else the latched level.
    pub fn state(&self) -> UnitState {
        if !self.faults.is_empty() {
            return UnitState::Fault;
        }
        match self.level {
            AlarmLevel::Normal => UnitState::Normal,
            AlarmLevel::Caution => UnitState::Caution,
            AlarmLevel::Stop => UnitState::Stop,
        }
    }

    /// Safe only in [`UnitState::Normal`]: no level latched and no fault set.
    pub fn is_safe(&self) -> bool {
        self.state() == UnitState::Normal
    }
}

/// What a channel of a two-component evaluator evaluates.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Axis {
    /// The component along its bridge's transverse direction.
    Rotated(Rotation),
    /// The peak response vector of both components (azimuth unknown).
    Vector,
}

#[derive(Debug, Clone, Copy, PartialEq)]
struct Channel<const N: usize> {
    spectrum: SpectrumState<N>,
    bridge_state: BridgeState,
    bridge: BridgeDesign,
    fragility: Fragility,
    thresholds: [u64; 2],
    crossings: [Option<Crossing>; 2],
    level: AlarmLevel,
    axis: Axis,
    /// Previous input of the bridge filter (two-component ground mode: each channel has its
    /// own rotated input).
    prev_in: i32,
    /// Second-axis states of a [`Axis::Vector`] channel.
    second: SecondAxis<N>,
    bridge2: BridgeState,
    prev_in2: i32,
}

/// The streaming evaluator: `N` periods, `B` bridge channels.
#[derive(Debug, Clone)]
pub struct Evaluator<const N: usize, const B: usize> {
    design: SpectrumDesign<N>,
    mode: Mode,
    full_scale: i32,
    shift: i32,
    channels: [Channel<N>; B],
    detector: Detector,
    sample: u64,
    event_start: u64,
    prev_ground: i32,
    held: AlarmLevel,
    rate_hz: f64,
    rate_mhz: u32,
    clock: Option<(u64, u64)>,
    queue: Deque<Message, QUEUE_CAPACITY>,
    ends_queued: u32,
    dropped: u32,
    two_axis: bool,
    heartbeat_period: u32,
    heartbeat_count: u32,
    time_base: Option<(u64, u64)>,
}

/// Deck-mode evaluator with the default bank.
pub type DeckEvaluator = Evaluator<{ crate::spectrum::DEFAULT_PERIODS }, 1>;

const LEVELS: [AlarmLevel; 2] = [AlarmLevel::Caution, AlarmLevel::Stop];

impl<const N: usize, const B: usize> Evaluator<N, B> {
    const VALID_B: () = assert!(B >= 1 && B <= MAX_BRIDGES, "1..=16 bridge channels");

    /// Designs the bank and bridge filters, takes α, β of each bridge frequency from `table`
    /// and turns the p_f levels into SI thresholds. The evaluator takes one component per
    /// sample ([`Evaluator::push`]), the one along the bridge's transverse direction.
    pub fn new(cfg: &Config<B>, table: &Table) -> Result<Self, Error> {
        Self::build(cfg, table, None)
    }

    /// As [`Evaluator::new`], for a sensor that delivers both horizontal components
    /// ([`Evaluator::push2`]): channel `i` evaluates the component along `azimuths[i]` (or,
    /// for [`Azimuth::Unknown`], the bound of [`crate::axes`] that holds at every azimuth).
    /// The full scale maps to one bit less of the bank's range than with one component (the
    /// headroom a rotated component needs, see [`crate::axes`]).
    pub fn new_two_axis(
        cfg: &Config<B>,
        table: &Table,
        azimuths: &[Azimuth; B],
    ) -> Result<Self, Error> {
        Self::build(cfg, table, Some(azimuths))
    }

    fn build(
        cfg: &Config<B>,
        table: &Table,
        azimuths: Option<&[Azimuth; B]>,
    ) -> Result<Self, Error> {
        #[allow(clippy::let_unit_value)]
        let () = Self::VALID_B;
        if cfg.mode == Mode::Deck && B != 1 {
            return Err(Error::DeckModeNeedsOneBridge);
        }
        let fs = cfg.full_scale_counts;
        let lsb_ok = cfg.lsb_mps2.is_finite() && cfg.lsb_mps2 > 0.0;
        let sat = cfg.saturation_counts;
        if !(1..=INPUT_LIMIT).contains(&fs) || !(1..=fs).contains(&sat) || !lsb_ok {
            return Err(Error::InputScaleOutOfRange);
        }
        cfg.levels.validate()?;
        table.validate()?;
        let bits = 32i32.wrapping_sub(fs.leading_zeros() as i32);
        let range_bits = match cfg.mode {
            Mode::Deck => 26,
            Mode::Ground => 26i32.wrapping_sub(GROUND_HEADROOM_BITS as i32),
        };
        // a rotated component reaches √2 full scale: one bit of headroom
        let range_bits = range_bits.wrapping_sub(i32::from(azimuths.is_some()));
        let shift = range_bits.wrapping_sub(bits);
        // 2^-shift without libm exp2 (|shift| <= 26)
        let pow2 = f64::from(1u32 << shift.unsigned_abs().min(30));
        let bank_lsb = if shift >= 0 {
            cfg.lsb_mps2 / pow2
        } else {
            cfg.lsb_mps2 * pow2
        };
        let design = SpectrumDesign::<N>::new(cfg.rate_hz, bank_lsb)?;
        let detector = Detector::new(&cfg.detector, cfg.lsb_mps2, sat, cfg.rate_hz)?;
        let mut channels = [Channel {
            spectrum: SpectrumState::new(),
            bridge_state: BridgeState::new(),
            bridge: BridgeDesign::new(1.0, 0.05, cfg.rate_hz)?,
            fragility: Fragility {
                ln_alpha: 0.0,
                beta: 1.0,
            },
            thresholds: [u64::MAX; 2],
            crossings: [None; 2],
            level: AlarmLevel::Normal,
            axis: Axis::Rotated(Rotation::IDENTITY),
            prev_in: 0,
            second: SecondAxis::new(),
            bridge2: BridgeState::new(),
            prev_in2: 0,
        }; B];
        if let Some(az) = azimuths {
            for (ch, a) in channels.iter_mut().zip(az.iter()) {
                ch.axis = match *a {
                    Azimuth::Degrees(d) => {
                        Axis::Rotated(Rotation::new(d).ok_or(Error::AzimuthOutOfRange)?)
                    }
                    Azimuth::Unknown => Axis::Vector,
                };
            }
        }
        for (ch, spec) in channels.iter_mut().zip(cfg.bridges.iter()) {
            ch.bridge = BridgeDesign::new(spec.freq_hz, spec.damping, cfg.rate_hz)?;
            ch.fragility = Fragility::at(table, spec.freq_hz)?;
            let si = [cfg.levels.caution_pf, cfg.levels.stop_pf]
                .map(|p| ch.fragility.si_at_probability(p));
            if !si
                .iter()
                .all(|&t| t.is_finite() && t > 0.0 && t <= MAX_THRESHOLD_M)
            {
                return Err(Error::ThresholdOutOfRange);
            }
            ch.thresholds = si.map(|t| design.si_to_raw(t).max(1));
        }
        Ok(Self {
            design,
            mode: cfg.mode,
            full_scale: fs,
            shift,
            channels,
            detector,
            sample: 0,
            event_start: 0,
            prev_ground: 0,
            held: AlarmLevel::Normal,
            rate_hz: cfg.rate_hz,
            // 50..=1000 Hz (checked by the bank design): 50 000..=1 000 000 mHz
            rate_mhz: libm::round(cfg.rate_hz * 1000.0) as u32,
            clock: None,
            queue: Deque::new(),
            ends_queued: 0,
            dropped: 0,
            two_axis: azimuths.is_some(),
            heartbeat_period: 0,
            heartbeat_count: 0,
            time_base: None,
        })
    }

    /// Heartbeats every `period_samples` samples (0: none, the default): after every
    /// `period_samples`-th sample (counted from this call, gaps included) the evaluator
    /// queues a heartbeat round, the time base (if set) and one [`Message::Heartbeat`] per
    /// channel. The receiver's rule is in [`crate::message`]: no heartbeat for two periods
    /// (plus the link's latency) is a fault. Any period from one sample up is accepted (the
    /// queue is sized for a round every sample, [`QUEUE_CAPACITY`]).
    pub fn set_heartbeat(&mut self, period_samples: u32) {
        self.heartbeat_period = period_samples;
        self.heartbeat_count = 0;
    }

    /// Heartbeat period, samples (0: none).
    pub fn heartbeat_period(&self) -> u32 {
        self.heartbeat_period
    }

    /// The next sample ([`Evaluator::sample_index`]) is taken at `utc_us` µs since the Unix
    /// epoch (UTC): queues a [`Message::TimeBase`] (resent at the start of every heartbeat
    /// round) from which the receiver derives the UTC of every sample index. Call it again
    /// whenever the caller's UTC and the sample count drift apart (after a resynchronisation
    /// of the clock or a gap of unknown length).
    pub fn set_time_base(&mut self, utc_us: u64) -> Output {
        self.time_base = Some((self.sample, utc_us));
        self.queue_time_base();
        self.output()
    }

    fn queue_time_base(&mut self) {
        if let Some((sample, utc_us)) = self.time_base {
            self.enqueue(Message::TimeBase {
                sample,
                utc_us,
                rate_mhz: self.rate_mhz,
                version: MESSAGE_FORMAT_VERSION,
            });
        }
    }

    /// A heartbeat round covering samples up to `last`.
    fn heartbeat(&mut self, last: u64) {
        self.queue_time_base();
        let faults = self.detector.faults();
        let in_event = self.detector.in_event();
        for i in 0..B {
            let Some(ch) = self.channels.get(i) else {
                continue;
            };
            let si = ch.spectrum.si_m(&self.design);
            // Φ(ln 0) = 0 without the libm call (software f64 on an M4F)
            let p_f = if si > 0.0 {
                ch.fragility.probability(si) as f32
            } else {
                0.0
            };
            let m = Message::Heartbeat {
                sample: last,
                channel: u8::try_from(i).unwrap_or(u8::MAX),
                level: ch.level.max(self.held),
                faults,
                in_event,
                si_m: si as f32,
                p_f,
                dropped: self.dropped,
            };
            self.enqueue(m);
        }
    }

    /// Counts `n` samples towards the next heartbeat; queues a round when one is due.
    #[inline]
    fn heartbeat_tick(&mut self, n: u32, last: u64) {
        if self.heartbeat_period == 0 {
            return;
        }
        self.heartbeat_count = self.heartbeat_count.saturating_add(n);
        if self.heartbeat_count >= self.heartbeat_period {
            self.heartbeat_count = self
                .heartbeat_count
                .checked_rem(self.heartbeat_period)
                .unwrap_or(0);
            self.heartbeat(last);
        }
    }

    /// Queues `m`; when the queue is full the oldest message is dropped and counted.
    fn enqueue(&mut self, m: Message) {
        if self.queue.is_full() {
            if let Some(old) = self.queue.pop_front() {
                self.left_queue(&old);
            }
            self.dropped = self.dropped.saturating_add(1);
        }
        if matches!(m, Message::EventEnd { .. }) {
            self.ends_queued = self.ends_queued.saturating_add(1);
        }
        if self.queue.push_back(m).is_err() {
            // unreachable after the pop above, counted all the same
            self.dropped = self.dropped.saturating_add(1);
        }
    }

    fn left_queue(&mut self, m: &Message) {
        if matches!(m, Message::EventEnd { .. }) {
            self.ends_queued = self.ends_queued.saturating_sub(1);
        }
    }

    #[inline]
    fn scale(&self, raw: i32) -> i32 {
        if self.shift >= 0 {
            raw.wrapping_shl(self.shift.unsigned_abs())
        } else {
            raw.wrapping_shr(self.shift.unsigned_abs())
        }
    }

    /// Processes one raw sample (counts) and returns the current level and faults.
    ///
    /// Never fails, never panics; any `i32` is accepted (clamped to ±full scale). On a
    /// two-component evaluator ([`Evaluator::new_two_axis`]) the sample is taken as axis 1
    /// with axis 2 zero, and [`Faults::AXES`] is raised.
    #[inline]
    pub fn push(&mut self, raw: i32) -> Output {
        if self.two_axis {
            return self.mismatched(|ev| ev.push2(raw, 0));
        }
        // max/min rather than clamp: no assertion (full_scale >= 1 by construction)
        let raw = raw.max(self.full_scale.wrapping_neg()).min(self.full_scale);
        let step = self.detector.push(raw, self.ends_queued == 0);
        self.begin(&step);
        let x = self.scale(raw);
        let track = self.detector.in_event();
        let mut crossed = false;
        match self.mode {
            Mode::Deck => {
                for ch in self.channels.iter_mut() {
                    if ch.spectrum.push(&self.design, x, track) {
                        crossed |= Self::crossing(ch);
                    }
                }
            }
            Mode::Ground => {
                let g0 = self.prev_ground;
                for ch in self.channels.iter_mut() {
                    let deck = ch.bridge_state.push(&ch.bridge, g0, x);
                    if ch.spectrum.push(&self.design, deck, track) {
                        crossed |= Self::crossing(ch);
                    }
                }
            }
        }
        self.prev_ground = x;
        self.finish(crossed, step.clipped && track)
    }

    /// Processes the two horizontal components of one sample (counts, axis 1 and axis 2 of
    /// [`crate::axes`]) and returns the current level and faults.
    ///
    /// Every fault check runs on both components. Each channel evaluates its bridge's
    /// transverse component `round(cos θ a1 + sin θ a2)` (fixed point, [`Rotation`]) or, with an
    /// unknown azimuth, the peak response vector of both. Never fails, never panics. On a
    /// one-component evaluator ([`Evaluator::new`]) only `a1` is evaluated, and
    /// [`Faults::AXES`] is raised.
    #[inline]
    pub fn push2(&mut self, a1: i32, a2: i32) -> Output {
        if !self.two_axis {
            return self.mismatched(|ev| ev.push(a1));
        }
        let (lo, hi) = (self.full_scale.wrapping_neg(), self.full_scale);
        let a1 = a1.max(lo).min(hi);
        let a2 = a2.max(lo).min(hi);
        let step = self.detector.push2(a1, a2, self.ends_queued == 0);
        self.begin(&step);
        let (x1, x2) = (self.scale(a1), self.scale(a2));
        let track = self.detector.in_event();
        let mut crossed = false;
        for ch in self.channels.iter_mut() {
            let grew = match (self.mode, ch.axis) {
                (Mode::Deck, Axis::Rotated(r)) => {
                    ch.spectrum.push(&self.design, r.apply(x1, x2), track)
                }
                (Mode::Deck, Axis::Vector) => {
                    ch.spectrum
                        .push_vector(&self.design, x1, x2, &mut ch.second, track)
                }
                (Mode::Ground, Axis::Rotated(r)) => {
                    let x = r.apply(x1, x2);
                    let deck = ch.bridge_state.push(&ch.bridge, ch.prev_in, x);
                    ch.prev_in = x;
                    ch.spectrum.push(&self.design, deck, track)
                }
                (Mode::Ground, Axis::Vector) => {
                    let d1 = ch.bridge_state.push(&ch.bridge, ch.prev_in, x1);
                    let d2 = ch.bridge2.push(&ch.bridge, ch.prev_in2, x2);
                    ch.prev_in = x1;
                    ch.prev_in2 = x2;
                    ch.spectrum
                        .push_vector(&self.design, d1, d2, &mut ch.second, track)
                }
            };
            if grew {
                crossed |= Self::crossing(ch);
            }
        }
        self.finish(crossed, step.clipped && track)
    }

    /// A sample in the wrong form (one component into a two-component evaluator or the
    /// reverse): evaluated by `f` as well as it can be, with [`Faults::AXES`] raised.
    #[cold]
    fn mismatched(&mut self, f: impl FnOnce(&mut Self) -> Output) -> Output {
        f(self);
        let last = self.sample.wrapping_sub(1);
        let raised = self.detector.condition(Faults::AXES);
        if !raised.is_empty() {
            self.enqueue(Message::Fault {
                sample: last,
                raised,
                active: self.detector.faults(),
            });
        }
        self.output()
    }

    /// Event transitions and fault messages of one detector step.
    #[inline(always)]
    fn begin(&mut self, step: &DetectorStep) {
        match step.transition {
            Transition::Started => {
                self.event_start = self.sample;
                for ch in self.channels.iter_mut() {
                    ch.spectrum.reset_peaks();
                    ch.crossings = [None; 2];
                    ch.level = AlarmLevel::Normal;
                }
                self.enqueue(Message::EventStart {
                    sample: self.sample,
                });
            }
            Transition::Ended => self.end_event(),
            Transition::None => {}
        }
        if !step.raised.is_empty() {
            self.enqueue(Message::Fault {
                sample: self.sample,
                raised: step.raised,
                active: self.detector.faults(),
            });
        }
        if !step.cleared.is_empty() {
            self.held = AlarmLevel::Normal;
            self.enqueue(Message::FaultCleared {
                sample: self.sample,
                cleared: step.cleared,
                active: self.detector.faults(),
            });
        }
    }

    /// Crossings, clipping, the sample count and the heartbeat after the channels ran.
    #[inline(always)]
    fn finish(&mut self, crossed: bool, clipped_in_event: bool) -> Output {
        if crossed {
            self.latch();
        }
        if clipped_in_event {
            self.raise_levels();
        }
        let this = self.sample;
        self.sample = self.sample.wrapping_add(1);
        self.heartbeat_tick(1, this);
        self.output()
    }

    /// The SI is a lower bound from here on (clipping, gap): every channel to stop if its SI
    /// reached the caution threshold, else to at least caution.
    fn raise_levels(&mut self) {
        for ch in self.channels.iter_mut() {
            let [caution, _] = ch.thresholds;
            let lvl = if ch.spectrum.si_raw() >= caution {
                AlarmLevel::Stop
            } else {
                AlarmLevel::Caution
            };
            ch.level = ch.level.max(lvl);
        }
    }

    /// Whether SI of `ch` reached a threshold it has not latched yet.
    #[inline]
    fn crossing(ch: &Channel<N>) -> bool {
        let si = ch.spectrum.si_raw();
        ch.thresholds
            .iter()
            .zip(ch.crossings.iter())
            .any(|(&t, c)| c.is_none() && si >= t)
    }

    /// Latches every new crossing (p_f via libm) and queues the alarm messages (each one
    /// through the counting queue).
    fn latch(&mut self) {
        let sample = self.sample;
        for i in 0..B {
            let mut msgs: [Option<Message>; 2] = [None; 2];
            let Some(ch) = self.channels.get_mut(i) else {
                continue;
            };
            let si_raw = ch.spectrum.si_raw();
            let si_m = si_raw as f64 * self.design.si_unit_m();
            for (((&t, c), &lvl), slot) in ch
                .thresholds
                .iter()
                .zip(ch.crossings.iter_mut())
                .zip(LEVELS.iter())
                .zip(msgs.iter_mut())
            {
                if c.is_none() && si_raw >= t {
                    let p_f = ch.fragility.probability(si_m) as f32;
                    *c = Some(Crossing {
                        sample,
                        si_m: si_m as f32,
                        p_f,
                    });
                    ch.level = ch.level.max(lvl);
                    *slot = Some(Message::Alarm {
                        channel: u8::try_from(i).unwrap_or(u8::MAX),
                        level: lvl,
                        sample,
                        si_m: si_m as f32,
                        p_f,
                    });
                }
            }
            for m in msgs.into_iter().flatten() {
                self.enqueue(m);
            }
        }
    }

    fn end_event(&mut self) {
        for i in 0..B {
            if let Some(s) = self.status(i) {
                self.enqueue(Message::Status(s));
            }
        }
        let max_level = self.level();
        let faults = self.detector.faults();
        if !faults.is_empty() {
            self.held = max_level;
        }
        self.enqueue(Message::EventEnd {
            sample: self.sample,
            started: self.event_start,
            max_level,
            faults,
        });
        for ch in self.channels.iter_mut() {
            ch.spectrum.reset_peaks();
            ch.crossings = [None; 2];
            ch.level = AlarmLevel::Normal;
        }
    }

    /// Highest level of the current event, or of the last faulted event until its faults are
    /// released.
    fn level(&self) -> AlarmLevel {
        self.channels
            .iter()
            .map(|c| c.level)
            .fold(self.held, AlarmLevel::max)
    }

    fn output(&self) -> Output {
        Output {
            level: self.level(),
            faults: self.detector.faults(),
            in_event: self.detector.in_event(),
            pending: u8::try_from(self.queue.len()).unwrap_or(u8::MAX),
        }
    }

    /// The caller lost `missing` samples: raises [`Faults::GAP`] and advances the sample index.
    ///
    /// The oscillators are not advanced (the missing input is unknown); the SI that follows is
    /// flagged by `GAP` until a quiet time of good samples has passed outside an event.
    pub fn report_gap(&mut self, missing: u32) -> Output {
        let raised = self.detector.gap(missing);
        if missing > 0 && self.detector.in_event() {
            self.raise_levels();
        }
        if !raised.is_empty() {
            self.enqueue(Message::Fault {
                sample: self.sample,
                raised,
                active: self.detector.faults(),
            });
        }
        self.sample = self.sample.wrapping_add(u64::from(missing));
        if missing > 0 {
            self.heartbeat_tick(missing, self.sample.wrapping_sub(1));
        }
        self.output()
    }

    /// The caller's monotonic clock reads `now_us` µs (any origin, called every second or
    /// so): once at least [`RATE_WINDOW_US`] have passed since the previous reading the
    /// samples pushed (and gaps reported) in between give the measured rate, and a difference
    /// from the configured rate above [`RATE_TOLERANCE`] raises [`Faults::RATE`] (held until
    /// a window measures the right rate again). A clock that goes backwards is a rate fault.
    pub fn report_clock(&mut self, now_us: u64) -> Output {
        match self.clock {
            None => self.clock = Some((self.sample, now_us)),
            Some((s0, t0)) => {
                let wrong = if now_us < t0 {
                    Some(true)
                } else {
                    let dt = now_us.wrapping_sub(t0);
                    (dt >= RATE_WINDOW_US).then(|| {
                        let n = self.sample.wrapping_sub(s0) as f64;
                        let measured = n * 1e6 / dt as f64;
                        // NaN compares false: wrong
                        let within = (measured / self.rate_hz - 1.0).abs() <= RATE_TOLERANCE;
                        !within
                    })
                };
                if let Some(w) = wrong {
                    self.clock = Some((self.sample, now_us));
                    let raised = self.detector.rate_check(w);
                    if !raised.is_empty() {
                        self.enqueue(Message::Fault {
                            sample: self.sample,
                            raised,
                            active: self.detector.faults(),
                        });
                    }
                }
            }
        }
        self.output()
    }

    /// Takes the oldest queued message.
    pub fn next_message(&mut self) -> Option<Message> {
        let m = self.queue.pop_front()?;
        self.left_queue(&m);
        Some(m)
    }

    /// Messages dropped because the queue was full.
    pub fn dropped_messages(&self) -> u32 {
        self.dropped
    }

    /// Index of the next sample.
    pub fn sample_index(&self) -> u64 {
        self.sample
    }

    /// Status of channel `ch` now (p_f evaluated with libm).
    pub fn status(&self, ch: usize) -> Option<Status> {
        let c = self.channels.get(ch)?;
        let si = c.spectrum.si_m(&self.design);
        Some(Status {
            sample: self.sample,
            channel: u8::try_from(ch).unwrap_or(u8::MAX),
            level: c.level,
            faults: self.detector.faults(),
            in_event: self.detector.in_event(),
            si_m: si as f32,
            p_f: c.fragility.probability(si) as f32,
            asi_mps: c.spectrum.asi_mps(&self.design) as f32,
            psa_mps2: c.spectrum.psa_peak_mps2(&self.design) as f32,
            peak_deck_mps2: c.spectrum.peak_input_mps2(&self.design) as f32,
        })
    }

    /// Running SI of channel `ch`, m.
    pub fn si_m(&self, ch: usize) -> Option<f64> {
        self.channels.get(ch).map(|c| c.spectrum.si_m(&self.design))
    }

    /// p_f of channel `ch` at its running SI.
    pub fn probability(&self, ch: usize) -> Option<f64> {
        let c = self.channels.get(ch)?;
        Some(c.fragility.probability(c.spectrum.si_m(&self.design)))
    }

    /// The latched caution and stop crossings of channel `ch` in the current event.
    pub fn crossings(&self, ch: usize) -> Option<[Option<Crossing>; 2]> {
        self.channels.get(ch).map(|c| c.crossings)
    }

    /// α, β of channel `ch` (interpolated from the table).
    pub fn fragility(&self, ch: usize) -> Option<Fragility> {
        self.channels.get(ch).map(|c| c.fragility)
    }

    /// The SI thresholds (m) of caution and stop of channel `ch`.
    pub fn thresholds_m(&self, ch: usize) -> Option<[f64; 2]> {
        let u = self.design.si_unit_m();
        self.channels
            .get(ch)
            .map(|c| c.thresholds.map(|t| t as f64 * u))
    }

    /// The bank design and the running spectrum of channel `ch`.
    pub fn spectrum(&self, ch: usize) -> Option<(&SpectrumDesign<N>, &SpectrumState<N>)> {
        self.channels.get(ch).map(|c| (&self.design, &c.spectrum))
    }

    /// m/s² per LSB of the signal the bank sees (sensor LSB · 2^-shift).
    pub fn bank_lsb_mps2(&self) -> f64 {
        self.design.input_lsb_mps2()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::oscillator::{ExactCoefficients, ReferenceSdof};
    use crate::spectrum::{grid_period, trapezoid_weight, DEFAULT_PERIODS, SI_DAMPING};
    use crate::table::Entry;
    use crate::UnitState;
    use core::f64::consts::PI;
    extern crate std;
    use std::vec::Vec;

    const N: usize = DEFAULT_PERIODS;
    const RATE: f64 = 100.0;
    const RATE_200: f64 = 200.0;
    const LSB: f64 = 1e-3;
    const FS: i32 = 20_000;
    const ALPHA: f64 = 0.30;
    const BETA: f64 = 0.40;
    /// Φ⁻¹(0.1) from tables (not from the code under test).
    const Z_010: f64 = -1.281_551_565_544_600_4;

    /// A test table built explicitly here, with the same invented α = 0.30 m, β = 0.40 at
    /// every frequency: values for exercising the code, not campaign results.
    fn flat_table() -> Table {
        let mut entries = heapless::Vec::new();
        for f in [0.5f32, 2.0, 5.0] {
            entries
                .push(Entry {
                    f_hz: f,
                    ln_alpha: (ALPHA as f32).ln(),
                    beta: BETA as f32,
                    n_records: 22,
                    n_censored: 0,
                    mean_si_l_m: ALPHA as f32,
                })
                .unwrap();
        }
        Table::invented(entries)
    }

    fn config<const B: usize>(mode: Mode, bridges: [BridgeSpec; B]) -> Config<B> {
        config_at(RATE, mode, bridges)
    }

    fn config_at<const B: usize>(rate: f64, mode: Mode, bridges: [BridgeSpec; B]) -> Config<B> {
        let mut c = Config::new(mode, rate, LSB, FS, bridges);
        c.detector.quiet_s = 5.0;
        c.detector.offset_limit_mps2 = 0.5;
        c
    }

    /// Deterministic sensor noise of -1, 0, +1 counts (xorshift32): a live quiet sensor,
    /// never periodic (an exact ±1 toggle would read as a frozen ADC).
    fn noise(i: usize) -> i32 {
        let mut x = (i as u32).wrapping_mul(0x9E37_79B9) ^ 0x5bd1_e995;
        x ^= x << 13;
        x ^= x >> 17;
        x ^= x << 5;
        (x % 3) as i32 - 1
    }

    fn deck() -> DeckEvaluator {
        deck_at(RATE)
    }

    fn deck_at(rate: f64) -> DeckEvaluator {
        let b = [BridgeSpec {
            freq_hz: 2.0,
            damping: 0.05,
        }];
        Evaluator::new(&config_at(rate, Mode::Deck, b), &flat_table()).unwrap()
    }

    /// f64 running SI on the bank's grid, maxima tracked from sample `start` on.
    struct RefBank {
        osc: Vec<ReferenceSdof>,
        peak: Vec<f64>,
        w: Vec<f64>,
    }

    impl RefBank {
        fn new(rate: f64) -> Self {
            let p: Vec<f64> = (0..N).map(|i| grid_period(i, N).unwrap()).collect();
            Self {
                osc: p
                    .iter()
                    .map(|&t| {
                        ReferenceSdof::new(ExactCoefficients::design(t, SI_DAMPING, rate).unwrap())
                    })
                    .collect(),
                peak: std::vec![0.0; N],
                w: (0..N).map(|i| trapezoid_weight(&p, i)).collect(),
            }
        }
        fn push(&mut self, a: f64, track: bool) -> f64 {
            let mut si = 0.0;
            for ((o, p), w) in self.osc.iter_mut().zip(self.peak.iter_mut()).zip(&self.w) {
                let x = o.step(a).abs();
                if track {
                    *p = p.max(x);
                }
                si += w * o.coefficients.omega * *p;
            }
            si
        }
    }

    /// Scripted stream: a 1 Hz sine at 0.06, 0.25 and 0.5 m/s² for 10 s each, then a quiet
    /// tail of -1, 0, +1 counts of noise. The expected crossing samples come from the f64 reference bank and the
    /// closed-form thresholds SI_p = α exp(β Φ⁻¹(p)).
    fn scripted(i: usize, rate: f64) -> i32 {
        let t = i as f64 / rate;
        let amp = match t {
            t if t < 10.0 => 0.06,
            t if t < 20.0 => 0.25,
            t if t < 30.0 => 0.5,
            _ => return noise(i),
        };
        (amp * (2.0 * PI * t).sin() / LSB).round() as i32
    }

    #[test]
    fn scripted_stream_crosses_caution_then_stop_then_ends_100_hz() {
        scripted_scenario(RATE);
    }

    #[test]
    fn scripted_stream_crosses_caution_then_stop_then_ends_200_hz() {
        scripted_scenario(RATE_200);
    }

    fn scripted_scenario(rate: f64) {
        let per_s = rate as usize;
        let mut ev = deck_at(rate);
        let mut rb = RefBank::new(rate);
        let si_c = ALPHA * (BETA * Z_010).exp();
        let si_s = ALPHA;
        let trigger = (0.05 / LSB).ceil() as i32;
        let (mut ref_c, mut ref_s, mut started) = (None, None, false);
        let (mut start, mut last_active) = (0u64, 0u64);
        let mut outs = Vec::new();
        for i in 0..40 * per_s {
            let raw = scripted(i, rate);
            if raw.abs() >= trigger {
                last_active = i as u64;
            }
            if !started && raw.abs() >= trigger {
                started = true;
                start = i as u64;
            }
            let si = rb.push(f64::from(raw) * LSB, started);
            if si >= si_c && ref_c.is_none() {
                ref_c = Some(i as u64);
            }
            if si >= si_s && ref_s.is_none() {
                ref_s = Some(i as u64);
            }
            outs.push(ev.push(raw));
            if i == 30 * per_s - 1 {
                let [c, s] = ev.crossings(0).unwrap();
                let (c, s) = (c.unwrap(), s.unwrap());
                let (rc, rs) = (ref_c.unwrap(), ref_s.unwrap());
                assert!(
                    (10 * per_s as u64..20 * per_s as u64).contains(&rc)
                        && (20 * per_s as u64..30 * per_s as u64).contains(&rs),
                    "the script crosses caution in stage 2 and stop in stage 3: {rc} {rs}"
                );
                assert!(
                    c.sample.abs_diff(rc) <= 2,
                    "caution at {} vs {rc}",
                    c.sample
                );
                assert!(s.sample.abs_diff(rs) <= 2, "stop at {} vs {rs}", s.sample);
                assert!(c.p_f >= 0.0999 && c.p_f < 0.2, "{}", c.p_f);
                assert!(s.p_f >= 0.4999 && s.p_f < 0.6, "{}", s.p_f);
                assert!(f64::from(c.si_m) >= si_c * 0.999);
                assert_eq!(outs[(c.sample - 1) as usize].level, AlarmLevel::Normal);
                assert_eq!(outs[c.sample as usize].level, AlarmLevel::Caution);
                assert_eq!(outs[s.sample as usize].level, AlarmLevel::Stop);
            }
        }
        // the quiet tail (noise): 5 s = 500 inactive samples after the last active one
        let last = outs.last().unwrap();
        assert!(!last.in_event);
        assert_eq!(last.level, AlarmLevel::Normal);
        assert_eq!(ev.si_m(0), Some(0.0));
        let mut msgs = Vec::new();
        while let Some(m) = ev.next_message() {
            msgs.push(m);
        }
        assert_eq!(msgs[0], Message::EventStart { sample: start });
        assert!(matches!(
            msgs[1],
            Message::Alarm {
                level: AlarmLevel::Caution,
                ..
            }
        ));
        assert!(matches!(
            msgs[2],
            Message::Alarm {
                level: AlarmLevel::Stop,
                ..
            }
        ));
        match msgs[3] {
            Message::Status(s) => {
                assert_eq!(s.level, AlarmLevel::Stop);
                assert!(f64::from(s.si_m) > si_s);
            }
            other => panic!("expected status, got {other:?}"),
        }
        assert_eq!(
            msgs[4],
            Message::EventEnd {
                sample: last_active + 5 * per_s as u64,
                started: start,
                max_level: AlarmLevel::Stop,
                faults: Faults::NONE,
            }
        );
        assert!(last.is_safe());
    }

    #[test]
    fn stuck_sensor_is_a_fault_not_safe() {
        let mut ev = deck();
        let mut out = ev.push(3);
        for _ in 0..250 {
            out = ev.push(5);
        }
        assert!(out.faults.contains(Faults::STUCK));
        assert!(!out.is_safe());
        let mut found = false;
        while let Some(m) = ev.next_message() {
            found |= matches!(m, Message::Fault { raised, .. } if raised.contains(Faults::STUCK));
        }
        assert!(found);
    }

    /// 5 s of noise, a 1 Hz sine of `amp` m/s² for 10 s, then noise, as counts clamped to
    /// ±`fs`.
    fn strong(i: usize, amp: f64, fs: i32) -> i32 {
        let t = i as f64 / RATE;
        if (5.0..15.0).contains(&t) {
            ((amp * (2.0 * PI * t).sin() / LSB).round() as i32).clamp(-fs, fs)
        } else {
            noise(i)
        }
    }

    fn drain<const B: usize>(ev: &mut Evaluator<N, B>, into: &mut Vec<Message>) {
        while let Some(m) = ev.next_message() {
            into.push(m);
        }
    }

    /// The reported case: a strong motion that reaches STOP unclipped; clipped by a sensor of
    /// 0.1 m/s² range its measured SI stays below caution. It must never end "normal, no
    /// faults": the level is raised at the clip, the fault and level are carried by the end
    /// messages and held, and released only after the hold time, with a message.
    #[test]
    fn clipped_strong_motion_never_ends_safe() {
        let b = [BridgeSpec {
            freq_hz: 2.0,
            damping: 0.05,
        }];
        let run = |fs: i32| {
            let mut c = config(Mode::Deck, b);
            c.full_scale_counts = fs;
            c.saturation_counts = fs;
            let mut ev = Evaluator::<N, 1>::new(&c, &flat_table()).unwrap();
            let (mut outs, mut msgs) = (Vec::new(), Vec::new());
            for i in 0..(55.0 * RATE) as usize {
                outs.push(ev.push(strong(i, 3.0, fs)));
                drain(&mut ev, &mut msgs);
            }
            (ev, outs, msgs)
        };
        let (ev, outs, _) = run(FS);
        assert!(ev.crossings(0).unwrap()[1].is_none(), "reset at the end");
        assert!(outs
            .iter()
            .any(|o| o.level == AlarmLevel::Stop && o.faults.is_empty()));

        let (ev, outs, msgs) = run(100);
        let thr = ev.thresholds_m(0).unwrap();
        let first_clip = outs
            .iter()
            .position(|o| o.faults.contains(Faults::CLIPPING));
        let first_clip = first_clip.unwrap();
        let end = msgs.iter().find_map(|m| match *m {
            Message::EventEnd {
                sample,
                max_level,
                faults,
                ..
            } => Some((sample, max_level, faults)),
            _ => None,
        });
        let (end, max_level, faults) = end.unwrap();
        // the measured SI alone stayed below caution: no crossing message
        assert!(!msgs.iter().any(|m| matches!(m, Message::Alarm { .. })));
        let status = msgs.iter().find_map(|m| match m {
            Message::Status(s) => Some(*s),
            _ => None,
        });
        let status = status.unwrap();
        assert!(
            f64::from(status.si_m) < thr[0],
            "{} vs {}",
            status.si_m,
            thr[0]
        );
        // ... yet the level rose to caution at the first clip, and the end reports it
        assert_eq!(outs[first_clip].level, AlarmLevel::Caution);
        assert_eq!(outs[first_clip].state(), UnitState::Fault);
        assert_eq!(max_level, AlarmLevel::Caution);
        assert!(faults.contains(Faults::CLIPPING));
        assert!(status.faults.contains(Faults::CLIPPING));
        assert_eq!(status.level, AlarmLevel::Caution);
        // not safe from the first clip until one hold (10 s) after the end
        let release = outs.iter().rposition(|o| !o.is_safe()).unwrap() + 1;
        assert!(outs[first_clip..release].iter().all(|o| !o.is_safe()));
        assert_eq!(release as u64, end + 1 + 10 * RATE as u64 - 1);
        assert_eq!(outs[release - 1].level, AlarmLevel::Caution, "level held");
        assert!(msgs.iter().any(
            |m| matches!(m, Message::FaultCleared { sample, cleared, .. }
            if *sample == release as u64 && cleared.contains(Faults::CLIPPING))
        ));
        assert!(outs.last().unwrap().is_safe());
    }

    /// Clipping once the SI has reached the caution threshold: stop at the clipped sample,
    /// although the measured SI has not reached the stop threshold.
    #[test]
    fn clipping_above_the_caution_threshold_is_a_stop() {
        let b = [BridgeSpec {
            freq_hz: 2.0,
            damping: 0.05,
        }];
        let mut c = config(Mode::Deck, b);
        c.full_scale_counts = 1000;
        c.saturation_counts = 1000;
        let mut ev = Evaluator::<N, 1>::new(&c, &flat_table()).unwrap();
        for i in 0..(40.0 * RATE) as usize {
            let t = i as f64 / RATE;
            let amp = if t < 20.0 { 0.25 } else { 5.0 };
            let raw = ((amp * (2.0 * PI * t).sin() / LSB).round() as i32).clamp(-1000, 1000);
            let out = ev.push(raw);
            if out.faults.contains(Faults::CLIPPING) {
                let [caution, stop] = ev.crossings(0).unwrap();
                assert!(caution.is_some(), "caution crossed before the clip");
                assert!(stop.is_none(), "stop not crossed by the measured SI");
                assert_eq!(out.level, AlarmLevel::Stop);
                return;
            }
            while ev.next_message().is_some() {}
        }
        panic!("never clipped");
    }

    /// Caution = stop on `B` ground-mode bridges of one frequency: 2 B alarms in one sample,
    /// every one delivered (the old 8-entry buffer lost two of ten, uncounted).
    fn all_alarms_arrive<const B: usize>() {
        let mut c = config(
            Mode::Ground,
            [BridgeSpec {
                freq_hz: 2.0,
                damping: 0.05,
            }; B],
        );
        c.levels = Levels {
            caution_pf: 0.5,
            stop_pf: 0.5,
        };
        let mut ev = Evaluator::<N, B>::new(&c, &flat_table()).unwrap();
        let mut msgs = Vec::new();
        for i in 0..(55.0 * RATE) as usize {
            ev.push(strong(i, 3.0, FS));
            drain(&mut ev, &mut msgs);
        }
        let alarms = msgs
            .iter()
            .filter(|m| matches!(m, Message::Alarm { .. }))
            .count();
        let statuses = msgs
            .iter()
            .filter(|m| matches!(m, Message::Status(_)))
            .count();
        assert_eq!(alarms, 2 * B);
        assert_eq!(statuses, B);
        assert_eq!(ev.dropped_messages(), 0);
        // never drained: whatever did not fit is counted
        let mut ev = Evaluator::<N, B>::new(&c, &flat_table()).unwrap();
        for i in 0..(55.0 * RATE) as usize {
            ev.push(strong(i, 3.0, FS));
        }
        let mut kept = Vec::new();
        drain(&mut ev, &mut kept);
        // start, 2 B alarms, B statuses, end
        let produced = 1 + 3 * B + 1;
        assert_eq!(kept.len() + ev.dropped_messages() as usize, produced);
        assert_eq!(kept.len(), produced.min(QUEUE_CAPACITY));
    }

    #[test]
    fn five_bridges_caution_equal_stop_lose_no_alarm() {
        all_alarms_arrive::<5>();
    }

    #[test]
    fn the_largest_bridge_count_loses_no_message() {
        all_alarms_arrive::<MAX_BRIDGES>();
    }

    /// The constructors: the mode of their name, saturation at the full scale, and the
    /// documented defaults (caution 0.1, stop 0.5; trigger 0.05 m/s², quiet 10 s, stuck 2 s,
    /// offset 0.2 m/s² over 30 s, hold 10 s), which the default evaluator accepts.
    #[test]
    fn constructors_fill_the_documented_defaults() {
        let d = Config::deck(100.0, 1e-4, 392_266, bridge(2.0));
        let g = Config::ground(100.0, 1e-4, 392_266, [bridge(1.0), bridge(3.0)]);
        assert_eq!(d.mode, Mode::Deck);
        assert_eq!(g.mode, Mode::Ground);
        for (c, sat) in [
            (d.levels, d.saturation_counts),
            (g.levels, g.saturation_counts),
        ] {
            assert_eq!(sat, 392_266);
            assert_eq!((c.caution_pf, c.stop_pf), (0.1, 0.5));
        }
        assert_eq!(d.detector, g.detector);
        let t = d.detector;
        assert_eq!(
            [
                t.trigger_mps2,
                t.quiet_s,
                t.stuck_s,
                t.offset_limit_mps2,
                t.offset_tau_s,
                t.fault_hold_s
            ],
            [0.05, 10.0, 2.0, 0.2, 30.0, 10.0]
        );
        assert_eq!(g.bridges, [bridge(1.0), bridge(3.0)]);
        assert!(DeckEvaluator::new(&d, &flat_table()).is_ok());
        assert!(Evaluator::<N, 2>::new(&g, &flat_table()).is_ok());
    }

    #[test]
    fn saturation_below_full_scale_is_clipping() {
        let b = [BridgeSpec {
            freq_hz: 2.0,
            damping: 0.05,
        }];
        let mut c = config(Mode::Deck, b);
        c.saturation_counts = 15_000;
        let mut ev = Evaluator::<N, 1>::new(&c, &flat_table()).unwrap();
        assert!(!ev.push(14_999).faults.contains(Faults::CLIPPING));
        assert!(ev.push(15_000).faults.contains(Faults::CLIPPING));
        c.saturation_counts = FS + 1;
        assert_eq!(
            Evaluator::<N, 1>::new(&c, &flat_table()).err(),
            Some(Error::InputScaleOutOfRange)
        );
    }

    #[test]
    fn a_frozen_adc_is_not_safe() {
        let mut ev = deck();
        let mut out = ev.push(0);
        for i in 0..(10.0 * RATE) as usize {
            out = ev.push((i % 2) as i32);
        }
        assert!(out.faults.contains(Faults::FROZEN));
        assert!(!out.is_safe());
    }

    /// A 100 Hz stream into an evaluator configured for 200 Hz: the caller's clock shows it.
    #[test]
    fn a_wrong_sample_rate_is_a_fault_when_a_clock_is_reported() {
        for (rate_in, expect) in [(100u64, true), (200, false), (197, false), (190, true)] {
            let mut ev = deck_at(RATE_200);
            let mut out = ev.report_clock(5_000_000);
            for i in 1..=(5 * rate_in) {
                ev.push(noise(i as usize));
                // clock read every 10 samples of the true rate
                if i % 10 == 0 {
                    out = ev.report_clock(5_000_000 + i * 1_000_000 / rate_in);
                }
            }
            assert_eq!(out.faults.contains(Faults::RATE), expect, "{rate_in} Hz");
        }
        let mut ev = deck();
        ev.report_clock(1_000);
        assert!(ev.report_clock(999).faults.contains(Faults::RATE));
    }

    #[test]
    fn thresholds_that_cannot_be_reached_are_refused() {
        let b = [BridgeSpec {
            freq_hz: 2.0,
            damping: 0.05,
        }];
        let mut t = flat_table();
        for e in t.entries.iter_mut() {
            e.ln_alpha = 4.5; // 90 m, inside the table bounds
            e.beta = 3.0;
        }
        let mut c = config(Mode::Deck, b);
        c.levels.stop_pf = 0.99; // 90 m · e^{3 · 2.33} = 9.6e4 m
        assert_eq!(
            Evaluator::<N, 1>::new(&c, &t).err(),
            Some(Error::ThresholdOutOfRange)
        );
        c.levels.stop_pf = 0.5;
        assert!(Evaluator::<N, 1>::new(&c, &t).is_ok());
    }

    #[test]
    fn clipping_and_gaps_are_faults() {
        let mut ev = deck();
        let out = ev.push(i32::MAX);
        assert!(out.faults.contains(Faults::CLIPPING));
        assert!(!out.is_safe());
        let mut ev = deck();
        ev.push(1);
        let out = ev.report_gap(3);
        assert!(out.faults.contains(Faults::GAP));
        assert_eq!(ev.sample_index(), 4);
    }

    #[test]
    fn configuration_errors() {
        let b = [BridgeSpec {
            freq_hz: 2.0,
            damping: 0.05,
        }; 2];
        assert_eq!(
            Evaluator::<N, 2>::new(&config(Mode::Deck, b), &flat_table()).err(),
            Some(Error::DeckModeNeedsOneBridge)
        );
        let mut c = config(Mode::Ground, b);
        c.levels.caution_pf = 0.6;
        assert_eq!(
            Evaluator::<N, 2>::new(&c, &flat_table()).err(),
            Some(Error::AlarmLevelOutOfRange)
        );
        let mut t = flat_table();
        t.entries.pop();
        let c = config(Mode::Ground, b);
        let one = [BridgeSpec {
            freq_hz: 4.0,
            damping: 0.05,
        }];
        assert_eq!(
            Evaluator::<N, 1>::new(&config(Mode::Ground, one), &t).err(),
            Some(Error::FrequencyOutsideTable)
        );
        assert!(Evaluator::<N, 2>::new(&c, &flat_table()).is_ok());
        let mut c = config(Mode::Deck, one);
        c.full_scale_counts = 0;
        assert_eq!(
            Evaluator::<N, 1>::new(&c, &flat_table()).err(),
            Some(Error::InputScaleOutOfRange)
        );
    }

    /// Ground mode on a chirp: each channel's SI equals the f64 SI of the f64 deck signal
    /// within 0.2 %.
    #[test]
    fn ground_mode_matches_float_deck_si() {
        let bridges = [
            BridgeSpec {
                freq_hz: 1.0,
                damping: 0.05,
            },
            BridgeSpec {
                freq_hz: 3.0,
                damping: 0.05,
            },
        ];
        let mut c = config(Mode::Ground, bridges);
        c.detector.trigger_mps2 = LSB; // event from the first non-zero sample
        let mut ev = Evaluator::<N, 2>::new(&c, &flat_table()).unwrap();
        let mut refs = reference_channels(&bridges);
        let mut si_ref = [0.0; 2];
        for i in 0..3000 {
            let t = i as f64 / RATE;
            let ph = 2.0 * PI * (0.3 * t + 0.5 * (4.0 / 30.0) * t * t);
            let raw = (1500.0 * ph.sin() * (1.0 + 0.5 * (0.37 * t).sin())).round() as i32;
            ev.push(raw);
            for (k, (b, bank)) in refs.iter_mut().enumerate() {
                b.step(f64::from(raw) * LSB);
                si_ref[k] = bank.push(b.absolute_acceleration(), i >= 1);
            }
        }
        for (k, &r) in si_ref.iter().enumerate() {
            let si = ev.si_m(k).unwrap();
            assert!((si / r - 1.0).abs() < 2e-3, "bridge {k}: {si} vs {r}");
        }
    }

    /// Two chirps of different rates and phases, counts (a two-component motion).
    fn pair(i: usize) -> (i32, i32) {
        let t = i as f64 / RATE;
        let env = 1.0 + 0.5 * (0.37 * t).sin();
        let p1 = 2.0 * PI * (0.3 * t + 0.5 * (4.0 / 30.0) * t * t);
        let p2 = 2.0 * PI * (0.5 * t + 0.5 * (2.5 / 30.0) * t * t) + 0.7;
        (
            (1500.0 * env * p1.sin()).round() as i32,
            (900.0 * env * p2.sin() + 300.0 * (2.0 * PI * 1.7 * t).sin()).round() as i32,
        )
    }

    /// Per bridge, the f64 bridge filter and the f64 bank of a ground-mode channel.
    fn reference_channels(bridges: &[BridgeSpec]) -> Vec<(ReferenceSdof, RefBank)> {
        bridges
            .iter()
            .map(|b| {
                let e = ExactCoefficients::design(1.0 / b.freq_hz, b.damping, RATE).unwrap();
                (ReferenceSdof::new(e), RefBank::new(RATE))
            })
            .collect()
    }

    fn bridge(f: f64) -> BridgeSpec {
        BridgeSpec {
            freq_hz: f,
            damping: 0.05,
        }
    }

    /// f64 peak of the response vector per period (the RotD100 spectrum) -> SI.
    struct RefVectorBank {
        osc: Vec<(ReferenceSdof, ReferenceSdof)>,
        peak: Vec<f64>,
        w: Vec<f64>,
    }

    impl RefVectorBank {
        fn new(rate: f64) -> Self {
            let p: Vec<f64> = (0..N).map(|i| grid_period(i, N).unwrap()).collect();
            let sdof = |t: f64| {
                ReferenceSdof::new(ExactCoefficients::design(t, SI_DAMPING, rate).unwrap())
            };
            Self {
                osc: p.iter().map(|&t| (sdof(t), sdof(t))).collect(),
                peak: std::vec![0.0; N],
                w: (0..N).map(|i| trapezoid_weight(&p, i)).collect(),
            }
        }

        fn push(&mut self, a1: f64, a2: f64) -> f64 {
            let mut si = 0.0;
            for (((o1, o2), p), w) in self.osc.iter_mut().zip(self.peak.iter_mut()).zip(&self.w) {
                let (x1, x2) = (o1.step(a1), o2.step(a2));
                *p = p.max((x1 * x1 + x2 * x2).sqrt());
                si += w * o1.coefficients.omega * *p;
            }
            si
        }
    }

    /// Ground mode, one sensor, three bridges at their own azimuths: each channel's SI equals
    /// the f64 SI of the f64 deck response to the f64-rotated ground component within 0.2 %
    /// (the bound of the one-component ground test: the rotation adds at most 0.53 LSB).
    #[test]
    fn ground_mode_rotates_each_bridge_to_its_azimuth_like_f64() {
        let bridges = [bridge(1.0), bridge(3.0), bridge(2.0)];
        let az = [30.0, 120.0, -75.0];
        let mut c = config(Mode::Ground, bridges);
        c.detector.trigger_mps2 = LSB;
        let azimuths = az.map(Azimuth::Degrees);
        let mut ev = Evaluator::<N, 3>::new_two_axis(&c, &flat_table(), &azimuths).unwrap();
        let mut refs = reference_channels(&bridges);
        let mut si_ref = [0.0; 3];
        for i in 0..3000 {
            let (a1, a2) = pair(i);
            let out = ev.push2(a1, a2);
            assert!(out.faults.is_empty(), "{:?} at {i}", out.faults);
            for (k, (b, bank)) in refs.iter_mut().enumerate() {
                let th = az[k].to_radians();
                let g = (f64::from(a1) * th.cos() + f64::from(a2) * th.sin()) * LSB;
                b.step(g);
                si_ref[k] = bank.push(b.absolute_acceleration(), i >= 1);
            }
        }
        for (k, &r) in si_ref.iter().enumerate() {
            let si = ev.si_m(k).unwrap();
            assert!((si / r - 1.0).abs() < 2e-3, "bridge {k}: {si} vs {r}");
        }
        // the channels differ: the azimuth is applied, not ignored
        assert!((si_ref[0] / si_ref[1] - 1.0).abs() > 0.05);
    }

    /// Deck mode: a motion polarised along 40° gives, at azimuth 40°, the SI of the same
    /// motion fed as one component (within 0.2 %), and at 130° (across it) almost nothing.
    #[test]
    fn deck_mode_rotation_recovers_a_polarised_motion() {
        let run = |az: Option<f64>| {
            let mut c = config(Mode::Deck, [bridge(2.0)]);
            c.detector.trigger_mps2 = LSB;
            let mut ev = match az {
                Some(a) => {
                    Evaluator::<N, 1>::new_two_axis(&c, &flat_table(), &[Azimuth::Degrees(a)])
                        .unwrap()
                }
                None => Evaluator::<N, 1>::new(&c, &flat_table()).unwrap(),
            };
            let th = 40f64.to_radians();
            for i in 0..3000 {
                let s = f64::from(pair(i).0);
                let (a1, a2) = ((s * th.cos()).round(), (s * th.sin()).round());
                if az.is_some() {
                    ev.push2(a1 as i32, a2 as i32);
                } else {
                    ev.push(s as i32);
                }
            }
            ev.si_m(0).unwrap()
        };
        let one = run(None);
        let along = run(Some(40.0));
        let across = run(Some(130.0));
        assert!((along / one - 1.0).abs() < 2e-3, "{along} vs {one}");
        // what is left across is the rounding of the two components to counts (±0.5 count)
        assert!(across < 2e-3 * one, "{across} vs {one}");
    }

    /// Unknown azimuth: the peak-vector SI bounds the SI at every azimuth (0..180° in 7.5°
    /// steps; within the fixed-point bound 0.1 % of each of the two), equals the f64 RotD100
    /// SI within 0.2 %, and the larger of the two axes is not a bound (the same motion on both
    /// axes is √2 larger at 45°).
    #[test]
    fn unknown_azimuth_bounds_every_azimuth_and_the_larger_axis_does_not() {
        let eval = |az: Azimuth, sig: &dyn Fn(usize) -> (i32, i32)| {
            let mut c = config(Mode::Deck, [bridge(2.0)]);
            c.detector.trigger_mps2 = LSB;
            let mut ev = Evaluator::<N, 1>::new_two_axis(&c, &flat_table(), &[az]).unwrap();
            for i in 0..3000 {
                let (a1, a2) = sig(i);
                ev.push2(a1, a2);
            }
            ev.si_m(0).unwrap()
        };
        let si_vec = eval(Azimuth::Unknown, &pair);
        let mut reference = RefVectorBank::new(RATE);
        let mut si_rot100 = 0.0;
        for i in 0..3000 {
            let (a1, a2) = pair(i);
            si_rot100 = reference.push(f64::from(a1) * LSB, f64::from(a2) * LSB);
        }
        assert!(
            (si_vec / si_rot100 - 1.0).abs() < 2e-3,
            "{si_vec} vs {si_rot100}"
        );
        let mut worst = 0.0f64;
        for k in 0..24 {
            let si = eval(Azimuth::Degrees(7.5 * f64::from(k)), &pair);
            assert!(
                si <= si_vec * (1.0 + 2e-3),
                "{}°: {si} > {si_vec}",
                7.5 * f64::from(k)
            );
            worst = worst.max(si);
        }
        // per period the worst azimuth differs: SI_vec is at least the worst single azimuth
        assert!(si_vec >= worst * (1.0 - 2e-3));
        // in phase on both axes: 45° is √2 above either axis, and the vector bound holds
        let same = |i: usize| (pair(i).0, pair(i).0);
        let (s0, s90, s45) = (
            eval(Azimuth::Degrees(0.0), &same),
            eval(Azimuth::Degrees(90.0), &same),
            eval(Azimuth::Degrees(45.0), &same),
        );
        assert!(s45 > 1.41 * s0.max(s90), "{s45} vs {s0}, {s90}");
        assert!(eval(Azimuth::Unknown, &same) >= s45 * (1.0 - 2e-3));
    }

    #[test]
    fn bad_azimuths_are_refused_and_mismatched_pushes_are_faults() {
        let c = config(Mode::Deck, [bridge(2.0)]);
        assert_eq!(
            Evaluator::<N, 1>::new_two_axis(&c, &flat_table(), &[Azimuth::Degrees(f64::NAN)]).err(),
            Some(Error::AzimuthOutOfRange)
        );
        let mut two =
            Evaluator::<N, 1>::new_two_axis(&c, &flat_table(), &[Azimuth::Degrees(0.0)]).unwrap();
        assert!(two.push2(1, -1).faults.is_empty());
        let out = two.push(1);
        assert!(out.faults.contains(Faults::AXES) && !out.is_safe());
        let mut one = deck();
        assert!(one.push(1).faults.is_empty());
        assert!(one.push2(1, 1).faults.contains(Faults::AXES));
        let mut raised = false;
        while let Some(m) = one.next_message() {
            raised |= matches!(m, Message::Fault { raised, .. } if raised.contains(Faults::AXES));
        }
        assert!(raised);
    }

    /// A stuck or clipped second component is a fault although the first is alive.
    #[test]
    fn each_component_is_checked() {
        let c = config(Mode::Deck, [bridge(2.0)]);
        let mut ev =
            Evaluator::<N, 1>::new_two_axis(&c, &flat_table(), &[Azimuth::Degrees(0.0)]).unwrap();
        let mut out = ev.push2(0, 3);
        for i in 0..250 {
            out = ev.push2(noise(i), 5);
        }
        assert!(out.faults.contains(Faults::STUCK), "{:?}", out.faults);
        let mut ev =
            Evaluator::<N, 1>::new_two_axis(&c, &flat_table(), &[Azimuth::Degrees(0.0)]).unwrap();
        // axis 2 clips; the transverse direction is axis 1, which sees none of it
        assert!(ev.push2(1, FS).faults.contains(Faults::CLIPPING));
    }

    /// Heartbeats every second at 100 Hz: after samples 99, 199, ...; each round is the time
    /// base then one heartbeat per channel, with the level, faults, SI and p_f = Φ(ln(SI/α)/β).
    #[test]
    fn heartbeats_come_every_period_with_the_channel_state() {
        let c = config(Mode::Ground, [bridge(1.0), bridge(2.0)]);
        let mut ev = Evaluator::<N, 2>::new(&c, &flat_table()).unwrap();
        ev.set_heartbeat(100);
        let t0 = 1_800_000_000_000_000u64;
        ev.set_time_base(t0);
        let mut first = Vec::new();
        drain(&mut ev, &mut first);
        assert_eq!(
            first,
            [Message::TimeBase {
                sample: 0,
                utc_us: t0,
                rate_mhz: 100_000,
                version: 3,
            }]
        );
        let mut msgs = Vec::new();
        let mut outs = Vec::new();
        for i in 0..(20.0 * RATE) as usize + 50 {
            outs.push(ev.push(strong(i, 0.6, FS)));
            let si = [ev.si_m(0).unwrap(), ev.si_m(1).unwrap()];
            while let Some(m) = ev.next_message() {
                msgs.push((m, si));
            }
        }
        let beats: Vec<_> = msgs
            .iter()
            .filter_map(|(m, si)| match *m {
                Message::Heartbeat {
                    sample,
                    channel,
                    level,
                    faults,
                    in_event,
                    si_m,
                    p_f,
                    dropped,
                } => Some((
                    sample, channel, level, faults, in_event, si_m, p_f, dropped, *si,
                )),
                _ => None,
            })
            .collect();
        assert_eq!(beats.len(), 2 * 20, "two channels, 20 rounds");
        for (k, b) in beats.iter().enumerate() {
            let (sample, channel, level, faults, in_event, si_m, p_f, dropped, si) = *b;
            assert_eq!(sample, 100 * (k as u64 / 2) + 99);
            assert_eq!(channel as usize, k % 2);
            let o = outs[sample as usize];
            assert_eq!((faults, in_event), (o.faults, o.in_event));
            assert!(level <= o.level);
            assert_eq!(dropped, 0);
            let s = si[channel as usize];
            assert_eq!(si_m, s as f32);
            let expect = if s > 0.0 {
                normal_cdf_test((s / ALPHA).ln() / BETA)
            } else {
                0.0
            };
            assert!((f64::from(p_f) - expect).abs() < 1e-4, "{p_f} vs {expect}");
        }
        // an event ran (5..15 s) with a growing SI: the heartbeats show it
        assert!(beats.iter().any(|b| b.4 && b.5 > 0.0));
        // every round starts with the time base
        let rounds = msgs
            .iter()
            .filter(
                |(m, _)| matches!(m, Message::TimeBase { sample: 0, utc_us, .. } if *utc_us == t0),
            )
            .count();
        assert_eq!(rounds, 20);
        for (i, (m, _)) in msgs.iter().enumerate() {
            if let Message::Heartbeat { channel: 0, .. } = m {
                assert!(matches!(msgs[i - 1].0, Message::TimeBase { .. }));
            }
        }
    }

    /// Φ by the Abramowitz-Stegun 7.1.26 erf (|error| < 1.5e-7), independent of the crate's.
    fn normal_cdf_test(z: f64) -> f64 {
        let x = z.abs() / std::f64::consts::SQRT_2;
        let t = 1.0 / (1.0 + 0.327_591_1 * x);
        let poly = t
            * (0.254_829_592
                + t * (-0.284_496_736
                    + t * (1.421_413_741 + t * (-1.453_152_027 + t * 1.061_405_429))));
        let erf = 1.0 - poly * (-x * x).exp();
        if z >= 0.0 {
            0.5 * (1.0 + erf)
        } else {
            0.5 * (1.0 - erf)
        }
    }

    /// A gap that spans heartbeats gives one round at its end (the unit is alive, GAP set).
    #[test]
    fn a_gap_across_a_heartbeat_gives_a_round_with_the_gap_fault() {
        let mut ev = deck();
        ev.set_heartbeat(10);
        for i in 0..5 {
            ev.push(noise(i));
        }
        ev.report_gap(30);
        let mut msgs = Vec::new();
        drain(&mut ev, &mut msgs);
        let beats: Vec<_> = msgs
            .iter()
            .filter_map(|m| match *m {
                Message::Heartbeat { sample, faults, .. } => Some((sample, faults)),
                _ => None,
            })
            .collect();
        assert_eq!(beats.len(), 1);
        assert_eq!(beats[0].0, 34, "the gap's last sample");
        assert!(beats[0].1.contains(Faults::GAP));
        // 35 samples counted: the next round after 5 more
        for i in 0..4 {
            ev.push(noise(i));
        }
        drain(&mut ev, &mut msgs);
        let n = msgs
            .iter()
            .filter(|m| matches!(m, Message::Heartbeat { .. }))
            .count();
        assert_eq!(n, 1);
        ev.push(0);
        drain(&mut ev, &mut msgs);
        let n = msgs
            .iter()
            .filter(|m| matches!(m, Message::Heartbeat { .. }))
            .count();
        assert_eq!(n, 2);
    }

    /// The largest bridge count, caution = stop (every alarm at one sample) and a heartbeat
    /// round every sample, with a clock report and a time base on top: nothing is dropped
    /// when the caller drains after every call. The former 36-message queue dropped
    /// (2 · 16 alarms + start + a round of 17 at one sample exceed it).
    #[test]
    fn heartbeats_every_sample_with_the_most_bridges_lose_no_message() {
        const B: usize = MAX_BRIDGES;
        let mut c = config(Mode::Ground, [bridge(2.0); B]);
        c.levels = Levels {
            caution_pf: 0.5,
            stop_pf: 0.5,
        };
        let mut ev = Evaluator::<N, B>::new(&c, &flat_table()).unwrap();
        ev.set_heartbeat(1);
        let n = (55.0 * RATE) as usize;
        let mut msgs = Vec::new();
        let mut most = 0usize;
        for i in 0..n {
            if i % 100 == 0 {
                ev.set_time_base(1_000_000 * i as u64);
                ev.report_clock(10_000 * i as u64);
            }
            let out = ev.push(strong(i, 3.0, FS));
            most = most.max(usize::from(out.pending));
            drain(&mut ev, &mut msgs);
        }
        assert_eq!(ev.dropped_messages(), 0);
        let count = |f: &dyn Fn(&Message) -> bool| msgs.iter().filter(|m| f(m)).count();
        assert_eq!(count(&|m| matches!(m, Message::Alarm { .. })), 2 * B);
        assert_eq!(count(&|m| matches!(m, Message::Heartbeat { .. })), n * B);
        assert!(most > 2 * B + 4, "the busiest sample queued {most}");
        assert!(most <= QUEUE_CAPACITY);
        // never drained: what did not fit is counted, and the heartbeats carry the count
        let mut ev = Evaluator::<N, B>::new(&c, &flat_table()).unwrap();
        ev.set_heartbeat(1);
        for i in 0..n {
            ev.push(strong(i, 3.0, FS));
        }
        let mut kept = Vec::new();
        drain(&mut ev, &mut kept);
        let produced = 1 + 3 * B + 1 + n * B;
        assert_eq!(kept.len() + ev.dropped_messages() as usize, produced);
        assert_eq!(kept.len(), QUEUE_CAPACITY);
        assert!(kept
            .iter()
            .any(|m| matches!(m, Message::Heartbeat { dropped, .. } if *dropped > 0)));
    }
}
