//! The simulation driver: one run of the vehicle over a deck motion, wheel lift, derailment
//! outcome and optional decimated time histories.
//!
//! Wheel lift of wheel `w` (docs/METHOD.md section 5.6):
//! `lift_w(t) = z_w + side a phi_w - z_r - (same at rest)`, the rise of its nominal rolling circle
//! (`a` = the contact's `half_contact_spacing()`) over the rail head beneath it, roll included.
//! Derailment: `max_{w,t} lift >= 28 mm`.
//!
//! Mechanism rule (documented choice): at the instant of the maximum lift, if the wheel is in
//! flange contact (`WheelResult::flange_contact`) or, when it is off the rail, its last contact
//! was on the flange, the lift is a **flange climb**; otherwise (it left the rail from its
//! tread) it is a **rocking lift**.
//!
//! A run ends `Diverged` when any coordinate becomes non-finite or a body's displacement
//! relative to the deck exceeds 1 m (rotations 1 rad); it never panics.
//!
//! Every step also feeds the standards' criteria ([`crate::vehicle::criteria::Evaluator`]: `Y/Q`,
//! `dQ/Q0`, `sum Y`, overturning coefficient, with their windows), whose first exceedances and
//! maxima the result carries. With `stop_at_lift` set, the run stops once every criterion of
//! `stop_on` has been exceeded (by default the lift alone, at 28 mm): a criterion not exceeded
//! by then counts as not exceeded in that run, though it might have been later.

use super::equilibrium::Prepared;
use super::model::{dof, wheel_of, N_DOF, N_WHEELS};
use super::system::{wheel_height, CarSystem};
use crate::bridge::deck::DeckMotion;
use crate::integrate::Zhai;
use crate::vehicle::criteria::{
    Criterion, CriterionRecord, CriterionSet, Evaluator, Location, Signals,
};
use crate::wheel_rail::{Side, WheelRail, WheelResult};
use std::io::Write;

/// Run options.
#[derive(Debug, Clone, PartialEq)]
pub struct SimConfig {
    /// Forward speed (m/s), used by [`super::simulate()`] to prepare the equilibrium.
    pub speed: f64,
    /// Time step (s).
    pub dt: f64,
    /// Free-vibration tail after the deck motion ends (s).
    pub tail: f64,
    /// The wheel-lift criterion (m); when set, the run stops as soon as every criterion of
    /// `stop_on` is exceeded (none: never stop early; the lift criterion is then 28 mm).
    pub stop_at_lift: Option<f64>,
    /// The criteria that must all be exceeded before the run stops (default: the lift alone).
    pub stop_on: CriterionSet,
    /// Evaluate the standards' criteria (default true; always when `stop_on` names more than
    /// the lift). Off, the result's criteria records are empty (maxima `-inf`, nothing
    /// exceeded) and the loop costs what it did without them.
    pub evaluate_criteria: bool,
    /// Record every n-th step into the histories (none: no histories).
    pub record_every: Option<usize>,
    /// Displacements `(coordinate, value)` added to the equilibrium at t = 0 (m, rad).
    pub initial_displacement: Vec<(usize, f64)>,
    /// Track irregularity under the wheels (none: perfect track).
    pub irregularity: Option<std::sync::Arc<crate::track::irregularity::TrackIrregularity>>,
}

impl Default for SimConfig {
    /// 300 km/h, dt = 1e-4 s, 2 s tail, stop at 28 mm, no histories.
    fn default() -> Self {
        Self {
            speed: 300.0 / 3.6,
            dt: 1e-4,
            tail: 2.0,
            stop_at_lift: Some(super::criteria::DERAIL_LIFT),
            stop_on: CriterionSet::LIFT,
            evaluate_criteria: true,
            record_every: None,
            initial_displacement: Vec::new(),
            irregularity: None,
        }
    }
}

