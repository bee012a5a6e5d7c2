//! Trace-line geometry: planar degeneration, the surface-normal condition, the yawed wheel's
//! longitudinal contact shift, and the contact-geometry curves of docs/PARAMETERS.md section 3.4.
use crate::common;

use std::path::PathBuf;

use generator::contact::conicity::DeltaR;
use generator::contact::geometry::SearchPose;
use generator::contact::profile::{read_two_column, RailProfile, WheelProfile};
use generator::contact::{ContactConfig, ContactPoint, NonlinearContact, Wheel};
use generator::wheel_rail::{RailState, Side, WheelRail, WheelsetState};

fn shared_dir() -> Option<PathBuf> {
    common::shared_dir("the digitised profiles")
}

fn digitised() -> Option<(WheelProfile, RailProfile)> {
    let dir = shared_dir()?.join("profiles");
    let w = read_two_column(&dir.join("lma_wheel_digitised.txt")).expect("wheel file");
    let r = read_two_column(&dir.join("chn60_rail_digitised.txt")).expect("rail file");
    Some((
        WheelProfile::from_file_points(&w).expect("wheel"),
        RailProfile::from_points(&r).expect("rail"),
    ))
}

fn direct(cfg: ContactConfig) -> NonlinearContact {
    NonlinearContact::new(&ContactConfig {
        use_tables: false,
        ..cfg
    })
    .expect("model")
}

#[test]
fn zero_yaw_trace_line_is_the_planar_profile() {
    let m = direct(ContactConfig::default());
    let g = m.geometry();
    let pose = SearchPose {
        qy: 0.0,
        lx: 0.0,
        sin_p: 0.0,
        cos_p: 1.0,
    };
    for k in -60..=60 {
        let s = k as f64 * 1e-3;
        let p = g.trace_point(&pose, s).unwrap();
        let (h, _, _) = g.wheel.samples.eval(s).unwrap();
        assert_eq!(p[0], 0.0);
        assert!((p[1] + s).abs() < 1e-15, "y at s {s}");
        assert!((p[2] + (0.43 + h)).abs() < 1e-15, "z at s {s}");
    }
}

#[test]
fn trace_points_lie_on_their_circle_with_normal_free_of_x() {
    let m = direct(ContactConfig::default());
    let g = m.geometry();
    for &(phi, psi) in &[(0.01f64, 0.02f64), (-0.03, -0.01), (0.0, 0.04)] {
        let l = [-phi.cos() * psi.sin(), phi.cos() * psi.cos(), phi.sin()];
        let d = (1.0 - l[0] * l[0]).sqrt();
        let pose = SearchPose {
            qy: 0.0,
            lx: l[0],
            sin_p: l[2] / d,
            cos_p: l[1] / d,
        };
        for k in -60..=60 {
            let s = k as f64 * 1e-3;
            let p = g.trace_point(&pose, s).unwrap();
            let (h, dh, _) = g.wheel.samples.eval(s).unwrap();
            let radius = 0.43 + h;
            // circle centre at -s l from W: the radius vector is perpendicular to l, length R
            let e: Vec<f64> = (0..3).map(|i| (p[i] + s * l[i]) / radius).collect();
            let dot = e[0] * l[0] + e[1] * l[1] + e[2] * l[2];
            let len = (e[0] * e[0] + e[1] * e[1] + e[2] * e[2]).sqrt();
            // (the small-angle series in the trace are accurate to ~1e-9)
            assert!(dot.abs() < 1e-8 && (len - 1.0).abs() < 1e-8, "s {s}");
            // outward surface normal of the body of revolution: e - (dR/d eta) l, dR/d eta = -h'
            let nx = e[0] + dh * l[0];
            assert!(nx.abs() < 1e-8, "normal x {nx} at s {s}");
            assert!(e[2] < -0.9, "lowest point");
        }
    }
}

#[test]
fn yawed_wheel_shifts_its_contact_by_minus_psi_r_tan_delta() {
    let m = direct(ContactConfig::default());
    let g = m.geometry();
    let psi: f64 = 0.01;
    let pose = SearchPose {
        qy: 0.0,
        lx: -psi.sin(),
        sin_p: 0.0,
        cos_p: 1.0,
    };
    for &s in &[-0.02, 0.0, 0.02, 0.03, 0.04, 0.05] {
        let p = g.trace_point(&pose, s).unwrap();
        let (h, dh, _) = g.wheel.samples.eval(s).unwrap();
        let radius = 0.43 + h;
        let tan_delta = -dh; // dR/d(eta), eta along the axle (+y for the left wheel)
        let x_rel = p[0] + s * pose.lx; // from the centre of the rolling circle
        let expect = -psi * radius * tan_delta;
        assert!(
            (x_rel - expect).abs() < 1e-3 * expect.abs() + 1e-9,
            "s {s}: {x_rel} vs {expect}"
        );
    }
    // on the 70 deg flange face of the left wheel a positive yaw makes the contact lead by ~13 mm
    let p = g.trace_point(&pose, 0.04).unwrap();
    assert!(p[0] > 0.010 && p[0] < 0.016, "{}", p[0]);
}

