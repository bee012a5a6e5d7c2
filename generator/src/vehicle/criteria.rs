//! The running-safety criteria of the standards beside the paper's wheel lift
//! (docs/METHOD.md section 12): what each measures, its limit, its evaluation window, and the
//! on-line evaluator the time loop feeds once per step.
//!
//! | criterion | quantity | limit | window | source |
//! |---|---|---|---|---|
//! | `lift` | rise of a wheel's nominal circle over its rail | 28 mm | none | the paper |
//! | `yq` | derailment quotient `Y/Q` of a wheel | 0.8 | sliding mean over 2 m of track | EN 14363 (UIC 518) |
//! | `unloading` | wheel unloading `dQ/Q0 = (Q0 - Q)/Q0` | 0.6 | held for 0.05 s | Chinese practice (GB/T 5599, TB 10761) |
//! | `track-shift` | track-shifting force `sum Y` of a wheelset | `10 kN + P0/3` (Prud'homme) | sliding mean over 2 m | EN 14363 (UIC 518) |
//! | `overturning` | overturning coefficient `D` of a bogie | 0.8 | held for 0.05 s | Chinese practice (GB/T 5599) |
//!
//! Conventions (track frame of [`crate::wheel_rail`]): `Q` is the vertical contact force on the
//! wheel (up, the wheel load), `Y` its lateral force **towards the track centre** (positive when
//! the rail pushes the wheel away from its own flange, as in flange contact), so that `Y/Q` is
//! positive on the flanging wheel. A wheel without contact has `Q = 0`, `Y/Q = 0` (the lift
//! criterion covers a wheel off its rail) and `dQ/Q0 = 1`. `sum Y` is the sum of the two
//! wheels' lateral contact forces in the track frame (`+y`), the lateral force between the
//! wheelset and the track, taken by magnitude. `D = |Q_left - Q_right| / (Q_left + Q_right)` over the four wheels of a bogie.
//! `Q0` is the static wheel load of the car's equilibrium and `P0` the static axle load (kN),
//! both from [`crate::vehicle::Prepared`].
//!
//! Windows: a **sliding mean over a distance** `L` is a mean over the last `n = round(L / (v dt))`
//! samples at the run's speed `v` (2 m at 300 km/h: 0.024 s, 240 steps of 0.1 ms); a **held
//! level over a duration** `T` is the minimum over the last `n = round(T / dt)` samples, the
//! level the signal stayed at or above throughout `T`, so that the criterion is exceeded when
//! the signal stays at or above its limit for `T`. Before the run's first sample the signal is
//! taken to have held its first value (the car starts in equilibrium). A criterion is exceeded
//! at the first step where its windowed value reaches the limit (`>=`, as the wheel lift).
//! Both windows cost O(1) per sample in a ring buffer allocated once per run.

use crate::vehicle::model::N_WHEELS;
use crate::wheel_rail::{Side, WheelResult};
use serde::{Deserialize, Serialize};

/// Sliding-mean length of EN 14363's `(Y/Q)_2m` and `(sum Y)_2m` (m).
pub const EN14363_WINDOW_M: f64 = 2.0;
/// EN 14363's limit of the derailment quotient `(Y/Q)_2m` (curve radius 250 m and above).
pub const YQ_LIMIT: f64 = 0.8;
/// Wheel unloading limit `dQ/Q0`.
pub const UNLOADING_LIMIT: f64 = 0.6;
/// Overturning coefficient limit.
pub const OVERTURNING_LIMIT: f64 = 0.8;
/// Duration over which the Chinese practice requires a limit to be exceeded (s).
pub const HOLD_DURATION_S: f64 = 0.05;
/// The paper's derailment criterion: the largest wheel lift a run may reach (m), the flange
/// height (docs/METHOD.md section 5.6). Every command and the campaign use this one value.
pub const DERAIL_LIFT: f64 = 0.028;