/// A wheel: wheelset index 0..3 from the front and side.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct WheelId {
    /// Wheelset index (0 leading).
    pub wheelset: usize,
    /// Side.
    pub side: Side,
}

/// Why a run diverged.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum DivergenceCause {
    /// A coordinate or velocity became NaN or infinite.
    NonFinite,
    /// Coordinate `dof` reached `value` relative to the deck (m or rad).
    Displacement {
        /// Coordinate index.
        dof: usize,
        /// Its value.
        value: f64,
    },
}

/// How a run ended.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum Outcome {
    /// The whole motion and tail were simulated.
    Completed,
    /// The lift criterion was reached at `time` (s) by `wheel`.
    CriterionReached {
        /// Time (s).
        time: f64,
        /// Wheel.
        wheel: WheelId,
    },
    /// The run became non-finite or unbounded at `time` (s).
    Diverged {
        /// Time (s).
        time: f64,
        /// Cause.
        cause: DivergenceCause,
    },
}

/// Mechanism of the maximum wheel lift.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum Mechanism {
    /// No wheel rose above its static position.
    None,
    /// The wheel left the rail from its tread (car-body rocking).
    RockingLift,
    /// The wheel rose on its flange.
    FlangeClimb,
}

/// Decimated time histories (one entry per recorded step).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Histories {
    /// Time (s).
    pub t: Vec<f64>,
    /// Wheel lift of the 8 wheels (m), index `2 k + side`.
    pub lift: Vec<[f64; N_WHEELS]>,
    /// Contact force on the leading wheelset's wheels, `[Y_left, Q_left, Y_right, Q_right]`:
    /// lateral (+ left) and vertical (+ up) force on the wheel (N).
    pub leading_forces: Vec<[f64; 4]>,
    /// Car-body lateral displacement (m, absolute).
    pub car_y: Vec<f64>,
    /// Car-body roll (rad).
    pub car_roll: Vec<f64>,
    /// Deck lateral displacement (m, absolute).
    pub deck_y: Vec<f64>,
    /// Stopper force of the two bogies (N).
    pub stopper: Vec<[f64; 2]>,
    /// Lateral displacement of the four wheelsets (m, absolute).
    pub wheelset_y: Vec<[f64; 4]>,
    /// Stopper deflection, car body minus frame at the stopper point (m).
    pub stopper_deflection: Vec<[f64; 2]>,
    /// The criteria's raw signals.
    pub criteria_raw: Vec<Signals>,
    /// The criteria's windowed signals.
    pub criteria_windowed: Vec<Signals>,
}

impl Histories {
    pub(crate) fn with_capacity(n: usize) -> Self {
        Self {
            t: Vec::with_capacity(n),
            lift: Vec::with_capacity(n),
            leading_forces: Vec::with_capacity(n),
            car_y: Vec::with_capacity(n),
            car_roll: Vec::with_capacity(n),
            deck_y: Vec::with_capacity(n),
            stopper: Vec::with_capacity(n),
            wheelset_y: Vec::with_capacity(n),
            stopper_deflection: Vec::with_capacity(n),
            criteria_raw: Vec::with_capacity(n),
            criteria_windowed: Vec::with_capacity(n),
        }
    }

