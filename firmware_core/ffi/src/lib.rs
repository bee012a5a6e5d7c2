//! C ABI of the `firmware_core` evaluator, for early-warning firmware written in C.
//!
//! ```text
//! DrftConfig (physical units) + table bytes (.drft, postcard + CRC)
//!   -> drft_init (caller storage, no heap) or drft_create (heap)  -> DrftEvaluator*
//!   -> per sample: drft_push(ev, counts) -> DrftOutput {level, faults, in_event, pending}
//!   -> while pending: drft_next_frame(ev, buf, DRFT_MAX_FRAME, &n) -> one COBS frame (0x00-terminated)
//!   -> any time: drft_status(ev, channel, &status)  (SI in m, p_f, ASI, peak PSA, peak deck accel)
//!
//! two horizontal components: drft_init2/drft_create2 (one azimuth per bridge, NAN = unknown)
//!   -> per sample: drft_push2(ev, axis1, axis2)
//! time and liveness: drft_set_time_base(ev, utc_us) before the first sample (UTC in the
//!   frames), drft_set_heartbeat(ev, period_samples) (a heartbeat round every period)
//! ```
//!
//! Two components: axis 2 is 90° clockwise from axis 1; a bridge's azimuth is the angle of
//! its transverse direction from axis 1, degrees clockwise (ground mode: from the sensor's
//! axis 1, each bridge its own; deck mode: the sensor's orientation on the deck), rotated in
//! fixed point; `NAN` for an unknown azimuth evaluates the bound that holds at every azimuth
//! (firmware_core's `axes` module). A one-component push into a two-component evaluator (or
//! the reverse) raises the fault bit 64 (axes).
//!
//! The evaluator is `firmware_core::Evaluator<33, B>` (33-period bank) with `B` = 1..=16
//! bridge channels chosen at run time ([`DRFT_MAX_BRIDGES`]); storage is sized for the largest
//! (`drft_storage_size()` bytes, alignment `drft_storage_align()`). Every function checks its
//! pointers for null, never panics and never allocates except `drft_create`. Frames are the
//! ones `firmware_core::message` encodes (decode them with `generator device decode`).
//!
//! Return codes: `0` success (`drft_next_frame`: `1` a frame was written, `0` queue empty),
//! negative values are errors ([`DRFT_ERR_NULL`], [`DRFT_ERR_BRIDGES`], [`DRFT_ERR_MODE`],
//! [`DRFT_ERR_STORAGE`], or `DRFT_ERR_CORE_BASE - k` for the firmware_core error `k`, text by
//! `drft_error_text`).
//!
//! Thread safety: an evaluator is plain data; use one from one thread (or interrupt) at a time.
//!
//! Queue (firmware_core's): the evaluator holds 53 messages
//! (`firmware_core::evaluator::QUEUE_CAPACITY`), enough for the most one sample can queue
//! with 16 bridges (two alarms per channel, or a status per channel and the event end, and a
//! heartbeat round every sample) plus a clock report and a time base: drained after every
//! call, no message is lost. A message that cannot be queued is counted by
//! `drft_dropped_messages` (and carried by every heartbeat); `drft_status` reads any channel
//! at any time. The receiver's rule: no heartbeat of a channel for two periods (plus the
//! link's latency) is a fault.
//!
//! Fail-safe reading of `DrftOutput`: only `level == 0 && faults == 0` is safe. Faults are
//! latched through the end of their event and released `fault_hold_s` after it (see
//! firmware_core's docs, "Fail-safe semantics").
//!
//! # Measured
//!
//! | figure | value | command |
//! |---|---|---|
//! | C example vs `generator device replay`, Kobe NIS000, 2.9 Hz, deck and ground mode, baked table | frame streams byte-identical (43 bytes, 3 messages each) | `bash .ci/e2e-ffi.sh` |
//! | host instructions/sample, ground mode, same counts (callgrind `Ir`) | 1 bridge 1 519, 4 bridges 5 624, 16 bridges 22 064 | `bash firmware_core/ffi/bench/callgrind_ground.sh TABLE COUNTS` (run by `.ci/e2e-m4.sh`) |
//! | `drft_storage_size()` (x86-64), alignment 8 | 17 488 bytes (16 channels; `Evaluator<33,16>` + tag; 12 080 before the second-axis state and the 53-message queue) | `cargo test -p firmware_ffi storage -- --nocapture` |

use core::ffi::c_char;
use core::mem::{align_of, size_of};

use firmware_core::alarm::{DetectorConfig, Levels};
use firmware_core::evaluator::{
    DEFAULT_BRIDGE_DAMPING, DEFAULT_FULL_SCALE_COUNTS, DEFAULT_LSB_MPS2, DEFAULT_RATE_HZ,
};
use firmware_core::message::{self, MAX_FRAME};
use firmware_core::{
    Azimuth, BridgeSpec, Config, Error, Evaluator, Mode, Output, Status, Table, TableField,
    DEFAULT_PERIODS,
};

const N: usize = DEFAULT_PERIODS;

