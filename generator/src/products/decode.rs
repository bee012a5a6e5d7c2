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
//! {"type":"time_base","sample":0,"utc_us":1800000000000000,"rate_hz":100.0,"version":3,"utc":"2027-01-15T08:00:00.000000Z"}
//! {"type":"heartbeat","channel":0,"sample":99,"level":"normal","faults":[],"in_event":false,"si_m":0.0,"p_f":0.0,"dropped":0,"utc":"2027-01-15T08:00:00.990000Z"}
//! {"type":"error","offset":4711,"reason":"message frame does not decode"}
//! ```
//!
//! `t_s = sample / rate` is added when the sample rate is known (`--rate`, else the rate of the
//! stream's time base); `utc` (ISO 8601, microseconds, Z) is added to every message after a
//! `time_base` of the supported version: `utc_us + (sample - time base sample) · 10^9 /
//! rate_mhz`. f32 fields are printed as the shortest decimal that reads back to the same f32.
//! A frame that does not decode (corrupt, truncated, over-long) becomes an `error` line with
//! the byte offset of its delimiter, and decoding goes on with the next frame: a gateway never
//! stops on line noise.
//!
//! # Format versions
//!
//! Version 3 streams carry a `time_base` with their version; a stream without one is read
//! as version 2 (its variants are unchanged in version 3), without UTC times. A time base that
//! declares another version becomes an `error` line, and its times are not used.
//!
//! # Liveness (`--max-silence S`)
//!
//! The receiver rule of `firmware_core::message`: no heartbeat of a channel for more than
//! `S` seconds (recommended `S = 2 ×` the heartbeat period, plus the link's latency) is a
//! fault. In a recorded stream time is the stream's own (sample indices at the rate), so the
//! check finds silences between heartbeats of a channel, from the stream's start (its first
//! time base, else sample 0) to a channel's first heartbeat, and a stream with no heartbeat
//! at all; a rise of a heartbeat's `dropped` count (messages the unit's queue lost) is a fault
//! too. Each is a `silence` or `dropped` line; the command then exits with status 1.

use std::io::Write;

use firmware_core::message::{self, FrameDecoder, MAX_FRAME, MESSAGE_FORMAT_VERSION};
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
    /// `--max-silence` without a rate to turn samples into seconds.
    #[error(
        "--max-silence needs the sample rate: give --rate, or decode a stream with a time base"
    )]
    NoRate,
    /// The liveness check found receiver-side faults.
    #[error("{count} receiver fault(s): a channel's heartbeats were silent longer than {max_silence_s} s, or the unit dropped messages (see the silence/dropped lines): treat the unit as faulted")]
    Liveness {
        /// Silences and drops found.
        count: usize,
        /// The limit, s.
        max_silence_s: f64,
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

/// Names of the set fault flags (`stuck`, `clipping`, `gap`, `offset`, `frozen`, `rate`,
/// `axes`, and `bit<k>` for any other bit).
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
            64 => "axes".to_string(),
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
        Message::TimeBase {
            sample,
            utc_us,
            rate_mhz,
            version,
        } => with_time(
            obj(json!({
                "type": "time_base",
                "sample": sample,
                "utc_us": utc_us,
                "rate_hz": f64::from(rate_mhz) / 1000.0,
                "version": version,
            })),
            sample,
            rate_hz,
        ),
        Message::Heartbeat {
            sample,
            channel,
            level,
            faults,
            in_event,
            si_m,
            p_f,
            dropped,
        } => with_time(
            obj(json!({
                "type": "heartbeat",
                "channel": channel,
                "sample": sample,
                "level": level_name(level),
                "faults": fault_names(faults),
                "in_event": in_event,
                "si_m": num32(si_m),
                "p_f": num32(p_f),
                "dropped": dropped,
            })),
            sample,
            rate_hz,
        ),
    }
}

/// Sample index of a message (every message has one).
pub fn message_sample(m: &Message) -> u64 {
    match *m {
        Message::EventStart { sample }
        | Message::Alarm { sample, .. }
        | Message::Fault { sample, .. }
        | Message::EventEnd { sample, .. }
        | Message::FaultCleared { sample, .. }
        | Message::TimeBase { sample, .. }
        | Message::Heartbeat { sample, .. } => sample,
        Message::Status(s) => s.sample,
    }
}

