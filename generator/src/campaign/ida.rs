//! Incremental dynamic analysis of one (record, bridge frequency) pair (docs/METHOD.md section
//! 7.1).
//!
//! The record is scaled to PGA values on a fixed grid `pga_k = start + k step` (k integer,
//! so no rounding drift) and simulated until the maximum wheel lift reaches the criterion.
//! The first grid PGA that reaches it is the critical PGA. If the record already derails at
//! the start, the grid is walked downwards (k < 0, PGA > 0) to the lowest derailing value.
//! Beyond the cap the record is right-censored.
//!
//! Two searches give the same critical grid PGA when the lift grows monotonically with PGA:
//! * [`Search::Linear`]: every grid value in turn, as the paper does;
//! * [`Search::Bracket`]: first the cap (a record safe there is censored at once), then strides
//!   of `stride` grid steps until a derailment, then bisection on the grid between the last safe
//!   and the first derailing stride. It needs about
//!   `k_crit / stride + log2(stride)` runs instead of `k_crit`, but it cannot see a
//!   non-monotonic window inside one stride.
//!
//! Optionally ([`IdaSettings::refine`]) the critical PGA is refined by bisection between the
//! last safe and the first derailing grid value down to `refine_tol`. A run whose lift
//! exceeds the criterion and a later, larger PGA that is safe again is reported as
//! non-monotonic: the linear search checks `monotonic_check` further grid steps after the
//! critical one.

use crate::vehicle::criteria::{Criterion, CriterionSet};
use serde::{Deserialize, Serialize};

/// How the critical grid PGA is searched.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Search {
    /// Every grid step, as in the paper.
    Linear,
    /// Strides of `stride` grid steps, then bisection on the grid.
    Bracket {
        /// Grid steps per stride (>= 1).
        stride: u32,
    },
}

/// Settings of the IDA.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct IdaSettings {
    /// First PGA (m/s²), 1.0 in the paper.
    pub start: f64,
    /// Grid step (m/s²), 0.1 in the paper.
    pub step: f64,
    /// Largest PGA tried (m/s²); beyond it the record is censored.
    pub cap: f64,
    /// Search strategy.
    pub search: Search,
    /// Bisection refinement below the grid, to this tolerance (m/s²), if set.
    pub refine: Option<f64>,
    /// Extra grid steps simulated after the critical one to detect non-monotonic behaviour
    /// (linear search only).
    pub monotonic_check: u32,
}

/// Grid steps per stride of the default bracketed search (3.2 m/s² on the 0.1 m/s² grid).
pub const DEFAULT_STRIDE: u32 = 32;

impl Default for IdaSettings {
    fn default() -> Self {
        IdaSettings {
            start: 1.0,
            step: 0.1,
            cap: 20.0,
            search: Search::Bracket {
                stride: DEFAULT_STRIDE,
            },
            refine: None,
            monotonic_check: 0,
        }
    }
}

/// What one simulation at one PGA returned, as the IDA needs it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RunSummary {
    /// Maximum wheel lift over wheels and time (m).
    pub max_lift: f64,
    /// True when the run counts as a derailment (criterion reached; the caller decides how a
    /// diverged run counts and flags it).
    pub derailed: bool,
    /// True when the run ended by numerical divergence.
    pub diverged: bool,
    /// The criteria exceeded before the run ended ([`CriterionSet`] bits; recorded only by a
    /// campaign on several criteria, else 0 and not written).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub exceeded: u8,
}

fn is_zero(v: &u8) -> bool {
    *v == 0
}

impl RunSummary {
    /// The run as the IDA of criterion `c` sees it: derailed when `c` was exceeded or the run
    /// diverged before it was; a divergence after `c` was exceeded does not count (a run on
    /// `c` alone would have stopped before it). The lift's verdict is the wheel lift's.
    pub fn for_criterion(&self, c: Criterion) -> RunSummary {
        let hit = if c == Criterion::Lift {
            self.derailed && !self.diverged || CriterionSet(self.exceeded).contains(Criterion::Lift)
        } else {
            CriterionSet(self.exceeded).contains(c)
        };
        let diverged = self.diverged && !hit;
        RunSummary {
            max_lift: self.max_lift,
            derailed: hit || diverged,
            diverged,
            exceeded: self.exceeded,
        }
    }
}