/// Most bridge channels of one evaluator.
pub const DRFT_MAX_BRIDGES: usize = 16;
/// Largest frame `drft_next_frame` writes, bytes (delimiter included).
pub const DRFT_MAX_FRAME: usize = 64;
const _: () = assert!(DRFT_MAX_FRAME == MAX_FRAME);
/// Sensor on the bridge deck (one bridge).
pub const DRFT_MODE_DECK: u8 = 0;
/// Sensor on the ground (1..=16 bridges, each filtered by its SDOF).
pub const DRFT_MODE_GROUND: u8 = 1;
/// A pointer argument was null (or a buffer length was zero).
pub const DRFT_ERR_NULL: i32 = -1;
/// `n_bridges` is not in 1..=16.
pub const DRFT_ERR_BRIDGES: i32 = -2;
/// `mode` is neither deck nor ground.
pub const DRFT_ERR_MODE: i32 = -3;
/// The caller's storage is too small or misaligned.
pub const DRFT_ERR_STORAGE: i32 = -4;
/// The channel index is out of range.
pub const DRFT_ERR_CHANNEL: i32 = -5;
/// firmware_core errors are `DRFT_ERR_CORE_BASE - k`, k = 0.. in the order of
/// `firmware_core::Error`.
pub const DRFT_ERR_CORE_BASE: i32 = -100;
/// `DrftOutput::faults` bit returned by `drft_push` on a null evaluator.
pub const DRFT_FAULT_INVALID: u8 = 0x80;

/// Evaluator configuration in physical units (C mirror of `firmware_core::Config`).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DrftConfig {
    /// Sample rate, Hz (50..=1000).
    pub rate_hz: f64,
    /// m/s² per sensor count.
    pub lsb_mps2: f64,
    /// Full scale, counts (1..=2^26): samples are clamped to ±full scale.
    pub full_scale_counts: i32,
    /// Saturation level of the sensor, counts (1..=full scale); |raw| >= saturation is
    /// clipping.
    pub saturation_counts: i32,
    /// [`DRFT_MODE_DECK`] or [`DRFT_MODE_GROUND`].
    pub mode: u8,
    /// Bridge channels used, 1..=16 (deck mode: 1).
    pub n_bridges: u8,
    /// Bridge frequencies, Hz (0.5..=5; first `n_bridges` used).
    pub bridge_freq_hz: [f64; DRFT_MAX_BRIDGES],
    /// Bridge damping ratios (first `n_bridges` used).
    pub bridge_damping: [f64; DRFT_MAX_BRIDGES],
    /// Caution level on p_f (0 < caution <= stop < 1).
    pub caution_pf: f64,
    /// Stop level on p_f.
    pub stop_pf: f64,
    /// Event trigger, m/s².
    pub trigger_mps2: f64,
    /// Quiet time that ends an event, s.
    pub quiet_s: f64,
    /// Unchanged-value (and exact-repetition) time that flags a stuck or frozen sensor, s
    /// (> 0, at least 16 samples).
    pub stuck_s: f64,
    /// Largest tolerated running-mean offset, m/s².
    pub offset_limit_mps2: f64,
    /// Time constant of the running mean, s.
    pub offset_tau_s: f64,
    /// Time without any fault condition, after the end of a faulted event, before latched
    /// faults are released, s (> 0).
    pub fault_hold_s: f64,
}

/// What `drft_push` returns: the state after the sample.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct DrftOutput {
    /// Highest latched level of the event: 0 normal, 1 caution, 2 stop.
    pub level: u8,
    /// Fault bits: 1 stuck, 2 clipping, 4 gap, 8 offset, 16 frozen, 32 rate, 64 axes
    /// ([`DRFT_FAULT_INVALID`] on a null evaluator).
    pub faults: u8,
    /// 1 while an event runs.
    pub in_event: u8,
    /// Messages waiting for `drft_next_frame`.
    pub pending: u8,
}

/// A channel's state (C mirror of `firmware_core::Status`).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DrftStatus {
    /// Index of the next sample.
    pub sample: u64,
    /// Bridge channel.
    pub channel: u8,
    /// Latched level: 0 normal, 1 caution, 2 stop.
    pub level: u8,
    /// Fault bits.
    pub faults: u8,
    /// 1 while an event runs.
    pub in_event: u8,
    /// Running SI, m.
    pub si_m: f32,
    /// p_f at the running SI.
    pub p_f: f32,
    /// Running ASI, m/s.
    pub asi_mps: f32,
    /// Peak PSA over the bank, m/s².
    pub psa_mps2: f32,
    /// Peak absolute deck acceleration, m/s².
    pub peak_deck_mps2: f32,
}

macro_rules! channels {
    ($($v:ident = $b:literal),* $(,)?) => {
        // Storage is sized for 16 channels on purpose: one fixed size for `drft_init`'s caller
        // storage, no heap.
        #[allow(clippy::large_enum_variant)]
        #[derive(Debug, Clone)]
        enum Inner {
            $($v(Evaluator<N, $b>),)*
        }

        macro_rules! dispatch {
            ($e:expr, $x:ident => $body:expr) => {
                match $e {
                    $(Inner::$v($x) => $body,)*
                }
            };
        }

        fn build(c: &DrftConfig, mode: Mode, t: &Table, az: Option<&[f64]>) -> Result<Inner, i32> {
            match c.n_bridges {
                $($b => match az {
                    None => Evaluator::<N, $b>::new(&config::<$b>(c, mode), t),
                    Some(a) => Evaluator::<N, $b>::new_two_axis(
                        &config::<$b>(c, mode),
                        t,
                        &azimuths::<$b>(a),
                    ),
                }
                .map(Inner::$v)
                .map_err(core_code),)*
                _ => Err(DRFT_ERR_BRIDGES),
            }
        }
    };
}

