//! Static equilibrium under gravity, solved once per (vehicle, track, contact, speed) and reused
//! by every run ([`Prepared`]).
//!
//! Unknowns: the 47 coordinates at rest (`q' = 0`), yaw-damper strokes relaxed (`s = delta`, zero
//! force). Residual: `R(q) = Q_gravity - sum F_e G_e + Q_contact(q)` for the vehicle and
//! `F_rw - K_r q_r` for the rails, the contact evaluated at the running speed with zero
//! velocities (so that geometric creep, if any, is in balance too). Newton's method with a
//! central-difference Jacobian solved by SVD (directions the static problem leaves free, e.g.
//! lateral translation without creep, get no correction), steps limited to 1 mm; converged when
//! `max |R| <= 1e-9 W` (W the weight).

use super::model::{dof, Model, N_DOF, N_WHEELS};
use super::params::Vehicle;
use super::system::CarSystem;
use super::VehicleError;
use crate::track::TrackParams;
use crate::wheel_rail::WheelRail;
use nalgebra::{DMatrix, DVector};

/// A vehicle on its track and contact, assembled and in static equilibrium.
#[derive(Debug, Clone)]
pub struct Prepared<'c, C: WheelRail> {
    /// The assembled model.
    pub model: Model,
    /// Contact model.
    pub contact: &'c C,
    /// Forward speed (m/s) the equilibrium was solved at (and every run uses).
    pub speed: f64,
    /// Equilibrium coordinates.
    pub x0: [f64; N_DOF],
    /// Equilibrium internal states (yaw-damper strokes).
    pub s0: Vec<f64>,
    /// Static vertical contact force on each wheel (N), index `2 k + side`.
    pub wheel_loads: [f64; N_WHEELS],
    /// Static height of each wheel's nominal circle over its rail (m), subtracted from lifts.
    pub static_heights: [f64; N_WHEELS],
    /// Largest residual force at the solution (N).
    pub residual: f64,
    /// Newton iterations used.
    pub iterations: usize,
}

impl<'c, C: WheelRail> Prepared<'c, C> {
    /// Assembles `vehicle` on `track` with `contact` and solves the static equilibrium at `speed`
    /// (m/s).
    pub fn new(
        vehicle: &Vehicle,
        track: &TrackParams,
        contact: &'c C,
        speed: f64,
    ) -> Result<Self, VehicleError> {
        vehicle.validate()?;
        let model = Model::new(
            vehicle,
            track,
            contact.nominal_radius(),
            contact.half_contact_spacing(),
        );
        Self::from_model(model, contact, speed)
    }

    /// Solves the static equilibrium of an assembled `model`.
    pub fn from_model(model: Model, contact: &'c C, speed: f64) -> Result<Self, VehicleError> {
        let mut x = [0.0; N_DOF];
        // Initial guess: every body sunk by the rail deflection plus ~0.1 mm of Hertz overlap.
        let p = model.weight / N_WHEELS as f64;
        let d_rail = if track_rigid(&model) {
            0.0
        } else {
            p / model.rails.vertical.k
        };
        let sink = d_rail + 1e-4;
        for i in [dof::CAR_Z, dof::bogie(0) + 1, dof::bogie(1) + 1] {
            x[i] = -sink;
        }
        for k in 0..4 {
            x[dof::wheelset(k) + 1] = -sink;
        }
        if !track_rigid(&model) {
            for w in 0..N_WHEELS {
                x[dof::rail(w) + 1] = -d_rail;
            }
        }
        let tol = 1e-9 * model.weight;
        let mut res = [0.0; N_DOF];
        let mut iterations = 0;
        let mut rmax = f64::INFINITY;
        for it in 0..40 {
            iterations = it + 1;
            residual(&model, contact, speed, &x, &mut res);
            rmax = res.iter().fold(0.0f64, |m, r| m.max(r.abs()));
            if !rmax.is_finite() {
                break;
            }
            if rmax <= tol {
                break;
            }
            let mut jac = DMatrix::zeros(N_DOF, N_DOF);
            let h = 1e-8;
            let (mut rp, mut rm) = ([0.0; N_DOF], [0.0; N_DOF]);
            for j in 0..N_DOF {
                let mut xp = x;
                xp[j] += h;
                let mut xm = x;
                xm[j] -= h;
                residual(&model, contact, speed, &xp, &mut rp);
                residual(&model, contact, speed, &xm, &mut rm);
                for i in 0..N_DOF {
                    jac[(i, j)] = (rp[i] - rm[i]) / (2.0 * h);
                }
            }
            let b = DVector::from_iterator(N_DOF, res.iter().map(|r| -r));
            let svd = jac.svd(true, true);
            let smax = svd.singular_values.max();
            let dx = match svd.solve(&b, 1e-10 * smax) {
                Ok(d) => d,
                Err(_) => break,
            };
            let step = dx.amax();
            let scale = if step > 1e-3 { 1e-3 / step } else { 1.0 };
            for i in 0..N_DOF {
                x[i] += scale * dx[i];
            }
        }
        if rmax.is_nan() || rmax > 1e-6 * model.weight {
            return Err(VehicleError::Equilibrium {
                iterations,
                residual: rmax,
            });
        }
        let s0 = relaxed_states(&model, &x);
        let mut sys = CarSystem::at_rest(&model, contact, speed);
        let mut q = [0.0; N_DOF];
        let mut sd = vec![0.0; model.n_internal];
        sys.forces(0.0, &x, &[0.0; N_DOF], &s0, &mut q, &mut sd);
        let mut wheel_loads = [0.0; N_WHEELS];
        let mut static_heights = [0.0; N_WHEELS];
        for w in 0..N_WHEELS {
            wheel_loads[w] = sys.results[w].force[2];
            static_heights[w] = sys.wheel_height(&x, w);
        }
        Ok(Self {
            model,
            contact,
            speed,
            x0: x,
            s0,
            wheel_loads,
            static_heights,
            residual: rmax,
            iterations,
        })
    }
}

fn track_rigid(m: &Model) -> bool {
    m.track.rigid
}

/// Yaw-damper strokes equal to their elongations (zero force at rest).
fn relaxed_states(model: &Model, x: &[f64; N_DOF]) -> Vec<f64> {
    let mut s = vec![0.0; model.n_internal];
    let zero = [0.0; N_DOF];
    for el in model.elements() {
        if let super::elements::Law::Maxwell { state, .. } = el.law {
            s[state] = el.elongation(x, &zero).0;
        }
    }
    s
}

/// Static residual forces at `x` (zero velocity, relaxed Maxwell elements, deck at rest).
pub fn residual<C: WheelRail>(
    model: &Model,
    contact: &C,
    speed: f64,
    x: &[f64; N_DOF],
    out: &mut [f64; N_DOF],
) {
    let s = relaxed_states(model, x);
    let mut sd = vec![0.0; model.n_internal];
    let mut sys = CarSystem::at_rest(model, contact, speed);
    sys.forces(0.0, x, &[0.0; N_DOF], &s, out, &mut sd);
    for w in 0..N_WHEELS {
        let r = dof::rail(w);
        if model.track.rigid {
            out[r] = 0.0;
            out[r + 1] = 0.0;
        } else {
            out[r] -= model.rails.lateral.k * x[r];
            out[r + 1] -= model.rails.vertical.k * x[r + 1];
        }
    }
}
