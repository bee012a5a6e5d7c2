//! The 31-DOF vehicle on eight moving rail oscillators: coordinates, masses, gravity and the
//! suspension elements assembled from a parameter set.
//!
//! Generalised coordinates (`N_DOF = 47`), all measured from the nominal geometry (bodies
//! centred, wheel centres at `r0` above the undeformed rail top):
//!
//! | index | coordinates |
//! |---|---|
//! | 0..5 | car body `y, z, phi, theta, psi` |
//! | 5 + 5 j | bogie frame `j` (0 leading, 1 trailing) `y, z, phi, theta, psi` |
//! | 15 + 4 k | wheelset `k` (0..3 from the front) `y, z, phi, psi` |
//! | 31 + 2 w | rail head under wheel `w = 2 k + (0 left, 1 right)`: `y`, then `z` |
//!
//! Longitudinal positions: car at `x = 0`, bogie `j` at `±l_c`, wheelset at bogie `± l_t`.
//! The vertical springs carry a preload equal to their static share of the weight (car/4 per air
//! spring, car/8 + frame/4 per axle box), so the nominal geometry is in equilibrium apart from
//! the contact and rail compression, which [`super::equilibrium`] solves for.

use super::elements::{DamperLaw, Element, Kind, Law, MAX_G, PAD, SPARE};
use super::params::Vehicle;
use crate::track::{RailOscillators, TrackParams};
use crate::units::GRAVITY;
use crate::wheel_rail::Side;

const _: () = assert!(N_DOF <= SPARE && PAD.is_power_of_two());

/// Number of vehicle coordinates.
pub const N_VEHICLE: usize = 31;
/// Number of coordinates including the 16 rail coordinates.
pub const N_DOF: usize = 47;
/// Number of wheels.
pub const N_WHEELS: usize = 8;

/// Coordinate indices.
pub mod dof {
    /// Car body lateral.
    pub const CAR_Y: usize = 0;
    /// Car body vertical.
    pub const CAR_Z: usize = 1;
    /// Car body roll.
    pub const CAR_PHI: usize = 2;
    /// Car body pitch.
    pub const CAR_THETA: usize = 3;
    /// Car body yaw.
    pub const CAR_PSI: usize = 4;
    /// First coordinate (lateral) of bogie frame `j`; then z, phi, theta, psi.
    pub const fn bogie(j: usize) -> usize {
        5 + 5 * j
    }
    /// First coordinate (lateral) of wheelset `k`; then z, phi, psi.
    pub const fn wheelset(k: usize) -> usize {
        15 + 4 * k
    }
    /// Lateral rail coordinate under wheel `w` (`w + 1` is its vertical one).
    pub const fn rail(w: usize) -> usize {
        31 + 2 * w
    }
    /// Human-readable name of coordinate `i`.
    pub fn name(i: usize) -> String {
        const B: [&str; 5] = ["y", "z", "roll", "pitch", "yaw"];
        const W: [&str; 4] = ["y", "z", "roll", "yaw"];
        match i {
            0..=4 => format!("car_{}", B[i]),
            5..=14 => format!("bogie{}_{}", (i - 5) / 5, B[(i - 5) % 5]),
            15..=30 => format!("wheelset{}_{}", (i - 15) / 4, W[(i - 15) % 4]),
            31..=46 => {
                let w = (i - 31) / 2;
                let side = if w.is_multiple_of(2) { "L" } else { "R" };
                let d = if (i - 31).is_multiple_of(2) { "y" } else { "z" };
                format!("rail{}{}_{}", w / 2, side, d)
            }
            _ => format!("dof{i}"),
        }
    }
}

/// Wheel index `w` of wheelset `k`, side `side`.
pub fn wheel_index(k: usize, side: Side) -> usize {
    2 * k + usize::from(side == Side::Right)
}

/// Wheelset and side of wheel index `w`.
pub fn wheel_of(w: usize) -> (usize, Side) {
    (w / 2, Side::of_wheel(w))
}

