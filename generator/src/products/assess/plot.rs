//! SVG plots of an assessment: the table's cloud map p_f(f, SI) with the assessed points,
//! and p_f against the record or the chainage.

use std::path::Path;

use plotters::prelude::*;

use super::fit::{fit_at, rule_si_l, validate_table, Verdict};
use super::{AssessError, BridgeAssessment, LineAssessment};
use crate::campaign::bake::BakedTable;
use crate::plots::{Axis, PlotError};

/// A point drawn on the cloud map.
#[derive(Debug, Clone, PartialEq)]
pub struct MapPoint {
    /// Label beside the point.
    pub label: String,
    /// Bridge frequency (Hz).
    pub f_hz: f64,
    /// Deck SI (m).
    pub si_m: f64,
}

type Area<'a> = DrawingArea<SVGBackend<'a>, plotters::coord::Shift>;

fn backend_err(path: &Path) -> impl Fn(&dyn std::fmt::Display) -> AssessError + '_ {
    move |e| {
        AssessError::Plot(PlotError::Backend {
            path: path.to_path_buf(),
            reason: e.to_string(),
        })
    }
}

fn check_svg(path: &Path) -> Result<(), AssessError> {
    if path
        .extension()
        .map(|e| e.eq_ignore_ascii_case("svg"))
        .unwrap_or(false)
    {
        Ok(())
    } else {
        Err(PlotError::Format {
            path: path.to_path_buf(),
        }
        .into())
    }
}

/// Viridis-like colour of p in [0, 1] (5 stops, linear between them).
pub fn colour(p: f64) -> RGBColor {
    const STOPS: [(u8, u8, u8); 5] = [
        (68, 1, 84),
        (59, 82, 139),
        (33, 145, 140),
        (94, 201, 98),
        (253, 231, 37),
    ];
    let x = if p.is_finite() {
        p.clamp(0.0, 1.0)
    } else {
        0.0
    } * 4.0;
    let i = (x.floor() as usize).min(3);
    let w = x - i as f64;
    let mix = |a: u8, b: u8| (a as f64 + w * (b as f64 - a as f64)).round() as u8;
    let (a, b) = (STOPS[i], STOPS[i + 1]);
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

fn draw_cloud_map(
    path: &Path,
    area: &Area<'_>,
    table: &BakedTable,
    points: &[MapPoint],
) -> Result<(), AssessError> {
    let be = backend_err(path);
    let f0 = table.entries.first().map_or(0.0, |e| e.f_hz);
    let f1 = table.entries.last().map_or(1.0, |e| e.f_hz);
    let (f0, f1) = if f1 > f0 {
        (f0, f1)
    } else {
        (f0 - 0.5, f0 + 0.5)
    };
    // SI range: alpha exp(±2.5 beta) over the table, widened to the points.
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    for e in &table.entries {
        lo = lo.min(e.ln_alpha - 2.5 * e.beta);
        hi = hi.max(e.ln_alpha + 2.5 * e.beta);
    }
    for p in points.iter().filter(|p| p.si_m > 0.0) {
        lo = lo.min(p.si_m.ln() - 0.3);
        hi = hi.max(p.si_m.ln() + 0.3);
    }
    let (l0, l1) = (lo / std::f64::consts::LN_10, hi / std::f64::consts::LN_10);
    let (parts, bar) = area.split_horizontally(area.dim_in_pixel().0.saturating_sub(110));
    let mut ctx = ChartBuilder::on(&parts)
        .caption(
            format!(
                "Derailment probability p_f(f, SI) — {} at {} km/h",
                table.header.vehicle, table.header.speed_kmh
            ),
            ("sans-serif", 18),
        )
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(70)
        .build_cartesian_2d(Axis::new(false, f0, f1), Axis::new(true, l0, l1))
        .map_err(|e| be(&e))?;
    ctx.configure_mesh()
        .disable_mesh()
        .x_desc("bridge lateral frequency f (Hz)")
        .y_desc("deck SI (m)")
        .label_style(("sans-serif", 16))
        .axis_desc_style(("sans-serif", 18))
        .draw()
        .map_err(|e| be(&e))?;
    let (nf, ns) = (80usize, 60usize);
    let (df, dl) = ((f1 - f0) / nf as f64, (l1 - l0) / ns as f64);
    let mut cells = Vec::with_capacity(nf * ns);
    for i in 0..nf {
        let fc = f0 + (i as f64 + 0.5) * df;
        let Some(fit) = fit_at(table, fc) else {
            continue;
        };
        for j in 0..ns {
            let lc = l0 + (j as f64 + 0.5) * dl;
            let p = fit.p_f(10f64.powf(lc));
            let (x0, y0) = (f0 + i as f64 * df, l0 + j as f64 * dl);
            cells.push(Rectangle::new(
                [(x0, y0), (x0 + df, y0 + dl)],
                colour(p).filled(),
            ));
        }
    }
    ctx.draw_series(cells).map_err(|e| be(&e))?;
    // The simplified rule on top.
    if let Some(r) = table.mean_si_rule.as_ref() {
        let pts: Vec<(f64, f64)> = (0..=200)
            .map(|k| f0 + (f1 - f0) * k as f64 / 200.0)
            .filter_map(|f| rule_si_l(table, f).map(|s| (f, s)))
            .filter(|(_, s)| *s > 0.0)
            .map(|(f, s)| (f, s.log10()))
            .collect();
        if r.x.len() >= 2 && !pts.is_empty() {
            ctx.draw_series(LineSeries::new(pts, WHITE.stroke_width(2)))
                .map_err(|e| be(&e))?
                .label("mean SI_L rule (simplified): may derail above")
                .legend(|(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], WHITE.stroke_width(2))
                });
            ctx.configure_series_labels()
                .position(SeriesLabelPosition::LowerRight)
                .background_style(BLACK.mix(0.55))
                .border_style(WHITE)
                .label_font(("sans-serif", 14).into_font().color(&WHITE))
                .draw()
                .map_err(|e| be(&e))?;
        }
    }
    let style = ShapeStyle {
        color: RED.to_rgba(),
        filled: true,
        stroke_width: 1,
    };
    ctx.draw_series(points.iter().filter(|p| p.si_m > 0.0).map(|p| {
        // label colour readable on the cell's colour
        let pf = fit_at(table, p.f_hz).map_or(0.0, |fit| fit.p_f(p.si_m));
        let text = if pf > 0.6 { BLACK } else { WHITE };
        EmptyElement::at((p.f_hz, p.si_m.log10()))
            + Circle::new((0, 0), 5, style)
            + Circle::new((0, 0), 5, WHITE.stroke_width(1))
            + Text::new(
                p.label.clone(),
                (7, -14),
                ("sans-serif", 13).into_font().color(&text),
            )
    }))
    .map_err(|e| be(&e))?;
    // Colour bar.
    let mut cb = ChartBuilder::on(&bar)
        .margin_top(36)
        .margin_bottom(52)
        .margin_left(8)
        .set_label_area_size(LabelAreaPosition::Right, 62)
        .build_cartesian_2d(0.0..1.0, Axis::new(false, 0.0, 1.0))
        .map_err(|e| be(&e))?;
    cb.configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .y_desc("p_f")
        .y_label_style(("sans-serif", 16))
        .axis_desc_style(("sans-serif", 18))
        .draw()
        .map_err(|e| be(&e))?;
    cb.draw_series((0..100).map(|k| {
        let y = k as f64 / 100.0;
        Rectangle::new([(0.0, y), (1.0, y + 0.01)], colour(y + 0.005).filled())
    }))
    .map_err(|e| be(&e))?;
    Ok(())
}

