//! Bit-exactness check for simulator optimisations: prints the complete results of a fixed set
//! of full-model runs (FEMA far-field records, first components, through the campaign's SDOF
//! bridge and deck motion), with the decimated time histories reduced to a hash of their bits.
//! Save the output before a change and compare it after: any difference in any digit shows.
//!
//! Run: `cargo run --release -p generator --example perf_check > before.txt` (from the workspace
//! root; needs `../shared/records/fema-p695-far-field`, else it says so and exits).
#[path = "../benches/common/fema_case.rs"]
mod fema_case;

use generator::bridge::{deck_motion, Sdof};
use generator::contact::{ContactConfig, NonlinearContact};
use generator::records::{self, ComponentChoice};
use generator::track::irregularity::{IrregularitySettings, TrackIrregularity};
use generator::track::TrackParams;
use generator::vehicle::{Histories, Prepared, SimConfig, Vehicle};
use std::sync::Arc;

/// FNV-1a over the bits of every recorded value.
fn hash_histories(h: &Histories) -> u64 {
    let mut s: u64 = 0xcbf2_9ce4_8422_2325;
    let mut put = |x: f64| {
        for b in x.to_bits().to_le_bytes() {
            s ^= u64::from(b);
            s = s.wrapping_mul(0x0100_0000_01b3);
        }
    };
    for i in 0..h.t.len() {
        put(h.t[i]);
        h.lift[i].iter().for_each(|&x| put(x));
        h.leading_forces[i].iter().for_each(|&x| put(x));
        put(h.car_y[i]);
        put(h.car_roll[i]);
        put(h.deck_y[i]);
        h.stopper[i].iter().for_each(|&x| put(x));
        h.wheelset_y[i].iter().for_each(|&x| put(x));
        h.stopper_deflection[i].iter().for_each(|&x| put(x));
    }
    s
}

fn main() {
    let Some(dir) = fema_case::fema_dir() else {
        eprintln!("notice: ../shared/records/fema-p695-far-field not found; nothing to check");
        return;
    };
    let recs: Vec<_> = records::read_folder(&dir, ComponentChoice::First)
        .expect("FEMA records")
        .into_iter()
        .map(|r| r.scaled_to_pga(1.0))
        .collect();
    let vehicle = Vehicle::from_set("crh380a").expect("vehicle");
    let contact = NonlinearContact::new(&ContactConfig::default()).expect("contact");
    let track = TrackParams::default();
    let speed = 300.0 / 3.6;
    let prepared = Prepared::new(&vehicle, &track, &contact, speed).expect("prepared");
    let irr = std::sync::OnceLock::new();
    let irr = || {
        irr.get_or_init(|| {
            Arc::new(TrackIrregularity::synthesise(
                &IrregularitySettings::default(),
                speed * 40.0 + 60.0,
                0.25,
            ))
        })
        .clone()
    };
    // `PERF_CHECK_CASES=0,2`: only those cases (for profiling)
    let only: Option<Vec<usize>> = std::env::var("PERF_CHECK_CASES")
        .ok()
        .map(|v| v.split(',').filter_map(|c| c.trim().parse().ok()).collect());
    // (record, bridge Hz, PGA m/s², irregularity, max duration s)
    let cases: &[(usize, f64, f64, bool, f64)] = &[
        (0, 2.0, 2.0, false, 12.0),
        (0, 1.0, 6.0, false, 12.0),
        (1, 3.0, 4.0, false, 10.0),
        (2, 0.75, 8.0, false, 12.0),
        (3, 1.5, 12.0, false, 12.0),
        (0, 2.0, 5.0, true, 12.0),
        (4, 2.5, 16.0, true, 10.0),
    ];
    // `PERF_CHECK_SECONDS=4`: shorter records (for profiling; the results then differ)
    let cap: f64 = std::env::var("PERF_CHECK_SECONDS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(f64::INFINITY);
    for (ci, &(ri, f, pga, with_irr, dmax)) in cases.iter().enumerate() {
        let dmax = dmax.min(cap);
        if only.as_ref().is_some_and(|o| !o.contains(&ci)) {
            continue;
        }
        let r = &recs[ri];
        let n = ((dmax / r.dt).floor() as usize + 1).min(r.acc.len());
        let acc: Vec<f64> = r.acc[..n].iter().map(|a| a * pga).collect();
        let deck = deck_motion(&Sdof::from_frequency(f, 0.05), &acc, r.dt);
        let cfg = SimConfig {
            speed,
            record_every: Some(10),
            irregularity: with_irr.then(irr),
            ..SimConfig::default()
        };
        let t0 = std::time::Instant::now();
        let mut res = prepared.run(Some(&deck), &cfg);
        let wall = t0.elapsed().as_secs_f64();
        eprintln!(
            "case {ci}: {:.2} s simulated in {wall:.3} s, real-time factor {:.1}",
            res.time,
            res.time / wall
        );
        let h = res.histories.take().map(|h| hash_histories(&h));
        println!(
            "rec {ri} ({}) f {f} pga {pga} irr {with_irr}: {res:?} histories {h:016x?}",
            r.name
        );
    }
}