#[derive(Clone, Copy)]
enum Body {
    Car,
    Bogie(usize),
    Wheelset(usize),
}

#[derive(Clone, Copy)]
enum Axis {
    X,
    Y,
    Z,
}

/// Adds `sign * e . u(r)` of `body` to the element's row.
fn add_point(el: &mut Element, body: Body, r: [f64; 3], axis: Axis, sign: f64) {
    let (base, pitch) = match body {
        Body::Car => (0, Some(3)),
        Body::Bogie(j) => (dof::bogie(j), Some(dof::bogie(j) + 3)),
        Body::Wheelset(k) => (dof::wheelset(k), None),
    };
    let (iy, iz, iphi) = (base, base + 1, base + 2);
    let ipsi = if pitch.is_some() { base + 4 } else { base + 3 };
    let [rx, ry, rz] = r;
    match axis {
        Axis::X => {
            if let Some(it) = pitch {
                el.add(it, sign * rz);
            }
            el.add(ipsi, -sign * ry);
        }
        Axis::Y => {
            el.add(iy, sign);
            el.add(ipsi, sign * rx);
            el.add(iphi, -sign * rz);
        }
        Axis::Z => {
            el.add(iz, sign);
            el.add(iphi, sign * ry);
            if let Some(it) = pitch {
                el.add(it, -sign * rx);
            }
        }
    }
}

/// The three elements of a spring set at `p` along x, y and z (in that order).
fn push_xyz(
    elements: &mut Vec<Element>,
    laws: [Law; 3],
    kind: Kind,
    p: [f64; 3],
    a: (Body, [f64; 3]),
    b: (Body, [f64; 3]),
) {
    for (law, axis) in laws.into_iter().zip([Axis::X, Axis::Y, Axis::Z]) {
        elements.push(point_element(law, kind, p, a, b, axis));
    }
}

/// Element along `axis` at absolute point `p` between `a` (CG at `ca`) and `b` (CG at `cb`);
/// elongation = `e . (u_b - u_a)`.
fn point_element(
    law: Law,
    kind: Kind,
    p: [f64; 3],
    a: (Body, [f64; 3]),
    b: (Body, [f64; 3]),
    axis: Axis,
) -> Element {
    let mut el = Element::new(law, kind);
    let rel = |c: [f64; 3]| [p[0] - c[0], p[1] - c[1], p[2] - c[2]];
    add_point(&mut el, b.0, rel(b.1), axis, 1.0);
    add_point(&mut el, a.0, rel(a.1), axis, -1.0);
    el
}

/// A Maxwell element of `d` with the next internal state.
fn maxwell(d: &super::params::SeriesDamper, n_internal: &mut usize) -> Law {
    let law = Law::Maxwell {
        k_series: d.k_series,
        damper: DamperLaw::from_curve(&d.damper),
        state: *n_internal,
    };
    *n_internal += 1;
    law
}

/// Rotation coordinates `(roll, pitch)` of a body (a wheelset has no pitch coordinate).
fn rotations(body: Body) -> (usize, Option<usize>) {
    match body {
        Body::Car => (dof::CAR_PHI, Some(dof::CAR_THETA)),
        Body::Bogie(j) => (dof::bogie(j) + 2, Some(dof::bogie(j) + 3)),
        Body::Wheelset(k) => (dof::wheelset(k) + 2, None),
    }
}

