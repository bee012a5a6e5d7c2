//! The bridges to assess: a frequency or pier properties, and the line CSV of many bridges.

use std::fmt::Write as _;
use std::path::Path;

use serde::{Deserialize, Serialize};

use super::AssessError;
use crate::bridge::{BridgeProperties, Equivalent, Sdof};
use crate::records::manifest::csv_fields;

/// Section set names known to [`section_set`].
pub const SECTION_SETS: [&str; 1] = ["table1"];

/// Columns of a line CSV, in the order [`write_line_csv`] writes them.
pub const LINE_COLUMNS: [&str; 6] = [
    "name",
    "chainage_km",
    "freq_hz",
    "pier_height_m",
    "sections",
    "zeta",
];

/// The girder and pier properties of a named section set (`table1`: the paper's Table 1
/// bridge, docs/PARAMETERS.md section 8.1); `None` for an unknown name.
pub fn section_set(name: &str) -> Option<BridgeProperties> {
    match name.trim().to_ascii_lowercase().as_str() {
        "table1" => Some(BridgeProperties::table1()),
        _ => None,
    }
}

/// How a bridge's frequency is given.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum BridgeSpec {
    /// The lateral frequency f (Hz) directly.
    Frequency {
        /// f (Hz).
        f_hz: f64,
    },
    /// Girder and pier properties and the pier height (eq. 6-7).
    Pier {
        /// Name of the section set the properties come from (or "custom").
        sections: String,
        /// The properties (their `zeta` is not used: see [`BridgeInput::zeta`]).
        props: BridgeProperties,
        /// Pier height h (m).
        pier_height_m: f64,
    },
}

/// One bridge to assess.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BridgeInput {
    /// Name (for a line), `None` for a single bridge.
    pub name: Option<String>,
    /// Chainage along the line (km), if on a line.
    pub chainage_km: Option<f64>,
    /// The frequency or the properties.
    pub spec: BridgeSpec,
    /// Bridge SDOF damping ratio; `None`: the table's `bridge_damping`.
    pub zeta: Option<f64>,
    /// 1-based line of the line CSV it came from, for error messages.
    pub row: Option<usize>,
}

impl BridgeInput {
    /// A bridge of given frequency (Hz), table damping.
    pub fn frequency(f_hz: f64) -> BridgeInput {
        BridgeInput {
            name: None,
            chainage_km: None,
            spec: BridgeSpec::Frequency { f_hz },
            zeta: None,
            row: None,
        }
    }

    /// A bridge of section set `sections` with properties `props` and pier height `h` (m).
    pub fn pier(sections: &str, props: BridgeProperties, h: f64) -> BridgeInput {
        BridgeInput {
            name: None,
            chainage_km: None,
            spec: BridgeSpec::Pier {
                sections: sections.into(),
                props,
                pier_height_m: h,
            },
            zeta: None,
            row: None,
        }
    }

    /// Text naming the bridge in errors: `bridge `B3` (row 4)` or `the bridge`.
    pub fn label(&self) -> String {
        match (&self.name, self.row) {
            (Some(n), Some(r)) => format!("bridge `{n}` (row {r})"),
            (Some(n), None) => format!("bridge `{n}`"),
            (None, Some(r)) => format!("bridge of row {r}"),
            (None, None) => "the bridge".into(),
        }
    }
}

/// How the frequency was obtained.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum FrequencySource {
    /// Given directly.
    Given,
    /// From the properties (eq. 6-7), with the quantities of the equivalent SDOF.
    PierProperties {
        /// Section set.
        sections: String,
        /// m_u, m_p, m_eq, k_eq, f.
        equivalent: Equivalent,
    },
}

/// The bridge SDOF used for the assessment.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BridgeFrequency {
    /// The SDOF (f in Hz, damping ratio).
    pub sdof: Sdof,
    /// How f was obtained.
    pub source: FrequencySource,
}

