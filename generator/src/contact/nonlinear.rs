//! The nonlinear wheel-rail contact model ([`NonlinearContact`]) described in the module doc of
//! [`crate::contact`]: per wheel, the trace-line geometry (tables or direct search), Hertz
//! normal forces and Kalker + Shen-Hedrick-Elkins creep forces, with their patch records.
use std::sync::{Arc, Mutex};
use wide::f64x4;

use crate::wheel_rail::{ContactPatch, RailState, Side, WheelRail, WheelResult, WheelsetState};

use super::creep::Kalker;
use super::geometry::{self, Geometry, RawContact, SearchPose};
use super::normal::{HertzTable, NormalLaw};
use super::patch_forces::{patch_forces, Frame, PatchIn, PatchOut};
use super::tables::{f, ContactTable, Patch, NF};
use super::{ContactConfig, ContactError, TwoPatch};

/// Converts raw geometry into patch records: Hertz ellipse, force law, Kalker coefficients.
#[derive(Debug, Clone)]
pub struct PatchBuilder {
    hertz: HertzTable,
    kalker: Kalker,
    law: NormalLaw,
    young: f64,
    nu: f64,
    g: f64,
}

impl PatchBuilder {
    /// Builder for shear modulus `g` (Pa) and Poisson's ratio `nu` (`E = 2 G (1 + nu)`).
    pub fn new(law: NormalLaw, g: f64, nu: f64) -> Self {
        PatchBuilder {
            hertz: HertzTable::new(),
            kalker: Kalker::new(nu),
            law,
            young: 2.0 * g * (1.0 + nu),
            nu,
            g,
        }
    }

    /// The patch record of a raw contact (yaw derivative of the gap left at 0).
    pub fn patch(&self, r: &RawContact) -> Patch {
        let e = self
            .hertz
            .ellipse(self.law, r.a_sum, r.b_sum, r.radius, self.young, self.nu);
        let c = self.kalker.coefficients(e.ka, e.kb);
        let kab = e.ka * e.kb;
        let mut p = [0.0; NF];
        p[f::GAP] = r.gap;
        p[f::T] = r.radius_slope;
        p[f::S] = r.s;
        p[f::QY] = r.qy;
        p[f::QZ] = r.qz;
        p[f::SIN] = r.sin_d;
        p[f::COS] = r.cos_d;
        p[f::RAD] = r.radius;
        p[f::XARM] = r.x_arm;
        p[f::INVG] = 1.0 / e.g;
        p[f::K11] = self.g * kab * c[0];
        p[f::K22] = self.g * kab * c[1];
        p[f::K23] = self.g * kab * kab.sqrt() * c[2];
        p[f::K33] = self.g * kab * kab * c[3];
        p[f::VALID] = if r.valid { 1.0 } else { 0.0 };
        p[f::AB] = e.ka / e.kb;
        p[f::SBAR] = r.s_barrier;
        p[f::GBAR] = r.g_barrier;
        p
    }
}

/// The fully nonlinear wheel-rail contact model (see the module doc). `Sync`; tables are built
/// once per distinct configuration per process and shared.
#[derive(Debug, Clone)]
pub struct NonlinearContact {
    geom: Geometry,
    pb: PatchBuilder,
    table: Option<Arc<ContactTable>>,
    cos_a: f64,
    sin_a: f64,
    b0: f64,
    r0: f64,
    rail_y0: f64,
    rail_z0: f64,
    mu: f64,
    v_floor: f64,
    sin_flange: f64,
    spin_radius: f64,
    /// [`TwoPatch::SharedOverlap`] on.
    shared: bool,
    /// Valley barrier (m).
    barrier: f64,
}

/// Tables already built in this process, by configuration.
static TABLES: Mutex<Vec<(ContactConfig, Arc<ContactTable>)>> = Mutex::new(Vec::new());

/// Poses of one left-wheel evaluation.
#[derive(Debug, Clone, Copy)]
struct Pose {
    l: [f64; 3],
    search: SearchPose,
    phi: f64,
    qz: f64,
}

/// `sin` and `cos` of a wheelset's roll (`sf`, `cf`) and yaw (`sy`, `cy`).
#[derive(Debug, Clone, Copy)]
struct Trig {
    sf: f64,
    cf: f64,
    sy: f64,
    cy: f64,
}

impl Trig {
    #[inline(always)]
    fn of(ws: &WheelsetState) -> Trig {
        let (sf, cf) = sin_cos(ws.phi);
        let (sy, cy) = sin_cos(ws.psi);
        Trig { sf, cf, sy, cy }
    }

