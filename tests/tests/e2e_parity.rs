//! Parity: every record of `../shared/records/` (FEMA P695 far field in both formats, and the
//! extra motions, every component) through firmware_core, against the generator's float64
//! values: the 241-period SI of `generator::spectra::si` and p_f = Φ((ln SI - ln α)/β).
//!
//! * Deck mode: the generator's absolute deck acceleration (`generator::bridge::deck_motion`)
//!   is the sensor signal.
//! * Ground mode: the ground acceleration is the sensor signal and the evaluator's fixed-point
//!   bridge filters make the deck motion of 4 bridges.
//!
//! Each record runs at its own sample rate (50..256 Hz), scaled so that the generator's deck SI
//! is α(f) exp(β z), z = -1, 0, 1 in turn, where p_f is most sensitive. The sensor: 1e-5 m/s²
//! per count, full scale 2^24 counts (±168 m/s²; nothing clips).
//!
//! Bounds, all stated by firmware_core: SI within `(1 + GRID_REL_BOUND)(1 + e) - 1` of the
//! 241-period float64 SI, with `e` = `SI_FIXED_POINT_REL_BOUND` (deck mode) or the 0.2 % of the
//! ground-mode test (evaluator and `firmware_records`); p_f within `φ(0) ln(1 + bound) / β +
//! PF_ABS_BOUND` (the slope of Φ is at most φ(0) = 0.3989).

use firmware_core::fragility::PF_ABS_BOUND;
use firmware_core::spectrum::{GRID_REL_BOUND, SI_FIXED_POINT_REL_BOUND};
use firmware_core::{Config, Evaluator, Mode, DEFAULT_PERIODS};
use generator::bridge::{deck_motion, Sdof};
use generator::spectra;

use super::e2e_common::{all_records, inside, ln_alpha_beta, phi, table};

const N: usize = DEFAULT_PERIODS;
const LSB: f64 = 1e-5;
const FULL_SCALE: i32 = 1 << 24;
/// The ground-mode SI bound of firmware_core's tests (evaluator, `firmware_records`): 0.2 %.
const GROUND_FIXED_POINT_REL_BOUND: f64 = 2e-3;
const PHI0: f64 = 0.398_942_280_401_432_7;

fn config<const B: usize>(rate_hz: f64, mode: Mode, freqs: [f64; B]) -> Config<B> {
    workspace_tests::replay_config(rate_hz, mode, freqs, LSB, FULL_SCALE, 10.0)
}

fn counts(acc: &[f64]) -> Vec<i32> {
    acc.iter()
        .map(|a| {
            let c = (a / LSB).round();
            assert!(c.abs() < f64::from(FULL_SCALE), "signal clips: {a} m/s²");
            c as i32
        })
        .collect()
}

fn run<const B: usize>(ev: &mut Evaluator<N, B>, c: &[i32]) {
    for &s in c {
        ev.push(s);
        while ev.next_message().is_some() {}
    }
}

