//! Linearised matrices and modes: symmetry, definiteness, rigid-body modes, bounce frequency.
use generator::contact::{ContactConfig, NonlinearContact};
use generator::track::TrackParams;
use generator::vehicle::model::{dof, Model, N_VEHICLE};
use generator::vehicle::modes::{modes, track_matrices, vehicle_matrices};
use generator::vehicle::{Prepared, Vehicle};
use nalgebra::{DMatrix, DVector, SymmetricEigen};

/// The full nonlinear contact of the default set (tables shared within the process).
fn contact() -> NonlinearContact {
    NonlinearContact::new(&ContactConfig::default()).expect("default contact builds")
}

fn max_abs(m: &DMatrix<f64>) -> f64 {
    m.iter().fold(0.0f64, |a, b| a.max(b.abs()))
}

/// The four rigid motions a vehicle without longitudinal coordinates admits: lateral
/// translation, vertical translation, roll about the track axis (y = -h phi) and yaw about the
/// vertical axis through the car centre (y = x psi).
fn rigid_vectors(v: &Vehicle, m: &Model) -> Vec<DVector<f64>> {
    let mut bodies: Vec<(usize, f64, f64, bool)> = vec![(0, 0.0, v.car.height, true)];
    for j in 0..2 {
        bodies.push((dof::bogie(j), m.bogie_x[j], v.frame.height, true));
    }
    for k in 0..4 {
        bodies.push((dof::wheelset(k), m.wheelset_x[k], m.r0, false));
    }
    let mut out = vec![DVector::zeros(N_VEHICLE); 4];
    for &(i, x, h, five) in &bodies {
        let yaw = if five { i + 4 } else { i + 3 };
        out[0][i] = 1.0;
        out[1][i + 1] = 1.0;
        out[2][i] = -h;
        out[2][i + 2] = 1.0;
        out[3][i] = x;
        out[3][yaw] = 1.0;
    }
    out
}

#[test]
fn vehicle_matrices_are_symmetric_definite_with_four_rigid_modes() {
    for set in ["crh380a", "crh380a-v6", "zhai-passenger"] {
        let v = Vehicle::from_set(set).unwrap();
        let full = Model::new(&v, &TrackParams::default(), 0.43, 0.7465);
        // The elastic suspension alone (gravitational stiffness removed): semi-definite, with
        // the four rigid motions free.
        let mut m = full.clone();
        m.geometric.clear();
        let s = vehicle_matrices(&m);
        assert!(max_abs(&(&s.k - s.k.transpose())) <= 1e-9 * max_abs(&s.k));
        assert!(max_abs(&(&s.c - s.c.transpose())) <= 1e-9 * max_abs(&s.c));
        assert!(max_abs(&(&s.m - s.m.transpose())) == 0.0);
        assert!(
            s.m.diagonal().iter().all(|d| *d > 0.0),
            "M positive definite"
        );
        let ek = SymmetricEigen::new(s.k.clone()).eigenvalues;
        let kmax = ek.max();
        assert!(
            ek.min() > -1e-9 * kmax,
            "K positive semi-definite: {}",
            ek.min()
        );
        let zeros = ek.iter().filter(|e| e.abs() < 1e-9 * kmax).count();
        assert_eq!(zeros, 4, "{set}: rigid-body modes");
        for (n, r) in rigid_vectors(&v, &m).iter().enumerate() {
            let f = &s.k * r;
            assert!(
                f.amax() < 1e-9 * kmax,
                "{set}: rigid vector {n} strains the suspension"
            );
        }
        // A pitch of the whole vehicle is not free (no longitudinal coordinates): it is held,
        // weakly, by the longitudinal springs whose ends are at different heights.
        let modes = modes(&s);
        assert!(
            modes[3].frequency < 1e-3 && modes[4].frequency > 0.01,
            "{set}"
        );
        // With the gravitational stiffness, a rigid roll of the car about the rail top (the
        // wheelsets unsupported: no contact in this matrix) is unstable by exactly the moment
        // of the loads the springs carry: the car body's weight at its CG, the frames' at
        // theirs, and the wheelsets bearing everything above them at their centres:
        // r^T K r = -g (m_c h_c + 2 m_t h_t - (m_c + 2 m_t) r0) per unit roll.
        let sf = vehicle_matrices(&full);
        let r = &rigid_vectors(&v, &full)[2];
        let energy = (r.transpose() * &sf.k * r)[(0, 0)];
        let g = generator::units::GRAVITY;
        let expected = -g
            * (v.car.mass * v.car.height + 2.0 * v.frame.mass * v.frame.height
                - (v.car.mass + 2.0 * v.frame.mass) * full.r0);
        assert!(
            ((energy - expected) / expected).abs() < 1e-9,
            "{set}: rigid roll {energy} vs {expected}"
        );
        // translations and yaw stay free
        for n in [0, 1, 3] {
            let f = &sf.k * &rigid_vectors(&v, &full)[n];
            assert!(f.amax() < 1e-9 * kmax, "{set}: rigid vector {n} with K_g");
        }
    }
}

#[test]
fn car_body_bounce_frequency_matches_hand_formula() {
    let c = contact();
    for set in ["crh380a", "zhai-passenger"] {
        bounce_check(&Vehicle::from_set(set).unwrap(), &c);
    }
}

fn bounce_check(v: &Vehicle, c: &NonlinearContact) {
    let p = Prepared::new(v, &TrackParams::default(), c, 300.0 / 3.6).unwrap();
    let s = track_matrices(&p);
    assert!(max_abs(&(&s.k - s.k.transpose())) == 0.0);
    let ms = modes(&s);
    // Hand formula: car body on 4 air springs in series with 8 primary springs.
    let ks = 4.0 * v.secondary.kz;
    let kp = 8.0 * v.primary.kz;
    let keq = ks * kp / (ks + kp);
    let hand = (keq / v.car.mass).sqrt() / (2.0 * std::f64::consts::PI);
    let bounce = ms
        .iter()
        .max_by(|a, b| a.energy[dof::CAR_Z].total_cmp(&b.energy[dof::CAR_Z]))
        .unwrap();
    assert!(
        bounce.energy[dof::CAR_Z] > 0.5,
        "bounce mode is mostly car-body vertical"
    );
    assert!(
        (bounce.frequency - hand).abs() < 0.02 * hand,
        "{}: bounce {} Hz vs hand {hand} Hz",
        v.name,
        bounce.frequency
    );
    eprintln!(
        "{}: bounce {:.4} Hz, hand {hand:.4} Hz",
        v.name, bounce.frequency
    );
    for m in ms.iter().take(12) {
        eprintln!("{:8.4} Hz  {}", m.frequency, m.dominant);
    }
    // With the wheel-rail contact present, vertical, roll and pitch motions are restrained: any
    // mode left (nearly) free is lateral/yaw (no creep in K; the gravitational stiffness of the
    // profiles is small and may be negative).
    let vertical: Vec<usize> = (0..3)
        .flat_map(|b| {
            let i = if b == 0 { 0 } else { dof::bogie(b - 1) };
            [i + 1, i + 2, i + 3]
        })
        .chain((0..4).flat_map(|k| [dof::wheelset(k) + 1, dof::wheelset(k) + 2]))
        .collect();
    for m in ms.iter().filter(|m| m.frequency < 0.05) {
        let e: f64 = vertical.iter().map(|&i| m.energy[i]).sum();
        // A few % is the wheelset roll that goes with a lateral shift (roll ~ lambda y / a).
        assert!(
            e < 0.05,
            "free mode {} has {e} of its energy vertical/roll/pitch",
            m.dominant
        );
    }
}