channels!(
    B1 = 1,
    B2 = 2,
    B3 = 3,
    B4 = 4,
    B5 = 5,
    B6 = 6,
    B7 = 7,
    B8 = 8,
    B9 = 9,
    B10 = 10,
    B11 = 11,
    B12 = 12,
    B13 = 13,
    B14 = 14,
    B15 = 15,
    B16 = 16,
);

/// An evaluator with 1..=16 channels (opaque to C).
#[derive(Debug, Clone)]
pub struct DrftEvaluator(Inner);

fn config<const B: usize>(c: &DrftConfig, mode: Mode) -> Config<B> {
    let mut bridges = [BridgeSpec {
        freq_hz: 1.0,
        damping: 0.05,
    }; B];
    for (i, b) in bridges.iter_mut().enumerate() {
        if let (Some(&f), Some(&z)) = (c.bridge_freq_hz.get(i), c.bridge_damping.get(i)) {
            *b = BridgeSpec {
                freq_hz: f,
                damping: z,
            };
        }
    }
    let mut cfg = Config::new(mode, c.rate_hz, c.lsb_mps2, c.full_scale_counts, bridges);
    cfg.saturation_counts = c.saturation_counts;
    cfg.levels = Levels {
        caution_pf: c.caution_pf,
        stop_pf: c.stop_pf,
    };
    cfg.detector = DetectorConfig {
        trigger_mps2: c.trigger_mps2,
        quiet_s: c.quiet_s,
        stuck_s: c.stuck_s,
        offset_limit_mps2: c.offset_limit_mps2,
        offset_tau_s: c.offset_tau_s,
        fault_hold_s: c.fault_hold_s,
    };
    cfg
}

/// Azimuths of the first `B` entries (NaN: unknown; missing entries: unknown).
fn azimuths<const B: usize>(a: &[f64]) -> [Azimuth; B] {
    let mut out = [Azimuth::Unknown; B];
    for (o, &d) in out.iter_mut().zip(a) {
        if !d.is_nan() {
            *o = Azimuth::Degrees(d);
        }
    }
    out
}

const CORE_ERRORS: [Error; 23] = [
    Error::PeriodOutOfRange,
    Error::DampingOutOfRange,
    Error::RateOutOfRange,
    Error::CoefficientRange,
    Error::InputScaleOutOfRange,
    Error::BridgeFrequencyOutOfRange,
    Error::DeckModeNeedsOneBridge,
    Error::AlarmLevelOutOfRange,
    Error::DetectorSettingOutOfRange,
    Error::TableTruncated,
    Error::TableLength,
    Error::TableBadMagic,
    Error::TableVersion,
    Error::TableBadCrc,
    Error::TableBody,
    Error::TableDefinition,
    Error::TableEntries,
    Error::FrequencyOutsideTable,
    Error::BufferTooSmall,
    Error::MessageDecode,
    Error::TableBounds(TableField::Frequency),
    Error::ThresholdOutOfRange,
    Error::AzimuthOutOfRange,
];

/// `DRFT_ERR_CORE_BASE - k` for the k-th firmware_core error (`DRFT_ERR_CORE_BASE - 99` for
/// one added later); every `TableBounds` field has the one code of
/// `TableBounds(Frequency)`.
fn core_code(e: Error) -> i32 {
    let e = match e {
        Error::TableBounds(_) => Error::TableBounds(TableField::Frequency),
        other => other,
    };
    let k = CORE_ERRORS.iter().position(|&x| x == e).unwrap_or(99);
    DRFT_ERR_CORE_BASE - k as i32
}

/// What the per-sample calls return on a null evaluator: no level, the invalid bit.
const NULL_EVALUATOR_OUTPUT: DrftOutput = DrftOutput {
    level: 0,
    faults: DRFT_FAULT_INVALID,
    in_event: 0,
    pending: 0,
};

fn output(o: Output) -> DrftOutput {
    DrftOutput {
        level: o.level as u8,
        faults: o.faults.0,
        in_event: u8::from(o.in_event),
        pending: o.pending,
    }
}

fn status(s: Status) -> DrftStatus {
    DrftStatus {
        sample: s.sample,
        channel: s.channel,
        level: s.level as u8,
        faults: s.faults.0,
        in_event: u8::from(s.in_event),
        si_m: s.si_m,
        p_f: s.p_f,
        asi_mps: s.asi_mps,
        psa_mps2: s.psa_mps2,
        peak_deck_mps2: s.peak_deck_mps2,
    }
}

