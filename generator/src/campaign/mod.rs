//! The campaign engine: IDA over (record, bridge frequency) pairs, run in parallel, checkpointed,
//! sharded, and reduced to per-frequency statistics (docs/METHOD.md sections 7 and 8).
//!
//! The engine is independent of the physics: it takes a [`PairModel`] that gives, for a pair,
//! the 16 intensity measures at unit PGA (1 m/s²; the bridge is linear, so every IM scales with
//! the PGA) and the outcome of one simulation at a given PGA. The real model (records, bridge,
//! vehicle, contact) is wired in [`run`]; tests use toy models.
//!
//! Determinism: every pair's result depends only on its inputs; results are keyed by
//! `(record index, frequency index)` and reduced in key order, so the outputs are the same
//! bytes whatever the thread count, the completion order, the shard split or an interruption.

pub mod bake;
pub mod checkpoint;
pub mod ida;
pub mod plots;
pub mod report;
pub mod run;
pub mod settings;

use crate::campaign::checkpoint::{Checkpoint, CheckpointError};
use crate::campaign::ida::{run_ida, IdaResult, IdaSettings, RunSummary};
use crate::fragility::stats;
use crate::fragility::{self, Bootstrap, Estimator, Lognormal, Observation};
use crate::vehicle::criteria::Criterion;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::Path;
use std::sync::Mutex;

/// Names of the 16 intensity measures: 8 of the ground motion, 8 of the absolute deck motion
/// (paper Tables 3 and 4).
pub const IM_NAMES: [&str; 16] = [
    "PGA", "PGV", "PGD", "PSA", "PSV", "PSD", "SI", "ASI", "PDA", "PDV", "PDD", "PSA_d", "PSV_d",
    "PSD_d", "SI_d", "ASI_d",
];

/// Index of the deck SI in [`IM_NAMES`].
pub const DECK_SI: usize = 14;

/// Identifies one (record, frequency) pair by indices into the campaign's lists.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
pub struct PairKey {
    /// Record index.
    pub record: u32,
    /// Bridge-frequency index.
    pub freq: u32,
}

/// Everything the campaign keeps of one pair.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PairResult {
    /// The 16 IMs at PGA = 1 m/s².
    pub unit_ims: [f64; 16],
    /// The IDA of the campaign's first criterion.
    pub ida: IdaResult,
    /// That criterion (not written for the lift).
    #[serde(default = "lift", skip_serializing_if = "is_lift")]
    pub criterion: Criterion,
    /// The IDAs of the campaign's further criteria, in its order (none for the lift alone).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub others: Vec<(Criterion, IdaResult)>,
}

fn lift() -> Criterion {
    Criterion::Lift
}

fn is_lift(c: &Criterion) -> bool {
    *c == Criterion::Lift
}

impl PairResult {
    /// The 16 IMs at the critical PGA, or at the last safe PGA (the cap) if censored.
    pub fn critical_ims(&self) -> [f64; 16] {
        let s = self
            .ida
            .critical_pga
            .or(self.ida.last_safe_pga)
            .unwrap_or(0.0);
        self.unit_ims.map(|v| v * s)
    }

    /// The IDA of criterion `c`, if the pair has one.
    pub fn ida_of(&self, c: Criterion) -> Option<&IdaResult> {
        if self.criterion == c {
            return Some(&self.ida);
        }
        self.others.iter().find(|(o, _)| *o == c).map(|(_, r)| r)
    }

    /// The pair seen through criterion `c` alone (its IDA as the primary one).
    pub fn for_criterion(&self, c: Criterion) -> Option<PairResult> {
        self.ida_of(c).map(|ida| PairResult {
            unit_ims: self.unit_ims,
            ida: ida.clone(),
            criterion: c,
            others: Vec::new(),
        })
    }

    /// The criteria of the pair in its order.
    pub fn criteria(&self) -> Vec<Criterion> {
        std::iter::once(self.criterion)
            .chain(self.others.iter().map(|(c, _)| *c))
            .collect()
    }

    /// [`PairResult::check`], and the pair's criteria those of the campaign, `criteria`.
    pub fn check_for(
        &self,
        ida: &IdaSettings,
        criterion: f64,
        criteria: &[Criterion],
    ) -> Result<(), String> {
        if self.criteria() != criteria {
            return Err(format!(
                "criteria {:?} are not the campaign's {:?}",
                self.criteria(),
                criteria
            ));
        }
        self.check(ida, criterion)
    }

