//! Zhai's explicit two-step integration method (Zhai 1996, IJNME 39(24):4199-4214).
//!
//! For `M X'' = F(t, X, X')` with constant step `dt`:
//!
//! ```text
//! X(n+1) = X(n) + V(n) dt + (1/2 + psi) A(n) dt^2 - psi A(n-1) dt^2
//! V(n+1) = V(n) + (1 + phi) A(n) dt - phi A(n-1) dt
//! A(n+1) = accelerations from the forces at X(n+1), V(n+1), t(n+1)   (no iteration)
//! ```
//!
//! `psi = phi = 1/2` (default). The first step uses `psi = phi = 0`, implemented by setting
//! `A(-1) = A(0)`, which is the same thing. Undamped SDOF stability: `omega dt <= 2` (spectral
//! radius exactly 1 below the limit, i.e. no algorithmic damping); second-order accurate.
//!
//! First-order internal states `S' = g(t, X, V, S)` (e.g. the stroke of a damper in series with
//! a spring) are advanced with the velocity formula, `S(n+1) = S(n) + (1 + phi) S'(n) dt - phi
//! S'(n-1) dt` (Adams-Bashforth 2 for `phi = 1/2`), in the same step.
//!
//! The integrator owns its buffers (allocated once in [`Zhai::init`]); [`Zhai::step`] does not
//! allocate.

/// A system of second-order ODEs (plus optional first-order internal states) solved by [`Zhai`].
pub trait SecondOrderSystem {
    /// Number of second-order degrees of freedom.
    fn dofs(&self) -> usize;

    /// Number of first-order internal states (default none).
    fn internal_states(&self) -> usize {
        0
    }

    /// Accelerations `a` (len `dofs`) and internal-state rates `sdot` (len `internal_states`)
    /// at time `t` (s) for displacements `x`, velocities `v` and internal states `s`.
    fn evaluate(
        &mut self,
        t: f64,
        x: &[f64],
        v: &[f64],
        s: &[f64],
        a: &mut [f64],
        sdot: &mut [f64],
    );
}

/// State of Zhai's explicit method: displacements, velocities, current and previous
/// accelerations, internal states and their rates.
#[derive(Debug, Clone)]
pub struct Zhai {
    /// Parameter psi of the displacement formula (1/2 recommended).
    pub psi: f64,
    /// Parameter phi of the velocity formula (1/2 recommended).
    pub phi: f64,
    dt: f64,
    t: f64,
    steps: u64,
    x: Vec<f64>,
    v: Vec<f64>,
    a: Vec<f64>,
    a_prev: Vec<f64>,
    s: Vec<f64>,
    sd: Vec<f64>,
    sd_prev: Vec<f64>,
}

impl Zhai {
    /// A Zhai integrator with step `dt` (s) and `psi = phi = 1/2`.
    pub fn new(dt: f64) -> Self {
        Self::with_parameters(dt, 0.5, 0.5)
    }

    /// A Zhai integrator with step `dt` (s) and the given `psi`, `phi`.
    pub fn with_parameters(dt: f64, psi: f64, phi: f64) -> Self {
        Self {
            psi,
            phi,
            dt,
            t: 0.0,
            steps: 0,
            x: Vec::new(),
            v: Vec::new(),
            a: Vec::new(),
            a_prev: Vec::new(),
            s: Vec::new(),
            sd: Vec::new(),
            sd_prev: Vec::new(),
        }
    }

    /// Starts at time `t0` from `x0`, `v0`, `s0` (lengths `dofs`, `dofs`, `internal_states`):
    /// evaluates `A(0)` and sets `A(-1) = A(0)` (first step with `psi = phi = 0`).
    pub fn init<S: SecondOrderSystem>(
        &mut self,
        sys: &mut S,
        t0: f64,
        x0: &[f64],
        v0: &[f64],
        s0: &[f64],
    ) {
        let n = sys.dofs();
        let m = sys.internal_states();
        debug_assert_eq!(x0.len(), n);
        debug_assert_eq!(v0.len(), n);
        debug_assert_eq!(s0.len(), m);
        self.x.clear();
        self.x.extend_from_slice(x0);
        self.v.clear();
        self.v.extend_from_slice(v0);
        self.s.clear();
        self.s.extend_from_slice(s0);
        self.a.clear();
        self.a.resize(n, 0.0);
        self.sd.clear();
        self.sd.resize(m, 0.0);
        self.t = t0;
        self.steps = 0;
        sys.evaluate(t0, &self.x, &self.v, &self.s, &mut self.a, &mut self.sd);
        self.a_prev.clone_from(&self.a);
        self.sd_prev.clone_from(&self.sd);
    }

