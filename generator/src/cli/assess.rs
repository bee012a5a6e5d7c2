//! `generator assess`: the designer's check of one bridge, a record set or a whole line
//! against a baked fragility table ([`crate::products::assess`]), without vehicle simulation.

use std::path::{Path, PathBuf};

use clap::{ArgGroup, Args};

use super::{emit, CliError};
use crate::bridge::BridgeProperties;
use crate::campaign::bake::{self, BakedTable};
use crate::cli::config::{self, RecordSource};
use crate::products::assess::{
    self, BridgeAssessment, BridgeInput, FrequencySource, LineAssessment,
};
use crate::records::{self, ComponentChoice, Record};
use crate::spectra::Ims;

const AFTER_HELP: &str = "Examples:\n  \
generator assess --bridge-freq 2.9 --record ../shared/records/fema-p695-far-field/RSN953_NORTHR_MUL009.AT2 --pga 3\n  \
generator assess --pier-height 20 --records ../shared/records/fema-p695-far-field --pga 2 --json\n  \
generator assess --line generator/data/lines/example_line.csv --record suite:5 --pga 3 --plot line.svg --csv line.csv\n\n\
The bridge frequency comes from --bridge-freq or from the pier height and the girder/pier properties \
(m_eq = m_u + 0.3 m_p, k = 3 E I_out / h^3, f = sqrt(k/m_eq)/(2 pi); default section set: the paper's \
Table 1 bridge). Deck SI (m) = integral of PSV of the absolute deck acceleration over T = 0.10..2.50 s, \
5 % damping. p_f = Phi((ln SI - ln alpha)/beta) with ln alpha, beta interpolated linearly in f between \
table frequencies (as the firmware does); a frequency outside the table is an error. Verdict: the \
paper's simplified rule, 'may derail' if deck SI >= mean SI_L(f), else 'safe'.\n\n\
Line CSV columns: name, chainage_km, freq_hz | pier_height_m, sections (default table1), zeta \
(optional); lines starting with # are comments.";

/// Arguments of `generator assess`.
#[derive(Debug, Args)]
#[command(after_help = AFTER_HELP)]
#[command(group(ArgGroup::new("what").required(true).args(["bridge_freq", "pier_height", "line"])))]
#[command(group(ArgGroup::new("motion").required(true).args(["record", "records"])))]
pub struct AssessArgs {
    /// Bridge lateral frequency f (Hz).
    #[arg(long)]
    pub bridge_freq: Option<f64>,
    /// Pier height h (m): f from the girder and pier properties (eq. 6-7).
    #[arg(long)]
    pub pier_height: Option<f64>,
    /// A line CSV of bridges (see below).
    #[arg(long)]
    pub line: Option<PathBuf>,
    /// Section set of the girder and pier properties (`table1`).
    #[arg(long, default_value = "table1")]
    pub sections: String,
    /// Overrides of the section set's girder and pier properties.
    #[command(flatten)]
    pub overrides: super::args::SectionArgs,
    /// Bridge damping ratio (default: the table's; in line mode for rows without `zeta`).
    #[arg(long = "bridge-zeta", value_name = "BRIDGE_ZETA", alias = "zeta")]
    pub zeta: Option<f64>,
    /// Record file or `suite:N`; repeat for several.
    #[arg(long)]
    pub record: Vec<String>,
    /// A folder of records (through its MANIFEST.csv if present) or a MANIFEST.csv file.
    #[arg(long)]
    pub records: Option<PathBuf>,
    /// With --records: the components of each record.
    #[arg(long, value_enum, default_value_t = super::args::Components::First)]
    pub components: super::args::Components,
    /// The previous spelling of `--components both`.
    #[arg(long, hide = true)]
    pub both_components: bool,
    /// miniSEED channel and gain (for --record and --records).
    #[command(flatten)]
    pub mseed: super::MseedArgs,
    /// Scale every record to this PGA (m/s2), the design PGA.
    #[arg(long)]
    pub pga: Option<f64>,
    /// Baked fragility table (JSON mirror; its .drft twin is checked if present).
    #[arg(long, default_value = "tables/derailment_fragility.json")]
    pub table: PathBuf,
    /// SVG plot: the cloud map with the assessed point(s); for a line also p_f vs chainage.
    #[arg(long, value_name = "PATH", default_value = "assess.svg")]
    pub plot: PathBuf,
    /// Do not draw the plot.
    #[arg(long)]
    pub no_plot: bool,
    /// Line mode: also write the sorted result table as CSV to this file (`-`: standard output).
    #[arg(long, value_name = "PATH")]
    pub csv: Option<PathBuf>,
    /// Print JSON instead of text.
    #[arg(long)]
    pub json: bool,
}

