//! The rail-level deck of the decoupled method: the pier-top rotation of the SDOF's shape
//! function, the rails' motion under a translating and a rolling deck, and the girder deck
//! left as it was.

use generator::bridge::deck::DeckMotion;
use generator::bridge::deck::DeckPose;
use generator::bridge::fem::{FemBridge, FemConfig};
use generator::bridge::{
    deck_motion, deck_motion_of, pier_top_slope, relative_response, table1_deck_motion,
    BridgeProperties, DeckModel, Sdof,
};
use generator::track::{rail_base, TrackParams};
use generator::vehicle::model::{Model, N_DOF, N_WHEELS};
use generator::vehicle::system::CarSystem;
use generator::vehicle::{default_contact, Vehicle};
use generator::wheel_rail::Side;

/// Simpson's rule of `f` on [0, 1] with `n` (even) intervals.
fn simpson(f: impl Fn(f64) -> f64, n: usize) -> f64 {
    let h = 1.0 / n as f64;
    let mut s = f(0.0) + f(1.0);
    for i in 1..n {
        s += if i % 2 == 1 { 4.0 } else { 2.0 } * f(i as f64 * h);
    }
    s * h / 3.0
}

#[test]
fn static_cantilever_shape_gives_the_sdof_stiffness_and_the_pier_top_slope() {
    // psi(xi) = (3 xi^2 - xi^3) / 2, the deflection of a cantilever under a tip load, with
    // psi(1) = 1. Rayleigh: k = EI/h^3 int psi''^2 = 3 EI/h^3 (the SDOF's k_eq), mass
    // participation int psi^2 = 33/140, top slope psi'(1)/h = 3/(2h).
    let psi = |x: f64| 0.5 * (3.0 * x * x - x * x * x);
    let dpsi = |x: f64| 0.5 * (6.0 * x - 3.0 * x * x);
    let ddpsi = |x: f64| 3.0 - 3.0 * x;
    assert!((simpson(|x| ddpsi(x).powi(2), 200) - 3.0).abs() < 1e-12);
    assert!((simpson(|x| psi(x).powi(2), 1000) - 33.0 / 140.0).abs() < 1e-10);
    assert_eq!(psi(1.0), 1.0);
    let p = BridgeProperties::table1();
    for h in [10.0, 20.0, 35.0] {
        let e = p.equivalent(h);
        let rayleigh_k = p.pier_modulus * p.pier_inertia / (h * h * h) * 3.0;
        assert!((e.k_eq - rayleigh_k).abs() < 1e-6 * rayleigh_k);
        assert!((pier_top_slope(h) - dpsi(1.0) / h).abs() < 1e-15);
    }
}

#[test]
fn pier_top_rotation_matches_the_finite_element_cantilever_with_its_sign() {
    // Equal lateral loads on every pier top of the FE viaduct: the girder translates rigidly,
    // each pier is a cantilever under a tip load (Hermite elements are exact for it). The deck
    // roll under a wheel there is theta_b = -3u/(2h) in the sign of DeckPose (right-handed about
    // the direction of travel), the roll the rail-level deck imposes.
    for h in [12.0, 20.0] {
        let mut c = FemConfig::table1(h).with_spans(3);
        c.elements_per_span = 4;
        c.pier_elements = 3;
        let b = FemBridge::new(&c).unwrap();
        let mut f = vec![0.0; b.n_dofs()];
        for p in 0..=3 {
            f[b.pier_top_lateral(p)] = 1e6;
        }
        let u = b.static_solve(&f).unwrap();
        let zero = vec![0.0; b.n_dofs()];
        let ei = c.pier.e * c.pier.iz;
        for x in [32.0, 64.0] {
            let pose = b.deck_pose(x, &u, &zero).unwrap();
            // closed form of the tip-loaded cantilever: u = F h^3/(3EI), rotation F h^2/(2EI)
            let y = 1e6 * h * h * h / (3.0 * ei);
            assert!((pose.y - y).abs() < 1e-6 * y, "{} vs {y}", pose.y);
            let theta = -pier_top_slope(h) * pose.y;
            assert!(
                (pose.theta - theta).abs() < 1e-6 * theta.abs(),
                "h {h} x {x}: FE roll {} vs {theta}",
                pose.theta
            );
        }
    }
}

/// 6 s of a 2.5 Hz ground acceleration of 3 m/s² at 0.01 s.
fn ground() -> Vec<f64> {
    (0..=600)
        .map(|i| 3.0 * (2.0 * std::f64::consts::PI * 2.5 * i as f64 * 0.01).sin())
        .collect()
}

