//! The argument groups that several commands share (`#[command(flatten)]`), so that one idea has
//! one spelling, one unit and one help text everywhere: the record and its reading, the bridge of
//! the decoupled method, the bridge's sections, the vehicle, the track irregularity, the
//! components of a record folder and the output formats.

use std::path::{Path, PathBuf};

use clap::{Args, ValueEnum};

use super::config::{self, ConfigError, OutputFormat, RecordSource};
use crate::bridge::{BridgeProperties, Sdof};
use crate::records;
use crate::track::irregularity::{GermanLevel, IrregularitySettings};

/// How to read a miniSEED file (shared by every command that reads records).
#[derive(Debug, Clone, Default, Args)]
pub struct MseedArgs {
    /// miniSEED channel: NET.STA.LOC.CHA (codes may hold * and ?, empty location as `..`)
    /// or a channel code such as HNE or HN?.
    #[arg(long)]
    pub channel: Option<String>,
    /// miniSEED gain: counts per m/s2 (for every channel read; overrides the station file).
    #[arg(long)]
    pub gain: Option<f64>,
    /// miniSEED station file: lines `NET.STA.LOC.CHA GAIN` (counts per m/s2, globs allowed);
    /// default STATIONS.txt beside the record when it exists.
    #[arg(long)]
    pub stations: Option<PathBuf>,
}

impl MseedArgs {
    /// The checked options.
    pub fn options(&self) -> Result<records::MseedOptions, ConfigError> {
        config::mseed_options(self.channel.as_deref(), self.gain, self.stations.as_deref())
    }
}

/// Which record to read and how, and its scaling (shared by every command that reads one).
#[derive(Debug, Clone, Args)]
pub struct RecordInput {
    /// Record file (format detected) or `suite:N` (N = 1..22) for a built-in motion.
    pub record: String,
    /// Unit of a plain-text file's acceleration column: g, m/s2 or gal.
    #[arg(long)]
    pub unit: Option<String>,
    /// Time step (s) of a single-column file (needs --unit).
    #[arg(long)]
    pub dt: Option<f64>,
    /// Header lines to skip in a single-column file.
    #[arg(long, default_value_t = 0)]
    pub skip: usize,
    /// Component of a multi-component file (JMA CSV: NS, EW, UD).
    #[arg(long)]
    pub component: Option<String>,
    /// Scale the record to this PGA (m/s2) first.
    #[arg(long)]
    pub pga: Option<f64>,
    /// miniSEED channel and gain.
    #[command(flatten)]
    pub mseed: MseedArgs,
}

impl RecordInput {
    /// Where the record comes from, with its declared format, checked.
    pub fn source(&self) -> Result<RecordSource, ConfigError> {
        let mseed = self.mseed.options()?;
        Ok(RecordSource::parse(
            &self.record,
            self.unit.as_deref(),
            self.dt,
            self.skip,
            self.component.as_deref(),
        )?
        .with_mseed(mseed))
    }
    /// The target PGA (m/s²), checked.
    pub fn pga(&self) -> Result<Option<f64>, ConfigError> {
        self.pga.map(|p| config::pga("--pga", p)).transpose()
    }
}

/// How to read the record (shared by `ims`, `spectrum` and `simulate`), with an optional bridge.
#[derive(Debug, Clone, Args)]
pub struct RecordArgs {
    /// The record and its scaling.
    #[command(flatten)]
    pub input: RecordInput,
    /// Bridge SDOF frequency (Hz): adds the absolute deck motion.
    #[arg(long)]
    pub bridge_freq: Option<f64>,
    /// Damping ratio of the bridge SDOF.
    #[arg(long, default_value_t = 0.05)]
    pub bridge_zeta: f64,
}

impl RecordArgs {
    /// Where the record comes from ([`RecordInput::source`]).
    pub fn source(&self) -> Result<RecordSource, ConfigError> {
        self.input.source()
    }
    /// The target PGA ([`RecordInput::pga`]).
    pub fn pga(&self) -> Result<Option<f64>, ConfigError> {
        self.input.pga()
    }
    /// The bridge SDOF, if a frequency is given, checked.
    pub fn bridge(&self) -> Result<Option<Sdof>, ConfigError> {
        let zeta = config::damping("--bridge-zeta", self.bridge_zeta)?;
        self.bridge_freq
            .map(|f| config::bridge_freq("--bridge-freq", f).map(|f| Sdof::from_frequency(f, zeta)))
            .transpose()
    }
}

/// Whether an output path names standard output (`-`).
pub fn is_stdout(path: &Path) -> bool {
    path.as_os_str() == "-"
}

