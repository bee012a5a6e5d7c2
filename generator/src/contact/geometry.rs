//! Trace-line contact geometry (Wang Kaiyun's method, docs/METHOD.md section 5.2) of one wheel on
//! its canted, displaced rail.
//!
//! All of this works for the **left** wheel (flange towards `-y`) in the frame of its rail: the
//! track frame rotated about `x` by the cant `alpha` (the rail's vertical leans towards the track
//! centre) with origin at the crown top of the displaced rail. The right wheel is its mirror image
//! (see `super`).
//!
//! With the axle direction `l = (l_x, l_y, l_z)` in the rail frame, `d = 1 - l_x²`, the wheel
//! profile `R(s) = r0 + h(s)` and `t = dR/d(eta) = -h'(s)` (`eta = b0 - s` along the axle), the
//! point of the rolling circle at `s` whose surface normal has no `x` component, measured from
//! the wheel's nominal centre `W` (on the axle at `eta = b0`), is
//!
//! `p = -s l + R e`, `e = (t l_x, (-t l_x² l_y + l_z m)/d, (-t l_x² l_z - l_y m)/d)`,
//! `m = sqrt(1 - l_x² (1 + t²))` (z up; the lower of the two roots). Its `x` coordinate
//! `l_x (R t - s)` gives the longitudinal shift `~ -psi R tan(delta)` of a yawed wheel; for zero yaw
//! and roll, `p = (0, -s, -R)`: the planar profile.
//!
//! The trace line is compared with the rail profile along the rail-frame vertical: the gap at `s` is
//! `g(s) = z_p(s) - z_r(y_p(s))`, sampled on the 0.1 mm wheel grid. Its deepest minimum is the
//! first patch; the deepest other minimum separated from it by a rise of the gap of at least
//! `barrier` (5 um by default) is the second patch: tread and flange at once, or the two sides of
//! a contact jump (two-point contact). Each minimum is refined by a parabola through its
//! neighbours.
//!
//! The pose is expressed about `Q = W + r0 (sin phi', -cos phi')` (the nominal contact point of the
//! rolling circle, `phi'` the roll in the rail frame), so that the gap relative to `Q_z` depends
//! smoothly on `(Q_y, phi', l_x²)` only: the coordinates of the contact tables.
use super::profile::{RailProfile, WheelProfile};

/// Rail height returned outside the rail head (m): far below any wheel.
pub const NO_RAIL: f64 = -1.0;

/// Gaps above this (m) mean "no rail beneath".
pub const FAR: f64 = 0.5;

/// Geometric result of the contact search on one part of the wheel profile.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RawContact {
    /// Minimum vertical gap relative to `Q_z` (m, rail frame; add `Q_z` for the true gap).
    pub gap: f64,
    /// Wheel profile coordinate of the contact point (m, + towards the flange).
    pub s: f64,
    /// Contact point relative to `Q`, rail frame `(y, z)` (m).
    pub qy: f64,
    /// See `qy`.
    pub qz: f64,
    /// Sine of the contact angle in the rail frame (rail slope angle at the contact point).
    pub sin_d: f64,
    /// Cosine of the same.
    pub cos_d: f64,
    /// Rolling radius `R(s)` (m).
    pub radius: f64,
    /// Longitudinal arm `R t - s` (m): the contact point lies at `x = l_x (b0 + x_arm)`.
    pub x_arm: f64,
    /// `t = dR/d(eta) = -h'(s)` at the contact point.
    pub radius_slope: f64,
    /// Rolling-direction curvature sum `A = cos(delta_w)/(2R)` (1/m).
    pub a_sum: f64,
    /// Lateral curvature sum `B = (kappa_w + kappa_r)/2` (1/m, convex positive).
    pub b_sum: f64,
    /// Wheel coordinate of the highest gap between the two patches (m; 0 with one patch).
    pub s_barrier: f64,
    /// That highest gap, relative to `Q_z` like `gap` (m; 0 with one patch).
    pub g_barrier: f64,
    /// True if this is a genuine minimum of the gap (a patch candidate).
    pub valid: bool,
}

/// Pose of the wheel for the search: `Q_y` in the rail frame (m), `l_x`, and the roll `phi'`
/// through its sine and cosine.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SearchPose {
    /// Lateral position of `Q` in the rail frame (m).
    pub qy: f64,
    /// Longitudinal direction cosine of the axle.
    pub lx: f64,
    /// `sin(phi')`.
    pub sin_p: f64,
    /// `cos(phi')`.
    pub cos_p: f64,
}

/// Largest number of wheel grid points the search handles (a 140 mm profile at 0.1 mm has 1401).
pub const MAX_WHEEL_POINTS: usize = 2048;