fn properties(a: &AssessArgs) -> Result<(String, BridgeProperties), CliError> {
    let Some(mut props) = assess::section_set(&a.sections) else {
        return Err(assess::AssessError::UnknownSections {
            set: a.sections.clone(),
            known: assess::SECTION_SETS.join(", "),
        }
        .into());
    };
    let custom = a.overrides.apply(&mut props);
    let name = if custom {
        format!("{} (modified)", a.sections)
    } else {
        a.sections.clone()
    };
    Ok((name, props))
}

fn load_records(a: &AssessArgs) -> Result<Vec<Record>, CliError> {
    let mseed = a.mseed.options()?;
    let mut out = Vec::new();
    for spec in &a.record {
        let src = RecordSource::parse(spec, None, None, 0, None)?.with_mseed(mseed.clone());
        out.push(src.load()?);
    }
    if let Some(p) = &a.records {
        let choice = if a.both_components || a.components == super::args::Components::Both {
            ComponentChoice::Both
        } else {
            ComponentChoice::First
        };
        let rs = if p.is_file() {
            records::read_manifest_with(p, choice, &mseed)?
        } else {
            records::read_folder_with(p, choice, &mseed)?
        };
        out.extend(rs);
    }
    Ok(out)
}

fn table_json(path: &Path, t: &BakedTable) -> serde_json::Value {
    serde_json::json!({
        "path": path.display().to_string(),
        "vehicle": t.header.vehicle,
        "track": t.header.track,
        "speed_kmh": t.header.speed_kmh,
        "ground_set": t.header.ground_set,
        "records": t.records.len(),
        "estimator": t.header.estimator,
        "bridge_damping": t.header.bridge_damping,
        "f_min_hz": t.entries.first().map(|e| e.f_hz),
        "f_max_hz": t.entries.last().map(|e| e.f_hz),
        "binary_crc32": t.binary_crc32,
    })
}

fn table_text(path: &Path, t: &BakedTable) -> String {
    format!(
        "table {}: {} on {}, {} km/h, {} records of {}, {:?} fit, f = {}..{} Hz\n",
        path.display(),
        t.header.vehicle,
        t.header.track,
        t.header.speed_kmh,
        t.records.len(),
        t.header.ground_set,
        t.header.estimator,
        t.entries.first().map_or(f64::NAN, |e| e.f_hz),
        t.entries.last().map_or(f64::NAN, |e| e.f_hz),
    )
}

fn band_text(b: Option<[f64; 2]>, level: Option<f64>) -> String {
    match (b, level) {
        (Some(b), Some(l)) => format!(" ({:.0} % band {:.4}..{:.4})", 100.0 * l, b[0], b[1]),
        (Some(b), None) => format!(" (band {:.4}..{:.4})", b[0], b[1]),
        _ => String::new(),
    }
}

