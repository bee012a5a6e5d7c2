//! The lateral frequency sweep (docs/METHOD.md section 3.5), the closed-form car-body sway-roll
//! modes it is checked against, and the hunting critical-speed search.
//!
//! **Sweep.** For each frequency `f` the rails (deck) move laterally as
//! `Y_d = A e(t) sin(w t)`, `w = 2 pi f`, `A = a / w²` with acceleration amplitude `a` (3 m/s² by
//! default), the envelope `e(t) = (1 - cos(pi t / T_r)) / 2` rising from 0 to 1 over the first
//! `ramp_cycles` cycles `T_r` (velocity and acceleration are the exact derivatives, so the car
//! starts at rest with no step in the excitation). After `settle_cycles` more cycles at full
//! amplitude, the car-body lateral displacement *relative to the deck*, `y_c - Y_d`, is measured
//! over `measure_cycles` cycles (half its peak-to-peak). Each point also records whether a
//! lateral stopper carried force during the measured cycles, the largest wheel lift of the whole
//! run and whether the run derailed (a wheel lifted the 28 mm flange height, or the run
//! diverged; the run stops there and its amplitude is `NaN`). The relative displacement at
//! constant acceleration amplitude peaks at the car's rocking (lateral suspension) frequency; the
//! absolute one grows as `1/f²` and has no peak. The peak is taken over the points that did not
//! derail.
//!
//! **Closed-form sway-roll modes** ([`sway_roll_modes`]). The car body (mass `m`, roll inertia
//! `J` about its CG at height `h_c`) moves laterally (`y`) and rolls (`phi`) on the secondary
//! suspension; the wheelsets stay on their rails. Per bogie, the frame is pinned laterally at the
//! primary springs (wheel-centre height `h_p = r0`; the primary lateral stiffness is 40-80 times
//! the secondary one) and rolls by `phi_f`, massless, against the primary roll stiffness
//! `K_p = 4 k_zp b_p²`. With a body point at height `z` moving by `y - (z - h_c) phi` and a frame
//! point by `-(z - h_p) phi_f`, the potential energy per bogie is
//!
//! `V = ½ K_y (y - (h_s - h_c) phi + (h_s - h_p) phi_f)²` (secondary lateral, `K_y = 2 k_ys`, at `h_s`)
//! `+ ½ K_r (phi - phi_f)²` (air springs and anti-roll bar, `K_r = 2 k_zs b_s² + k_ar`)
//! `+ ½ K_p phi_f²`
//! `+ ½ K_st (y - (h_st - h_c) phi + (h_st - h_p) phi_f)²` (stopper closed only, at `h_st`)
//! `- ½ (m/2) g (h_c - h_s) phi² - ½ ((m/2) g (h_s - h_p) + m_f g (h_f - h_p)) phi_f²` (gravity).
//!
//! The gravity terms are the weight's destabilising moment: a body resting on vertical
//! preloaded springs whose seats lie a height `d` below its CG (car body on the air springs, `d =
//! h_c - h_s`; frame on the axle boxes, carrying half the car at `h_s` and its own weight at
//! `h_f`) has roll stiffness `-W d` from its weight `W` once the seats move sideways with the
//! roll. `phi_f` is eliminated (`dV/dphi_f = 0`), the two bogies are added, and the 2x2
//! eigenproblem `(K - w² diag(m, J)) x = 0` is solved in closed form. Each mode's roll centre,
//! the height at which the body does not move laterally, is `h_c + y/phi`. Damping (the lateral
//! dampers) is left out: it lowers the peak of the relative displacement somewhat below the
//! undamped frequency.
//!
//! With the gravitational stiffness of the model (`K_g`, docs/METHOD.md section 3.3) the weight
//! also enters through the load path of the sheared air springs, `+ (m/2) g (phi + phi_f) s_s / 2`
//! per bogie with `s_s` the secondary shear, so that the closed form is the model's own.
//!
//! Measured with the default `crh380a` and the nonlinear contact (test `vehicle_sweep`): at
//! 0.2 m/s² the stoppers stay open and the sweep peaks at 0.40 Hz against the closed-form
//! damped peak 0.395 Hz (undamped 0.446 Hz, roll centre 1.14 m below the rail); with the
//! stoppers closed the closed form gives 0.577 Hz (undamped 0.584 Hz, roll centre 0.56 m: the
//! roll about the stoppers). At 1 m/s² the stoppers engage near the resonance and the peak,
//! 0.52 Hz, lies between the two; at 1.5 m/s² the car rocks off at 0.52-0.54 Hz, at 3 m/s²
//! from 0.34 to 0.64 Hz.
//!
//! **Hunting.** On a rigid, straight, unexcited track, wheelset 0 is displaced laterally by
//! `disturbance` (3 mm) and released; the run lasts `duration`. The disturbance *decays* when the
//! largest lateral wheelset displacement over the last second is below half the disturbance.
//! The critical speed is the first speed of an increasing list at which it does not decay.
//!
//! Measured on the hunting search with `crh380a` and the nonlinear contact: no critical speed up
//! to 1000 km/h with the yaw dampers, 350 km/h without them
//! (`cargo test -p generator --test integration vehicle_sweep -- --ignored --nocapture`).

