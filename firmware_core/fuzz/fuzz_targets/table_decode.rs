//! Any bytes into `Table::decode`: an error value or a valid table, never a panic; an accepted
//! table encodes, and its encoding decodes and encodes to the same bytes.
#![no_main]

use firmware_core::table::{Table, MAX_TABLE_BYTES};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(t) = Table::decode(data) {
        assert!(t.validate().is_ok());
        let mut out = [0u8; MAX_TABLE_BYTES];
        let n = t.encode(&mut out).expect("an accepted table encodes");
        let again = Table::decode(&out[..n]).expect("an encoded table decodes");
        let mut out2 = [0u8; MAX_TABLE_BYTES];
        let n2 = again.encode(&mut out2).expect("it encodes again");
        assert_eq!(
            &out[..n],
            &out2[..n2],
            "encode, decode, encode changed the bytes"
        );
    }
});
