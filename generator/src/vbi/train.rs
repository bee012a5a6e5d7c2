//! A train of identical 31-DOF cars on moving rail oscillators, each wheel's rail based on the
//! deck beneath it, as one [`SecondOrderSystem`] for Zhai's method.
//!
//! Car `c` (0 leading) has its centre at `x_c(t) = x_0 − c L_car + v t`; wheelset `k` at
//! `x_c + wheelset_x[k]`. Coordinates: car `c` owns `x[47 c .. 47 c + 47]` (the layout of
//! [`crate::vehicle::model`]) and its yaw-damper states. Cars are not coupled to each other
//! (no couplers: the paper's train model is a chain of independent cars on the bridge).
//!
//! The deck pose under each wheelset comes from [`FemDeck`] (a [`DeckSource`]): the bridge state predicted over
//! the current bridge step, `P(τ) = P_u + τ P_v + τ²/2 P_a` (Taylor from the last bridge state),
//! plus the rigid ground motion; off the bridge the track moves with the ground. Each evaluation
//! accumulates the rail-foundation reaction on the deck, `F = K_r (q_r − q_d) + C_r (q̇_r − q̇_d)`
//! per rail and direction, reduced to the girder axis by eq. 5 transposed:
//! `(F_y, F_z, M_x) = (F_y, F_z, −H_r F_y ± L_r F_z)` (+ left rail).

use crate::bridge::deck::{DeckPose, DeckSource};
use crate::bridge::fem::FemBridge;
use crate::integrate::SecondOrderSystem;
use crate::track::rail_base;
use crate::vehicle::model::{dof, wheel_index, Model, N_DOF, N_WHEELS};
use crate::vehicle::system::car_forces;
use crate::wheel_rail::{Side, WheelRail, WheelResult};

/// The deck beneath the train during one bridge step: the bridge state at its start and the
/// ground motion.
#[derive(Debug, Clone)]
pub struct FemDeck<'b> {
    /// The bridge model.
    pub bridge: &'b FemBridge,
    /// Time of the bridge state (s).
    pub t0: f64,
    /// Bridge displacements, velocities, accelerations relative to the ground at `t0`.
    pub u: Vec<f64>,
    /// Velocities.
    pub v: Vec<f64>,
    /// Accelerations.
    pub a: Vec<f64>,
    /// Ground lateral acceleration samples (m/s²) at step `dt_g`.
    pub ag: &'b [f64],
    /// Ground lateral velocity (m/s), trapezoid of `ag`.
    pub vg: Vec<f64>,
    /// Ground lateral displacement (m), trapezoid of `vg`.
    pub yg: Vec<f64>,
    /// Sample step of the ground motion (s).
    pub dt_g: f64,
}

impl<'b> FemDeck<'b> {
    /// A source for `bridge` driven by ground acceleration `ag` (m/s², step `dt_g`), bridge at rest.
    pub fn new(bridge: &'b FemBridge, ag: &'b [f64], dt_g: f64) -> Self {
        let n = bridge.n_dofs();
        let vg = crate::spectra::integrate(ag, dt_g);
        let yg = crate::spectra::integrate(&vg, dt_g);
        Self {
            bridge,
            t0: 0.0,
            u: vec![0.0; n],
            v: vec![0.0; n],
            a: vec![0.0; n],
            ag,
            vg,
            yg,
            dt_g,
        }
    }

    /// Ground `(a_g, v_g, y_g)` at `t` by linear interpolation (zero acceleration and velocity,
    /// displacement held, after the end).
    pub fn ground(&self, t: f64) -> (f64, f64, f64) {
        let n = self.ag.len();
        if n == 0 || t <= 0.0 {
            return (0.0, 0.0, 0.0);
        }
        let x = t / self.dt_g;
        let i = x.floor() as usize;
        if i + 1 >= n {
            return (0.0, 0.0, self.yg[n - 1]);
        }
        let w = x - i as f64;
        let l = |s: &[f64]| s[i] + w * (s[i + 1] - s[i]);
        (l(self.ag), l(&self.vg), l(&self.yg))
    }
}

impl DeckSource for FemDeck<'_> {
    /// Absolute deck pose at `x` (m from the bridge start) and time `t` (s): the bridge's
    /// predicted pose plus the ground's; the ground's alone off the bridge.
    fn pose(&self, x: f64, t: f64) -> DeckPose {
        let (_, vg, yg) = self.ground(t);
        let tau = t - self.t0;
        let mut p = match (
            self.bridge.deck_pose(x, &self.u, &self.v),
            self.bridge.deck_pose(x, &self.v, &self.a),
        ) {
            (Some(pu), Some(pa)) => DeckPose {
                y: pu.y + tau * pu.vy + 0.5 * tau * tau * pa.vy,
                z: pu.z + tau * pu.vz + 0.5 * tau * tau * pa.vz,
                theta: pu.theta + tau * pu.vtheta + 0.5 * tau * tau * pa.vtheta,
                vy: pu.vy + tau * pa.vy,
                vz: pu.vz + tau * pa.vz,
                vtheta: pu.vtheta + tau * pa.vtheta,
            },
            _ => DeckPose::default(),
        };
        p.y += yg;
        p.vy += vg;
        p
    }
}

