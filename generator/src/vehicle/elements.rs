//! Suspension elements between attachment points of two bodies (small rotations).
//!
//! A body with CG displacement `(y, z)` and rotations `(phi, theta, psi)` (roll, pitch, yaw)
//! moves a point at `r = (rx, ry, rz)` from its CG by `u = (0, y, z) + (phi, theta, psi) x r`:
//!
//! ```text
//! u_x = theta rz - psi ry,   u_y = y + psi rx - phi rz,   u_z = z + phi ry - theta rx
//! ```
//!
//! An element acting along the unit axis `e` at one physical point `P` (attachment `r_A` on
//! body A, `r_B` on body B, both referring to `P`) has elongation `delta = e . (u_B - u_A) =
//! G . q`, with `G` a sparse row over the generalised coordinates. Its tension `F(delta,
//! delta')` gives generalised forces `Q = -F G`; linearised, it contributes `k G G^T` to K and
//! `c G G^T` to C. Because both ends refer to the same point, rigid translations, roll about
//! the track axis and yaw leave every element unstrained. Rotational elements (the anti-roll
//! bar) use `G` on roll coordinates directly.

use super::params::{DamperCurve, MAX_KNEES};
use wide::{f64x4, CmpGt, CmpLe, CmpLt};

/// Maximum number of non-zero entries of an element's `G`.
pub const MAX_G: usize = 10;
/// Length of the padded coordinate arrays of the element loop (a power of two above `N_DOF`).
pub const PAD: usize = 64;
/// The first spare slot of the padded arrays: above every coordinate of the model
/// (`super::model::N_DOF`), room for [`MAX_G`] spare entries below [`PAD`].
pub const SPARE: usize = PAD - MAX_G;

/// Piecewise-linear, odd damper law with a fixed-size table (no heap in the time loop).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DamperLaw {
    v: [f64; MAX_KNEES],
    f: [f64; MAX_KNEES],
    n: usize,
    slope: f64,
}

impl DamperLaw {
    /// From a parameter-set curve (at most [`MAX_KNEES`] knees, checked by validation).
    pub fn from_curve(c: &DamperCurve) -> Self {
        let mut law = Self {
            v: [0.0; MAX_KNEES],
            f: [0.0; MAX_KNEES],
            n: 0,
            slope: c.slope,
        };
        for (i, k) in c.knees.iter().take(MAX_KNEES).enumerate() {
            law.v[i] = k[0];
            law.f[i] = k[1];
            law.n = i + 1;
        }
        law
    }

    /// A linear law `F = c v`.
    pub fn linear(c: f64) -> Self {
        Self {
            v: [0.0; MAX_KNEES],
            f: [0.0; MAX_KNEES],
            n: 0,
            slope: c,
        }
    }

    /// Force (N) at velocity `vel` (m/s).
    #[inline]
    pub fn force(&self, vel: f64) -> f64 {
        let a = vel.abs();
        let (mut v0, mut f0) = (0.0, 0.0);
        for i in 0..self.n {
            if a <= self.v[i] {
                let f = f0 + (self.f[i] - f0) * (a - v0) / (self.v[i] - v0);
                return f.copysign(vel);
            }
            v0 = self.v[i];
            f0 = self.f[i];
        }
        (f0 + self.slope * (a - v0)).copysign(vel)
    }

    /// Velocity (m/s) at which the damper carries force `force` (N): the inverse law.
    #[inline]
    pub fn velocity(&self, force: f64) -> f64 {
        let a = force.abs();
        let (mut v0, mut f0) = (0.0, 0.0);
        for i in 0..self.n {
            if a <= self.f[i] {
                let df = self.f[i] - f0;
                let v = if df > 0.0 {
                    v0 + (self.v[i] - v0) * (a - f0) / df
                } else {
                    v0
                };
                return v.copysign(force);
            }
            v0 = self.v[i];
            f0 = self.f[i];
        }
        (v0 + (a - f0) / self.slope).copysign(force)
    }

    /// Slope at the origin (N s/m).
    pub fn initial_slope(&self) -> f64 {
        if self.n > 0 {
            self.f[0] / self.v[0]
        } else {
            self.slope
        }
    }

    /// True when the law is identically zero.
    pub fn is_zero(&self) -> bool {
        self.n == 0 && self.slope == 0.0
    }

    /// Integral of the law from 0 to `x >= 0` (J, when the law is a spring's force against
    /// deflection): the stored energy of a spring with this characteristic.
    pub fn energy(&self, x: f64) -> f64 {
        let (mut v0, mut f0, mut e) = (0.0, 0.0, 0.0);
        for i in 0..self.n {
            if x <= self.v[i] {
                let f = f0 + (self.f[i] - f0) * (x - v0) / (self.v[i] - v0);
                return e + 0.5 * (f0 + f) * (x - v0);
            }
            e += 0.5 * (f0 + self.f[i]) * (self.v[i] - v0);
            v0 = self.v[i];
            f0 = self.f[i];
        }
        e + f0 * (x - v0) + 0.5 * self.slope * (x - v0) * (x - v0)
    }
}

