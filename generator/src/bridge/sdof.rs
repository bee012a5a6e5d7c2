//! Equivalent lateral SDOF of a pier + girder and the absolute deck motion it produces.
//!
//! # Equivalent SDOF (docs/METHOD.md section 2.1, docs/PARAMETERS.md section 8.1)
//! m_eq = m_u + 0.3 m_p (m_u: superstructure mass carried by one pier, girder of one span plus
//! any constant load; m_p = ρ_p A_p h pier mass), k_eq = 3 E I_out / h³ (elastic cantilever, the
//! out-of-plane inertia for transverse bending), f = √(k_eq/m_eq) / 2π, damping 5 % by default.
//! The Table 1 bridge (`BridgeProperties::table1`) gives f ≈ 2.90 Hz at h = 20 m.
//!
//! # Deck motion
//! Relative displacement u of the deck from u'' + 2ξωu' + ω²u = −a_g (exact Nigam-Jennings
//! recursion, [`crate::spectra::sdof_response`]). Absolute deck acceleration
//! a_d = −(2ξωu' + ω²u); absolute velocity and displacement v_d = v_g + u', y_d = y_g + u with
//! v_g, y_g cumulative trapezoids of a_g from rest (no baseline correction, the policy of
//! [`crate::spectra`]).
//!
//! # The deck at rail level ([`DeckModel::RailLevel`])
//! The SDOF's single coordinate is the pier-top displacement u; the pier's deflected shape
//! behind its stiffness k_eq = 3EI/h³ is the static shape of a cantilever under a tip load,
//! ψ(ξ) = (3ξ² − ξ³)/2 (ξ = z/h, ψ(1) = 1), for which Rayleigh's quotient gives exactly that
//! stiffness. Its mass participation is ∫ψ² dξ = 33/140 = 0.236 (what the consistent mass of
//! [`crate::bridge::fem`] reproduces); the decoupled method's 0.3 is the code's conservative
//! round-up of the pier mass, not another shape (a power shape ξⁿ would need n = 7/6, whose
//! curvature energy diverges at the base). The same shape gives the pier-top slope ψ'(h) = 3/(2h) per unit
//! top displacement, and the twin bearings pass that rotation to the girder. The girder then
//! rolls by θ_b = −3u/(2h) (right-handed about the direction of travel, y left, z up: a
//! positive θ_b moves points above the axis to the right, [`crate::track::rail_base`]), so a
//! rail H_r above the pier top moves laterally by u(1 + 3H_r/(2h)) relative to the ground and
//! the rails rise and fall by ∓L_r θ_b. The ground does not rotate, so θ_b follows the relative
//! displacement u alone. [`DeckModel::Girder`] is the paper's pure-lateral deck (θ_b = 0).
//!
//! The ground-frame alternative (rails based on u, u' and an inertial load −m a_g on every
//! body) is what [`relative_response`] returns the input for; it is equivalent, see the test
//! `absolute_frame_agrees_with_direct_integration` in `tests/foundations_bridge.rs`.

use super::deck::ims_of_deck;
use crate::bridge::deck::DeckMotion;
use crate::spectra::{ims, integrate, sdof_response, Ims};

/// Largest bridge SDOF frequency accepted (Hz). The lateral frequencies of railway pier-girder
/// systems lie between about 0.5 and 5 Hz (the campaign's range); 100 Hz is far above any, and
/// bounds omega^2 = (2 pi f)^2 so that the deck response stays finite.
pub const MAX_BRIDGE_FREQ_HZ: f64 = 100.0;

/// An invalid bridge description.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SdofError {
    /// A frequency that is not positive and finite.
    #[error("bridge frequency {freq_hz} Hz must be positive and finite")]
    Frequency {
        /// The value given (Hz).
        freq_hz: f64,
    },
    /// A damping ratio outside 0 <= ξ < 1.
    #[error("bridge damping ratio {zeta} must be in [0, 1)")]
    Damping {
        /// The value given.
        zeta: f64,
    },
    /// A property (height, mass, stiffness input) that is not positive and finite.
    #[error("bridge property `{name}` = {value} must be positive and finite")]
    Property {
        /// Which property.
        name: &'static str,
        /// The value given.
        value: f64,
    },
}

