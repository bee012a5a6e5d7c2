//! Replay of a ground motion through `firmware_core` exactly as a device would run it.
//!
//! ```text
//! record a_g(t) (m/s², any reader, optional PGA scaling)
//!   deck mode:   -> bridge SDOF (f64, native dt) -> absolute deck acceleration a_d(t)
//!   ground mode: -> a_g(t) itself (the evaluator's fixed-point bridge filter makes a_d)
//!   -> linear resampling to the device rate (no anti-alias filter: see Record::resampled)
//!   -> quiet tail of -1, 0, +1 counts (deterministic sensor noise) so the event can end
//!   -> sensor: counts = clamp(round(a / lsb), ±full scale), full scale = floor(clip / lsb)
//!   -> Evaluator::push per sample, queue drained after every sample, each message
//!      COBS-framed into the byte stream a device would send
//!   -> the stream decoded back (crate::products::decode) into the alarm timeline
//! ```
//!
//! The per-sample running SI and p_f of the plot and CSV come from the evaluator's own
//! accessors ([`Evaluator::si_m`], [`Evaluator::probability`]); the timeline comes only from the
//! decoded frames, as a gateway would see it.
//!
//! Checked end to end (`.ci/e2e-ffi.sh`, `.ci/e2e-m4.sh`): the frame stream of this replay is
//! byte-identical to that of the C example linked against `firmware_ffi` and to that of the
//! Cortex-M4F example under QEMU, for the same counts and table (Kobe NIS000 at 4 m/s², 2.9 Hz,
//! deck and ground mode, 100 Hz).
//!
//! Sensor emulation: `lsb` (m/s² per count, `--counts-scale`) sets the resolution, `clip` (m/s²,
//! `--clip`) the range. A coarse LSB makes a quiet signal stick to one count (`stuck` fault), a
//! low clip level clips the strong motion (`clipping` fault, SI then a lower bound).
//!
//! # Two horizontal components ([`replay_pair`])
//!
//! The record and the other horizontal component of its pair (same station and event; in a
//! `MANIFEST.csv` the two rows with the same `No`), with the azimuths of their axes (degrees
//! clockwise from north; PEER NGA names end in them, `NIS000`, `NIS090`), and the azimuth `θ`
//! of the bridge's transverse direction. The pair is made right-handed (axis 2 = axis 1 +
//! 90°; a pair given as axis 1 - 90° has its second component negated), both are scaled by
//! the factor that scales the record to `--pga`, and the sensor is aligned with the pair's
//! axes:
//!
//! ```text
//! ground mode: sensor axes = the pair; the evaluator rotates by φ = θ - az1 (or, azimuth
//!              unknown, evaluates the peak response vector, firmware_core::axes)
//! deck mode:   ground transverse g_T = a1 cos φ + a2 sin φ -> bridge SDOF (f64) -> deck d_T;
//!              along the bridge the deck moves with the ground (d_L = -a1 sin φ + a2 cos φ,
//!              the decoupled bridge model is lateral only); the sensor on the deck, aligned
//!              with the pair's axes, reads s1 = d_T cos φ - d_L sin φ, s2 = d_T sin φ + d_L cos φ,
//!              and the evaluator rotates back by φ (its orientation on the deck)
//! ```
//!
//! # Time and liveness
//!
//! `start_utc_us` sets the evaluator's time base before the first sample (a `TimeBase`
//! frame, repeated with every heartbeat round); `heartbeat_samples` > 0 makes it send a
//! heartbeat round every that many samples. Both default to off, and the frame stream is then
//! that of the one-component replay above, byte for byte.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use firmware_core::alarm::{DetectorConfig, Levels};
use firmware_core::evaluator::{DEFAULT_FULL_SCALE_COUNTS, DEFAULT_LSB_MPS2, DEFAULT_RATE_HZ};
use firmware_core::message::{self, MAX_FRAME};
use firmware_core::{
    AlarmLevel, Azimuth, BridgeSpec, Config, Evaluator, Faults, Fragility, Message, Mode, Table,
    DEFAULT_PERIODS,
};

use crate::bridge::{self, Sdof};
use crate::products::decode::{self, Frame};
use crate::records::Record;

/// Where the campaign writes the baked table, relative to the workspace root.
pub const BUILTIN_TABLE: &str = "tables/derailment_fragility.drft";

/// Largest full scale the evaluator accepts, counts (2^26).
pub const MAX_FULL_SCALE: i32 = 1 << 26;

/// Why a replay failed.
#[derive(Debug, thiserror::Error)]
pub enum ReplayError {
    /// No table was given and no baked table exists.
    #[error("no fragility table: {BUILTIN_TABLE} does not exist yet (the campaign writes it); pass --table FILE")]
    NoBuiltinTable,
    /// The table file could not be read.
    #[error("cannot read the table {path}")]
    ReadTable {
        /// Table file.
        path: PathBuf,
        /// I/O error.
        source: std::io::Error,
    },
    /// firmware_core refused the table bytes.
    #[error("table {path} refused by firmware_core: {reason}")]
    Table {
        /// Table file.
        path: PathBuf,
        /// Reason.
        reason: firmware_core::Error,
    },
    /// firmware_core refused the configuration.
    #[error("evaluator configuration refused by firmware_core: {reason}")]
    Config {
        /// Reason.
        reason: firmware_core::Error,
    },
    /// The sensor model is out of range.
    #[error("sensor: lsb {lsb_mps2} m/s2 and clip {clip_mps2} m/s2 give a full scale of {counts} counts (needs 1..=2^26)")]
    Sensor {
        /// LSB, m/s².
        lsb_mps2: f64,
        /// Clip level, m/s².
        clip_mps2: f64,
        /// Resulting full scale, counts.
        counts: f64,
    },
    /// A setting outside the bounds a replay accepts.
    #[error("{what} = {value} is outside {lo} ..= {hi}")]
    Bounds {
        /// The setting.
        what: String,
        /// Value given.
        value: f64,
        /// Smallest accepted value.
        lo: f64,
        /// Largest accepted value.
        hi: f64,
    },
    /// The record is empty.
    #[error("record {name} has no samples")]
    EmptyRecord {
        /// Record name.
        name: String,
    },
    /// The two components' axes are not perpendicular.
    #[error("the components' axes at {az1} and {az2} degrees are not perpendicular (a horizontal pair is 90 degrees apart)")]
    NotPerpendicular {
        /// Azimuth of axis 1, degrees.
        az1: f64,
        /// Azimuth of axis 2, degrees.
        az2: f64,
    },
    /// The two components have different time steps.
    #[error("the components {a} (dt {dt_a} s) and {b} (dt {dt_b} s) have different time steps")]
    PairTimeStep {
        /// First record.
        a: String,
        /// Its dt.
        dt_a: f64,
        /// Second record.
        b: String,
        /// Its dt.
        dt_b: f64,
    },
    /// An option value that does not parse.
    #[error("{option} = '{value}': expected {expected}")]
    Argument {
        /// The option.
        option: &'static str,
        /// Value given.
        value: String,
        /// What it should be.
        expected: &'static str,
    },
    /// The other component of a pair could not be found.
    #[error("no pair for {record}: {reason}")]
    NoPair {
        /// The record.
        record: String,
        /// Why.
        reason: String,
    },
    /// Deck mode with an unknown azimuth.
    #[error("deck mode computes the deck's motion, which needs the bridge's azimuth: give --azimuth in degrees (an unknown azimuth is for ground mode)")]
    DeckNeedsAzimuth,
    /// A message could not be framed (cannot happen with firmware_core's MAX_FRAME).
    #[error("message at sample {sample} does not fit a frame: {reason}")]
    Frame {
        /// Sample index.
        sample: u64,
        /// Reason.
        reason: firmware_core::Error,
    },
}

