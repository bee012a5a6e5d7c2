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
//!    table entries around f — the rule of `firmware_core::Fragility::at` (exact at the first
//!    entry within 1e-9 Hz, inclusive intervals), so the generator and the device give the same
//!    p_f. A frequency outside `[f_first, f_last]` is [`AssessError::FrequencyOutsideTable`]:
//!    never extrapolated. `p_f = Φ((ln SI − ln α)/β)` (Φ by `erfc`, the firmware's function).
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

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use plotters::prelude::*;
use serde::{Deserialize, Serialize};

use crate::bridge::{self, BridgeProperties, Equivalent, Sdof, SdofError};
use crate::campaign::bake::{BakeError, BakedTable};
use crate::plots::{Axis, PlotError};
use crate::records::manifest::csv_fields;
use crate::records::{Record, RecordError};
use crate::spectra::{self, Ims};

/// Tolerance (Hz) within which a frequency equals the first table frequency (the firmware's).
pub const FIRST_ENTRY_TOL_HZ: f64 = 1e-9;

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

/// Checks that a table can be assessed against: entries present, frequencies strictly
/// increasing and finite, beta positive and finite, ln alpha finite.
pub fn validate_table(table: &BakedTable) -> Result<(), AssessError> {
    let bad = |what: String| Err(AssessError::BadTable { what });
    if table.entries.is_empty() {
        return bad("has no entries".into());
    }
    for (i, e) in table.entries.iter().enumerate() {
        if !(e.f_hz.is_finite() && e.ln_alpha.is_finite() && e.beta.is_finite() && e.beta > 0.0) {
            return bad(format!(
                "entry {i} (f = {} Hz) has non-finite values or beta <= 0",
                e.f_hz
            ));
        }
        if i > 0 && e.f_hz <= table.entries[i - 1].f_hz {
            return bad(format!(
                "frequencies are not increasing at entry {i} ({} Hz)",
                e.f_hz
            ));
        }
    }
    Ok(())
}

/// The lognormal fit at one frequency, with the interpolation it came from.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TableFit {
    /// ln α (α in m).
    pub ln_alpha: f64,
    /// β.
    pub beta: f64,
    /// α = exp(ln α) (m).
    pub alpha_m: f64,
    /// Index of the lower table entry.
    pub lower: usize,
    /// Index of the upper table entry (= `lower` at the first entry).
    pub upper: usize,
    /// Weight of the upper entry, u = (f − f_lo)/(f_hi − f_lo).
    pub u: f64,
}

impl TableFit {
    /// p_f = Φ((ln SI − ln α)/β); 0 for SI <= 0 or NaN (the firmware's convention).
    pub fn p_f(&self, si_m: f64) -> f64 {
        if si_m.is_nan() || si_m <= 0.0 {
            return 0.0;
        }
        firmware_core::normal_cdf((si_m.ln() - self.ln_alpha) / self.beta)
    }
}

/// ln α and β at `f_hz` interpolated linearly between table entries (the rule of
/// `firmware_core::Fragility::at`); `None` outside the table (or for an empty table).
pub fn fit_at(table: &BakedTable, f_hz: f64) -> Option<TableFit> {
    let e = &table.entries;
    let first = e.first()?;
    if !f_hz.is_finite() {
        return None;
    }
    let mk = |ln_alpha: f64, beta: f64, lower, upper, u| TableFit {
        ln_alpha,
        beta,
        alpha_m: ln_alpha.exp(),
        lower,
        upper,
        u,
    };
    if (f_hz - first.f_hz).abs() <= FIRST_ENTRY_TOL_HZ {
        return Some(mk(first.ln_alpha, first.beta, 0, 0, 0.0));
    }
    for (i, pair) in e.windows(2).enumerate() {
        let (lo, hi) = (&pair[0], &pair[1]);
        if f_hz >= lo.f_hz && f_hz <= hi.f_hz {
            let u = (f_hz - lo.f_hz) / (hi.f_hz - lo.f_hz);
            return Some(mk(
                lo.ln_alpha + u * (hi.ln_alpha - lo.ln_alpha),
                lo.beta + u * (hi.beta - lo.beta),
                i,
                i + 1,
                u,
            ));
        }
    }
    None
}

/// [`fit_at`] with the error naming `bridge` when f is outside the table.
pub fn fit_at_checked(
    table: &BakedTable,
    f_hz: f64,
    bridge: &str,
) -> Result<TableFit, AssessError> {
    fit_at(table, f_hz).ok_or_else(|| AssessError::FrequencyOutsideTable {
        bridge: bridge.into(),
        f_hz,
        f_min: table.entries.first().map_or(f64::NAN, |e| e.f_hz),
        f_max: table.entries.last().map_or(f64::NAN, |e| e.f_hz),
    })
}

