//! `generator vehicle simulate|sweep|modes|hunting`: the vehicle-track simulator on its own.

use super::args::{IrregularityArgs, VehicleArgs};
use super::{write_err, CliError, RecordArgs};
use crate::bridge;
use crate::plots::{grid_charts, line_chart, Chart, Series};
use crate::track::irregularity::TrackIrregularity;
use crate::track::TrackParams;
use crate::vehicle::modes::{modes, track_matrices, write_modes_csv};
use crate::vehicle::sweep::{
    hunting_critical_speed, roll_stiffness_includes_weight, sway_roll_modes,
    sway_roll_response_peak, sweep, SweepConfig, SweepPoint,
};
use crate::vehicle::{contact_with_wheel, Mechanism, Outcome, Prepared, SimConfig, Vehicle};
use clap::Args;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// Wheel `w` (wheelset `w / 2`, left for even `w`): one hue per wheelset, the right wheel
/// dashed.
fn wheel_style(w: usize, s: Series) -> Series {
    let s = s.styled(crate::plots::PALETTE[(w / 2) % 8], 2);
    if w % 2 == 1 {
        s.dashed()
    } else {
        s
    }
}

/// A chart of time histories (linear axes, time in seconds).
fn time_chart(title: &str, y: &str, series: Vec<Series>) -> Chart {
    Chart {
        title: title.into(),
        x_label: "t [s]".into(),
        y_label: y.into(),
        log_x: false,
        log_y: false,
        series,
        colorbar: None,
    }
}

fn vehicle(name: &str) -> Result<Vehicle, CliError> {
    Vehicle::load(name).map_err(|e| CliError::Run(crate::campaign::run::RunError::Vehicle(e)))
}

fn contact(w: crate::contact::Wheel) -> Result<crate::contact::NonlinearContact, CliError> {
    contact_with_wheel(w).map_err(|e| CliError::Run(crate::campaign::run::RunError::Contact(e)))
}

/// A train speed flag (km/h) checked: positive, at most the campaign's bound.
fn speed_kmh(name: &'static str, kmh: f64) -> Result<f64, CliError> {
    Ok(crate::cli::config::speed_kmh(name, kmh)?)
}

fn vehicle_err(e: crate::vehicle::VehicleError) -> CliError {
    CliError::Run(crate::campaign::run::RunError::Vehicle(e))
}

/// Arguments of `generator vehicle simulate`.
#[derive(Debug, Args)]
pub struct SimulateArgs {
    /// The ground motion, its scaling (--pga) and the bridge (--bridge-freq, --bridge-zeta).
    #[command(flatten)]
    pub record: RecordArgs,
    /// Deck model (--deck-model, --rail-height).
    #[command(flatten)]
    pub deck: super::deck::DeckArgs,
    /// Train speed (km/h).
    #[arg(long, default_value_t = 300.0)]
    pub speed: f64,
    /// The vehicle and its wheel.
    #[command(flatten)]
    pub vehicle: VehicleArgs,
    /// Track irregularity.
    #[command(flatten)]
    pub irregularity: IrregularityArgs,
    /// Keep simulating after a wheel lifts 28 mm (default: stop there).
    #[arg(long)]
    pub no_stop: bool,
    /// Output folder for histories.csv and the plots.
    #[arg(long, default_value = "out/simulate")]
    pub out: PathBuf,
}