/// A stream's time base: UTC (µs since the Unix epoch) of a sample index, and the rate.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TimeBase {
    /// Sample index of `utc_us`.
    pub sample: u64,
    /// UTC of that sample, µs since 1970-01-01T00:00:00Z.
    pub utc_us: u64,
    /// Sample rate, mHz (> 0).
    pub rate_mhz: u32,
}

impl TimeBase {
    /// The time base of a `TimeBase` message of the supported version (rate above zero).
    pub fn of(m: &Message) -> Option<TimeBase> {
        match *m {
            Message::TimeBase {
                sample,
                utc_us,
                rate_mhz,
                version,
            } if version == MESSAGE_FORMAT_VERSION && rate_mhz > 0 => Some(TimeBase {
                sample,
                utc_us,
                rate_mhz,
            }),
            _ => None,
        }
    }

    /// UTC of sample `k`, µs since the epoch (rounded to the nearest µs; earlier samples give
    /// earlier times).
    pub fn utc_us_of(&self, k: u64) -> i128 {
        let dk = i128::from(k) - i128::from(self.sample);
        let num = dk * 1_000_000_000;
        let den = i128::from(self.rate_mhz);
        i128::from(self.utc_us) + (2 * num + den).div_euclid(2 * den)
    }

    /// Sample rate, Hz.
    pub fn rate_hz(&self) -> f64 {
        f64::from(self.rate_mhz) / 1000.0
    }
}

/// `YYYY-MM-DDTHH:MM:SS.ffffffZ` of `us` microseconds since the Unix epoch (proleptic
/// Gregorian calendar, no leap seconds, as Unix time).
pub fn utc_string(us: i128) -> String {
    let secs = us.div_euclid(1_000_000);
    let frac = us.rem_euclid(1_000_000);
    let days = secs.div_euclid(86_400);
    let sod = secs.rem_euclid(86_400);
    // days since 1970-01-01 to a civil date (H. Hinnant, "chrono-compatible low-level date
    // algorithms", civil_from_days)
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + i128::from(m <= 2);
    format!(
        "{y:04}-{m:02}-{d:02}T{:02}:{:02}:{:02}.{frac:06}Z",
        sod / 3600,
        (sod / 60) % 60,
        sod % 60
    )
}

/// Microseconds since the Unix epoch of `YYYY-MM-DDTHH:MM:SS[.f…]Z` (1 to 6 fraction digits;
/// the year 1970..=9999), or of a plain integer of microseconds. `None` if it is neither.
pub fn parse_utc(s: &str) -> Option<u64> {
    if !s.is_empty() && s.bytes().all(|b| b.is_ascii_digit()) {
        return s.parse().ok();
    }
    let s = s.strip_suffix('Z')?;
    let (date, time) = s.split_once('T')?;
    let num = |t: &str, len: usize| -> Option<i64> {
        (t.len() == len && t.bytes().all(|b| b.is_ascii_digit()))
            .then(|| t.parse().ok())
            .flatten()
    };
    let mut d = date.split('-');
    let (y, m, dd) = (num(d.next()?, 4)?, num(d.next()?, 2)?, num(d.next()?, 2)?);
    if d.next().is_some() {
        return None;
    }
    let (hms, frac) = match time.split_once('.') {
        Some((a, f)) if (1..=6).contains(&f.len()) => {
            (a, num(f, f.len())? * 10i64.pow(6 - f.len() as u32))
        }
        Some(_) => return None,
        None => (time, 0),
    };
    let mut t = hms.split(':');
    let (hh, mm, ss) = (num(t.next()?, 2)?, num(t.next()?, 2)?, num(t.next()?, 2)?);
    if t.next().is_some() || y < 1970 || !(1..=12).contains(&m) || hh > 23 || mm > 59 || ss > 59 {
        return None;
    }
    let leap = (y % 4 == 0 && y % 100 != 0) || y % 400 == 0;
    let month_days = [
        31,
        if leap { 29 } else { 28 },
        31,
        30,
        31,
        30,
        31,
        31,
        30,
        31,
        30,
        31,
    ];
    if dd < 1 || dd > month_days[(m - 1) as usize] {
        return None;
    }
    // days from civil (H. Hinnant's days_from_civil)
    let yy = if m <= 2 { y - 1 } else { y };
    let era = yy.div_euclid(400);
    let yoe = yy - era * 400;
    let mp = (m + 9) % 12;
    let doy = (153 * mp + 2) / 5 + dd - 1;
    let doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
    let days = era * 146_097 + doe - 719_468;
    let secs = days * 86_400 + hh * 3600 + mm * 60 + ss;
    u64::try_from(secs * 1_000_000 + frac).ok()
}