    /// `Trig::of` the mirrored wheelset (roll and yaw negated) from `self = Trig::of(ws)`: the
    /// series of [`sin_cos`] are odd in `x` and even through `x * x`, so below 0.25 negating the
    /// sines gives the same bits; above, they are computed again.
    #[inline(always)]
    fn mirrored(self, ws: &WheelsetState) -> Trig {
        if ws.phi.abs() < 0.25 && ws.psi.abs() < 0.25 {
            Trig {
                sf: -self.sf,
                sy: -self.sy,
                ..self
            }
        } else {
            Trig::of(&WheelsetState {
                phi: -ws.phi,
                psi: -ws.psi,
                ..*ws
            })
        }
    }
}

/// `(sin x, cos x)`, by Taylor series for small `|x|` (error < 1e-16 for |x| < 0.25).
#[inline(always)]
fn sin_cos(x: f64) -> (f64, f64) {
    if x.abs() < 0.02 {
        // error below x^7/5040 < 3e-16
        let x2 = x * x;
        let s = x * (1.0 - x2 * (1.0 / 6.0) * (1.0 - x2 * (1.0 / 20.0)));
        let c = 1.0 - x2 * 0.5 * (1.0 - x2 * (1.0 / 12.0) * (1.0 - x2 * (1.0 / 30.0)));
        (s, c)
    } else if x.abs() < 0.25 {
        let x2 = x * x;
        let s = x
            * (1.0
                - x2 * (1.0 / 6.0)
                    * (1.0
                        - x2 * (1.0 / 20.0)
                            * (1.0
                                - x2 * (1.0 / 42.0)
                                    * (1.0 - x2 * (1.0 / 72.0) * (1.0 - x2 * (1.0 / 110.0))))));
        let c = 1.0
            - x2 * (1.0 / 2.0)
                * (1.0
                    - x2 * (1.0 / 12.0)
                        * (1.0
                            - x2 * (1.0 / 30.0)
                                * (1.0
                                    - x2 * (1.0 / 56.0)
                                        * (1.0 - x2 * (1.0 / 90.0) * (1.0 - x2 * (1.0 / 132.0))))));
        (s, c)
    } else {
        x.sin_cos()
    }
}

/// `asin(x)` by series for `|x| < 0.2` (error < 1e-9), else `f64::asin`.
#[inline(always)]
fn asin_small(x: f64) -> f64 {
    if x.abs() < 0.2 {
        let x2 = x * x;
        x * (1.0
            + x2 * ((1.0 / 6.0)
                + x2 * ((3.0 / 40.0)
                    + x2 * ((15.0 / 336.0) + x2 * ((105.0 / 3456.0) + x2 * (945.0 / 42240.0))))))
    } else {
        x.asin()
    }
}