use super::equilibrium::Prepared;
use super::model::dof;
use super::params::Vehicle;
use super::simulate::{Outcome, SimConfig};
use super::VehicleError;
use crate::bridge::deck::DeckMotion;
use crate::track::TrackParams;
use crate::units::GRAVITY;
use crate::wheel_rail::WheelRail;
use std::f64::consts::PI;
use std::io::Write;

use super::criteria::DERAIL_LIFT;

/// Sweep options.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepConfig {
    /// Lateral acceleration amplitude of the rails (m/s²).
    pub acc_amplitude: f64,
    /// Frequencies (Hz), increasing.
    pub frequencies: Vec<f64>,
    /// Cycles over which the amplitude is ramped in.
    pub ramp_cycles: f64,
    /// Cycles at full amplitude before measuring.
    pub settle_cycles: f64,
    /// Cycles measured.
    pub measure_cycles: f64,
    /// Time step (s).
    pub dt: f64,
}

impl Default for SweepConfig {
    /// 3 m/s², 0.30 to 1.00 Hz by 0.02 Hz, 3 cycles ramp, 2 cycles settle, 5 cycles measured.
    fn default() -> Self {
        Self {
            acc_amplitude: 3.0,
            frequencies: (0..=35).map(|i| 0.30 + 0.02 * i as f64).collect(),
            ramp_cycles: 3.0,
            settle_cycles: 2.0,
            measure_cycles: 5.0,
            dt: 1e-4,
        }
    }
}

/// One sweep frequency.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SweepPoint {
    /// Frequency (Hz).
    pub frequency: f64,
    /// Car-body lateral displacement amplitude relative to the deck (m); `NaN` if derailed.
    pub amplitude: f64,
    /// `amplitude` over the deck's displacement amplitude `a / w²`.
    pub gain: f64,
    /// A lateral stopper carried force during the measured cycles.
    pub stopper_engaged: bool,
    /// Maximum wheel lift during the run (m).
    pub max_lift: f64,
    /// A wheel lifted [`DERAIL_LIFT`] or the run diverged.
    pub derailed: bool,
}

/// Sweep result.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepResult {
    /// Points in frequency order.
    pub points: Vec<SweepPoint>,
    /// Frequency of the largest amplitude among the points that did not derail (Hz; `NaN` if
    /// none).
    pub peak_frequency: f64,
}

