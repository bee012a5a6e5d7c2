//! Contact tables against the direct trace-line search over the whole range, flange included.
use generator::contact::{ContactConfig, NonlinearContact, Wheel};
use generator::wheel_rail::{RailState, Side, WheelRail, WheelsetState};

struct Stats {
    n: usize,
    gap: f64,
    gap_far: f64,
    force: f64,
    angle: f64,
    worst: String,
}

fn compare(tab: &NonlinearContact, dir: &NonlinearContact, states: &[WheelsetState]) -> Stats {
    let rail = RailState {
        y: 2e-5,
        z: -1e-5,
        vy: 0.01,
        vz: 0.0,
    };
    let mut st = Stats {
        n: 0,
        gap: 0.0,
        gap_far: 0.0,
        force: 0.0,
        angle: 0.0,
        worst: String::new(),
    };
    for ws in states {
        {
            let side = Side::Left;
            let a = tab.evaluate(side, ws, &rail, 83.3);
            let b = dir.evaluate(side, ws, &rail, 83.3);
            st.n += 1;
            // min_gap: exact evaluation in and near contact (< 0.1 mm), node interpolation and
            // no refinement further out
            let dg = (a.min_gap - b.min_gap).abs();
            if b.min_gap < 1e-4 {
                st.gap = st.gap.max(dg);
            } else if b.min_gap < 0.5 {
                st.gap_far = st.gap_far.max(dg);
            }
            // force error relative to the larger of the force and the static wheel load
            let scale = b.force[2].abs().max(b.force[1].abs()).max(68.7e3);
            let df = (0..3)
                .map(|k| (a.force[k] - b.force[k]).abs())
                .fold(0.0, f64::max)
                / scale;
            if df > st.force {
                st.force = df;
                st.worst = format!("{side:?} {ws:?}: tab {:?} dir {:?}", a.force, b.force);
            }
            if a.n_patches == b.n_patches {
                for k in 0..a.n_patches {
                    st.angle = st
                        .angle
                        .max((a.patches[k].angle() - b.patches[k].angle()).abs());
                }
            }
        }
    }
    st
}

/// States with the left wheel loaded: `overlap` below first contact, over lateral shifts,
/// rolls and yaws that cover tread and flange contact and flange climb.
fn loaded_states(dir: &NonlinearContact) -> Vec<WheelsetState> {
    let rail = RailState::default();
    let mut out = Vec::new();
    for iy in -60..=60 {
        let y = iy as f64 * 2.3e-4; // -13.8 .. 13.8 mm, off the table nodes
        for &phi in &[-0.012, 0.0, 0.007, 0.019] {
            for &psi in &[0.0, 0.004, -0.011] {
                let ws = WheelsetState {
                    y,
                    phi,
                    psi,
                    vy: 0.05,
                    vpsi: 0.01,
                    ..Default::default()
                };
                let g = dir.evaluate(Side::Left, &ws, &rail, 83.3).min_gap;
                for &overlap in &[3e-5, 1.5e-4] {
                    out.push(WheelsetState {
                        z: ws.z - g - overlap,
                        ..ws
                    });
                }
            }
        }
    }
    // flange climb: lifted wheelset pressed sideways
    for k in 0..30 {
        let lift = k as f64 * 1e-3;
        for j in 0..12 {
            let y = 0.009 + j as f64 * 0.0031;
            out.push(WheelsetState {
                y,
                z: lift,
                phi: 0.01,
                ..Default::default()
            });
        }
    }
    out
}

#[test]
fn tables_agree_with_the_direct_search_over_the_whole_range() {
    let tab = NonlinearContact::new(&ContactConfig::default()).expect("tables");
    let dir = tab.without_tables();
    let states = loaded_states(&dir);
    let st = compare(&tab, &dir, &states);
    eprintln!(
        "tables vs direct over {} evaluations: max |gap| diff {:.3} um (gap < 0.1 mm), {:.3} um \
         (farther), max force diff {:.4} of max(|F|, 68.7 kN), max contact angle diff {:.3} deg\n\
         worst: {}",
        st.n,
        st.gap * 1e6,
        st.gap_far * 1e6,
        st.force,
        st.angle.to_degrees(),
        st.worst
    );
    assert!(st.gap < 3e-6, "gap {}", st.gap);
    assert!(st.gap_far < 5e-5, "gap (far) {}", st.gap_far);
    assert!(st.force < 0.05, "force {}", st.force);
}

/// The same comparison for the wheel fitted to the digitised LMA profile with its settings
/// (shared common overlap, refined steep patches): the same bounds as the cone-band wheel's.
#[test]
fn fitted_wheel_tables_agree_with_the_direct_search() {
    let tab = NonlinearContact::new(&ContactConfig::with_wheel(Wheel::LmaFitted)).expect("tables");
    let dir = tab.without_tables();
    let states = loaded_states(&dir);
    let st = compare(&tab, &dir, &states);
    eprintln!(
        "fitted wheel, tables vs direct over {} evaluations: max |gap| diff {:.3} um (gap < 0.1 \
         mm), {:.3} um (farther), max force diff {:.4} of max(|F|, 68.7 kN), max contact angle \
         diff {:.3} deg\nworst: {}",
        st.n,
        st.gap * 1e6,
        st.gap_far * 1e6,
        st.force,
        st.angle.to_degrees(),
        st.worst
    );
    assert!(st.gap < 3e-6, "gap {}", st.gap);
    assert!(st.gap_far < 5e-5, "gap (far) {}", st.gap_far);
    assert!(st.force < 0.05, "force {}", st.force);
}
