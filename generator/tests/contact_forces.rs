//! Forces: creep power, zero creepage, the friction limit, the geometric normal penetration on the
//! flange and two-point (tread + flange) contact.
use generator::contact::creep::creep_forces;
use generator::contact::{ContactConfig, NonlinearContact, TwoPatch, Wheel};
use generator::wheel_rail::{RailState, Side, WheelRail, WheelsetState};

/// The cone-band wheel's model (the default wheel of the baked tables), named so that these
/// tests keep checking it whichever wheel `contact::DEFAULT_WHEEL` names.
fn model() -> NonlinearContact {
    NonlinearContact::new(&ContactConfig::with_wheel(Wheel::LmaCone)).expect("cone-band model")
}

/// The contact model with the wheel fitted to the digitised LMA profile and its settings.
fn fitted_model() -> NonlinearContact {
    NonlinearContact::new(&ContactConfig::with_wheel(Wheel::LmaFitted))
        .expect("fitted-wheel contact model")
}

/// The fitted wheel with the cone-band wheel's settings: each patch its own overlap, one
/// refinement step.
fn fitted_independent() -> NonlinearContact {
    NonlinearContact::new(&ContactConfig {
        two_patch: TwoPatch::Independent,
        refine_steps: 1,
        ..ContactConfig::with_wheel(Wheel::LmaFitted)
    })
    .expect("fitted-wheel contact model")
}

/// Wheelset height (m) at which the deeper-touching wheel of the pair at `ws` (with `z = 0`)
/// overlaps its rail by `overlap` and the other at least as much as its gap allows.
fn touching_height(m: &NonlinearContact, ws: &WheelsetState, overlap: f64) -> f64 {
    let rail = RailState::default();
    let gap = |side| {
        m.contact_geometry(side, &WheelsetState { z: 0.0, ..*ws }, &rail)
            .iter()
            .filter(|p| p.valid)
            .map(|p| p.gap)
            .fold(f64::INFINITY, f64::min)
    };
    -gap(Side::Left).max(gap(Side::Right)) - overlap
}

