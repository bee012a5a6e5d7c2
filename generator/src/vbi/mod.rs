//! The coupled vehicle-bridge system (docs/METHOD.md section 9): a train of 31-DOF cars on the
//! finite-element viaduct of [`crate::bridge::fem`], for checking the decoupled SDOF method.
//!
//! # Scheme (staggered, in step with the vehicle)
//! The vehicle runs Zhai's explicit method at `dt` (1e-4 s); the bridge runs Newmark's
//! average-acceleration method at `Δt_b = bridge_substeps · dt` with 5 % Rayleigh damping on two
//! documented modes: the lowest lateral mode (computed) and the first vertical bending mode of a
//! span, `f = π/(2L²) √(EI_v/ρA)` (4.86 Hz for Table 1). Per bridge step `t_n → t_n+1`:
//!
//! 1. the train advances `bridge_substeps` Zhai steps; the deck beneath each wheelset is the
//!    bridge state predicted from `t_n`, `u(τ) = u_n + τ u̇_n + τ²/2 ü_n` (shape-function
//!    interpolation at the wheelset's position), plus the rigid ground motion `y_g, v_g`
//!    (trapezoid of `a_g`, as in [`crate::bridge::sdof`]);
//! 2. the rail-foundation reactions on the deck (eq. 5 transposed, [`train`]) averaged over
//!    those substeps are the train load at `t_n+1`; with the seismic load `−M r_y a_g(t_n+1)`
//!    (relative-motion formulation, uniform lateral ground acceleration at the pier bases) the
//!    bridge takes one Newmark step.
//!
//! With `bridge_substeps = 1` the bridge load at `t_n+1` is the train's reaction at `t_n+1`
//! computed on the predicted deck (an explicit staggered coupling, first-order in the coupling
//! error); larger values trade accuracy of the vertical interaction (rail oscillators at 236 Hz)
//! for speed. The tests compare the two.
//!
//! # Start
//! The train starts on the bridge, every car at its own static equilibrium
//! ([`crate::vehicle::Prepared`]); the bridge starts at its static deflection under the train's
//! static rail loads (bridge self-weight is the reference state, not simulated), and each body
//! of the train is lowered by the static deck deflection beneath it (wheelsets and rails by the
//! deflection under their wheelset, bogies and car body by the mean and pitch of what they rest
//! on), so an unexcited run starts close to rest.
//!
//! Wheel lift and derailment as in [`crate::vehicle::simulate`](mod@crate::vehicle::simulate):
//! rise of each nominal rolling circle over its rail head, minus the static value; max over all
//! cars' wheels.
//!
//! # Measured: the check (`generator bridge vbi-check --pga 1,2,3,4` and `--pga 6,8`)
//! Northridge (FEMA no. 1, RSN953 MUL009, first 20 s), 60 spans, h = 20 m (FE 2.869 Hz, SDOF
//! 2.899 Hz), 8 cars at 300 km/h, H_r = 1.8 m, bridge step 1 ms. Lateral track excitation
//! relative to the ground beneath the front and rear wheelsets of cars 1 and 8, peak FE / peak
//! SDOF: 1.14-1.21 at every PGA (the bridge is linear); at the girder axis 1.01-1.07; the rest is
//! the roll lever arm `H_r θ_b` (deck roll 0.35 mrad per m/s² of PGA: the pier-top rotation passed
//! to the girder by the twin bearings). RMS of the difference / RMS of the SDOF motion 0.24-0.29
//! (phase and higher modes). Vertical deck motion under the wheelsets 0.7-1.4 mm (moving static
//! load), absent in the SDOF method. Without feedback (`--no-feedback`) the lateral peaks change
//! by < 3.5 %: the train (8 x 55 t on 1 000 t spans) barely loads the bridge laterally.
//!
//! | PGA m/s² | SDOF 1 car, max lift mm | coupled 8 cars mm | coupled, H_r = 0 | coupled, no feedback |
//! |---|---|---|---|---|
//! | 1 | 0.167 | 0.170 | | |
//! | 2 | 0.505 | 0.664 | | |
//! | 3 | 1.139 | 1.131 | | |
//! | 4 | 1.183 | 1.190 | | |
//! | 6 | 1.306 | 8.66 (car 2) | 3.08 | 8.51 |
//! | 8 | 28.75 (derails) | 46.8 (car 2) | 37.0 | 48.4 |
//!
//! Below 4 m/s² the lifts agree within 2 % except at 2 m/s² (+32 %, sub-millimetre). Near the
//! threshold the coupled model lifts more: its rail excitation is ~15-20 % larger (mostly the
//! roll lever arm, which the decoupled method drops with θ_b = 0) and it is the maximum over 8
//! cars at different positions, whereas the SDOF method runs one car; the lift grows steeply with
//! amplitude there (stopper, flange), so 15 % more excitation gives several times the lift.
//!
//! # Measured: the rail-level deck (`vbi-check --pga 3,4.5,6 --cars 2`, five records)
//! With the girder rolling by the SDOF's pier-top slope, θ_b = −3u/(2h)
//! ([`crate::bridge::DeckModel::RailLevel`]), the decoupled roll is 0.87-0.98 of the FE pier
//! top's and the peak rail excitation FE / SDOF drops from 1.16-1.35 (girder deck) to
//! 1.02-1.19, RMS of the difference from 0.23-0.31 to 0.12-0.22 of the SDOF motion (FEMA nos.
//! 1, 2, 7, 14, 17, first components, first 20 s, 60 spans, h = 20 m, default crh380a). Of the
//! 15 cases the coupled train derails (lift ≥ 28 mm) in 4; the rail-level deck derails in the
//! same 4 and no other, the girder deck in 2 of them (22.2 and 24.0 mm where the coupled run
//! lifts 60.1 and 48.7 mm).
//!
//! Cost: `cargo bench -p generator --bench vbi`; the figures are in docs/PERFORMANCE.md.
//! Bridge steps of 1 ms and 0.1 ms give the same excitation peak within 0.01 % and lift within
//! 0.01 % on the reduced test bridge (test `bridge_substeps_do_not_change_the_answer`).

