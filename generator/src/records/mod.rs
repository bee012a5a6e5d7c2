//! Ground-motion records: readers, the built-in synthetic suite, resampling and scaling.
//!
//! A [`Record`] is one horizontal (or vertical) component of ground acceleration a_g(t_i),
//! t_i = i dt, i = 0..n-1, in **m/s²** (the readers convert from g with g = 9.80665 m/s² and
//! from gal = cm/s²). The first sample is at t = 0.
//!
//! Formats read by [`read_record`] (detected from the content, not only the extension):
//!
//! * PEER NGA `.AT2`, NGA-West2 header (`NPTS=  n, DT=  dt SEC`) and the older NGA-West1 header
//!   (`n  dt  NPTS, DT`) — [`at2`];
//! * header-less two-column `time acc` text in g: the `RSN829_*.txt` files of the FEMA folder and
//!   the Haselton/ATC-63 `SortedEQFile_*.txt` files (whose inserted zero sample at t = 0 is kept:
//!   it *is* the value at t = 0) — [`text`]; other two-column or one-column files need a declared
//!   unit, see [`text::read_two_column`] and [`text::read_single_column`], or a header that names
//!   the unit (`time_s,acc_g`, `acc [gal]`, ...);
//! * the textbook `ELCENTRO.DAT` (header, `*** Begin data ***`, 8F10.5 in g) — [`text`];
//! * K-NET / KiK-net ASCII (`Origin Time ...`, `Scale Factor 3920(gal)/6182761`) — [`knet`];
//! * JMA strong-motion CSV (Shift_JIS header, `NS,EW,UD` in gal) — [`jma`];
//! * miniSEED 2 and 3 (counts; Steim1, Steim2, integer and float encodings), one record per
//!   channel, converted with a gain in counts per m/s² — [`mseed`]; detected from the content
//!   or the extension `.mseed` / `.miniseed`.
//!
//! Every reader reports a malformed file as a [`RecordError`] that names the file and the
//! 1-based line (for miniSEED: the byte offset of the record).
//!
//! Bounds: a header count never sizes an allocation (the readers allocate from the values read
//! and compare with the declared count afterwards); a time step must lie in (0, [`MAX_DT_S`]],
//! a record must last at most [`MAX_DURATION_S`], and every value, *after* conversion to m/s²,
//! must be finite and at most [`MAX_ABS_ACC_MPS2`] in magnitude. A file outside these bounds is
//! refused with its line, before any work is sized by it.

pub mod at2;
pub mod jma;
pub mod knet;
pub mod manifest;
pub mod mseed;
pub mod synthetic;
pub mod text;

use std::fmt;
use std::path::{Path, PathBuf};

pub use manifest::{
    read_folder, read_folder_with, read_manifest, read_manifest_with, ComponentChoice,
};
pub use mseed::MseedOptions;

use crate::units::G;

/// Largest time step a record may have (s). Strong-motion records are sampled at 50 Hz or
/// faster (dt <= 0.02 s); a step of a second resolves nothing of a structure's response, and a
/// larger one is a misread header (DT = 1e6 would ask a 0.1 ms resample for 10^10 samples per
/// record second).
pub const MAX_DT_S: f64 = 1.0;

/// Longest record accepted (s), (n - 1) dt. The longest strong-motion records met (K-NET and
/// KiK-net of the 2011 Tohoku earthquake) last 300 s; half an hour bounds every resample and
/// simulation built from a record (at the vehicle's 0.1 ms step: 1.8e7 samples).
pub const MAX_DURATION_S: f64 = 1800.0;

/// Largest |ground acceleration| accepted after conversion to m/s²: 100 g. The largest PGA
/// ever recorded is about 4.4 g (Iwate-Miyagi 2008); a value beyond 100 g is a unit or scale
/// error, and values near the f64 range overflow to infinity in the spectra.
pub const MAX_ABS_ACC_MPS2: f64 = 100.0 * G;

