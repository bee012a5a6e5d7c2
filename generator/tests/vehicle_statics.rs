//! Statics of the car on its suspension against closed-form answers: the tilt test (car body
//! on its secondary under a steady lateral load), the car-body sway frequencies with the
//! stopper open and closed, the roll flexibility on a canted track (EN 14363's cant test), and
//! the quasi-static wheel unloading under a steady lateral acceleration against the moment
//! balance of the whole car (the rigid-body overturning formula plus the lateral shift of the
//! weights). Each closed form is written out here from the parameter set, not taken from the
//! model; each test also checks that a model without the gravitational stiffness (a broken
//! variant) misses the answer.

use generator::contact::simple::SimpleContact;
use generator::track::TrackParams;
use generator::units::GRAVITY;
use generator::vehicle::model::{dof, Model, N_DOF, N_VEHICLE};
use generator::vehicle::modes::{modes, suspended_matrices, sway_modes, vehicle_matrices};
use generator::vehicle::{Prepared, Vehicle};
use generator::wheel_rail::WheelRail;
use nalgebra::{DMatrix, DVector, Matrix2, SymmetricEigen};

const R0: f64 = 0.43;
const A: f64 = 0.7465;

fn model(v: &Vehicle) -> Model {
    Model::new(v, &TrackParams::default(), R0, A)
}

/// The car body's 5 coordinates of `K` (frames and wheelsets held fixed), solved for a lateral
/// force `f` at the car CG: `(y, phi)` of the car body.
fn car_on_fixed_frames(k: &DMatrix<f64>, f: f64) -> (f64, f64) {
    let kc = k.view((0, 0), (5, 5)).into_owned();
    let mut rhs = DVector::zeros(5);
    rhs[dof::CAR_Y] = f;
    let x = kc.lu().solve(&rhs).expect("car block is regular");
    (x[dof::CAR_Y], x[dof::CAR_PHI])
}

/// Closed form of the car body on its secondary suspension with the frames held: lateral
/// springs `k_y` (all four) at height `H` below the CG, roll stiffness `k_phi` (air springs'
/// `4 k_z b_s²` and both anti-roll bars), the weight `W` carried by the air springs. In the
/// shear `s = y + H phi` of the springs and the roll `phi`, the potential is
///
/// `V = k_y s²/2 + (k_phi - W H) phi²/2 + W phi s / 2 - F (s - H phi)`:
///
/// `- W H` is the classical roll destabilisation of a body whose CG stands `H` over its
/// supports, `W phi s / 2` the load path through sheared springs. In `(y, phi)`:
/// `K = [[k_y, k_y H + W/2], [k_y H + W/2, k_y H² + k_phi]]`.
fn tilt_closed_form(v: &Vehicle, with_gravity: bool) -> Matrix2<f64> {
    let ky = 4.0 * v.secondary.ky;
    let h = v.car.height - v.geometry.secondary_height;
    let kphi = 4.0 * v.secondary.kz * v.geometry.secondary_half_span.powi(2) + 2.0 * v.anti_roll;
    let w = if with_gravity {
        v.car.mass * GRAVITY
    } else {
        0.0
    };
    Matrix2::new(ky, ky * h + w / 2.0, ky * h + w / 2.0, ky * h * h + kphi)
}

