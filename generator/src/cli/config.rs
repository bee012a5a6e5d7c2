//! Validated configuration of the CLI commands: every number checked once, here, so the
//! commands can assume valid input (the second stage of the CLI: clap parses the text, this module
//! checks the values).

use std::path::{Path, PathBuf};

use crate::bridge::{BridgeProperties, Sdof};
use crate::records::{self, synthetic, Record, RecordError, Unit};

/// An invalid command-line value.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ConfigError {
    /// A value that must be positive and finite.
    #[error("`{name}` = {} must be positive and finite", num(*.value))]
    NotPositive {
        /// Option name.
        name: &'static str,
        /// Value given.
        value: f64,
    },
    /// A damping ratio outside [0, 1).
    #[error("`{name}` = {value} must be a damping ratio in [0, 1)")]
    Damping {
        /// Option name.
        name: &'static str,
        /// Value given.
        value: f64,
    },
    /// `suite:N` outside 1..=22.
    #[error("`{spec}`: the built-in suite has motions suite:1 .. suite:{count}")]
    SuiteIndex {
        /// The record specification given.
        spec: String,
        /// Number of motions in the suite.
        count: usize,
    },
    /// A record file that does not exist.
    #[error("record file {path} does not exist")]
    NoFile {
        /// The path given.
        path: PathBuf,
    },
    /// A unit name that is not g, m/s2 or gal.
    #[error("unknown unit `{unit}` (use g, m/s2 or gal)")]
    Unit {
        /// The unit given.
        unit: String,
    },
    /// `--dt` without `--unit`.
    #[error("`--dt` declares a single-column file and needs `--unit`")]
    DtWithoutUnit,
    /// An empty or reversed period range.
    #[error("period range {t_min}..{t_max} s step {step} s is empty or invalid")]
    Periods {
        /// First period (s).
        t_min: f64,
        /// Last period (s).
        t_max: f64,
        /// Step (s).
        step: f64,
    },
    /// A value outside the range the option accepts.
    #[error("`{name}` = {} is outside {} ..= {} {unit}", num(*.value), num(*.lo), num(*.hi))]
    OutOfRange {
        /// Option name.
        name: &'static str,
        /// Value given.
        value: f64,
        /// Smallest accepted value.
        lo: f64,
        /// Largest accepted value.
        hi: f64,
        /// Unit of the bounds.
        unit: &'static str,
    },
    /// A miniSEED channel selector that is not NET.STA.LOC.CHA or a channel code.
    #[error("`--channel` {reason}")]
    Channel {
        /// What is wrong with it.
        reason: String,
    },
    /// Neither a pier height nor a target frequency.
    #[error("give pier heights (`--pier-height`) or a target frequency (`--bridge-freq`)")]
    BridgeNothingToDo,
    /// JSON and CSV both asked on standard output.
    #[error("`--json` and `--csv -` both print to standard output: give `--csv` a file")]
    StdoutTwice,
}

pub use crate::units::num;

/// Checks a positive finite value.
pub fn positive(name: &'static str, value: f64) -> Result<f64, ConfigError> {
    if value > 0.0 && value.is_finite() {
        Ok(value)
    } else {
        Err(ConfigError::NotPositive { name, value })
    }
}

/// Largest target PGA of `--pga` (m/s²): the readers' bound on any ground acceleration
/// (100 g, [`records::MAX_ABS_ACC_MPS2`]); beyond it the scaled record and the deck response
/// leave the range a ground motion can have (and, near the f64 range, overflow).
pub const MAX_PGA_MPS2: f64 = records::MAX_ABS_ACC_MPS2;

pub use crate::bridge::MAX_BRIDGE_FREQ_HZ;

/// Checks a finite value in `lo ..= hi` (`unit` names the unit in the message; NaN fails).
pub fn in_range(
    name: &'static str,
    value: f64,
    lo: f64,
    hi: f64,
    unit: &'static str,
) -> Result<f64, ConfigError> {
    if value >= lo && value <= hi {
        Ok(value)
    } else {
        Err(ConfigError::OutOfRange {
            name,
            value,
            lo,
            hi,
            unit,
        })
    }
}

/// Checks a positive PGA of at most [`MAX_PGA_MPS2`].
pub fn pga(name: &'static str, value: f64) -> Result<f64, ConfigError> {
    positive(name, value)?;
    in_range(name, value, 0.0, MAX_PGA_MPS2, "m/s2")
}

/// Checks a positive bridge frequency of at most [`MAX_BRIDGE_FREQ_HZ`].
pub fn bridge_freq(name: &'static str, value: f64) -> Result<f64, ConfigError> {
    positive(name, value)?;
    in_range(name, value, 0.0, MAX_BRIDGE_FREQ_HZ, "Hz")
}

