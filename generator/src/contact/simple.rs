//! A simplified wheel-rail contact (stand-in for the full nonlinear model): a coned wheel with a
//! steep flange running on a knife-edge rail.
//!
//! **Simplified model, documented as such.** The rail head is a single contact point at the rail
//! crown; the wheel profile is a function `h(s)` (radius increase over `r0`) of the lateral
//! coordinate `s` of that point on the wheel, from the nominal rolling circle, positive towards
//! the flange:
//!
//! * tread: `h = lambda s` (conicity `lambda = 1/40`);
//! * flange face: `h = lambda c_f + tan(delta_f) (s - c_f)` with `delta_f = 70°` beyond the
//!   flangeway clearance `c_f = 9 mm` (docs/PARAMETERS.md section 3.5), the corner rounded by an
//!   arc of radius `rho = 2 mm`; flat at the flange height `h = 28 mm` beyond (wheel on its flange
//!   tip).
//!
//! Kinematics (small rotations): `s = side (y_w + r0 phi - y_r)`; vertical overlap at the rail
//! point `delta_z = z_r - (z_w + side a phi - h(s))`; normal penetration
//! `delta_N = delta_z cos(delta)` with `tan(delta) = h'(s)`. Normal force (Hertz, conical tread,
//! docs/METHOD.md section 5.4): `N = (delta_N / G)^(3/2)`, `G = 4.57e-8 r0^-0.149 m/N^(2/3)`, zero
//! when `delta_N <= 0`. On the wheel: `F_y = -side N sin(delta)`, `F_z = N cos(delta)`; this is the
//! gradient of `U = (2/5) G^(-3/2) delta_N^(5/2)` on the tread (constant `delta`), so the model
//! is conservative there (used by the energy test).
//!
//! Creep (linear Kalker-type with Shen-Hedrick-Elkins saturation, spin neglected):
//! `xi_x = -h(s)/r0 - side a psi'/v`, `xi_y = [(y_w' + r0 phi' - y_r' - v psi) cos(delta) +
//! side (z_w' + side a phi' - z_r') sin(delta)] / v`; `F_x = -f11 xi_x`, `F_t = -f22 xi_y` with
//! `f_ii = f_ii0 (N/N0)^(2/3)`, `f110 = 10 MN`, `f220 = 8.4 MN` at `N0 = 68.7 kN` (order of
//! `G a b C_ii` for a 0.43 m wheel on a CHN60 crown); the resultant is saturated by SHE at
//! `mu = 0.3`. Forces act at `(0, side a, -r0)` from the wheelset centre.

use crate::wheel_rail::{ContactPatch, RailState, Side, WheelRail, WheelResult, WheelsetState};

/// Parameters of the simplified contact (SI units).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimpleContact {
    /// Nominal rolling radius r0 (m).
    pub r0: f64,
    /// Lateral distance from the track centre to the nominal rolling circle a (m).
    pub half_spacing: f64,
    /// Tread conicity lambda (-).
    pub conicity: f64,
    /// Flangeway clearance c_f (m).
    pub flange_clearance: f64,
    /// Flange angle delta_f (rad).
    pub flange_angle: f64,
    /// Root arc radius rho (m).
    pub root_radius: f64,
    /// Flange height above the nominal circle (m).
    pub flange_height: f64,
    /// Hertz constant G (m/N^(2/3)).
    pub hertz_g: f64,
    /// Friction coefficient.
    pub mu: f64,
    /// Longitudinal creep coefficient f11 at `creep_load` (N).
    pub f11: f64,
    /// Lateral creep coefficient f22 at `creep_load` (N).
    pub f22: f64,
    /// Reference normal load of the creep coefficients (N).
    pub creep_load: f64,
    /// When false, tangential (creep) forces are zero.
    pub creep: bool,
    /// Contact angle above which a patch counts as flange contact (rad).
    pub flange_threshold: f64,
    // Derived fillet geometry.
    s1: f64,
    s2: f64,
    s3: f64,
    sc: f64,
    hc: f64,
    h2: f64,
}