/// One point of a p_f chart: abscissa, p_f, band, label, verdict.
type PfPoint = (f64, f64, Option<[f64; 2]>, String, Option<Verdict>);

fn draw_pf_chart(
    path: &Path,
    area: &Area<'_>,
    title: &str,
    x_label: &str,
    pts: &[PfPoint],
    mean: Option<f64>,
) -> Result<(), AssessError> {
    let be = backend_err(path);
    let (mut x0, mut x1) = pts.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |a, p| {
        (a.0.min(p.0), a.1.max(p.0))
    });
    if x1.is_nan() || x0.is_nan() || x1 <= x0 {
        x0 -= 1.0;
        x1 += 1.0;
    }
    let pad = 0.06 * (x1 - x0);
    let mut ctx = ChartBuilder::on(area)
        .caption(title, ("sans-serif", 18))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d((x0 - pad)..(x1 + pad), 0.0..1.05)
        .map_err(|e| be(&e))?;
    // record indices: integer ticks only
    let integer_x = pts.iter().all(|p| p.0.fract() == 0.0) && pts.len() < 40;
    let fmt_x = |v: &f64| {
        if !integer_x {
            format!("{v:.1}")
        } else if (v - v.round()).abs() < 1e-9 {
            format!("{}", v.round())
        } else {
            String::new()
        }
    };
    ctx.configure_mesh()
        .x_desc(x_label)
        .y_desc("derailment probability p_f")
        .x_label_formatter(&fmt_x)
        .draw()
        .map_err(|e| be(&e))?;
    let col = |v: Option<Verdict>| match v {
        Some(Verdict::MayDerail) => RGBColor(214, 39, 40),
        Some(Verdict::Safe) => RGBColor(44, 160, 44),
        None => RGBColor(90, 90, 90),
    };
    ctx.draw_series(pts.iter().filter_map(|p| {
        p.2.map(|b| PathElement::new(vec![(p.0, b[0]), (p.0, b[1])], col(p.4).stroke_width(2)))
    }))
    .map_err(|e| be(&e))?;
    ctx.draw_series(pts.iter().map(|p| {
        EmptyElement::at((p.0, p.1))
            + Circle::new((0, 0), 5, col(p.4).filled())
            + Text::new(p.3.clone(), (7, -14), ("sans-serif", 12).into_font())
    }))
    .map_err(|e| be(&e))?;
    if let Some(m) = mean {
        ctx.draw_series(LineSeries::new(
            vec![(x0 - pad, m), (x1 + pad, m)],
            BLUE.stroke_width(1),
        ))
        .map_err(|e| be(&e))?
        .label(format!("mean p_f = {m:.4}"))
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLUE.stroke_width(1)));
        ctx.configure_series_labels()
            .position(SeriesLabelPosition::LowerRight)
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .draw()
            .map_err(|e| be(&e))?;
    }
    Ok(())
}