/// Runs `generator vehicle simulate`.
pub fn run_simulate(a: SimulateArgs) -> Result<(), CliError> {
    let source = a.record.source()?;
    let pga = a.record.pga()?;
    let sdof = a.record.bridge()?;
    speed_kmh("--speed", a.speed)?;
    let (r, scale) = super::load_scaled(&source, pga)?;
    let track = a.deck.track()?;
    let deck = match (&sdof, a.deck.deck_model) {
        (Some(b), model) => {
            bridge::table1_deck_motion(model, b, &r.acc, r.dt).ok_or_else(|| {
                CliError::Run(crate::campaign::run::RunError::Invalid(format!(
                "--deck-model rail-level needs a Table 1 pier height for {} Hz; none in 0.5..500 m",
                b.freq_hz
            )))
            })?
        }
        (None, bridge::DeckModel::Girder) => {
            bridge::deck_motion(&bridge::Sdof::from_frequency(1e3, 0.05), &r.acc, r.dt)
        }
        (None, bridge::DeckModel::RailLevel) => {
            return Err(CliError::Run(crate::campaign::run::RunError::Invalid(
                "--deck-model rail-level needs a bridge (--bridge-freq)".into(),
            )))
        }
    };
    let v = vehicle(&a.vehicle.vehicle)?;
    let c = contact(a.vehicle.wheel)?;
    let speed = a.speed / 3.6;
    let prepared = Prepared::new(&v, &track, &c, speed).map_err(vehicle_err)?;
    let irr = a.irregularity.irregularity.settings().map(|s| {
        Arc::new(TrackIrregularity::synthesise(
            &s,
            speed * (r.duration() + 2.0) + 60.0,
            0.25,
        ))
    });
    let cfg = SimConfig {
        speed,
        stop_at_lift: if a.no_stop {
            None
        } else {
            Some(crate::vehicle::criteria::DERAIL_LIFT)
        },
        record_every: Some(20),
        irregularity: irr,
        ..SimConfig::default()
    };
    let t0 = std::time::Instant::now();
    let res = prepared.run(Some(&deck), &cfg);
    let wall = t0.elapsed().as_secs_f64();
    std::fs::create_dir_all(&a.out).map_err(write_err(&a.out))?;
    let csv = a.out.join("histories.csv");
    if let Some(h) = &res.histories {
        let f = std::fs::File::create(&csv).map_err(write_err(&csv))?;
        h.write_csv(std::io::BufWriter::new(f))
            .map_err(write_err(&csv))?;
        let t = &h.t;
        let col = |f: &dyn Fn(usize) -> f64| -> Vec<f64> { (0..t.len()).map(f).collect() };
        let lift_series: Vec<Series> = (0..8)
            .map(|w| {
                wheel_style(
                    w,
                    Series::new(
                        format!(
                            "wheelset {} {}",
                            w / 2 + 1,
                            if w % 2 == 0 { "L" } else { "R" }
                        ),
                        t,
                        &col(&|i| h.lift[i][w] * 1e3),
                    ),
                )
            })
            .collect();
        let forces = vec![
            Series::new("Y left", t, &col(&|i| h.leading_forces[i][0] / 1e3)),
            Series::new("Q left", t, &col(&|i| h.leading_forces[i][1] / 1e3)),
            Series::new("Y right", t, &col(&|i| h.leading_forces[i][2] / 1e3)),
            Series::new("Q right", t, &col(&|i| h.leading_forces[i][3] / 1e3)),
        ];
        let body = vec![
            Series::new("car body y", t, &col(&|i| h.car_y[i] * 1e3)),
            Series::new("deck y", t, &col(&|i| h.deck_y[i] * 1e3)),
            Series::new(
                "car body y - deck",
                t,
                &col(&|i| (h.car_y[i] - h.deck_y[i]) * 1e3),
            ),
        ];
        let roll = vec![Series::new(
            "car body roll",
            t,
            &col(&|i| h.car_roll[i] * 1e3),
        )];
        grid_charts(
            &a.out.join("wheel_lift.svg"),
            &[time_chart("Wheel lift", "lift [mm]", lift_series)],
            (1100, 500),
        )?;
        criteria_plot(&a.out.join("criteria.svg"), h, &res.criteria)?;
        grid_charts(
            &a.out.join("response.svg"),
            &[
                time_chart("Leading wheelset forces", "force [kN]", forces),
                time_chart("Car body and deck (lateral)", "displacement [mm]", body),
                time_chart("Car body roll", "roll [mrad]", roll),
            ],
            (650, 450),
        )?;
    }
    let outcome = match res.outcome {
        Outcome::Completed => "completed".to_string(),
        Outcome::CriterionReached { time, wheel } => format!(
            "28 mm reached at t = {time:.3} s by wheelset {} {:?}",
            wheel.wheelset + 1,
            wheel.side
        ),
        Outcome::Diverged { time, cause } => format!("diverged at t = {time:.3} s: {cause:?}"),
    };
    let mech = match res.mechanism {
        Mechanism::None => "none",
        Mechanism::RockingLift => "rocking lift",
        Mechanism::FlangeClimb => "flange climb",
    };
    println!(
        "record {} scaled x{scale:.4} (PGA {:.3} m/s²), bridge {:?}",
        r.name,
        r.pga(),
        sdof.map(|s| s.freq_hz)
    );
    println!("outcome: {outcome}");
    println!(
        "max wheel lift {:.2} mm at t = {:.3} s on wheelset {} {:?} ({mech}); max stopper force {:.1} kN; car body lateral relative to deck {:.1} mm",
        res.max_lift * 1e3,
        res.max_lift_time,
        res.max_lift_wheel.wheelset + 1,
        res.max_lift_wheel.side,
        res.max_stopper_force / 1e3,
        res.max_car_y_rel * 1e3
    );
    print!("{}", criteria_text(&res.criteria));
    if matches!(res.outcome, Outcome::CriterionReached { .. }) {
        println!(
            "  (the run stopped at 28 mm of lift: a criterion not exceeded by then counts as not \
             exceeded; --no-stop runs on)"
        );
    }
    println!(
        "simulated {:.2} s in {wall:.2} s wall (real-time factor {:.0}); histories in {}",
        res.time,
        res.time / wall.max(1e-9),
        a.out.display()
    );
    Ok(())
}

