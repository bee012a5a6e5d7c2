//! Basic behaviour of the wheel-rail contact model: static Hertz penetration, separation,
//! large lift and flange climb without NaN, left/right mirror symmetry.
use generator::contact::{ContactConfig, NonlinearContact};
use generator::wheel_rail::{RailState, Side, WheelRail, WheelsetState};

fn model() -> NonlinearContact {
    NonlinearContact::new(&ContactConfig::default()).expect("default contact model")
}

/// Vertical wheelset displacement at which the centred left wheel carries `load` (N) at rest.
fn z_for_load(m: &NonlinearContact, load: f64) -> f64 {
    let (mut lo, mut hi) = (-2e-3, 0.0);
    for _ in 0..80 {
        let z = 0.5 * (lo + hi);
        let ws = WheelsetState {
            z,
            ..Default::default()
        };
        let fz = m
            .evaluate(Side::Left, &ws, &RailState::default(), 0.0)
            .force[2];
        if fz > load {
            lo = z;
        } else {
            hi = z;
        }
    }
    0.5 * (lo + hi)
}

#[test]
fn static_centred_wheelset_gives_the_hertz_penetration() {
    let load = 68.7e3;
    for m in [model(), model().without_tables()] {
        let z = z_for_load(&m, load);
        let ws = WheelsetState {
            z,
            ..Default::default()
        };
        let r = m.evaluate(Side::Left, &ws, &RailState::default(), 0.0);
        assert_eq!(r.n_patches, 1);
        let p = r.patches[0];
        // at rest every creepage and creep force vanishes: the force is the normal force alone
        assert_eq!(p.creepage, [0.0, 0.0, 0.0]);
        assert_eq!(p.creep_force, [0.0, 0.0]);
        assert!((r.force[2] - p.normal * p.angle().cos()).abs() < 1e-6 * load);
        assert!((r.force[1] + p.normal * p.angle().sin()).abs() < 1e-6 * load);
        // P = (delta_N/G)^1.5 with G = 3.86e-8 R^-0.115 (worn tread law)
        let g = 3.86e-8 * p.rolling_radius.powf(-0.115);
        let delta_expected = g * p.normal.powf(2.0 / 3.0);
        assert!(
            (p.penetration / delta_expected - 1.0).abs() < 1e-9,
            "{} vs {}",
            p.penetration,
            delta_expected
        );
        // about 70 um at 68.7 kN on the tread
        assert!(
            p.penetration > 60e-6 && p.penetration < 80e-6,
            "{}",
            p.penetration
        );
        // geometric conversion: delta_N = vertical overlap * cos(contact angle in the rail frame)
        let cant = (1.0f64 / 40.0).atan();
        let overlap = -r.min_gap;
        assert!((p.penetration - overlap * (p.angle() - cant).cos()).abs() < 1e-12);
        // rail force equal and opposite
        assert_eq!(r.rail_force, [-r.force[1], -r.force[2]]);
        // the contact lies on the tread near the nominal circle
        assert!(p.angle().to_degrees() > 1.0 && p.angle().to_degrees() < 4.0);
        assert!(!r.flange_contact);
    }
}

#[test]
fn separated_and_far_displaced_wheels_have_zero_force_and_no_nan() {
    let m = model();
    let rail = RailState::default();
    for &(y, z, phi) in &[
        (0.0, 0.001, 0.0),
        (0.0, 0.05, 0.0),
        (0.03, 0.03, 0.02),
        (-0.08, 0.0, 0.0),
        (0.09, 0.0, 0.0),
        (0.2, -0.01, 0.0),
        (0.0, 0.5, 0.3),
    ] {
        let ws = WheelsetState {
            y,
            z,
            phi,
            vy: 0.3,
            vz: -0.1,
            ..Default::default()
        };
        for side in [Side::Left, Side::Right] {
            let r = m.evaluate(side, &ws, &rail, 83.3);
            assert!(r.force.iter().chain(r.moment.iter()).all(|v| v.is_finite()));
            assert!(r.min_gap.is_finite(), "{y} {z} {phi}: {}", r.min_gap);
            if z > 0.0 && y.abs() < 0.05 {
                assert_eq!(r.n_patches, 0, "{y} {z} {phi} {side:?}");
                assert_eq!(r.force, [0.0; 3]);
                assert!(r.min_gap > 0.0);
            }
        }
    }
}

