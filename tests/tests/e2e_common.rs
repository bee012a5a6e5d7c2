//! Shared by the end-to-end tests: every record of `../shared/records/`, the table they use,
//! and the generator's float64 running SI on the firmware's period grid.

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use firmware_core::spectrum::{grid_period, trapezoid_weight, SI_DAMPING};
use firmware_core::table::Table;
use firmware_core::DEFAULT_PERIODS;
use generator::spectra::{running_si, Quadrature, SiGrid};

/// One component of one record file.
pub struct Rec {
    /// `folder/file[component]`.
    pub name: String,
    /// Time step, s.
    pub dt: f64,
    /// Ground acceleration, m/s².
    pub acc: Vec<f64>,
}

/// Every component of every record file in every folder of `../shared/records/` (README and
/// MANIFEST files excluded), sorted by path; `None` (skip) without `../shared`.
pub fn all_records() -> Option<&'static [Rec]> {
    static RECS: OnceLock<Option<Vec<Rec>>> = OnceLock::new();
    RECS.get_or_init(|| {
        let root = workspace_tests::shared_dir()?.join("records");
        let mut files: Vec<PathBuf> = Vec::new();
        let mut dirs: Vec<PathBuf> = std::fs::read_dir(&root)
            .unwrap_or_else(|e| panic!("{}: {e}", root.display()))
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.is_dir())
            .collect();
        dirs.sort();
        for d in &dirs {
            let mut f: Vec<PathBuf> = std::fs::read_dir(d)
                .unwrap_or_else(|e| panic!("{}: {e}", d.display()))
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|p| {
                    let n = p.file_name().and_then(|n| n.to_str()).unwrap_or("");
                    p.is_file() && !n.eq_ignore_ascii_case("MANIFEST.csv") && !n.ends_with(".md")
                })
                .collect();
            f.sort();
            files.extend(f);
        }
        let mut recs = Vec::new();
        for p in &files {
            let comps = generator::records::read_components(p)
                .unwrap_or_else(|e| panic!("{}: {e}", p.display()));
            let multi = comps.len() > 1;
            for r in comps {
                let label = rel(&root, p);
                let name = match (&r.meta.component, multi) {
                    (Some(c), true) => format!("{label}[{c}]"),
                    _ => label,
                };
                recs.push(Rec {
                    name,
                    dt: r.dt,
                    acc: r.acc,
                });
            }
        }
        assert!(
            recs.len() >= 44 + 44 + 5,
            "expected the FEMA folders (2 x 44 components) and the 3 extra files (5 components), got {}",
            recs.len()
        );
        Some(recs)
    })
    .as_deref()
}

fn rel(root: &Path, p: &Path) -> String {
    p.strip_prefix(root).unwrap_or(p).display().to_string()
}

/// Where the campaign writes the baked table.
pub fn baked_table_path() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("..")
        .join("tables")
        .join("derailment_fragility.drft")
}

/// The baked table if it exists (`true`), otherwise a test table built here (`false`) with
/// invented values: ln α(f) = ln(0.25 + 0.04 f) m, β(f) = 0.35 + 0.05 sin f, f = 0.5..5 Hz
/// step 0.25 Hz. Those values exercise the code; they are not campaign results.
pub fn table() -> (Table, bool) {
    let p = baked_table_path();
    if p.is_file() {
        let bytes = std::fs::read(&p).unwrap();
        let t = Table::decode(&bytes)
            .unwrap_or_else(|e| panic!("{}: refused by firmware_core: {e}", p.display()));
        return (t, true);
    }
    (Table::invented_sloped(), false)
}

/// ln α and β at `f`, linear in f between the table's entries, in f64 (the test's own
/// interpolation, not firmware_core's).
pub fn ln_alpha_beta(t: &Table, f: f64) -> (f64, f64) {
    let e = &t.entries;
    if (f - f64::from(e[0].f_hz)).abs() <= 1e-9 {
        return (f64::from(e[0].ln_alpha), f64::from(e[0].beta));
    }
    for w in e.windows(2) {
        let (f0, f1) = (f64::from(w[0].f_hz), f64::from(w[1].f_hz));
        if f >= f0 && f <= f1 {
            let u = (f - f0) / (f1 - f0);
            let la = f64::from(w[0].ln_alpha) * (1.0 - u) + f64::from(w[1].ln_alpha) * u;
            let b = f64::from(w[0].beta) * (1.0 - u) + f64::from(w[1].beta) * u;
            return (la, b);
        }
    }
    panic!("{f} Hz outside the table");
}

/// Bridge frequencies inside the table's range, from a wish list.
pub fn inside(t: &Table, wish: &[f64]) -> Vec<f64> {
    let lo = f64::from(t.entries[0].f_hz);
    let hi = f64::from(t.entries[t.entries.len() - 1].f_hz);
    wish.iter().map(|&f| f.clamp(lo, hi)).collect()
}

/// Standard normal CDF by the complementary error function of the generator side (libm).
pub fn phi(z: f64) -> f64 {
    0.5 * libm::erfc(-z / std::f64::consts::SQRT_2)
}

/// The generator's float64 running SI (`generator::spectra::running_si`) on the firmware's
/// period grid with the firmware's trapezoid weights: running max |x| from sample `start` on,
/// PSV = ω Sd. Entry k is the SI after sample k.
pub fn running_si_f64(acc: &[f64], dt: f64, start: usize) -> Vec<f64> {
    let n = DEFAULT_PERIODS;
    let periods: Vec<f64> = (0..n).map(|i| grid_period(i, n).unwrap()).collect();
    let weights = (0..n).map(|i| trapezoid_weight(&periods, i)).collect();
    let grid = SiGrid {
        periods,
        quadrature: Quadrature::Weights(weights),
    };
    running_si(acc, dt, &grid, SI_DAMPING, start)
}