/// The criteria's maxima, times, places and first exceedances, one line each.
pub fn criteria_text(records: &[crate::vehicle::criteria::CriterionRecord; 6]) -> String {
    use crate::vehicle::criteria::Criterion;
    use std::fmt::Write as _;
    let mut s = String::from(
        "criteria (windowed maximum at its time and place / limit; first exceedance):\n",
    );
    for c in Criterion::MEASURED {
        let r = &records[c.index()];
        let (scale, unit) = match c {
            Criterion::Lift => (1e3, " mm"),
            Criterion::TrackShift => (1e-3, " kN"),
            _ => (1.0, ""),
        };
        let first = match r.first_exceedance {
            Some((t, at)) => format!("exceeded at t = {t:.3} s on {}", at.describe()),
            None => "not exceeded".into(),
        };
        let _ = writeln!(
            s,
            "  {:<12} {:>8.3}{unit} at t = {:.3} s on {:<13} / {:.3}{unit} (raw maximum {:.3}{unit}); {first}",
            c.name(),
            r.max * scale,
            r.max_time,
            r.max_at.describe(),
            r.limit * scale,
            r.raw_max * scale,
        );
    }
    let any = match records[Criterion::Any.index()].first_exceedance {
        Some((t, at)) => format!(
            "first exceedance of any criterion at t = {t:.3} s on {}",
            at.describe()
        ),
        None => "no criterion exceeded".into(),
    };
    let _ = writeln!(s, "  {any}");
    s
}

/// The windowed criteria against their limits: `Y/Q` and `dQ/Q0` per wheel, `sum Y` per
/// wheelset, the overturning coefficient per bogie.
fn criteria_plot(
    path: &Path,
    h: &crate::vehicle::Histories,
    records: &[crate::vehicle::criteria::CriterionRecord; 6],
) -> Result<(), CliError> {
    use crate::vehicle::criteria::{Criterion, OVERTURNING_LIMIT, UNLOADING_LIMIT, YQ_LIMIT};
    let t = &h.t;
    let (t0, t1) = (
        t.first().copied().unwrap_or(0.0),
        t.last().copied().unwrap_or(0.0),
    );
    let limit = |v: f64| {
        Series::new(format!("limit {v:.3}"), &[t0, t1], &[v, v])
            .styled((0, 0, 0), 1)
            .dashed()
    };
    let wheel_name = |w: usize| crate::vehicle::criteria::Location::Wheel(w).describe();
    let col = |f: &dyn Fn(usize) -> f64| -> Vec<f64> { (0..t.len()).map(f).collect() };
    let mut yq: Vec<Series> = (0..8)
        .map(|w| {
            wheel_style(
                w,
                Series::new(wheel_name(w), t, &col(&|i| h.criteria_windowed[i].yq[w])),
            )
        })
        .collect();
    yq.push(limit(YQ_LIMIT));
    let mut unl: Vec<Series> = (0..8)
        .map(|w| {
            wheel_style(
                w,
                Series::new(
                    wheel_name(w),
                    t,
                    &col(&|i| h.criteria_windowed[i].unloading[w]),
                ),
            )
        })
        .collect();
    unl.push(limit(UNLOADING_LIMIT));
    let mut ts: Vec<Series> = (0..4)
        .map(|k| {
            Series::new(
                format!("wheelset {}", k + 1),
                t,
                &col(&|i| h.criteria_windowed[i].track_shift[k].abs() / 1e3),
            )
        })
        .collect();
    ts.push(limit(records[Criterion::TrackShift.index()].limit / 1e3));
    let mut ot: Vec<Series> = (0..2)
        .map(|j| {
            Series::new(
                format!("bogie {}", j + 1),
                t,
                &col(&|i| h.criteria_windowed[i].overturning[j]),
            )
        })
        .collect();
    ot.push(limit(OVERTURNING_LIMIT));
    grid_charts(
        path,
        &[
            time_chart("Y/Q, 2 m sliding mean", "Y/Q", yq),
            time_chart("Wheel unloading, held 0.05 s", "dQ/Q0", unl),
            time_chart("Track-shifting force, 2 m sliding mean", "|sum Y| [kN]", ts),
            time_chart("Overturning coefficient, held 0.05 s", "D", ot),
        ],
        (650, 450),
    )?;
    Ok(())
}