/// Unit of acceleration values in a file.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum Unit {
    /// Standard gravity, 1 g = 9.80665 m/s².
    G,
    /// m/s².
    MetersPerSecond2,
    /// gal = cm/s² = 0.01 m/s².
    Gal,
}

impl Unit {
    /// Factor that converts a value in this unit to m/s².
    pub fn to_si(self) -> f64 {
        match self {
            Unit::G => G,
            Unit::MetersPerSecond2 => 1.0,
            Unit::Gal => 0.01,
        }
    }

    /// Parses a unit name: `g`; `m/s2`, `m/s^2`, `m/s²`, `m/s/s`, `mps2`; `gal`, `cm/s2`,
    /// `cm/s/s`, `cm/sec/sec`, `cm/s^2`. Case-insensitive, surrounding brackets ignored.
    pub fn parse(s: &str) -> Option<Unit> {
        // `gal(cm/s/s)`: try the name before the bracket, then the bracketed text.
        if let Some(i) = s.find('(') {
            if i > 0 {
                return Unit::parse(&s[..i]).or_else(|| Unit::parse(&s[i..]));
            }
        }
        let t: String = s
            .trim()
            .trim_matches(|c| matches!(c, '(' | ')' | '[' | ']' | '{' | '}'))
            .to_ascii_lowercase()
            .replace("sec", "s")
            .replace('²', "2")
            .replace("^2", "2")
            .replace(' ', "");
        match t.as_str() {
            "g" => Some(Unit::G),
            "m/s2" | "m/s/s" | "mps2" | "ms-2" | "m/s**2" => Some(Unit::MetersPerSecond2),
            "gal" | "cm/s2" | "cm/s/s" | "cms-2" | "cm/s**2" => Some(Unit::Gal),
            _ => None,
        }
    }
}

impl fmt::Display for Unit {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Unit::G => "g",
            Unit::MetersPerSecond2 => "m/s2",
            Unit::Gal => "gal",
        })
    }
}

/// File format a record was read from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
pub enum Format {
    /// Not read from a file (synthetic or built in code).
    #[default]
    Memory,
    /// PEER NGA-West2 `.AT2`.
    At2West2,
    /// PEER NGA-West1 (older) `.AT2` header.
    At2West1,
    /// Two-column `time acc` text.
    TwoColumn,
    /// One value per line (or several per line) with a declared dt.
    SingleColumn,
    /// The fixed-format `ELCENTRO.DAT` textbook file.
    ElCentroDat,
    /// K-NET / KiK-net ASCII.
    Knet,
    /// JMA strong-motion CSV.
    JmaCsv,
    /// The built-in synthetic suite.
    Synthetic,
    /// miniSEED 2 or 3 (counts and a gain).
    MiniSeed,
}

/// Optional description of a record; none of it enters the computations.
#[derive(Debug, Clone, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct RecordMeta {
    /// File the record was read from.
    pub source: Option<PathBuf>,
    /// Format of that file.
    pub format: Format,
    /// Unit of the values in the file (before conversion to m/s²).
    pub unit: Option<Unit>,
    /// Component (`MUL009`, `NS`, ...).
    pub component: Option<String>,
    /// Event description.
    pub event: Option<String>,
    /// Station description.
    pub station: Option<String>,
    /// Moment magnitude, when known.
    pub magnitude: Option<f64>,
    /// Record number in a manifest (FEMA P695 numbering 1..22), when known.
    pub number: Option<String>,
    /// Free-form notes (processing applied by the reader, e.g. "mean removed").
    pub notes: Vec<String>,
}

/// One component of ground acceleration at a constant time step.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Record {
    /// Short identifier (file stem, or `SYN01`...).
    pub name: String,
    /// Time step (s), > 0.
    pub dt: f64,
    /// Acceleration a_g(i dt) (m/s²), first sample at t = 0.
    pub acc: Vec<f64>,
    /// Description (source file, unit read, component, magnitude...).
    pub meta: RecordMeta,
}

