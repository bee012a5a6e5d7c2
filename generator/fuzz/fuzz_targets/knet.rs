//! Any text through the K-NET / KiK-net ASCII reader: an error or a record within the bounds,
//! never a panic.
#![no_main]

#[path = "bounds.rs"]
mod bounds;

use libfuzzer_sys::fuzz_target;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    if let Ok(r) = generator::records::knet::parse(Path::new("fuzz.NS"), &text) {
        bounds::check(&r, 2.0);
    }
});