impl Default for SimpleContact {
    fn default() -> Self {
        Self::new(0.43, 0.7465, 1.0 / 40.0)
    }
}

impl SimpleContact {
    /// The model for radius `r0`, half spacing `a` and conicity `lambda`, other values as in
    /// the module docs.
    pub fn new(r0: f64, a: f64, lambda: f64) -> Self {
        let mut c = Self {
            r0,
            half_spacing: a,
            conicity: lambda,
            flange_clearance: 0.009,
            flange_angle: 70f64.to_radians(),
            root_radius: 0.002,
            flange_height: 0.028,
            hertz_g: 4.57e-8 * r0.powf(-0.149),
            mu: 0.3,
            f11: 10.0e6,
            f22: 8.4e6,
            creep_load: 68.7e3,
            creep: true,
            flange_threshold: 45f64.to_radians(),
            s1: 0.0,
            s2: 0.0,
            s3: 0.0,
            sc: 0.0,
            hc: 0.0,
            h2: 0.0,
        };
        c.derive();
        c
    }

    /// The same model without creep forces.
    pub fn without_creep(mut self) -> Self {
        self.creep = false;
        self
    }

    fn derive(&mut self) {
        let a0 = self.conicity.atan();
        let a1 = self.flange_angle;
        let (cf, rho) = (self.flange_clearance, self.root_radius);
        let hc = self.conicity * cf;
        let t = rho * (0.5 * (a1 - a0)).tan();
        self.s1 = cf - t * a0.cos();
        let h1 = hc - t * a0.sin();
        self.s2 = cf + t * a1.cos();
        self.h2 = hc + t * a1.sin();
        self.sc = self.s1 - rho * a0.sin();
        self.hc = h1 + rho * a0.cos();
        self.s3 = self.s2 + (self.flange_height - self.h2) / a1.tan();
    }

    /// Profile `h(s)` (m) and slope `h'(s)` at wheel coordinate `s` (m).
    #[inline]
    pub fn profile(&self, s: f64) -> (f64, f64) {
        if s <= self.s1 {
            (self.conicity * s, self.conicity)
        } else if s <= self.s2 {
            let sa = ((s - self.sc) / self.root_radius).clamp(-1.0, 1.0);
            let ca = (1.0 - sa * sa).sqrt();
            (self.hc - self.root_radius * ca, sa / ca)
        } else if s <= self.s3 {
            let t = self.flange_angle.tan();
            (self.h2 + t * (s - self.s2), t)
        } else {
            (self.flange_height, 0.0)
        }
    }
}

impl WheelRail for SimpleContact {
    #[inline]
    fn evaluate(
        &self,
        side: Side,
        ws: &WheelsetState,
        rail: &RailState,
        speed: f64,
    ) -> WheelResult {
        let sg = side.sign();
        let a = self.half_spacing;
        let s = sg * (ws.y + self.r0 * ws.phi - rail.y);
        let (h, dh) = self.profile(s);
        let dz = rail.z - (ws.z + sg * a * ws.phi - h);
        let cos_d = 1.0 / (1.0 + dh * dh).sqrt();
        let sin_d = dh * cos_d;
        let pen = dz * cos_d;
        let mut out = WheelResult {
            min_gap: -dz,
            ..WheelResult::default()
        };
        if pen.is_nan() || pen <= 0.0 {
            return out;
        }
        let u = pen / self.hertz_g;
        let n = u * u.sqrt();
        let mut fy = -sg * n * sin_d;
        let mut fz = n * cos_d;
        let mut fx = 0.0;
        let mut creepage = [0.0; 3];
        let mut creep_force = [0.0; 2];
        if self.creep && speed > 0.0 {
            let xi_x = -h / self.r0 - sg * a * ws.vpsi / speed;
            let vy = ws.vy + self.r0 * ws.vphi - rail.vy - speed * ws.psi;
            let vz = ws.vz + sg * a * ws.vphi - rail.vz;
            let xi_y = (vy * cos_d + sg * vz * sin_d) / speed;
            let scale = (n / self.creep_load).cbrt().powi(2);
            let mut cx = -self.f11 * scale * xi_x;
            let mut ct = -self.f22 * scale * xi_y;
            let f = cx.hypot(ct);
            let mun = self.mu * n;
            if f > 0.0 {
                let r = f / mun;
                let fs = if r <= 3.0 {
                    mun * (r - r * r / 3.0 + r * r * r / 27.0)
                } else {
                    mun
                };
                let k = fs / f;
                cx *= k;
                ct *= k;
            }
            fx = cx;
            fy += ct * cos_d;
            fz += ct * sg * sin_d;
            creepage = [xi_x, xi_y, 0.0];
            creep_force = [cx, ct];
        }
        let yc = sg * a;
        let zc = -self.r0;
        out.force = [fx, fy, fz];
        out.moment = [yc * fz - zc * fy, zc * fx, -yc * fx];
        out.rail_force = [-fy, -fz];
        out.n_patches = 1;
        let angle = dh.atan();
        out.patches[0] = ContactPatch {
            normal: n,
            angle_sin_cos: [angle.sin(), angle.cos()],
            rolling_radius: self.r0 + h,
            wheel_s: s,
            penetration: pen,
            creepage,
            creep_force,
        };
        out.flange_contact = angle > self.flange_threshold;
        out
    }