/// The band `[lo, hi]` of one entry at `si_m`, linear in ln SI on the grid; `None` outside.
fn entry_band(table: &BakedTable, entry: usize, si_m: f64) -> Option<[f64; 2]> {
    let band = table.entries.get(entry)?.p_f_band.as_ref()?;
    let g = &table.si_grid_m;
    if g.len() < 2 || band.len() != g.len() || si_m.is_nan() || si_m <= 0.0 {
        return None;
    }
    let x = si_m.ln();
    for j in 0..g.len() - 1 {
        let (x0, x1) = (g[j].ln(), g[j + 1].ln());
        if x >= x0 && x <= x1 {
            let w = if x1 > x0 { (x - x0) / (x1 - x0) } else { 0.0 };
            return Some([
                band[j][0] + w * (band[j + 1][0] - band[j][0]),
                band[j][1] + w * (band[j + 1][1] - band[j][1]),
            ]);
        }
    }
    None
}

/// Bootstrap band of p_f at (`fit`'s frequency, `si_m`): linear in ln SI on the table's SI
/// grid, then linear in f with the weight of `fit`; `None` outside the grid or without bands.
pub fn band_at(table: &BakedTable, fit: &TableFit, si_m: f64) -> Option<[f64; 2]> {
    let lo = entry_band(table, fit.lower, si_m)?;
    if fit.upper == fit.lower {
        return Some(lo);
    }
    let hi = entry_band(table, fit.upper, si_m)?;
    let u = fit.u;
    Some([lo[0] + u * (hi[0] - lo[0]), lo[1] + u * (hi[1] - lo[1])])
}

/// The simplified rule's SI_L(f) (m); `None` without a rule or outside its frequency range.
pub fn rule_si_l(table: &BakedTable, f_hz: f64) -> Option<f64> {
    let r = table.mean_si_rule.as_ref()?;
    let (a, b) = (*r.x.first()?, *r.x.last()?);
    if r.x.len() < 2 || f_hz < a - FIRST_ENTRY_TOL_HZ || f_hz > b + FIRST_ENTRY_TOL_HZ {
        return None;
    }
    Some(r.eval(f_hz))
}

/// The verdict of the paper's simplified rule.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Verdict {
    /// SI_deck < SI_L(f).
    Safe,
    /// SI_deck >= SI_L(f).
    MayDerail,
}

impl Verdict {
    /// `MayDerail` if `si_m >= si_l_m`, else `Safe`.
    pub fn of(si_m: f64, si_l_m: f64) -> Verdict {
        if si_m >= si_l_m {
            Verdict::MayDerail
        } else {
            Verdict::Safe
        }
    }

    /// "safe" or "may derail".
    pub fn as_str(&self) -> &'static str {
        match self {
            Verdict::Safe => "safe",
            Verdict::MayDerail => "may derail",
        }
    }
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

fn csv_quote(s: &str) -> String {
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

// ---------------------------------------------------------------------------------------------
// Plots

/// A point drawn on the cloud map.
#[derive(Debug, Clone, PartialEq)]
pub struct MapPoint {
    /// Label beside the point.
    pub label: String,
    /// Bridge frequency (Hz).
    pub f_hz: f64,
    /// Deck SI (m).
    pub si_m: f64,
}

type Area<'a> = DrawingArea<SVGBackend<'a>, plotters::coord::Shift>;

fn backend_err(path: &Path) -> impl Fn(&dyn std::fmt::Display) -> AssessError + '_ {
    move |e| {
        AssessError::Plot(PlotError::Backend {
            path: path.to_path_buf(),
            reason: e.to_string(),
        })
    }
}

fn check_svg(path: &Path) -> Result<(), AssessError> {
    if path
        .extension()
        .map(|e| e.eq_ignore_ascii_case("svg"))
        .unwrap_or(false)
    {
        Ok(())
    } else {
        Err(PlotError::Format {
            path: path.to_path_buf(),
        }
        .into())
    }
}