impl Record {
    /// A record built in memory (no metadata).
    pub fn new(name: impl Into<String>, dt: f64, acc: Vec<f64>) -> Record {
        Record {
            name: name.into(),
            dt,
            acc,
            meta: RecordMeta::default(),
        }
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.acc.len()
    }

    /// True when there are no samples.
    pub fn is_empty(&self) -> bool {
        self.acc.is_empty()
    }

    /// Duration (n - 1) dt (s).
    pub fn duration(&self) -> f64 {
        self.dt * self.acc.len().saturating_sub(1) as f64
    }

    /// Peak ground acceleration PGA = max_i |a_g,i| (m/s²).
    pub fn pga(&self) -> f64 {
        crate::spectra::peak_abs(&self.acc)
    }

    /// The record multiplied by the constant c = target / PGA so that its PGA is `target`
    /// (m/s²). A record of zero PGA is returned unchanged (no division by zero).
    pub fn scaled_to_pga(&self, target: f64) -> Record {
        let pga = self.pga();
        let c = if pga > 0.0 { target / pga } else { 1.0 };
        self.scaled(c)
    }

    /// The record multiplied by a constant factor `c`.
    pub fn scaled(&self, c: f64) -> Record {
        let mut r = self.clone();
        r.acc.iter_mut().for_each(|a| *a *= c);
        r
    }

    /// The record at another time step by **linear interpolation** between samples,
    /// a(t) = a_i + (t - t_i)/dt (a_{i+1} - a_i), on t_j = j dt_new, j = 0..floor(T/dt_new).
    ///
    /// Linear interpolation is exactly the input that the Nigam-Jennings recursion assumes
    /// (piecewise-linear a_g), so *upsampling* leaves every SDOF response unchanged apart from
    /// the sampling of the peak, and it is what the vehicle integrator (dt = 1e-4 s) sees.
    /// *Downsampling* with this method applies no anti-alias filter: energy above the new
    /// Nyquist frequency 1/(2 dt_new) aliases. Use it only for dt_new <= dt, or when the record
    /// has no content above the new Nyquist frequency. `dt_new <= 0` or non-finite returns a
    /// clone.
    pub fn resampled(&self, dt_new: f64) -> Record {
        if !(dt_new > 0.0 && dt_new.is_finite()) || self.acc.len() < 2 {
            return self.clone();
        }
        let n_old = self.acc.len();
        let t_end = self.duration();
        // Small tolerance so that a duration that is an exact multiple is not lost to rounding.
        let n_new = ((t_end / dt_new) * (1.0 + 1e-12)).floor() as usize + 1;
        let mut acc = Vec::with_capacity(n_new);
        for j in 0..n_new {
            let x = j as f64 * dt_new / self.dt;
            let i = (x.floor() as usize).min(n_old - 2);
            let w = (x - i as f64).clamp(0.0, 1.0);
            acc.push(self.acc[i] + w * (self.acc[i + 1] - self.acc[i]));
        }
        let mut r = Record {
            name: self.name.clone(),
            dt: dt_new,
            acc,
            meta: self.meta.clone(),
        };
        r.meta
            .notes
            .push(format!("resampled linearly from dt = {} s", self.dt));
        r
    }
}

