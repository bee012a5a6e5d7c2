//! The pictures of a campaign (SVG): CV of the 16 IMs against frequency, fragility curves, the
//! cloud map p_f(f, SI), IDA curves, critical SI per record with the mean-SI_L rule, and the
//! median critical SI of each criterion. Every plot draws from what the campaign saves in its
//! CSV files (`fragility.csv`, `cv.csv`, `pairs.csv`, `ida.csv`, `criteria/comparison.csv`),
//! so that `generator campaign replot` redraws them from a finished campaign's folder.

use crate::campaign::{FrequencyStats, PairKey, PairResult, DECK_SI, IM_NAMES};
use crate::fragility::PiecewiseLinear;
use crate::plots::{grid_charts, line_chart, Axis, Chart, ColorBar, PlotError, Series, PALETTE};
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use std::collections::BTreeMap;
use std::path::Path;

/// Colour of a value in [0, 1] on a white-yellow-red-dark ramp.
fn heat(p: f64) -> RGBColor {
    let p = p.clamp(0.0, 1.0);
    let stops = [
        (0.0, (255.0, 255.0, 255.0)),
        (0.25, (255.0, 237.0, 160.0)),
        (0.5, (254.0, 178.0, 76.0)),
        (0.75, (240.0, 59.0, 32.0)),
        (1.0, (128.0, 0.0, 38.0)),
    ];
    for w in stops.windows(2) {
        let ((a, ca), (b, cb)) = (w[0], w[1]);
        if p <= b {
            let t = (p - a) / (b - a);
            let mix = |x: f64, y: f64| (x + t * (y - x)).round() as u8;
            return RGBColor(mix(ca.0, cb.0), mix(ca.1, cb.1), mix(ca.2, cb.2));
        }
    }
    RGBColor(128, 0, 38)
}

