//! Helpers shared by the workspace tests: locating `../shared` and skipping politely without it.
use std::path::PathBuf;

use firmware_core::{BridgeSpec, Config, Mode};

/// The `shared/` folder beside the checkout, if present.
///
/// In CI (`CI=true`) a missing folder is a hard failure; elsewhere it returns `None`
/// and the caller prints a skip notice.
pub fn shared_dir() -> Option<PathBuf> {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("..")
        .join("..")
        .join("shared");
    if root.is_dir() {
        return Some(root);
    }
    if std::env::var("CI").map(|v| v == "true").unwrap_or(false) {
        panic!(
            "CI=true but the shared data folder {} is missing",
            root.display()
        );
    }
    eprintln!("notice: ../shared not found; skipping a test that needs the real records");
    None
}

/// The FEMA P695 far-field component files (`.AT2` and `.txt`), sorted by name, so that the two
/// components of a station sit next to each other; `None` (skip) without `../shared`.
pub fn fema_component_files() -> Option<Vec<PathBuf>> {
    let dir = shared_dir()?.join("records").join("fema-p695-far-field");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| {
            matches!(
                p.extension().and_then(|x| x.to_str()),
                Some("AT2") | Some("txt")
            )
        })
        .collect();
    files.sort();
    Some(files)
}

/// The firmware configuration of the record-replay tests: bridges of 5 % damping at `freqs`,
/// caution at p_f 0.1 and stop at 0.5, and a detector that opens an event at the first count
/// (`lsb_mps2`), never closes it within a record and whose stuck and frozen-sensor window (1e5 s) is longer than
/// any record; the offset
/// tracker accepts offsets up to `offset_limit_mps2`.
pub fn replay_config<const B: usize>(
    rate_hz: f64,
    mode: Mode,
    freqs: [f64; B],
    lsb_mps2: f64,
    full_scale_counts: i32,
    offset_limit_mps2: f64,
) -> Config<B> {
    let bridges = freqs.map(|f| BridgeSpec {
        freq_hz: f,
        damping: 0.05,
    });
    let mut c = Config::new(mode, rate_hz, lsb_mps2, full_scale_counts, bridges);
    c.detector.trigger_mps2 = lsb_mps2;
    c.detector.quiet_s = 1e5;
    c.detector.stuck_s = 1e5;
    c.detector.offset_limit_mps2 = offset_limit_mps2;
    c
}
