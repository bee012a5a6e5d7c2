//! The campaign with the real physics: records -> bridge SDOF -> deck motion -> 31-DOF vehicle
//! with nonlinear contact, through the engine of [`crate::campaign`], with checkpoint, shards,
//! progress, reports, plots and baked tables.

use crate::bridge::{ims16, table1_deck_motion, DeckModel, Sdof, DEFAULT_RAIL_HEIGHT};
use crate::campaign::bake::{self, BakedTable, TableHeader};
use crate::campaign::checkpoint::read_entries;
use crate::campaign::ida::RunSummary;
use crate::campaign::report;
use crate::campaign::settings::{io, is_lift_only};
pub use crate::campaign::settings::{
    CampaignFile, CampaignSettings, RecordSource, RunError, DT_RANGE_S, MAX_BOOTSTRAP, MAX_FREQS,
    MAX_PGA_STEPS, MAX_SPEED_KMH, MAX_TAIL_S, MAX_THREADS,
};
use crate::campaign::{self, all_pairs, PairKey, PairModel, PairResult, Shard};
use crate::contact::{ContactConfig, NonlinearContact};
use crate::records::{self, ComponentChoice, Record};
use crate::track::irregularity::TrackIrregularity;
use crate::track::TrackParams;
use crate::vehicle::criteria::{Criterion, CriterionSet};
use crate::vehicle::lanes::{LaneJob, LaneServer, LANES};
use crate::vehicle::{Prepared, SimConfig, Vehicle};
use sha2::{Digest, Sha256};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::{Duration, Instant};

/// The records of a campaign, scaled to PGA = 1 m/s² (and truncated if asked).
pub fn load_records(s: &CampaignSettings) -> Result<Vec<Record>, RunError> {
    let mut recs = match &s.records {
        RecordSource::Builtin => records::synthetic::builtin_suite(),
        RecordSource::Folder { path, both } => records::read_folder(
            path,
            if *both {
                ComponentChoice::Both
            } else {
                ComponentChoice::First
            },
        )?,
    };
    if let Some(n) = s.max_records {
        recs.truncate(n);
    }
    if recs.is_empty() {
        return Err(RunError::Invalid("the campaign has no records".into()));
    }
    let mut out = Vec::with_capacity(recs.len());
    for mut r in recs {
        if let Some(d) = s.max_duration {
            let n = ((d / r.dt).floor() as usize + 1).min(r.acc.len());
            r.acc.truncate(n);
        }
        // the readers refuse non-finite values, so the PGA is finite here
        if r.pga().is_nan() || r.pga() <= 0.0 {
            return Err(RunError::Invalid(format!("record {} has zero PGA", r.name)));
        }
        out.push(r.scaled_to_pga(1.0));
    }
    Ok(out)
}

/// SHA-256 over the records as the campaign uses them: for each, name, dt and samples (f64 LE).
pub fn records_hash(recs: &[Record]) -> String {
    let mut h = Sha256::new();
    for r in recs {
        h.update((r.name.len() as u64).to_le_bytes());
        h.update(r.name.as_bytes());
        h.update(r.dt.to_le_bytes());
        h.update((r.acc.len() as u64).to_le_bytes());
        for a in &r.acc {
            h.update(a.to_le_bytes());
        }
    }
    hex(&h.finalize())
}

fn hex(b: &[u8]) -> String {
    b.iter().map(|x| format!("{x:02x}")).collect()
}

/// Prepared inputs of a campaign.
pub struct Inputs {
    /// Records at PGA 1 m/s².
    pub records: Vec<Record>,
    /// Vehicle.
    pub vehicle: Vehicle,
    /// Contact model.
    pub contact: NonlinearContact,
    /// Track.
    pub track: TrackParams,
    /// Irregularity, synthesised once for the longest run.
    pub irregularity: Option<Arc<TrackIrregularity>>,
    /// The description file.
    pub file: CampaignFile,
}