    fn nominal_radius(&self) -> f64 {
        self.r0
    }

    fn half_contact_spacing(&self) -> f64 {
        self.half_spacing
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn profile_is_continuous_with_tread_and_flange_slopes() {
        let c = SimpleContact::default();
        let mut last = c.profile(-0.02).0;
        let mut s = -0.02;
        while s < 0.03 {
            s += 1e-5;
            let (h, _) = c.profile(s);
            assert!((h - last).abs() < 1e-5 * 3.0, "jump at s = {s}");
            last = h;
        }
        assert!((c.profile(0.004).1 - 1.0 / 40.0).abs() < 1e-12);
        assert!((c.profile(0.012).1 - 70f64.to_radians().tan()).abs() < 1e-12);
        assert_eq!(c.profile(0.05).0, 0.028);
    }

    #[test]
    fn hertz_load_and_force_balance() {
        let c = SimpleContact::default().without_creep();
        // Overlap giving 68.7 kN: delta = G P^(2/3) / cos(delta_tread).
        let p: f64 = 68.7e3;
        let d_n = c.hertz_g * p.powf(2.0 / 3.0);
        let cos_t = 1.0 / (1.0 + c.conicity * c.conicity).sqrt();
        let ws = WheelsetState {
            z: -d_n / cos_t,
            ..Default::default()
        };
        let r = c.evaluate(Side::Left, &ws, &RailState::default(), 83.33);
        assert!((r.patches[0].normal - p).abs() < 1e-6 * p);
        assert!((r.force[2] - p * cos_t).abs() < 1e-6 * p);
        // Reaction on the rail is equal and opposite.
        assert_eq!(r.rail_force, [-r.force[1], -r.force[2]]);
        // The left tread pushes the wheel towards the track centre (-y).
        assert!(r.force[1] < 0.0);
        // Lifted wheel: no force.
        let up = WheelsetState {
            z: 0.001,
            ..Default::default()
        };
        assert_eq!(
            c.evaluate(Side::Left, &up, &RailState::default(), 83.33)
                .n_patches,
            0
        );
    }

    #[test]
    fn creep_saturates_at_mu_n() {
        let c = SimpleContact::default();
        let ws = WheelsetState {
            z: -1e-4,
            vy: 10.0,
            ..Default::default()
        };
        let r = c.evaluate(Side::Right, &ws, &RailState::default(), 83.33);
        let p = r.patches[0];
        let f = p.creep_force[0].hypot(p.creep_force[1]);
        assert!((f - 0.3 * p.normal).abs() < 1e-9 * p.normal);
        assert!(
            p.creep_force[1] < 0.0,
            "lateral creep opposes the lateral slip"
        );
    }
}