/// Frequency and damping of `input`; damping `None` takes `default_zeta`.
pub fn bridge_frequency(
    input: &BridgeInput,
    default_zeta: f64,
) -> Result<BridgeFrequency, AssessError> {
    let zeta = input.zeta.unwrap_or(default_zeta);
    let wrap = |source| AssessError::Bridge {
        bridge: input.label(),
        source,
    };
    match &input.spec {
        BridgeSpec::Frequency { f_hz } => Ok(BridgeFrequency {
            sdof: Sdof::try_from_frequency(*f_hz, zeta).map_err(wrap)?,
            source: FrequencySource::Given,
        }),
        BridgeSpec::Pier {
            sections,
            props,
            pier_height_m,
        } => {
            let eq = props.try_equivalent(*pier_height_m).map_err(wrap)?;
            let sdof = Sdof::try_from_frequency(eq.sdof.freq_hz, zeta).map_err(wrap)?;
            Ok(BridgeFrequency {
                sdof,
                source: FrequencySource::PierProperties {
                    sections: sections.clone(),
                    equivalent: eq,
                },
            })
        }
    }
}

/// A CSV field: quoted (quotes doubled) when it holds a comma, a quote or edge spaces.
pub(super) fn csv_quote(s: &str) -> String {
    if s.contains([',', '"']) || s.trim() != s {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_owned()
    }
}

/// Parses the text of a line CSV (see [`read_line_csv`]); `path` only names the file in errors.
pub fn parse_line_csv(text: &str, path: &Path) -> Result<Vec<BridgeInput>, AssessError> {
    let row_err = |row: usize, reason: String| AssessError::LineRow {
        path: path.to_path_buf(),
        row,
        reason,
    };
    let mut lines = text
        .lines()
        .enumerate()
        .map(|(i, l)| (i + 1, l.trim_start_matches('\u{feff}')))
        .filter(|(_, l)| !l.trim().is_empty() && !l.trim_start().starts_with('#'));
    let Some((hrow, header)) = lines.next() else {
        return Err(row_err(1, "no header row".into()));
    };
    let cols: Vec<String> = csv_fields(header)
        .into_iter()
        .map(|c| c.to_ascii_lowercase())
        .collect();
    let mut idx = [None; 6];
    for (k, c) in cols.iter().enumerate() {
        match LINE_COLUMNS.iter().position(|n| n == c) {
            Some(p) if idx[p].is_none() => idx[p] = Some(k),
            Some(_) => return Err(row_err(hrow, format!("column `{c}` appears twice"))),
            None => {
                return Err(AssessError::UnknownColumn {
                    path: path.to_path_buf(),
                    row: hrow,
                    column: c.clone(),
                    known: LINE_COLUMNS.join(", "),
                })
            }
        }
    }
    for need in [0, 1] {
        if idx[need].is_none() {
            return Err(row_err(
                hrow,
                format!("missing column `{}`", LINE_COLUMNS[need]),
            ));
        }
    }
    if idx[2].is_none() && idx[3].is_none() {
        return Err(row_err(
            hrow,
            "need a `freq_hz` or a `pier_height_m` column".into(),
        ));
    }
    let mut out = Vec::new();
    for (row, line) in lines {
        let f = csv_fields(line);
        if f.len() != cols.len() {
            return Err(row_err(
                row,
                format!("{} fields, the header has {}", f.len(), cols.len()),
            ));
        }
        let get = |k: usize| idx[k].map(|i| f[i].as_str()).filter(|s| !s.is_empty());
        let num = |k: usize| -> Result<Option<f64>, AssessError> {
            get(k)
                .map(|s| {
                    s.parse::<f64>()
                        .ok()
                        .filter(|v| v.is_finite())
                        .ok_or_else(|| {
                            row_err(
                                row,
                                format!("`{}` = `{s}` is not a number", LINE_COLUMNS[k]),
                            )
                        })
                })
                .transpose()
        };
        let name = get(0)
            .ok_or_else(|| row_err(row, "empty `name`".into()))?
            .to_owned();
        let chainage =
            num(1)?.ok_or_else(|| row_err(row, format!("bridge `{name}`: empty `chainage_km`")))?;
        let spec = match (num(2)?, num(3)?) {
            (Some(f_hz), None) => {
                if get(4).is_some() {
                    return Err(row_err(
                        row,
                        format!("bridge `{name}`: `sections` given with `freq_hz` (it needs `pier_height_m`)"),
                    ));
                }
                BridgeSpec::Frequency { f_hz }
            }
            (None, Some(h)) => {
                let set = get(4).unwrap_or("table1");
                let props = section_set(set).ok_or_else(|| {
                    row_err(
                        row,
                        format!(
                            "bridge `{name}`: unknown section set `{set}` (known: {})",
                            SECTION_SETS.join(", ")
                        ),
                    )
                })?;
                BridgeSpec::Pier {
                    sections: set.to_owned(),
                    props,
                    pier_height_m: h,
                }
            }
            (Some(_), Some(_)) => {
                return Err(row_err(
                    row,
                    format!("bridge `{name}`: give `freq_hz` or `pier_height_m`, not both"),
                ))
            }
            (None, None) => {
                return Err(row_err(
                    row,
                    format!("bridge `{name}`: needs `freq_hz` or `pier_height_m`"),
                ))
            }
        };
        out.push(BridgeInput {
            name: Some(name),
            chainage_km: Some(chainage),
            spec,
            zeta: num(5)?,
            row: Some(row),
        });
    }
    if out.is_empty() {
        return Err(row_err(hrow, "no bridge rows".into()));
    }
    Ok(out)
}