/// Arguments of `generator vehicle sweep`.
#[derive(Debug, Args)]
pub struct SweepArgs {
    /// Train speed (km/h).
    #[arg(long, default_value_t = 300.0)]
    pub speed: f64,
    /// The vehicle and its wheel.
    #[command(flatten)]
    pub vehicle: VehicleArgs,
    /// Lateral rail acceleration amplitude (m/s²); at 1 m/s² the default car's stoppers engage
    /// near its rocking frequency without derailing it.
    #[arg(long, default_value_t = 1.0)]
    pub amplitude: f64,
    /// Excitation frequencies (Hz): `start:stop:step` or a comma list.
    #[arg(
        long = "excitation-freq",
        value_name = "EXCITATION_FREQ",
        alias = "freqs",
        default_value = "0.3:1.0:0.02"
    )]
    pub freqs: String,
    /// Cycles over which the amplitude is ramped in.
    #[arg(long, default_value_t = 3.0)]
    pub ramp_cycles: f64,
    /// Cycles at full amplitude before measuring.
    #[arg(long, default_value_t = 2.0)]
    pub settle_cycles: f64,
    /// Cycles measured (at least 5).
    #[arg(long, default_value_t = 5.0)]
    pub measure_cycles: f64,
    /// Output folder for sweep.csv and sweep.svg.
    #[arg(long, default_value = "out/sweep")]
    pub out: PathBuf,
}

