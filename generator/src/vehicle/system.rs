//! The coupled vehicle-track equations of motion evaluated for Zhai's method.
//!
//! `M q'' = Q_gravity - sum_e F_e G_e + Q_contact(q, q', t)` for the 31 vehicle coordinates and
//! `M_r q_r'' = F_rw - C_r (q_r' - Y_d') - K_r (q_r - Y_d)` for each rail coordinate (rail head
//! moving with its wheel, based on the deck beneath it, [`crate::track`]). Each wheelset sees the
//! deck pose under it from a [`DeckSource`] (the decoupled deck: the same pose under every
//! wheel), mapped to each rail by eq. 5 (a rolling deck moves the rails H_r above it laterally
//! and L_r beside it vertically). The forces are assembled by [`car_forces`]: the suspension
//! element by element, the eight wheels' contacts together ([`WheelRail::evaluate_wheels`],
//! which lets a model overlap their independent computations), their forces then summed wheel by
//! wheel in a fixed order; nothing is allocated.

use super::model::{dof, wheel_index, Model, N_DOF, N_WHEELS};
use crate::bridge::deck::{AtRest, DeckSource};
use crate::integrate::SecondOrderSystem;
use crate::track::irregularity::TrackIrregularity;
use crate::track::rail_base;
use crate::wheel_rail::{RailState, Side, WheelRail, WheelResult, WheelsetState};

/// Rail head state under wheel `w` of a car of `model` in state `x`, `v` (one car's
/// coordinates), its rail base being `base` (`[y, z, vy, vz]`): the base itself on a rigid
/// track, else the wheel's rail oscillator.
#[inline]
pub fn rail_head(model: &Model, base: &[f64; 4], x: &[f64], v: &[f64], w: usize) -> RailState {
    if model.track.rigid {
        RailState {
            y: base[0],
            z: base[1],
            vy: base[2],
            vz: base[3],
        }
    } else {
        let r = dof::rail(w);
        RailState {
            y: x[r],
            z: x[r + 1],
            vy: v[r],
            vz: v[r + 1],
        }
    }
}

/// The vehicle on its track, driven by the deck beneath it, as a [`SecondOrderSystem`].
pub struct CarSystem<'a, C: WheelRail, D: DeckSource = AtRest> {
    /// Assembled model.
    pub model: &'a Model,
    /// Contact model.
    pub contact: &'a C,
    /// Deck beneath the track.
    pub deck: D,
    /// Track irregularity added to the rail base under each wheel at its position along the
    /// track (none: perfect track).
    pub irregularity: Option<&'a TrackIrregularity>,
    /// Forward speed (m/s).
    pub speed: f64,
    /// Contact results of the last evaluation, wheel index `2 k + side`.
    pub results: [WheelResult; N_WHEELS],
    /// Rail base `[y, z, vy, vz]` under each wheel at the last evaluation.
    pub base: [[f64; 4]; N_WHEELS],
    /// Power of the contact forces on wheelsets and rails at the last evaluation (W).
    pub contact_power: f64,
    /// Generalised contact forces on wheelset and rail coordinates at the last evaluation (N,
    /// N m), for work accounting `W = sum (Q_n + Q_n+1)/2 . (x_n+1 - x_n)`.
    pub contact_forces: [f64; N_DOF],
}

impl<'a, C: WheelRail> CarSystem<'a, C, AtRest> {
    /// The system of `model` with `contact` at `speed` on a deck at rest.
    pub fn at_rest(model: &'a Model, contact: &'a C, speed: f64) -> Self {
        Self::new(model, contact, AtRest, speed)
    }
}

impl<'a, C: WheelRail, D: DeckSource> CarSystem<'a, C, D> {
    /// The system of `model` with `contact` at `speed` on `deck`.
    pub fn new(model: &'a Model, contact: &'a C, deck: D, speed: f64) -> Self {
        Self {
            model,
            contact,
            deck,
            irregularity: None,
            speed,
            results: [WheelResult::default(); N_WHEELS],
            base: [[0.0; 4]; N_WHEELS],
            contact_power: 0.0,
            contact_forces: [0.0; N_DOF],
        }
    }