/// Reads a line CSV. Header row of known columns (any order, case-insensitive): `name`,
/// `chainage_km` (required), `freq_hz` (Hz) or `pier_height_m` (m) — exactly one of them
/// filled per row —, `sections` (section-set name for a pier height, default `table1`),
/// `zeta` (damping ratio, default the table's). Lines starting with `#` and blank lines are
/// skipped; fields may be double-quoted. An unknown column or a bad row is an error naming
/// the file and the 1-based line.
pub fn read_line_csv(path: &Path) -> Result<Vec<BridgeInput>, AssessError> {
    let text = std::fs::read_to_string(path).map_err(|source| AssessError::LineIo {
        path: path.to_path_buf(),
        source,
    })?;
    parse_line_csv(&text, path)
}

/// Writes bridges as a line CSV with all of [`LINE_COLUMNS`] (floats in Rust's shortest
/// round-trip form, so [`parse_line_csv`] gives the same values back). Custom properties
/// cannot be written: a pier bridge is written by its section-set name.
pub fn write_line_csv(line: &[BridgeInput]) -> String {
    let mut s = LINE_COLUMNS.join(",");
    s.push('\n');
    let opt = |v: Option<f64>| v.map(|x| format!("{x:?}")).unwrap_or_default();
    for b in line {
        let (f, h, set) = match &b.spec {
            BridgeSpec::Frequency { f_hz } => (Some(*f_hz), None, String::new()),
            BridgeSpec::Pier {
                sections,
                pier_height_m,
                ..
            } => (None, Some(*pier_height_m), sections.clone()),
        };
        let _ = writeln!(
            s,
            "{},{},{},{},{},{}",
            csv_quote(b.name.as_deref().unwrap_or("")),
            opt(b.chainage_km),
            opt(f),
            opt(h),
            csv_quote(&set),
            opt(b.zeta)
        );
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_fields_and_quotes_round_trip() {
        let s = csv_quote("Bridge \"A\", north");
        assert_eq!(
            csv_fields(&format!("{s},1")),
            vec!["Bridge \"A\", north", "1"]
        );
    }
}