/// The laws on four independent states at once, one per lane of [`f64x4`]: every lane sees
/// the IEEE operations of the scalar law in the same order (the segment of each lane chosen by
/// a mask instead of a branch), so each lane's result has the scalar result's bits.
impl DamperLaw {
    /// [`DamperLaw::force`] of each lane.
    #[inline(always)]
    pub fn force_x4(&self, vel: f64x4) -> f64x4 {
        let a = vel.abs();
        let n = self.n.min(MAX_KNEES);
        let (v0, f0) = if n > 0 {
            (self.v[n - 1], self.f[n - 1])
        } else {
            (0.0, 0.0)
        };
        let mut out = f64x4::splat(f0) + f64x4::splat(self.slope) * (a - f64x4::splat(v0));
        // the first knee a lane lies below wins: masks applied from the last knee to the first
        for i in (0..n).rev() {
            let (v0, f0) = if i > 0 {
                (self.v[i - 1], self.f[i - 1])
            } else {
                (0.0, 0.0)
            };
            let seg = f64x4::splat(f0)
                + f64x4::splat(self.f[i] - f0) * (a - f64x4::splat(v0))
                    / f64x4::splat(self.v[i] - v0);
            out = a.cmp_le(f64x4::splat(self.v[i])).blend(seg, out);
        }
        out.copysign(vel)
    }

    /// [`DamperLaw::velocity`] of each lane.
    #[inline(always)]
    pub fn velocity_x4(&self, force: f64x4) -> f64x4 {
        let a = force.abs();
        let n = self.n.min(MAX_KNEES);
        let (v0, f0) = if n > 0 {
            (self.v[n - 1], self.f[n - 1])
        } else {
            (0.0, 0.0)
        };
        let mut out = f64x4::splat(v0) + (a - f64x4::splat(f0)) / f64x4::splat(self.slope);
        for i in (0..n).rev() {
            let (v0, f0) = if i > 0 {
                (self.v[i - 1], self.f[i - 1])
            } else {
                (0.0, 0.0)
            };
            let df = self.f[i] - f0;
            let seg = if df > 0.0 {
                f64x4::splat(v0)
                    + f64x4::splat(self.v[i] - v0) * (a - f64x4::splat(f0)) / f64x4::splat(df)
            } else {
                f64x4::splat(v0)
            };
            out = a.cmp_le(f64x4::splat(self.f[i])).blend(seg, out);
        }
        out.copysign(force)
    }
}

/// [`gap_force`] of each lane.
#[inline(always)]
pub fn gap_force_x4(d: f64x4, gap: f64, spring: &DamperLaw) -> f64x4 {
    let above = spring.force_x4(d - f64x4::splat(gap));
    let below = spring.force_x4(d + f64x4::splat(gap));
    let inner = d.cmp_lt(f64x4::splat(-gap)).blend(below, f64x4::ZERO);
    d.cmp_gt(f64x4::splat(gap)).blend(above, inner)
}

/// Constitutive law of an element; tension `F` as a function of elongation and rate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Law {
    /// `F = preload + k delta + damper(delta')` (parallel spring and damper).
    KelvinVoigt {
        /// Stiffness (N/m or N m/rad).
        k: f64,
        /// Static tension at `delta = 0` (N; negative in compression).
        preload: f64,
        /// Parallel damper.
        damper: DamperLaw,
    },
    /// Spring `k_s` in series with a damper; internal state `s` = damper stroke:
    /// `F = k_s (delta - s)`, `s' = damper^-1(F)`.
    Maxwell {
        /// Series stiffness (N/m).
        k_series: f64,
        /// Damper law.
        damper: DamperLaw,
        /// Index of the internal state.
        state: usize,
    },
    /// Free gap then a spring: `F = spring(delta - gap)` for `delta > gap`,
    /// `spring(delta + gap)` for `delta < -gap`, else 0; `spring` is odd and piecewise linear
    /// (a linear stopper is `k` times the deflection beyond the gap).
    Gap {
        /// Free gap (m).
        gap: f64,
        /// Force against the deflection beyond the gap (the same table type as a damper law,
        /// with deflection in place of velocity).
        spring: DamperLaw,
    },
}

/// What an element is, for diagnostics and for the stopper force output.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// Primary suspension of an axle box.
    Primary,
    /// Secondary (air spring and its dampers).
    Secondary,
    /// Yaw damper.
    YawDamper,
    /// Lateral stopper of bogie `0` or `1`.
    Stopper(usize),
    /// Anti-roll bar.
    AntiRoll,
}

