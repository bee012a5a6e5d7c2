//! `generator bridge vbi-check`: the coupled train-bridge model against the decoupled SDOF method.

use std::fmt::Write as _;
use std::path::PathBuf;

use clap::Args;
use rayon::prelude::*;

use super::bridge_modes::FemArgs;
use super::{emit, write_err, CliError};
use crate::bridge::BridgeProperties;
use crate::records;
use crate::track::TrackParams;
use crate::vbi::check::{
    compare, excitation_stats, plot_excitation, plot_lifts, write_excitation_csv, write_lift_csv,
    Comparison,
};
use crate::vbi::{VbiConfig, VbiError};
use crate::vehicle::{default_contact, Prepared, Vehicle};

/// Arguments of `generator bridge vbi-check`.
#[derive(Debug, Args)]
#[command(
    after_help = "Example:\n  generator bridge vbi-check --pga 1,2,3,4 --out vbi-check\n  \
generator bridge vbi-check --spans 8 --cars 2 --duration 5 --pga 3\n\n\
Runs the 8-car train at 300 km/h over the finite-element viaduct under the record (lateral, \
uniform at the pier bases), and one car on the decoupled SDOF deck of the same pier height, \
once on the girder deck and once on the rail-level deck (rolling with the pier top); \
writes lifts.csv/svg and, per PGA, the track excitation beneath the front and rear wheelsets of \
the first and last car (excitation_pga<P>.csv/svg), and prints the differences."
)]
pub struct VbiCheckArgs {
    /// Ground-motion record (lateral component).
    #[arg(
        long,
        default_value = "../shared/records/fema-p695-far-field/RSN953_NORTHR_MUL009.AT2"
    )]
    pub record: PathBuf,
    /// PGAs (m/s²), comma-separated.
    #[arg(long, value_delimiter = ',', default_values_t = vec![1.0, 2.0, 3.0, 4.0])]
    pub pga: Vec<f64>,
    /// The viaduct.
    #[command(flatten)]
    pub fem: FemArgs,
    /// Cars in the train.
    #[arg(long, default_value_t = 8)]
    pub cars: usize,
    /// Train speed (km/h).
    #[arg(
        long = "speed",
        value_name = "SPEED",
        alias = "speed-kmh",
        default_value_t = 300.0
    )]
    pub speed_kmh: f64,
    /// Simulated duration from the record's start (s); the train must stay on the bridge.
    #[arg(long, default_value_t = 20.0)]
    pub duration: f64,
    /// Vehicle steps per bridge (Newmark) step.
    #[arg(long, default_value_t = 10)]
    pub bridge_substeps: usize,
    /// Rail top above the girder axis H_r (m), eq. 5.
    #[arg(long, default_value_t = 1.8)]
    pub rail_height: f64,
    /// Vehicle parameter set.
    #[arg(long, default_value = "crh380a")]
    pub vehicle: String,
    /// Do not apply the train's forces to the bridge (isolates the interaction's share).
    #[arg(long)]
    pub no_feedback: bool,
    /// Output folder.
    #[arg(long, default_value = "vbi-check")]
    pub out: PathBuf,
}