/// Viridis-like colour of p in [0, 1] (5 stops, linear between them).
pub fn colour(p: f64) -> RGBColor {
    const STOPS: [(u8, u8, u8); 5] = [
        (68, 1, 84),
        (59, 82, 139),
        (33, 145, 140),
        (94, 201, 98),
        (253, 231, 37),
    ];
    let x = if p.is_finite() {
        p.clamp(0.0, 1.0)
    } else {
        0.0
    } * 4.0;
    let i = (x.floor() as usize).min(3);
    let w = x - i as f64;
    let mix = |a: u8, b: u8| (a as f64 + w * (b as f64 - a as f64)).round() as u8;
    let (a, b) = (STOPS[i], STOPS[i + 1]);
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

fn draw_cloud_map(
    path: &Path,
    area: &Area<'_>,
    table: &BakedTable,
    points: &[MapPoint],
) -> Result<(), AssessError> {
    let be = backend_err(path);
    let f0 = table.entries.first().map_or(0.0, |e| e.f_hz);
    let f1 = table.entries.last().map_or(1.0, |e| e.f_hz);
    let (f0, f1) = if f1 > f0 {
        (f0, f1)
    } else {
        (f0 - 0.5, f0 + 0.5)
    };
    // SI range: alpha exp(±2.5 beta) over the table, widened to the points.
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    for e in &table.entries {
        lo = lo.min(e.ln_alpha - 2.5 * e.beta);
        hi = hi.max(e.ln_alpha + 2.5 * e.beta);
    }
    for p in points.iter().filter(|p| p.si_m > 0.0) {
        lo = lo.min(p.si_m.ln() - 0.3);
        hi = hi.max(p.si_m.ln() + 0.3);
    }
    let (l0, l1) = (lo / std::f64::consts::LN_10, hi / std::f64::consts::LN_10);
    let (parts, bar) = area.split_horizontally(area.dim_in_pixel().0.saturating_sub(110));
    let mut ctx = ChartBuilder::on(&parts)
        .caption(
            format!(
                "Derailment probability p_f(f, SI) — {} at {} km/h",
                table.header.vehicle, table.header.speed_kmh
            ),
            ("sans-serif", 18),
        )
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(70)
        .build_cartesian_2d(Axis::new(false, f0, f1), Axis::new(true, l0, l1))
        .map_err(|e| be(&e))?;
    ctx.configure_mesh()
        .disable_mesh()
        .x_desc("bridge lateral frequency f (Hz)")
        .y_desc("deck SI (m)")
        .label_style(("sans-serif", 16))
        .axis_desc_style(("sans-serif", 18))
        .draw()
        .map_err(|e| be(&e))?;
    let (nf, ns) = (80usize, 60usize);
    let (df, dl) = ((f1 - f0) / nf as f64, (l1 - l0) / ns as f64);
    let mut cells = Vec::with_capacity(nf * ns);
    for i in 0..nf {
        let fc = f0 + (i as f64 + 0.5) * df;
        let Some(fit) = fit_at(table, fc) else {
            continue;
        };
        for j in 0..ns {
            let lc = l0 + (j as f64 + 0.5) * dl;
            let p = fit.p_f(10f64.powf(lc));
            let (x0, y0) = (f0 + i as f64 * df, l0 + j as f64 * dl);
            cells.push(Rectangle::new(
                [(x0, y0), (x0 + df, y0 + dl)],
                colour(p).filled(),
            ));
        }
    }
    ctx.draw_series(cells).map_err(|e| be(&e))?;
    // The simplified rule on top.
    if let Some(r) = table.mean_si_rule.as_ref() {
        let pts: Vec<(f64, f64)> = (0..=200)
            .map(|k| f0 + (f1 - f0) * k as f64 / 200.0)
            .filter_map(|f| rule_si_l(table, f).map(|s| (f, s)))
            .filter(|(_, s)| *s > 0.0)
            .map(|(f, s)| (f, s.log10()))
            .collect();
        if r.x.len() >= 2 && !pts.is_empty() {
            ctx.draw_series(LineSeries::new(pts, WHITE.stroke_width(2)))
                .map_err(|e| be(&e))?
                .label("mean SI_L rule (simplified): may derail above")
                .legend(|(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], WHITE.stroke_width(2))
                });
            ctx.configure_series_labels()
                .position(SeriesLabelPosition::LowerRight)
                .background_style(BLACK.mix(0.55))
                .border_style(WHITE)
                .label_font(("sans-serif", 14).into_font().color(&WHITE))
                .draw()
                .map_err(|e| be(&e))?;
        }
    }
    let style = ShapeStyle {
        color: RED.to_rgba(),
        filled: true,
        stroke_width: 1,
    };
    ctx.draw_series(points.iter().filter(|p| p.si_m > 0.0).map(|p| {
        // label colour readable on the cell's colour
        let pf = fit_at(table, p.f_hz).map_or(0.0, |fit| fit.p_f(p.si_m));
        let text = if pf > 0.6 { BLACK } else { WHITE };
        EmptyElement::at((p.f_hz, p.si_m.log10()))
            + Circle::new((0, 0), 5, style)
            + Circle::new((0, 0), 5, WHITE.stroke_width(1))
            + Text::new(
                p.label.clone(),
                (7, -14),
                ("sans-serif", 13).into_font().color(&text),
            )
    }))
    .map_err(|e| be(&e))?;
    // Colour bar.
    let mut cb = ChartBuilder::on(&bar)
        .margin_top(36)
        .margin_bottom(52)
        .margin_left(8)
        .set_label_area_size(LabelAreaPosition::Right, 62)
        .build_cartesian_2d(0.0..1.0, Axis::new(false, 0.0, 1.0))
        .map_err(|e| be(&e))?;
    cb.configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .y_desc("p_f")
        .y_label_style(("sans-serif", 16))
        .axis_desc_style(("sans-serif", 18))
        .draw()
        .map_err(|e| be(&e))?;
    cb.draw_series((0..100).map(|k| {
        let y = k as f64 / 100.0;
        Rectangle::new([(0.0, y), (1.0, y + 0.01)], colour(y + 0.005).filled())
    }))
    .map_err(|e| be(&e))?;
    Ok(())
}

