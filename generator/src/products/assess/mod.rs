//! The designer's check: a bridge, a set of design earthquakes or a whole line
//! assessed against a baked fragility table, without any vehicle simulation.
//!
//! # Chain
//! 1. Bridge lateral frequency f (Hz): given, or from the girder and pier properties of a
//!    section set and the pier height h by the decoupled method (paper eq. 6-7,
//!    [`crate::bridge::BridgeProperties::equivalent`]): m_eq = m_u + 0.3 m_p,
//!    k_eq = 3 E I_out / h³, f = √(k_eq/m_eq) / 2π.
//! 2. Ground acceleration a_g (m/s²), optionally scaled by c = PGA_design / max|a_g|
//!    ([`crate::records::Record::scaled_to_pga`]); the 8 ground IMs and the 8 IMs of the
//!    absolute deck motion of the bridge SDOF ([`crate::bridge::deck_motion`],
//!    [`crate::bridge::deck::ims_of_deck`]). Deck SI = ∫ PSV dT over T = 0.10..2.50 s, 5 % damping,
//!    metres (the table's SI definition). The bridge damping defaults to the table's
//!    (`header.bridge_damping`): alpha(f) was derived with it.
//! 3. Fragility at f: `ln α(f)` and `β(f)` interpolated **linearly in f** between the two
//!    table entries around f by `firmware_core::Fragility::at` itself, on the table the device
//!    holds (the binary's `f32` values, [`crate::campaign::bake::firmware_table`]): the
//!    generator gives the device's p_f, not a re-implementation of it. The JSON mirror keeps
//!    the fits in `f64`; their `f32` rounding (relative 6e-8 at most) moves p_f by
//!    `|Δp_f| <= 0.4 (|Δ ln α| + |z| |Δβ|) / β`, below 1e-6 for the committed table. A
//!    frequency outside `[f_first, f_last]` is [`AssessError::FrequencyOutsideTable`]: never
//!    extrapolated.
//!    `p_f = Φ((ln SI − ln α)/β)` (`firmware_core::Fragility::probability`).
//! 4. Bootstrap band of p_f: the table stores, per entry, the band `[lo, hi]` on the SI grid
//!    `si_grid_m` (logarithmic). The band at (f, SI) is interpolated linearly in ln SI between
//!    grid points and then linearly in f with the same weight u as step 3. Outside the grid,
//!    or when an entry has no band, the band is `None` (not extrapolated).
//! 5. The paper's simplified rule: the mean critical deck SI against f, a piecewise-linear
//!    SI_L(f) (`mean_si_rule`). Verdict **may derail** if SI_deck >= SI_L(f), else **safe**.
//!    It is a simplification: it says whether the deck SI exceeds the SI at which an average
//!    record derails, p_f ≈ 0.5 in the lognormal model, not a probability. `None` when the
//!    table has no rule or f lies outside the rule's frequency range.
//! 6. Several records: p_f of each and their mean p̄_f = (1/n) Σ p_f,i (the probability of
//!    derailment under an earthquake drawn at random from the set). Its band is the mean of
//!    the per-record band limits: an approximation, since the JSON table holds bands, not the
//!    resampled fits (the exact band of the mean would need them). The set's verdict applies
//!    the rule to the mean deck SI (the usual design-earthquake practice: mean response of the
//!    set); the count of records whose own SI reaches SI_L is given too.
//! 7. A line: a CSV of bridges (see [`read_line_csv`]) each assessed as in 6 against the same
//!    scenario records, sorted by p̄_f (largest first), plotted against chainage.
//!
//! Costs: the ground IMs of each record are computed once per run, the deck IMs once per
//! (bridge, record) pair (two 496-period Nigam-Jennings spectra dominate).

mod fit;
mod input;
mod plot;

pub use fit::{
    band_at, fit_at, fit_at_checked, rule_si_l, validate_table, TableFit, Verdict,
    FIRST_ENTRY_TOL_HZ,
};
pub use input::{
    bridge_frequency, parse_line_csv, read_line_csv, section_set, write_line_csv, BridgeFrequency,
    BridgeInput, BridgeSpec, FrequencySource, LINE_COLUMNS, SECTION_SETS,
};
pub use plot::{colour, plot_bridge, plot_cloud_map, plot_line, MapPoint};

use std::fmt::Write as _;
use std::path::PathBuf;

use serde::{Deserialize, Serialize};