/// Cloud map: p_f over frequency (x) and SI (y, log), one rectangle per grid cell, with the
/// mean SI_L and the 10 % / 50 % / 90 % contours as lines. `points` are optional assessed
/// (f, SI) points drawn as black dots.
pub fn cloud_map(
    path: &Path,
    stats: &[FrequencyStats],
    si: &[f64],
    points: &[(f64, f64)],
) -> Result<(), PlotError> {
    let err = |e: &dyn std::fmt::Display| PlotError::Backend {
        path: path.to_path_buf(),
        reason: e.to_string(),
    };
    let fitted: Vec<&FrequencyStats> = stats.iter().filter(|s| s.moments.is_some()).collect();
    if fitted.is_empty() || si.len() < 2 {
        return Err(PlotError::NoData {
            path: path.to_path_buf(),
        });
    }
    let root = SVGBackend::new(path, (1020, 650)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(&e))?;
    let (main, bar) = root.split_horizontally(880);
    let f0 = fitted[0].freq_hz;
    let f1 = fitted[fitted.len() - 1].freq_hz;
    let df = if fitted.len() > 1 {
        (f1 - f0) / (fitted.len() - 1) as f64
    } else {
        0.25
    };
    let (l0, l1) = (si[0].log10(), si[si.len() - 1].log10());
    let mut ctx = ChartBuilder::on(&main)
        .caption("Derailment probability p_f(f, SI)", ("sans-serif", 22))
        .margin(12)
        .x_label_area_size(45)
        .y_label_area_size(70)
        .build_cartesian_2d(
            Axis::new(false, f0 - df / 2.0, f1 + df / 2.0),
            Axis::new(true, l0, l1),
        )
        .map_err(|e| err(&e))?;
    ctx.configure_mesh()
        .x_desc("bridge lateral frequency f [Hz]")
        .y_desc("deck SI [m]")
        .label_style(("sans-serif", 16))
        .axis_desc_style(("sans-serif", 18))
        .disable_mesh()
        .draw()
        .map_err(|e| err(&e))?;
    let dl = (l1 - l0) / (si.len() - 1) as f64;
    let mut cells = Vec::new();
    for st in &fitted {
        let m = st.moments.expect("filtered");
        for &x in si {
            let y = x.log10();
            cells.push(Rectangle::new(
                [
                    (st.freq_hz - df / 2.0, y - dl / 2.0),
                    (st.freq_hz + df / 2.0, y + dl / 2.0),
                ],
                heat(m.p_f(x)).filled(),
            ));
        }
    }
    ctx.draw_series(cells).map_err(|e| err(&e))?;
    // the median solid, the 10 % and 90 % contours dashed (one legend entry: 90 % is above)
    let contour = |p: f64| -> Vec<(f64, f64)> {
        fitted
            .iter()
            .map(|s| (s.freq_hz, s.moments.expect("filtered").quantile(p).log10()))
            .collect()
    };
    let grey = RGBColor(60, 60, 60).stroke_width(2);
    ctx.draw_series(DashedLineSeries::new(contour(0.1), 9, 5, grey))
        .map_err(|e| err(&e))?
        .label("p_f = 0.1 and 0.9")
        .legend(move |(x, y)| DashedPathElement::new(vec![(x, y), (x + 20, y)], 6, 4, grey));
    ctx.draw_series(DashedLineSeries::new(contour(0.9), 9, 5, grey))
        .map_err(|e| err(&e))?;
    ctx.draw_series(LineSeries::new(contour(0.5), BLACK.stroke_width(2)))
        .map_err(|e| err(&e))?
        .label("p_f = 0.5")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLACK.stroke_width(2)));
    let mean: Vec<(f64, f64)> = fitted
        .iter()
        .filter(|s| s.mean_si_l > 0.0)
        .map(|s| (s.freq_hz, s.mean_si_l.log10()))
        .collect();
    ctx.draw_series(LineSeries::new(mean, BLUE.stroke_width(2)))
        .map_err(|e| err(&e))?
        .label("mean SI_L")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLUE.stroke_width(2)));
    ctx.draw_series(
        points
            .iter()
            .filter(|p| p.1 > 0.0)
            .map(|&(f, s)| Circle::new((f, s.log10()), 5, BLACK.filled())),
    )
    .map_err(|e| err(&e))?;
    // lower right: p_f is near 0 there at every frequency, so the legend hides nothing
    ctx.configure_series_labels()
        .position(SeriesLabelPosition::LowerRight)
        .label_font(("sans-serif", 16))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .draw()
        .map_err(|e| err(&e))?;
    // colour bar
    let mut cb = ChartBuilder::on(&bar)
        .margin_top(38)
        .margin_bottom(57)
        .margin_left(8)
        .set_label_area_size(LabelAreaPosition::Right, 75)
        .build_cartesian_2d(0.0..1.0, Axis::new(false, 0.0, 1.0))
        .map_err(|e| err(&e))?;
    cb.configure_mesh()
        .disable_x_axis()
        .disable_mesh()
        .y_desc("p_f")
        .label_style(("sans-serif", 16))
        .axis_desc_style(("sans-serif", 18))
        .draw()
        .map_err(|e| err(&e))?;
    cb.draw_series((0..100).map(|i| {
        let p = i as f64 / 100.0;
        Rectangle::new([(0.0, p), (1.0, p + 0.01)], heat(p + 0.005).filled())
    }))
    .map_err(|e| err(&e))?;
    root.present().map_err(|e| err(&e))?;
    Ok(())
}

/// One (record, frequency) pair as `pairs.csv` has it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PairPoint {
    /// Record index (campaign order).
    pub record: usize,
    /// Frequency index.
    pub freq: usize,
    /// No derailment up to the cap.
    pub censored: bool,
    /// Deck SI at the critical state (m).
    pub deck_si: f64,
}

/// One IDA as `ida.csv` has it: the runs' (PGA [m/s²], maximum wheel lift [m]).
#[derive(Debug, Clone, PartialEq)]
pub struct IdaCurve {
    /// Frequency index.
    pub freq: usize,
    /// The runs in PGA order.
    pub points: Vec<(f64, f64)>,
}

/// The pairs of a campaign's results, in key order.
pub fn pair_points(results: &BTreeMap<PairKey, PairResult>) -> Vec<PairPoint> {
    results
        .iter()
        .map(|(k, p)| PairPoint {
            record: k.record as usize,
            freq: k.freq as usize,
            censored: p.ida.censored(),
            deck_si: p.critical_ims()[DECK_SI],
        })
        .collect()
}

/// The IDAs of a campaign's results, in key order.
pub fn ida_curves(results: &BTreeMap<PairKey, PairResult>) -> Vec<IdaCurve> {
    results
        .iter()
        .map(|(k, p)| IdaCurve {
            freq: k.freq as usize,
            points: p
                .ida
                .points
                .iter()
                .map(|q| (q.pga, q.run.max_lift))
                .collect(),
        })
        .collect()
}

/// The hue of IM `j` of [`IM_NAMES`]: the ground IM and its deck counterpart (PGA and PDA, SI
/// and SI_d, ...) share one, the eight quantities have eight.
fn im_color(j: usize) -> (u8, u8, u8) {
    PALETTE[j % 8]
}

