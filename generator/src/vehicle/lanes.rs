//! Several independent runs of one prepared vehicle advanced in lockstep, one run per lane of a
//! four-wide `f64` vector ([`LANES`]), each lane refilled with the next pending run as soon as
//! its run ends.
//!
//! Every lane does the IEEE operations of [`Prepared::run`] in the same order on its own
//! numbers, so every run's [`SimResult`] has the scalar run's bits (the scalar loop stays the
//! reference; test `lanes_are_the_scalar_runs`). Vectorised across the lanes: Zhai's update, the
//! suspension elements (their piecewise laws by masks), the gravitational stiffness and the
//! accelerations of the bodies and rail oscillators. Per lane, with the scalar code: the deck
//! and rail bases, the eight wheels' contact ([`WheelRail::evaluate_wheels`]), the lifts,
//! criteria, stoppers and histories. A lane without a run is not evaluated by the contact and
//! its numbers are discarded.

use super::elements::{gap_force_x4, Law, PAD};
use super::equilibrium::Prepared;
use super::model::{dof, wheel_index, N_DOF, N_VEHICLE, N_WHEELS};
use super::simulate::{Monitor, Outcome, SimConfig, SimResult};
use super::system::{rail_bases, rail_head, wheelset_state};
use crate::bridge::deck::DeckMotion;
use crate::wheel_rail::{RailState, Side, WheelRail, WheelResult, WheelsetState};
use std::collections::VecDeque;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{mpsc, Condvar, Mutex};
use wide::f64x4;

/// Runs advanced together.
pub const LANES: usize = 4;

/// One run for [`Prepared::run_lanes`]: its deck motion (none: at rest) and settings.
#[derive(Debug, Clone)]
pub struct LaneJob {
    /// Deck motion beneath the track.
    pub deck: Option<DeckMotion>,
    /// Run settings (the prepared speed is used, as in [`Prepared::run`]).
    pub cfg: SimConfig,
}

/// The coordinates of all lanes, one vector per coordinate.
#[derive(Clone)]
struct State {
    x: [f64x4; N_DOF],
    v: [f64x4; N_DOF],
    a: [f64x4; N_DOF],
    a_prev: [f64x4; N_DOF],
    s: Vec<f64x4>,
    sd: Vec<f64x4>,
    sd_prev: Vec<f64x4>,
}

/// What one lane's run keeps besides its coordinates (the locals of [`Prepared::run`]).
struct Lane {
    id: usize,
    deck: Option<DeckMotion>,
    cfg: SimConfig,
    t: f64,
    step: u64,
    results: [WheelResult; N_WHEELS],
    base: [[f64; 4]; N_WHEELS],
    /// The run's bookkeeping and per-step checks (those of the scalar loop).
    mon: Monitor,
}

#[inline(always)]
fn lane_of(v: &[f64x4; N_DOF], l: usize) -> [f64; N_DOF] {
    std::array::from_fn(|i| v[i].to_array()[l])
}

#[inline(always)]
fn set_lane(v: &mut f64x4, l: usize, value: f64) {
    let mut a = v.to_array();
    a[l] = value;
    *v = f64x4::new(a);
}

