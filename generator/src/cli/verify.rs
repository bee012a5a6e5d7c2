//! `generator campaign verify`: full simulations against the baked table's p_f.

use super::{write_err, CliError};
use crate::campaign::run::RunError;
use crate::products::verify::{self, VerifyConfig};
use crate::records::{self, ComponentChoice};
use clap::Args;
use std::path::PathBuf;

/// Arguments of `generator campaign verify`.
#[derive(Debug, Args)]
pub struct VerifyArgs {
    /// Folder of records not in the campaign set (MANIFEST.csv or record files), e.g.
    /// ../shared/records/extra; or a single record file.
    #[arg(long)]
    pub records: PathBuf,
    /// Turn a three-component record (JMA CSV) to this azimuth (degrees clockwise from north)
    /// instead of taking its first component: a = a_NS cos az + a_EW sin az.
    #[arg(long)]
    pub azimuth: Option<f64>,
    /// Baked table (JSON mirror).
    #[arg(long, default_value = "tables/derailment_fragility.json")]
    pub table: PathBuf,
    /// Bridge frequencies (Hz): `start:stop:step` or a comma list.
    #[arg(
        long = "bridge-freq",
        value_name = "BRIDGE_FREQ",
        alias = "freqs",
        default_value = "1,2,3,4"
    )]
    pub freqs: String,
    /// PGAs (m/s²), a comma list; `recorded` runs each record as recorded.
    #[arg(
        long = "pga",
        value_name = "PGA",
        alias = "pgas",
        default_value = "2,4,6,8,10"
    )]
    pub pgas: String,
    /// Train speed (km/h).
    #[arg(long, default_value_t = 300.0)]
    pub speed: f64,
    /// Vehicle parameter set or JSON file.
    #[arg(long, default_value = "crh380a")]
    pub vehicle: String,
    /// Output folder for verify.csv, summary.txt and verify.svg.
    #[arg(long, default_value = "out/verify")]
    pub out: PathBuf,
    /// miniSEED channel and gain.
    #[command(flatten)]
    pub mseed: super::MseedArgs,
}

fn invalid(m: String) -> CliError {
    CliError::Run(RunError::Invalid(m))
}

/// Runs `generator campaign verify`.
pub fn run(a: VerifyArgs) -> Result<(), CliError> {
    let freqs = super::campaign::parse_freqs(&a.freqs).map_err(invalid)?;
    let pgas = if a.pgas.trim() == "recorded" {
        None
    } else {
        Some(super::campaign::parse_freqs(&a.pgas).map_err(invalid)?)
    };
    for f in &freqs {
        crate::cli::config::bridge_freq("--bridge-freq", *f)?;
    }
    for p in pgas.iter().flatten() {
        crate::cli::config::pga("--pga", *p)?;
    }
    crate::cli::config::in_range(
        "--speed",
        a.speed,
        f64::MIN_POSITIVE,
        crate::campaign::run::MAX_SPEED_KMH,
        "km/h",
    )?;
    if let Some(az) = a.azimuth {
        crate::cli::config::in_range("--azimuth", az, -360.0, 360.0, "degrees")?;
    }
    let table = crate::campaign::bake::read_table(&a.table)
        .map_err(|e| CliError::Run(RunError::Bake(e)))?;
    let mseed = a.mseed.options()?;
    let records = if a.records.is_dir() {
        records::read_folder_with(&a.records, ComponentChoice::First, &mseed)?
    } else if let Some(az) = a.azimuth {
        let c = records::read_components_with(&a.records, &mseed)?;
        if c.len() < 2 {
            return Err(invalid(format!(
                "{}: --azimuth needs a file with NS and EW components",
                a.records.display()
            )));
        }
        let name = format!("{}@{az}deg", c[0].name);
        vec![verify::rotate(&c[0], &c[1], az, &name)]
    } else {
        vec![records::read_record_with(&a.records, &mseed)?]
    };
    let v = crate::vehicle::Vehicle::load(&a.vehicle)
        .map_err(|e| CliError::Run(RunError::Vehicle(e)))?;
    let contact =
        crate::vehicle::default_contact().map_err(|e| CliError::Run(RunError::Contact(e)))?;
    let cfg = VerifyConfig {
        freqs,
        pgas,
        speed_kmh: a.speed,
        zeta: table.header.bridge_damping,
        criterion: table.header.wheel_lift_m,
    };
    if (a.speed - table.header.speed_kmh).abs() > 1e-9 {
        eprintln!(
            "note: simulating at {} km/h against a table made at {} km/h",
            a.speed, table.header.speed_kmh
        );
    }
    let rows = verify::verify(&records, &table, &v, &contact, &cfg)?;
    std::fs::create_dir_all(&a.out).map_err(write_err(&a.out))?;
    let csv = a.out.join("verify.csv");
    std::fs::write(&csv, verify::rows_csv(&rows)).map_err(write_err(&csv))?;
    let sum = verify::summary(&rows);
    let sp = a.out.join("summary.txt");
    std::fs::write(&sp, &sum).map_err(write_err(&sp))?;
    println!("record                         f [Hz]  PGA [m/s²]  deck SI [m]   p_f    max lift [mm]  derailed");
    for r in &rows {
        println!(
            "{:<30} {:>6.2} {:>10.2} {:>12.3} {:>6} {:>14.2}  {}",
            r.record,
            r.f_hz,
            r.pga,
            r.deck_si_m,
            r.p_f
                .map(|p| format!("{p:.3}"))
                .unwrap_or_else(|| "-".into()),
            r.max_lift_m * 1e3,
            if r.derailed { "yes" } else { "no" }
        );
    }
    print!("\n{sum}");
    let points: Vec<crate::products::assess::MapPoint> = rows
        .iter()
        .map(|r| crate::products::assess::MapPoint {
            label: if r.derailed {
                "D".into()
            } else {
                String::new()
            },
            f_hz: r.f_hz,
            si_m: r.deck_si_m,
        })
        .collect();
    let svg = a.out.join("verify.svg");
    if let Err(e) = crate::products::assess::plot_cloud_map(&svg, &table, &points) {
        eprintln!("note: no plot: {e}");
    }
    println!(
        "outputs in {} (verify.csv, summary.txt, verify.svg: runs on the cloud map, D = derailed)",
        a.out.display()
    );
    Ok(())
}
