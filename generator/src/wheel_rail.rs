//! The interface between the vehicle model and a wheel-rail contact model.
//!
//! Conventions (used by every module of the crate):
//!
//! * Track frame: `x` forward (direction of travel), `y` lateral, positive to the **left**,
//!   `z` vertical, positive **up**; right-handed. Origin on the track centre line at the
//!   nominal rail-top level.
//! * Rotations by the right-hand rule: roll `phi` about `x` (positive lifts the left side),
//!   yaw `psi` about `z` (positive turns the leading end to the left).
//! * Wheelset displacements are measured from the nominal position (centred, wheel centre at
//!   `r0` above the rail top, no roll, no yaw). Rail displacements are those of the rail head
//!   under the wheel, measured from the undeformed rail.
//! * The left wheel is on the `+y` side.
//!
//! A contact model returns the resultant of all contact patches of one wheel, reduced to the
//! wheelset centre, and the equal and opposite force on the rail.

/// Which wheel of a wheelset.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
pub enum Side {
    /// Left wheel, on the `+y` side.
    Left,
    /// Right wheel, on the `-y` side.
    Right,
}

impl Side {
    /// The side of wheel index `w = 2 k + side` of a car (even: left, odd: right).
    #[inline]
    pub fn of_wheel(w: usize) -> Side {
        if w.is_multiple_of(2) {
            Side::Left
        } else {
            Side::Right
        }
    }

    /// `+1.0` for the left wheel, `-1.0` for the right wheel.
    pub fn sign(self) -> f64 {
        match self {
            Side::Left => 1.0,
            Side::Right => -1.0,
        }
    }
}

/// Displacements and velocities of one wheelset in the track frame (m, rad, m/s, rad/s).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct WheelsetState {
    /// Lateral displacement of the wheelset centre (m, + left).
    pub y: f64,
    /// Vertical displacement of the wheelset centre (m, + up).
    pub z: f64,
    /// Roll angle (rad, + lifts the left wheel).
    pub phi: f64,
    /// Yaw angle (rad, + turns the leading end left).
    pub psi: f64,
    /// Lateral velocity (m/s).
    pub vy: f64,
    /// Vertical velocity (m/s).
    pub vz: f64,
    /// Roll rate (rad/s).
    pub vphi: f64,
    /// Yaw rate (rad/s).
    pub vpsi: f64,
}

/// Displacement and velocity of the rail head beneath one wheel (m, m/s; + left, + up).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct RailState {
    /// Lateral displacement of the rail head (m).
    pub y: f64,
    /// Vertical displacement of the rail head (m).
    pub z: f64,
    /// Lateral velocity (m/s).
    pub vy: f64,
    /// Vertical velocity (m/s).
    pub vz: f64,
}

/// One contact patch of a wheel (for diagnostics and plots).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ContactPatch {
    /// Normal force (N, >= 0).
    pub normal: f64,
    /// Sine and cosine of the contact angle (see [`ContactPatch::angle`]), as the force
    /// computation has them.
    pub angle_sin_cos: [f64; 2],
    /// Rolling radius at the contact point (m).
    pub rolling_radius: f64,
    /// Lateral coordinate of the contact point on the wheel profile, from the nominal rolling
    /// circle, positive towards the flange (m).
    pub wheel_s: f64,
    /// Normal penetration (m, > 0 in contact).
    pub penetration: f64,
    /// Longitudinal, lateral and spin creepages (-, -, 1/m).
    pub creepage: [f64; 3],
    /// Longitudinal and lateral creep forces in the contact plane (N).
    pub creep_force: [f64; 2],
}

impl ContactPatch {
    /// Contact angle (rad): angle between the contact normal and the vertical, positive when the
    /// normal pushes the wheel away from its own flange (i.e. towards the track centre).
    /// Computed when asked, not in the time loop.
    pub fn angle(&self) -> f64 {
        self.angle_sin_cos[0].atan2(self.angle_sin_cos[1])
    }
}

/// Maximum number of contact patches a wheel can report (tread and flange).
pub const MAX_PATCHES: usize = 2;

/// The result of one wheel's contact evaluation.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct WheelResult {
    /// Force on the wheelset, track frame (N): `[Fx, Fy, Fz]`.
    pub force: [f64; 3],
    /// Moment on the wheelset about its centre, track frame (N m): `[Mx, My, Mz]`
    /// (roll, spin, yaw). `My` is reported but the wheelset has no spin DOF.
    pub moment: [f64; 3],
    /// Force on the rail head beneath the wheel (N): `[Fy, Fz]` (equal and opposite to the
    /// contact force's lateral and vertical components).
    pub rail_force: [f64; 2],
    /// Number of valid entries in `patches`.
    pub n_patches: usize,
    /// Contact patches (tread first, then flange if any).
    pub patches: [ContactPatch; MAX_PATCHES],
    /// True when a patch lies on the flange (contact angle above the flange threshold).
    pub flange_contact: bool,
    /// Smallest vertical gap between wheel and rail (m; negative = overlap).
    pub min_gap: f64,
}

/// A wheel-rail contact model, evaluated once per wheel per time step.
pub trait WheelRail: Sync {
    /// Contact forces on the `side` wheel of a wheelset in state `ws` running at forward `speed`
    /// (m/s) over a rail head in state `rail`.
    fn evaluate(&self, side: Side, ws: &WheelsetState, rail: &RailState, speed: f64)
        -> WheelResult;

    /// [`WheelRail::evaluate`] written into `out` (the same result; a model may override it to
    /// avoid copying the result).
    #[inline]
    fn evaluate_into(
        &self,
        side: Side,
        ws: &WheelsetState,
        rail: &RailState,
        speed: f64,
        out: &mut WheelResult,
    ) {
        *out = self.evaluate(side, ws, rail, speed);
    }

    /// The eight wheels of a four-axle car at once: wheel `w` is the left (`w` even) or right
    /// wheel of wheelset `w / 2` in state `ws[w / 2]`, over the rail head `rails[w]`, its result
    /// in `out[w]`. The results are those of [`WheelRail::evaluate_into`] wheel by wheel (what
    /// this default does); a model may override it to evaluate the wheels together.
    #[inline]
    fn evaluate_wheels(
        &self,
        ws: &[WheelsetState; 4],
        rails: &[RailState; 8],
        speed: f64,
        out: &mut [WheelResult; 8],
    ) {
        for (w, (rail, r)) in rails.iter().zip(out.iter_mut()).enumerate() {
            self.evaluate_into(Side::of_wheel(w), &ws[w / 2], rail, speed, r);
        }
    }

    /// Nominal rolling radius r0 (m).
    fn nominal_radius(&self) -> f64;

    /// Lateral distance from the track centre line to each nominal rolling circle (m), e.g. 0.7465.
    fn half_contact_spacing(&self) -> f64;
}
