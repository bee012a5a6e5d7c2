//! Track irregularity synthesised from the German high-speed track spectra (docs/METHOD.md section
//! 4.3).
//!
//! The "German" spectra (ORE B176 / DB, low-disturbance level) as used throughout the
//! vehicle-track literature (e.g. Zhai, *Vehicle-Track Coupled Dynamics*, 2020, ch. 3), one-sided
//! PSDs of the spatial angular frequency Omega (rad/m):
//!
//! * vertical profile  `S_v = A_v Oc² / ((O² + Or²)(O² + Oc²))`                 (m²/(rad/m))
//! * alignment         `S_a = A_a Oc² / ((O² + Or²)(O² + Oc²))`                 (m²/(rad/m))
//! * cross level       `S_c = (A_v/b²) Oc² O² / ((O² + Or²)(O² + Oc²)(O² + Os²))` (rad²/(rad/m)), an angle
//! * gauge             `S_g = A_g Oc² O² / ((O² + Or²)(O² + Oc²)(O² + Os²))`      (m²/(rad/m))
//!
//! with, for low disturbance, `A_v = 4.032e-7`, `A_a = 2.119e-7`, `A_g = 5.32e-8` m rad,
//! `Oc = 0.8246`, `Or = 0.0206`, `Os = 0.4380` rad/m and `b = 0.75` m (half the distance
//! between the rails' contact points). High disturbance: `A_v = 1.080e-6`, `A_a = 6.125e-7`,
//! `A_g = 1.032e-7`.
//!
//! Synthesis by superposition of harmonics (Shinozuka's spectral representation):
//! `x(s) = sum_k sqrt(2 S(O_k) dO) cos(O_k s + phi_k)`, `N` frequencies equally spaced over the
//! wavelength band (default 1-120 m; 120 m covers the car-body lateral modes, about 0.6 Hz, at
//! 300 km/h), phases uniform from a ChaCha8 generator with a fixed seed, one independent set
//! per component. The variance equals `sum S dO`, the integral of the PSD over the band.
//! Rails: `z_L,R = v ± b theta_c` (theta_c the cross-level angle), `y_L,R = a ± g/2`.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// Which spectrum level.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum GermanLevel {
    /// Low disturbance (high-speed lines).
    Low,
    /// High disturbance.
    High,
}

/// Parameters of the German spectra.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct GermanSpectra {
    /// Vertical roughness coefficient A_v (m rad).
    pub a_v: f64,
    /// Alignment roughness coefficient A_a (m rad).
    pub a_a: f64,
    /// Gauge roughness coefficient A_g (m rad).
    pub a_g: f64,
    /// Cut-off frequencies Oc, Or, Os (rad/m).
    pub omega_c: f64,
    /// See `omega_c`.
    pub omega_r: f64,
    /// See `omega_c`.
    pub omega_s: f64,
    /// Half the lateral distance of the rails' contact points (m).
    pub b: f64,
}

impl GermanSpectra {
    /// The published parameter set of a level.
    pub fn new(level: GermanLevel) -> Self {
        let (a_v, a_a, a_g) = match level {
            GermanLevel::Low => (4.032e-7, 2.119e-7, 5.32e-8),
            GermanLevel::High => (1.080e-6, 6.125e-7, 1.032e-7),
        };
        GermanSpectra {
            a_v,
            a_a,
            a_g,
            omega_c: 0.8246,
            omega_r: 0.0206,
            omega_s: 0.4380,
            b: 0.75,
        }
    }

    fn base(&self, o: f64) -> f64 {
        self.omega_c.powi(2) / ((o * o + self.omega_r.powi(2)) * (o * o + self.omega_c.powi(2)))
    }

