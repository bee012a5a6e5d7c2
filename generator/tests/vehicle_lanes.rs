//! Runs in lockstep lanes (`Prepared::run_lanes`) against the scalar time loop
//! (`Prepared::run`): every result, time histories included, identical bit for bit.
use generator::bridge::deck::DeckMotion;
use generator::bridge::{table1_deck_motion, DeckModel, Sdof};
use generator::contact::{ContactConfig, NonlinearContact};
use generator::track::irregularity::{IrregularitySettings, TrackIrregularity};
use generator::track::TrackParams;
use generator::vehicle::lanes::{LaneJob, LANES};
use generator::vehicle::{Outcome, Prepared, SimConfig, SimResult, Vehicle};
use std::sync::Arc;

/// The rail-level deck of the campaign's Table 1 bridge at `f` Hz (5 % damping) under a
/// ground acceleration burst `pga sin(2 pi fg t)` with a 1 s ramp, `secs` long at 100 Hz.
fn deck(f: f64, fg: f64, pga: f64, secs: f64) -> DeckMotion {
    let dt = 0.01;
    let n = (secs / dt) as usize + 1;
    let acc: Vec<f64> = (0..n)
        .map(|i| {
            let t = i as f64 * dt;
            pga * t.min(1.0) * (2.0 * std::f64::consts::PI * fg * t).sin()
        })
        .collect();
    table1_deck_motion(
        DeckModel::RailLevel,
        &Sdof::from_frequency(f, 0.05),
        &acc,
        dt,
    )
    .expect("a Table 1 pier height for the frequency")
}

/// Every value of a result, `-0.0` and NaN payload-free forms included (`{:?}` of `f64` is
/// its shortest round trip, so two results print alike only when their bits agree).
fn bits(r: &SimResult) -> String {
    format!("{r:?}")
}

#[test]
fn lanes_are_the_scalar_runs() {
    let v = Vehicle::default_set();
    let c = NonlinearContact::new(&ContactConfig::default()).expect("default contact");
    let p = Prepared::new(&v, &TrackParams::default(), &c, 300.0 / 3.6).expect("prepared");
    let base = SimConfig {
        tail: 1.0,
        evaluate_criteria: false,
        ..SimConfig::default()
    };
    let irr = Arc::new(TrackIrregularity::synthesise(
        &IrregularitySettings::default(),
        400.0,
        0.25,
    ));
    // more runs than lanes, of different lengths, so that lanes are refilled while others run;
    // safe and derailing runs, one diverging start, histories, criteria and irregularity
    let jobs = vec![
        LaneJob {
            deck: Some(deck(0.75, 0.7, 6.0, 5.0)),
            cfg: base.clone(),
        },
        LaneJob {
            deck: Some(deck(2.0, 2.0, 1.5, 4.0)),
            cfg: SimConfig {
                record_every: Some(7),
                evaluate_criteria: true,
                ..base.clone()
            },
        },
        LaneJob {
            deck: Some(deck(1.5, 1.4, 12.0, 5.0)),
            cfg: SimConfig {
                stop_at_lift: None,
                record_every: Some(50),
                ..base.clone()
            },
        },
        LaneJob {
            deck: None,
            cfg: SimConfig {
                tail: 0.5,
                initial_displacement: vec![(0, 0.01), (2, 0.004)],
                record_every: Some(3),
                ..base.clone()
            },
        },
        LaneJob {
            deck: Some(deck(3.0, 2.5, 3.0, 2.0)),
            cfg: SimConfig {
                irregularity: Some(irr.clone()),
                record_every: Some(11),
                ..base.clone()
            },
        },
        LaneJob {
            deck: Some(deck(1.0, 0.9, 5.0, 3.0)),
            cfg: base.clone(),
        },
        LaneJob {
            deck: None,
            cfg: SimConfig {
                tail: 0.3,
                // the car body a metre aside: the run diverges at once
                initial_displacement: vec![(0, 1.5)],
                ..base.clone()
            },
        },
    ];
    assert!(jobs.len() > LANES);
    let scalar: Vec<SimResult> = jobs
        .iter()
        .map(|j| p.run(j.deck.as_ref(), &j.cfg))
        .collect();
    let lanes = p.run_many(jobs);
    assert_eq!(lanes.len(), scalar.len());
    for (i, (a, b)) in scalar.iter().zip(&lanes).enumerate() {
        assert_eq!(bits(a), bits(b), "run {i}");
    }
    // the runs cover the ways a run ends
    let derailed = scalar
        .iter()
        .filter(|r| matches!(r.outcome, Outcome::CriterionReached { .. }))
        .count();
    let completed = scalar
        .iter()
        .filter(|r| r.outcome == Outcome::Completed)
        .count();
    let diverged = scalar
        .iter()
        .filter(|r| matches!(r.outcome, Outcome::Diverged { .. }))
        .count();
    eprintln!("{derailed} derailed, {completed} completed, {diverged} diverged");
    assert!(derailed >= 1 && completed >= 2 && diverged >= 1);
    assert!(scalar.iter().filter(|r| r.histories.is_some()).count() >= 3);
}