/// Rigid contact of both wheels: (z, phi) such that both minimum gaps vanish, for shift `y`.
fn rigid(m: &NonlinearContact, y: f64) -> (ContactPoint, ContactPoint) {
    let mut ws = WheelsetState {
        y,
        ..Default::default()
    };
    let rail = RailState::default();
    let b0 = m.half_contact_spacing();
    let best = |p: [ContactPoint; 2]| if p[0].gap <= p[1].gap { p[0] } else { p[1] };
    for _ in 0..200 {
        let gl = best(m.contact_geometry(Side::Left, &ws, &rail)).gap;
        let gr = best(m.contact_geometry(Side::Right, &ws, &rail)).gap;
        ws.z -= 0.5 * (gl + gr);
        ws.phi -= 0.25 * (gl - gr) / b0;
    }
    let l = best(m.contact_geometry(Side::Left, &ws, &rail));
    let r = best(m.contact_geometry(Side::Right, &ws, &rail));
    assert!(
        l.gap.abs() < 1e-8 && r.gap.abs() < 1e-8,
        "rigid solve at {y}: {} {}",
        l.gap,
        r.gap
    );
    (l, r)
}

/// `(y mm, |dr| mm, angle on the shift side deg, other deg)`, the wheelset shifted to the left.
fn curve(m: &NonlinearContact, ys_mm: &[f64]) -> Vec<(f64, f64, f64, f64)> {
    ys_mm
        .iter()
        .map(|&y| {
            let (l, r) = rigid(m, y * 1e-3);
            (
                y,
                (l.rolling_radius - r.rolling_radius) * 1e3,
                l.angle.to_degrees(),
                r.angle.to_degrees(),
            )
        })
        .collect()
}

const YS: [f64; 11] = [0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 7.0, 8.5, 9.0, 9.5, 10.0];

fn print(name: &str, c: &[(f64, f64, f64, f64)]) {
    eprintln!("{name}: y mm | dr mm | angle shift side / other (deg)");
    for (y, dr, a, b) in c {
        eprintln!("  {y:5.1} | {dr:7.3} | {a:6.2} / {b:5.2}");
    }
}

#[test]
fn digitised_lma_on_chn60_reproduces_parameters_3_4_only_with_outward_cant() {
    let Some((w, r)) = digitised() else { return };
    // docs/PARAMETERS.md section 3.4, the outward rows up to flange contact: (y, dr, angle shift
    // side, other)
    let table = [
        (0.0, 0.0, 2.77, 2.77),
        (1.0, 0.122, 2.94, 2.62),
        (2.0, 0.244, 3.09, 2.46),
        (3.0, 0.367, 3.27, 2.29),
        (4.0, 0.82, 6.2, 2.1),
        (5.0, 2.16, 11.5, 2.0),
        (7.0, 2.85, 13.3, 1.6),
        (8.5, 3.38, 14.9, 1.4),
        (9.0, 5.05, 31.0, f64::NAN),
    ];
    let ys: Vec<f64> = table.iter().map(|t| t.0).collect();
    // The table is reproduced when the rails lean OUTWARDS (cant -1:40).
    let outward = direct(ContactConfig {
        wheel: w.clone(),
        rail: r.clone(),
        cant: -(1.0f64 / 40.0).atan(),
        ..Default::default()
    });
    let c = curve(&outward, &ys);
    print("digitised, outward cant (the table's set-up)", &c);
    for (got, want) in c.iter().zip(table.iter()) {
        let tol_dr = 0.02 + 0.03 * want.1;
        assert!(
            (got.1 - want.1).abs() < tol_dr,
            "y {}: dr {} vs {}",
            want.0,
            got.1,
            want.1
        );
        assert!(
            (got.2 - want.2).abs() < 0.6,
            "y {}: angle {} vs {}",
            want.0,
            got.2,
            want.2
        );
        if want.3.is_finite() {
            assert!(
                (got.3 - want.3).abs() < 0.15,
                "y {}: other {} vs {}",
                want.0,
                got.3,
                want.3
            );
        }
    }
    // (conicity as Δr/(2y), the figure the table quotes)
    let conicity = c[3].1 / (2.0 * 3.0);
    assert!((conicity - 0.061).abs() < 0.003, "{conicity}");
    // With the rails leaning inwards (1:40 towards the track centre, as on CHN60 track) the
    // 1:40 field-side tread of this wheel sits flat on the crown: contact angle = cant.
    let inward = direct(ContactConfig {
        wheel: w,
        rail: r,
        ..Default::default()
    });
    let c = curve(&inward, &YS);
    print("digitised, inward cant 1:40", &c);
    assert!(
        (c[0].2 - (1.0f64 / 40.0).atan().to_degrees()).abs() < 0.1,
        "{}",
        c[0].2
    );
    let conicity_1 = c[1].1 / 2.0;
    let conicity_3 = c[3].1 / 6.0;
    assert!(conicity_1 > 0.02 && conicity_1 < 0.035, "{conicity_1}");
    assert!(conicity_3 > 0.03 && conicity_3 < 0.045, "{conicity_3}");
    let first_flange = c.iter().find(|t| t.2 > 25.0).map(|t| t.0).unwrap();
    assert!(
        (8.5..=9.5).contains(&first_flange),
        "flange contact at {first_flange} mm"
    );
}

