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

pub mod conicity;
pub mod creep;
pub mod geometry;
mod nonlinear;
pub mod normal;
pub mod normal_only;
mod patch_forces;
pub mod profile;
pub mod simple;
pub mod tables;

pub use nonlinear::{ContactPoint, NonlinearContact, PatchBuilder};

use normal::NormalLaw;
use profile::{RailProfile, WheelProfile};
use tables::Grid;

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
