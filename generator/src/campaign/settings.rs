//! What determines a campaign (its settings, with their defaults and limits, validated once), the
//! description file written beside its checkpoint, and the campaign's errors.

use crate::bridge::DeckModel;
use crate::bridge::MAX_BRIDGE_FREQ_HZ;
use crate::campaign::bake;
use crate::campaign::checkpoint::CheckpointError;
use crate::campaign::ida::IdaSettings;
use crate::campaign::{ReduceSettings, Shard};
use crate::records;
use crate::track::irregularity::IrregularitySettings;
use crate::units::num;
use crate::vehicle::criteria::{Criterion, CriterionSet};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// Where the ground motions come from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum RecordSource {
    /// The built-in synthetic suite (22 motions).
    Builtin,
    /// A folder with a MANIFEST.csv (or record files), first component or both.
    Folder {
        /// The folder.
        path: PathBuf,
        /// Both horizontal components (44 for the FEMA set) instead of the first.
        both: bool,
    },
}

/// Everything that determines a campaign's results (hashed into the checkpoint header).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CampaignSettings {
    /// Ground motions.
    pub records: RecordSource,
    /// Use only the first `n` records (none: all).
    pub max_records: Option<usize>,
    /// Truncate each record to this duration (s), for quick runs (none: whole records).
    pub max_duration: Option<f64>,
    /// Bridge frequencies (Hz).
    pub freqs: Vec<f64>,
    /// Bridge SDOF damping ratio.
    pub bridge_damping: f64,
    /// Train speed (km/h).
    pub speed_kmh: f64,
    /// Vehicle: a set name (`crh380a`, `zhai-passenger`) or a JSON file.
    pub vehicle: String,
    /// Track irregularity (none: perfect track).
    pub irregularity: Option<IrregularitySettings>,
    /// IDA settings.
    pub ida: IdaSettings,
    /// Integration step (s).
    pub dt: f64,
    /// Free-vibration tail after each record (s).
    pub tail: f64,
    /// Derailment criterion: maximum wheel lift (m).
    pub criterion: f64,
    /// Reduction (fit of record, bootstrap).
    pub reduce: ReduceSettings,
    /// Deck motion imposed on the track (not written for the paper's girder deck, so that its
    /// settings and checkpoint key are those of a campaign without this field).
    #[serde(default, skip_serializing_if = "DeckModel::is_girder")]
    pub deck_model: DeckModel,
    /// Rail top above the pier top (m) for [`DeckModel::RailLevel`] (none: the default
    /// [`crate::bridge::DEFAULT_RAIL_HEIGHT`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rail_height: Option<f64>,
    /// Derailment criteria, canonical order, the first baked and reported as the campaign's
    /// (not written for the lift alone, so that such a campaign's settings and checkpoint key
    /// are those of a campaign without this field).
    #[serde(default = "lift_only", skip_serializing_if = "is_lift_only")]
    pub criteria: Vec<Criterion>,
}

fn lift_only() -> Vec<Criterion> {
    vec![Criterion::Lift]
}

pub(crate) fn is_lift_only(c: &[Criterion]) -> bool {
    c == [Criterion::Lift]
}

impl Default for CampaignSettings {
    /// The paper's campaign on the built-in suite: 0.5..5.0 Hz step 0.25 Hz, 5 % bridge damping,
    /// crh380a at 300 km/h, perfect track, IDA from 1.0 m/s² by 0.1 m/s² to 20 m/s² (bracketed
    /// search), dt = 0.1 ms, 2 s tail, 28 mm, the deck at rail level.
    fn default() -> Self {
        CampaignSettings {
            records: RecordSource::Builtin,
            max_records: None,
            max_duration: None,
            freqs: (0..19).map(|i| 0.5 + 0.25 * i as f64).collect(),
            bridge_damping: 0.05,
            speed_kmh: 300.0,
            vehicle: "crh380a".into(),
            irregularity: None,
            ida: IdaSettings::default(),
            dt: 1e-4,
            tail: 2.0,
            criterion: crate::vehicle::criteria::DERAIL_LIFT,
            reduce: ReduceSettings::default(),
            deck_model: DeckModel::RailLevel,
            rail_height: None,
            criteria: lift_only(),
        }
    }
}

