//! `generator bridge`.

use super::*;

/// Arguments of `generator bridge sdof` (defaults: the Table 1 bridge of docs/PARAMETERS.md
/// section 8.1).
#[derive(Debug, Args)]
#[command(
    after_help = "Example:\n  generator bridge sdof --pier-height 20\n  generator bridge sdof --pier-height 10,15,20,25,30 --csv\n  generator bridge sdof --bridge-freq 2.0\n\n\
m_eq = m_u + 0.3 m_p, k = 3 E I_out / h^3 (cantilever pier), f = sqrt(k/m_eq)/(2 pi). The Table 1 bridge \
(32 m box girder, 20 m pier) gives about 2.90 Hz. The girder and pier properties default to Table 1's."
)]
pub struct BridgeArgs {
    /// Pier heights (m), comma-separated.
    #[arg(
        long = "pier-height",
        value_name = "PIER_HEIGHT",
        alias = "height",
        value_delimiter = ','
    )]
    pub height: Vec<f64>,
    /// Target bridge frequency (Hz): prints the pier height that gives it.
    #[arg(long = "bridge-freq", value_name = "BRIDGE_FREQ", alias = "freq")]
    pub freq: Option<f64>,
    /// Girder and pier properties.
    #[command(flatten)]
    pub sections: super::args::SectionArgs,
    /// Bridge damping ratio.
    #[arg(long = "bridge-zeta", value_name = "BRIDGE_ZETA", alias = "zeta", default_value_t = BridgeProperties::table1().zeta)]
    pub zeta: f64,
    /// Output format.
    #[command(flatten)]
    pub format: FormatArgs,
}

/// Validates and runs.
pub fn run(a: BridgeArgs) -> Result<(), CliError> {
    let mut props = BridgeProperties {
        zeta: a.zeta,
        ..BridgeProperties::table1()
    };
    a.sections.apply(&mut props);
    props.validate()?;
    let heights = a
        .height
        .iter()
        .map(|h| config::positive("--pier-height", *h))
        .collect::<Result<Vec<_>, _>>()?;
    let target = a
        .freq
        .map(|f| config::positive("--bridge-freq", f))
        .transpose()?;
    if heights.is_empty() && target.is_none() {
        return Err(ConfigError::BridgeNothingToDo.into());
    }
    let cfg = config::BridgeConfig {
        props,
        heights,
        target_freq: target,
        output: a.format.outputs()?.0,
    };
    let csv_file = a.format.outputs()?.1;
    let mut eqs: Vec<bridge::Equivalent> = cfg
        .heights
        .iter()
        .map(|h| cfg.props.equivalent(*h))
        .collect();
    if let Some(f) = cfg.target_freq {
        match cfg.props.height_for_frequency(f) {
            Some(h) => eqs.push(cfg.props.equivalent(h)),
            None => {
                return Err(ConfigError::NotPositive {
                    name: "--bridge-freq (no pier height in 0.5..500 m gives it)",
                    value: f,
                }
                .into())
            }
        }
    }
    let csv = || {
        let mut s = String::from(
            "pier_height_m,m_u_kg,m_p_kg,m_eq_kg,k_eq_n_per_m,freq_hz,period_s,zeta\n",
        );
        for e in &eqs {
            s += &format!(
                "{},{:e},{:e},{:e},{:e},{},{},{}\n",
                e.pier_height,
                e.m_u,
                e.m_p,
                e.m_eq,
                e.k_eq,
                e.sdof.freq_hz,
                e.sdof.period(),
                e.sdof.zeta
            );
        }
        s
    };
    let text = match cfg.output {
        OutputFormat::Json => serde_json::to_string_pretty(&eqs)? + "\n",
        OutputFormat::Csv => csv(),
        OutputFormat::Table => {
            let mut s = format!(
                "{:>8} {:>12} {:>12} {:>12} {:>12} {:>9} {:>8}\n",
                "h (m)", "m_u (kg)", "m_p (kg)", "m_eq (kg)", "k (N/m)", "f (Hz)", "T (s)"
            );
            for e in &eqs {
                s += &format!(
                    "{:>8.3} {:>12.4e} {:>12.4e} {:>12.4e} {:>12.4e} {:>9.4} {:>8.4}\n",
                    e.pier_height,
                    e.m_u,
                    e.m_p,
                    e.m_eq,
                    e.k_eq,
                    e.sdof.freq_hz,
                    e.sdof.period()
                );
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
