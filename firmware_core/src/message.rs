//! Alarm and status messages: postcard, COBS-framed, into fixed buffers; and their decoder.
//!
//! A frame is `COBS(postcard(Message))` followed by one `0x00` delimiter; it never contains
//! another zero byte, so a receiver splits the byte stream at zeros ([`FrameDecoder`]). Every
//! frame fits [`MAX_FRAME`] bytes. Floating-point fields are f32 (SI in m, p_f, m/s²).
//!
//! The encoder is written out here rather than taken from postcard's serializer, whose
//! slice flavours keep panicking paths in the device image: postcard's wire format (variant
//! index and `u64` as varints, `u8`/`bool` as one byte, `f32` as 4 little-endian bytes, fields
//! in declaration order), then COBS. The decoder is postcard's (host side and the tests
//! compare the two byte for byte).
//!
//! Layout version [`MESSAGE_FORMAT_VERSION`] = 2: `EventEnd` carries the fault flags latched
//! in the event, `FaultCleared` (variant 5) reports the release of latched faults. Version 1
//! had neither; variants 0..=3 are unchanged.

use serde::{Deserialize, Serialize};

use crate::alarm::{AlarmLevel, Faults};
use crate::error::Error;

/// Largest encoded frame, bytes (delimiter included).
pub const MAX_FRAME: usize = 64;

/// Version of the message layout (variants and fields).
pub const MESSAGE_FORMAT_VERSION: u16 = 2;

/// A channel's state at a sample.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Status {
    /// Sample index.
    pub sample: u64,
    /// Bridge channel.
    pub channel: u8,
    /// Alarm level latched in the current event.
    pub level: AlarmLevel,
    /// Fault flags.
    pub faults: Faults,
    /// Whether an event is running.
    pub in_event: bool,
    /// Running SI, m.
    pub si_m: f32,
    /// p_f at the running SI.
    pub p_f: f32,
    /// Running ASI, m/s.
    pub asi_mps: f32,
    /// Peak PSA over the bank's grid, m/s².
    pub psa_mps2: f32,
    /// Peak absolute deck acceleration, m/s².
    pub peak_deck_mps2: f32,
}

/// Every message the evaluator emits.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum Message {
    /// An event started at `sample`.
    EventStart {
        /// Sample index.
        sample: u64,
    },
    /// A channel crossed a p_f level (latched: once per level and event).
    Alarm {
        /// Bridge channel.
        channel: u8,
        /// Level crossed.
        level: AlarmLevel,
        /// Sample index of the crossing.
        sample: u64,
        /// SI at the crossing, m.
        si_m: f32,
        /// p_f at the crossing.
        p_f: f32,
    },
    /// New fault flags were raised.
    Fault {
        /// Sample index.
        sample: u64,
        /// Flags newly raised.
        raised: Faults,
        /// All flags now set.
        active: Faults,
    },
    /// Channel status (on request, and for every channel at the end of an event).
    Status(Status),
    /// The event that started at `started` ended at `sample` (after the quiet time).
    EventEnd {
        /// Sample index of the end.
        sample: u64,
        /// Sample index of the start.
        started: u64,
        /// Highest level reached over the channels (raised by clipping or gaps).
        max_level: AlarmLevel,
        /// Fault flags latched at the end (every fault raised during the event among them).
        faults: Faults,
    },
    /// Latched faults were released (see [`crate::alarm`]); `active` is what remains (none).
    FaultCleared {
        /// Sample index.
        sample: u64,
        /// Flags released.
        cleared: Faults,
        /// All flags now set.
        active: Faults,
    },
}

/// Largest postcard encoding of a message, bytes (a status: 1 + 10 + 4 + 20).
const MAX_RAW: usize = 40;

/// A fixed buffer written front to back; writing past its end only sets `over`.
struct Raw {
    buf: [u8; MAX_RAW],
    len: usize,
    over: bool,
}

impl Raw {
    fn byte(&mut self, b: u8) {
        match self.buf.get_mut(self.len) {
            Some(slot) => {
                *slot = b;
                self.len = self.len.wrapping_add(1);
            }
            None => self.over = true,
        }
    }

    fn varint(&mut self, mut v: u64) {
        while v >= 0x80 {
            self.byte((v as u8) | 0x80);
            v >>= 7;
        }
        self.byte(v as u8);
    }

