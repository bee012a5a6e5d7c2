//! Baking a campaign into the tables the products use (docs/METHOD.md section 10).
//!
//! Files written (their names are fixed so that firmware builds and `assess` can find them):
//!
//! * `derailment_fragility.drft`: the binary table of `firmware_core::table` (magic, version,
//!   postcard body, CRC32; `tables/FORMAT.md`), one entry per bridge frequency with the fit of
//!   record (moments by default), encoded with the firmware's own code.
//! * `derailment_fragility.json`: [`BakedTable`], the same numbers for people and programs,
//!   plus what the binary has no room for: the MLE fit, bootstrap bands of ln alpha and beta and
//!   a p_f band on an SI grid, the mean-SI_L rule and the names of the records.
//! * `derailment_fragility.csv`: one row per frequency.
//! * `manifest.json`: how it was made (settings, record hashes, versions, the command).

use crate::campaign::FrequencyStats;
use crate::fragility::{Estimator, PiecewiseLinear};
use firmware_core::table::{
    Campaign, Entry, FitMethod, SiDefinition, Table, MAX_ENTRIES, MAX_TABLE_BYTES,
};
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;
use std::path::Path;

/// File stem of the baked table files.
pub const STEM: &str = "derailment_fragility";

/// Format name of [`BakedTable`] JSON files.
pub const JSON_FORMAT: &str = "derailment-fragility-table";

/// Version of the JSON mirror; bumped with any incompatible change of [`BakedTable`].
pub const JSON_VERSION: u32 = 1;

/// Settings written into the table header.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TableHeader {
    /// Vehicle parameter-set name.
    pub vehicle: String,
    /// Track parameter-set name (including irregularity, e.g. "chn60-slab+german-low").
    pub track: String,
    /// Train speed (km/h).
    pub speed_kmh: f64,
    /// Derailment criterion: maximum wheel lift (m).
    pub wheel_lift_m: f64,
    /// Ground-motion set name.
    pub ground_set: String,
    /// Horizontal components per record.
    pub components: u8,
    /// Bridge SDOF damping ratio.
    pub bridge_damping: f64,
    /// IDA start, step and cap (m/s²).
    pub pga_start: f64,
    /// See `pga_start`.
    pub pga_step: f64,
    /// See `pga_start`.
    pub pga_cap: f64,
    /// Bisection refinements below the grid step (0: none).
    pub bisection_steps: u8,
    /// Integration step (s).
    pub dt: f64,
    /// Estimator of the baked fit.
    pub estimator: Estimator,
    /// SHA-256 of the input records (hex).
    pub records_sha256: String,
}

/// One frequency of the JSON table.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BakedEntry {
    /// Bridge frequency (Hz).
    pub f_hz: f64,
    /// ln alpha of the fit of record (alpha in m).
    pub ln_alpha: f64,
    /// beta of the fit of record.
    pub beta: f64,
    /// Median alpha (m).
    pub alpha_m: f64,
    /// Records.
    pub n_records: usize,
    /// Right-censored records.
    pub n_censored: usize,
    /// Mean critical deck SI of the uncensored records (m).
    pub mean_si_l_m: f64,
    /// Moment fit (the paper's), if defined.
    pub moments: Option<[f64; 2]>,
    /// Censored maximum-likelihood fit, if defined.
    pub mle: Option<[f64; 2]>,
    /// Bootstrap confidence level and bands `[lo, hi]` of ln alpha and beta.
    pub band_level: Option<f64>,
    /// See `band_level`.
    pub ln_alpha_band: Option<[f64; 2]>,
    /// See `band_level`.
    pub beta_band: Option<[f64; 2]>,
    /// Lower and upper bootstrap band of p_f at each value of [`BakedTable::si_grid_m`].
    pub p_f_band: Option<Vec<[f64; 2]>>,
}

/// The JSON mirror of a baked table.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BakedTable {
    /// Always [`JSON_FORMAT`].
    pub format: String,
    /// [`JSON_VERSION`].
    pub version: u32,
    /// SI definition: damping, band, step, quadrature, unit.
    pub si_definition: String,
    /// Header.
    pub header: TableHeader,
    /// Record names in campaign order.
    pub records: Vec<String>,
    /// SI values (m) of the p_f bands, logarithmic.
    pub si_grid_m: Vec<f64>,
    /// One entry per frequency with a fit, increasing frequency.
    pub entries: Vec<BakedEntry>,
    /// Frequencies left out for lack of a fit (fewer than two derailing records).
    pub frequencies_without_fit: Vec<f64>,
    /// The simplified rule: mean SI_L against f.
    pub mean_si_rule: Option<PiecewiseLinear>,
    /// The rule as text.
    pub mean_si_rule_equation: Option<String>,
    /// CRC32 of the binary table (hex), tying the two files together.
    pub binary_crc32: String,
}