/// Checks a positive train speed (km/h) of at most [`crate::campaign::run::MAX_SPEED_KMH`].
pub fn speed_kmh(name: &'static str, value: f64) -> Result<f64, ConfigError> {
    in_range(
        name,
        value,
        f64::MIN_POSITIVE,
        crate::campaign::run::MAX_SPEED_KMH,
        "km/h",
    )
}

/// Checks a positive run duration (s) of at most [`crate::campaign::run::MAX_TAIL_S`].
pub fn duration_s(name: &'static str, value: f64) -> Result<f64, ConfigError> {
    positive(name, value)?;
    in_range(name, value, 0.0, crate::campaign::run::MAX_TAIL_S, "s")
}

/// Checks a damping ratio in [0, 1).
pub fn damping(name: &'static str, value: f64) -> Result<f64, ConfigError> {
    if (0.0..1.0).contains(&value) {
        Ok(value)
    } else {
        Err(ConfigError::Damping { name, value })
    }
}

/// Largest miniSEED gain accepted (counts per m/s²): a 32-bit digitiser spans 2^31 counts,
/// so 1e12 counts per m/s² would clip at 2 mm/s²; beyond it the gain is a unit error.
pub const MAX_GAIN: f64 = 1e12;

/// Checks the miniSEED options of the command line: the channel selector's syntax and a
/// positive gain of at most [`MAX_GAIN`] counts per m/s².
pub fn mseed_options(
    channel: Option<&str>,
    gain: Option<f64>,
    stations: Option<&Path>,
) -> Result<records::MseedOptions, ConfigError> {
    if let Some(c) = channel {
        records::mseed::check_selector(c).map_err(|reason| ConfigError::Channel { reason })?;
    }
    let gain = match gain {
        Some(g) => Some(in_range(
            "--gain",
            positive("--gain", g)?,
            0.0,
            MAX_GAIN,
            "counts per m/s2",
        )?),
        None => None,
    };
    if let Some(p) = stations {
        if !p.is_file() {
            return Err(ConfigError::NoFile {
                path: p.to_path_buf(),
            });
        }
    }
    Ok(records::MseedOptions {
        channel: channel.map(str::to_owned),
        gain,
        stations: stations.map(Path::to_path_buf),
    })
}

/// Where a command takes its ground motion from.
#[derive(Debug, Clone, PartialEq)]
pub enum RecordSource {
    /// A file, format detected or declared.
    File {
        /// Path of the file.
        path: PathBuf,
        /// Declared unit (two-column or single-column text).
        unit: Option<Unit>,
        /// Declared time step: the file is single-column (s).
        dt: Option<f64>,
        /// Header lines to skip in a single-column file.
        skip: usize,
        /// Component of a multi-component file (JMA `NS`, `EW`, `UD`).
        component: Option<String>,
        /// Channel selection and gain of a miniSEED file.
        mseed: records::MseedOptions,
    },
    /// Motion `index` (0-based) of the built-in suite, written `suite:N` with N = 1..22.
    Suite(usize),
}

impl RecordSource {
    /// Parses `suite:N` or a path, with the optional declarations of the command line.
    pub fn parse(
        spec: &str,
        unit: Option<&str>,
        dt: Option<f64>,
        skip: usize,
        component: Option<&str>,
    ) -> Result<RecordSource, ConfigError> {
        let count = synthetic::SCENARIOS.len();
        if let Some(n) = spec.strip_prefix("suite:") {
            return match n.parse::<usize>() {
                Ok(k) if (1..=count).contains(&k) => Ok(RecordSource::Suite(k - 1)),
                _ => Err(ConfigError::SuiteIndex {
                    spec: spec.into(),
                    count,
                }),
            };
        }
        let path = PathBuf::from(spec);
        if !path.is_file() {
            return Err(ConfigError::NoFile { path });
        }
        let unit = match unit {
            Some(u) => Some(Unit::parse(u).ok_or_else(|| ConfigError::Unit { unit: u.into() })?),
            None => None,
        };
        let dt = match dt {
            Some(d) => {
                if unit.is_none() {
                    return Err(ConfigError::DtWithoutUnit);
                }
                positive("--dt", d)?;
                Some(in_range("--dt", d, 0.0, records::MAX_DT_S, "s")?)
            }
            None => None,
        };
        Ok(RecordSource::File {
            path,
            unit,
            dt,
            skip,
            component: component.map(str::to_owned),
            mseed: records::MseedOptions::default(),
        })
    }

    /// The source with the options of a miniSEED file (no effect on other sources).
    pub fn with_mseed(mut self, opts: records::MseedOptions) -> RecordSource {
        if let RecordSource::File { mseed, .. } = &mut self {
            *mseed = opts;
        }
        self
    }