/// Why a record could not be read. Every variant names the file; the line is 1-based.
#[derive(Debug, thiserror::Error)]
pub enum RecordError {
    /// The file could not be opened or read.
    #[error("{path}: cannot read: {source}")]
    Io {
        /// File.
        path: PathBuf,
        /// Underlying error.
        source: std::io::Error,
    },
    /// A line that should hold data or a header field could not be parsed.
    #[error("{path}:{line}: {reason}")]
    Malformed {
        /// File.
        path: PathBuf,
        /// Line (1-based).
        line: usize,
        /// What was wrong.
        reason: String,
    },
    /// The number of values differs from the declared count (truncated or padded file).
    #[error("{path}:{line}: header declares {declared} points but the data hold {found}")]
    NptsMismatch {
        /// File.
        path: PathBuf,
        /// Line of the declaration (header line).
        line: usize,
        /// Declared number of points.
        declared: usize,
        /// Number of values found.
        found: usize,
    },
    /// A value is NaN or infinite.
    #[error("{path}:{line}: non-finite value `{text}`")]
    NonFinite {
        /// File.
        path: PathBuf,
        /// Line.
        line: usize,
        /// The offending token.
        text: String,
    },
    /// The time step is zero, negative, non-finite, or the time column is not uniform.
    #[error("{path}:{line}: bad time step {dt} s ({reason})")]
    BadDt {
        /// File.
        path: PathBuf,
        /// Line where the time step was read or found inconsistent.
        line: usize,
        /// The time step read (s).
        dt: f64,
        /// Why it is rejected.
        reason: String,
    },
    /// The unit of the values is missing or not one of g, m/s², gal.
    #[error("{path}:{line}: unknown acceleration unit `{unit}` (expected g, m/s2 or gal)")]
    UnknownUnit {
        /// File.
        path: PathBuf,
        /// Line where the unit was (or should have been) declared.
        line: usize,
        /// The unit text found.
        unit: String,
    },
    /// A value or a record outside the physical bounds of the module docs (after conversion).
    #[error("{path}:{line}: {reason}")]
    OutOfRange {
        /// File.
        path: PathBuf,
        /// Line of the value (or of the declaration that makes the record too long).
        line: usize,
        /// What is out of range, with the bound.
        reason: String,
    },
    /// No data at all.
    #[error("{path}:{line}: no acceleration values")]
    Empty {
        /// File.
        path: PathBuf,
        /// Last line read.
        line: usize,
    },
    /// The content matches no known format.
    #[error("{path}: unknown record format ({hint})")]
    UnknownFormat {
        /// File.
        path: PathBuf,
        /// What to do about it.
        hint: String,
    },
    /// A miniSEED record is corrupt or cannot be joined to the others of its channel.
    #[error("{path}: record at byte {offset}: {reason}")]
    Mseed {
        /// File.
        path: PathBuf,
        /// Byte offset of the record in the file.
        offset: usize,
        /// What was wrong.
        reason: String,
    },
    /// A miniSEED channel (in counts) has no gain.
    #[error(
        "{path}: channel {channel} is in counts: give its gain with --gain (counts per m/s2) or \
         in a station file (--stations FILE, or STATIONS.txt beside the record)"
    )]
    NoGain {
        /// File.
        path: PathBuf,
        /// Channel `NET.STA.LOC.CHA`.
        channel: String,
    },
    /// Several channels where one record is read.
    #[error("{path}: {count} channels ({available}): choose one with --channel NET.STA.LOC.CHA")]
    Ambiguous {
        /// File.
        path: PathBuf,
        /// Number of channels.
        count: usize,
        /// Their identifiers.
        available: String,
    },
    /// A requested component is not in the file.
    #[error("{path}: no component `{component}` (available: {available})")]
    NoComponent {
        /// File.
        path: PathBuf,
        /// Component asked for.
        component: String,
        /// Components present.
        available: String,
    },
}

/// Reads one record, detecting the format from the content (see the module docs).
///
/// For multi-component files (JMA CSV) it returns the first component (NS); use
/// [`read_components`] for all of them. A miniSEED file of several channels is refused
/// ([`RecordError::Ambiguous`]): use [`read_record_with`] and a channel selector.
pub fn read_record(path: &Path) -> Result<Record, RecordError> {
    read_record_with(path, &MseedOptions::default())
}

/// [`read_record`] with the options of a miniSEED file.
pub fn read_record_with(path: &Path, mseed: &MseedOptions) -> Result<Record, RecordError> {
    let mut all = read_components_with(path, mseed)?;
    if all.len() > 1 && all[0].meta.format == Format::MiniSeed {
        return Err(RecordError::Ambiguous {
            path: path.to_path_buf(),
            count: all.len(),
            available: all
                .iter()
                .filter_map(|r| r.meta.component.clone())
                .collect::<Vec<_>>()
                .join(", "),
        });
    }
    Ok(all.swap_remove(0))
}

