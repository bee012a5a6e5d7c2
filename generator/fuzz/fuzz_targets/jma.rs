//! Any bytes through the JMA CSV reader (Shift_JIS decoding included): an error or records
//! within the bounds, never a panic.
#![no_main]

#[path = "bounds.rs"]
mod bounds;

use libfuzzer_sys::fuzz_target;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    if let Ok(all) = generator::records::jma::parse(Path::new("fuzz.csv"), data) {
        assert!(!all.is_empty());
        for r in &all {
            bounds::check(r, 1.0);
        }
    }
});
