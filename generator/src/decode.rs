//! Host-side decoder of the evaluator's message stream: COBS frames -> JSON lines.
//!
//! A device sends `COBS(postcard(firmware_core::Message))` frames, each closed by one `0x00`
//! byte (`firmware_core::message`). A gateway splits the byte stream at zeros, decodes each
//! frame with the same `firmware_core` type definitions and forwards one JSON object per line:
//!
//! ```text
//! {"type":"event_start","sample":812,"t_s":8.12}
//! {"type":"alarm","channel":0,"level":"caution","sample":1034,"t_s":10.34,"si_m":0.1893,"p_f":0.1004}
//! {"type":"fault","sample":1040,"t_s":10.4,"raised":["clipping"],"active":["clipping"]}
//! {"type":"status","channel":0,"sample":3577,"level":"stop","faults":[],"in_event":false,"si_m":..,"p_f":..,"asi_mps":..,"psa_mps2":..,"peak_deck_mps2":..}
//! {"type":"event_end","sample":3577,"started":812,"max_level":"stop","faults":[]}
//! {"type":"fault_cleared","sample":4577,"t_s":45.77,"cleared":["clipping"],"active":[]}
//! {"type":"error","offset":4711,"reason":"message frame does not decode"}
//! ```
//!
//! `t_s = sample / rate` is added when the sample rate is known (`--rate`); f32 fields are
//! printed as the shortest decimal that reads back to the same f32. A frame that does not decode
//! (corrupt, truncated, over-long) becomes an `error` line with the byte offset of its
//! delimiter, and decoding goes on with the next frame: a gateway never stops on line noise.

use std::io::Write;

use firmware_core::message::{self, FrameDecoder, MAX_FRAME};
use firmware_core::{AlarmLevel, Faults, Message};
use serde_json::{json, Map, Value};

/// Why a stream could not be decoded to its end.
#[derive(Debug, thiserror::Error)]
pub enum DecodeError {
    /// Writing the JSON lines failed.
    #[error("cannot write the JSON lines")]
    Write(#[from] std::io::Error),
    /// The frame file could not be read.
    #[error("cannot read {path}")]
    Read {
        /// File.
        path: std::path::PathBuf,
        /// I/O error.
        source: std::io::Error,
    },
    /// A message could not be encoded (only from [`encode_stream`]).
    #[error("message {index} does not fit a {MAX_FRAME}-byte frame: {reason}")]
    Encode {
        /// Index of the message.
        index: usize,
        /// firmware_core's reason.
        reason: firmware_core::Error,
    },
}

/// One item of a decoded stream: a message, or a refused frame.
#[derive(Debug, Clone, PartialEq)]
pub enum Frame {
    /// A decoded message; `offset` is the byte offset of its delimiter.
    Message {
        /// Byte offset of the closing `0x00`.
        offset: usize,
        /// The message.
        message: Message,
    },
    /// A frame that did not decode.
    Error {
        /// Byte offset of the closing `0x00`.
        offset: usize,
        /// firmware_core's reason.
        reason: firmware_core::Error,
    },
}

/// Counts of a decoded stream.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct DecodeSummary {
    /// Frames decoded.
    pub frames: usize,
    /// Frames refused.
    pub refused: usize,
    /// Bytes after the last delimiter (an unfinished frame), ignored.
    pub trailing: usize,
}

/// Splits `bytes` at `0x00` and decodes every frame (empty frames, i.e. repeated zeros, are
/// skipped). Returns the frames and the number of trailing bytes without a delimiter.
pub fn decode_frames(bytes: &[u8]) -> (Vec<Frame>, usize) {
    let mut dec = FrameDecoder::new();
    let mut out = Vec::new();
    let mut since_delim = 0usize;
    for (offset, &b) in bytes.iter().enumerate() {
        since_delim = if b == 0 { 0 } else { since_delim + 1 };
        match dec.push(b) {
            Some(Ok(message)) => out.push(Frame::Message { offset, message }),
            Some(Err(reason)) => out.push(Frame::Error { offset, reason }),
            None => {}
        }
    }
    (out, since_delim)
}

/// Encodes messages as a frame stream (what a device sends).
pub fn encode_stream(messages: &[Message]) -> Result<Vec<u8>, DecodeError> {
    let mut out = Vec::with_capacity(messages.len() * 24);
    let mut buf = [0u8; MAX_FRAME];
    for (index, m) in messages.iter().enumerate() {
        let n =
            message::encode(m, &mut buf).map_err(|reason| DecodeError::Encode { index, reason })?;
        out.extend_from_slice(&buf[..n]);
    }
    Ok(out)
}