    /// Vertical-profile PSD (m²/(rad/m)).
    pub fn vertical(&self, o: f64) -> f64 {
        self.a_v * self.base(o)
    }
    /// Alignment PSD (m²/(rad/m)).
    pub fn alignment(&self, o: f64) -> f64 {
        self.a_a * self.base(o)
    }
    /// Cross-level PSD of the track's roll angle (rad²/(rad/m)).
    pub fn cross_level(&self, o: f64) -> f64 {
        self.a_v / (self.b * self.b) * self.base(o) * o * o / (o * o + self.omega_s.powi(2))
    }
    /// Gauge PSD (m²/(rad/m)).
    pub fn gauge(&self, o: f64) -> f64 {
        self.a_g * self.base(o) * o * o / (o * o + self.omega_s.powi(2))
    }
}

/// Settings of a synthesised irregularity.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct IrregularitySettings {
    /// Spectrum level.
    pub level: GermanLevel,
    /// Shortest and longest wavelength (m).
    pub wavelengths: [f64; 2],
    /// Number of harmonics per component.
    pub harmonics: usize,
    /// Seed of the phases.
    pub seed: u64,
}

impl Default for IrregularitySettings {
    fn default() -> Self {
        IrregularitySettings {
            level: GermanLevel::Low,
            wavelengths: [1.0, 120.0],
            harmonics: 2000,
            seed: 0x7ac_2022,
        }
    }
}

/// A track irregularity sampled along the track at a constant spacing.
#[derive(Debug, Clone, PartialEq)]
pub struct TrackIrregularity {
    /// Sample spacing (m).
    pub dx: f64,
    /// Vertical irregularity of the left and right rails (m, + up).
    pub z: [Vec<f64>; 2],
    /// Lateral irregularity of the left and right rails (m, + left).
    pub y: [Vec<f64>; 2],
}

/// Irregularity of both rails at one position: `[y_left, z_left, y_right, z_right]` (m).
pub type RailIrregularity = [f64; 4];

impl TrackIrregularity {
    /// Synthesise `length` metres at spacing `dx`.
    pub fn synthesise(s: &IrregularitySettings, length: f64, dx: f64) -> Self {
        let sp = GermanSpectra::new(s.level);
        let n_x = (length / dx).ceil() as usize + 1;
        let o_lo = 2.0 * PI / s.wavelengths[1];
        let o_hi = 2.0 * PI / s.wavelengths[0];
        let n = s.harmonics.max(1);
        let d_o = (o_hi - o_lo) / n as f64;
        let mut rng = ChaCha8Rng::seed_from_u64(s.seed);
        let mut component = |psd: &dyn Fn(f64) -> f64| -> Vec<f64> {
            let harmonics: Vec<(f64, f64, f64)> = (0..n)
                .map(|k| {
                    let o = o_lo + (k as f64 + 0.5) * d_o;
                    let amp = (2.0 * psd(o) * d_o).sqrt();
                    (o, amp, rng.gen_range(0.0..2.0 * PI))
                })
                .collect();
            (0..n_x)
                .map(|i| {
                    let x = i as f64 * dx;
                    harmonics
                        .iter()
                        .map(|&(o, a, p)| a * (o * x + p).cos())
                        .sum()
                })
                .collect()
        };
        let v = component(&|o| sp.vertical(o));
        let a = component(&|o| sp.alignment(o));
        let c = component(&|o| sp.cross_level(o));
        let g = component(&|o| sp.gauge(o));
        let b = sp.b;
        let zl = v.iter().zip(&c).map(|(v, c)| v + b * c).collect();
        let zr = v.iter().zip(&c).map(|(v, c)| v - b * c).collect();
        let yl = a.iter().zip(&g).map(|(a, g)| a + 0.5 * g).collect();
        let yr = a.iter().zip(&g).map(|(a, g)| a - 0.5 * g).collect();
        TrackIrregularity {
            dx,
            z: [zl, zr],
            y: [yl, yr],
        }
    }

    /// Length covered (m).
    pub fn length(&self) -> f64 {
        self.dx * (self.z[0].len().saturating_sub(1)) as f64
    }

