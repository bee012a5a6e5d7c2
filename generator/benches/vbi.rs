//! Coupled train-bridge benchmarks: wall time of the coupled run and of one bridge step.
//!
//! * `coupled_60_spans_8_cars_1s`: the paper's check configuration (60 spans, 8 elements per
//!   span, 4 per pier, 8 cars, dt = 1e-4 s, bridge step 1 ms) for 1 s of a 2 Hz, 2 m/s² harmonic
//!   ground motion; damping frequencies given (no modal analysis inside).
//! * `coupled_60_spans_8_cars_0.2s_substeps_1`: 0.2 s with the bridge stepped every 1e-4 s.
//! * `newmark_step_60_spans`: one Newmark step of the bridge alone.
//! * `lowest_lateral_60_spans`: the subspace iteration for the lowest lateral mode.
//!
//! Run: `cargo bench -p generator --bench vbi`. The whole 20 s check is `generator bridge vbi-check`
//! (its summary prints the wall time of each coupled run).
// criterion's macros generate undocumented functions.
#![allow(missing_docs)]
use criterion::{criterion_group, criterion_main, Criterion};
use generator::bridge::fem::{newmark, FemBridge, FemConfig, Newmark};
use generator::track::TrackParams;
use generator::vbi::{run, VbiConfig};
use generator::vehicle::{default_contact, Prepared, Vehicle};
use std::hint::black_box;

fn harmonic(duration: f64) -> Vec<f64> {
    let n = (duration / 0.01) as usize + 1;
    (0..n)
        .map(|i| 2.0 * (2.0 * std::f64::consts::PI * 2.0 * i as f64 * 0.01).sin())
        .collect()
}

fn bench(c: &mut Criterion) {
    let bridge = FemBridge::new(&FemConfig::table1(20.0)).unwrap();
    let contact = default_contact().unwrap();
    let track = TrackParams {
        h_r: 1.8,
        ..TrackParams::default()
    };
    let p = Prepared::new(&Vehicle::default_set(), &track, &contact, 300.0 / 3.6).unwrap();
    let ag = harmonic(1.0);
    let mut g = c.benchmark_group("vbi");
    g.sample_size(10);
    for (sub, duration) in [(10usize, 1.0), (1, 0.2)] {
        let cfg = VbiConfig {
            duration,
            bridge_substeps: sub,
            damping_freqs: Some((2.87, 4.88)),
            stop_at_lift: None,
            ..VbiConfig::default()
        };
        let name = if sub == 10 {
            "coupled_60_spans_8_cars_1s".to_string()
        } else {
            format!("coupled_60_spans_8_cars_0.2s_substeps_{sub}")
        };
        g.bench_function(name, |b| {
            b.iter(|| black_box(run(&bridge, &p, &ag, 0.01, &cfg).unwrap().max_lift))
        });
    }
    let mut nm = Newmark::new(&bridge, 1e-3, newmark::rayleigh(0.05, 2.87, 4.88)).unwrap();
    let f: Vec<f64> = bridge.influence(1).iter().map(|r| r * 1e3).collect();
    g.bench_function("newmark_step_60_spans", |b| {
        b.iter(|| {
            nm.step(black_box(&f));
        })
    });
    g.bench_function("lowest_lateral_60_spans", |b| {
        b.iter(|| black_box(bridge.lowest_lateral().unwrap().freq_hz))
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
