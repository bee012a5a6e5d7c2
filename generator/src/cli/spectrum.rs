//! `generator spectrum`.

use super::*;

/// Arguments of `generator spectrum`.
#[derive(Debug, Args)]
#[command(
    after_help = "Example:\n  generator spectrum ../shared/records/fema-p695-far-field/RSN1111_KOBE_NIS000.AT2 --bridge-freq 2.9 --csv kobe.csv --plot kobe.svg\n\n\
CSV columns: period_s, sd_m, psv_m_per_s, psa_m_per_s2 for the ground and, with --bridge-freq, the same for the \
absolute deck acceleration. The SVG shows ground and deck PSA side by side."
)]
pub struct SpectrumArgs {
    /// The record.
    #[command(flatten)]
    pub record: RecordArgs,
    /// Damping ratio of the spectrum's oscillators.
    #[arg(
        long = "spectrum-zeta",
        value_name = "SPECTRUM_ZETA",
        alias = "zeta",
        default_value_t = 0.05
    )]
    pub zeta: f64,
    /// First period (s).
    #[arg(long, default_value_t = 0.05)]
    pub t_min: f64,
    /// Last period (s).
    #[arg(long, default_value_t = 5.0)]
    pub t_max: f64,
    /// Period step (s).
    #[arg(long, default_value_t = 0.01)]
    pub t_step: f64,
    /// CSV output file (default or `-`: standard output).
    #[arg(long, value_name = "PATH")]
    pub csv: Option<PathBuf>,
    /// SVG plot file.
    #[arg(long, value_name = "PATH")]
    pub plot: Option<PathBuf>,
}

/// Validates and runs.
pub fn run(a: SpectrumArgs) -> Result<(), CliError> {
    let cfg = config::SpectrumConfig {
        source: a.record.source()?,
        pga: a.record.pga()?,
        bridge: a.record.bridge()?,
        zeta: config::damping("--spectrum-zeta", a.zeta)?,
        periods: config::period_range(a.t_min, a.t_max, a.t_step)?,
        csv: a.csv,
        plot: a.plot,
    };
    let (r, _) = load_scaled(&cfg.source, cfg.pga)?;
    let t = &cfg.periods;
    let sd = spectra::sd_spectrum(&r.acc, r.dt, t, cfg.zeta);
    let deck_sd = cfg.bridge.map(|b| {
        let d = bridge::deck_motion(&b, &r.acc, r.dt);
        spectra::sd_spectrum(&d.lateral_acc, d.dt, t, cfg.zeta)
    });
    let w = |ti: f64| 2.0 * std::f64::consts::PI / ti;
    let mut s = String::from("period_s,sd_m,psv_m_per_s,psa_m_per_s2");
    if deck_sd.is_some() {
        s += ",deck_sd_m,deck_psv_m_per_s,deck_psa_m_per_s2";
    }
    s += "\n";
    for (k, ti) in t.iter().enumerate() {
        let wi = w(*ti);
        s += &format!("{ti:.4},{:e},{:e},{:e}", sd[k], wi * sd[k], wi * wi * sd[k]);
        if let Some(d) = &deck_sd {
            s += &format!(",{:e},{:e},{:e}", d[k], wi * d[k], wi * wi * d[k]);
        }
        s += "\n";
    }
    emit(cfg.csv.as_deref(), &s)?;
    if let Some(p) = &cfg.plot {
        let psa =
            |v: &[f64]| -> Vec<f64> { t.iter().zip(v).map(|(ti, d)| w(*ti).powi(2) * d).collect() };
        let mut charts = vec![Chart {
            title: format!("{}: ground PSA ({:.0} % damping)", r.name, cfg.zeta * 100.0),
            x_label: "period T (s)".into(),
            y_label: "PSA (m/s2)".into(),
            log_x: true,
            log_y: false,
            series: vec![Series::new("ground", t, &psa(&sd))],
            colorbar: None,
        }];
        if let (Some(d), Some(b)) = (&deck_sd, cfg.bridge) {
            charts.push(Chart {
                title: format!("deck PSA, bridge f = {} Hz", b.freq_hz),
                x_label: "period T (s)".into(),
                y_label: "PSA (m/s2)".into(),
                log_x: true,
                log_y: false,
                series: vec![Series::new("deck", t, &psa(d)).styled((214, 39, 40), 2)],
                colorbar: None,
            });
        }
        plots::grid_charts(p, &charts, (800, 560))?;
    }
    Ok(())
}