impl DrftEvaluator {
    /// Decodes the table and designs the evaluator (safe Rust entry point of `drft_init`).
    pub fn new(table: &[u8], cfg: &DrftConfig) -> Result<Self, i32> {
        let mode = match cfg.mode {
            DRFT_MODE_DECK => Mode::Deck,
            DRFT_MODE_GROUND => Mode::Ground,
            _ => return Err(DRFT_ERR_MODE),
        };
        if !(1..=DRFT_MAX_BRIDGES).contains(&usize::from(cfg.n_bridges)) {
            return Err(DRFT_ERR_BRIDGES);
        }
        let t = Table::decode(table).map_err(core_code)?;
        build(cfg, mode, &t, None).map(DrftEvaluator)
    }

    /// As [`DrftEvaluator::new`] for two horizontal components: `azimuth_deg[i]` is bridge
    /// `i`'s transverse direction, degrees clockwise from axis 1 (NaN: unknown).
    pub fn new_two_axis(table: &[u8], cfg: &DrftConfig, azimuth_deg: &[f64]) -> Result<Self, i32> {
        let mode = match cfg.mode {
            DRFT_MODE_DECK => Mode::Deck,
            DRFT_MODE_GROUND => Mode::Ground,
            _ => return Err(DRFT_ERR_MODE),
        };
        if !(1..=DRFT_MAX_BRIDGES).contains(&usize::from(cfg.n_bridges)) {
            return Err(DRFT_ERR_BRIDGES);
        }
        let t = Table::decode(table).map_err(core_code)?;
        build(cfg, mode, &t, Some(azimuth_deg)).map(DrftEvaluator)
    }

    /// One sample (counts).
    pub fn push(&mut self, raw: i32) -> DrftOutput {
        output(dispatch!(&mut self.0, e => e.push(raw)))
    }

    /// One sample of two horizontal components (counts).
    pub fn push2(&mut self, a1: i32, a2: i32) -> DrftOutput {
        output(dispatch!(&mut self.0, e => e.push2(a1, a2)))
    }

    /// A heartbeat round every `period_samples` samples (0: none).
    pub fn set_heartbeat(&mut self, period_samples: u32) {
        dispatch!(&mut self.0, e => e.set_heartbeat(period_samples))
    }

    /// The next sample is taken at `utc_us` µs since the Unix epoch.
    pub fn set_time_base(&mut self, utc_us: u64) -> DrftOutput {
        output(dispatch!(&mut self.0, e => e.set_time_base(utc_us)))
    }

    /// `missing` samples were lost.
    pub fn report_gap(&mut self, missing: u32) -> DrftOutput {
        output(dispatch!(&mut self.0, e => e.report_gap(missing)))
    }

    /// The caller's monotonic clock reads `now_us` µs (rate check).
    pub fn report_clock(&mut self, now_us: u64) -> DrftOutput {
        output(dispatch!(&mut self.0, e => e.report_clock(now_us)))
    }

    /// Status of channel `ch`.
    pub fn status(&self, ch: usize) -> Option<DrftStatus> {
        dispatch!(&self.0, e => e.status(ch)).map(status)
    }

    /// Encodes the oldest queued message into `out`: `Ok(Some(len))`, `Ok(None)` if none.
    /// A message that does not fit stays queued.
    pub fn next_frame(&mut self, out: &mut [u8]) -> Result<Option<usize>, i32> {
        if out.len() < DRFT_MAX_FRAME {
            return Err(core_code(Error::BufferTooSmall));
        }
        match dispatch!(&mut self.0, e => e.next_message()) {
            None => Ok(None),
            Some(m) => message::encode(&m, out).map(Some).map_err(core_code),
        }
    }

    /// Index of the next sample.
    pub fn sample_index(&self) -> u64 {
        dispatch!(&self.0, e => e.sample_index())
    }

    /// Messages dropped by the full queue.
    pub fn dropped_messages(&self) -> u32 {
        dispatch!(&self.0, e => e.dropped_messages())
    }
}

/// A configuration with the defaults of `generator device replay`: 100 Hz, 1e-4 m/s² per count,
/// full scale and saturation 392 266 counts (4 g), deck mode, one bridge of 2 Hz and 5 %
/// damping, caution 0.1, stop 0.5, trigger 0.05 m/s², quiet 10 s, stuck 2 s, offset 0.2 m/s²
/// over 30 s, fault hold 10 s.
// SAFETY: `no_mangle` exports the symbol for C; the `drft_` prefix keeps it unique.
#[no_mangle]
#[allow(unsafe_code)]
pub extern "C" fn drft_default_config() -> DrftConfig {
    let bridge = BridgeSpec {
        freq_hz: 2.0,
        damping: DEFAULT_BRIDGE_DAMPING,
    };
    let c = Config::deck(
        DEFAULT_RATE_HZ,
        DEFAULT_LSB_MPS2,
        DEFAULT_FULL_SCALE_COUNTS,
        bridge,
    );
    DrftConfig {
        rate_hz: c.rate_hz,
        lsb_mps2: c.lsb_mps2,
        full_scale_counts: c.full_scale_counts,
        saturation_counts: c.saturation_counts,
        mode: DRFT_MODE_DECK,
        n_bridges: 1,
        bridge_freq_hz: [bridge.freq_hz; DRFT_MAX_BRIDGES],
        bridge_damping: [bridge.damping; DRFT_MAX_BRIDGES],
        caution_pf: c.levels.caution_pf,
        stop_pf: c.levels.stop_pf,
        trigger_mps2: c.detector.trigger_mps2,
        quiet_s: c.detector.quiet_s,
        stuck_s: c.detector.stuck_s,
        offset_limit_mps2: c.detector.offset_limit_mps2,
        offset_tau_s: c.detector.offset_tau_s,
        fault_hold_s: c.detector.fault_hold_s,
    }
}