/// One point of a p_f chart: abscissa, p_f, band, label, verdict.
type PfPoint = (f64, f64, Option<[f64; 2]>, String, Option<Verdict>);

fn draw_pf_chart(
    path: &Path,
    area: &Area<'_>,
    title: &str,
    x_label: &str,
    pts: &[PfPoint],
    mean: Option<f64>,
) -> Result<(), AssessError> {
    let be = backend_err(path);
    let (mut x0, mut x1) = pts.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |a, p| {
        (a.0.min(p.0), a.1.max(p.0))
    });
    if x1.is_nan() || x0.is_nan() || x1 <= x0 {
        x0 -= 1.0;
        x1 += 1.0;
    }
    let pad = 0.06 * (x1 - x0);
    let mut ctx = ChartBuilder::on(area)
        .caption(title, ("sans-serif", 18))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d((x0 - pad)..(x1 + pad), 0.0..1.05)
        .map_err(|e| be(&e))?;
    // record indices: integer ticks only
    let integer_x = pts.iter().all(|p| p.0.fract() == 0.0) && pts.len() < 40;
    let fmt_x = |v: &f64| {
        if !integer_x {
            format!("{v:.1}")
        } else if (v - v.round()).abs() < 1e-9 {
            format!("{}", v.round())
        } else {
            String::new()
        }
    };
    ctx.configure_mesh()
        .x_desc(x_label)
        .y_desc("derailment probability p_f")
        .x_label_formatter(&fmt_x)
        .draw()
        .map_err(|e| be(&e))?;
    let col = |v: Option<Verdict>| match v {
        Some(Verdict::MayDerail) => RGBColor(214, 39, 40),
        Some(Verdict::Safe) => RGBColor(44, 160, 44),
        None => RGBColor(90, 90, 90),
    };
    ctx.draw_series(pts.iter().filter_map(|p| {
        p.2.map(|b| PathElement::new(vec![(p.0, b[0]), (p.0, b[1])], col(p.4).stroke_width(2)))
    }))
    .map_err(|e| be(&e))?;
    ctx.draw_series(pts.iter().map(|p| {
        EmptyElement::at((p.0, p.1))
            + Circle::new((0, 0), 5, col(p.4).filled())
            + Text::new(p.3.clone(), (7, -14), ("sans-serif", 12).into_font())
    }))
    .map_err(|e| be(&e))?;
    if let Some(m) = mean {
        ctx.draw_series(LineSeries::new(
            vec![(x0 - pad, m), (x1 + pad, m)],
            BLUE.stroke_width(1),
        ))
        .map_err(|e| be(&e))?
        .label(format!("mean p_f = {m:.4}"))
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLUE.stroke_width(1)));
        ctx.configure_series_labels()
            .position(SeriesLabelPosition::LowerRight)
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .draw()
            .map_err(|e| be(&e))?;
    }
    Ok(())
}