/// CV of the 16 IMs against frequency: ground IMs solid, deck IMs dashed in the hue of their
/// ground counterpart (listed beside it in the legend), the deck SI (the table's IM) thicker. Nothing is written (`Ok(false)`)
/// when no CV is finite.
pub fn cv_plot(path: &Path, stats: &[FrequencyStats]) -> Result<bool, PlotError> {
    if !stats.iter().any(|s| s.cv.iter().any(|c| c.is_finite())) {
        return Ok(false);
    }
    let freqs: Vec<f64> = stats.iter().map(|s| s.freq_hz).collect();
    // in pairs (PGA, PDA, PGV, PDV, ...), so that the legend lists each hue's two lines together
    let series: Vec<Series> = (0..8)
        .flat_map(|k| [k, k + 8])
        .map(|j| {
            let ys: Vec<f64> = stats.iter().map(|s| s.cv[j]).collect();
            let width = if j == DECK_SI { 4 } else { 2 };
            let s = Series::new(IM_NAMES[j], &freqs, &ys).styled(im_color(j), width);
            if j < 8 {
                s
            } else {
                s.dashed()
            }
        })
        .collect();
    line_chart(
        path,
        "CV of the critical IM over the records (solid: ground, dashed: deck)",
        "bridge frequency f [Hz]",
        "coefficient of variation",
        &series,
        false,
        false,
    )?;
    Ok(true)
}

/// The colour bar of a campaign's frequencies.
fn frequency_bar(freqs: &[f64]) -> ColorBar {
    let lo = freqs.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = freqs.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    ColorBar {
        label: "bridge frequency f [Hz]".into(),
        lo,
        hi,
    }
}

/// The fitted fragility curves p_f(SI), coloured by frequency with a colour bar. Nothing is
/// written (`Ok(false)`) without a fit.
pub fn fragility_plot(
    path: &Path,
    stats: &[FrequencyStats],
    si: &[f64],
) -> Result<bool, PlotError> {
    let fitted: Vec<&FrequencyStats> = stats.iter().filter(|s| s.moments.is_some()).collect();
    if fitted.is_empty() {
        return Ok(false);
    }
    let bar = frequency_bar(&fitted.iter().map(|s| s.freq_hz).collect::<Vec<_>>());
    let series = fitted
        .iter()
        .filter_map(|s| {
            let m = s.moments?;
            let ys: Vec<f64> = si.iter().map(|&x| m.p_f(x)).collect();
            Some(Series::new("", si, &ys).styled(bar.color(s.freq_hz), 2))
        })
        .collect();
    let chart = Chart {
        title: "Derailment fragility curves (moment fit)".into(),
        x_label: "deck SI [m]".into(),
        y_label: "p_f".into(),
        log_x: true,
        log_y: false,
        series,
        colorbar: Some(bar),
    };
    grid_charts(path, &[chart], (900, 600))?;
    Ok(true)
}

/// IDA curves (maximum wheel lift against PGA, capped at 60 mm) at up to six frequencies
/// spread over the range, with the criterion `criterion_m` (m) as a line.
pub fn ida_plot(
    path: &Path,
    freqs: &[f64],
    curves: &[IdaCurve],
    criterion_m: f64,
) -> Result<(), PlotError> {
    let n_f = freqs.len();
    let picks: Vec<usize> = if n_f <= 6 {
        (0..n_f).collect()
    } else {
        (0..6).map(|i| i * (n_f - 1) / 5).collect()
    };
    let (x0, x1) = curves
        .iter()
        .flat_map(|c| c.points.iter().map(|p| p.0))
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
            (a.min(x), b.max(x))
        });
    let mm = criterion_m * 1e3;
    let charts: Vec<Chart> = picks
        .iter()
        .map(|&fi| Chart {
            title: format!("IDA, f = {:.2} Hz", freqs[fi]),
            x_label: "PGA [m/s²]".into(),
            y_label: "max wheel lift [mm]".into(),
            log_x: false,
            log_y: false,
            series: curves
                .iter()
                .filter(|c| c.freq == fi)
                .map(|c| {
                    let xs: Vec<f64> = c.points.iter().map(|p| p.0).collect();
                    let ys: Vec<f64> = c.points.iter().map(|p| p.1.min(0.06) * 1e3).collect();
                    Series::new("", &xs, &ys).styled((90, 90, 200), 1)
                })
                .chain(std::iter::once(
                    Series::new(
                        format!("{} mm", crate::plots::tick_label(mm)),
                        &[x0, x1],
                        &[mm, mm],
                    )
                    .styled((200, 0, 0), 2)
                    .dashed(),
                ))
                .collect(),
            colorbar: None,
        })
        .collect();
    grid_charts(path, &charts, (560, 440))
}