use crate::bridge::{self, SdofError};
use crate::campaign::bake::{BakeError, BakedTable};
use crate::plots::PlotError;
use crate::records::{Record, RecordError};
use crate::spectra::{self, Ims};

use input::csv_quote;

/// Everything the assessment can fail with; each variant names the row, file or option.
#[derive(Debug, thiserror::Error)]
pub enum AssessError {
    /// The table could not be read.
    #[error("cannot read the fragility table")]
    Table(#[from] BakeError),
    /// The table is unusable (no entries, frequencies not increasing, bad beta).
    #[error("fragility table {what}")]
    BadTable {
        /// What is wrong.
        what: String,
    },
    /// The bridge frequency lies outside the table's frequencies.
    #[error(
        "{bridge}: frequency {f_hz} Hz is outside the table's range {f_min}..{f_max} Hz (never extrapolated)"
    )]
    FrequencyOutsideTable {
        /// Which bridge (name and row, or the option).
        bridge: String,
        /// The frequency (Hz).
        f_hz: f64,
        /// First table frequency (Hz).
        f_min: f64,
        /// Last table frequency (Hz).
        f_max: f64,
    },
    /// The bridge description is invalid.
    #[error("{bridge}: invalid bridge")]
    Bridge {
        /// Which bridge.
        bridge: String,
        /// The cause.
        source: SdofError,
    },
    /// A record could not be read (the error names the file and line).
    #[error("cannot read a ground motion")]
    Record(#[from] RecordError),
    /// No record to assess against.
    #[error("no ground-motion record given")]
    NoRecords,
    /// A record of zero PGA cannot be scaled to a design PGA.
    #[error("record `{record}` has zero PGA and cannot be scaled to {pga} m/s2")]
    ZeroPga {
        /// The record.
        record: String,
        /// The requested PGA (m/s²).
        pga: f64,
    },
    /// An unknown section-set name.
    #[error("unknown section set `{set}` (known: {known})")]
    UnknownSections {
        /// The name given.
        set: String,
        /// The known names.
        known: String,
    },
    /// The line CSV could not be read.
    #[error("{path}: cannot read: {source}")]
    LineIo {
        /// File.
        path: PathBuf,
        /// Cause.
        source: std::io::Error,
    },
    /// A column of the line CSV header is not known.
    #[error("{path}:{row}: unknown column `{column}` (known: {known})")]
    UnknownColumn {
        /// File.
        path: PathBuf,
        /// Header line (1-based).
        row: usize,
        /// The column.
        column: String,
        /// The known columns.
        known: String,
    },
    /// A row of the line CSV is invalid.
    #[error("{path}:{row}: {reason}")]
    LineRow {
        /// File.
        path: PathBuf,
        /// Line (1-based).
        row: usize,
        /// What is wrong.
        reason: String,
    },
    /// A plot could not be drawn.
    #[error("cannot draw the plot")]
    Plot(#[from] PlotError),
}

/// One record's result on one bridge.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RecordAssessment {
    /// Record name.
    pub record: String,
    /// Scale factor applied to the record.
    pub scale: f64,
    /// PGA after scaling (m/s²).
    pub pga_mps2: f64,
    /// The 8 IMs of the ground motion.
    pub ground: Ims,
    /// The 8 IMs of the absolute deck motion (PDA, PDV, PDD, PSA, PSV, PSD, SI, ASI).
    pub deck: Ims,
    /// p_f at the deck SI.
    pub p_f: f64,
    /// Bootstrap band of p_f, if available.
    pub p_f_band: Option<[f64; 2]>,
    /// The rule's verdict for this record, if available.
    pub verdict: Option<Verdict>,
}

/// One bridge assessed against one or several records.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BridgeAssessment {
    /// Name (line), if any.
    pub name: Option<String>,
    /// Chainage (km), if any.
    pub chainage_km: Option<f64>,
    /// The SDOF and how its frequency was obtained.
    pub bridge: BridgeFrequency,
    /// ln α, β at the frequency.
    pub fit: TableFit,
    /// Confidence level of the bootstrap bands, if the table has them.
    pub band_level: Option<f64>,
    /// SI_L(f) of the simplified rule (m), if available.
    pub rule_si_l_m: Option<f64>,
    /// Per-record results, in input order.
    pub records: Vec<RecordAssessment>,
    /// Mean p_f over the records.
    pub mean_p_f: f64,
    /// Mean of the per-record band limits (an approximation, module docs).
    pub mean_p_f_band: Option<[f64; 2]>,
    /// Mean deck SI over the records (m).
    pub mean_deck_si_m: f64,
    /// The rule applied to the mean deck SI.
    pub verdict: Option<Verdict>,
    /// Records whose own deck SI reaches SI_L(f).
    pub n_may_derail: usize,
    /// Remarks (damping differs from the table's, interpolation across a frequency without
    /// fit, rule unavailable...).
    pub notes: Vec<String>,
}

