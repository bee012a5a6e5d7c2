//! firmware_core on the 44 real FEMA P695 far-field components, each at its native rate.
//!
//! Records are read with `generator::records::read_record` from `../shared` (never copied into
//! the repository). Tables used here are built explicitly in the tests with invented α, β: they
//! exercise the code, they are not campaign results.

use std::sync::OnceLock;

use firmware_core::oscillator::{ExactCoefficients, ReferenceSdof};
use firmware_core::spectrum::{
    grid_period, reference_si, trapezoid_weight, GRID_REL_BOUND, SI_DAMPING,
    SI_FIXED_POINT_REL_BOUND,
};
use firmware_core::table::Table;
use firmware_core::{normal_cdf, Config, Evaluator, Message, Mode, DEFAULT_PERIODS};

const N: usize = DEFAULT_PERIODS;
/// Sensor model for the parity tests: 20-bit counts, 1e-4 m/s² per count (±52 m/s²).
const LSB: f64 = 1e-4;
const FULL_SCALE: i32 = (1 << 19) - 1;

struct Rec {
    name: String,
    rate_hz: f64,
    acc: Vec<f64>,
}

/// The 44 components, sorted by file name; `None` (skip) without `../shared`.
fn records() -> Option<&'static [Rec]> {
    static RECS: OnceLock<Option<Vec<Rec>>> = OnceLock::new();
    RECS.get_or_init(|| {
        let files = workspace_tests::fema_component_files()?;
        let recs: Vec<Rec> = files
            .iter()
            .map(|p| {
                let r = generator::records::read_record(p)
                    .unwrap_or_else(|e| panic!("{}: {e}", p.display()));
                Rec {
                    name: r.name.clone(),
                    rate_hz: 1.0 / r.dt,
                    acc: r.acc,
                }
            })
            .collect();
        assert_eq!(recs.len(), 44, "expected 44 FEMA far-field components");
        Some(recs)
    })
    .as_deref()
}

fn counts(acc: &[f64], k: f64) -> Vec<i32> {
    acc.iter()
        .map(|a| {
            (k * a / LSB)
                .round()
                .clamp(-f64::from(FULL_SCALE), f64::from(FULL_SCALE)) as i32
        })
        .collect()
}

/// The invented values of `Table::invented_sloped` in f64 (the test's own reference):
/// ln α(f) = ln(0.25 + 0.04 f) m, β(f) = 0.35 + 0.05 sin f, at f = 0.5..5.0 Hz step 0.25 Hz.
fn table_fn(f: f64) -> (f64, f64) {
    ((0.25 + 0.04 * f).ln(), 0.35 + 0.05 * f.sin())
}

fn test_table() -> Table {
    let mut t = Table::invented_sloped();
    // both horizontal components of each record are streamed
    t.campaign.components = 2;
    t
}

fn config<const B: usize>(rate_hz: f64, mode: Mode, freqs: [f64; B]) -> Config<B> {
    workspace_tests::replay_config(rate_hz, mode, freqs, LSB, FULL_SCALE, 1.0)
}

/// Pushes every sample, draining the message queue as a device would after each sample, and
/// returns the sample index at which the event started.
fn run<const B: usize>(ev: &mut Evaluator<N, B>, samples: &[i32]) -> Option<u64> {
    let mut start = None;
    for &s in samples {
        if ev.push(s).pending > 0 {
            while let Some(m) = ev.next_message() {
                if let Message::EventStart { sample } = m {
                    start.get_or_insert(sample);
                }
            }
        }
    }
    assert_eq!(ev.dropped_messages(), 0);
    start
}

/// f64 running spectrum on the firmware grid: Sd per period from sample `start` on.
fn reference_sd(rate_hz: f64, acc: &[f64], start: usize) -> Vec<f64> {
    (0..N)
        .map(|i| {
            let c =
                ExactCoefficients::design(grid_period(i, N).unwrap(), SI_DAMPING, rate_hz).unwrap();
            let mut r = ReferenceSdof::new(c);
            let mut m: f64 = 0.0;
            for (k, &a) in acc.iter().enumerate() {
                let x = r.step(a);
                if k >= start {
                    m = m.max(x.abs());
                }
            }
            m
        })
        .collect()
}