/// Runs `generator vehicle sweep`.
pub fn run_sweep(a: SweepArgs) -> Result<(), CliError> {
    speed_kmh("--speed", a.speed)?;
    crate::cli::config::pga("--amplitude", a.amplitude)?;
    let invalid = |m: String| CliError::Run(crate::campaign::run::RunError::Invalid(m));
    let frequencies = super::campaign::parse_freqs(&a.freqs).map_err(invalid)?;
    let cycles_ok = a.ramp_cycles >= 0.0
        && a.settle_cycles >= 0.0
        && a.measure_cycles >= 5.0
        && a.ramp_cycles + a.settle_cycles + a.measure_cycles < 1e3;
    if !cycles_ok {
        return Err(invalid(
            "need --ramp-cycles >= 0, --settle-cycles >= 0 and --measure-cycles >= 5 (fewer than 1000 cycles in all)".into(),
        ));
    }
    let v = vehicle(&a.vehicle.vehicle)?;
    let c = contact(a.vehicle.wheel)?;
    let p = Prepared::new(&v, &TrackParams::default(), &c, a.speed / 3.6).map_err(vehicle_err)?;
    let cfg = SweepConfig {
        acc_amplitude: a.amplitude,
        frequencies,
        ramp_cycles: a.ramp_cycles,
        settle_cycles: a.settle_cycles,
        measure_cycles: a.measure_cycles,
        ..SweepConfig::default()
    };
    let res = sweep(&p, &cfg);
    std::fs::create_dir_all(&a.out).map_err(write_err(&a.out))?;
    let csv = a.out.join("sweep.csv");
    let f = std::fs::File::create(&csv).map_err(write_err(&csv))?;
    res.write_csv(std::io::BufWriter::new(f))
        .map_err(write_err(&csv))?;
    let r0 = crate::wheel_rail::WheelRail::nominal_radius(&c);
    let (weight, _) = roll_stiffness_includes_weight(&v, &p);
    let gravity = weight.unwrap_or(true);
    let open = sway_roll_modes(&v, r0, false, gravity);
    let closed = sway_roll_modes(&v, r0, true, gravity);
    let open_peak = sway_roll_response_peak(&v, r0, false, gravity).0;
    let closed_peak = sway_roll_response_peak(&v, r0, true, gravity).0;
    let ok: Vec<&SweepPoint> = res.points.iter().filter(|p| !p.derailed).collect();
    let xs: Vec<f64> = ok.iter().map(|p| p.frequency).collect();
    let ys: Vec<f64> = ok.iter().map(|p| p.amplitude * 1e3).collect();
    let top = ys.iter().cloned().fold(0.0, f64::max);
    let mut series = vec![Series::new("car body relative to the rails", &xs, &ys)];
    for (label, f) in [
        ("closed form, stoppers open (damped peak)", open_peak),
        ("closed form, stoppers closed (damped peak)", closed_peak),
    ] {
        series.push(Series::new(label, &[f, f], &[0.0, top]).dashed());
    }
    line_chart(
        &a.out.join("sweep.svg"),
        &format!(
            "Frequency sweep, {} m/s² lateral rail excitation",
            a.amplitude
        ),
        "excitation frequency [Hz]",
        "car-body lateral amplitude relative to the rails [mm]",
        &series,
        false,
        false,
    )?;
    println!("frequency_hz amplitude_mm gain stopper max_lift_mm derailed");
    for p in &res.points {
        println!(
            "{:>6.2} {:>12.2} {:>6.3} {:>7} {:>11.2} {:>8}",
            p.frequency,
            p.amplitude * 1e3,
            p.gain,
            if p.stopper_engaged { "engaged" } else { "open" },
            p.max_lift * 1e3,
            if p.derailed { "yes" } else { "no" }
        );
    }
    let physics = match weight {
        Some(true) => "with the weight's terms (gravitational stiffness), as in the model",
        Some(false) => "without weight terms, as in the model",
        None => "with the weight's -m g h roll terms; the model's car roll stiffness matches neither closed form",
    };
    println!(
        "closed-form car-body sway-roll ({physics}): stoppers open {:.3} Hz undamped, damped response peak {:.3} Hz, roll centre {:.2} m above the rail; stoppers closed {:.3} Hz, {:.3} Hz, roll centre {:.2} m",
        open.frequencies[0],
        open_peak,
        open.roll_centres[0],
        closed.frequencies[0],
        closed_peak,
        closed.roll_centres[0]
    );
    let derailed: Vec<f64> = res
        .points
        .iter()
        .filter(|p| p.derailed)
        .map(|p| p.frequency)
        .collect();
    if let (Some(lo), Some(hi)) = (derailed.first(), derailed.last()) {
        println!(
            "derailed at {} of {} frequencies, {lo:.2} to {hi:.2} Hz: the peak below is that of the points that stayed on the rails",
            derailed.len(),
            res.points.len()
        );
    }
    println!(
        "peak at {:.2} Hz: the vehicle's rocking frequency at {} m/s²; outputs in {}",
        res.peak_frequency,
        a.amplitude,
        a.out.display()
    );
    Ok(())
}

/// Arguments of `generator vehicle modes`.
#[derive(Debug, Args)]
pub struct ModesArgs {
    /// The vehicle and its wheel.
    #[command(flatten)]
    pub vehicle: VehicleArgs,
    /// Train speed (km/h) for the linearisation.
    #[arg(long, default_value_t = 300.0)]
    pub speed: f64,
    /// Number of modes printed.
    #[arg(long, default_value_t = 20)]
    pub count: usize,
    /// Lateral stoppers: `open` (in their free gap, no stiffness) or `closed` (linearised
    /// about a closed stopper: its stiffness acts both ways, as when the car body rocks
    /// against it).
    #[arg(long, default_value = "open", value_parser = ["open", "closed"])]
    pub stopper: String,
    /// Write all modes and shapes as CSV (`-`: standard output).
    #[arg(long, value_name = "PATH")]
    pub csv: Option<PathBuf>,
}