/// Prud'homme's limit of the track-shifting force of a wheelset with static axle load `p0`
/// (N): `10 kN + P0 / 3`.
pub fn prudhomme_limit(p0: f64) -> f64 {
    10e3 + p0 / 3.0
}

/// A named derailment criterion.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Criterion {
    /// Wheel lift of 28 mm (the paper).
    Lift,
    /// Derailment quotient `(Y/Q)_2m`.
    Yq,
    /// Wheel unloading `dQ/Q0` held for 0.05 s.
    Unloading,
    /// Track-shifting force `(sum Y)_2m`.
    TrackShift,
    /// Overturning coefficient held for 0.05 s.
    Overturning,
    /// The first of all the above.
    Any,
}

impl Criterion {
    /// All criteria in canonical order.
    pub const ALL: [Criterion; 6] = [
        Criterion::Lift,
        Criterion::Yq,
        Criterion::Unloading,
        Criterion::TrackShift,
        Criterion::Overturning,
        Criterion::Any,
    ];
    /// The five criteria evaluated on their own (all but `Any`).
    pub const MEASURED: [Criterion; 5] = [
        Criterion::Lift,
        Criterion::Yq,
        Criterion::Unloading,
        Criterion::TrackShift,
        Criterion::Overturning,
    ];

    /// Command-line and file name.
    pub fn name(self) -> &'static str {
        match self {
            Criterion::Lift => "lift",
            Criterion::Yq => "yq",
            Criterion::Unloading => "unloading",
            Criterion::TrackShift => "track-shift",
            Criterion::Overturning => "overturning",
            Criterion::Any => "any",
        }
    }

    /// Position in [`Criterion::ALL`] (bit of a [`CriterionSet`]).
    pub fn index(self) -> usize {
        self as usize
    }

    /// Human-readable description with limit and window.
    pub fn describe(self) -> &'static str {
        match self {
            Criterion::Lift => "wheel lift >= 28 mm",
            Criterion::Yq => "Y/Q (2 m sliding mean) >= 0.8",
            Criterion::Unloading => "dQ/Q0 >= 0.6 held 0.05 s",
            Criterion::TrackShift => "sum Y (2 m sliding mean) >= 10 kN + P0/3",
            Criterion::Overturning => "overturning coefficient >= 0.8 held 0.05 s",
            Criterion::Any => "the first of the five criteria",
        }
    }

    /// Parse a name.
    pub fn parse(s: &str) -> Result<Criterion, String> {
        Criterion::ALL
            .into_iter()
            .find(|c| c.name() == s.trim())
            .ok_or_else(|| {
                format!(
                    "criterion `{}`: expected one of lift, yq, unloading, track-shift, overturning, any",
                    s.trim()
                )
            })
    }
}

/// A set of criteria (bit `i` = `Criterion::ALL[i]`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub struct CriterionSet(pub u8);

impl CriterionSet {
    /// The wheel lift alone.
    pub const LIFT: CriterionSet = CriterionSet(1);

    /// The set of `cs`.
    pub fn of(cs: &[Criterion]) -> CriterionSet {
        CriterionSet(cs.iter().fold(0u8, |m, c| m | (1 << c.index())))
    }

    /// True when `c` is in the set.
    pub fn contains(self, c: Criterion) -> bool {
        self.0 & (1 << c.index()) != 0
    }

    /// Adds `c`.
    pub fn insert(&mut self, c: Criterion) {
        self.0 |= 1 << c.index();
    }

    /// The members in canonical order.
    pub fn members(self) -> Vec<Criterion> {
        Criterion::ALL
            .into_iter()
            .filter(|c| self.contains(*c))
            .collect()
    }

    /// Parse a comma list of names (no duplicates).
    pub fn parse_list(s: &str) -> Result<CriterionSet, String> {
        let mut set = CriterionSet(0);
        for part in s.split(',') {
            let c = Criterion::parse(part)?;
            if set.contains(c) {
                return Err(format!("criterion `{}` given twice", c.name()));
            }
            set.insert(c);
        }
        Ok(set)
    }
}