    /// Checks a result read back from a checkpoint or a shard: the 16 unit IMs finite and
    /// non-negative, and each IDA consistent with the settings ([`IdaResult::check`] for the
    /// wheel lift, [`IdaResult::check_criterion`] for the others).
    pub fn check(&self, ida: &IdaSettings, criterion: f64) -> Result<(), String> {
        if let Some((j, v)) = self
            .unit_ims
            .iter()
            .enumerate()
            .find(|(_, v)| !(v.is_finite() && **v >= 0.0))
        {
            return Err(format!(
                "unit IM {} = {v} is not finite and >= 0",
                IM_NAMES[j]
            ));
        }
        if self.criterion == Criterion::Lift && self.others.is_empty() {
            return self.ida.check(ida, criterion);
        }
        let mut seen = Vec::new();
        for (c, r) in std::iter::once((self.criterion, &self.ida))
            .chain(self.others.iter().map(|(c, r)| (*c, r)))
        {
            if seen.contains(&c) {
                return Err(format!("criterion {} twice", c.name()));
            }
            seen.push(c);
            r.check_criterion(ida, c, criterion)
                .map_err(|e| format!("criterion {}: {e}", c.name()))?;
        }
        Ok(())
    }
}

/// The physics behind a pair.
pub trait PairModel: Sync {
    /// The 16 IMs of the pair at PGA = 1 m/s² (ground: PGA, PGV, PGD, PSA, PSV, PSD, SI, ASI;
    /// then the same of the absolute deck motion).
    fn unit_ims(&self, key: PairKey) -> [f64; 16];
    /// One simulation of the pair with the record scaled to `pga` (m/s²).
    fn simulate(&self, key: PairKey, pga: f64) -> RunSummary;
}

/// A deterministic slice of the pairs: pair number `i` (in key order) belongs to shard
/// `i mod count`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    /// This shard, 0-based.
    pub index: u32,
    /// Number of shards.
    pub count: u32,
}

impl Shard {
    /// The whole campaign.
    pub const ALL: Shard = Shard { index: 0, count: 1 };

    /// Parse `K/N` (0 <= K < N).
    pub fn parse(s: &str) -> Result<Shard, String> {
        let (k, n) = s
            .split_once('/')
            .ok_or_else(|| format!("shard `{s}` is not K/N"))?;
        let index: u32 = k
            .trim()
            .parse()
            .map_err(|_| format!("shard index `{k}` is not a number"))?;
        let count: u32 = n
            .trim()
            .parse()
            .map_err(|_| format!("shard count `{n}` is not a number"))?;
        if count == 0 || index >= count {
            return Err(format!("shard {index}/{count}: need 0 <= K < N"));
        }
        Ok(Shard { index, count })
    }

    /// The pairs of this shard out of all pairs (in key order).
    pub fn select(&self, all: &[PairKey]) -> Vec<PairKey> {
        let mut v: Vec<PairKey> = all.to_vec();
        v.sort();
        v.into_iter()
            .enumerate()
            .filter(|(i, _)| *i as u32 % self.count == self.index)
            .map(|(_, k)| k)
            .collect()
    }
}

/// All pairs of `n_records` x `n_freqs`, in key order.
pub fn all_pairs(n_records: usize, n_freqs: usize) -> Vec<PairKey> {
    (0..n_records as u32)
        .flat_map(|record| (0..n_freqs as u32).map(move |freq| PairKey { record, freq }))
        .collect()
}

/// Run the IDA of every pair of `pairs` not yet in the checkpoint, in parallel on the current
/// rayon pool, appending each finished pair durably. `on_done` is called after each pair (for a
/// progress bar). Returns all finished pairs of the checkpoint.
pub fn run_pairs<M: PairModel>(
    model: &M,
    ida: &IdaSettings,
    pairs: &[PairKey],
    checkpoint: Checkpoint<PairKey, PairResult>,
    on_done: impl Fn(PairKey) + Sync,
) -> Result<BTreeMap<PairKey, PairResult>, CheckpointError> {
    run_pairs_on(model, ida, &[Criterion::Lift], pairs, checkpoint, on_done)
}