impl SweepResult {
    /// CSV: `frequency_hz,amplitude_m,gain,stopper_engaged,max_lift_m,derailed` (flags 0/1).
    pub fn write_csv<W: Write>(&self, mut w: W) -> std::io::Result<()> {
        writeln!(
            w,
            "frequency_hz,amplitude_m,gain,stopper_engaged,max_lift_m,derailed"
        )?;
        for p in &self.points {
            writeln!(
                w,
                "{:.4},{:.6e},{:.6},{},{:.6e},{}",
                p.frequency,
                p.amplitude,
                p.gain,
                u8::from(p.stopper_engaged),
                p.max_lift,
                u8::from(p.derailed)
            )?;
        }
        Ok(())
    }
}

/// `Y_d = (a / w²) e(t) sin(w t)` with the raised-cosine envelope `e` over `ramp` s (see the
/// module doc), sampled at `dt` for `duration` s; velocity and acceleration exact.
pub fn ramped_sine_deck(acc: f64, freq: f64, ramp: f64, duration: f64, dt: f64) -> DeckMotion {
    let w = 2.0 * PI * freq;
    let amp = acc / (w * w);
    let n = (duration / dt).round() as usize + 1;
    let mut d = DeckMotion {
        dt,
        ..DeckMotion::default()
    };
    let k = if ramp > 0.0 { PI / ramp } else { 0.0 };
    for i in 0..n {
        let t = i as f64 * dt;
        let (e, e1, e2) = if t < ramp {
            (
                0.5 * (1.0 - (k * t).cos()),
                0.5 * k * (k * t).sin(),
                0.5 * k * k * (k * t).cos(),
            )
        } else {
            (1.0, 0.0, 0.0)
        };
        let (s, c) = (w * t).sin_cos();
        d.lateral.push(amp * e * s);
        d.lateral_vel.push(amp * (e1 * s + e * w * c));
        d.lateral_acc
            .push(amp * (e2 * s + 2.0 * e1 * w * c - e * w * w * s));
    }
    d
}

/// One sweep frequency (see the module doc).
pub fn sweep_point<C: WheelRail>(p: &Prepared<'_, C>, cfg: &SweepConfig, freq: f64) -> SweepPoint {
    let period = 1.0 / freq;
    let ramp = cfg.ramp_cycles * period;
    let start = ramp + cfg.settle_cycles * period;
    let total = start + cfg.measure_cycles * period;
    let deck = ramped_sine_deck(cfg.acc_amplitude, freq, ramp, total, 1e-3);
    let every = 10;
    let sim = SimConfig {
        dt: cfg.dt,
        tail: 0.0,
        stop_at_lift: Some(DERAIL_LIFT),
        record_every: Some(every),
        ..SimConfig::default()
    };
    let r = p.run(Some(&deck), &sim);
    let h = r.histories.unwrap_or_default();
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    let mut engaged = false;
    for i in 0..h.t.len() {
        if h.t[i] >= start {
            let rel = h.car_y[i] - h.deck_y[i];
            lo = lo.min(rel);
            hi = hi.max(rel);
            engaged |= h.stopper[i].iter().any(|f| *f != 0.0);
        }
    }
    let completed = matches!(r.outcome, Outcome::Completed);
    // (a NaN lift counts as derailed)
    let below = r.max_lift < DERAIL_LIFT;
    let derailed = !completed || !below;
    let amplitude = if !derailed && hi >= lo {
        0.5 * (hi - lo)
    } else {
        f64::NAN
    };
    let w = 2.0 * PI * freq;
    SweepPoint {
        frequency: freq,
        amplitude,
        gain: amplitude / (cfg.acc_amplitude / (w * w)),
        stopper_engaged: engaged,
        max_lift: r.max_lift,
        derailed,
    }
}

/// The frequency sweep of docs/METHOD.md section 3.5.
pub fn sweep<C: WheelRail>(p: &Prepared<'_, C>, cfg: &SweepConfig) -> SweepResult {
    let points: Vec<SweepPoint> = cfg
        .frequencies
        .iter()
        .map(|&f| sweep_point(p, cfg, f))
        .collect();
    let peak_frequency = points
        .iter()
        .filter(|p| !p.derailed && p.amplitude.is_finite())
        .max_by(|a, b| a.amplitude.total_cmp(&b.amplitude))
        .map_or(f64::NAN, |p| p.frequency);
    SweepResult {
        points,
        peak_frequency,
    }
}

