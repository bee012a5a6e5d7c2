//! `generator device replay`: a record streamed through firmware_core as a device would run it.
use std::path::{Path, PathBuf};

use clap::{Args, ValueEnum};
use firmware_core::alarm::{DetectorConfig, Levels};
use firmware_core::evaluator::{DEFAULT_BRIDGE_DAMPING, DEFAULT_LSB_MPS2, DEFAULT_RATE_HZ};
use firmware_core::Mode;

use super::{emit, load_scaled, write_err, CliError};
use crate::cli::config::{self, RecordSource};
use crate::products::decode;
use crate::products::replay::{self, ReplayConfig, Sensor};

/// Where the emulated sensor sits.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum SensorMode {
    /// On the deck: the generator computes the absolute deck acceleration (f64 SDOF).
    Deck,
    /// On the ground: the evaluator's fixed-point bridge filter computes it.
    Ground,
}

/// Arguments of `generator device replay`.
#[derive(Debug, Args)]
#[command(after_help = "Examples:\n  \
generator device replay ../shared/records/fema-p695-far-field/RSN1111_KOBE_NIS000.AT2 --bridge-freq 2.9 --pga 4 --plot kobe.svg\n  \
generator device replay suite:5 --bridge-freq 2 --mode ground --rate 200 --counts-scale 0.01 --clip 3 --frames f.bin\n  \
generator device replay ../shared/records/fema-p695-far-field/RSN1111_KOBE_NIS000.AT2 --second-component pair --azimuth 30 --mode ground --bridge-freq 2.9 --pga 4 --start-utc 2027-01-15T08:00:00Z --heartbeat 1\n\n\
Two components: --second-component names the other horizontal component of the record's pair (a file, or \
`pair`: the row of the record folder's MANIFEST.csv with the same `No`); the components' axis azimuths \
come from the names (PEER NGA: NIS000, NIS090) or --component-azimuths; --azimuth is the bridge's \
transverse direction (degrees clockwise from north) or `unknown` (ground mode: the evaluator bounds the SI \
at every azimuth). --start-utc gives the first sample's UTC (ISO 8601 ending in Z, or microseconds since \
the epoch) and --heartbeat the heartbeat period; the receiver treats no heartbeat for 2 periods as a fault \
(`generator device decode --max-silence`).\n\n\
The timeline lists every message decoded back from the COBS/postcard frame stream. \
CSV columns: t_s, input_mps2 (the sensor's signal), counts, si_m, p_f, level, faults (bit set). \
Without --table the baked table tables/derailment_fragility.drft is used.")]
pub struct ReplayArgs {
    /// The record and its scaling.
    #[command(flatten)]
    pub input: super::RecordInput,
    /// Bridge frequency (Hz, 0.5..5): selects alpha, beta and, in ground mode, the filter.
    #[arg(long)]
    pub bridge_freq: f64,
    /// Sensor on the deck or on the ground.
    #[arg(long, value_enum, default_value_t = SensorMode::Deck)]
    pub mode: SensorMode,
    /// Device sample rate (Hz, 50..1000); the record is resampled linearly to it.
    #[arg(long, default_value_t = DEFAULT_RATE_HZ)]
    pub rate: f64,
    /// Bridge damping, table, sensor, alarm levels, event detection, heartbeat.
    #[command(flatten)]
    pub device: DeviceArgs,
    /// Quiet tail (noise of -1, 0, +1 counts) appended after the record (s); default quiet + 1 s.
    #[arg(long)]
    pub tail: Option<f64>,
    /// Print the timeline as JSON lines (as `generator device decode` does) instead of a table.
    #[arg(long)]
    pub json: bool,
    /// SVG plot: acceleration, running SI and p_f over time.
    #[arg(long, value_name = "PATH")]
    pub plot: Option<PathBuf>,
    /// Per-sample CSV (`-`: standard output).
    #[arg(long, value_name = "PATH")]
    pub csv: Option<PathBuf>,
    /// Write the device's frame stream (COBS bytes) to this file.
    #[arg(long)]
    pub frames: Option<PathBuf>,
    /// Write the sensor counts pushed, one integer per line (input of the C and M4 examples;
    /// with two components `axis1,axis2` per line).
    #[arg(long)]
    pub counts: Option<PathBuf>,
    /// The other horizontal component of the record's pair: a file (read like the record),
    /// or `pair` to take it from the record folder's MANIFEST.csv.
    #[arg(long)]
    pub second_component: Option<String>,
    /// Azimuths of the two components' axes, degrees clockwise from north, `A1,A2`
    /// (default: the numbers the file names end in, as PEER NGA names do).
    #[arg(long, allow_hyphen_values = true)]
    pub component_azimuths: Option<String>,
    /// Azimuth of the bridge's transverse direction, degrees clockwise from north, or
    /// `unknown` (ground mode); needs --second-component.
    #[arg(long, allow_hyphen_values = true)]
    pub azimuth: Option<String>,
    /// UTC of the first sample: ISO 8601 `YYYY-MM-DDTHH:MM:SS[.ffffff]Z` or microseconds
    /// since the Unix epoch; the frames then carry a time base.
    #[arg(long)]
    pub start_utc: Option<String>,
}

