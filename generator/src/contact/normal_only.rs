//! A wrapper that keeps only the normal contact forces of any [`WheelRail`] model (creep
//! removed), for energy checks and for the conservative contact stiffness used by the modes.
//!
//! From the inner model's patches (normal force `N_p`, contact angle `delta_p`, contact point at
//! `wheel_s` from the nominal circle towards the flange, rolling radius `r_p`) it rebuilds, on
//! the wheel, `F_y = -side sum N_p sin(delta_p)`, `F_z = sum N_p cos(delta_p)`, with the roll
//! moment of each patch about the wheelset centre taken at its contact point
//! `(0, side (a - wheel_s), -r_p)`; `M_z = 0`; on the rail `-(F_y, F_z)`.

use crate::wheel_rail::{RailState, Side, WheelRail, WheelResult, WheelsetState};

/// Normal forces only of the inner contact model.
#[derive(Debug, Clone, Copy)]
pub struct NormalOnly<'a, C: WheelRail>(pub &'a C);

impl<C: WheelRail> WheelRail for NormalOnly<'_, C> {
    fn evaluate(
        &self,
        side: Side,
        ws: &WheelsetState,
        rail: &RailState,
        speed: f64,
    ) -> WheelResult {
        let mut r = self.0.evaluate(side, ws, rail, speed);
        let sg = side.sign();
        let (mut fy, mut fz, mut mx) = (0.0, 0.0, 0.0);
        let a = self.0.half_contact_spacing();
        for p in &mut r.patches[..r.n_patches.min(crate::wheel_rail::MAX_PATCHES)] {
            let (sin, cos) = p.angle().sin_cos();
            let (py, pz) = (-sg * p.normal * sin, p.normal * cos);
            // Contact point: lateral `side (a - wheel_s)`, vertical `-rolling_radius`.
            let (yc, zc) = (sg * (a - p.wheel_s), -p.rolling_radius);
            fy += py;
            fz += pz;
            mx += yc * pz - zc * py;
            p.creep_force = [0.0; 2];
        }
        r.force = [0.0, fy, fz];
        r.moment = [mx, 0.0, 0.0];
        r.rail_force = [-fy, -fz];
        r
    }

    fn nominal_radius(&self) -> f64 {
        self.0.nominal_radius()
    }

    fn half_contact_spacing(&self) -> f64 {
        self.0.half_contact_spacing()
    }
}