impl NonlinearContact {
    /// Builds the model (and, with `use_tables`, its tables, or reuses those of an equal
    /// configuration built earlier in this process).
    pub fn new(cfg: &ContactConfig) -> Result<NonlinearContact, ContactError> {
        let checks = [
            ("r0", cfg.r0, cfg.r0 > 0.1 && cfg.r0 < 2.0),
            ("mu", cfg.mu, cfg.mu >= 0.0 && cfg.mu < 2.0),
            ("gauge", cfg.gauge, cfg.gauge > 0.5 && cfg.gauge < 2.5),
            ("cant", cfg.cant, cfg.cant.abs() < 0.2),
            (
                "shear_modulus",
                cfg.shear_modulus,
                cfg.shear_modulus > 1e9 && cfg.shear_modulus < 1e12,
            ),
            (
                "poisson",
                cfg.poisson,
                cfg.poisson >= 0.0 && cfg.poisson <= 0.5,
            ),
            (
                "creep_speed_floor",
                cfg.creep_speed_floor,
                cfg.creep_speed_floor > 0.0,
            ),
            (
                "back_to_back",
                cfg.back_to_back,
                cfg.back_to_back > 0.5 && cfg.back_to_back < cfg.gauge,
            ),
        ];
        for (name, value, ok) in checks {
            if !ok || !value.is_finite() {
                return Err(ContactError::InvalidParameter { name, value });
            }
        }
        let (sin_a, cos_a) = cfg.cant.sin_cos();
        // Canted rail: rail-frame point (u, z_r) sits at track (y0 + u c - z_r s, z0 + u s + z_r c).
        let rs = &cfg.rail.samples;
        let mut top = f64::NEG_INFINITY;
        let mut itop = 0;
        for i in 0..rs.h.len() {
            let z = rs.x(i) * sin_a + rs.h[i] * cos_a;
            if z > top {
                top = z;
                itop = i;
            }
        }
        let rail_z0 = -top;
        let mut gauge_y = None;
        for i in (1..=itop).rev() {
            let z = rs.x(i - 1) * sin_a + rs.h[i - 1] * cos_a + rail_z0;
            if z <= -cfg.gauge_depth {
                let z1 = rs.x(i) * sin_a + rs.h[i] * cos_a + rail_z0;
                let w = (z1 + cfg.gauge_depth) / (z1 - z);
                let y = |k: usize| rs.x(k) * cos_a - rs.h[k] * sin_a;
                gauge_y = Some(y(i) + w * (y(i - 1) - y(i)));
                break;
            }
        }
        let gauge_y = gauge_y.ok_or(ContactError::GaugePoint {
            depth: cfg.gauge_depth,
        })?;
        let rail_y0 = 0.5 * cfg.gauge - gauge_y;
        if cfg.wheel.samples.h.len() > geometry::MAX_WHEEL_POINTS {
            return Err(ContactError::InvalidParameter {
                name: "wheel profile points",
                value: cfg.wheel.samples.h.len() as f64,
            });
        }
        if !(cfg.valley_barrier >= 0.0) {
            return Err(ContactError::InvalidParameter {
                name: "valley_barrier",
                value: cfg.valley_barrier,
            });
        }
        let geom = Geometry::new(
            cfg.wheel.clone(),
            cfg.rail.clone(),
            cfg.r0,
            cfg.valley_barrier,
        );
        let pb = PatchBuilder::new(cfg.normal_law, cfg.shear_modulus, cfg.poisson);
        let table = if cfg.use_tables {
            let mut cache = TABLES.lock().unwrap_or_else(|e| e.into_inner());
            match cache.iter().find(|(c, _)| c == cfg) {
                Some((_, t)) => Some(t.clone()),
                None => {
                    let t = Arc::new(ContactTable::build(
                        &geom,
                        &pb,
                        cfg.table_grid,
                        cfg.refine_steps,
                    ));
                    cache.push((cfg.clone(), t.clone()));
                    Some(t)
                }
            }
        } else {
            None
        };
        let mut model = NonlinearContact {
            geom,
            pb,
            table,
            cos_a,
            sin_a,
            b0: 0.5 * cfg.back_to_back + cfg.back_face,
            r0: cfg.r0,
            rail_y0,
            rail_z0,
            mu: cfg.mu,
            v_floor: cfg.creep_speed_floor,
            sin_flange: cfg.flange_angle.sin(),
            spin_radius: cfg.r0,
            shared: cfg.two_patch == TwoPatch::SharedOverlap,
            barrier: cfg.valley_barrier,
        };
        model.spin_radius = match cfg.spin_radius {
            Some(r) if r > 0.0 && r.is_finite() => r,
            Some(r) => {
                return Err(ContactError::InvalidParameter {
                    name: "spin_radius",
                    value: r,
                })
            }
            None => {
                let pose = model.pose(&WheelsetState::default(), &RailState::default());
                let raw = model.geom.search(&pose.search);
                let k = if raw[0].gap <= raw[1].gap { 0 } else { 1 };
                raw[k].radius
            }
        };
        Ok(model)
    }

    /// Radius of the constant spin rate `v / spin_radius` (m).
    pub fn spin_radius(&self) -> f64 {
        self.spin_radius
    }

    /// Lateral position of the left rail's axis (crown origin) in the track frame (m).
    pub fn rail_axis_y(&self) -> f64 {
        self.rail_y0
    }

    /// Height of the left rail's crown origin in the track frame (m; slightly below 0 because of
    /// the cant).
    pub fn rail_origin_z(&self) -> f64 {
        self.rail_z0
    }

    /// The tables, if built.
    pub fn table(&self) -> Option<&ContactTable> {
        self.table.as_deref()
    }

    /// The geometry (profiles and search).
    pub fn geometry(&self) -> &Geometry {
        &self.geom
    }

    /// The same model evaluated without its tables (direct search), for comparisons.
    pub fn without_tables(&self) -> NonlinearContact {
        NonlinearContact {
            table: None,
            ..self.clone()
        }
    }