    /// Linear interpolation at position `x` (m); zero outside the sampled length.
    pub fn at(&self, x: f64) -> RailIrregularity {
        let n = self.z[0].len();
        if n < 2 || x < 0.0 || x.is_nan() {
            return [0.0; 4];
        }
        let u = x / self.dx;
        // u >= 0 here (x >= 0, dx > 0), so truncation = floor (without the libm call)
        let i = crate::grid::index_of(u);
        if i + 1 >= n {
            return [0.0; 4];
        }
        let w = u - i as f64;
        let l = |v: &[f64]| v[i] + w * (v[i + 1] - v[i]);
        [l(&self.y[0]), l(&self.z[0]), l(&self.y[1]), l(&self.z[1])]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Integral of a PSD over the band by fine Simpson quadrature (independent of the synthesis).
    fn integral(f: impl Fn(f64) -> f64, a: f64, b: f64) -> f64 {
        let n = 20_000;
        let h = (b - a) / n as f64;
        let mut s = f(a) + f(b);
        for i in 1..n {
            s += f(a + i as f64 * h) * if i % 2 == 1 { 4.0 } else { 2.0 };
        }
        s * h / 3.0
    }

    #[test]
    fn variance_matches_the_psd_integral() {
        let s = IrregularitySettings::default();
        let t = TrackIrregularity::synthesise(&s, 6000.0, 0.5);
        let sp = GermanSpectra::new(GermanLevel::Low);
        let (lo, hi) = (2.0 * PI / 120.0, 2.0 * PI / 1.0);
        let var_v = integral(|o| sp.vertical(o), lo, hi);
        let var_c = integral(|o| sp.cross_level(o), lo, hi);
        let var_a = integral(|o| sp.alignment(o), lo, hi);
        let var_g = integral(|o| sp.gauge(o), lo, hi);
        let var = |x: &[f64]| x.iter().map(|v| v * v).sum::<f64>() / x.len() as f64;
        // mean of the two rails' vertical = v, half difference = b c
        let v: Vec<f64> = t.z[0]
            .iter()
            .zip(&t.z[1])
            .map(|(l, r)| 0.5 * (l + r))
            .collect();
        let c: Vec<f64> = t.z[0]
            .iter()
            .zip(&t.z[1])
            .map(|(l, r)| 0.5 * (l - r) / 0.75)
            .collect();
        let a: Vec<f64> = t.y[0]
            .iter()
            .zip(&t.y[1])
            .map(|(l, r)| 0.5 * (l + r))
            .collect();
        let g: Vec<f64> = t.y[0].iter().zip(&t.y[1]).map(|(l, r)| l - r).collect();
        // a 6 km sample of 120 m waves: sampling variability of a few percent is expected
        for (name, x, target) in [
            ("vertical", &v, var_v),
            ("cross", &c, var_c),
            ("alignment", &a, var_a),
            ("gauge", &g, var_g),
        ] {
            let r = var(x) / target;
            assert!(
                (0.85..1.15).contains(&r),
                "{name}: sample/target variance {r}"
            );
        }
        // the low-disturbance vertical profile has an RMS of a few millimetres
        let rms_v = var_v.sqrt();
        assert!((0.5e-3..5e-3).contains(&rms_v), "rms {rms_v}");
    }

    #[test]
    fn deterministic_and_seed_dependent() {
        let s = IrregularitySettings {
            harmonics: 200,
            ..Default::default()
        };
        let a = TrackIrregularity::synthesise(&s, 200.0, 0.5);
        let b = TrackIrregularity::synthesise(&s, 200.0, 0.5);
        assert_eq!(a, b);
        let c = TrackIrregularity::synthesise(&IrregularitySettings { seed: 1, ..s }, 200.0, 0.5);
        assert_ne!(a, c);
        let p = a.at(10.25);
        let q = a.at(10.0);
        let r = a.at(10.5);
        assert!((p[1] - 0.5 * (q[1] + r[1])).abs() < 1e-15);
        assert_eq!(a.at(1e6), [0.0; 4]);
    }

    #[test]
    fn high_level_is_rougher() {
        let lo = GermanSpectra::new(GermanLevel::Low);
        let hi = GermanSpectra::new(GermanLevel::High);
        for o in [0.1, 0.5, 1.0, 3.0] {
            assert!(hi.vertical(o) > lo.vertical(o) && hi.alignment(o) > lo.alignment(o));
        }
    }
}
