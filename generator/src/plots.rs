//! Small, generic plotting helpers on plotters (SVG backend).
//!
//! [`line_chart`] draws any number of [`Series`] (polylines, solid or dashed) on one pair of
//! axes, each axis linear or logarithmic (a log axis plots log10 of the data and labels ticks
//! with the data values; non-positive values are dropped from a log axis). [`grid_charts`] puts
//! several charts side by side in one file. Ticks fall on 1-2-5 values ([`log_ticks`],
//! [`linear_ticks`]); the legend sits beside the axes, never over the curves; a chart with a
//! [`ColorBar`] colours a family of curves by a value (for instance the bridge frequency) on
//! the viridis map ([`viridis`], [`ramp_color`]) and draws the bar instead of one legend entry
//! per curve. Only `.svg` output is available: plotters' bitmap backend is not among the
//! workspace dependencies.

use std::path::{Path, PathBuf};

use plotters::coord::ranged1d::{KeyPointHint, NoDefaultFormatting, ValueFormatter};
use plotters::coord::types::RangedCoordf64;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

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
    /// Dashed stroke (solid otherwise).
    pub dashed: bool,
    /// A dot at every point (for curves through few points).
    pub markers: bool,
}

impl Series {
    /// A series from x and y slices with a label and palette colour, stroke 2 px, solid.
    pub fn new(label: impl Into<String>, x: &[f64], y: &[f64]) -> Series {
        Series {
            label: label.into(),
            points: x.iter().copied().zip(y.iter().copied()).collect(),
            color: None,
            width: 2,
            dashed: false,
            markers: false,
        }
    }

    /// Same series with a fixed colour and stroke width.
    pub fn styled(mut self, color: (u8, u8, u8), width: u32) -> Series {
        self.color = Some(color);
        self.width = width;
        self
    }

    /// Same series drawn dashed.
    pub fn dashed(mut self) -> Series {
        self.dashed = true;
        self
    }

    /// Same series with a dot at every point.
    pub fn with_markers(mut self) -> Series {
        self.markers = true;
        self
    }
}

/// A colour bar beside a chart: a value `v` has the colour [`ramp_color`] of
/// `(v - lo) / (hi - lo)`; the bar shows that scale with ticks and a label.
#[derive(Debug, Clone, PartialEq)]
pub struct ColorBar {
    /// Label of the bar (quantity and unit).
    pub label: String,
    /// Value at the dark end.
    pub lo: f64,
    /// Value at the light end.
    pub hi: f64,
}

