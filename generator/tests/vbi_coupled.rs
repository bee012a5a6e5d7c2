//! The coupled train-bridge model on a reduced viaduct: rest, load transfer, staggering, and
//! the comparison with the SDOF method on a short real record.

use crate::common;

use generator::bridge::fem::{FemBridge, FemConfig};
use generator::bridge::BridgeProperties;
use generator::track::TrackParams;
use generator::vbi::check::{compare, excitation_stats};
use generator::vbi::{run, FemDeck, Train, VbiConfig, VbiOutcome};
use generator::vehicle::model::N_DOF;
use generator::vehicle::{default_contact, Prepared, Vehicle};

fn small_bridge(spans: usize) -> FemBridge {
    let mut c = FemConfig::table1(20.0).with_spans(spans);
    c.elements_per_span = 4;
    c.pier_elements = 2;
    FemBridge::new(&c).unwrap()
}

fn track() -> TrackParams {
    TrackParams {
        h_r: 1.8,
        ..TrackParams::default()
    }
}

#[test]
fn unexcited_train_crosses_without_lift() {
    let b = small_bridge(6);
    let c = default_contact().unwrap();
    let p = Prepared::new(&Vehicle::default_set(), &track(), &c, 300.0 / 3.6).unwrap();
    let cfg = VbiConfig {
        cars: 2,
        duration: 1.0,
        ..VbiConfig::default()
    };
    let r = run(&b, &p, &[], 0.01, &cfg).unwrap();
    assert_eq!(r.outcome, VbiOutcome::Completed);
    assert_eq!(r.steps, 10_000);
    // Moving-load vibration of the spans only: the wheels stay on the rails (µm, not mm).
    assert!(r.max_lift < 2e-5, "lift {}", r.max_lift);
    assert!(r.max_lift > 0.0);
    // A run that would leave the bridge is refused.
    let long = VbiConfig {
        duration: 5.0,
        ..cfg
    };
    assert!(run(&b, &p, &[], 0.01, &long).is_err());
}

#[test]
fn static_rail_loads_carry_the_train_weight_to_the_bridge() {
    let b = small_bridge(4);
    let c = default_contact().unwrap();
    let p = Prepared::new(&Vehicle::default_set(), &track(), &c, 300.0 / 3.6).unwrap();
    let ag: [f64; 0] = [];
    let deck = FemDeck::new(&b, &ag, 0.01);
    let cars = 3;
    let mut t = Train::new(&p.model, &c, cars, 25.0, 80.0, p.speed, deck);
    let x: Vec<f64> = (0..cars).flat_map(|_| p.x0).collect();
    assert_eq!(x.len(), cars * N_DOF);
    let f = t.static_load(&x, 0.0);
    // Hermite weights sum to one: the vertical nodal loads add up to the train's weight
    // (plus the rails' share of nothing: the rail oscillators carry no gravity).
    let fz: f64 = (0..b.n_dofs())
        .filter(|&i| b.direction(i) == 2)
        .map(|i| f[i])
        .sum();
    let w = cars as f64 * p.model.weight;
    assert!((fz + w).abs() < 1e-6 * w, "{fz} vs {w}");
    let fy: f64 = (0..b.n_dofs())
        .filter(|&i| b.direction(i) == 1)
        .map(|i| f[i])
        .sum();
    assert!(fy.abs() < 1e-6 * w);
}

#[test]
fn train_weight_deflects_the_deck_only_with_feedback() {
    let b = small_bridge(6);
    let c = default_contact().unwrap();
    let p = Prepared::new(&Vehicle::default_set(), &track(), &c, 300.0 / 3.6).unwrap();
    let peak_z = |feedback: bool| {
        let cfg = VbiConfig {
            cars: 2,
            duration: 0.5,
            record_every: Some(10),
            feedback,
            ..VbiConfig::default()
        };
        let r = run(&b, &p, &[], 0.01, &cfg).unwrap();
        let h = r.histories.unwrap();
        h.poses[0].iter().fold(0.0f64, |m, q| m.max(q.z.abs()))
    };
    // A car's weight W as a point load at midspan would give W L³/(48 EI), about 1 mm for
    // 0.5 MN; spread over two bogies 17.5 m apart it is less: sub-millimetre, not zero.
    let with = peak_z(true);
    let without = peak_z(false);
    assert!(with > 2e-4 && with < 3e-3, "{with}");
    assert_eq!(without, 0.0);
}

