//! Any byte stream through the COBS/postcard frame decoder, byte by byte as a receiver reads
//! it, and each 0x00-delimited piece through `message::decode`: messages or error values,
//! never a panic; a decoded message encodes into one frame that decodes and encodes to the
//! same bytes (bytes, not values: an f32 field may be NaN).
#![no_main]

use firmware_core::message::{self, FrameDecoder, MAX_FRAME};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let mut dec = FrameDecoder::new();
    for &b in data {
        if let Some(Ok(m)) = dec.push(b) {
            let mut buf = [0u8; MAX_FRAME];
            let n = message::encode(&m, &mut buf).expect("a decoded message fits a frame");
            let mut frame = buf[..n].to_vec();
            let again = message::decode(&mut frame).expect("an encoded message decodes");
            let mut buf2 = [0u8; MAX_FRAME];
            let n2 = message::encode(&again, &mut buf2).expect("it encodes again");
            assert_eq!(
                &buf[..n],
                &buf2[..n2],
                "encode, decode, encode changed the bytes"
            );
        }
    }
    for piece in data.split(|&b| b == 0) {
        let mut frame = piece.to_vec();
        let _ = message::decode(&mut frame);
    }
});
