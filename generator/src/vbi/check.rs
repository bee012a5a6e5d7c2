//! The check of the decoupled method (paper §3.2): track excitation beneath the front and rear
//! wheelsets of the first and last car in the coupled model against the SDOF deck motion, and
//! the maximum wheel lift of both methods.
//!
//! Both methods see the same ground acceleration (scaled to the PGA, cut to the coupled run's
//! duration) and the same vehicle, track and contact; the SDOF method runs one car on the deck
//! of the Table 1 SDOF at the same pier height (docs/METHOD.md section 2.1), once for each
//! [`DeckModel`] (the paper's girder translation, and the rail-level deck that also rolls with
//! the pier top, [`crate::bridge::deck_motion_of`]), the coupled method the whole train on
//! [`FemBridge`] ([`super::run`]). Excitation compared: the rail base of eq. 5, lateral
//! `Y_d = Y_b − H_r θ_b` (absolute), and the vertical and roll components.

use super::{run, VbiConfig, VbiError, VbiHistories, VbiOutcome, VbiResult};
use crate::bridge::deck::DeckMotion;
use crate::bridge::fem::FemBridge;
use crate::bridge::{deck_motion_of, DeckModel, Sdof};
use crate::plots::{grid_charts, Chart, PlotError, Series};
use crate::track::TrackParams;
use crate::vehicle::{Outcome, Prepared, SimConfig, SimResult};
use crate::wheel_rail::WheelRail;
use std::io::Write;
use std::path::Path;

use crate::vehicle::criteria::DERAIL_LIFT;

/// The two methods at one PGA.
#[derive(Debug, Clone)]
pub struct Comparison {
    /// PGA (m/s²).
    pub pga: f64,
    /// The decoupled (SDOF) run of one car on the girder deck ([`DeckModel::Girder`]).
    pub sdof: SimResult,
    /// The SDOF deck motion it used.
    pub sdof_deck: DeckMotion,
    /// The decoupled run of one car on the rail-level deck ([`DeckModel::RailLevel`]).
    pub rail: SimResult,
    /// The rail-level deck motion it used.
    pub rail_deck: DeckMotion,
    /// The coupled run.
    pub vbi: VbiResult,
}

/// Statistics of the lateral track excitation under one tracked wheelset.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ExcitationStats {
    /// Car (0 leading).
    pub car: usize,
    /// Wheelset (0 leading).
    pub wheelset: usize,
    /// Peak |Y_d| of the coupled model (m, absolute).
    pub peak_vbi: f64,
    /// Peak |Y_d| of the SDOF deck (m, absolute).
    pub peak_sdof: f64,
    /// Peak |Y_d − y_g| coupled (m, relative to the ground).
    pub peak_rel_vbi: f64,
    /// Peak |u| SDOF (m, relative).
    pub peak_rel_sdof: f64,
    /// Peak |Y_d − y_g| of the rail-level SDOF deck (m, relative).
    pub peak_rel_rail: f64,
    /// Peak |Y_b − y_g| of the girder axis, coupled (m): without the roll lever arm `H_r θ_b`.
    pub peak_rel_axis: f64,
    /// RMS of the difference of the relative motions over RMS of the SDOF one.
    pub rms_diff_ratio: f64,
    /// The same for the rail-level SDOF deck (difference and reference both rail level).
    pub rms_diff_ratio_rail: f64,
    /// Peak |Z_b| (m) under the wheelset, coupled (zero in the SDOF method).
    pub peak_vertical: f64,
    /// Peak |θ_b| (rad), coupled.
    pub peak_roll: f64,
    /// Peak |θ_b| (rad) of the rail-level SDOF deck.
    pub peak_roll_rail: f64,
}