/// Baking errors.
#[derive(Debug, thiserror::Error)]
pub enum BakeError {
    /// No frequency has a fit.
    #[error(
        "no bridge frequency has a fit (every frequency has fewer than two derailing records)"
    )]
    Empty,
    /// The firmware refused the table.
    #[error("firmware_core refused the table: {0}")]
    Firmware(firmware_core::Error),
    /// A name is longer than the table allows.
    #[error("name `{0}` is longer than 32 bytes")]
    Name(String),
    /// More fitted frequencies than the table format holds: refused, never truncated.
    #[error("{fitted} bridge frequencies have a fit; the table format holds at most {max}")]
    TooManyFrequencies {
        /// Frequencies with a fit.
        fitted: usize,
        /// The format's limit (`firmware_core::table::MAX_ENTRIES`).
        max: usize,
    },
    /// Writing a file.
    #[error("writing {path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The cause.
        source: std::io::Error,
    },
    /// A table file that does not parse.
    #[error("reading table {path}: {message}")]
    Read {
        /// The file.
        path: String,
        /// What is wrong.
        message: String,
    },
}

fn name(s: &str) -> Result<firmware_core::heapless::String<32>, BakeError> {
    firmware_core::heapless::String::try_from(s).map_err(|_| BakeError::Name(s.to_string()))
}

fn hex_to_bytes(h: &str) -> [u8; 32] {
    let mut out = [0u8; 32];
    for (i, o) in out.iter_mut().enumerate() {
        *o = h
            .get(2 * i..2 * i + 2)
            .and_then(|b| u8::from_str_radix(b, 16).ok())
            .unwrap_or(0);
    }
    out
}

/// The fit of record of a frequency.
pub fn fit_of_record(st: &FrequencyStats, est: Estimator) -> Option<crate::fragility::Lognormal> {
    match est {
        Estimator::Moments => st.moments,
        Estimator::MaxLikelihood => st.mle,
    }
}

/// Build the firmware table and its JSON mirror from the per-frequency statistics.
pub fn bake(
    header: &TableHeader,
    records: &[String],
    stats: &[FrequencyStats],
    rule: Option<&PiecewiseLinear>,
    si_grid: &[f64],
) -> Result<(Vec<u8>, BakedTable), BakeError> {
    let fitted = stats
        .iter()
        .filter(|st| fit_of_record(st, header.estimator).is_some())
        .count();
    if fitted > MAX_ENTRIES {
        return Err(BakeError::TooManyFrequencies {
            fitted,
            max: MAX_ENTRIES,
        });
    }
    let mut baked = Vec::new();
    let mut without = Vec::new();
    for st in stats {
        let Some(fit) = fit_of_record(st, header.estimator) else {
            without.push(st.freq_hz);
            continue;
        };
        let b = st.bootstrap.as_ref();
        baked.push(BakedEntry {
            f_hz: st.freq_hz,
            ln_alpha: fit.ln_alpha,
            beta: fit.beta,
            alpha_m: fit.alpha(),
            n_records: st.n_records,
            n_censored: st.n_censored,
            mean_si_l_m: st.mean_si_l,
            moments: st.moments.map(|m| [m.ln_alpha, m.beta]),
            mle: st.mle.map(|m| [m.ln_alpha, m.beta]),
            band_level: b.map(|b| b.level),
            ln_alpha_band: b.map(|b| b.ln_alpha),
            beta_band: b.map(|b| b.beta),
            p_f_band: b.map(|b| si_grid.iter().map(|&x| b.p_f_band(x)).collect()),
        });
    }
    if baked.is_empty() {
        return Err(BakeError::Empty);
    }
    let mut json = BakedTable {
        format: JSON_FORMAT.into(),
        version: JSON_VERSION,
        si_definition: SiDefinition::REFERENCE_TEXT.into(),
        header: header.clone(),
        records: records.to_vec(),
        si_grid_m: si_grid.to_vec(),
        entries: baked,
        frequencies_without_fit: without,
        mean_si_rule: rule.cloned(),
        mean_si_rule_equation: rule.map(|r| r.equation("SI_L [m]", "f [Hz]")),
        binary_crc32: String::new(),
    };
    let table = firmware_table(&json)?;
    let mut buf = [0u8; MAX_TABLE_BYTES];
    let n = table.encode(&mut buf).map_err(BakeError::Firmware)?;
    let bytes = buf[..n].to_vec();
    // the firmware must read back what we wrote
    Table::decode(&bytes).map_err(BakeError::Firmware)?;
    let crc = u32::from_le_bytes([bytes[n - 4], bytes[n - 3], bytes[n - 2], bytes[n - 1]]);
    json.binary_crc32 = format!("{crc:08x}");
    Ok((bytes, json))
}

