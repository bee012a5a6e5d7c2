//! The vehicle's real-time factor on the benchmark case alone: FEMA P695 far-field record 1
//! (first component) scaled to PGA 2 m/s² on the campaign's 2 Hz, 5 % SDOF bridge, full model
//! with the nonlinear contact, dt = 0.1 ms, the campaign's run settings. The same case as the
//! `vehicle_fema1_pga2_2hz` bench, in a binary that holds only this instance of the time loop
//! (the bench binary also holds the simplified contacts, which changes how the compiler inlines
//! it; see the notes in `benches/vehicle.rs`). Prints the best of `N` runs (default 3).
//!
//! Run: `cargo run --release -p generator --example rtf [N]` (from the workspace root; needs
//! `../shared/records/fema-p695-far-field`, else it says so and exits).
#[path = "../benches/common/fema_case.rs"]
mod fema_case;

use generator::contact::{ContactConfig, NonlinearContact};
use generator::track::TrackParams;
use generator::vehicle::{Prepared, SimConfig, Vehicle};
use std::time::Instant;

fn main() {
    let Some((dir, n)) = fema_case::timing_args("rtf") else {
        return;
    };
    let (name, deck) = match fema_case::fema1_deck(&dir) {
        Ok(case) => case,
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(1);
        }
    };
    let vehicle = Vehicle::default_set();
    let contact = NonlinearContact::new(&ContactConfig::default()).expect("contact");
    let prepared =
        Prepared::new(&vehicle, &TrackParams::default(), &contact, 300.0 / 3.6).expect("prepared");
    let cfg = SimConfig::default();
    let mut best = f64::INFINITY;
    let mut res = None;
    for _ in 0..n {
        let t0 = Instant::now();
        let out = prepared.run(Some(&deck), &cfg);
        best = best.min(t0.elapsed().as_secs_f64());
        res = Some(out);
    }
    let Some(res) = res else { return };
    println!(
        "{}: {:.2} s simulated, max lift {:.3} mm; best of {n}: {:.3} s, real-time factor {:.1}",
        name,
        res.time,
        res.max_lift * 1e3,
        best,
        res.time / best
    );
}