    /// Geometry of both candidate patches `[tread, flange]` of the `side` wheel: vertical gap
    /// (m, rail frame, negative = overlap), contact angle (rad, track frame, the convention of
    /// [`ContactPatch::angle`]), rolling radius (m), wheel coordinate `s` (m) and whether the
    /// candidate is a genuine local minimum. From the tables when they cover the pose.
    pub fn contact_geometry(
        &self,
        side: Side,
        ws: &WheelsetState,
        rail: &RailState,
    ) -> [ContactPoint; 2] {
        let (ws, rail) = mirror_if_right(side, ws, rail);
        let pose = self.pose(&ws, &rail);
        let mut pats = [[0.0; NF]; 2];
        self.patches(&pose, &mut pats);
        pats.map(|p| {
            let nr = 1.0 / (p[f::SIN] * p[f::SIN] + p[f::COS] * p[f::COS]).sqrt();
            ContactPoint {
                gap: pose.qz + p[f::GAP],
                angle: (p[f::SIN] * nr).atan2(p[f::COS] * nr) + self.sin_a.atan2(self.cos_a),
                rolling_radius: p[f::RAD],
                wheel_s: p[f::S],
                valid: p[f::VALID] >= 0.5,
            }
        })
    }

    /// Pose of a left wheel in its rail frame.
    #[inline(always)]
    fn pose(&self, ws: &WheelsetState, rail: &RailState) -> Pose {
        self.pose_with(ws, rail, Trig::of(ws))
    }

    /// [`NonlinearContact::pose`] with the sines and cosines of `ws`'s roll and yaw given.
    #[inline(always)]
    fn pose_with(&self, ws: &WheelsetState, rail: &RailState, trig: Trig) -> Pose {
        let Trig { sf, cf, sy, cy } = trig;
        let l = [-cf * sy, cf * cy, sf];
        let (ca, sa) = (self.cos_a, self.sin_a);
        let wy = ws.y + self.b0 * l[1] - self.rail_y0 - rail.y;
        let wz = self.r0 + ws.z + self.b0 * l[2] - self.rail_z0 - rail.z;
        let (wpy, wpz) = (wy * ca + wz * sa, -wy * sa + wz * ca);
        let (lpy, lpz) = (l[1] * ca + l[2] * sa, -l[1] * sa + l[2] * ca);
        // |(l'_y, l'_z)| = sqrt(1 - l_x²): series for |psi| < 0.05 (error < 1e-9)
        let lx2 = l[0] * l[0];
        let inv = if lx2 < 0.0025 {
            1.0 + lx2 * (0.5 + 0.375 * lx2)
        } else {
            1.0 / (lpy * lpy + lpz * lpz).sqrt()
        };
        let (sin_p, cos_p) = (lpz * inv, lpy * inv);
        Pose {
            l,
            search: SearchPose {
                qy: wpy + self.r0 * sin_p,
                lx: l[0],
                sin_p,
                cos_p,
            },
            phi: asin_small(sin_p),
            qz: wpz - self.r0 * cos_p,
        }
    }

    /// Both patch records of a left wheel: tables if available and in range, else direct.
    #[inline]
    fn patches(&self, pose: &Pose, out: &mut [Patch; 2]) {
        if let Some(t) = &self.table {
            if t.lookup(&self.geom, &pose.search, pose.phi, pose.qz, out) {
                return;
            }
        }
        self.direct_patches(pose, out);
    }

    /// Both patch records of a left wheel by the direct search.
    fn direct_patches(&self, pose: &Pose, out: &mut [Patch; 2]) {
        let raw = self.geom.search(&pose.search);
        out[0] = self.pb.patch(&raw[0]);
        out[1] = self.pb.patch(&raw[1]);
    }

    /// Contact of a left wheel (flange towards -y).
    #[inline]
    fn evaluate_left(
        &self,
        ws: &WheelsetState,
        rail: &RailState,
        speed: f64,
        out: &mut WheelResult,
    ) {
        let pose = self.pose(ws, rail);
        let mut pats = [[0.0; NF]; 2];
        self.patches(&pose, &mut pats);
        self.forces_left(&pose, &pats, ws, rail, speed, out);
    }

    /// Forces of a left wheel at `pose` from its patch records `pats`.
    #[inline(always)]
    fn forces_left(
        &self,
        pose: &Pose,
        pats: &[Patch; 2],
        ws: &WheelsetState,
        rail: &RailState,
        speed: f64,
        out: &mut WheelResult,
    ) {
        let fr = self.frame(speed);
        let (om, depth) = self.start_wheel(pose, pats, ws, speed, out);
        for (p, &d) in pats.iter().zip(depth.iter()) {
            if !in_contact(p, d) {
                continue;
            }
            let o = patch_forces(&fr, &patch_in(pose, p, d, om, ws, rail));
            self.add_patch(p, &o, out);
        }
        out.rail_force = [-out.force[1], -out.force[2]];
    }

    /// What the patch forces of every wheel share at forward `speed`.
    #[inline(always)]
    fn frame(&self, speed: f64) -> Frame {
        Frame {
            cos_a: self.cos_a,
            sin_a: self.sin_a,
            r0: self.r0,
            b0: self.b0,
            speed,
            inv_v: 1.0 / speed.abs().max(self.v_floor),
            mu: self.mu,
        }
    }