impl<C: WheelRail> Prepared<'_, C> {
    /// Runs every job that `next` hands out, [`LANES`] at a time, and gives each result to
    /// `done` with the job's id as soon as its run ends. `next(wait)` returns the next job
    /// (`None`: none now; with `wait`, no lane is busy and `None` means none will come).
    /// Each result is the one [`Prepared::run`] gives for the same deck and settings.
    pub fn run_lanes(
        &self,
        mut next: impl FnMut(bool) -> Option<(usize, LaneJob)>,
        mut done: impl FnMut(usize, SimResult),
    ) {
        let m = &self.model;
        let ni = m.n_internal;
        let zero = f64x4::ZERO;
        let mut st = State {
            x: [zero; N_DOF],
            v: [zero; N_DOF],
            a: [zero; N_DOF],
            a_prev: [zero; N_DOF],
            s: vec![zero; ni],
            sd: vec![zero; ni],
            sd_prev: vec![zero; ni],
        };
        let mut lanes: [Option<Lane>; LANES] = std::array::from_fn(|_| None);
        let mut closed = false;
        loop {
            // refill free lanes (waiting only when every lane is free)
            for l in 0..LANES {
                if lanes[l].is_some() || closed {
                    continue;
                }
                let wait = lanes.iter().all(|x| x.is_none());
                match next(wait) {
                    Some((id, job)) => {
                        lanes[l] = Some(self.start_lane(&mut st, l, id, job));
                    }
                    None => {
                        if wait {
                            closed = true;
                        }
                        break;
                    }
                }
            }
            if lanes.iter().all(|x| x.is_none()) {
                if closed {
                    return;
                }
                continue;
            }
            // the checks at the top of the scalar loop, lane by lane
            for l in 0..LANES {
                let finished = match lanes[l].as_mut() {
                    Some(lane) => self.check_lane(&st, l, lane),
                    None => None,
                };
                if let Some(outcome) = finished {
                    if let Some(lane) = lanes[l].take() {
                        done(lane.id, lane.mon.finish(outcome, lane.step, lane.t));
                    }
                }
            }
            let active: [bool; LANES] = std::array::from_fn(|l| lanes[l].is_some());
            if !active.iter().any(|&b| b) {
                continue;
            }
            // Zhai's step for every lane (the scalar `Zhai::step`'s operations)
            // (a free lane takes any lane's step: its numbers are discarded)
            let dt = lanes.iter().flatten().map(|lane| lane.cfg.dt).next();
            let dtv: [f64; LANES] = std::array::from_fn(|l| {
                lanes[l]
                    .as_ref()
                    .map(|lane| lane.cfg.dt)
                    .or(dt)
                    .unwrap_or(0.0)
            });
            let coef = |f: &dyn Fn(f64) -> f64| f64x4::new(dtv.map(f));
            let (psi, phi) = (0.5, 0.5);
            let vdt = f64x4::new(dtv);
            let cx = coef(&|dt| (0.5 + psi) * (dt * dt));
            let cxp = coef(&|dt| psi * (dt * dt));
            let cv = coef(&|dt| (1.0 + phi) * dt);
            let cvp = coef(&|dt| phi * dt);
            for i in 0..N_DOF {
                let (a, a_old) = (st.a[i], st.a_prev[i]);
                st.x[i] += st.v[i] * vdt + cx * a - cxp * a_old;
                st.v[i] += cv * a - cvp * a_old;
                st.a_prev[i] = a;
            }
            for j in 0..ni {
                let (d, dp) = (st.sd[j], st.sd_prev[j]);
                st.s[j] += cv * d - cvp * dp;
                st.sd_prev[j] = d;
            }
            for lane in lanes.iter_mut().flatten() {
                lane.step += 1;
                lane.t += lane.cfg.dt;
            }
            let State { x, v, a, s, sd, .. } = &mut st;
            self.evaluate_lanes(x, v, s, &mut lanes, active, a, sd);
        }
    }

    /// Starts `job` in lane `l`: its initial state and the evaluation at t = 0 (the scalar
    /// `Zhai::init`).
    fn start_lane(&self, st: &mut State, l: usize, id: usize, job: LaneJob) -> Lane {
        let cfg = job.cfg;
        let duration = job.deck.as_ref().map_or(0.0, |d| d.duration()) + cfg.tail;
        let n_steps = (duration / cfg.dt).round().max(0.0) as u64;
        let mut x0 = self.x0;
        for &(i, v) in &cfg.initial_displacement {
            if i < N_DOF {
                x0[i] += v;
            }
        }
        for i in 0..N_DOF {
            set_lane(&mut st.x[i], l, x0[i]);
            set_lane(&mut st.v[i], l, 0.0);
        }
        for j in 0..self.model.n_internal {
            set_lane(&mut st.s[j], l, self.s0[j]);
        }
        let lane = Lane {
            id,
            mon: Monitor::new(self, &cfg, n_steps),
            deck: job.deck,
            cfg,
            t: 0.0,
            step: 0,
            results: [WheelResult::default(); N_WHEELS],
            base: [[0.0; 4]; N_WHEELS],
        };
        // evaluate this lane alone (the others keep their results)
        let mut only: [Option<Lane>; LANES] = std::array::from_fn(|_| None);
        only[l] = Some(lane);
        let mut mask = [false; LANES];
        mask[l] = true;
        let mut a = [f64x4::ZERO; N_DOF];
        let mut sd = st.sd.clone();
        self.evaluate_lanes(&st.x, &st.v, &st.s, &mut only, mask, &mut a, &mut sd);
        for i in 0..N_DOF {
            let v = a[i].to_array()[l];
            set_lane(&mut st.a[i], l, v);
            set_lane(&mut st.a_prev[i], l, v);
        }
        for j in 0..self.model.n_internal {
            let v = sd[j].to_array()[l];
            set_lane(&mut st.sd[j], l, v);
            set_lane(&mut st.sd_prev[j], l, v);
        }
        only[l].take().expect("the lane just placed")
    }

    /// Accelerations and internal-state rates of every lane at its time and state (the scalar
    /// `CarSystem::forces` and `Model::accelerations`); the contact and rail bases only for
    /// the lanes of `mask`, whose contact results and bases are stored in their lanes.
    #[allow(clippy::too_many_arguments)]
    fn evaluate_lanes(
        &self,
        x: &[f64x4; N_DOF],
        v: &[f64x4; N_DOF],
        s: &[f64x4],
        lanes: &mut [Option<Lane>; LANES],
        mask: [bool; LANES],
        a: &mut [f64x4; N_DOF],
        sd: &mut [f64x4],
    ) {
        let m = &self.model;
        let zero = f64x4::ZERO;
        // rail bases, lane by lane
        for (l, slot) in lanes.iter_mut().enumerate() {
            if let (true, Some(lane)) = (mask[l], slot.as_mut()) {
                lane.base = rail_bases(
                    &self.model,
                    &lane.deck.as_ref(),
                    lane.cfg.irregularity.as_deref(),
                    self.speed,
                    lane.t,
                );
            }
        }
        // suspension (the padded loop of `Model::add_element_forces`)
        let mut xv = [[zero; 2]; PAD];
        for i in 0..N_DOF {
            xv[i] = [x[i], v[i]];
        }
        let mut qq = [zero; PAD];
        for i in 0..N_DOF {
            qq[i] = f64x4::splat(m.gravity[i]);
        }
        for el in m.elements() {
            let (mut d, mut dv) = (zero, zero);
            for (j, g) in el.row() {
                let p = xv[j & (PAD - 1)];
                let g = f64x4::splat(g);
                d += g * p[0];
                dv += g * p[1];
            }
            let f = match el.law {
                Law::KelvinVoigt { k, preload, damper } => {
                    f64x4::splat(preload) + f64x4::splat(k) * d + damper.force_x4(dv)
                }
                Law::Maxwell {
                    k_series,
                    damper,
                    state,
                } => {
                    let f = f64x4::splat(k_series) * (d - s[state]);
                    sd[state] = damper.velocity_x4(f);
                    f
                }
                Law::Gap { gap, spring } => gap_force_x4(d, gap, &spring),
            };
            for (j, g) in el.row() {
                let q = &mut qq[j & (PAD - 1)];
                *q -= f * f64x4::splat(g);
            }
        }
        for &(i, j, k) in &m.geometric {
            let (i, j) = (usize::from(i) & (PAD - 1), usize::from(j) & (PAD - 1));
            qq[i] -= f64x4::splat(k) * xv[j][0];
        }
        // contact, lane by lane, added in the scalar order
        let mut add = [[0.0f64; LANES]; N_DOF];
        let mut set_rail = [[0.0f64; LANES]; N_DOF];
        for (l, slot) in lanes.iter_mut().enumerate() {
            let (true, Some(lane)) = (mask[l], slot.as_mut()) else {
                continue;
            };
            let x = lane_of(x, l);
            let v = lane_of(v, l);
            let wss: [WheelsetState; 4] = std::array::from_fn(|k| wheelset_state(&x, &v, k));
            let rails: [RailState; N_WHEELS] =
                std::array::from_fn(|w| rail_head(m, &lane.base[w], &x, &v, w));
            self.contact
                .evaluate_wheels(&wss, &rails, self.speed, &mut lane.results);
            for w in 0..N_WHEELS {
                let r = &lane.results[w];
                let r_i = dof::rail(w);
                set_rail[r_i][l] = r.rail_force[0];
                set_rail[r_i + 1][l] = r.rail_force[1];
            }
            // per coordinate, the left wheel's term then the right's (the scalar sums)
            for k in 0..4 {
                let i = dof::wheelset(k);
                let (rl, rr) = (
                    &lane.results[wheel_index(k, Side::Left)],
                    &lane.results[wheel_index(k, Side::Right)],
                );
                let terms = |r: &WheelResult| [r.force[1], r.force[2], r.moment[0], r.moment[2]];
                let (tl, tr) = (terms(rl), terms(rr));
                for o in 0..4 {
                    let mut q = qq[i + o].to_array()[l];
                    q += tl[o];
                    q += tr[o];
                    add[i + o][l] = q;
                }
            }
        }
        let mut q = [zero; N_DOF];
        q.copy_from_slice(&qq[..N_DOF]);
        for i in 0..N_DOF {
            let is_ws = (dof::wheelset(0)..dof::rail(0)).contains(&i);
            let is_rail = i >= dof::rail(0);
            if is_ws || is_rail {
                let mut arr = q[i].to_array();
                for l in 0..LANES {
                    if mask[l] {
                        arr[l] = if is_ws { add[i][l] } else { set_rail[i][l] };
                    }
                }
                q[i] = f64x4::new(arr);
            }
        }
        // accelerations (`Model::accelerations`)
        for i in 0..N_VEHICLE {
            a[i] = q[i] / f64x4::splat(m.mass[i]);
        }
        let base: [[[f64; LANES]; 4]; N_WHEELS] = std::array::from_fn(|w| {
            std::array::from_fn(|c| {
                std::array::from_fn(|l| match (&lanes[l], mask[l]) {
                    (Some(lane), true) => lane.base[w][c],
                    _ => 0.0,
                })
            })
        });
        for (w, b) in base.iter().enumerate() {
            let r = dof::rail(w);
            if m.track.rigid {
                a[r] = zero;
                a[r + 1] = zero;
            } else {
                let osc = |o: &crate::track::Oscillator, x: f64x4, v: f64x4, xb, vb, f: f64x4| {
                    let (xb, vb) = (f64x4::new(xb), f64x4::new(vb));
                    (f - f64x4::splat(o.c) * (v - vb) - f64x4::splat(o.k) * (x - xb))
                        / f64x4::splat(o.m)
                };
                a[r] = osc(&m.rails.lateral, x[r], v[r], b[0], b[2], q[r]);
                a[r + 1] = osc(&m.rails.vertical, x[r + 1], v[r + 1], b[1], b[3], q[r + 1]);
            }
        }
    }

    /// The checks at the top of the scalar loop for lane `l`; `Some(outcome)` when its run ends.
    fn check_lane(&self, st: &State, l: usize, lane: &mut Lane) -> Option<Outcome> {
        let x = lane_of(&st.x, l);
        let v = lane_of(&st.v, l);
        lane.mon.check(
            self,
            &lane.cfg,
            lane.t,
            lane.step,
            &x,
            &v,
            &lane.base,
            &lane.results,
        )
    }

    /// The runs of `jobs` through [`Prepared::run_lanes`], results in the order of `jobs`.
    pub fn run_many(&self, jobs: Vec<LaneJob>) -> Vec<SimResult> {
        let n = jobs.len();
        let mut it = jobs.into_iter().enumerate();
        let mut out: Vec<Option<SimResult>> = (0..n).map(|_| None).collect();
        self.run_lanes(|_| it.next(), |id, r| out[id] = Some(r));
        out.into_iter().flatten().collect()
    }
}

