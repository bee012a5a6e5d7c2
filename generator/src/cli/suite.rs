//! `generator suite`.

use super::*;

/// Arguments of `generator suite`.
#[derive(Debug, Args)]
#[command(
    after_help = "Example:\n  generator suite --out suite --fema ../shared/records/fema-p695-far-field\n\n\
Writes SYN01.csv .. SYN22.csv (two columns time_s,acc_m/s2), MANIFEST.csv (readable back with the folder \
reader), params.json (scenario and model parameters of each motion) and, with --fema, suite_spectra.svg: \
median PSA/PGA of the suite against the FEMA set."
)]
pub struct SuiteArgs {
    /// Output folder (created if missing).
    #[arg(long)]
    pub out: PathBuf,
    /// FEMA P695 folder (with MANIFEST.csv) to compare the spectra with.
    #[arg(long)]
    pub fema: Option<PathBuf>,
}

#[derive(serde::Serialize)]
struct Params {
    name: String,
    seed: u64,
    scenario: synthetic::Scenario,
    params: synthetic::ModelParams,
    pga_m_per_s2: f64,
    samples: usize,
    dt_s: f64,
}

/// Median of each column of PSA/PGA over records, at `t`.
fn median_shape(recs: &[Record], t: &[f64]) -> Vec<f64> {
    let shapes: Vec<Vec<f64>> = recs
        .iter()
        .map(|r| {
            let sd = spectra::sd_spectrum(&r.acc, r.dt, t, 0.05);
            let pga = r.pga();
            t.iter()
                .zip(&sd)
                .map(|(ti, d)| (2.0 * std::f64::consts::PI / ti).powi(2) * d / pga)
                .collect()
        })
        .collect();
    (0..t.len())
        .map(|k| {
            let mut col: Vec<f64> = shapes.iter().map(|s| s[k]).collect();
            col.sort_by(|a, b| a.total_cmp(b));
            let n = col.len();
            if n % 2 == 1 {
                col[n / 2]
            } else {
                0.5 * (col[n / 2 - 1] + col[n / 2])
            }
        })
        .collect()
}

/// Validates and runs.
pub fn run(a: SuiteArgs) -> Result<(), CliError> {
    let cfg = config::SuiteConfig {
        out: a.out,
        fema: a.fema,
    };
    std::fs::create_dir_all(&cfg.out).map_err(write_err(&cfg.out))?;
    let suite = synthetic::builtin_suite();
    let mut manifest =
        String::from("no,event,station,magnitude,component,file,dt_s,npts,duration_s,pga_g\n");
    let mut params = Vec::new();
    println!(
        "{:<6} {:>4} {:>7} {:>6} {:>6} {:>9} {:>9} {:>8} {:>8}",
        "name", "M", "R (km)", "Vs30", "n", "PGA (g)", "PGV m/s", "D5-95 s", "SI (m)"
    );
    for (i, r) in suite.iter().enumerate() {
        let file = format!("{}.csv", r.name);
        let mut body = String::with_capacity(r.len() * 24);
        body += "time_s,acc_m/s2\n";
        for (k, v) in r.acc.iter().enumerate() {
            body += &format!("{:.2},{:.9e}\n", k as f64 * r.dt, v);
        }
        let p = cfg.out.join(&file);
        std::fs::write(&p, body).map_err(write_err(&p))?;
        let s = synthetic::SCENARIOS[i];
        manifest += &format!(
            "{},\"{}\",synthetic,{},H,{},{},{},{:.3},{:.5}\n",
            i + 1,
            r.meta.event.clone().unwrap_or_default(),
            s.magnitude,
            file,
            r.dt,
            r.len(),
            r.len() as f64 * r.dt,
            r.pga() / units::G
        );
        let ims = spectra::ims(&r.acc, r.dt);
        println!(
            "{:<6} {:>4.1} {:>7.1} {:>6.0} {:>6} {:>9.4} {:>9.4} {:>8.2} {:>8.4}",
            r.name,
            s.magnitude,
            s.r_rup,
            s.vs30,
            r.len(),
            r.pga() / units::G,
            ims.pgv,
            spectra::significant_duration(&r.acc, r.dt),
            ims.si
        );
        params.push(Params {
            name: r.name.clone(),
            seed: synthetic::SEED_BASE + i as u64,
            scenario: s,
            params: synthetic::suite_params(i),
            pga_m_per_s2: r.pga(),
            samples: r.len(),
            dt_s: r.dt,
        });
    }
    let mp = cfg.out.join("MANIFEST.csv");
    std::fs::write(&mp, manifest).map_err(write_err(&mp))?;
    let pp = cfg.out.join("params.json");
    std::fs::write(&pp, serde_json::to_string_pretty(&params)? + "\n").map_err(write_err(&pp))?;
    if let Some(fema_dir) = &cfg.fema {
        let fema = records::read_folder(fema_dir, ComponentChoice::Both)?;
        let t = spectra::period_grid(5, 500);
        let series = vec![
            Series::new(
                format!("suite median ({})", suite.len()),
                &t,
                &median_shape(&suite, &t),
            )
            .styled((214, 39, 40), 3),
            Series::new(
                format!("FEMA median ({})", fema.len()),
                &t,
                &median_shape(&fema, &t),
            )
            .styled((31, 119, 180), 3),
        ];
        let plot = cfg.out.join("suite_spectra.svg");
        plots::line_chart(
            &plot,
            "Normalised 5 % spectra PSA/PGA: built-in suite vs FEMA P695 far-field",
            "period T (s)",
            "PSA / PGA",
            &series,
            true,
            false,
        )?;
        println!("wrote {}", plot.display());
    }
    println!(
        "wrote {} motions, MANIFEST.csv and params.json to {}",
        suite.len(),
        cfg.out.display()
    );
    Ok(())
}