/// The IDAs of one pair for each of `criteria` (in that order): the wheel lift alone by the
/// plain IDA; several criteria by one IDA each over a shared cache of runs by PGA, so that a
/// PGA one criterion's search has simulated is not simulated again for another (every run
/// records all criteria, [`RunSummary::exceeded`]).
pub fn pair_idas<M: PairModel>(
    model: &M,
    ida: &IdaSettings,
    criteria: &[Criterion],
    key: PairKey,
) -> (IdaResult, Vec<(Criterion, IdaResult)>) {
    if criteria == [Criterion::Lift] {
        return (run_ida(ida, |pga| model.simulate(key, pga)), Vec::new());
    }
    let mut cache: BTreeMap<u64, RunSummary> = BTreeMap::new();
    let mut all: Vec<(Criterion, IdaResult)> = criteria
        .iter()
        .map(|&c| {
            let r = run_ida(ida, |pga| {
                cache
                    .entry(pga.to_bits())
                    .or_insert_with(|| model.simulate(key, pga))
                    .for_criterion(c)
            });
            (c, r)
        })
        .collect();
    let (_, first) = all.remove(0);
    (first, all)
}

/// [`run_pairs`] for the criteria `criteria` (non-empty, canonical order).
pub fn run_pairs_on<M: PairModel>(
    model: &M,
    ida: &IdaSettings,
    criteria: &[Criterion],
    pairs: &[PairKey],
    checkpoint: Checkpoint<PairKey, PairResult>,
    on_done: impl Fn(PairKey) + Sync,
) -> Result<BTreeMap<PairKey, PairResult>, CheckpointError> {
    let todo: Vec<PairKey> = pairs
        .iter()
        .copied()
        .filter(|k| !checkpoint.contains(k))
        .collect();
    let ck = Mutex::new(checkpoint);
    let first_error: Mutex<Option<CheckpointError>> = Mutex::new(None);
    todo.par_iter().with_max_len(1).for_each(|&key| {
        if first_error.lock().map(|e| e.is_some()).unwrap_or(true) {
            return;
        }
        let unit_ims = model.unit_ims(key);
        let (ida, others) = pair_idas(model, ida, criteria, key);
        let result = PairResult {
            unit_ims,
            ida,
            criterion: criteria[0],
            others,
        };
        let appended = match ck.lock() {
            Ok(mut c) => c.append(key, result),
            Err(_) => return,
        };
        match appended {
            Ok(()) => on_done(key),
            Err(e) => {
                if let Ok(mut slot) = first_error.lock() {
                    slot.get_or_insert(e);
                }
            }
        }
    });
    if let Some(e) = first_error.into_inner().ok().flatten() {
        return Err(e);
    }
    Ok(ck.into_inner().map(|c| c.into_done()).unwrap_or_default())
}

/// Statistics of one bridge frequency.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FrequencyStats {
    /// Bridge frequency (Hz).
    pub freq_hz: f64,
    /// Records in the campaign.
    pub n_records: usize,
    /// Records that never derailed up to the cap.
    pub n_censored: usize,
    /// Records that showed non-monotonic IDA behaviour.
    pub n_non_monotonic: usize,
    /// Records with a diverged run.
    pub n_diverged: usize,
    /// Mean critical deck SI over the uncensored records (m).
    pub mean_si_l: f64,
    /// CV of each of the 16 IMs at the critical state over the uncensored records.
    pub cv: [f64; 16],
    /// The paper's moment fit (None with fewer than two uncensored records).
    pub moments: Option<Lognormal>,
    /// Maximum likelihood with censoring.
    pub mle: Option<Lognormal>,
    /// Bootstrap of the fit of record (`estimator`).
    pub bootstrap: Option<Bootstrap>,
}

/// Reduction settings.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ReduceSettings {
    /// Estimator whose fit goes into the baked table.
    pub estimator: Estimator,
    /// Bootstrap resamples (0: none).
    pub n_boot: usize,
    /// Confidence level of the bootstrap bands.
    pub level: f64,
    /// Bootstrap seed (frequency index is mixed in).
    pub seed: u64,
}

impl Default for ReduceSettings {
    fn default() -> Self {
        ReduceSettings {
            estimator: Estimator::Moments,
            n_boot: 1000,
            level: 0.90,
            seed: 0x5eed_2022,
        }
    }
}