#[test]
fn tilt_test_car_body_roll_under_a_steady_lateral_load() {
    let v = Vehicle::default_set();
    assert!(v.anti_roll > 0.0, "the default car has its anti-roll bars");
    let f = 10e3;
    let solve = |k: Matrix2<f64>| {
        let x = k.lu().solve(&nalgebra::Vector2::new(f, 0.0)).unwrap();
        (x[0], x[1])
    };
    let (y_cf, phi_cf) = solve(tilt_closed_form(&v, true));
    let (y_m, phi_m) = car_on_fixed_frames(&vehicle_matrices(&model(&v)).k, f);
    assert!(
        ((phi_m - phi_cf) / phi_cf).abs() < 1e-9,
        "roll {phi_m} against closed form {phi_cf}"
    );
    assert!(((y_m - y_cf) / y_cf).abs() < 1e-9);
    // The body leans towards the load and rolls about a centre below its CG.
    assert!(phi_cf < 0.0 && y_cf > 0.0);
    // Without the weight's terms the roll is far smaller: the broken variant is caught.
    let (_, phi_ng) = solve(tilt_closed_form(&v, false));
    assert!((phi_ng / phi_cf) < 0.7, "{phi_ng} vs {phi_cf}");
    let mut broken = model(&v);
    broken.geometric.clear();
    let (_, phi_b) = car_on_fixed_frames(&vehicle_matrices(&broken).k, f);
    assert!(((phi_b - phi_ng) / phi_ng).abs() < 1e-9);
    // The time loop's forces are the same linear law: -dQ/dx = K on the car's coordinates.
    let m = model(&v);
    let k = vehicle_matrices(&m).k;
    let (s, mut sd) = (vec![0.0; m.n_internal], vec![0.0; m.n_internal]);
    // (columns that no Maxwell element's row names: those carry their series stiffness at
    // unrelaxed states)
    for j in [dof::CAR_Y, dof::CAR_PHI, dof::bogie(0)] {
        let h = 1e-6;
        let mut force = |dx: f64| {
            let mut x = [0.0; N_DOF];
            x[j] = dx;
            let mut q = [0.0; N_DOF];
            m.add_element_forces(&x, &[0.0; N_DOF], &s, &mut q, &mut sd);
            q
        };
        let (qp, qm) = (force(h), force(-h));
        for i in 0..N_VEHICLE {
            let kij = -(qp[i] - qm[i]) / (2.0 * h);
            assert!(
                (kij - k[(i, j)]).abs() <= 1e-6 * k[(j, j)].abs().max(1.0),
                "K[{i},{j}] {kij} vs {}",
                k[(i, j)]
            );
        }
    }
}

/// Sway frequencies of the closed form's two coordinates `(y, phi)` with masses `m`, `J_x`;
/// the closed stopper adds `k_s` (both bogies) at `H_s` below the CG.
fn sway_closed_form(v: &Vehicle, stopper_closed: bool) -> [f64; 2] {
    let mut k = tilt_closed_form(v, true);
    if stopper_closed {
        let ks = 2.0 * v.stopper.k;
        let hs = v.car.height - v.geometry.stopper_height;
        k += Matrix2::new(ks, ks * hs, ks * hs, ks * hs * hs);
    }
    let (sm, sj) = (v.car.mass.sqrt(), v.car.jx.sqrt());
    let a = Matrix2::new(
        k[(0, 0)] / (sm * sm),
        k[(0, 1)] / (sm * sj),
        k[(1, 0)] / (sm * sj),
        k[(1, 1)] / (sj * sj),
    );
    let e = SymmetricEigen::new(a).eigenvalues;
    let f = |l: f64| l.sqrt() / (2.0 * std::f64::consts::PI);
    let (l0, l1) = (e[0].min(e[1]), e[0].max(e[1]));
    [f(l0), f(l1)]
}

/// The car body's lateral and roll modes of the model's own `M`, `K` with everything else
/// held (the sub-block of the two coordinates: y and phi couple to nothing else of the car).
fn sway_of_model(v: &Vehicle) -> [f64; 2] {
    let sys = vehicle_matrices(&model(v));
    let idx = [dof::CAR_Y, dof::CAR_PHI];
    let k = DMatrix::from_fn(2, 2, |i, j| sys.k[(idx[i], idx[j])]);
    let m = DMatrix::from_fn(2, 2, |i, j| sys.m[(idx[i], idx[j])]);
    let reduced = generator::vehicle::modes::LinearSystem {
        c: DMatrix::zeros(2, 2),
        m,
        k,
        names: vec!["y".into(), "phi".into()],
    };
    let ms = modes(&reduced);
    [ms[0].frequency, ms[1].frequency]
}