/// Cloud map of the table with `points` on it (SVG, 1000 x 650 px).
pub fn plot_cloud_map(
    path: &Path,
    table: &BakedTable,
    points: &[MapPoint],
) -> Result<(), AssessError> {
    check_svg(path)?;
    validate_table(table)?;
    let root = SVGBackend::new(path, (1000, 650)).into_drawing_area();
    let be = backend_err(path);
    root.fill(&WHITE).map_err(|e| be(&e))?;
    draw_cloud_map(path, &root, table, points)?;
    root.present().map_err(|e| be(&e))?;
    Ok(())
}

/// Plot of one bridge's assessment: the cloud map with one point per record (labelled by
/// record index when there are several), and for several records a second panel with p_f of
/// each record, its band and the mean.
pub fn plot_bridge(
    path: &Path,
    table: &BakedTable,
    a: &BridgeAssessment,
) -> Result<(), AssessError> {
    check_svg(path)?;
    validate_table(table)?;
    let f = a.bridge.sdof.freq_hz;
    let many = a.records.len() > 1;
    let points: Vec<MapPoint> = a
        .records
        .iter()
        .enumerate()
        .map(|(k, r)| MapPoint {
            label: if many {
                format!("{}", k + 1)
            } else {
                format!("{} (p_f {:.3})", r.record, r.p_f)
            },
            f_hz: f,
            si_m: r.deck.si,
        })
        .collect();
    let w = if many { 1900 } else { 1000 };
    let root = SVGBackend::new(path, (w, 650)).into_drawing_area();
    let be = backend_err(path);
    root.fill(&WHITE).map_err(|e| be(&e))?;
    if many {
        let (l, r) = root.split_horizontally(1000);
        draw_cloud_map(path, &l, table, &points)?;
        let pts: Vec<PfPoint> = a
            .records
            .iter()
            .enumerate()
            .map(|(k, r)| ((k + 1) as f64, r.p_f, r.p_f_band, String::new(), r.verdict))
            .collect();
        draw_pf_chart(
            path,
            &r,
            &format!("p_f of each record, f = {f:.3} Hz"),
            "record (input order)",
            &pts,
            Some(a.mean_p_f),
        )?;
    } else {
        draw_cloud_map(path, &root, table, &points)?;
    }
    root.present().map_err(|e| be(&e))?;
    Ok(())
}

/// Plot of a line: mean p_f of each bridge against chainage (band whiskers, colour = verdict:
/// red may derail, green safe, grey none) beside the cloud map with each bridge at its mean
/// deck SI (note: the map's colour there is p_f(mean SI), not the mean p_f).
pub fn plot_line(path: &Path, table: &BakedTable, a: &LineAssessment) -> Result<(), AssessError> {
    check_svg(path)?;
    validate_table(table)?;
    let root = SVGBackend::new(path, (1900, 650)).into_drawing_area();
    let be = backend_err(path);
    root.fill(&WHITE).map_err(|e| be(&e))?;
    let (l, r) = root.split_horizontally(900);
    let pts: Vec<PfPoint> = a
        .bridges
        .iter()
        .map(|b| {
            (
                b.chainage_km.unwrap_or(0.0),
                b.mean_p_f,
                b.mean_p_f_band,
                b.name.clone().unwrap_or_default(),
                b.verdict,
            )
        })
        .collect();
    draw_pf_chart(
        path,
        &l,
        &format!(
            "Mean p_f along the line ({} record{})",
            a.records.len(),
            if a.records.len() == 1 { "" } else { "s" }
        ),
        "chainage (km)",
        &pts,
        None,
    )?;
    let points: Vec<MapPoint> = a
        .bridges
        .iter()
        .map(|b| MapPoint {
            label: b.name.clone().unwrap_or_default(),
            f_hz: b.bridge.sdof.freq_hz,
            si_m: b.mean_deck_si_m,
        })
        .collect();
    draw_cloud_map(path, &r, table, &points)?;
    root.present().map_err(|e| be(&e))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn colour_map_ends_and_clamps() {
        assert_eq!(colour(0.0), RGBColor(68, 1, 84));
        assert_eq!(colour(1.0), RGBColor(253, 231, 37));
        assert_eq!(colour(2.0), colour(1.0));
        assert_eq!(colour(f64::NAN), colour(0.0));
    }

    #[test]
    fn verdict_boundary_is_may_derail() {
        assert_eq!(Verdict::of(0.1, 0.1), Verdict::MayDerail);
        assert_eq!(Verdict::of(0.099, 0.1), Verdict::Safe);
    }

    #[test]
    fn csv_fields_and_quotes_round_trip() {
        let s = csv_quote("Bridge \"A\", north");
        assert_eq!(
            csv_fields(&format!("{s},1")),
            vec!["Bridge \"A\", north", "1"]
        );
    }
}
