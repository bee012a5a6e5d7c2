//! Tangential contact: Kalker's linear creep coefficients and Shen-Hedrick-Elkins saturation.
//!
//! * Kalker (1967), docs/PARAMETERS.md section 4.3: `Fx = -G a b C11 xi_x`,
//!   `Fy = -G a b C22 xi_y - G (ab)^(3/2) C23 xi_sp`,
//!   `Mz = G (ab)^(3/2) C23 xi_y - G (ab)² C33 xi_sp`, `a` along the rolling direction, `G` the
//!   combined shear modulus (Pa). The creepages are those of the wheel relative to the rail in a
//!   right-handed contact frame (rolling direction, lateral, normal into the wheel); forces and
//!   moment act on the wheel. The table (columns nu = 0, 0.25, 0.5) is interpolated quadratically
//!   in nu and linearly in the table abscissa (uniform steps of 0.1 in `a/b - 1` for `a <= b` and
//!   `1 - b/a` for `a > b`); outside `a/b in [0.1, 10]` the end rows are used.
//! * Shen-Hedrick-Elkins (docs/METHOD.md section 5.5, docs/PARAMETERS.md section 4.4):
//!   `F = hypot(Fx, Fy)`, `beta = F/(mu N)`, `F' = mu N (beta - beta²/3 + beta³/27)` for
//!   `beta <= 3`, else `mu N`; `Fx, Fy, Mz` scaled by `F'/F` (the Zhai-convention variant that also
//!   scales the spin moment).

use crate::real::Real;

/// Kalker's table rows: a/b 0.1..1.0 then b/a 0.9..0.1; per row C11, C22, C23, C33 at nu = 0,
/// 0.25, 0.5 (docs/PARAMETERS.md section 4.3, from OpenVSD `WRcontForce.cpp`).
#[allow(clippy::approx_constant)] // tabulated values, not pi
const KALKER: [[[f64; 3]; 4]; 19] = [
    [
        [2.51, 3.31, 4.85],
        [2.51, 2.52, 2.53],
        [0.334, 0.473, 0.731],
        [6.42, 8.28, 11.7],
    ],
    [
        [2.59, 3.37, 4.81],
        [2.59, 2.63, 2.66],
        [0.483, 0.603, 0.809],
        [3.46, 4.27, 5.66],
    ],
    [
        [2.68, 3.44, 4.80],
        [2.68, 2.75, 2.81],
        [0.607, 0.715, 0.889],
        [2.49, 2.96, 3.72],
    ],
    [
        [2.78, 3.53, 4.82],
        [2.78, 2.88, 2.98],
        [0.720, 0.823, 0.977],
        [2.02, 2.32, 2.77],
    ],
    [
        [2.88, 3.62, 4.83],
        [2.88, 3.01, 3.14],
        [0.827, 0.929, 1.07],
        [1.74, 1.93, 2.22],
    ],
    [
        [2.98, 3.72, 4.91],
        [2.98, 3.14, 3.31],
        [0.930, 1.03, 1.18],
        [1.56, 1.68, 1.86],
    ],
    [
        [3.09, 3.81, 4.97],
        [3.09, 3.28, 3.48],
        [1.03, 1.14, 1.29],
        [1.43, 1.50, 1.60],
    ],
    [
        [3.19, 3.91, 5.05],
        [3.19, 3.41, 3.65],
        [1.13, 1.25, 1.40],
        [1.34, 1.37, 1.42],
    ],
    [
        [3.29, 4.01, 5.12],
        [3.29, 3.54, 3.82],
        [1.23, 1.36, 1.51],
        [1.27, 1.27, 1.27],
    ],
    [
        [3.40, 4.12, 5.20],
        [3.40, 3.67, 3.98],
        [1.33, 1.47, 1.63],
        [1.21, 1.19, 1.16],
    ],
    [
        [3.51, 4.22, 5.30],
        [3.51, 3.81, 4.16],
        [1.44, 1.57, 1.77],
        [1.16, 1.11, 1.06],
    ],
    [
        [3.65, 4.36, 5.42],
        [3.65, 3.99, 4.39],
        [1.58, 1.75, 1.94],
        [1.10, 1.04, 0.954],
    ],
    [
        [3.82, 4.54, 5.58],
        [3.82, 4.21, 4.67],
        [1.76, 1.95, 2.18],
        [1.05, 0.965, 0.852],
    ],
    [
        [4.06, 4.78, 5.80],
        [4.06, 4.50, 5.04],
        [2.01, 2.23, 2.50],
        [1.01, 0.892, 0.751],
    ],
    [
        [4.37, 5.10, 6.11],
        [4.37, 4.90, 5.56],
        [2.35, 2.62, 2.96],
        [0.958, 0.819, 0.650],
    ],
    [
        [4.84, 5.57, 6.57],
        [4.84, 5.48, 6.31],
        [2.88, 3.24, 3.70],
        [0.912, 0.747, 0.549],
    ],
    [
        [5.57, 6.34, 7.34],
        [5.57, 6.40, 7.51],
        [3.79, 4.32, 5.01],
        [0.868, 0.674, 0.446],
    ],
    [
        [6.96, 7.78, 8.82],
        [6.96, 8.14, 9.79],
        [5.72, 6.63, 7.89],
        [0.828, 0.601, 0.341],
    ],
    [
        [10.7, 11.7, 12.9],
        [10.7, 12.8, 16.0],
        [12.2, 14.6, 18.0],
        [0.795, 0.526, 0.228],
    ],
];

