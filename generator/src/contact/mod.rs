//! Wheel-rail contact: profiles, trace-line geometry, Hertz normal force, Kalker + SHE creep.
//!
//! [`NonlinearContact`] implements [`WheelRail`] (docs/METHOD.md section 5, docs/PARAMETERS.md
//! sections 3 and 4):
//!
//! 1. **Geometry** ([`geometry`]): the trace line of the wheel (lateral `y`, vertical `z`, roll
//!    `phi`, yaw `psi` of the wheelset relative to the canted rail displaced by its oscillator) is
//!    compared with the rail head along the rail-frame vertical; the deepest minimum of the gap and
//!    the deepest other minimum behind a barrier give up to two patches (two-point contact).
//!    With `use_tables` the candidate contact points come from [`tables`] (nodes in
//!    `(Q_y, phi')`, gap evaluated exactly at the actual pose), else from the direct search.
//! 2. **Normal** ([`normal`]): the vertical overlap `delta_z > 0` becomes the normal approach
//!    geometrically, `delta_N = delta_z cos(delta')`, `delta'` the contact angle in the rail frame
//!    (the overlap of two locally plane surfaces measured along their normal; docs/PARAMETERS.md
//!    section 3.3; dividing by the cosine instead would overstate flange forces ~8.5x at 70 deg).
//!    `N = (delta_N/G)^(3/2)`, `G = 3.86e-8 R^-0.115` by default; zero on separation.
//! 3. **Tangential** ([`creep`]): creepages from the velocity of the wheel material at the contact
//!    point (wheelset translation `(v, vy, vz)`, angular velocity `(vphi, 0, vpsi) + (v/r_s) l`,
//!    `l` the axle, `r_s` = `spin_radius`, by default the centred rolling radius) relative to
//!    the rail head `(0, vy_r, vz_r)`, in the contact frame (rolling direction `x`, lateral
//!    tangent, normal into the wheel), divided by `max(|v|, v_floor)`
//!    (`creep_speed_floor`, default 1 m/s: at standstill the creep forces become a stiff viscous
//!    law instead of a division by zero); Kalker's linear law with `a, b` from the Hertz ellipse of
//!    the actual normal force; Shen-Hedrick-Elkins saturation scaling `Fx, Fy, Mz`.
//! 4. The patch forces are reduced to the wheelset centre in the track frame; the rail receives
//!    the opposite lateral and vertical force.
//!
//! The right wheel is computed as the mirror image (`y -> -y`) of a left wheel, so left/right
//! symmetry is exact. Patch diagnostics ([`ContactPatch`]) are in the wheel's own contact frame:
//! lateral creepage and creep force positive towards the field side (away from the flange), spin
//! about the normal into the wheel for the left wheel and mirrored for the right wheel.
//!
//! ## Measured figures
//!
//! Cost: a wheel evaluation with the tables takes about a fiftieth of the direct search; the
//! timings (`cargo bench -p generator --bench contact`) and instruction counts are in
//! docs/PERFORMANCE.md.
//!
//! Tables: 1201 x 53 nodes (0.1 mm x 0.0025 rad) and per-cell summaries, built once per
//! configuration and process. Tables against the direct search (test
//! `contact_tables`, 3264 poses over -14..14 mm lateral shift, roll -0.012..0.019 rad, yaw
//! -0.011..0.004 rad, overlaps of 30 and 150 um, and flange climb up to 29 mm lift): gap within
//! 1.9 um when within 0.1 mm of contact (16 um farther out), forces within 1.9 % of
//! max(|F|, 68.7 kN), contact angle within 0.43 deg.
//!
//! Centred static wheelset, default set, 68.7 kN: normal approach 71.4 um on the tread, contact
//! angle = cant (1.43 deg: the 1:40 field-side tread sits on the crown of the 1:40 canted rail),
//! contact 6.1 mm on the field side of the nominal rolling circle, rolling radius 0.42985 m;
//! the wheelset centre then sits 0.316 mm below its nominal height (0.245 mm of it is the
//! clearance of the nominal position, the rest Hertz).
//!
//! Continuity (test `contact_forces`): sweeping the wheelset 0..10 mm towards the rail at 80 um
//! overlap, the force changes by at most 3.5 % per 1 um step (at the root-to-face jump, 9.65 mm);
//! two-point contact carries the load across the tread-to-hollow jump (6.8 mm) and the
//! root-to-face jump. The normal force is conservative to 1e-4 (work around a closed loop on the
//! flange over the sum of |work|); exactly conservative it is not, because the contact angle,
//! `G(R)` and the table candidates vary with the pose. The wheel fitted to the digitised LMA
//! profile ([`Wheel::LmaFitted`]) nearly conforms to the rail from about 7 mm of shift; with
//! each patch its own overlap it steps by up to 54 % there, with the common overlap shared
//! ([`TwoPatch::SharedOverlap`], its setting) by at most 2.9 % to 10 mm (direct search) and
//! 8.5 mm (tables); on its conforming flange root the tables step by 10 % at 9.55 mm (see the
//! `profile` module doc).
//!
//! ## The sign of the cant
//!
//! The contact geometry of the digitised profiles with the rails leaning outwards (centred
//! contact angle 2.77 deg, conicity 0.061 as `Δr/(2y)` at 3 mm, contact 6.3 mm towards the
//! flange; docs/PARAMETERS.md section 3.4) is reproduced to three digits by this code only with
//! the cant reversed (-1:40); with the rails canted 1:40 towards the track centre the same profiles
//! give 1.43 deg, `Δr/(2y)` of 0.025 at 1 mm and 0.037 at 3 mm (EN 15302 integral method: 0.025
//! and 0.033, see [`conicity`]), and flange contact (> 25 deg) from 9 mm (test
//! `contact_geometry`).
// Negated comparisons are deliberate: they send NaN down the safe branch.
#![allow(clippy::neg_cmp_op_on_partial_ord)]
use std::sync::{Arc, Mutex};

