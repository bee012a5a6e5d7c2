//! Vehicle simulator benchmarks: real-time factor and where the time goes.
//!
//! Input: a bridge-like deck motion, the absolute response of a 2 Hz, 5 % SDOF to an enveloped
//! Gaussian white-noise ground acceleration (fixed seed) scaled to PGA 2 m/s², dt = 1e-4 s.
//! Real-time factor = simulated seconds / wall seconds = `SIM_S / (time per iteration)`.
//!
//! * `run_nonlinear`: the full model with `NonlinearContact` (default contact).
//! * `run_simple`: the same with the simplified stand-in contact.
//! * `run_constant_contact`: contact replaced by constant static wheel loads (suspension,
//!   rails, integration and driver overhead only).
//! * `contact_8_wheels`, `suspension_elements`: one time step's share of each.
//! * `vehicle_fema1_pga2_2hz`: the case, FEMA P695 far-field record 1 (first component,
//!   from `../shared` beside the workspace; skipped with a notice when missing) scaled to PGA
//!   2 m/s² on the campaign's 2 Hz, 5 % SDOF bridge, full model, dt = 1e-4 s, the campaign's run
//!   settings (2 s tail, stop at 28 mm): 32 s simulated; also printed as a best-of-3 real-time
//!   factor with the constant-contact split.
//!
//! Run: `cargo bench -p generator --bench vehicle`.
//!
//! Measured on the 2-core development machine while it was shared with a running campaign and
//! other builds (load average 5-7, so the wall times below vary by up to 1.7x between runs of
//! the same binary; compare like with like), before (05411e0) and after the bit-exact
//! optimisations of the `perf` branch, two alternating runs each:
//!
//! | | before | after |
//! |---|---|---|
//! | FEMA 1, PGA 2, 2 Hz, best of 3 (real-time factor) | 0.66-0.97 s (33-48) | 0.59-0.87 s (37-55) |
//! | FEMA 1 criterion mean (real-time factor) | 1.02-1.03 s (31) | 0.64-0.88 s (36-50) |
//! | FEMA 1 constant contact, best of 3 (share of contact) | 0.16-0.24 s (75-76 %) | 0.16-0.24 s (72-73 %) |
//! | run_nonlinear_3s (real-time factor) | 58-86 ms (35-52) | 78-85 ms (35-38) |
//! | contact_8_wheels / suspension_elements | 1.88-1.98 µs / 0.42 µs | 1.35-2.01 µs / 0.38-0.43 µs |
//!
//! A cleaner before/after: the `perf_check` example's seven runs, the two binaries alternated,
//! best of 5 each: 8-12 % less wall time in every run; its case 0 (FEMA 1, PGA 2, 2 Hz, first
//! 12 s plus the 2 s tail) went from a real-time factor of 44 to 50.
//!
//! Instructions per step (valgrind callgrind, FEMA 1 at PGA 2 on the 2 Hz bridge, first 6 s plus
//! the 2 s tail; independent of the load): 23 060 before, 21 890 after (-5 %): contact 12 040
//! (55 %; 1 500 per wheel), suspension elements 5 460 (25 %), integration, rail oscillators,
//! deck interpolation, lift and divergence checks 4 390 (20 %). In time the contact's share is
//! larger (73-76 % from the constant-contact runs: its table lookups and branches run at a lower
//! instruction rate than the suspension's straight-line loops). On an unloaded core the earlier
//! measurement (contact at 39fb3d4) was run_nonlinear 56.5 ms per 3 s (real-time factor 53).
//!
//! Per-cell summaries of the contact tables (80f6977, bit-identical: `perf_check` output
//! unchanged): instructions per step over the whole run (FEMA 1, PGA 2, 2 Hz, 32 s, 319,800
//! steps) 22 035 -> 19 716 (-10.5 %), contact 12 210 -> 9 890 (1 526 -> 1 236 per wheel),
//! suspension elements about 5 250 and the rest about 4 580 unchanged. Wall time, the two
//! builds alternated three times on the same FEMA run with the other core busy: 0.591-0.603 s ->
//! 0.538-0.546 s (-9 %). This bench afterwards (one core busy): FEMA 1 best of 3 0.530 s
//! (real-time factor 60.3), criterion mean 535 ms (60), constant contact 0.16-0.18 s (contact
//! about 66-70 % of the run), contact_8_wheels 1.10 µs, suspension_elements 0.29 µs;
//! run_nonlinear_3s 47.6 ms (63).
//!
//! The eight wheels together (all bit-identical: `perf_check` output unchanged, and the test
//! `eight_wheels_at_once_are_the_wheels_one_by_one`). `WheelRail::evaluate_wheels` evaluates a
//! car's wheels in passes (all poses, then all table lookups, then all forces) instead of one
//! wheel after another, so that the wheels' independent chains of square roots, divisions and
//! dependent loads overlap in the out-of-order core; a lookup with a single candidate goes
//! straight to its record; the contact angle is kept as its sine and cosine (the atan2 left the
//! time loop). Same idle machine, the builds alternated five times (best of 5 of 3 runs each):
//! FEMA 1 0.52 s (RTF 61.5) -> three passes 0.45 s (71) -> single-candidate path 0.41 s (77.7)
//! -> two-pass lookups 0.41 s (78.7) -> no atan2 0.39 s (81). This bench afterwards, idle:
//! FEMA 1 best of 3 0.396 s (real-time factor 80.8), criterion mean 402.8 ms (79.4), constant
//! contact 0.165 s (contact 59 % of the run); contact_8_wheels_nonlinear 1.06 µs one wheel after
//! another against 0.60 µs together (contact_8_wheels_nonlinear_together), suspension_elements
//! 0.29 µs; run_nonlinear_3s 33.8 ms (89). Instructions per step went up (19 716 -> 20 135, the
//! eight wheels' patch records cleared at once), the time down: the gain is overlap, not
//! fewer instructions. Tried and dropped, no gain or slower: the suspension's tensions first
//! and their sums after (in chunks, or coordinate by coordinate from a column form of the rows),
//! rows padded to a fixed length of 5, hoisting the two divisions by the speed, a divergence
//! test that skips the sum.
//!
//! The target of 100 is still not met: at 1.0 µs per step (1.25 µs now) with 0.52 µs outside
//! the contact (constant-contact run; suspension 0.29 µs), the eight wheels would have to take
//! 0.48 µs (0.73 µs now). Timing the passes inside a run: poses about 0.14 µs, lookups 0.37 µs,
//! forces 0.23 µs for the eight wheels. What is left is the essential work per wheel (pose
//! trigonometry, one candidate's trace point and rail height, Hertz, Kalker, Shen-Hedrick-Elkins
//! and the moments); the next step would be the poses and forces as structure-of-arrays loops
//! over the wheels for SIMD (estimated 0.1-0.15 µs, not enough alone).
//!
//! The build settings and inlining steps that brought the real-time factor to its present
//! value, with their measurements, are in docs/PERFORMANCE.md, measured with the `rtf` example
//! (`cargo run --release -p generator --example rtf`, a binary that runs only this case).
//!
//! This bench binary is slower than that example by about 5 % with the same code: it also holds
//! the simple and constant contacts, and with three instances of the time loop the compiler
//! inlines differently (`evaluate_wheels` and the suspension loop stay separate functions here;
//! forcing them inline made the example slower and this bench no faster). The generator binary,
//! which runs the campaigns, holds several instances too: there even the suspension element's
//! `tension` and the accelerations had stayed separate functions; always inlining them took a
//! reduced FEMA campaign (2 records x 2 frequencies, one thread) from 6.60 to 6.37 s of CPU
//! (best of 3 alternated), and left the example as it was; the whole FEMA campaign at two
//! threads took 1,568 s of CPU (1,851 s with the previous release, the same bytes). This bench
//! with the default build (`target-cpu=native`): FEMA 1 best of 3 0.325-0.328 s (real-time factor
//! 97.4-98.5), criterion mean 327-339 ms, constant contact 0.139-0.141 s (contact 57 % of the run),
//! run_nonlinear_3s 27.75 ms (108), contact_8_wheels_nonlinear 648 ns one wheel after another and
//! 453 ns together, suspension_elements 285 ns. Built for any x86-64 (`RUSTFLAGS=`): FEMA 1 best
//! of 3 0.355 s (90.1), criterion mean 366.7 ms (87.3), constant contact 0.147 s,
//! contact_8_wheels 878 / 494 ns, suspension_elements 287 ns. Tried and dropped (measured, no gain
//! or slower): resetting only the used fields of a wheel's result, the patch records kept padded
//! through the forces, the two speed divisions hoisted again, the nearest node chosen by selects
//! instead of branches, the forces in three passes (kinematics, creep, sums; 6 % slower: the
//! stores of the intermediate records cost more than the overlap gained), the pose arrays filled
//! in loops instead of `array::from_fn`.
// criterion's macros generate undocumented functions.
#![allow(missing_docs)]
#[path = "common/fema_case.rs"]
mod fema_case;

use criterion::{criterion_group, criterion_main, Criterion};
use generator::contact::{ContactConfig, NonlinearContact};
use generator::motion::DeckMotion;
use generator::track::TrackParams;
use generator::vehicle::model::{dof, N_DOF};
use generator::vehicle::system::CarSystem;
use generator::vehicle::{Prepared, SimConfig, SimpleContact, Vehicle};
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

/// The deck motion of the case ([`fema_case::fema1_deck`]); `None` (with a notice) when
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
    let ws: [WheelsetState; 4] =
        std::array::from_fn(|k| CarSystem::<NonlinearContact>::wheelset_state(&xs, &v_lat, k));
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
