//! The 31-DOF high-speed vehicle on moving rail oscillators (docs/METHOD.md sections 3, 4 and 6).
//!
//! * [`params`]: named parameter sets (`crh380a` default, `zhai-passenger`), JSON, embedded or
//!   read from a user's file ([`Vehicle::from_set`], [`Vehicle::from_file`]).
//! * [`elements`]: suspension elements between attachment points (small rotations): 8 primary
//!   boxes (x, y, z spring + dampers), 4 secondary (air spring x, y, z + lateral and vertical
//!   dampers), 4 yaw dampers (Maxwell: damper law in series with a spring, own internal state),
//!   2 lateral stoppers (gap then a linear or progressive spring), anti-roll bars if the set has
//!   one, dampers with a series stiffness where the set gives one.
//! * the gravitational stiffness of the preloaded vertical springs ([`model::Model::geometric`],
//!   derived in docs/METHOD.md section 3.3): the weight's moment as the bodies sway and roll.
//! * [`model`]: coordinates, masses, gravity, element assembly (47 coordinates: 31 vehicle + 16
//!   rail).
//! * [`system`]: the equations of motion for Zhai's method ([`crate::integrate`]).
//! * [`equilibrium`]: static equilibrium under gravity, [`Prepared`] (solve once, run many).
//! * [`simulate`](mod@simulate): the run driver, wheel lift, outcome, mechanism, histories (CSV).
//! * [`modes`]: linearised M, C, K and natural modes (CSV).
//! * [`sweep`]: the lateral frequency sweep (docs/METHOD.md section 3.5) and the hunting critical
//!   speed.
//! * [`simple_contact`]: a simplified coned-wheel/knife-edge-rail contact (fast, exactly
//!   conservative without creep; used by the energy test and as a fast option).
//! * [`normal_only`]: wraps any contact and keeps its normal forces (creep removed).
//!
//! The simulator is generic over `C: WheelRail` (static dispatch); the default contact is the
//! full nonlinear one, [`default_contact`] = `NonlinearContact::new(&ContactConfig::default())`.
//! Typical use:
//!
//! ```no_run
//! use generator::track::TrackParams;
//! use generator::vehicle::{default_contact, sinusoidal_deck, Prepared, SimConfig, Vehicle};
//! let c = default_contact().unwrap();
//! let p = Prepared::new(&Vehicle::default_set(), &TrackParams::default(), &c, 300.0 / 3.6).unwrap();
//! let deck = sinusoidal_deck(2.0, 2.0, 10.0, 1.0, 1e-3);
//! let r = p.run(Some(&deck), &SimConfig::default());
//! println!("{:?}: max lift {} m ({:?})", r.outcome, r.max_lift, r.mechanism);
//! ```
//!
//! A run allocates only its optional histories (reserved before the loop); [`Prepared`] is
//! `Sync` when the contact is, so one prepared vehicle serves a rayon campaign.

// Index loops over coordinates mirror the equations; iterator rewrites would obscure them.
#![allow(clippy::needless_range_loop)]

pub mod criteria;
pub mod elements;
pub mod equilibrium;
pub mod lanes;
pub mod model;
pub mod modes;
pub mod params;
pub mod simulate;
pub mod sweep;
pub mod system;

pub use equilibrium::Prepared;
pub use params::Vehicle;
pub use simulate::{Histories, Mechanism, Outcome, SimConfig, SimResult, WheelId};

use crate::bridge::deck::DeckMotion;
use crate::track::TrackParams;
use crate::wheel_rail::WheelRail;

/// Errors of the vehicle module.
#[derive(Debug, thiserror::Error)]
pub enum VehicleError {
    /// No embedded set of that name.
    #[error("unknown vehicle parameter set `{name}` (known: crh380a, zhai-passenger)")]
    UnknownSet {
        /// Requested name.
        name: String,
    },
    /// A parameter file could not be read.
    #[error("cannot read vehicle file {path}: {source}")]
    Io {
        /// File path.
        path: String,
        /// Cause.
        source: std::io::Error,
    },
    /// A parameter file is not valid JSON of the schema.
    #[error("cannot parse vehicle parameters {origin}: {source}")]
    Parse {
        /// File path or set name.
        origin: String,
        /// Cause.
        source: serde_json::Error,
    },
    /// A parameter is out of range.
    #[error("invalid vehicle parameter {field}: {reason}")]
    Invalid {
        /// Field.
        field: &'static str,
        /// Why.
        reason: &'static str,
    },
    /// Newton's method did not reach static equilibrium.
    #[error(
        "static equilibrium not reached after {iterations} iterations (residual {residual} N)"
    )]
    Equilibrium {
        /// Iterations.
        iterations: usize,
        /// Largest residual force (N).
        residual: f64,
    },
}

/// The default contact model: the full nonlinear one with the default settings of
/// docs/PARAMETERS.md section 4.5.
pub fn default_contact() -> Result<crate::contact::NonlinearContact, crate::contact::ContactError> {
    crate::contact::NonlinearContact::new(&crate::contact::ContactConfig::default())
}

/// The full nonlinear contact model with the wheel `w` (docs/PARAMETERS.md section 3.2).
pub fn contact_with_wheel(
    w: crate::contact::Wheel,
) -> Result<crate::contact::NonlinearContact, crate::contact::ContactError> {
    crate::contact::NonlinearContact::new(&crate::contact::ContactConfig::with_wheel(w))
}

/// One run: prepares the equilibrium at `cfg.speed` and simulates `deck` (convenience; for many
/// runs build a [`Prepared`] once and call [`Prepared::run`]).
pub fn simulate<C: WheelRail>(
    vehicle: &Vehicle,
    track: &TrackParams,
    contact: &C,
    deck: &DeckMotion,
    cfg: &SimConfig,
) -> Result<SimResult, VehicleError> {
    let p = Prepared::new(vehicle, track, contact, cfg.speed)?;
    Ok(p.run(Some(deck), cfg))
}

/// A sinusoidal lateral deck motion of acceleration amplitude `acc` (m/s²) at `freq` (Hz):
/// `y = A e(t) sin(w t)`, `A = acc / w²`, with a raised-cosine envelope `e` rising from 0 to 1
/// over `ramp` s (none if 0), sampled at `dt` for `duration` s; velocity and acceleration are
/// the exact derivatives. For tests, sweeps and benches.
pub fn sinusoidal_deck(acc: f64, freq: f64, duration: f64, ramp: f64, dt: f64) -> DeckMotion {
    let n = (duration / dt).round() as usize + 1;
    let w = 2.0 * std::f64::consts::PI * freq;
    let amp = acc / (w * w);
    let mut d = DeckMotion {
        dt,
        ..DeckMotion::default()
    };
    for i in 0..n {
        let t = i as f64 * dt;
        let (e, de, dde) = if t < ramp {
            let c = std::f64::consts::PI / ramp;
            (
                0.5 * (1.0 - (c * t).cos()),
                0.5 * c * (c * t).sin(),
                0.5 * c * c * (c * t).cos(),
            )
        } else {
            (1.0, 0.0, 0.0)
        };
        let (s, co) = (w * t).sin_cos();
        d.lateral.push(amp * e * s);
        d.lateral_vel.push(amp * (de * s + e * w * co));
        d.lateral_acc
            .push(amp * (dde * s + 2.0 * de * w * co - e * w * w * s));
    }
    d
}