/// Adds to `kg` the gravitational stiffness of a vertical element at point `p` between the
/// lower body `a` and the upper body `b` carrying the static tension `preload` (N, negative in
/// compression): `K_g = preload * d2(delta)/dq2`, the Hessian of the second-order part of the
/// element's vertical elongation,
///
/// ```text
/// delta_2 = -(phi_b² + theta_b²) rz_b / 2 + (phi_a² + theta_a²) rz_a / 2
///           - (phi_a + phi_b) dY / 2 + (theta_a + theta_b) dX / 2
/// ```
///
/// with `rz` the height of `p` above each body's CG and `dY`, `dX` the first-order lateral and
/// longitudinal shear of the element (`u_b - u_a` at `p`). The first line is the rotation of
/// each body's lever arm (a body rolling over its supports moves its weight sideways over
/// them: the `-m g h` of the classical roll stability). The second is the load path through a
/// sheared spring: the limit of a spring of finite height whose preload is carried along the
/// line between its seats, its pendulum stiffness being part of the measured lateral stiffness.
/// Together the terms are invariant under a rigid rotation of the whole vehicle, so the
/// suspension transmits moments in balance (docs/METHOD.md section 3.3).
fn geometric_stiffness(
    kg: &mut [[f64; N_VEHICLE]; N_VEHICLE],
    preload: f64,
    p: [f64; 3],
    a: (Body, [f64; 3]),
    b: (Body, [f64; 3]),
) {
    let (phi_a, theta_a) = rotations(a.0);
    let (phi_b, theta_b) = rotations(b.0);
    let (rz_a, rz_b) = (p[2] - a.1[2], p[2] - b.1[2]);
    kg[phi_b][phi_b] -= preload * rz_b;
    kg[phi_a][phi_a] += preload * rz_a;
    if let Some(t) = theta_b {
        kg[t][t] -= preload * rz_b;
    }
    if let Some(t) = theta_a {
        kg[t][t] += preload * rz_a;
    }
    let none = Law::KelvinVoigt {
        k: 0.0,
        preload: 0.0,
        damper: DamperLaw::linear(0.0),
    };
    let shear_y = point_element(none, Kind::Secondary, p, a, b, Axis::Y);
    let shear_x = point_element(none, Kind::Secondary, p, a, b, Axis::X);
    // d2/dq2 of c r (G . q), r a rotation coordinate: c G_j in row r and column j each
    let mut cross = |r: usize, c: f64, row: &Element| {
        for (j, g) in row.row() {
            kg[r][j] += preload * c * g;
            kg[j][r] += preload * c * g;
        }
    };
    cross(phi_a, -0.5, &shear_y);
    cross(phi_b, -0.5, &shear_y);
    for t in [theta_a, theta_b].into_iter().flatten() {
        cross(t, 0.5, &shear_x);
    }
}

/// The non-zero entries of a symmetric matrix, row by row.
fn sparse_symmetric(k: &[[f64; N_VEHICLE]; N_VEHICLE]) -> Vec<(u16, u16, f64)> {
    let mut out = Vec::new();
    for (i, row) in k.iter().enumerate() {
        for (j, &kij) in row.iter().enumerate() {
            if kij != 0.0 {
                out.push((i as u16, j as u16, kij));
            }
        }
    }
    out
}

/// The assembled model: masses, gravity loads, elements, rail oscillators and wheel geometry.
#[derive(Debug, Clone)]
pub struct Model {
    /// Diagonal mass matrix (kg, kg m²), rails included.
    pub mass: [f64; N_DOF],
    /// Generalised gravity forces (N).
    pub gravity: [f64; N_DOF],
    /// Suspension elements (fixed after construction: see [`Model::elements`]).
    elements: Vec<Element>,
    /// The most entries of an element's `G` (the element loop's fixed row width).
    row_width: usize,
    /// Number of internal (Maxwell) states.
    pub n_internal: usize,
    /// Rail oscillators (same under every wheel).
    pub rails: RailOscillators,
    /// Track parameters.
    pub track: TrackParams,
    /// Lateral distance from the wheelset centre to each nominal rolling circle (m).
    pub half_spacing: f64,
    /// Nominal rolling radius (m) = wheel-centre height above the rail top.
    pub r0: f64,
    /// Longitudinal positions of the wheelsets (m).
    pub wheelset_x: [f64; 4],
    /// Longitudinal positions of the bogie centres (m).
    pub bogie_x: [f64; 2],
    /// Index in `elements` of the stopper of each bogie, if any.
    pub stoppers: [Option<usize>; 2],
    /// Static weight carried by the eight wheels (N).
    pub weight: f64,
    /// Gravitational (geometric) stiffness of the preloaded vertical elements, the non-zero
    /// entries `(i, j, k_ij)` of the symmetric matrix `K_g` ([`geometric_stiffness`]): the
    /// time loop adds `-K_g x` to the generalised forces.
    pub geometric: Vec<(u16, u16, f64)>,
}