/// Cloud map of the table with `points` on it (SVG, 1000 x 650 px).
pub fn plot_cloud_map(
    path: &Path,
    table: &BakedTable,
    points: &[MapPoint],
) -> Result<(), AssessError> {
    check_svg(path)?;
    validate_table(table)?;
    let root = SVGBackend::new(path, (1000, 650)).into_drawing_area();
    let be = backend_err(path);
    root.fill(&WHITE).map_err(|e| be(&e))?;
    draw_cloud_map(path, &root, table, points)?;
    root.present().map_err(|e| be(&e))?;
    Ok(())
}

/// Plot of one bridge's assessment: the cloud map with one point per record (labelled by
/// record index when there are several), and for several records a second panel with p_f of
/// each record, its band and the mean.
pub fn plot_bridge(
    path: &Path,
    table: &BakedTable,
    a: &BridgeAssessment,
) -> Result<(), AssessError> {
    check_svg(path)?;
    validate_table(table)?;
    let f = a.bridge.sdof.freq_hz;
    let many = a.records.len() > 1;
    let points: Vec<MapPoint> = a
        .records
        .iter()
        .enumerate()
        .map(|(k, r)| MapPoint {
            label: if many {
                format!("{}", k + 1)
            } else {
                format!("{} (p_f {:.3})", r.record, r.p_f)
            },
            f_hz: f,
            si_m: r.deck.si,
        })
        .collect();
    let w = if many { 1900 } else { 1000 };
    let root = SVGBackend::new(path, (w, 650)).into_drawing_area();
    let be = backend_err(path);
    root.fill(&WHITE).map_err(|e| be(&e))?;
    if many {
        let (l, r) = root.split_horizontally(1000);
        draw_cloud_map(path, &l, table, &points)?;
        let pts: Vec<PfPoint> = a
            .records
            .iter()
            .enumerate()
            .map(|(k, r)| ((k + 1) as f64, r.p_f, r.p_f_band, String::new(), r.verdict))
            .collect();
        draw_pf_chart(
            path,
            &r,
            &format!("p_f of each record, f = {f:.3} Hz"),
            "record (input order)",
            &pts,
            Some(a.mean_p_f),
        )?;
    } else {
        draw_cloud_map(path, &root, table, &points)?;
    }
    root.present().map_err(|e| be(&e))?;
    Ok(())
}

/// Plot of a line: mean p_f of each bridge against chainage (band whiskers, colour = verdict:
/// red may derail, green safe, grey none) beside the cloud map with each bridge at its mean
/// deck SI (note: the map's colour there is p_f(mean SI), not the mean p_f).
pub fn plot_line(path: &Path, table: &BakedTable, a: &LineAssessment) -> Result<(), AssessError> {
    check_svg(path)?;
    validate_table(table)?;
    let root = SVGBackend::new(path, (1900, 650)).into_drawing_area();
    let be = backend_err(path);
    root.fill(&WHITE).map_err(|e| be(&e))?;
    let (l, r) = root.split_horizontally(900);
    let pts: Vec<PfPoint> = a
        .bridges
        .iter()
        .map(|b| {
            (
                b.chainage_km.unwrap_or(0.0),
                b.mean_p_f,
                b.mean_p_f_band,
                b.name.clone().unwrap_or_default(),
                b.verdict,
            )
        })
        .collect();
    draw_pf_chart(
        path,
        &l,
        &format!(
            "Mean p_f along the line ({} record{})",
            a.records.len(),
            if a.records.len() == 1 { "" } else { "s" }
        ),
        "chainage (km)",
        &pts,
        None,
    )?;
    let points: Vec<MapPoint> = a
        .bridges
        .iter()
        .map(|b| MapPoint {
            label: b.name.clone().unwrap_or_default(),
            f_hz: b.bridge.sdof.freq_hz,
            si_m: b.mean_deck_si_m,
        })
        .collect();
    draw_cloud_map(path, &r, table, &points)?;
    root.present().map_err(|e| be(&e))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn colour_map_ends_and_clamps() {
        assert_eq!(colour(0.0), RGBColor(68, 1, 84));
        assert_eq!(colour(1.0), RGBColor(253, 231, 37));
        assert_eq!(colour(2.0), colour(1.0));
        assert_eq!(colour(f64::NAN), colour(0.0));
    }
}