/// Runs the check.
pub fn run(a: VbiCheckArgs) -> Result<(), CliError> {
    use crate::cli::config::{duration_s, in_range, pga, positive, speed_kmh};
    speed_kmh("--speed", a.speed_kmh)?;
    duration_s("--duration", a.duration)?;
    in_range("--cars", a.cars as f64, 1.0, 64.0, "cars")?;
    in_range(
        "--bridge-substeps",
        a.bridge_substeps as f64,
        1.0,
        1000.0,
        "",
    )?;
    positive("--rail-height", a.rail_height)?;
    in_range("--rail-height", a.rail_height, 0.0, 10.0, "m")?;
    for p in &a.pga {
        pga("--pga", *p)?;
    }
    let rec = records::read_record(&a.record)?;
    let bridge = a.fem.build()?;
    let track = TrackParams {
        h_r: a.rail_height,
        ..TrackParams::default()
    };
    let vehicle = Vehicle::load(&a.vehicle).map_err(VbiError::from)?;
    let contact = default_contact().map_err(VbiError::from)?;
    let speed = a.speed_kmh / 3.6;
    let prepared = Prepared::new(&vehicle, &track, &contact, speed).map_err(VbiError::from)?;
    let sdof = BridgeProperties::table1()
        .equivalent(a.fem.pier_height)
        .sdof;
    let fe = bridge.lowest_lateral().map_err(VbiError::from)?.freq_hz;
    let cfg = VbiConfig {
        cars: a.cars,
        duration: a.duration,
        bridge_substeps: a.bridge_substeps,
        record_every: Some(10),
        stop_at_lift: None,
        feedback: !a.no_feedback,
        ..VbiConfig::default()
    };
    std::fs::create_dir_all(&a.out).map_err(write_err(&a.out))?;
    let t0 = std::time::Instant::now();
    let rows: Vec<Result<(Comparison, f64), VbiError>> = a
        .pga
        .par_iter()
        .map(|&p| {
            let t = std::time::Instant::now();
            compare(&bridge, &prepared, &sdof, &rec.acc, rec.dt, p, &cfg)
                .map(|c| (c, t.elapsed().as_secs_f64()))
        })
        .collect();
    let wall = t0.elapsed().as_secs_f64();
    let mut done = Vec::new();
    let mut text = String::new();
    let _ = writeln!(
        text,
        "record {}, first {} s; viaduct {} spans, pier {} m: FE lowest lateral {:.4} Hz, SDOF {:.4} Hz; {} cars at {} km/h; bridge step {} ms",
        rec.name,
        a.duration,
        a.fem.spans,
        a.fem.pier_height,
        fe,
        sdof.freq_hz,
        a.cars,
        a.speed_kmh,
        a.bridge_substeps as f64 * cfg.dt * 1e3
    );
    let _ = writeln!(
        text,
        "PGA   wheelset   peak|Y_d-y_g| FE mm  (girder axis mm)  SDOF girder mm  ratio  rms(diff)/rms  | SDOF rail mm  ratio  rms(diff)/rms  | peak Z_b mm  peak roll FE mrad  SDOF rail mrad"
    );
    for r in rows {
        let (c, secs) = r?;
        let h = c.vbi.histories.as_ref().expect("recorded");
        let st = excitation_stats(h, &c.sdof_deck, &c.rail_deck, &track);
        for s in &st {
            let _ = writeln!(
                text,
                "{:<5} car{} ws{}   {:>8.3}            ({:>7.3})        {:>7.3}  {:>5.3}  {:>6.3}         | {:>7.3}  {:>5.3}  {:>6.3}         | {:>6.3}       {:>6.3}            {:>6.3}",
                c.pga,
                s.car + 1,
                s.wheelset + 1,
                s.peak_rel_vbi * 1e3,
                s.peak_rel_axis * 1e3,
                s.peak_rel_sdof * 1e3,
                s.peak_rel_vbi / s.peak_rel_sdof,
                s.rms_diff_ratio,
                s.peak_rel_rail * 1e3,
                s.peak_rel_vbi / s.peak_rel_rail,
                s.rms_diff_ratio_rail,
                s.peak_vertical * 1e3,
                s.peak_roll * 1e3,
                s.peak_roll_rail * 1e3
            );
        }
        let _ = writeln!(
            text,
            "      max wheel lift: SDOF girder {:.3} mm, SDOF rail level {:.3} mm, coupled {:.3} mm (car {}), coupled run {:.1} s wall",
            c.sdof.max_lift * 1e3,
            c.rail.max_lift * 1e3,
            c.vbi.max_lift * 1e3,
            c.vbi.max_lift_car + 1,
            secs
        );
        let stem = format!("excitation_pga{}", c.pga);
        let csv = a.out.join(format!("{stem}.csv"));
        let f = std::fs::File::create(&csv).map_err(write_err(&csv))?;
        write_excitation_csv(
            std::io::BufWriter::new(f),
            h,
            &c.sdof_deck,
            &c.rail_deck,
            &track,
        )
        .map_err(write_err(&csv))?;
        plot_excitation(
            &a.out.join(format!("{stem}.svg")),
            h,
            &c.sdof_deck,
            &c.rail_deck,
            &track,
        )?;
        done.push(c);
    }
    let lifts = a.out.join("lifts.csv");
    let f = std::fs::File::create(&lifts).map_err(write_err(&lifts))?;
    write_lift_csv(std::io::BufWriter::new(f), &done).map_err(write_err(&lifts))?;
    plot_lifts(&a.out.join("lifts.svg"), &done)?;
    let _ = writeln!(
        text,
        "total wall {wall:.1} s; outputs in {}",
        a.out.display()
    );
    emit(Some(&a.out.join("summary.txt")), &text)?;
    emit(None, &text)
}
