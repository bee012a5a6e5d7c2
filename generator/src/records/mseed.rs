//! miniSEED records (FDSN miniSEED 2 and 3): integer counts of a station, converted with a gain.
//!
//! The records are decoded by the `miniseed-rs` crate (v2 and v3; Steim1, Steim2, int16,
//! int32, float32, float64). This module frames the file itself, one record after the other,
//! and checks each header before the crate sees it, so that a corrupt header is an error that
//! names the file and the record's byte offset, never a panic, a loop or an allocation sized by
//! a header count:
//!
//! * v2: the 48-byte fixed header (ASCII sequence number, quality `D`/`R`/`Q`/`M`, ASCII
//!   codes, a big-endian start time in range), a blockette chain whose offsets strictly
//!   increase and that holds a blockette 1000 (record length 2^7..2^20 bytes, within the
//!   file), a data offset within the record;
//! * v3: the 40-byte header, the record length 40 + identifier + extra headers + payload at
//!   most [`MAX_RECORD_BYTES`] and within the file (the crate checks the CRC-32C);
//! * both: the sample count at most what the payload can hold in its encoding (Steim2 packs at
//!   most 7 samples a 32-bit word), a positive finite sample rate, and for Steim the last
//!   sample equal to the frame's reverse integration constant (a corrupt frame decodes to
//!   other values).
//!
//! Records of zero samples (log, timing or detection records) are skipped.
//!
//! **Channels**: the records are grouped by `NET.STA.LOC.CHA` (location may be empty:
//! `IU.ANMO..HNE`); [`MseedOptions::channel`] selects some (see [`matches_selector`]); each
//! selected channel becomes one [`Record`] whose component is its identifier, in identifier
//! order.
//!
//! **Continuity**: within a channel the records are taken in start-time order. A record that
//! starts within half a sample of where the previous one ended continues it; one that starts
//! later leaves a **gap**, one that starts earlier **overlaps**. Both are refused with the
//! channel, the times and the offset of the record (a record is one uniform series: filling a
//! gap would invent ground motion). The one exception is an exact duplicate of the previous
//! record (same start, same samples, as archives that merged two feeds hold), which is dropped
//! and counted in the record's notes. All records of a channel must have one sample rate.
//!
//! **Gain**: acceleration (m/s²) = counts / gain, the gain in counts per m/s² from
//! [`MseedOptions::gain`] or a station file (see [`StationTable`]); then the mean of the
//! record is removed (the counts carry the digitiser's offset), as for K-NET. Time t = 0 is the
//! first sample; its UTC time is kept in the notes.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use miniseed_rs::{MseedRecord, Samples};

use super::{stem, Format, Record, RecordError, RecordMeta, MAX_ABS_ACC_MPS2, MAX_DT_S};

/// Name of the station file looked for beside a miniSEED file when no gain is given.
pub const STATION_FILE: &str = "STATIONS.txt";

/// Largest miniSEED 3 record accepted (bytes), as libmseed's limit.
pub const MAX_RECORD_BYTES: usize = 10 << 20;

/// How to read a miniSEED file.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct MseedOptions {
    /// Channels to read (see [`matches_selector`]); `None`: every channel.
    pub channel: Option<String>,
    /// Gain in counts per m/s², for every channel read; overrides a station file.
    pub gain: Option<f64>,
    /// Station file; `None`: [`STATION_FILE`] beside the record, when it exists.
    pub stations: Option<PathBuf>,
}

/// True when `bytes` start like a miniSEED 3 record (`MS`, version 3) or a miniSEED 2 fixed
/// header (six digits or spaces, a quality code, a first blockette at or after byte 48).
pub fn looks_like(bytes: &[u8]) -> bool {
    if bytes.len() >= 3 && bytes[0] == b'M' && bytes[1] == b'S' && bytes[2] == 3 {
        return true;
    }
    bytes.len() >= 48
        && bytes[..6].iter().all(|b| b.is_ascii_digit() || *b == b' ')
        && matches!(bytes[6], b'D' | b'R' | b'Q' | b'M')
        && matches!(bytes[7], b' ' | 0)
        && u16::from_be_bytes([bytes[46], bytes[47]]) >= 48
}