/// Kalker's coefficients at one Poisson's ratio, ready for interpolation in `a/b`.
#[derive(Debug, Clone, PartialEq)]
pub struct Kalker {
    rows: [[f64; 4]; 19],
}

impl Kalker {
    /// Coefficients at Poisson's ratio `nu` (quadratic Lagrange interpolation through the
    /// nu = 0, 0.25, 0.5 columns).
    pub fn new(nu: f64) -> Self {
        let l0 = (nu - 0.25) * (nu - 0.5) / ((0.0 - 0.25) * (0.0 - 0.5));
        let l1 = (nu - 0.0) * (nu - 0.5) / ((0.25 - 0.0) * (0.25 - 0.5));
        let l2 = (nu - 0.0) * (nu - 0.25) / ((0.5 - 0.0) * (0.5 - 0.25));
        let mut rows = [[0.0; 4]; 19];
        for (r, row) in rows.iter_mut().enumerate() {
            for (c, v) in row.iter_mut().enumerate() {
                let k = KALKER[r][c];
                *v = l0 * k[0] + l1 * k[1] + l2 * k[2];
            }
        }
        Kalker { rows }
    }

    /// `[C11, C22, C23, C33]` for semi-axes `a` (rolling direction) and `b`.
    pub fn coefficients(&self, a: f64, b: f64) -> [f64; 4] {
        // abscissa w: row index 0..18 maps to a/b = 0.1..1.0 (w = 10 a/b - 1) and
        // b/a = 0.9..0.1 (w = 19 - 10 b/a).
        let w = if a <= b {
            10.0 * a / b - 1.0
        } else {
            19.0 - 10.0 * b / a
        };
        let w = w.clamp(0.0, 18.0);
        let i = (w as usize).min(17);
        let f = w - i as f64;
        let mut c = [0.0; 4];
        for (k, ck) in c.iter_mut().enumerate() {
            *ck = self.rows[i][k] + f * (self.rows[i + 1][k] - self.rows[i][k]);
        }
        c
    }
}

/// Shen-Hedrick-Elkins scale factor `F'/F` for a linear resultant `f` (N) and limit `mu_n` (N):
/// `1 - beta/3 + beta²/27` for `beta = f/mu_n <= 3`, `1/beta` above; 1 for `f = 0`, 0 if `mu_n <= 0`.
#[inline]
pub fn she_scale(f: f64, mu_n: f64) -> f64 {
    she_scale_of(f, mu_n)
}

/// [`she_scale`] on any [`Real`] (the lanes of a vector each as the scalar).
#[inline(always)]
pub fn she_scale_of<T: Real>(f: T, mu_n: T) -> T {
    let beta = f / mu_n;
    let poly = T::splat(1.0) - beta * T::splat(1.0 / 3.0) + beta * beta * T::splat(1.0 / 27.0);
    let far = T::splat(1.0) / beta;
    let scale = T::select(beta.le(T::splat(3.0)), poly, far);
    T::select(mu_n.gt(T::splat(0.0)), scale, T::splat(0.0))
}