    /// Writes the histories as CSV with a header line (SI units).
    pub fn write_csv<W: Write>(&self, mut w: W) -> std::io::Result<()> {
        write!(w, "t_s")?;
        for k in 0..4 {
            for s in ["L", "R"] {
                write!(w, ",lift_w{k}{s}_m")?;
            }
        }
        write!(
            w,
            ",Y_w0L_N,Q_w0L_N,Y_w0R_N,Q_w0R_N,car_y_m,car_roll_rad,deck_y_m,stopper0_N,stopper1_N,ws0_y_m,ws1_y_m,ws2_y_m,ws3_y_m"
        )?;
        for kind in ["raw", "win"] {
            for k in 0..4 {
                for s in ["L", "R"] {
                    write!(w, ",YQ_w{k}{s}_{kind}")?;
                }
            }
            for k in 0..4 {
                for s in ["L", "R"] {
                    write!(w, ",dQQ0_w{k}{s}_{kind}")?;
                }
            }
            for k in 0..4 {
                write!(w, ",sumY_ws{k}_{kind}_N")?;
            }
            for j in 0..2 {
                write!(w, ",overturning_b{j}_{kind}")?;
            }
        }
        writeln!(w)?;
        for i in 0..self.t.len() {
            write!(w, "{:.5}", self.t[i])?;
            for l in &self.lift[i] {
                write!(w, ",{l:.6e}")?;
            }
            for f in &self.leading_forces[i] {
                write!(w, ",{f:.6e}")?;
            }
            write!(
                w,
                ",{:.6e},{:.6e},{:.6e},{:.6e},{:.6e}",
                self.car_y[i],
                self.car_roll[i],
                self.deck_y[i],
                self.stopper[i][0],
                self.stopper[i][1]
            )?;
            for y in &self.wheelset_y[i] {
                write!(w, ",{y:.6e}")?;
            }
            for sig in [&self.criteria_raw[i], &self.criteria_windowed[i]] {
                let all = sig
                    .yq
                    .iter()
                    .chain(&sig.unloading)
                    .chain(&sig.track_shift)
                    .chain(&sig.overturning);
                for v in all {
                    write!(w, ",{v:.6e}")?;
                }
            }
            writeln!(w)?;
        }
        Ok(())
    }
}

/// Result of one run.
#[derive(Debug, Clone, PartialEq)]
pub struct SimResult {
    /// How the run ended.
    pub outcome: Outcome,
    /// Maximum wheel lift over wheels and time (m).
    pub max_lift: f64,
    /// Wheel of the maximum lift.
    pub max_lift_wheel: WheelId,
    /// Time of the maximum lift (s).
    pub max_lift_time: f64,
    /// Mechanism of the maximum lift.
    pub mechanism: Mechanism,
    /// Largest stopper force magnitude (N).
    pub max_stopper_force: f64,
    /// Largest car-body lateral displacement relative to the deck (m).
    pub max_car_y_rel: f64,
    /// Steps taken.
    pub steps: u64,
    /// Simulated time (s).
    pub time: f64,
    /// Time histories when `record_every` was set.
    pub histories: Option<Histories>,
    /// The criteria, in [`Criterion::ALL`] order.
    pub criteria: [CriterionRecord; 6],
}

impl SimResult {
    /// The record of criterion `c`.
    pub fn criterion(&self, c: Criterion) -> &CriterionRecord {
        &self.criteria[c.index()]
    }

    /// The criteria exceeded before the run ended.
    pub fn exceeded(&self) -> CriterionSet {
        let mut s = CriterionSet(0);
        for c in Criterion::ALL {
            if self.criteria[c.index()].first_exceedance.is_some() {
                s.insert(c);
            }
        }
        s
    }
}

impl<C: WheelRail> Prepared<'_, C> {
    /// One run over `deck` (none: at rest) for `deck.duration() + cfg.tail` seconds.
    /// `cfg.speed` is ignored here: the prepared speed is used.
    pub fn run(&self, deck: Option<&DeckMotion>, cfg: &SimConfig) -> SimResult {
        let duration = deck.map_or(0.0, |d| d.duration()) + cfg.tail;
        let n_steps = (duration / cfg.dt).round().max(0.0) as u64;
        let mut sys = CarSystem::new(&self.model, self.contact, deck, self.speed)
            .with_irregularity(cfg.irregularity.as_deref());
        let mut x0 = self.x0;
        for &(i, v) in &cfg.initial_displacement {
            if i < N_DOF {
                x0[i] += v;
            }
        }
        let mut zhai = Zhai::new(cfg.dt);
        zhai.init(&mut sys, 0.0, &x0, &[0.0; N_DOF], &self.s0);
        let mut mon = Monitor::new(self, cfg, n_steps);
        let mut step: u64 = 0;
        let outcome = loop {
            let t = zhai.t();
            if let Some(o) = mon.check(
                self,
                cfg,
                t,
                step,
                zhai.x(),
                zhai.v(),
                &sys.base,
                &sys.results,
            ) {
                break o;
            }
            zhai.step(&mut sys);
            step += 1;
        };
        mon.finish(outcome, step, zhai.t())
    }
}

