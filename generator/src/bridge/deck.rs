//! Sampled motions shared between modules: the absolute deck motion beneath the track.

/// Absolute motion of the deck (track base) at a constant time step, the input of the rail
/// oscillators (paper eq. 2-5). Lateral components (girder axis) are always present; the roll
/// is empty for the paper's pure-lateral SDOF deck and filled for the rail-level deck
/// ([`crate::bridge::DeckModel`]), the rails then following it by eq. 5
/// ([`crate::track::rail_base`]).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct DeckMotion {
    /// Time step (s).
    pub dt: f64,
    /// Absolute lateral displacement Y_d (m, + left).
    pub lateral: Vec<f64>,
    /// Absolute lateral velocity (m/s).
    pub lateral_vel: Vec<f64>,
    /// Absolute lateral acceleration (m/s²).
    pub lateral_acc: Vec<f64>,
    /// Roll θ_b of the girder (rad, sign of [`DeckPose`]); empty: no roll.
    pub roll: Vec<f64>,
    /// Roll rate (rad/s), as long as `roll`.
    pub roll_vel: Vec<f64>,
}

/// Deck values at one instant: lateral displacement, velocity, acceleration, roll and roll
/// rate.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct DeckSample {
    /// Lateral displacement (m).
    pub y: f64,
    /// Lateral velocity (m/s).
    pub vy: f64,
    /// Lateral acceleration (m/s²).
    pub ay: f64,
    /// Roll (rad).
    pub theta: f64,
    /// Roll rate (rad/s).
    pub vtheta: f64,
}

impl DeckMotion {
    /// Duration covered by the samples (s).
    pub fn duration(&self) -> f64 {
        self.dt * (self.lateral.len().saturating_sub(1)) as f64
    }

    /// Linear interpolation at time `t` (s); zero before the start, the last value held after
    /// the end for displacement and roll, zero rates and acceleration after the end. Without
    /// roll samples the roll is exactly zero (the lateral values do not depend on it).
    #[inline]
    pub fn at(&self, t: f64) -> DeckSample {
        let n = self.lateral.len();
        if n == 0 || t < 0.0 || self.dt.is_nan() || self.dt <= 0.0 {
            return DeckSample::default();
        }
        let x = t / self.dt;
        // x >= 0 here, so truncation = floor (without the libm call)
        let i = crate::grid::index_of(x);
        if i + 1 >= n {
            return DeckSample {
                y: self.lateral[n - 1],
                theta: self.roll.last().copied().unwrap_or(0.0),
                ..DeckSample::default()
            };
        }
        let w = x - i as f64;
        let lerp = |v: &[f64]| v[i] + w * (v[i + 1] - v[i]);
        let (theta, vtheta) = if self.roll.len() == n && self.roll_vel.len() == n {
            (lerp(&self.roll), lerp(&self.roll_vel))
        } else {
            (0.0, 0.0)
        };
        DeckSample {
            y: lerp(&self.lateral),
            vy: lerp(&self.lateral_vel),
            ay: lerp(&self.lateral_acc),
            theta,
            vtheta,
        }
    }
}

/// Motion of the deck beneath the track: lateral `Y_b`, vertical `Z_b`, roll `theta_b` and their
/// rates (m, rad, m/s, rad/s). The SDOF's girder deck fills only the lateral components, its
/// rail-level deck the roll too ([`crate::bridge::DeckModel`]); the finite-element bridge all.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct DeckPose {
    /// Lateral displacement Y_b (m).
    pub y: f64,
    /// Vertical displacement Z_b (m).
    pub z: f64,
    /// Roll theta_b (rad).
    pub theta: f64,
    /// Lateral velocity (m/s).
    pub vy: f64,
    /// Vertical velocity (m/s).
    pub vz: f64,
    /// Roll rate (rad/s).
    pub vtheta: f64,
}

/// The seam between a bridge and the vehicle: the absolute pose of the deck beneath the track
/// at a distance along the track and a time. The decoupled deck ([`DeckMotion`], the same pose
/// under every wheel), the finite-element deck of the coupled train-bridge model
/// ([`crate::vbi::FemDeck`]) and the deck at rest ([`AtRest`]) implement it.
pub trait DeckSource {
    /// Absolute deck pose at `x` (m along the track) and time `t` (s).
    fn pose(&self, x: f64, t: f64) -> DeckPose;

    /// Whether the pose is the same at every `x` (a deck that moves as a whole): the vehicle
    /// then evaluates it once per evaluation instead of once per wheelset.
    fn uniform(&self) -> bool {
        false
    }
}

impl DeckSource for DeckMotion {
    /// The decoupled deck's lateral motion and roll at `t` (the same at every `x`).
    #[inline]
    fn pose(&self, _x: f64, t: f64) -> DeckPose {
        let s = self.at(t);
        DeckPose {
            y: s.y,
            vy: s.vy,
            theta: s.theta,
            vtheta: s.vtheta,
            ..DeckPose::default()
        }
    }

    fn uniform(&self) -> bool {
        true
    }
}

impl<T: DeckSource + ?Sized> DeckSource for &T {
    #[inline]
    fn pose(&self, x: f64, t: f64) -> DeckPose {
        (**self).pose(x, t)
    }

    fn uniform(&self) -> bool {
        (**self).uniform()
    }
}

/// An optional deck: none is the deck at rest.
impl<T: DeckSource> DeckSource for Option<T> {
    #[inline]
    fn pose(&self, x: f64, t: f64) -> DeckPose {
        match self {
            Some(d) => d.pose(x, t),
            None => DeckPose::default(),
        }
    }

    fn uniform(&self) -> bool {
        self.as_ref().is_none_or(|d| d.uniform())
    }
}

/// A deck that does not move (the track on rigid ground).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct AtRest;

impl DeckSource for AtRest {
    #[inline]
    fn pose(&self, _x: f64, _t: f64) -> DeckPose {
        DeckPose::default()
    }

    fn uniform(&self) -> bool {
        true
    }
}

/// The intensity measures ([`crate::spectra::ims_deck`]) of a deck's lateral motion.
pub fn ims_of_deck(deck: &DeckMotion) -> crate::spectra::Ims {
    crate::spectra::ims_deck(&deck.lateral_acc, &deck.lateral_vel, &deck.lateral, deck.dt)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn interpolates_linearly_and_holds_after_end() {
        let m = DeckMotion {
            dt: 0.1,
            lateral: vec![0.0, 1.0, 3.0],
            lateral_vel: vec![10.0, 20.0, 0.0],
            lateral_acc: vec![0.0, 0.0, 0.0],
            ..DeckMotion::default()
        };
        let s = m.at(0.15);
        assert!((s.y - 2.0).abs() < 1e-12);
        assert!((s.vy - 10.0).abs() < 1e-12);
        assert_eq!(m.at(5.0).y, 3.0);
        assert_eq!(m.at(-1.0).y, 0.0);
        assert!((m.duration() - 0.2).abs() < 1e-12);
        assert_eq!((s.theta, s.vtheta), (0.0, 0.0));
        let r = DeckMotion {
            roll: vec![0.0, -2e-3, 4e-3],
            roll_vel: vec![0.0, 1e-2, 0.0],
            ..m.clone()
        };
        let s = r.at(0.15);
        assert!((s.theta - 1e-3).abs() < 1e-15);
        assert!((s.vtheta - 5e-3).abs() < 1e-15);
        assert_eq!(r.at(5.0).theta, 4e-3);
        // the roll does not change the lateral values
        assert_eq!((r.at(0.15).y, r.at(0.15).vy), (m.at(0.15).y, m.at(0.15).vy));
    }
}