#[test]
fn flange_climb_up_to_and_beyond_28mm_stays_finite_and_unloads() {
    // Left wheel pressed against its rail and lifted: follow the flange up the gauge corner.
    let m = model();
    let rail = RailState::default();
    let mut last_loaded_lift = 0.0;
    for k in 0..=40 {
        let lift = k as f64 * 1e-3;
        // lateral shift that keeps the flange touching: the smallest y with overlap
        let mut ycontact = None;
        for j in 0..800 {
            let y = j as f64 * 1e-4;
            let ws = WheelsetState {
                y,
                z: lift,
                ..Default::default()
            };
            let g = m.contact_geometry(Side::Left, &ws, &rail);
            if g[0].gap.min(g[1].gap) < -2e-5 {
                ycontact = Some(y);
                break;
            }
        }
        let Some(y) = ycontact else { continue };
        let ws = WheelsetState {
            y,
            z: lift,
            vy: 0.1,
            ..Default::default()
        };
        let r = m.evaluate(Side::Left, &ws, &rail, 83.3);
        assert!(r.force.iter().chain(r.moment.iter()).all(|v| v.is_finite()));
        if r.n_patches > 0 {
            last_loaded_lift = lift;
            if lift > 0.002 && lift < 0.010 {
                assert!(r.flange_contact, "lift {lift}: {:?}", r.patches[0]);
                let a = r.patches[..r.n_patches]
                    .iter()
                    .map(|p| p.angle())
                    .fold(0.0, f64::max);
                assert!(
                    a.to_degrees() > 60.0,
                    "lift {lift}: angle {}",
                    a.to_degrees()
                );
                // the flange pushes the wheel back towards the track centre
                assert!(r.force[1] < 0.0);
            }
        }
    }
    // the flange (28 mm) lets the wheel touch up to about its height, not far beyond
    assert!(
        last_loaded_lift > 0.025 && last_loaded_lift < 0.032,
        "{last_loaded_lift}"
    );
    // fully separated beyond the flange tip: no force, positive gap
    let ws = WheelsetState {
        y: 0.06,
        z: 0.035,
        ..Default::default()
    };
    let r = m.evaluate(Side::Left, &ws, &rail, 83.3);
    assert_eq!(r.n_patches, 0);
    assert!(r.min_gap > 0.0);
}

#[test]
fn left_and_right_wheels_are_mirror_images() {
    let m = model();
    let states = [
        (0.004, -3e-4, 0.001, 0.003, 0.2, 0.05, 0.1, -0.2),
        (0.0085, -1e-4, 0.002, -0.004, -0.1, 0.0, 0.0, 0.1),
        (-0.006, -3.2e-4, -0.001, 0.01, 0.0, 0.1, -0.2, 0.3),
    ];
    for &(y, z, phi, psi, vy, vz, vphi, vpsi) in &states {
        let ws = WheelsetState {
            y,
            z,
            phi,
            psi,
            vy,
            vz,
            vphi,
            vpsi,
        };
        let rail = RailState {
            y: 1e-4,
            z: -2e-5,
            vy: 0.01,
            vz: -0.02,
        };
        let mirrored = WheelsetState {
            y: -y,
            phi: -phi,
            psi: -psi,
            vy: -vy,
            vphi: -vphi,
            vpsi: -vpsi,
            ..ws
        };
        let mrail = RailState {
            y: -rail.y,
            vy: -rail.vy,
            ..rail
        };
        for (a, b) in [(Side::Left, Side::Right), (Side::Right, Side::Left)] {
            let ra = m.evaluate(a, &ws, &rail, 83.3);
            let rb = m.evaluate(b, &mirrored, &mrail, 83.3);
            assert!(ra.n_patches > 0 || rb.n_patches > 0 || ra.min_gap > 0.0);
            let tol = 1e-9 * (1.0 + ra.force[2].abs());
            assert!((ra.force[0] - rb.force[0]).abs() < tol);
            assert!((ra.force[1] + rb.force[1]).abs() < tol);
            assert!((ra.force[2] - rb.force[2]).abs() < tol);
            assert!((ra.moment[0] + rb.moment[0]).abs() < tol);
            assert!((ra.moment[1] - rb.moment[1]).abs() < tol);
            assert!((ra.moment[2] + rb.moment[2]).abs() < tol);
            assert!((ra.min_gap - rb.min_gap).abs() < 1e-15);
        }
    }
}