/// Reduce finished pairs to per-frequency statistics. Every pair of `n_records x freqs` must be
/// present (the caller checks completeness).
pub fn reduce(
    results: &BTreeMap<PairKey, PairResult>,
    n_records: usize,
    freqs: &[f64],
    s: &ReduceSettings,
) -> Vec<FrequencyStats> {
    freqs
        .iter()
        .enumerate()
        .map(|(fi, &freq_hz)| {
            let rows: Vec<&PairResult> = (0..n_records as u32)
                .filter_map(|r| {
                    results.get(&PairKey {
                        record: r,
                        freq: fi as u32,
                    })
                })
                .collect();
            let obs: Vec<Observation> = rows
                .iter()
                .map(|p| Observation {
                    value: p.critical_ims()[DECK_SI],
                    censored: p.ida.censored(),
                })
                .collect();
            let uncensored: Vec<[f64; 16]> = rows
                .iter()
                .filter(|p| !p.ida.censored())
                .map(|p| p.critical_ims())
                .collect();
            let mut cv = [f64::NAN; 16];
            for (j, c) in cv.iter_mut().enumerate() {
                let col: Vec<f64> = uncensored.iter().map(|v| v[j]).collect();
                *c = stats::cv(&col);
            }
            let si_l: Vec<f64> = uncensored.iter().map(|v| v[DECK_SI]).collect();
            let moments = fragility::fit_moments(&obs).ok();
            let mle = fragility::fit_mle(&obs).ok();
            let bootstrap = (s.n_boot > 0 && moments.is_some()).then(|| {
                fragility::bootstrap(
                    &obs,
                    s.estimator,
                    s.n_boot,
                    s.level,
                    s.seed ^ ((fi as u64 + 1) * 0x9E37_79B9),
                )
            });
            FrequencyStats {
                freq_hz,
                n_records: rows.len(),
                n_censored: obs.iter().filter(|o| o.censored).count(),
                n_non_monotonic: rows.iter().filter(|p| p.ida.non_monotonic).count(),
                n_diverged: rows.iter().filter(|p| p.ida.any_diverged).count(),
                mean_si_l: stats::mean(&si_l),
                cv,
                moments,
                mle,
                bootstrap,
            }
        })
        .collect()
}

/// The IMs ranked by CV at one frequency (most efficient first): `(IM index, CV)`; NaN last.
pub fn cv_ranking(cv: &[f64; 16]) -> Vec<(usize, f64)> {
    let mut v: Vec<(usize, f64)> = cv.iter().copied().enumerate().collect();
    v.sort_by(|a, b| match (a.1.is_nan(), b.1.is_nan()) {
        (false, false) => a.1.total_cmp(&b.1).then(a.0.cmp(&b.0)),
        (true, false) => std::cmp::Ordering::Greater,
        (false, true) => std::cmp::Ordering::Less,
        (true, true) => a.0.cmp(&b.0),
    });
    v
}

/// Open the checkpoint of a shard in `dir` (created if needed); every finished pair read back
/// is checked against the IDA settings and the wheel-lift criterion ([`PairResult::check`]).
pub fn open_checkpoint(
    dir: &Path,
    settings_hash: &str,
    ida: &IdaSettings,
    criterion: f64,
) -> Result<Checkpoint<PairKey, PairResult>, CheckpointError> {
    open_checkpoint_for(dir, settings_hash, ida, criterion, &[Criterion::Lift])
}