/// The JSON lines of a decoded stream: every frame, with `t_s` (from `rate_hz`, else the
/// time base's rate) and `utc` (after a supported time base); a time base of another version
/// is an `error` line. Returns the lines and the number of frames refused.
pub fn stream_json(frames: &[Frame], rate_hz: Option<f64>) -> (Vec<Value>, usize) {
    let mut lines = JsonLines::new(rate_hz);
    let mut out = Vec::with_capacity(frames.len());
    let mut refused = 0;
    for f in frames {
        if let Frame::Message {
            offset,
            message: Message::TimeBase { version, .. },
        } = f
        {
            if *version != MESSAGE_FORMAT_VERSION {
                refused += 1;
                out.push(json!({
                    "type": "error",
                    "offset": offset,
                    "reason": format!(
                        "the stream declares message format version {version}; this decoder reads version {MESSAGE_FORMAT_VERSION} (and version 2, which has no time base)"
                    ),
                }));
                continue;
            }
        }
        let Frame::Message { message, .. } = f else {
            refused += 1;
            out.push(frame_json(f, None));
            continue;
        };
        out.push(lines.line(message));
    }
    (out, refused)
}

/// The JSON objects of a message stream, one message at a time: `t_s` (from the given rate,
/// else the latest time base's) and `utc` (after a time base), as [`stream_json`] writes them.
#[derive(Debug, Clone, Copy, Default)]
pub struct JsonLines {
    rate_hz: Option<f64>,
    base: Option<TimeBase>,
}

impl JsonLines {
    /// A stream whose times are in `rate_hz` (`None`: the time base's rate).
    pub fn new(rate_hz: Option<f64>) -> JsonLines {
        JsonLines {
            rate_hz,
            base: None,
        }
    }

    /// The latest time base seen.
    pub fn time_base(&self) -> Option<TimeBase> {
        self.base
    }

    /// The object of the next message of the stream.
    pub fn line(&mut self, message: &Message) -> Value {
        if let Some(tb) = TimeBase::of(message) {
            self.base = Some(tb);
        }
        let rate = self.rate_hz.or(self.base.map(|b| b.rate_hz()));
        let mut v = message_json(message, rate);
        if let (Some(tb), Value::Object(m)) = (self.base, &mut v) {
            m.insert(
                "utc".into(),
                Value::String(utc_string(tb.utc_us_of(message_sample(message)))),
            );
        }
        v
    }
}

