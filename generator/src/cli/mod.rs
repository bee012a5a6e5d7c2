//! Command-line interface (clap derive): one variant of [`Command`] per subcommand, each with
//! its own `Args` struct and `run` function in a module of this file. Adding a subcommand is
//! adding a variant, an args struct and a module; [`Cli::run`] dispatches.
//!
//! Arguments are converted into the validated configurations of [`crate::cli::config`] before any
//! work is done; errors are [`CliError`] values whose `source()` chain `main` prints.

use std::io::Write;
use std::path::{Path, PathBuf};

use clap::{Args, Parser, Subcommand};

use crate::bridge::{self, BridgeProperties, Sdof};
use crate::plots::{self, Chart, PlotError, Series};
use crate::records::{self, synthetic, ComponentChoice, Record, RecordError};
use crate::spectra::{self, Ims};
use crate::units;
use config::{ConfigError, OutputFormat, RecordSource};

mod assess;
pub mod bridge_cmd;
mod campaign;
mod compare;
pub mod config;
mod deck;
mod decode;
pub mod ims;
mod listen;
mod replay;
mod replot;
pub mod spectrum;
pub mod suite;
mod vehicle_cmds;
mod verify;

/// Everything a command can fail with.
#[derive(Debug, thiserror::Error)]
pub enum CliError {
    /// An invalid option value.
    #[error("invalid arguments")]
    Config(#[from] ConfigError),
    /// A record could not be read.
    #[error("cannot read the ground motion")]
    Record(#[from] RecordError),
    /// A bridge description is invalid.
    #[error("invalid bridge")]
    Bridge(#[from] bridge::SdofError),
    /// An output file could not be written.
    #[error("cannot write {path}")]
    Write {
        /// File (or `<stdout>`).
        path: PathBuf,
        /// Underlying error.
        source: std::io::Error,
    },
    /// A plot could not be drawn.
    #[error("cannot draw the plot")]
    Plot(#[from] PlotError),
    /// JSON encoding failed.
    #[error("cannot encode JSON")]
    Json(#[from] serde_json::Error),
    /// A replay through firmware_core failed.
    #[error("replay failed")]
    Replay(#[from] crate::products::replay::ReplayError),
    /// A frame stream could not be read or decoded.
    #[error("decode failed")]
    Decode(#[from] crate::products::decode::DecodeError),
    /// The campaign or a simulation failed.
    #[error("the run failed")]
    Run(#[from] crate::campaign::run::RunError),
    /// The designer's check failed.
    #[error("assessment failed")]
    Assess(#[from] crate::products::assess::AssessError),
    /// A sensitivity comparison failed.
    #[error("comparison failed")]
    Compare(#[from] crate::products::sensitivity::SensitivityError),
    /// The SeedLink gateway failed.
    #[error("listen failed")]
    Listen(#[from] crate::products::listen::ListenError),
    /// A campaign folder could not be replotted.
    #[error("replot failed")]
    Replot(#[from] crate::products::replot::ReplotError),
    /// The finite-element bridge or the coupled train-bridge model failed.
    #[error("vehicle-bridge model failed")]
    Vbi(#[from] crate::vbi::VbiError),
}

mod bridge_modes;
mod vbi;

fn write_err(path: &Path) -> impl FnOnce(std::io::Error) -> CliError + '_ {
    move |source| CliError::Write {
        path: path.to_path_buf(),
        source,
    }
}

/// Writes `text` to `path`, or to standard output when `path` is `None`.
fn emit(path: Option<&Path>, text: &str) -> Result<(), CliError> {
    match path {
        Some(p) => std::fs::write(p, text).map_err(write_err(p)),
        None => std::io::stdout()
            .lock()
            .write_all(text.as_bytes())
            .map_err(write_err(Path::new("<stdout>"))),
    }
}

const ABOUT: &str = "Derailment fragility of trains on railway bridges under earthquakes \
(Jin & Liu 2022): ground motions, intensity measures, the decoupled bridge.";

const LONG_ABOUT: &str = "Derailment fragility of trains on railway bridges under earthquakes \
(Jin & Liu 2022).\n\n\
Ground motions are read from PEER .AT2 (NGA-West2 and West1), two-column `time acc` text \
(RSN829_*.txt, SortedEQFile_*.txt), ELCENTRO.DAT, K-NET/KiK-net ASCII and JMA CSV files, or \
taken from the built-in synthetic suite as `suite:1` .. `suite:22`. All quantities are SI \
(m, s, m/s2); SI is in metres.";

const EXAMPLES: &str = "Examples:\n  \
generator ims ../shared/records/fema-p695-far-field/RSN953_NORTHR_MUL009.AT2 --pga 3 --bridge-freq 2.9\n  \
generator bridge --height 20\n  \
generator spectrum suite:5 --bridge-freq 2.0 --csv spec.csv --plot spec.svg\n  \
generator suite --out suite --fema ../shared/records/fema-p695-far-field\n  \
generator campaign                       # the built-in suite, 19 frequencies, writes out/campaign\n  \
generator campaign --records ../shared/records/fema-p695-far-field --bake-into tables\n  \
generator compare --run \"300 km/h=tables/results\" --run \"150 km/h=out/v150\"\n  \
generator simulate ../shared/records/fema-p695-far-field/RSN953_NORTHR_MUL009.AT2 --pga 2 --bridge-freq 2\n  \
generator sweep\n  \
generator modes";

/// The `generator` command line.
#[derive(Debug, Parser)]
#[command(name = "generator", version, about = ABOUT, long_about = LONG_ABOUT, after_help = EXAMPLES)]
pub struct Cli {
    /// The subcommand.
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// The 8 intensity measures of a ground motion, and the 8 of the deck with a bridge.
    Ims(ims::ImsArgs),
    /// The equivalent SDOF (mass, stiffness, frequency) of a pier and girder.
    Bridge(bridge_cmd::BridgeArgs),
    /// Response spectra (Sd, PSV, PSA) of the ground and of the deck, as CSV and SVG.
    Spectrum(spectrum::SpectrumArgs),
    /// Writes the built-in synthetic suite as files, with its spectra against the FEMA set.
    Suite(suite::SuiteArgs),
    /// Streams a record through firmware_core as a device would; prints the alarm timeline.
    Replay(replay::ReplayArgs),
    /// Decodes a device's COBS/postcard frame stream into JSON lines.
    Decode(decode::DecodeArgs),
    /// SeedLink gateway: live stations through the evaluator, messages to JSON, MQTT, CAP.
    Listen(listen::ListenArgs),
    /// The fragility campaign: IDA over records x bridge frequencies, fragility, tables, plots.
    Campaign(campaign::CampaignArgs),
    /// Full simulations of motions outside the campaign set against the table's p_f.
    Verify(verify::VerifyArgs),
    /// Merges the shard folders of a sharded campaign into one campaign's outputs.
    Merge(campaign::MergeArgs),
    /// Compares the fragility of several campaigns (sensitivity to speed, irregularity...).
    Compare(compare::CompareArgs),
    /// Redraws a finished campaign's plots from its saved CSV files (no simulation).
    Replot(replot::ReplotArgs),
    /// One simulation of the vehicle on a bridge deck under a scaled ground motion.
    Simulate(vehicle_cmds::SimulateArgs),
    /// Frequency sweep of the vehicle under sinusoidal lateral rail excitation.
    Sweep(vehicle_cmds::SweepArgs),
    /// Natural frequencies and mode shapes of the linearised vehicle on its track.
    Modes(vehicle_cmds::ModesArgs),
    /// Hunting critical speed on a straight, rigid track by stepping the speed.
    Hunting(vehicle_cmds::HuntingArgs),
    /// The designer's check: a bridge, a record set or a line against the fragility table.
    Assess(assess::AssessArgs),
    /// Natural modes of the finite-element viaduct; prints the lowest lateral frequency.
    BridgeModes(bridge_modes::BridgeModesArgs),
    /// Coupled train-bridge model against the decoupled SDOF method (track excitation, lift).
    VbiCheck(vbi::VbiCheckArgs),
}

impl Cli {
    /// Runs the chosen subcommand.
    pub fn run(self) -> Result<(), CliError> {
        match self.command {
            Command::Ims(a) => ims::run(a),
            Command::Bridge(a) => bridge_cmd::run(a),
            Command::Spectrum(a) => spectrum::run(a),
            Command::Suite(a) => suite::run(a),
            Command::Replay(a) => replay::run(a),
            Command::Decode(a) => decode::run(a),
            Command::Listen(a) => listen::run(a),
            Command::Campaign(a) => campaign::run(a),
            Command::Verify(a) => verify::run(a),
            Command::Merge(a) => campaign::run_merge(a),
            Command::Compare(a) => compare::run(a),
            Command::Replot(a) => replot::run(a),
            Command::Simulate(a) => vehicle_cmds::run_simulate(a),
            Command::Sweep(a) => vehicle_cmds::run_sweep(a),
            Command::Modes(a) => vehicle_cmds::run_modes(a),
            Command::Hunting(a) => vehicle_cmds::run_hunting(a),
            Command::Assess(a) => assess::run(a),
            Command::BridgeModes(a) => bridge_modes::run(a),
            Command::VbiCheck(a) => vbi::run(a),
        }
    }
}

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
    fn source(&self) -> Result<RecordSource, ConfigError> {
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
    fn pga(&self) -> Result<Option<f64>, ConfigError> {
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
    fn source(&self) -> Result<RecordSource, ConfigError> {
        self.input.source()
    }
    fn pga(&self) -> Result<Option<f64>, ConfigError> {
        self.input.pga()
    }
    fn bridge(&self) -> Result<Option<Sdof>, ConfigError> {
        let zeta = config::damping("--bridge-zeta", self.bridge_zeta)?;
        self.bridge_freq
            .map(|f| config::bridge_freq("--bridge-freq", f).map(|f| Sdof::from_frequency(f, zeta)))
            .transpose()
    }
}

/// The record, scaled if asked; returns the scale factor applied.
fn load_scaled(source: &RecordSource, pga: Option<f64>) -> Result<(Record, f64), CliError> {
    let r = source.load()?;
    Ok(match pga {
        Some(p) => {
            let c = if r.pga() > 0.0 { p / r.pga() } else { 1.0 };
            (r.scaled(c), c)
        }
        None => (r, 1.0),
    })
}

/// Output format flags shared by several commands.
#[derive(Debug, Clone, Copy, Args)]
pub struct FormatArgs {
    /// Print JSON instead of a table.
    #[arg(long, conflicts_with = "csv")]
    pub json: bool,
    /// Print CSV instead of a table.
    #[arg(long)]
    pub csv: bool,
}

impl FormatArgs {
    fn format(&self) -> OutputFormat {
        if self.json {
            OutputFormat::Json
        } else if self.csv {
            OutputFormat::Csv
        } else {
            OutputFormat::Table
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::CommandFactory;

    #[test]
    fn clap_definition_is_consistent() {
        Cli::command().debug_assert();
    }

    #[test]
    fn parses_the_documented_examples() {
        let c = Cli::try_parse_from([
            "generator",
            "ims",
            "suite:3",
            "--pga",
            "3",
            "--bridge-freq",
            "2.9",
            "--json",
        ])
        .unwrap();
        assert!(matches!(c.command, Command::Ims(_)));
        let c = Cli::try_parse_from(["generator", "bridge", "--height", "10,20"]).unwrap();
        match c.command {
            Command::Bridge(b) => assert_eq!(b.height, vec![10.0, 20.0]),
            _ => panic!(),
        }
        assert!(Cli::try_parse_from(["generator", "ims", "x", "--json", "--csv"]).is_err());
    }
}