impl Model {
    /// The suspension elements, in the order the element loop adds their forces.
    pub fn elements(&self) -> &[Element] {
        &self.elements
    }

    /// Assembles the model of `v` on `track`, with wheel geometry `r0` (m) and `half_spacing` (m)
    /// from the contact model.
    pub fn new(v: &Vehicle, track: &TrackParams, r0: f64, half_spacing: f64) -> Self {
        let g = &v.geometry;
        let (lc, lt) = (g.half_bogie_distance, g.half_wheelbase);
        let bogie_x = [lc, -lc];
        let wheelset_x = [lc + lt, lc - lt, -lc + lt, -lc - lt];
        let (hc, ht) = (v.car.height, v.frame.height);
        let car_cg = [0.0, 0.0, hc];
        let rails = track.oscillators();

        let mut mass = [0.0; N_DOF];
        let mut gravity = [0.0; N_DOF];
        let body5 = |m: &mut [f64; N_DOF], i: usize, b: &super::params::BodyParams| {
            m[i] = b.mass;
            m[i + 1] = b.mass;
            m[i + 2] = b.jx;
            m[i + 3] = b.jy;
            m[i + 4] = b.jz;
        };
        body5(&mut mass, 0, &v.car);
        gravity[dof::CAR_Z] = -v.car.mass * GRAVITY;
        for j in 0..2 {
            body5(&mut mass, dof::bogie(j), &v.frame);
            gravity[dof::bogie(j) + 1] = -v.frame.mass * GRAVITY;
        }
        for k in 0..4 {
            let i = dof::wheelset(k);
            mass[i] = v.wheelset.mass;
            mass[i + 1] = v.wheelset.mass;
            mass[i + 2] = v.wheelset.jx;
            mass[i + 3] = v.wheelset.jz;
            gravity[i + 1] = -v.wheelset.mass * GRAVITY;
        }
        for w in 0..N_WHEELS {
            mass[dof::rail(w)] = rails.lateral.m;
            mass[dof::rail(w) + 1] = rails.vertical.m;
        }

        let kv = |k: f64, preload: f64, c: &super::params::DamperCurve| Law::KelvinVoigt {
            k,
            preload,
            damper: DamperLaw::from_curve(c),
        };
        let mut elements = Vec::new();
        let mut n_internal = 0;
        let mut kg = [[0.0; N_VEHICLE]; N_VEHICLE];
        let p_primary = -(v.car.mass / 8.0 + v.frame.mass / 4.0) * GRAVITY;
        let p_secondary = -(v.car.mass / 4.0) * GRAVITY;
        for k in 0..4 {
            let j = k / 2;
            let frame_cg = [bogie_x[j], 0.0, ht];
            let ws_cg = [wheelset_x[k], 0.0, r0];
            for s in [1.0, -1.0] {
                let p = [wheelset_x[k], s * g.primary_half_span, r0];
                let a = (Body::Wheelset(k), ws_cg);
                let b = (Body::Bogie(j), frame_cg);
                let pr = &v.primary;
                let laws = [
                    kv(pr.kx, 0.0, &pr.cx),
                    kv(pr.ky, 0.0, &pr.cy),
                    kv(pr.kz, p_primary, &pr.cz),
                ];
                push_xyz(&mut elements, laws, Kind::Primary, p, a, b);
                geometric_stiffness(&mut kg, p_primary, p, a, b);
                if let Some(d) = &pr.cz_series {
                    let law = maxwell(d, &mut n_internal);
                    elements.push(point_element(law, Kind::Primary, p, a, b, Axis::Z));
                }
            }
        }
        let mut stoppers = [None; 2];
        for j in 0..2 {
            let frame_cg = [bogie_x[j], 0.0, ht];
            let a = (Body::Bogie(j), frame_cg);
            let b = (Body::Car, car_cg);
            let se = &v.secondary;
            for s in [1.0, -1.0] {
                let p = [bogie_x[j], s * g.secondary_half_span, g.secondary_height];
                let none = super::params::DamperCurve::linear(0.0);
                let laws = [
                    kv(se.kx, 0.0, &none),
                    kv(se.ky, 0.0, &se.cy),
                    kv(se.kz, p_secondary, &se.cz),
                ];
                push_xyz(&mut elements, laws, Kind::Secondary, p, a, b);
                geometric_stiffness(&mut kg, p_secondary, p, a, b);
                if let Some(d) = &se.cy_series {
                    let law = maxwell(d, &mut n_internal);
                    elements.push(point_element(law, Kind::Secondary, p, a, b, Axis::Y));
                }
                if let Some(y) = &v.yaw_damper {
                    let p = [bogie_x[j], s * g.yaw_damper_half_span, g.yaw_damper_height];
                    let law = maxwell(y, &mut n_internal);
                    elements.push(point_element(law, Kind::YawDamper, p, a, b, Axis::X));
                }
            }
            if v.stopper.k > 0.0 {
                let p = [bogie_x[j], 0.0, g.stopper_height];
                let law = Law::Gap {
                    gap: v.stopper.gap,
                    spring: DamperLaw::from_curve(&super::params::DamperCurve {
                        knees: v.stopper.curve.clone(),
                        slope: v.stopper.k,
                    }),
                };
                stoppers[j] = Some(elements.len());
                elements.push(point_element(law, Kind::Stopper(j), p, a, b, Axis::Y));
            }
            if v.anti_roll > 0.0 {
                let mut el = Element::new(
                    Law::KelvinVoigt {
                        k: v.anti_roll,
                        preload: 0.0,
                        damper: DamperLaw::linear(0.0),
                    },
                    Kind::AntiRoll,
                );
                el.add(dof::CAR_PHI, 1.0);
                el.add(dof::bogie(j) + 2, -1.0);
                elements.push(el);
            }
        }
        Self {
            mass,
            gravity,
            row_width: elements.iter().map(Element::len).max().unwrap_or(0),
            elements,
            n_internal,
            rails,
            track: *track,
            half_spacing,
            r0,
            wheelset_x,
            bogie_x,
            stoppers,
            weight: v.total_mass() * GRAVITY,
            geometric: sparse_symmetric(&kg),
        }
    }