/// A record prepared once: scaled, with its ground IMs.
#[derive(Debug, Clone)]
pub struct Prepared {
    /// The scaled record.
    pub record: Record,
    /// Scale factor applied.
    pub scale: f64,
    /// Its ground IMs.
    pub ground: Ims,
}

/// Scales each record to `pga` (m/s², if given) and computes its ground IMs.
pub fn prepare(records: &[Record], pga: Option<f64>) -> Result<Vec<Prepared>, AssessError> {
    if records.is_empty() {
        return Err(AssessError::NoRecords);
    }
    records
        .iter()
        .map(|r| {
            let (record, scale) = match pga {
                Some(p) => {
                    let p0 = r.pga();
                    if p0.is_nan() || p0 <= 0.0 {
                        return Err(AssessError::ZeroPga {
                            record: r.name.clone(),
                            pga: p,
                        });
                    }
                    (r.scaled(p / p0), p / p0)
                }
                None => (r.clone(), 1.0),
            };
            let ground = spectra::ims(&record.acc, record.dt);
            Ok(Prepared {
                record,
                scale,
                ground,
            })
        })
        .collect()
}

/// Assesses one bridge against prepared records.
pub fn assess_prepared(
    table: &BakedTable,
    input: &BridgeInput,
    records: &[Prepared],
) -> Result<BridgeAssessment, AssessError> {
    validate_table(table)?;
    if records.is_empty() {
        return Err(AssessError::NoRecords);
    }
    let label = input.label();
    let bf = bridge_frequency(input, table.header.bridge_damping)?;
    let f = bf.sdof.freq_hz;
    let fit = fit_at_checked(table, f, &label)?;
    let mut notes = Vec::new();
    if (bf.sdof.zeta - table.header.bridge_damping).abs() > 1e-12 {
        notes.push(format!(
            "bridge damping {} differs from the table's {}: the fragility was derived with the table's",
            bf.sdof.zeta, table.header.bridge_damping
        ));
    }
    if fit.upper > fit.lower {
        let (f0, f1) = (table.entries[fit.lower].f_hz, table.entries[fit.upper].f_hz);
        let skipped: Vec<f64> = table
            .frequencies_without_fit
            .iter()
            .copied()
            .filter(|&x| x > f0 && x < f1)
            .collect();
        if !skipped.is_empty() {
            notes.push(format!(
                "interpolated between {f0} and {f1} Hz across frequencies without a fit {skipped:?}"
            ));
        }
    }
    let rule = rule_si_l(table, f);
    if rule.is_none() {
        notes.push(if table.mean_si_rule.is_none() {
            "the table has no mean-SI_L rule: no verdict".into()
        } else {
            format!("f = {f} Hz is outside the mean-SI_L rule's range: no verdict")
        });
    }
    let level = table
        .entries
        .get(fit.lower)
        .and_then(|e| e.band_level)
        .filter(|_| table.entries[fit.upper].band_level.is_some());
    let mut out = Vec::with_capacity(records.len());
    for p in records {
        let deck =
            bridge::deck::ims_of_deck(&bridge::deck_motion(&bf.sdof, &p.record.acc, p.record.dt));
        out.push(RecordAssessment {
            record: p.record.name.clone(),
            scale: p.scale,
            pga_mps2: p.record.pga(),
            ground: p.ground,
            deck,
            p_f: fit.p_f(deck.si),
            p_f_band: band_at(table, &fit, deck.si),
            verdict: rule.map(|r| Verdict::of(deck.si, r)),
        });
    }
    let n = out.len() as f64;
    let mean_p_f = out.iter().map(|r| r.p_f).sum::<f64>() / n;
    let mean_deck_si_m = out.iter().map(|r| r.deck.si).sum::<f64>() / n;
    let mean_p_f_band = out
        .iter()
        .map(|r| r.p_f_band)
        .collect::<Option<Vec<_>>>()
        .map(|b| {
            let lo = b.iter().map(|x| x[0]).sum::<f64>() / n;
            let hi = b.iter().map(|x| x[1]).sum::<f64>() / n;
            [lo, hi]
        });
    if level.is_some() && out.iter().any(|r| r.p_f_band.is_none()) {
        notes.push(format!(
            "some deck SI values lie outside the table's band grid {:.4}..{:.4} m: no band for them",
            table.si_grid_m.first().copied().unwrap_or(f64::NAN),
            table.si_grid_m.last().copied().unwrap_or(f64::NAN)
        ));
    }
    Ok(BridgeAssessment {
        name: input.name.clone(),
        chainage_km: input.chainage_km,
        bridge: bf,
        fit,
        band_level: level,
        rule_si_l_m: rule,
        n_may_derail: out
            .iter()
            .filter(|r| r.verdict == Some(Verdict::MayDerail))
            .count(),
        verdict: rule.map(|r| Verdict::of(mean_deck_si_m, r)),
        records: out,
        mean_p_f,
        mean_p_f_band,
        mean_deck_si_m,
        notes,
    })
}