/// 2 s of a 2 Hz, 2 m/s² harmonic ground acceleration.
fn harmonic() -> Vec<f64> {
    (0..=200)
        .map(|i| 2.0 * (2.0 * std::f64::consts::PI * 2.0 * i as f64 * 0.01).sin())
        .collect()
}

#[test]
fn bridge_substeps_do_not_change_the_answer() {
    let b = small_bridge(8);
    let c = default_contact().unwrap();
    let p = Prepared::new(&Vehicle::default_set(), &track(), &c, 300.0 / 3.6).unwrap();
    let sdof = BridgeProperties::table1().equivalent(20.0).sdof;
    let ag = harmonic();
    let go = |sub: usize| {
        let cfg = VbiConfig {
            cars: 1,
            duration: 2.0,
            bridge_substeps: sub,
            record_every: Some(10),
            start_x: Some(40.0),
            ..VbiConfig::default()
        };
        let cmp = compare(&b, &p, &sdof, &ag, 0.01, 2.0, &cfg).unwrap();
        let st = excitation_stats(
            cmp.vbi.histories.as_ref().unwrap(),
            &cmp.sdof_deck,
            &cmp.rail_deck,
            &track(),
        );
        (st[0].peak_rel_vbi, cmp.vbi.max_lift)
    };
    let (y1, l1) = go(1);
    let (y10, l10) = go(10);
    assert!((y1 - y10).abs() < 5e-3 * y1, "{y1} vs {y10}");
    assert!((l1 - l10).abs() < 0.05 * l1, "{l1} vs {l10}");
    assert!(y1 > 1e-3);
}

#[test]
fn northridge_excitation_close_to_sdof_on_a_reduced_bridge() {
    let Some(shared) = workspace_shared() else {
        return;
    };
    let path = shared.join("records/fema-p695-far-field/RSN953_NORTHR_MUL009.AT2");
    let rec = generator::records::read_record(&path).unwrap();
    let b = small_bridge(10);
    let c = default_contact().unwrap();
    let p = Prepared::new(&Vehicle::default_set(), &track(), &c, 300.0 / 3.6).unwrap();
    let sdof = BridgeProperties::table1().equivalent(20.0).sdof;
    // 3 s of the strong motion (from 7 s), two cars, PGA 3 m/s², on the bridge throughout.
    let acc = rec.acc[700..].to_vec();
    let cfg = VbiConfig {
        cars: 2,
        duration: 3.0,
        record_every: Some(10),
        start_x: Some(35.0),
        ..VbiConfig::default()
    };
    let cmp = compare(&b, &p, &sdof, &acc, rec.dt, 3.0, &cfg).unwrap();
    for s in &st_print(&cmp) {
        eprintln!("{s:?}");
    }
    let st = excitation_stats(
        cmp.vbi.histories.as_ref().unwrap(),
        &cmp.sdof_deck,
        &cmp.rail_deck,
        &track(),
    );
    for s in &st {
        // Girder-axis lateral motion relative to the ground within 15 % of the SDOF's peak; the
        // rail top adds the roll lever arm H_r θ_b (pier-top rotation), up to ~25 % more.
        let r_axis = s.peak_rel_axis / s.peak_rel_sdof;
        let r_rail = s.peak_rel_vbi / s.peak_rel_sdof;
        assert!((0.85..1.15).contains(&r_axis), "{s:?}");
        assert!(r_rail > r_axis && r_rail < 1.35, "{s:?}");
        // The rail-level SDOF deck carries that lever arm: its peak at rail level is within
        // 15 % of the coupled one, and its roll of the same order as the FE pier top's.
        let r_level = s.peak_rel_vbi / s.peak_rel_rail;
        assert!((0.85..1.15).contains(&r_level), "{s:?}");
        assert!(s.peak_rel_rail > s.peak_rel_sdof, "{s:?}");
        assert!(
            (0.5..2.0).contains(&(s.peak_roll_rail / s.peak_roll)),
            "{s:?}"
        );
        assert!(s.peak_vertical < 2e-3 && s.peak_roll < 3e-3, "{s:?}");
    }
    // Neither method derails here, and their lifts are of the same order.
    assert_eq!(cmp.vbi.outcome, VbiOutcome::Completed);
    let ratio = cmp.vbi.max_lift / cmp.sdof.max_lift;
    assert!(
        (0.5..2.0).contains(&ratio),
        "{} vs {}",
        cmp.vbi.max_lift,
        cmp.sdof.max_lift
    );
}

