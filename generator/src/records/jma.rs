//! JMA strong-motion CSV (the Japan Meteorological Agency's intensity-network download).
//!
//! Shift_JIS text, CRLF line endings, a 7-line header, then comma-separated `NS,EW,UD`:
//!
//! ```text
//! SITE CODE= 9CF<station name in Japanese>   ,lat,lon,...
//!  LAT.=   32.6476
//!  LON.=  130.6842
//!  SAMPLING RATE= 100Hz
//!  UNIT  = gal(cm/s/s)
//! INITIAL TIME = 2016 04 14 21 26 20
//!  NS,EW,UD
//! 0.000,0.001,-0.002
//! ```
//!
//! Each column becomes one [`Record`] named `<stem>_<column>`, in m/s²; no offset removal (the
//! file is already zero-based).

use std::path::Path;

use super::{
    check_dt, check_duration, scaled_value, stem, Format, Record, RecordError, RecordMeta, Unit,
};

/// True when the bytes start like a JMA CSV (`SITE CODE=` in the first line).
pub fn looks_like(bytes: &[u8]) -> bool {
    let head = &bytes[..bytes.len().min(64)];
    head.windows(10).any(|w| w == b"SITE CODE=")
}

/// Reads every component of a JMA CSV file.
pub fn read_jma(path: &Path) -> Result<Vec<Record>, RecordError> {
    let bytes = std::fs::read(path).map_err(|source| RecordError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    parse(path, &bytes)
}

/// Parses a JMA CSV file from its bytes (decoded from Shift_JIS).
pub fn parse(path: &Path, bytes: &[u8]) -> Result<Vec<Record>, RecordError> {
    let (text, _, _) = encoding_rs::SHIFT_JIS.decode(bytes);
    let bad = |line: usize, reason: String| RecordError::Malformed {
        path: path.to_path_buf(),
        line,
        reason,
    };
    let mut rate: Option<(f64, usize)> = None;
    let mut unit: Option<Unit> = None;
    let mut unit_line = 0;
    let mut columns: Option<Vec<String>> = None;
    let mut station = None;
    let mut initial = None;
    let mut data: Vec<Vec<f64>> = Vec::new();
    let mut last = 0;
    for (k, raw) in text.lines().enumerate() {
        let line_no = k + 1;
        last = line_no;
        let l = raw.trim();
        if l.is_empty() {
            continue;
        }
        if columns.is_none() {
            let up = l.to_ascii_uppercase();
            let after_eq = || l.split_once('=').map(|(_, v)| v.trim()).unwrap_or("");
            if up.starts_with("SITE CODE") {
                station = after_eq().split(',').next().map(|s| s.trim().to_owned());
            } else if up.starts_with("SAMPLING RATE") {
                let v = after_eq();
                let num = v.trim_end_matches(|c: char| c.is_ascii_alphabetic()).trim();
                let f = num
                    .parse::<f64>()
                    .map_err(|_| bad(line_no, format!("sampling rate `{v}`")))?;
                rate = Some((f, line_no));
            } else if up.starts_with("UNIT") {
                unit_line = line_no;
                let v = after_eq();
                unit = Some(Unit::parse(v).ok_or_else(|| RecordError::UnknownUnit {
                    path: path.to_path_buf(),
                    line: line_no,
                    unit: v.to_owned(),
                })?);
            } else if up.starts_with("INITIAL TIME") {
                initial = Some(after_eq().to_owned());
            } else if l.split(',').all(|c| {
                let c = c.trim();
                !c.is_empty() && c.parse::<f64>().is_err()
            }) && l.contains(',')
            {
                let cols: Vec<String> = l.split(',').map(|c| c.trim().to_owned()).collect();
                data = vec![Vec::new(); cols.len()];
                columns = Some(cols);
            }
            continue;
        }
        let f: Vec<&str> = l.split(',').map(str::trim).collect();
        if f.len() != data.len() {
            return Err(bad(
                line_no,
                format!("expected {} fields, found {}", data.len(), f.len()),
            ));
        }
        // the unit is declared in the header, before the column line (checked below if not)
        let c_si = unit.map(Unit::to_si).unwrap_or(1.0);
        for (col, tok) in data.iter_mut().zip(f) {
            col.push(scaled_value(path, line_no, tok, 1.0, c_si)?);
        }
    }
    let columns =
        columns.ok_or_else(|| bad(last.max(1), "no column line (e.g. `NS,EW,UD`)".into()))?;
    let (f, f_line) = rate.ok_or_else(|| bad(1, "no `SAMPLING RATE` line".into()))?;
    let dt = check_dt(path, f_line, 1.0 / f)?;
    let unit = unit.ok_or_else(|| RecordError::UnknownUnit {
        path: path.to_path_buf(),
        line: unit_line.max(1),
        unit: "(none declared)".into(),
    })?;
    if data.first().map(|c| c.is_empty()).unwrap_or(true) {
        return Err(RecordError::Empty {
            path: path.to_path_buf(),
            line: last,
        });
    }
    check_duration(path, f_line, dt, data[0].len())?;
    let c = unit.to_si();
    Ok(columns
        .into_iter()
        .zip(data)
        .map(|(name, vals)| Record {
            name: format!("{}_{}", stem(path), name),
            dt,
            acc: vals.into_iter().map(|v| v * c).collect(),
            meta: RecordMeta {
                source: Some(path.to_path_buf()),
                format: Format::JmaCsv,
                unit: Some(unit),
                component: Some(name),
                station: station.clone(),
                event: initial.clone().map(|t| format!("initial time {t} JST")),
                ..RecordMeta::default()
            },
        })
        .collect())
}
