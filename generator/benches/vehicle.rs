//! Vehicle simulator benchmarks: real-time factor and where the time goes.
//!
//! Input: a bridge-like deck motion, the absolute response of a 2 Hz, 5 % SDOF to an enveloped
//! Gaussian white-noise ground acceleration (fixed seed) scaled to PGA 2 m/s², dt = 1e-4 s.
//! Real-time factor = simulated seconds / wall seconds = `SIM_S / (time per iteration)`.
//!
//! * `run_nonlinear`: the full model with `NonlinearContact` (default contact).
//! * `run_simple`: the same with the simplified stand-in contact.
//! * `run_constant_contact`: contact replaced by constant static wheel loads (suspension,
//!   rails, integration and driver overhead only), so that the contact's share of a step is the
//!   difference.
//! * `contact_8_wheels`, `suspension_elements`: one time step's share of each.
//! * `vehicle_fema1_pga2_2hz`: the benchmark case, FEMA P695 far-field record 1
//!   (first component, from the real records beside the workspace, see `common/fema_case.rs`;
//!   skipped with a notice when missing) scaled to PGA 2 m/s² on the campaign's 2 Hz, 5 % SDOF
//!   bridge, full model, dt = 1e-4 s, the campaign's run settings (2 s tail, stop at 28 mm):
//!   32 s simulated; also printed as a best-of-3 real-time factor with the constant-contact
//!   split.
//!
//! Run: `cargo bench -p generator --bench vehicle`. Wall times depend on the machine and its
//! load; compare builds alternated on the same machine, and check bit-exactness of an
//! optimisation with the `perf_check` example. The measured figures and their history are in
//! docs/PERFORMANCE.md (the `rtf` example runs the FEMA case alone).
// criterion's macros generate undocumented functions.
#![allow(missing_docs)]
#[path = "common/fema_case.rs"]
mod fema_case;

use criterion::{criterion_group, criterion_main, Criterion};
use generator::bridge::deck::DeckMotion;
use generator::contact::simple::SimpleContact;
use generator::contact::{ContactConfig, NonlinearContact};
use generator::track::TrackParams;
use generator::vehicle::model::{dof, N_DOF};
use generator::vehicle::system::wheelset_state;
use generator::vehicle::{Prepared, SimConfig, Vehicle};
use generator::wheel_rail::{RailState, Side, WheelRail, WheelResult, WheelsetState};
use rand::SeedableRng;
use rand_distr::{Distribution, Normal};
use std::hint::black_box;
use std::time::Instant;

/// Simulated seconds per iteration.
const SIM_S: f64 = 3.0;

/// Deck motion of a 2 Hz, 5 % SDOF under enveloped white noise of PGA 2 m/s² (duration s).
fn bridge_deck(duration: f64) -> DeckMotion {
    let dt = 1e-3;
    let n = (duration / dt) as usize + 1;
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
    let normal = Normal::new(0.0, 1.0).unwrap();
    let mut ag: Vec<f64> = (0..n)
        .map(|i| {
            let t = i as f64 * dt;
            let env = (t / 2.0).min(1.0) * (-(t - 8.0).max(0.0) / 6.0).exp();
            env * normal.sample(&mut rng)
        })
        .collect();
    // Smooth to a band-limited ground motion (moving average over 20 ms), scale to PGA 2.
    let w = 20;
    let raw = ag.clone();
    for (i, a) in ag.iter_mut().enumerate() {
        let lo = i.saturating_sub(w / 2);
        let hi = (i + w / 2).min(n - 1);
        *a = raw[lo..=hi].iter().sum::<f64>() / (hi - lo + 1) as f64;
    }
    let pga = ag.iter().fold(0.0f64, |m, a| m.max(a.abs()));
    ag.iter_mut().for_each(|a| *a *= 2.0 / pga);
    // SDOF relative response by central differences on substeps; absolute deck motion.
    let (om, zeta) = (2.0 * std::f64::consts::PI * 2.0, 0.05);
    let sub = 10;
    let h = dt / sub as f64;
    let (mut u, mut v) = (0.0, 0.0);
    let (mut yg, mut vg) = (0.0, 0.0);
    let mut d = DeckMotion {
        dt,
        ..DeckMotion::default()
    };
    for i in 0..n {
        let acc_d = -(2.0 * zeta * om * v + om * om * u);
        d.lateral.push(yg + u);
        d.lateral_vel.push(vg + v);
        d.lateral_acc.push(acc_d);
        let a_next = if i + 1 < n { ag[i + 1] } else { 0.0 };
        for k in 0..sub {
            let a = ag[i] + (a_next - ag[i]) * k as f64 / sub as f64;
            let acc = -a - 2.0 * zeta * om * v - om * om * u;
            v += acc * h;
            u += v * h;
        }
        vg += 0.5 * (ag[i] + a_next) * dt;
        yg += vg * dt;
    }
    d
}

/// The deck motion of the benchmark case ([`fema_case::fema1_deck`]); `None` (with a notice) when
/// the FEMA folder is missing or unreadable.
fn fema_deck() -> Option<(String, DeckMotion)> {
    let Some(dir) = fema_case::fema_dir() else {
        eprintln!(
            "notice: ../shared/records/fema-p695-far-field not found; skipping the FEMA bench"
        );
        return None;
    };
    fema_case::fema1_deck(&dir)
        .map_err(|e| eprintln!("notice: {e}; skipping the FEMA bench"))
        .ok()
}

/// Best of `n` wall times (s) of `f`.
fn best_of<T>(n: usize, mut f: impl FnMut() -> T) -> f64 {
    (0..n)
        .map(|_| {
            let t0 = Instant::now();
            black_box(f());
            t0.elapsed().as_secs_f64()
        })
        .fold(f64::INFINITY, f64::min)
}