/// Bytes of caller storage `drft_init` needs.
// SAFETY: `no_mangle` exports the symbol for C; the `drft_` prefix keeps it unique.
#[no_mangle]
#[allow(unsafe_code)]
pub extern "C" fn drft_storage_size() -> usize {
    size_of::<DrftEvaluator>()
}

/// Alignment, bytes, of that storage.
// SAFETY: `no_mangle` exports the symbol for C; the `drft_` prefix keeps it unique.
#[no_mangle]
#[allow(unsafe_code)]
pub extern "C" fn drft_storage_align() -> usize {
    align_of::<DrftEvaluator>()
}

/// Whether caller storage can hold a [`DrftEvaluator`]: large enough and aligned.
fn storage_fits(storage: *mut u8, storage_len: usize) -> bool {
    storage_len >= size_of::<DrftEvaluator>()
        && (storage as usize).is_multiple_of(align_of::<DrftEvaluator>())
}

/// The table bytes and a copy of the configuration, both only read.
///
/// # Safety
///
/// `table` non-null and readable for `table_len` bytes, `cfg` non-null and a valid `DrftConfig`.
#[allow(unsafe_code)]
unsafe fn table_and_config<'a>(
    table: *const u8,
    table_len: usize,
    cfg: *const DrftConfig,
) -> (&'a [u8], DrftConfig) {
    // SAFETY: by this function's contract.
    unsafe { (core::slice::from_raw_parts(table, table_len), *cfg) }
}

/// The first `cfg.n_bridges` azimuths (at most `DRFT_MAX_BRIDGES`).
///
/// # Safety
///
/// `azimuth_deg` non-null and readable for `cfg.n_bridges` doubles.
#[allow(unsafe_code)]
unsafe fn azimuth_slice<'a>(azimuth_deg: *const f64, cfg: &DrftConfig) -> &'a [f64] {
    let n = usize::from(cfg.n_bridges).min(DRFT_MAX_BRIDGES);
    // SAFETY: by this function's contract.
    unsafe { core::slice::from_raw_parts(azimuth_deg, n) }
}

/// Moves a made evaluator into caller storage and writes its address to `out`: 0, or the
/// error code of the construction (nothing written then).
///
/// # Safety
///
/// `storage` non-null, writable and [`storage_fits`]; `out` non-null and writable.
#[allow(unsafe_code)]
unsafe fn emplace(
    storage: *mut u8,
    out: *mut *mut DrftEvaluator,
    made: Result<DrftEvaluator, i32>,
) -> i32 {
    match made {
        Ok(ev) => {
            let p = storage.cast::<DrftEvaluator>();
            // SAFETY: by this function's contract.
            unsafe {
                p.write(ev);
                out.write(p);
            }
            0
        }
        Err(code) => code,
    }
}

/// Moves a made evaluator to the heap and writes its address to `out`: 0, or the error code
/// of the construction (nothing written then).
///
/// # Safety
///
/// `out` non-null and writable.
#[allow(unsafe_code)]
unsafe fn boxed(out: *mut *mut DrftEvaluator, made: Result<DrftEvaluator, i32>) -> i32 {
    match made {
        Ok(ev) => {
            // SAFETY: by this function's contract.
            unsafe { out.write(Box::into_raw(Box::new(ev))) };
            0
        }
        Err(code) => code,
    }
}

/// Builds an evaluator in caller storage (no heap): decodes and checks `table`
/// (`table_len` bytes), designs the filters, writes the evaluator to `storage` (at least
/// `drft_storage_size()` bytes aligned to `drft_storage_align()`) and its address to `*out`.
/// Returns 0 or a negative error; on error `*out` is not written.
///
/// # Safety
///
/// `storage` must be writable for `storage_len` bytes, `table` readable for `table_len` bytes, `cfg` a valid `DrftConfig`, `out` writable; none may overlap. Null pointers are refused.
// SAFETY (export): `no_mangle` for C, unique `drft_` prefix; pointer contracts below.
#[no_mangle]
#[allow(unsafe_code)]
pub unsafe extern "C" fn drft_init(
    storage: *mut u8,
    storage_len: usize,
    table: *const u8,
    table_len: usize,
    cfg: *const DrftConfig,
    out: *mut *mut DrftEvaluator,
) -> i32 {
    if storage.is_null() || table.is_null() || cfg.is_null() || out.is_null() || table_len == 0 {
        return DRFT_ERR_NULL;
    }
    if !storage_fits(storage, storage_len) {
        return DRFT_ERR_STORAGE;
    }
    // SAFETY: `table` (non-null, `table_len` readable bytes) and `cfg` by contract.
    let (bytes, c) = unsafe { table_and_config(table, table_len, cfg) };
    // SAFETY: `storage` non-null and fitting (checked), writable; `out` non-null, writable.
    unsafe { emplace(storage, out, DrftEvaluator::new(bytes, &c)) }
}