/// Sliding mean over the last `n` samples, O(1) per sample; before the first sample the window
/// holds the first sample's value.
#[derive(Debug, Clone)]
pub struct SlidingMean {
    buf: Vec<f64>,
    next: usize,
    sum: f64,
    started: bool,
}

impl SlidingMean {
    /// A window of `n >= 1` samples (allocated here, never again).
    pub fn new(n: usize) -> SlidingMean {
        SlidingMean {
            buf: vec![0.0; n.max(1)],
            next: 0,
            sum: 0.0,
            started: false,
        }
    }

    /// Adds a sample and returns the mean of the window.
    #[inline]
    pub fn push(&mut self, x: f64) -> f64 {
        let n = self.buf.len();
        if !self.started {
            self.buf.fill(x);
            self.sum = x * n as f64;
            self.started = true;
        }
        self.sum += x - self.buf[self.next];
        self.buf[self.next] = x;
        self.next += 1;
        if self.next == n {
            self.next = 0;
            // a fresh sum once per window keeps the running sum free of drift
            self.sum = self.buf.iter().sum();
        }
        self.sum / n as f64
    }
}

/// Minimum over the last `n` samples (the level held throughout the window), O(1) amortised
/// per sample with a monotonic queue in a fixed ring; before the first sample the window holds
/// the first sample's value.
#[derive(Debug, Clone)]
pub struct HeldLevel {
    n: usize,
    /// Ring of (sample index, value), values increasing from head to tail.
    ring: Vec<(u64, f64)>,
    head: usize,
    len: usize,
    count: u64,
}

impl HeldLevel {
    /// A window of `n >= 1` samples (allocated here, never again).
    pub fn new(n: usize) -> HeldLevel {
        let n = n.max(1);
        HeldLevel {
            n,
            ring: vec![(0, 0.0); n],
            head: 0,
            len: 0,
            count: 0,
        }
    }

    /// Adds a sample and returns the minimum of the window.
    #[inline]
    pub fn push(&mut self, x: f64) -> f64 {
        let cap = self.ring.len();
        let i = self.count;
        self.count += 1;
        // the ring position of entry `j` of the queue, without a division
        let at = |head: usize, j: usize| {
            let p = head + j;
            if p >= cap {
                p - cap
            } else {
                p
            }
        };
        // drop the tail entries not below x: they can no longer be the minimum
        while self.len > 0 && self.ring[at(self.head, self.len - 1)].1 >= x {
            self.len -= 1;
        }
        // drop the head once it has left the window (the first sample, which also stands for
        // the values before the start, leaves at the same step as itself would)
        if self.len > 0 && self.ring[self.head].0 + self.n as u64 <= i {
            self.head = at(self.head, 1);
            self.len -= 1;
        }
        let tail = at(self.head, self.len);
        self.ring[tail] = (i, x);
        self.len += 1;
        self.ring[self.head].1
    }
}

/// The sliding mean of `signal` over `n` samples, sample by sample ([`SlidingMean`]).
pub fn sliding_mean(signal: &[f64], n: usize) -> Vec<f64> {
    let mut w = SlidingMean::new(n);
    signal.iter().map(|&x| w.push(x)).collect()
}

/// The level held over the last `n` samples, sample by sample ([`HeldLevel`]).
pub fn held_level(signal: &[f64], n: usize) -> Vec<f64> {
    let mut w = HeldLevel::new(n);
    signal.iter().map(|&x| w.push(x)).collect()
}

/// Index of the first windowed value at or above `limit`.
pub fn first_exceedance(windowed: &[f64], limit: f64) -> Option<usize> {
    windowed.iter().position(|&v| v >= limit)
}

/// Samples of a sliding mean over `length` (m) at `speed` (m/s) and step `dt` (s), at least 1.
pub fn distance_window(length: f64, speed: f64, dt: f64) -> usize {
    ((length / (speed * dt)).round() as usize).max(1)
}

