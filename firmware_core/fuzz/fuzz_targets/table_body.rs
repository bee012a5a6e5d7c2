//! Any bytes as the body of a table with a correct header and CRC, so that the fuzzer works on
//! the postcard body and the entry checks behind the CRC: an error value or a valid table that
//! round-trips, never a panic.
#![no_main]

use firmware_core::table::{Table, FORMAT_VERSION, MAGIC, MAX_TABLE_BYTES};
use libfuzzer_sys::fuzz_target;

const CRC32: crc::Crc<u32> = crc::Crc::<u32>::new(&crc::CRC_32_ISO_HDLC);

fuzz_target!(|body: &[u8]| {
    let mut bytes = Vec::with_capacity(body.len() + 14);
    bytes.extend_from_slice(&MAGIC);
    bytes.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
    bytes.extend_from_slice(&(body.len() as u32).to_le_bytes());
    bytes.extend_from_slice(body);
    let crc = CRC32.checksum(&bytes);
    bytes.extend_from_slice(&crc.to_le_bytes());
    if let Ok(t) = Table::decode(&bytes) {
        assert!(t.validate().is_ok());
        let mut out = [0u8; MAX_TABLE_BYTES];
        let n = t.encode(&mut out).expect("an accepted table encodes");
        let again = Table::decode(&out[..n]).expect("a re-encoded table decodes");
        let mut out2 = [0u8; MAX_TABLE_BYTES];
        let n2 = again.encode(&mut out2).expect("it encodes again");
        assert_eq!(
            &out[..n],
            &out2[..n2],
            "encode, decode, encode changed the bytes"
        );
    }
});