/// Deterministic pseudo-random numbers in [-1, 1).
fn lcg(seed: &mut u64) -> f64 {
    *seed = seed
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    ((*seed >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
}

#[test]
fn creep_power_is_never_positive_and_zero_creepage_gives_zero_force() {
    let mut seed = 7u64;
    for _ in 0..20000 {
        // coefficients of real magnitude (tread to flange patches), creepages up to saturation
        let k = [
            1e4 * (1.5 + lcg(&mut seed)),
            1e4 * (1.5 + lcg(&mut seed)),
            1e2 * (1.5 + lcg(&mut seed)),
            1e1 * (1.5 + lcg(&mut seed)),
        ];
        let x = 3e3 * (1.0 + lcg(&mut seed));
        let xi = [
            0.01 * lcg(&mut seed),
            0.01 * lcg(&mut seed),
            2.0 * lcg(&mut seed),
        ];
        let [fx, fy, mz] = creep_forces(&k, x, 0.3, xi);
        let power = fx * xi[0] + fy * xi[1] + mz * xi[2];
        let scale = (fx.abs() + fy.abs()) * (xi[0].abs() + xi[1].abs()) + (mz * xi[2]).abs();
        assert!(power <= 1e-12 * scale, "power {power} for {k:?} {x} {xi:?}");
        let n = x * x.sqrt();
        assert!(fx.hypot(fy) <= 0.3 * n * (1.0 + 1e-12));
        assert_eq!(creep_forces(&k, x, 0.3, [0.0; 3]), [0.0; 3]);
    }
    // no normal force, no creep force
    assert_eq!(creep_forces(&[1.0; 4], 0.0, 0.3, [0.1, 0.1, 0.1]), [0.0; 3]);
}

#[test]
fn wheel_moving_with_its_rail_has_no_creep_and_sliding_saturates_at_mu_n() {
    let m = model();
    let base = WheelsetState {
        z: -3.2e-4,
        ..Default::default()
    };
    // at rest, wheelset and rail moving together: every creepage and creep force vanishes
    let ws = WheelsetState {
        vy: 0.3,
        vz: -0.02,
        ..base
    };
    let rail = RailState {
        vy: 0.3,
        vz: -0.02,
        ..Default::default()
    };
    for side in [Side::Left, Side::Right] {
        let r = m.evaluate(side, &ws, &rail, 0.0);
        assert_eq!(r.n_patches, 1);
        let p = r.patches[0];
        assert!(
            p.creepage.iter().all(|c| c.abs() < 1e-15),
            "{:?}",
            p.creepage
        );
        assert!(p.creep_force.iter().all(|c| c.abs() < 1e-9));
    }
    // at speed, a fast lateral slide saturates the creep force at mu N and never beyond
    for vy in [0.01, 0.1, 1.0, 10.0, -10.0] {
        let ws = WheelsetState { vy, ..base };
        let r = m.evaluate(Side::Left, &ws, &RailState::default(), 83.3);
        let p = r.patches[0];
        let f = p.creep_force[0].hypot(p.creep_force[1]);
        assert!(f <= 0.3 * p.normal * (1.0 + 1e-12), "vy {vy}: {f} > mu N");
        if vy.abs() >= 1.0 {
            assert!(f > 0.29 * p.normal, "vy {vy}: {f} not saturated");
            // the lateral creep force opposes the lateral slip of the wheel
            assert!(p.creep_force[1] * vy < 0.0);
        }
    }
}

/// Smallest lateral shift of the wheelset at height `z` that gives flange overlap `overlap`.
fn flange_state(m: &NonlinearContact, z: f64, overlap: f64) -> WheelsetState {
    let rail = RailState::default();
    let (mut lo, mut hi) = (0.005, 0.02);
    for _ in 0..80 {
        let y = 0.5 * (lo + hi);
        let g = m.contact_geometry(
            Side::Left,
            &WheelsetState {
                y,
                z,
                ..Default::default()
            },
            &rail,
        );
        let gap = g
            .iter()
            .filter(|p| p.valid)
            .map(|p| p.gap)
            .fold(f64::INFINITY, f64::min);
        if gap < -overlap {
            hi = y;
        } else {
            lo = y;
        }
    }
    WheelsetState {
        y: hi,
        z,
        ..Default::default()
    }
}

#[test]
fn normal_penetration_on_the_flange_is_the_vertical_overlap_times_cos_delta() {
    let m = model();
    let rail = RailState::default();
    let cant = (1.0f64 / 40.0).atan();
    // wheelset lifted 3 mm so that only the flange touches
    let ws = flange_state(&m, 3e-3, 1e-4);
    let r = m.evaluate(Side::Left, &ws, &rail, 0.0);
    assert_eq!(r.n_patches, 1, "{r:?}");
    let p = r.patches[0];
    assert!(
        p.angle().to_degrees() > 60.0,
        "flange angle {}",
        p.angle().to_degrees()
    );
    assert!(r.flange_contact);
    // delta_N = delta_z cos(delta'), delta' the contact angle in the rail frame
    let dz = -r.min_gap;
    assert!((p.penetration - dz * (p.angle() - cant).cos()).abs() < 1e-12);
    // geometric meaning: moving the wheelset out along the contact normal by e reduces the
    // normal approach by e (dividing by the cosine instead would give e / cos² ~ 8.5 e)
    let e = 5e-6;
    let (s, c) = p.angle().sin_cos();
    let moved = WheelsetState {
        y: ws.y - e * s,
        z: ws.z + e * c,
        ..ws
    };
    let q = m.evaluate(Side::Left, &moved, &rail, 0.0).patches[0];
    let change = p.penetration - q.penetration;
    assert!(
        (change / e - 1.0).abs() < 0.05,
        "normal approach changed by {change} for {e}"
    );
    // and P = (delta_N / G)^1.5 on the flange too (exact with the direct search; the tables
    // take G from the node's radius, within 0.1 mm of the refined contact point)
    let g = 3.86e-8 * p.rolling_radius.powf(-0.115);
    assert!((p.normal / (p.penetration / g).powf(1.5) - 1.0).abs() < 1e-4);
    let pd = m
        .without_tables()
        .evaluate(Side::Left, &ws, &rail, 0.0)
        .patches[0];
    let gd = 3.86e-8 * pd.rolling_radius.powf(-0.115);
    assert!((pd.normal / (pd.penetration / gd).powf(1.5) - 1.0).abs() < 1e-9);
    // the normal force pushes the wheel back towards the track centre and up
    assert!(r.force[1] < 0.0 && r.force[2] > 0.0);
    assert!(
        -r.force[1] > 2.0 * r.force[2],
        "steep flange: lateral dominates"
    );
}

#[test]
fn two_separate_patches_touch_at_once_in_two_point_contact() {
    let m = model();
    let rail = RailState::default();
    // Near y = 9.6 mm the contact jumps from the flange root (~21 deg) to the flange face
    // (70 deg): there the two are separate local minima of the gap and both touch at once.
    let mut found = None;
    for iy in 0..=80 {
        let y = 0.0094 + iy as f64 * 5e-6;
        let g = m.contact_geometry(
            Side::Left,
            &WheelsetState {
                y,
                ..Default::default()
            },
            &rail,
        );
        if !(g[0].valid && g[1].valid) {
            continue;
        }
        // wheelset height at which each candidate just touches
        let (zt, zf) = (-g[0].gap, -g[1].gap);
        if (zt - zf).abs() < 3e-5 {
            found = Some(WheelsetState {
                y,
                z: zt.min(zf) - 1e-5,
                ..Default::default()
            });
            break;
        }
    }
    let ws = found.expect("no pose with both candidates touching");
    let r = m.evaluate(Side::Left, &ws, &rail, 83.3);
    assert_eq!(r.n_patches, 2, "{r:?}");
    let (t, fl) = (r.patches[0], r.patches[1]);
    eprintln!(
        "two-point contact at y = {:.3} mm, z = {:.3} mm: patch 1 s = {:.1} mm, {:.1} deg, {:.1} kN; \
         patch 2 s = {:.1} mm, {:.1} deg, {:.1} kN",
        ws.y * 1e3,
        ws.z * 1e3,
        t.wheel_s * 1e3,
        t.angle().to_degrees(),
        t.normal * 1e-3,
        fl.wheel_s * 1e3,
        fl.angle().to_degrees(),
        fl.normal * 1e-3
    );
    assert!(
        t.angle().to_degrees() < 30.0,
        "first patch angle {}",
        t.angle().to_degrees()
    );
    assert!(
        fl.angle().to_degrees() > 60.0,
        "flange patch angle {}",
        fl.angle().to_degrees()
    );
    assert!(
        fl.wheel_s > t.wheel_s + 0.005,
        "patches not separate: {} {}",
        t.wheel_s,
        fl.wheel_s
    );
    assert!(t.normal > 0.0 && fl.normal > 0.0);
    assert!(r.flange_contact);
    // the resultant is the sum of both patches' normal and creep forces (vertical check)
    let fz: f64 = [t, fl]
        .iter()
        .map(|p| p.normal * p.angle().cos() + p.creep_force[1] * p.angle().sin())
        .sum();
    assert!(
        (fz - r.force[2]).abs() < 1e-6 * fz.abs(),
        "{fz} vs {}",
        r.force[2]
    );
    // the direct search finds the same two patches
    let d = m.without_tables().evaluate(Side::Left, &ws, &rail, 83.3);
    assert_eq!(d.n_patches, 2);
}

#[test]
fn displaced_and_yawed_wheelset_get_the_classic_creep_signs() {
    let m = model();
    let rail = RailState::default();
    let v = 83.3;
    let rs = m.spin_radius();
    // lateral shift to the left: the left wheel rolls on the larger radius
    // (both wheels in contact: the height from the geometry, 70 um beyond the higher wheel's
    // first touch, instead of a fixed height that depends on the profile's clearance)
    let mut ws = WheelsetState {
        y: 0.003,
        ..Default::default()
    };
    ws.z = touching_height(&m, &ws, 7e-5);
    let l = m.evaluate(Side::Left, &ws, &rail, v);
    let r = m.evaluate(Side::Right, &ws, &rail, v);
    let (pl, pr) = (l.patches[0], r.patches[0]);
    assert!(pl.rolling_radius > pr.rolling_radius);
    // longitudinal creepage of a wheel spinning at v/r_s on radius R: (r_s - R)/r_s
    for p in [pl, pr] {
        let expect = (rs - p.rolling_radius) / rs;
        assert!(
            (p.creepage[0] - expect).abs() < 1e-6,
            "{} vs {expect}",
            p.creepage[0]
        );
    }
    // the left wheel is pushed forward, the right one back: a yaw moment to the right
    assert!(l.force[0] > 0.0 && r.force[0] < 0.0);
    assert!(l.moment[2] + r.moment[2] < 0.0);
    // yaw to the left (psi > 0) at y = 0: lateral creepage -psi in the track frame, lateral creep
    // forces to the left on both wheels
    let psi = 0.002;
    let mut ws = WheelsetState {
        psi,
        ..Default::default()
    };
    ws.z = touching_height(&m, &ws, 7e-5);
    let l = m.evaluate(Side::Left, &ws, &rail, v);
    let r = m.evaluate(Side::Right, &ws, &rail, v);
    // wheel frames: lateral positive towards the field side (+y left wheel, -y right wheel)
    assert!(
        (l.patches[0].creepage[1] + psi).abs() < 5e-5,
        "{}",
        l.patches[0].creepage[1]
    );
    assert!(
        (r.patches[0].creepage[1] - psi).abs() < 5e-5,
        "{}",
        r.patches[0].creepage[1]
    );
    assert!(l.patches[0].creep_force[1] > 0.0 && r.patches[0].creep_force[1] < 0.0);
    // lateral resultant of the pair: the normal components cancel by symmetry, creep pushes left
    let fy = l.force[1] + r.force[1];
    assert!(fy > 0.0, "{fy}");
}

/// Largest relative step of the wheel force `(F_y, F_z)` over 1 um of lateral shift at constant
/// 80 um vertical overlap, 0 to `y_to` (m): `(step, y, poses in two-point contact)`.
fn largest_force_step(m: &NonlinearContact, y_to: f64) -> (f64, f64, usize) {
    let d = m.without_tables();
    let rail = RailState::default();
    let mut prev: Option<[f64; 3]> = None;
    let mut worst = (0.0f64, 0.0f64);
    let mut two = 0;
    let n = (y_to / 1e-6).round() as usize;
    for i in 0..n {
        let y = i as f64 * 1e-6;
        let g = d.contact_geometry(
            Side::Left,
            &WheelsetState {
                y,
                ..Default::default()
            },
            &rail,
        );
        let gmin = g
            .iter()
            .filter(|p| p.valid)
            .map(|p| p.gap)
            .fold(f64::INFINITY, f64::min);
        let ws = WheelsetState {
            y,
            z: -gmin - 8e-5,
            ..Default::default()
        };
        let r = m.evaluate(Side::Left, &ws, &rail, 0.0);
        if r.n_patches == 2 {
            two += 1;
        }
        if let Some(p) = prev {
            let step = (r.force[1] - p[1]).hypot(r.force[2] - p[2]) / r.force[1].hypot(r.force[2]);
            if step > worst.0 {
                worst = (step, y);
            }
        }
        prev = Some(r.force);
    }
    (worst.0, worst.1, two)
}

#[test]
fn forces_stay_continuous_through_contact_jumps() {
    // Sweep the wheelset towards the left rail at constant 80 um overlap: the contact jumps
    // from the tread into the hollow (~6.8 mm) and from the root to the flange face (~9.6 mm).
    // Two-point contact carries the load across each jump, so the force changes smoothly.
    let (worst, y, two) = largest_force_step(&model(), 0.010);
    eprintln!(
        "cone band: largest relative force step over 1 um: {worst:.3} at y = {:.3} mm; {two} of \
         10000 poses in two-point contact",
        y * 1e3
    );
    assert!(two > 0);
    assert!(worst < 0.05, "force jump {worst} at y {y}");
    // The fitted LMA wheel: from about 7 mm its R89.8 hollow nearly conforms to the rail's R80
    // shoulder, the overlap is up to 24 mm wide and flat to a few micrometres, and it splits into
    // two minima on micrometre features (among them the analytic head's 6.9 um height step where
    // its R300 and R80 arcs meet). With the common overlap shared (its settings) the force is
    // continuous to 10 mm by the direct search (2.9 % measured) and through the running band
    // with the tables (to 8.5 mm, 2.9 %); on the flange root at 9.55 mm the tables step by 10 %
    // (their refined point lies elsewhere in the conforming root than the direct search's, at a
    // contact angle 1.7 deg steeper). With each patch its own overlap the direct search steps by
    // 54 % at 7.66 mm.
    let fitted = fitted_model();
    for (m, y_to, name) in [
        (fitted.without_tables(), 0.010, "direct search"),
        (fitted.clone(), 0.0085, "tables"),
    ] {
        let (worst, y, two) = largest_force_step(&m, y_to);
        eprintln!(
            "fitted, {name}: largest relative force step over 1 um to {:.1} mm: {worst:.3} at \
             y = {:.3} mm; {two} poses in two-point contact",
            y_to * 1e3,
            y * 1e3
        );
        assert!(two > 0);
        assert!(worst < 0.05, "{name}: force jump {worst} at y {y}");
    }
    let (worst, y, _) = largest_force_step(&fitted_independent().without_tables(), 0.010);
    eprintln!(
        "fitted, each patch its own overlap: largest relative force step to 10 mm: {worst:.3} at \
         y = {:.3} mm",
        y * 1e3
    );
    assert!(worst > 0.3, "{worst} at {y}");
}

/// A wheel in steady flange contact sliding across its rail with the friction saturated: the
/// derailment quotient of the criteria module is Nadal's `(tan d - mu) / (1 + mu tan d)` when
/// the wheel slides down its flange (friction pushes it up: the climb limit) and
/// `(tan d + mu) / (1 - mu tan d)` when it slides up, `d` the contact angle of the flange patch.
#[test]
fn flange_contact_y_over_q_is_nadal_s_quotient() {
    use generator::vehicle::criteria::wheel_yq_forces;
    let m = model();
    let mu = ContactConfig::default().mu;
    let rail = RailState::default();
    let base = flange_state(&m, 3e-3, 1e-4);
    for (vy, climb) in [(-0.5, true), (0.5, false)] {
        // standing (speed 0): no rolling, so the creep is the lateral slip alone, saturated
        let ws = WheelsetState { vy, ..base };
        let r = m.evaluate(Side::Left, &ws, &rail, 0.0);
        assert_eq!(r.n_patches, 1, "{r:?}");
        let p = r.patches[0];
        let t = p.angle().tan();
        let nadal = if climb {
            (t - mu) / (1.0 + mu * t)
        } else {
            (t + mu) / (1.0 - mu * t)
        };
        let (y, q) = wheel_yq_forces(0, &r);
        eprintln!(
            "flange angle {:.2} deg, vy {vy}: Y/Q {:.5}, formula {nadal:.5}",
            p.angle().to_degrees(),
            y / q
        );
        assert!(
            p.angle().to_degrees() > 60.0,
            "a flange patch: {}",
            p.angle().to_degrees()
        );
        assert!(
            ((y / q - nadal) / nadal).abs() < 1e-6,
            "Y/Q {} vs {nadal}",
            y / q
        );
        // the right wheel, mirrored, gives the same quotient
        let mirrored = WheelsetState {
            y: -ws.y,
            vy: -vy,
            ..ws
        };
        let rr = m.evaluate(Side::Right, &mirrored, &rail, 0.0);
        let (yr, qr) = wheel_yq_forces(1, &rr);
        assert!(
            ((yr / qr - y / q) / nadal).abs() < 1e-6,
            "mirrored {}",
            yr / qr
        );
    }
}