/// The device settings `replay` and `listen` share: the bridges' damping, the table, the
/// sensor, the alarm levels, the event detection and the heartbeat.
#[derive(Debug, Args)]
pub struct DeviceArgs {
    /// Bridge damping ratio.
    #[arg(long, default_value_t = DEFAULT_BRIDGE_DAMPING)]
    pub bridge_zeta: f64,
    /// Fragility table (.drft); default: the baked tables/derailment_fragility.drft.
    #[arg(long)]
    pub table: Option<PathBuf>,
    /// Sensor resolution: m/s2 per count.
    #[arg(long, default_value_t = DEFAULT_LSB_MPS2)]
    pub counts_scale: f64,
    /// Sensor range: clip level in m/s2 (full scale = clip / counts-scale counts).
    #[arg(long, default_value_t = replay::DEFAULT_CLIP_MPS2)]
    pub clip: f64,
    /// Caution level on p_f.
    #[arg(long, default_value_t = Levels::default().caution_pf)]
    pub caution: f64,
    /// Stop level on p_f.
    #[arg(long, default_value_t = Levels::default().stop_pf)]
    pub stop: f64,
    /// Event trigger (m/s2).
    #[arg(long, default_value_t = DetectorConfig::default().trigger_mps2)]
    pub trigger: f64,
    /// Quiet time that ends an event (s).
    #[arg(long, default_value_t = DetectorConfig::default().quiet_s)]
    pub quiet: f64,
    /// Unchanged-value time that flags a stuck sensor, also the window of the frozen-ADC
    /// check (s, > 0 and at least 16 samples).
    #[arg(long, default_value_t = DetectorConfig::default().stuck_s)]
    pub stuck: f64,
    /// Heartbeat period (s, at least one sample): a heartbeat round every that many samples.
    #[arg(long = "heartbeat", value_name = "HEARTBEAT", alias = "heartbeat-s")]
    pub heartbeat_s: Option<f64>,
}

impl DeviceArgs {
    /// The validated device configuration of a bridge at `freq_hz` (Hz, its option named
    /// `freq_option`) sampled at `rate_hz` (`--rate`): no time base, the quiet tail quiet + 1 s.
    pub fn config(
        &self,
        mode: Mode,
        freq_option: &'static str,
        freq_hz: f64,
        rate_hz: f64,
    ) -> Result<ReplayConfig, CliError> {
        let freq = config::bridge_freq(freq_option, freq_hz)?;
        let zeta = config::damping("--bridge-zeta", self.bridge_zeta)?;
        // every bound is checked here, before a record is read and a signal built: the rate
        // and the tail size the signal
        let rate = config::in_range(
            "--rate",
            rate_hz,
            replay::MIN_RATE_HZ,
            replay::MAX_RATE_HZ,
            "Hz",
        )?;
        let quiet = config::positive("--quiet", self.quiet)?;
        let quiet = config::in_range("--quiet", quiet, 0.0, replay::MAX_TIME_S, "s")?;
        let stuck = config::in_range("--stuck", self.stuck, 0.0, replay::MAX_TIME_S, "s")?;
        let trigger = config::positive("--trigger", self.trigger)?;
        let trigger = config::in_range("--trigger", trigger, 0.0, config::MAX_PGA_MPS2, "m/s2")?;
        let caution = config::in_range("--caution", self.caution, 0.0, 1.0, "")?;
        let stop = config::in_range("--stop", self.stop, 0.0, 1.0, "")?;
        let mut cfg = ReplayConfig::defaults(mode, freq, zeta);
        cfg.rate_hz = rate;
        cfg.sensor = Sensor::new(self.counts_scale, self.clip)?;
        cfg.levels = Levels {
            caution_pf: caution,
            stop_pf: stop,
        };
        cfg.detector.trigger_mps2 = trigger;
        cfg.detector.quiet_s = quiet;
        cfg.detector.stuck_s = stuck;
        cfg.detector.fault_hold_s = quiet;
        cfg.tail_s = replay::default_tail_s(quiet);
        if let Some(h) = self.heartbeat_s {
            let h = config::in_range("--heartbeat", h, 1.0 / rate, MAX_HEARTBEAT_S, "s")?;
            cfg.heartbeat_samples = ((h * rate).round() as u32).max(1);
        }
        Ok(cfg)
    }
}

