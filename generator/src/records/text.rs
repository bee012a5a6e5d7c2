//! Plain-text records: two-column `time acc`, single-column with a declared dt, and the
//! textbook `ELCENTRO.DAT` layout.
//!
//! Two-column files: fields separated by blanks, tabs, commas or semicolons; leading lines
//! whose first field is not a number are a header (a header may name the unit: `acc_g`,
//! `acc [gal]`, `(m/s2)`...); blank lines are ignored anywhere. The time step is
//! dt = (t_{n-1} - t_0)/(n - 1) and every step must agree with the first within 5 % + 2 µs (printing
//! resolution), else [`RecordError::BadDt`] names the line. A declared `dt_override` replaces
//! the time column's step (needed for the NGA-West1 Coolwater files whose time column steps by
//! a rounded 0.003 s). The first sample is placed at t = 0 whatever t_0 is (a note records t_0).

use std::path::Path;

use super::{
    check_converted, check_dt, check_duration, decode_text, parse_value, scaled_value, stem,
    Format, Record, RecordError, RecordMeta, Unit,
};

fn read_text(path: &Path) -> Result<String, RecordError> {
    let bytes = std::fs::read(path).map_err(|source| RecordError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    Ok(decode_text(&bytes))
}

fn fields(line: &str) -> impl Iterator<Item = &str> {
    line.split(|c: char| c.is_whitespace() || c == ',' || c == ';')
        .filter(|s| !s.is_empty())
}

/// Reads a two-column `time acc` file. `unit` declares the unit of the second column; `None`
/// asks for it in the header. `dt_override` replaces the step of the time column.
pub fn read_two_column(
    path: &Path,
    unit: Option<Unit>,
    dt_override: Option<f64>,
) -> Result<Record, RecordError> {
    parse_two_column(path, &read_text(path)?, unit, dt_override)
}

/// The unit named in header text, if any (`g`, `gal`/`cm/s2`, `m/s2`).
fn unit_from_header(header: &str) -> Option<Unit> {
    let h = header.to_ascii_lowercase();
    if h.contains("gal") || h.contains("cm/s") {
        return Some(Unit::Gal);
    }
    if h.contains("m/s") {
        return Some(Unit::MetersPerSecond2);
    }
    let g_marks = [
        "[g]",
        "(g)",
        "_g",
        " g ",
        "in g",
        "units of g",
        "unit: g",
        "unit=g",
    ];
    if g_marks.iter().any(|m| h.contains(m)) || h.trim_end().ends_with(" g") {
        return Some(Unit::G);
    }
    None
}

/// Parses two-column text (`path` names the file in errors).
pub fn parse_two_column(
    path: &Path,
    text: &str,
    unit: Option<Unit>,
    dt_override: Option<f64>,
) -> Result<Record, RecordError> {
    let bad = |line: usize, reason: String| RecordError::Malformed {
        path: path.to_path_buf(),
        line,
        reason,
    };
    let mut header = String::new();
    let mut times = Vec::new();
    let mut vals = Vec::new();
    let mut lines_of = Vec::new();
    let mut last_line = 0;
    for (k, l) in text.lines().enumerate() {
        let line_no = k + 1;
        last_line = line_no;
        let f: Vec<&str> = fields(l).collect();
        if f.is_empty() {
            continue;
        }
        if times.is_empty() && f[0].parse::<f64>().is_err() {
            header.push_str(l);
            header.push('\n');
            continue;
        }
        if f.len() != 2 {
            return Err(bad(
                line_no,
                format!("expected 2 fields `time acc`, found {}", f.len()),
            ));
        }
        times.push(parse_value(path, line_no, f[0])?);
        vals.push(parse_value(path, line_no, f[1])?);
        lines_of.push(line_no);
    }
    if vals.is_empty() {
        return Err(RecordError::Empty {
            path: path.to_path_buf(),
            line: last_line.max(1),
        });
    }
    let unit = match unit.or_else(|| unit_from_header(&header)) {
        Some(u) => u,
        None => {
            return Err(RecordError::UnknownUnit {
                path: path.to_path_buf(),
                line: 1,
                unit: if header.trim().is_empty() {
                    "(none declared)".into()
                } else {
                    header.lines().next().unwrap_or("").trim().to_owned()
                },
            })
        }
    };
    let n = vals.len();
    let dt = match dt_override {
        Some(d) => check_dt(path, lines_of[0], d)?,
        None => {
            if n < 2 {
                return Err(RecordError::BadDt {
                    path: path.to_path_buf(),
                    line: lines_of[0],
                    dt: f64::NAN,
                    reason: "one sample only: the time step cannot be read".into(),
                });
            }
            let first = check_dt(path, lines_of[1], times[1] - times[0])?;
            let tol = 0.05 * first + 2e-6;
            for i in 1..n {
                let step = times[i] - times[i - 1];
                if (step - first).abs() > tol {
                    return Err(RecordError::BadDt {
                        path: path.to_path_buf(),
                        line: lines_of[i],
                        dt: step,
                        reason: format!("time column not uniform (first step {first} s)"),
                    });
                }
            }
            // The mean step is less sensitive to the printing resolution of the time column.
            check_dt(
                path,
                lines_of[n - 1],
                (times[n - 1] - times[0]) / (n - 1) as f64,
            )?
        }
    };
    check_duration(path, lines_of[0], dt, n)?;
    let c = unit.to_si();
    // the unit is known only after the header: each value is checked once converted
    for (v, &line) in vals.iter().zip(&lines_of) {
        if !(v * c).is_finite() || (v * c).abs() > super::MAX_ABS_ACC_MPS2 {
            check_converted(path, line, &format!("{v:e}"), v * c)?;
        }
    }
    let mut meta = RecordMeta {
        source: Some(path.to_path_buf()),
        format: Format::TwoColumn,
        unit: Some(unit),
        ..RecordMeta::default()
    };
    if times[0] != 0.0 {
        meta.notes.push(format!(
            "time column starts at {} s; first sample placed at t = 0",
            times[0]
        ));
    }
    if dt_override.is_some() {
        meta.notes
            .push(format!("dt = {dt} s declared, time column ignored"));
    }
    Ok(Record {
        name: stem(path),
        dt,
        acc: vals.into_iter().map(|v| v * c).collect(),
        meta,
    })
}

/// Reads a file of acceleration values only (any number per line) at a declared `dt` and
/// `unit`, skipping the first `skip_lines` lines (a header).
pub fn read_single_column(
    path: &Path,
    unit: Unit,
    dt: f64,
    skip_lines: usize,
) -> Result<Record, RecordError> {
    parse_single_column(path, &read_text(path)?, unit, dt, skip_lines)
}

/// Parses single-column text (see [`read_single_column`]).
pub fn parse_single_column(
    path: &Path,
    text: &str,
    unit: Unit,
    dt: f64,
    skip_lines: usize,
) -> Result<Record, RecordError> {
    let dt = check_dt(path, 1, dt)?;
    let c = unit.to_si();
    let mut acc = Vec::new();
    let mut last = 0;
    for (k, l) in text.lines().enumerate().skip(skip_lines) {
        last = k + 1;
        for tok in fields(l) {
            acc.push(scaled_value(path, k + 1, tok, c, 1.0)?);
        }
    }
    if acc.is_empty() {
        return Err(RecordError::Empty {
            path: path.to_path_buf(),
            line: last.max(1),
        });
    }
    check_duration(path, 1, dt, acc.len())?;
    Ok(Record {
        name: stem(path),
        dt,
        acc,
        meta: RecordMeta {
            source: Some(path.to_path_buf()),
            format: Format::SingleColumn,
            unit: Some(unit),
            ..RecordMeta::default()
        },
    })
}

/// Parses the `ELCENTRO.DAT` layout: free header lines that state
/// `<n> points at equal spacing of <dt> sec` and `The units are (g)`, a line
/// `*** Begin data ***`, values (8F10.5), a line `*** End Data ***`.
pub fn parse_elcentro_dat(path: &Path, text: &str) -> Result<Record, RecordError> {
    let bad = |line: usize, reason: String| RecordError::Malformed {
        path: path.to_path_buf(),
        line,
        reason,
    };
    let mut npts: Option<(usize, usize)> = None;
    let mut dt: Option<(f64, usize)> = None;
    let mut unit: Option<Unit> = None;
    let mut unit_line = 1;
    let mut acc_raw = Vec::new();
    let mut in_data = false;
    let mut ended = false;
    let mut last = 0;
    for (k, l) in text.lines().enumerate() {
        let line_no = k + 1;
        last = line_no;
        let low = l.to_ascii_lowercase();
        if !in_data {
            if low.contains("begin data") {
                in_data = true;
                continue;
            }
            if let Some(p) = low.find("points at equal spacing of") {
                let n_tok = low[..p].split_whitespace().last().unwrap_or("");
                let n = n_tok
                    .parse::<usize>()
                    .map_err(|_| bad(line_no, format!("point count `{n_tok}` is not a count")))?;
                npts = Some((n, line_no));
                let rest = &low[p + "points at equal spacing of".len()..];
                let d_tok = rest.split_whitespace().next().unwrap_or("");
                let d = d_tok
                    .parse::<f64>()
                    .map_err(|_| bad(line_no, format!("spacing `{d_tok}` is not a number")))?;
                dt = Some((check_dt(path, line_no, d)?, line_no));
            }
            if let Some(p) = low.find("units are") {
                unit_line = line_no;
                let u = low[p + "units are".len()..].trim().trim_end_matches('.');
                unit = Some(Unit::parse(u).ok_or_else(|| RecordError::UnknownUnit {
                    path: path.to_path_buf(),
                    line: line_no,
                    unit: u.to_owned(),
                })?);
            }
            continue;
        }
        if low.contains("end data") {
            ended = true;
            break;
        }
        // the unit is declared in the header, before the data (refused below if not)
        let c_si = unit.map(Unit::to_si).unwrap_or(1.0);
        for tok in l.split_whitespace() {
            acc_raw.push(scaled_value(path, line_no, tok, 1.0, c_si)?);
        }
    }
    if !in_data {
        return Err(bad(last.max(1), "no `*** Begin data ***` line".into()));
    }
    let (dt, _) =
        dt.ok_or_else(|| bad(1, "header gives no `points at equal spacing of`".into()))?;
    let unit = unit.ok_or_else(|| RecordError::UnknownUnit {
        path: path.to_path_buf(),
        line: unit_line,
        unit: "(none declared)".into(),
    })?;
    if acc_raw.is_empty() {
        return Err(RecordError::Empty {
            path: path.to_path_buf(),
            line: last,
        });
    }
    if let Some((n, line)) = npts {
        if n != acc_raw.len() {
            return Err(RecordError::NptsMismatch {
                path: path.to_path_buf(),
                line,
                declared: n,
                found: acc_raw.len(),
            });
        }
    }
    check_duration(path, npts.map(|(_, l)| l).unwrap_or(1), dt, acc_raw.len())?;
    let mut meta = RecordMeta {
        source: Some(path.to_path_buf()),
        format: Format::ElCentroDat,
        unit: Some(unit),
        ..RecordMeta::default()
    };
    if !ended {
        meta.notes.push("no `*** End Data ***` line".into());
    }
    let c = unit.to_si();
    Ok(Record {
        name: stem(path),
        dt,
        acc: acc_raw.into_iter().map(|v| v * c).collect(),
        meta,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn two_column_with_header_unit() {
        let t = "time_s,acc_gal\n0.0,1.0\n0.01,2.0\n\n0.02,-3.0\n";
        let r = parse_two_column(Path::new("x.csv"), t, None, None).unwrap();
        assert_eq!(r.acc, vec![0.01, 0.02, -0.03]);
        assert!((r.dt - 0.01).abs() < 1e-15);
    }

    #[test]
    fn two_column_without_unit_is_an_error() {
        let t = "0.0 1.0\n0.01 2.0\n";
        let e = parse_two_column(Path::new("x.txt"), t, None, None).unwrap_err();
        assert!(matches!(e, RecordError::UnknownUnit { line: 1, .. }), "{e}");
    }

    #[test]
    fn non_uniform_time_names_the_line() {
        let t = "0.0 1\n0.01 2\n0.03 3\n0.04 4\n";
        let e = parse_two_column(Path::new("x.txt"), t, Some(Unit::G), None).unwrap_err();
        assert!(matches!(e, RecordError::BadDt { line: 3, .. }), "{e}");
    }

    #[test]
    fn single_column_declared() {
        let t = "header\n1 2 3\n4\n";
        let r =
            parse_single_column(Path::new("s.txt"), t, Unit::MetersPerSecond2, 0.02, 1).unwrap();
        assert_eq!(r.acc, vec![1.0, 2.0, 3.0, 4.0]);
        assert!(parse_single_column(Path::new("s.txt"), t, Unit::G, 0.0, 1).is_err());
    }
}