/// The closed-form sway-roll modes of the car body (see the module doc).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SwayRoll {
    /// Undamped natural frequencies (Hz), lower first.
    pub frequencies: [f64; 2],
    /// Roll-centre height of each mode above the rail top (m): where the body does not move
    /// laterally.
    pub roll_centres: [f64; 2],
    /// Body stiffness matrix in `(y, phi)` with the frames eliminated (N/m, N/rad, N m/rad).
    pub stiffness: [[f64; 2]; 2],
}

/// Per-bogie stiffness and damping matrices in `(y, phi, phi_f)` (see the module doc).
fn bogie_matrices(
    v: &Vehicle,
    r0: f64,
    stopper_closed: bool,
    gravity: bool,
) -> ([[f64; 3]; 3], [[f64; 3]; 3]) {
    let g = &v.geometry;
    let (m, hc) = (v.car.mass, v.car.height);
    let (mf, hf, hp) = (v.frame.mass, v.frame.height, r0);
    let (hs, hst) = (g.secondary_height, g.stopper_height);
    let mut k = [[0.0f64; 3]; 3];
    let mut c = [[0.0f64; 3]; 3];
    let add = |mat: &mut [[f64; 3]; 3], s: f64, a: [f64; 3]| {
        for i in 0..3 {
            for j in 0..3 {
                mat[i][j] += s * a[i] * a[j];
            }
        }
    };
    let lateral = [1.0, -(hs - hc), hs - hp];
    let roll = [0.0, 1.0, -1.0];
    let frame = [0.0, 0.0, 1.0];
    let (bs2, bp2) = (g.secondary_half_span.powi(2), g.primary_half_span.powi(2));
    add(&mut k, 2.0 * v.secondary.ky, lateral);
    add(&mut c, 2.0 * v.secondary.cy.initial_slope(), lateral);
    add(&mut k, 2.0 * v.secondary.kz * bs2 + v.anti_roll, roll);
    add(&mut c, 2.0 * v.secondary.cz.initial_slope() * bs2, roll);
    add(&mut k, 4.0 * v.primary.kz * bp2, frame);
    add(&mut c, 4.0 * v.primary.cz.initial_slope() * bp2, frame);
    if stopper_closed {
        add(&mut k, v.stopper.k, [1.0, -(hst - hc), hst - hp]);
    }
    if gravity {
        let ws = 0.5 * m * GRAVITY;
        k[1][1] -= ws * (hc - hs);
        k[2][2] -= (ws * (hs - hp)) + mf * GRAVITY * (hf - hp);
        // the load path through the sheared air springs: + ws (phi + phi_f) s_s / 2
        let both = [0.0, 1.0, 1.0];
        for i in 0..3 {
            for j in 0..3 {
                k[i][j] += 0.5 * ws * (both[i] * lateral[j] + lateral[i] * both[j]);
            }
        }
    }
    (k, c)
}

/// The car body's closed-form sway-roll modes for `v` with wheel-centre height `r0` (m), the
/// stoppers open or closed (engaged at their stiffness), with or without the gravity terms.
pub fn sway_roll_modes(v: &Vehicle, r0: f64, stopper_closed: bool, gravity: bool) -> SwayRoll {
    let (m, jx, hc) = (v.car.mass, v.car.jx, v.car.height);
    let (k, _) = bogie_matrices(v, r0, stopper_closed, gravity);
    let kc: [[f64; 2]; 2] = std::array::from_fn(|i| {
        std::array::from_fn(|j| 2.0 * (k[i][j] - k[i][2] * k[2][j] / k[2][2]))
    });
    // det(K - w² M) = 0: m J w⁴ - (K00 J + K11 m) w² + det K = 0
    let b = kc[0][0] * jx + kc[1][1] * m;
    let det = kc[0][0] * kc[1][1] - kc[0][1] * kc[1][0];
    let disc = (b * b - 4.0 * m * jx * det).max(0.0).sqrt();
    let w2 = [(b - disc) / (2.0 * m * jx), (b + disc) / (2.0 * m * jx)];
    let freq = w2.map(|x| x.max(0.0).sqrt() / (2.0 * PI));
    // mode shape (y, phi) = (-K01, K00 - w² m): roll centre h_c + y/phi
    let centre = w2.map(|x| hc - kc[0][1] / (kc[0][0] - x * m));
    SwayRoll {
        frequencies: freq,
        roll_centres: centre,
        stiffness: kc,
    }
}