    /// The same system running over a track with irregularity `irr`.
    pub fn with_irregularity(mut self, irr: Option<&'a TrackIrregularity>) -> Self {
        self.irregularity = irr;
        self
    }

    /// Distance along the track of wheelset `k` at time `t` (m): the car starts with its rear
    /// wheelset at x = 0 and runs at `speed`.
    #[inline]
    pub fn wheelset_position(&self, t: f64, k: usize) -> f64 {
        let x = &self.model.wheelset_x;
        let rear = x.iter().copied().fold(f64::INFINITY, f64::min);
        self.speed * t + x[k] - rear
    }

    /// Rail head state under wheel `w` (the base itself on a rigid track).
    #[inline]
    pub fn rail_state(&self, x: &[f64], v: &[f64], w: usize) -> RailState {
        rail_head(self.model, &self.base[w], x, v, w)
    }

    /// Height of wheel `w` relative to the rail head beneath it ([`wheel_height`]) at the state
    /// of the last evaluation.
    #[inline]
    pub fn wheel_height(&self, x: &[f64], w: usize) -> f64 {
        wheel_height(self.model, &self.base, x, w)
    }

    /// Generalised forces (N, N m) at `t`, `x`, `v`, `s` into `q`, internal rates into `sdot`.
    pub fn forces(
        &mut self,
        t: f64,
        x: &[f64],
        v: &[f64],
        s: &[f64],
        q: &mut [f64; N_DOF],
        sdot: &mut [f64],
    ) {
        let m = self.model;
        self.base = rail_bases(m, &self.deck, self.irregularity, self.speed, t);
        let (wss, rails) = car_forces(
            m,
            self.contact,
            self.speed,
            &self.base,
            x,
            v,
            s,
            q,
            sdot,
            &mut self.results,
        );
        // the contacts' share of `q` and their power, for work accounting
        let mut power = 0.0;
        let cf = &mut self.contact_forces;
        for (k, ws) in wss.iter().enumerate() {
            let i = dof::wheelset(k);
            cf[i..i + 4].copy_from_slice(&[0.0; 4]);
            for side in [Side::Left, Side::Right] {
                let w = wheel_index(k, side);
                let rail = &rails[w];
                let r = &self.results[w];
                cf[i] += r.force[1];
                cf[i + 1] += r.force[2];
                cf[i + 2] += r.moment[0];
                cf[i + 3] += r.moment[2];
                let r_i = dof::rail(w);
                cf[r_i] = r.rail_force[0];
                cf[r_i + 1] = r.rail_force[1];
                power += r.force[1] * ws.vy
                    + r.force[2] * ws.vz
                    + r.moment[0] * ws.vphi
                    + r.moment[2] * ws.vpsi
                    + r.rail_force[0] * rail.vy
                    + r.rail_force[1] * rail.vz;
            }
        }
        self.contact_power = power;
    }
}

/// The rail base `[y, z, vy, vz]` under each wheel of a car of `model` running at `speed` at
/// time `t` (its rear wheelset at x = 0 at t = 0): the deck pose under each wheelset mapped to
/// its rails (eq. 5), plus the track irregularity at the wheelset's position, its rate by a
/// central difference over one sample spacing, times the speed.
pub fn rail_bases<D: DeckSource>(
    model: &Model,
    deck: &D,
    irregularity: Option<&TrackIrregularity>,
    speed: f64,
    t: f64,
) -> [[f64; 4]; N_WHEELS] {
    let rear = model
        .wheelset_x
        .iter()
        .copied()
        .fold(f64::INFINITY, f64::min);
    let position = |k: usize| speed * t + model.wheelset_x[k] - rear;
    let mut base = [[0.0; 4]; N_WHEELS];
    if deck.uniform() {
        let pose = deck.pose(0.0, t);
        for (w, b) in base.iter_mut().enumerate() {
            *b = rail_base(&model.track, &pose, Side::of_wheel(w));
        }
    } else {
        for k in 0..4 {
            let pose = deck.pose(position(k), t);
            for side in [Side::Left, Side::Right] {
                base[wheel_index(k, side)] = rail_base(&model.track, &pose, side);
            }
        }
    }
    if let Some(irr) = irregularity {
        for k in 0..4 {
            let xk = position(k);
            let a = irr.at(xk);
            let lo = irr.at(xk - 0.5 * irr.dx);
            let hi = irr.at(xk + 0.5 * irr.dx);
            for (side_i, w) in [
                (0usize, wheel_index(k, Side::Left)),
                (1, wheel_index(k, Side::Right)),
            ] {
                let (iy, iz) = (2 * side_i, 2 * side_i + 1);
                base[w][0] += a[iy];
                base[w][1] += a[iz];
                base[w][2] += (hi[iy] - lo[iy]) / irr.dx * speed;
                base[w][3] += (hi[iz] - lo[iz]) / irr.dx * speed;
            }
        }
    }
    base
}