/// [`drft_init`] into heap storage; free with `drft_destroy`.
///
/// # Safety
///
/// `table` must be readable for `table_len` bytes, `cfg` a valid `DrftConfig`, `out` writable. Null pointers are refused.
// SAFETY (export): `no_mangle` for C, unique `drft_` prefix; pointer contracts below.
#[no_mangle]
#[allow(unsafe_code)]
pub unsafe extern "C" fn drft_create(
    table: *const u8,
    table_len: usize,
    cfg: *const DrftConfig,
    out: *mut *mut DrftEvaluator,
) -> i32 {
    if table.is_null() || cfg.is_null() || out.is_null() || table_len == 0 {
        return DRFT_ERR_NULL;
    }
    // SAFETY: as in drft_init.
    let (bytes, c) = unsafe { table_and_config(table, table_len, cfg) };
    // SAFETY: `out` non-null (checked) and writable by contract.
    unsafe { boxed(out, DrftEvaluator::new(bytes, &c)) }
}

/// [`drft_init`] for a sensor with two horizontal components: `azimuth_deg` holds
/// `cfg->n_bridges` azimuths, degrees clockwise from the sensor's axis 1 (`NAN`: unknown).
/// Feed it with `drft_push2`.
///
/// # Safety
///
/// As `drft_init`; `azimuth_deg` must be readable for `cfg->n_bridges` doubles.
// SAFETY (export): `no_mangle` for C, unique `drft_` prefix; pointer contracts below.
#[no_mangle]
#[allow(unsafe_code)]
pub unsafe extern "C" fn drft_init2(
    storage: *mut u8,
    storage_len: usize,
    table: *const u8,
    table_len: usize,
    cfg: *const DrftConfig,
    azimuth_deg: *const f64,
    out: *mut *mut DrftEvaluator,
) -> i32 {
    if storage.is_null()
        || table.is_null()
        || cfg.is_null()
        || azimuth_deg.is_null()
        || out.is_null()
        || table_len == 0
    {
        return DRFT_ERR_NULL;
    }
    if !storage_fits(storage, storage_len) {
        return DRFT_ERR_STORAGE;
    }
    // SAFETY: as in drft_init.
    let (bytes, c) = unsafe { table_and_config(table, table_len, cfg) };
    // SAFETY: `azimuth_deg` non-null (checked) with `n_bridges` readable doubles by contract.
    let az = unsafe { azimuth_slice(azimuth_deg, &c) };
    // SAFETY: as in drft_init.
    unsafe { emplace(storage, out, DrftEvaluator::new_two_axis(bytes, &c, az)) }
}

/// [`drft_init2`] into heap storage; free with `drft_destroy`.
///
/// # Safety
///
/// As `drft_create`; `azimuth_deg` must be readable for `cfg->n_bridges` doubles.
// SAFETY (export): `no_mangle` for C, unique `drft_` prefix; pointer contracts below.
#[no_mangle]
#[allow(unsafe_code)]
pub unsafe extern "C" fn drft_create2(
    table: *const u8,
    table_len: usize,
    cfg: *const DrftConfig,
    azimuth_deg: *const f64,
    out: *mut *mut DrftEvaluator,
) -> i32 {
    if table.is_null() || cfg.is_null() || azimuth_deg.is_null() || out.is_null() || table_len == 0
    {
        return DRFT_ERR_NULL;
    }
    // SAFETY: as in drft_init2.
    let (bytes, c) = unsafe { table_and_config(table, table_len, cfg) };
    // SAFETY: as in drft_init2.
    let az = unsafe { azimuth_slice(azimuth_deg, &c) };
    // SAFETY: as in drft_create.
    unsafe { boxed(out, DrftEvaluator::new_two_axis(bytes, &c, az)) }
}

/// Processes one sample of two horizontal components (counts along the sensor's axes 1 and
/// 2; any values, clamped to ±full scale). A null `ev` returns `faults = DRFT_FAULT_INVALID`.
///
/// # Safety
///
/// As `drft_push`.
// SAFETY (export): `no_mangle` for C, unique `drft_` prefix; pointer contracts below.
#[no_mangle]
#[allow(unsafe_code)]
pub unsafe extern "C" fn drft_push2(ev: *mut DrftEvaluator, axis1: i32, axis2: i32) -> DrftOutput {
    // SAFETY: as in drft_push.
    match unsafe { ev.as_mut() } {
        Some(e) => e.push2(axis1, axis2),
        None => NULL_EVALUATOR_OUTPUT,
    }
}

/// A heartbeat round (the time base and one heartbeat frame per bridge) after every
/// `period_samples` samples; 0 turns heartbeats off. Returns 0, or `DRFT_ERR_NULL`.
///
/// # Safety
///
/// As `drft_push`.
// SAFETY (export): `no_mangle` for C, unique `drft_` prefix; pointer contracts below.
#[no_mangle]
#[allow(unsafe_code)]
pub unsafe extern "C" fn drft_set_heartbeat(ev: *mut DrftEvaluator, period_samples: u32) -> i32 {
    // SAFETY: as in drft_push.
    match unsafe { ev.as_mut() } {
        Some(e) => {
            e.set_heartbeat(period_samples);
            0
        }
        None => DRFT_ERR_NULL,
    }
}

