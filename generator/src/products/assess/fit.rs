//! The table at one bridge frequency: ln alpha and beta interpolated by the device's own code
//! on the device's numbers, the bootstrap band of p_f and the paper's simplified rule.

use firmware_core::table::Table;
use firmware_core::Fragility;
use serde::{Deserialize, Serialize};

use super::AssessError;
use crate::campaign::bake::{self, BakedTable};

/// Tolerance (Hz) within which a frequency equals the first table frequency (the firmware's).
pub use firmware_core::fragility::FIRST_ENTRY_TOL_HZ;

/// Checks that a table can be assessed against: entries present, frequencies strictly
/// increasing and finite, beta positive and finite, ln alpha finite, and the table the device
/// would hold ([`bake::firmware_table`]) accepted by `firmware_core`.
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
    let device = bake::firmware_table(table).map_err(|e| AssessError::BadTable {
        what: format!("has no firmware twin: {e}"),
    })?;
    device.validate().map_err(|e| AssessError::BadTable {
        what: format!("is refused by firmware_core: {e}"),
    })
}

/// The lognormal fit at one frequency as the device has it, with the interpolation it came from.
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
    /// p_f = Φ((ln SI − ln α)/β) by `firmware_core::Fragility::probability`; 0 for SI <= 0
    /// or NaN.
    pub fn p_f(&self, si_m: f64) -> f64 {
        Fragility {
            ln_alpha: self.ln_alpha,
            beta: self.beta,
        }
        .probability(si_m)
    }
}

/// ln α and β at `f_hz` by `firmware_core::Fragility::at` on the table the device holds
/// ([`bake::firmware_table`]: the entries in `f32`), so that p_f here is the device's; `None`
/// outside the table (never extrapolated) or for a table the firmware cannot hold.
pub fn fit_at(table: &BakedTable, f_hz: f64) -> Option<TableFit> {
    let device: Table = bake::firmware_table(table).ok()?;
    let b = Fragility::bracket(&device, f_hz).ok()?;
    let fr = Fragility::at(&device, f_hz).ok()?;
    Some(TableFit {
        ln_alpha: fr.ln_alpha,
        beta: fr.beta,
        alpha_m: fr.ln_alpha.exp(),
        lower: b.lower,
        upper: b.upper,
        u: b.u,
    })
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn verdict_boundary_is_may_derail() {
        assert_eq!(Verdict::of(0.1, 0.1), Verdict::MayDerail);
        assert_eq!(Verdict::of(0.099, 0.1), Verdict::Safe);
    }
}