/// Which deck motion the decoupled method imposes on the track (see the module docs).
#[derive(
    Debug,
    Clone,
    Copy,
    Default,
    PartialEq,
    Eq,
    serde::Serialize,
    serde::Deserialize,
    clap::ValueEnum,
)]
#[serde(rename_all = "kebab-case")]
pub enum DeckModel {
    /// The paper's pure-lateral SDOF: the girder translates, no roll.
    #[default]
    Girder,
    /// The girder also rolls with the pier top, θ_b = −3u/(2h): the rails H_r above it move
    /// laterally by u(1 + 3H_r/(2h)) and vertically by ±L_r θ_b (eq. 5).
    RailLevel,
}

impl DeckModel {
    /// True for [`DeckModel::Girder`] (to skip serialising the default).
    pub fn is_girder(&self) -> bool {
        *self == DeckModel::Girder
    }
}

/// Height of the rail top above the pier top (girder axis at the bearings) used with
/// [`DeckModel::RailLevel`] (m): 1.8 m, the coupled check's default **(assumption**: a box
/// girder about 3 m deep on its bearings, with its slab, ballastless track and rail; not
/// sourced**)**.
pub const DEFAULT_RAIL_HEIGHT: f64 = 1.8;

/// Pier-top rotation per unit pier-top displacement of the SDOF's shape function, the static
/// tip-load shape of a cantilever of height `h` (m): ψ'(h) = 3/(2h) (rad/m).
pub fn pier_top_slope(h: f64) -> f64 {
    1.5 / h
}

/// Linear lateral SDOF of the decoupled bridge.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Sdof {
    /// Natural frequency f (Hz).
    pub freq_hz: f64,
    /// Damping ratio ξ (5 % = 0.05).
    pub zeta: f64,
}

impl Sdof {
    /// SDOF of frequency `f` (Hz) and damping ratio `zeta`, unchecked (use
    /// [`Sdof::try_from_frequency`] for user input).
    pub fn from_frequency(f: f64, zeta: f64) -> Sdof {
        Sdof { freq_hz: f, zeta }
    }

    /// Checked constructor: f > 0 finite, 0 <= ξ < 1.
    pub fn try_from_frequency(f: f64, zeta: f64) -> Result<Sdof, SdofError> {
        if !(f > 0.0 && f.is_finite()) {
            return Err(SdofError::Frequency { freq_hz: f });
        }
        if !(0.0..1.0).contains(&zeta) {
            return Err(SdofError::Damping { zeta });
        }
        Ok(Sdof { freq_hz: f, zeta })
    }

    /// SDOF of a bridge from its girder and pier properties and the pier height `pier_height`
    /// (m), with 5 % damping ([`Equivalent::sdof`] for the details).
    pub fn from_properties(props: &BridgeProperties, pier_height: f64) -> Sdof {
        props.equivalent(pier_height).sdof
    }

    /// Circular frequency ω = 2πf (rad/s).
    pub fn omega(&self) -> f64 {
        2.0 * std::f64::consts::PI * self.freq_hz
    }

    /// Period T = 1/f (s).
    pub fn period(&self) -> f64 {
        1.0 / self.freq_hz
    }
}

/// Girder and pier properties of a simply supported viaduct (SI units).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct BridgeProperties {
    /// Span length carried by one pier (m): two half spans = one span.
    pub span: f64,
    /// Girder cross-section area (m²).
    pub girder_area: f64,
    /// Girder density (kg/m³), including smeared non-structural load.
    pub girder_density: f64,
    /// Additional constant load carried by one pier (kg), beyond the girder.
    pub extra_mass: f64,
    /// Pier cross-section area (m²).
    pub pier_area: f64,
    /// Pier density (kg/m³).
    pub pier_density: f64,
    /// Pier second moment of area for transverse (out-of-plane) bending (m⁴).
    pub pier_inertia: f64,
    /// Pier Young's modulus (Pa).
    pub pier_modulus: f64,
    /// Damping ratio of the SDOF.
    pub zeta: f64,
    /// Participation of the pier mass in m_eq (0.3 by the decoupled method).
    pub pier_mass_factor: f64,
}

impl BridgeProperties {
    /// The paper's Table 1 bridge (docs/PARAMETERS.md section 8.1): 32 m PC box girder, A = 10.82
    /// m², ρ = 2 948 kg/m³; pier A = 16.76 m², ρ = 2 702 kg/m³, I_out = 34.64 m⁴, E = 33 GPa;
    /// 5 % damping; pier mass factor 0.3.
    pub fn table1() -> BridgeProperties {
        BridgeProperties {
            span: 32.0,
            girder_area: 10.82,
            girder_density: 2948.0,
            extra_mass: 0.0,
            pier_area: 16.76,
            pier_density: 2702.0,
            pier_inertia: 34.64,
            pier_modulus: 33e9,
            zeta: 0.05,
            pier_mass_factor: 0.3,
        }
    }