#[test]
fn analytic_profiles_give_a_similar_curve_report() {
    let m = direct(ContactConfig::default());
    let c = curve(&m, &YS);
    print("analytic LMA-type on analytic CHN60, inward cant 1:40", &c);
    assert!((c[0].2 - (1.0f64 / 40.0).atan().to_degrees()).abs() < 0.1);
    let conicity = c[2].1 / 4.0;
    assert!(conicity > 0.02 && conicity < 0.035, "{conicity}");
    let first_flange = c.iter().find(|t| t.2 > 25.0).map(|t| t.0).unwrap();
    assert!(
        (8.0..=9.5).contains(&first_flange),
        "flange contact at {first_flange} mm"
    );
    // and the same analysis with the digitised profiles, for the report
    if let Some((w, r)) = digitised() {
        let d = curve(
            &direct(ContactConfig {
                wheel: w,
                rail: r,
                ..Default::default()
            }),
            &YS,
        );
        let worst = c
            .iter()
            .zip(d.iter())
            .take(4)
            .map(|(a, b)| (a.1 - b.1).abs())
            .fold(0.0, f64::max);
        eprintln!("analytic vs digitised |dr| difference up to 3 mm: {worst:.3} mm");
        assert!(worst < 0.1, "{worst}");
    }
}

/// Published equivalent conicity of the LMA wheel on CHN60 rails canted 1:40, new profiles:
/// about 0.04 (Zhang, Chi et al., J. Mech. Eng. 2025, 61(24):180, as quoted in docs/PARAMETERS.md
/// section 3.4).
const PUBLISHED_LMA_CHN60_CONICITY: f64 = 0.04;

/// `Δr` every 0.05 mm up to 10 mm, rigid contact.
fn delta_r(m: &NonlinearContact) -> DeltaR {
    DeltaR::of(m, 0.010, 5e-5).expect("rigid contact up to 10 mm")
}

/// The fitted analytic wheel on the analytic CHN60 head.
fn fitted() -> ContactConfig {
    ContactConfig::with_wheel(Wheel::LmaFitted)
}

/// The fitted wheel against known values, without the digitised profiles: EN 15302 conicity
/// at 3 mm near the published 0.04, a conicity that grows with the amplitude (the hollow starts
/// on the field side of the nominal circle), no contact-point jump of more than 5 mm before
/// 8.5 mm, flange contact from 8.5-9.5 mm. The default cone-band wheel fails the first three
/// (0.0256 at every amplitude to 6 mm; a 24.7 mm tread-to-root jump at 6.65 mm).
#[test]
fn fitted_lma_wheel_gives_the_lma_running_band() {
    let m = direct(fitted());
    let c = curve(&m, &YS);
    print("fitted LMA-type on analytic CHN60, inward cant 1:40", &c);
    assert!((c[0].2 - (1.0f64 / 40.0).atan().to_degrees()).abs() < 0.1);
    let first_flange = c.iter().find(|t| t.2 > 25.0).map(|t| t.0).unwrap();
    assert!(
        (8.5..=9.5).contains(&first_flange),
        "flange contact at {first_flange} mm"
    );
    let d = delta_r(&m);
    for k in 1..=8 {
        let a = k as f64 * 1e-3;
        eprintln!(
            "amplitude {k} mm: EN 15302 {:.4}, harmonic {:.4}, Δr/(2y) {:.4}",
            d.en15302_conicity(a).unwrap(),
            d.harmonic_conicity(a).unwrap(),
            d.secant_conicity(a).unwrap()
        );
    }
    let g3 = d.en15302_conicity(0.003).unwrap();
    assert!(
        (g3 - PUBLISHED_LMA_CHN60_CONICITY).abs() < 0.008,
        "EN 15302 conicity at 3 mm {g3}"
    );
    let (g1, g5) = (
        d.en15302_conicity(0.001).unwrap(),
        d.en15302_conicity(0.005).unwrap(),
    );
    assert!(g5 > g3 + 0.008 && g3 > g1 + 0.006, "{g1} {g3} {g5}");
    let (y, jump) = d.largest_contact_jump(0.0085);
    eprintln!(
        "largest contact-point jump up to 8.5 mm: {:.2} mm at y = {:.2} mm",
        jump * 1e3,
        y * 1e3
    );
    assert!(jump < 5e-3, "contact jump {jump} m at y = {y} m");
    // the cone-band wheel fails the conicity band, the growth and the jump bound
    let c = delta_r(&direct(ContactConfig::with_wheel(Wheel::LmaCone)));
    let (c1, c3, c5) = (
        c.en15302_conicity(0.001).unwrap(),
        c.en15302_conicity(0.003).unwrap(),
        c.en15302_conicity(0.005).unwrap(),
    );
    let (cy, cj) = c.largest_contact_jump(0.0085);
    eprintln!(
        "cone band: EN 15302 {c1:.4} / {c3:.4} / {c5:.4} at 1 / 3 / 5 mm, contact jump {:.2} mm \
         at y = {:.2} mm",
        cj * 1e3,
        cy * 1e3
    );
    assert!((c3 - PUBLISHED_LMA_CHN60_CONICITY).abs() > 0.008, "{c3}");
    assert!(c5 < c3 + 0.008 && c3 < c1 + 0.006, "{c1} {c3} {c5}");
    assert!(cj > 5e-3, "{cj}");
}

