//! The committed tables: `tables/derailment_fragility.drft` decodes in firmware_core, and its
//! header, frequency grid and record hash agree with the generator's JSON mirror
//! (`derailment_fragility.json`, read with `generator::campaign::bake::read_table`), the CSV mirror's
//! frequency column and `tables/manifest.json`. Skipped with a notice until the campaign has baked the table.

use std::path::PathBuf;

use firmware_core::table::{FitMethod, Table};
use generator::fragility::Estimator;

use super::e2e_common::baked_table_path;

fn hex(b: &[u8]) -> String {
    b.iter().map(|x| format!("{x:02x}")).collect()
}

#[test]
fn committed_table_decodes_and_agrees_with_its_json_mirror_and_manifest() {
    let p = baked_table_path();
    if !p.is_file() {
        eprintln!("notice: tables/derailment_fragility.drft not baked yet; skipping the committed-table test");
        return;
    }
    let bytes = std::fs::read(&p).unwrap();
    let t = Table::decode(&bytes).unwrap_or_else(|e| panic!("firmware_core refuses it: {e}"));
    let dir: PathBuf = p.parent().unwrap().to_path_buf();
    let j = generator::campaign::bake::read_table(&dir.join("derailment_fragility.json"))
        .unwrap_or_else(|e| panic!("JSON mirror: {e}"));
    // header
    let h = &j.header;
    assert_eq!(h.vehicle, t.vehicle.as_str());
    assert_eq!(h.track, t.track.as_str());
    assert_eq!(h.ground_set, t.campaign.ground_set.as_str());
    assert_eq!(h.speed_kmh as f32, t.speed_kmh);
    assert_eq!(h.wheel_lift_m as f32, t.wheel_lift_m);
    assert_eq!(h.components, t.campaign.components);
    assert_eq!(h.bridge_damping as f32, t.campaign.bridge_damping);
    assert_eq!(h.pga_start as f32, t.campaign.pga_start_mps2);
    assert_eq!(h.pga_step as f32, t.campaign.pga_step_mps2);
    assert_eq!(h.pga_cap as f32, t.campaign.pga_cap_mps2);
    assert_eq!(h.bisection_steps, t.campaign.bisection_steps);
    assert_eq!(h.dt as f32, t.campaign.dt_s);
    let fit = match h.estimator {
        Estimator::Moments => FitMethod::Moments,
        Estimator::MaxLikelihood => FitMethod::CensoredMle,
    };
    assert_eq!(fit, t.campaign.fit);
    let sha = hex(&t.records_sha256);
    assert_eq!(h.records_sha256.to_ascii_lowercase(), sha);
    // frequency grid and parameters, entry by entry (f32 in the binary)
    assert_eq!(j.entries.len(), t.entries.len(), "number of frequencies");
    for (je, te) in j.entries.iter().zip(&t.entries) {
        assert_eq!(je.f_hz as f32, te.f_hz);
        assert_eq!(je.ln_alpha as f32, te.ln_alpha);
        assert_eq!(je.beta as f32, te.beta);
        assert_eq!(je.n_records, usize::from(te.n_records));
        assert_eq!(je.n_censored, usize::from(te.n_censored));
        assert_eq!(je.mean_si_l_m as f32, te.mean_si_l_m);
    }
    let crc = u32::from_le_bytes(bytes[bytes.len() - 4..].try_into().unwrap());
    assert_eq!(j.binary_crc32, format!("{crc:08x}"));
    // the CSV mirror has the same frequency grid
    let cp = dir.join("derailment_fragility.csv");
    let csv = std::fs::read_to_string(&cp).unwrap_or_else(|e| panic!("{}: {e}", cp.display()));
    let mut lines = csv.lines();
    assert!(lines.next().unwrap_or("").starts_with("f_hz,ln_alpha,beta"));
    let f_csv: Vec<f32> = lines
        .filter(|l| !l.trim().is_empty())
        .map(|l| l.split(',').next().unwrap().trim().parse::<f64>().unwrap() as f32)
        .collect();
    let f_bin: Vec<f32> = t.entries.iter().map(|e| e.f_hz).collect();
    assert_eq!(f_csv, f_bin, "CSV frequency grid");
    // the manifest names the same record hash
    let mp = dir.join("manifest.json");
    let m: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(&mp).unwrap_or_else(|e| panic!("{}: {e}", mp.display())),
    )
    .unwrap();
    assert_eq!(
        m["records_sha256"].as_str().map(str::to_ascii_lowercase),
        Some(sha),
        "manifest.json records_sha256"
    );
}