impl ColorBar {
    /// The colour of `value` on this bar (clamped to the bar's ends).
    pub fn color(&self, value: f64) -> (u8, u8, u8) {
        let t = if self.hi > self.lo {
            (value - self.lo) / (self.hi - self.lo)
        } else {
            0.0
        };
        ramp_color(t)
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
    /// A colour bar beside the axes (the series carry their colours from it).
    pub colorbar: Option<ColorBar>,
}

/// The series colours (Tableau 10's first eight), in order. A chart with more series of the
/// default colour than this takes their colours from [`ramp_color`] instead of repeating.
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

/// Matplotlib's viridis (van der Walt and Smith, 2015) at the ten evenly spaced points
/// 0, 1/9, ..., 1: the published values #440154, #482878, #3e4989, #31688e, #26828e, #1f9e89,
/// #35b779, #6ece58, #b5de2b, #fde725.
pub const VIRIDIS_ANCHORS: [(u8, u8, u8); 10] = [
    (0x44, 0x01, 0x54),
    (0x48, 0x28, 0x78),
    (0x3e, 0x49, 0x89),
    (0x31, 0x68, 0x8e),
    (0x26, 0x82, 0x8e),
    (0x1f, 0x9e, 0x89),
    (0x35, 0xb7, 0x79),
    (0x6e, 0xce, 0x58),
    (0xb5, 0xde, 0x2b),
    (0xfd, 0xe7, 0x25),
];

/// Viridis at `t` in [0, 1] (clamped; NaN reads 0), interpolated linearly in RGB between
/// [`VIRIDIS_ANCHORS`]; the map's lightness rises monotonically from dark violet to yellow.
pub fn viridis(t: f64) -> (u8, u8, u8) {
    let t = if t.is_nan() { 0.0 } else { t.clamp(0.0, 1.0) };
    let n = VIRIDIS_ANCHORS.len();
    let x = t * (n - 1) as f64;
    let i = (x.floor() as usize).min(n - 2);
    let u = x - i as f64;
    let (a, b) = (VIRIDIS_ANCHORS[i], VIRIDIS_ANCHORS[i + 1]);
    let mix = |p: u8, q: u8| (f64::from(p) + u * (f64::from(q) - f64::from(p))).round() as u8;
    (mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

/// The part of viridis that curves use: its last tenth (yellow) is too light to read as a thin
/// line on white.
pub const RAMP_END: f64 = 0.9;

/// The colour of a curve at `t` in [0, 1] of a family (for instance its frequency within the
/// campaign's range): viridis over [0, [`RAMP_END`]].
pub fn ramp_color(t: f64) -> (u8, u8, u8) {
    let t = if t.is_nan() { 0.0 } else { t.clamp(0.0, 1.0) };
    viridis(t * RAMP_END)
}

/// `m` times ten to the `e`, rounded once (so that 5e-2 is the double nearest 0.05, as the
/// literal is).
fn decimal(m: f64, e: i32) -> f64 {
    if e >= 0 {
        m * 10f64.powi(e)
    } else {
        m / 10f64.powi(-e)
    }
}

/// At most this many ticks on an axis.
const MAX_TICKS: usize = 12;

/// Ticks of a logarithmic axis from `lo` to `hi` (data units, both positive): the values 1, 2
/// and 5 times a power of ten inside the range; when these are more than 12, the powers of ten
/// alone (every second, third, ... if still more than 12); when fewer than four fall inside,
/// the multiples 1..9 of the powers of ten (if at most 12 of them do), and failing that
/// [`linear_ticks`]. Empty for a range that is not positive and increasing.
pub fn log_ticks(lo: f64, hi: f64) -> Vec<f64> {
    if !(lo > 0.0 && hi > lo && hi.is_finite()) {
        return Vec::new();
    }
    let (l, h) = (lo * (1.0 - 1e-9), hi * (1.0 + 1e-9));
    let (e0, e1) = (lo.log10().floor() as i32, hi.log10().floor() as i32);
    let pick = |ms: &[f64]| -> Vec<f64> {
        (e0..=e1)
            .flat_map(|e| ms.iter().map(move |&m| decimal(m, e)))
            .filter(|v| (l..=h).contains(v))
            .collect()
    };
    let ticks = pick(&[1.0, 2.0, 5.0]);
    if ticks.len() > MAX_TICKS {
        let decades = pick(&[1.0]);
        let every = decades.len().div_ceil(MAX_TICKS);
        return decades.into_iter().step_by(every).collect();
    }
    if ticks.len() >= 4 {
        return ticks;
    }
    let finer = pick(&[1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0]);
    if finer.len() > MAX_TICKS {
        return ticks;
    }
    if finer.len() >= 2 {
        return finer;
    }
    linear_ticks(lo, hi)
}

/// Ticks of a linear axis from `lo` to `hi`: the multiples of the finest step among 1, 2 and
/// 5 times a power of ten that puts at most 10 ticks in the range. Empty for a range that is
/// not finite and increasing.
pub fn linear_ticks(lo: f64, hi: f64) -> Vec<f64> {
    if !(lo.is_finite() && hi.is_finite() && hi > lo) {
        return Vec::new();
    }
    let e0 = ((hi - lo) / 10.0).log10().floor() as i32;
    for e in e0..=e0 + 2 {
        for m in [1.0, 2.0, 5.0] {
            let step = decimal(m, e);
            let k0 = (lo / step - 1e-9).ceil() as i64;
            let k1 = (hi / step + 1e-9).floor() as i64;
            if k1 - k0 < 10 {
                return (k0..=k1).map(|k| decimal(k as f64 * m, e)).collect();
            }
        }
    }
    vec![lo, hi]
}

/// A tick value as short text: "0.05", "2", "20", "1e-6" (plain decimals from 1e-4 to 1e6).
pub fn tick_label(v: f64) -> String {
    if v == 0.0 {
        return "0".into();
    }
    if (1e-4..1e6).contains(&v.abs()) {
        let s = format!("{v:.10}");
        let s = s.trim_end_matches('0').trim_end_matches('.');
        s.to_string()
    } else {
        format!("{v:e}")
    }
}

/// Light grid values of a log axis (data units): 1..9 times each power of ten in the range.
fn log_minor(lo: f64, hi: f64) -> Vec<f64> {
    if !(lo > 0.0 && hi > lo && hi.is_finite()) || hi / lo > 1e6 {
        return Vec::new();
    }
    let (e0, e1) = (lo.log10().floor() as i32, hi.log10().floor() as i32);
    (e0..=e1)
        .flat_map(|e| (1..10).map(move |m| decimal(f64::from(m), e)))
        .filter(|v| (lo..=hi).contains(v))
        .collect()
}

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

/// Draws one chart into an SVG file, axes 900 x 600 pixels (wider by the legend).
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
        colorbar: None,
    };
    grid_charts(path, &[chart], (900, 600))
}

/// Draws several charts side by side (one row) into one SVG file, the axes of each `size`
/// pixels, widened by its legend and colour bar.
pub fn grid_charts(path: &Path, charts: &[Chart], size: (u32, u32)) -> Result<(), PlotError> {
    check_svg(path)?;
    let sides: Vec<(u32, u32)> = charts.iter().map(|c| side_widths(c, size.0)).collect();
    let total: u32 = sides.iter().map(|(l, b)| size.0 + l + b).sum();
    let root = SVGBackend::new(path, (total.max(size.0), size.1)).into_drawing_area();
    let backend = |e: &dyn std::fmt::Display| PlotError::Backend {
        path: path.to_path_buf(),
        reason: e.to_string(),
    };
    root.fill(&WHITE).map_err(|e| backend(&e))?;
    let mut rest = root.clone();
    for (chart, &(legend_w, bar_w)) in charts.iter().zip(&sides) {
        let (area, right) = rest.split_horizontally(size.0 + legend_w + bar_w);
        draw_one(path, chart, &area, (legend_w, bar_w))?;
        rest = right;
    }
    root.present().map_err(|e| backend(&e))?;
    Ok(())
}

/// Widths of the legend and of the colour bar of `chart` beside axes `width` pixels wide.
fn side_widths(chart: &Chart, width: u32) -> (u32, u32) {
    let labels: Vec<&str> = chart
        .series
        .iter()
        .map(|s| s.label.as_str())
        .filter(|l| !l.is_empty())
        .collect();
    let legend_w = legend_width(&labels).min(width / 2);
    let bar_w = if chart.colorbar.is_some() { 110 } else { 0 };
    (legend_w, bar_w)
}

type Area<'a> = DrawingArea<SVGBackend<'a>, plotters::coord::Shift>;

/// Caption font size and the pixels above the axes (caption and margin).
const CAPTION_PX: u32 = 22;
const TOP_PX: i32 = 12 + 2 * CAPTION_PX as i32;
/// Height of the x label area and the margin below it.
const X_AREA_PX: u32 = 45;
const MARGIN_PX: u32 = 12;
/// Font size and line pitch of the legend.
const LEGEND_FONT: u32 = 17;
const LEGEND_PITCH: i32 = 22;

/// Width of a legend with these labels (a sans-serif glyph is about 0.6 em wide).
fn legend_width(labels: &[&str]) -> u32 {
    let chars = labels.iter().map(|l| l.chars().count()).max().unwrap_or(0) as u32;
    if chars == 0 {
        0
    } else {
        60 + (chars * LEGEND_FONT * 45).div_ceil(100)
    }
}

fn stroke(color: (u8, u8, u8), width: u32) -> ShapeStyle {
    RGBColor(color.0, color.1, color.2).stroke_width(width.max(1))
}

/// One axis in plotting units (log10 of the data on a log axis) with its ticks (bold,
/// labelled with the data values) and light grid lines.
pub(crate) struct Axis {
    range: RangedCoordf64,
    log: bool,
    major: Vec<f64>,
    minor: Vec<f64>,
}

impl Axis {
    /// The axis from `a` to `b` in plotting units.
    pub(crate) fn new(log: bool, a: f64, b: f64) -> Axis {
        let (major, minor) = if log {
            let (lo, hi) = (10f64.powf(a), 10f64.powf(b));
            let to_log = |v: Vec<f64>| v.iter().map(|x| x.log10()).collect();
            (to_log(log_ticks(lo, hi)), to_log(log_minor(lo, hi)))
        } else {
            (linear_ticks(a, b), Vec::new())
        };
        Axis {
            range: (a..b).into(),
            log,
            major,
            minor,
        }
    }
}

impl Ranged for Axis {
    type FormatOption = NoDefaultFormatting;
    type ValueType = f64;
    fn map(&self, value: &f64, limit: (i32, i32)) -> i32 {
        self.range.map(value, limit)
    }
    fn key_points<H: KeyPointHint>(&self, hint: H) -> Vec<f64> {
        if hint.weight().allow_light_points() {
            self.minor.clone()
        } else {
            self.major.clone()
        }
    }
    fn range(&self) -> std::ops::Range<f64> {
        self.range.range()
    }
}

impl ValueFormatter<f64> for Axis {
    fn format(value: &f64) -> String {
        tick_label(*value)
    }
    fn format_ext(&self, value: &f64) -> String {
        tick_label(if self.log { 10f64.powf(*value) } else { *value })
    }
}

fn draw_one(
    path: &Path,
    chart: &Chart,
    area: &Area<'_>,
    (legend_w, bar_w): (u32, u32),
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
    // colours: fixed, else the palette, else (more series than the palette) the viridis ramp
    let n_auto = chart.series.iter().filter(|s| s.color.is_none()).count();
    let mut k_auto = 0;
    let colors: Vec<(u8, u8, u8)> = chart
        .series
        .iter()
        .map(|s| {
            s.color.unwrap_or_else(|| {
                let k = k_auto;
                k_auto += 1;
                if n_auto <= PALETTE.len() {
                    PALETTE[k]
                } else {
                    ramp_color(k as f64 / (n_auto - 1) as f64)
                }
            })
        })
        .collect();
    // the legend and the colour bar beside the axes, on the right
    let (w, _) = area.dim_in_pixel();
    let (plot_area, side) = area.split_horizontally(w.saturating_sub(legend_w + bar_w));
    let mut ctx = ChartBuilder::on(&plot_area)
        .caption(&chart.title, ("sans-serif", CAPTION_PX))
        .margin(MARGIN_PX)
        .x_label_area_size(X_AREA_PX)
        .y_label_area_size(70)
        .build_cartesian_2d(
            Axis::new(chart.log_x, x0, x1),
            Axis::new(chart.log_y, y0, y1),
        )
        .map_err(|e| backend(&e))?;
    ctx.configure_mesh()
        .x_desc(chart.x_label.as_str())
        .y_desc(chart.y_label.as_str())
        .label_style(("sans-serif", 16))
        .axis_desc_style(("sans-serif", 18))
        .bold_line_style(RGBColor(215, 215, 215))
        .light_line_style(RGBColor(240, 240, 240))
        .draw()
        .map_err(|e| backend(&e))?;
    for ((s, pts), &c) in chart.series.iter().zip(&data).zip(&colors) {
        let style = stroke(c, s.width);
        if s.dashed {
            ctx.draw_series(DashedLineSeries::new(pts.iter().copied(), 9, 5, style))
                .map_err(|e| backend(&e))?;
        } else {
            ctx.draw_series(LineSeries::new(pts.iter().copied(), style))
                .map_err(|e| backend(&e))?;
        }
        if s.markers {
            let dot = RGBColor(c.0, c.1, c.2).filled();
            ctx.draw_series(pts.iter().map(|&p| Circle::new(p, 4, dot)))
                .map_err(|e| backend(&e))?;
        }
    }
    let (legend, bar) = side.split_horizontally(legend_w);
    let mut y = TOP_PX + 8;
    for (s, &c) in chart.series.iter().zip(&colors) {
        if s.label.is_empty() {
            continue;
        }
        let line = vec![(6, y), (40, y)];
        let style = stroke(c, s.width.clamp(2, 4));
        if s.dashed {
            legend.draw(&DashedPathElement::new(line, 9, 5, style))
        } else {
            legend.draw(&PathElement::new(line, style))
        }
        .map_err(|e| backend(&e))?;
        if s.markers {
            let dot = RGBColor(c.0, c.1, c.2).filled();
            legend
                .draw(&Circle::new((23, y), 4, dot))
                .map_err(|e| backend(&e))?;
        }
        let font = TextStyle::from(("sans-serif", LEGEND_FONT).into_font())
            .pos(Pos::new(HPos::Left, VPos::Center));
        legend
            .draw(&Text::new(s.label.as_str(), (48, y), font))
            .map_err(|e| backend(&e))?;
        y += LEGEND_PITCH;
    }
    if let Some(cb) = &chart.colorbar {
        draw_colorbar(path, cb, &bar)?;
    }
    Ok(())
}

/// The colour bar of `cb` in `area`, its ends level with the axes of the chart beside it.
fn draw_colorbar(path: &Path, cb: &ColorBar, area: &Area<'_>) -> Result<(), PlotError> {
    let backend = |e: &dyn std::fmt::Display| PlotError::Backend {
        path: path.to_path_buf(),
        reason: e.to_string(),
    };
    let (lo, hi) = if cb.hi > cb.lo {
        (cb.lo, cb.hi)
    } else {
        (cb.lo - 0.5, cb.lo + 0.5)
    };
    let mut ctx = ChartBuilder::on(area)
        .margin_top(TOP_PX as u32)
        .margin_bottom(X_AREA_PX + MARGIN_PX)
        .margin_left(4)
        .margin_right(8)
        .set_label_area_size(LabelAreaPosition::Right, 60)
        .build_cartesian_2d(0.0..1.0, Axis::new(false, lo, hi))
        .map_err(|e| backend(&e))?;
    ctx.configure_mesh()
        .disable_x_axis()
        .disable_mesh()
        .y_desc(cb.label.as_str())
        .label_style(("sans-serif", 16))
        .axis_desc_style(("sans-serif", 18))
        .draw()
        .map_err(|e| backend(&e))?;
    let n = 120;
    let step = (hi - lo) / n as f64;
    ctx.draw_series((0..n).map(|i| {
        let v = lo + i as f64 * step;
        let (r, g, b) = cb.color(v + step / 2.0);
        Rectangle::new([(0.0, v), (1.0, v + step)], RGBColor(r, g, b).filled())
    }))
    .map_err(|e| backend(&e))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn log_ticks_fall_on_one_two_five() {
        assert_eq!(log_ticks(0.5, 20.0), vec![0.5, 1.0, 2.0, 5.0, 10.0, 20.0]);
        assert_eq!(
            log_ticks(0.003, 0.8),
            vec![0.005, 0.01, 0.02, 0.05, 0.1, 0.2, 0.5]
        );
        assert_eq!(log_ticks(1.2, 30.0), vec![2.0, 5.0, 10.0, 20.0]);
        // a range that holds fewer than four 1-2-5 values: the multiples 1..9
        assert_eq!(log_ticks(2.5, 4.5), vec![3.0, 4.0]);
        assert_eq!(log_ticks(1.4, 6.5), vec![2.0, 3.0, 4.0, 5.0, 6.0]);
        assert_eq!(
            log_ticks(2.1, 12.0),
            vec![3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0, 10.0]
        );
        // ... unless they are too many
        assert_eq!(log_ticks(0.55, 9.5), vec![1.0, 2.0, 5.0]);
        // more than 12 1-2-5 values: the powers of ten
        assert_eq!(
            log_ticks(1e-6, 1e3),
            vec![1e-6, 1e-5, 1e-4, 1e-3, 0.01, 0.1, 1.0, 10.0, 100.0, 1000.0]
        );
        // the ends themselves are ticks
        assert_eq!(
            log_ticks(1.0, 100.0),
            vec![1.0, 2.0, 5.0, 10.0, 20.0, 50.0, 100.0]
        );
        assert!(log_ticks(0.0, 1.0).is_empty());
        assert!(log_ticks(2.0, 1.0).is_empty());
    }

    #[test]
    fn linear_ticks_step_by_one_two_five() {
        assert_eq!(linear_ticks(0.0, 1.0), vec![0.0, 0.2, 0.4, 0.6, 0.8, 1.0]);
        assert_eq!(
            linear_ticks(0.5, 5.0),
            vec![0.5, 1.0, 1.5, 2.0, 2.5, 3.0, 3.5, 4.0, 4.5, 5.0]
        );
        assert_eq!(linear_ticks(-3.0, 7.0), vec![-2.0, 0.0, 2.0, 4.0, 6.0]);
        assert_eq!(
            linear_ticks(0.0, 0.06),
            vec![0.0, 0.01, 0.02, 0.03, 0.04, 0.05, 0.06]
        );
        assert!(linear_ticks(1.0, 1.0).is_empty());
    }

    #[test]
    fn tick_labels_are_short() {
        let cases = [
            (0.0, "0"),
            (0.05, "0.05"),
            (0.15000000000000002, "0.15"),
            (2.0, "2"),
            (20.0, "20"),
            (-2.5, "-2.5"),
            (1e-6, "1e-6"),
            (2e7, "2e7"),
        ];
        for (v, want) in cases {
            assert_eq!(tick_label(v), want, "{v}");
        }
    }

    #[test]
    fn viridis_has_the_published_ends_and_anchors() {
        assert_eq!(viridis(0.0), (0x44, 0x01, 0x54));
        assert_eq!(viridis(1.0), (0xfd, 0xe7, 0x25));
        assert_eq!(viridis(-1.0), viridis(0.0));
        assert_eq!(viridis(f64::NAN), viridis(0.0));
        // the fifth anchor, #26828e, at 4/9
        assert_eq!(viridis(4.0 / 9.0), (0x26, 0x82, 0x8e));
        // green rises through the map (its lightness does)
        let g: Vec<u8> = (0..=20).map(|k| viridis(k as f64 / 20.0).1).collect();
        assert!(g.windows(2).all(|w| w[1] > w[0]), "{g:?}");
    }

    #[test]
    fn nineteen_frequencies_get_nineteen_colours() {
        let bar = ColorBar {
            label: "f [Hz]".into(),
            lo: 0.5,
            hi: 5.0,
        };
        let c: Vec<_> = (0..19).map(|i| bar.color(0.5 + 0.25 * i as f64)).collect();
        let mut unique = c.clone();
        unique.sort_unstable();
        unique.dedup();
        assert_eq!(unique.len(), 19, "{c:?}");
        assert_eq!(c[0], viridis(0.0));
        assert_eq!(c[18], viridis(RAMP_END));
    }

    #[test]
    fn ticks_and_dashes_reach_the_svg() {
        let dir = std::env::temp_dir().join(format!("plots-ticks-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("t.svg");
        let a = Series::new("solid", &[0.5, 20.0], &[1.0, 2.0]);
        let b = Series::new("dashed", &[0.5, 20.0], &[2.0, 1.0]).dashed();
        line_chart(&p, "t", "x", "y", &[a, b], true, false).unwrap();
        // the SVG puts each text on a line of its own
        let text = std::fs::read_to_string(&p).unwrap().replace('\n', "");
        for label in [">0.5<", ">1<", ">2<", ">5<", ">10<", ">20<"] {
            assert!(text.contains(label), "no tick {label}");
        }
        // no tick at a power of ten to a fraction (1.585 = 10^0.2)
        assert!(!text.contains("1.585") && !text.contains("3.981"));
        // the legend names both series beside the axes
        assert!(text.contains(">solid<") && text.contains(">dashed<"));
        let _ = std::fs::remove_dir_all(&dir);
    }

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