#[test]
fn every_record_deck_and_ground_mode_si_and_pf_within_the_stated_bounds_of_the_generator_f64() {
    let Some(recs) = all_records() else { return };
    let (t, real) = table();
    let deck_freqs = inside(&t, &[0.5, 1.0, 2.0, 2.9, 3.5, 5.0]);
    let ground_freqs: [f64; 4] = inside(&t, &[0.5, 1.5, 2.9, 5.0]).try_into().unwrap();
    let b_deck = (1.0 + GRID_REL_BOUND) * (1.0 + SI_FIXED_POINT_REL_BOUND) - 1.0;
    let b_ground = (1.0 + GRID_REL_BOUND) * (1.0 + GROUND_FIXED_POINT_REL_BOUND) - 1.0;
    let (mut worst_si_deck, mut worst_si_ground, mut worst_pf) = (0.0f64, 0.0f64, 0.0f64);
    let mut mean_signed = 0.0;
    for (i, r) in recs.iter().enumerate() {
        let rate = 1.0 / r.dt;
        let z = [-1.0, 0.0, 1.0][i % 3];
        // deck mode
        let f = deck_freqs[i % deck_freqs.len()];
        let (la, beta) = ln_alpha_beta(&t, f);
        let deck = deck_motion(&Sdof::from_frequency(f, 0.05), &r.acc, r.dt).lateral_acc;
        let k = (la + beta * z).exp() / spectra::si(&deck, r.dt, 0.05);
        let deck: Vec<f64> = deck.iter().map(|a| a * k).collect();
        let si_gen = spectra::si(&deck, r.dt, 0.05);
        let mut ev = Evaluator::<N, 1>::new(&config(rate, Mode::Deck, [f]), &t)
            .unwrap_or_else(|e| panic!("{}: {e}", r.name));
        run(&mut ev, &counts(&deck));
        let si = ev.si_m(0).unwrap();
        let e = si / si_gen - 1.0;
        mean_signed += e;
        worst_si_deck = worst_si_deck.max(e.abs());
        assert!(
            e.abs() <= b_deck,
            "{} deck f={f}: SI {si} vs {si_gen}",
            r.name
        );
        let p_gen = phi((si_gen.ln() - la) / beta);
        let p = ev.probability(0).unwrap();
        let pb = PHI0 * (1.0 + b_deck).ln() / beta + PF_ABS_BOUND;
        worst_pf = worst_pf.max((p - p_gen).abs());
        assert!(
            (p - p_gen).abs() <= pb,
            "{} deck f={f}: p_f {p} vs {p_gen} (bound {pb})",
            r.name
        );
        // ground mode, 4 bridges; scaled for the third bridge
        let (la3, b3) = ln_alpha_beta(&t, ground_freqs[2]);
        let d3 = deck_motion(&Sdof::from_frequency(ground_freqs[2], 0.05), &r.acc, r.dt);
        let k = (la3 + b3 * z).exp() / spectra::si(&d3.lateral_acc, r.dt, 0.05);
        let ground: Vec<f64> = r.acc.iter().map(|a| a * k).collect();
        let mut ev = Evaluator::<N, 4>::new(&config(rate, Mode::Ground, ground_freqs), &t)
            .unwrap_or_else(|e| panic!("{}: {e}", r.name));
        run(&mut ev, &counts(&ground));
        for (ch, &f) in ground_freqs.iter().enumerate() {
            let d = deck_motion(&Sdof::from_frequency(f, 0.05), &ground, r.dt).lateral_acc;
            let si_gen = spectra::si(&d, r.dt, 0.05);
            let si = ev.si_m(ch).unwrap();
            let e = si / si_gen - 1.0;
            worst_si_ground = worst_si_ground.max(e.abs());
            assert!(
                e.abs() <= b_ground,
                "{} ground f={f}: SI {si} vs {si_gen}",
                r.name
            );
            let (la, beta) = ln_alpha_beta(&t, f);
            let p_gen = phi((si_gen.ln() - la) / beta);
            let p = ev.probability(ch).unwrap();
            let pb = PHI0 * (1.0 + b_ground).ln() / beta + PF_ABS_BOUND;
            worst_pf = worst_pf.max((p - p_gen).abs());
            assert!(
                (p - p_gen).abs() <= pb,
                "{} ground f={f}: p_f {p} vs {p_gen}",
                r.name
            );
        }
    }
    eprintln!(
        "parity on {} components ({} table): worst |SI/SI_gen - 1| deck {:.3} % (bound {:.2} %, mean signed {:+.3} %), \
         ground {:.3} % (bound {:.2} %); worst |p_f - p_f,gen| {:.4}",
        recs.len(),
        if real { "baked" } else { "TEST (invented)" },
        100.0 * worst_si_deck,
        100.0 * b_deck,
        100.0 * mean_signed / recs.len() as f64,
        100.0 * worst_si_ground,
        100.0 * b_ground,
        worst_pf
    );
}
