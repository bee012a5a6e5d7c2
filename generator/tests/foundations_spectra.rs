//! Nigam-Jennings spectra and IMs against closed forms.

use std::f64::consts::PI;

use generator::spectra::{self, NjCoefficients};

/// Free vibration x(t) from x0, v0 (underdamped closed form).
fn free(x0: f64, v0: f64, w: f64, z: f64, t: f64) -> f64 {
    let wd = w * (1.0 - z * z).sqrt();
    (-z * w * t).exp() * (x0 * (wd * t).cos() + (v0 + z * w * x0) / wd * (wd * t).sin())
}

#[test]
fn free_vibration_matches_closed_form() {
    for &(t_n, z, dt) in &[(0.5, 0.05, 0.01), (2.0, 0.0, 0.02), (0.1, 0.2, 0.005)] {
        let w = 2.0 * PI / t_n;
        let c = NjCoefficients::new(w, z, dt);
        let (mut x, mut v) = (0.01, -0.3);
        for i in 1..=2000 {
            (x, v) = c.step(x, v, 0.0, 0.0);
            let t = i as f64 * dt;
            let exact = free(0.01, -0.3, w, z, t);
            assert!(
                (x - exact).abs() < 1e-12,
                "T {t_n} z {z} t {t}: {x} vs {exact}"
            );
        }
    }
}

#[test]
fn step_in_acceleration_is_exact() {
    // a_g = A for t >= 0: x = -(A/w²)[1 - free(1, 0)], peak 2A/w² undamped.
    let a = 1.7;
    let dt = 0.01;
    let acc = vec![a; 3001];
    for &(t_n, z) in &[(0.3, 0.05), (1.0, 0.02), (2.5, 0.0)] {
        let w = 2.0 * PI / t_n;
        let (x, _) = spectra::sdof_response(&acc, dt, w, z);
        for (i, xi) in x.iter().enumerate() {
            let t = i as f64 * dt;
            let exact = -(a / (w * w)) * (1.0 - free(1.0, 0.0, w, z, t));
            assert!((xi - exact).abs() < 1e-12 * (a / (w * w)), "T {t_n} t {t}");
        }
        if z == 0.0 {
            let sd = spectra::sd_spectrum(&acc, dt, &[t_n], z)[0];
            // Sample peak of 2A/w² (within the sampling of the cosine near its peak).
            let rel = (sd - 2.0 * a / (w * w)) / (2.0 * a / (w * w));
            assert!(rel <= 1e-12 && rel > -1e-3, "{rel}");
        }
    }
}

#[test]
fn harmonic_response_matches_closed_form_including_transient() {
    // a_g = A sin(Ωt) from rest: x = x_p + homogeneous part, x_p = X sin(Ωt − φ).
    let (a, big_w) = (2.0, 2.0 * PI * 1.3);
    let dt = 0.0005;
    let n = 120_001; // 60 s: the transient has decayed to < 1e-6 in the last 5 s
    let acc: Vec<f64> = (0..n).map(|i| a * (big_w * i as f64 * dt).sin()).collect();
    for &(t_n, z) in &[(0.5, 0.05), (1.0, 0.05), (2.0, 0.1)] {
        let w = 2.0 * PI / t_n;
        let r = big_w / w;
        let amp = a / (w * w) / ((1.0 - r * r).powi(2) + (2.0 * z * r).powi(2)).sqrt();
        let phi = (2.0 * z * r).atan2(1.0 - r * r);
        // Particular solution of x'' + 2zw x' + w² x = -A sin(Ωt): -amp sin(Ωt - φ).
        let xp = |t: f64| -amp * (big_w * t - phi).sin();
        let vp = |t: f64| -amp * big_w * (big_w * t - phi).cos();
        let (x, _) = spectra::sdof_response(&acc, dt, w, z);
        let mut worst: f64 = 0.0;
        for (i, xi) in x.iter().enumerate().step_by(7) {
            let t = i as f64 * dt;
            let exact = xp(t) + free(-xp(0.0), -vp(0.0), w, z, t);
            worst = worst.max((xi - exact).abs() / amp);
        }
        // The only error is the piecewise-linear interpolation of the sine: O((Ω dt)²).
        assert!(worst < 1e-5, "T {t_n}: relative error {worst}");
        // Steady-state peak over the last 5 s equals the closed-form amplitude.
        let tail = &x[n - 10_000..];
        let peak = spectra::peak_abs(tail);
        assert!((peak - amp).abs() / amp < 1e-3, "T {t_n}: {peak} vs {amp}");
    }
}