    /// Generalised suspension forces `-sum F G` added to `q`; internal-state rates to `sdot`.
    #[inline]
    pub fn add_element_forces(
        &self,
        x: &[f64],
        v: &[f64],
        s: &[f64],
        q: &mut [f64],
        sdot: &mut [f64],
    ) {
        // the built-in cars' widest rows have 5 entries; a lateral element between two bodies
        // has at most 6 (sway, roll and yaw of each)
        match self.row_width {
            0..=5 => self.add_element_forces_w::<5>(x, v, s, q, sdot),
            6 => self.add_element_forces_w::<6>(x, v, s, q, sdot),
            _ => self.add_element_forces_w::<MAX_G>(x, v, s, q, sdot),
        }
    }

    /// [`Model::add_element_forces`] with rows of `W` entries (at least [`Model::row_width`]).
    #[inline(always)]
    fn add_element_forces_w<const W: usize>(
        &self,
        x: &[f64],
        v: &[f64],
        s: &[f64],
        q: &mut [f64],
        sdot: &mut [f64],
    ) {
        // Padded copies: the element loop then indexes without bounds checks (the element rows
        // only name coordinates below N_DOF, checked in `Element::add` via u16 and here; the
        // slots from N_DOF up stay zero for the rows' spare entries).
        let n = x.len().min(v.len()).min(N_DOF);
        let mut xv = [[0.0; 2]; PAD];
        for (p, (&xi, &vi)) in xv.iter_mut().zip(x[..n].iter().zip(&v[..n])) {
            *p = [xi, vi];
        }
        let nq = q.len().min(N_DOF);
        let mut qq = [0.0; PAD];
        qq[..nq].copy_from_slice(&q[..nq]);
        for el in &self.elements {
            debug_assert!(el.row().all(|(j, _)| j < n && j < nq));
            let (d, dv) = el.elongation_fixed::<W>(&xv);
            let f = el.tension(d, dv, s, sdot);
            el.apply_fixed::<W>(f, &mut qq);
        }
        for &(i, j, k) in &self.geometric {
            let (i, j) = (usize::from(i) & (PAD - 1), usize::from(j) & (PAD - 1));
            qq[i] -= k * xv[j][0];
        }
        q[..nq].copy_from_slice(&qq[..nq]);
    }

