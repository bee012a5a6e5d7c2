//! Throughput of the scalar time loop against the lockstep lanes, in one run, the two
//! alternated, best of `N` rounds, in simulated seconds per CPU second of the process:
//!
//! * the FEMA benchmark case (record 1, first component, 2 Hz bridge, rail-level deck, the
//!   campaign's run settings) at four PGAs, 0.5 to 2 m/s² (four safe runs of the same length,
//!   so that no lane idles):
//!   `Prepared::run` one after another against `Prepared::run_many` (one lane each);
//! * a reduced FEMA campaign (2 records x frequencies 1 and 2.5 Hz, records cut to 6 s, PGA 4
//!   to 24 by 1, one worker thread): `run_shard` with the scalar loop against the lanes, into
//!   fresh folders; their `pairs.csv` and IDA points must be the same.
//!
//! Run: `cargo run --release -p generator --example lanes_rtf [N]` (from the workspace root;
//! needs `../shared/records/fema-p695-far-field`, else it says so and exits).
#[path = "../benches/common/fema_case.rs"]
mod fema_case;

use generator::bridge::{table1_deck_motion, DeckModel, Sdof};
use generator::campaign::ida::{IdaSettings, Search};
use generator::campaign::run::{self, CampaignSettings, RecordSource, RunOptions};
use generator::campaign::Shard;
use generator::contact::{ContactConfig, NonlinearContact};
use generator::records::{self, ComponentChoice};
use generator::track::TrackParams;
use generator::vehicle::lanes::LaneJob;
use generator::vehicle::{Prepared, SimConfig, SimResult, Vehicle};
use std::time::Instant;

/// CPU time of the whole process (s), user + system, from `/proc/self/stat` (clock ticks of
/// 10 ms); `None` where that file is not there.
fn cpu_seconds() -> Option<f64> {
    let s = std::fs::read_to_string("/proc/self/stat").ok()?;
    // fields after the command name (which is in parentheses and may hold spaces)
    let rest = &s[s.rfind(')')? + 2..];
    let f: Vec<&str> = rest.split_whitespace().collect();
    let utime: f64 = f.get(11)?.parse().ok()?;
    let stime: f64 = f.get(12)?.parse().ok()?;
    Some((utime + stime) / 100.0)
}

/// Runs `f`, returning its result, its CPU time and its wall time (s).
fn timed<T>(f: impl FnOnce() -> T) -> (T, f64, f64) {
    let (c0, t0) = (cpu_seconds(), Instant::now());
    let out = f();
    let wall = t0.elapsed().as_secs_f64();
    let cpu = match (c0, cpu_seconds()) {
        (Some(a), Some(b)) => b - a,
        _ => wall,
    };
    (out, cpu, wall)
}