/// Runs both methods at `pga` (m/s²) for the record `ag` (m/s², step `dt_g`).
pub fn compare<C: WheelRail>(
    bridge: &FemBridge,
    prepared: &Prepared<C>,
    sdof: &Sdof,
    ag: &[f64],
    dt_g: f64,
    pga: f64,
    cfg: &VbiConfig,
) -> Result<Comparison, VbiError> {
    let peak = ag.iter().fold(0.0f64, |m, a| m.max(a.abs()));
    let n = ((cfg.duration / dt_g).round() as usize + 1).min(ag.len());
    let scale = if peak > 0.0 { pga / peak } else { 0.0 };
    let cut: Vec<f64> = ag[..n].iter().map(|a| a * scale).collect();
    let vbi = run(bridge, prepared, &cut, dt_g, cfg)?;
    let h = bridge.config.pier_height;
    let deck = deck_motion_of(DeckModel::Girder, sdof, h, &cut, dt_g);
    let rail_deck = deck_motion_of(DeckModel::RailLevel, sdof, h, &cut, dt_g);
    let sim = SimConfig {
        speed: prepared.speed,
        dt: cfg.dt,
        tail: (cfg.duration - deck.duration()).max(0.0),
        stop_at_lift: cfg.stop_at_lift,
        stop_on: crate::vehicle::criteria::CriterionSet::LIFT,
        evaluate_criteria: true,
        record_every: None,
        initial_displacement: Vec::new(),
        irregularity: None,
    };
    let sdof_run = prepared.run(Some(&deck), &sim);
    let rail_run = prepared.run(Some(&rail_deck), &sim);
    Ok(Comparison {
        pga,
        sdof: sdof_run,
        sdof_deck: deck,
        rail: rail_run,
        rail_deck,
        vbi,
    })
}

/// Lateral rail base `Y_b − H_r θ_b` of a pose.
fn rail_y(track: &TrackParams, p: &crate::bridge::deck::DeckPose) -> f64 {
    p.y - track.h_r * p.theta
}

/// Lateral rail base of a decoupled deck at `t`.
fn deck_rail_y(track: &TrackParams, deck: &DeckMotion, t: f64) -> f64 {
    let s = deck.at(t);
    rail_y(
        track,
        &crate::bridge::deck::DeckPose {
            y: s.y,
            theta: s.theta,
            ..Default::default()
        },
    )
}

/// Excitation statistics of each tracked wheelset of `h` against the SDOF `deck` (girder) and
/// `rail_deck` (rail level).
pub fn excitation_stats(
    h: &VbiHistories,
    deck: &DeckMotion,
    rail_deck: &DeckMotion,
    track: &TrackParams,
) -> Vec<ExcitationStats> {
    h.tracked
        .iter()
        .enumerate()
        .map(|(j, &(car, wheelset))| {
            let mut s = ExcitationStats {
                car,
                wheelset,
                peak_vbi: 0.0,
                peak_sdof: 0.0,
                peak_rel_vbi: 0.0,
                peak_rel_sdof: 0.0,
                peak_rel_rail: 0.0,
                peak_rel_axis: 0.0,
                rms_diff_ratio: 0.0,
                rms_diff_ratio_rail: 0.0,
                peak_vertical: 0.0,
                peak_roll: 0.0,
                peak_roll_rail: 0.0,
            };
            let (mut d2, mut r2, mut d2r, mut r2r) = (0.0, 0.0, 0.0, 0.0);
            for (i, &t) in h.t.iter().enumerate() {
                let p = &h.poses[j][i];
                let yv = rail_y(track, p);
                let ys = deck.at(t).y;
                let yr = deck_rail_y(track, rail_deck, t);
                let g = h.ground_y[i];
                s.peak_rel_rail = s.peak_rel_rail.max((yr - g).abs());
                s.peak_roll_rail = s.peak_roll_rail.max(rail_deck.at(t).theta.abs());
                d2r += (yv - yr) * (yv - yr);
                r2r += (yr - g) * (yr - g);
                s.peak_vbi = s.peak_vbi.max(yv.abs());
                s.peak_sdof = s.peak_sdof.max(ys.abs());
                s.peak_rel_vbi = s.peak_rel_vbi.max((yv - g).abs());
                s.peak_rel_sdof = s.peak_rel_sdof.max((ys - g).abs());
                s.peak_rel_axis = s.peak_rel_axis.max((p.y - g).abs());
                s.peak_vertical = s.peak_vertical.max(p.z.abs());
                s.peak_roll = s.peak_roll.max(p.theta.abs());
                d2 += (yv - ys) * (yv - ys);
                r2 += (ys - g) * (ys - g);
            }
            s.rms_diff_ratio = if r2 > 0.0 { (d2 / r2).sqrt() } else { 0.0 };
            s.rms_diff_ratio_rail = if r2r > 0.0 { (d2r / r2r).sqrt() } else { 0.0 };
            s
        })
        .collect()
}