/// Runs handed in from many threads and served by a few, each serving thread advancing
/// [`LANES`] of them together ([`Prepared::run_lanes`]): a caller of [`LaneServer::run`]
/// blocks until its result, so a sequential search (one pair's IDA) keeps its order while
/// the runs of several searches share the lanes.
#[derive(Default)]
pub struct LaneServer {
    state: Mutex<Queue>,
    ready: Condvar,
    queued: AtomicUsize,
}

type Reply = mpsc::SyncSender<SimResult>;

#[derive(Default)]
struct Queue {
    jobs: VecDeque<(LaneJob, Reply)>,
    closed: bool,
}

impl LaneServer {
    /// A server with no jobs and no serving threads yet.
    pub fn new() -> Self {
        Self::default()
    }

    /// The result of `job`, run on a lane of a serving thread ([`LaneServer::serve`]).
    /// Panics if the server was closed or its serving threads ended before answering.
    pub fn run(&self, job: LaneJob) -> SimResult {
        let (tx, rx) = mpsc::sync_channel(1);
        {
            let mut q = self.state.lock().unwrap_or_else(|e| e.into_inner());
            assert!(!q.closed, "a run handed to a closed lane server");
            q.jobs.push_back((job, tx));
            self.queued.fetch_add(1, Ordering::SeqCst);
        }
        self.ready.notify_one();
        rx.recv()
            .expect("the lane server's serving threads answer every run")
    }

