//! Command-line interface (clap derive): one variant of [`Command`] per subcommand, each with
//! its own `Args` struct and `run` function in a module of this file. Adding a subcommand is
//! adding a variant, an args struct and a module; [`Cli::run`] dispatches.
//!
//! Arguments are converted into the validated configurations of [`crate::config`] before any
//! work is done; errors are [`CliError`] values whose `source()` chain `main` prints.

use std::io::Write;
use std::path::{Path, PathBuf};

use clap::{Args, Parser, Subcommand};

use crate::bridge::{self, BridgeProperties, Sdof};
use crate::config::{self, ConfigError, OutputFormat, RecordSource};
use crate::plots::{self, Chart, PlotError, Series};
use crate::records::{self, synthetic, ComponentChoice, Record, RecordError};
use crate::spectra::{self, Ims};

mod assess;
mod campaign;
mod compare;
mod deck;
mod decode;
mod listen;
mod replay;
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
    Replay(#[from] crate::replay::ReplayError),
    /// The SeedLink gateway failed.
    #[error("listen failed")]
    Listen(#[from] crate::products::listen::ListenError),
    /// A frame stream could not be read or decoded.
    #[error("decode failed")]
    Decode(#[from] crate::decode::DecodeError),
    /// The campaign or a simulation failed.
    #[error("the run failed")]
    Run(#[from] crate::runner::RunError),
    /// The designer's check failed.
    #[error("assessment failed")]
    Assess(#[from] crate::assess::AssessError),
    /// A sensitivity comparison failed.
    #[error("comparison failed")]
    Compare(#[from] crate::sensitivity::SensitivityError),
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

/// `generator ims`.
pub mod ims {
    use super::*;

    /// How `generator ims` prints the SI.
    #[derive(Debug, Clone, Copy, PartialEq, Eq, Default, clap::ValueEnum)]
    pub enum SiUnit {
        /// The SI in m (∫ PSV dT).
        #[default]
        M,
        /// The SI / 2.4 s in kine (cm/s), a band-averaged pseudo-velocity at 5 % damping.
        Kine,
        /// Both.
        Both,
    }

    /// Which SI definitions `generator ims` prints.
    #[derive(Debug, Clone, Copy, PartialEq, Eq, Default, clap::ValueEnum)]
    pub enum SiDefinition {
        /// The project's SI only (5 %, 0.1-2.5 s, pseudo-velocity, no 1/2.4).
        #[default]
        Housner,
        /// Adds Katayama's SI (SI_K), that of Japanese SI sensors: h = 0.2, 1/2.4, in kine.
        Katayama,
    }

    /// Arguments of `generator ims`.
    #[derive(Debug, Args)]
    #[command(
        after_help = "Example:\n  generator ims ../shared/records/fema-p695-far-field/RSN953_NORTHR_MUL009.AT2 --pga 3 --bridge-freq 2.9 --json\n\n\
IMs: PGA (m/s2), PGV (m/s), PGD (m), PSA, PSV, PSD = peaks over T = 0.05..5.00 s, SI = integral of PSV over \
0.10..2.50 s (m, trapezoid, 241 periods, no 1/2.4), ASI likewise of PSA (m/s); 5 % damping. Deck IMs \
(PDA, PDV, PDD, ...) are those of the absolute deck motion of the bridge SDOF. --si-unit kine prints \
SI / 2.4 s in kine (cm/s), still at 5 % damping; --si-definition katayama adds SI_K, the SI of Japanese \
SI sensors (h = 0.2, 1/2.4, kine, Sv taken as the pseudo-velocity). The two are different numbers for \
the same motion: compare SI with SI and SI_K with SI_K."
    )]
    pub struct ImsArgs {
        /// The record.
        #[command(flatten)]
        pub record: RecordArgs,
        /// SI unit: m, kine (SI / 2.4 s) or both.
        #[arg(long, value_enum, default_value_t = SiUnit::M)]
        pub si_unit: SiUnit,
        /// katayama: also print Katayama's SI (h = 0.2, 1/2.4, kine) as SI_K.
        #[arg(long, value_enum, default_value_t = SiDefinition::Housner)]
        pub si_definition: SiDefinition,
        /// Output format.
        #[command(flatten)]
        pub format: FormatArgs,
    }

    /// Deck names of the 8 IMs.
    pub const DECK_NAMES: [&str; 8] = [
        "pda", "pdv", "pdd", "psa_d", "psv_d", "psd_d", "si_d", "asi_d",
    ];

    #[derive(serde::Serialize)]
    struct Out<'a> {
        record: &'a str,
        dt_s: f64,
        samples: usize,
        scale: f64,
        bridge: Option<Sdof>,
        ground: Ims,
        deck: Option<Ims>,
        #[serde(skip_serializing_if = "Option::is_none")]
        si_kine: Option<Extra>,
        #[serde(skip_serializing_if = "Option::is_none")]
        si_katayama_kine: Option<Extra>,
    }

    /// A further SI value of the ground and the deck.
    #[derive(serde::Serialize, Clone, Copy)]
    struct Extra {
        ground: f64,
        deck: Option<f64>,
    }

    /// Validates and runs.
    pub fn run(a: ImsArgs) -> Result<(), CliError> {
        let cfg = config::ImsConfig {
            source: a.record.source()?,
            pga: a.record.pga()?,
            bridge: a.record.bridge()?,
            output: a.format.format(),
        };
        let (r, scale) = load_scaled(&cfg.source, cfg.pga)?;
        let ground = spectra::ims(&r.acc, r.dt);
        let deck_motion = cfg.bridge.map(|b| bridge::deck_motion(&b, &r.acc, r.dt));
        let deck = deck_motion.as_ref().map(spectra::ims_of_deck);
        let si_kine = (a.si_unit != SiUnit::M).then(|| Extra {
            ground: spectra::si_mean_kine(ground.si),
            deck: deck.map(|d| spectra::si_mean_kine(d.si)),
        });
        let si_katayama_kine = (a.si_definition == SiDefinition::Katayama).then(|| Extra {
            ground: spectra::si_katayama(&r.acc, r.dt),
            deck: deck_motion
                .as_ref()
                .map(|d| spectra::si_katayama(&d.lateral_acc, d.dt)),
        });
        // the rows after the 8 IMs: (name, unit, ground, deck name, deck)
        let mut extra_rows: Vec<(&str, &str, f64, &str, Option<f64>)> = Vec::new();
        if let Some(e) = si_kine {
            extra_rows.push(("si/2.4", "kine", e.ground, "si_d/2.4", e.deck));
        }
        if let Some(e) = si_katayama_kine {
            extra_rows.push(("si_k", "kine", e.ground, "si_k_d", e.deck));
        }
        let show_m = a.si_unit != SiUnit::Kine;
        let text = match cfg.output {
            OutputFormat::Json => {
                let out = Out {
                    record: &r.name,
                    dt_s: r.dt,
                    samples: r.len(),
                    scale,
                    bridge: cfg.bridge,
                    ground,
                    deck,
                    si_kine,
                    si_katayama_kine,
                };
                serde_json::to_string_pretty(&out)? + "\n"
            }
            OutputFormat::Csv => {
                let mut s = String::from("im,unit,ground,deck_im,deck\n");
                for (k, deck_name) in DECK_NAMES.iter().enumerate() {
                    if k == 6 && !show_m {
                        continue;
                    }
                    let d = deck
                        .map(|d| format!("{:e}", d.values()[k]))
                        .unwrap_or_default();
                    s += &format!(
                        "{},{},{:e},{},{}\n",
                        Ims::NAMES[k],
                        Ims::UNITS[k],
                        ground.values()[k],
                        deck_name,
                        d
                    );
                }
                for (name, unit, g, dn, d) in &extra_rows {
                    let d = d.map(|d| format!("{d:e}")).unwrap_or_default();
                    s += &format!("{name},{unit},{g:e},{dn},{d}\n");
                }
                s
            }
            OutputFormat::Table => {
                let mut s = format!(
                    "record {} (dt {} s, {} samples{})\n",
                    r.name,
                    r.dt,
                    r.len(),
                    if cfg.pga.is_some() {
                        format!(", scaled by {scale:.4} to PGA {:.4} m/s2", r.pga())
                    } else {
                        String::new()
                    }
                );
                if let Some(b) = cfg.bridge {
                    s += &format!("bridge SDOF f = {} Hz, damping {}\n", b.freq_hz, b.zeta);
                }
                s += &format!("{:<6} {:>14} {:<6}", "IM", "ground", "unit");
                if deck.is_some() {
                    s += &format!(" {:<6} {:>14}", "deck", "value");
                }
                s += "\n";
                for (k, deck_name) in DECK_NAMES.iter().enumerate() {
                    if k == 6 && !show_m {
                        continue;
                    }
                    s += &format!(
                        "{:<6} {:>14.6} {:<6}",
                        Ims::NAMES[k].to_uppercase(),
                        ground.values()[k],
                        Ims::UNITS[k]
                    );
                    if let Some(d) = deck {
                        s += &format!(" {:<6} {:>14.6}", deck_name.to_uppercase(), d.values()[k]);
                    }
                    s += "\n";
                }
                for (name, unit, g, dn, d) in &extra_rows {
                    s += &format!("{:<6} {:>14.6} {:<6}", name.to_uppercase(), g, unit);
                    if let Some(d) = d {
                        // a deck name longer than the column takes from the value's width
                        let w = 14 - dn.len().saturating_sub(6);
                        s += &format!(" {:<6} {:>w$.6}", dn.to_uppercase(), d);
                    }
                    s += "\n";
                }
                if !extra_rows.is_empty() {
                    s += "SI/2.4: the SI (5 %) per second of band; SI_K: Katayama's SI (h = 0.2, 1/2.4); \
                          different numbers for one motion\n";
                }
                s
            }
        };
        emit(None, &text)
    }
}

/// `generator bridge`.
pub mod bridge_cmd {
    use super::*;

    /// Arguments of `generator bridge` (defaults: the Table 1 bridge of docs/PARAMETERS.md section
    /// 8.1).
    #[derive(Debug, Args)]
    #[command(
        after_help = "Example:\n  generator bridge --height 20\n  generator bridge --height 10,15,20,25,30 --csv\n  generator bridge --freq 2.0\n\n\
m_eq = m_u + 0.3 m_p, k = 3 E I_out / h^3 (cantilever pier), f = sqrt(k/m_eq)/(2 pi). The Table 1 bridge \
(32 m box girder, 20 m pier) gives about 2.90 Hz."
    )]
    pub struct BridgeArgs {
        /// Pier heights (m), comma-separated.
        #[arg(long, value_delimiter = ',')]
        pub height: Vec<f64>,
        /// Target frequency (Hz): prints the pier height that gives it.
        #[arg(long)]
        pub freq: Option<f64>,
        /// Span carried by one pier (m).
        #[arg(long, default_value_t = BridgeProperties::table1().span)]
        pub span: f64,
        /// Girder cross-section area (m2).
        #[arg(long, default_value_t = BridgeProperties::table1().girder_area)]
        pub girder_area: f64,
        /// Girder density (kg/m3).
        #[arg(long, default_value_t = BridgeProperties::table1().girder_density)]
        pub girder_density: f64,
        /// Extra constant load per pier (kg).
        #[arg(long, default_value_t = 0.0)]
        pub extra_mass: f64,
        /// Pier cross-section area (m2).
        #[arg(long, default_value_t = BridgeProperties::table1().pier_area)]
        pub pier_area: f64,
        /// Pier density (kg/m3).
        #[arg(long, default_value_t = BridgeProperties::table1().pier_density)]
        pub pier_density: f64,
        /// Pier second moment of area for transverse bending (m4).
        #[arg(long, default_value_t = BridgeProperties::table1().pier_inertia)]
        pub pier_inertia: f64,
        /// Pier Young's modulus (Pa).
        #[arg(long, default_value_t = BridgeProperties::table1().pier_modulus)]
        pub pier_modulus: f64,
        /// Damping ratio.
        #[arg(long, default_value_t = 0.05)]
        pub zeta: f64,
        /// Output format.
        #[command(flatten)]
        pub format: FormatArgs,
    }

    /// Validates and runs.
    pub fn run(a: BridgeArgs) -> Result<(), CliError> {
        let props = BridgeProperties {
            span: a.span,
            girder_area: a.girder_area,
            girder_density: a.girder_density,
            extra_mass: a.extra_mass,
            pier_area: a.pier_area,
            pier_density: a.pier_density,
            pier_inertia: a.pier_inertia,
            pier_modulus: a.pier_modulus,
            zeta: a.zeta,
            pier_mass_factor: 0.3,
        };
        props.validate()?;
        let heights = a
            .height
            .iter()
            .map(|h| config::positive("--height", *h))
            .collect::<Result<Vec<_>, _>>()?;
        let target = a.freq.map(|f| config::positive("--freq", f)).transpose()?;
        if heights.is_empty() && target.is_none() {
            return Err(ConfigError::BridgeNothingToDo.into());
        }
        let cfg = config::BridgeConfig {
            props,
            heights,
            target_freq: target,
            output: a.format.format(),
        };
        let mut eqs: Vec<bridge::Equivalent> = cfg
            .heights
            .iter()
            .map(|h| cfg.props.equivalent(*h))
            .collect();
        if let Some(f) = cfg.target_freq {
            match cfg.props.height_for_frequency(f) {
                Some(h) => eqs.push(cfg.props.equivalent(h)),
                None => {
                    return Err(ConfigError::NotPositive {
                        name: "--freq (no pier height in 0.5..500 m gives it)",
                        value: f,
                    }
                    .into())
                }
            }
        }
        let text = match cfg.output {
            OutputFormat::Json => serde_json::to_string_pretty(&eqs)? + "\n",
            OutputFormat::Csv => {
                let mut s = String::from(
                    "pier_height_m,m_u_kg,m_p_kg,m_eq_kg,k_eq_n_per_m,freq_hz,period_s,zeta\n",
                );
                for e in &eqs {
                    s += &format!(
                        "{},{:e},{:e},{:e},{:e},{},{},{}\n",
                        e.pier_height,
                        e.m_u,
                        e.m_p,
                        e.m_eq,
                        e.k_eq,
                        e.sdof.freq_hz,
                        e.sdof.period(),
                        e.sdof.zeta
                    );
                }
                s
            }
            OutputFormat::Table => {
                let mut s = format!(
                    "{:>8} {:>12} {:>12} {:>12} {:>12} {:>9} {:>8}\n",
                    "h (m)", "m_u (kg)", "m_p (kg)", "m_eq (kg)", "k (N/m)", "f (Hz)", "T (s)"
                );
                for e in &eqs {
                    s += &format!(
                        "{:>8.3} {:>12.4e} {:>12.4e} {:>12.4e} {:>12.4e} {:>9.4} {:>8.4}\n",
                        e.pier_height,
                        e.m_u,
                        e.m_p,
                        e.m_eq,
                        e.k_eq,
                        e.sdof.freq_hz,
                        e.sdof.period()
                    );
                }
                s
            }
        };
        emit(None, &text)
    }
}

/// `generator spectrum`.
pub mod spectrum {
    use super::*;

    /// Arguments of `generator spectrum`.
    #[derive(Debug, Args)]
    #[command(
        after_help = "Example:\n  generator spectrum ../shared/records/fema-p695-far-field/RSN1111_KOBE_NIS000.AT2 --bridge-freq 2.9 --csv kobe.csv --plot kobe.svg\n\n\
CSV columns: period_s, sd_m, psv_m_per_s, psa_m_per_s2 for the ground and, with --bridge-freq, the same for the \
absolute deck acceleration. The SVG shows ground and deck PSA side by side."
    )]
    pub struct SpectrumArgs {
        /// The record.
        #[command(flatten)]
        pub record: RecordArgs,
        /// Damping ratio of the spectrum.
        #[arg(long, default_value_t = 0.05)]
        pub zeta: f64,
        /// First period (s).
        #[arg(long, default_value_t = 0.05)]
        pub t_min: f64,
        /// Last period (s).
        #[arg(long, default_value_t = 5.0)]
        pub t_max: f64,
        /// Period step (s).
        #[arg(long, default_value_t = 0.01)]
        pub t_step: f64,
        /// CSV output file (default: standard output).
        #[arg(long)]
        pub csv: Option<PathBuf>,
        /// SVG plot file.
        #[arg(long)]
        pub plot: Option<PathBuf>,
    }

    /// Validates and runs.
    pub fn run(a: SpectrumArgs) -> Result<(), CliError> {
        let cfg = config::SpectrumConfig {
            source: a.record.source()?,
            pga: a.record.pga()?,
            bridge: a.record.bridge()?,
            zeta: config::damping("--zeta", a.zeta)?,
            periods: config::period_range(a.t_min, a.t_max, a.t_step)?,
            csv: a.csv,
            plot: a.plot,
        };
        let (r, _) = load_scaled(&cfg.source, cfg.pga)?;
        let t = &cfg.periods;
        let sd = spectra::sd_spectrum(&r.acc, r.dt, t, cfg.zeta);
        let deck_sd = cfg.bridge.map(|b| {
            let d = bridge::deck_motion(&b, &r.acc, r.dt);
            spectra::sd_spectrum(&d.lateral_acc, d.dt, t, cfg.zeta)
        });
        let w = |ti: f64| 2.0 * std::f64::consts::PI / ti;
        let mut s = String::from("period_s,sd_m,psv_m_per_s,psa_m_per_s2");
        if deck_sd.is_some() {
            s += ",deck_sd_m,deck_psv_m_per_s,deck_psa_m_per_s2";
        }
        s += "\n";
        for (k, ti) in t.iter().enumerate() {
            let wi = w(*ti);
            s += &format!("{ti:.4},{:e},{:e},{:e}", sd[k], wi * sd[k], wi * wi * sd[k]);
            if let Some(d) = &deck_sd {
                s += &format!(",{:e},{:e},{:e}", d[k], wi * d[k], wi * wi * d[k]);
            }
            s += "\n";
        }
        emit(cfg.csv.as_deref(), &s)?;
        if let Some(p) = &cfg.plot {
            let psa = |v: &[f64]| -> Vec<f64> {
                t.iter().zip(v).map(|(ti, d)| w(*ti).powi(2) * d).collect()
            };
            let mut charts = vec![Chart {
                title: format!("{}: ground PSA ({:.0} % damping)", r.name, cfg.zeta * 100.0),
                x_label: "period T (s)".into(),
                y_label: "PSA (m/s2)".into(),
                log_x: true,
                log_y: false,
                series: vec![Series::new("ground", t, &psa(&sd))],
            }];
            if let (Some(d), Some(b)) = (&deck_sd, cfg.bridge) {
                charts.push(Chart {
                    title: format!("deck PSA, bridge f = {} Hz", b.freq_hz),
                    x_label: "period T (s)".into(),
                    y_label: "PSA (m/s2)".into(),
                    log_x: true,
                    log_y: false,
                    series: vec![Series::new("deck", t, &psa(d)).styled((214, 39, 40), 2)],
                });
            }
            plots::grid_charts(p, &charts, (800, 560))?;
        }
        Ok(())
    }
}

