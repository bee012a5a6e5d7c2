//! PEER NGA `.AT2` acceleration files.
//!
//! ```text
//! line 1  PEER NGA STRONG MOTION DATABASE RECORD
//! line 2  <event>, <date>, <station>, <component>
//! line 3  ACCELERATION TIME SERIES IN UNITS OF G
//! line 4  NPTS=   2999, DT=   .0100 SEC, ...        (NGA-West2)
//!         3930    0.01000   NPTS, DT                 (NGA-West1, the older form)
//! line 5+ values, Fortran E format, any number per line
//! ```
//!
//! NPTS and DT are found by key (`NPTS`, `DT`, then `=`), because spacing and trailing text
//! differ between files; the older form gives the two numbers first. The unit follows
//! `UNITS OF` on line 3 (G, or CM/S/S = gal, or M/S/S). The number of values must equal NPTS.
//! The header DT is used as printed (Coolwater RSN848 prints `.0039`, perhaps 1/256 s; see the
//! folder README).

use std::path::Path;

use super::{
    check_dt, check_duration, scaled_value, stem, Format, Record, RecordError, RecordMeta, Unit,
};

/// Reads an `.AT2` file.
pub fn read_at2(path: &Path) -> Result<Record, RecordError> {
    let bytes = std::fs::read(path).map_err(|source| RecordError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    parse(path, &super::decode_text(&bytes))
}

/// Number that follows `key` and an `=` sign in `line`, e.g. `NPTS=  2999`.
fn keyed_number<'a>(line: &'a str, key: &str) -> Option<&'a str> {
    let upper = line.to_ascii_uppercase();
    let mut from = 0;
    while let Some(pos) = upper[from..].find(key) {
        let start = from + pos + key.len();
        let rest = &line[start..];
        let rest_t = rest.trim_start();
        if let Some(after_eq) = rest_t.strip_prefix('=') {
            let v = after_eq.trim_start();
            let end = v
                .find(|c: char| !(c.is_ascii_digit() || matches!(c, '.' | '-' | '+' | 'e' | 'E')))
                .unwrap_or(v.len());
            return Some(&v[..end]);
        }
        from = start;
    }
    None
}