/// The emulated sensor: resolution and range.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sensor {
    /// m/s² per count.
    pub lsb_mps2: f64,
    /// Full scale, counts; `|counts| >= full scale` is clipping.
    pub full_scale_counts: i32,
}

impl Sensor {
    /// From the LSB (m/s² per count) and the clip level (m/s²): full scale = floor(clip/lsb).
    pub fn new(lsb_mps2: f64, clip_mps2: f64) -> Result<Sensor, ReplayError> {
        // a hair above 1 so that an exact ratio (39.2266 / 1e-4) is not lost to rounding
        let counts = (clip_mps2 / lsb_mps2 * (1.0 + 1e-12)).floor();
        let ok = lsb_mps2.is_finite()
            && lsb_mps2 > 0.0
            && counts.is_finite()
            && (1.0..=f64::from(MAX_FULL_SCALE)).contains(&counts);
        if !ok {
            return Err(ReplayError::Sensor {
                lsb_mps2,
                clip_mps2,
                counts,
            });
        }
        Ok(Sensor {
            lsb_mps2,
            full_scale_counts: counts as i32,
        })
    }

    /// `clamp(round(a / lsb), ±full scale)`, counts.
    pub fn counts(&self, a_mps2: f64) -> i32 {
        let fs = f64::from(self.full_scale_counts);
        (a_mps2 / self.lsb_mps2).round().clamp(-fs, fs) as i32
    }
}

/// Everything a replay needs besides the record and the table.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReplayConfig {
    /// Device sample rate, Hz (50..=1000).
    pub rate_hz: f64,
    /// Deck sensor (the generator computes the deck motion) or ground sensor (the evaluator
    /// filters through its bridge).
    pub mode: Mode,
    /// The bridge.
    pub bridge: BridgeSpec,
    /// The sensor.
    pub sensor: Sensor,
    /// p_f alarm levels.
    pub levels: Levels,
    /// Event and fault detection.
    pub detector: DetectorConfig,
    /// Quiet tail appended after the record, s (-1, 0, +1 counts, a live sensor's noise).
    /// With an LSB at or above the trigger that noise keeps the event alive, as it would on a
    /// device so configured.
    pub tail_s: f64,
    /// UTC of the first sample, µs since the Unix epoch (the evaluator's time base); `None`
    /// sends no time base.
    pub start_utc_us: Option<u64>,
    /// Heartbeat period, samples (0: no heartbeats).
    pub heartbeat_samples: u32,
}

/// Default clip level of the sensor, m/s²: 4 g, firmware_core's default full scale
/// ([`DEFAULT_FULL_SCALE_COUNTS`]) at its default LSB.
pub const DEFAULT_CLIP_MPS2: f64 = 39.2266;

/// The quiet tail after the record, s, for a quiet time `quiet_s`: one second longer, so that
/// the event ends inside the replay.
pub fn default_tail_s(quiet_s: f64) -> f64 {
    quiet_s + 1.0
}

impl ReplayConfig {
    /// Defaults of `generator device replay`, firmware_core's ([`DEFAULT_RATE_HZ`],
    /// [`DEFAULT_LSB_MPS2`], [`DEFAULT_FULL_SCALE_COUNTS`], [`Levels::default`],
    /// [`DetectorConfig::default`]): 100 Hz, LSB 1e-4 m/s², 392 266 counts (4 g), caution 0.1,
    /// stop 0.5, trigger 0.05 m/s², quiet 10 s, stuck 2 s, offset limit 0.2 m/s² with a 30 s
    /// running mean; tail 11 s.
    pub fn defaults(mode: Mode, freq_hz: f64, damping: f64) -> ReplayConfig {
        let detector = DetectorConfig::default();
        ReplayConfig {
            rate_hz: DEFAULT_RATE_HZ,
            mode,
            bridge: BridgeSpec { freq_hz, damping },
            sensor: Sensor {
                lsb_mps2: DEFAULT_LSB_MPS2,
                full_scale_counts: DEFAULT_FULL_SCALE_COUNTS,
            },
            levels: Levels::default(),
            detector,
            tail_s: default_tail_s(detector.quiet_s),
            start_utc_us: None,
            heartbeat_samples: 0,
        }
    }

    /// The evaluator configuration.
    pub fn evaluator_config(&self) -> Config<1> {
        let s = self.sensor;
        let mut c = Config::new(
            self.mode,
            self.rate_hz,
            s.lsb_mps2,
            s.full_scale_counts,
            [self.bridge],
        );
        c.levels = self.levels;
        c.detector = self.detector;
        c
    }
}

