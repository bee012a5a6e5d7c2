//! Any text through the PEER `.AT2` reader: an error naming a line, or a record within the
//! bounds (time step, duration, finite accelerations of at most 100 g); never a panic, and a
//! header count never sizes an allocation.
#![no_main]

#[path = "bounds.rs"]
mod bounds;

use libfuzzer_sys::fuzz_target;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    if let Ok(r) = generator::records::at2::parse(Path::new("fuzz.AT2"), &text) {
        bounds::check(&r, 1.0);
    }
});