    /// Checks that every property is positive and finite (extra mass may be 0, damping in
    /// [0, 1)).
    pub fn validate(&self) -> Result<(), SdofError> {
        let pos = [
            ("span", self.span),
            ("girder_area", self.girder_area),
            ("girder_density", self.girder_density),
            ("pier_area", self.pier_area),
            ("pier_density", self.pier_density),
            ("pier_inertia", self.pier_inertia),
            ("pier_modulus", self.pier_modulus),
        ];
        for (name, value) in pos {
            if !(value > 0.0 && value.is_finite()) {
                return Err(SdofError::Property { name, value });
            }
        }
        for (name, value) in [
            ("extra_mass", self.extra_mass),
            ("pier_mass_factor", self.pier_mass_factor),
        ] {
            if !(value >= 0.0 && value.is_finite()) {
                return Err(SdofError::Property { name, value });
            }
        }
        if !(0.0..1.0).contains(&self.zeta) {
            return Err(SdofError::Damping { zeta: self.zeta });
        }
        Ok(())
    }

    /// The equivalent SDOF for pier height `h` (m).
    pub fn equivalent(&self, h: f64) -> Equivalent {
        let m_u = self.girder_area * self.girder_density * self.span + self.extra_mass;
        let m_p = self.pier_area * self.pier_density * h;
        let m_eq = m_u + self.pier_mass_factor * m_p;
        let k_eq = 3.0 * self.pier_modulus * self.pier_inertia / (h * h * h);
        let f = (k_eq / m_eq).sqrt() / (2.0 * std::f64::consts::PI);
        Equivalent {
            pier_height: h,
            m_u,
            m_p,
            m_eq,
            k_eq,
            sdof: Sdof {
                freq_hz: f,
                zeta: self.zeta,
            },
        }
    }

    /// Checked [`BridgeProperties::equivalent`].
    pub fn try_equivalent(&self, h: f64) -> Result<Equivalent, SdofError> {
        self.validate()?;
        if !(h > 0.0 && h.is_finite()) {
            return Err(SdofError::Property {
                name: "pier_height",
                value: h,
            });
        }
        Ok(self.equivalent(h))
    }

    /// Pier height (m) that gives frequency `f` (Hz), by bisection on 0.5..500 m (f decreases
    /// monotonically with h); `None` if `f` is outside that range.
    pub fn height_for_frequency(&self, f: f64) -> Option<f64> {
        let fh = |h: f64| self.equivalent(h).sdof.freq_hz;
        let (mut lo, mut hi) = (0.5, 500.0);
        if !(f <= fh(lo) && f >= fh(hi)) {
            return None;
        }
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if fh(mid) > f {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        Some(0.5 * (lo + hi))
    }
}

/// The equivalent SDOF with the quantities it came from.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Equivalent {
    /// Pier height h (m).
    pub pier_height: f64,
    /// Superstructure mass carried by the pier m_u (kg).
    pub m_u: f64,
    /// Pier mass m_p (kg).
    pub m_p: f64,
    /// Equivalent mass m_u + 0.3 m_p (kg).
    pub m_eq: f64,
    /// Cantilever stiffness 3EI/h³ (N/m).
    pub k_eq: f64,
    /// The SDOF.
    pub sdof: Sdof,
}

/// Relative deck displacement u and velocity u' (m, m/s) under ground acceleration a_g.
pub fn relative_response(sdof: &Sdof, acc: &[f64], dt: f64) -> (Vec<f64>, Vec<f64>) {
    sdof_response(acc, dt, sdof.omega(), sdof.zeta)
}

/// Absolute lateral deck displacement, velocity and acceleration for ground acceleration `acc`
/// (m/s², step `dt` s), see the module docs.
pub fn deck_motion(sdof: &Sdof, acc: &[f64], dt: f64) -> DeckMotion {
    deck_motion_with_baseline(sdof, acc, dt, None)
}

