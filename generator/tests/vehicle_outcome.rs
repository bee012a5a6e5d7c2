//! Outcomes: a non-finite or runaway run ends `Diverged` (no panic); parameter files round trip.
use generator::bridge::deck::DeckMotion;
use generator::contact::{ContactConfig, NonlinearContact};
use generator::track::TrackParams;
use generator::vehicle::simulate::DivergenceCause;
use generator::vehicle::{sinusoidal_deck, Outcome, Prepared, SimConfig, Vehicle};

fn prepared(c: &NonlinearContact) -> Prepared<'_, NonlinearContact> {
    Prepared::new(
        &Vehicle::default_set(),
        &TrackParams::default(),
        c,
        300.0 / 3.6,
    )
    .unwrap()
}

#[test]
fn nan_in_the_deck_motion_is_a_recorded_divergence() {
    let c = NonlinearContact::new(&ContactConfig::default()).unwrap();
    let p = prepared(&c);
    let mut deck = sinusoidal_deck(1.0, 2.0, 1.0, 0.2, 1e-3);
    deck.lateral[500] = f64::NAN;
    deck.lateral_vel[500] = f64::NAN;
    let r = p.run(Some(&deck), &SimConfig::default());
    match r.outcome {
        Outcome::Diverged {
            time,
            cause: DivergenceCause::NonFinite,
        } => {
            assert!(time > 0.498 && time < 0.502, "time {time}");
        }
        o => panic!("expected a non-finite divergence, got {o:?}"),
    }
}

#[test]
fn a_runaway_deck_is_a_recorded_divergence() {
    let c = NonlinearContact::new(&ContactConfig::default()).unwrap();
    let p = prepared(&c);
    // The deck jumps 5 m sideways within 10 ms: the train is left behind.
    let n = 1001;
    let dt = 1e-3;
    let y: Vec<f64> = (0..n)
        .map(|i| {
            if i < 100 {
                0.0
            } else {
                (5.0 * (i - 100) as f64 / 10.0).min(5.0)
            }
        })
        .collect();
    let v: Vec<f64> = (0..n)
        .map(|i| if (100..110).contains(&i) { 500.0 } else { 0.0 })
        .collect();
    let deck = DeckMotion {
        dt,
        lateral: y,
        lateral_vel: v,
        lateral_acc: vec![0.0; n],
        ..DeckMotion::default()
    };
    let cfg = SimConfig {
        stop_at_lift: None,
        ..SimConfig::default()
    };
    let r = p.run(Some(&deck), &cfg);
    assert!(
        matches!(
            r.outcome,
            Outcome::Diverged {
                cause: DivergenceCause::Displacement { .. },
                ..
            }
        ),
        "{:?}",
        r.outcome
    );
}

#[test]
fn parameter_file_round_trip() {
    let v = Vehicle::from_set("zhai-passenger").unwrap();
    let dir = std::env::temp_dir().join(format!("vehicle-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("my-car.json");
    let mut changed = v.clone();
    changed.name = "my-car".into();
    changed.car.mass = 40_000.0;
    std::fs::write(&path, serde_json::to_string_pretty(&changed).unwrap()).unwrap();
    let back = Vehicle::from_file(&path).unwrap();
    assert_eq!(back, changed);
    assert!(Vehicle::from_file(&dir.join("missing.json")).is_err());
    std::fs::write(&path, "{\"name\": 3}").unwrap();
    assert!(Vehicle::from_file(&path).is_err());
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn prepared_runs_in_parallel_deterministically() {
    use rayon::prelude::*;
    let c = NonlinearContact::new(&ContactConfig::default()).unwrap();
    let p = prepared(&c);
    let accs = [1.0, 2.0, 3.0, 4.0];
    let cfg = SimConfig {
        tail: 0.5,
        ..SimConfig::default()
    };
    let serial: Vec<f64> = accs
        .iter()
        .map(|&a| {
            p.run(Some(&sinusoidal_deck(a, 2.0, 1.0, 0.5, 1e-3)), &cfg)
                .max_lift
        })
        .collect();
    let parallel: Vec<f64> = accs
        .par_iter()
        .map(|&a| {
            p.run(Some(&sinusoidal_deck(a, 2.0, 1.0, 0.5, 1e-3)), &cfg)
                .max_lift
        })
        .collect();
    assert_eq!(serial, parallel);
}

#[test]
fn histories_csv_has_a_header_and_one_row_per_record() {
    let c = NonlinearContact::new(&ContactConfig::default()).unwrap();
    let p = prepared(&c);
    let deck = sinusoidal_deck(1.0, 2.0, 0.2, 0.1, 1e-3);
    let cfg = SimConfig {
        tail: 0.0,
        record_every: Some(100),
        ..SimConfig::default()
    };
    let r = p.run(Some(&deck), &cfg);
    let h = r.histories.unwrap();
    assert_eq!(h.t.len(), 21);
    let mut out = Vec::new();
    h.write_csv(&mut out).unwrap();
    let text = String::from_utf8(out).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 22);
    let cols = lines[0].split(',').count();
    // then the criteria, raw and windowed: Y/Q and dQ/Q0 per wheel, sum Y per wheelset,
    // the overturning coefficient per bogie
    assert_eq!(cols, 1 + 8 + 4 + 5 + 4 + 2 * (8 + 8 + 4 + 2));
    assert!(lines[0].contains(",ws3_y_m,YQ_w0L_raw,"));
    assert!(lines[0].ends_with(",overturning_b0_win,overturning_b1_win"));
    assert!(lines.iter().all(|l| l.split(',').count() == cols));
    assert!(lines[0].starts_with("t_s,lift_w0L_m"));
}