/// One point of an IDA curve.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct IdaPoint {
    /// PGA of the run (m/s²).
    pub pga: f64,
    /// The run's summary.
    pub run: RunSummary,
}

/// The result of one IDA.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct IdaResult {
    /// Critical PGA (m/s²): the first derailing grid PGA, or the refined value. `None` when
    /// censored.
    pub critical_pga: Option<f64>,
    /// The largest safe PGA tried below the critical one (or the cap when censored).
    pub last_safe_pga: Option<f64>,
    /// Non-monotonic behaviour seen (a safe run above a derailing one).
    pub non_monotonic: bool,
    /// The record derailed already at the first grid PGA (the grid was walked down).
    pub derails_at_start: bool,
    /// Any run diverged numerically.
    pub any_diverged: bool,
    /// All runs, sorted by PGA.
    pub points: Vec<IdaPoint>,
}

impl IdaResult {
    /// True when the record never derailed up to the cap.
    pub fn censored(&self) -> bool {
        self.critical_pga.is_none()
    }

    /// Checks that a result read back (from a checkpoint or a shard) is one that [`run_ida`]
    /// with settings `s` and wheel-lift criterion `criterion` (m) can have produced: every run
    /// at a positive PGA, sorted, its `derailed` flag that of its lift and divergence; the
    /// critical PGA a derailing run, on the grid `start + k step` (or, refined, within one step
    /// above the last safe grid value), at most the cap; the last safe PGA a safe run below it
    /// (the cap itself when censored); the flags those of the runs. Returns what is wrong.
    pub fn check(&self, s: &IdaSettings, criterion: f64) -> Result<(), String> {
        self.check_runs(s, &|p: &IdaPoint| {
            if p.run.derailed != (p.run.max_lift >= criterion || p.run.diverged) {
                return Err(format!(
                    "run at PGA {}: derailed = {} does not follow from lift {} m (criterion \
                     {criterion} m) and diverged = {}",
                    p.pga, p.run.derailed, p.run.max_lift, p.run.diverged
                ));
            }
            Ok(())
        })
    }

    /// [`IdaResult::check`] for the IDA of criterion `c` (the lift: with limit `lift` m): every
    /// run's `derailed` flag is its record of `c` or its divergence.
    pub fn check_criterion(&self, s: &IdaSettings, c: Criterion, lift: f64) -> Result<(), String> {
        if c == Criterion::Lift {
            return self.check(s, lift);
        }
        self.check_runs(s, &|p: &IdaPoint| {
            let hit = CriterionSet(p.run.exceeded).contains(c);
            if p.run.derailed != (hit || p.run.diverged) || hit && p.run.diverged {
                return Err(format!(
                    "run at PGA {}: derailed = {} does not follow from criterion {} exceeded = \
                     {hit} and diverged = {}",
                    p.pga,
                    p.run.derailed,
                    c.name(),
                    p.run.diverged
                ));
            }
            Ok(())
        })
    }

