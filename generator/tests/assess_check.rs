//! The designer's check (`generator assess`) against hand computations, the
//! firmware and the bridge module.
//!
//! Every test here builds the fragility table it needs explicitly (`test_table`): lognormal
//! fits of made-up critical SI samples, baked with `bake::bake` and written with
//! `bake::write_table` into a temporary folder. Their numbers are test inputs, not campaign
//! results. Only `the_campaign_table_if_present` reads `tables/derailment_fragility.json`,
//! and it skips with a notice when that file is absent.

use crate::common;
use common::generator;

use std::path::{Path, PathBuf};

use generator::bridge::{self, BridgeProperties, Sdof};
use generator::campaign::bake::{self, BakedTable, TableHeader};
use generator::campaign::FrequencyStats;
use generator::fragility::{self, Estimator, Observation};
use generator::products::assess::{self, AssessError, BridgeInput, BridgeSpec, Verdict};
use generator::records::{self, synthetic, ComponentChoice, Record};

fn shared_dir() -> Option<PathBuf> {
    common::shared_dir("the real records")
}

fn temp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("assess-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Standard normal quantiles of (i + 0.5)/n (bisection on erfc): a fixed, symmetric "sample".
fn normal_scores(n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| {
            let p = (i as f64 + 0.5) / n as f64;
            let (mut lo, mut hi) = (-10.0, 10.0);
            for _ in 0..200 {
                let m = 0.5 * (lo + hi);
                if 0.5 * libm::erfc(-m / std::f64::consts::SQRT_2) < p {
                    lo = m;
                } else {
                    hi = m;
                }
            }
            0.5 * (lo + hi)
        })
        .collect()
}

/// Frequencies of the test table: 1.0..4.0 Hz step 0.25; 2.25 Hz has no fit (all censored).
const FREQS: [f64; 13] = [
    1.0, 1.25, 1.5, 1.75, 2.0, 2.25, 2.5, 2.75, 3.0, 3.25, 3.5, 3.75, 4.0,
];

/// Builds and writes a test table (made-up samples: ln SI_L,i = ln(0.08 + 0.04 f) +
/// (0.3 + 0.03 f) z_i + a frequency-dependent wiggle), returning its folder, the JSON mirror
/// and the firmware bytes.
fn test_table(name: &str) -> (PathBuf, BakedTable, Vec<u8>) {
    let z = normal_scores(22);
    let mut stats = Vec::new();
    for (k, &f) in FREQS.iter().enumerate() {
        let obs: Vec<Observation> = z
            .iter()
            .enumerate()
            .map(|(i, zi)| {
                let wiggle = 0.05 * ((i * 7 + k * 3) % 5) as f64 - 0.1;
                Observation {
                    value: ((0.08 + 0.04 * f).ln() + (0.3 + 0.03 * f) * zi + wiggle).exp(),
                    censored: (f - 2.25).abs() < 1e-9,
                }
            })
            .collect();
        let unc: Vec<f64> = obs
            .iter()
            .filter(|o| !o.censored)
            .map(|o| o.value)
            .collect();
        let moments = fragility::fit_moments(&obs).ok();
        let bootstrap =
            moments.map(|_| fragility::bootstrap(&obs, Estimator::Moments, 200, 0.9, 7));
        stats.push(FrequencyStats {
            freq_hz: f,
            n_records: obs.len(),
            n_censored: obs.len() - unc.len(),
            n_non_monotonic: 0,
            n_diverged: 0,
            mean_si_l: if unc.is_empty() {
                f64::NAN
            } else {
                unc.iter().sum::<f64>() / unc.len() as f64
            },
            cv: [0.0; 16],
            moments,
            mle: fragility::fit_mle(&obs).ok(),
            bootstrap,
        });
    }
    let (fx, fy): (Vec<f64>, Vec<f64>) = stats
        .iter()
        .filter(|s| s.moments.is_some())
        .map(|s| (s.freq_hz, s.mean_si_l))
        .unzip();
    let rule = fragility::fit_piecewise_linear(&fx, &fy, 3);
    let si_grid: Vec<f64> = (0..=60)
        .map(|k| 0.01 * 10f64.powf(k as f64 / 30.0))
        .collect();
    let header = TableHeader {
        vehicle: "test-vehicle".into(),
        track: "test-track".into(),
        speed_kmh: 300.0,
        wheel_lift_m: 0.028,
        ground_set: "test-set".into(),
        components: 1,
        bridge_damping: 0.05,
        pga_start: 1.0,
        pga_step: 0.1,
        pga_cap: 20.0,
        bisection_steps: 0,
        dt: 1e-4,
        estimator: Estimator::Moments,
        records_sha256: "00".repeat(32),
    };
    let names: Vec<String> = (1..=22).map(|i| format!("R{i}")).collect();
    let (bytes, json) = bake::bake(&header, &names, &stats, Some(&rule), &si_grid).unwrap();
    let dir = temp_dir(name);
    bake::write_table(&dir, &bytes, &json).unwrap();
    (dir, json, bytes)
}