/// [`open_checkpoint`] of a campaign on `criteria`: every pair read back must carry exactly
/// those criteria's IDAs ([`PairResult::check_for`]).
pub fn open_checkpoint_for(
    dir: &Path,
    settings_hash: &str,
    ida: &IdaSettings,
    criterion: f64,
    criteria: &[Criterion],
) -> Result<Checkpoint<PairKey, PairResult>, CheckpointError> {
    std::fs::create_dir_all(dir).map_err(|source| CheckpointError::Io {
        path: dir.to_path_buf(),
        source,
    })?;
    Checkpoint::open(
        &dir.join("checkpoint.jsonl"),
        settings_hash,
        &|_, p: &PairResult| p.check_for(ida, criterion, criteria),
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::campaign::ida::Search;

    /// Toy physics: critical PGA = c_r / (1 + 0.3 f) with a record factor; IMs proportional.
    struct Toy;
    impl PairModel for Toy {
        fn unit_ims(&self, k: PairKey) -> [f64; 16] {
            let mut v = [0.0; 16];
            for (j, x) in v.iter_mut().enumerate() {
                *x = 0.01
                    * (1.0 + j as f64)
                    * (1.0 + 0.1 * k.record as f64)
                    * (1.0 + 0.05 * k.freq as f64);
            }
            v
        }
        fn simulate(&self, k: PairKey, pga: f64) -> RunSummary {
            let crit = (2.0 + 0.7 * ((k.record * 7 + 3) % 11) as f64) / (1.0 + 0.1 * k.freq as f64);
            let lift = 0.028 * pga / crit;
            RunSummary {
                max_lift: lift,
                derailed: lift >= 0.028,
                diverged: false,
                exceeded: 0,
            }
        }
    }

    fn run_in(dir: &Path, threads: usize, shard: Shard) -> BTreeMap<PairKey, PairResult> {
        let pairs = shard.select(&all_pairs(9, 4));
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        let ida = IdaSettings {
            search: Search::Linear,
            ..Default::default()
        };
        let ck = open_checkpoint(dir, "toy", &ida, 0.028).unwrap();
        pool.install(|| run_pairs(&Toy, &ida, &pairs, ck, |_| {}))
            .unwrap()
    }

    fn fresh(name: &str) -> std::path::PathBuf {
        let d = std::env::temp_dir().join(format!("campaign-test-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        d
    }

    #[test]
    fn thread_count_shards_and_resume_give_identical_results() {
        let one = run_in(&fresh("t1"), 1, Shard::ALL);
        let two = run_in(&fresh("t2"), 2, Shard::ALL);
        assert_eq!(one.len(), 36);
        assert_eq!(
            serde_json::to_string(&one.iter().collect::<Vec<_>>()).unwrap(),
            serde_json::to_string(&two.iter().collect::<Vec<_>>()).unwrap()
        );

        let mut merged = BTreeMap::new();
        for k in 0..3 {
            merged.extend(run_in(
                &fresh(&format!("s{k}")),
                2,
                Shard { index: k, count: 3 },
            ));
        }
        assert!(merged == one, "merged shards differ from the single run");

        // an interrupted run: only part of the pairs, then resume in the same folder
        let d = fresh("resume");
        let pairs = all_pairs(9, 4);
        let ida = IdaSettings {
            search: Search::Linear,
            ..Default::default()
        };
        let ck = open_checkpoint(&d, "toy", &ida, 0.028).unwrap();
        let partial = run_pairs(&Toy, &ida, &pairs[..10], ck, |_| {}).unwrap();
        assert_eq!(partial.len(), 10);
        let counter = std::sync::atomic::AtomicUsize::new(0);
        let ck = open_checkpoint(&d, "toy", &ida, 0.028).unwrap();
        let resumed = run_pairs(&Toy, &ida, &pairs, ck, |_| {
            counter.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        })
        .unwrap();
        assert_eq!(
            counter.into_inner(),
            26,
            "finished pairs must not be redone"
        );
        assert!(
            resumed == one,
            "resumed campaign differs from the uninterrupted one"
        );
    }

    #[test]
    fn reduction_gives_fits_cv_and_ranking() {
        let res = run_in(&fresh("reduce"), 2, Shard::ALL);
        let st = reduce(
            &res,
            9,
            &[0.5, 1.0, 1.5, 2.0],
            &ReduceSettings {
                n_boot: 200,
                ..Default::default()
            },
        );
        assert_eq!(st.len(), 4);
        for s in &st {
            assert_eq!(s.n_records, 9);
            assert_eq!(s.n_censored, 0);
            let m = s.moments.unwrap();
            // alpha is the geometric mean of the critical SI: check by hand
            let ln: Vec<f64> = res
                .iter()
                .filter(|(k, _)| {
                    (k.freq as usize) == st.iter().position(|x| x.freq_hz == s.freq_hz).unwrap()
                })
                .map(|(_, p)| p.critical_ims()[DECK_SI].ln())
                .collect();
            assert!((m.ln_alpha - stats::mean(&ln)).abs() < 1e-12);
            assert!(s.bootstrap.as_ref().unwrap().n_fits > 150);
            let r = cv_ranking(&s.cv);
            assert_eq!(r.len(), 16);
            assert!(r.windows(2).all(|w| w[0].1 <= w[1].1));
        }
    }

    fn toy_critical(k: PairKey) -> f64 {
        (2.0 + 0.7 * ((k.record * 7 + 3) % 11) as f64) / (1.0 + 0.1 * k.freq as f64)
    }

    /// Toy physics with one threshold per criterion: `lift` at the Toy's critical PGA, `yq`
    /// at 0.7 of it, `unloading` at 1.3 of it, `any` the lowest.
    struct MultiToy(std::sync::atomic::AtomicUsize);
    impl PairModel for MultiToy {
        fn unit_ims(&self, k: PairKey) -> [f64; 16] {
            Toy.unit_ims(k)
        }
        fn simulate(&self, k: PairKey, pga: f64) -> RunSummary {
            self.0.fetch_add(1, std::sync::atomic::Ordering::SeqCst);
            let lift = Toy.simulate(k, pga);
            let mut set = crate::vehicle::criteria::CriterionSet(0);
            if lift.derailed {
                set.insert(Criterion::Lift);
            }
            for (c, f) in [
                (Criterion::Yq, 0.7),
                (Criterion::Unloading, 1.3),
                (Criterion::Any, 0.7),
            ] {
                if pga >= f * toy_critical(k) {
                    set.insert(c);
                }
            }
            RunSummary {
                exceeded: set.0,
                ..lift
            }
        }
    }

    #[test]
    fn several_criteria_share_runs_and_each_finds_its_own_critical_pga() {
        let criteria = [
            Criterion::Lift,
            Criterion::Yq,
            Criterion::Unloading,
            Criterion::Any,
        ];
        for search in [Search::Linear, Search::Bracket { stride: 8 }] {
            let ida = IdaSettings {
                search,
                ..Default::default()
            };
            let model = MultiToy(Default::default());
            let key = PairKey { record: 4, freq: 2 };
            let (first, others) = pair_idas(&model, &ida, &criteria, key);
            let shared = model.0.load(std::sync::atomic::Ordering::SeqCst);
            // each criterion alone, by a fresh IDA on its own verdict
            let mut separate = 0;
            let alone = |f: f64, separate: &mut usize| {
                run_ida(&ida, |pga| {
                    *separate += 1;
                    let lift = Toy.simulate(key, pga);
                    let hit = if f == 1.0 {
                        lift.derailed
                    } else {
                        pga >= f * toy_critical(key)
                    };
                    RunSummary {
                        derailed: hit,
                        ..lift
                    }
                })
                .critical_pga
            };
            assert_eq!(first.critical_pga, alone(1.0, &mut separate));
            let want = [
                (Criterion::Yq, 0.7),
                (Criterion::Unloading, 1.3),
                (Criterion::Any, 0.7),
            ];
            assert_eq!(others.len(), 3);
            for ((c, r), (wc, f)) in others.iter().zip(want) {
                assert_eq!(*c, wc);
                assert_eq!(r.critical_pga, alone(f, &mut separate), "{c:?} {search:?}");
                assert!(r.check_criterion(&ida, *c, 0.028).is_ok(), "{c:?}");
            }
            let yq = others[0].1.critical_pga.unwrap();
            let un = others[1].1.critical_pga.unwrap();
            assert!(yq < first.critical_pga.unwrap() && first.critical_pga.unwrap() < un);
            // the cache: fewer runs than the four searches apart
            assert!(
                shared < separate,
                "{shared} shared runs vs {separate} apart"
            );
            let p = PairResult {
                unit_ims: model.unit_ims(key),
                ida: first,
                criterion: Criterion::Lift,
                others,
            };
            assert!(p.check_for(&ida, 0.028, &criteria).is_ok());
            assert!(p.check_for(&ida, 0.028, &criteria[..2]).is_err());
            // a run's verdict edited out of line with its record is caught
            let mut bad = p.clone();
            bad.others[0].1.points[0].run.derailed ^= true;
            assert!(bad.check(&ida, 0.028).is_err());
        }
    }

    #[test]
    fn a_lift_only_result_is_written_as_before() {
        let ida = IdaSettings::default();
        let key = PairKey { record: 0, freq: 0 };
        let (r, others) = pair_idas(&Toy, &ida, &[Criterion::Lift], key);
        let p = PairResult {
            unit_ims: Toy.unit_ims(key),
            ida: r,
            criterion: Criterion::Lift,
            others,
        };
        let text = serde_json::to_string(&p).unwrap();
        for field in ["criterion", "others", "exceeded"] {
            assert!(!text.contains(field), "{field} in {text}");
        }
        let back: PairResult = serde_json::from_str(&text).unwrap();
        assert_eq!(back, p);
    }

    #[test]
    fn shard_parsing() {
        assert_eq!(Shard::parse("2/4"), Ok(Shard { index: 2, count: 4 }));
        assert!(Shard::parse("4/4").is_err());
        assert!(Shard::parse("x").is_err());
        let all = all_pairs(3, 3);
        let total: usize = (0..4)
            .map(|k| Shard { index: k, count: 4 }.select(&all).len())
            .sum();
        assert_eq!(total, 9);
    }
}