/// Lower-case name of a level (`normal`, `caution`, `stop`).
pub fn level_name(l: AlarmLevel) -> &'static str {
    match l {
        AlarmLevel::Normal => "normal",
        AlarmLevel::Caution => "caution",
        AlarmLevel::Stop => "stop",
    }
}

/// Names of the set fault flags (`stuck`, `clipping`, `gap`, `offset`, `frozen`, `rate`, and `bit<k>` for any
/// other bit).
pub fn fault_names(f: Faults) -> Vec<String> {
    (0..8)
        .filter(|k| f.0 & (1 << k) != 0)
        .map(|k| match 1u8 << k {
            1 => "stuck".to_string(),
            2 => "clipping".to_string(),
            4 => "gap".to_string(),
            8 => "offset".to_string(),
            16 => "frozen".to_string(),
            32 => "rate".to_string(),
            _ => format!("bit{k}"),
        })
        .collect()
}

/// f32 as a JSON number through its shortest decimal (so 0.1f32 prints 0.1, not
/// 0.10000000149011612); non-finite values become `null`.
fn num32(x: f32) -> Value {
    if !x.is_finite() {
        return Value::Null;
    }
    format!("{x}")
        .parse::<f64>()
        .ok()
        .and_then(serde_json::Number::from_f64)
        .map(Value::Number)
        .unwrap_or(Value::Null)
}

fn with_time(mut m: Map<String, Value>, sample: u64, rate_hz: Option<f64>) -> Value {
    if let Some(r) = rate_hz {
        let t = sample as f64 / r;
        if let Some(n) = serde_json::Number::from_f64((t * 1e6).round() / 1e6) {
            m.insert("t_s".into(), Value::Number(n));
        }
    }
    Value::Object(m)
}

fn obj(v: Value) -> Map<String, Value> {
    match v {
        Value::Object(m) => m,
        _ => Map::new(),
    }
}

/// The JSON object of one message (see the module docs for the fields); `t_s` when
/// `rate_hz` is given.
pub fn message_json(m: &Message, rate_hz: Option<f64>) -> Value {
    match *m {
        Message::EventStart { sample } => with_time(
            obj(json!({"type": "event_start", "sample": sample})),
            sample,
            rate_hz,
        ),
        Message::Alarm {
            channel,
            level,
            sample,
            si_m,
            p_f,
        } => with_time(
            obj(json!({
                "type": "alarm",
                "channel": channel,
                "level": level_name(level),
                "sample": sample,
                "si_m": num32(si_m),
                "p_f": num32(p_f),
            })),
            sample,
            rate_hz,
        ),
        Message::Fault {
            sample,
            raised,
            active,
        } => with_time(
            obj(json!({
                "type": "fault",
                "sample": sample,
                "raised": fault_names(raised),
                "active": fault_names(active),
            })),
            sample,
            rate_hz,
        ),
        Message::Status(s) => with_time(
            obj(json!({
                "type": "status",
                "channel": s.channel,
                "sample": s.sample,
                "level": level_name(s.level),
                "faults": fault_names(s.faults),
                "in_event": s.in_event,
                "si_m": num32(s.si_m),
                "p_f": num32(s.p_f),
                "asi_mps": num32(s.asi_mps),
                "psa_mps2": num32(s.psa_mps2),
                "peak_deck_mps2": num32(s.peak_deck_mps2),
            })),
            s.sample,
            rate_hz,
        ),
        Message::EventEnd {
            sample,
            started,
            max_level,
            faults,
        } => with_time(
            obj(json!({
                "type": "event_end",
                "sample": sample,
                "started": started,
                "max_level": level_name(max_level),
                "faults": fault_names(faults),
            })),
            sample,
            rate_hz,
        ),
        Message::FaultCleared {
            sample,
            cleared,
            active,
        } => with_time(
            obj(json!({
                "type": "fault_cleared",
                "sample": sample,
                "cleared": fault_names(cleared),
                "active": fault_names(active),
            })),
            sample,
            rate_hz,
        ),
    }
}

/// The JSON object of one decoded item (a message, or an `error` line).
pub fn frame_json(f: &Frame, rate_hz: Option<f64>) -> Value {
    match f {
        Frame::Message { message, .. } => message_json(message, rate_hz),
        Frame::Error { offset, reason } => {
            json!({"type": "error", "offset": offset, "reason": reason.to_string()})
        }
    }
}

