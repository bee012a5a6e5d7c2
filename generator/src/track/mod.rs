//! Moving rail oscillators (Rayleigh-Ritz on a Winkler foundation) based on the deck.
//!
//! Under each wheel the rail head is one 2-DOF oscillator (lateral, vertical) that travels with
//! the wheel (docs/METHOD.md section 4.1, docs/PARAMETERS.md section 2.3). With the static
//! deflection shape of an Euler beam on a Winkler foundation,
//! `phi(x) = exp(-beta|x|)(cos beta x + sin beta|x|)`, `beta = (k / (4 E I))^(1/4)`, the
//! generalised coefficients per direction are
//!
//! ```text
//! M_r = 3 m_r / (2 beta)     K_r = 2 k / beta     C_r = 3 c / (2 beta)
//! ```
//!
//! with `m_r` the rail mass per metre (kg/m), `k = K_pad / a`, `c = C_pad / a` the smeared
//! foundation (N/m², N s/m²). The equation of motion (paper eq. 2-3) is
//!
//! ```text
//! M_r Y_r'' + C_r Y_r' + K_r Y_r = F_rw + F_rb,     F_rb = K_r Y_d + C_r Y_d'
//! ```
//!
//! i.e. spring and damper act on the displacement relative to the deck beneath the wheel. The
//! deck-to-rail relation (paper eq. 5) is kept general in [`rail_base`]:
//! `Y_d = Y_b - H_r theta_b`, `Z_d^L = Z_b + L_r theta_b`, `Z_d^R = Z_b - L_r theta_b`.
//! The convected-shape stiffness reduction `m_r beta v^2` (0.4-1.4 % at 300 km/h) is neglected.

pub mod irregularity;

use crate::bridge::deck::DeckPose;
use crate::wheel_rail::Side;

/// Track parameters: rail (CHN60) and fasteners (docs/PARAMETERS.md sections 2.1 and 2.2; SI
/// units).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct TrackParams {
    /// Young's modulus of the rail E (Pa).
    pub e: f64,
    /// Second moment for vertical bending I_y (m⁴).
    pub i_vertical: f64,
    /// Second moment for lateral bending I_z (m⁴).
    pub i_lateral: f64,
    /// Rail mass per metre m_r (kg/m).
    pub mass_per_m: f64,
    /// Vertical fastener stiffness per fastener (N/m).
    pub k_vertical: f64,
    /// Vertical fastener damping per fastener (N s/m).
    pub c_vertical: f64,
    /// Lateral fastener stiffness per fastener (N/m).
    pub k_lateral: f64,
    /// Lateral fastener damping per fastener (N s/m).
    pub c_lateral: f64,
    /// Fastener spacing a (m).
    pub spacing: f64,
    /// Height of the rail top above the deck's roll centre H_r (m), eq. 5.
    pub h_r: f64,
    /// Half lateral distance of the rails L_r (m), eq. 5.
    pub l_r: f64,
    /// When true the rail head moves rigidly with its base (no rail DOF dynamics).
    pub rigid: bool,
}

impl Default for TrackParams {
    /// CHN60 on the recommended fasteners: E = 2.059e11 Pa, I_y = 3.217e-5 m⁴,
    /// I_z = 5.24e-6 m⁴, m_r = 60.64 kg/m, 60 MN/m & 50 kN s/m vertical, 30 MN/m & 50 kN s/m
    /// lateral, every 0.6 m; H_r = 0 (rail top at the deck reference), L_r = 0.7175 m.
    fn default() -> Self {
        Self {
            e: 2.059e11,
            i_vertical: 3.217e-5,
            i_lateral: 5.24e-6,
            mass_per_m: 60.64,
            k_vertical: 60e6,
            c_vertical: 50e3,
            k_lateral: 30e6,
            c_lateral: 50e3,
            spacing: 0.6,
            h_r: 0.0,
            l_r: 0.7175,
            rigid: false,
        }
    }
}

/// Generalised coefficients of one direction of a moving rail oscillator.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Oscillator {
    /// Wavenumber beta = (k/(4EI))^(1/4) (1/m).
    pub beta: f64,
    /// Mass M_r = 3 m_r/(2 beta) (kg).
    pub m: f64,
    /// Stiffness K_r = 2k/beta (N/m).
    pub k: f64,
    /// Damping C_r = 3c/(2 beta) (N s/m).
    pub c: f64,
}

impl Oscillator {
    /// Rayleigh-Ritz coefficients for rail mass `m_r` (kg/m), bending stiffness `ei` (N m²) and
    /// foundation `k` (N/m²), `c` (N s/m²) per unit length.
    pub fn rayleigh_ritz(m_r: f64, ei: f64, k: f64, c: f64) -> Self {
        let beta = (k / (4.0 * ei)).powf(0.25);
        Self {
            beta,
            m: 1.5 * m_r / beta,
            k: 2.0 * k / beta,
            c: 1.5 * c / beta,
        }
    }

    /// Natural frequency sqrt(K/M) / 2 pi (Hz).
    pub fn frequency(&self) -> f64 {
        (self.k / self.m).sqrt() / (2.0 * std::f64::consts::PI)
    }