/// What a run keeps and checks at the top of every step, shared by the scalar loop
/// ([`Prepared::run`]) and the lanes ([`Prepared::run_lanes`]): divergence, the lifts and
/// their mechanism, the criteria and the stop, the stoppers, the histories.
pub(crate) struct Monitor {
    n_steps: u64,
    hist: Option<Histories>,
    /// Largest lift so far: (lift, wheel, time, mechanism).
    best: (f64, usize, f64, Mechanism),
    last_flange: [bool; N_WHEELS],
    max_stop: f64,
    max_rel: f64,
    eval: Evaluator,
    evaluate: bool,
}

impl Monitor {
    /// The monitor of a run of `p` with `cfg` over `n_steps` steps.
    pub(crate) fn new<C: WheelRail>(p: &Prepared<'_, C>, cfg: &SimConfig, n_steps: u64) -> Self {
        let lift_limit = cfg
            .stop_at_lift
            .unwrap_or(crate::vehicle::criteria::DERAIL_LIFT);
        Self {
            n_steps,
            hist: cfg
                .record_every
                .map(|e| Histories::with_capacity((n_steps / e.max(1) as u64 + 2) as usize)),
            best: (0.0, 0, 0.0, Mechanism::None),
            last_flange: [false; N_WHEELS],
            max_stop: 0.0,
            max_rel: 0.0,
            eval: Evaluator::new(&p.wheel_loads, p.speed, cfg.dt, lift_limit),
            evaluate: cfg.evaluate_criteria || cfg.stop_on != CriterionSet::LIFT,
        }
    }