/// Contact replaced by constant static wheel loads (for the cost split).
struct ConstantContact {
    loads: [f64; 8],
    r0: f64,
    a: f64,
}

impl WheelRail for ConstantContact {
    fn evaluate(&self, side: Side, ws: &WheelsetState, _: &RailState, _: f64) -> WheelResult {
        // The wheelset index is not passed; all loads are equal at rest (checked in the tests).
        let fz = self.loads[0] + 1e-12 * ws.z;
        let mut r = WheelResult {
            n_patches: 1,
            ..WheelResult::default()
        };
        r.force = [0.0, 0.0, fz];
        r.moment = [side.sign() * self.a * fz, 0.0, 0.0];
        r.rail_force = [0.0, -fz];
        r
    }
    fn nominal_radius(&self) -> f64 {
        self.r0
    }
    fn half_contact_spacing(&self) -> f64 {
        self.a
    }
}

fn benches(c: &mut Criterion) {
    let v = Vehicle::default_set();
    let track = TrackParams::default();
    let deck = bridge_deck(SIM_S);
    let cfg = SimConfig {
        tail: 0.0,
        stop_at_lift: None,
        ..SimConfig::default()
    };
    let nl = NonlinearContact::new(&ContactConfig::default()).unwrap();
    let simple = SimpleContact::default();
    let p_nl = Prepared::new(&v, &track, &nl, 300.0 / 3.6).unwrap();
    let p_s = Prepared::new(&v, &track, &simple, 300.0 / 3.6).unwrap();
    let cc = ConstantContact {
        loads: p_nl.wheel_loads,
        r0: nl.nominal_radius(),
        a: nl.half_contact_spacing(),
    };
    let p_c = Prepared::new(&v, &track, &cc, 300.0 / 3.6).unwrap();
    let r = p_nl.run(Some(&deck), &cfg);
    eprintln!(
        "bench input: max lift {:.2} mm, outcome {:?}",
        r.max_lift * 1e3,
        r.outcome
    );

    let mut g = c.benchmark_group("vehicle");
    g.sample_size(10);
    g.bench_function("run_nonlinear_3s", |b| {
        b.iter(|| black_box(p_nl.run(Some(&deck), &cfg)).max_lift)
    });
    g.bench_function("run_simple_3s", |b| {
        b.iter(|| black_box(p_s.run(Some(&deck), &cfg)).max_lift)
    });
    g.bench_function("run_constant_contact_3s", |b| {
        b.iter(|| black_box(p_c.run(Some(&deck), &cfg)).max_lift)
    });
    g.finish();

    if let Some((name, fema)) = fema_deck() {
        // the campaign's run settings: 2 s tail, stop at 28 mm
        let cfg = SimConfig::default();
        let r = p_nl.run(Some(&fema), &cfg);
        let (t_nl, t_c) = (
            best_of(3, || p_nl.run(Some(&fema), &cfg)),
            best_of(3, || p_c.run(Some(&fema), &cfg)),
        );
        eprintln!(
            "FEMA record 1 ({name}), PGA 2 m/s², 2 Hz bridge: {:.1} s simulated, max lift {:.2} mm, \
             outcome {:?}; best of 3: full model {:.3} s (real-time factor {:.1}), constant \
             contact {:.3} s (contact {:.0} % of the run)",
            r.time,
            r.max_lift * 1e3,
            r.outcome,
            t_nl,
            r.time / t_nl,
            t_c,
            100.0 * (t_nl - t_c) / t_nl
        );
        let mut g = c.benchmark_group("vehicle_fema1_pga2_2hz");
        g.sample_size(10);
        g.bench_function("run_nonlinear", |b| {
            b.iter(|| black_box(p_nl.run(Some(&fema), &cfg)).max_lift)
        });
        g.bench_function("run_constant_contact", |b| {
            b.iter(|| black_box(p_c.run(Some(&fema), &cfg)).max_lift)
        });
        g.finish();
    }

    let mut g = c.benchmark_group("vehicle_step_parts");
    let x = p_nl.x0;
    let mut xs = x;
    xs[dof::wheelset(0)] += 0.004;
    xs[dof::wheelset(0) + 3] += 0.001;
    let vel = [0.01; N_DOF];
    // the wheelsets of `xs`, lateral velocity 0.01 m/s
    let mut v_lat = [0.0; N_DOF];
    (0..4).for_each(|k| v_lat[dof::wheelset(k)] = 0.01);
    let ws: [WheelsetState; 4] = std::array::from_fn(|k| wheelset_state(&xs, &v_lat, k));
    g.bench_function("contact_8_wheels_nonlinear", |b| {
        b.iter(|| {
            let mut s = 0.0;
            for w in black_box(&ws) {
                for side in [Side::Left, Side::Right] {
                    s += nl.evaluate(side, w, &RailState::default(), 83.33).force[2];
                }
            }
            s
        })
    });
    g.bench_function("contact_8_wheels_nonlinear_together", |b| {
        let mut out = [WheelResult::default(); 8];
        b.iter(|| {
            nl.evaluate_wheels(black_box(&ws), &[RailState::default(); 8], 83.33, &mut out);
            out.iter().map(|r| r.force[2]).sum::<f64>()
        })
    });
    g.bench_function("suspension_elements", |b| {
        let mut q = [0.0; N_DOF];
        let mut sd = vec![0.0; p_nl.model.n_internal];
        b.iter(|| {
            p_nl.model
                .add_element_forces(black_box(&xs), &vel, &p_nl.s0, &mut q, &mut sd);
            q[0]
        })
    });
    g.finish();
}

criterion_group!(vehicle, benches);
criterion_main!(vehicle);