fn bridge_text(t: &BakedTable, a: &BridgeAssessment) -> String {
    let mut s = String::new();
    let f = a.bridge.sdof.freq_hz;
    match &a.bridge.source {
        FrequencySource::Given => {
            s += &format!("bridge: f = {f:.4} Hz (given), damping {}\n", a.bridge.sdof.zeta)
        }
        FrequencySource::PierProperties {
            sections,
            equivalent: e,
        } => {
            s += &format!(
                "bridge: f = {f:.4} Hz from pier height {} m, section set {sections}: m_u = {:.4e} kg, m_p = {:.4e} kg, m_eq = m_u + 0.3 m_p = {:.4e} kg, k = 3EI/h^3 = {:.4e} N/m; damping {}\n",
                e.pier_height, e.m_u, e.m_p, e.m_eq, e.k_eq, a.bridge.sdof.zeta
            )
        }
    }
    let fit = &a.fit;
    let between = if fit.upper > fit.lower {
        format!(
            "interpolated between {} and {} Hz",
            t.entries[fit.lower].f_hz, t.entries[fit.upper].f_hz
        )
    } else {
        "at a table frequency".into()
    };
    s += &format!(
        "fragility at f: alpha = {:.5} m (ln alpha = {:.5}), beta = {:.5}, {between}\n",
        fit.alpha_m, fit.ln_alpha, fit.beta
    );
    match a.rule_si_l_m {
        Some(r) => s += &format!("simplified rule: mean SI_L(f) = {r:.5} m\n"),
        None => s += "simplified rule: not available\n",
    }
    if a.records.len() == 1 {
        let r = &a.records[0];
        s += &format!(
            "record {} scaled by {:.5} (PGA {:.4} m/s2)\n",
            r.record, r.scale, r.pga_mps2
        );
        s += &format!(
            "{:<6} {:>14} {:<6} {:<6} {:>14}\n",
            "IM", "ground", "unit", "deck", "value"
        );
        let deck_names = [
            "PDA", "PDV", "PDD", "PSA_D", "PSV_D", "PSD_D", "SI_D", "ASI_D",
        ];
        let (g, d) = (r.ground.values(), r.deck.values());
        for (k, deck_name) in deck_names.iter().enumerate() {
            s += &format!(
                "{:<6} {:>14.6} {:<6} {:<6} {:>14.6}\n",
                Ims::NAMES[k].to_uppercase(),
                g[k],
                Ims::UNITS[k],
                deck_name,
                d[k]
            );
        }
        s += &format!(
            "deck SI = {:.5} m -> p_f = {:.5}{}\n",
            r.deck.si,
            r.p_f,
            band_text(r.p_f_band, a.band_level)
        );
    } else {
        s += &format!(
            "{:>3} {:<32} {:>9} {:>9} {:>10} {:>8} {:>19} {:>10}\n",
            "#", "record", "scale", "PGA", "deck SI", "p_f", "band", "verdict"
        );
        for (k, r) in a.records.iter().enumerate() {
            let band = r
                .p_f_band
                .map(|b| format!("{:.4}..{:.4}", b[0], b[1]))
                .unwrap_or_default();
            s += &format!(
                "{:>3} {:<32} {:>9.4} {:>9.4} {:>10.5} {:>8.5} {:>19} {:>10}\n",
                k + 1,
                r.record,
                r.scale,
                r.pga_mps2,
                r.deck.si,
                r.p_f,
                band,
                r.verdict.map(|v| v.as_str()).unwrap_or("-")
            );
        }
        s += &format!(
            "mean over {} records: deck SI = {:.5} m, p_f = {:.5}{}; {} of {} records reach SI_L\n",
            a.records.len(),
            a.mean_deck_si_m,
            a.mean_p_f,
            band_text(a.mean_p_f_band, a.band_level),
            a.n_may_derail,
            a.records.len()
        );
    }
    s += &format!(
        "verdict (the paper's simplified mean-SI_L rule{}): {}\n",
        if a.records.len() > 1 {
            ", on the mean deck SI"
        } else {
            ""
        },
        a.verdict.map(|v| v.as_str()).unwrap_or("not available")
    );
    for n in &a.notes {
        s += &format!("note: {n}\n");
    }
    s
}

