//! `generator campaign run` and `generator campaign merge`: the IDA campaign, its shards and
//! their merge.

use super::args::{Components, IrregularityArgs};
use super::CliError;
use crate::campaign::ida::{IdaSettings, Search};
use crate::campaign::run::{self, CampaignSettings, RecordSource, RunOptions};
use crate::campaign::Shard;
use crate::fragility::Estimator;
use clap::{Args, ValueEnum};
use std::path::{Path, PathBuf};

/// IDA search.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum SearchKind {
    /// Every PGA step, as in the paper.
    Linear,
    /// The cap, then strides of --stride steps, then bisection on the step grid (same result
    /// when the wheel lift grows monotonically with PGA, far fewer runs).
    Bracket,
}

/// The defaults of every campaign option: the library's own ([`CampaignSettings::default`]).
fn defaults() -> CampaignSettings {
    CampaignSettings::default()
}

/// Arguments of `generator campaign run`.
#[derive(Debug, Args)]
pub struct CampaignArgs {
    /// Folder of ground motions (with MANIFEST.csv), e.g. ../shared/records/fema-p695-far-field;
    /// default: the built-in synthetic suite of 22 motions.
    #[arg(long)]
    pub records: Option<PathBuf>,
    /// Components of each record.
    #[arg(long, value_enum, default_value_t = Components::First)]
    pub components: Components,
    /// Deck model (--deck-model, --rail-height).
    #[command(flatten)]
    pub deck: super::deck::DeckArgs,
    /// Bridge frequencies (Hz): `start:stop:step` or a comma list.
    #[arg(
        long = "bridge-freq",
        value_name = "BRIDGE_FREQ",
        alias = "freqs",
        default_value = "0.5:5.0:0.25"
    )]
    pub freqs: String,
    /// Train speed (km/h).
    #[arg(long, default_value_t = defaults().speed_kmh)]
    pub speed: f64,
    /// Vehicle parameter set (crh380a, zhai-passenger) or a JSON file.
    #[arg(long, default_value_t = defaults().vehicle)]
    pub vehicle: String,
    /// Track irregularity.
    #[command(flatten)]
    pub irregularity: IrregularityArgs,
    /// Bridge SDOF damping ratio.
    #[arg(long = "bridge-zeta", value_name = "BRIDGE_ZETA", alias = "damping", default_value_t = defaults().bridge_damping)]
    pub damping: f64,
    /// First PGA of the IDA (m/s²).
    #[arg(long, default_value_t = defaults().ida.start)]
    pub pga_start: f64,
    /// PGA step (m/s²).
    #[arg(long, default_value_t = defaults().ida.step)]
    pub pga_step: f64,
    /// PGA cap (m/s²): a record that never derails below it is right-censored.
    #[arg(long, default_value_t = defaults().ida.cap)]
    pub pga_cap: f64,
    /// IDA search strategy.
    #[arg(long, value_enum, default_value_t = SearchKind::Bracket)]
    pub search: SearchKind,
    /// Grid steps per stride of the bracketed search (32 steps = 3.2 m/s² by default; the
    /// bisection that follows finds the same grid PGA as the linear search when the lift grows
    /// monotonically with PGA).
    #[arg(long, default_value_t = crate::campaign::ida::DEFAULT_STRIDE)]
    pub stride: u32,
    /// Refine the critical PGA by bisection to this tolerance (m/s²).
    #[arg(long)]
    pub refine: Option<f64>,
    /// Extra PGA steps after the critical one to detect non-monotonic IDA curves (linear search).
    #[arg(long, default_value_t = defaults().ida.monotonic_check)]
    pub monotonic_check: u32,
    /// Fit baked into the table.
    #[arg(long, value_enum, default_value_t = defaults().reduce.estimator)]
    pub estimator: Estimator,
    /// Bootstrap resamples for the confidence bands (0: none).
    #[arg(long, default_value_t = defaults().reduce.n_boot)]
    pub bootstrap: usize,
    /// Integration step (s).
    #[arg(long, default_value_t = defaults().dt)]
    pub dt: f64,
    /// Free-vibration tail after each record (s).
    #[arg(long, default_value_t = defaults().tail)]
    pub tail: f64,
    /// Use only the first N records (quick runs).
    #[arg(long)]
    pub max_records: Option<usize>,
    /// Truncate records to this duration (s) (quick runs).
    #[arg(long)]
    pub max_duration: Option<f64>,
    /// Output folder (checkpoint, CSV, plots, tables/).
    #[arg(long, default_value = "out/campaign")]
    pub out: PathBuf,
    /// Also copy the baked tables into this folder (e.g. `tables`).
    #[arg(long)]
    pub bake_into: Option<PathBuf>,
    /// Run only shard K of N (`K/N`); merge the shard folders with `generator campaign merge`.
    #[arg(long)]
    pub shard: Option<String>,
    /// Worker threads (default: all cores). Results do not depend on it.
    #[arg(long)]
    pub threads: Option<usize>,
    /// No progress bar.
    #[arg(long)]
    pub no_progress: bool,
    /// Derailment criteria, a comma list of lift, yq, unloading, track-shift, overturning and
    /// any (the first of the five): one IDA each over shared runs, each run going on until all
    /// listed criteria are exceeded. The first in canonical order leads the reports and, if it
    /// is the lift, the baked tables; each gets its fragility in criteria/<name>/.
    #[arg(long, default_value = "lift")]
    pub criterion: String,
    /// Exit with an error after N newly finished pairs (for testing failure handling).
    #[arg(long, hide = true)]
    pub fail_after_pairs: Option<usize>,
}