/// Result of a replay, one entry per device sample in the per-sample vectors.
#[derive(Debug, Clone)]
pub struct Replay {
    /// Device rate, Hz.
    pub rate_hz: f64,
    /// Samples of the record (the rest is the quiet tail).
    pub record_samples: usize,
    /// The signal the sensor sees (deck or ground acceleration), m/s², before quantisation.
    pub input_mps2: Vec<f64>,
    /// The sensor counts pushed (axis 1 with two components).
    pub counts: Vec<i32>,
    /// Axis-2 counts (two components), else empty.
    pub counts2: Vec<i32>,
    /// Running SI after each sample, m.
    pub si_m: Vec<f64>,
    /// p_f at the running SI after each sample.
    pub p_f: Vec<f64>,
    /// Level after each sample.
    pub level: Vec<AlarmLevel>,
    /// Faults after each sample.
    pub faults: Vec<Faults>,
    /// The byte stream the device sent (COBS frames).
    pub frames: Vec<u8>,
    /// The stream decoded back.
    pub decoded: Vec<Frame>,
    /// SI thresholds of caution and stop, m (integer thresholds of the evaluator, in m).
    pub thresholds_m: [f64; 2],
    /// α, β at the bridge frequency.
    pub fragility: Fragility,
    /// Messages the evaluator's queue dropped.
    pub dropped: u32,
}

/// Lowest device sample rate a replay accepts (Hz).
pub const MIN_RATE_HZ: f64 = 50.0;
/// Highest device sample rate a replay accepts (Hz): strong-motion accelerometers sample at
/// 100-1000 Hz.
pub const MAX_RATE_HZ: f64 = 1000.0;
/// Longest quiet time, stuck time or quiet tail a replay accepts (s): ten minutes, far beyond
/// any event-detection setting, and a bound on the samples the tail adds.
pub const MAX_TIME_S: f64 = 600.0;

/// Checks a configuration before any signal is built: the rate and the tail in their bounds,
/// and the evaluator configuration as firmware_core validates it with `table`.
pub fn check_config(cfg: &ReplayConfig, table: &Table) -> Result<(), ReplayError> {
    let bad = |what: &str, value: f64, lo: f64, hi: f64| {
        Err(ReplayError::Bounds {
            what: what.to_string(),
            value,
            lo,
            hi,
        })
    };
    if !(MIN_RATE_HZ..=MAX_RATE_HZ).contains(&cfg.rate_hz) {
        return bad("sample rate (Hz)", cfg.rate_hz, MIN_RATE_HZ, MAX_RATE_HZ);
    }
    if !(0.0..=MAX_TIME_S).contains(&cfg.tail_s) {
        return bad("quiet tail (s)", cfg.tail_s, 0.0, MAX_TIME_S);
    }
    Evaluator::<DEFAULT_PERIODS, 1>::new(&cfg.evaluator_config(), table)
        .map(|_| ())
        .map_err(|reason| ReplayError::Config { reason })
}

/// Reads and decodes a table; `None` takes [`BUILTIN_TABLE`] from the working directory or
/// from the workspace this binary was built in.
pub fn load_table(path: Option<&Path>) -> Result<(Table, PathBuf), ReplayError> {
    let path = match path {
        Some(p) => p.to_path_buf(),
        None => {
            let here = PathBuf::from(BUILTIN_TABLE);
            let built = Path::new(env!("CARGO_MANIFEST_DIR"))
                .join("..")
                .join(BUILTIN_TABLE);
            if here.is_file() {
                here
            } else if built.is_file() {
                built
            } else {
                return Err(ReplayError::NoBuiltinTable);
            }
        }
    };
    let bytes = std::fs::read(&path).map_err(|source| ReplayError::ReadTable {
        path: path.clone(),
        source,
    })?;
    let t = Table::decode(&bytes).map_err(|reason| ReplayError::Table {
        path: path.clone(),
        reason,
    })?;
    Ok((t, path))
}

/// The signal the sensor sees at the device rate, m/s²: the absolute deck acceleration of the
/// f64 bridge SDOF (deck mode, computed at the record's own dt, then resampled) or the ground
/// acceleration (ground mode).
pub fn sensor_signal(record: &Record, cfg: &ReplayConfig) -> Vec<f64> {
    let native = match cfg.mode {
        Mode::Deck => {
            let sdof = Sdof::from_frequency(cfg.bridge.freq_hz, cfg.bridge.damping);
            let d = bridge::deck_motion(&sdof, &record.acc, record.dt);
            Record::new(record.name.clone(), record.dt, d.lateral_acc)
        }
        Mode::Ground => record.clone(),
    };
    let dt = 1.0 / cfg.rate_hz;
    if ((native.dt - dt) / dt).abs() < 1e-9 {
        native.acc
    } else {
        native.resampled(dt).acc
    }
}

/// Streams `counts` through a fresh evaluator as a device does: `push`, then drain every
/// queued message into a COBS frame; finally decodes the frame stream.
pub fn replay_counts(
    counts: &[i32],
    record_samples: usize,
    input_mps2: Vec<f64>,
    cfg: &ReplayConfig,
    table: &Table,
) -> Result<Replay, ReplayError> {
    replay_stream(counts, None, record_samples, input_mps2, cfg, table)
}

/// The evaluator a device runs with `cfg`: one component (`second` = `None`) or two with the
/// bridge's azimuth relative to axis 1, and `cfg`'s heartbeat period. The time base is left
/// to the caller (a replay knows it up front, a gateway at the first record).
pub fn device_evaluator(
    cfg: &ReplayConfig,
    table: &Table,
    second: Option<Azimuth>,
) -> Result<Evaluator<DEFAULT_PERIODS, 1>, ReplayError> {
    let ecfg = cfg.evaluator_config();
    let mut ev = match second {
        None => Evaluator::<DEFAULT_PERIODS, 1>::new(&ecfg, table),
        Some(az) => Evaluator::<DEFAULT_PERIODS, 1>::new_two_axis(&ecfg, table, &[az]),
    }
    .map_err(|reason| ReplayError::Config { reason })?;
    ev.set_heartbeat(cfg.heartbeat_samples);
    Ok(ev)
}