/// Load and hash everything a campaign needs.
pub fn prepare_inputs(s: &CampaignSettings, shard: Shard) -> Result<Inputs, RunError> {
    s.validate()?;
    let records = load_records(s)?;
    let vehicle = Vehicle::load(&s.vehicle)?;
    let contact = NonlinearContact::new(&ContactConfig::default())?;
    let track = match s.deck_model {
        DeckModel::Girder => TrackParams::default(),
        DeckModel::RailLevel => {
            let h_r = s.rail_height.unwrap_or(DEFAULT_RAIL_HEIGHT);
            if !(h_r.is_finite() && h_r >= 0.0) {
                return Err(RunError::Invalid(format!(
                    "rail height {h_r} m must be finite and not negative"
                )));
            }
            for &f in &s.freqs {
                if crate::bridge::BridgeProperties::table1()
                    .height_for_frequency(f)
                    .is_none()
                {
                    return Err(RunError::Invalid(format!(
                        "the rail-level deck needs a Table 1 pier height for {f} Hz; none in 0.5..500 m"
                    )));
                }
            }
            TrackParams {
                h_r,
                ..TrackParams::default()
            }
        }
    };
    let irregularity = s.irregularity.map(|irr| {
        let longest = records.iter().map(|r| r.duration()).fold(0.0, f64::max) + s.tail;
        Arc::new(TrackIrregularity::synthesise(
            &irr,
            s.speed_kmh / 3.6 * longest + 60.0,
            0.25,
        ))
    });
    let rh = records_hash(&records);
    let mut h = Sha256::new();
    h.update(env!("CARGO_PKG_VERSION").as_bytes());
    h.update(
        serde_json::to_string(s)
            .map_err(|e| RunError::Invalid(e.to_string()))?
            .as_bytes(),
    );
    h.update(rh.as_bytes());
    h.update(
        serde_json::to_string(&vehicle)
            .map_err(|e| RunError::Invalid(e.to_string()))?
            .as_bytes(),
    );
    h.update(ContactConfig::default().hash_text().as_bytes());
    h.update(format!("{track:?}").as_bytes());
    let file = CampaignFile {
        settings: s.clone(),
        record_names: records.iter().map(|r| r.name.clone()).collect(),
        records_sha256: rh,
        vehicle_name: vehicle.name.clone(),
        settings_hash: hex(&h.finalize()),
        shard,
    };
    Ok(Inputs {
        records,
        vehicle,
        contact,
        track,
        irregularity,
        file,
    })
}

/// The physics of a pair.
pub struct RealModel<'a> {
    records: &'a [Record],
    freqs: &'a [f64],
    zeta: f64,
    prepared: &'a Prepared<'a, NonlinearContact>,
    deck_model: DeckModel,
    sim: SimConfig,
    criterion: f64,
    /// Record every criterion's exceedance in the run summaries (a campaign on several).
    record_criteria: bool,
    /// The lockstep lanes the runs go to (none: each run by the scalar loop in its thread).
    lanes: Option<&'a LaneServer>,
}

impl PairModel for RealModel<'_> {
    fn unit_ims(&self, k: PairKey) -> [f64; 16] {
        let r = &self.records[k.record as usize];
        let sdof = Sdof::from_frequency(self.freqs[k.freq as usize], self.zeta);
        let v = ims16(&sdof, &r.acc, r.dt);
        let mut out = [0.0; 16];
        out[..8].copy_from_slice(&v.ground.values());
        out[8..].copy_from_slice(&v.deck.values());
        out
    }

    fn simulate(&self, k: PairKey, pga: f64) -> RunSummary {
        let r = &self.records[k.record as usize];
        let sdof = Sdof::from_frequency(self.freqs[k.freq as usize], self.zeta);
        let acc: Vec<f64> = r.acc.iter().map(|a| a * pga).collect();
        // every frequency was checked to have a pier height in `prepare_inputs`
        let deck = table1_deck_motion(self.deck_model, &sdof, &acc, r.dt)
            .expect("pier height checked in prepare_inputs");
        let res = match self.lanes {
            Some(server) => server.run(LaneJob {
                deck: Some(deck),
                cfg: self.sim.clone(),
            }),
            None => self.prepared.run(Some(&deck), &self.sim),
        };
        let diverged = matches!(res.outcome, crate::vehicle::Outcome::Diverged { .. });
        // a diverged run counts as a derailment (flagged in the outputs): the vehicle left its
        // bounded motion on the rails
        RunSummary {
            max_lift: res.max_lift,
            derailed: res.max_lift >= self.criterion || diverged,
            diverged,
            exceeded: if self.record_criteria {
                res.exceeded().0
            } else {
                0
            },
        }
    }
}