/// Runs `generator vehicle modes`.
pub fn run_modes(a: ModesArgs) -> Result<(), CliError> {
    speed_kmh("--speed", a.speed)?;
    let mut v = vehicle(&a.vehicle.vehicle)?;
    if a.stopper == "closed" {
        v = v.with_stopper_closed();
    }
    let c = contact(a.vehicle.wheel)?;
    let p = Prepared::new(&v, &TrackParams::default(), &c, a.speed / 3.6).map_err(vehicle_err)?;
    let sys = track_matrices(&p);
    let ms = modes(&sys);
    println!("natural frequencies of the linearised {} on its track (M, K from the suspension elements and the contact at equilibrium; creep left out):", v.name);
    println!(" mode  f [Hz]  dominant coordinate   largest energy shares");
    for (i, m) in ms.iter().take(a.count).enumerate() {
        let mut shares: Vec<(usize, f64)> = m.energy.iter().copied().enumerate().collect();
        shares.sort_by(|x, y| y.1.total_cmp(&x.1));
        let top: Vec<String> = shares
            .iter()
            .take(3)
            .map(|(j, e)| format!("{} {:.0}%", sys.names[*j], e * 100.0))
            .collect();
        println!(
            "{:>5} {:>7.3}  {:<20} {}",
            i + 1,
            m.frequency,
            m.dominant,
            top.join(", ")
        );
    }
    println!(
        "car-body sway modes (stopper {}), roll centre above the rail top:",
        a.stopper
    );
    for s in crate::vehicle::modes::sway_modes(&ms, v.car.height) {
        println!(
            "  {:.3} Hz: {} sway, roll centre {:.2} m ({:.0} % of the modal energy in car lateral and roll)",
            s.frequency,
            if s.roll_centre < v.car.height { "lower" } else { "upper" },
            s.roll_centre,
            s.share * 100.0
        );
    }
    if let Some(path) = &a.csv {
        let mut buf = Vec::new();
        write_modes_csv(&ms, &sys.names, &mut buf).map_err(write_err(path))?;
        super::emit(Some(path), &String::from_utf8_lossy(&buf))?;
        println!("mode shapes written to {}", path.display());
    }
    Ok(())
}

/// Arguments of `generator vehicle hunting`.
#[derive(Debug, Args)]
pub struct HuntingArgs {
    /// The vehicle and its wheel.
    #[command(flatten)]
    pub vehicle: VehicleArgs,
    /// Train speeds tried (km/h): `start:stop:step` or a comma list.
    #[arg(
        long = "speed",
        value_name = "SPEED",
        alias = "speeds",
        default_value = "200:600:50"
    )]
    pub speeds: String,
    /// Initial lateral displacement of the leading wheelset (m).
    #[arg(long, default_value_t = 0.003)]
    pub disturbance: f64,
    /// Simulated time per speed (s).
    #[arg(long, default_value_t = 4.0)]
    pub duration: f64,
}

/// Runs `generator vehicle hunting`.
pub fn run_hunting(a: HuntingArgs) -> Result<(), CliError> {
    let speeds = super::campaign::parse_freqs(&a.speeds)
        .map_err(|e| CliError::Run(crate::campaign::run::RunError::Invalid(e)))?;
    for s in &speeds {
        speed_kmh("--speed", *s)?;
    }
    crate::cli::config::in_range("--disturbance", a.disturbance, 0.0, 0.1, "m")?;
    crate::cli::config::duration_s("--duration", a.duration)?;
    let v = vehicle(&a.vehicle.vehicle)?;
    let c = contact(a.vehicle.wheel)?;
    let ms: Vec<f64> = speeds.iter().map(|s| s / 3.6).collect();
    let r = hunting_critical_speed(&v, &c, &ms, a.disturbance, a.duration).map_err(vehicle_err)?;
    for run in &r.runs {
        println!("{run:?}");
    }
    match r.critical_speed {
        Some(s) => println!("hunting critical speed: about {:.0} km/h (first speed at which the disturbance does not decay)", s * 3.6),
        None => println!("no hunting up to {:.0} km/h: the disturbance decays at every speed tried", speeds.last().copied().unwrap_or(0.0)),
    }
    Ok(())
}