/// Streams one component (`second` = `None`, [`Evaluator::push`]) or two (the second
/// component's counts and the channel's azimuth, [`Evaluator::push2`]) through a fresh
/// evaluator as a device does, with the time base and heartbeats of `cfg`.
pub fn replay_stream(
    counts: &[i32],
    second: Option<(&[i32], Azimuth)>,
    record_samples: usize,
    input_mps2: Vec<f64>,
    cfg: &ReplayConfig,
    table: &Table,
) -> Result<Replay, ReplayError> {
    let mut ev = device_evaluator(cfg, table, second.map(|(_, az)| az))?;
    if let Some(t) = cfg.start_utc_us {
        ev.set_time_base(t);
    }
    let n = counts.len();
    let mut r = Replay {
        rate_hz: cfg.rate_hz,
        record_samples,
        input_mps2,
        counts: counts.to_vec(),
        counts2: second.map(|(c, _)| c.to_vec()).unwrap_or_default(),
        si_m: Vec::with_capacity(n),
        p_f: Vec::with_capacity(n),
        level: Vec::with_capacity(n),
        faults: Vec::with_capacity(n),
        frames: Vec::new(),
        decoded: Vec::new(),
        thresholds_m: ev.thresholds_m(0).unwrap_or([f64::NAN; 2]),
        fragility: ev.fragility(0).unwrap_or(Fragility {
            ln_alpha: f64::NAN,
            beta: f64::NAN,
        }),
        dropped: 0,
    };
    let mut buf = [0u8; MAX_FRAME];
    while let Some(m) = ev.next_message() {
        let k = message::encode(&m, &mut buf)
            .map_err(|reason| ReplayError::Frame { sample: 0, reason })?;
        r.frames.extend_from_slice(&buf[..k]);
    }
    for (i, &c) in counts.iter().enumerate() {
        let out = match second {
            None => ev.push(c),
            Some((c2, _)) => ev.push2(c, c2.get(i).copied().unwrap_or(0)),
        };
        r.si_m.push(ev.si_m(0).unwrap_or(f64::NAN));
        r.p_f.push(ev.probability(0).unwrap_or(f64::NAN));
        r.level.push(out.level);
        r.faults.push(out.faults);
        while let Some(m) = ev.next_message() {
            let k = message::encode(&m, &mut buf).map_err(|reason| ReplayError::Frame {
                sample: ev.sample_index(),
                reason,
            })?;
            r.frames.extend_from_slice(&buf[..k]);
        }
    }
    r.dropped = ev.dropped_messages();
    r.decoded = decode::decode_frames(&r.frames).0;
    Ok(r)
}

/// Count `i` of the quiet tail: -1, 0 or +1 from a fixed xorshift32 sequence, a live
/// sensor's noise. Not periodic: an exact ±1 toggle is what a frozen ADC sends, and the
/// evaluator flags it.
pub fn tail_noise(i: usize) -> i32 {
    let mut x = (i as u32).wrapping_mul(0x9E37_79B9) ^ 0x5BD1_E995;
    x ^= x << 13;
    x ^= x >> 17;
    x ^= x << 5;
    (x % 3) as i32 - 1
}

/// Deck or ground signal at the device rate, the quiet tail, the sensor, the evaluator.
pub fn replay_record(
    record: &Record,
    cfg: &ReplayConfig,
    table: &Table,
) -> Result<Replay, ReplayError> {
    if record.is_empty() {
        return Err(ReplayError::EmptyRecord {
            name: record.name.clone(),
        });
    }
    check_config(cfg, table)?;
    let mut input = sensor_signal(record, cfg);
    let record_samples = input.len();
    let mut counts: Vec<i32> = input.iter().map(|&a| cfg.sensor.counts(a)).collect();
    let tail = (cfg.tail_s * cfg.rate_hz).round().max(0.0) as usize;
    for i in 0..tail {
        let c = tail_noise(i);
        counts.push(c);
        input.push(f64::from(c) * cfg.sensor.lsb_mps2);
    }
    replay_counts(&counts, record_samples, input, cfg, table)
}

/// Azimuth of a component's axis from its name: the number its name ends in (PEER NGA
/// names, `RSN1111_KOBE_NIS090` -> 90), if 0..=360.
pub fn component_azimuth(name: &str) -> Option<f64> {
    let digits: String = name
        .chars()
        .rev()
        .take_while(|c| c.is_ascii_digit())
        .collect::<Vec<_>>()
        .into_iter()
        .rev()
        .collect();
    if digits.is_empty() || digits.len() > 3 {
        return None;
    }
    let v: f64 = digits.parse().ok()?;
    (v <= 360.0).then_some(v)
}

/// The bridge's transverse direction for a two-component replay.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PairAxes {
    /// Azimuth of the record's axis (component 1), degrees clockwise from north.
    pub az1: f64,
    /// Azimuth of the second component's axis, degrees.
    pub az2: f64,
    /// Azimuth of the bridge's transverse direction, degrees; `None`: unknown (ground mode).
    pub bridge: Option<f64>,
}