    /// The first part of [`NonlinearContact::forces_left`]: `out` cleared with its smallest
    /// gap, and the wheelset's angular velocity and the vertical overlaps of the patches.
    #[inline(always)]
    fn start_wheel(
        &self,
        pose: &Pose,
        pats: &[Patch; 2],
        ws: &WheelsetState,
        speed: f64,
        out: &mut WheelResult,
    ) -> ([f64; 3], [f64; 2]) {
        *out = WheelResult {
            min_gap: f64::INFINITY,
            ..WheelResult::default()
        };
        let l = pose.l;
        let omega_spin = speed / self.spin_radius;
        let om = [
            ws.vphi + omega_spin * l[0],
            omega_spin * l[1],
            ws.vpsi + omega_spin * l[2],
        ];
        // smallest gap over the genuine minima (all candidates if none is genuine)
        let any_valid = pats.iter().any(|p| p[f::VALID] >= 0.5);
        for p in pats.iter() {
            if p[f::VALID] >= 0.5 || !any_valid {
                out.min_gap = out.min_gap.min(pose.qz + p[f::GAP]);
            }
        }
        let depth = if self.shared {
            self.shared_depths(pose, pats)
        } else {
            [-(pose.qz + pats[0][f::GAP]), -(pose.qz + pats[1][f::GAP])]
        };
        (om, depth)
    }

    /// The forces `o` of patch record `p` added to the wheel's result.
    #[inline(always)]
    fn add_patch(&self, p: &Patch, o: &PatchOut<f64>, out: &mut WheelResult) {
        for k in 0..3 {
            out.force[k] += o.force[k];
            out.moment[k] += o.moment[k];
        }
        if o.sd > self.sin_flange {
            out.flange_contact = true;
        }
        out.patches[out.n_patches] = ContactPatch {
            normal: o.normal,
            angle_sin_cos: [o.sd, o.cd],
            rolling_radius: p[f::RAD],
            wheel_s: p[f::S],
            penetration: o.delta_n,
            creepage: o.xi,
            creep_force: o.creep,
        };
        out.n_patches += 1;
    }

    /// [`NonlinearContact::forces_left`] of eight (mirrored) wheels, the patches in contact
    /// four at a time: the first patches of wheels 0-3 and 4-7, then their second patches (a
    /// group without a patch in contact is skipped). Each wheel's result has the bits of
    /// `forces_left` (the same formula per lane, the sums in the same order; test
    /// `eight_wheels_at_once_are_the_wheels_one_by_one`).
    #[inline(never)]
    fn forces_wheels(
        &self,
        poses: &[Pose; 8],
        pats: &[[Patch; 2]; 8],
        mirrored: &[(WheelsetState, RailState); 8],
        speed: f64,
        out: &mut [WheelResult; 8],
    ) {
        let fr = self.frame(speed);
        let mut om = [[0.0; 3]; 8];
        let mut depth = [[0.0; 2]; 8];
        for w in 0..8 {
            (om[w], depth[w]) =
                self.start_wheel(&poses[w], &pats[w], &mirrored[w].0, speed, &mut out[w]);
        }
        let active: [[bool; 2]; 8] =
            std::array::from_fn(|w| std::array::from_fn(|p| in_contact(&pats[w][p], depth[w][p])));
        // the forces of patch `p` of wheels `w0..w0 + 4`, added as they come: every wheel's
        // first patch before its second, as in `forces_left`
        for p in 0..2 {
            for w0 in [0, 4] {
                if !(w0..w0 + 4).any(|w| active[w][p]) {
                    continue;
                }
                let ins: [PatchIn<f64>; 4] = std::array::from_fn(|j| {
                    let w = w0 + j;
                    let (ws, rail) = &mirrored[w];
                    patch_in(&poses[w], &pats[w][p], depth[w][p], om[w], ws, rail)
                });
                let o = lanes(&patch_forces(&fr, &lanes_of(&ins)));
                for j in 0..4 {
                    if active[w0 + j][p] {
                        self.add_patch(&pats[w0 + j][p], &o[j], &mut out[w0 + j]);
                    }
                }
            }
        }
        for r in out.iter_mut() {
            r.rail_force = [-r.force[1], -r.force[2]];
        }
    }
}

/// A patch record `p` with vertical overlap `depth` is in contact: genuine and overlapping.
#[inline(always)]
#[allow(clippy::neg_cmp_op_on_partial_ord)]
fn in_contact(p: &Patch, depth: f64) -> bool {
    let gap = -depth;
    p[f::VALID] >= 0.5 && gap < 0.0
}