#[test]
fn rail_level_deck_rolls_by_the_pier_top_slope_and_lifts_the_rails_by_the_lever_arm() {
    let sdof = BridgeProperties::table1().equivalent(20.0).sdof;
    let ag = ground();
    let girder = deck_motion(&sdof, &ag, 0.01);
    let rail = deck_motion_of(DeckModel::RailLevel, &sdof, 20.0, &ag, 0.01);
    let (u, du) = relative_response(&sdof, &ag, 0.01);
    // Same girder translation; roll -3u/(2h) and its rate.
    assert_eq!(rail.lateral, girder.lateral);
    assert_eq!(rail.lateral_vel, girder.lateral_vel);
    assert_eq!(rail.lateral_acc, girder.lateral_acc);
    let track = TrackParams {
        h_r: 1.8,
        ..TrackParams::default()
    };
    let peak_u = u.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    assert!(peak_u > 1e-3, "{peak_u}");
    for i in (0..u.len()).step_by(7) {
        assert!((rail.roll[i] + 0.075 * u[i]).abs() < 1e-15);
        assert!((rail.roll_vel[i] + 0.075 * du[i]).abs() < 1e-14);
        // at rail level, relative to the ground: u (1 + 3 H_r / (2 h)) = 1.135 u
        let t = i as f64 * 0.01;
        let s = rail.at(t);
        let pose = DeckPose {
            y: s.y,
            vy: s.vy,
            theta: s.theta,
            vtheta: s.vtheta,
            ..DeckPose::default()
        };
        let yg = girder.lateral[i] - u[i];
        let l = rail_base(&track, &pose, Side::Left);
        let r = rail_base(&track, &pose, Side::Right);
        assert!((l[0] - yg - 1.135 * u[i]).abs() < 1e-12 + 1e-9 * peak_u);
        assert_eq!(l[0], r[0]);
        // the left rail (+y) rises when the pier bends to the right (u < 0)
        assert!((l[1] + 0.7175 * 0.075 * u[i]).abs() < 1e-15);
        assert!((r[1] - 0.7175 * 0.075 * u[i]).abs() < 1e-15);
    }
    // The campaign's form finds the Table 1 pier height of the frequency itself.
    let by_freq = table1_deck_motion(DeckModel::RailLevel, &sdof, &ag, 0.01).unwrap();
    for (a, b) in by_freq.roll.iter().zip(&rail.roll) {
        assert!((a - b).abs() <= 1e-9 * peak_u * 0.075);
    }
    assert!(table1_deck_motion(
        DeckModel::RailLevel,
        &Sdof::from_frequency(1e3, 0.05),
        &ag,
        0.01
    )
    .is_none());
}

/// Rail bases the car sees at `t` on `deck`.
fn car_bases(track: &TrackParams, deck: &DeckMotion, t: f64) -> [[f64; 4]; N_WHEELS] {
    let v = Vehicle::default_set();
    let model = Model::new(&v, track, 0.43, 0.7465);
    let contact = default_contact().unwrap();
    let mut sys = CarSystem::new(&model, &contact, Some(deck), 300.0 / 3.6);
    let x = [0.0; N_DOF];
    let s = vec![0.0; model.n_internal];
    let mut sdot = vec![0.0; model.n_internal];
    let mut q = [0.0; N_DOF];
    sys.forces(t, &x, &x, &s, &mut q, &mut sdot);
    sys.base
}

#[test]
fn the_car_sees_a_translating_and_a_rolling_deck_at_its_rails() {
    let track = TrackParams {
        h_r: 1.8,
        ..TrackParams::default()
    };
    let n = 11;
    // pure translation: both rails move with the deck, no vertical motion
    let trans = DeckMotion {
        dt: 0.1,
        lateral: vec![0.02; n],
        lateral_vel: vec![0.3; n],
        lateral_acc: vec![0.0; n],
        ..DeckMotion::default()
    };
    // pure roll of 2 mrad at 0.01 rad/s
    let roll = DeckMotion {
        dt: 0.1,
        lateral: vec![0.0; n],
        lateral_vel: vec![0.0; n],
        lateral_acc: vec![0.0; n],
        roll: vec![2e-3; n],
        roll_vel: vec![1e-2; n],
    };
    for (w, b) in car_bases(&track, &trans, 0.35).iter().enumerate() {
        assert_eq!(*b, [0.02, 0.0, 0.3, 0.0], "wheel {w}");
    }
    for (w, b) in car_bases(&track, &roll, 0.35).iter().enumerate() {
        let side = if w % 2 == 0 { 1.0 } else { -1.0 };
        let want = [
            -1.8 * 2e-3,
            side * 0.7175 * 2e-3,
            -1.8 * 1e-2,
            side * 0.7175 * 1e-2,
        ];
        for k in 0..4 {
            assert!(
                (b[k] - want[k]).abs() < 1e-15,
                "wheel {w}: {b:?} vs {want:?}"
            );
        }
    }
}

#[test]
fn girder_deck_is_the_paper_deck_sample_for_sample() {
    let sdof = BridgeProperties::table1().equivalent(20.0).sdof;
    let ag = ground();
    let old = deck_motion(&sdof, &ag, 0.01);
    let girder = deck_motion_of(DeckModel::Girder, &sdof, 20.0, &ag, 0.01);
    assert_eq!(girder, old);
    assert!(girder.roll.is_empty() && girder.roll_vel.is_empty());
    assert_eq!(
        table1_deck_motion(DeckModel::Girder, &sdof, &ag, 0.01).unwrap(),
        old
    );
    // without roll samples the interpolated roll is exactly zero
    let s = girder.at(1.234);
    assert_eq!((s.theta, s.vtheta), (0.0, 0.0));
    assert_eq!(DeckModel::default(), DeckModel::Girder);
}