/// One bridge, one record (scaled to `pga` m/s² if given).
pub fn assess_bridge(
    table: &BakedTable,
    input: &BridgeInput,
    record: &Record,
    pga: Option<f64>,
) -> Result<BridgeAssessment, AssessError> {
    assess_records(table, input, std::slice::from_ref(record), pga)
}

/// One bridge, several records (e.g. the design earthquakes of a site, each scaled to `pga`).
pub fn assess_records(
    table: &BakedTable,
    input: &BridgeInput,
    records: &[Record],
    pga: Option<f64>,
) -> Result<BridgeAssessment, AssessError> {
    validate_table(table)?;
    let prepared = prepare(records, pga)?;
    assess_prepared(table, input, &prepared)
}

/// A line assessed against a scenario record set.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LineAssessment {
    /// Design PGA the records were scaled to (m/s²), if any.
    pub pga_mps2: Option<f64>,
    /// Record names.
    pub records: Vec<String>,
    /// Bridges sorted by mean p_f, largest first (ties: by chainage).
    pub bridges: Vec<BridgeAssessment>,
}

/// Assesses every bridge of a line against the same records; sorted by mean p_f (largest
/// first). The first bridge that fails (frequency outside the table...) is the error.
pub fn assess_line(
    table: &BakedTable,
    line: &[BridgeInput],
    records: &[Record],
    pga: Option<f64>,
) -> Result<LineAssessment, AssessError> {
    validate_table(table)?;
    let prepared = prepare(records, pga)?;
    let mut bridges = line
        .iter()
        .map(|b| assess_prepared(table, b, &prepared))
        .collect::<Result<Vec<_>, _>>()?;
    bridges.sort_by(|a, b| {
        b.mean_p_f.total_cmp(&a.mean_p_f).then(
            a.chainage_km
                .unwrap_or(f64::NAN)
                .total_cmp(&b.chainage_km.unwrap_or(f64::NAN)),
        )
    });
    Ok(LineAssessment {
        pga_mps2: pga,
        records: prepared.iter().map(|p| p.record.name.clone()).collect(),
        bridges,
    })
}

/// The result table of a line as CSV, in the assessment's order (largest p_f first).
pub fn line_result_csv(a: &LineAssessment) -> String {
    let mut s = String::from(
        "rank,name,chainage_km,freq_hz,freq_from,mean_deck_si_m,mean_p_f,p_f_lo,p_f_hi,rule_si_l_m,verdict,n_may_derail,n_records\n",
    );
    for (k, b) in a.bridges.iter().enumerate() {
        let from = match &b.bridge.source {
            FrequencySource::Given => "given".to_string(),
            FrequencySource::PierProperties {
                sections,
                equivalent,
            } => format!("pier {} m, {sections}", equivalent.pier_height),
        };
        let (lo, hi) = b
            .mean_p_f_band
            .map(|x| (x[0].to_string(), x[1].to_string()))
            .unwrap_or_default();
        let _ = writeln!(
            s,
            "{},{},{},{},{},{},{},{},{},{},{},{},{}",
            k + 1,
            csv_quote(b.name.as_deref().unwrap_or("")),
            b.chainage_km.map(|x| x.to_string()).unwrap_or_default(),
            b.bridge.sdof.freq_hz,
            csv_quote(&from),
            b.mean_deck_si_m,
            b.mean_p_f,
            lo,
            hi,
            b.rule_si_l_m.map(|x| x.to_string()).unwrap_or_default(),
            b.verdict.map(|v| v.as_str()).unwrap_or(""),
            b.n_may_derail,
            b.records.len()
        );
    }
    s
}
