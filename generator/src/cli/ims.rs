//! `generator ims`.

use super::*;

/// How `generator ims` prints the SI.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, clap::ValueEnum)]
pub enum SiUnit {
    /// The SI in m (∫ PSV dT).
    #[default]
    M,
    /// The SI / 2.4 s in kine (cm/s), a band-averaged pseudo-velocity at 5 % damping.
    Kine,
    /// Both.
    Both,
}

/// Which SI definitions `generator ims` prints.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, clap::ValueEnum)]
pub enum SiDefinition {
    /// The project's SI only (5 %, 0.1-2.5 s, pseudo-velocity, no 1/2.4).
    #[default]
    Housner,
    /// Adds Katayama's SI (SI_K), that of Japanese SI sensors: h = 0.2, 1/2.4, in kine.
    Katayama,
}

/// Arguments of `generator ims`.
#[derive(Debug, Args)]
#[command(
    after_help = "Example:\n  generator ims ../shared/records/fema-p695-far-field/RSN953_NORTHR_MUL009.AT2 --pga 3 --bridge-freq 2.9 --json\n\n\
IMs: PGA (m/s2), PGV (m/s), PGD (m), PSA, PSV, PSD = peaks over T = 0.05..5.00 s, SI = integral of PSV over \
0.10..2.50 s (m, trapezoid, 241 periods, no 1/2.4), ASI likewise of PSA (m/s); 5 % damping. Deck IMs \
(PDA, PDV, PDD, ...) are those of the absolute deck motion of the bridge SDOF. --si-unit kine prints \
SI / 2.4 s in kine (cm/s), still at 5 % damping; --si-definition katayama adds SI_K, the SI of Japanese \
SI sensors (h = 0.2, 1/2.4, kine, Sv taken as the pseudo-velocity). The two are different numbers for \
the same motion: compare SI with SI and SI_K with SI_K."
)]
pub struct ImsArgs {
    /// The record.
    #[command(flatten)]
    pub record: RecordArgs,
    /// SI unit: m, kine (SI / 2.4 s) or both.
    #[arg(long, value_enum, default_value_t = SiUnit::M)]
    pub si_unit: SiUnit,
    /// katayama: also print Katayama's SI (h = 0.2, 1/2.4, kine) as SI_K.
    #[arg(long, value_enum, default_value_t = SiDefinition::Housner)]
    pub si_definition: SiDefinition,
    /// Output format.
    #[command(flatten)]
    pub format: FormatArgs,
}

/// Deck names of the 8 IMs.
pub const DECK_NAMES: [&str; 8] = [
    "pda", "pdv", "pdd", "psa_d", "psv_d", "psd_d", "si_d", "asi_d",
];

#[derive(serde::Serialize)]
struct Out<'a> {
    record: &'a str,
    dt_s: f64,
    samples: usize,
    scale: f64,
    bridge: Option<Sdof>,
    ground: Ims,
    deck: Option<Ims>,
    #[serde(skip_serializing_if = "Option::is_none")]
    si_kine: Option<Extra>,
    #[serde(skip_serializing_if = "Option::is_none")]
    si_katayama_kine: Option<Extra>,
}

/// A further SI value of the ground and the deck.
#[derive(serde::Serialize, Clone, Copy)]
struct Extra {
    ground: f64,
    deck: Option<f64>,
}