/// Samples of a held level over `duration` (s) at step `dt` (s), at least 1.
pub fn duration_window(duration: f64, dt: f64) -> usize {
    ((duration / dt).round() as usize).max(1)
}

/// The criteria's signals at one instant: per wheel, per wheelset, per bogie.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Signals {
    /// `Y/Q` per wheel (index `2 k + side`).
    pub yq: [f64; N_WHEELS],
    /// `dQ/Q0` per wheel.
    pub unloading: [f64; N_WHEELS],
    /// Track-shifting force `sum Y` per wheelset (N, signed `+y`; compared by magnitude).
    pub track_shift: [f64; 4],
    /// Overturning coefficient per bogie.
    pub overturning: [f64; 2],
}

/// The instantaneous `Y` (towards the track centre) and `Q` of wheel `w` (N).
#[inline]
pub fn wheel_yq_forces(w: usize, r: &WheelResult) -> (f64, f64) {
    (-Side::of_wheel(w).sign() * r.force[1], r.force[2])
}

/// The raw (unwindowed) signals of the eight wheels' contact results, with static wheel loads
/// `q0` (N).
pub fn raw_signals(results: &[WheelResult; N_WHEELS], q0: &[f64; N_WHEELS]) -> Signals {
    let mut s = Signals::default();
    let mut q = [0.0; N_WHEELS];
    for w in 0..N_WHEELS {
        let r = &results[w];
        let (y, qw) = wheel_yq_forces(w, r);
        let qw = qw.max(0.0);
        q[w] = qw;
        s.yq[w] = if r.n_patches > 0 && qw > 0.0 {
            y / qw
        } else {
            0.0
        };
        s.unloading[w] = (q0[w] - qw) / q0[w];
    }
    for k in 0..4 {
        s.track_shift[k] = results[2 * k].force[1] + results[2 * k + 1].force[1];
    }
    for j in 0..2 {
        let (l, r) = (q[4 * j] + q[4 * j + 2], q[4 * j + 1] + q[4 * j + 3]);
        s.overturning[j] = if l + r > 0.0 {
            (l - r).abs() / (l + r)
        } else {
            1.0
        };
    }
    s
}

/// Where a criterion's value occurs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Location {
    /// A wheel, index `2 k + side`.
    Wheel(usize),
    /// A wheelset (0 leading).
    Wheelset(usize),
    /// A bogie (0 leading).
    Bogie(usize),
}

impl Location {
    /// Short text: `wheelset 1 L`, `wheelset 3`, `bogie 2` (1-based).
    pub fn describe(self) -> String {
        match self {
            Location::Wheel(w) => format!(
                "wheelset {} {}",
                w / 2 + 1,
                if w % 2 == 0 { "L" } else { "R" }
            ),
            Location::Wheelset(k) => format!("wheelset {}", k + 1),
            Location::Bogie(j) => format!("bogie {}", j + 1),
        }
    }
}

/// What a run found of one criterion.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CriterionRecord {
    /// The limit (for the track-shifting force, that of the wheelset of the maximum, N).
    pub limit: f64,
    /// Largest windowed value (by magnitude for the track-shifting force).
    pub max: f64,
    /// Its time (s).
    pub max_time: f64,
    /// Its place.
    pub max_at: Location,
    /// Largest raw value.
    pub raw_max: f64,
    /// First time (s) and place the windowed value reached the limit.
    pub first_exceedance: Option<(f64, Location)>,
}

impl CriterionRecord {
    fn new(limit: f64, at: Location) -> CriterionRecord {
        CriterionRecord {
            limit,
            max: f64::NEG_INFINITY,
            max_time: 0.0,
            max_at: at,
            raw_max: f64::NEG_INFINITY,
            first_exceedance: None,
        }
    }

