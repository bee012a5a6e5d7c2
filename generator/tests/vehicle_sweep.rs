//! The lateral frequency sweep (docs/METHOD.md section 3.5) against the closed-form car-body
//! sway-roll response, and the hunting critical-speed search.
use crate::common;

use generator::contact::{ContactConfig, NonlinearContact};
use generator::track::TrackParams;
use generator::vehicle::sweep::{
    hunting_critical_speed, roll_stiffness_includes_weight, sway_roll_modes,
    sway_roll_response_peak, sweep, SweepConfig, SweepResult,
};
use generator::vehicle::{Prepared, Vehicle};
use generator::wheel_rail::WheelRail;

fn contact() -> NonlinearContact {
    NonlinearContact::new(&ContactConfig::default()).expect("default contact builds")
}

/// Sweeps `a` (m/s²) over `f0 (1 ± band)` by 0.02 Hz.
fn sweep_around(p: &Prepared<'_, NonlinearContact>, a: f64, f0: f64, band: f64) -> SweepResult {
    let lo = (f0 * (1.0 - band) / 0.02).floor() as i64;
    let hi = (f0 * (1.0 + band) / 0.02).ceil() as i64;
    let cfg = SweepConfig {
        acc_amplitude: a,
        frequencies: (lo..=hi).map(|i| i as f64 * 0.02).collect(),
        ..SweepConfig::default()
    };
    let r = sweep(p, &cfg);
    let mut csv = Vec::new();
    r.write_csv(&mut csv).unwrap();
    eprintln!(
        "{a} m/s²:\n{}peak {} Hz",
        String::from_utf8(csv).unwrap(),
        r.peak_frequency
    );
    r
}

/// Whether the model's car-body roll stiffness includes the weight's `-m g (h_c - h_s)`; fails
/// if the linearised model's car-roll stiffness is neither closed form (with or without it), so
/// the sway-roll closed form below is taken with the model's own physics.
fn model_has_gravitational_roll_stiffness(v: &Vehicle, p: &Prepared<'_, NonlinearContact>) -> bool {
    let (answer, k) = roll_stiffness_includes_weight(v, p);
    eprintln!("car roll stiffness of the linearised model {k:.6e} N m/rad: weight term {answer:?}");
    answer.expect("the model's car roll stiffness is neither closed form")
}

/// Sweep at `a` (m/s²) around the closed-form damped response peak, stoppers open or closed:
/// the sweep's peak within 10 % of it (the sweep's 0.02 Hz step is 3-5 % of the frequency), an
/// interior maximum of the band, and the stopper and derailment flags as expected.
fn check_sweep_against_closed_form(a: f64, stopper_closed: bool) {
    let v = Vehicle::default_set();
    let c = contact();
    let r0 = c.nominal_radius();
    let p = Prepared::new(&v, &TrackParams::default(), &c, 300.0 / 3.6).unwrap();
    let gravity = model_has_gravitational_roll_stiffness(&v, &p);
    for closed in [false, true] {
        for grav in [false, true] {
            let m = sway_roll_modes(&v, r0, closed, grav);
            let (fp, amp) = sway_roll_response_peak(&v, r0, closed, grav);
            eprintln!(
                "closed form, stoppers closed {closed}, gravity {grav}: {:.3} Hz (roll centre {:.2} m), {:.3} Hz (roll centre {:.2} m); damped response peak {fp:.3} Hz, {amp:.4} m per m/s²",
                m.frequencies[0], m.roll_centres[0], m.frequencies[1], m.roll_centres[1]
            );
        }
    }
    let (f0, _) = sway_roll_response_peak(&v, r0, stopper_closed, gravity);
    let r = sweep_around(&p, a, f0, 0.25);
    assert!(r.points.iter().all(|p| !p.derailed));
    // the stoppers as expected within 10 % of the closed-form peak (further off, a smaller
    // response may leave a closed-stopper case inside the gap)
    assert!(r
        .points
        .iter()
        .filter(|p| (p.frequency / f0 - 1.0).abs() <= 0.10)
        .all(|p| p.stopper_engaged == stopper_closed));
    assert!(
        (r.peak_frequency / f0 - 1.0).abs() < 0.10,
        "peak {} Hz, closed form {f0} Hz",
        r.peak_frequency
    );
    let first = r.points.first().unwrap().frequency;
    let last = r.points.last().unwrap().frequency;
    assert!(r.peak_frequency > first && r.peak_frequency < last);
}

