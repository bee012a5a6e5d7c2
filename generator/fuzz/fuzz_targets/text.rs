//! Any text through the plain-text readers: two-column (unit from the header, or declared g),
//! single-column at a declared dt, and the `ELCENTRO.DAT` layout; the first byte picks the
//! reader. Errors or records within the bounds, never a panic.
#![no_main]

#[path = "bounds.rs"]
mod bounds;

use generator::records::{text, Unit};
use libfuzzer_sys::fuzz_target;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    let Some((&pick, rest)) = data.split_first() else {
        return;
    };
    let t = String::from_utf8_lossy(rest);
    let p = Path::new("fuzz.txt");
    let r = match pick % 4 {
        0 => text::parse_two_column(p, &t, None, None),
        1 => text::parse_two_column(p, &t, Some(Unit::G), None),
        2 => text::parse_single_column(p, &t, Unit::Gal, 0.005, usize::from(pick >> 4)),
        _ => text::parse_elcentro_dat(p, &t),
    };
    if let Ok(r) = r {
        bounds::check(&r, 1.0);
    }
});