/// The firmware's table of a JSON mirror: its header and entries rounded to the binary's
/// `f32`, exactly the table [`bake`] encodes (the device's numbers, for the products that must
/// give the device's answer). Refused, never truncated, beyond `MAX_ENTRIES` entries.
pub fn firmware_table(t: &BakedTable) -> Result<Table, BakeError> {
    let header = &t.header;
    let mut entries = firmware_core::heapless::Vec::<Entry, MAX_ENTRIES>::new();
    for e in &t.entries {
        let entry = Entry {
            f_hz: e.f_hz as f32,
            ln_alpha: e.ln_alpha as f32,
            beta: e.beta as f32,
            n_records: e.n_records as u16,
            n_censored: e.n_censored as u16,
            mean_si_l_m: e.mean_si_l_m as f32,
        };
        if entries.push(entry).is_err() {
            return Err(BakeError::TooManyFrequencies {
                fitted: t.entries.len(),
                max: MAX_ENTRIES,
            });
        }
    }
    Ok(Table {
        definition: SiDefinition::REFERENCE,
        vehicle: name(&header.vehicle)?,
        track: name(&header.track)?,
        speed_kmh: header.speed_kmh as f32,
        wheel_lift_m: header.wheel_lift_m as f32,
        campaign: Campaign {
            ground_set: name(&header.ground_set)?,
            components: header.components,
            bridge_damping: header.bridge_damping as f32,
            pga_start_mps2: header.pga_start as f32,
            pga_step_mps2: header.pga_step as f32,
            pga_cap_mps2: header.pga_cap as f32,
            bisection_steps: header.bisection_steps,
            dt_s: header.dt as f32,
            fit: match header.estimator {
                Estimator::Moments => FitMethod::Moments,
                Estimator::MaxLikelihood => FitMethod::CensoredMle,
            },
        },
        records_sha256: hex_to_bytes(&header.records_sha256),
        entries,
    })
}

/// CSV mirror: one row per frequency of the baked table.
pub fn table_csv(t: &BakedTable) -> String {
    let mut s = String::from("f_hz,ln_alpha,beta,alpha_m,n_records,n_censored,mean_si_l_m\n");
    for e in &t.entries {
        let _ = writeln!(
            s,
            "{},{},{},{},{},{},{}",
            e.f_hz, e.ln_alpha, e.beta, e.alpha_m, e.n_records, e.n_censored, e.mean_si_l_m
        );
    }
    s
}

/// Write the baked files into `dir` (created if needed): `.drft`, `.json`, `.csv`.
pub fn write_table(dir: &Path, bytes: &[u8], json: &BakedTable) -> Result<(), BakeError> {
    let io = |p: &Path| {
        let path = p.display().to_string();
        move |source| BakeError::Io {
            path: path.clone(),
            source,
        }
    };
    std::fs::create_dir_all(dir).map_err(io(dir))?;
    let p = dir.join(format!("{STEM}.drft"));
    std::fs::write(&p, bytes).map_err(io(&p))?;
    let p = dir.join(format!("{STEM}.json"));
    let mut text = serde_json::to_string_pretty(json).expect("table serialises");
    text.push('\n');
    std::fs::write(&p, text).map_err(io(&p))?;
    let p = dir.join(format!("{STEM}.csv"));
    std::fs::write(&p, table_csv(json)).map_err(io(&p))?;
    Ok(())
}