/// A deterministic broadband test motion (sum of sines with an envelope), m/s².
fn test_motion(dt: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| {
            let t = i as f64 * dt;
            let env = (t / 2.0).min(1.0) * (-(t - 2.0).max(0.0) / 5.0).exp();
            env * (3.0 * (2.0 * PI * 0.7 * t).sin()
                + 2.0 * (2.0 * PI * 2.3 * t + 1.0).sin()
                + 1.5 * (2.0 * PI * 5.1 * t + 2.0).sin()
                + (2.0 * PI * 11.0 * t + 0.3).sin())
        })
        .collect()
}

#[test]
fn linearity_in_amplitude_and_superposition() {
    let dt = 0.01;
    let a = test_motion(dt, 2000);
    let b: Vec<f64> = a
        .iter()
        .enumerate()
        .map(|(i, v)| v * (i as f64 * 0.01).cos())
        .collect();
    let t = spectra::si_periods();
    let sa = spectra::sd_spectrum(&a, dt, &t, 0.05);
    let a3: Vec<f64> = a.iter().map(|v| -3.0 * v).collect();
    let sa3 = spectra::sd_spectrum(&a3, dt, &t, 0.05);
    for (x, y) in sa.iter().zip(&sa3) {
        assert!((y - 3.0 * x).abs() <= 1e-12 * y.max(1e-30));
    }
    let w = 2.0 * PI / 0.8;
    let (xa, _) = spectra::sdof_response(&a, dt, w, 0.05);
    let (xb, _) = spectra::sdof_response(&b, dt, w, 0.05);
    let ab: Vec<f64> = a.iter().zip(&b).map(|(p, q)| p + q).collect();
    let (xab, _) = spectra::sdof_response(&ab, dt, w, 0.05);
    for i in 0..a.len() {
        assert!((xab[i] - xa[i] - xb[i]).abs() < 1e-14);
    }
    // IMs scale with |c|; zero in, zero out.
    let i1 = spectra::ims(&a, dt);
    let i3 = spectra::ims(&a3, dt);
    for (x, y) in i1.values().iter().zip(i3.values()) {
        assert!((y - 3.0 * x).abs() <= 1e-12 * y.max(1e-30));
    }
    let z = spectra::ims(&vec![0.0; 500], dt);
    assert_eq!(z.values(), [0.0; 8]);
}

/// RK4 of x'' = -a_g(t) - 2zw x' - w² x with a_g given as a function.
fn rk4(ag: impl Fn(f64) -> f64, w: f64, z: f64, h: f64, n: usize) -> Vec<f64> {
    let f = |t: f64, x: f64, v: f64| (v, -ag(t) - 2.0 * z * w * v - w * w * x);
    let (mut x, mut v) = (0.0, 0.0);
    let mut out = vec![0.0];
    for i in 0..n {
        let t = i as f64 * h;
        let (k1x, k1v) = f(t, x, v);
        let (k2x, k2v) = f(t + h / 2.0, x + h / 2.0 * k1x, v + h / 2.0 * k1v);
        let (k3x, k3v) = f(t + h / 2.0, x + h / 2.0 * k2x, v + h / 2.0 * k2v);
        let (k4x, k4v) = f(t + h, x + h * k3x, v + h * k3v);
        x += h / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x);
        v += h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
        out.push(x);
    }
    out
}

