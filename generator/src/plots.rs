//! Small, generic plotting helpers on plotters (SVG backend).
//!
//! [`line_chart`] draws any number of [`Series`] (polylines) on one pair of axes, each axis
//! linear or logarithmic (a log axis plots log10 of the data and labels ticks with the data
//! values; non-positive values are dropped from a log axis). [`grid_charts`] puts several
//! charts side by side in one file. Only `.svg` output is available: plotters' bitmap backend
//! is not among the workspace dependencies.

use std::path::{Path, PathBuf};

use plotters::prelude::*;

/// Why a plot could not be written.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    /// The output extension is not `.svg`.
    #[error("{path}: only .svg output is supported (plotters' bitmap backend is not enabled)")]
    Format {
        /// Requested output file.
        path: PathBuf,
    },
    /// Nothing to draw (no finite points).
    #[error("{path}: no finite data to plot")]
    NoData {
        /// Requested output file.
        path: PathBuf,
    },
    /// The drawing backend failed (I/O or layout).
    #[error("{path}: plotting failed: {reason}")]
    Backend {
        /// Output file.
        path: PathBuf,
        /// Backend message.
        reason: String,
    },
}

/// One polyline with a legend label.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Legend text (empty: no legend entry).
    pub label: String,
    /// Points (x, y) in data units.
    pub points: Vec<(f64, f64)>,
    /// Colour (r, g, b); `None` picks from a palette by index.
    pub color: Option<(u8, u8, u8)>,
    /// Stroke width in pixels.
    pub width: u32,
}

impl Series {
    /// A series from x and y slices with a label and palette colour, stroke 2 px.
    pub fn new(label: impl Into<String>, x: &[f64], y: &[f64]) -> Series {
        Series {
            label: label.into(),
            points: x.iter().copied().zip(y.iter().copied()).collect(),
            color: None,
            width: 2,
        }
    }

    /// Same series with a fixed colour and stroke width.
    pub fn styled(mut self, color: (u8, u8, u8), width: u32) -> Series {
        self.color = Some(color);
        self.width = width;
        self
    }
}

/// Axes and size of one chart.
#[derive(Debug, Clone, PartialEq)]
pub struct Chart {
    /// Title.
    pub title: String,
    /// Label of the x axis.
    pub x_label: String,
    /// Label of the y axis.
    pub y_label: String,
    /// Logarithmic x axis.
    pub log_x: bool,
    /// Logarithmic y axis.
    pub log_y: bool,
    /// The series.
    pub series: Vec<Series>,
}

/// The series colours (Tableau 10's first eight), in order.
pub(crate) const PALETTE: [(u8, u8, u8); 8] = [
    (31, 119, 180),
    (214, 39, 40),
    (44, 160, 44),
    (255, 127, 14),
    (148, 103, 189),
    (140, 86, 75),
    (227, 119, 194),
    (23, 190, 207),
];

fn check_svg(path: &Path) -> Result<(), PlotError> {
    let ok = path
        .extension()
        .map(|e| e.eq_ignore_ascii_case("svg"))
        .unwrap_or(false);
    if ok {
        Ok(())
    } else {
        Err(PlotError::Format {
            path: path.to_path_buf(),
        })
    }
}

/// Draws one chart into an SVG file of `size` pixels.
pub fn line_chart(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[Series],
    log_x: bool,
    log_y: bool,
) -> Result<(), PlotError> {
    let chart = Chart {
        title: title.into(),
        x_label: x_label.into(),
        y_label: y_label.into(),
        log_x,
        log_y,
        series: series.to_vec(),
    };
    grid_charts(path, &[chart], (900, 600))
}

/// Draws several charts side by side (one row) into one SVG file, each `size` pixels.
pub fn grid_charts(path: &Path, charts: &[Chart], size: (u32, u32)) -> Result<(), PlotError> {
    check_svg(path)?;
    let n = charts.len().max(1) as u32;
    let root = SVGBackend::new(path, (size.0 * n, size.1)).into_drawing_area();
    let backend = |e: &dyn std::fmt::Display| PlotError::Backend {
        path: path.to_path_buf(),
        reason: e.to_string(),
    };
    root.fill(&WHITE).map_err(|e| backend(&e))?;
    let areas = root.split_evenly((1, n as usize));
    for (chart, area) in charts.iter().zip(areas.iter()) {
        draw_one(path, chart, area)?;
    }
    root.present().map_err(|e| backend(&e))?;
    Ok(())
}

