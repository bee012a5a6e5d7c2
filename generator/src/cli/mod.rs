//! Command-line interface (clap derive). The commands are grouped by noun: `ims`, `spectrum`,
//! `suite` and `assess` stand alone, `bridge`, `vehicle`, `campaign` and `device` hold the verbs
//! of their noun ([`Command`]). Each verb has its own `Args` struct and `run` function in a
//! module of this folder; the argument groups several verbs share are in [`args`], flattened, so
//! that one idea has one spelling. [`Cli::run`] dispatches.
//!
//! Arguments are converted into the validated configurations of [`crate::cli::config`] before any
//! work is done; errors are [`CliError`] values whose `source()` chain `main` prints. The spellings
//! of the previous, flat command line are still accepted ([`legacy`]).

use std::io::Write;
use std::path::{Path, PathBuf};

use clap::{Args, Parser, Subcommand};

use crate::bridge::{self, BridgeProperties, Sdof};
use crate::plots::{self, Chart, PlotError, Series};
use crate::records::{self, synthetic, ComponentChoice, Record, RecordError};
use crate::spectra::{self, Ims};
use crate::units;
use config::{ConfigError, OutputFormat, RecordSource};

pub mod args;
mod assess;
pub mod bridge_cmd;
mod campaign;
mod compare;
pub mod config;
mod deck;
mod decode;
pub mod ims;
pub mod legacy;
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

pub use args::{FormatArgs, MseedArgs, RecordArgs, RecordInput};

fn write_err(path: &Path) -> impl FnOnce(std::io::Error) -> CliError + '_ {
    move |source| CliError::Write {
        path: path.to_path_buf(),
        source,
    }
}