use crate::wheel_rail::{ContactPatch, RailState, Side, WheelRail, WheelResult, WheelsetState};

pub mod conicity;
pub mod creep;
pub mod geometry;
pub mod normal;
pub mod normal_only;
pub mod profile;
pub mod simple;
pub mod tables;

use creep::{creep_forces, Kalker};
use geometry::{Geometry, RawContact, SearchPose};
use normal::{HertzTable, NormalLaw};
use profile::{RailProfile, WheelProfile};
use tables::{f, ContactTable, Grid, Patch, NF};

/// Errors from building a contact model or reading profiles.
#[derive(Debug, thiserror::Error)]
pub enum ContactError {
    /// A profile file could not be read.
    #[error("cannot read profile {path}: {message}")]
    Io {
        /// File path.
        path: String,
        /// OS error text.
        message: String,
    },
    /// A line of a two-column profile is not two numbers.
    #[error("profile line {line}: expected two numbers")]
    ProfileParse {
        /// 1-based line number.
        line: usize,
    },
    /// Too few points to define a profile.
    #[error("profile has only {points} points")]
    ProfileTooShort {
        /// Number of points.
        points: usize,
    },
    /// The smoothing window at a grid point holds too few points.
    #[error("profile has a gap near {at} m")]
    ProfileGap {
        /// Abscissa (m).
        at: f64,
    },
    /// A parameter is out of its physical range.
    #[error("parameter {name} = {value} is out of range")]
    InvalidParameter {
        /// Parameter name.
        name: &'static str,
        /// Its value.
        value: f64,
    },
    /// The gauge point (gauge_depth below the rail top on the gauge side) is not on the rail.
    #[error("gauge point {depth} m below the rail top not found on the rail profile")]
    GaugePoint {
        /// Gauge-measuring depth (m).
        depth: f64,
    },
}

