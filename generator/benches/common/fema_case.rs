//! The FEMA P695 far-field records beside the workspace and the vehicle benchmark case made
//! from them, shared by the `vehicle` bench and the `rtf` and `perf_check` examples (included
//! with `#[path]`; each uses what it needs).
#![allow(dead_code)]

use generator::bridge::deck::DeckMotion;
use generator::bridge::{deck_motion, Sdof};
use generator::records::{self, ComponentChoice};
use std::path::{Path, PathBuf};

/// `../shared/records/fema-p695-far-field` beside the workspace, if it is there.
pub fn fema_dir() -> Option<PathBuf> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("..")
        .join("..")
        .join("shared")
        .join("records")
        .join("fema-p695-far-field");
    dir.is_dir().then_some(dir)
}

/// The records folder and the number of rounds of a timing example (its first argument, default
/// 3, at least 1). `None` after a notice when the records are not there; a bad count prints the
/// usage of `program` and exits with code 2.
pub fn timing_args(program: &str) -> Option<(PathBuf, usize)> {
    let Some(dir) = fema_dir() else {
        eprintln!("notice: ../shared/records/fema-p695-far-field not found; nothing to time");
        return None;
    };
    let n: usize = match std::env::args().nth(1).map(|s| s.parse()) {
        None => 3,
        Some(Ok(n)) if n > 0 => n,
        Some(_) => {
            eprintln!("usage: {program} [N]   (N rounds, at least 1)");
            std::process::exit(2);
        }
    };
    Some((dir, n))
}

/// The benchmark case's deck motion and the record's name: the first component of record 1 in
/// `dir`, scaled to PGA 1 m/s² and then by 2 (as the campaign does), through the campaign's 2 Hz, 5 % SDOF bridge. Errors name the
/// file (or the folder without records).
pub fn fema1_deck(dir: &Path) -> Result<(String, DeckMotion), String> {
    let recs = records::read_folder(dir, ComponentChoice::First).map_err(|e| e.to_string())?;
    let Some(r) = recs.first() else {
        return Err(format!("{}: no records", dir.display()));
    };
    let r = r.scaled_to_pga(1.0);
    let acc: Vec<f64> = r.acc.iter().map(|a| a * 2.0).collect();
    let deck = deck_motion(&Sdof::from_frequency(2.0, 0.05), &acc, r.dt);
    Ok((r.name.clone(), deck))
}
