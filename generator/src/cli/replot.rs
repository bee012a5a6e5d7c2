//! `generator campaign replot`: redraws a finished campaign's plots from its saved CSV files.

use super::CliError;
use crate::products::replot::{replot, PlotKind};
use clap::Args;
use std::path::PathBuf;

/// Arguments of `generator campaign replot`.
#[derive(Debug, Args)]
pub struct ReplotArgs {
    /// A campaign output folder (fragility.csv, cv.csv, pairs.csv, ida.csv, campaign.json), a
    /// campaign's criteria/ folder (comparison.csv) or a folder of `generator campaign verify` CSVs; the
    /// plots are written beside their CSVs.
    pub dir: PathBuf,
    /// Only these plots (comma-separated); default: every plot the folder has the files for.
    #[arg(long, value_enum, value_delimiter = ',')]
    pub only: Vec<PlotKind>,
    /// The baked table (JSON) that the folder's verify CSVs were verified against.
    #[arg(long, value_name = "JSON")]
    pub table: Option<PathBuf>,
}

/// Runs `generator campaign replot`.
pub fn run(a: ReplotArgs) -> Result<(), CliError> {
    let done = replot(&a.dir, &a.only, a.table.as_deref())?;
    for p in &done.written {
        println!("wrote {}", p.display());
    }
    for (k, why) in &done.skipped {
        println!("skipped {k:?}: {why}");
    }
    if done.written.is_empty() {
        println!("nothing to redraw in {}", a.dir.display());
    }
    Ok(())
}