// Index loops over coordinates mirror the equations.
#![allow(clippy::needless_range_loop)]

pub mod check;
pub mod train;

pub use train::{FemDeck, Train};

use crate::bridge::deck::DeckPose;
use crate::bridge::fem::{newmark, FemBridge, FemError, Newmark};
use crate::integrate::Zhai;
use crate::vehicle::model::{dof, wheel_of, N_DOF, N_WHEELS};
use crate::vehicle::{Prepared, WheelId};
use crate::wheel_rail::WheelRail;

/// Errors of the coupled model.
#[derive(Debug, thiserror::Error)]
pub enum VbiError {
    /// The bridge model failed (matrices, modes).
    #[error("bridge model: {0}")]
    Bridge(#[from] FemError),
    /// The vehicle could not be prepared (parameters, equilibrium).
    #[error("vehicle: {0}")]
    Vehicle(#[from] crate::vehicle::VehicleError),
    /// The contact model could not be built.
    #[error("contact: {0}")]
    Contact(#[from] crate::contact::ContactError),
    /// A configuration value out of range.
    #[error("coupled model parameter `{name}` = {value} is out of range ({reason})")]
    Parameter {
        /// Parameter.
        name: &'static str,
        /// Value.
        value: f64,
        /// Why.
        reason: &'static str,
    },
}

/// Options of a coupled run.
#[derive(Debug, Clone, PartialEq)]
pub struct VbiConfig {
    /// Number of cars (8 in the paper's check).
    pub cars: usize,
    /// Distance between the centres of consecutive cars (m); 25 m (CRH380A intermediate car
    /// length, 24.175 m body + gangway) **(assumption)**.
    pub car_length: f64,
    /// Vehicle time step (s).
    pub dt: f64,
    /// Vehicle steps per bridge step.
    pub bridge_substeps: usize,
    /// Position of the leading car's centre at t = 0 (m from the bridge start); `None`: the last
    /// car's rear wheelset 5 m onto the bridge.
    pub start_x: Option<f64>,
    /// Simulated duration (s).
    pub duration: f64,
    /// Stop once a wheel lift reaches this (m).
    pub stop_at_lift: Option<f64>,
    /// Record every n-th vehicle step (none: no histories).
    pub record_every: Option<usize>,
    /// Rayleigh damping frequencies (Hz); `None`: lowest lateral mode and span vertical bending.
    pub damping_freqs: Option<(f64, f64)>,
    /// Apply the train's rail-deck forces to the bridge (false: the bridge responds to the
    /// earthquake alone and the train rides on it, to isolate the interaction's share).
    pub feedback: bool,
}

impl Default for VbiConfig {
    /// 8 cars of 25 m, dt = 1e-4 s, bridge step 1e-3 s, 10 s, stop at 28 mm, no histories,
    /// with feedback.
    fn default() -> Self {
        Self {
            cars: 8,
            car_length: 25.0,
            dt: 1e-4,
            bridge_substeps: 10,
            start_x: None,
            duration: 10.0,
            stop_at_lift: Some(crate::vehicle::criteria::DERAIL_LIFT),
            record_every: None,
            damping_freqs: None,
            feedback: true,
        }
    }
}

/// How a coupled run ended.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum VbiOutcome {
    /// The whole duration was simulated.
    Completed,
    /// The lift criterion was reached at `time` by `wheel` of `car`.
    CriterionReached {
        /// Time (s).
        time: f64,
        /// Car index (0 leading).
        car: usize,
        /// Wheel.
        wheel: WheelId,
    },
    /// A coordinate became non-finite or a lift exceeded 1 m at `time`.
    Diverged {
        /// Time (s).
        time: f64,
    },
}

/// Recorded histories of a coupled run.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct VbiHistories {
    /// Time (s).
    pub t: Vec<f64>,
    /// Tracked wheelsets `(car, wheelset)`: front and rear of the first and last car.
    pub tracked: Vec<(usize, usize)>,
    /// Absolute deck pose under each tracked wheelset (girder axis; rails by eq. 5).
    pub poses: Vec<Vec<DeckPose>>,
    /// Ground lateral displacement (m).
    pub ground_y: Vec<f64>,
    /// Largest wheel lift of each tracked car (first, last) at that instant (m).
    pub lift: Vec<[f64; 2]>,
}

/// Result of a coupled run.
#[derive(Debug, Clone, PartialEq)]
pub struct VbiResult {
    /// How it ended.
    pub outcome: VbiOutcome,
    /// Max wheel lift over all cars, wheels and time (m).
    pub max_lift: f64,
    /// Car of the maximum lift.
    pub max_lift_car: usize,
    /// Wheel of the maximum lift.
    pub max_lift_wheel: WheelId,
    /// Time of the maximum lift (s).
    pub max_lift_time: f64,
    /// Max wheel lift of each car (m).
    pub car_max_lift: Vec<f64>,
    /// Rayleigh coefficients used `(α, β)`.
    pub rayleigh: (f64, f64),
    /// Vehicle steps taken.
    pub steps: u64,
    /// Histories if requested.
    pub histories: Option<VbiHistories>,
}

impl FemBridge {
    /// First vertical bending frequency of one simply supported span, `π/(2L²) √(EI_v/ρA)` (Hz).
    pub fn span_vertical_frequency(&self) -> f64 {
        let c = &self.config;
        let l = c.span_length;
        std::f64::consts::PI / (2.0 * l * l)
            * (c.girder.e * c.girder.iy / c.girder.mass_per_m()).sqrt()
    }
}

/// One coupled run of `prepared` cars on `bridge` under lateral ground acceleration `ag`
/// (m/s², step `dt_g` s; empty: no earthquake).
pub fn run<C: WheelRail>(
    bridge: &FemBridge,
    prepared: &Prepared<C>,
    ag: &[f64],
    dt_g: f64,
    cfg: &VbiConfig,
) -> Result<VbiResult, VbiError> {
    let bad = |name: &'static str, value: f64, reason: &'static str| VbiError::Parameter {
        name,
        value,
        reason,
    };
    if cfg.cars == 0 {
        return Err(bad("cars", 0.0, "at least one car"));
    }
    if !(cfg.dt > 0.0 && cfg.dt.is_finite()) {
        return Err(bad("dt", cfg.dt, "must be positive"));
    }
    if cfg.bridge_substeps == 0 {
        return Err(bad("bridge_substeps", 0.0, "at least 1"));
    }
    if !(ag.is_empty() || dt_g > 0.0 && dt_g.is_finite()) {
        return Err(bad("dt_g", dt_g, "must be positive"));
    }
    let (f1, f2) = match cfg.damping_freqs {
        Some(f) => f,
        None => (
            bridge.lowest_lateral()?.freq_hz,
            bridge.span_vertical_frequency(),
        ),
    };
    let ray = newmark::rayleigh(bridge.config.zeta, f1, f2);
    let m = cfg.bridge_substeps;
    let dtb = cfg.dt * m as f64;
    let mut nm = Newmark::new(bridge, dtb, ray)?;
    let model = &prepared.model;
    let deck = FemDeck::new(bridge, ag, if ag.is_empty() { 1.0 } else { dt_g });
    let x0 = cfg
        .start_x
        .unwrap_or((cfg.cars - 1) as f64 * cfg.car_length - model.wheelset_x[3] + 5.0);
    let rear = x0 - (cfg.cars - 1) as f64 * cfg.car_length + model.wheelset_x[3];
    let front_leaves = (bridge.length() - x0 - model.wheelset_x[0]) / prepared.speed;
    if rear < 0.0 {
        return Err(bad("start_x", x0, "the last car must start on the bridge"));
    }
    if cfg.duration > front_leaves {
        return Err(bad(
            "duration",
            cfg.duration,
            "the leading wheelset would leave the bridge before the end",
        ));
    }
    let mut train = Train::new(
        model,
        prepared.contact,
        cfg.cars,
        cfg.car_length,
        x0,
        prepared.speed,
        deck,
    );
    let ni = model.n_internal;
    let mut x = Vec::with_capacity(cfg.cars * N_DOF);
    let mut s = Vec::with_capacity(cfg.cars * ni);
    for _ in 0..cfg.cars {
        x.extend_from_slice(&prepared.x0);
        s.extend_from_slice(&prepared.s0);
    }
    // Static bridge deflection under the train; lower the train onto it.
    let mut f_static = train.static_load(&x, 0.0);
    if !cfg.feedback {
        f_static.iter_mut().for_each(|v| *v = 0.0);
    }
    let u0 = bridge.static_solve(&f_static)?;
    let zero = vec![0.0; bridge.n_dofs()];
    for c in 0..cfg.cars {
        let xc = &mut x[c * N_DOF..(c + 1) * N_DOF];
        let dz: [f64; 4] = std::array::from_fn(|k| {
            bridge
                .deck_pose(train.wheelset_position(c, k, 0.0), &u0, &zero)
                .map_or(0.0, |p| p.z)
        });
        for k in 0..4 {
            xc[dof::wheelset(k) + 1] += dz[k];
            for w in [2 * k, 2 * k + 1] {
                xc[dof::rail(w) + 1] += dz[k];
            }
        }
        let wx = model.wheelset_x;
        let mut bz = [0.0; 2];
        for j in 0..2 {
            let (a, b) = (2 * j, 2 * j + 1);
            bz[j] = 0.5 * (dz[a] + dz[b]);
            xc[dof::bogie(j) + 1] += bz[j];
            xc[dof::bogie(j) + 3] += -(dz[a] - dz[b]) / (wx[a] - wx[b]);
        }
        xc[dof::CAR_Z] += 0.5 * (bz[0] + bz[1]);
        xc[dof::CAR_THETA] += -(bz[0] - bz[1]) / (model.bogie_x[0] - model.bogie_x[1]);
    }
    let r = bridge.influence(1);
    let mut mr = vec![0.0; bridge.n_dofs()];
    bridge.mass().mul(&r, &mut mr);
    let ground_load = |t: f64, train: &Train<C>, f: &mut [f64]| {
        let a = train.deck.ground(t).0;
        for (fi, mi) in f.iter_mut().zip(&mr) {
            *fi += -mi * a;
        }
    };
    let mut f = f_static.clone();
    ground_load(0.0, &train, &mut f);
    nm.init(0.0, &u0, &zero, &f)?;
    let sync = |train: &mut Train<C>, nm: &Newmark| {
        train.deck.t0 = nm.t();
        train.deck.u.copy_from_slice(nm.u());
        train.deck.v.copy_from_slice(nm.v());
        train.deck.a.copy_from_slice(nm.a());
    };
    sync(&mut train, &nm);
    let mut zhai = Zhai::new(cfg.dt);
    let v0 = vec![0.0; x.len()];
    zhai.init(&mut train, 0.0, &x, &v0, &s);
    let mut f_train = vec![0.0; bridge.n_dofs()];
    train.take_load(&mut f_train);

    let n_bridge_steps = (cfg.duration / dtb).round().max(0.0) as u64;
    let tracked = vec![(0, 0), (0, 3), (cfg.cars - 1, 0), (cfg.cars - 1, 3)];
    let mut hist = cfg.record_every.map(|_| VbiHistories {
        tracked: tracked.clone(),
        poses: vec![Vec::new(); tracked.len()],
        ..VbiHistories::default()
    });
    let mut car_max = vec![0.0f64; cfg.cars];
    let mut best = (0.0f64, 0usize, 0usize, 0.0f64);
    let mut outcome = VbiOutcome::Completed;
    let mut steps: u64 = 0;
    let half = model.half_spacing;
    'outer: for _ in 0..n_bridge_steps {
        for _ in 0..m {
            zhai.step(&mut train);
            steps += 1;
            let t = zhai.t();
            let xs = zhai.x();
            if !xs.iter().chain(zhai.v()).all(|q| q.is_finite()) {
                outcome = VbiOutcome::Diverged { time: t };
                break 'outer;
            }
            let mut lift_now = [f64::NEG_INFINITY; 2];
            let mut crit = None;
            for c in 0..cfg.cars {
                let xc = &xs[c * N_DOF..(c + 1) * N_DOF];
                for w in 0..N_WHEELS {
                    let (k, side) = wheel_of(w);
                    let i = dof::wheelset(k);
                    let zr = if model.track.rigid {
                        train.poses[c][k].z
                            + side.sign() * model.track.l_r * train.poses[c][k].theta
                    } else {
                        xc[dof::rail(w) + 1]
                    };
                    let l = xc[i + 1] + side.sign() * half * xc[i + 2]
                        - zr
                        - prepared.static_heights[w];
                    car_max[c] = car_max[c].max(l);
                    if l > best.0 {
                        best = (l, c, w, t);
                    }
                    if c == 0 {
                        lift_now[0] = lift_now[0].max(l);
                    }
                    if c == cfg.cars - 1 {
                        lift_now[1] = lift_now[1].max(l);
                    }
                    if l.abs() > 1.0 {
                        outcome = VbiOutcome::Diverged { time: t };
                        break 'outer;
                    }
                    if let Some(lim) = cfg.stop_at_lift {
                        if l >= lim && crit.is_none() {
                            crit = Some((c, w));
                        }
                    }
                }
            }
            if let (Some(h), Some(e)) = (hist.as_mut(), cfg.record_every) {
                if steps.is_multiple_of(e.max(1) as u64) {
                    h.t.push(t);
                    for (j, &(c, k)) in tracked.iter().enumerate() {
                        h.poses[j].push(train.poses[c][k]);
                    }
                    h.ground_y.push(train.deck.ground(t).2);
                    h.lift.push(lift_now);
                }
            }
            if let Some((c, w)) = crit {
                let (k, side) = wheel_of(w);
                outcome = VbiOutcome::CriterionReached {
                    time: t,
                    car: c,
                    wheel: WheelId { wheelset: k, side },
                };
                break 'outer;
            }
        }
        train.take_load(&mut f_train);
        let t_next = nm.t() + dtb;
        if cfg.feedback {
            f.copy_from_slice(&f_train);
        } else {
            f.iter_mut().for_each(|v| *v = 0.0);
        }
        ground_load(t_next, &train, &mut f);
        nm.step(&f);
        sync(&mut train, &nm);
    }
    let (k, side) = wheel_of(best.2);
    Ok(VbiResult {
        outcome,
        max_lift: best.0,
        max_lift_car: best.1,
        max_lift_wheel: WheelId { wheelset: k, side },
        max_lift_time: best.3,
        car_max_lift: car_max,
        rayleigh: ray,
        steps,
        histories: hist,
    })
}