/// Saturated creep forces `[Fx, Fy, Mz]` (N, N, N m) on the wheel of one patch.
///
/// `k = [G ka kb C11, G ka kb C22, G (ka kb)^1.5 C23, G (ka kb)² C33]` with the semi-axes
/// `a = ka N^(1/3)`, `b = kb N^(1/3)`, and `x = delta_N/G_law` so that `N = x^(3/2)`,
/// `ab = ka kb x`: `Fx = -k11 x xi_x`, `Fy = -k22 x xi_y - k23 x^1.5 xi_sp`,
/// `Mz = k23 x^1.5 xi_y - k33 x² xi_sp` (Kalker), then all three scaled by the
/// Shen-Hedrick-Elkins factor with the limit `mu N`. The creep power
/// `V (Fx xi_x + Fy xi_y + Mz xi_sp)` is never positive (the C23 terms cancel).
#[inline]
pub fn creep_forces(k: &[f64; 4], x: f64, mu: f64, xi: [f64; 3]) -> [f64; 3] {
    creep_forces_of(k, x, mu, xi)
}

/// [`creep_forces`] on any [`Real`] (the lanes of a vector each as the scalar).
#[inline(always)]
pub fn creep_forces_of<T: Real>(k: &[T; 4], x: T, mu: T, xi: [T; 3]) -> [T; 3] {
    let n = x * x.sqrt();
    let fx = -k[0] * x * xi[0];
    let fy = -k[1] * x * xi[1] - k[2] * n * xi[2];
    let mz = k[2] * n * xi[1] - k[3] * x * x * xi[2];
    let eps = she_scale_of((fx * fx + fy * fy).sqrt(), mu * n);
    let in_contact = x.gt(T::splat(0.0));
    [fx * eps, fy * eps, mz * eps].map(|v| T::select(in_contact, v, T::splat(0.0)))
}

/// Saturated resultant `F'(F)` (N) of Shen-Hedrick-Elkins.
#[inline]
pub fn she_resultant(f: f64, mu_n: f64) -> f64 {
    f * she_scale(f, mu_n)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nu_028_column_matches_the_parameters_values() {
        // docs/PARAMETERS.md section 4.3: a/b 0.5: 3.740/3.026/0.944/1.960; 1.0:
        // 4.231/3.705/1.488/1.187; b/a 0.5: 5.206/4.972/2.657/0.800.
        let k = Kalker::new(0.28);
        let cases = [
            (0.5, 1.0, [3.740, 3.026, 0.944, 1.960]),
            (1.0, 1.0, [4.231, 3.705, 1.488, 1.187]),
            (1.0, 0.5, [5.206, 4.972, 2.657, 0.800]),
            (0.1, 1.0, [3.456, 2.521, 0.498, 8.608]),
        ];
        for (a, b, want) in cases {
            let c = k.coefficients(a, b);
            for i in 0..4 {
                assert!(
                    (c[i] - want[i]).abs() < 2e-3,
                    "a/b {a}/{b} C{i}: {} vs {}",
                    c[i],
                    want[i]
                );
            }
        }
    }

    #[test]
    fn she_is_continuous_with_zero_slope_at_three_and_never_above_mu_n() {
        let mu_n = 1000.0;
        let below = she_resultant(3.0 * mu_n * (1.0 - 1e-9), mu_n);
        let above = she_resultant(3.0 * mu_n * (1.0 + 1e-9), mu_n);
        assert!((below - mu_n).abs() < 1e-3 && (above - mu_n).abs() < 1e-9);
        let h = 1e-3 * mu_n;
        let slope = (she_resultant(3.0 * mu_n, mu_n) - she_resultant(3.0 * mu_n - h, mu_n)) / h;
        assert!(slope.abs() < 1e-3, "slope {slope}");
        // small creep: the linear law
        let s0 = (she_resultant(1e-6 * mu_n, mu_n)) / (1e-6 * mu_n);
        assert!((s0 - 1.0).abs() < 1e-6);
        let mut prev = 0.0;
        for i in 0..=1000 {
            let f = i as f64 * 0.01 * mu_n;
            let fs = she_resultant(f, mu_n);
            assert!(fs <= mu_n * (1.0 + 1e-12), "F' {fs} above mu N at {f}");
            assert!(fs >= prev - 1e-9, "not monotone at {f}");
            prev = fs;
        }
        assert_eq!(she_scale(10.0, 0.0), 0.0);
    }
}