#[test]
fn recursion_agrees_with_a_much_finer_time_step() {
    // The same piecewise-linear input at dt and at dt/20 (linear resampling), and a fine RK4 of
    // that piecewise-linear input: the recursion is exact for any dt.
    let dt = 0.02;
    let acc = test_motion(dt, 800);
    let rec = generator::records::Record::new("m", dt, acc.clone());
    let fine = rec.resampled(dt / 20.0);
    for &t_n in &[0.1, 0.45, 1.0, 3.0] {
        let w = 2.0 * PI / t_n;
        let (x, _) = spectra::sdof_response(&acc, dt, w, 0.05);
        let (xf, _) = spectra::sdof_response(&fine.acc, fine.dt, w, 0.05);
        let scale = spectra::peak_abs(&x);
        for i in 0..x.len() {
            assert!((x[i] - xf[20 * i]).abs() < 1e-8 * scale, "T {t_n} i {i}");
        }
        let lin = |t: f64| {
            let k = ((t / dt).floor() as usize).min(acc.len() - 2);
            let u = t / dt - k as f64;
            acc[k] + u * (acc[k + 1] - acc[k])
        };
        let h = dt / 40.0;
        let xr = rk4(lin, w, 0.05, h, 40 * (acc.len() - 1));
        for i in 0..x.len() {
            assert!(
                (x[i] - xr[40 * i]).abs() < 1e-7 * scale,
                "RK4 T {t_n} i {i}"
            );
        }
        // Sd from the fine step is the same up to the sampling of the peak.
        let sd = spectra::sd_spectrum(&acc, dt, &[t_n], 0.05)[0];
        let sdf = spectra::sd_spectrum(&fine.acc, fine.dt, &[t_n], 0.05)[0];
        assert!(
            sdf >= sd * (1.0 - 1e-9) && (sdf - sd) / sd < 0.02,
            "T {t_n}: {sd} {sdf}"
        );
    }
}

#[test]
fn si_of_a_constant_psv_band_and_ims_of_a_sine() {
    // SI is ∫PSV dT: check against a direct trapezoid of w·Sd on the 241 periods.
    let dt = 0.01;
    let a = test_motion(dt, 3000);
    let t = spectra::si_periods();
    let sd = spectra::sd_spectrum(&a, dt, &t, 0.05);
    let psv: Vec<f64> = t.iter().zip(&sd).map(|(t, d)| 2.0 * PI / t * d).collect();
    let manual: f64 = (0..240).map(|k| 0.5 * 0.01 * (psv[k] + psv[k + 1])).sum();
    let si = spectra::si(&a, dt, 0.05);
    assert!((si - manual).abs() < 1e-12 * si);
    let ims = spectra::ims(&a, dt);
    assert!((ims.si - si).abs() < 1e-12 * si);
    // PSA >= PSV·w_min... weak but true orderings: PSD is max Sd over 0.05..5 s ⊇ SI band.
    assert!(ims.psd >= sd.iter().cloned().fold(0.0, f64::max));
    // Sine a = A sin(Ωt) for 30 s, Ω = 2π 2.5 Hz: PGV = 2A/Ω (velocity from rest is (A/Ω)(1 − cos Ωt)).
    let big_w = 2.0 * PI * 2.5; // peaks fall on samples at dt = 0.01 s
    let s: Vec<f64> = (0..3001)
        .map(|i| 1.5 * (big_w * i as f64 * dt).sin())
        .collect();
    let i2 = spectra::ims(&s, dt);
    assert!((i2.pga - 1.5).abs() < 1e-3);
    // The trapezoid of a sampled sine is exactly (A dt/2) cot(Ω dt/2) (1 − cos Ωt_n): its peak
    // A dt cot(Ω dt/2) is 2A/Ω to O((Ω dt)²/12).
    let pgv_trap = 1.5 * dt / (big_w * dt / 2.0).tan();
    assert!((i2.pgv - pgv_trap).abs() < 1e-9, "{} vs {pgv_trap}", i2.pgv);
    assert!((i2.pgv - 2.0 * 1.5 / big_w).abs() / (3.0 / big_w) < 3e-3);
}

/// x(h), v(h) from rest under a(t) = a0 + a1 t by the Taylor series of the solution
/// (x^(n+2) = −a^(n) − 2ξω x^(n+1) − ω² x^(n)), 40 terms: exact to rounding for ωh <= 2.
fn taylor_step(w: f64, z: f64, h: f64, a0: f64, slope: f64) -> (f64, f64) {
    let mut d = vec![0.0; 42]; // derivatives at t = 0
    for n in 0..40 {
        let forcing = match n {
            0 => a0,
            1 => slope,
            _ => 0.0,
        };
        d[n + 2] = -forcing - 2.0 * z * w * d[n + 1] - w * w * d[n];
    }
    let (mut x, mut v, mut fact) = (0.0, 0.0, 1.0);
    for n in 0..41 {
        if n > 0 {
            fact *= n as f64;
        }
        x += d[n] * h.powi(n as i32) / fact;
        v += d[n + 1] * h.powi(n as i32) / fact;
    }
    (x, v)
}