/// Parses the text of an `.AT2` file (`path` only names it in errors).
pub fn parse(path: &Path, text: &str) -> Result<Record, RecordError> {
    let lines: Vec<&str> = text.lines().collect();
    let bad = |line: usize, reason: String| RecordError::Malformed {
        path: path.to_path_buf(),
        line,
        reason,
    };
    if lines.len() < 4 {
        return Err(bad(
            lines.len().max(1),
            "AT2 header needs 4 lines (title, event, units, NPTS/DT)".into(),
        ));
    }
    // Line 2: event, date, station, component.
    let desc: Vec<&str> = lines[1].split(',').map(str::trim).collect();
    // Line 3: units.
    let l3 = lines[2].to_ascii_uppercase();
    if !l3.contains("ACCELERATION") {
        return Err(bad(
            3,
            format!("not an acceleration record: `{}`", lines[2].trim()),
        ));
    }
    let unit_text = l3
        .split("UNITS OF")
        .nth(1)
        .map(|s| s.split_whitespace().next().unwrap_or("").to_owned())
        .unwrap_or_default();
    let unit = Unit::parse(&unit_text).ok_or_else(|| RecordError::UnknownUnit {
        path: path.to_path_buf(),
        line: 3,
        unit: unit_text.clone(),
    })?;
    // Line 4: NPTS and DT.
    let l4 = lines[3];
    let (npts_s, dt_s, format) = match (keyed_number(l4, "NPTS"), keyed_number(l4, "DT")) {
        (Some(n), Some(d)) => (n.to_owned(), d.to_owned(), Format::At2West2),
        _ => {
            let toks: Vec<&str> = l4.split(|c: char| c.is_whitespace() || c == ',').collect();
            let nums: Vec<&str> = toks
                .iter()
                .copied()
                .filter(|t| !t.is_empty() && t.parse::<f64>().is_ok())
                .collect();
            if nums.len() < 2 || !l4.to_ascii_uppercase().contains("NPTS") {
                return Err(bad(4, format!("no NPTS and DT in `{}`", l4.trim())));
            }
            (nums[0].to_owned(), nums[1].to_owned(), Format::At2West1)
        }
    };
    let npts: usize = npts_s
        .parse()
        .map_err(|_| bad(4, format!("NPTS `{npts_s}` is not a count")))?;
    let dt_raw: f64 = dt_s
        .parse()
        .map_err(|_| bad(4, format!("DT `{dt_s}` is not a number")))?;
    let dt = check_dt(path, 4, dt_raw)?;
    let c = unit.to_si();
    // sized by the values read, never by the header's NPTS (compared below)
    let mut acc = Vec::new();
    let mut last_line = 4;
    for (k, l) in lines.iter().enumerate().skip(4) {
        let line_no = k + 1;
        let mut any = false;
        for tok in l.split_whitespace() {
            acc.push(scaled_value(path, line_no, tok, c, 1.0)?);
            any = true;
        }
        if any {
            last_line = line_no;
        }
    }
    if acc.is_empty() {
        return Err(RecordError::Empty {
            path: path.to_path_buf(),
            line: last_line,
        });
    }
    if acc.len() != npts {
        return Err(RecordError::NptsMismatch {
            path: path.to_path_buf(),
            line: 4,
            declared: npts,
            found: acc.len(),
        });
    }
    check_duration(path, 4, dt, acc.len())?;
    let meta = RecordMeta {
        source: Some(path.to_path_buf()),
        format,
        unit: Some(unit),
        component: desc.last().map(|s| s.to_string()).filter(|s| !s.is_empty()),
        event: desc.first().map(|s| s.to_string()),
        station: if desc.len() >= 4 {
            Some(desc[2].to_string())
        } else {
            desc.get(1).map(|s| s.to_string())
        },
        ..RecordMeta::default()
    };
    Ok(Record {
        name: stem(path),
        dt,
        acc,
        meta,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn west2_and_west1_headers() {
        let w2 = "PEER NGA STRONG MOTION DATABASE RECORD\nEv, 1/1/2000, Sta, HNE\n\
                  ACCELERATION TIME SERIES IN UNITS OF G\n\
                  NPTS=      3, DT=   .0100 SEC,   0 POLE @ 30 HZ\n  .1E+00 -.2E+00\n  .5E-01\n";
        let r = parse(Path::new("a.AT2"), w2).unwrap();
        assert_eq!(r.acc.len(), 3);
        assert_eq!(r.dt, 0.01);
        assert!((r.acc[1] + 0.2 * 9.80665).abs() < 1e-12);
        assert_eq!(r.meta.format, Format::At2West2);
        assert_eq!(r.meta.component.as_deref(), Some("HNE"));

        let w1 = "PEER STRONG MOTION DATABASE RECORD. PROCESSING BY PACIFIC ENGINEERING.\n\
                  IMPERIAL VALLEY 10/15/79 2316, BONDS CORNER, 140\n\
                  ACCELERATION TIME HISTORY IN UNITS OF G\n 2    0.00500   NPTS, DT\n 0.1 0.2\n";
        let r = parse(Path::new("b.AT2"), w1).unwrap();
        assert_eq!(r.meta.format, Format::At2West1);
        assert_eq!(r.dt, 0.005);
        assert_eq!(r.acc.len(), 2);
    }

    #[test]
    fn keyed_number_finds_values() {
        assert_eq!(
            keyed_number("NPTS=   2999, DT=   .0100 SEC", "DT"),
            Some(".0100")
        );
        assert_eq!(
            keyed_number("NPTS=  12, DT= 0.01000 SEC", "NPTS"),
            Some("12")
        );
        assert_eq!(keyed_number("nothing", "DT"), None);
    }
}