/// Checks the syntax of a channel selector: `NET.STA.LOC.CHA` (four dot-separated codes,
/// location possibly empty) or a channel code alone; letters, digits, `-`, `*`, `?`.
pub fn check_selector(sel: &str) -> Result<(), String> {
    let parts: Vec<&str> = sel.split('.').collect();
    if parts.len() != 1 && parts.len() != 4 {
        return Err(format!(
            "`{sel}`: a channel is NET.STA.LOC.CHA (four codes) or a channel code such as HNE"
        ));
    }
    let ok = |c: char| c.is_ascii_alphanumeric() || matches!(c, '-' | '*' | '?');
    if sel.is_empty() || sel.len() > 64 || !sel.chars().all(|c| c == '.' || ok(c)) {
        return Err(format!(
            "`{sel}`: codes hold letters, digits, `-` and the wildcards `*` and `?`"
        ));
    }
    Ok(())
}

/// True when channel `id` (`NET.STA.LOC.CHA`) matches the selector `sel`: four
/// dot-separated globs matched code by code (`*` any run, `?` one character; an empty
/// location also matches `--`), or one glob matched against the channel code alone (`HN?`).
/// Case-insensitive.
pub fn matches_selector(sel: &str, id: &str) -> bool {
    let sel = sel.to_ascii_uppercase();
    let id = id.to_ascii_uppercase();
    let codes: Vec<&str> = id.split('.').collect();
    let parts: Vec<&str> = sel.split('.').collect();
    match (parts.len(), codes.len()) {
        (1, 4) => glob(parts[0].as_bytes(), codes[3].as_bytes()),
        (4, 4) => parts.iter().zip(&codes).enumerate().all(|(k, (p, c))| {
            glob(p.as_bytes(), c.as_bytes()) || (k == 2 && c.is_empty() && *p == "--")
        }),
        _ => false,
    }
}

/// Glob match with `*` and `?`, iterative with one backtrack point (linear in practice).
fn glob(p: &[u8], s: &[u8]) -> bool {
    let (mut i, mut j) = (0, 0);
    let mut star: Option<(usize, usize)> = None;
    while j < s.len() {
        if i < p.len() && (p[i] == b'?' || p[i] == s[j]) {
            i += 1;
            j += 1;
        } else if i < p.len() && p[i] == b'*' {
            star = Some((i, j));
            i += 1;
        } else if let Some((si, sj)) = star {
            i = si + 1;
            j = sj + 1;
            star = Some((si, sj + 1));
        } else {
            return false;
        }
    }
    p[i..].iter().all(|&c| c == b'*')
}

/// Gains of a station file: one line per channel, `NET.STA.LOC.CHA GAIN` (whitespace or a
/// comma between), the gain in counts per m/s²; the identifier may hold globs
/// (`JP.TSK.*.HN?`); the first matching line applies; `#` starts a comment. For example:
///
/// ```text
/// # channel        counts per m/s2
/// XX.BRG1.00.HNE   41943.04
/// XX.BRG1.00.HN?   41943.04
/// ```
#[derive(Debug, Clone, PartialEq, Default)]
pub struct StationTable {
    /// File read.
    pub path: PathBuf,
    /// (selector, gain, 1-based line).
    pub entries: Vec<(String, f64, usize)>,
}

