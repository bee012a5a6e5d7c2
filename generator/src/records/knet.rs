//! K-NET / KiK-net ASCII records (NIED), one component per file.
//!
//! A 17-line header of `key value` pairs (the key fills columns 1-18), then integer counts,
//! 8 per line:
//!
//! ```text
//! Origin Time       2011/03/11 14:46:00
//! ...
//! Mag.              9.0
//! Station Code      MYG004
//! Sampling Freq(Hz) 100Hz
//! Dir.              N-S
//! Scale Factor      3920(gal)/6182761
//! Max. Acc. (gal)   2700.325
//! Memo.
//!   -2924  -2924  ...
//! ```
//!
//! Acceleration (gal) = count × num / den from `Scale Factor num(gal)/den`; the mean of the
//! whole record is then removed, as NIED's own conversion prescribes (the counts carry an
//! offset), and the result converted to m/s². dt = 1 / sampling frequency.

use std::path::Path;

use super::{
    check_dt, check_duration, scaled_value, stem, Format, Record, RecordError, RecordMeta, Unit,
};

/// True when `text` starts like a K-NET / KiK-net ASCII file.
pub fn looks_like(text: &str) -> bool {
    let first = text.lines().next().unwrap_or("").trim_start();
    first.starts_with("Origin Time") && text.contains("Scale Factor")
}

/// Reads a K-NET / KiK-net ASCII file.
pub fn read_knet(path: &Path) -> Result<Record, RecordError> {
    let bytes = std::fs::read(path).map_err(|source| RecordError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    parse(path, &super::decode_text(&bytes))
}

/// Parses K-NET / KiK-net ASCII text.
pub fn parse(path: &Path, text: &str) -> Result<Record, RecordError> {
    let bad = |line: usize, reason: String| RecordError::Malformed {
        path: path.to_path_buf(),
        line,
        reason,
    };
    let lines: Vec<&str> = text.lines().collect();
    let mut freq: Option<(f64, usize)> = None;
    let mut scale: Option<f64> = None;
    let mut scale_line = 0;
    let mut meta = RecordMeta {
        source: Some(path.to_path_buf()),
        format: Format::Knet,
        unit: Some(Unit::Gal),
        ..RecordMeta::default()
    };
    let mut data_start = None;
    for (k, l) in lines.iter().enumerate() {
        let line_no = k + 1;
        let value = |key: &str| l.trim_start().strip_prefix(key).map(str::trim);
        if let Some(v) = value("Sampling Freq(Hz)") {
            let num = v.trim_end_matches(|c: char| c.is_ascii_alphabetic());
            let f = num
                .trim()
                .parse::<f64>()
                .map_err(|_| bad(line_no, format!("sampling frequency `{v}`")))?;
            freq = Some((f, line_no));
        } else if let Some(v) = value("Scale Factor") {
            scale_line = line_no;
            // `3920(gal)/6182761`
            let (num, den) = v
                .split_once('/')
                .ok_or_else(|| bad(line_no, format!("scale factor `{v}`")))?;
            let (num_v, unit_t) = match num.find('(') {
                Some(i) => (&num[..i], &num[i..]),
                None => (num, "(gal)"),
            };
            if Unit::parse(unit_t) != Some(Unit::Gal) {
                return Err(RecordError::UnknownUnit {
                    path: path.to_path_buf(),
                    line: line_no,
                    unit: unit_t.to_owned(),
                });
            }
            let a: f64 = num_v
                .trim()
                .parse()
                .map_err(|_| bad(line_no, format!("scale numerator `{num_v}`")))?;
            let b: f64 = den
                .trim()
                .parse()
                .map_err(|_| bad(line_no, format!("scale denominator `{den}`")))?;
            if !(b != 0.0 && (a / b).is_finite()) {
                return Err(bad(line_no, format!("scale factor `{v}` is not finite")));
            }
            scale = Some(a / b);
        } else if let Some(v) = value("Station Code") {
            meta.station = Some(v.to_owned());
        } else if let Some(v) = value("Dir.") {
            meta.component = Some(v.to_owned());
        } else if let Some(v) = value("Mag.") {
            meta.magnitude = v.parse().ok();
        } else if let Some(v) = value("Origin Time") {
            meta.event = Some(format!("origin {v}"));
        } else if l.trim_start().starts_with("Memo.") {
            data_start = Some(k + 1);
            break;
        }
    }
    let start = data_start.ok_or_else(|| {
        bad(
            lines.len().max(1),
            "no `Memo.` line ending the header".into(),
        )
    })?;
    let (f, f_line) = freq.ok_or_else(|| bad(1, "no `Sampling Freq(Hz)` line".into()))?;
    let dt = check_dt(path, f_line, 1.0 / f)?;
    let scale = scale.ok_or_else(|| bad(scale_line.max(1), "no `Scale Factor` line".into()))?;
    let mut acc = Vec::new();
    for (k, l) in lines.iter().enumerate().skip(start) {
        for tok in l.split_whitespace() {
            acc.push(scaled_value(path, k + 1, tok, scale, Unit::Gal.to_si())?);
        }
    }
    if acc.is_empty() {
        return Err(RecordError::Empty {
            path: path.to_path_buf(),
            line: lines.len(),
        });
    }
    check_duration(path, f_line, dt, acc.len())?;
    // every value is within the bound, so the mean and the offset-free values are finite
    let mean = acc.iter().sum::<f64>() / acc.len() as f64;
    acc.iter_mut()
        .for_each(|a| *a = (*a - mean) * Unit::Gal.to_si());
    meta.notes
        .push(format!("record mean {mean:.4} gal removed"));
    let name = match &meta.component {
        Some(c) => format!("{}_{}", stem(path), c),
        None => stem(path),
    };
    Ok(Record {
        name,
        dt,
        acc,
        meta,
    })
}