/// Decodes a frame stream and writes one JSON object per line to `out`.
pub fn decode_to_json_lines<W: Write>(
    bytes: &[u8],
    rate_hz: Option<f64>,
    out: &mut W,
) -> Result<DecodeSummary, DecodeError> {
    let (frames, trailing) = decode_frames(bytes);
    let mut s = DecodeSummary {
        trailing,
        ..DecodeSummary::default()
    };
    for f in &frames {
        match f {
            Frame::Message { .. } => s.frames += 1,
            Frame::Error { .. } => s.refused += 1,
        }
        writeln!(out, "{}", frame_json(f, rate_hz))?;
    }
    Ok(s)
}

#[cfg(test)]
mod tests {
    use super::*;
    use firmware_core::Status;

    fn messages() -> Vec<Message> {
        vec![
            Message::EventStart { sample: 812 },
            Message::Alarm {
                channel: 0,
                level: AlarmLevel::Caution,
                sample: 1034,
                si_m: 0.1893,
                p_f: 0.1004,
            },
            Message::Fault {
                sample: 1040,
                raised: Faults::CLIPPING,
                active: Faults::CLIPPING.with(Faults::STUCK),
            },
            Message::Status(Status {
                sample: 3577,
                channel: 2,
                level: AlarmLevel::Stop,
                faults: Faults::NONE,
                in_event: false,
                si_m: 0.5,
                p_f: 0.75,
                asi_mps: 1.25,
                psa_mps2: 8.0,
                peak_deck_mps2: 3.5,
            }),
            Message::EventEnd {
                sample: 3577,
                started: 812,
                max_level: AlarmLevel::Stop,
                faults: Faults::CLIPPING,
            },
            Message::FaultCleared {
                sample: 4577,
                cleared: Faults::CLIPPING.with(Faults::FROZEN),
                active: Faults::NONE,
            },
        ]
    }

    #[test]
    fn stream_round_trips_to_json_lines_with_the_documented_fields() {
        let bytes = encode_stream(&messages()).unwrap();
        assert_eq!(bytes.iter().filter(|&&b| b == 0).count(), 6);
        let mut out = Vec::new();
        let s = decode_to_json_lines(&bytes, Some(100.0), &mut out).unwrap();
        assert_eq!(
            s,
            DecodeSummary {
                frames: 6,
                refused: 0,
                trailing: 0
            }
        );
        let text = String::from_utf8(out).unwrap();
        let lines: Vec<Value> = text
            .lines()
            .map(|l| serde_json::from_str(l).unwrap())
            .collect();
        assert_eq!(lines.len(), 6);
        assert_eq!(lines[0]["type"], "event_start");
        assert_eq!(lines[0]["t_s"], 8.12);
        assert_eq!(lines[1]["level"], "caution");
        assert_eq!(lines[1]["si_m"], 0.1893);
        assert_eq!(lines[1]["p_f"], 0.1004);
        assert_eq!(lines[2]["raised"], json!(["clipping"]));
        assert_eq!(lines[2]["active"], json!(["stuck", "clipping"]));
        assert_eq!(lines[3]["channel"], 2);
        assert_eq!(lines[3]["peak_deck_mps2"], 3.5);
        assert_eq!(lines[3]["faults"], json!([]));
        assert_eq!(lines[4]["max_level"], "stop");
        assert_eq!(lines[4]["started"], 812);
        assert_eq!(lines[4]["faults"], json!(["clipping"]));
        assert_eq!(lines[5]["type"], "fault_cleared");
        assert_eq!(lines[5]["cleared"], json!(["clipping", "frozen"]));
        assert_eq!(lines[5]["active"], json!([]));
    }

    #[test]
    fn corrupt_frames_become_error_lines_and_decoding_goes_on() {
        let mut bytes = encode_stream(&messages()).unwrap();
        // corrupt the second frame: its first byte (a COBS code) points past the frame end
        let second = bytes.iter().position(|&b| b == 0).unwrap() + 1;
        bytes[second] = 0xFE;
        // and an unfinished frame at the end
        bytes.extend_from_slice(&[3, 1, 2]);
        let (frames, trailing) = decode_frames(&bytes);
        assert_eq!(trailing, 3);
        assert_eq!(frames.len(), 6);
        assert!(matches!(frames[1], Frame::Error { .. }));
        let ok = frames
            .iter()
            .filter(|f| matches!(f, Frame::Message { .. }))
            .count();
        assert_eq!(ok, 5);
        let j = frame_json(&frames[1], None);
        assert_eq!(j["type"], "error");
        assert!(j.get("t_s").is_none());
    }

    #[test]
    fn fault_names_cover_every_bit() {
        assert_eq!(
            fault_names(Faults(0xFF)),
            vec!["stuck", "clipping", "gap", "offset", "frozen", "rate", "bit6", "bit7"]
        );
        assert!(fault_names(Faults::NONE).is_empty());
    }
}