#[test]
fn coefficients_are_exact_to_rounding_at_tiny_and_moderate_steps() {
    // B11 multiplies a_i (input 1 − t/h), B12 multiplies a_{i+1} (input t/h).
    for &(t_n, dt) in &[
        (5.0, 1e-4),
        (2.5, 1e-4),
        (0.1, 1e-4),
        (5.0, 0.005),
        (0.5, 0.02),
        (0.1, 0.02),
        (0.1, 0.03),
    ] {
        let w = 2.0 * PI / t_n;
        for &z in &[0.0, 0.05, 0.2] {
            let c = NjCoefficients::new(w, z, dt);
            let (x1, v1) = taylor_step(w, z, dt, 1.0, -1.0 / dt);
            let (x2, v2) = taylor_step(w, z, dt, 0.0, 1.0 / dt);
            let rel = |a: f64, b: f64| ((a - b) / b).abs();
            assert!(
                rel(c.b11, x1) < 1e-11,
                "T {t_n} dt {dt} z {z}: b11 {} vs {x1}",
                c.b11
            );
            assert!(
                rel(c.b12, x2) < 1e-11,
                "T {t_n} dt {dt} z {z}: b12 {} vs {x2}",
                c.b12
            );
            assert!(
                rel(c.b21, v1) < 1e-11,
                "T {t_n} dt {dt} z {z}: b21 {} vs {v1}",
                c.b21
            );
            assert!(
                rel(c.b22, v2) < 1e-11,
                "T {t_n} dt {dt} z {z}: b22 {} vs {v2}",
                c.b22
            );
        }
    }
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(24))]
    /// Scaling the input by c scales every IM by |c| (zero in, zero out for c = 0).
    #[test]
    fn ims_scale_with_the_input(c in -50.0f64..50.0, phase in 0.0f64..100.0) {
        let dt = 0.02;
        let a: Vec<f64> = (0..400)
            .map(|i| {
                let t = i as f64 * dt + phase;
                (1.3 * t).sin() + 0.7 * (4.1 * t).cos() + 0.3 * (11.3 * t + 0.2).sin()
            })
            .collect();
        let ca: Vec<f64> = a.iter().map(|v| c * v).collect();
        let (i1, i2) = (spectra::ims(&a, dt), spectra::ims(&ca, dt));
        for (x, y) in i1.values().iter().zip(i2.values()) {
            proptest::prop_assert!((y - c.abs() * x).abs() <= 1e-11 * y.abs().max(1e-300));
        }
    }
}

/// The running SI: on the IMs' grid its last value is the SI that `ims` computes through the
/// lane-chunked spectrum (another loop), bit for bit; each value k is the SI of the first k + 1
/// samples; peaks counted from `start` only give 0 before it and never more than all peaks;
/// a weighted quadrature with the uniform trapezoid's weights agrees with it to rounding.
#[test]
fn running_si_ends_on_the_si_and_restarts_at_start() {
    let dt = 0.01;
    let a = test_motion(dt, 2000);
    let grid = spectra::SiGrid::housner();
    let run = spectra::running_si(&a, dt, &grid, 0.05, 0);
    assert_eq!(run.len(), a.len());
    assert_eq!(run.last().copied(), Some(spectra::ims(&a, dt).si));
    assert!(run.windows(2).all(|w| w[1] >= w[0]));
    for k in [1, 250, 999] {
        let prefix = spectra::ims(&a[..=k], dt).si;
        assert_eq!(run[k], prefix, "sample {k}");
    }
    // peaks from `start`: zero before, never above the whole record's
    let start = 1000;
    let late = spectra::running_si(&a, dt, &grid, 0.05, start);
    assert!(late[..start].iter().all(|&s| s == 0.0));
    assert!(late[start] > 0.0);
    assert!(late.iter().zip(&run).all(|(l, r)| l <= r));
    // the same grid as weights: h/2 at the ends, h inside
    let n = grid.periods.len();
    let w: Vec<f64> = (0..n)
        .map(|j| if j == 0 || j == n - 1 { 0.005 } else { 0.01 })
        .collect();
    let weighted = spectra::SiGrid {
        periods: grid.periods.clone(),
        quadrature: spectra::Quadrature::Weights(w),
    };
    let alt = spectra::running_si(&a, dt, &weighted, 0.05, 0);
    let last = *run.last().unwrap();
    assert!((alt.last().unwrap() - last).abs() <= 1e-13 * last);
}