/// The next sample is taken at `utc_us` microseconds since the Unix epoch (UTC): queues a
/// time-base frame, resent with every heartbeat round.
///
/// # Safety
///
/// As `drft_push`.
// SAFETY (export): `no_mangle` for C, unique `drft_` prefix; pointer contracts below.
#[no_mangle]
#[allow(unsafe_code)]
pub unsafe extern "C" fn drft_set_time_base(ev: *mut DrftEvaluator, utc_us: u64) -> DrftOutput {
    // SAFETY: as in drft_push.
    match unsafe { ev.as_mut() } {
        Some(e) => e.set_time_base(utc_us),
        None => NULL_EVALUATOR_OUTPUT,
    }
}

/// Frees an evaluator made by `drft_create` (null is ignored). Not for `drft_init` storage.
///
/// # Safety
///
/// `ev` must be null or come from `drft_create`, and not be used again.
// SAFETY (export): `no_mangle` for C, unique `drft_` prefix; pointer contracts below.
#[no_mangle]
#[allow(unsafe_code)]
pub unsafe extern "C" fn drft_destroy(ev: *mut DrftEvaluator) {
    if !ev.is_null() {
        // SAFETY: `ev` came from Box::into_raw in drft_create and is freed once, by contract.
        drop(unsafe { Box::from_raw(ev) });
    }
}

/// Processes one sample (sensor counts; any value, clamped to ±full scale). A null `ev`
/// returns `faults = DRFT_FAULT_INVALID`.
///
/// # Safety
///
/// `ev` must be null or a live evaluator from `drft_init`/`drft_create`, not used concurrently.
// SAFETY (export): `no_mangle` for C, unique `drft_` prefix; pointer contracts below.
#[no_mangle]
#[allow(unsafe_code)]
pub unsafe extern "C" fn drft_push(ev: *mut DrftEvaluator, raw: i32) -> DrftOutput {
    // SAFETY: a non-null `ev` points to a live evaluator used by one caller at a time.
    match unsafe { ev.as_mut() } {
        Some(e) => e.push(raw),
        None => NULL_EVALUATOR_OUTPUT,
    }
}

/// Reports `missing` lost samples (raises the gap fault, advances the sample index).
///
/// # Safety
///
/// As `drft_push`.
// SAFETY (export): `no_mangle` for C, unique `drft_` prefix; pointer contracts below.
#[no_mangle]
#[allow(unsafe_code)]
pub unsafe extern "C" fn drft_report_gap(ev: *mut DrftEvaluator, missing: u32) -> DrftOutput {
    // SAFETY: as in drft_push.
    match unsafe { ev.as_mut() } {
        Some(e) => e.report_gap(missing),
        None => NULL_EVALUATOR_OUTPUT,
    }
}

/// Reports the caller's monotonic clock, `now_us` µs, every second or so: a sample rate
/// measured over at least one second that differs from the configured one by more than 2 %
/// raises the rate fault (bit 32). Without these calls a wrong rate cannot be detected.
///
/// # Safety
///
/// As `drft_push`.
// SAFETY (export): `no_mangle` for C, unique `drft_` prefix; pointer contracts below.
#[no_mangle]
#[allow(unsafe_code)]
pub unsafe extern "C" fn drft_report_clock(ev: *mut DrftEvaluator, now_us: u64) -> DrftOutput {
    // SAFETY: as in drft_push.
    match unsafe { ev.as_mut() } {
        Some(e) => e.report_clock(now_us),
        None => NULL_EVALUATOR_OUTPUT,
    }
}

/// Writes the status of `channel` to `*out`; 0 or a negative error.
///
/// # Safety
///
/// `ev` must be null or a live evaluator; `out` null or writable.
// SAFETY (export): `no_mangle` for C, unique `drft_` prefix; pointer contracts below.
#[no_mangle]
#[allow(unsafe_code)]
pub unsafe extern "C" fn drft_status(
    ev: *const DrftEvaluator,
    channel: u8,
    out: *mut DrftStatus,
) -> i32 {
    // SAFETY: a non-null `ev` points to a live evaluator; a non-null `out` is writable.
    let (Some(e), false) = (unsafe { ev.as_ref() }, out.is_null()) else {
        return DRFT_ERR_NULL;
    };
    match e.status(usize::from(channel)) {
        Some(s) => {
            // SAFETY: `out` is non-null and writable (checked above).
            unsafe { out.write(s) };
            0
        }
        None => DRFT_ERR_CHANNEL,
    }
}