fn line_text(a: &LineAssessment) -> String {
    let mut s = format!(
        "{} bridges against {} record{}{}, sorted by mean p_f:\n",
        a.bridges.len(),
        a.records.len(),
        if a.records.len() == 1 { "" } else { "s" },
        a.pga_mps2
            .map(|p| format!(" scaled to PGA {p} m/s2"))
            .unwrap_or_default()
    );
    s += &format!(
        "{:>4} {:<20} {:>10} {:>8} {:>10} {:>8} {:>17} {:>10} {:>10}\n",
        "rank", "bridge", "chain. km", "f (Hz)", "deck SI", "p_f", "band", "SI_L", "verdict"
    );
    for (k, b) in a.bridges.iter().enumerate() {
        let band = b
            .mean_p_f_band
            .map(|x| format!("{:.4}..{:.4}", x[0], x[1]))
            .unwrap_or_default();
        s += &format!(
            "{:>4} {:<20} {:>10.3} {:>8.4} {:>10.5} {:>8.5} {:>17} {:>10} {:>10}\n",
            k + 1,
            b.name.as_deref().unwrap_or(""),
            b.chainage_km.unwrap_or(f64::NAN),
            b.bridge.sdof.freq_hz,
            b.mean_deck_si_m,
            b.mean_p_f,
            band,
            b.rule_si_l_m.map(|x| format!("{x:.5}")).unwrap_or_default(),
            b.verdict.map(|v| v.as_str()).unwrap_or("-")
        );
    }
    s
}

/// Validates and runs.
pub fn run(a: AssessArgs) -> Result<(), CliError> {
    let pga = a.pga.map(|p| config::positive("--pga", p)).transpose()?;
    let zeta = a
        .zeta
        .map(|z| config::damping("--bridge-zeta", z))
        .transpose()?;
    let table = bake::read_table(&a.table).map_err(assess::AssessError::from)?;
    assess::validate_table(&table)?;
    let recs = load_records(&a)?;
    if recs.is_empty() {
        return Err(assess::AssessError::NoRecords.into());
    }
    let mut text = table_text(&a.table, &table);
    let json;
    if let Some(line_path) = &a.line {
        let mut line = assess::read_line_csv(line_path)?;
        for b in line.iter_mut().filter(|b| b.zeta.is_none()) {
            b.zeta = zeta;
        }
        let res = assess::assess_line(&table, &line, &recs, pga)?;
        if let Some(c) = &a.csv {
            emit(Some(c), &assess::line_result_csv(&res))?;
            text += &format!("wrote {}\n", c.display());
        }
        if !a.no_plot {
            assess::plot_line(&a.plot, &table, &res)?;
            text += &format!("wrote {}\n", a.plot.display());
        }
        text = line_text(&res) + &text;
        json = serde_json::json!({ "table": table_json(&a.table, &table), "line": res });
    } else {
        let mut input = match (a.bridge_freq, a.pier_height) {
            (Some(f), _) => BridgeInput::frequency(config::positive("--bridge-freq", f)?),
            (None, Some(h)) => {
                let (name, props) = properties(&a)?;
                BridgeInput::pier(&name, props, config::positive("--pier-height", h)?)
            }
            (None, None) => unreachable!("clap requires one of the group"),
        };
        input.zeta = zeta;
        let res = assess::assess_records(&table, &input, &recs, pga)?;
        text += &bridge_text(&table, &res);
        if !a.no_plot {
            assess::plot_bridge(&a.plot, &table, &res)?;
            text += &format!(
                "cloud map with the point{} (f, deck SI) drawn in {}\n",
                if res.records.len() > 1 { "s" } else { "" },
                a.plot.display()
            );
        }
        json = serde_json::json!({ "table": table_json(&a.table, &table), "bridge": res });
    }
    if a.json {
        emit(None, &(serde_json::to_string_pretty(&json)? + "\n"))
    } else {
        emit(None, &text)
    }
}