/// The fitted wheel on the analytic head against the digitised LMA wheel on the digitised CHN60
/// head: `Δr(y)` up to 8 mm (within 0.02 mm + 5 % to 6.5 mm, where both run on the hollow
/// tread; within 0.3 mm from 6.5 to 8 mm, where both move onto the R90 hollow and the small rail
/// differences shift where), and the EN 15302 conicity at 3 mm within 0.003. The default
/// cone-band wheel differs by 0.48 mm at 6.5 mm and 2.3 mm at 7 mm, and its 3 mm conicity is
/// 0.0256 against 0.0333.
#[test]
fn fitted_lma_wheel_follows_the_digitised_delta_r_to_8_mm() {
    let Some((w, r)) = digitised() else { return };
    let a = delta_r(&direct(fitted()));
    let d = delta_r(&direct(ContactConfig {
        wheel: w,
        rail: r,
        ..ContactConfig::with_wheel(Wheel::LmaCone)
    }));
    // the tolerance: 0.02 mm + 5 % where both run on the hollow tread (the digitised profiles
    // are smoothed over +-0.5 mm, the analytic head is within 0.0045 mm of the digitised one),
    // 0.3 mm from 6.5 mm, where the near-conforming hollow moves the contact by millimetres
    let tolerance = |y: f64, gd: f64| {
        if y <= 0.0065 + 1e-12 {
            (0, 2e-5 + 0.05 * gd.abs())
        } else {
            (1, 3e-4)
        }
    };
    // the cone-band wheel is outside it
    let c = delta_r(&direct(ContactConfig::with_wheel(Wheel::LmaCone)));
    let cone_out = (0..=160)
        .map(|i| i as f64 * 5e-5)
        .filter(|&y| {
            let gd = d.at(y).unwrap();
            (c.at(y).unwrap() - gd).abs() > tolerance(y, gd).1
        })
        .count();
    eprintln!("cone band: outside the Δr tolerance at {cone_out} of 161 shifts");
    assert!(cone_out > 10, "{cone_out}");
    let mut worst = [(0.0f64, 0.0f64); 2];
    for i in 0..=160 {
        let y = i as f64 * 5e-5;
        let (ga, gd) = (a.at(y).unwrap(), d.at(y).unwrap());
        let (k, tol) = tolerance(y, gd);
        let excess = (ga - gd).abs() / tol;
        if excess > worst[k].0 {
            worst[k] = (excess, y);
        }
        assert!(
            (ga - gd).abs() < tol,
            "y {:.2} mm: Δr {:.4} mm against digitised {:.4} mm",
            y * 1e3,
            ga * 1e3,
            gd * 1e3
        );
    }
    eprintln!(
        "Δr against digitised: worst use of the tolerance {:.2} (y {:.2} mm) to 6.5 mm, {:.2} (y {:.2} mm) to 8 mm",
        worst[0].0,
        worst[0].1 * 1e3,
        worst[1].0,
        worst[1].1 * 1e3
    );
    let (ga, gd) = (
        a.en15302_conicity(0.003).unwrap(),
        d.en15302_conicity(0.003).unwrap(),
    );
    eprintln!("EN 15302 conicity at 3 mm: analytic {ga:.4}, digitised {gd:.4}");
    assert!((ga - gd).abs() < 0.003, "{ga} vs {gd}");
    assert!(
        (gd - PUBLISHED_LMA_CHN60_CONICITY).abs() < 0.008,
        "digitised {gd}"
    );
}