/// How the normal forces of two patches are taken when their overlaps meet (docs/PARAMETERS.md
/// section 3.3).
///
/// With vertical overlaps `D_1 >= D_2` at the two minima of the gap (rail frame), `D_t` the
/// overlap at the highest gap between them and `b` the valley barrier, let `c = D_t + b` be the
/// overlap the two have in common above the barrier level. If `c <= 0` the overlaps are
/// separate and both rules give each patch the force `F_i(D_i)` of its own law
/// (`F_i(d) = (d cos(delta'_i) / G_i)^(3/2)`). If `c > 0` they meet:
///
/// * [`TwoPatch::Independent`]: still `F_i(D_i)` each. The common overlap is counted twice, and a
///   second minimum that crosses the barrier threshold appears with its whole overlap: the force
///   steps. In near-conformal contact (a wheel hollow nearly matching the rail head) the overlap
///   is many millimetres wide and flat to a few micrometres, and it splits and joins that way on
///   micrometre features of the profiles.
/// * [`TwoPatch::SharedOverlap`]: with the own overlaps `h_i = max(0, D_i - c)` below the common
///   level, `N_i = F_i(h_i) + w_i (F_1(D_1) - F_1(h_1))`, `w_i = h_i / (h_1 + h_2)`: the force of
///   the deeper patch's common part is counted once and shared in proportion to the own
///   overlaps. Continuous where a minimum appears (`h_2 -> 0`: `N_2 -> 0`, `N_1 -> F_1(D_1)`, the
///   single patch), where the two exchange roles (symmetric) and where the overlaps part
///   (`c -> 0`: `F_i(D_i)`); the total `F_1(D_1) + F_2(h_2)` moves smoothly with a new minimum
///   (as `h_2^(3/2)`), only its split between the two points moves on the scale of `h_2`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TwoPatch {
    /// Each patch the force of its own overlap.
    Independent,
    /// The force of the common overlap counted once, shared between the two patches.
    SharedOverlap,
}

/// The wheel of a contact configuration and the contact settings it needs (docs/PARAMETERS.md
/// sections 3.2 and 3.3); [`ContactConfig::default`] is [`DEFAULT_WHEEL`]'s.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Wheel {
    /// The analytic LMA-type wheel with a pure 1:40 cone up to the nominal circle
    /// ([`profile::WheelProfile::lma`]), [`TwoPatch::Independent`], one refinement step.
    LmaCone,
    /// The analytic LMA wheel fitted to the digitised one ([`profile::WheelProfile::lma_fitted`]),
    /// [`TwoPatch::SharedOverlap`], [`FITTED_REFINE_STEPS`] refinement steps (its R89.8 hollow
    /// nearly conforms to the rail's R80 shoulder from about 7 mm of shift).
    LmaFitted,
}

/// The wheel of [`ContactConfig::default`]: the one constant to change to re-bake the tables
/// with the other wheel.
pub const DEFAULT_WHEEL: Wheel = Wheel::LmaCone;

/// Refinement steps of the tables for [`Wheel::LmaFitted`]: each moves the contact point by at
/// most one 0.1 mm wheel grid step, and on its conforming flange root the nodes' points lie up
/// to about 1.2 mm from the minimum.
pub const FITTED_REFINE_STEPS: usize = 20;

impl Wheel {
    /// The name on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Wheel::LmaCone => "lma-cone",
            Wheel::LmaFitted => "lma-fitted",
        }
    }
}

impl std::str::FromStr for Wheel {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "lma-cone" => Ok(Wheel::LmaCone),
            "lma-fitted" => Ok(Wheel::LmaFitted),
            _ => Err(format!(
                "unknown wheel {s:?}: expected lma-cone or lma-fitted"
            )),
        }
    }
}