/// Tension of the stopper law at elongation `d`: `spring(d - gap)` beyond `gap`,
/// `spring(d + gap)` below `-gap`, zero within the free play.
#[inline]
pub fn gap_force(d: f64, gap: f64, spring: &DamperLaw) -> f64 {
    if d > gap {
        spring.force(d - gap)
    } else if d < -gap {
        spring.force(d + gap)
    } else {
        0.0
    }
}

/// One element: sparse row `G` and a law.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Element {
    idx: [u16; MAX_G],
    g: [f64; MAX_G],
    n: usize,
    /// Constitutive law.
    pub law: Law,
    /// What it is.
    pub kind: Kind,
}

impl Element {
    /// An element with no coordinates yet.
    pub fn new(law: Law, kind: Kind) -> Self {
        Self {
            // entries not yet used point at spare slots (see `elongation_fixed`)
            idx: std::array::from_fn(|i| (SPARE + i) as u16),
            g: [0.0; MAX_G],
            n: 0,
            law,
            kind,
        }
    }

    /// Adds `coef` to the entry of `G` for coordinate `dof` (merging duplicates, dropping zeros
    /// at the end is not needed).
    pub fn add(&mut self, dof: usize, coef: f64) {
        if coef == 0.0 {
            return;
        }
        for i in 0..self.n {
            if self.idx[i] as usize == dof {
                self.g[i] += coef;
                return;
            }
        }
        assert!(self.n < MAX_G, "element row too long");
        self.idx[self.n] = dof as u16;
        self.g[self.n] = coef;
        self.n += 1;
    }