/// The inputs of [`patch_forces`] for record `p` at vertical overlap `depth`.
#[inline(always)]
fn patch_in(
    pose: &Pose,
    p: &Patch,
    depth: f64,
    om: [f64; 3],
    ws: &WheelsetState,
    rail: &RailState,
) -> PatchIn<f64> {
    PatchIn {
        l: pose.l,
        sin_p: pose.search.sin_p,
        cos_p: pose.search.cos_p,
        om,
        ws_v: [ws.vy, ws.vz],
        rail_v: [rail.vy, rail.vz],
        gap: -depth,
        sin: p[f::SIN],
        cos: p[f::COS],
        invg: p[f::INVG],
        qy: p[f::QY],
        qz: p[f::QZ],
        xarm: p[f::XARM],
        k: [p[f::K11], p[f::K22], p[f::K23], p[f::K33]],
    }
}

/// Four patches' inputs as one of four lanes.
#[inline(always)]
fn lanes_of(ins: &[PatchIn<f64>; 4]) -> PatchIn<f64x4> {
    #[inline(always)]
    fn v<const N: usize>(
        ins: &[PatchIn<f64>; 4],
        g: impl Fn(&PatchIn<f64>) -> [f64; N],
    ) -> [f64x4; N] {
        let a = [g(&ins[0]), g(&ins[1]), g(&ins[2]), g(&ins[3])];
        std::array::from_fn(|i| f64x4::new([a[0][i], a[1][i], a[2][i], a[3][i]]))
    }
    let [sin_p, cos_p, gap, sin, cos, invg, qy, qz, xarm] = v(ins, |p| {
        [
            p.sin_p, p.cos_p, p.gap, p.sin, p.cos, p.invg, p.qy, p.qz, p.xarm,
        ]
    });
    PatchIn {
        l: v(ins, |p| p.l),
        sin_p,
        cos_p,
        om: v(ins, |p| p.om),
        ws_v: v(ins, |p| p.ws_v),
        rail_v: v(ins, |p| p.rail_v),
        gap,
        sin,
        cos,
        invg,
        qy,
        qz,
        xarm,
        k: v(ins, |p| p.k),
    }
}

/// Four patches' forces, one per lane, as four.
#[inline(always)]
fn lanes(o: &PatchOut<f64x4>) -> [PatchOut<f64>; 4] {
    let a = |v: f64x4| v.to_array();
    let (normal, delta_n, sd, cd) = (a(o.normal), a(o.delta_n), a(o.sd), a(o.cd));
    let (xi, creep) = (o.xi.map(a), o.creep.map(a));
    let (force, moment) = (o.force.map(a), o.moment.map(a));
    std::array::from_fn(|j| PatchOut {
        normal: normal[j],
        delta_n: delta_n[j],
        sd: sd[j],
        cd: cd[j],
        xi: xi.map(|v| v[j]),
        creep: creep.map(|v| v[j]),
        force: force.map(|v| v[j]),
        moment: moment.map(|v| v[j]),
    })
}

impl NonlinearContact {
    /// The vertical overlaps of both patches by [`TwoPatch::SharedOverlap`], as the overlaps
    /// that give each patch its normal force by its own force law (see [`TwoPatch`]).
    #[inline]
    fn shared_depths(&self, pose: &Pose, pats: &[Patch; 2]) -> [f64; 2] {
        let g = [pose.qz + pats[0][f::GAP], pose.qz + pats[1][f::GAP]];
        if !(pats[0][f::VALID] >= 0.5 && pats[1][f::VALID] >= 0.5) {
            return [-g[0], -g[1]];
        }
        // the common overlap above the barrier level
        let common = -(pose.qz + pats[0][f::GBAR] - self.barrier);
        if !(common > 0.0) {
            return [-g[0], -g[1]];
        }
        // normal force of patch i at vertical overlap d, and its inverse
        let k = |i: usize| pats[i][f::COS] * pats[i][f::INVG];
        let force = |i: usize, d: f64| {
            let x = (d * k(i)).max(0.0);
            x * x.sqrt()
        };
        let own = [(-g[0] - common).max(0.0), (-g[1] - common).max(0.0)];
        let a = usize::from(g[1] < g[0]);
        let shared = force(a, -g[a]) - force(a, own[a]);
        let sum = own[0] + own[1];
        let w = if sum > 0.0 {
            [own[0] / sum, own[1] / sum]
        } else {
            // both minima at the barrier level (the limit of a vanishing second minimum)
            [1.0 - a as f64, a as f64]
        };
        std::array::from_fn(|i| {
            let n = force(i, own[i]) + w[i] * shared;
            n.powf(2.0 / 3.0) / k(i)
        })
    }
}