    /// Accelerations `a` of one car and its rail oscillators from the generalised forces `q`
    /// (suspension, gravity and contact; on a rail coordinate the contact force on the rail),
    /// the state `x`, `v` and the rail bases `base` (`[y, z, vy, vz]` per wheel): `q / m` for the
    /// vehicle, the oscillators' own law for the rails (zero on a rigid track).
    #[inline(always)]
    pub fn accelerations(
        &self,
        x: &[f64],
        v: &[f64],
        q: &[f64; N_DOF],
        base: &[[f64; 4]; N_WHEELS],
        a: &mut [f64],
    ) {
        // zipped (no bounds checks), so that the divisions go in vector registers
        for ((ai, qi), mi) in a[..N_VEHICLE].iter_mut().zip(q).zip(&self.mass) {
            *ai = qi / mi;
        }
        for (w, b) in base.iter().enumerate() {
            let r = dof::rail(w);
            if self.track.rigid {
                a[r] = 0.0;
                a[r + 1] = 0.0;
            } else {
                a[r] = self
                    .rails
                    .lateral
                    .acceleration(x[r], v[r], b[0], b[2], q[r]);
                a[r + 1] =
                    self.rails
                        .vertical
                        .acceleration(x[r + 1], v[r + 1], b[1], b[3], q[r + 1]);
            }
        }
    }

    /// Tension (N) of element `i` at `x`, `v`, `s`.
    pub fn element_tension(&self, i: usize, x: &[f64], v: &[f64], s: &[f64]) -> f64 {
        let el = &self.elements[i];
        let (d, dv) = el.elongation(x, v);
        let mut sd = vec![0.0; self.n_internal];
        el.tension(d, dv, s, &mut sd)
    }

    /// Linear stiffness and damping of the suspension, `K = sum k G G^T`, `C = sum c G G^T`
    /// (31 x 31 vehicle block embedded in `N_DOF x N_DOF`).
    pub fn suspension_kc(&self) -> (nalgebra::DMatrix<f64>, nalgebra::DMatrix<f64>) {
        let mut k = nalgebra::DMatrix::zeros(N_DOF, N_DOF);
        let mut c = nalgebra::DMatrix::zeros(N_DOF, N_DOF);
        for el in &self.elements {
            let (ke, ce) = el.linear_kc();
            for (i, gi) in el.row() {
                for (j, gj) in el.row() {
                    k[(i, j)] += ke * gi * gj;
                    c[(i, j)] += ce * gi * gj;
                }
            }
        }
        for &(i, j, kij) in &self.geometric {
            k[(usize::from(i), usize::from(j))] += kij;
        }
        (k, c)
    }

    /// Kinetic energy `sum m v²/2` (J).
    pub fn kinetic_energy(&self, v: &[f64]) -> f64 {
        (0..N_DOF).map(|i| 0.5 * self.mass[i] * v[i] * v[i]).sum()
    }