/// A bridge's transverse azimuth as `option` gives it: degrees in -360..=360 (`Some`), or
/// `unknown` (`None`).
pub fn parse_azimuth(option: &'static str, v: &str) -> Result<Option<f64>, CliError> {
    if v == "unknown" {
        return Ok(None);
    }
    v.parse()
        .ok()
        .filter(|d: &f64| d.is_finite() && d.abs() <= 360.0)
        .map(Some)
        .ok_or_else(|| argument(option, v, "degrees in -360..=360, or `unknown`"))
}

/// Longest heartbeat period accepted, s (one hour).
pub const MAX_HEARTBEAT_S: f64 = 3600.0;

fn argument(option: &'static str, value: &str, expected: &'static str) -> CliError {
    CliError::Replay(replay::ReplayError::Argument {
        option,
        value: value.to_string(),
        expected,
    })
}

/// Splits a CSV line at commas outside double quotes.
fn csv_fields(line: &str) -> Vec<String> {
    let mut out = vec![String::new()];
    let mut quoted = false;
    for ch in line.chars() {
        match ch {
            '"' => quoted = !quoted,
            ',' if !quoted => out.push(String::new()),
            c => {
                if let Some(last) = out.last_mut() {
                    last.push(c);
                }
            }
        }
    }
    out
}

/// The other component of `record`'s pair from the `MANIFEST.csv` beside it: the row with
/// the same `No` and another `file`.
pub fn manifest_pair(record: &Path) -> Result<PathBuf, replay::ReplayError> {
    let no_pair = |reason: String| replay::ReplayError::NoPair {
        record: record.display().to_string(),
        reason,
    };
    let dir = record.parent().unwrap_or(Path::new("."));
    let manifest = dir.join("MANIFEST.csv");
    let text = std::fs::read_to_string(&manifest)
        .map_err(|e| no_pair(format!("cannot read {}: {e}", manifest.display())))?;
    let mut lines = text.lines();
    let header = csv_fields(lines.next().unwrap_or(""));
    let col = |name: &str| {
        header
            .iter()
            .position(|h| h.trim().eq_ignore_ascii_case(name))
    };
    let (Some(c_no), Some(c_file)) = (col("No"), col("file")) else {
        return Err(no_pair(format!(
            "{} has no `No` and `file` columns",
            manifest.display()
        )));
    };
    let rows: Vec<(String, String)> = lines
        .filter(|l| !l.trim().is_empty())
        .map(|l| {
            let f = csv_fields(l);
            let get = |k: usize| f.get(k).map(|v| v.trim().to_string()).unwrap_or_default();
            (get(c_no), get(c_file))
        })
        .collect();
    let name = record
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let Some((no, _)) = rows.iter().find(|(_, f)| *f == name) else {
        return Err(no_pair(format!(
            "{name} is not listed in {}",
            manifest.display()
        )));
    };
    let others: Vec<&String> = rows
        .iter()
        .filter(|(n, f)| n == no && *f != name)
        .map(|(_, f)| f)
        .collect();
    match others.as_slice() {
        [one] => Ok(dir.join(one)),
        _ => Err(no_pair(format!(
            "{} lists {} other components with No {no} (a horizontal pair has one)",
            manifest.display(),
            others.len()
        ))),
    }
}