/// Geometry of one candidate contact point (see [`NonlinearContact::contact_geometry`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactPoint {
    /// Vertical gap (m, negative = overlap).
    pub gap: f64,
    /// Contact angle (rad, track frame).
    pub angle: f64,
    /// Rolling radius (m).
    pub rolling_radius: f64,
    /// Wheel profile coordinate (m, + towards the flange).
    pub wheel_s: f64,
    /// Genuine local minimum of the gap.
    pub valid: bool,
}

/// The mirror image (`y -> -y`) of a right-wheel problem, which is a left-wheel problem.
#[inline]
fn mirror_if_right(side: Side, ws: &WheelsetState, rail: &RailState) -> (WheelsetState, RailState) {
    match side {
        Side::Left => (*ws, *rail),
        Side::Right => (
            WheelsetState {
                y: -ws.y,
                phi: -ws.phi,
                psi: -ws.psi,
                vy: -ws.vy,
                vphi: -ws.vphi,
                vpsi: -ws.vpsi,
                ..*ws
            },
            RailState {
                y: -rail.y,
                vy: -rail.vy,
                ..*rail
            },
        ),
    }
}

/// A mirrored left-wheel result back to the right wheel.
#[inline]
fn flip_right(r: &mut WheelResult) {
    r.force[1] = -r.force[1];
    r.moment[0] = -r.moment[0];
    r.moment[2] = -r.moment[2];
    r.rail_force[0] = -r.rail_force[0];
}

impl WheelRail for NonlinearContact {
    fn evaluate(
        &self,
        side: Side,
        ws: &WheelsetState,
        rail: &RailState,
        speed: f64,
    ) -> WheelResult {
        let mut r = WheelResult::default();
        self.evaluate_into(side, ws, rail, speed, &mut r);
        r
    }

    #[inline]
    fn evaluate_into(
        &self,
        side: Side,
        ws: &WheelsetState,
        rail: &RailState,
        speed: f64,
        r: &mut WheelResult,
    ) {
        match side {
            Side::Left => self.evaluate_left(ws, rail, speed, r),
            Side::Right => {
                let (m, mr) = mirror_if_right(side, ws, rail);
                self.evaluate_left(&m, &mr, speed, r);
                flip_right(r);
            }
        }
    }

    /// The eight wheels in three passes (poses, patch records, forces) instead of one wheel
    /// after another: the same operations on the same numbers, so the same bits, but the
    /// independent square roots and divisions of the wheels overlap in the processor.
    fn evaluate_wheels(
        &self,
        ws: &[WheelsetState; 4],
        rails: &[RailState; 8],
        speed: f64,
        out: &mut [WheelResult; 8],
    ) {
        let mirrored: [(WheelsetState, RailState); 8] =
            std::array::from_fn(|w| mirror_if_right(Side::of_wheel(w), &ws[w / 2], &rails[w]));
        // each wheelset's roll and yaw trigonometry once, for its left and (mirrored) right wheel
        let left: [Trig; 4] = std::array::from_fn(|k| Trig::of(&ws[k]));
        let poses: [Pose; 8] = std::array::from_fn(|w| {
            let trig = match Side::of_wheel(w) {
                Side::Left => left[w / 2],
                Side::Right => left[w / 2].mirrored(&ws[w / 2]),
            };
            self.pose_with(&mirrored[w].0, &mirrored[w].1, trig)
        });
        let mut pats = [[[0.0; NF]; 2]; 8];
        let found = match &self.table {
            Some(t) => t.lookup_wheels(
                &self.geom,
                std::array::from_fn(|w| (&poses[w].search, poses[w].phi, poses[w].qz)),
                &mut pats,
            ),
            None => [false; 8],
        };
        for w in 0..8 {
            if !found[w] {
                self.direct_patches(&poses[w], &mut pats[w]);
            }
        }
        self.forces_wheels(&poses, &pats, &mirrored, speed, out);
        for (w, r) in out.iter_mut().enumerate() {
            if Side::of_wheel(w) == Side::Right {
                flip_right(r);
            }
        }
    }

    fn nominal_radius(&self) -> f64 {
        self.r0
    }