fn main() {
    let Some((dir, n)) = fema_case::timing_args("lanes_rtf") else {
        return;
    };
    let recs = match records::read_folder(&dir, ComponentChoice::First) {
        Ok(r) => r,
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(1);
        }
    };
    let Some(r) = recs.first().map(|r| r.scaled_to_pga(1.0)) else {
        eprintln!("error: {}: no records", dir.display());
        std::process::exit(1);
    };
    let vehicle = Vehicle::default_set();
    let contact = NonlinearContact::new(&ContactConfig::default()).expect("contact");
    let prepared =
        Prepared::new(&vehicle, &TrackParams::default(), &contact, 300.0 / 3.6).expect("prepared");
    let cfg = SimConfig {
        evaluate_criteria: false,
        ..SimConfig::default()
    };
    let sdof = Sdof::from_frequency(2.0, 0.05);
    let jobs: Vec<LaneJob> = [0.5, 1.0, 1.5, 2.0]
        .iter()
        .map(|&pga| {
            let acc: Vec<f64> = r.acc.iter().map(|a| a * pga).collect();
            LaneJob {
                deck: Some(
                    table1_deck_motion(DeckModel::RailLevel, &sdof, &acc, r.dt).expect("deck"),
                ),
                cfg: cfg.clone(),
            }
        })
        .collect();
    let simulated = |rs: &[SimResult]| rs.iter().map(|r| r.time).sum::<f64>();
    let (mut best_s, mut best_l) = (f64::INFINITY, f64::INFINITY);
    let mut sim_s = 0.0;
    for round in 0..n {
        let (rs, cpu_s, _) = timed(|| {
            jobs.iter()
                .map(|j| prepared.run(j.deck.as_ref(), &j.cfg))
                .collect::<Vec<_>>()
        });
        let (rl, cpu_l, _) = timed(|| prepared.run_many(jobs.clone()));
        if format!("{rs:?}") != format!("{rl:?}") {
            eprintln!("error: the lanes' results differ from the scalar loop's");
            std::process::exit(1);
        }
        sim_s = simulated(&rs);
        best_s = best_s.min(cpu_s);
        best_l = best_l.min(cpu_l);
        eprintln!("round {round}: FEMA case scalar {cpu_s:.3} s, lanes {cpu_l:.3} s of CPU");
    }
    println!(
        "FEMA 1 at PGA 0.5-2 m/s² on the 2 Hz bridge ({sim_s:.1} s simulated), best of {n}: scalar \
         {best_s:.3} s of CPU ({:.1} simulated s per CPU s), lanes {best_l:.3} s ({:.1}), {:.2}x",
        sim_s / best_s,
        sim_s / best_l,
        best_s / best_l
    );

    let settings = CampaignSettings {
        records: RecordSource::Folder {
            path: dir.clone(),
            both: false,
        },
        max_records: Some(2),
        max_duration: Some(6.0),
        freqs: vec![1.0, 2.5],
        ida: IdaSettings {
            start: 4.0,
            step: 1.0,
            cap: 24.0,
            search: Search::Bracket {
                stride: generator::campaign::ida::DEFAULT_STRIDE,
            },
            ..IdaSettings::default()
        },
        ..CampaignSettings::default()
    };
    let inputs = match run::prepare_inputs(&settings, Shard::ALL) {
        Ok(i) => i,
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(1);
        }
    };
    let tmp = std::env::temp_dir().join(format!("lanes-rtf-{}", std::process::id()));
    let (mut best_s, mut best_l) = (f64::INFINITY, f64::INFINITY);
    let mut runs = 0;
    for round in 0..n {
        let one = |scalar: bool| {
            let out = tmp.join(format!("{round}-{scalar}"));
            let opts = RunOptions {
                threads: Some(1),
                scalar_loop: scalar,
                ..RunOptions::default()
            };
            let (res, cpu, _) = timed(|| run::run_shard(&inputs, &out, &opts));
            let _ = std::fs::remove_dir_all(&out);
            match res {
                Ok(r) => (r, cpu),
                Err(e) => {
                    eprintln!("error: {e}");
                    std::process::exit(1);
                }
            }
        };
        let (rs, cpu_s) = one(true);
        let (rl, cpu_l) = one(false);
        if format!("{rs:?}") != format!("{rl:?}") {
            eprintln!("error: the lanes' campaign differs from the scalar loop's");
            std::process::exit(1);
        }
        runs = rs.values().map(|p| p.ida.points.len()).sum();
        best_s = best_s.min(cpu_s);
        best_l = best_l.min(cpu_l);
        eprintln!("round {round}: reduced campaign scalar {cpu_s:.2} s, lanes {cpu_l:.2} s of CPU");
    }
    let _ = std::fs::remove_dir_all(&tmp);
    println!(
        "reduced FEMA campaign (2 records x 1, 2.5 Hz, 6 s, PGA 4-24 by 1: {runs} runs, one \
         worker), best of {n}: scalar {best_s:.2} s of CPU, lanes {best_l:.2} s, {:.2}x",
        best_s / best_l
    );
}