/// Writes the excitation histories as CSV: `t_s, ground_y_m, sdof_y_m, rail_level_y_m` (girder
/// and rail-level SDOF decks at the rail base), then per tracked wheelset
/// `c{car}w{ws}_y_m, _z_m, _roll_rad` (absolute rail-base lateral, girder vertical and roll).
pub fn write_excitation_csv<W: Write>(
    mut w: W,
    h: &VbiHistories,
    deck: &DeckMotion,
    rail_deck: &DeckMotion,
    track: &TrackParams,
) -> std::io::Result<()> {
    write!(w, "t_s,ground_y_m,sdof_y_m,rail_level_y_m")?;
    for &(c, k) in &h.tracked {
        write!(
            w,
            ",c{}w{k}_y_m,c{}w{k}_z_m,c{}w{k}_roll_rad",
            c + 1,
            c + 1,
            c + 1
        )?;
    }
    writeln!(w)?;
    for (i, &t) in h.t.iter().enumerate() {
        write!(
            w,
            "{t:.4},{:.6e},{:.6e},{:.6e}",
            h.ground_y[i],
            deck.at(t).y,
            deck_rail_y(track, rail_deck, t)
        )?;
        for j in 0..h.tracked.len() {
            let p = &h.poses[j][i];
            write!(w, ",{:.6e},{:.6e},{:.6e}", rail_y(track, p), p.z, p.theta)?;
        }
        writeln!(w)?;
    }
    Ok(())
}

/// Short text of a vehicle outcome.
pub fn sdof_outcome(o: &Outcome) -> String {
    match o {
        Outcome::Completed => "completed".into(),
        Outcome::CriterionReached { time, .. } => format!("derailed@{time:.3}s"),
        Outcome::Diverged { time, .. } => format!("diverged@{time:.3}s"),
    }
}

/// Short text of a coupled outcome.
pub fn vbi_outcome(o: &VbiOutcome) -> String {
    match o {
        VbiOutcome::Completed => "completed".into(),
        VbiOutcome::CriterionReached { time, car, .. } => {
            format!("derailed@{time:.3}s(car{})", car + 1)
        }
        VbiOutcome::Diverged { time } => format!("diverged@{time:.3}s"),
    }
}

/// Writes the wheel-lift table: `pga_mps2, sdof_max_lift_mm, sdof_outcome, sdof_derailed,
/// vbi_max_lift_mm, vbi_car, vbi_outcome, vbi_derailed, vbi_first_car_mm, vbi_last_car_mm,
/// rail_max_lift_mm, rail_outcome, rail_derailed` (`sdof`: girder deck, `rail`: rail-level
/// deck; derailed: max lift >= 28 mm, whether or not the run was stopped there).
pub fn write_lift_csv<W: Write>(mut w: W, rows: &[Comparison]) -> std::io::Result<()> {
    writeln!(
        w,
        "pga_mps2,sdof_max_lift_mm,sdof_outcome,sdof_derailed,vbi_max_lift_mm,vbi_car,vbi_outcome,vbi_derailed,vbi_first_car_mm,vbi_last_car_mm,rail_max_lift_mm,rail_outcome,rail_derailed"
    )?;
    for r in rows {
        let cm = &r.vbi.car_max_lift;
        writeln!(
            w,
            "{:.3},{:.4},{},{},{:.4},{},{},{},{:.4},{:.4},{:.4},{},{}",
            r.pga,
            r.sdof.max_lift * 1e3,
            sdof_outcome(&r.sdof.outcome),
            r.sdof.max_lift >= DERAIL_LIFT,
            r.vbi.max_lift * 1e3,
            r.vbi.max_lift_car + 1,
            vbi_outcome(&r.vbi.outcome),
            r.vbi.max_lift >= DERAIL_LIFT,
            cm.first().copied().unwrap_or(0.0) * 1e3,
            cm.last().copied().unwrap_or(0.0) * 1e3,
            r.rail.max_lift * 1e3,
            sdof_outcome(&r.rail.outcome),
            r.rail.max_lift >= DERAIL_LIFT
        )?;
    }
    Ok(())
}

