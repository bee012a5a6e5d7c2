//! Static equilibrium: wheel loads, and an unexcited run stays at rest.
use generator::contact::{ContactConfig, NonlinearContact};
use generator::track::TrackParams;
use generator::vehicle::model::{dof, N_DOF};
use generator::vehicle::{Outcome, Prepared, SimConfig, Vehicle};

/// The full nonlinear contact of the default set (tables shared within the process).
fn contact() -> NonlinearContact {
    NonlinearContact::new(&ContactConfig::default()).expect("default contact builds")
}

#[test]
fn wheel_loads_add_up_to_the_weight_and_match_hand_value() {
    for (set, hand) in [("crh380a", 68.7e3), ("zhai-passenger", f64::NAN)] {
        let v = Vehicle::from_set(set).unwrap();
        let c = contact();
        let p = Prepared::new(&v, &TrackParams::default(), &c, 300.0 / 3.6).unwrap();
        let weight = v.total_mass() * 9.81;
        let sum: f64 = p.wheel_loads.iter().sum();
        assert!(
            (sum - weight).abs() < 1e-6 * weight,
            "{set}: {sum} vs {weight}"
        );
        // Hand value: the weight shared equally by eight wheels (68.7 kN for Set A).
        let hand = if hand.is_nan() { weight / 8.0 } else { hand };
        for (w, q) in p.wheel_loads.iter().enumerate() {
            assert!(
                (q - hand).abs() < 0.005 * hand,
                "{set} wheel {w}: {q} vs {hand}"
            );
        }
        assert!(p.residual < 1e-3, "residual {} N", p.residual);
    }
}

#[test]
fn unexcited_ten_second_run_stays_at_rest() {
    let v = Vehicle::default_set();
    let c = contact();
    let p = Prepared::new(&v, &TrackParams::default(), &c, 300.0 / 3.6).unwrap();
    let cfg = SimConfig {
        tail: 10.0,
        record_every: Some(1000),
        ..SimConfig::default()
    };
    let r = p.run(None, &cfg);
    assert_eq!(r.outcome, Outcome::Completed);
    assert!(r.max_lift.abs() < 1e-6, "lift {}", r.max_lift);
    // Re-run with a history of the full state: compare the final state with the start.
    let mut sys = generator::vehicle::system::CarSystem::at_rest(&p.model, &c, p.speed);
    let mut z = generator::integrate::Zhai::new(1e-4);
    z.init(&mut sys, 0.0, &p.x0, &[0.0; N_DOF], &p.s0);
    let mut worst: f64 = 0.0;
    for _ in 0..100_000 {
        z.step(&mut sys);
        for i in 0..N_DOF {
            worst = worst.max((z.x()[i] - p.x0[i]).abs());
        }
    }
    assert!(worst < 1e-6, "largest drift {worst} m");
    assert!(p.x0[dof::CAR_Z] < 0.0 && p.x0[dof::CAR_Z] > -2e-3);
}