#[test]
fn random_states_give_finite_bounded_results() {
    let m = model();
    let mut seed = 11u64;
    let mut r = || {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((seed >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    };
    let mut contacts = 0;
    for k in 0..4000 {
        // mostly near running positions, some far out (derailed, large angles)
        let wide = k % 10 == 0;
        let s = if wide { 20.0 } else { 1.0 };
        let ws = WheelsetState {
            y: 0.012 * s * r(),
            z: -4e-4 + 2e-3 * s * r().abs() * r().signum().max(0.0),
            phi: 0.01 * s * r(),
            psi: 0.01 * s * r(),
            vy: 0.5 * r(),
            vz: 0.1 * r(),
            vphi: 0.1 * r(),
            vpsi: 0.1 * r(),
        };
        let rail = RailState {
            y: 1e-4 * r(),
            z: 1e-4 * r(),
            vy: 0.01 * r(),
            vz: 0.01 * r(),
        };
        let speed = 100.0 * r().abs();
        for side in [Side::Left, Side::Right] {
            let res = m.evaluate(side, &ws, &rail, speed);
            assert!(
                res.force
                    .iter()
                    .chain(res.moment.iter())
                    .chain(res.rail_force.iter())
                    .all(|v| v.is_finite()),
                "{ws:?} {side:?}: {res:?}"
            );
            assert!(!res.min_gap.is_nan());
            assert!(res.n_patches <= 2);
            if res.n_patches == 0 {
                assert_eq!(res.force, [0.0; 3]);
            } else {
                contacts += 1;
            }
            for p in &res.patches[..res.n_patches] {
                assert!(p.normal >= 0.0 && p.penetration > 0.0);
                let f = p.creep_force[0].hypot(p.creep_force[1]);
                assert!(f <= 0.3 * p.normal * (1.0 + 1e-9) + 1e-9, "{p:?}");
            }
        }
    }
    assert!(contacts > 1000, "too few contacts sampled: {contacts}");
}

#[test]
fn conical_and_hertz_curvature_laws_give_their_own_penetration() {
    use generator::contact::normal::{hertz_mn_exact, NormalLaw};
    let load = 68.7e3;
    for law in [NormalLaw::Conical, NormalLaw::HertzCurvature] {
        let cfg = ContactConfig {
            normal_law: law,
            use_tables: false,
            ..Default::default()
        };
        let m = NonlinearContact::new(&cfg).unwrap();
        let z = z_for_load(&m, load);
        let r = m.evaluate(
            Side::Left,
            &WheelsetState {
                z,
                ..Default::default()
            },
            &RailState::default(),
            0.0,
        );
        let p = r.patches[0];
        let g = match law {
            NormalLaw::Conical => 4.57e-8 * p.rolling_radius.powf(-0.149),
            _ => {
                // the 1:40 cone (straight profile) on the R300 crown, E = 2 G (1 + nu)
                let (e, nu) = (2.0 * 8.2e10 * 1.28, 0.28);
                let cone = (1.0f64 / 40.0).atan();
                let a = cone.cos() / (2.0 * p.rolling_radius);
                let b = 0.5 / 0.300;
                let (_, _, g8) = hertz_mn_exact(b / a);
                let k = 1.5 * (1.0 - nu * nu) / e;
                g8 * (k * k * (a + b)).cbrt()
            }
        };
        let expect = g * p.normal.powf(2.0 / 3.0);
        assert!(
            (p.penetration / expect - 1.0).abs() < 5e-3,
            "{law:?}: {} vs {expect}",
            p.penetration
        );
    }
}