    /// Acceleration `(F_rw - C (v - v_b) - K (x - x_b)) / M` (m/s²) of the rail head at `x`, `v`
    /// on a base at `x_b`, `v_b` under the wheel force `f_rw` (N).
    #[inline]
    pub fn acceleration(&self, x: f64, v: f64, x_b: f64, v_b: f64, f_rw: f64) -> f64 {
        (f_rw - self.c * (v - v_b) - self.k * (x - x_b)) / self.m
    }
}

/// The lateral and vertical oscillators of one rail head.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RailOscillators {
    /// Lateral direction (lateral bending I_z, lateral pad).
    pub lateral: Oscillator,
    /// Vertical direction (vertical bending I_y, vertical pad).
    pub vertical: Oscillator,
}

impl TrackParams {
    /// The two oscillators of these track parameters.
    pub fn oscillators(&self) -> RailOscillators {
        let a = self.spacing;
        RailOscillators {
            lateral: Oscillator::rayleigh_ritz(
                self.mass_per_m,
                self.e * self.i_lateral,
                self.k_lateral / a,
                self.c_lateral / a,
            ),
            vertical: Oscillator::rayleigh_ritz(
                self.mass_per_m,
                self.e * self.i_vertical,
                self.k_vertical / a,
                self.c_vertical / a,
            ),
        }
    }

    /// The same track with the fastener damping removed (for energy checks).
    pub fn without_damping(mut self) -> Self {
        self.c_lateral = 0.0;
        self.c_vertical = 0.0;
        self
    }
}

/// Base of one rail: `(Y_d, Z_d, Y_d', Z_d')` (m, m/s) from the deck pose by paper eq. 5:
/// `Y_d = Y_b - H_r theta_b`, `Z_d = Z_b ± L_r theta_b` (+ for the left rail).
#[inline]
pub fn rail_base(track: &TrackParams, deck: &DeckPose, side: Side) -> [f64; 4] {
    let s = side.sign();
    [
        deck.y - track.h_r * deck.theta,
        deck.z + s * track.l_r * deck.theta,
        deck.vy - track.h_r * deck.vtheta,
        deck.vz + s * track.l_r * deck.vtheta,
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn coefficients_match_parameters_table() {
        // docs/PARAMETERS.md section 2.3 table (derived there by hand): vertical beta 1.394, m 65.3
        // kg, k 1.435e8 N/m, c 8.97e4 N s/m, 236 Hz; lateral 1.845, 49.3, 5.42e7, 6.78e4, 167 Hz.
        let o = TrackParams::default().oscillators();
        let rel = |a: f64, b: f64| (a - b).abs() / b;
        assert!(rel(o.vertical.beta, 1.394) < 2e-3);
        assert!(rel(o.vertical.m, 65.3) < 2e-3);
        assert!(rel(o.vertical.k, 1.435e8) < 2e-3);
        assert!(rel(o.vertical.c, 8.97e4) < 2e-3);
        assert!(rel(o.vertical.frequency(), 236.0) < 5e-3);
        assert!(rel(o.lateral.beta, 1.845) < 2e-3);
        assert!(rel(o.lateral.m, 49.3) < 2e-3);
        assert!(rel(o.lateral.k, 5.42e7) < 2e-3);
        assert!(rel(o.lateral.c, 6.78e4) < 2e-3);
        assert!(rel(o.lateral.frequency(), 167.0) < 5e-3);
    }

    #[test]
    fn static_deflection_is_beam_on_winkler_solution() {
        // Exact static deflection of an infinite beam on a Winkler foundation: P beta / (2k).
        let t = TrackParams::default();
        let o = t.oscillators();
        let p = 70e3;
        let k = t.k_vertical / t.spacing;
        let exact = p * o.vertical.beta / (2.0 * k);
        assert!((p / o.vertical.k - exact).abs() < 1e-12);
        assert!((exact - 0.49e-3).abs() < 0.01e-3);
    }

    #[test]
    fn rail_base_follows_eq5() {
        let t = TrackParams {
            h_r: 1.2,
            ..TrackParams::default()
        };
        let d = DeckPose {
            y: 0.01,
            z: 0.002,
            theta: 0.001,
            vy: 0.1,
            vz: 0.0,
            vtheta: 0.01,
        };
        let l = rail_base(&t, &d, Side::Left);
        let r = rail_base(&t, &d, Side::Right);
        assert!((l[0] - (0.01 - 1.2 * 0.001)).abs() < 1e-15);
        assert!((l[1] - (0.002 + 0.7175 * 0.001)).abs() < 1e-15);
        assert!((r[1] - (0.002 - 0.7175 * 0.001)).abs() < 1e-15);
        assert!((r[2] - (0.1 - 1.2 * 0.01)).abs() < 1e-15);
        // SDOF bridge: both rails move laterally with the deck.
        let d = DeckPose {
            y: 0.03,
            vy: 0.2,
            ..DeckPose::default()
        };
        assert_eq!(rail_base(&t, &d, Side::Left), [0.03, 0.0, 0.2, 0.0]);
        assert_eq!(rail_base(&t, &d, Side::Right), [0.03, 0.0, 0.2, 0.0]);
    }
}