/// Configuration of the contact model; `Default` = the settings of docs/PARAMETERS.md section 4.5
/// with the wheel [`DEFAULT_WHEEL`].
#[derive(Debug, Clone, PartialEq)]
pub struct ContactConfig {
    /// Wheel profile (default: the analytic LMA-type wheel).
    pub wheel: WheelProfile,
    /// Rail profile (default: the analytic CHN60 head).
    pub rail: RailProfile,
    /// Rail cant (rad), default `atan(1/40)`.
    pub cant: f64,
    /// Track gauge (m), default 1.435.
    pub gauge: f64,
    /// Depth below the rail top at which the gauge is measured (m), default 0.016.
    pub gauge_depth: f64,
    /// Back-to-back distance of the wheels (m), default 1.353.
    pub back_to_back: f64,
    /// Distance from the nominal rolling circle to the wheel's back face (m), default 0.070.
    pub back_face: f64,
    /// Nominal rolling radius (m), default 0.43.
    pub r0: f64,
    /// Friction coefficient, default 0.3.
    pub mu: f64,
    /// Normal force law, default worn-tread `G = 3.86e-8 R^-0.115`.
    pub normal_law: NormalLaw,
    /// Shear modulus for Kalker (Pa), default 8.2e10.
    pub shear_modulus: f64,
    /// Poisson's ratio, default 0.28.
    pub poisson: f64,
    /// Use precomputed tables (default true).
    pub use_tables: bool,
    /// Grid of the tables.
    pub table_grid: Grid,
    /// Rise of the gap (m) that separates two minima into two patches, default 5e-6.
    pub valley_barrier: f64,
    /// Normal approaches of two patches whose overlaps meet, default [`TwoPatch::Independent`].
    pub two_patch: TwoPatch,
    /// Largest number of parabolic steps by which the tables refine a steep patch's contact
    /// point, default 1 (see [`tables::ContactTable::lookup`]).
    pub refine_steps: usize,
    /// Contact angle above which a patch counts as flange contact (rad), default 25 deg.
    pub flange_angle: f64,
    /// Speed floor of the creepage denominator (m/s), default 1.
    pub creep_speed_floor: f64,
    /// Radius that sets the constant spin rate `v / spin_radius` (m). `None` (default): the
    /// rolling radius of the centred wheelset's contact (0.42985 m for the analytic profiles),
    /// so that a centred wheelset rolls free of longitudinal creep, as a wheelset with a pitch
    /// DOF would; `Some(r0)` gives the literal `v / r0`.
    pub spin_radius: Option<f64>,
}

impl ContactConfig {
    /// The text of these settings that a campaign hashes into its checkpoint key and table
    /// manifest: the `Debug` form, without the two-patch rule and the refinement steps while
    /// they are the original behaviour ([`TwoPatch::Independent`], one step), so that tables
    /// and checkpoints made before those settings existed keep their key.
    pub fn hash_text(&self) -> String {
        let text = format!("{self:?}");
        if self.two_patch == TwoPatch::Independent && self.refine_steps == 1 {
            text.replacen("two_patch: Independent, refine_steps: 1, ", "", 1)
        } else {
            text
        }
    }
}

impl Default for ContactConfig {
    fn default() -> Self {
        ContactConfig::with_wheel(DEFAULT_WHEEL)
    }
}

impl ContactConfig {
    /// The settings of docs/PARAMETERS.md section 4.5 with the wheel `w` and its settings.
    pub fn with_wheel(w: Wheel) -> Self {
        let base = ContactConfig::lma_cone();
        match w {
            Wheel::LmaCone => base,
            Wheel::LmaFitted => ContactConfig {
                wheel: WheelProfile::lma_fitted(),
                two_patch: TwoPatch::SharedOverlap,
                refine_steps: FITTED_REFINE_STEPS,
                ..base
            },
        }
    }