#[test]
fn sway_frequencies_with_the_stopper_open_and_closed_match_the_closed_form() {
    let v = Vehicle::default_set();
    for closed in [false, true] {
        let vv = if closed {
            v.clone().with_stopper_closed()
        } else {
            v.clone()
        };
        let cf = sway_closed_form(&v, closed);
        let m = sway_of_model(&vv);
        for i in 0..2 {
            assert!(
                ((m[i] - cf[i]) / cf[i]).abs() < 1e-9,
                "stopper closed {closed}: mode {i} {} Hz vs closed form {} Hz",
                m[i],
                cf[i]
            );
        }
    }
    // The car body with its frames free to roll and sway on the primary suspension
    // (wheelsets held): the lower sway mode lies below the held-frame value (softer supports)
    // but in the same band, and the closed stopper raises it.
    let lower = |vv: &Vehicle| {
        let ms = modes(&suspended_matrices(&model(vv)));
        sway_modes(&ms, vv.car.height)[0]
    };
    let open = lower(&v);
    let closed = lower(&v.clone().with_stopper_closed());
    let cf_open = sway_closed_form(&v, false)[0];
    eprintln!(
        "held frames: open {:?} closed {:?}; on track: open {open:?}, closed {closed:?}",
        sway_closed_form(&v, false),
        sway_closed_form(&v, true)
    );
    assert!(
        open.frequency < cf_open && open.frequency > 0.8 * cf_open,
        "{open:?} vs {cf_open}"
    );
    assert!(
        closed.frequency > open.frequency * 1.02,
        "{closed:?} vs {open:?}"
    );
}

/// Static solution of the default car with every body loaded laterally by `m_i a` (a steady
/// lateral acceleration `a`, or a cant `a = -g delta`): the simplified contact without creep on
/// a rigid track, so that the lateral load goes to the rails through the contact normals.
fn quasi_static(v: &Vehicle, a: f64, with_gravity_stiffness: bool) -> [f64; N_DOF] {
    let c = SimpleContact::default();
    let track = TrackParams {
        rigid: true,
        ..TrackParams::default()
    };
    let mut m = Model::new(v, &track, c.nominal_radius(), c.half_contact_spacing());
    if !with_gravity_stiffness {
        m.geometric.clear();
    }
    for i in 0..N_VEHICLE {
        let is_lateral = i == dof::CAR_Y
            || (0..2).any(|j| i == dof::bogie(j))
            || (0..4).any(|k| i == dof::wheelset(k));
        if is_lateral {
            m.gravity[i] += m.mass[i] * a;
        }
    }
    let p = Prepared::from_model(m, &c, 300.0 / 3.6).expect("quasi-static equilibrium");
    let mut out = p.x0;
    // the wheel loads in the (otherwise unused) rail coordinates of a rigid track
    for w in 0..8 {
        out[dof::rail(w)] = p.wheel_loads[w];
    }
    out
}

/// The lateral CG coordinates, masses and CG heights of the 7 bodies.
fn bodies(v: &Vehicle) -> Vec<(usize, f64, f64)> {
    let mut b = vec![(dof::CAR_Y, v.car.mass, v.car.height)];
    for j in 0..2 {
        b.push((dof::bogie(j), v.frame.mass, v.frame.height));
    }
    for k in 0..4 {
        b.push((dof::wheelset(k), v.wheelset.mass, R0));
    }
    b
}