/// The train as a [`SecondOrderSystem`].
pub struct Train<'a, C: WheelRail> {
    /// Assembled car model (all cars identical).
    pub model: &'a Model,
    /// Contact model.
    pub contact: &'a C,
    /// Number of cars.
    pub cars: usize,
    /// Car length (centre-to-centre distance of consecutive cars, m).
    pub car_length: f64,
    /// Position of the leading car's centre at t = 0 (m from the bridge start).
    pub x0: f64,
    /// Speed (m/s).
    pub speed: f64,
    /// Deck beneath the train.
    pub deck: FemDeck<'a>,
    /// Contact results of the last evaluation, `[car][wheel]`.
    pub results: Vec<[WheelResult; N_WHEELS]>,
    /// Deck pose under each wheelset at the last evaluation, `[car][wheelset]`.
    pub poses: Vec<[DeckPose; 4]>,
    /// Sum over evaluations of the rail-deck nodal loads (N), see [`Train::take_load`].
    load_sum: Vec<f64>,
    load_count: usize,
}

impl<'a, C: WheelRail> Train<'a, C> {
    /// A train of `cars` cars of `model`.
    pub fn new(
        model: &'a Model,
        contact: &'a C,
        cars: usize,
        car_length: f64,
        x0: f64,
        speed: f64,
        deck: FemDeck<'a>,
    ) -> Self {
        let n = deck.bridge.n_dofs();
        Self {
            model,
            contact,
            cars,
            car_length,
            x0,
            speed,
            deck,
            results: vec![[WheelResult::default(); N_WHEELS]; cars],
            poses: vec![[DeckPose::default(); 4]; cars],
            load_sum: vec![0.0; n],
            load_count: 0,
        }
    }

    /// Position of wheelset `k` of car `c` at `t` (m from the bridge start).
    pub fn wheelset_position(&self, c: usize, k: usize, t: f64) -> f64 {
        self.x0 - c as f64 * self.car_length + self.speed * t + self.model.wheelset_x[k]
    }

    /// Mean rail-deck nodal load over the evaluations since the last call (N), and resets it.
    pub fn take_load(&mut self, out: &mut [f64]) {
        let c = self.load_count.max(1) as f64;
        for (o, s) in out.iter_mut().zip(self.load_sum.iter_mut()) {
            *o = *s / c;
            *s = 0.0;
        }
        self.load_count = 0;
    }

    /// Adds the rail-deck nodal loads of car `c` (state `x`, `v`) and the wheel bases to `f`.
    fn deck_reaction(&self, c: usize, x: &[f64], v: &[f64], t: f64, f: &mut [f64]) {
        let m = self.model;
        let tr = &m.track;
        for k in 0..4 {
            let pos = self.wheelset_position(c, k, t);
            let pose = &self.poses[c][k];
            let (mut fy, mut fz, mut mx) = (0.0, 0.0, 0.0);
            for side in [Side::Left, Side::Right] {
                let w = wheel_index(k, side);
                let (ry, rz) = if tr.rigid {
                    let r = &self.results[c][w];
                    (r.rail_force[0], r.rail_force[1])
                } else {
                    let b = rail_base(tr, pose, side);
                    let r = dof::rail(w);
                    (
                        m.rails.lateral.k * (x[r] - b[0]) + m.rails.lateral.c * (v[r] - b[2]),
                        m.rails.vertical.k * (x[r + 1] - b[1])
                            + m.rails.vertical.c * (v[r + 1] - b[3]),
                    )
                };
                fy += ry;
                fz += rz;
                mx += -tr.h_r * ry + side.sign() * tr.l_r * rz;
            }
            self.deck.bridge.add_deck_load(pos, fy, fz, mx, f);
        }
    }

    /// Static rail-deck nodal loads of the train at rest at `x_cars` (the equilibrium `x`, one
    /// per car), positions at `t`.
    pub fn static_load(&mut self, x: &[f64], t: f64) -> Vec<f64> {
        let mut f = vec![0.0; self.deck.bridge.n_dofs()];
        let zero = vec![0.0; N_DOF];
        for c in 0..self.cars {
            self.poses[c] = [DeckPose::default(); 4];
            self.deck_reaction(c, &x[c * N_DOF..(c + 1) * N_DOF], &zero, t, &mut f);
        }
        f
    }
}

impl<C: WheelRail> SecondOrderSystem for Train<'_, C> {
    fn dofs(&self) -> usize {
        self.cars * N_DOF
    }

    fn internal_states(&self) -> usize {
        self.cars * self.model.n_internal
    }

    fn evaluate(
        &mut self,
        t: f64,
        x: &[f64],
        v: &[f64],
        s: &[f64],
        a: &mut [f64],
        sdot: &mut [f64],
    ) {
        let m = self.model;
        let ni = m.n_internal;
        let mut load = std::mem::take(&mut self.load_sum);
        for c in 0..self.cars {
            let xs = &x[c * N_DOF..(c + 1) * N_DOF];
            let vs = &v[c * N_DOF..(c + 1) * N_DOF];
            let ss = &s[c * ni..(c + 1) * ni];
            let sd = &mut sdot[c * ni..(c + 1) * ni];
            let mut base = [[0.0; 4]; N_WHEELS];
            for k in 0..4 {
                let pose = self.deck.pose(self.wheelset_position(c, k, t), t);
                self.poses[c][k] = pose;
                for side in [Side::Left, Side::Right] {
                    base[wheel_index(k, side)] = rail_base(&m.track, &pose, side);
                }
            }
            let mut q = [0.0; N_DOF];
            car_forces(
                m,
                self.contact,
                self.speed,
                &base,
                xs,
                vs,
                ss,
                &mut q,
                sd,
                &mut self.results[c],
            );
            let ac = &mut a[c * N_DOF..(c + 1) * N_DOF];
            m.accelerations(xs, vs, &q, &base, ac);
            self.deck_reaction(c, xs, vs, t, &mut load);
        }
        self.load_sum = load;
        self.load_count += 1;
    }
}