/// Parse `start:stop:step` or `a,b,c`.
pub fn parse_freqs(s: &str) -> Result<Vec<f64>, String> {
    let bad = || format!("frequencies `{s}`: expected start:stop:step or a comma list of Hz");
    if let Some((a, rest)) = s.split_once(':') {
        let (b, c) = rest.split_once(':').ok_or_else(bad)?;
        let (a, b, c): (f64, f64, f64) = (
            a.trim().parse().map_err(|_| bad())?,
            b.trim().parse().map_err(|_| bad())?,
            c.trim().parse().map_err(|_| bad())?,
        );
        if !(c > 0.0 && b >= a && a > 0.0 && b.is_finite()) {
            return Err(bad());
        }
        // the grid size is checked before the grid is built
        let n = ((b - a) / c + 1e-9).floor();
        if n.is_nan() || n >= run::MAX_FREQS as f64 {
            return Err(format!(
                "frequencies `{s}`: {} frequencies, more than the {} a campaign may have",
                crate::units::num(n + 1.0),
                run::MAX_FREQS
            ));
        }
        let n = n as usize;
        Ok((0..=n)
            .map(|i| ((a + i as f64 * c) * 1e9).round() / 1e9)
            .collect())
    } else {
        let v: Result<Vec<f64>, _> = s.split(',').map(|x| x.trim().parse::<f64>()).collect();
        let v = v.map_err(|_| bad())?;
        if v.is_empty()
            || v.iter().any(|f| !f.is_finite() || *f <= 0.0)
            || v.windows(2).any(|w| w[1] <= w[0])
        {
            return Err(bad());
        }
        Ok(v)
    }
}

fn invalid(msg: String) -> CliError {
    CliError::Run(run::RunError::Invalid(msg))
}

impl CampaignArgs {
    /// The validated settings.
    pub fn settings(&self) -> Result<CampaignSettings, CliError> {
        let freqs = parse_freqs(&self.freqs).map_err(invalid)?;
        let s = CampaignSettings {
            records: match &self.records {
                None => RecordSource::Builtin,
                Some(p) => RecordSource::Folder {
                    path: p.clone(),
                    both: self.components == Components::Both,
                },
            },
            max_records: self.max_records,
            max_duration: self.max_duration,
            freqs,
            bridge_damping: self.damping,
            speed_kmh: self.speed,
            vehicle: self.vehicle.clone(),
            irregularity: self.irregularity.irregularity.settings(),
            ida: IdaSettings {
                start: self.pga_start,
                step: self.pga_step,
                cap: self.pga_cap,
                search: match self.search {
                    SearchKind::Linear => Search::Linear,
                    SearchKind::Bracket => Search::Bracket {
                        stride: self.stride,
                    },
                },
                refine: self.refine,
                monotonic_check: self.monotonic_check,
            },
            dt: self.dt,
            tail: self.tail,
            criterion: crate::vehicle::criteria::DERAIL_LIFT,
            reduce: crate::campaign::ReduceSettings {
                estimator: self.estimator,
                n_boot: self.bootstrap,
                ..Default::default()
            },
            deck_model: self.deck.deck_model,
            rail_height: self.deck.rail_height()?,
            criteria: crate::vehicle::criteria::CriterionSet::parse_list(&self.criterion)
                .map_err(|e| invalid(format!("--criterion: {e}")))?
                .members(),
        };
        if s.criteria[0] != crate::vehicle::criteria::Criterion::Lift && self.bake_into.is_some() {
            return Err(invalid(
                "--bake-into needs the lift among the criteria: the tables are baked on it".into(),
            ));
        }
        s.validate().map_err(|e| CliError::Run(e.into()))?;
        Ok(s)
    }
}

