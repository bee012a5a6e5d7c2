//! The pictures of a campaign (SVG): CV of the 16 IMs against frequency, fragility curves, the
//! cloud map p_f(f, SI), IDA curves, critical SI per record with the mean-SI_L rule.

use crate::campaign::{FrequencyStats, PairKey, PairResult, DECK_SI, IM_NAMES};
use crate::fragility::PiecewiseLinear;
use crate::plots::{grid_charts, line_chart, Chart, PlotError, Series, PALETTE};
use crate::runner::{CampaignFile, RunError};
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
    let root = SVGBackend::new(path, (1000, 650)).into_drawing_area();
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
        .build_cartesian_2d((f0 - df / 2.0)..(f1 + df / 2.0), l0..l1)
        .map_err(|e| err(&e))?;
    ctx.configure_mesh()
        .x_desc("bridge lateral frequency f [Hz]")
        .y_desc("deck SI [m]")
        .y_label_formatter(&|v| format!("{:.3}", 10f64.powf(*v)))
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
    for (p, c) in [
        (0.1, RGBColor(60, 60, 60)),
        (0.5, BLACK),
        (0.9, RGBColor(60, 60, 60)),
    ] {
        let line: Vec<(f64, f64)> = fitted
            .iter()
            .map(|s| (s.freq_hz, s.moments.expect("filtered").quantile(p).log10()))
            .collect();
        ctx.draw_series(LineSeries::new(line, c.stroke_width(2)))
            .map_err(|e| err(&e))?
            .label(format!("p_f = {p}"))
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2)));
    }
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
    ctx.configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .draw()
        .map_err(|e| err(&e))?;
    // colour bar
    let mut cb = ChartBuilder::on(&bar)
        .margin_top(60)
        .margin_bottom(57)
        .margin_right(40)
        .y_label_area_size(40)
        .build_cartesian_2d(0.0..1.0, 0.0..1.0)
        .map_err(|e| err(&e))?;
    cb.configure_mesh()
        .disable_x_axis()
        .disable_mesh()
        .y_desc("p_f")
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

/// All campaign plots into `out`.
pub fn all(
    out: &Path,
    file: &CampaignFile,
    results: &BTreeMap<PairKey, PairResult>,
    stats: &[FrequencyStats],
    si: &[f64],
    rule: Option<&PiecewiseLinear>,
) -> Result<(), RunError> {
    let freqs: Vec<f64> = stats.iter().map(|s| s.freq_hz).collect();
    // 1. CV of the 16 IMs
    let cv_series: Vec<Series> = (0..16)
        .map(|j| {
            let ys: Vec<f64> = stats.iter().map(|s| s.cv[j]).collect();
            // the same colour for an IM of the ground (thin) and of the deck (thick)
            let width = if j < 8 { 1 } else { 3 };
            let color = if j == DECK_SI {
                (0, 0, 0)
            } else {
                PALETTE[j % PALETTE.len()]
            };
            Series::new(IM_NAMES[j], &freqs, &ys).styled(color, width)
        })
        .collect();
    if stats.iter().any(|s| s.cv.iter().any(|c| c.is_finite())) {
        line_chart(
            &out.join("cv.svg"),
            "IM efficiency: CV of the critical IM over the records",
            "bridge frequency f [Hz]",
            "coefficient of variation",
            &cv_series,
            false,
            false,
        )?;
    }
    // 2. fragility curves
    let curves: Vec<Series> = stats
        .iter()
        .filter_map(|s| {
            let m = s.moments?;
            let ys: Vec<f64> = si.iter().map(|&x| m.p_f(x)).collect();
            Some(Series::new(format!("{:.2} Hz", s.freq_hz), si, &ys))
        })
        .collect();
    if !curves.is_empty() {
        line_chart(
            &out.join("fragility.svg"),
            "Derailment fragility curves (moment fit)",
            "deck SI [m]",
            "p_f",
            &curves,
            true,
            false,
        )?;
        cloud_map(&out.join("cloud.svg"), stats, si, &[])?;
    }
    // 3. IDA curves at up to six frequencies spread over the range
    let n_f = freqs.len();
    let picks: Vec<usize> = if n_f <= 6 {
        (0..n_f).collect()
    } else {
        (0..6).map(|i| i * (n_f - 1) / 5).collect()
    };
    let charts: Vec<Chart> = picks
        .iter()
        .map(|&fi| Chart {
            title: format!("IDA, f = {:.2} Hz", freqs[fi]),
            x_label: "PGA [m/s²]".into(),
            y_label: "max wheel lift [mm]".into(),
            log_x: false,
            log_y: false,
            series: results
                .iter()
                .filter(|(k, _)| k.freq as usize == fi)
                .map(|(k, p)| {
                    let xs: Vec<f64> = p.ida.points.iter().map(|q| q.pga).collect();
                    let ys: Vec<f64> = p
                        .ida
                        .points
                        .iter()
                        .map(|q| q.run.max_lift.min(0.06) * 1e3)
                        .collect();
                    let _ = k;
                    Series::new("", &xs, &ys).styled((90, 90, 200), 1)
                })
                .chain(std::iter::once(
                    Series::new(
                        "28 mm",
                        &[file.settings.ida.start, file.settings.ida.cap],
                        &[28.0, 28.0],
                    )
                    .styled((200, 0, 0), 2),
                ))
                .collect(),
            colorbar: None,
        })
        .collect();
    grid_charts(&out.join("ida.svg"), &charts, (520, 420))?;
    // 4. critical SI per record against frequency, mean and rule
    let mut per_record: Vec<Series> = (0..file.record_names.len() as u32)
        .map(|r| {
            let (xs, ys): (Vec<f64>, Vec<f64>) = (0..n_f as u32)
                .filter_map(|fi| {
                    let p = results.get(&PairKey {
                        record: r,
                        freq: fi,
                    })?;
                    (!p.ida.censored()).then(|| (freqs[fi as usize], p.critical_ims()[DECK_SI]))
                })
                .unzip();
            Series::new("", &xs, &ys).styled((170, 170, 170), 1)
        })
        .collect();
    let mean: Vec<f64> = stats.iter().map(|s| s.mean_si_l).collect();
    per_record.push(Series::new("mean SI_L", &freqs, &mean).styled((0, 0, 200), 3));
    if let Some(r) = rule {
        let ys: Vec<f64> = freqs.iter().map(|&f| r.eval(f)).collect();
        per_record.push(Series::new("piecewise-linear rule", &freqs, &ys).styled((200, 0, 0), 2));
    }
    if mean.iter().any(|m| m.is_finite()) {
        line_chart(
            &out.join("si_critical.svg"),
            "Critical deck SI per record",
            "bridge frequency f [Hz]",
            "SI_L [m]",
            &per_record,
            false,
            true,
        )?;
    }
    Ok(())
}