    fn half_contact_spacing(&self) -> f64 {
        self.b0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hash_text_is_the_old_debug_form_for_the_original_two_patch_rule() {
        let c = ContactConfig::default();
        let text = c.hash_text();
        assert!(text.starts_with("ContactConfig { wheel: "), "{text}");
        assert!(
            !text.contains("two_patch") && !text.contains("refine_steps"),
            "{text}"
        );
        assert!(text.contains("valley_barrier: ") && text.contains(", flange_angle: "));
        let shared = ContactConfig {
            two_patch: TwoPatch::SharedOverlap,
            ..c.clone()
        };
        assert!(shared
            .hash_text()
            .contains("two_patch: SharedOverlap, refine_steps: 1, "));
        let refined = ContactConfig {
            refine_steps: 20,
            ..c
        };
        assert!(refined.hash_text().contains("refine_steps: 20"));
    }

    /// The eight-wheel evaluation gives every wheel's result of the one-wheel evaluation, to the
    /// bit, for poses from rocking lift to flange contact, on both sides, with and without tables.
    #[test]
    fn eight_wheels_at_once_are_the_wheels_one_by_one() {
        let model = NonlinearContact::new(&ContactConfig::default()).unwrap();
        let mut seed: u64 = 0x2545_f491_4f6c_dd1d;
        let mut rnd = |scale: f64| {
            seed = seed
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            scale * ((seed >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0)
        };
        let (mut flange, mut lifted, mut patches, mut two) = (0, 0, 0, 0);
        for m in [model.clone(), model.without_tables()] {
            // 60 running poses, then 30 with roll and yaw in the other branches of `sin_cos`
            for i in 0..90 {
                let ang = if i < 60 { 0.004 } else { [0.05, 0.4][i % 2] };
                let ws: [WheelsetState; 4] = std::array::from_fn(|_| WheelsetState {
                    y: rnd(0.012),
                    z: rnd(3e-4) - 1e-4,
                    phi: rnd(ang),
                    psi: rnd(ang),
                    vy: rnd(0.3),
                    vz: rnd(0.05),
                    vphi: rnd(0.1),
                    vpsi: rnd(0.1),
                });
                let rails: [RailState; 8] = std::array::from_fn(|_| RailState {
                    y: rnd(1e-3),
                    z: rnd(1e-4),
                    vy: rnd(0.02),
                    vz: rnd(0.01),
                });
                let mut all = [WheelResult::default(); 8];
                m.evaluate_wheels(&ws, &rails, 83.3, &mut all);
                for (w, got) in all.iter().enumerate() {
                    let side = Side::of_wheel(w);
                    let one = m.evaluate(side, &ws[w / 2], &rails[w], 83.3);
                    assert_eq!(format!("{got:?}"), format!("{one:?}"), "wheel {w}");
                    flange += usize::from(one.flange_contact);
                    lifted += usize::from(one.n_patches == 0);
                    patches += one.n_patches;
                    two += usize::from(one.n_patches == 2);
                }
            }
        }
        // the poses did reach every regime (two patches: both groups of four in the batch)
        assert!(
            flange > 20 && lifted > 20 && patches > 400 && two > 50,
            "{flange} {lifted} {patches} {two}"
        );
    }

    /// The right wheel's trigonometry from the left wheel's is the one computed for the mirrored
    /// wheelset, to the bit, in every branch of `sin_cos` and at its thresholds.
    #[test]
    fn mirrored_trig_is_the_trig_of_the_mirrored_wheelset() {
        let mut angles: Vec<f64> = (-400..=400).map(|k| k as f64 * 1.3e-3).collect();
        for b in [0.02f64, 0.25] {
            for d in [-1, 0, 1] {
                let x = f64::from_bits((b.to_bits() as i64 + d) as u64);
                angles.extend([x, -x]);
            }
        }
        let mut checked = 0;
        for &phi in &angles {
            for &psi in angles.iter().step_by(37) {
                let ws = WheelsetState {
                    phi,
                    psi,
                    ..WheelsetState::default()
                };
                let (m, _) = mirror_if_right(Side::Right, &ws, &RailState::default());
                let (a, b) = (Trig::of(&ws).mirrored(&ws), Trig::of(&m));
                for (x, y) in [(a.sf, b.sf), (a.cf, b.cf), (a.sy, b.sy), (a.cy, b.cy)] {
                    assert_eq!(x.to_bits(), y.to_bits(), "phi {phi} psi {psi}");
                }
                checked += 1;
            }
        }
        assert!(checked > 10_000, "{checked}");
    }

    #[test]
    fn fast_trig_matches_std() {
        for k in -2000..=2000 {
            let a = k as f64 * 1.6e-3;
            let (s, c) = sin_cos(a);
            let (s0, c0) = a.sin_cos();
            assert!((s - s0).abs() < 1e-15 && (c - c0).abs() < 1e-15, "{a}");
            let r = k as f64 * 1e-4;
            assert!((asin_small(r) - r.asin()).abs() < 1e-9, "asin at {r}");
        }
    }
}