/// Whether the linearised model's car body carries the weight's terms: its roll stiffness must
/// be the elastic closed form `4 k_zs b_s² + 2 k_ar + 4 k_ys (h_s - h_c)²` within 1 % (in the
/// CG's coordinates the weight's `-m g (h_c - h_s)` and the load path's `+m g (h_c - h_s)`
/// cancel there), and its lateral-roll coupling is the elastic `4 k_ys (h_c - h_s)` plus
/// `m g / 2` with the gravitational stiffness (`Some(true)`), or without it (`Some(false)`);
/// `None` when neither holds (the model and the closed form disagree). Returns the model's
/// coupling too (N/rad).
pub fn roll_stiffness_includes_weight<C: WheelRail>(
    v: &Vehicle,
    p: &Prepared<'_, C>,
) -> (Option<bool>, f64) {
    let g = &v.geometry;
    let h = v.car.height - g.secondary_height;
    let elastic = 4.0 * v.secondary.kz * g.secondary_half_span.powi(2)
        + 2.0 * v.anti_roll
        + 4.0 * v.secondary.ky * h * h;
    let coupling = 4.0 * v.secondary.ky * h;
    let weight = 0.5 * v.car.mass * GRAVITY;
    let km = super::modes::track_matrices(p).k;
    let (k, kc) = (
        km[(dof::CAR_PHI, dof::CAR_PHI)],
        km[(dof::CAR_Y, dof::CAR_PHI)],
    );
    if (k - elastic).abs() >= 0.01 * elastic.abs() {
        return (None, kc);
    }
    let close = |x: f64| (kc - x).abs() < 0.01 * x.abs();
    let answer = if close(coupling) {
        Some(false)
    } else if close(coupling + weight) {
        Some(true)
    } else {
        None
    };
    (answer, kc)
}

/// Complex numbers as `(re, im)`.
type Cx = (f64, f64);

fn cmul(a: Cx, b: Cx) -> Cx {
    (a.0 * b.0 - a.1 * b.1, a.0 * b.1 + a.1 * b.0)
}

fn cdiv(a: Cx, b: Cx) -> Cx {
    let d = b.0 * b.0 + b.1 * b.1;
    ((a.0 * b.0 + a.1 * b.1) / d, (a.1 * b.0 - a.0 * b.1) / d)
}

