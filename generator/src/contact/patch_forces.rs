//! The forces of one contact patch from its record and its wheel's motion (the last step of
//! the nonlinear contact, docs/METHOD.md section 5), written once for any [`Real`]: on `f64`
//! for one patch, on `f64x4` for four patches of different wheels at once, each lane with the
//! bits of the scalar evaluation.

use super::creep::creep_forces_of;
use crate::real::Real;

/// What does not change between the patches of one evaluation.
#[derive(Debug, Clone, Copy)]
pub struct Frame {
    /// `cos` and `sin` of the rail cant.
    pub cos_a: f64,
    pub sin_a: f64,
    /// Nominal rolling radius (m).
    pub r0: f64,
    /// Half the distance between the nominal contact points (m).
    pub b0: f64,
    /// Forward speed (m/s).
    pub speed: f64,
    /// `1 / max(|speed|, v_floor)`, the creepages' divisor.
    pub inv_v: f64,
    /// Friction coefficient.
    pub mu: f64,
}

/// One patch: its wheel's motion (left-wheel frame) and the patch record's fields.
#[derive(Debug, Clone, Copy)]
pub struct PatchIn<T> {
    /// The wheelset's axle direction.
    pub l: [T; 3],
    /// `sin` and `cos` of the wheel's roll in the rail frame.
    pub sin_p: T,
    pub cos_p: T,
    /// The wheelset's angular velocity (rad/s).
    pub om: [T; 3],
    /// The wheelset's lateral and vertical velocity (m/s).
    pub ws_v: [T; 2],
    /// The rail head's lateral and vertical velocity (m/s).
    pub rail_v: [T; 2],
    /// Vertical gap (m, negative: overlap).
    pub gap: T,
    /// `sin` and `cos` of the contact angle in the rail frame.
    pub sin: T,
    pub cos: T,
    /// `1 / G_law` of the normal law.
    pub invg: T,
    /// The contact point from the wheel's profile origin (m).
    pub qy: T,
    pub qz: T,
    /// Longitudinal lever arm beyond `b0` (m).
    pub xarm: T,
    /// Kalker's coefficients (see [`super::creep::creep_forces`]).
    pub k: [T; 4],
}

/// The forces of one patch, track frame, on the wheelset.
#[derive(Debug, Clone, Copy)]
pub struct PatchOut<T> {
    /// Normal force (N).
    pub normal: T,
    /// Normal penetration (m).
    pub delta_n: T,
    /// `sin` and `cos` of the contact angle in the track frame.
    pub sd: T,
    pub cd: T,
    /// Creepages (longitudinal, lateral, spin 1/m).
    pub xi: [T; 3],
    /// Creep forces (longitudinal, lateral).
    pub creep: [T; 2],
    /// Force (N) and moment about the wheelset centre (N m).
    pub force: [T; 3],
    pub moment: [T; 3],
}

/// The forces of patch `p` (in contact: `p.gap < 0`).
#[inline(always)]
pub fn patch_forces<T: Real>(fr: &Frame, p: &PatchIn<T>) -> PatchOut<T> {
    let c = T::splat;
    let (ca, sa, r0, b0) = (c(fr.cos_a), c(fr.sin_a), c(fr.r0), c(fr.b0));
    let (l, om) = (p.l, p.om);
    let inv_v = c(fr.inv_v);
    // (sin, cos) of the contact angle come normalised from the rail slope
    let (sdp, cdp) = (p.sin, p.cos);
    let delta_n = -p.gap * cdp;
    let x = delta_n * p.invg;
    let sx = x.sqrt();
    let normal = x * sx;
    // contact angle in the track frame: delta = delta' + cant
    let (sd, cd) = (sdp * ca + cdp * sa, cdp * ca - sdp * sa);
    // contact point relative to the wheelset centre (track frame)
    let py = p.qy + r0 * p.sin_p;
    let pz = p.qz - r0 * p.cos_p;
    let r = [
        l[0] * (b0 + p.xarm),
        b0 * l[1] + py * ca - pz * sa,
        b0 * l[2] + py * sa + pz * ca,
    ];
    let wxr = [
        om[1] * r[2] - om[2] * r[1],
        om[2] * r[0] - om[0] * r[2],
        om[0] * r[1] - om[1] * r[0],
    ];
    let dv = [
        c(fr.speed) + wxr[0],
        p.ws_v[0] + wxr[1] - p.rail_v[0],
        p.ws_v[1] + wxr[2] - p.rail_v[1],
    ];
    let xi = [
        dv[0] * inv_v,
        (dv[1] * cd + dv[2] * sd) * inv_v,
        (-om[1] * sd + om[2] * cd) * inv_v,
    ];
    let [fx, fy, mz] = creep_forces_of(&p.k, x, c(fr.mu), xi);
    let force = [fx, -normal * sd + fy * cd, normal * cd + fy * sd];
    let n = [c(0.0), -sd, cd];
    let moment = [
        r[1] * force[2] - r[2] * force[1] + mz * n[0],
        r[2] * force[0] - r[0] * force[2] + mz * n[1],
        r[0] * force[1] - r[1] * force[0] + mz * n[2],
    ];
    PatchOut {
        normal,
        delta_n,
        sd,
        cd,
        xi,
        creep: [fx, fy],
        force,
        moment,
    }
}