/// How often a campaign whose stderr is not a terminal writes a progress line.
pub const LOG_PROGRESS_EVERY: Duration = Duration::from_secs(30);

/// Progress lines for a log, where the bar does not draw: pairs done of the shard's, the time
/// since the start and the time left at the rate so far, at most every [`LOG_PROGRESS_EVERY`].
struct LogProgress {
    start: Instant,
    last: std::sync::Mutex<Instant>,
    done_before: usize,
    total: usize,
}

impl LogProgress {
    fn new(done_before: usize, total: usize) -> LogProgress {
        let now = Instant::now();
        LogProgress {
            start: now,
            last: std::sync::Mutex::new(now),
            done_before,
            total,
        }
    }

    /// The line to write at `now`, if one is due, when `fresh >= 1` pairs have finished in
    /// this run.
    fn line_at(&self, now: Instant, fresh: usize) -> Option<String> {
        let n = self.done_before + fresh;
        let mut last = self.last.lock().ok()?;
        if now.duration_since(*last) < LOG_PROGRESS_EVERY {
            return None;
        }
        *last = now;
        let elapsed = now.duration_since(self.start).as_secs_f64();
        let rate = fresh as f64 / elapsed;
        Some(format!(
            "campaign: {n}/{} pairs, {elapsed:.0} s, about {:.0} s left",
            self.total,
            (self.total - n.min(self.total)) as f64 / rate
        ))
    }
}

/// Options of one campaign run that do not change its results.
#[derive(Debug, Clone, Default)]
pub struct RunOptions {
    /// Worker threads (none: rayon's default).
    pub threads: Option<usize>,
    /// Show progress: a bar on a terminal, else (a log, a Slurm job) a line on stderr every
    /// [`LOG_PROGRESS_EVERY`].
    pub progress: bool,
    /// Stop with an error after this many newly finished pairs (to test failure handling).
    pub fail_after_pairs: Option<usize>,
    /// Run every simulation by the scalar time loop, one per thread, instead of
    /// [`LANES`] simulations in lockstep per thread (the same results bit for bit; the
    /// scalar loop is the reference).
    pub scalar_loop: bool,
}