    /// Advances one step of `dt`.
    pub fn step<S: SecondOrderSystem>(&mut self, sys: &mut S) {
        let dt = self.dt;
        let dt2 = dt * dt;
        let cx = (0.5 + self.psi) * dt2;
        let cxp = self.psi * dt2;
        let cv = (1.0 + self.phi) * dt;
        let cvp = self.phi * dt;
        // zipped (no bounds checks); the same operations per entry as the indexed form
        for (((x, v), &a), ap) in self
            .x
            .iter_mut()
            .zip(self.v.iter_mut())
            .zip(&self.a)
            .zip(self.a_prev.iter_mut())
        {
            let a_old = *ap;
            *x += *v * dt + cx * a - cxp * a_old;
            *v += cv * a - cvp * a_old;
            *ap = a;
        }
        for ((s, &d), dp) in self.s.iter_mut().zip(&self.sd).zip(self.sd_prev.iter_mut()) {
            *s += cv * d - cvp * *dp;
            *dp = d;
        }
        self.steps += 1;
        self.t += dt;
        sys.evaluate(self.t, &self.x, &self.v, &self.s, &mut self.a, &mut self.sd);
    }

    /// Current time (s).
    pub fn t(&self) -> f64 {
        self.t
    }
    /// Number of steps taken since [`Zhai::init`].
    pub fn steps(&self) -> u64 {
        self.steps
    }
    /// Time step (s).
    pub fn dt(&self) -> f64 {
        self.dt
    }
    /// Displacements X(n).
    pub fn x(&self) -> &[f64] {
        &self.x
    }
    /// Velocities V(n).
    pub fn v(&self) -> &[f64] {
        &self.v
    }
    /// Accelerations A(n).
    pub fn a(&self) -> &[f64] {
        &self.a
    }
    /// Internal states S(n).
    pub fn s(&self) -> &[f64] {
        &self.s
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    /// `x'' + 2 zeta w x' + w^2 x = f0 sin(wf t)` (unit mass).
    struct Sdof {
        w: f64,
        zeta: f64,
        f0: f64,
        wf: f64,
    }

    impl SecondOrderSystem for Sdof {
        fn dofs(&self) -> usize {
            1
        }
        fn evaluate(
            &mut self,
            t: f64,
            x: &[f64],
            v: &[f64],
            _: &[f64],
            a: &mut [f64],
            _: &mut [f64],
        ) {
            a[0] = self.f0 * (self.wf * t).sin()
                - 2.0 * self.zeta * self.w * v[0]
                - self.w * self.w * x[0];
        }
    }

    fn run(sys: &mut Sdof, dt: f64, t_end: f64, x0: f64, v0: f64) -> (Zhai, f64) {
        let mut z = Zhai::new(dt);
        z.init(sys, 0.0, &[x0], &[v0], &[]);
        let n = (t_end / dt).round() as usize;
        let mut peak: f64 = x0.abs();
        for _ in 0..n {
            z.step(sys);
            peak = peak.max(z.x()[0].abs());
        }
        (z, peak)
    }

    /// Closed-form damped free vibration from x0, v0.
    fn free(w: f64, zeta: f64, x0: f64, v0: f64, t: f64) -> f64 {
        let wd = w * (1.0 - zeta * zeta).sqrt();
        (-zeta * w * t).exp() * (x0 * (wd * t).cos() + (v0 + zeta * w * x0) / wd * (wd * t).sin())
    }

    #[test]
    fn undamped_free_vibration_matches_cosine() {
        let w = 2.0 * PI * 1.5;
        let mut s = Sdof {
            w,
            zeta: 0.0,
            f0: 0.0,
            wf: 0.0,
        };
        let (z, peak) = run(&mut s, 1e-3, 4.0, 0.01, 0.0);
        let exact = 0.01 * (w * 4.0).cos();
        assert!((z.x()[0] - exact).abs() < 1e-6, "{} vs {exact}", z.x()[0]);
        // No algorithmic damping: the amplitude is kept.
        assert!((peak - 0.01).abs() < 1e-6);
    }

    #[test]
    fn damped_free_vibration_matches_closed_form() {
        let w = 2.0 * PI * 2.0;
        let zeta = 0.05;
        let mut s = Sdof {
            w,
            zeta,
            f0: 0.0,
            wf: 0.0,
        };
        for &t_end in &[0.37, 1.0, 2.5] {
            let (z, _) = run(&mut s, 1e-3, t_end, 0.02, -0.1);
            let exact = free(w, zeta, 0.02, -0.1, t_end);
            assert!(
                (z.x()[0] - exact).abs() < 2e-6,
                "t={t_end}: {} vs {exact}",
                z.x()[0]
            );
        }
    }

    #[test]
    fn forced_vibration_matches_closed_form() {
        // x'' + 2 zeta w x' + w^2 x = f0 sin(wf t), x(0) = x'(0) = 0.
        let w = 2.0 * PI * 1.0;
        let zeta = 0.02;
        let wf = 2.0 * PI * 0.7;
        let f0 = 3.0;
        let mut s = Sdof { w, zeta, f0, wf };
        let t_end = 5.3;
        let (z, _) = run(&mut s, 5e-4, t_end, 0.0, 0.0);
        // Steady state x_p = A sin(wf t) + B cos(wf t).
        let d = (w * w - wf * wf).powi(2) + (2.0 * zeta * w * wf).powi(2);
        let a = f0 * (w * w - wf * wf) / d;
        let b = -f0 * 2.0 * zeta * w * wf / d;
        // Transient cancels the particular solution's initial conditions.
        let xp0 = b;
        let vp0 = a * wf;
        let exact =
            a * (wf * t_end).sin() + b * (wf * t_end).cos() + free(w, zeta, -xp0, -vp0, t_end);
        assert!(
            (z.x()[0] - exact).abs() < 1e-5 * exact.abs().max(0.01),
            "{} vs {exact}",
            z.x()[0]
        );
    }

    #[test]
    fn undamped_stability_limit_is_omega_dt_2() {
        let dt = 1e-3;
        // Just below the limit: bounded; just above: grows without bound.
        let mut below = Sdof {
            w: 1.98 / dt,
            zeta: 0.0,
            f0: 0.0,
            wf: 0.0,
        };
        let (_, peak_b) = run(&mut below, dt, 20.0, 1.0, 0.0);
        assert!(
            peak_b < 100.0,
            "omega dt = 1.98 should be stable, peak {peak_b}"
        );
        let mut above = Sdof {
            w: 2.02 / dt,
            zeta: 0.0,
            f0: 0.0,
            wf: 0.0,
        };
        let (_, peak_a) = run(&mut above, dt, 20.0, 1.0, 0.0);
        assert!(
            peak_a > 1e6,
            "omega dt = 2.02 should be unstable, peak {peak_a}"
        );
    }

    #[test]
    fn second_order_accuracy() {
        let w = 2.0 * PI;
        let zeta = 0.03;
        let mut errs = Vec::new();
        for &dt in &[4e-3, 2e-3, 1e-3] {
            let mut s = Sdof {
                w,
                zeta,
                f0: 0.0,
                wf: 0.0,
            };
            let (z, _) = run(&mut s, dt, 2.0, 1.0, 0.5);
            errs.push((z.x()[0] - free(w, zeta, 1.0, 0.5, 2.0)).abs());
        }
        for k in 0..2 {
            let order = (errs[k] / errs[k + 1]).log2();
            assert!(
                (order - 2.0).abs() < 0.15,
                "observed order {order} ({errs:?})"
            );
        }
    }

    /// `x' = -x / tau` as an internal state: AB2 reproduces the exponential decay.
    struct Relax;
    impl SecondOrderSystem for Relax {
        fn dofs(&self) -> usize {
            0
        }
        fn internal_states(&self) -> usize {
            1
        }
        fn evaluate(
            &mut self,
            _: f64,
            _: &[f64],
            _: &[f64],
            s: &[f64],
            _: &mut [f64],
            sd: &mut [f64],
        ) {
            sd[0] = -s[0] / 0.1;
        }
    }

    #[test]
    fn internal_state_relaxes_exponentially() {
        let mut z = Zhai::new(1e-4);
        z.init(&mut Relax, 0.0, &[], &[], &[1.0]);
        for _ in 0..3000 {
            z.step(&mut Relax);
        }
        let exact = (-0.3f64 / 0.1).exp();
        assert!((z.s()[0] - exact).abs() < 1e-6, "{} vs {exact}", z.s()[0]);
    }
}