/// `generator suite`.
pub mod suite {
    use super::*;

    /// Arguments of `generator suite`.
    #[derive(Debug, Args)]
    #[command(
        after_help = "Example:\n  generator suite --out suite --fema ../shared/records/fema-p695-far-field\n\n\
Writes SYN01.csv .. SYN22.csv (two columns time_s,acc_m/s2), MANIFEST.csv (readable back with the folder \
reader), params.json (scenario and model parameters of each motion) and, with --fema, suite_spectra.svg: \
median PSA/PGA of the suite against the FEMA set."
    )]
    pub struct SuiteArgs {
        /// Output folder (created if missing).
        #[arg(long)]
        pub out: PathBuf,
        /// FEMA P695 folder (with MANIFEST.csv) to compare the spectra with.
        #[arg(long)]
        pub fema: Option<PathBuf>,
    }

    #[derive(serde::Serialize)]
    struct Params {
        name: String,
        seed: u64,
        scenario: synthetic::Scenario,
        params: synthetic::ModelParams,
        pga_m_per_s2: f64,
        samples: usize,
        dt_s: f64,
    }

    /// Median of each column of PSA/PGA over records, at `t`.
    fn median_shape(recs: &[Record], t: &[f64]) -> Vec<f64> {
        let shapes: Vec<Vec<f64>> = recs
            .iter()
            .map(|r| {
                let sd = spectra::sd_spectrum(&r.acc, r.dt, t, 0.05);
                let pga = r.pga();
                t.iter()
                    .zip(&sd)
                    .map(|(ti, d)| (2.0 * std::f64::consts::PI / ti).powi(2) * d / pga)
                    .collect()
            })
            .collect();
        (0..t.len())
            .map(|k| {
                let mut col: Vec<f64> = shapes.iter().map(|s| s[k]).collect();
                col.sort_by(|a, b| a.total_cmp(b));
                let n = col.len();
                if n % 2 == 1 {
                    col[n / 2]
                } else {
                    0.5 * (col[n / 2 - 1] + col[n / 2])
                }
            })
            .collect()
    }

    /// Validates and runs.
    pub fn run(a: SuiteArgs) -> Result<(), CliError> {
        let cfg = config::SuiteConfig {
            out: a.out,
            fema: a.fema,
        };
        std::fs::create_dir_all(&cfg.out).map_err(write_err(&cfg.out))?;
        let suite = synthetic::builtin_suite();
        let mut manifest =
            String::from("no,event,station,magnitude,component,file,dt_s,npts,duration_s,pga_g\n");
        let mut params = Vec::new();
        println!(
            "{:<6} {:>4} {:>7} {:>6} {:>6} {:>9} {:>9} {:>8} {:>8}",
            "name", "M", "R (km)", "Vs30", "n", "PGA (g)", "PGV m/s", "D5-95 s", "SI (m)"
        );
        for (i, r) in suite.iter().enumerate() {
            let file = format!("{}.csv", r.name);
            let mut body = String::with_capacity(r.len() * 24);
            body += "time_s,acc_m/s2\n";
            for (k, v) in r.acc.iter().enumerate() {
                body += &format!("{:.2},{:.9e}\n", k as f64 * r.dt, v);
            }
            let p = cfg.out.join(&file);
            std::fs::write(&p, body).map_err(write_err(&p))?;
            let s = synthetic::SCENARIOS[i];
            manifest += &format!(
                "{},\"{}\",synthetic,{},H,{},{},{},{:.3},{:.5}\n",
                i + 1,
                r.meta.event.clone().unwrap_or_default(),
                s.magnitude,
                file,
                r.dt,
                r.len(),
                r.len() as f64 * r.dt,
                r.pga() / records::G
            );
            let ims = spectra::ims(&r.acc, r.dt);
            println!(
                "{:<6} {:>4.1} {:>7.1} {:>6.0} {:>6} {:>9.4} {:>9.4} {:>8.2} {:>8.4}",
                r.name,
                s.magnitude,
                s.r_rup,
                s.vs30,
                r.len(),
                r.pga() / records::G,
                ims.pgv,
                spectra::significant_duration(&r.acc, r.dt),
                ims.si
            );
            params.push(Params {
                name: r.name.clone(),
                seed: synthetic::SEED_BASE + i as u64,
                scenario: s,
                params: synthetic::suite_params(i),
                pga_m_per_s2: r.pga(),
                samples: r.len(),
                dt_s: r.dt,
            });
        }
        let mp = cfg.out.join("MANIFEST.csv");
        std::fs::write(&mp, manifest).map_err(write_err(&mp))?;
        let pp = cfg.out.join("params.json");
        std::fs::write(&pp, serde_json::to_string_pretty(&params)? + "\n")
            .map_err(write_err(&pp))?;
        if let Some(fema_dir) = &cfg.fema {
            let fema = records::read_folder(fema_dir, ComponentChoice::Both)?;
            let t = spectra::period_grid(5, 500);
            let series = vec![
                Series::new(
                    format!("suite median ({})", suite.len()),
                    &t,
                    &median_shape(&suite, &t),
                )
                .styled((214, 39, 40), 3),
                Series::new(
                    format!("FEMA median ({})", fema.len()),
                    &t,
                    &median_shape(&fema, &t),
                )
                .styled((31, 119, 180), 3),
            ];
            let plot = cfg.out.join("suite_spectra.svg");
            plots::line_chart(
                &plot,
                "Normalised 5 % spectra PSA/PGA: built-in suite vs FEMA P695 far-field",
                "period T (s)",
                "PSA / PGA",
                &series,
                true,
                false,
            )?;
            println!("wrote {}", plot.display());
        }
        println!(
            "wrote {} motions, MANIFEST.csv and params.json to {}",
            suite.len(),
            cfg.out.display()
        );
        Ok(())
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