/// The output of a command that prints one table: text, JSON or CSV.
#[derive(Debug, Clone, Args)]
pub struct FormatArgs {
    /// Print JSON instead of the text table.
    #[arg(long)]
    pub json: bool,
    /// Write the table as CSV to PATH; `-` (or no PATH) prints it instead of the text table.
    #[arg(long, value_name = "PATH", num_args = 0..=1, default_missing_value = "-")]
    pub csv: Option<PathBuf>,
}

impl FormatArgs {
    /// What standard output gets, and the CSV file to write besides, if any.
    pub fn outputs(&self) -> Result<(OutputFormat, Option<&Path>), ConfigError> {
        let csv_on_stdout = self.csv.as_deref().is_some_and(is_stdout);
        match (self.json, csv_on_stdout) {
            (true, true) => Err(ConfigError::StdoutTwice),
            (false, true) => Ok((OutputFormat::Csv, None)),
            (json, false) => Ok((
                if json {
                    OutputFormat::Json
                } else {
                    OutputFormat::Table
                },
                self.csv.as_deref(),
            )),
        }
    }
}

/// The girder and pier properties of a bridge, each overriding the section set's value
/// (the paper's Table 1 bridge unless a command chooses another set).
#[derive(Debug, Clone, Copy, Default, Args)]
pub struct SectionArgs {
    /// Span carried by one pier (m).
    #[arg(long)]
    pub span: Option<f64>,
    /// Girder cross-section area (m2).
    #[arg(long)]
    pub girder_area: Option<f64>,
    /// Girder density (kg/m3).
    #[arg(long)]
    pub girder_density: Option<f64>,
    /// Extra constant load per pier (kg).
    #[arg(long)]
    pub extra_mass: Option<f64>,
    /// Pier cross-section area (m2).
    #[arg(long)]
    pub pier_area: Option<f64>,
    /// Pier density (kg/m3).
    #[arg(long)]
    pub pier_density: Option<f64>,
    /// Pier second moment of area for transverse bending (m4).
    #[arg(long)]
    pub pier_inertia: Option<f64>,
    /// Pier Young's modulus (Pa).
    #[arg(long)]
    pub pier_modulus: Option<f64>,
}

impl SectionArgs {
    /// Sets the given properties in `props`; true if any was given.
    pub fn apply(&self, props: &mut BridgeProperties) -> bool {
        let overrides = [
            (self.span, &mut props.span),
            (self.girder_area, &mut props.girder_area),
            (self.girder_density, &mut props.girder_density),
            (self.extra_mass, &mut props.extra_mass),
            (self.pier_area, &mut props.pier_area),
            (self.pier_density, &mut props.pier_density),
            (self.pier_inertia, &mut props.pier_inertia),
            (self.pier_modulus, &mut props.pier_modulus),
        ];
        let mut any = false;
        for (v, t) in overrides {
            if let Some(v) = v {
                *t = v;
                any = true;
            }
        }
        any
    }
}

/// The vehicle of a simulation: its parameter set and its wheel profile.
#[derive(Debug, Clone, Args)]
pub struct VehicleArgs {
    /// Vehicle parameter set (crh380a, zhai-passenger) or a JSON file.
    #[arg(long, default_value = "crh380a")]
    pub vehicle: String,
    /// Wheel profile: `lma-cone` (1:40 cone up to the nominal circle) or `lma-fitted` (fitted
    /// to the digitised LMA wheel).
    #[arg(long, default_value = crate::contact::DEFAULT_WHEEL.name())]
    pub wheel: crate::contact::Wheel,
}

/// Track irregularity choice.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Irregularity {
    /// Perfect track.
    None,
    /// German high-speed spectra, low disturbance.
    GermanLow,
    /// German high-speed spectra, high disturbance.
    GermanHigh,
}

impl Irregularity {
    /// The synthesis settings (`None` for the perfect track).
    pub fn settings(self) -> Option<IrregularitySettings> {
        match self {
            Irregularity::None => None,
            Irregularity::GermanLow => Some(IrregularitySettings::default()),
            Irregularity::GermanHigh => Some(IrregularitySettings {
                level: GermanLevel::High,
                ..Default::default()
            }),
        }
    }
}

/// The track irregularity of a run.
#[derive(Debug, Clone, Copy, Args)]
pub struct IrregularityArgs {
    /// Track irregularity (the option without a value: german-low).
    #[arg(
        long,
        value_enum,
        default_value_t = Irregularity::None,
        num_args = 0..=1,
        default_missing_value = "german-low"
    )]
    pub irregularity: Irregularity,
}

/// Which horizontal components of each record of a folder.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Components {
    /// The first component of each record in MANIFEST order (22 for FEMA).
    First,
    /// Both horizontal components (44 for FEMA).
    Both,
}