    /// Reads the record.
    pub fn load(&self) -> Result<Record, RecordError> {
        match self {
            RecordSource::Suite(i) => Ok(synthetic::suite_motion(*i)),
            RecordSource::File {
                path,
                unit,
                dt,
                skip,
                component,
                mseed,
            } => load_file(path, *unit, *dt, *skip, component.as_deref(), mseed),
        }
    }
}

fn load_file(
    path: &Path,
    unit: Option<Unit>,
    dt: Option<f64>,
    skip: usize,
    component: Option<&str>,
    mseed: &records::MseedOptions,
) -> Result<Record, RecordError> {
    match (unit, dt) {
        (Some(u), Some(d)) => records::text::read_single_column(path, u, d, skip),
        (Some(u), None) => records::text::read_two_column(path, Some(u), None),
        _ => {
            if component.is_none() {
                return records::read_record_with(path, mseed);
            }
            let all = records::read_components_with(path, mseed)?;
            match component {
                None => Ok(all
                    .into_iter()
                    .next()
                    .expect("readers return >= 1 component")),
                Some(c) => {
                    let available = all
                        .iter()
                        .filter_map(|r| r.meta.component.clone())
                        .collect::<Vec<_>>()
                        .join(", ");
                    all.into_iter()
                        .find(|r| {
                            r.meta
                                .component
                                .as_deref()
                                .map(|x| x.eq_ignore_ascii_case(c))
                                .unwrap_or(false)
                        })
                        .ok_or_else(|| RecordError::NoComponent {
                            path: path.to_path_buf(),
                            component: c.into(),
                            available,
                        })
                }
            }
        }
    }
}

/// How a command prints a table.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum OutputFormat {
    /// Aligned text for people.
    #[default]
    Table,
    /// JSON.
    Json,
    /// CSV.
    Csv,
}

/// `generator ims`.
#[derive(Debug, Clone, PartialEq)]
pub struct ImsConfig {
    /// The motion.
    pub source: RecordSource,
    /// Target PGA (m/s²), if scaling.
    pub pga: Option<f64>,
    /// Bridge SDOF for the deck IMs.
    pub bridge: Option<Sdof>,
    /// Output format.
    pub output: OutputFormat,
}

/// `generator spectrum`.
#[derive(Debug, Clone, PartialEq)]
pub struct SpectrumConfig {
    /// The motion.
    pub source: RecordSource,
    /// Target PGA (m/s²), if scaling.
    pub pga: Option<f64>,
    /// Bridge SDOF for the deck spectrum.
    pub bridge: Option<Sdof>,
    /// Damping ratio of the spectrum.
    pub zeta: f64,
    /// Periods (s).
    pub periods: Vec<f64>,
    /// CSV output file (`None`: standard output).
    pub csv: Option<PathBuf>,
    /// SVG plot file.
    pub plot: Option<PathBuf>,
}

/// `generator bridge`.
#[derive(Debug, Clone, PartialEq)]
pub struct BridgeConfig {
    /// Girder and pier properties.
    pub props: BridgeProperties,
    /// Pier heights to evaluate (m).
    pub heights: Vec<f64>,
    /// Target frequency (Hz) whose pier height is wanted.
    pub target_freq: Option<f64>,
    /// Output format.
    pub output: OutputFormat,
}

/// `generator suite`.
#[derive(Debug, Clone, PartialEq)]
pub struct SuiteConfig {
    /// Output folder.
    pub out: PathBuf,
    /// FEMA folder to compare with, if given.
    pub fema: Option<PathBuf>,
}

/// Uniform period grid t_min..=t_max by `step`, built from integer multiples (no drift).
pub fn period_range(t_min: f64, t_max: f64, step: f64) -> Result<Vec<f64>, ConfigError> {
    let bad = ConfigError::Periods { t_min, t_max, step };
    if !(t_min > 0.0 && t_max >= t_min && step > 0.0 && t_max.is_finite()) {
        return Err(bad);
    }
    let n = ((t_max - t_min) / step + 1e-9).floor() as usize + 1;
    if n > 100_000 {
        return Err(bad);
    }
    Ok((0..n).map(|k| t_min + k as f64 * step).collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn validation() {
        assert!(positive("x", 0.0).is_err());
        assert!(positive("x", f64::NAN).is_err());
        assert!(damping("z", 1.0).is_err());
        assert_eq!(
            RecordSource::parse("suite:3", None, None, 0, None),
            Ok(RecordSource::Suite(2))
        );
        assert!(matches!(
            RecordSource::parse("suite:23", None, None, 0, None),
            Err(ConfigError::SuiteIndex { .. })
        ));
        assert!(matches!(
            RecordSource::parse("/nonexistent/file.AT2", None, None, 0, None),
            Err(ConfigError::NoFile { .. })
        ));
        assert_eq!(period_range(0.05, 5.0, 0.01).unwrap().len(), 496);
        assert!(period_range(1.0, 0.5, 0.01).is_err());
    }
}