    #[inline]
    fn see(&mut self, t: f64, raw: f64, win: f64, limit: f64, at: Location) {
        self.raw_max = self.raw_max.max(raw);
        if win > self.max {
            self.max = win;
            self.max_time = t;
            self.max_at = at;
            self.limit = limit;
        }
        if self.first_exceedance.is_none() && win >= limit {
            self.first_exceedance = Some((t, at));
        }
    }
}

/// The criteria of one run, evaluated on line.
#[derive(Debug, Clone)]
pub struct Evaluator {
    q0: [f64; N_WHEELS],
    track_shift_limit: [f64; 4],
    lift_limit: f64,
    yq_w: [SlidingMean; N_WHEELS],
    unloading_w: [HeldLevel; N_WHEELS],
    track_shift_w: [SlidingMean; 4],
    overturning_w: [HeldLevel; 2],
    /// Raw signals of the last step.
    pub raw: Signals,
    /// Windowed signals of the last step.
    pub windowed: Signals,
    /// Records in [`Criterion::ALL`] order (`Any`: the earliest exceedance of the five).
    pub records: [CriterionRecord; 6],
}

impl Evaluator {
    /// The evaluator of a car with static wheel loads `q0` (N) at `speed` (m/s), step `dt` (s),
    /// wheel-lift limit `lift_limit` (m).
    pub fn new(q0: &[f64; N_WHEELS], speed: f64, dt: f64, lift_limit: f64) -> Evaluator {
        let n_mean = distance_window(EN14363_WINDOW_M, speed, dt);
        let n_hold = duration_window(HOLD_DURATION_S, dt);
        let track_shift_limit: [f64; 4] =
            std::array::from_fn(|k| prudhomme_limit(q0[2 * k] + q0[2 * k + 1]));
        let records = [
            CriterionRecord::new(lift_limit, Location::Wheel(0)),
            CriterionRecord::new(YQ_LIMIT, Location::Wheel(0)),
            CriterionRecord::new(UNLOADING_LIMIT, Location::Wheel(0)),
            CriterionRecord::new(track_shift_limit[0], Location::Wheelset(0)),
            CriterionRecord::new(OVERTURNING_LIMIT, Location::Bogie(0)),
            CriterionRecord::new(f64::NAN, Location::Wheel(0)),
        ];
        Evaluator {
            q0: *q0,
            track_shift_limit,
            lift_limit,
            yq_w: std::array::from_fn(|_| SlidingMean::new(n_mean)),
            unloading_w: std::array::from_fn(|_| HeldLevel::new(n_hold)),
            track_shift_w: std::array::from_fn(|_| SlidingMean::new(n_mean)),
            overturning_w: std::array::from_fn(|_| HeldLevel::new(n_hold)),
            raw: Signals::default(),
            windowed: Signals::default(),
            records,
        }
    }

    /// One step at time `t` with the wheels' contact results and lifts (m).
    #[inline]
    pub fn update(&mut self, t: f64, results: &[WheelResult; N_WHEELS], lifts: &[f64; N_WHEELS]) {
        let raw = raw_signals(results, &self.q0);
        let mut win = Signals::default();
        let [lift, yq, unl, ts, ot, any] = &mut self.records;
        for (w, &l) in lifts.iter().enumerate() {
            let at = Location::Wheel(w);
            lift.see(t, l, l, self.lift_limit, at);
            win.yq[w] = self.yq_w[w].push(raw.yq[w]);
            yq.see(t, raw.yq[w], win.yq[w], YQ_LIMIT, at);
            win.unloading[w] = self.unloading_w[w].push(raw.unloading[w]);
            unl.see(t, raw.unloading[w], win.unloading[w], UNLOADING_LIMIT, at);
        }
        for k in 0..4 {
            win.track_shift[k] = self.track_shift_w[k].push(raw.track_shift[k]);
            ts.see(
                t,
                raw.track_shift[k].abs(),
                win.track_shift[k].abs(),
                self.track_shift_limit[k],
                Location::Wheelset(k),
            );
        }
        for j in 0..2 {
            win.overturning[j] = self.overturning_w[j].push(raw.overturning[j]);
            ot.see(
                t,
                raw.overturning[j],
                win.overturning[j],
                OVERTURNING_LIMIT,
                Location::Bogie(j),
            );
        }
        if any.first_exceedance.is_none() {
            // the earliest of the five (in canonical order at equal times)
            any.first_exceedance = [&*lift, &*yq, &*unl, &*ts, &*ot]
                .iter()
                .filter_map(|r| r.first_exceedance)
                .next();
        }
        self.raw = raw;
        self.windowed = win;
    }

