//! Any bytes as a campaign checkpoint, read as a resume or a merge reads it (checksums, the
//! IDA consistency check of each pair): an error naming a line or verified pairs, never a
//! panic. Every accepted pair passes the check.
#![no_main]

use generator::campaign::{PairKey, PairResult};
use generator::campaign::checkpoint::entries_from_bytes;
use generator::campaign::ida::IdaSettings;
use libfuzzer_sys::fuzz_target;
use std::collections::BTreeMap;
use std::path::Path;

/// The settings hash the seeds were written with.
const HASH: &str = "fuzz";

fuzz_target!(|data: &[u8]| {
    let ida = IdaSettings::default();
    let check = |_: &PairKey, r: &PairResult| r.check(&ida, 0.028);
    let got: Result<BTreeMap<PairKey, PairResult>, _> =
        entries_from_bytes(Path::new("checkpoint.jsonl"), data, HASH, &check);
    if let Ok(m) = got {
        for r in m.values() {
            assert!(r.check(&ida, 0.028).is_ok());
        }
    }
});