fn table_path(dir: &Path) -> PathBuf {
    dir.join(format!("{}.json", bake::STEM))
}

fn phi(z: f64) -> f64 {
    0.5 * libm::erfc(-z / std::f64::consts::SQRT_2)
}

/// The device's number for a JSON value: the binary table stores `f32`.
fn device(x: f64) -> f64 {
    x as f32 as f64
}

/// ln alpha and beta at f by hand from the device's numbers: the two neighbouring entries,
/// linear weights.
fn by_hand(t: &BakedTable, f: f64) -> (f64, f64) {
    let e = &t.entries;
    let j = e.iter().position(|x| device(x.f_hz) >= f).unwrap();
    if (device(e[j].f_hz) - f).abs() < 1e-12 {
        return (device(e[j].ln_alpha), device(e[j].beta));
    }
    let (a, b) = (&e[j - 1], &e[j]);
    let u = (f - device(a.f_hz)) / (device(b.f_hz) - device(a.f_hz));
    (
        (1.0 - u) * device(a.ln_alpha) + u * device(b.ln_alpha),
        (1.0 - u) * device(a.beta) + u * device(b.beta),
    )
}

/// assess's p_f is the device's: at table frequencies the lognormal CDF by hand from the
/// alpha, beta the binary table holds; between them `firmware_core::Fragility` on that
/// table. The deck SI is placed near each alpha so that p_f is informative.
#[test]
fn p_f_is_the_devices_at_and_between_table_frequencies() {
    let (dir, _, bytes) = test_table("device");
    // read back through the public reader (checks the .drft twin too)
    let t = bake::read_table(&table_path(&dir)).unwrap();
    assert_eq!(t.frequencies_without_fit, vec![2.25]);
    let fw = firmware_core::Table::decode(&bytes).unwrap();
    let rec = synthetic::suite_motion(3);
    let node = |f: f64| fw.entries.iter().find(|e| f64::from(e.f_hz) == f);
    // first, inner and last nodes; between nodes, across the frequency without a fit
    for (f, c) in [
        (1.0, 1.3),
        (2.0, 0.8),
        (3.0, 1.1),
        (4.0, 1.2),
        (1.1, 1.3),
        (2.1, 0.9),
        (2.9, 1.0),
        (3.6, 1.2),
    ] {
        let si1 = assess::assess_bridge(&t, &BridgeInput::frequency(f), &rec, Some(1.0))
            .unwrap()
            .records[0]
            .deck
            .si;
        let fr = firmware_core::Fragility::at(&fw, f).unwrap();
        // the deck SI is linear in the PGA: SI = c alpha
        let pga = c * fr.ln_alpha.exp() / si1;
        let a = assess::assess_bridge(&t, &BridgeInput::frequency(f), &rec, Some(pga)).unwrap();
        let scaled = rec.scaled_to_pga(pga);
        let ims = bridge::ims16(&Sdof::from_frequency(f, 0.05), &scaled.acc, scaled.dt);
        let r = &a.records[0];
        assert_eq!(r.deck, ims.deck, "deck IMs are those of the bridge module");
        assert_eq!(r.ground, ims.ground);
        assert!((r.pga_mps2 - pga).abs() < 1e-12);
        let si = ims.deck.si;
        let expect = match node(f) {
            Some(e) => phi((si.ln() - f64::from(e.ln_alpha)) / f64::from(e.beta)),
            None => fr.probability(si),
        };
        if node(f).is_some() {
            assert!(
                (r.p_f - expect).abs() < 1e-14,
                "f {f}: {} vs {expect}",
                r.p_f
            );
        } else {
            assert_eq!(r.p_f, expect, "f {f}");
        }
        assert!(
            expect > 0.05 && expect < 0.95,
            "informative case: f {f} si {si} p {expect}"
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// Over a grid of frequencies and SI values the generator and the firmware give the same
/// p_f, bit for bit (one interpolation, the firmware's, on the binary's numbers).
#[test]
fn p_f_equals_the_firmware_for_the_same_table() {
    let (dir, t, bytes) = test_table("firmware");
    let fw = firmware_core::Table::decode(&bytes).unwrap();
    let mut differ = 0;
    for i in 0..=300 {
        let f = 1.0 + 3.0 * i as f64 / 300.0;
        let fit = assess::fit_at(&t, f).expect("inside");
        let fr = firmware_core::Fragility::at(&fw, f).expect("inside");
        for k in 0..=40 {
            let si = 0.02 * 10f64.powf(k as f64 / 20.0);
            if fit.p_f(si) != fr.probability(si) {
                differ += 1;
            }
        }
    }
    assert_eq!(
        differ, 0,
        "p_f values that differ from the firmware's of 301 x 41"
    );
    for f in [0.999, 4.001, f64::NAN] {
        assert!(assess::fit_at(&t, f).is_none());
        assert!(firmware_core::Fragility::at(&fw, f).is_err());
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_frequency_outside_the_table_is_an_error_never_extrapolated() {
    let (dir, t, _) = test_table("outside");
    let rec = synthetic::suite_motion(0);
    for f in [0.9, 4.2] {
        match assess::assess_bridge(&t, &BridgeInput::frequency(f), &rec, None) {
            Err(AssessError::FrequencyOutsideTable {
                f_hz, f_min, f_max, ..
            }) => {
                assert_eq!((f_hz, f_min, f_max), (f, 1.0, 4.0));
            }
            other => panic!("{other:?}"),
        }
    }
    // a 10 m pier of the Table 1 bridge is 8.7 Hz: outside, named in the message
    let mut b = BridgeInput::pier("table1", BridgeProperties::table1(), 10.0);
    b.name = Some("Short pier".into());
    b.row = Some(9);
    let e = assess::assess_bridge(&t, &b, &rec, None).unwrap_err();
    let msg = e.to_string();
    assert!(msg.contains("Short pier") && msg.contains("row 9"), "{msg}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn frequency_from_pier_properties_matches_the_bridge_module_and_the_formula() {
    let (dir, t, _) = test_table("pier");
    let p = BridgeProperties::table1();
    let rec = synthetic::suite_motion(5);
    let a =
        assess::assess_bridge(&t, &BridgeInput::pier("table1", p, 20.0), &rec, Some(2.0)).unwrap();
    let f = a.bridge.sdof.freq_hz;
    assert_eq!(f, Sdof::from_properties(&p, 20.0).freq_hz);
    // by hand: m_u = A rho L, m_p = A_p rho_p h, k = 3 E I / h^3 (docs/PARAMETERS.md section 8.1)
    let m_u = 10.82 * 2948.0 * 32.0;
    let m_p = 16.76 * 2702.0 * 20.0;
    let k = 3.0 * 33e9 * 34.64 / 20f64.powi(3);
    let f_hand = (k / (m_u + 0.3 * m_p)).sqrt() / (2.0 * std::f64::consts::PI);
    assert!((f - f_hand).abs() < 1e-12 * f_hand, "{f} vs {f_hand}");
    assert!(
        (f - 2.90).abs() < 0.01,
        "docs/PARAMETERS.md section 8.1: 2.90 Hz at 20 m, got {f}"
    );
    // the same bridge given by its frequency gives the same answer
    let b = assess::assess_bridge(&t, &BridgeInput::frequency(f), &rec, Some(2.0)).unwrap();
    assert_eq!(a.records[0].p_f, b.records[0].p_f);
    assert!(matches!(
        a.bridge.source,
        assess::FrequencySource::PierProperties { .. }
    ));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_band_is_interpolated_in_log_si_and_in_f() {
    let (dir, t, _) = test_table("band");
    let g = &t.si_grid_m;
    let at = |f: f64, si: f64| {
        let fit = assess::fit_at(&t, f).unwrap();
        assess::band_at(&t, &fit, si)
    };
    let e3 = t.entries.iter().position(|e| e.f_hz == 3.0).unwrap();
    let b3 = t.entries[e3].p_f_band.as_ref().unwrap();
    let b325 = t.entries[e3 + 1].p_f_band.as_ref().unwrap();
    // on a grid point at a table frequency: the stored band
    assert_eq!(at(3.0, g[20]).unwrap(), b3[20]);
    // geometric midpoint of two grid points: the average of their bands
    let mid = (g[20] * g[21]).sqrt();
    let m = at(3.0, mid).unwrap();
    for s in 0..2 {
        assert!((m[s] - 0.5 * (b3[20][s] + b3[21][s])).abs() < 1e-12);
    }
    // halfway between 3.0 and 3.25 Hz on a grid point: the average of the two entries
    let h = at(3.125, g[30]).unwrap();
    for s in 0..2 {
        assert!((h[s] - 0.5 * (b3[30][s] + b325[30][s])).abs() < 1e-12);
    }
    // outside the grid: no band (not extrapolated)
    assert!(at(3.0, 0.5 * g[0]).is_none());
    assert!(at(3.0, 2.0 * g[g.len() - 1]).is_none());
    // the bootstrap band brackets the point estimate near the median
    let fit = assess::fit_at(&t, 3.0).unwrap();
    let b = assess::band_at(&t, &fit, fit.alpha_m).unwrap();
    assert!(b[0] < 0.5 && b[1] > 0.5, "{b:?}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_simplified_rule_says_may_derail_at_and_above_si_l() {
    let (dir, t, _) = test_table("rule");
    let rec = synthetic::suite_motion(7);
    let f = 2.6;
    let si_l = t.mean_si_rule.as_ref().unwrap().eval(f);
    let si1 = assess::assess_bridge(&t, &BridgeInput::frequency(f), &rec, Some(1.0))
        .unwrap()
        .records[0]
        .deck
        .si;
    // the deck SI is linear in the PGA: put it 1 % above and below SI_L
    for (c, want) in [(1.01, Verdict::MayDerail), (0.99, Verdict::Safe)] {
        let pga = c * si_l / si1;
        let a = assess::assess_bridge(&t, &BridgeInput::frequency(f), &rec, Some(pga)).unwrap();
        assert!((a.records[0].deck.si / si_l - c).abs() < 1e-9);
        assert_eq!(a.verdict, Some(want));
        assert_eq!(a.records[0].verdict, Some(want));
        assert_eq!(a.rule_si_l_m, Some(si_l));
    }
    // interpolation across 2.25 Hz (no fit there) is flagged
    let a = assess::assess_bridge(&t, &BridgeInput::frequency(2.1), &rec, None).unwrap();
    assert!(
        a.notes.iter().any(|n| n.contains("without a fit")),
        "{:?}",
        a.notes
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn several_records_give_each_p_f_and_their_mean() {
    let (dir, t, _) = test_table("records");
    let recs: Vec<Record> = (0..4).map(synthetic::suite_motion).collect();
    let b = BridgeInput::frequency(1.9);
    let all = assess::assess_records(&t, &b, &recs, Some(3.0)).unwrap();
    assert_eq!(all.records.len(), 4);
    let mut sum = 0.0;
    for (r, one) in recs.iter().zip(&all.records) {
        let single = assess::assess_bridge(&t, &b, r, Some(3.0)).unwrap();
        assert_eq!(single.records[0].p_f, one.p_f);
        sum += one.p_f;
    }
    assert!((all.mean_p_f - sum / 4.0).abs() < 1e-15);
    let n = all
        .records
        .iter()
        .filter(|r| r.deck.si >= all.rule_si_l_m.unwrap())
        .count();
    assert_eq!(all.n_may_derail, n);
    assert!(matches!(
        assess::assess_records(&t, &b, &[], None),
        Err(AssessError::NoRecords)
    ));
    let _ = std::fs::remove_dir_all(&dir);
}

fn example_line() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("data/lines/example_line.csv")
}

#[test]
fn a_line_csv_round_trips() {
    let line = assess::read_line_csv(&example_line()).unwrap();
    assert_eq!(line.len(), 7);
    assert_eq!(line[3].name.as_deref(), Some("Viaduct D, valley"));
    assert_eq!(line[3].chainage_km, Some(27.5));
    assert!(matches!(line[1].spec, BridgeSpec::Frequency { f_hz } if f_hz == 2.4));
    assert!(
        matches!(&line[2].spec, BridgeSpec::Pier { sections, pier_height_m, .. } if sections == "table1" && *pier_height_m == 20.0)
    );
    assert_eq!(line[5].zeta, Some(0.05));
    let text = assess::write_line_csv(&line);
    let back = assess::parse_line_csv(&text, Path::new("written.csv")).unwrap();
    let strip = |v: &[BridgeInput]| -> Vec<BridgeInput> {
        v.iter()
            .cloned()
            .map(|mut b| {
                b.row = None;
                b
            })
            .collect()
    };
    assert_eq!(strip(&back), strip(&line));
    assert_eq!(assess::write_line_csv(&back), text);
}

#[test]
fn bad_line_input_names_the_row_or_column() {
    let p = Path::new("bad.csv");
    let e = assess::parse_line_csv("name,chainage_km,freq_hz,height\nA,1,2,\n", p).unwrap_err();
    assert!(
        matches!(&e, AssessError::UnknownColumn { column, row: 1, .. } if column == "height"),
        "{e}"
    );
    let text = "# comment\nname,chainage_km,freq_hz,pier_height_m\nA,1,2,\nB,2,2.5,20\n";
    let e = assess::parse_line_csv(text, p).unwrap_err();
    assert!(matches!(e, AssessError::LineRow { row: 4, .. }), "{e}");
    assert!(e.to_string().contains("`B`"), "{e}");
    let e = assess::parse_line_csv("name,chainage_km,freq_hz\nA,x,2\n", p).unwrap_err();
    assert!(matches!(e, AssessError::LineRow { row: 2, .. }), "{e}");
    let e = assess::parse_line_csv("name,chainage_km,pier_height_m,sections\nA,1,20,nope\n", p)
        .unwrap_err();
    assert!(e.to_string().contains("nope"), "{e}");
    // a row whose frequency is outside the table fails the line with that bridge named
    let (dir, t, _) = test_table("badline");
    let line =
        assess::parse_line_csv("name,chainage_km,freq_hz\nOK,1,2\nStiff,2,6.5\n", p).unwrap();
    let e = assess::assess_line(&t, &line, &[synthetic::suite_motion(1)], None).unwrap_err();
    let msg = e.to_string();
    assert!(
        msg.contains("Stiff") && msg.contains("row 3") && msg.contains("6.5"),
        "{msg}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_line_is_sorted_by_p_f_and_plotted() {
    let (dir, t, _) = test_table("line");
    let line = assess::read_line_csv(&example_line()).unwrap();
    let recs = [synthetic::suite_motion(2), synthetic::suite_motion(9)];
    let a = assess::assess_line(&t, &line, &recs, Some(2.5)).unwrap();
    assert_eq!(a.bridges.len(), line.len());
    assert!(a.bridges.windows(2).all(|w| w[0].mean_p_f >= w[1].mean_p_f));
    // each bridge equals its own assessment
    for b in &a.bridges {
        let src = line.iter().find(|x| x.name == b.name).unwrap();
        let own = assess::assess_records(&t, src, &recs, Some(2.5)).unwrap();
        assert_eq!(own.mean_p_f, b.mean_p_f);
    }
    let csv = assess::line_result_csv(&a);
    assert_eq!(csv.lines().count(), line.len() + 1);
    let svg = dir.join("line.svg");
    assess::plot_line(&svg, &t, &a).unwrap();
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(text.starts_with("<svg") && text.contains("Viaduct C"));
    assert!(matches!(
        assess::plot_line(&dir.join("line.png"), &t, &a),
        Err(AssessError::Plot(_))
    ));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_command_prints_json_and_draws_the_cloud_map() {
    let (dir, t, _) = test_table("cli");
    let tp = table_path(&dir);
    let svg = dir.join("one.svg");
    let (ok, out, err) = generator(&[
        "assess",
        "--bridge-freq",
        "2.9",
        "--record",
        "suite:4",
        "--pga",
        "2",
        "--table",
        tp.to_str().unwrap(),
        "--plot",
        svg.to_str().unwrap(),
        "--json",
    ]);
    assert!(ok, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let lib = assess::assess_bridge(
        &t,
        &BridgeInput::frequency(2.9),
        &synthetic::suite_motion(3),
        Some(2.0),
    )
    .unwrap();
    let p = v["bridge"]["records"][0]["p_f"].as_f64().unwrap();
    assert_eq!(p, lib.records[0].p_f);
    assert_eq!(
        v["bridge"]["records"][0]["deck"]["si"].as_f64().unwrap(),
        lib.records[0].deck.si
    );
    assert!(std::fs::read_to_string(&svg).unwrap().starts_with("<svg"));
    // the text form names frequency, p_f and verdict; pier-height input
    let (ok, out, err) = generator(&[
        "assess",
        "--pier-height",
        "20",
        "--record",
        "suite:4",
        "--table",
        tp.to_str().unwrap(),
        "--no-plot",
    ]);
    assert!(ok, "{err}");
    assert!(
        out.contains("from pier height 20 m") && out.contains("p_f =") && out.contains("verdict")
    );
    // line mode with the result CSV
    let csv = dir.join("line.csv");
    let (ok, out, err) = generator(&[
        "assess",
        "--line",
        example_line().to_str().unwrap(),
        "--record",
        "suite:2",
        "--pga",
        "3",
        "--table",
        tp.to_str().unwrap(),
        "--plot",
        dir.join("line.svg").to_str().unwrap(),
        "--csv",
        csv.to_str().unwrap(),
    ]);
    assert!(ok, "{err}");
    assert!(out.contains("Viaduct A (river)"));
    assert_eq!(std::fs::read_to_string(&csv).unwrap().lines().count(), 8);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_command_names_a_bad_record_and_an_outside_frequency() {
    let (dir, _, _) = test_table("clierr");
    let tp = table_path(&dir);
    let bad = dir.join("broken_record.at2");
    std::fs::write(
        &bad,
        "PEER NGA STRONG MOTION DATABASE RECORD\nx\ny\nNPTS=  10, DT= 0.01 SEC\n0.1 0.2\n",
    )
    .unwrap();
    let (ok, _, err) = generator(&[
        "assess",
        "--bridge-freq",
        "2",
        "--record",
        bad.to_str().unwrap(),
        "--table",
        tp.to_str().unwrap(),
        "--no-plot",
    ]);
    assert!(!ok);
    assert!(err.contains("broken_record.at2"), "{err}");
    let (ok, _, err) = generator(&[
        "assess",
        "--bridge-freq",
        "7",
        "--record",
        "suite:1",
        "--table",
        tp.to_str().unwrap(),
        "--no-plot",
    ]);
    assert!(!ok);
    assert!(
        err.contains("outside the table") && err.contains("never extrapolated"),
        "{err}"
    );
    let (ok, _, err) = generator(&[
        "assess",
        "--bridge-freq",
        "2",
        "--record",
        "suite:1",
        "--table",
        dir.join("missing.json").to_str().unwrap(),
    ]);
    assert!(!ok && err.contains("missing.json"), "{err}");
    // a bridge and a motion are both required, one bridge form at a time
    assert!(!generator(&["assess", "--record", "suite:1"]).0);
    assert!(!generator(&["assess", "--bridge-freq", "2"]).0);
    assert!(
        !generator(&[
            "assess",
            "--bridge-freq",
            "2",
            "--pier-height",
            "20",
            "--record",
            "suite:1"
        ])
        .0
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn real_records_design_set_scaled_to_a_design_pga() {
    let Some(shared) = shared_dir() else { return };
    let (dir, t, _) = test_table("fema");
    let recs = records::read_folder(
        &shared.join("records/fema-p695-far-field"),
        ComponentChoice::First,
    )
    .unwrap();
    assert_eq!(recs.len(), 22);
    let f = 2.9;
    let a = assess::assess_records(&t, &BridgeInput::frequency(f), &recs, Some(3.0)).unwrap();
    let (la, b) = by_hand(&t, f);
    let mut sum = 0.0;
    for (r, res) in recs.iter().zip(&a.records) {
        let s = r.scaled_to_pga(3.0);
        let si = bridge::ims16(&Sdof::from_frequency(f, 0.05), &s.acc, s.dt)
            .deck
            .si;
        let want = phi((si.ln() - la) / b);
        assert!((res.p_f - want).abs() < 1e-12, "{}", r.name);
        sum += want;
    }
    assert!((a.mean_p_f - sum / 22.0).abs() < 1e-12);
    // the command through the MANIFEST gives the same set and the same mean
    let manifest = shared.join("records/fema-p695-far-field/MANIFEST.csv");
    let tp = table_path(&dir);
    let (ok, out, err) = generator(&[
        "assess",
        "--bridge-freq",
        "2.9",
        "--records",
        manifest.to_str().unwrap(),
        "--pga",
        "3",
        "--table",
        tp.to_str().unwrap(),
        "--no-plot",
        "--json",
    ]);
    assert!(ok, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["bridge"]["records"].as_array().unwrap().len(), 22);
    assert_eq!(v["bridge"]["mean_p_f"].as_f64().unwrap(), a.mean_p_f);
    let svg = dir.join("fema.svg");
    assess::plot_bridge(&svg, &t, &a).unwrap();
    assert!(std::fs::read_to_string(&svg).unwrap().starts_with("<svg"));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_campaign_table_if_present() {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../tables/derailment_fragility.json");
    if !p.is_file() {
        eprintln!(
            "notice: {} not found (no campaign table yet); skipping",
            p.display()
        );
        return;
    }
    let t = bake::read_table(&p).unwrap();
    assess::validate_table(&t).unwrap();
    let f = 0.5 * (t.entries[0].f_hz + t.entries[t.entries.len() - 1].f_hz);
    let a = assess::assess_bridge(
        &t,
        &BridgeInput::frequency(f),
        &synthetic::suite_motion(0),
        Some(3.0),
    )
    .unwrap();
    let (la, b) = by_hand(&t, f);
    let want = phi((a.records[0].deck.si.ln() - la) / b);
    assert!((a.records[0].p_f - want).abs() < 1e-12);
}