/// The same 2-DOF car body with the suspension's linear damping (secondary lateral and vertical
/// dampers, primary vertical dampers, at their initial slopes) under a lateral rail acceleration
/// of unit amplitude: the frequency (Hz) at which the car-body CG's displacement relative to the
/// rails peaks, and that peak (m per m/s²), scanned from 0.05 to 3 Hz by 0.0005 Hz. This is the
/// closed-form counterpart of the sweep's peak; with the strong lateral damping of the default
/// set it lies 4-12 % below the undamped frequency.
pub fn sway_roll_response_peak(
    v: &Vehicle,
    r0: f64,
    stopper_closed: bool,
    gravity: bool,
) -> (f64, f64) {
    let (m, jx) = (v.car.mass, v.car.jx);
    let (k, c) = bogie_matrices(v, r0, stopper_closed, gravity);
    let mut best = (f64::NAN, 0.0);
    for i in 0..=5900 {
        let f = 0.05 + 0.0005 * i as f64;
        let w = 2.0 * PI * f;
        // per-bogie dynamic stiffness with half the body's mass and inertia; the frame massless
        let d: [[Cx; 3]; 3] = std::array::from_fn(|a| {
            std::array::from_fn(|b| {
                let mass = match (a, b) {
                    (0, 0) => 0.5 * m,
                    (1, 1) => 0.5 * jx,
                    _ => 0.0,
                };
                (k[a][b] - w * w * mass, w * c[a][b])
            })
        });
        let dc: [[Cx; 2]; 2] = std::array::from_fn(|a| {
            std::array::from_fn(|b| {
                let s = cdiv(cmul(d[a][2], d[2][b]), d[2][2]);
                (2.0 * (d[a][b].0 - s.0), 2.0 * (d[a][b].1 - s.1))
            })
        });
        // relative coordinates: inertial load -m (per unit rail acceleration) on y
        let det = {
            let p = cmul(dc[0][0], dc[1][1]);
            let q = cmul(dc[0][1], dc[1][0]);
            (p.0 - q.0, p.1 - q.1)
        };
        let y = cdiv((-m * dc[1][1].0, -m * dc[1][1].1), det);
        let amp = y.0.hypot(y.1);
        if amp > best.1 {
            best = (f, amp);
        }
    }
    best
}

/// One hunting run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HuntingRun {
    /// Speed (m/s).
    pub speed: f64,
    /// Largest lateral wheelset displacement over the last second (m).
    pub final_amplitude: f64,
    /// True when the disturbance decayed (final amplitude < disturbance / 2).
    pub decays: bool,
}

/// Hunting search result.
#[derive(Debug, Clone, PartialEq)]
pub struct HuntingResult {
    /// Runs in speed order (stops after the first unstable one).
    pub runs: Vec<HuntingRun>,
    /// First speed at which the disturbance did not decay (m/s), if any.
    pub critical_speed: Option<f64>,
}

/// Response to a lateral disturbance of wheelset 0 at `speed` (m/s) on a rigid unexcited track.
pub fn hunting_run<C: WheelRail>(
    vehicle: &Vehicle,
    contact: &C,
    speed: f64,
    disturbance: f64,
    duration: f64,
) -> Result<HuntingRun, VehicleError> {
    let track = TrackParams {
        rigid: true,
        ..TrackParams::default()
    };
    let p = Prepared::new(vehicle, &track, contact, speed)?;
    let cfg = SimConfig {
        tail: duration,
        stop_at_lift: None,
        record_every: Some(10),
        initial_displacement: vec![(dof::wheelset(0), disturbance)],
        ..SimConfig::default()
    };
    let r = p.run(None, &cfg);
    let h = r.histories.unwrap_or_default();
    let t_end = h.t.last().copied().unwrap_or(0.0);
    let mut amp: f64 = 0.0;
    for i in 0..h.t.len() {
        if h.t[i] >= t_end - 1.0 {
            for k in 0..4 {
                amp = amp.max((h.wheelset_y[i][k] - p.x0[dof::wheelset(k)]).abs());
            }
        }
    }
    let ok = matches!(r.outcome, Outcome::Completed);
    let final_amplitude = if ok { amp } else { f64::INFINITY };
    Ok(HuntingRun {
        speed,
        final_amplitude,
        decays: final_amplitude < 0.5 * disturbance,
    })
}

/// Steps through `speeds` (m/s, increasing) until a 3 mm-type disturbance no longer decays.
pub fn hunting_critical_speed<C: WheelRail>(
    vehicle: &Vehicle,
    contact: &C,
    speeds: &[f64],
    disturbance: f64,
    duration: f64,
) -> Result<HuntingResult, VehicleError> {
    let mut runs = Vec::new();
    for &v in speeds {
        let r = hunting_run(vehicle, contact, v, disturbance, duration)?;
        runs.push(r);
        if !r.decays {
            return Ok(HuntingResult {
                runs,
                critical_speed: Some(v),
            });
        }
    }
    Ok(HuntingResult {
        runs,
        critical_speed: None,
    })
}