fn draw_one(
    path: &Path,
    chart: &Chart,
    area: &DrawingArea<SVGBackend<'_>, plotters::coord::Shift>,
) -> Result<(), PlotError> {
    let backend = |e: &dyn std::fmt::Display| PlotError::Backend {
        path: path.to_path_buf(),
        reason: e.to_string(),
    };
    let tx = |v: f64| if chart.log_x { v.log10() } else { v };
    let ty = |v: f64| if chart.log_y { v.log10() } else { v };
    let keep = |x: f64, y: f64| {
        x.is_finite() && y.is_finite() && (!chart.log_x || x > 0.0) && (!chart.log_y || y > 0.0)
    };
    let data: Vec<Vec<(f64, f64)>> = chart
        .series
        .iter()
        .map(|s| {
            s.points
                .iter()
                .filter(|(x, y)| keep(*x, *y))
                .map(|(x, y)| (tx(*x), ty(*y)))
                .collect()
        })
        .collect();
    let all: Vec<(f64, f64)> = data.iter().flatten().copied().collect();
    if all.is_empty() {
        return Err(PlotError::NoData {
            path: path.to_path_buf(),
        });
    }
    let (mut x0, mut x1, mut y0, mut y1) = all.iter().fold(
        (
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
        ),
        |(a, b, c, d), (x, y)| (a.min(*x), b.max(*x), c.min(*y), d.max(*y)),
    );
    if x1 <= x0 {
        x0 -= 0.5;
        x1 += 0.5;
    }
    if y1 <= y0 {
        y0 -= 0.5;
        y1 += 0.5;
    }
    let pad = 0.04 * (y1 - y0);
    let (y0, y1) = (if chart.log_y { y0 } else { y0.min(0.0) } - pad, y1 + pad);
    let mut ctx = ChartBuilder::on(area)
        .caption(&chart.title, ("sans-serif", 20))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(70)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(|e| backend(&e))?;
    let fmt_x = |v: &f64| {
        if chart.log_x {
            format!("{:.3}", 10f64.powf(*v))
        } else {
            format!("{v:.3}")
        }
    };
    let fmt_y = |v: &f64| {
        if chart.log_y {
            format!("{:.3e}", 10f64.powf(*v))
        } else {
            format!("{v:.3}")
        }
    };
    ctx.configure_mesh()
        .x_desc(chart.x_label.as_str())
        .y_desc(chart.y_label.as_str())
        .x_label_formatter(&fmt_x)
        .y_label_formatter(&fmt_y)
        .draw()
        .map_err(|e| backend(&e))?;
    let mut any_label = false;
    for (k, (s, pts)) in chart.series.iter().zip(&data).enumerate() {
        let (r, g, b) = s.color.unwrap_or(PALETTE[k % PALETTE.len()]);
        let style = RGBColor(r, g, b).stroke_width(s.width.max(1));
        let drawn = ctx
            .draw_series(LineSeries::new(pts.iter().copied(), style))
            .map_err(|e| backend(&e))?;
        if !s.label.is_empty() {
            any_label = true;
            drawn.label(s.label.as_str()).legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], RGBColor(r, g, b).stroke_width(2))
            });
        }
    }
    if any_label {
        ctx.configure_series_labels()
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .draw()
            .map_err(|e| backend(&e))?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn writes_an_svg_and_refuses_png() {
        let dir = std::env::temp_dir().join(format!("plots-test-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("a.svg");
        let s = Series::new("sin", &[0.1, 1.0, 10.0], &[1.0, 2.0, 0.5]);
        line_chart(&p, "t", "x", "y", std::slice::from_ref(&s), true, true).unwrap();
        let text = std::fs::read_to_string(&p).unwrap();
        assert!(text.starts_with("<svg") && text.contains("sin"));
        assert!(matches!(
            line_chart(&dir.join("a.png"), "t", "x", "y", &[s], false, false),
            Err(PlotError::Format { .. })
        ));
        let empty = Series::new("e", &[-1.0], &[1.0]);
        assert!(matches!(
            line_chart(&dir.join("b.svg"), "t", "x", "y", &[empty], true, false),
            Err(PlotError::NoData { .. })
        ));
        let _ = std::fs::remove_dir_all(&dir);
    }
}