/// Validates and runs.
pub fn run(a: ImsArgs) -> Result<(), CliError> {
    let cfg = config::ImsConfig {
        source: a.record.source()?,
        pga: a.record.pga()?,
        bridge: a.record.bridge()?,
        output: a.format.outputs()?.0,
    };
    let csv_file = a.format.outputs()?.1;
    let (r, scale) = load_scaled(&cfg.source, cfg.pga)?;
    let ground = spectra::ims(&r.acc, r.dt);
    let deck_motion = cfg.bridge.map(|b| bridge::deck_motion(&b, &r.acc, r.dt));
    let deck = deck_motion.as_ref().map(bridge::deck::ims_of_deck);
    let si_kine = (a.si_unit != SiUnit::M).then(|| Extra {
        ground: spectra::si_mean_kine(ground.si),
        deck: deck.map(|d| spectra::si_mean_kine(d.si)),
    });
    let si_katayama_kine = (a.si_definition == SiDefinition::Katayama).then(|| Extra {
        ground: spectra::si_katayama(&r.acc, r.dt),
        deck: deck_motion
            .as_ref()
            .map(|d| spectra::si_katayama(&d.lateral_acc, d.dt)),
    });
    // the rows after the 8 IMs: (name, unit, ground, deck name, deck)
    let mut extra_rows: Vec<(&str, &str, f64, &str, Option<f64>)> = Vec::new();
    if let Some(e) = si_kine {
        extra_rows.push(("si/2.4", "kine", e.ground, "si_d/2.4", e.deck));
    }
    if let Some(e) = si_katayama_kine {
        extra_rows.push(("si_k", "kine", e.ground, "si_k_d", e.deck));
    }
    let show_m = a.si_unit != SiUnit::Kine;
    let csv = || {
        let mut s = String::from("im,unit,ground,deck_im,deck\n");
        for (k, deck_name) in DECK_NAMES.iter().enumerate() {
            if k == 6 && !show_m {
                continue;
            }
            let d = deck
                .map(|d| format!("{:e}", d.values()[k]))
                .unwrap_or_default();
            s += &format!(
                "{},{},{:e},{},{}\n",
                Ims::NAMES[k],
                Ims::UNITS[k],
                ground.values()[k],
                deck_name,
                d
            );
        }
        for (name, unit, g, dn, d) in &extra_rows {
            let d = d.map(|d| format!("{d:e}")).unwrap_or_default();
            s += &format!("{name},{unit},{g:e},{dn},{d}\n");
        }
        s
    };
    let text = match cfg.output {
        OutputFormat::Json => {
            let out = Out {
                record: &r.name,
                dt_s: r.dt,
                samples: r.len(),
                scale,
                bridge: cfg.bridge,
                ground,
                deck,
                si_kine,
                si_katayama_kine,
            };
            serde_json::to_string_pretty(&out)? + "\n"
        }
        OutputFormat::Csv => csv(),
        OutputFormat::Table => {
            let mut s = format!(
                "record {} (dt {} s, {} samples{})\n",
                r.name,
                r.dt,
                r.len(),
                if cfg.pga.is_some() {
                    format!(", scaled by {scale:.4} to PGA {:.4} m/s2", r.pga())
                } else {
                    String::new()
                }
            );
            if let Some(b) = cfg.bridge {
                s += &format!("bridge SDOF f = {} Hz, damping {}\n", b.freq_hz, b.zeta);
            }
            s += &format!("{:<6} {:>14} {:<6}", "IM", "ground", "unit");
            if deck.is_some() {
                s += &format!(" {:<6} {:>14}", "deck", "value");
            }
            s += "\n";
            for (k, deck_name) in DECK_NAMES.iter().enumerate() {
                if k == 6 && !show_m {
                    continue;
                }
                s += &format!(
                    "{:<6} {:>14.6} {:<6}",
                    Ims::NAMES[k].to_uppercase(),
                    ground.values()[k],
                    Ims::UNITS[k]
                );
                if let Some(d) = deck {
                    s += &format!(" {:<6} {:>14.6}", deck_name.to_uppercase(), d.values()[k]);
                }
                s += "\n";
            }
            for (name, unit, g, dn, d) in &extra_rows {
                s += &format!("{:<6} {:>14.6} {:<6}", name.to_uppercase(), g, unit);
                if let Some(d) = d {
                    // a deck name longer than the column takes from the value's width
                    let w = 14 - dn.len().saturating_sub(6);
                    s += &format!(" {:<6} {:>w$.6}", dn.to_uppercase(), d);
                }
                s += "\n";
            }
            if !extra_rows.is_empty() {
                s += "SI/2.4: the SI (5 %) per second of band; SI_K: Katayama's SI (h = 0.2, 1/2.4); \
                      different numbers for one motion\n";
            }
            s
        }
    };
    emit(None, &text)?;
    if let Some(p) = csv_file {
        emit(Some(p), &csv())?;
    }
    Ok(())
}
