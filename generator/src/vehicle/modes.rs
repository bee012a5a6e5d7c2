//! Linearised M, C, K of the vehicle (alone or on its track) and its natural modes.
//!
//! * Vehicle alone (31 coordinates): `M` diagonal, `K = sum_e k_e G_e G_e^T`,
//!   `C = sum_e c_e G_e G_e^T` from the same suspension elements as the time loop (a yaw damper
//!   enters C with its low-speed slope, the stopper with zero stiffness inside its gap).
//! * On the track (47 coordinates): `K = sym(-dR/dq)` of the static residual about the
//!   equilibrium by central differences, with the contact's normal forces only
//!   ([`super::normal_only::NormalOnly`]; creep forces are non-conservative and velocity-like
//!   and are left out), plus the rail oscillators' `K_r`, `C_r`.
//! * Modes: eigenpairs of the symmetric `M^-1/2 K M^-1/2` (nalgebra `SymmetricEigen`),
//!   `f = sqrt(lambda)/(2 pi)` (Hz), shapes `M^-1/2 v` scaled to a largest entry of 1.

use super::equilibrium::{residual, Prepared};
use super::model::{dof, Model, N_DOF, N_VEHICLE, N_WHEELS};
use crate::contact::normal_only::NormalOnly;
use crate::wheel_rail::WheelRail;
use nalgebra::{DMatrix, SymmetricEigen};
use std::io::Write;

/// A linear second-order system `M q'' + C q' + K q = 0`.
#[derive(Debug, Clone)]
pub struct LinearSystem {
    /// Mass matrix.
    pub m: DMatrix<f64>,
    /// Damping matrix.
    pub c: DMatrix<f64>,
    /// Stiffness matrix.
    pub k: DMatrix<f64>,
    /// Coordinate names.
    pub names: Vec<String>,
}

/// One natural mode.
#[derive(Debug, Clone, PartialEq)]
pub struct Mode {
    /// Natural frequency (Hz).
    pub frequency: f64,
    /// Mode shape (largest entry 1).
    pub shape: Vec<f64>,
    /// Share of the modal kinetic energy per coordinate (sums to 1).
    pub energy: Vec<f64>,
    /// Name of the coordinate with the largest energy share.
    pub dominant: String,
}

/// M, C, K of the vehicle alone (31 coordinates, no wheel-rail contact, no track).
pub fn vehicle_matrices(model: &Model) -> LinearSystem {
    let (k, c) = model.suspension_kc();
    let n = N_VEHICLE;
    LinearSystem {
        m: DMatrix::from_diagonal(&nalgebra::DVector::from_iterator(
            n,
            model.mass[..n].iter().copied(),
        )),
        c: c.view((0, 0), (n, n)).into_owned(),
        k: k.view((0, 0), (n, n)).into_owned(),
        names: (0..n).map(dof::name).collect(),
    }
}

/// M, C, K of the car body and the two bogie frames on the suspension with the wheelsets held
/// (15 coordinates): the car-body modes as the wheelsets see them when creep holds them
/// laterally, which it does at the car body's frequencies (a linearisation without creep
/// leaves the wheelsets free to swing on their contact).
pub fn suspended_matrices(model: &Model) -> LinearSystem {
    let full = vehicle_matrices(model);
    let n = dof::wheelset(0);
    LinearSystem {
        m: full.m.view((0, 0), (n, n)).into_owned(),
        c: full.c.view((0, 0), (n, n)).into_owned(),
        k: full.k.view((0, 0), (n, n)).into_owned(),
        names: full.names[..n].to_vec(),
    }
}

/// M, C, K of the vehicle on its track, linearised about the static equilibrium (47
/// coordinates; the rigid-track variant keeps 31).
pub fn track_matrices<C: WheelRail>(p: &Prepared<'_, C>) -> LinearSystem {
    let model = &p.model;
    let normal = NormalOnly(p.contact);
    let n = if model.track.rigid { N_VEHICLE } else { N_DOF };
    let mut k = DMatrix::zeros(n, n);
    let h = 1e-8;
    let (mut rp, mut rm) = ([0.0; N_DOF], [0.0; N_DOF]);
    for j in 0..n {
        let mut xp = p.x0;
        xp[j] += h;
        let mut xm = p.x0;
        xm[j] -= h;
        residual(model, &normal, p.speed, &xp, &mut rp);
        residual(model, &normal, p.speed, &xm, &mut rm);
        for i in 0..n {
            k[(i, j)] = -(rp[i] - rm[i]) / (2.0 * h);
        }
    }
    let k = (&k + k.transpose()) * 0.5;
    let (_, c_full) = model.suspension_kc();
    let mut c = c_full.view((0, 0), (n, n)).into_owned();
    if n == N_DOF {
        for w in 0..N_WHEELS {
            let r = dof::rail(w);
            c[(r, r)] += model.rails.lateral.c;
            c[(r + 1, r + 1)] += model.rails.vertical.c;
        }
    }
    LinearSystem {
        m: DMatrix::from_diagonal(&nalgebra::DVector::from_iterator(
            n,
            model.mass[..n].iter().copied(),
        )),
        c,
        k,
        names: (0..n).map(dof::name).collect(),
    }
}