/// Copy the baked table files of `out/tables` into `dest`.
fn bake_into(out: &Path, dest: &Path) -> Result<(), CliError> {
    std::fs::create_dir_all(dest).map_err(super::write_err(dest))?;
    for f in ["drft", "json", "csv"]
        .map(|e| format!("{}.{e}", crate::campaign::bake::STEM))
        .into_iter()
        .chain(["manifest.json".to_string()])
    {
        let from = out.join("tables").join(&f);
        let to = dest.join(&f);
        std::fs::copy(&from, &to).map_err(super::write_err(&to))?;
    }
    eprintln!("tables copied into {}", dest.display());
    Ok(())
}

/// Runs `generator campaign run`.
pub fn run(a: CampaignArgs) -> Result<(), CliError> {
    let settings = a.settings()?;
    if a.threads
        .is_some_and(|n| !(1..=run::MAX_THREADS).contains(&n))
    {
        return Err(invalid(format!(
            "--threads must be 1 ..= {}",
            run::MAX_THREADS
        )));
    }
    let shard = match &a.shard {
        Some(s) => Shard::parse(s).map_err(invalid)?,
        None => Shard::ALL,
    };
    let t0 = std::time::Instant::now();
    let inputs = run::prepare_inputs(&settings, shard)?;
    eprintln!(
        "campaign: {} records x {} frequencies, vehicle {} at {} km/h, shard {}/{} -> {}",
        inputs.records.len(),
        settings.freqs.len(),
        inputs.file.vehicle_name,
        settings.speed_kmh,
        shard.index,
        shard.count,
        a.out.display()
    );
    let opts = RunOptions {
        threads: a.threads,
        progress: !a.no_progress,
        fail_after_pairs: a.fail_after_pairs,
        ..RunOptions::default()
    };
    let results = run::run_shard(&inputs, &a.out, &opts)?;
    if shard.count > 1 {
        eprintln!(
            "shard {}/{} done: {} pairs in {:.1} s; merge the shard folders with `generator campaign merge`",
            shard.index,
            shard.count,
            results.len(),
            t0.elapsed().as_secs_f64()
        );
        return Ok(());
    }
    let fin = run::finish(&inputs.file, &results, &a.out)?;
    print!("{}", fin.summary);
    eprintln!(
        "wall time {:.1} s; outputs in {}",
        t0.elapsed().as_secs_f64(),
        a.out.display()
    );
    if let Some(d) = &a.bake_into {
        bake_into(&a.out, d)?;
    }
    Ok(())
}

/// Arguments of `generator campaign merge`.
#[derive(Debug, Args)]
pub struct MergeArgs {
    /// Output folder of the merged campaign.
    #[arg(long)]
    pub out: PathBuf,
    /// Also copy the baked tables into this folder.
    #[arg(long)]
    pub bake_into: Option<PathBuf>,
    /// The shard folders (each holding campaign.json and checkpoint.jsonl).
    #[arg(required = true)]
    pub shards: Vec<PathBuf>,
}

/// Runs `generator campaign merge`.
pub fn run_merge(a: MergeArgs) -> Result<(), CliError> {
    let (file, results) = run::merge_shards(&a.shards)?;
    if file.settings.criteria[0] != crate::vehicle::criteria::Criterion::Lift
        && a.bake_into.is_some()
    {
        return Err(invalid(
            "--bake-into needs the lift among the criteria: the tables are baked on it".into(),
        ));
    }
    let fin = run::finish(&file, &results, &a.out)?;
    print!("{}", fin.summary);
    if let Some(d) = &a.bake_into {
        bake_into(&a.out, d)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frequency_lists() {
        let f = parse_freqs("0.5:5.0:0.25").unwrap();
        assert_eq!(f.len(), 19);
        assert_eq!(f[0], 0.5);
        assert_eq!(f[18], 5.0);
        assert_eq!(f[1], 0.75);
        assert_eq!(parse_freqs("1,2.9").unwrap(), vec![1.0, 2.9]);
        assert!(parse_freqs("2,1").is_err());
        assert!(parse_freqs("a:b").is_err());
        assert!(parse_freqs("1:0.5:0.1").is_err());
    }
}