    /// True when every criterion of `set` has been exceeded.
    #[inline]
    pub fn all_exceeded(&self, set: CriterionSet) -> bool {
        Criterion::ALL
            .iter()
            .all(|c| !set.contains(*c) || self.records[c.index()].first_exceedance.is_some())
    }

    /// The set of criteria exceeded so far.
    pub fn exceeded(&self) -> CriterionSet {
        let mut s = CriterionSet(0);
        for c in Criterion::ALL {
            if self.records[c.index()].first_exceedance.is_some() {
                s.insert(c);
            }
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sliding_mean_of_a_step_ramps_over_the_window() {
        // 0, 0, 1, 1, 1, 1 over 3 samples: 0, 0, 1/3, 2/3, 1, 1
        let m = sliding_mean(&[0.0, 0.0, 1.0, 1.0, 1.0, 1.0], 3);
        let want = [0.0, 0.0, 1.0 / 3.0, 2.0 / 3.0, 1.0, 1.0];
        for (a, b) in m.iter().zip(want) {
            assert!((a - b).abs() < 1e-15, "{m:?}");
        }
        // a window of one sample is the signal itself
        assert_eq!(sliding_mean(&[3.0, -1.0, 2.0], 1), vec![3.0, -1.0, 2.0]);
    }

    #[test]
    fn a_pulse_shorter_than_the_window_is_diluted() {
        // a 2-sample pulse of height 1.2 over a 4-sample mean peaks at 1.2 * 2 / 4 = 0.6:
        // the raw signal exceeds 0.8, the windowed one does not
        let mut s = vec![0.0; 10];
        s[5] = 1.2;
        s[6] = 1.2;
        let m = sliding_mean(&s, 4);
        let peak = m.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
        assert!((peak - 0.6).abs() < 1e-15, "{m:?}");
        assert_eq!(first_exceedance(&s, 0.8), Some(5));
        assert_eq!(first_exceedance(&m, 0.8), None);
        // held for 3 samples: a 2-sample pulse never holds above zero
        let h = held_level(&s, 3);
        assert!(h.iter().all(|v| *v == 0.0), "{h:?}");
        // held for 2 samples: it holds 1.2 at the pulse's second sample only
        let h2 = held_level(&s, 2);
        assert_eq!(first_exceedance(&h2, 1.0), Some(6));
        assert_eq!(h2[7], 0.0);
    }

    #[test]
    fn ramp_windows_lag_by_their_length() {
        // x_i = i: the mean of the last 5 is i - 2 (from i = 4), the held level over 5 is i - 4
        let s: Vec<f64> = (0..20).map(|i| i as f64).collect();
        let m = sliding_mean(&s, 5);
        let h = held_level(&s, 5);
        for i in 4..20 {
            assert!(
                (m[i] - (i as f64 - 2.0)).abs() < 1e-12,
                "mean at {i}: {}",
                m[i]
            );
            assert_eq!(h[i], i as f64 - 4.0, "held at {i}");
        }
        // before the window fills, the first value stands for the samples before the start:
        // mean at 1 of (0, 0, 0, 0, 1) = 0.2; held level 0
        assert!((m[1] - 0.2).abs() < 1e-15);
        assert_eq!(h[3], 0.0);
        // a limit of 10: the mean reaches it at i = 12, the held level at i = 14
        assert_eq!(first_exceedance(&m, 10.0), Some(12));
        assert_eq!(first_exceedance(&h, 10.0), Some(14));
        // falling ramp: the held level is the newest sample
        let d: Vec<f64> = (0..20).map(|i| 20.0 - i as f64).collect();
        let hd = held_level(&d, 5);
        assert!(hd.iter().zip(&d).all(|(a, b)| a == b));
    }

    #[test]
    fn held_level_matches_a_brute_force_minimum() {
        let mut seed = 11u64;
        let s: Vec<f64> = (0..500)
            .map(|_| {
                seed = seed
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                (seed >> 40) as f64 / (1u64 << 24) as f64
            })
            .collect();
        for n in [1usize, 2, 7, 64] {
            let h = held_level(&s, n);
            let m = sliding_mean(&s, n);
            for i in 0..s.len() {
                let window: Vec<f64> = (0..n)
                    .map(|j| if i >= j { s[i - j] } else { s[0] })
                    .collect();
                let min = window.iter().cloned().fold(f64::INFINITY, f64::min);
                let mean = window.iter().sum::<f64>() / n as f64;
                assert_eq!(h[i], min, "n {n} at {i}");
                assert!((m[i] - mean).abs() < 1e-12, "n {n} at {i}");
            }
        }
    }

    #[test]
    fn window_lengths_from_distance_and_duration() {
        // 2 m at 300 km/h and dt 0.1 ms: 2 / 8.333e-3 = 240 samples; 0.05 s: 500
        assert_eq!(distance_window(2.0, 300.0 / 3.6, 1e-4), 240);
        assert_eq!(duration_window(0.05, 1e-4), 500);
        assert_eq!(distance_window(2.0, 1e6, 1e-4), 1);
    }

    #[test]
    fn criterion_names_and_sets() {
        for c in Criterion::ALL {
            assert_eq!(Criterion::parse(c.name()), Ok(c));
        }
        let s = CriterionSet::parse_list("yq,lift").unwrap();
        assert_eq!(s.members(), vec![Criterion::Lift, Criterion::Yq]);
        assert!(CriterionSet::parse_list("lift,lift").is_err());
        assert!(CriterionSet::parse_list("height").is_err());
        assert_eq!(CriterionSet::of(&[Criterion::Lift]), CriterionSet::LIFT);
        // Prud'homme for a 140 kN axle: 10 + 140/3 = 56.67 kN
        assert!((prudhomme_limit(140e3) - 56_666.666_666_666_67).abs() < 1e-6);
    }

    #[test]
    fn raw_signals_of_hand_made_wheel_forces() {
        let q0 = [50e3; N_WHEELS];
        let mut r = [WheelResult::default(); N_WHEELS];
        for x in r.iter_mut() {
            x.n_patches = 1;
            x.force[2] = 50e3;
        }
        // wheelset 0: left wheel pushed to -y by 20 kN (its flange), right loaded 30 kN, left
        // 70 kN; wheelset 1: right wheel off its rail
        r[0].force = [0.0, -20e3, 70e3];
        r[1].force = [0.0, -4e3, 30e3];
        r[3] = WheelResult::default();
        let s = raw_signals(&r, &q0);
        assert!((s.yq[0] - 20.0 / 70.0).abs() < 1e-12);
        // right wheel: -4 kN in +y is 4 kN away from the track centre
        assert!((s.yq[1] + 4.0 / 30.0).abs() < 1e-12);
        assert!((s.unloading[1] - 0.4).abs() < 1e-12);
        assert!((s.unloading[0] + 0.4).abs() < 1e-12);
        assert_eq!(s.yq[3], 0.0);
        assert_eq!(s.unloading[3], 1.0);
        assert!((s.track_shift[0] + 24e3).abs() < 1e-9);
        // bogie 0: left 70 + 50, right 30 + 0: D = 90 / 150
        assert!((s.overturning[0] - 0.6).abs() < 1e-12);
        assert_eq!(s.overturning[1], 0.0);
    }
}