/// Profiles and constants of the trace-line search.
#[derive(Debug, Clone)]
pub struct Geometry {
    /// Wheel profile.
    pub wheel: WheelProfile,
    /// Rail profile.
    pub rail: RailProfile,
    /// Nominal rolling radius (m).
    pub r0: f64,
    /// Depth (m) by which the gap must rise between two minima for them to be separate patches.
    pub barrier: f64,
}

impl Geometry {
    /// Sets up the search (`barrier`: see the field). The wheel grid must have at most
    /// [`MAX_WHEEL_POINTS`] points (checked by the caller).
    pub fn new(wheel: WheelProfile, rail: RailProfile, r0: f64, barrier: f64) -> Self {
        Geometry {
            wheel,
            rail,
            r0,
            barrier,
        }
    }

    /// Trace point relative to `Q` for wheel grid sample `(s, h, h')`.
    #[inline(always)]
    fn trace(&self, pose: &SearchPose, s: f64, h: f64, dh: f64) -> (f64, f64) {
        self.trace_rt(pose, s, self.r0 + h, -dh)
    }

    /// Trace point relative to `Q`, rail frame `(y, z)` (m), of the rolling circle at `s` with
    /// radius `radius` and `t = dR/d(eta)`.
    #[inline(always)]
    pub fn trace_rt(&self, pose: &SearchPose, s: f64, radius: f64, t: f64) -> (f64, f64) {
        let lx2 = pose.lx * pose.lx;
        let (cp, sp) = (pose.cos_p, pose.sin_p);
        let (py, pz) = if lx2 == 0.0 {
            (-s * cp + radius * sp, -s * sp - radius * cp)
        } else {
            // sqrt(1 - l_x²) and its inverse by series for |psi| < 0.05 (error < 1e-8)
            let (sd, inv_sd) = if lx2 < 0.0025 {
                (
                    1.0 - lx2 * (0.5 + 0.125 * lx2),
                    1.0 + lx2 * (0.5 + 0.375 * lx2),
                )
            } else {
                let sd = (1.0 - lx2).sqrt();
                (sd, 1.0 / sd)
            };
            let x = lx2 * (1.0 + t * t);
            let m = if x < 0.01 {
                1.0 - x * (0.5 + x * (0.125 + 0.0625 * x))
            } else {
                (1.0 - x).max(0.0).sqrt()
            };
            // e_y = (-t l_x² l_y + l_z m)/d with l_y = sd cos, l_z = sd sin, d = sd²
            let ey = (-t * lx2 * cp + sp * m) * inv_sd;
            let ez = (-t * lx2 * sp - cp * m) * inv_sd;
            (-s * sd * cp + radius * ey, -s * sd * sp + radius * ez)
        };
        (py - self.r0 * sp, pz + self.r0 * cp)
    }

    /// The trace-line point of the rolling circle at `s` relative to the wheel's nominal centre
    /// `W`, rail frame `(x, y, z)` (m); `None` outside the wheel profile.
    pub fn trace_point(&self, pose: &SearchPose, s: f64) -> Option<[f64; 3]> {
        let (h, dh, _) = self.wheel.samples.eval(s)?;
        let (qy, qz) = self.trace(pose, s, h, dh);
        let x = pose.lx * ((self.r0 + h) * (-dh) - s);
        Some([x, qy + self.r0 * pose.sin_p, qz - self.r0 * pose.cos_p])
    }