/// Undamped natural modes of `sys`, ascending in frequency (negative eigenvalues, if any, give
/// frequency 0).
pub fn modes(sys: &LinearSystem) -> Vec<Mode> {
    let n = sys.m.nrows();
    let inv_sqrt: Vec<f64> = (0..n).map(|i| 1.0 / sys.m[(i, i)].sqrt()).collect();
    let mut a = sys.k.clone();
    for i in 0..n {
        for j in 0..n {
            a[(i, j)] *= inv_sqrt[i] * inv_sqrt[j];
        }
    }
    let eig = SymmetricEigen::new(a);
    let mut out: Vec<Mode> = (0..n)
        .map(|m| {
            let v = eig.eigenvectors.column(m);
            let lambda = eig.eigenvalues[m];
            let mut shape: Vec<f64> = (0..n).map(|i| v[i] * inv_sqrt[i]).collect();
            let big = shape
                .iter()
                .fold(0.0f64, |b, s| if s.abs() > b.abs() { *s } else { b });
            if big != 0.0 {
                shape.iter_mut().for_each(|s| *s /= big);
            }
            let tot: f64 = (0..n).map(|i| v[i] * v[i]).sum();
            let energy: Vec<f64> = (0..n).map(|i| v[i] * v[i] / tot).collect();
            let (imax, _) =
                energy
                    .iter()
                    .enumerate()
                    .fold((0, 0.0), |b, (i, e)| if *e > b.1 { (i, *e) } else { b });
            Mode {
                frequency: lambda.max(0.0).sqrt() / (2.0 * std::f64::consts::PI),
                shape,
                energy,
                dominant: sys.names[imax].clone(),
            }
        })
        .collect();
    out.sort_by(|a, b| a.frequency.total_cmp(&b.frequency));
    out
}

/// A car-body sway mode: lateral translation and roll of the car body together.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SwayMode {
    /// Natural frequency (Hz).
    pub frequency: f64,
    /// Height above the rail top of the car body's line that does not move laterally (m):
    /// `h_c + y / phi` for a shape with car lateral `y` and roll `phi`.
    pub roll_centre: f64,
    /// Share of the modal kinetic energy in car lateral and car roll.
    pub share: f64,
}

/// The modes whose kinetic energy is mostly (over half) car-body lateral and roll and in which
/// the car body moves on its suspension (its wheelsets move laterally less than half as much
/// as the car body at its CG or at rail level; this leaves out the whole car swaying on the
/// wheel-rail contact), ascending; `car_height` is the car CG height above the rail top (m).
pub fn sway_modes(modes: &[Mode], car_height: f64) -> Vec<SwayMode> {
    modes
        .iter()
        .filter_map(|m| {
            let share = m.energy[dof::CAR_Y] + m.energy[dof::CAR_PHI];
            let (y, phi) = (m.shape[dof::CAR_Y], m.shape[dof::CAR_PHI]);
            let body = y.abs().max((y + car_height * phi).abs());
            let on_suspension = m.shape.len() <= dof::wheelset(3)
                || (0..4).all(|k| m.shape[dof::wheelset(k)].abs() < 0.5 * body);
            (share > 0.5 && on_suspension && phi != 0.0 && m.frequency > 0.0).then(|| SwayMode {
                frequency: m.frequency,
                roll_centre: car_height + y / phi,
                share,
            })
        })
        .collect()
}

/// Writes modes as CSV: `mode,frequency_hz,dominant,<shape per coordinate>`.
pub fn write_modes_csv<W: Write>(
    modes: &[Mode],
    names: &[String],
    mut w: W,
) -> std::io::Result<()> {
    write!(w, "mode,frequency_hz,dominant")?;
    for n in names {
        write!(w, ",{n}")?;
    }
    writeln!(w)?;
    for (i, m) in modes.iter().enumerate() {
        write!(w, "{i},{:.6},{}", m.frequency, m.dominant)?;
        for s in &m.shape {
            write!(w, ",{s:.5}")?;
        }
        writeln!(w)?;
    }
    Ok(())
}