/// Validates and runs.
pub fn run(a: ReplayArgs) -> Result<(), CliError> {
    let source = a.input.source()?;
    let pga = a.input.pga()?;
    let mode = match a.mode {
        SensorMode::Deck => Mode::Deck,
        SensorMode::Ground => Mode::Ground,
    };
    let rate = a.rate;
    let freq = a.bridge_freq;
    let mut cfg = a.device.config(mode, "--bridge-freq", freq, rate)?;
    if let Some(t) = a.tail {
        cfg.tail_s = config::in_range("--tail", t, 0.0, replay::MAX_TIME_S, "s")?;
    }
    if let Some(u) = &a.start_utc {
        cfg.start_utc_us = Some(decode::parse_utc(u).ok_or_else(|| {
            argument(
                "--start-utc",
                u,
                "YYYY-MM-DDTHH:MM:SS[.ffffff]Z (1970 or later) or microseconds since the epoch",
            )
        })?);
    }
    // the bridge azimuth and the second component, checked before anything is read
    let azimuth = match a.azimuth.as_deref() {
        None => None,
        Some(v) => Some(parse_azimuth("--azimuth", v)?),
    };
    if mode == Mode::Deck && azimuth == Some(None) {
        return Err(replay::ReplayError::DeckNeedsAzimuth.into());
    }
    let component_azimuths = match a.component_azimuths.as_deref() {
        None => None,
        Some(v) => {
            let p: Vec<f64> = v
                .split(',')
                .map(|x| x.trim().parse::<f64>())
                .collect::<Result<_, _>>()
                .ok()
                .filter(|p: &Vec<f64>| p.len() == 2 && p.iter().all(|d| d.is_finite()))
                .ok_or_else(|| {
                    argument("--component-azimuths", v, "two azimuths in degrees, A1,A2")
                })?;
            Some((p[0], p[1]))
        }
    };
    let second = match (&a.second_component, azimuth) {
        (None, None) => None,
        (None, Some(_)) => {
            return Err(argument(
                "--azimuth",
                a.azimuth.as_deref().unwrap_or(""),
                "--second-component as well (one component is the transverse one already)",
            ))
        }
        (Some(sc), None) => {
            return Err(argument(
                "--second-component",
                sc,
                "--azimuth as well (the bridge's transverse direction, or `unknown`)",
            ))
        }
        (Some(sc), Some(az)) => {
            let spec = if sc == "pair" {
                let RecordSource::File { path, .. } = &source else {
                    return Err(argument(
                        "--second-component",
                        sc,
                        "a file: `pair` needs a record file beside its MANIFEST.csv",
                    ));
                };
                manifest_pair(path)?.display().to_string()
            } else {
                sc.clone()
            };
            let src2 = RecordSource::parse(
                &spec,
                a.input.unit.as_deref(),
                a.input.dt,
                a.input.skip,
                a.input.component.as_deref(),
            )?;
            Some((src2, az))
        }
    };
    let (table, table_path) = replay::load_table(a.device.table.as_deref())?;
    replay::check_config(&cfg, &table)?;
    let (rec, factor) = load_scaled(&source, pga)?;
    let r = match second {
        None => replay::replay_record(&rec, &cfg, &table)?,
        Some((src2, az)) => {
            let rec2 = src2.load()?.scaled(factor);
            let (az1, az2) = match component_azimuths {
                Some(p) => p,
                None => match (
                    replay::component_azimuth(&rec.name),
                    replay::component_azimuth(&rec2.name),
                ) {
                    (Some(x), Some(y)) => (x, y),
                    _ => {
                        return Err(argument(
                            "--component-azimuths",
                            "",
                            "the components' azimuths: the names do not end in them",
                        ))
                    }
                },
            };
            let axes = replay::PairAxes {
                az1,
                az2,
                bridge: az,
            };
            eprintln!(
                "two components: {} (axis {az1} deg) and {} (axis {az2} deg), bridge transverse {}",
                rec.name,
                rec2.name,
                az.map(|d| format!("{d} deg"))
                    .unwrap_or_else(|| "unknown (peak response vector)".into())
            );
            replay::replay_pair(&rec, &rec2, axes, &cfg, &table)?
        }
    };
    let text = if a.json {
        let mut out = Vec::new();
        crate::products::decode::decode_to_json_lines(&r.frames, Some(rate), &mut out)?;
        String::from_utf8_lossy(&out).into_owned()
    } else {
        let f = r.fragility;
        let mut s = format!(
            "{}: {} mode, bridge {freq} Hz, {rate} Hz, sensor {} m/s2/count, full scale {} counts; \
             table {} ({} / {}); alpha {:.4} m, beta {:.4}; SI thresholds caution {:.5} m, stop {:.5} m\n",
            rec.name,
            if mode == Mode::Deck { "deck" } else { "ground" },
            cfg.sensor.lsb_mps2,
            cfg.sensor.full_scale_counts,
            table_path.display(),
            table.vehicle.as_str(),
            table.track.as_str(),
            f.ln_alpha.exp(),
            f.beta,
            r.thresholds_m[0],
            r.thresholds_m[1],
        );
        s += &replay::timeline_text(&r);
        s += &format!(
            "{} samples ({} of the record, {:.1} s quiet tail), {} frame bytes, {} messages dropped\n",
            r.counts.len(),
            r.record_samples,
            (r.counts.len() - r.record_samples) as f64 / rate,
            r.frames.len(),
            r.dropped
        );
        s
    };
    emit(None, &text)?;
    if let Some(p) = &a.csv {
        emit(Some(p), &replay::csv_text(&r))?;
    }
    if let Some(p) = &a.frames {
        std::fs::write(p, &r.frames).map_err(write_err(p))?;
    }
    if let Some(p) = &a.counts {
        let s: String = if r.counts2.is_empty() {
            r.counts.iter().map(|c| format!("{c}\n")).collect()
        } else {
            r.counts
                .iter()
                .zip(&r.counts2)
                .map(|(c, d)| format!("{c},{d}\n"))
                .collect()
        };
        emit(Some(p), &s)?;
    }
    if let Some(p) = &a.plot {
        let title = format!(
            "{}: {} sensor, bridge {freq} Hz, {rate} Hz",
            rec.name,
            if mode == Mode::Deck { "deck" } else { "ground" }
        );
        replay::plot(&r, &title, &cfg.levels, p)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::SensorMode;
    use crate::cli::{Cli, Command, DeviceCommand};

    #[test]
    fn replay_and_decode_parse_their_documented_options() {
        let c = Cli::try_parse_args([
            "generator",
            "device",
            "replay",
            "suite:5",
            "--bridge-freq",
            "2",
            "--mode",
            "ground",
            "--rate",
            "200",
            "--counts-scale",
            "0.01",
            "--clip",
            "3",
        ])
        .unwrap();
        match c.command {
            Command::Device(DeviceCommand::Replay(a)) => {
                assert_eq!(a.mode, SensorMode::Ground);
                assert_eq!(a.rate, 200.0);
                assert_eq!(a.device.counts_scale, 0.01);
                assert_eq!(a.device.clip, 3.0);
            }
            other => panic!("{other:?}"),
        }
        assert!(
            Cli::try_parse_args(["generator", "device", "replay", "suite:5"]).is_err(),
            "--bridge-freq is required"
        );
        assert!(
            Cli::try_parse_args(["generator", "device", "decode", "f.bin", "--rate", "100"])
                .is_ok()
        );
        let c = Cli::try_parse_args([
            "generator",
            "device",
            "replay",
            "r.AT2",
            "--bridge-freq",
            "2",
            "--second-component",
            "pair",
            "--azimuth",
            "-30",
            "--component-azimuths",
            "-90,0",
            "--start-utc",
            "2027-01-15T08:00:00Z",
            "--heartbeat",
            "0.5",
        ])
        .unwrap();
        match c.command {
            Command::Device(DeviceCommand::Replay(a)) => {
                assert_eq!(a.azimuth.as_deref(), Some("-30"));
                assert_eq!(a.component_azimuths.as_deref(), Some("-90,0"));
                assert_eq!(a.second_component.as_deref(), Some("pair"));
                assert_eq!(a.device.heartbeat_s, Some(0.5));
            }
            other => panic!("{other:?}"),
        }
        assert!(Cli::try_parse_args([
            "generator",
            "device",
            "decode",
            "f.bin",
            "--max-silence",
            "2"
        ])
        .is_ok());
    }
}