/// Two horizontal components (module docs): the sensor's two signals at the device rate, the
/// quiet tail on both, the sensor, the evaluator with `push2`.
pub fn replay_pair(
    rec1: &Record,
    rec2: &Record,
    axes: PairAxes,
    cfg: &ReplayConfig,
    table: &Table,
) -> Result<Replay, ReplayError> {
    for r in [rec1, rec2] {
        if r.is_empty() {
            return Err(ReplayError::EmptyRecord {
                name: r.name.clone(),
            });
        }
    }
    if ((rec1.dt - rec2.dt) / rec1.dt).abs() > 1e-9 {
        return Err(ReplayError::PairTimeStep {
            a: rec1.name.clone(),
            dt_a: rec1.dt,
            b: rec2.name.clone(),
            dt_b: rec2.dt,
        });
    }
    check_config(cfg, table)?;
    let diff = (axes.az2 - axes.az1).rem_euclid(360.0);
    let sign = if (diff - 90.0).abs() < 1e-6 {
        1.0
    } else if (diff - 270.0).abs() < 1e-6 {
        -1.0
    } else {
        return Err(ReplayError::NotPerpendicular {
            az1: axes.az1,
            az2: axes.az2,
        });
    };
    // both components on one time axis (the shorter padded with zeros), axis 2 right-handed
    let n = rec1.len().max(rec2.len());
    let at = |r: &Record, i: usize| r.acc.get(i).copied().unwrap_or(0.0);
    let a1: Vec<f64> = (0..n).map(|i| at(rec1, i)).collect();
    let a2: Vec<f64> = (0..n).map(|i| sign * at(rec2, i)).collect();
    let phi = axes.bridge.map(|b| b - axes.az1);
    let (s1, s2) = match (cfg.mode, phi) {
        (Mode::Ground, _) => (a1, a2),
        (Mode::Deck, None) => return Err(ReplayError::DeckNeedsAzimuth),
        (Mode::Deck, Some(phi)) => {
            let (s, c) = phi.to_radians().sin_cos();
            let g_t: Vec<f64> = a1.iter().zip(&a2).map(|(x, y)| x * c + y * s).collect();
            let d_l: Vec<f64> = a1.iter().zip(&a2).map(|(x, y)| -x * s + y * c).collect();
            let sdof = Sdof::from_frequency(cfg.bridge.freq_hz, cfg.bridge.damping);
            let d_t = bridge::deck_motion(&sdof, &g_t, rec1.dt).lateral_acc;
            (
                d_t.iter().zip(&d_l).map(|(t, l)| t * c - l * s).collect(),
                d_t.iter().zip(&d_l).map(|(t, l)| t * s + l * c).collect(),
            )
        }
    };
    let dt = 1.0 / cfg.rate_hz;
    let at_rate = |acc: Vec<f64>| {
        let r = Record::new(rec1.name.clone(), rec1.dt, acc);
        if ((r.dt - dt) / dt).abs() < 1e-9 {
            r.acc
        } else {
            r.resampled(dt).acc
        }
    };
    let mut input = at_rate(s1);
    let input2 = at_rate(s2);
    let record_samples = input.len();
    let mut counts: Vec<i32> = input.iter().map(|&a| cfg.sensor.counts(a)).collect();
    let mut counts2: Vec<i32> = input2.iter().map(|&a| cfg.sensor.counts(a)).collect();
    let tail = (cfg.tail_s * cfg.rate_hz).round().max(0.0) as usize;
    for i in 0..tail {
        let c = tail_noise(i);
        counts.push(c);
        // another stretch of the same sequence: the two axes' noise is not the same
        counts2.push(tail_noise(i + 1_000_003));
        input.push(f64::from(c) * cfg.sensor.lsb_mps2);
    }
    let az = match phi {
        Some(p) => Azimuth::Degrees(p),
        None => Azimuth::Unknown,
    };
    replay_stream(
        &counts,
        Some((&counts2, az)),
        record_samples,
        input,
        cfg,
        table,
    )
}

/// The decoded messages, in order.
pub fn messages(r: &Replay) -> Vec<Message> {
    r.decoded
        .iter()
        .filter_map(|f| match f {
            Frame::Message { message, .. } => Some(*message),
            Frame::Error { .. } => None,
        })
        .collect()
}

/// The alarm timeline as text: one line per decoded message, `time level SI p_f` first.
pub fn timeline_text(r: &Replay) -> String {
    let mut s = format!(
        "{:>9}  {:<12} {:<8} {:>10} {:>8}  details\n",
        "time_s", "message", "level", "SI_m", "p_f"
    );
    let t = |k: u64| k as f64 / r.rate_hz;
    let mut base: Option<decode::TimeBase> = None;
    for f in &r.decoded {
        if let Frame::Message { message, .. } = f {
            if let Some(b) = decode::TimeBase::of(message) {
                base = Some(b);
            }
        }
        let line = match f {
            Frame::Message { message, .. } => match *message {
                Message::EventStart { sample } => {
                    format!("{:>9.2}  {:<12} {:<8} {:>10} {:>8}  sample {sample}", t(sample), "event_start", "", "", "")
                }
                Message::Alarm {
                    channel,
                    level,
                    sample,
                    si_m,
                    p_f,
                } => format!(
                    "{:>9.2}  {:<12} {:<8} {:>10.5} {:>8.4}  sample {sample}, channel {channel}",
                    t(sample),
                    "alarm",
                    decode::level_name(level),
                    si_m,
                    p_f
                ),
                Message::Fault {
                    sample,
                    raised,
                    active,
                } => format!(
                    "{:>9.2}  {:<12} {:<8} {:>10} {:>8}  raised {:?}, active {:?}",
                    t(sample),
                    "fault",
                    "",
                    "",
                    "",
                    decode::fault_names(raised),
                    decode::fault_names(active)
                ),
                Message::Status(st) => format!(
                    "{:>9.2}  {:<12} {:<8} {:>10.5} {:>8.4}  channel {}, ASI {:.4} m/s, peak PSA {:.3} m/s2, peak deck {:.3} m/s2, faults {:?}",
                    t(st.sample),
                    "status",
                    decode::level_name(st.level),
                    st.si_m,
                    st.p_f,
                    st.channel,
                    st.asi_mps,
                    st.psa_mps2,
                    st.peak_deck_mps2,
                    decode::fault_names(st.faults)
                ),
                Message::EventEnd {
                    sample,
                    started,
                    max_level,
                    faults,
                } => format!(
                    "{:>9.2}  {:<12} {:<8} {:>10} {:>8}  started at {:.2} s, faults {:?}",
                    t(sample),
                    "event_end",
                    decode::level_name(max_level),
                    "",
                    "",
                    t(started),
                    decode::fault_names(faults)
                ),
                Message::FaultCleared {
                    sample,
                    cleared,
                    active,
                } => format!(
                    "{:>9.2}  {:<12} {:<8} {:>10} {:>8}  cleared {:?}, active {:?}",
                    t(sample),
                    "fault_clear",
                    "",
                    "",
                    "",
                    decode::fault_names(cleared),
                    decode::fault_names(active)
                ),
                Message::TimeBase {
                    sample,
                    utc_us,
                    rate_mhz,
                    version,
                } => format!(
                    "{:>9.2}  {:<12} {:<8} {:>10} {:>8}  sample {sample} at {}, {} Hz, format v{version}",
                    t(sample),
                    "time_base",
                    "",
                    "",
                    "",
                    decode::utc_string(i128::from(utc_us)),
                    f64::from(rate_mhz) / 1000.0
                ),
                Message::Heartbeat {
                    sample,
                    channel,
                    level,
                    faults,
                    in_event,
                    si_m,
                    p_f,
                    dropped,
                } => format!(
                    "{:>9.2}  {:<12} {:<8} {:>10.5} {:>8.4}  channel {channel}, in event {in_event}, faults {:?}, dropped {dropped}{}",
                    t(sample),
                    "heartbeat",
                    decode::level_name(level),
                    si_m,
                    p_f,
                    decode::fault_names(faults),
                    base.map(|b| format!(", {}", decode::utc_string(b.utc_us_of(sample))))
                        .unwrap_or_default()
                ),
            },
            Frame::Error { offset, reason } => {
                format!("{:>9}  {:<12} byte {offset}: {reason}", "", "bad_frame")
            }
        };
        let _ = writeln!(s, "{line}");
    }
    s
}