/// Read a baked JSON table and check it against its binary twin if that file sits beside it.
pub fn read_table(path: &Path) -> Result<BakedTable, BakeError> {
    let err = |message: String| BakeError::Read {
        path: path.display().to_string(),
        message,
    };
    let text = std::fs::read_to_string(path).map_err(|e| err(e.to_string()))?;
    let t: BakedTable = serde_json::from_str(&text).map_err(|e| err(e.to_string()))?;
    if t.format != JSON_FORMAT || t.version != JSON_VERSION {
        return Err(err(format!(
            "format {} version {} is not {JSON_FORMAT} {JSON_VERSION}",
            t.format, t.version
        )));
    }
    let bin = path.with_extension("drft");
    if bin.exists() {
        let bytes = std::fs::read(&bin).map_err(|e| err(e.to_string()))?;
        let table = Table::decode(&bytes).map_err(|e| err(format!("{}: {e}", bin.display())))?;
        let n = bytes.len();
        let crc = u32::from_le_bytes([bytes[n - 4], bytes[n - 3], bytes[n - 2], bytes[n - 1]]);
        if format!("{crc:08x}") != t.binary_crc32 || table.entries.len() != t.entries.len() {
            return Err(err(format!(
                "does not match its binary twin {}",
                bin.display()
            )));
        }
    }
    Ok(t)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fragility::Lognormal;

    fn header() -> TableHeader {
        TableHeader {
            vehicle: "v".into(),
            track: "t".into(),
            speed_kmh: 300.0,
            wheel_lift_m: 0.028,
            ground_set: "g".into(),
            components: 1,
            bridge_damping: 0.05,
            pga_start: 1.0,
            pga_step: 0.1,
            pga_cap: 20.0,
            bisection_steps: 0,
            dt: 1e-4,
            estimator: Estimator::Moments,
            records_sha256: "00".repeat(32),
        }
    }

    fn stats(n: usize) -> Vec<FrequencyStats> {
        (0..n)
            .map(|k| {
                let fit = Lognormal {
                    ln_alpha: (0.5 + 0.01 * k as f64).ln(),
                    beta: 0.4,
                };
                FrequencyStats {
                    freq_hz: 0.5 + 0.05 * k as f64,
                    n_records: 22,
                    n_censored: 0,
                    n_non_monotonic: 0,
                    n_diverged: 0,
                    mean_si_l: 0.6,
                    cv: [0.3; 16],
                    moments: Some(fit),
                    mle: Some(fit),
                    bootstrap: None,
                }
            })
            .collect()
    }

    #[test]
    fn the_format_limit_is_baked_whole_and_one_more_is_refused() {
        let names = vec!["R1".to_string()];
        let (bytes, json) =
            bake(&header(), &names, &stats(MAX_ENTRIES), None, &[0.1, 1.0]).unwrap();
        assert_eq!(json.entries.len(), MAX_ENTRIES);
        assert_eq!(Table::decode(&bytes).unwrap().entries.len(), MAX_ENTRIES);
        match bake(
            &header(),
            &names,
            &stats(MAX_ENTRIES + 1),
            None,
            &[0.1, 1.0],
        ) {
            Err(BakeError::TooManyFrequencies { fitted, max }) => {
                assert_eq!((fitted, max), (MAX_ENTRIES + 1, MAX_ENTRIES))
            }
            other => panic!("expected a refusal, got {:?}", other.map(|(b, _)| b.len())),
        }
        // a JSON mirror of one entry more than the format holds is refused too
        let mut long = json.clone();
        let mut extra = long.entries[MAX_ENTRIES - 1].clone();
        extra.f_hz += 0.05;
        long.entries.push(extra);
        match firmware_table(&long) {
            Err(BakeError::TooManyFrequencies { fitted, max }) => {
                assert_eq!((fitted, max), (MAX_ENTRIES + 1, MAX_ENTRIES))
            }
            other => panic!("expected a refusal, got {other:?}"),
        }
    }

    /// The device's table rebuilt from the committed JSON mirror is the committed binary, byte
    /// for byte, and the mirror states the firmware's SI definition.
    #[test]
    fn the_committed_mirror_gives_the_committed_binary_byte_for_byte() {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../tables");
        let json = read_table(&dir.join(format!("{STEM}.json"))).unwrap();
        let bytes = std::fs::read(dir.join(format!("{STEM}.drft"))).unwrap();
        let mut buf = [0u8; MAX_TABLE_BYTES];
        let n = firmware_table(&json).unwrap().encode(&mut buf).unwrap();
        assert_eq!(&buf[..n], &bytes[..]);
        assert_eq!(json.si_definition, SiDefinition::REFERENCE_TEXT);
    }
}