/// Run (or resume) the pairs of `shard` into `out`; returns the finished pairs of this folder.
pub fn run_shard(
    inputs: &Inputs,
    out: &Path,
    opts: &RunOptions,
) -> Result<BTreeMap<PairKey, PairResult>, RunError> {
    let s = &inputs.file.settings;
    std::fs::create_dir_all(out).map_err(io(out))?;
    let desc = out.join("campaign.json");
    if desc.exists() {
        let old: CampaignFile =
            serde_json::from_str(&std::fs::read_to_string(&desc).map_err(io(&desc))?)
                .map_err(|e| RunError::Invalid(format!("{}: {e}", desc.display())))?;
        if old.settings_hash != inputs.file.settings_hash || old.shard != inputs.file.shard {
            return Err(RunError::Invalid(format!(
                "{} holds another campaign or shard; use another --out folder",
                out.display()
            )));
        }
    } else {
        let text = serde_json::to_string_pretty(&inputs.file)
            .map_err(|e| RunError::Invalid(e.to_string()))?
            + "\n";
        std::fs::write(&desc, text).map_err(io(&desc))?;
    }
    let prepared = Prepared::new(
        &inputs.vehicle,
        &inputs.track,
        &inputs.contact,
        s.speed_kmh / 3.6,
    )?;
    let sim = SimConfig {
        speed: s.speed_kmh / 3.6,
        dt: s.dt,
        tail: s.tail,
        stop_at_lift: Some(s.criterion),
        stop_on: CriterionSet::of(&s.criteria),
        // the lift alone needs none of the other criteria: the loop's cost as before
        evaluate_criteria: !is_lift_only(&s.criteria),
        record_every: None,
        initial_displacement: Vec::new(),
        irregularity: inputs.irregularity.clone(),
    };
    let model = RealModel {
        records: &inputs.records,
        freqs: &s.freqs,
        zeta: s.bridge_damping,
        prepared: &prepared,
        deck_model: s.deck_model,
        sim,
        criterion: s.criterion,
        record_criteria: !is_lift_only(&s.criteria),
        lanes: None,
    };
    let pairs = inputs
        .file
        .shard
        .select(&all_pairs(inputs.records.len(), s.freqs.len()));
    let ck = campaign::open_checkpoint_for(
        out,
        &inputs.file.settings_hash,
        &s.ida,
        s.criterion,
        &s.criteria,
    )?;
    let done_before = pairs.iter().filter(|k| ck.contains(k)).count();
    let to_log = opts.progress && !std::io::IsTerminal::is_terminal(&std::io::stderr());
    let log = to_log.then(|| LogProgress::new(done_before, pairs.len()));
    let bar = if opts.progress && !to_log {
        let b = indicatif::ProgressBar::new(pairs.len() as u64);
        b.set_style(
            indicatif::ProgressStyle::with_template(
                "{spinner} [{elapsed_precise}] {bar:40} {pos}/{len} pairs  {per_sec}  ETA {eta}  {msg}",
            )
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        b.set_position(done_before as u64);
        b
    } else {
        indicatif::ProgressBar::hidden()
    };
    let fresh = std::sync::atomic::AtomicUsize::new(0);
    let fail_after = opts.fail_after_pairs;
    let work = |model: &RealModel| {
        campaign::run_pairs_on(model, &s.ida, &s.criteria, &pairs, ck, |k| {
            let n = fresh.fetch_add(1, std::sync::atomic::Ordering::SeqCst) + 1;
            if let Some(line) = log.as_ref().and_then(|l| l.line_at(Instant::now(), n)) {
                eprintln!("{line}");
            }
            bar.inc(1);
            bar.set_message(format!(
                "record {} f {:.2} Hz",
                k.record + 1,
                s.freqs[k.freq as usize]
            ));
            if fail_after.is_some_and(|m| n >= m) {
                eprintln!("failing on purpose after {n} finished pairs (--fail-after-pairs)");
                std::process::exit(3);
            }
        })
    };
    let res = if opts.scalar_loop {
        match opts.threads {
            Some(n) => rayon::ThreadPoolBuilder::new()
                .num_threads(n)
                .build()
                .map_err(|e| RunError::Invalid(e.to_string()))?
                .install(|| work(&model)),
            None => work(&model),
        }
    } else {
        // one serving thread per worker, each advancing LANES runs together; the pairs' IDAs
        // in LANES + 1 threads per worker (blocked while their run is served), so that a
        // lane freed by one IDA finds the next run of another waiting
        let workers = opts
            .threads
            .unwrap_or_else(rayon::current_num_threads)
            .max(1);
        let server = LaneServer::new();
        let model = RealModel {
            lanes: Some(&server),
            ..model
        };
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(workers * (LANES + 1))
            .build()
            .map_err(|e| RunError::Invalid(e.to_string()))?;
        std::thread::scope(|scope| {
            for _ in 0..workers {
                scope.spawn(|| server.serve(&prepared));
            }
            let res = pool.install(|| work(&model));
            server.close();
            res
        })
    }?;
    bar.finish_and_clear();
    Ok(res.into_iter().filter(|(k, _)| pairs.contains(k)).collect())
}

/// Merge shard folders: check they belong to one campaign, and return the campaign file and
/// the union of their finished pairs.
pub fn merge_shards(
    dirs: &[PathBuf],
) -> Result<(CampaignFile, BTreeMap<PairKey, PairResult>), RunError> {
    let mut file: Option<CampaignFile> = None;
    let mut all: BTreeMap<PairKey, PairResult> = BTreeMap::new();
    // the shard folder each pair came from, to name both sides of a conflict
    let mut from: BTreeMap<PairKey, &Path> = BTreeMap::new();
    for d in dirs {
        let p = d.join("campaign.json");
        let f: CampaignFile = serde_json::from_str(&std::fs::read_to_string(&p).map_err(io(&p))?)
            .map_err(|e| RunError::Invalid(format!("{}: {e}", p.display())))?;
        if let Some(first) = &file {
            if first.settings_hash != f.settings_hash || first.settings != f.settings {
                return Err(RunError::Invalid(format!(
                    "{} belongs to another campaign",
                    d.display()
                )));
            }
        }
        f.settings
            .validate()
            .map_err(|e| RunError::Invalid(format!("{}: {e}", p.display())))?;
        let (ida, criterion) = (f.settings.ida, f.settings.criterion);
        let criteria = f.settings.criteria.clone();
        let entries: BTreeMap<PairKey, PairResult> = read_entries(
            &d.join("checkpoint.jsonl"),
            &f.settings_hash,
            &|_, r: &PairResult| r.check_for(&ida, criterion, &criteria),
        )?;
        for (k, v) in entries {
            match all.get(&k) {
                Some(old) if *old != v => {
                    return Err(RunError::Invalid(format!(
                        "record {} at {} Hz is finished in both {} and {} with different results \
                         (critical PGA {:?} and {:?}); the shards disagree, rerun that pair",
                        k.record + 1,
                        f.settings
                            .freqs
                            .get(k.freq as usize)
                            .copied()
                            .unwrap_or(f64::NAN),
                        from[&k].display(),
                        d.display(),
                        old.ida.critical_pga,
                        v.ida.critical_pga
                    )));
                }
                Some(_) => {}
                None => {
                    from.insert(k, d);
                    all.insert(k, v);
                }
            }
        }
        file.get_or_insert(f);
    }
    let mut file = file.ok_or_else(|| RunError::Invalid("no shard folders given".into()))?;
    file.shard = Shard::ALL;
    let expected = all_pairs(file.record_names.len(), file.settings.freqs.len());
    let missing: Vec<&PairKey> = expected.iter().filter(|k| !all.contains_key(k)).collect();
    if !missing.is_empty() {
        return Err(RunError::Invalid(format!(
            "{} of {} pairs are missing (first: record {}, frequency {}); run the missing shards first",
            missing.len(),
            expected.len(),
            missing[0].record + 1,
            file.settings.freqs[missing[0].freq as usize]
        )));
    }
    Ok((file, all))
}

/// What [`finish`] produced.
pub struct Finished {
    /// Per-frequency statistics.
    pub stats: Vec<campaign::FrequencyStats>,
    /// The baked table (JSON mirror).
    pub table: BakedTable,
    /// The text summary printed at the end.
    pub summary: String,
}

/// Reduce, report, plot and bake a complete campaign into `out`.
pub fn finish(
    file: &CampaignFile,
    results: &BTreeMap<PairKey, PairResult>,
    out: &Path,
) -> Result<Finished, RunError> {
    let s = &file.settings;
    std::fs::create_dir_all(out).map_err(io(out))?;
    let stats = campaign::reduce(results, file.record_names.len(), &s.freqs, &s.reduce);
    let names = &file.record_names;
    let write = |name: &str, text: String| -> Result<(), RunError> {
        let p = out.join(name);
        std::fs::write(&p, text).map_err(io(&p))
    };
    write("pairs.csv", report::pairs_csv(results, names, &s.freqs))?;
    write("ida.csv", report::ida_csv(results, names, &s.freqs))?;
    write("cv.csv", report::cv_csv(&stats))?;
    write("cv_ranking.txt", report::cv_ranking_text(&stats))?;
    write("fragility.csv", report::fragility_csv(&stats))?;
    let si_grid = report::si_grid(&stats);
    write("cloud.csv", report::cloud_csv(&stats, &si_grid))?;
    let rule = report::mean_si_rule(&stats);
    let eq = rule
        .as_ref()
        .map(|r| r.equation("SI_L [m]", "f [Hz]"))
        .unwrap_or_else(|| "no rule: too few frequencies with a fit\n".into());
    write("rule.txt", format!("Mean critical deck SI against bridge frequency (piecewise linear, BIC-chosen segments):\n{eq}"))?;
    let track = match &s.irregularity {
        None => "chn60-smooth".to_string(),
        Some(i) => format!("chn60-german-{:?}", i.level).to_lowercase(),
    };
    let ground_set = match &s.records {
        RecordSource::Builtin => "synthetic-22".to_string(),
        RecordSource::Folder { path, .. } => path
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_else(|| "records".into()),
    };
    let header = TableHeader {
        vehicle: file.vehicle_name.clone(),
        track,
        speed_kmh: s.speed_kmh,
        wheel_lift_m: s.criterion,
        ground_set: ground_set.chars().take(32).collect(),
        components: match &s.records {
            RecordSource::Folder { both: true, .. } => 2,
            _ => 1,
        },
        bridge_damping: s.bridge_damping,
        pga_start: s.ida.start,
        pga_step: s.ida.step,
        pga_cap: s.ida.cap,
        bisection_steps: match s.ida.refine {
            Some(tol) => ((s.ida.step / tol).log2().ceil().max(0.0) as u8).max(1),
            None => 0,
        },
        dt: s.dt,
        estimator: s.reduce.estimator,
        records_sha256: file.records_sha256.clone(),
    };
    let (bytes, table) = bake::bake(&header, names, &stats, rule.as_ref(), &si_grid)?;
    let tdir = out.join("tables");
    // the table's header names a wheel-lift criterion: a campaign led by another is not baked
    if s.criteria[0] == Criterion::Lift {
        bake::write_table(&tdir, &bytes, &table)?;
    }
    let manifest = serde_json::json!({
        "what": "derailment fragility tables (Jin & Liu 2022 method)",
        "generator_version": env!("CARGO_PKG_VERSION"),
        "settings": s,
        "settings_hash": file.settings_hash,
        "records": names,
        "records_sha256": file.records_sha256,
        "vehicle": file.vehicle_name,
        "files": [format!("{}.drft", bake::STEM), format!("{}.json", bake::STEM), format!("{}.csv", bake::STEM)],
    });
    let mp = tdir.join("manifest.json");
    if s.criteria[0] == Criterion::Lift {
        std::fs::write(
            &mp,
            serde_json::to_string_pretty(&manifest).unwrap_or_default() + "\n",
        )
        .map_err(io(&mp))?;
    }
    crate::campaign::plots::all(
        out,
        &stats,
        &crate::campaign::plots::pair_points(results),
        &crate::campaign::plots::ida_curves(results),
        s.criterion,
        &si_grid,
        rule.as_ref(),
    )?;
    let mut summary = summary_text(file, results, &stats, &eq);
    if !is_lift_only(&s.criteria) {
        summary.push_str(&criteria_outputs(file, results, &out.join("criteria"))?);
    }
    write("summary.txt", summary.clone())?;
    Ok(Finished {
        stats,
        table,
        summary,
    })
}

/// One reduction per criterion into `dir/<name>/` (pairs, IDA points, fragility, summary), a
/// comparison table `dir/comparison.csv` and the plot `dir/critical_si.svg` of the median
/// critical deck SI per frequency of every criterion; returns the comparison as text.
fn criteria_outputs(
    file: &CampaignFile,
    results: &BTreeMap<PairKey, PairResult>,
    dir: &Path,
) -> Result<String, RunError> {
    use std::fmt::Write as _;
    let s = &file.settings;
    let names = &file.record_names;
    let mut per: Vec<(Criterion, Vec<campaign::FrequencyStats>)> = Vec::new();
    for &c in &s.criteria {
        let sub: BTreeMap<PairKey, PairResult> = results
            .iter()
            .filter_map(|(k, p)| p.for_criterion(c).map(|r| (*k, r)))
            .collect();
        let stats = campaign::reduce(&sub, names.len(), &s.freqs, &s.reduce);
        let d = dir.join(c.name());
        std::fs::create_dir_all(&d).map_err(io(&d))?;
        let write = |name: &str, text: String| -> Result<(), RunError> {
            let p = d.join(name);
            std::fs::write(&p, text).map_err(io(&p))
        };
        write("pairs.csv", report::pairs_csv(&sub, names, &s.freqs))?;
        write("ida.csv", report::ida_csv(&sub, names, &s.freqs))?;
        write("fragility.csv", report::fragility_csv(&stats))?;
        write(
            "summary.txt",
            format!("criterion {}: {}\n", c.name(), c.describe())
                + &summary_text(file, &sub, &stats, ""),
        )?;
        per.push((c, stats));
    }
    let fmt = |v: Option<f64>, d: usize| v.map_or(String::new(), |x| format!("{x:.d$}"));
    let mut csv = String::from("freq_hz");
    for (c, _) in &per {
        let n = c.name();
        let _ = write!(csv, ",{n}_n_censored,{n}_mean_si_l_m,{n}_alpha_m,{n}_beta");
    }
    csv.push('\n');
    let mut text = String::from(
        "\ncriteria: median critical deck SI alpha [m] (censored records) per frequency\n  f [Hz]",
    );
    for (c, _) in &per {
        let _ = write!(text, " {:>16}", c.name());
    }
    text.push('\n');
    for (fi, f) in s.freqs.iter().enumerate() {
        let _ = write!(csv, "{f}");
        let _ = write!(text, "  {f:>6.2}");
        for (_, st) in &per {
            let st = &st[fi];
            let m = st.moments;
            let mean = st.mean_si_l.is_finite().then_some(st.mean_si_l);
            let _ = write!(
                csv,
                ",{},{},{},{}",
                st.n_censored,
                fmt(mean, 6),
                fmt(m.map(|m| m.alpha()), 6),
                fmt(m.map(|m| m.beta), 4)
            );
            let a = m.map_or("-".to_string(), |m| format!("{:.4}", m.alpha()));
            let _ = write!(text, " {:>11} ({:>2})", a, st.n_censored);
        }
        csv.push('\n');
        text.push('\n');
    }
    let p = dir.join("comparison.csv");
    std::fs::write(&p, csv).map_err(io(&p))?;
    let alphas: Vec<crate::campaign::plots::CriterionAlphas> = per
        .iter()
        .map(|(c, st)| {
            let pts = st
                .iter()
                .filter_map(|f| f.moments.map(|m| (f.freq_hz, m.alpha())))
                .collect();
            (c.name().to_string(), pts)
        })
        .collect();
    crate::campaign::plots::criteria_plot(&dir.join("critical_si.svg"), &alphas)?;
    Ok(text)
}

fn summary_text(
    file: &CampaignFile,
    results: &BTreeMap<PairKey, PairResult>,
    stats: &[campaign::FrequencyStats],
    eq: &str,
) -> String {
    use std::fmt::Write as _;
    let mut s = String::new();
    // distinct runs: a campaign on several criteria shares its runs between their IDAs
    let runs: usize = results
        .values()
        .map(|p| {
            let mut pgas: Vec<u64> = std::iter::once(&p.ida)
                .chain(p.others.iter().map(|(_, r)| r))
                .flat_map(|r| r.points.iter().map(|q| q.pga.to_bits()))
                .collect();
            pgas.sort_unstable();
            pgas.dedup();
            pgas.len()
        })
        .sum();
    let _ = writeln!(
        s,
        "campaign: {} records x {} frequencies = {} pairs, {} simulations; vehicle {} at {} km/h",
        file.record_names.len(),
        file.settings.freqs.len(),
        results.len(),
        runs,
        file.vehicle_name,
        file.settings.speed_kmh
    );
    let _ = writeln!(
        s,
        "\n  f [Hz]  n  cens  nonmono  div   mean SI_L [m]  alpha [m]  beta"
    );
    for st in stats {
        let (a, b) = st
            .moments
            .map(|m| (format!("{:.4}", m.alpha()), format!("{:.3}", m.beta)))
            .unwrap_or(("-".into(), "-".into()));
        let _ = writeln!(
            s,
            "  {:>5.2} {:>3} {:>5} {:>8} {:>4}   {:>12.4}  {:>9}  {:>5}",
            st.freq_hz,
            st.n_records,
            st.n_censored,
            st.n_non_monotonic,
            st.n_diverged,
            st.mean_si_l,
            a,
            b
        );
    }
    let _ = write!(s, "\nmean-SI_L rule:\n{eq}");
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn log_progress_writes_a_line_every_interval_with_the_rate_of_this_run() {
        // 10 pairs finished before (a resumed run) of 110
        let p = LogProgress::new(10, 110);
        let t0 = p.start;
        assert_eq!(p.line_at(t0 + Duration::from_secs(5), 1), None);
        assert_eq!(p.line_at(t0 + Duration::from_secs(29), 2), None);
        // 3 pairs in 30 s: 97 left at 0.1 pairs/s
        assert_eq!(
            p.line_at(t0 + Duration::from_secs(30), 3).as_deref(),
            Some("campaign: 13/110 pairs, 30 s, about 970 s left")
        );
        assert_eq!(p.line_at(t0 + Duration::from_secs(59), 4), None);
        assert!(p.line_at(t0 + Duration::from_secs(60), 5).is_some());
    }
}