    /// The checks at the top of step `step` (time `t`, state `x`, `v`, rail bases `base`,
    /// contact results `results` of the evaluation at that state); `Some(outcome)` when the run
    /// ends there.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn check<C: WheelRail>(
        &mut self,
        p: &Prepared<'_, C>,
        cfg: &SimConfig,
        t: f64,
        step: u64,
        x: &[f64],
        v: &[f64],
        base: &[[f64; 4]; N_WHEELS],
        results: &[WheelResult; N_WHEELS],
    ) -> Option<Outcome> {
        // Divergence.
        let mut sum = 0.0;
        for (xi, vi) in x.iter().zip(v) {
            sum += xi + vi;
        }
        if !sum.is_finite() {
            return Some(Outcome::Diverged {
                time: t,
                cause: DivergenceCause::NonFinite,
            });
        }
        let yd = base[0][0];
        if let Some((i, v)) = diverged(x, yd) {
            return Some(Outcome::Diverged {
                time: t,
                cause: DivergenceCause::Displacement { dof: i, value: v },
            });
        }
        // Lifts and mechanism.
        let mut lifts = [0.0; N_WHEELS];
        let mut crit = None;
        for w in 0..N_WHEELS {
            let l = wheel_height(&p.model, base, x, w) - p.static_heights[w];
            lifts[w] = l;
            let r = &results[w];
            let in_contact = r.n_patches > 0;
            if in_contact {
                self.last_flange[w] = r.flange_contact;
            }
            if l > self.best.0 {
                let flange = if in_contact {
                    r.flange_contact
                } else {
                    self.last_flange[w]
                };
                let mech = if flange {
                    Mechanism::FlangeClimb
                } else {
                    Mechanism::RockingLift
                };
                self.best = (l, w, t, mech);
            }
            if let Some(lim) = cfg.stop_at_lift {
                if l >= lim && crit.is_none() {
                    crit = Some(w);
                }
            }
        }
        if self.evaluate {
            self.eval.update(t, results, &lifts);
        }
        if cfg.stop_on != CriterionSet::LIFT {
            // the stop waits until every criterion of `stop_on` has been exceeded; the
            // wheel reported is that of the lift, if exceeded, else wheel 0
            crit = (cfg.stop_at_lift.is_some() && self.eval.all_exceeded(cfg.stop_on)).then(|| {
                match self.eval.records[Criterion::Lift.index()].first_exceedance {
                    Some((_, Location::Wheel(w))) => w,
                    _ => 0,
                }
            });
        }
        let rel = (x[dof::CAR_Y] - yd).abs();
        self.max_rel = self.max_rel.max(rel);
        let mut stop = [0.0; 2];
        let mut defl = [0.0; 2];
        for (j, s) in p.model.stoppers.iter().enumerate() {
            if let Some(i) = *s {
                let el = &p.model.elements()[i];
                defl[j] = el.elongation(x, x).0;
                stop[j] = el.static_tension(defl[j]);
                self.max_stop = self.max_stop.max(stop[j].abs());
            }
        }
        if let (Some(h), Some(e)) = (self.hist.as_mut(), cfg.record_every) {
            if step.is_multiple_of(e.max(1) as u64) {
                let r0 = &results[0];
                let r1 = &results[1];
                h.t.push(t);
                h.lift.push(lifts);
                h.leading_forces
                    .push([r0.force[1], r0.force[2], r1.force[1], r1.force[2]]);
                h.car_y.push(x[dof::CAR_Y]);
                h.car_roll.push(x[dof::CAR_PHI]);
                h.deck_y.push(yd);
                h.stopper.push(stop);
                h.wheelset_y.push([0, 1, 2, 3].map(|k| x[dof::wheelset(k)]));
                h.stopper_deflection.push(defl);
                h.criteria_raw.push(self.eval.raw);
                h.criteria_windowed.push(self.eval.windowed);
            }
        }
        if let Some(w) = crit {
            let (k, side) = wheel_of(w);
            return Some(Outcome::CriterionReached {
                time: t,
                wheel: WheelId { wheelset: k, side },
            });
        }
        if step >= self.n_steps {
            return Some(Outcome::Completed);
        }
        None
    }

    /// The result of the run that ended with `outcome` after `steps` steps at `time`.
    pub(crate) fn finish(self, outcome: Outcome, steps: u64, time: f64) -> SimResult {
        let (k, side) = wheel_of(self.best.1);
        SimResult {
            outcome,
            max_lift: self.best.0,
            max_lift_wheel: WheelId { wheelset: k, side },
            max_lift_time: self.best.2,
            mechanism: self.best.3,
            max_stopper_force: self.max_stop,
            max_car_y_rel: self.max_rel,
            steps,
            time,
            histories: self.hist,
            criteria: self.eval.records,
        }
    }
}

/// First body coordinate beyond 1 m (lateral relative to the deck `yd`) or 1 rad.
#[inline]
pub(crate) fn diverged(x: &[f64], yd: f64) -> Option<(usize, f64)> {
    let check = |i: usize, v: f64| if v.abs() > 1.0 { Some((i, v)) } else { None };
    for b in 0..3 {
        let i = if b == 0 { 0 } else { dof::bogie(b - 1) };
        for (o, rel) in [(0, yd), (1, 0.0), (2, 0.0), (3, 0.0), (4, 0.0)] {
            if let Some(r) = check(i + o, x[i + o] - rel) {
                return Some(r);
            }
        }
    }
    for k in 0..4 {
        let i = dof::wheelset(k);
        for (o, rel) in [(0, yd), (1, 0.0), (2, 0.0), (3, 0.0)] {
            if let Some(r) = check(i + o, x[i + o] - rel) {
                return Some(r);
            }
        }
    }
    None
}