/// Height of wheel `w` at its nominal rolling circle relative to the rail head beneath it,
/// `z_w + side a phi_w - z_r` (m), for one car's coordinates `x` over rail bases `base` (the
/// base itself on a rigid track, else the wheel's rail oscillator).
#[inline]
pub fn wheel_height(model: &Model, base: &[[f64; 4]; N_WHEELS], x: &[f64], w: usize) -> f64 {
    let k = w / 2;
    let sg = Side::of_wheel(w).sign();
    let i = dof::wheelset(k);
    let zr = if model.track.rigid {
        base[w][1]
    } else {
        x[dof::rail(w) + 1]
    };
    x[i + 1] + sg * model.half_spacing * x[i + 2] - zr
}

/// One car's generalised forces (N, N m) into `q`: gravity, the suspension elements (internal
/// rates into `sdot`) and the contacts of its eight wheels on rails based at `base`, their
/// results into `results`, evaluated together ([`WheelRail::evaluate_wheels`]) and summed wheel
/// by wheel in a fixed order. Returns the wheelset and rail states the contacts saw. The single
/// car ([`CarSystem`]) and the coupled train ([`crate::vbi::Train`]) both assemble through it.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub fn car_forces<C: WheelRail>(
    model: &Model,
    contact: &C,
    speed: f64,
    base: &[[f64; 4]; N_WHEELS],
    x: &[f64],
    v: &[f64],
    s: &[f64],
    q: &mut [f64; N_DOF],
    sdot: &mut [f64],
    results: &mut [WheelResult; N_WHEELS],
) -> ([WheelsetState; 4], [RailState; N_WHEELS]) {
    q.copy_from_slice(&model.gravity);
    model.add_element_forces(x, v, s, q, sdot);
    let wss: [WheelsetState; 4] = std::array::from_fn(|k| wheelset_state(x, v, k));
    let rails: [RailState; N_WHEELS] = std::array::from_fn(|w| rail_head(model, &base[w], x, v, w));
    // all wheels first (in place, no copy of the results), then their sums in wheel order
    contact.evaluate_wheels(&wss, &rails, speed, results);
    for k in 0..4 {
        let i = dof::wheelset(k);
        for side in [Side::Left, Side::Right] {
            let w = wheel_index(k, side);
            let r = &results[w];
            q[i] += r.force[1];
            q[i + 1] += r.force[2];
            q[i + 2] += r.moment[0];
            q[i + 3] += r.moment[2];
            let r_i = dof::rail(w);
            q[r_i] = r.rail_force[0];
            q[r_i + 1] = r.rail_force[1];
        }
    }
    (wss, rails)
}

/// Wheelset state of wheelset `k` from one car's coordinates `x`, `v`.
#[inline]
pub fn wheelset_state(x: &[f64], v: &[f64], k: usize) -> WheelsetState {
    let i = dof::wheelset(k);
    WheelsetState {
        y: x[i],
        z: x[i + 1],
        phi: x[i + 2],
        psi: x[i + 3],
        vy: v[i],
        vz: v[i + 1],
        vphi: v[i + 2],
        vpsi: v[i + 3],
    }
}

impl<C: WheelRail, D: DeckSource> SecondOrderSystem for CarSystem<'_, C, D> {
    fn dofs(&self) -> usize {
        N_DOF
    }

    fn internal_states(&self) -> usize {
        self.model.n_internal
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
        // scratch: `forces` overwrites every entry
        let mut q = [0.0; N_DOF];
        self.forces(t, x, v, s, &mut q, sdot);
        self.model.accelerations(x, v, &q, &self.base, a);
    }
}