#[test]
fn quasi_static_wheel_unloading_balances_the_overturning_moment() {
    let v = Vehicle::default_set();
    let a = 0.3;
    let run = |with: bool| {
        let x = quasi_static(&v, a, with);
        let q: [f64; 8] = std::array::from_fn(|w| x[dof::rail(w)]);
        let q0 = v.total_mass() * GRAVITY / 8.0;
        // Moment about the track centre line at rail level of the external loads: each
        // body's lateral load m a at its CG height, its weight at its displaced CG, each
        // wheel's load at its rolling circle; it must vanish for the whole car.
        let mut overturning = 0.0;
        let mut shift = 0.0;
        for (i, m, h) in bodies(&v) {
            overturning += m * a * (h + x[i + 1]);
            shift += m * GRAVITY * x[i];
        }
        let (mut wheels, mut wheel_shift) = (0.0, 0.0);
        for k in 0..4 {
            let yw = x[dof::wheelset(k)];
            wheels += q[2 * k] * (yw + A) + q[2 * k + 1] * (yw - A);
            wheel_shift += (q[2 * k] + q[2 * k + 1]) * yw;
        }
        // the load side (left, +y) gains what the far side loses
        let dq: f64 = (0..4).map(|k| q[2 * k] - q[2 * k + 1]).sum::<f64>() / 8.0;
        let h_g = bodies(&v).iter().map(|(_, m, h)| m * h).sum::<f64>() / v.total_mass();
        let rigid = a * v.total_mass() * h_g / (8.0 * A);
        (
            (wheels - overturning - shift) / overturning,
            dq / q0,
            rigid / q0,
            ((shift - wheel_shift) / (8.0 * A)) / q0,
        )
    };
    let (imbalance, unloading, rigid, flexible) = run(true);
    eprintln!(
        "dQ/Q0 {unloading:.4}: rigid {rigid:.4} + shift {flexible:.4}; imbalance {imbalance:.2e}"
    );
    // Rigid-body formula dQ/Q0 = a h_G / (g a0), plus the weights' lateral shift.
    assert!(
        imbalance.abs() < 2e-3,
        "moment imbalance {imbalance:.4} of the overturning moment"
    );
    assert!(
        ((unloading - (rigid + flexible)) / unloading).abs() < 5e-3,
        "dQ/Q0 {unloading} vs rigid {rigid} + shift {flexible}"
    );
    assert!(
        flexible > 0.02 * rigid,
        "the suspension lets the weights shift outwards"
    );
    let (imbalance_broken, _, _, _) = run(false);
    eprintln!("imbalance without gravitational stiffness {imbalance_broken:.4}");
    assert!(
        imbalance_broken.abs() > 10.0 * imbalance.abs().max(1e-4),
        "without gravitational stiffness the moments do not balance ({imbalance_broken})"
    );
}