fn st_print(
    cmp: &generator::vbi::check::Comparison,
) -> Vec<generator::vbi::check::ExcitationStats> {
    excitation_stats(
        cmp.vbi.histories.as_ref().unwrap(),
        &cmp.sdof_deck,
        &cmp.rail_deck,
        &track(),
    )
}

/// `../shared` from the workspace root (skip politely outside CI).
fn workspace_shared() -> Option<std::path::PathBuf> {
    common::shared_dir("the real records")
}

#[test]
fn lift_table_marks_derailment_by_the_28_mm_criterion() {
    use generator::vbi::check::{write_lift_csv, Comparison};
    use generator::vbi::VbiResult;
    use generator::vehicle::{Mechanism, Outcome, SimResult, WheelId};
    use generator::wheel_rail::Side;
    let wheel = WheelId {
        wheelset: 0,
        side: Side::Left,
    };
    let sim = |lift: f64| SimResult {
        outcome: Outcome::Completed,
        max_lift: lift,
        max_lift_wheel: wheel,
        max_lift_time: 1.0,
        mechanism: Mechanism::RockingLift,
        max_stopper_force: 0.0,
        max_car_y_rel: 0.0,
        steps: 1,
        time: 1.0,
        histories: None,
        criteria: generator::vehicle::criteria::Evaluator::new(&[50e3; 8], 80.0, 1e-4, 0.028)
            .records,
    };
    let row = |sdof_lift: f64, vbi_lift: f64| Comparison {
        pga: 5.0,
        rail: sim(0.03),
        rail_deck: Default::default(),
        sdof: SimResult {
            outcome: Outcome::Completed,
            max_lift: sdof_lift,
            max_lift_wheel: wheel,
            max_lift_time: 1.0,
            mechanism: Mechanism::RockingLift,
            max_stopper_force: 0.0,
            max_car_y_rel: 0.0,
            steps: 1,
            time: 1.0,
            histories: None,
            criteria: generator::vehicle::criteria::Evaluator::new(&[50e3; 8], 80.0, 1e-4, 0.028)
                .records,
        },
        sdof_deck: Default::default(),
        vbi: VbiResult {
            outcome: VbiOutcome::Completed,
            max_lift: vbi_lift,
            max_lift_car: 1,
            max_lift_wheel: wheel,
            max_lift_time: 1.0,
            car_max_lift: vec![0.001, vbi_lift],
            rayleigh: (0.0, 0.0),
            steps: 1,
            histories: None,
        },
    };
    let mut out = Vec::new();
    write_lift_csv(&mut out, &[row(0.0281, 0.0279)]).unwrap();
    let text = String::from_utf8(out).unwrap();
    let line = text.lines().nth(1).unwrap();
    assert_eq!(
        line,
        "5.000,28.1000,completed,true,27.9000,2,completed,false,1.0000,27.9000,30.0000,completed,true"
    );
}