    fn check_runs(
        &self,
        s: &IdaSettings,
        verdict: &dyn Fn(&IdaPoint) -> Result<(), String>,
    ) -> Result<(), String> {
        let grid = |k: i64| s.start + k as f64 * s.step;
        let on_grid = |p: f64| grid(((p - s.start) / s.step).round() as i64) == p;
        let k_max = ((s.cap - s.start) / s.step + 1e-9).floor() as i64;
        let cap = grid(k_max);
        let run_at = |p: f64| self.points.iter().find(|q| q.pga == p).map(|q| q.run);
        if self.points.is_empty() {
            return Err("no runs".into());
        }
        for (i, p) in self.points.iter().enumerate() {
            if !(p.pga > 0.0 && p.pga <= cap && p.pga.is_finite()) {
                return Err(format!("run at PGA {} outside 0 ..= cap {cap}", p.pga));
            }
            if i > 0 && self.points[i - 1].pga >= p.pga {
                return Err(format!("runs not in increasing PGA order at {}", p.pga));
            }
            if p.run.max_lift.is_nan() || p.run.max_lift < 0.0 {
                return Err(format!(
                    "run at PGA {}: wheel lift {}",
                    p.pga, p.run.max_lift
                ));
            }
            verdict(p)?;
        }
        match run_at(s.start) {
            Some(r) if r.derailed == self.derails_at_start => {}
            Some(_) => return Err("derails_at_start disagrees with the run at the start".into()),
            None => return Err(format!("no run at the start PGA {}", s.start)),
        }
        if self.any_diverged != self.points.iter().any(|p| p.run.diverged) {
            return Err("any_diverged disagrees with the runs".into());
        }
        let non_monotonic =
            self.points.iter().enumerate().any(|(i, p)| {
                p.run.derailed && self.points[i + 1..].iter().any(|q| !q.run.derailed)
            });
        if self.non_monotonic != non_monotonic {
            return Err("non_monotonic disagrees with the runs".into());
        }
        match (self.critical_pga, self.last_safe_pga) {
            (None, Some(ls)) => {
                if ls != cap {
                    return Err(format!(
                        "censored with last safe PGA {ls}, not the cap {cap}"
                    ));
                }
                if run_at(cap).is_none_or(|r| r.derailed) {
                    return Err(format!("censored but no safe run at the cap {cap}"));
                }
            }
            (None, None) => return Err("censored without a last safe PGA".into()),
            (Some(c), ls) => {
                if run_at(c).is_none_or(|r| !r.derailed) {
                    return Err(format!("critical PGA {c} is not a derailing run"));
                }
                if s.refine.is_none() && !on_grid(c) {
                    return Err(format!(
                        "critical PGA {c} is not on the grid {} + k {}",
                        s.start, s.step
                    ));
                }
                if let Some(ls) = ls {
                    if ls >= c {
                        return Err(format!(
                            "last safe PGA {ls} is not below the critical PGA {c}"
                        ));
                    }
                    if run_at(ls).is_none_or(|r| r.derailed) {
                        return Err(format!("last safe PGA {ls} is not a safe run"));
                    }
                    if s.refine.is_none() && !on_grid(ls) {
                        return Err(format!(
                            "last safe PGA {ls} is not on the grid {} + k {}",
                            s.start, s.step
                        ));
                    }
                    if s.refine.is_none()
                        && !non_monotonic
                        && grid(((ls - s.start) / s.step).round() as i64 + 1) != c
                    {
                        return Err(format!(
                            "last safe PGA {ls} and critical PGA {c} are not adjacent grid values"
                        ));
                    }
                } else if !self.derails_at_start {
                    return Err(format!(
                        "critical PGA {c} without a last safe PGA, yet safe at the start"
                    ));
                }
            }
        }
        Ok(())
    }
}

/// Simulate at `pga` unless a run at that PGA exists; returns whether it derailed.
fn run_at(
    pga: f64,
    points: &mut Vec<IdaPoint>,
    simulate: &mut impl FnMut(f64) -> RunSummary,
) -> bool {
    if let Some(p) = points.iter().find(|p| (p.pga - pga).abs() < 1e-12) {
        return p.run.derailed;
    }
    let r = simulate(pga);
    points.push(IdaPoint { pga, run: r });
    r.derailed
}