    /// Serves jobs on `prepared` until [`LaneServer::close`] and every job taken is done.
    pub fn serve<C: WheelRail>(&self, prepared: &Prepared<'_, C>) {
        let mut replies: Vec<Option<Reply>> = Vec::new();
        let next = |wait: bool, replies: &mut Vec<Option<Reply>>| {
            if !wait && self.queued.load(Ordering::SeqCst) == 0 {
                return None;
            }
            let mut q = self.state.lock().unwrap_or_else(|e| e.into_inner());
            loop {
                if let Some((job, tx)) = q.jobs.pop_front() {
                    self.queued.fetch_sub(1, Ordering::SeqCst);
                    let id = match replies.iter().position(|r| r.is_none()) {
                        Some(i) => i,
                        None => {
                            replies.push(None);
                            replies.len() - 1
                        }
                    };
                    replies[id] = Some(tx);
                    return Some((id, job));
                }
                if !wait || q.closed {
                    return None;
                }
                q = self.ready.wait(q).unwrap_or_else(|e| e.into_inner());
            }
        };
        let replies = std::cell::RefCell::new(&mut replies);
        prepared.run_lanes(
            |wait| next(wait, &mut replies.borrow_mut()),
            |id, r| {
                if let Some(tx) = replies.borrow_mut()[id].take() {
                    // a caller that has gone away no longer needs the result
                    let _ = tx.send(r);
                }
            },
        );
    }

    /// No more jobs: the serving threads return once their lanes are empty.
    pub fn close(&self) {
        self.state.lock().unwrap_or_else(|e| e.into_inner()).closed = true;
        self.ready.notify_all();
    }
}