    /// [`Wheel::LmaCone`]'s configuration.
    fn lma_cone() -> Self {
        ContactConfig {
            wheel: WheelProfile::lma(),
            rail: RailProfile::chn60(),
            cant: (1.0f64 / 40.0).atan(),
            gauge: 1.435,
            gauge_depth: 0.016,
            back_to_back: 1.353,
            back_face: 0.070,
            r0: 0.43,
            mu: 0.3,
            normal_law: NormalLaw::WornTread,
            shear_modulus: 8.2e10,
            poisson: 0.28,
            use_tables: true,
            table_grid: Grid::default(),
            valley_barrier: 5e-6,
            two_patch: TwoPatch::Independent,
            refine_steps: 1,
            flange_angle: 25f64.to_radians(),
            creep_speed_floor: 1.0,
            spin_radius: None,
        }
    }
}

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
        *out = WheelResult {
            min_gap: f64::INFINITY,
            ..WheelResult::default()
        };
        let (ca, sa) = (self.cos_a, self.sin_a);
        let l = pose.l;
        let omega_spin = speed / self.spin_radius;
        let om = [
            ws.vphi + omega_spin * l[0],
            omega_spin * l[1],
            ws.vpsi + omega_spin * l[2],
        ];
        let inv_v = 1.0 / speed.abs().max(self.v_floor);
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
        for (p, &d) in pats.iter().zip(depth.iter()) {
            // the vertical overlap, negated
            let gap = -d;
            if !(p[f::VALID] >= 0.5) || !(gap < 0.0) {
                continue;
            }
            // (sin, cos) of the contact angle come normalised from the rail slope
            let (sdp, cdp) = (p[f::SIN], p[f::COS]);
            let delta_n = -gap * cdp;
            let x = delta_n * p[f::INVG];
            let sx = x.sqrt();
            let normal = x * sx;
            // contact angle in the track frame: delta = delta' + cant
            let (sd, cd) = (sdp * ca + cdp * sa, cdp * ca - sdp * sa);
            // contact point relative to the wheelset centre (track frame)
            let py = p[f::QY] + self.r0 * pose.search.sin_p;
            let pz = p[f::QZ] - self.r0 * pose.search.cos_p;
            let r = [
                l[0] * (self.b0 + p[f::XARM]),
                self.b0 * l[1] + py * ca - pz * sa,
                self.b0 * l[2] + py * sa + pz * ca,
            ];
            let wxr = [
                om[1] * r[2] - om[2] * r[1],
                om[2] * r[0] - om[0] * r[2],
                om[0] * r[1] - om[1] * r[0],
            ];
            let dv = [
                speed + wxr[0],
                ws.vy + wxr[1] - rail.vy,
                ws.vz + wxr[2] - rail.vz,
            ];
            let xi_x = dv[0] * inv_v;
            let xi_y = (dv[1] * cd + dv[2] * sd) * inv_v;
            let xi_sp = (-om[1] * sd + om[2] * cd) * inv_v;
            let k = [p[f::K11], p[f::K22], p[f::K23], p[f::K33]];
            let [fx, fy, mz] = creep_forces(&k, x, self.mu, [xi_x, xi_y, xi_sp]);
            let force = [fx, -normal * sd + fy * cd, normal * cd + fy * sd];
            let n = [0.0, -sd, cd];
            let moment = [
                r[1] * force[2] - r[2] * force[1] + mz * n[0],
                r[2] * force[0] - r[0] * force[2] + mz * n[1],
                r[0] * force[1] - r[1] * force[0] + mz * n[2],
            ];
            for k in 0..3 {
                out.force[k] += force[k];
                out.moment[k] += moment[k];
            }
            if sd > self.sin_flange {
                out.flange_contact = true;
            }
            out.patches[out.n_patches] = ContactPatch {
                normal,
                angle_sin_cos: [sd, cd],
                rolling_radius: p[f::RAD],
                wheel_s: p[f::S],
                penetration: delta_n,
                creepage: [xi_x, xi_y, xi_sp],
                creep_force: [fx, fy],
            };
            out.n_patches += 1;
        }
        out.rail_force = [-out.force[1], -out.force[2]];
    }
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
        for w in 0..8 {
            let (m, mr) = &mirrored[w];
            self.forces_left(&poses[w], &pats[w], m, mr, speed, &mut out[w]);
            if Side::of_wheel(w) == Side::Right {
                flip_right(&mut out[w]);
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
        let (mut flange, mut lifted, mut patches) = (0, 0, 0);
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
                }
            }
        }
        // the poses did reach every regime
        assert!(
            flange > 20 && lifted > 20 && patches > 400,
            "{flange} {lifted} {patches}"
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