/// Encodes the oldest queued message as one COBS frame (ending in 0x00) into `buf`
/// (`cap >= DRFT_MAX_FRAME` bytes) and its length into `*written`. Returns 1 if a frame was
/// written, 0 if the queue is empty, or a negative error.
///
/// # Safety
///
/// `ev` must be null or a live evaluator, not used concurrently; `buf` null or writable for `cap` bytes; `written` null or writable.
// SAFETY (export): `no_mangle` for C, unique `drft_` prefix; pointer contracts below.
#[no_mangle]
#[allow(unsafe_code)]
pub unsafe extern "C" fn drft_next_frame(
    ev: *mut DrftEvaluator,
    buf: *mut u8,
    cap: usize,
    written: *mut usize,
) -> i32 {
    if buf.is_null() || written.is_null() {
        return DRFT_ERR_NULL;
    }
    // SAFETY: a non-null `ev` points to a live evaluator used by one caller at a time.
    let Some(e) = (unsafe { ev.as_mut() }) else {
        return DRFT_ERR_NULL;
    };
    // SAFETY: `buf` is non-null with `cap` writable bytes by contract, not aliased by `ev`.
    let out = unsafe { core::slice::from_raw_parts_mut(buf, cap) };
    match e.next_frame(out) {
        Ok(Some(n)) => {
            // SAFETY: `written` is non-null and writable (checked above).
            unsafe { written.write(n) };
            1
        }
        Ok(None) => {
            // SAFETY: as above.
            unsafe { written.write(0) };
            0
        }
        Err(code) => code,
    }
}

/// Index of the next sample (0 for a null `ev`).
///
/// # Safety
///
/// `ev` must be null or a live evaluator.
// SAFETY (export): `no_mangle` for C, unique `drft_` prefix; pointer contracts below.
#[no_mangle]
#[allow(unsafe_code)]
pub unsafe extern "C" fn drft_sample_index(ev: *const DrftEvaluator) -> u64 {
    // SAFETY: a non-null `ev` points to a live evaluator.
    unsafe { ev.as_ref() }.map_or(0, DrftEvaluator::sample_index)
}

/// Messages dropped because the queue was full (0 for a null `ev`).
///
/// # Safety
///
/// `ev` must be null or a live evaluator.
// SAFETY (export): `no_mangle` for C, unique `drft_` prefix; pointer contracts below.
#[no_mangle]
#[allow(unsafe_code)]
pub unsafe extern "C" fn drft_dropped_messages(ev: *const DrftEvaluator) -> u32 {
    // SAFETY: a non-null `ev` points to a live evaluator.
    unsafe { ev.as_ref() }.map_or(0, DrftEvaluator::dropped_messages)
}

/// A static NUL-terminated English text for a return code.
// SAFETY: `no_mangle` exports the symbol for C; the `drft_` prefix keeps it unique.
#[no_mangle]
#[allow(unsafe_code)]
pub extern "C" fn drft_error_text(code: i32) -> *const c_char {
    let s: &'static [u8] = match code {
        0 => b"ok\0",
        DRFT_ERR_NULL => b"null pointer or empty buffer\0",
        DRFT_ERR_BRIDGES => b"n_bridges must be 1..=16\0",
        DRFT_ERR_MODE => b"mode must be DRFT_MODE_DECK or DRFT_MODE_GROUND\0",
        DRFT_ERR_STORAGE => b"storage too small or misaligned\0",
        DRFT_ERR_CHANNEL => b"channel out of range\0",
        c if c <= DRFT_ERR_CORE_BASE => match CORE_ERRORS.get((DRFT_ERR_CORE_BASE - c) as usize) {
            Some(Error::PeriodOutOfRange) => b"period outside 0.05..=10 s\0",
            Some(Error::DampingOutOfRange) => b"damping ratio outside (0, 0.5]\0",
            Some(Error::RateOutOfRange) => b"sample rate outside 50..=1000 Hz\0",
            Some(Error::CoefficientRange) => b"designed coefficient does not fit Q30\0",
            Some(Error::InputScaleOutOfRange) => b"input full scale or LSB out of range\0",
            Some(Error::BridgeFrequencyOutOfRange) => b"bridge frequency outside 0.5..=5 Hz\0",
            Some(Error::DeckModeNeedsOneBridge) => b"deck mode needs exactly one bridge channel\0",
            Some(Error::AlarmLevelOutOfRange) => {
                b"alarm probability levels must satisfy 0 < caution <= stop < 1\0"
            }
            Some(Error::DetectorSettingOutOfRange) => {
                b"trigger, quiet, stuck, hold or offset setting out of range\0"
            }
            Some(Error::TableTruncated) => b"table truncated\0",
            Some(Error::TableLength) => b"table has trailing bytes after its CRC\0",
            Some(Error::TableBadMagic) => b"table magic is not DRFT\0",
            Some(Error::TableVersion) => b"table format version not supported\0",
            Some(Error::TableBadCrc) => b"table CRC32 mismatch\0",
            Some(Error::TableBody) => b"table body does not decode\0",
            Some(Error::TableDefinition) => b"table made with a different SI definition\0",
            Some(Error::TableEntries) => b"table frequency entries invalid\0",
            Some(Error::FrequencyOutsideTable) => b"bridge frequency outside the table range\0",
            Some(Error::BufferTooSmall) => b"output buffer too small\0",
            Some(Error::MessageDecode) => b"message frame does not decode\0",
            Some(Error::TableBounds(_)) => b"table field out of physical bounds\0",
            Some(Error::ThresholdOutOfRange) => b"alarm threshold not finite or above 1000 m\0",
            Some(Error::AzimuthOutOfRange) => b"bridge azimuth is not a finite number of degrees\0",
            _ => b"unknown firmware_core error\0",
        },
        _ => b"unknown error\0",
    };
    s.as_ptr().cast::<c_char>()
}

#[cfg(test)]
mod tests;