/// The criteria module's wheel unloading `dQ/Q0` and overturning coefficient `D` of the car under
/// a steady lateral acceleration: both are the rigid-body value `a h_G / (g a0)` plus the
/// weights' lateral shift on the suspension (the formula of the test above), on the unloaded
/// (right) wheels and on each bogie; the loaded wheels gain what the others lose.
#[test]
fn quasi_static_unloading_and_overturning_coefficient_follow_the_rigid_body_formula() {
    use generator::vehicle::criteria::{
        raw_signals, Evaluator, OVERTURNING_LIMIT, UNLOADING_LIMIT,
    };
    use generator::wheel_rail::WheelResult;
    let v = Vehicle::default_set();
    let loads = |x: &[f64; N_DOF]| -> [WheelResult; 8] {
        std::array::from_fn(|w| WheelResult {
            force: [0.0, 0.0, x[dof::rail(w)]],
            n_patches: 1,
            ..WheelResult::default()
        })
    };
    let rest = quasi_static(&v, 0.0, true);
    let q0: [f64; 8] = std::array::from_fn(|w| rest[dof::rail(w)]);
    let h_g = bodies(&v).iter().map(|(_, m, h)| m * h).sum::<f64>() / v.total_mass();
    for a in [0.15, 0.3] {
        let x = quasi_static(&v, a, true);
        let s = raw_signals(&loads(&x), &q0);
        let rigid = a * h_g / (GRAVITY * A);
        let (mut shift, mut wheel_shift) = (0.0, 0.0);
        for (i, m, _) in bodies(&v) {
            shift += m * GRAVITY * x[i];
        }
        for k in 0..4 {
            wheel_shift += (x[dof::rail(2 * k)] + x[dof::rail(2 * k + 1)]) * x[dof::wheelset(k)];
        }
        let flexible = (shift - wheel_shift) / (8.0 * A) / (v.total_mass() * GRAVITY / 8.0);
        let want = rigid + flexible;
        eprintln!(
            "a = {a}: dQ/Q0 {:?}, D {:?}; rigid {rigid:.4} + shift {flexible:.4}",
            s.unloading, s.overturning
        );
        for k in 0..4 {
            let (l, r) = (s.unloading[2 * k], s.unloading[2 * k + 1]);
            assert!(
                ((r - want) / want).abs() < 1e-2,
                "wheelset {k}: right-wheel dQ/Q0 {r} vs {want}"
            );
            assert!(((l + r) / want).abs() < 1e-2, "left {l} against right {r}");
        }
        for j in 0..2 {
            let d = s.overturning[j];
            assert!(
                ((d - want) / want).abs() < 5e-3,
                "bogie {j}: D {d} vs {want}"
            );
        }
        // steady loads: the windows change nothing, and the limits are far (0.6, 0.8)
        let mut e = Evaluator::new(&q0, 300.0 / 3.6, 1e-4, 0.028);
        for i in 0..600 {
            e.update(i as f64 * 1e-4, &loads(&x), &[0.0; 8]);
        }
        assert!((e.windowed.overturning[0] - s.overturning[0]).abs() < 1e-12);
        assert!((e.windowed.unloading[1] - s.unloading[1]).abs() < 1e-12);
        assert!(s.unloading[1] < UNLOADING_LIMIT && s.overturning[0] < OVERTURNING_LIMIT);
        assert!(e.exceeded().0 == 0, "nothing exceeded at a = {a}");
    }
}

/// Closed form of the cant test (EN 14363: body roll relative to the track plane over the
/// cant, `s = eta / delta`): one bogie with half the car body, wheelsets held on the canted
/// track, gravity's component along the track plane `-m g delta` on every body. Coordinates
/// `(y_c, phi_c, y_t, phi_t)`; secondary lateral shear `s_s = y_c + H_c phi_c - y_t + H_t phi_t`
/// (`H_c`, `H_t` the air spring below the car CG and above the frame CG), primary shear
/// `s_p = y_t + H_p phi_t` (`H_p` the frame CG above the wheel centre), roll stiffnesses
/// `2 k_sz b_s² + K_ar` and `4 k_pz b_p²`; gravitational terms of each spring set with the
/// weight `W` it carries: `-W (H_c phi_c² + H_t phi_t²)/2 + W (phi_c + phi_t) s_s / 2` and
/// `-W_p H_p phi_t²/2 + W_p phi_t s_p / 2`.
fn cant_closed_form(v: &Vehicle, delta: f64) -> f64 {
    let g = &v.geometry;
    let (hc, ht, hp) = (
        v.car.height - g.secondary_height,
        g.secondary_height - v.frame.height,
        v.frame.height - R0,
    );
    let (ksy, kpy) = (2.0 * v.secondary.ky, 4.0 * v.primary.ky);
    let ks_phi = 2.0 * v.secondary.kz * g.secondary_half_span.powi(2) + v.anti_roll;
    let kp_phi = 4.0 * v.primary.kz * g.primary_half_span.powi(2);
    let (ws, wp) = (
        0.5 * v.car.mass * GRAVITY,
        (0.5 * v.car.mass + v.frame.mass) * GRAVITY,
    );
    // shear rows over (y_c, phi_c, y_t, phi_t)
    let ss = [1.0, hc, -1.0, ht];
    let sp = [0.0, 0.0, 1.0, hp];
    let mut k = nalgebra::Matrix4::<f64>::zeros();
    for i in 0..4 {
        for j in 0..4 {
            k[(i, j)] += ksy * ss[i] * ss[j] + kpy * sp[i] * sp[j];
        }
    }
    let rel = [0.0, 1.0, 0.0, -1.0];
    for i in 0..4 {
        for j in 0..4 {
            k[(i, j)] += ks_phi * rel[i] * rel[j];
        }
    }
    k[(3, 3)] += kp_phi;
    k[(1, 1)] -= ws * hc;
    k[(3, 3)] -= ws * ht + wp * hp;
    let e_phi_c = [0.0, 1.0, 0.0, 0.0];
    let e_phi_t = [0.0, 0.0, 0.0, 1.0];
    for i in 0..4 {
        for j in 0..4 {
            let cs = (e_phi_c[i] + e_phi_t[i]) * ss[j] + ss[i] * (e_phi_c[j] + e_phi_t[j]);
            let cp = e_phi_t[i] * sp[j] + sp[i] * e_phi_t[j];
            k[(i, j)] += 0.5 * ws * cs + 0.5 * wp * cp;
        }
    }
    let load = nalgebra::Vector4::new(
        -0.5 * v.car.mass * GRAVITY * delta,
        0.0,
        -v.frame.mass * GRAVITY * delta,
        0.0,
    );
    let x = k.lu().solve(&load).unwrap();
    x[1] / delta
}