/// Plots the lateral excitation under the four tracked wheelsets against the SDOF decks (girder
/// and rail level; one panel per wheelset, mm) and the vertical deck motion under them.
pub fn plot_excitation(
    path: &Path,
    h: &VbiHistories,
    deck: &DeckMotion,
    rail_deck: &DeckMotion,
    track: &TrackParams,
) -> Result<(), PlotError> {
    let mut charts = Vec::new();
    // At most ~4000 points per series (SVG size).
    let every = h.t.len().div_ceil(4000).max(1);
    let t: Vec<f64> = h.t.iter().step_by(every).copied().collect();
    let sdof: Vec<f64> = t.iter().map(|&t| deck.at(t).y * 1e3).collect();
    let rail: Vec<f64> = t
        .iter()
        .map(|&t| deck_rail_y(track, rail_deck, t) * 1e3)
        .collect();
    for (j, &(c, k)) in h.tracked.iter().enumerate() {
        let y: Vec<f64> = h.poses[j]
            .iter()
            .step_by(every)
            .map(|p| rail_y(track, p) * 1e3)
            .collect();
        let z: Vec<f64> = h.poses[j]
            .iter()
            .step_by(every)
            .map(|p| p.z * 1e3)
            .collect();
        charts.push(Chart {
            title: format!("car {} wheelset {}", c + 1, k + 1),
            x_label: "t (s)".into(),
            y_label: "track excitation (mm)".into(),
            log_x: false,
            log_y: false,
            series: vec![
                Series::new("SDOF lateral", &t, &sdof).styled((214, 39, 40), 2),
                Series::new("SDOF rail-level lateral", &t, &rail).styled((255, 127, 14), 1),
                Series::new("FE lateral", &t, &y).styled((31, 119, 180), 1),
                Series::new("FE vertical", &t, &z).styled((44, 160, 44), 1),
            ],
            colorbar: None,
        });
    }
    grid_charts(path, &charts, (700, 450))
}

/// Plots max wheel lift against PGA for both methods.
pub fn plot_lifts(path: &Path, rows: &[Comparison]) -> Result<(), PlotError> {
    let p: Vec<f64> = rows.iter().map(|r| r.pga).collect();
    let s: Vec<f64> = rows.iter().map(|r| r.sdof.max_lift * 1e3).collect();
    let v: Vec<f64> = rows.iter().map(|r| r.vbi.max_lift * 1e3).collect();
    let rl: Vec<f64> = rows.iter().map(|r| r.rail.max_lift * 1e3).collect();
    crate::plots::line_chart(
        path,
        "Max wheel lift: decoupled SDOF vs coupled FE",
        "PGA (m/s²)",
        "max wheel lift (mm)",
        &[
            Series::new("SDOF girder (1 car)", &p, &s).styled((214, 39, 40), 2),
            Series::new("SDOF rail level (1 car)", &p, &rl).styled((255, 127, 14), 2),
            Series::new("coupled FE (train)", &p, &v).styled((31, 119, 180), 2),
        ],
        false,
        false,
    )
}