/// The receiver's liveness check of a recorded stream (module docs): `silence` and `dropped`
/// lines, in stream order of their detection. `rate_hz` converts samples to seconds.
pub fn liveness_faults(frames: &[Frame], rate_hz: f64, max_silence_s: f64) -> Vec<Value> {
    use std::collections::BTreeMap;
    let mut base: Option<TimeBase> = None;
    let mut start: Option<u64> = None;
    // channel -> (sample of its last heartbeat, dropped count then)
    let mut last: BTreeMap<u8, (u64, u32)> = BTreeMap::new();
    let mut out = Vec::new();
    let utc = |b: Option<TimeBase>, k: u64| b.map(|b| Value::String(utc_string(b.utc_us_of(k))));
    let silence = |ch: Option<u8>, from: u64, to: u64, b: Option<TimeBase>| {
        let gap = to.saturating_sub(from) as f64 / rate_hz;
        let mut v = json!({
            "type": "silence",
            "channel": ch,
            "from_sample": from,
            "to_sample": to,
            "gap_s": (gap * 1e6).round() / 1e6,
            "max_silence_s": max_silence_s,
        });
        if let (Some(f), Some(t), Value::Object(m)) = (utc(b, from), utc(b, to), &mut v) {
            m.insert("utc_from".into(), f);
            m.insert("utc_to".into(), t);
        }
        v
    };
    let mut end = 0u64;
    for f in frames {
        let Frame::Message { message, .. } = f else {
            continue;
        };
        let k = message_sample(message);
        end = end.max(k);
        if let Some(tb) = TimeBase::of(message) {
            base = Some(tb);
            start.get_or_insert(tb.sample);
        }
        if let Message::Heartbeat {
            sample,
            channel,
            dropped,
            ..
        } = *message
        {
            let from = match last.get(&channel) {
                Some(&(s, d)) => {
                    if dropped > d {
                        out.push(json!({
                            "type": "dropped",
                            "channel": channel,
                            "sample": sample,
                            "dropped": dropped,
                            "rise": dropped - d,
                        }));
                    }
                    s
                }
                None => start.unwrap_or(0),
            };
            if sample.saturating_sub(from) as f64 / rate_hz > max_silence_s {
                out.push(silence(Some(channel), from, sample, base));
            }
            last.insert(channel, (sample, dropped));
        }
    }
    if last.is_empty() {
        out.push(silence(None, start.unwrap_or(0), end, base));
    }
    out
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

/// Decodes a frame stream and writes one JSON object per line to `out` ([`stream_json`]).
pub fn decode_to_json_lines<W: Write>(
    bytes: &[u8],
    rate_hz: Option<f64>,
    out: &mut W,
) -> Result<DecodeSummary, DecodeError> {
    let (frames, trailing) = decode_frames(bytes);
    let (lines, refused) = stream_json(&frames, rate_hz);
    for l in &lines {
        writeln!(out, "{l}")?;
    }
    Ok(DecodeSummary {
        frames: frames.len() - refused,
        refused,
        trailing,
    })
}

/// The rate a stream's times are in: `rate_hz` if given, else its first supported time
/// base's.
pub fn stream_rate(frames: &[Frame], rate_hz: Option<f64>) -> Option<f64> {
    rate_hz.or_else(|| {
        frames.iter().find_map(|f| match f {
            Frame::Message { message, .. } => TimeBase::of(message).map(|b| b.rate_hz()),
            Frame::Error { .. } => None,
        })
    })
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
            vec!["stuck", "clipping", "gap", "offset", "frozen", "rate", "axes", "bit7"]
        );
        assert!(fault_names(Faults::NONE).is_empty());
    }

    /// Reference times from `date -u -d @SECONDS` (GNU coreutils), not from this code.
    #[test]
    fn utc_strings_and_their_parser_agree_with_the_calendar() {
        for (secs, text) in [
            (0i64, "1970-01-01T00:00:00"),
            (951_782_400, "2000-02-29T00:00:00"),
            (1_234_567_890, "2009-02-13T23:31:30"),
            (1_800_000_000, "2027-01-15T08:00:00"),
            (4_102_444_799, "2099-12-31T23:59:59"),
        ] {
            let us = i128::from(secs) * 1_000_000 + 123_456;
            assert_eq!(utc_string(us), format!("{text}.123456Z"));
            assert_eq!(parse_utc(&format!("{text}.123456Z")), Some(us as u64));
            assert_eq!(
                parse_utc(&format!("{text}Z")),
                Some(secs as u64 * 1_000_000)
            );
        }
        assert_eq!(
            parse_utc("2027-01-15T08:00:00.5Z"),
            Some(1_800_000_000_500_000)
        );
        assert_eq!(parse_utc("1800000000000000"), Some(1_800_000_000_000_000));
        for bad in [
            "",
            "2027-01-15T08:00:00",
            "2027-02-29T00:00:00Z",
            "2027-13-01T00:00:00Z",
            "2027-01-15 08:00:00Z",
            "1969-12-31T23:59:59Z",
            "2027-01-15T08:00:00.1234567Z",
            "2027-01-15T24:00:00Z",
            "-5",
        ] {
            assert_eq!(parse_utc(bad), None, "{bad}");
        }
    }

    fn heartbeat(sample: u64, channel: u8, dropped: u32) -> Message {
        Message::Heartbeat {
            sample,
            channel,
            level: AlarmLevel::Normal,
            faults: Faults::NONE,
            in_event: false,
            si_m: 0.0,
            p_f: 0.0,
            dropped,
        }
    }

    fn time_base(version: u16) -> Message {
        Message::TimeBase {
            sample: 0,
            utc_us: 1_800_000_000_000_000,
            rate_mhz: 200_000,
            version,
        }
    }

    #[test]
    fn a_time_base_gives_utc_times_and_another_version_is_refused() {
        let mut msgs = vec![time_base(3)];
        msgs.extend(messages());
        let (frames, _) = decode_frames(&encode_stream(&msgs).unwrap());
        let (lines, refused) = stream_json(&frames, None);
        assert_eq!(refused, 0);
        // sample 1034 at 200 Hz = 5.17 s after the base
        assert_eq!(lines[2]["utc"], "2027-01-15T08:00:05.170000Z");
        assert_eq!(lines[2]["t_s"], 5.17, "the time base's rate");
        assert_eq!(lines[0]["type"], "time_base");
        assert_eq!(lines[0]["rate_hz"], 200.0);
        // a version-2 stream (no time base) decodes as before: no utc
        let (frames, _) = decode_frames(&encode_stream(&messages()).unwrap());
        let (lines, _) = stream_json(&frames, Some(100.0));
        for (l, m) in lines.iter().zip(messages()) {
            assert_eq!(*l, message_json(&m, Some(100.0)));
            assert!(l.get("utc").is_none());
        }
        // a stream declaring another version: an error line, its times unused
        for v in [2u16, 4] {
            let mut msgs = vec![time_base(v)];
            msgs.extend(messages());
            let (frames, _) = decode_frames(&encode_stream(&msgs).unwrap());
            let (lines, refused) = stream_json(&frames, None);
            assert_eq!(refused, 1);
            assert_eq!(lines[0]["type"], "error");
            assert!(lines[0]["reason"]
                .as_str()
                .unwrap()
                .contains(&format!("version {v}")));
            assert!(lines.iter().all(|l| l.get("utc").is_none()));
        }
    }

    /// Heartbeats every 100 samples at 200 Hz (0.5 s) on two channels; the receiver rule
    /// with 1 s (two periods) passes the whole stream and flags what is cut out.
    #[test]
    fn the_liveness_check_flags_silences_and_drops() {
        let mut msgs = vec![time_base(3)];
        for k in 1..=20u64 {
            for ch in 0..2u8 {
                msgs.push(heartbeat(100 * k - 1, ch, 0));
            }
        }
        let check = |m: &[Message]| {
            let (frames, _) = decode_frames(&encode_stream(m).unwrap());
            liveness_faults(&frames, stream_rate(&frames, None).unwrap(), 1.0)
        };
        assert!(check(&msgs).is_empty());
        // one late round (a period missing) is tolerated
        let mut one = msgs.clone();
        one.drain(11..13);
        assert!(check(&one).is_empty(), "{:?}", check(&one));
        // channel 1 silent from its heartbeat at 499 to 899: 2 s > 1 s
        let cut: Vec<Message> = msgs
            .iter()
            .copied()
            .filter(|m| !matches!(m, Message::Heartbeat { channel: 1, sample, .. } if (500..899).contains(sample)))
            .collect();
        let f = check(&cut);
        assert_eq!(f.len(), 1, "{f:?}");
        assert_eq!(f[0]["type"], "silence");
        assert_eq!(f[0]["channel"], 1);
        assert_eq!(
            (f[0]["from_sample"].clone(), f[0]["to_sample"].clone()),
            (json!(499), json!(899))
        );
        assert_eq!(f[0]["gap_s"], 2.0);
        assert_eq!(f[0]["utc_from"], "2027-01-15T08:00:02.495000Z");
        // a stream that is silent from its start
        let late: Vec<Message> = msgs
            .iter()
            .copied()
            .filter(|m| !matches!(m, Message::Heartbeat { sample, .. } if *sample < 400))
            .collect();
        assert_eq!(check(&late).len(), 2, "both channels, from the time base");
        // no heartbeat at all
        let f = check(&[time_base(3), Message::EventStart { sample: 1000 }]);
        assert_eq!(f.len(), 1);
        assert!(f[0]["channel"].is_null());
        // a rise of the dropped count
        let mut dropped = msgs.clone();
        dropped[21] = heartbeat(1099, 0, 3);
        dropped[23] = heartbeat(1199, 0, 3);
        let f = check(&dropped);
        assert_eq!(f.len(), 1);
        assert_eq!(
            (f[0]["type"].clone(), f[0]["rise"].clone()),
            (json!("dropped"), json!(3))
        );
    }
}