/// Writes `text` to `path`, or to standard output when `path` is `None` or `-`.
fn emit(path: Option<&Path>, text: &str) -> Result<(), CliError> {
    match path.filter(|p| !args::is_stdout(p)) {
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
generator bridge sdof --pier-height 20\n  \
generator spectrum suite:5 --bridge-freq 2.0 --csv spec.csv --plot spec.svg\n  \
generator suite --out suite --fema ../shared/records/fema-p695-far-field\n  \
generator campaign run                   # the built-in suite, 19 frequencies, writes out/campaign\n  \
generator campaign run --records ../shared/records/fema-p695-far-field --bake-into tables\n  \
generator campaign compare --run \"300 km/h=tables/results\" --run \"150 km/h=out/v150\"\n  \
generator vehicle simulate ../shared/records/fema-p695-far-field/RSN953_NORTHR_MUL009.AT2 --pga 2 --bridge-freq 2\n  \
generator vehicle sweep\n  \
generator vehicle modes\n  \
generator device replay suite:5 --bridge-freq 2.9 --pga 4\n\n\
Shared options mean the same in every command: --bridge-freq (Hz), --bridge-zeta, --pier-height (m), \
--speed (km/h), --pga (m/s2), --vehicle, --out DIR, --json, --csv PATH (`-`: standard output), \
--plot PATH.";

/// The `generator` command line.
#[derive(Debug, Parser)]
#[command(name = "generator", version, about = ABOUT, long_about = LONG_ABOUT, after_help = EXAMPLES)]
pub struct Cli {
    /// The subcommand.
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands: four that stand alone and four nouns with their verbs.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// The 8 intensity measures of a ground motion, and the 8 of the deck with a bridge.
    Ims(ims::ImsArgs),
    /// Response spectra (Sd, PSV, PSA) of the ground and of the deck, as CSV and SVG.
    Spectrum(spectrum::SpectrumArgs),
    /// Writes the built-in synthetic suite as files, with its spectra against the FEMA set.
    Suite(suite::SuiteArgs),
    /// The bridge: its equivalent SDOF, the finite-element viaduct's modes, the coupled check.
    #[command(subcommand)]
    Bridge(BridgeCommand),
    /// The vehicle on its own: one simulation, a frequency sweep, its modes, hunting.
    #[command(subcommand)]
    Vehicle(VehicleCommand),
    /// The fragility campaign: run, merge shards, verify, compare, replot.
    #[command(subcommand)]
    Campaign(CampaignCommand),
    /// The designer's check: a bridge, a record set or a line against the fragility table.
    Assess(assess::AssessArgs),
    /// The device: firmware_core fed a record, its frames decoded, live SeedLink stations.
    #[command(subcommand)]
    Device(DeviceCommand),
}

/// `generator bridge ...`.
#[derive(Debug, Subcommand)]
pub enum BridgeCommand {
    /// The equivalent SDOF (mass, stiffness, frequency) of a pier and girder.
    Sdof(bridge_cmd::BridgeArgs),
    /// Natural modes of the finite-element viaduct; prints the lowest lateral frequency.
    Modes(bridge_modes::BridgeModesArgs),
    /// Coupled train-bridge model against the decoupled SDOF method (track excitation, lift).
    VbiCheck(vbi::VbiCheckArgs),
}

/// `generator vehicle ...`.
#[derive(Debug, Subcommand)]
pub enum VehicleCommand {
    /// One simulation of the vehicle on a bridge deck under a scaled ground motion.
    Simulate(vehicle_cmds::SimulateArgs),
    /// Frequency sweep of the vehicle under sinusoidal lateral rail excitation.
    Sweep(vehicle_cmds::SweepArgs),
    /// Natural frequencies and mode shapes of the linearised vehicle on its track.
    Modes(vehicle_cmds::ModesArgs),
    /// Hunting critical speed on a straight, rigid track by stepping the speed.
    Hunting(vehicle_cmds::HuntingArgs),
}

/// `generator campaign ...`.
#[derive(Debug, Subcommand)]
pub enum CampaignCommand {
    /// Runs the campaign: IDA over records x bridge frequencies, fragility, tables, plots.
    Run(campaign::CampaignArgs),
    /// Merges the shard folders of a sharded campaign into one campaign's outputs.
    Merge(campaign::MergeArgs),
    /// Full simulations of motions outside the campaign set against the table's p_f.
    Verify(verify::VerifyArgs),
    /// Compares the fragility of several campaigns (sensitivity to speed, irregularity...).
    Compare(compare::CompareArgs),
    /// Redraws a finished campaign's plots from its saved CSV files (no simulation).
    Replot(replot::ReplotArgs),
}

/// `generator device ...`.
#[derive(Debug, Subcommand)]
pub enum DeviceCommand {
    /// Streams a record through firmware_core as a device would; prints the alarm timeline.
    Replay(replay::ReplayArgs),
    /// Decodes a device's COBS/postcard frame stream into JSON lines.
    Decode(decode::DecodeArgs),
    /// SeedLink gateway: live stations through the evaluator, messages to JSON, MQTT, CAP.
    Listen(listen::ListenArgs),
}

impl Cli {
    /// Parses a command line (the program name first), the previous spellings of the
    /// subcommands included ([`legacy::upgrade`]); exits with clap's message on bad usage.
    pub fn parse_args<I, T>(args: I) -> Cli
    where
        I: IntoIterator<Item = T>,
        T: Into<std::ffi::OsString>,
    {
        Cli::parse_from(legacy::upgrade(args.into_iter().map(Into::into).collect()))
    }

    /// As [`Cli::parse_args`], returning clap's error instead of exiting.
    pub fn try_parse_args<I, T>(args: I) -> Result<Cli, clap::Error>
    where
        I: IntoIterator<Item = T>,
        T: Into<std::ffi::OsString>,
    {
        Cli::try_parse_from(legacy::upgrade(args.into_iter().map(Into::into).collect()))
    }

    /// Runs the chosen subcommand.
    pub fn run(self) -> Result<(), CliError> {
        match self.command {
            Command::Ims(a) => ims::run(a),
            Command::Spectrum(a) => spectrum::run(a),
            Command::Suite(a) => suite::run(a),
            Command::Bridge(c) => match c {
                BridgeCommand::Sdof(a) => bridge_cmd::run(a),
                BridgeCommand::Modes(a) => bridge_modes::run(a),
                BridgeCommand::VbiCheck(a) => vbi::run(a),
            },
            Command::Vehicle(c) => match c {
                VehicleCommand::Simulate(a) => vehicle_cmds::run_simulate(a),
                VehicleCommand::Sweep(a) => vehicle_cmds::run_sweep(a),
                VehicleCommand::Modes(a) => vehicle_cmds::run_modes(a),
                VehicleCommand::Hunting(a) => vehicle_cmds::run_hunting(a),
            },
            Command::Campaign(c) => match c {
                CampaignCommand::Run(a) => campaign::run(a),
                CampaignCommand::Merge(a) => campaign::run_merge(a),
                CampaignCommand::Verify(a) => verify::run(a),
                CampaignCommand::Compare(a) => compare::run(a),
                CampaignCommand::Replot(a) => replot::run(a),
            },
            Command::Assess(a) => assess::run(a),
            Command::Device(c) => match c {
                DeviceCommand::Replay(a) => replay::run(a),
                DeviceCommand::Decode(a) => decode::run(a),
                DeviceCommand::Listen(a) => listen::run(a),
            },
        }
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
        let c = Cli::try_parse_args([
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
        let c =
            Cli::try_parse_args(["generator", "bridge", "sdof", "--pier-height", "10,20"]).unwrap();
        match c.command {
            Command::Bridge(BridgeCommand::Sdof(b)) => assert_eq!(b.height, vec![10.0, 20.0]),
            other => panic!("{other:?}"),
        }
        // JSON and CSV cannot both go to standard output
        let c = Cli::try_parse_args(["generator", "ims", "suite:3", "--json", "--csv"]).unwrap();
        match c.command {
            Command::Ims(a) => assert_eq!(a.format.outputs(), Err(ConfigError::StdoutTwice)),
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn previous_spellings_parse_to_the_same_arguments() {
        let debug = |args: &[&str]| format!("{:?}", Cli::try_parse_args(args).unwrap());
        for (old, new) in [
            (
                &[
                    "generator",
                    "bridge",
                    "--height",
                    "10,20",
                    "--freq",
                    "2",
                    "--zeta",
                    "0.04",
                ][..],
                &[
                    "generator",
                    "bridge",
                    "sdof",
                    "--pier-height",
                    "10,20",
                    "--bridge-freq",
                    "2",
                    "--bridge-zeta",
                    "0.04",
                ][..],
            ),
            (
                &[
                    "generator",
                    "campaign",
                    "--freqs",
                    "1,2.5",
                    "--damping",
                    "0.03",
                ],
                &[
                    "generator",
                    "campaign",
                    "run",
                    "--bridge-freq",
                    "1,2.5",
                    "--bridge-zeta",
                    "0.03",
                ],
            ),
            (
                &[
                    "generator",
                    "vbi-check",
                    "--speed-kmh",
                    "250",
                    "--zeta",
                    "0.02",
                ],
                &[
                    "generator",
                    "bridge",
                    "vbi-check",
                    "--speed",
                    "250",
                    "--bridge-zeta",
                    "0.02",
                ],
            ),
            (
                &["generator", "hunting", "--speeds", "100:200:50"],
                &["generator", "vehicle", "hunting", "--speed", "100:200:50"],
            ),
            (
                &["generator", "simulate", "suite:1", "--irregularity"],
                &[
                    "generator",
                    "vehicle",
                    "simulate",
                    "suite:1",
                    "--irregularity",
                    "german-low",
                ],
            ),
            (
                &[
                    "generator",
                    "verify",
                    "--records",
                    "r",
                    "--freqs",
                    "2",
                    "--pgas",
                    "3",
                ],
                &[
                    "generator",
                    "campaign",
                    "verify",
                    "--records",
                    "r",
                    "--bridge-freq",
                    "2",
                    "--pga",
                    "3",
                ],
            ),
            (
                &[
                    "generator",
                    "replay",
                    "suite:1",
                    "--bridge-freq",
                    "2",
                    "--heartbeat-s",
                    "1",
                ],
                &[
                    "generator",
                    "device",
                    "replay",
                    "suite:1",
                    "--bridge-freq",
                    "2",
                    "--heartbeat",
                    "1",
                ],
            ),
        ] {
            assert_eq!(debug(old), debug(new), "{old:?}");
        }
    }
}