    /// The non-zero entries of `G` as `(dof, coefficient)`.
    pub fn row(&self) -> impl Iterator<Item = (usize, f64)> + '_ {
        (0..self.n).map(|i| (self.idx[i] as usize, self.g[i]))
    }

    /// Elongation `G . x` and its rate `G . v`.
    #[inline]
    pub fn elongation(&self, x: &[f64], v: &[f64]) -> (f64, f64) {
        let (mut d, mut dv) = (0.0, 0.0);
        for i in 0..self.n {
            let j = self.idx[i] as usize;
            d += self.g[i] * x[j];
            dv += self.g[i] * v[j];
        }
        (d, dv)
    }

    /// Number of entries of `G`.
    pub fn len(&self) -> usize {
        self.n
    }

    /// True when `G` has no entry.
    pub fn is_empty(&self) -> bool {
        self.n == 0
    }

    /// Elongation and rate `(G . x, G . v)` from the padded pairs `xv[j] = [x_j, v_j]` (index
    /// masked, so no bounds checks), over the first `W >= len()` entries: a fixed count that the
    /// compiler unrolls into straight-line code, with no loop branch that depends on the
    /// element. The entries past the row's own have coefficient 0 and point at spare slots,
    /// which are zero in `xv`: each adds `+0` to a sum that started at `+0` and so is never
    /// `-0`, which leaves its bits unchanged, so the result is that of [`Element::elongation`].
    #[inline(always)]
    pub fn elongation_fixed<const W: usize>(&self, xv: &[[f64; 2]; PAD]) -> (f64, f64) {
        const { assert!(W <= MAX_G) };
        debug_assert!(self.n <= W);
        let (mut d, mut dv) = (0.0, 0.0);
        for i in 0..W {
            let p = xv[usize::from(self.idx[i]) & (PAD - 1)];
            d += self.g[i] * p[0];
            dv += self.g[i] * p[1];
        }
        (d, dv)
    }

    /// Adds `-F G` to the padded generalised forces `q` (index masked), over the first
    /// `W >= len()` entries; the spare entries add to spare slots of `q`, which the caller
    /// never reads.
    #[inline(always)]
    pub fn apply_fixed<const W: usize>(&self, f: f64, q: &mut [f64; PAD]) {
        const { assert!(W <= MAX_G) };
        for i in 0..W {
            q[usize::from(self.idx[i]) & (PAD - 1)] -= f * self.g[i];
        }
    }

    /// Elastic tension (N) at elongation `d`, ignoring dampers and internal states (exact for
    /// the stopper and springs; zero for a Maxwell element).
    #[inline]
    pub fn static_tension(&self, d: f64) -> f64 {
        match self.law {
            Law::KelvinVoigt { k, preload, .. } => preload + k * d,
            Law::Maxwell { .. } => 0.0,
            Law::Gap { gap, spring } => gap_force(d, gap, &spring),
        }
    }

    /// Tension (N) at elongation `d`, rate `dv`, internal states `s`; writes the rate of its
    /// internal state (if any) to `sdot`.
    #[inline(always)]
    pub fn tension(&self, d: f64, dv: f64, s: &[f64], sdot: &mut [f64]) -> f64 {
        match self.law {
            Law::KelvinVoigt { k, preload, damper } => preload + k * d + damper.force(dv),
            Law::Maxwell {
                k_series,
                damper,
                state,
            } => {
                let f = k_series * (d - s[state]);
                sdot[state] = damper.velocity(f);
                f
            }
            Law::Gap { gap, spring } => gap_force(d, gap, &spring),
        }
    }

    /// Stored elastic energy (J) at elongation `d` and internal states `s` (preload included:
    /// `preload d + k d²/2`).
    pub fn energy(&self, d: f64, s: &[f64]) -> f64 {
        match self.law {
            Law::KelvinVoigt { k, preload, .. } => preload * d + 0.5 * k * d * d,
            Law::Maxwell {
                k_series, state, ..
            } => 0.5 * k_series * (d - s[state]).powi(2),
            Law::Gap { gap, spring } => spring.energy((d.abs() - gap).max(0.0)),
        }
    }

    /// Linearised stiffness and damping about `delta = 0` (a Maxwell element is represented
    /// by its damper's initial slope, its low-frequency limit; a gap element by zero).
    pub fn linear_kc(&self) -> (f64, f64) {
        match self.law {
            Law::KelvinVoigt { k, damper, .. } => (k, damper.initial_slope()),
            Law::Maxwell { damper, .. } => (0.0, damper.initial_slope()),
            Law::Gap { gap, spring } => (
                if gap > 0.0 {
                    0.0
                } else {
                    spring.initial_slope()
                },
                0.0,
            ),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A row of six entries at fixed widths from 6 to MAX_G, against the row's own sum and
    /// forces: the spare entries leave the bits, signed zeros included.
    #[test]
    fn fixed_width_rows_sum_as_the_row_itself() {
        let mut el = Element::new(
            Law::Gap {
                gap: 0.0,
                spring: DamperLaw::linear(1.0),
            },
            Kind::Secondary,
        );
        for (j, g) in [
            (3, 0.5),
            (0, -1.25),
            (7, 2.0),
            (12, -0.75),
            (20, 1.0),
            (46, -3.0),
        ] {
            el.add(j, g);
        }
        assert_eq!(el.len(), 6);
        let mut xv = [[0.0; 2]; PAD];
        let mut x = [0.0; 47];
        let mut v = [0.0; 47];
        for trial in 0..4 {
            for j in 0..47 {
                let t = (trial * 47 + j) as f64;
                x[j] = match trial {
                    0 => -0.0,
                    1 => 0.0,
                    _ => (t * 0.37).sin() * 1e-3,
                };
                v[j] = if trial == 0 { 0.0 } else { -x[j] };
                xv[j] = [x[j], v[j]];
            }
            let want = el.elongation(&x, &v);
            let bits = |(a, b): (f64, f64)| (a.to_bits(), b.to_bits());
            assert_eq!(bits(el.elongation_fixed::<6>(&xv)), bits(want));
            assert_eq!(bits(el.elongation_fixed::<8>(&xv)), bits(want));
            assert_eq!(bits(el.elongation_fixed::<MAX_G>(&xv)), bits(want));
            let mut q = [1.0; PAD];
            el.apply_fixed::<MAX_G>(2.0, &mut q);
            for j in 0..47 {
                let g = el.row().find(|r| r.0 == j).map_or(0.0, |r| r.1);
                assert_eq!(q[j].to_bits(), (1.0 - 2.0 * g).to_bits(), "slot {j}");
            }
        }
    }

    #[test]
    fn yaw_damper_law_and_inverse() {
        // Set B yaw damper: 2.4525 MN s/m up to 9.81 kN (0.004 m/s), then 49.95 kN s/m.
        let law = DamperLaw::from_curve(&DamperCurve {
            knees: vec![[0.004, 9810.0]],
            slope: 49.95e3,
        });
        assert!((law.force(0.002) - 4905.0).abs() < 1e-9);
        assert!((law.force(-0.104) + (9810.0 + 49.95e3 * 0.1)).abs() < 1e-9);
        for &f in &[-20e3, -9810.0, -100.0, 0.0, 5000.0, 15e3] {
            assert!((law.force(law.velocity(f)) - f).abs() < 1e-9);
        }
    }

    #[test]
    fn gap_element_engages_beyond_gap() {
        let e = Element::new(
            Law::Gap {
                gap: 0.04,
                spring: DamperLaw::linear(5e6),
            },
            Kind::Stopper(0),
        );
        let mut sd = [0.0; 0];
        assert_eq!(e.tension(0.039, 0.0, &[], &mut sd), 0.0);
        assert!((e.tension(0.05, 0.0, &[], &mut sd) - 5e4).abs() < 1e-9);
        assert!((e.tension(-0.05, 0.0, &[], &mut sd) + 5e4).abs() < 1e-9);
    }
}