fn si_from_sd(sd: &[f64]) -> f64 {
    let p: Vec<f64> = (0..N).map(|i| grid_period(i, N).unwrap()).collect();
    sd.iter()
        .enumerate()
        .map(|(i, s)| trapezoid_weight(&p, i) * 2.0 * std::f64::consts::PI / p[i] * s)
        .sum()
}

#[test]
fn deck_mode_sd_and_si_within_0_1_percent_of_f64_on_all_44_records() {
    let Some(recs) = records() else { return };
    let table = test_table();
    let (mut worst_sd, mut worst_si) = (0.0f64, 0.0f64);
    for r in recs {
        let c = counts(&r.acc, 1.0);
        let mut ev = Evaluator::<N, 1>::new(&config(r.rate_hz, Mode::Deck, [2.0]), &table)
            .unwrap_or_else(|e| panic!("{}: {e}", r.name));
        let start = run(&mut ev, &c).expect("an event") as usize;
        let q: Vec<f64> = c.iter().map(|&s| f64::from(s) * LSB).collect();
        let sd_ref = reference_sd(r.rate_hz, &q, start);
        let (d, st) = ev.spectrum(0).unwrap();
        for (i, &want) in sd_ref.iter().enumerate() {
            let got = st.sd_m(d, i).unwrap();
            let e = (got / want - 1.0).abs();
            worst_sd = worst_sd.max(e);
            assert!(
                e <= SI_FIXED_POINT_REL_BOUND,
                "{} T={:.3}: Sd {got} vs {want}",
                r.name,
                grid_period(i, N).unwrap()
            );
        }
        let si_ref = si_from_sd(&sd_ref);
        let e = (ev.si_m(0).unwrap() / si_ref - 1.0).abs();
        worst_si = worst_si.max(e);
        assert!(e <= SI_FIXED_POINT_REL_BOUND, "{}: SI rel err {e}", r.name);
    }
    eprintln!(
        "fixed point vs f64, 44 records: worst Sd rel err {worst_sd:.2e}, worst SI {worst_si:.2e}"
    );
}

#[test]
fn default_grid_vs_241_period_reference_si_is_bounded() {
    let Some(recs) = records() else { return };
    let reference: Vec<f64> = (0..241).map(|i| 0.10 + 0.01 * f64::from(i)).collect();
    let grid: Vec<f64> = (0..N).map(|i| grid_period(i, N).unwrap()).collect();
    let (mut worst_ground, mut worst_deck) = (0.0f64, 0.0f64);
    for r in recs {
        let s241 = reference_si(&reference, r.rate_hz, &r.acc).unwrap();
        let sg = reference_si(&grid, r.rate_hz, &r.acc).unwrap();
        let e = (sg / s241 - 1.0).abs();
        worst_ground = worst_ground.max(e);
        assert!(e <= GRID_REL_BOUND, "{} ground: {sg} vs {s241}", r.name);
        for f in [0.5, 1.0, 2.0, 3.0, 3.5, 5.0] {
            let mut b =
                ReferenceSdof::new(ExactCoefficients::design(1.0 / f, 0.05, r.rate_hz).unwrap());
            let deck: Vec<f64> = r
                .acc
                .iter()
                .map(|&a| {
                    b.step(a);
                    b.absolute_acceleration()
                })
                .collect();
            let s241 = reference_si(&reference, r.rate_hz, &deck).unwrap();
            let sg = reference_si(&grid, r.rate_hz, &deck).unwrap();
            let e = (sg / s241 - 1.0).abs();
            worst_deck = worst_deck.max(e);
            assert!(e <= GRID_REL_BOUND, "{} deck f={f}: {sg} vs {s241}", r.name);
        }
    }
    eprintln!(
        "{N}-period grid vs 241-period SI: worst ground {:.3} %, worst deck {:.3} %",
        100.0 * worst_ground,
        100.0 * worst_deck
    );
}