/// Per-sample CSV: `t_s,input_mps2,counts,si_m,p_f,level,faults` (with two components
/// `counts2` after `counts`, and `input_mps2` the axis-1 signal).
pub fn csv_text(r: &Replay) -> String {
    let two = !r.counts2.is_empty();
    let mut s = String::from(if two {
        "t_s,input_mps2,counts,counts2,si_m,p_f,level,faults\n"
    } else {
        "t_s,input_mps2,counts,si_m,p_f,level,faults\n"
    });
    for i in 0..r.counts.len() {
        let c2 = if two {
            format!("{},", r.counts2.get(i).copied().unwrap_or(0))
        } else {
            String::new()
        };
        let _ = writeln!(
            s,
            "{:.4},{:e},{},{c2}{:e},{:e},{},{}",
            i as f64 / r.rate_hz,
            r.input_mps2[i],
            r.counts[i],
            r.si_m[i],
            r.p_f[i],
            decode::level_name(r.level[i]),
            r.faults[i].0
        );
    }
    s
}

/// A replay chart of the time span `0..t_end` against `y`, its mesh drawn: `y_desc` on the
/// value axis, `x_desc` (with room for it) on the bottom panel's time axis.
fn time_panel<'a, 'b>(
    area: &'a plotters::drawing::DrawingArea<
        plotters::backend::SVGBackend<'b>,
        plotters::coord::Shift,
    >,
    t_end: f64,
    y: std::ops::Range<f64>,
    y_desc: &str,
    x_desc: Option<&str>,
) -> Result<
    plotters::chart::ChartContext<
        'a,
        plotters::backend::SVGBackend<'b>,
        plotters::coord::cartesian::Cartesian2d<
            plotters::coord::types::RangedCoordf64,
            plotters::coord::types::RangedCoordf64,
        >,
    >,
    String,
> {
    let mut c = plotters::chart::ChartBuilder::on(area)
        .margin(8)
        .x_label_area_size(if x_desc.is_some() { 40 } else { 30 })
        .y_label_area_size(70)
        .build_cartesian_2d(0.0..t_end, y)
        .map_err(|e| e.to_string())?;
    let mut mesh = c.configure_mesh();
    if let Some(x) = x_desc {
        mesh.x_desc(x);
    }
    mesh.y_desc(y_desc).draw().map_err(|e| e.to_string())?;
    Ok(c)
}