/// At 1 m/s² the quasi-static sway alone (`m a / 4 k_ys` = 69 mm) closes the 40 mm stopper gap
/// near the sway resonance but not over the whole cycle further up: a gap-stiffened oscillator,
/// whose response peak lies between the two linear limits, the closed-form damped peaks with the
/// stoppers open and closed. (An amplitude that keeps the stoppers closed over the whole band
/// derails this car: at 1.5 m/s² it rocks off at 0.52-0.54 Hz, at 3 m/s² from 0.34 to 0.64 Hz,
/// so the closed-stopper linearisation is checked on the model's matrices instead, in
/// `vehicle_statics`.)
#[test]
fn sweep_peak_with_the_stoppers_engaging_lies_between_the_open_and_closed_limits() {
    let v = Vehicle::default_set();
    let c = contact();
    let r0 = c.nominal_radius();
    let p = Prepared::new(&v, &TrackParams::default(), &c, 300.0 / 3.6).unwrap();
    let gravity = model_has_gravitational_roll_stiffness(&v, &p);
    let (f_open, _) = sway_roll_response_peak(&v, r0, false, gravity);
    let (f_closed, _) = sway_roll_response_peak(&v, r0, true, gravity);
    let r = sweep_around(&p, 1.0, 0.5 * (f_open + f_closed), 0.35);
    assert!(r.points.iter().all(|p| !p.derailed));
    let at_peak = r
        .points
        .iter()
        .find(|p| p.frequency == r.peak_frequency)
        .unwrap();
    assert!(at_peak.stopper_engaged, "the stoppers engage at the peak");
    assert!(
        r.peak_frequency > f_open && r.peak_frequency < f_closed,
        "peak {} Hz between {f_open} and {f_closed} Hz",
        r.peak_frequency
    );
}

/// At 0.2 m/s² the car body moves at most about 25 mm relative to the rails and the stoppers
/// stay open.
#[test]
fn sweep_peak_with_the_stoppers_open_is_the_sway_roll_mode() {
    check_sweep_against_closed_form(0.2, false);
}

/// `generator sweep`: a short run writes the CSV with the per-point flags and the SVG and prints
/// the rocking frequency; bad options exit with an error naming the option.
#[test]
fn sweep_command_writes_flags_and_rejects_bad_options() {
    let dir = std::env::temp_dir().join(format!("sweep-cli-{}", std::process::id()));
    let out = dir.to_str().unwrap();
    let (ok, stdout, stderr) = common::generator(&[
        "vehicle",
        "sweep",
        "--excitation-freq",
        "2.0:2.02:0.02",
        "--out",
        out,
    ]);
    assert!(ok, "{stderr}");
    assert!(
        stdout.contains("closed-form car-body sway-roll"),
        "{stdout}"
    );
    assert!(stdout.contains("rocking frequency"), "{stdout}");
    let csv = std::fs::read_to_string(dir.join("sweep.csv")).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(
        lines[0],
        "frequency_hz,amplitude_m,gain,stopper_engaged,max_lift_m,derailed"
    );
    assert_eq!(lines.len(), 3, "{csv}");
    assert!(lines[1].starts_with("2.0000,") && lines[2].starts_with("2.0200,"));
    assert!(dir.join("sweep.svg").is_file());
    std::fs::remove_dir_all(&dir).ok();
    for (bad, names) in [
        (
            vec!["vehicle", "sweep", "--excitation-freq", "a:b"],
            "frequencies `a:b`",
        ),
        (
            vec![
                "vehicle",
                "sweep",
                "--excitation-freq",
                "1:2:0.1",
                "--measure-cycles",
                "3",
            ],
            "--measure-cycles >= 5",
        ),
        (
            vec![
                "vehicle",
                "sweep",
                "--excitation-freq",
                "1:2:0.1",
                "--amplitude=-1",
            ],
            "--amplitude` = -1",
        ),
    ] {
        let (ok, _, stderr) = common::generator(&bad);
        assert!(!ok, "{bad:?} accepted");
        assert!(stderr.contains(names), "{bad:?}: {stderr}");
    }
}

#[test]
#[ignore = "report: hunting critical speed search, ~1 min"]
fn report_hunting_critical_speed() {
    let v = Vehicle::default_set();
    let c = contact();
    let speeds: Vec<f64> = (0..=14).map(|i| (300.0 + 50.0 * i as f64) / 3.6).collect();
    let r = hunting_critical_speed(&v, &c, &speeds, 0.003, 6.0).unwrap();
    for run in &r.runs {
        eprintln!(
            "{:6.0} km/h: final amplitude {:.3} mm, decays {}",
            run.speed * 3.6,
            run.final_amplitude * 1e3,
            run.decays
        );
    }
    eprintln!(
        "critical speed: {:?} km/h",
        r.critical_speed.map(|s| s * 3.6)
    );
    assert!(r.runs[0].decays);
}

#[test]
#[ignore = "report: the default sweep, 0.30-1.00 Hz by 0.02 Hz at 3 m/s²"]
fn report_full_sweep() {
    let v = Vehicle::default_set();
    let c = contact();
    let p = Prepared::new(&v, &TrackParams::default(), &c, 300.0 / 3.6).unwrap();
    let r = sweep(&p, &SweepConfig::default());
    let mut csv = Vec::new();
    r.write_csv(&mut csv).unwrap();
    eprintln!(
        "{}peak {} Hz",
        String::from_utf8(csv).unwrap(),
        r.peak_frequency
    );
    assert!(r.peak_frequency.is_finite());
}
