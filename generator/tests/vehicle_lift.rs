//! Wheel lift under sinusoidal lateral deck motion of growing amplitude, and the stopper.
use generator::contact::{ContactConfig, NonlinearContact};
use generator::track::TrackParams;
use generator::vehicle::{sinusoidal_deck, Mechanism, Outcome, Prepared, SimConfig, Vehicle};

/// The full nonlinear contact of the default set (tables shared within the process).
fn contact() -> NonlinearContact {
    NonlinearContact::new(&ContactConfig::default()).expect("default contact builds")
}

/// Max lift for a deck motion of acceleration amplitude `acc` at `f` Hz: 5 s (1 s ramp) + 1 s.
fn run(p: &Prepared<'_, NonlinearContact>, f: f64, acc: f64) -> generator::vehicle::SimResult {
    let deck = sinusoidal_deck(acc, f, 5.0, 1.0, 1e-3);
    p.run(
        Some(&deck),
        &SimConfig {
            tail: 1.0,
            ..SimConfig::default()
        },
    )
}

#[test]
fn max_wheel_lift_grows_with_amplitude_and_reaches_28_mm() {
    let v = Vehicle::default_set();
    let c = contact();
    let p = Prepared::new(&v, &TrackParams::default(), &c, 300.0 / 3.6).unwrap();
    // Deck acceleration amplitudes (m/s²) per frequency; the last one of each list derails.
    // At 0.7 Hz, near the car body's rocking mode, the car rocks off at 4 m/s² (with the
    // gravitational stiffness and the anti-roll bar; 8 m/s² without either), at 2 Hz at
    // 8 m/s² (12 m/s² without); at 4 Hz the anti-roll bar holds the rocking to 15 mm at
    // 80 m/s², which derailed the car without it, and 150 m/s² derails it.
    let cases: [(f64, &[f64]); 3] = [
        (0.7, &[1.0, 2.0, 4.0]),
        (2.0, &[2.0, 4.0, 8.0]),
        (4.0, &[8.0, 20.0, 50.0, 80.0, 150.0]),
    ];
    for (f, accs) in cases {
        let mut last = 0.0;
        for (i, &acc) in accs.iter().enumerate() {
            let r = run(&p, f, acc);
            eprintln!(
                "f = {f} Hz, deck acc {acc} m/s²: max lift {:.2} mm at wheel {:?} t = {:.3} s, {:?}, {:?}",
                r.max_lift * 1e3,
                r.max_lift_wheel,
                r.max_lift_time,
                r.mechanism,
                r.outcome
            );
            assert!(r.max_lift > last, "f = {f}: lift must grow with amplitude");
            last = r.max_lift;
            let derailed = matches!(r.outcome, Outcome::CriterionReached { .. });
            assert_eq!(derailed, i + 1 == accs.len(), "f = {f} Hz, acc {acc}");
            if derailed {
                assert!(r.max_lift >= 0.028);
                assert_ne!(r.mechanism, Mechanism::None);
            }
        }
    }
}

#[test]
fn stopper_engages_at_its_gap_and_limits_the_car_body() {
    let v = Vehicle::default_set();
    let mut free = v.clone();
    free.stopper.k = 0.0;
    let c = contact();
    let track = TrackParams::default();
    let with = Prepared::new(&v, &track, &c, 300.0 / 3.6).unwrap();
    let without = Prepared::new(&free, &track, &c, 300.0 / 3.6).unwrap();
    let cfg = SimConfig {
        tail: 1.0,
        record_every: Some(10),
        ..SimConfig::default()
    };
    // Small motion: the stopper stays inside its gap and changes nothing.
    let deck = sinusoidal_deck(1.0, 0.7, 5.0, 1.0, 1e-3);
    let a = with.run(Some(&deck), &cfg);
    let b = without.run(Some(&deck), &cfg);
    assert_eq!(a.max_stopper_force, 0.0);
    assert_eq!(a.max_car_y_rel, b.max_car_y_rel);
    // Larger motion: it engages exactly beyond 0.04 m and holds the car body back.
    let deck = sinusoidal_deck(3.0, 0.7, 5.0, 1.0, 1e-3);
    let a = with.run(Some(&deck), &cfg);
    let b = without.run(Some(&deck), &cfg);
    let h = a.histories.as_ref().unwrap();
    let mut engaged = 0;
    for i in 0..h.t.len() {
        for j in 0..2 {
            let (f, d) = (h.stopper[i][j], h.stopper_deflection[i][j]);
            if d.abs() <= 0.04 {
                assert_eq!(f, 0.0, "force inside the gap at t = {}", h.t[i]);
            } else {
                engaged += 1;
                let expect = 5e6 * (d.abs() - 0.04) * d.signum();
                assert!((f - expect).abs() < 1e-6 * expect.abs());
            }
        }
    }
    assert!(
        engaged > 0 && a.max_stopper_force > 1e4,
        "stopper force {}",
        a.max_stopper_force
    );
    eprintln!(
        "car body rel. lateral: {:.1} mm with stopper, {:.1} mm without; max stopper force {:.1} kN",
        a.max_car_y_rel * 1e3,
        b.max_car_y_rel * 1e3,
        a.max_stopper_force * 1e-3
    );
    assert!(a.max_car_y_rel < 0.95 * b.max_car_y_rel);
}