    /// Direct trace-line search: up to two patches, ordered by `s` (field side first).
    ///
    /// The deepest minimum of the gap along the trace line is the first patch; the deepest
    /// other minimum from which the gap rises by at least `barrier` before reaching the first
    /// one is the second (two-point contact), if any.
    pub fn search(&self, pose: &SearchPose) -> [RawContact; 2] {
        let w = &self.wheel.samples;
        let r = &self.rail.samples;
        let n = w.h.len().min(MAX_WHEEL_POINTS);
        let none = RawContact {
            gap: 1.0,
            ..RawContact::default()
        };
        // Only wheel points that can lie over the rail head: y_p = -s cos(phi') + h sin(phi') +
        // O(R t l_x²), |h| <= 0.03 m, so |y_p + s cos(phi')| <= margin.
        let margin = 2e-3 + 0.03 * pose.sin_p.abs() + 1.5 * pose.lx * pose.lx;
        let cp = pose.cos_p.max(0.5);
        let s_lo = (pose.qy - r.x1() - margin) / cp;
        let s_hi = (pose.qy - r.x0 + margin) / cp;
        let i_lo = (((s_lo - w.x0) / w.dx).floor().max(0.0) as usize).min(n);
        let i_hi = (((s_hi - w.x0) / w.dx).ceil().max(0.0) as usize).min(n);
        if i_hi <= i_lo {
            return [none, none];
        }
        let m = i_hi - i_lo;
        // the gaps of the m points only, not a zeroed array of MAX_WHEEL_POINTS (16 KB of stores
        // a call)
        let mut g: heapless::Vec<f64, MAX_WHEEL_POINTS> = heapless::Vec::new();
        let mut k1 = 0;
        for k in 0..m {
            let i = i_lo + k;
            let (qy, qz) = self.trace(pose, w.x(i), w.h[i], w.d1[i]);
            // m <= n <= MAX_WHEEL_POINTS, so the push always fits
            if g.push(qz - r.value_or(pose.qy + qy, NO_RAIL)).is_err() {
                break;
            }
            if g[k] < g[k1] {
                k1 = k;
            }
        }
        if !(g[k1] < FAR) {
            return [none, none];
        }
        // the second patch: deepest point behind a barrier, on either side
        let (mut g2, mut k2) = (f64::INFINITY, usize::MAX);
        let mut top = g[k1];
        for k in (0..k1).rev() {
            top = top.max(g[k]);
            if g[k] < g2 && top - g[k] >= self.barrier {
                (g2, k2) = (g[k], k);
            }
        }
        top = g[k1];
        for (k, &gk) in g.iter().enumerate().take(m).skip(k1 + 1) {
            top = top.max(gk);
            if gk < g2 && top - gk >= self.barrier {
                (g2, k2) = (gk, k);
            }
        }
        let first = self.refine(pose, i_lo + k1, true);
        if !(g2 < FAR) {
            return [first, none];
        }
        let mut second = self.refine(pose, i_lo + k2, true);
        // where the gap is highest between the two (for the tables' separation check)
        let (ka, kb) = (k1.min(k2), k1.max(k2));
        let mut ktop = ka;
        for (k, &gk) in g.iter().enumerate().take(kb + 1).skip(ka) {
            if gk > g[ktop] {
                ktop = k;
            }
        }
        let s_top = w.x(i_lo + ktop);
        let mut first = first;
        first.s_barrier = s_top;
        second.s_barrier = s_top;
        first.g_barrier = g[ktop];
        second.g_barrier = g[ktop];
        if k2 < k1 {
            [second, first]
        } else {
            [first, second]
        }
    }

    /// Gap at wheel grid index `i` (relative to `Q_z`).
    #[inline]
    fn gap_at(&self, pose: &SearchPose, i: usize) -> f64 {
        let w = &self.wheel.samples;
        let (qy, qz) = self.trace(pose, w.x(i), w.h[i], w.d1[i]);
        qz - self.rail.samples.value_or(pose.qy + qy, NO_RAIL)
    }

    /// Parabolic refinement around grid index `i` and the contact quantities there.
    fn refine(&self, pose: &SearchPose, i: usize, valid: bool) -> RawContact {
        let w = &self.wheel.samples;
        let n = w.h.len();
        let g0 = self.gap_at(pose, i);
        let (mut off, mut gap) = (0.0, g0);
        if i > 0 && i + 1 < n {
            let gm = self.gap_at(pose, i - 1);
            let gp = self.gap_at(pose, i + 1);
            let den = gm - 2.0 * g0 + gp;
            // only a discrete local minimum with all three points over the rail head
            if den > 0.0 && gm >= g0 && gp >= g0 && gm < FAR && gp < FAR {
                off = (0.5 * (gm - gp) / den).clamp(-0.5, 0.5);
                gap = g0 - 0.25 * (gm - gp) * off;
            }
        }
        let s = w.x(i) + off * w.dx;
        let (h, dh, d2h) = w.eval(s).unwrap_or((w.h[i], w.d1[i], w.d2[i]));
        let (qy, qz) = self.trace(pose, s, h, dh);
        let (zr, dz, d2z) = self
            .rail
            .samples
            .eval(pose.qy + qy)
            .unwrap_or((NO_RAIL, 0.0, 0.0));
        let _ = zr;
        let norm_r = (1.0 + dz * dz).sqrt();
        let norm_w = (1.0 + dh * dh).sqrt();
        let radius = self.r0 + h;
        RawContact {
            gap,
            s,
            qy,
            qz,
            sin_d: dz / norm_r,
            cos_d: 1.0 / norm_r,
            radius,
            x_arm: radius * (-dh) - s,
            radius_slope: -dh,
            s_barrier: 0.0,
            g_barrier: 0.0,
            a_sum: 0.5 / (radius * norm_w),
            b_sum: 0.5 * (-d2h / (norm_w * norm_w * norm_w) - d2z / (norm_r * norm_r * norm_r)),
            valid: valid && gap.is_finite(),
        }
    }
}