/// Critical deck SI per record (uncensored pairs) against frequency, their mean and the
/// piecewise-linear rule. Nothing is written (`Ok(false)`) when no mean is finite.
pub fn si_critical_plot(
    path: &Path,
    stats: &[FrequencyStats],
    pairs: &[PairPoint],
    rule: Option<&PiecewiseLinear>,
) -> Result<bool, PlotError> {
    let freqs: Vec<f64> = stats.iter().map(|s| s.freq_hz).collect();
    let mean: Vec<f64> = stats.iter().map(|s| s.mean_si_l).collect();
    if !mean.iter().any(|m| m.is_finite()) {
        return Ok(false);
    }
    let mut records: Vec<usize> = pairs.iter().map(|p| p.record).collect();
    records.sort_unstable();
    records.dedup();
    let mut series: Vec<Series> = records
        .iter()
        .map(|&r| {
            let (xs, ys): (Vec<f64>, Vec<f64>) = pairs
                .iter()
                .filter(|p| p.record == r && !p.censored && p.freq < freqs.len())
                .map(|p| (freqs[p.freq], p.deck_si))
                .unzip();
            Series::new("", &xs, &ys).styled((185, 185, 185), 1)
        })
        .collect();
    if let Some(s) = series.first_mut() {
        s.label = "one record".into();
    }
    series.push(Series::new("mean SI_L", &freqs, &mean).styled((31, 119, 180), 3));
    if let Some(r) = rule {
        let ys: Vec<f64> = freqs.iter().map(|&f| r.eval(f)).collect();
        series.push(
            Series::new("piecewise-linear rule", &freqs, &ys)
                .styled((214, 39, 40), 2)
                .dashed(),
        );
    }
    line_chart(
        path,
        "Critical deck SI per record",
        "bridge frequency f [Hz]",
        "SI_L [m]",
        &series,
        false,
        true,
    )?;
    Ok(true)
}

/// One criterion's median critical deck SI: its name and (f [Hz], alpha [m]) points.
pub type CriterionAlphas = (String, Vec<(f64, f64)>);

/// Median critical deck SI against frequency of each criterion. Nothing is written
/// (`Ok(false)`) without a point.
pub fn criteria_plot(path: &Path, per: &[CriterionAlphas]) -> Result<bool, PlotError> {
    if per.iter().all(|(_, p)| p.is_empty()) {
        return Ok(false);
    }
    let series: Vec<Series> = per
        .iter()
        .map(|(name, pts)| {
            let (x, y): (Vec<f64>, Vec<f64>) = pts.iter().copied().unzip();
            let s = Series::new(name.as_str(), &x, &y).with_markers();
            // "any" is the lowest of the others: dashed, so that it shows where it lies on one
            if name == "any" {
                s.dashed()
            } else {
                s
            }
        })
        .collect();
    line_chart(
        path,
        "Median critical deck SI by criterion",
        "bridge frequency [Hz]",
        "alpha: median critical SI_L [m]",
        &series,
        false,
        true,
    )?;
    Ok(true)
}

/// All campaign plots into `out`: `cv.svg`, `fragility.svg`, `cloud.svg`, `ida.svg` (when
/// `ida` holds curves) and `si_critical.svg`, each only when it has data.
pub fn all(
    out: &Path,
    stats: &[FrequencyStats],
    pairs: &[PairPoint],
    ida: &[IdaCurve],
    criterion_m: f64,
    si: &[f64],
    rule: Option<&PiecewiseLinear>,
) -> Result<(), PlotError> {
    cv_plot(&out.join("cv.svg"), stats)?;
    if fragility_plot(&out.join("fragility.svg"), stats, si)? {
        cloud_map(&out.join("cloud.svg"), stats, si, &[])?;
    }
    if !ida.is_empty() {
        let freqs: Vec<f64> = stats.iter().map(|s| s.freq_hz).collect();
        ida_plot(&out.join("ida.svg"), &freqs, ida, criterion_m)?;
    }
    si_critical_plot(&out.join("si_critical.svg"), stats, pairs, rule)?;
    Ok(())
}