#[test]
fn roll_flexibility_on_a_canted_track() {
    let v = Vehicle::default_set();
    let delta = 0.045 / 1.5; // 45 mm of cant over about 1.5 m: the stoppers stay open
    let s_cf = cant_closed_form(&v, delta);
    let x = quasi_static(&v, -GRAVITY * delta, true);
    // the load -m g delta is to the right (-y); the body leans to the right (phi > 0: left
    // side up), towards the low rail
    let s_model = x[dof::CAR_PHI] / delta;
    assert!(
        ((s_model - s_cf) / s_cf).abs() < 0.01,
        "roll flexibility {s_model:.4} vs closed form {s_cf:.4}"
    );
    // Within the reference flexibility of gauging rules (s0 = 0.4).
    assert!((0.05..0.4).contains(&s_cf), "s = {s_cf}");
    eprintln!("roll flexibility s = {s_model:.4} (closed form {s_cf:.4})");
    let xb = quasi_static(&v, -GRAVITY * delta, false);
    let s_broken = xb[dof::CAR_PHI] / delta;
    eprintln!("without gravitational stiffness s = {s_broken:.4}");
    assert!(
        ((s_broken - s_cf) / s_cf).abs() > 0.05,
        "without gravitational stiffness {s_broken:.4} vs {s_cf:.4}"
    );
}

#[test]
fn the_anti_roll_bar_resists_relative_roll_only() {
    // A torsion bar on the frame, linked to the body at +-b: the links' differential height is
    // 2 b (phi_c - phi_t) whatever the body's lateral offset, so the element is the relative
    // roll alone; a rigid roll of body and frame together, or a relative sway, leaves it
    // unstrained.
    let v = Vehicle::default_set();
    let m = model(&v);
    let bars: Vec<_> = m
        .elements()
        .iter()
        .filter(|e| e.kind == generator::vehicle::elements::Kind::AntiRoll)
        .collect();
    assert_eq!(bars.len(), 2);
    let zero = [0.0; N_DOF];
    for (j, bar) in bars.iter().enumerate() {
        let mut x = [0.0; N_DOF];
        x[dof::CAR_Y] = 0.05;
        x[dof::bogie(j)] = -0.02;
        assert_eq!(bar.elongation(&x, &zero).0, 0.0);
        x[dof::CAR_PHI] = 0.01;
        x[dof::bogie(j) + 2] = 0.01;
        assert_eq!(bar.elongation(&x, &zero).0, 0.0);
        x[dof::bogie(j) + 2] = 0.0;
        assert!((bar.elongation(&x, &zero).0 - 0.01).abs() < 1e-15);
    }
}