/// [`deck_motion`] with the ground velocity and displacement supplied (e.g. analytic or
/// baseline-corrected); `None` integrates a_g by the trapezoid.
pub fn deck_motion_with_baseline(
    sdof: &Sdof,
    acc: &[f64],
    dt: f64,
    ground_vel_disp: Option<(&[f64], &[f64])>,
) -> DeckMotion {
    let (u, du) = relative_response(sdof, acc, dt);
    let w = sdof.omega();
    let c = 2.0 * sdof.zeta * w;
    let k = w * w;
    let lateral_acc: Vec<f64> = u.iter().zip(&du).map(|(u, v)| -(c * v + k * u)).collect();
    let (vg, yg) = match ground_vel_disp {
        Some((v, y)) => (v.to_vec(), y.to_vec()),
        None => {
            let v = integrate(acc, dt);
            let y = integrate(&v, dt);
            (v, y)
        }
    };
    DeckMotion {
        dt,
        lateral: yg.iter().zip(&u).map(|(a, b)| a + b).collect(),
        lateral_vel: vg.iter().zip(&du).map(|(a, b)| a + b).collect(),
        lateral_acc,
        ..DeckMotion::default()
    }
}

/// The deck motion of `model` for ground acceleration `acc` (m/s², step `dt` s) on `sdof`
/// with piers of height `pier_height` (m): [`deck_motion`] for [`DeckModel::Girder`] (the same
/// samples), plus the roll θ_b = −ψ'(h) u and its rate for [`DeckModel::RailLevel`].
pub fn deck_motion_of(
    model: DeckModel,
    sdof: &Sdof,
    pier_height: f64,
    acc: &[f64],
    dt: f64,
) -> DeckMotion {
    let mut d = deck_motion(sdof, acc, dt);
    if model == DeckModel::RailLevel {
        let c = -pier_top_slope(pier_height);
        let (u, du) = relative_response(sdof, acc, dt);
        d.roll = u.iter().map(|u| c * u).collect();
        d.roll_vel = du.iter().map(|v| c * v).collect();
    }
    d
}

/// [`deck_motion_of`] for a bridge given by its frequency alone (the campaign's and
/// `simulate`'s): the pier height is that of the Table 1 bridge with the SDOF's frequency
/// ([`BridgeProperties::height_for_frequency`]); `None` if no height in 0.5..500 m gives it
/// (only asked for [`DeckModel::RailLevel`]).
pub fn table1_deck_motion(
    model: DeckModel,
    sdof: &Sdof,
    acc: &[f64],
    dt: f64,
) -> Option<DeckMotion> {
    match model {
        DeckModel::Girder => Some(deck_motion(sdof, acc, dt)),
        DeckModel::RailLevel => {
            let h = BridgeProperties::table1().height_for_frequency(sdof.freq_hz)?;
            Some(deck_motion_of(model, sdof, h, acc, dt))
        }
    }
}

/// The paper's 16 IMs of one ground motion on one bridge: the 8 of the ground motion (PGA, PGV,
/// PGD, PSA, PSV, PSD, SI, ASI) and the 8 of the absolute deck motion (PDA, PDV, PDD, ...).
/// The bridge is linear, so all 16 scale with the PGA ([`Ims::scaled`]).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Ims16 {
    /// IMs of the ground acceleration.
    pub ground: Ims,
    /// IMs of the absolute deck motion.
    pub deck: Ims,
}

/// [`Ims16`] of ground acceleration `acc` (m/s², step `dt` s) under bridge `sdof`.
pub fn ims16(sdof: &Sdof, acc: &[f64], dt: f64) -> Ims16 {
    Ims16 {
        ground: ims(acc, dt),
        deck: ims_of_deck(&deck_motion(sdof, acc, dt)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn checked_constructors_reject_bad_values() {
        assert!(Sdof::try_from_frequency(0.0, 0.05).is_err());
        assert!(Sdof::try_from_frequency(2.0, 1.0).is_err());
        assert!(Sdof::try_from_frequency(2.0, 0.05).is_ok());
        let mut p = BridgeProperties::table1();
        assert!(p.try_equivalent(-1.0).is_err());
        p.pier_inertia = f64::NAN;
        assert!(matches!(
            p.validate(),
            Err(SdofError::Property {
                name: "pier_inertia",
                ..
            })
        ));
    }

    #[test]
    fn height_for_frequency_inverts() {
        let p = BridgeProperties::table1();
        let h = p.height_for_frequency(2.9).unwrap();
        assert!((p.equivalent(h).sdof.freq_hz - 2.9).abs() < 1e-9);
    }
}