impl StationTable {
    /// Reads a station file.
    pub fn read(path: &Path) -> Result<StationTable, RecordError> {
        let text = std::fs::read_to_string(path).map_err(|source| RecordError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        StationTable::parse(path, &text)
    }

    /// Parses the text of a station file.
    pub fn parse(path: &Path, text: &str) -> Result<StationTable, RecordError> {
        let bad = |line: usize, reason: String| RecordError::Malformed {
            path: path.to_path_buf(),
            line,
            reason,
        };
        let mut entries = Vec::new();
        for (k, l) in text.lines().enumerate() {
            let l = l.split('#').next().unwrap_or("").trim();
            if l.is_empty() {
                continue;
            }
            let f: Vec<&str> = l
                .split(|c: char| c.is_whitespace() || c == ',')
                .filter(|s| !s.is_empty())
                .collect();
            if f.len() != 2 {
                return Err(bad(
                    k + 1,
                    format!("expected `NET.STA.LOC.CHA GAIN`, found {} fields", f.len()),
                ));
            }
            if f[0].split('.').count() != 4 {
                return Err(bad(k + 1, format!("`{}` is not NET.STA.LOC.CHA", f[0])));
            }
            check_selector(f[0]).map_err(|e| bad(k + 1, e))?;
            let g: f64 = f[1]
                .parse()
                .map_err(|_| bad(k + 1, format!("gain `{}` is not a number", f[1])))?;
            if !(g > 0.0 && g.is_finite()) {
                return Err(bad(
                    k + 1,
                    format!(
                        "gain {} must be positive and finite (counts per m/s2)",
                        f[1]
                    ),
                ));
            }
            entries.push((f[0].to_owned(), g, k + 1));
        }
        Ok(StationTable {
            path: path.to_path_buf(),
            entries,
        })
    }

    /// Gain of channel `id` and the line that gave it.
    pub fn gain(&self, id: &str) -> Option<(f64, usize)> {
        self.entries
            .iter()
            .find(|(sel, _, _)| matches_selector(sel, id))
            .map(|(_, g, l)| (*g, *l))
    }
}

/// One decoded record with where it came from.
struct Piece {
    offset: usize,
    start_ns: i128,
    rate: f64,
    values: Vec<f64>,
    version: u8,
    encoding: &'static str,
}

/// Reads every selected channel of a miniSEED file (see the module docs).
pub fn read(path: &Path, opts: &MseedOptions) -> Result<Vec<Record>, RecordError> {
    let bytes = std::fs::read(path).map_err(|source| RecordError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    parse(path, &bytes, opts)
}

/// Parses the bytes of a miniSEED file (see the module docs).
pub fn parse(path: &Path, bytes: &[u8], opts: &MseedOptions) -> Result<Vec<Record>, RecordError> {
    let err = |offset: usize, reason: String| RecordError::Mseed {
        path: path.to_path_buf(),
        offset,
        reason,
    };
    let mut channels: BTreeMap<String, Vec<Piece>> = BTreeMap::new();
    let mut offset = 0;
    while offset < bytes.len() {
        let rest = &bytes[offset..];
        if rest.iter().all(|&b| b == 0 || b == b' ') {
            break; // padding after the last record
        }
        let frame = frame(rest).map_err(|e| err(offset, e))?;
        if let Some(n) = frame.samples {
            let rec =
                miniseed_rs::decode(&rest[..frame.len]).map_err(|e| err(offset, e.to_string()))?;
            let piece = piece(&rec, &rest[..frame.len], frame.data_start, n, offset)
                .map_err(|e| err(offset, e))?;
            let id = format!(
                "{}.{}.{}.{}",
                rec.network, rec.station, rec.location, rec.channel
            );
            channels.entry(id).or_default().push(piece);
        }
        offset += frame.len;
    }
    if channels.is_empty() {
        return Err(err(0, "no record holds samples".into()));
    }
    let available = channels.keys().cloned().collect::<Vec<_>>().join(", ");
    let selected: Vec<(String, Vec<Piece>)> = channels
        .into_iter()
        .filter(|(id, _)| {
            opts.channel
                .as_deref()
                .map(|s| matches_selector(s, id))
                .unwrap_or(true)
        })
        .collect();
    if selected.is_empty() {
        return Err(RecordError::NoComponent {
            path: path.to_path_buf(),
            component: opts.channel.clone().unwrap_or_default(),
            available,
        });
    }
    let table = match (&opts.gain, &opts.stations) {
        (Some(_), _) => None,
        (None, Some(p)) => Some(StationTable::read(p)?),
        (None, None) => {
            let beside = path.parent().unwrap_or(Path::new(".")).join(STATION_FILE);
            if beside.is_file() {
                Some(StationTable::read(&beside)?)
            } else {
                None
            }
        }
    };
    let several = selected.len() > 1;
    let mut out = Vec::with_capacity(selected.len());
    for (id, pieces) in selected {
        let (gain, gain_from) = match (opts.gain, &table) {
            (Some(g), _) => (g, "--gain".to_owned()),
            (None, Some(t)) => match t.gain(&id) {
                Some((g, line)) => (g, format!("{}:{line}", t.path.display())),
                None => {
                    return Err(RecordError::NoGain {
                        path: path.to_path_buf(),
                        channel: id,
                    })
                }
            },
            (None, None) => {
                return Err(RecordError::NoGain {
                    path: path.to_path_buf(),
                    channel: id,
                })
            }
        };
        if !(gain > 0.0 && gain.is_finite()) {
            return Err(err(0, format!("gain {gain} must be positive and finite")));
        }
        let name = if several {
            format!("{}_{id}", stem(path))
        } else {
            stem(path)
        };
        out.push(assemble(path, &id, pieces, gain, &gain_from, name)?);
    }
    Ok(out)
}

/// One record of integer counts, as a SeedLink packet carries it.
#[derive(Debug, Clone, PartialEq)]
pub struct CountsRecord {
    /// `NET.STA.LOC.CHA`.
    pub id: String,
    /// UTC of the first sample, ns since 1970-01-01.
    pub start_ns: i128,
    /// Sample rate, Hz.
    pub rate_hz: f64,
    /// The samples, counts.
    pub counts: Vec<i32>,
}

/// Decodes the one record `bytes` hold with the checks of a file's records (module docs);
/// integer encodings only (a digitiser's counts). `Ok(None)`: a record without samples (log,
/// timing or detection).
pub fn counts_record(bytes: &[u8]) -> Result<Option<CountsRecord>, String> {
    let f = frame(bytes)?;
    let Some(n) = f.samples else {
        return Ok(None);
    };
    let rec = miniseed_rs::decode(&bytes[..f.len]).map_err(|e| e.to_string())?;
    if !matches!(rec.samples, Samples::Int(_)) {
        return Err(format!(
            "{} samples: a stream of counts is integer (int16, int32, Steim1, Steim2)",
            encoding_name(&rec)
        ));
    }
    let p = piece(&rec, &bytes[..f.len], f.data_start, n, 0)?;
    Ok(Some(CountsRecord {
        id: format!(
            "{}.{}.{}.{}",
            rec.network, rec.station, rec.location, rec.channel
        ),
        start_ns: p.start_ns,
        rate_hz: p.rate,
        // integers decoded into f64, exact
        counts: p.values.iter().map(|&v| v as i32).collect(),
    }))
}

/// UTC `ns` since the epoch as a miniSEED time (year and day of the year).
pub fn nano_time(ns: i128) -> miniseed_rs::NanoTime {
    let secs = ns.div_euclid(1_000_000_000);
    let days = secs.div_euclid(86_400) as i64;
    let sod = secs.rem_euclid(86_400) as i64;
    let (y, _, _) = civil_from_days(days);
    miniseed_rs::NanoTime {
        year: y as u16,
        day: (days - days_from_civil(y, 1, 1) + 1) as u16,
        hour: (sod / 3600) as u8,
        minute: (sod / 60 % 60) as u8,
        second: (sod % 60) as u8,
        nanosecond: ns.rem_euclid(1_000_000_000) as u32,
    }
}

/// The counts of channel `NET.STA.LOC.CHA` from `start_ns` (UTC, ns since the epoch; a v2
/// header keeps 100 µs) at `rate_hz` as 512-byte miniSEED 2 Steim2 records, each holding as
/// many samples as fit, as a station's digitiser sends them.
pub fn write_counts(
    id: &str,
    start_ns: i128,
    rate_hz: f64,
    counts: &[i32],
) -> Result<Vec<Vec<u8>>, String> {
    let parts: Vec<&str> = id.split('.').collect();
    let [net, sta, loc, cha] = parts[..] else {
        return Err(format!("{id}: expected NET.STA.LOC.CHA"));
    };
    let make = |i: usize, n: usize| {
        let t = start_ns + (i as f64 * 1e9 / rate_hz).round() as i128;
        let rec = MseedRecord::new()
            .with_nslc(net, sta, loc, cha)
            .with_start_time(nano_time(t))
            .with_sample_rate(rate_hz)
            .with_encoding(miniseed_rs::EncodingFormat::Steim2)
            .with_samples(Samples::Int(counts[i..i + n].to_vec()));
        miniseed_rs::encode(&rec).ok()
    };
    let mut out = Vec::new();
    let mut i = 0;
    while i < counts.len() {
        // the most samples that fit (448 payload bytes, at most 7 samples a 32-bit word)
        let (mut lo, mut hi) = (1, (counts.len() - i).min(800));
        let mut best = make(i, 1).ok_or_else(|| format!("{id}: sample {i} does not encode"))?;
        while lo < hi {
            let mid = (lo + hi).div_ceil(2);
            match make(i, mid) {
                Some(b) => {
                    lo = mid;
                    best = b;
                }
                None => hi = mid - 1,
            }
        }
        out.push(best);
        i += lo;
    }
    Ok(out)
}

/// Framing of one record: its length, where its payload starts, and its sample count
/// (`None`: a record without samples, skipped).
struct Frame {
    len: usize,
    data_start: usize,
    samples: Option<usize>,
}

fn be16(b: &[u8], i: usize) -> usize {
    u16::from_be_bytes([b[i], b[i + 1]]) as usize
}

fn le16(b: &[u8], i: usize) -> usize {
    u16::from_le_bytes([b[i], b[i + 1]]) as usize
}

fn le32(b: &[u8], i: usize) -> usize {
    u32::from_le_bytes([b[i], b[i + 1], b[i + 2], b[i + 3]]) as usize
}

/// Largest number of samples `bytes` of payload can hold in encoding `code`.
fn capacity(code: u8, bytes: usize) -> Result<usize, String> {
    Ok(match code {
        1 => bytes / 2,
        3 | 4 => bytes / 4,
        5 => bytes / 8,
        // 64-byte frames of 16 words, the first the control word: at most 4 (Steim1) or 7
        // (Steim2) differences a word
        10 => bytes / 64 * 15 * 4,
        11 => bytes / 64 * 15 * 7,
        _ => {
            let name = match code {
                0 => "text",
                2 => "int24",
                12..=18 => "GEOSCOPE / CDSN / Graefenberg",
                19 => "Steim3",
                30..=33 => "SRO / HGLP / DWWSSN / RSTN",
                _ => "unknown",
            };
            return Err(format!(
                "data encoding {code} ({name}) is not read (int16, int32, float32, float64, \
                 Steim1 and Steim2 are)"
            ));
        }
    })
}

/// Checks the header of the record at the start of `rest` and frames it.
fn frame(rest: &[u8]) -> Result<Frame, String> {
    if rest.len() >= 3 && rest[0] == b'M' && rest[1] == b'S' && rest[2] == 3 {
        return frame_v3(rest);
    }
    if rest.len() < 48 {
        return Err(format!(
            "{} bytes left, less than a miniSEED 2 fixed header (48 bytes)",
            rest.len()
        ));
    }
    if !(rest[..6].iter().all(|b| b.is_ascii_digit() || *b == b' ')
        && matches!(rest[6], b'D' | b'R' | b'Q' | b'M'))
    {
        return Err(
            "not a miniSEED record: neither a miniSEED 3 header (`MS`, version 3) \
                    nor a miniSEED 2 fixed header (sequence number, quality D/R/Q/M)"
                .into(),
        );
    }
    if !rest[8..20].iter().all(|b| (0x20..0x7f).contains(b)) {
        return Err("station, location, channel or network code is not ASCII".into());
    }
    let (year, day) = (be16(rest, 20), be16(rest, 22));
    if !(1900..=2500).contains(&year) || !(1..=366).contains(&day) {
        return Err(format!(
            "start time year {year} day {day} out of range (a little-endian miniSEED 2 header \
             is not read)"
        ));
    }
    // the blockette chain: strictly increasing offsets, so that every walk over it ends
    let mut b1000 = None;
    let mut at = be16(rest, 46);
    if at < 48 {
        return Err(format!(
            "first blockette at byte {at}, inside the 48-byte fixed header"
        ));
    }
    let mut prev = 47;
    while at + 4 <= rest.len() {
        if at <= prev {
            return Err(format!(
                "blockette chain goes back to byte {at} (after byte {prev})"
            ));
        }
        let kind = be16(rest, at);
        if kind == 1000 && b1000.is_none() {
            if at + 8 > rest.len() {
                return Err("blockette 1000 truncated".into());
            }
            b1000 = Some(at);
        }
        let next = be16(rest, at + 2);
        if next == 0 {
            break;
        }
        prev = at;
        at = next;
    }
    let b = b1000.ok_or("no blockette 1000: the record length and encoding are unknown")?;
    let (code, power) = (rest[b + 4], rest[b + 6]);
    if !(7..=20).contains(&power) {
        return Err(format!(
            "record length 2^{power} bytes out of range (2^7..2^20)"
        ));
    }
    let len = 1usize << power;
    if len > rest.len() {
        return Err(format!(
            "record truncated: its header gives {len} bytes, the file holds {} more",
            rest.len()
        ));
    }
    if b + 8 > len {
        return Err("blockette 1000 lies beyond the record length".into());
    }
    let n = be16(rest, 30);
    if n == 0 {
        return Ok(Frame {
            len,
            data_start: len,
            samples: None,
        });
    }
    let data = be16(rest, 44);
    if !(48..len).contains(&data) {
        return Err(format!("data offset {data} outside the record (48..{len})"));
    }
    let cap = capacity(code, len - data)?;
    if n > cap {
        return Err(format!(
            "header declares {n} samples, more than the {} payload bytes can hold ({cap})",
            len - data
        ));
    }
    Ok(Frame {
        len,
        data_start: data,
        samples: Some(n),
    })
}

fn frame_v3(rest: &[u8]) -> Result<Frame, String> {
    if rest.len() < 40 {
        return Err(format!(
            "{} bytes left, less than a miniSEED 3 header (40 bytes)",
            rest.len()
        ));
    }
    let (sid, extra, data) = (rest[33] as usize, le16(rest, 34), le32(rest, 36));
    let len = 40 + sid + extra + data;
    if len > MAX_RECORD_BYTES {
        return Err(format!(
            "record length {len} bytes beyond the {MAX_RECORD_BYTES} bytes accepted"
        ));
    }
    if len > rest.len() {
        return Err(format!(
            "record truncated: its header gives {len} bytes, the file holds {} more",
            rest.len()
        ));
    }
    let n = le32(rest, 24);
    if n == 0 {
        return Ok(Frame {
            len,
            data_start: len,
            samples: None,
        });
    }
    let cap = capacity(rest[15], data)?;
    if n > cap {
        return Err(format!(
            "header declares {n} samples, more than the {data} payload bytes can hold ({cap})"
        ));
    }
    Ok(Frame {
        len,
        data_start: 40 + sid + extra,
        samples: Some(n),
    })
}

/// Days from 1970-01-01 to the civil date y-m-d (proleptic Gregorian).
fn days_from_civil(y: i64, m: i64, d: i64) -> i64 {
    let y = if m <= 2 { y - 1 } else { y };
    let era = y.div_euclid(400);
    let yoe = y - era * 400;
    let mp = (m + 9) % 12;
    let doy = (153 * mp + 2) / 5 + d - 1;
    let doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
    era * 146_097 + doe - 719_468
}

/// Civil date of a day count from 1970-01-01.
fn civil_from_days(z: i64) -> (i64, i64, i64) {
    let z = z + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    (
        if m <= 2 {
            yoe + era * 400 + 1
        } else {
            yoe + era * 400
        },
        m,
        d,
    )
}

/// UTC text of a time in nanoseconds since 1970-01-01 (microsecond resolution).
pub fn utc(ns: i128) -> String {
    let s = ns.div_euclid(1_000_000_000);
    let frac = ns.rem_euclid(1_000_000_000) / 1000;
    let (days, sod) = (s.div_euclid(86_400) as i64, s.rem_euclid(86_400) as i64);
    let (y, m, d) = civil_from_days(days);
    format!(
        "{y:04}-{m:02}-{d:02}T{:02}:{:02}:{:02}.{frac:06}Z",
        sod / 3600,
        sod / 60 % 60,
        sod % 60
    )
}

fn encoding_name(rec: &MseedRecord) -> &'static str {
    use miniseed_rs::EncodingFormat as E;
    match rec.encoding {
        E::Int16 => "int16",
        E::Int32 => "int32",
        E::Float32 => "float32",
        E::Float64 => "float64",
        E::Steim1 => "Steim1",
        E::Steim2 => "Steim2",
    }
}

/// Checks a decoded record and keeps its samples and timing.
fn piece(
    rec: &MseedRecord,
    raw: &[u8],
    data_start: usize,
    n: usize,
    offset: usize,
) -> Result<Piece, String> {
    let t = rec.start_time;
    if !(1..=366).contains(&t.day)
        || t.hour > 23
        || t.minute > 59
        || t.second > 60
        || t.nanosecond >= 1_000_000_000
    {
        return Err(format!("start time {t} out of range"));
    }
    let days = days_from_civil(t.year as i64, 1, 1) + t.day as i64 - 1;
    let start_ns =
        (days as i128 * 86_400 + t.hour as i128 * 3600 + t.minute as i128 * 60 + t.second as i128)
            * 1_000_000_000
            + t.nanosecond as i128;
    // miniSEED 3 writes a sample period (s) as a negative rate
    let rate = match rec.format_version {
        miniseed_rs::FormatVersion::V3 if rec.sample_rate < 0.0 => -1.0 / rec.sample_rate,
        _ => rec.sample_rate,
    };
    if !(rate.is_finite() && rate > 0.0 && 1.0 / rate <= MAX_DT_S) {
        return Err(format!(
            "sample rate {rate} Hz: a strong-motion channel samples at {} Hz or more",
            1.0 / MAX_DT_S
        ));
    }
    let values: Vec<f64> = match &rec.samples {
        Samples::Int(v) => {
            if matches!(
                rec.encoding,
                miniseed_rs::EncodingFormat::Steim1 | miniseed_rs::EncodingFormat::Steim2
            ) {
                // frame 0 word 2: the reverse integration constant, the last sample
                let w = raw
                    .get(data_start + 8..data_start + 12)
                    .ok_or("Steim payload shorter than one frame")?;
                let w = [w[0], w[1], w[2], w[3]];
                let xn = match rec.byte_order {
                    miniseed_rs::ByteOrder::Big => i32::from_be_bytes(w),
                    miniseed_rs::ByteOrder::Little => i32::from_le_bytes(w),
                };
                if v.last() != Some(&xn) {
                    return Err(format!(
                        "{} data corrupt: the last sample {} differs from the reverse \
                         integration constant {xn}",
                        encoding_name(rec),
                        v.last().copied().unwrap_or_default()
                    ));
                }
            }
            v.iter().map(|&c| c as f64).collect()
        }
        Samples::Float(v) => v.iter().map(|&c| c as f64).collect(),
        Samples::Double(v) => v.clone(),
    };
    if values.len() != n {
        return Err(format!(
            "header declares {n} samples, {} decoded",
            values.len()
        ));
    }
    if let Some(k) = values.iter().position(|v| !v.is_finite()) {
        return Err(format!("sample {k} is not finite"));
    }
    Ok(Piece {
        offset,
        start_ns,
        rate,
        values,
        version: match rec.format_version {
            miniseed_rs::FormatVersion::V2 => 2,
            miniseed_rs::FormatVersion::V3 => 3,
        },
        encoding: encoding_name(rec),
    })
}

/// Joins the records of one channel into a record (continuity, gain, offset removal).
fn assemble(
    path: &Path,
    id: &str,
    mut pieces: Vec<Piece>,
    gain: f64,
    gain_from: &str,
    name: String,
) -> Result<Record, RecordError> {
    let err = |offset: usize, reason: String| RecordError::Mseed {
        path: path.to_path_buf(),
        offset,
        reason,
    };
    pieces.sort_by_key(|p| p.start_ns);
    let rate = pieces[0].rate;
    let dt = 1.0 / rate;
    let dt_ns = 1e9 / rate;
    let t0 = pieces[0].start_ns;
    let mut counts: Vec<f64> = Vec::new();
    let mut duplicates = 0;
    let mut versions = Vec::new();
    let mut encodings = Vec::new();
    let mut prev: Option<usize> = None;
    for (k, p) in pieces.iter().enumerate() {
        if (p.rate - rate).abs() > 1e-9 * rate {
            return Err(err(
                p.offset,
                format!(
                    "{id}: sample rate {} Hz, the channel's first record has {rate} Hz",
                    p.rate
                ),
            ));
        }
        if !counts.is_empty() {
            let expected = t0 as f64 + counts.len() as f64 * dt_ns;
            let off = p.start_ns as f64 - expected;
            if off.abs() > 0.5 * dt_ns {
                if let Some(q) = prev.map(|i| &pieces[i]) {
                    if q.start_ns == p.start_ns && q.values == p.values {
                        duplicates += 1;
                        continue;
                    }
                }
                let end = utc(expected.round() as i128);
                let start = utc(p.start_ns);
                let what = if off > 0.0 {
                    format!("gap of {:.6} s", off * 1e-9)
                } else {
                    format!("overlap of {:.6} s", -off * 1e-9)
                };
                return Err(err(
                    p.offset,
                    format!(
                        "{id}: {what}: the data end at {end}, this record starts at {start} \
                         (a gap or overlap is not filled: cut the file at it or merge the data)"
                    ),
                ));
            }
        }
        if !versions.contains(&p.version) {
            versions.push(p.version);
        }
        if !encodings.contains(&p.encoding) {
            encodings.push(p.encoding);
        }
        let t = dt * (counts.len() + p.values.len()).saturating_sub(1) as f64;
        if t > super::MAX_DURATION_S {
            return Err(err(
                p.offset,
                format!(
                    "{id}: the channel lasts beyond the {} s a record may last",
                    super::MAX_DURATION_S
                ),
            ));
        }
        counts.extend_from_slice(&p.values);
        prev = Some(k);
    }
    let mut acc: Vec<f64> = counts.iter().map(|c| c / gain).collect();
    if let Some(i) = acc
        .iter()
        .position(|a| !(a.is_finite() && a.abs() <= MAX_ABS_ACC_MPS2))
    {
        // the piece holding sample i
        let mut n = 0;
        let mut at = pieces[0].offset;
        for p in &pieces {
            if i < n + p.values.len() {
                at = p.offset;
                break;
            }
            n += p.values.len();
        }
        return Err(err(
            at,
            format!(
                "{id}: {} counts / gain {gain} = {:e} m/s2, beyond the {MAX_ABS_ACC_MPS2} m/s2 \
                 (100 g) a ground motion can reach (wrong gain?)",
                counts[i], acc[i]
            ),
        ));
    }
    let mean = acc.iter().sum::<f64>() / acc.len() as f64;
    acc.iter_mut().for_each(|a| *a -= mean);
    let mut codes = id.split('.');
    let (net, sta) = (
        codes.next().unwrap_or_default(),
        codes.next().unwrap_or_default(),
    );
    let mut notes = vec![
        format!(
            "miniSEED {}, {}; first sample at {}",
            versions
                .iter()
                .map(|v| format!("v{v}"))
                .collect::<Vec<_>>()
                .join("+"),
            encodings.join("+"),
            utc(t0)
        ),
        format!("gain {gain} counts per m/s2 ({gain_from})"),
        format!("record mean {:.4} counts removed", mean * gain),
    ];
    if duplicates > 0 {
        notes.push(format!("{duplicates} duplicate records dropped"));
    }
    Ok(Record {
        name,
        dt,
        acc,
        meta: RecordMeta {
            source: Some(path.to_path_buf()),
            format: Format::MiniSeed,
            unit: None,
            component: Some(id.to_owned()),
            event: None,
            station: Some(format!("{net}.{sta}")),
            magnitude: None,
            number: None,
            notes,
        },
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn selectors_match_codes() {
        assert!(matches_selector("HN?", "XX.BRG1.00.HNE"));
        assert!(!matches_selector("HN?", "XX.BRG1.00.BHE"));
        assert!(matches_selector("xx.brg1.00.hne", "XX.BRG1.00.HNE"));
        assert!(matches_selector("XX.*.--.HNZ", "XX.BRG1..HNZ"));
        assert!(matches_selector("*.*.*.*", "XX.BRG1..HNZ"));
        assert!(!matches_selector("XX.BRG1.00.HNE", "XX.BRG1.10.HNE"));
        assert!(matches_selector("XX.B*1.00.H*", "XX.BRG1.00.HNE"));
        assert!(!matches_selector("XX.B*2.00.H*", "XX.BRG1.00.HNE"));
        assert!(check_selector("XX.BRG1..HNE").is_ok());
        assert!(check_selector("XX.BRG1.HNE").is_err());
        assert!(check_selector("HN[EN]").is_err());
    }

    #[test]
    fn utc_of_known_times() {
        assert_eq!(utc(0), "1970-01-01T00:00:00.000000Z");
        // 2011-03-11 05:46:18 UTC (Tohoku) = 1299822378 s
        assert_eq!(
            utc(1_299_822_378_000_000_000 + 250_000_000),
            "2011-03-11T05:46:18.250000Z"
        );
        // day 60 of the leap year 2024 is 29 February
        assert_eq!(
            days_from_civil(2024, 1, 1) + 59,
            days_from_civil(2024, 2, 29)
        );
    }

    #[test]
    fn station_file_lines() {
        let t = StationTable::parse(
            Path::new("S.txt"),
            "# comment\nXX.BRG1.00.HNE 1000\n\nXX.*.*.HN?, 2e4 # all others\n",
        )
        .unwrap();
        assert_eq!(t.gain("XX.BRG1.00.HNE"), Some((1000.0, 2)));
        assert_eq!(t.gain("XX.BRG2.00.HNN"), Some((2e4, 4)));
        assert_eq!(t.gain("YY.BRG2.00.HNN"), None);
        let e = StationTable::parse(Path::new("S.txt"), "XX.BRG1.00.HNE -3\n").unwrap_err();
        assert!(e.to_string().starts_with("S.txt:1:"), "{e}");
        let e = StationTable::parse(Path::new("S.txt"), "\nBRG1.HNE 3\n").unwrap_err();
        assert!(e.to_string().starts_with("S.txt:2:"), "{e}");
    }
}
