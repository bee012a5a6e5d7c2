//! `generator bridge`.

use super::*;

/// Arguments of `generator bridge` (defaults: the Table 1 bridge of docs/PARAMETERS.md section
/// 8.1).
#[derive(Debug, Args)]
#[command(
    after_help = "Example:\n  generator bridge --height 20\n  generator bridge --height 10,15,20,25,30 --csv\n  generator bridge --freq 2.0\n\n\
m_eq = m_u + 0.3 m_p, k = 3 E I_out / h^3 (cantilever pier), f = sqrt(k/m_eq)/(2 pi). The Table 1 bridge \
(32 m box girder, 20 m pier) gives about 2.90 Hz."
)]
pub struct BridgeArgs {
    /// Pier heights (m), comma-separated.
    #[arg(long, value_delimiter = ',')]
    pub height: Vec<f64>,
    /// Target frequency (Hz): prints the pier height that gives it.
    #[arg(long)]
    pub freq: Option<f64>,
    /// Span carried by one pier (m).
    #[arg(long, default_value_t = BridgeProperties::table1().span)]
    pub span: f64,
    /// Girder cross-section area (m2).
    #[arg(long, default_value_t = BridgeProperties::table1().girder_area)]
    pub girder_area: f64,
    /// Girder density (kg/m3).
    #[arg(long, default_value_t = BridgeProperties::table1().girder_density)]
    pub girder_density: f64,
    /// Extra constant load per pier (kg).
    #[arg(long, default_value_t = 0.0)]
    pub extra_mass: f64,
    /// Pier cross-section area (m2).
    #[arg(long, default_value_t = BridgeProperties::table1().pier_area)]
    pub pier_area: f64,
    /// Pier density (kg/m3).
    #[arg(long, default_value_t = BridgeProperties::table1().pier_density)]
    pub pier_density: f64,
    /// Pier second moment of area for transverse bending (m4).
    #[arg(long, default_value_t = BridgeProperties::table1().pier_inertia)]
    pub pier_inertia: f64,
    /// Pier Young's modulus (Pa).
    #[arg(long, default_value_t = BridgeProperties::table1().pier_modulus)]
    pub pier_modulus: f64,
    /// Damping ratio.
    #[arg(long, default_value_t = 0.05)]
    pub zeta: f64,
    /// Output format.
    #[command(flatten)]
    pub format: FormatArgs,
}

/// Validates and runs.
pub fn run(a: BridgeArgs) -> Result<(), CliError> {
    let props = BridgeProperties {
        span: a.span,
        girder_area: a.girder_area,
        girder_density: a.girder_density,
        extra_mass: a.extra_mass,
        pier_area: a.pier_area,
        pier_density: a.pier_density,
        pier_inertia: a.pier_inertia,
        pier_modulus: a.pier_modulus,
        zeta: a.zeta,
        pier_mass_factor: 0.3,
    };
    props.validate()?;
    let heights = a
        .height
        .iter()
        .map(|h| config::positive("--height", *h))
        .collect::<Result<Vec<_>, _>>()?;
    let target = a.freq.map(|f| config::positive("--freq", f)).transpose()?;
    if heights.is_empty() && target.is_none() {
        return Err(ConfigError::BridgeNothingToDo.into());
    }
    let cfg = config::BridgeConfig {
        props,
        heights,
        target_freq: target,
        output: a.format.format(),
    };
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
                    name: "--freq (no pier height in 0.5..500 m gives it)",
                    value: f,
                }
                .into())
            }
        }
    }
    let text = match cfg.output {
        OutputFormat::Json => serde_json::to_string_pretty(&eqs)? + "\n",
        OutputFormat::Csv => {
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
        }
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
    emit(None, &text)
}