    fn f32(&mut self, x: f32) {
        for b in x.to_le_bytes() {
            self.byte(b);
        }
    }

    fn level(&mut self, l: AlarmLevel) {
        self.varint(l as u64);
    }
}

/// postcard bytes of `msg`.
fn serialise(msg: &Message) -> Raw {
    let mut w = Raw {
        buf: [0; MAX_RAW],
        len: 0,
        over: false,
    };
    match *msg {
        Message::EventStart { sample } => {
            w.varint(0);
            w.varint(sample);
        }
        Message::Alarm {
            channel,
            level,
            sample,
            si_m,
            p_f,
        } => {
            w.varint(1);
            w.byte(channel);
            w.level(level);
            w.varint(sample);
            w.f32(si_m);
            w.f32(p_f);
        }
        Message::Fault {
            sample,
            raised,
            active,
        } => {
            w.varint(2);
            w.varint(sample);
            w.byte(raised.0);
            w.byte(active.0);
        }
        Message::Status(s) => {
            w.varint(3);
            w.varint(s.sample);
            w.byte(s.channel);
            w.level(s.level);
            w.byte(s.faults.0);
            w.byte(u8::from(s.in_event));
            for x in [s.si_m, s.p_f, s.asi_mps, s.psa_mps2, s.peak_deck_mps2] {
                w.f32(x);
            }
        }
        Message::EventEnd {
            sample,
            started,
            max_level,
            faults,
        } => {
            w.varint(4);
            w.varint(sample);
            w.varint(started);
            w.level(max_level);
            w.byte(faults.0);
        }
        Message::FaultCleared {
            sample,
            cleared,
            active,
        } => {
            w.varint(5);
            w.varint(sample);
            w.byte(cleared.0);
            w.byte(active.0);
        }
    }
    w
}

/// COBS of `src` followed by the `0x00` delimiter into `out`; its length.
fn cobs(src: &[u8], out: &mut [u8]) -> Result<usize, Error> {
    let too_small = Error::BufferTooSmall;
    let mut code_at = 0usize;
    let mut w = 1usize;
    let mut code = 1u8;
    for &b in src {
        if b != 0 {
            *out.get_mut(w).ok_or(too_small)? = b;
            w = w.wrapping_add(1);
            code = code.wrapping_add(1);
        }
        if b == 0 || code == 0xFF {
            *out.get_mut(code_at).ok_or(too_small)? = code;
            code_at = w;
            w = w.wrapping_add(1);
            code = 1;
        }
    }
    *out.get_mut(code_at).ok_or(too_small)? = code;
    *out.get_mut(w).ok_or(too_small)? = 0;
    Ok(w.wrapping_add(1))
}

/// Encodes `msg` as one COBS frame (with its `0x00` delimiter) into `out`; returns its length.
pub fn encode(msg: &Message, out: &mut [u8]) -> Result<usize, Error> {
    let raw = serialise(msg);
    if raw.over {
        return Err(Error::BufferTooSmall);
    }
    cobs(raw.buf.get(..raw.len).ok_or(Error::BufferTooSmall)?, out)
}

/// Decodes one frame (COBS bytes, with or without the trailing delimiter). The buffer is
/// decoded in place (overwritten).
pub fn decode(frame: &mut [u8]) -> Result<Message, Error> {
    postcard::from_bytes_cobs(frame).map_err(|_| Error::MessageDecode)
}

/// Splits a byte stream at `0x00` delimiters and decodes each frame (host or controller side).
#[derive(Debug, Clone)]
pub struct FrameDecoder {
    buf: [u8; MAX_FRAME],
    len: usize,
    overflow: bool,
}

impl Default for FrameDecoder {
    fn default() -> Self {
        Self::new()
    }
}

impl FrameDecoder {
    /// Empty decoder.
    pub const fn new() -> Self {
        Self {
            buf: [0; MAX_FRAME],
            len: 0,
            overflow: false,
        }
    }