/// Most bridge frequencies a campaign may have (the paper's campaign has 19).
pub const MAX_FREQS: usize = 1000;
/// Most PGA grid steps from the start to the cap (the paper's grid 1.0..20.0 by 0.1 has 190).
pub const MAX_PGA_STEPS: f64 = 100_000.0;
/// Most bootstrap resamples.
pub const MAX_BOOTSTRAP: usize = 1_000_000;
/// Most worker threads.
pub const MAX_THREADS: usize = 1024;
/// Fastest train speed accepted (km/h): the wheel-rail speed record is 574.8 km/h.
pub const MAX_SPEED_KMH: f64 = 600.0;
/// Integration step bounds (s): the contact needs at most 1 ms; below 1 µs a run would take
/// ten thousand times the default's steps for nothing.
pub const DT_RANGE_S: (f64, f64) = (1e-6, 1e-3);
/// Longest free-vibration tail after a record (s).
pub const MAX_TAIL_S: f64 = 600.0;

impl CampaignSettings {
    /// Checks every number before any work is sized by it (grids, durations, counts); NaN and
    /// infinities are refused by name. Called on the command line's settings and again on the
    /// settings read back from a shard's `campaign.json`.
    pub fn validate(&self) -> Result<(), SettingsError> {
        use SettingsError as E;
        let within = |v: f64, lo: f64, hi: f64| v >= lo && v <= hi;
        if self.freqs.is_empty() || self.freqs.len() > MAX_FREQS {
            return Err(E::FrequencyCount(self.freqs.len()));
        }
        if let Some(f) = self
            .freqs
            .iter()
            .find(|f| !within(**f, f64::MIN_POSITIVE, MAX_BRIDGE_FREQ_HZ))
        {
            return Err(E::Frequency(*f));
        }
        if self.max_records == Some(0) {
            return Err(E::NoRecords);
        }
        if let Some(d) = self.max_duration {
            if !(d > 0.0 && d.is_finite()) {
                return Err(E::MaxDuration(d));
            }
        }
        if !(0.0..1.0).contains(&self.bridge_damping) {
            return Err(E::Damping(self.bridge_damping));
        }
        if !within(self.speed_kmh, f64::MIN_POSITIVE, MAX_SPEED_KMH) {
            return Err(E::Speed(self.speed_kmh));
        }
        let ida = &self.ida;
        let grid = PgaGrid {
            start: ida.start,
            step: ida.step,
            cap: ida.cap,
        };
        let max_pga = records::MAX_ABS_ACC_MPS2;
        if !(within(ida.start, f64::MIN_POSITIVE, max_pga)
            && within(ida.cap, ida.start, max_pga)
            && ida.step > 0.0
            && ida.step.is_finite())
        {
            return Err(E::PgaGrid(grid));
        }
        let steps = (ida.cap - ida.start) / ida.step;
        if steps.is_nan() || steps > MAX_PGA_STEPS {
            return Err(E::PgaSteps(grid, steps.floor()));
        }
        if let crate::campaign::ida::Search::Bracket { stride: 0 } = ida.search {
            return Err(E::Stride);
        }
        if let Some(tol) = ida.refine {
            // below step / 2^30 the bisection would stop on rounding, not on the tolerance
            if !(tol < ida.step && tol >= ida.step * 2f64.powi(-30)) {
                return Err(E::Refine {
                    tol,
                    step: ida.step,
                });
            }
        }
        if !within(self.dt, DT_RANGE_S.0, DT_RANGE_S.1) {
            return Err(E::Dt(self.dt));
        }
        if !within(self.tail, 0.0, MAX_TAIL_S) {
            return Err(E::Tail(self.tail));
        }
        if !(self.criterion > 0.0 && self.criterion.is_finite()) {
            return Err(E::LiftCriterion(self.criterion));
        }
        let set = CriterionSet::of(&self.criteria);
        if self.criteria.is_empty() || set.members() != self.criteria {
            return Err(E::Criteria(self.criteria.clone()));
        }
        let r = &self.reduce;
        if r.n_boot > MAX_BOOTSTRAP {
            return Err(E::Bootstrap(r.n_boot));
        }
        if !(r.level > 0.0 && r.level < 1.0) {
            return Err(E::Level(r.level));
        }
        Ok(())
    }
}

/// The PGA grid of an IDA (m/s²), as a settings error shows it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PgaGrid {
    /// First PGA.
    pub start: f64,
    /// Step.
    pub step: f64,
    /// Cap.
    pub cap: f64,
}

impl std::fmt::Display for PgaGrid {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "PGA grid start {} step {} cap {} m/s2",
            num(self.start),
            num(self.step),
            num(self.cap)
        )
    }
}

