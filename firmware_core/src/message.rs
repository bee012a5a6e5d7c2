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
//! Layout version [`MESSAGE_FORMAT_VERSION`] = 3:
//!
//! * `TimeBase` (variant 6): the stream's UTC time base, the sample rate and the format
//!   version itself; `Heartbeat` (variant 7): a channel's periodic status, with the count of
//!   messages the queue dropped so far.
//! * Variants 0..=5 are those of version 2, byte for byte (`EventEnd` carrying the fault flags
//!   latched in the event, `FaultCleared` the release of latched faults; version 1 had
//!   neither).
//!
//! Compatibility: a version-3 decoder reads a version-2 stream unchanged (it has neither a
//! time base nor heartbeats, so it gives no UTC times and cannot be checked for liveness); a
//! version-2 decoder refuses the two new variants as undecodable frames and reads the rest.
//! A receiver that relies on UTC times or heartbeats requires a `TimeBase` whose `version` is
//! the one it implements, and treats a stream that declares another version as not
//! understood (`generator device decode` reports it as an error line).
//!
//! # Receiver rule for heartbeats
//!
//! With heartbeats configured every `P` samples ([`crate::Evaluator::set_heartbeat`]) the
//! unit sends, after every `P`-th sample, one `TimeBase` and one `Heartbeat` per channel.
//! A receiver treats the unit as **fault** (never as safe) when no heartbeat of a channel has
//! arrived for `T = 2 P / rate` seconds plus its link's worst delivery latency: `2 P` tolerates
//! one late round (the frames of one call leave when the caller drains the queue, and a
//! round's last frame can trail its sample by up to one drain interval), while a unit that
//! stopped is declared within two periods. A heartbeat whose `dropped` count rose since the
//! previous one means messages were lost: not safe until the state is known again (the
//! heartbeat itself carries the level and the faults). `generator device decode --max-silence`
//! checks a recorded stream against this rule in the stream's own time.

use serde::{Deserialize, Serialize};

use crate::alarm::{AlarmLevel, Faults};
use crate::error::Error;

/// Largest encoded frame, bytes (delimiter included).
pub const MAX_FRAME: usize = 64;

/// Version of the message layout (variants and fields).
pub const MESSAGE_FORMAT_VERSION: u16 = 3;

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
    /// The stream's time base: sample `sample` was taken at `utc_us`, and samples follow at
    /// `rate_mhz` / 1000 Hz, so sample `k` was taken at
    /// `utc_us + (k - sample) · 10^9 / rate_mhz` µs. Sent when the time base is set and at
    /// the start of every heartbeat round.
    TimeBase {
        /// Sample index the time refers to.
        sample: u64,
        /// UTC of that sample, microseconds since 1970-01-01T00:00:00Z (leap seconds not
        /// counted, as Unix time).
        utc_us: u64,
        /// Configured sample rate, mHz.
        rate_mhz: u32,
        /// Message format version of the stream ([`MESSAGE_FORMAT_VERSION`]).
        version: u16,
    },
    /// Periodic status of one channel (liveness; see the receiver rule in the module docs).
    Heartbeat {
        /// Index of the last sample covered.
        sample: u64,
        /// Bridge channel.
        channel: u8,
        /// Level now (latched in the event, or held while a fault is latched).
        level: AlarmLevel,
        /// Fault flags now set.
        faults: Faults,
        /// Whether an event is running.
        in_event: bool,
        /// Running SI of the channel, m (of the current or last event).
        si_m: f32,
        /// p_f at that SI.
        p_f: f32,
        /// Messages the queue dropped since the start (a rise means lost messages).
        dropped: u32,
    },
}

/// Largest postcard encoding of a message, bytes (a status: 1 + 10 + 4 + 20; a time base
/// 1 + 10 + 10 + 5 + 3, a heartbeat 1 + 10 + 4 + 8 + 5).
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
        Message::TimeBase {
            sample,
            utc_us,
            rate_mhz,
            version,
        } => {
            w.varint(6);
            w.varint(sample);
            w.varint(utc_us);
            w.varint(u64::from(rate_mhz));
            w.varint(u64::from(version));
        }
        Message::Heartbeat {
            sample,
            channel,
            level,
            faults,
            in_event,
            si_m,
            p_f,
            dropped,
        } => {
            w.varint(7);
            w.varint(sample);
            w.byte(channel);
            w.level(level);
            w.byte(faults.0);
            w.byte(u8::from(in_event));
            w.f32(si_m);
            w.f32(p_f);
            w.varint(u64::from(dropped));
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

    fn all() -> [Message; 8] {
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
            Message::TimeBase {
                sample: u64::MAX,
                utc_us: u64::MAX,
                rate_mhz: u32::MAX,
                version: u16::MAX,
            },
            Message::Heartbeat {
                sample: u64::MAX,
                channel: 255,
                level: AlarmLevel::Stop,
                faults: Faults(0xff),
                in_event: true,
                si_m: -f32::MAX,
                p_f: 1.0,
                dropped: u32::MAX,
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
        let mut stream = [0u8; 8 * MAX_FRAME];
        let mut n = 0;
        for m in all() {
            let k = encode(&m, &mut stream[n..n + MAX_FRAME]).unwrap();
            assert!(k <= MAX_FRAME);
            assert_eq!(stream[n + k - 1], 0);
            assert!(stream[n..n + k - 1].iter().all(|&b| b != 0));
            n += k;
        }
        let mut dec = FrameDecoder::new();
        let mut got = heapless::Vec::<Message, 8>::new();
        for &b in &stream[..n] {
            if let Some(r) = dec.push(b) {
                got.push(r.unwrap()).unwrap();
            }
        }
        assert_eq!(&got[..], &all()[..]);
    }

    /// The version-2 variants keep their bytes (worked out by hand from postcard's format:
    /// variant and integers as varints, COBS code bytes before every zero-free run).
    #[test]
    fn version_2_variants_keep_their_bytes() {
        let mut b = [0u8; MAX_FRAME];
        let n = encode(&Message::EventStart { sample: 300 }, &mut b).unwrap();
        // postcard [0x00, 0xAC, 0x02] -> COBS [01, 03, AC, 02] + delimiter
        assert_eq!(&b[..n], &[0x01, 0x03, 0xAC, 0x02, 0x00]);
        let m = Message::FaultCleared {
            sample: 5,
            cleared: Faults::GAP,
            active: Faults::NONE,
        };
        let n = encode(&m, &mut b).unwrap();
        // postcard [05, 05, 04, 00] -> COBS [04, 05, 05, 04, 01] + delimiter
        assert_eq!(&b[..n], &[0x04, 0x05, 0x05, 0x04, 0x01, 0x00]);
        let m = Message::TimeBase {
            sample: 0,
            utc_us: 1,
            rate_mhz: 100_000,
            version: MESSAGE_FORMAT_VERSION,
        };
        let n = encode(&m, &mut b).unwrap();
        // postcard [06, 00, 01, A0 8D 06, 03]: 100 000 = 0x186A0 -> A0 8D 06
        assert_eq!(
            &b[..n],
            &[0x02, 0x06, 0x06, 0x01, 0xA0, 0x8D, 0x06, 0x03, 0x00]
        );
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