/// Three stacked panels over time: the sensor's acceleration, the running SI with the caution
/// and stop thresholds, p_f with the levels; vertical lines mark the latched alarms of the
/// decoded frames (orange caution, red stop). SVG only.
pub fn plot(
    r: &Replay,
    title: &str,
    levels: &Levels,
    path: &Path,
) -> Result<(), crate::plots::PlotError> {
    use plotters::prelude::*;
    let err = |e: &dyn std::fmt::Display| crate::plots::PlotError::Backend {
        path: path.to_path_buf(),
        reason: e.to_string(),
    };
    let ok_ext = path
        .extension()
        .map(|e| e.eq_ignore_ascii_case("svg"))
        .unwrap_or(false);
    if !ok_ext {
        return Err(crate::plots::PlotError::Format {
            path: path.to_path_buf(),
        });
    }
    let n = r.counts.len();
    if n == 0 {
        return Err(crate::plots::PlotError::NoData {
            path: path.to_path_buf(),
        });
    }
    let t_end = (n - 1) as f64 / r.rate_hz;
    let t = |i: usize| i as f64 / r.rate_hz;
    // latched alarms from the decoded frames: vertical markers in the SI and p_f panels
    let latches: Vec<(f64, RGBColor)> = messages(r)
        .iter()
        .filter_map(|m| match m {
            Message::Alarm { level, sample, .. } => Some((
                *sample as f64 / r.rate_hz,
                if *level == AlarmLevel::Stop {
                    RGBColor(214, 39, 40)
                } else {
                    RGBColor(255, 127, 14)
                },
            )),
            _ => None,
        })
        .collect();
    let root = SVGBackend::new(path, (1000, 900)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(&e))?;
    let (top, rest) = root.split_vertically(40);
    top.titled(title, ("sans-serif", 20)).map_err(|e| err(&e))?;
    let panels = rest.split_evenly((3, 1));
    let finite_max = |v: &[f64]| {
        v.iter()
            .filter(|x| x.is_finite())
            .fold(0.0f64, |m, x| m.max(x.abs()))
    };
    // acceleration
    let amax = finite_max(&r.input_mps2).max(1e-6) * 1.05;
    let mut c = time_panel(
        &panels[0],
        t_end,
        -amax..amax,
        "sensor acceleration (m/s2)",
        None,
    )
    .map_err(|e| err(&e))?;
    c.draw_series(LineSeries::new(
        r.input_mps2.iter().enumerate().map(|(i, &a)| (t(i), a)),
        RGBColor(31, 119, 180).stroke_width(1),
    ))
    .map_err(|e| err(&e))?;
    // SI
    let smax = finite_max(&r.si_m)
        .max(r.thresholds_m[1].min(10.0 * finite_max(&r.si_m).max(1e-6)))
        .max(1e-6)
        * 1.1;
    let mut c =
        time_panel(&panels[1], t_end, 0.0..smax, "running SI (m)", None).map_err(|e| err(&e))?;
    c.draw_series(LineSeries::new(
        r.si_m.iter().enumerate().map(|(i, &s)| (t(i), s)),
        RGBColor(44, 160, 44).stroke_width(2),
    ))
    .map_err(|e| err(&e))?
    .label("SI")
    .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], RGBColor(44, 160, 44)));
    for (thr, name, col) in [
        (r.thresholds_m[0], "caution SI", RGBColor(255, 127, 14)),
        (r.thresholds_m[1], "stop SI", RGBColor(214, 39, 40)),
    ] {
        if thr.is_finite() && thr <= smax {
            c.draw_series(LineSeries::new(
                vec![(0.0, thr), (t_end, thr)],
                col.stroke_width(1),
            ))
            .map_err(|e| err(&e))?
            .label(format!("{name} {thr:.4} m"))
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], col));
        }
    }
    for &(tl, col) in &latches {
        c.draw_series(LineSeries::new(
            vec![(tl, 0.0), (tl, smax)],
            col.stroke_width(1),
        ))
        .map_err(|e| err(&e))?;
    }
    c.configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .position(SeriesLabelPosition::UpperLeft)
        .draw()
        .map_err(|e| err(&e))?;
    // p_f
    let mut c = time_panel(
        &panels[2],
        t_end,
        0.0..1.0,
        "derailment probability p_f",
        Some("time (s)"),
    )
    .map_err(|e| err(&e))?;
    c.draw_series(LineSeries::new(
        r.p_f.iter().enumerate().map(|(i, &p)| (t(i), p)),
        RGBColor(148, 103, 189).stroke_width(2),
    ))
    .map_err(|e| err(&e))?;
    for (p, col) in [
        (levels.caution_pf, RGBColor(255, 127, 14)),
        (levels.stop_pf, RGBColor(214, 39, 40)),
    ] {
        c.draw_series(LineSeries::new(
            vec![(0.0, p), (t_end, p)],
            col.stroke_width(1),
        ))
        .map_err(|e| err(&e))?;
    }
    root.present().map_err(|e| err(&e))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sensor_quantises_and_clips() {
        let s = Sensor::new(1e-3, 1.0).unwrap();
        assert_eq!(s.full_scale_counts, 1000);
        assert_eq!(s.counts(0.0104), 10);
        assert_eq!(s.counts(-0.0106), -11);
        assert_eq!(s.counts(5.0), 1000);
        assert_eq!(s.counts(-5.0), -1000);
        assert!(Sensor::new(0.0, 1.0).is_err());
        assert!(Sensor::new(1e-9, 1.0).is_err(), "1e9 counts > 2^26");
        assert!(Sensor::new(1.0, 0.5).is_err(), "full scale 0");
    }

    /// `--clip` and `--counts-scale` at their defaults give firmware_core's default full
    /// scale: 4 g = 4 × 9.80665 m/s² over 1e-4 m/s² per count, 392 266 counts.
    #[test]
    fn default_clip_is_four_g_and_the_default_full_scale() {
        assert_eq!(DEFAULT_CLIP_MPS2, 4.0 * 9.80665);
        let s = Sensor::new(DEFAULT_LSB_MPS2, DEFAULT_CLIP_MPS2).unwrap();
        assert_eq!(s.full_scale_counts, DEFAULT_FULL_SCALE_COUNTS);
        assert_eq!(s.full_scale_counts, 392_266);
    }

    /// A test table built here with invented values (α = 0.05 m, β = 0.4 at every
    /// frequency), small enough that a built-in suite motion crosses both levels.
    fn invented_table() -> Table {
        use firmware_core::heapless;
        use firmware_core::table::{Entry, Table};
        let mut entries = heapless::Vec::new();
        for f in [0.5f32, 5.0] {
            entries
                .push(Entry {
                    f_hz: f,
                    ln_alpha: 0.05f32.ln(),
                    beta: 0.4,
                    n_records: 2, // the fewest the table bounds accept (values invented)
                    n_censored: 0,
                    mean_si_l_m: 0.05,
                })
                .unwrap();
        }
        Table::invented(entries)
    }

    #[test]
    fn suite_motion_replay_gives_a_whole_event_in_the_decoded_frames() {
        let rec = crate::records::synthetic::suite_motion(4).scaled_to_pga(3.0);
        let cfg = ReplayConfig::defaults(Mode::Ground, 2.0, 0.05);
        let r = replay_record(&rec, &cfg, &invented_table()).unwrap();
        let m = messages(&r);
        assert_eq!(r.dropped, 0);
        assert!(
            matches!(m.first(), Some(Message::EventStart { .. })),
            "{m:?}"
        );
        // the event end (a fault latched in the event is released after it, with a message)
        let end = m
            .iter()
            .rev()
            .find(|x| matches!(x, Message::EventEnd { .. }));
        assert!(
            matches!(
                end,
                Some(Message::EventEnd {
                    max_level: AlarmLevel::Stop,
                    ..
                })
            ),
            "{m:?}"
        );
        let alarms: Vec<(AlarmLevel, u64)> = m
            .iter()
            .filter_map(|x| match x {
                Message::Alarm { level, sample, .. } => Some((*level, *sample)),
                _ => None,
            })
            .collect();
        assert_eq!(alarms.len(), 2);
        assert!(alarms[0].0 == AlarmLevel::Caution && alarms[1].0 == AlarmLevel::Stop);
        assert!(alarms[0].1 <= alarms[1].1);
        // the per-sample level agrees with the frames
        let (c, s) = (alarms[0].1 as usize, alarms[1].1 as usize);
        assert_eq!(r.level[c - 1], AlarmLevel::Normal);
        assert_eq!(r.level[c], AlarmLevel::Caution.max(r.level[c]));
        assert_eq!(r.level[s], AlarmLevel::Stop);
        assert!(r.si_m[s] >= r.thresholds_m[1] && r.si_m[s - 1] < r.thresholds_m[1]);
        let text = timeline_text(&r);
        assert_eq!(text.lines().count(), 1 + m.len());
        let dir = std::env::temp_dir().join(format!("replay-test-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let svg = dir.join("replay.svg");
        plot(&r, "test", &cfg.levels, &svg).unwrap();
        assert!(std::fs::read_to_string(&svg)
            .unwrap()
            .contains("running SI"));
        let csv = csv_text(&r);
        assert_eq!(csv.lines().count(), 1 + r.counts.len());
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn resampling_to_the_device_rate_keeps_duration() {
        let r = Record::new(
            "ramp",
            0.005,
            (0..=400).map(|i| f64::from(i) * 1e-3).collect(),
        );
        let cfg = ReplayConfig::defaults(Mode::Ground, 2.0, 0.05);
        let s = sensor_signal(&r, &cfg);
        assert_eq!(s.len(), 201, "2 s at 100 Hz");
        assert!((s[100] - 0.2).abs() < 1e-12, "sample at t = 1 s is a(1 s)");
    }

    /// The same built-in motion on both axes' pair: at azimuth 0 the pair gives the SI of the
    /// first component alone (ground mode, within 0.2 %: one bit less of bank range and the
    /// 0.5 LSB rotation rounding); deck mode at 30° gives the SI of the one-component deck
    /// replay of the f64-rotated ground component (the deck's motion along the bridge is
    /// rotated away), within 0.2 %.
    #[test]
    fn a_pair_replays_like_its_transverse_component() {
        let r1 = crate::records::synthetic::suite_motion(4).scaled_to_pga(2.0);
        let r2 = crate::records::synthetic::suite_motion(7).scaled_to_pga(1.5);
        let n = r1.len().min(r2.len());
        let (r1, r2) = (
            Record::new("a000", r1.dt, r1.acc[..n].to_vec()),
            Record::new("a090", r2.dt, r2.acc[..n].to_vec()),
        );
        let t = invented_table();
        let si_end = |r: &Replay| *r.si_m.last().unwrap();
        // one event from the first count on, never ended: both runs track the same samples
        let quiet = |mut c: ReplayConfig| {
            c.detector.trigger_mps2 = c.sensor.lsb_mps2;
            c.detector.quiet_s = MAX_TIME_S;
            c.tail_s = 0.0;
            c
        };
        let cfg = quiet(ReplayConfig::defaults(Mode::Ground, 2.0, 0.05));
        let one = replay_record(&r1, &cfg, &t).unwrap();
        let axes = PairAxes {
            az1: 0.0,
            az2: 90.0,
            bridge: Some(0.0),
        };
        let two = replay_pair(&r1, &r2, axes, &cfg, &t).unwrap();
        assert!(
            (si_end(&two) / si_end(&one) - 1.0).abs() < 2e-3,
            "{} vs {}",
            si_end(&two),
            si_end(&one)
        );
        // a left-handed pair (axis 2 at -90°) with the second component negated is the same
        let left = PairAxes { az2: 270.0, ..axes };
        let neg = r2.scaled(-1.0);
        let same = replay_pair(&r1, &neg, left, &cfg, &t).unwrap();
        assert_eq!(same.counts2, two.counts2);
        let cfg = quiet(ReplayConfig::defaults(Mode::Deck, 2.0, 0.05));
        let th = 30f64.to_radians();
        let g_t: Vec<f64> = (0..n)
            .map(|i| r1.acc[i] * th.cos() + r2.acc[i] * th.sin())
            .collect();
        let one = replay_record(&Record::new("t", r1.dt, g_t), &cfg, &t).unwrap();
        let axes = PairAxes {
            bridge: Some(30.0),
            ..axes
        };
        let two = replay_pair(&r1, &r2, axes, &cfg, &t).unwrap();
        assert!(
            (si_end(&two) / si_end(&one) - 1.0).abs() < 2e-3,
            "{} vs {}",
            si_end(&two),
            si_end(&one)
        );
        assert!(matches!(
            replay_pair(&r1, &r2, PairAxes { az2: 45.0, ..axes }, &cfg, &t),
            Err(ReplayError::NotPerpendicular { .. })
        ));
        assert!(matches!(
            replay_pair(
                &r1,
                &r2,
                PairAxes {
                    bridge: None,
                    ..axes
                },
                &cfg,
                &t
            ),
            Err(ReplayError::DeckNeedsAzimuth)
        ));
        assert_eq!(component_azimuth("RSN1111_KOBE_NIS090"), Some(90.0));
        assert_eq!(component_azimuth("RSN953_NORTHR_MUL279"), Some(279.0));
        assert_eq!(component_azimuth("KOBE-UP"), None);
    }

    /// Heartbeats every second and a start time: the decoded stream starts with the time
    /// base, has a heartbeat after every 100th sample, passes the receiver's check; the same
    /// stream with a stretch of frames lost fails it. Without either, the frames are those
    /// of the plain replay.
    #[test]
    fn heartbeats_and_time_base_in_a_replay() {
        let rec = crate::records::synthetic::suite_motion(4).scaled_to_pga(3.0);
        let mut cfg = ReplayConfig::defaults(Mode::Ground, 2.0, 0.05);
        let plain = replay_record(&rec, &cfg, &invented_table()).unwrap();
        cfg.heartbeat_samples = 100;
        cfg.start_utc_us = Some(1_800_000_000_000_000);
        let r = replay_record(&rec, &cfg, &invented_table()).unwrap();
        let m = messages(&r);
        assert!(matches!(
            m[0],
            Message::TimeBase {
                sample: 0,
                version: 3,
                ..
            }
        ));
        let beats: Vec<u64> = m
            .iter()
            .filter_map(|x| match x {
                Message::Heartbeat { sample, .. } => Some(*sample),
                _ => None,
            })
            .collect();
        assert_eq!(beats.len(), r.counts.len() / 100);
        assert!(beats
            .iter()
            .enumerate()
            .all(|(k, &s)| s == 100 * k as u64 + 99));
        // the other messages are the plain replay's
        let rest: Vec<Message> = m
            .iter()
            .copied()
            .filter(|x| !matches!(x, Message::Heartbeat { .. } | Message::TimeBase { .. }))
            .collect();
        assert_eq!(rest, messages(&plain));
        assert!(decode::liveness_faults(&r.decoded, 100.0, 2.0).is_empty());
        // 5 s of frames lost in the middle
        let kept: Vec<Frame> = r
            .decoded
            .iter()
            .filter(|f| match f {
                Frame::Message { message, .. } => {
                    !(1000..1500).contains(&decode::message_sample(message))
                }
                Frame::Error { .. } => true,
            })
            .cloned()
            .collect();
        let f = decode::liveness_faults(&kept, 100.0, 2.0);
        assert_eq!(f.len(), 1);
        assert_eq!(f[0]["from_sample"], 999);
        assert_eq!(f[0]["to_sample"], 1599);
    }
}