/// A campaign setting out of its range, named as the command line spells it.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SettingsError {
    /// Too few or too many bridge frequencies.
    #[error("{0} bridge frequencies: a campaign needs 1 ..= {MAX_FREQS}")]
    FrequencyCount(usize),
    /// A frequency not in (0, MAX_BRIDGE_FREQ_HZ].
    #[error("bridge frequency {} Hz: must be positive and at most {MAX_BRIDGE_FREQ_HZ} Hz", num(*.0))]
    Frequency(f64),
    /// `--max-records 0`.
    #[error("--max-records must be at least 1")]
    NoRecords,
    /// A record duration limit that is not positive and finite.
    #[error("--max-duration = {} s: must be positive and finite", num(*.0))]
    MaxDuration(f64),
    /// Bridge damping outside [0, 1).
    #[error("bridge damping {0} must be in [0, 1)")]
    Damping(f64),
    /// Train speed outside (0, MAX_SPEED_KMH].
    #[error("speed {} km/h must be positive and at most {MAX_SPEED_KMH} km/h", num(*.0))]
    Speed(f64),
    /// A PGA grid outside (0, 100 g] or with a step that is not positive and finite.
    #[error("{0}: need 0 < start <= cap <= {max} m/s2 (100 g) and a positive finite step", max = records::MAX_ABS_ACC_MPS2)]
    PgaGrid(PgaGrid),
    /// A PGA grid with more steps than MAX_PGA_STEPS.
    #[error("{0} has {n} steps, more than {MAX_PGA_STEPS}", n = num(*.1))]
    PgaSteps(PgaGrid, f64),
    /// A bracketed search with a stride of zero steps.
    #[error("the bracketed search needs a stride of at least 1 step (--stride)")]
    Stride,
    /// A bisection tolerance not below the step or below step / 2^30.
    #[error("--refine = {} m/s2: must be below the step {} and at least step / 2^30", num(*.tol), num(*.step))]
    Refine {
        /// Tolerance (m/s²).
        tol: f64,
        /// PGA step (m/s²).
        step: f64,
    },
    /// An integration step outside DT_RANGE_S.
    #[error("integration step {} s must be in {} ..= {} s", num(*.0), DT_RANGE_S.0, DT_RANGE_S.1)]
    Dt(f64),
    /// A free-vibration tail outside [0, MAX_TAIL_S].
    #[error("tail {} s must be in 0 ..= {MAX_TAIL_S} s", num(*.0))]
    Tail(f64),
    /// A wheel-lift limit that is not positive and finite.
    #[error("wheel-lift criterion {0} m must be positive")]
    LiftCriterion(f64),
    /// An empty, repeated or out-of-order criterion list.
    #[error("criteria {0:?}: need at least one, each once, in the order lift, yq, unloading, track-shift, overturning, any")]
    Criteria(Vec<Criterion>),
    /// More bootstrap resamples than MAX_BOOTSTRAP.
    #[error("--bootstrap {0} exceeds {MAX_BOOTSTRAP} resamples")]
    Bootstrap(usize),
    /// A confidence level outside (0, 1).
    #[error("bootstrap confidence level {0} must be in (0, 1)")]
    Level(f64),
}

/// Campaign errors.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// Reading the records.
    #[error(transparent)]
    Records(#[from] records::RecordError),
    /// The vehicle.
    #[error(transparent)]
    Vehicle(#[from] crate::vehicle::VehicleError),
    /// The settings.
    #[error(transparent)]
    Settings(#[from] SettingsError),
    /// The contact model.
    #[error("contact model: {0}")]
    Contact(#[from] crate::contact::ContactError),
    /// The checkpoint.
    #[error(transparent)]
    Checkpoint(#[from] CheckpointError),
    /// Baking.
    #[error(transparent)]
    Bake(#[from] bake::BakeError),
    /// Plotting.
    #[error(transparent)]
    Plot(#[from] crate::plots::PlotError),
    /// A file could not be read or written.
    #[error(transparent)]
    File(#[from] crate::files::FileError),
    /// Invalid settings or inputs.
    #[error("{0}")]
    Invalid(String),
}

pub(crate) fn io(path: &Path) -> impl Fn(std::io::Error) -> RunError + '_ {
    move |source| crate::files::FileError::io(path, source).into()
}

/// The description of a campaign written beside its checkpoint (`campaign.json`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CampaignFile {
    /// Settings.
    pub settings: CampaignSettings,
    /// Record names in campaign order.
    pub record_names: Vec<String>,
    /// Hash of the records.
    pub records_sha256: String,
    /// Name of the vehicle set.
    pub vehicle_name: String,
    /// Hash of settings, records, vehicle parameters and program version (the checkpoint key).
    pub settings_hash: String,
    /// The shard this folder holds.
    pub shard: Shard,
}
