//! `generator replay`: a record streamed through firmware_core as a device would run it.
use std::path::PathBuf;

use clap::{Args, ValueEnum};
use firmware_core::alarm::{DetectorConfig, Levels};
use firmware_core::{BridgeSpec, Mode};

use super::{emit, load_scaled, write_err, CliError};
use crate::config;
use crate::replay::{self, ReplayConfig, Sensor};

/// Where the emulated sensor sits.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum SensorMode {
    /// On the deck: the generator computes the absolute deck acceleration (f64 SDOF).
    Deck,
    /// On the ground: the evaluator's fixed-point bridge filter computes it.
    Ground,
}

/// Arguments of `generator replay`.
#[derive(Debug, Args)]
#[command(after_help = "Examples:\n  \
generator replay ../shared/records/fema-p695-far-field/RSN1111_KOBE_NIS000.AT2 --bridge-freq 2.9 --pga 4 --plot kobe.svg\n  \
generator replay suite:5 --bridge-freq 2 --mode ground --rate 200 --counts-scale 0.01 --clip 3 --frames f.bin\n\n\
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
    /// Bridge damping ratio.
    #[arg(long, default_value_t = 0.05)]
    pub bridge_zeta: f64,
    /// Sensor on the deck or on the ground.
    #[arg(long, value_enum, default_value_t = SensorMode::Deck)]
    pub mode: SensorMode,
    /// Device sample rate (Hz, 50..1000); the record is resampled linearly to it.
    #[arg(long, default_value_t = 100.0)]
    pub rate: f64,
    /// Fragility table (.drft); default: the baked tables/derailment_fragility.drft.
    #[arg(long)]
    pub table: Option<PathBuf>,
    /// Sensor resolution: m/s2 per count.
    #[arg(long, default_value_t = 1e-4)]
    pub counts_scale: f64,
    /// Sensor range: clip level in m/s2 (full scale = clip / counts-scale counts).
    #[arg(long, default_value_t = 39.2266)]
    pub clip: f64,
    /// Caution level on p_f.
    #[arg(long, default_value_t = 0.1)]
    pub caution: f64,
    /// Stop level on p_f.
    #[arg(long, default_value_t = 0.5)]
    pub stop: f64,
    /// Event trigger (m/s2).
    #[arg(long, default_value_t = 0.05)]
    pub trigger: f64,
    /// Quiet time that ends an event (s).
    #[arg(long, default_value_t = 10.0)]
    pub quiet: f64,
    /// Unchanged-value time that flags a stuck sensor, also the window of the frozen-ADC
    /// check (s, > 0 and at least 16 samples).
    #[arg(long, default_value_t = 2.0)]
    pub stuck: f64,
    /// Quiet tail (noise of -1, 0, +1 counts) appended after the record (s); default quiet + 1 s.
    #[arg(long)]
    pub tail: Option<f64>,
    /// Print the timeline as JSON lines (as `generator decode` does) instead of a table.
    #[arg(long)]
    pub json: bool,
    /// SVG plot: acceleration, running SI and p_f over time.
    #[arg(long)]
    pub plot: Option<PathBuf>,
    /// Per-sample CSV.
    #[arg(long)]
    pub csv: Option<PathBuf>,
    /// Write the device's frame stream (COBS bytes) to this file.
    #[arg(long)]
    pub frames: Option<PathBuf>,
    /// Write the sensor counts pushed, one integer per line (input of the C and M4 examples).
    #[arg(long)]
    pub counts: Option<PathBuf>,
}

/// Validates and runs.
pub fn run(a: ReplayArgs) -> Result<(), CliError> {
    let source = a.input.source()?;
    let pga = a.input.pga()?;
    let freq = config::bridge_freq("--bridge-freq", a.bridge_freq)?;
    let zeta = config::damping("--bridge-zeta", a.bridge_zeta)?;
    // every bound is checked here, before the record is read and the signal built: the rate
    // and the tail size the signal
    let rate = config::in_range(
        "--rate",
        a.rate,
        replay::MIN_RATE_HZ,
        replay::MAX_RATE_HZ,
        "Hz",
    )?;
    let quiet = config::positive("--quiet", a.quiet)?;
    let quiet = config::in_range("--quiet", quiet, 0.0, replay::MAX_TIME_S, "s")?;
    let stuck = config::in_range("--stuck", a.stuck, 0.0, replay::MAX_TIME_S, "s")?;
    let tail = match a.tail {
        Some(t) => config::in_range("--tail", t, 0.0, replay::MAX_TIME_S, "s")?,
        None => quiet + 1.0,
    };
    let trigger = config::positive("--trigger", a.trigger)?;
    let trigger = config::in_range("--trigger", trigger, 0.0, config::MAX_PGA_MPS2, "m/s2")?;
    let caution = config::in_range("--caution", a.caution, 0.0, 1.0, "")?;
    let stop = config::in_range("--stop", a.stop, 0.0, 1.0, "")?;
    let mode = match a.mode {
        SensorMode::Deck => Mode::Deck,
        SensorMode::Ground => Mode::Ground,
    };
    let cfg = ReplayConfig {
        rate_hz: rate,
        mode,
        bridge: BridgeSpec {
            freq_hz: freq,
            damping: zeta,
        },
        sensor: Sensor::new(a.counts_scale, a.clip)?,
        levels: Levels {
            caution_pf: caution,
            stop_pf: stop,
        },
        detector: DetectorConfig {
            trigger_mps2: trigger,
            quiet_s: quiet,
            stuck_s: stuck,
            offset_limit_mps2: 0.2,
            offset_tau_s: 30.0,
            fault_hold_s: quiet,
        },
        tail_s: tail,
    };
    let (table, table_path) = replay::load_table(a.table.as_deref())?;
    replay::check_config(&cfg, &table)?;
    let (rec, _) = load_scaled(&source, pga)?;
    let r = replay::replay_record(&rec, &cfg, &table)?;
    let text = if a.json {
        let mut out = Vec::new();
        crate::decode::decode_to_json_lines(&r.frames, Some(rate), &mut out)?;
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
        let s: String = r.counts.iter().map(|c| format!("{c}\n")).collect();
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
    use crate::cli::{Cli, Command};
    use clap::Parser;

    #[test]
    fn replay_and_decode_parse_their_documented_options() {
        let c = Cli::try_parse_from([
            "generator",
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
            Command::Replay(a) => {
                assert_eq!(a.mode, SensorMode::Ground);
                assert_eq!(a.rate, 200.0);
                assert_eq!(a.counts_scale, 0.01);
                assert_eq!(a.clip, 3.0);
            }
            other => panic!("{other:?}"),
        }
        assert!(
            Cli::try_parse_from(["generator", "replay", "suite:5"]).is_err(),
            "--bridge-freq is required"
        );
        assert!(Cli::try_parse_from(["generator", "decode", "f.bin", "--rate", "100"]).is_ok());
    }
}