    /// Feeds one byte; at a delimiter returns the decoded frame (or the error of a bad or
    /// over-long frame).
    pub fn push(&mut self, byte: u8) -> Option<Result<Message, Error>> {
        if byte == 0 {
            let len = core::mem::replace(&mut self.len, 0);
            if core::mem::replace(&mut self.overflow, false) {
                return Some(Err(Error::MessageDecode));
            }
            if len == 0 {
                return None;
            }
            return Some(match self.buf.get_mut(..len) {
                Some(frame) => decode(frame),
                None => Err(Error::MessageDecode),
            });
        }
        match self.buf.get_mut(self.len) {
            Some(slot) => {
                *slot = byte;
                self.len = self.len.saturating_add(1);
            }
            None => self.overflow = true,
        }
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    extern crate std;

    fn all() -> [Message; 6] {
        [
            Message::EventStart { sample: 12 },
            Message::Alarm {
                channel: 1,
                level: AlarmLevel::Stop,
                sample: u64::MAX,
                si_m: 0.42,
                p_f: 0.5,
            },
            Message::Fault {
                sample: 3,
                raised: Faults::CLIPPING,
                active: Faults::CLIPPING.with(Faults::STUCK),
            },
            Message::Status(Status {
                sample: u64::MAX,
                channel: 255,
                level: AlarmLevel::Caution,
                faults: Faults(0xff),
                in_event: true,
                si_m: f32::MAX,
                p_f: 1.0,
                asi_mps: -f32::MAX,
                psa_mps2: 1e-30,
                peak_deck_mps2: 3.0,
            }),
            Message::EventEnd {
                sample: 99,
                started: 12,
                max_level: AlarmLevel::Caution,
                faults: Faults::CLIPPING,
            },
            Message::FaultCleared {
                sample: 1 << 40,
                cleared: Faults::CLIPPING.with(Faults::GAP),
                active: Faults::NONE,
            },
        ]
    }

    /// The hand-written encoder gives postcard's bytes (serde derive, COBS flavour).
    #[test]
    fn encoder_matches_postcard() {
        let mut extra = std::vec::Vec::from(all());
        for sample in [0u64, 127, 128, 16_383, 16_384, u64::MAX / 3] {
            for level in [AlarmLevel::Normal, AlarmLevel::Caution, AlarmLevel::Stop] {
                extra.push(Message::Alarm {
                    channel: 0,
                    level,
                    sample,
                    si_m: 0.0,
                    p_f: -0.0,
                });
                extra.push(Message::EventStart { sample });
            }
        }
        for m in extra {
            let mut a = [0u8; MAX_FRAME];
            let mut b = [0u8; MAX_FRAME];
            let n = encode(&m, &mut a).unwrap();
            let k = postcard::to_slice_cobs(&m, &mut b).unwrap().len();
            assert_eq!(&a[..n], &b[..k], "{m:?}");
        }
        // a long zero-free block (COBS code 0xFF) against the reference algorithm
        let src: std::vec::Vec<u8> = (1..=255u8).chain(1..=20).collect();
        let mut out = [0u8; 300];
        let n = cobs(&src, &mut out).unwrap();
        assert_eq!(out[0], 0xFF);
        assert_eq!(out[255], 22);
        assert_eq!(n, 1 + 254 + 1 + 21 + 1);
        assert!(out[..n - 1].iter().all(|&b| b != 0));
    }

    #[test]
    fn frames_round_trip_through_a_stream() {
        let mut stream = [0u8; 6 * MAX_FRAME];
        let mut n = 0;
        for m in all() {
            let k = encode(&m, &mut stream[n..n + MAX_FRAME]).unwrap();
            assert!(k <= MAX_FRAME);
            assert_eq!(stream[n + k - 1], 0);
            assert!(stream[n..n + k - 1].iter().all(|&b| b != 0));
            n += k;
        }
        let mut dec = FrameDecoder::new();
        let mut got = heapless::Vec::<Message, 6>::new();
        for &b in &stream[..n] {
            if let Some(r) = dec.push(b) {
                got.push(r.unwrap()).unwrap();
            }
        }
        assert_eq!(&got[..], &all()[..]);
    }

    #[test]
    fn small_buffer_and_garbage_are_errors() {
        let mut small = [0u8; 4];
        assert_eq!(encode(&all()[3], &mut small), Err(Error::BufferTooSmall));
        let mut junk = [0x05, 0xff, 0xff, 0xff, 0xff];
        assert_eq!(decode(&mut junk), Err(Error::MessageDecode));
        let mut dec = FrameDecoder::new();
        for _ in 0..100 {
            assert!(dec.push(1).is_none());
        }
        assert_eq!(dec.push(0), Some(Err(Error::MessageDecode)));
    }
}