/// Reads every component a file holds (one for most formats, three for the JMA CSV, one per
/// channel for miniSEED, which takes its gains from `STATIONS.txt` beside the file).
pub fn read_components(path: &Path) -> Result<Vec<Record>, RecordError> {
    read_components_with(path, &MseedOptions::default())
}

/// True when the extension names a miniSEED file (`.mseed`, `.miniseed`, any case).
pub fn is_mseed_path(path: &Path) -> bool {
    path.extension()
        .map(|e| {
            matches!(
                e.to_string_lossy().to_ascii_lowercase().as_str(),
                "mseed" | "miniseed"
            )
        })
        .unwrap_or(false)
}

/// [`read_components`] with the options of a miniSEED file (channel selection, gain).
pub fn read_components_with(path: &Path, mseed: &MseedOptions) -> Result<Vec<Record>, RecordError> {
    let bytes = std::fs::read(path).map_err(|source| RecordError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    if mseed::looks_like(&bytes) || is_mseed_path(path) {
        return mseed::parse(path, &bytes, mseed);
    }
    if jma::looks_like(&bytes) {
        return jma::parse(path, &bytes);
    }
    let text = decode_text(&bytes);
    let first = text
        .lines()
        .find(|l| !l.trim().is_empty())
        .unwrap_or("")
        .trim();
    if first.to_ascii_uppercase().contains("PEER") {
        return at2::parse(path, &text).map(|r| vec![r]);
    }
    if knet::looks_like(&text) {
        return knet::parse(path, &text).map(|r| vec![r]);
    }
    if text.contains("*** Begin data ***") || text.to_ascii_lowercase().contains("begin data") {
        return text::parse_elcentro_dat(path, &text).map(|r| vec![r]);
    }
    let file_name = path
        .file_name()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    let known_g_family = file_name.starts_with("SortedEQFile_")
        || (file_name.starts_with("RSN") && file_name.to_ascii_lowercase().ends_with(".txt"));
    let unit = if known_g_family { Some(Unit::G) } else { None };
    text::parse_two_column(path, &text, unit, None).map(|r| vec![r])
}

/// Text of a file: UTF-8 if valid, otherwise decoded as Shift_JIS (the only legacy encoding
/// met in the supported formats; every ASCII byte decodes to itself).
pub(crate) fn decode_text(bytes: &[u8]) -> String {
    match std::str::from_utf8(bytes) {
        Ok(s) => s.to_owned(),
        Err(_) => {
            let (s, _, _) = encoding_rs::SHIFT_JIS.decode(bytes);
            s.into_owned()
        }
    }
}

/// Parses one numeric token of a data line, rejecting NaN and infinities with the line number.
pub(crate) fn parse_value(path: &Path, line: usize, tok: &str) -> Result<f64, RecordError> {
    let v: f64 = tok.parse().map_err(|_| RecordError::Malformed {
        path: path.to_path_buf(),
        line,
        reason: format!("`{tok}` is not a number"),
    })?;
    if !v.is_finite() {
        return Err(RecordError::NonFinite {
            path: path.to_path_buf(),
            line,
            text: tok.to_owned(),
        });
    }
    Ok(v)
}

/// Parses one value of a data line and multiplies it by the unit factor `c` (to m/s², or to
/// gal for K-NET counts), refusing a result that is not finite or exceeds
/// [`MAX_ABS_ACC_MPS2`] (`c_si` converts the scaled value to m/s² for that check).
pub(crate) fn scaled_value(
    path: &Path,
    line: usize,
    tok: &str,
    c: f64,
    c_si: f64,
) -> Result<f64, RecordError> {
    let v = parse_value(path, line, tok)? * c;
    check_converted(path, line, tok, v * c_si)?;
    Ok(v)
}

/// Refuses a value `si` (m/s², converted from the text `shown` of `line`) that is not finite or
/// exceeds [`MAX_ABS_ACC_MPS2`].
pub(crate) fn check_converted(
    path: &Path,
    line: usize,
    shown: &str,
    si: f64,
) -> Result<(), RecordError> {
    if si.is_finite() && si.abs() <= MAX_ABS_ACC_MPS2 {
        Ok(())
    } else {
        Err(RecordError::OutOfRange {
            path: path.to_path_buf(),
            line,
            reason: format!(
                "`{shown}` is {si:e} m/s2 after conversion, beyond the {MAX_ABS_ACC_MPS2} m/s2 \
                 (100 g) a ground motion can reach (wrong unit or scale?)"
            ),
        })
    }
}

/// Checks a time step read at `line`: positive, finite, at most [`MAX_DT_S`].
pub(crate) fn check_dt(path: &Path, line: usize, dt: f64) -> Result<f64, RecordError> {
    let bad = |reason: String| RecordError::BadDt {
        path: path.to_path_buf(),
        line,
        dt,
        reason,
    };
    if !(dt > 0.0 && dt.is_finite()) {
        Err(bad("must be positive and finite".into()))
    } else if dt > MAX_DT_S {
        Err(bad(format!(
            "longer than {MAX_DT_S} s: no strong-motion record is sampled that coarsely"
        )))
    } else {
        Ok(dt)
    }
}

/// Checks that `n` samples at `dt` (declared at `line`) last at most [`MAX_DURATION_S`].
pub(crate) fn check_duration(
    path: &Path,
    line: usize,
    dt: f64,
    n: usize,
) -> Result<(), RecordError> {
    let t = dt * n.saturating_sub(1) as f64;
    if t <= MAX_DURATION_S {
        Ok(())
    } else {
        Err(RecordError::OutOfRange {
            path: path.to_path_buf(),
            line,
            reason: format!(
                "{n} samples at dt = {dt} s last {t} s, longer than the {MAX_DURATION_S} s \
                 a record may last"
            ),
        })
    }
}

/// File stem as a record name.
pub(crate) fn stem(path: &Path) -> String {
    path.file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "record".into())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn units_parse_and_convert() {
        assert_eq!(Unit::parse("G"), Some(Unit::G));
        assert_eq!(Unit::parse("gal(cm/s/s)"), Some(Unit::Gal));
        assert_eq!(Unit::parse("(cm/s/s)"), Some(Unit::Gal));
        assert_eq!(Unit::parse("m/s²"), Some(Unit::MetersPerSecond2));
        assert_eq!(Unit::parse("CM/SEC/SEC"), Some(Unit::Gal));
        assert_eq!(Unit::parse("furlong"), None);
        assert_eq!(Unit::G.to_si(), 9.80665);
        assert_eq!(Unit::Gal.to_si(), 0.01);
    }

    #[test]
    fn scaling_sets_pga_and_keeps_shape() {
        let r = Record::new("x", 0.01, vec![0.0, -2.0, 1.0]);
        let s = r.scaled_to_pga(3.0);
        assert!((s.pga() - 3.0).abs() < 1e-12);
        assert!((s.acc[2] - 1.5).abs() < 1e-12);
        let z = Record::new("z", 0.01, vec![0.0; 4]).scaled_to_pga(1.0);
        assert_eq!(z.acc, vec![0.0; 4]);
    }

    #[test]
    fn linear_resampling_interpolates_and_keeps_duration() {
        let r = Record::new("x", 0.02, vec![0.0, 1.0, -1.0, 0.5]);
        let f = r.resampled(0.005);
        assert_eq!(f.len(), 13);
        assert!((f.duration() - r.duration()).abs() < 1e-12);
        assert!((f.acc[2] - 0.5).abs() < 1e-12); // t = 0.01: halfway 0 -> 1
        assert!((f.acc[6] - 0.0).abs() < 1e-12); // t = 0.03: halfway 1 -> -1
        assert!((f.acc[12] - 0.5).abs() < 1e-12);
    }
}