    /// Potential energy of gravity, suspension and rail foundations (J) at `x`, `s` with rail
    /// bases at rest at zero; the contact's is not included.
    pub fn potential_energy(&self, x: &[f64], s: &[f64]) -> f64 {
        let grav: f64 = (0..N_VEHICLE).map(|i| -self.gravity[i] * x[i]).sum();
        let zero = [0.0; N_DOF];
        let susp: f64 = self
            .elements
            .iter()
            .map(|el| el.energy(el.elongation(x, &zero).0, s))
            .sum();
        let geometric: f64 = self
            .geometric
            .iter()
            .map(|&(i, j, k)| 0.5 * k * x[usize::from(i)] * x[usize::from(j)])
            .sum();
        let rails: f64 = if self.track.rigid {
            0.0
        } else {
            (0..N_WHEELS)
                .map(|w| {
                    let (y, z) = (x[dof::rail(w)], x[dof::rail(w) + 1]);
                    0.5 * self.rails.lateral.k * y * y + 0.5 * self.rails.vertical.k * z * z
                })
                .sum()
        };
        grav + susp + geometric + rails
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The element loop (fixed row width, padded arrays) against the forces assembled entry by
    /// entry from each element's own row, bit for bit, on states that include signed zeros.
    #[test]
    fn the_fixed_width_element_loop_gives_the_bits_of_the_plain_assembly() {
        for name in ["crh380a", "crh380a-v6", "zhai-passenger"] {
            let v = Vehicle::load(name).unwrap();
            let m = Model::new(&v, &TrackParams::default(), 0.43, 0.7465);
            assert!(m.row_width <= 5, "{name}: rows of {}", m.row_width);
            let mut seed = 0x2545_f491_4f6c_dd1d_u64;
            let mut next = || {
                seed ^= seed << 13;
                seed ^= seed >> 7;
                seed ^= seed << 17;
                match seed % 5 {
                    0 => 0.0,
                    1 => -0.0,
                    _ => (seed >> 11) as f64 / (1u64 << 53) as f64 * 0.02 - 0.01,
                }
            };
            for _ in 0..50 {
                let x: Vec<f64> = (0..N_DOF).map(|_| next()).collect();
                let v: Vec<f64> = (0..N_DOF).map(|_| 10.0 * next()).collect();
                let s: Vec<f64> = (0..m.n_internal).map(|_| next()).collect();
                let q0: Vec<f64> = (0..N_DOF).map(|_| 1e4 * next()).collect();
                let mut q = q0.clone();
                let mut sd = vec![0.0; m.n_internal];
                m.add_element_forces(&x, &v, &s, &mut q, &mut sd);
                let mut q_ref = q0.clone();
                let mut sd_ref = vec![0.0; m.n_internal];
                for el in m.elements() {
                    let (d, dv) = el.elongation(&x, &v);
                    let f = el.tension(d, dv, &s, &mut sd_ref);
                    for (j, g) in el.row() {
                        q_ref[j] -= f * g;
                    }
                }
                for &(i, j, k) in &m.geometric {
                    q_ref[usize::from(i)] -= k * x[usize::from(j)];
                }
                let bits = |a: &[f64]| a.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                assert_eq!(bits(&q), bits(&q_ref), "{name}");
                assert_eq!(bits(&sd), bits(&sd_ref), "{name}");
            }
        }
    }

    #[test]
    fn element_counts_and_names() {
        let v = Vehicle::default_set();
        let m = Model::new(&v, &TrackParams::default(), 0.43, 0.7465);
        // 8 boxes x (3 + series vertical damper) + 2 bogies x (2 sides x (3 + yaw) + stopper
        // + anti-roll bar).
        assert_eq!(m.elements.len(), 8 * 4 + 2 * (2 * 4 + 1 + 1));
        assert_eq!(m.n_internal, 8 + 4);
        assert_eq!(dof::name(dof::wheelset(3) + 3), "wheelset3_yaw");
        assert_eq!(dof::name(dof::rail(3) + 1), "rail1R_z");
        assert_eq!(wheel_of(wheel_index(2, Side::Right)), (2, Side::Right));
    }
}
