//! The wheelset lateral force (track-shifting force, sum Y) of one FEMA run against the
//! integration step, for the cone band and the fitted LMA wheel: FEMA P695 far-field record 1
//! (first component) scaled to a PGA, on a 1 Hz, 5 % SDOF bridge with the rail-level deck, the
//! default car at 300 km/h. Per step size it prints the outcome, the largest lift, and per
//! wheelset the number of 2 ms samples at which sum Y jumps by more than 50 kN, and its raw
//! peak. A jump count that does not fall as the step shrinks is not an integration artefact.
//!
//! Run: `cargo run --release -p generator --example wheel_chatter [PGA [WHEEL]]` (from the
//! workspace root; PGA in m/s², default 3.4; WHEEL `lma-fitted` (default) or `lma-cone`).

#[path = "../benches/common/fema_case.rs"]
mod fema_case;

use generator::bridge::{self, DeckModel, Sdof};
use generator::contact::Wheel;
use generator::records::{self, ComponentChoice};
use generator::track::TrackParams;
use generator::vehicle::{contact_with_wheel, Prepared, SimConfig, Vehicle};

fn fail(msg: impl std::fmt::Display) -> ! {
    eprintln!("error: {msg}");
    std::process::exit(1);
}

fn main() {
    let Some(dir) = fema_case::fema_dir() else {
        eprintln!("notice: ../shared/records/fema-p695-far-field not found; nothing to run");
        return;
    };
    let args: Vec<String> = std::env::args().skip(1).collect();
    let usage = "usage: wheel_chatter [PGA [lma-fitted|lma-cone]]";
    let pga: f64 = match args.first().map(|s| s.parse::<f64>()) {
        None => 3.4,
        Some(Ok(p)) if p > 0.0 && p.is_finite() => p,
        Some(_) => fail(usage),
    };
    let wheel: Wheel = match args.get(1) {
        None => Wheel::LmaFitted,
        Some(w) => w.parse().unwrap_or_else(|_| fail(usage)),
    };
    let recs = records::read_folder(&dir, ComponentChoice::First).unwrap_or_else(|e| fail(e));
    let Some(r) = recs.first().map(|r| r.scaled_to_pga(pga)) else {
        fail(format!("{}: no records", dir.display()));
    };
    let deck = bridge::table1_deck_motion(
        DeckModel::RailLevel,
        &Sdof::from_frequency(1.0, 0.05),
        &r.acc,
        r.dt,
    )
    .unwrap_or_else(|| fail("no Table 1 pier for 1 Hz"));
    let vehicle = Vehicle::default_set();
    let contact = contact_with_wheel(wheel).unwrap_or_else(|e| fail(e));
    let prepared = Prepared::new(&vehicle, &TrackParams::default(), &contact, 300.0 / 3.6)
        .unwrap_or_else(|e| fail(e));
    println!("{}, PGA {pga} m/s², 1 Hz bridge, {}", r.name, wheel.name());
    for dt in [1e-4, 5e-5, 2.5e-5] {
        let cfg = SimConfig {
            dt,
            record_every: Some((0.002 / dt).round() as usize),
            ..SimConfig::default()
        };
        let res = prepared.run(Some(&deck), &cfg);
        let Some(h) = res.histories else {
            fail("no histories recorded");
        };
        let mut jumps = [0usize; 4];
        let mut peak = [0.0f64; 4];
        for pair in h.criteria_raw.windows(2) {
            for k in 0..4 {
                let (a, b) = (pair[0].track_shift[k], pair[1].track_shift[k]);
                if (b - a).abs() > 50e3 {
                    jumps[k] += 1;
                }
                peak[k] = peak[k].max(b.abs());
            }
        }
        println!(
            "dt {:.3} ms: {:?}, max lift {:.2} mm; jumps > 50 kN per wheelset {:?}, raw peak sum Y [kN] {:?}",
            dt * 1e3,
            res.outcome,
            res.max_lift * 1e3,
            jumps,
            peak.map(|p| (p / 1e3).round())
        );
    }
}