#[test]
fn ground_mode_deck_si_within_0_2_percent_of_float_deck_on_all_44_records() {
    let Some(recs) = records() else { return };
    let table = test_table();
    let freqs = [0.5, 1.0, 2.9, 5.0];
    let mut worst = 0.0f64;
    let mut worst_pda = 0.0f64;
    for r in recs {
        let c = counts(&r.acc, 1.0);
        let mut ev = Evaluator::<N, 4>::new(&config(r.rate_hz, Mode::Ground, freqs), &table)
            .unwrap_or_else(|e| panic!("{}: {e}", r.name));
        let start = run(&mut ev, &c).expect("an event") as usize;
        for (k, &f) in freqs.iter().enumerate() {
            let mut b =
                ReferenceSdof::new(ExactCoefficients::design(1.0 / f, 0.05, r.rate_hz).unwrap());
            let deck: Vec<f64> = c
                .iter()
                .map(|&s| {
                    b.step(f64::from(s) * LSB);
                    b.absolute_acceleration()
                })
                .collect();
            let si_ref = si_from_sd(&reference_sd(r.rate_hz, &deck, start));
            let e = (ev.si_m(k).unwrap() / si_ref - 1.0).abs();
            worst = worst.max(e);
            assert!(e <= 2e-3, "{} f={f}: ground-mode SI rel err {e}", r.name);
            let pda_ref = deck[start..].iter().fold(0.0f64, |m, a| m.max(a.abs()));
            let pda = f64::from(ev.status(k).unwrap().peak_deck_mps2);
            let e = (pda / pda_ref - 1.0).abs();
            worst_pda = worst_pda.max(e);
            assert!(
                e <= 1e-3,
                "{} f={f}: peak deck accel {pda} vs {pda_ref}",
                r.name
            );
        }
    }
    eprintln!("ground mode vs f64 deck, 44 records x 4 bridges: worst SI rel err {worst:.2e}, worst peak deck accel {worst_pda:.2e}");
}

/// p_f of the evaluator vs Φ((ln SI_f64 - ln α(f))/β(f)) with α, β interpolated in f64 from
/// the f64 table values: record r at frequency 0.5 + 0.125 (r mod 37) Hz (table entries and
/// midpoints), scaled to five SI levels around α.
#[test]
fn probability_within_0_001_of_f64_over_the_table_range() {
    let Some(recs) = records() else { return };
    let table = test_table();
    let mut worst = 0.0f64;
    for (ri, r) in recs.iter().enumerate() {
        let f = 0.5 + 0.125 * (ri % 37) as f64;
        // f64 α, β at f: linear interpolation between the neighbouring entries
        let j = (((f - 0.5) / 0.25).floor() as usize).min(17);
        let (f0, f1) = (0.5 + 0.25 * j as f64, 0.5 + 0.25 * (j + 1) as f64);
        let u = (f - f0) / (f1 - f0);
        let ((la0, b0), (la1, b1)) = (table_fn(f0), table_fn(f1));
        let (la, beta) = (la0 + u * (la1 - la0), b0 + u * (b1 - b0));
        let c1 = counts(&r.acc, 1.0);
        let q: Vec<f64> = c1.iter().map(|&s| f64::from(s) * LSB).collect();
        let si1 = si_from_sd(&reference_sd(r.rate_hz, &q, 0));
        for z in [-2.0, -1.0, 0.0, 1.0, 2.0] {
            let k = (la + beta * z).exp() / si1;
            let c = counts(&r.acc, k);
            let mut ev =
                Evaluator::<N, 1>::new(&config(r.rate_hz, Mode::Deck, [f]), &table).unwrap();
            let start = run(&mut ev, &c).expect("an event") as usize;
            let q: Vec<f64> = c.iter().map(|&s| f64::from(s) * LSB).collect();
            let si = si_from_sd(&reference_sd(r.rate_hz, &q, start));
            let want = normal_cdf((si.ln() - la) / beta);
            let got = ev.probability(0).unwrap();
            worst = worst.max((got - want).abs());
            assert!(
                (got - want).abs() <= firmware_core::fragility::PF_ABS_BOUND,
                "{} f={f} z={z}: p_f {got} vs {want}",
                r.name
            );
        }
    }
    eprintln!("p_f vs f64 over the table range: worst abs err {worst:.2e}");
}