/// Run the IDA with `simulate(pga) -> RunSummary`.
pub fn run_ida(s: &IdaSettings, mut simulate: impl FnMut(f64) -> RunSummary) -> IdaResult {
    let grid = |k: i64| s.start + k as f64 * s.step;
    let k_max = ((s.cap - s.start) / s.step + 1e-9).floor() as i64;
    let mut points: Vec<IdaPoint> = Vec::new();
    let mut run =
        |k: i64, points: &mut Vec<IdaPoint>| -> bool { run_at(grid(k), points, &mut simulate) };

    let mut derails_at_start = false;
    let mut k_max_safe = false;
    // k_crit: first derailing grid index; k_safe: last safe below it
    let (k_safe, k_crit): (Option<i64>, Option<i64>) = if run(0, &mut points) {
        derails_at_start = true;
        let mut k = 0;
        loop {
            if grid(k - 1) <= 0.5 * s.step {
                break (None, Some(k));
            }
            if run(k - 1, &mut points) {
                k -= 1;
            } else {
                break (Some(k - 1), Some(k));
            }
        }
    } else {
        match s.search {
            Search::Linear => {
                let mut found = None;
                for k in 1..=k_max {
                    if run(k, &mut points) {
                        found = Some(k);
                        break;
                    }
                }
                match found {
                    Some(k) => (Some(k - 1), Some(k)),
                    None => (Some(k_max), None),
                }
            }
            Search::Bracket { stride } => {
                let stride = stride.max(1) as i64;
                // a record that is safe at the cap is censored: one run instead of k_max/stride
                if k_max > 0 && !run(k_max, &mut points) {
                    k_max_safe = true;
                }
                let mut lo = 0;
                let mut hi = None;
                let mut k = 0;
                while k < k_max && !k_max_safe {
                    let next = (k + stride).min(k_max);
                    if run(next, &mut points) {
                        hi = Some(next);
                        break;
                    }
                    lo = next;
                    k = next;
                }
                match hi {
                    None => (Some(k_max), None),
                    Some(mut hi) => {
                        while hi - lo > 1 {
                            let mid = lo + (hi - lo) / 2;
                            if run(mid, &mut points) {
                                hi = mid;
                            } else {
                                lo = mid;
                            }
                        }
                        (Some(lo), Some(hi))
                    }
                }
            }
        }
    };

    if let (Search::Linear, Some(kc)) = (s.search, k_crit) {
        for j in 1..=s.monotonic_check as i64 {
            if kc + j > k_max {
                break;
            }
            run(kc + j, &mut points);
        }
    }
    let mut critical = k_crit.map(grid);
    if let (Some(tol), Some(ks), Some(kc)) = (s.refine, k_safe, k_crit) {
        let (mut lo, mut hi) = (grid(ks), grid(kc));
        while hi - lo > tol {
            let mid = 0.5 * (lo + hi);
            if run_at(mid, &mut points, &mut simulate) {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        critical = Some(hi);
    }
    points.sort_by(|a, b| a.pga.total_cmp(&b.pga));
    let non_monotonic = points
        .iter()
        .enumerate()
        .any(|(i, p)| p.run.derailed && points[i + 1..].iter().any(|q| !q.run.derailed));
    let last_safe = match (critical, k_safe) {
        (None, _) => Some(grid(k_max)),
        (Some(c), _) => points
            .iter()
            .filter(|p| p.pga < c && !p.run.derailed)
            .map(|p| p.pga)
            .reduce(f64::max),
    };
    IdaResult {
        critical_pga: critical,
        last_safe_pga: last_safe,
        non_monotonic,
        derails_at_start,
        any_diverged: points.iter().any(|p| p.run.diverged),
        points,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A monotonic model: lift = 10 mm per m/s² (derails at 2.8 m/s²).
    fn linear_model(threshold: f64) -> impl FnMut(f64) -> RunSummary {
        move |pga| {
            let lift = 0.028 * pga / threshold;
            RunSummary {
                max_lift: lift,
                derailed: lift >= 0.028,
                diverged: false,
                exceeded: 0,
            }
        }
    }

    #[test]
    fn linear_search_finds_the_first_grid_value() {
        let s = IdaSettings {
            search: Search::Linear,
            ..Default::default()
        };
        let mut calls = 0;
        let mut m = linear_model(2.83);
        let r = run_ida(&s, |p| {
            calls += 1;
            m(p)
        });
        assert!((r.critical_pga.unwrap() - 2.9).abs() < 1e-9, "{r:?}");
        assert!((r.last_safe_pga.unwrap() - 2.8).abs() < 1e-9);
        assert_eq!(calls, 20, "1.0 ..= 2.9 is 20 runs");
        assert!(!r.non_monotonic && !r.censored() && !r.derails_at_start);
    }

    #[test]
    fn bracket_search_agrees_with_linear_on_monotonic_models() {
        for thr in [1.05, 1.5, 2.83, 3.0, 7.77, 12.34, 19.95] {
            let lin = run_ida(
                &IdaSettings {
                    search: Search::Linear,
                    ..Default::default()
                },
                linear_model(thr),
            );
            let mut calls = 0;
            let mut m = linear_model(thr);
            let br = run_ida(&IdaSettings::default(), |p| {
                calls += 1;
                m(p)
            });
            assert_eq!(
                lin.critical_pga.map(|v| (v * 10.0).round()),
                br.critical_pga.map(|v| (v * 10.0).round()),
                "thr {thr}"
            );
            if thr > 3.0 {
                assert!(
                    calls < lin.points.len(),
                    "bracket {calls} vs linear {}",
                    lin.points.len()
                );
            }
        }
    }

    #[test]
    fn censoring_and_stepping_down() {
        let r = run_ida(&IdaSettings::default(), linear_model(25.0));
        assert!(r.censored());
        assert!((r.last_safe_pga.unwrap() - 20.0).abs() < 1e-9);
        let r = run_ida(&IdaSettings::default(), linear_model(0.55));
        assert!(r.derails_at_start);
        assert!((r.critical_pga.unwrap() - 0.6).abs() < 1e-9, "{r:?}");
        assert!((r.last_safe_pga.unwrap() - 0.5).abs() < 1e-9);
    }

    #[test]
    fn refinement_converges_to_the_threshold() {
        let s = IdaSettings {
            refine: Some(0.001),
            ..Default::default()
        };
        let r = run_ida(&s, linear_model(2.8333));
        let c = r.critical_pga.unwrap();
        assert!(c >= 2.8333 && c - 2.8333 <= 0.001, "{c}");
    }

    #[test]
    fn non_monotonic_window_is_reported_by_the_linear_search() {
        // derails in [2.0, 2.3), safe again until 3.0
        let model = |pga: f64| {
            let d = (2.0..2.3).contains(&pga) || pga >= 3.0;
            RunSummary {
                max_lift: if d { 0.03 } else { 0.01 },
                derailed: d,
                diverged: false,
                exceeded: 0,
            }
        };
        let s = IdaSettings {
            search: Search::Linear,
            monotonic_check: 5,
            ..Default::default()
        };
        let r = run_ida(&s, model);
        assert!((r.critical_pga.unwrap() - 2.0).abs() < 1e-9);
        assert!(r.non_monotonic, "{r:?}");
    }

    #[test]
    fn every_result_of_the_search_passes_its_consistency_check() {
        let linear = IdaSettings {
            search: Search::Linear,
            monotonic_check: 3,
            ..Default::default()
        };
        let refined = IdaSettings {
            refine: Some(0.001),
            ..Default::default()
        };
        for s in [IdaSettings::default(), linear, refined] {
            // censored, derailing at the start, walking down to the bottom, ordinary
            for thr in [0.05, 0.55, 1.05, 2.83, 7.77, 19.95, 25.0] {
                let r = run_ida(&s, linear_model(thr));
                assert_eq!(r.check(&s, 0.028), Ok(()), "thr {thr}, {s:?}: {r:?}");
            }
        }
    }

    #[test]
    fn the_consistency_check_refuses_edited_results() {
        let s = IdaSettings::default();
        let r = run_ida(&s, linear_model(2.83));
        assert_eq!(r.check(&s, 0.028), Ok(()));
        // critical PGA edited to another run's PGA (a safe one), to an off-grid value, or to
        // the last safe one
        let mut e = r.clone();
        e.critical_pga = Some(1.0);
        assert!(e.check(&s, 0.028).is_err());
        let mut e = r.clone();
        e.critical_pga = Some(2.95);
        assert!(e.check(&s, 0.028).is_err());
        let mut e = r.clone();
        e.last_safe_pga = e.critical_pga;
        assert!(e.check(&s, 0.028).is_err());
        // a run's lift edited below the criterion while it still counts as derailed
        let mut e = r.clone();
        let k = e.points.iter().position(|p| p.run.derailed).unwrap();
        e.points[k].run.max_lift = 0.01;
        assert!(e.check(&s, 0.028).is_err());
        // censored but a derailing run at the cap
        let mut e = r.clone();
        e.critical_pga = None;
        e.last_safe_pga = Some(20.0);
        assert!(e.check(&s, 0.028).is_err());
        // another criterion than the one the runs were judged with
        assert!(r.check(&s, 0.05).is_err());
    }
}
