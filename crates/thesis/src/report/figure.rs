//! Figures with plotters, drawn from plain data.
//!
//! Results are data; plots consume data. A [`Figure`] is one or more stacked [`Panel`]s, each with line
//! [`Series`] and point [`Markers`], axis labels with units, a grid and a legend. [`write_figure`] writes it as an
//! SVG and a PNG copy. Text is drawn with the DejaVu Sans font bundled in the binary (`assets/DejaVuSans.ttf`,
//! registered as `sans-serif` through plotters' `ab_glyph` feature), so no system fonts are needed.
//!
//! Builders for the usual control figures sit on top: [`time_figure`], [`bode_figure`], [`nyquist_figure`],
//! [`rlocus_figure`] and [`pzmap_figure`]. A logarithmic axis is drawn by plotting `log10(x)` on a linear axis
//! with decade labels and minor grid lines at 2..9 times each decade.

use std::path::{Path, PathBuf};
use std::sync::Once;

use anyhow::{anyhow, Context, Result};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::FontStyle;

/// The bundled font (DejaVu Sans, Bitstream Vera licence, see `assets/LICENSE-DejaVu`).
static FONT: &[u8] = include_bytes!("../../assets/DejaVuSans.ttf");
static FONT_ONCE: Once = Once::new();

fn register_font() {
    FONT_ONCE.call_once(|| {
        // The bytes are the file committed beside the sources; a failure here is a packaging bug.
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT);
    });
}

/// The colour cycle (matplotlib's tab10, readable on white and for most colour-blind readers).
pub const PALETTE: [(u8, u8, u8); 10] = [
    (31, 119, 180),
    (255, 127, 14),
    (44, 160, 44),
    (214, 39, 40),
    (148, 103, 189),
    (140, 86, 75),
    (227, 119, 194),
    (127, 127, 127),
    (188, 189, 34),
    (23, 190, 207),
];

/// Grey used for reference data (measured or validation sets).
pub const GREY: usize = 7;

fn color(i: usize) -> RGBColor {
    let (r, g, b) = PALETTE[i % PALETTE.len()];
    RGBColor(r, g, b)
}

/// How a line is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum LineStyle {
    /// Continuous line.
    #[default]
    Solid,
    /// Dashed line.
    Dashed,
}

/// One line: x and y of equal length; non-finite points break the line.
#[derive(Debug, Clone)]
pub struct Series {
    /// Legend entry (none: not in the legend).
    pub label: Option<String>,
    /// Abscissae.
    pub x: Vec<f64>,
    /// Ordinates.
    pub y: Vec<f64>,
    /// Index into [`PALETTE`] (none: the next colour of the panel).
    pub color: Option<usize>,
    /// Solid or dashed.
    pub style: LineStyle,
    /// Stroke width in pixels.
    pub width: u32,
    /// Draw as a staircase (zero-order hold), as sampled signals are held.
    pub steps: bool,
}

impl Series {
    /// A solid line with a legend label.
    pub fn new(label: impl Into<String>, x: Vec<f64>, y: Vec<f64>) -> Self {
        let label = label.into();
        Series {
            label: if label.is_empty() { None } else { Some(label) },
            x,
            y,
            color: None,
            style: LineStyle::Solid,
            width: 2,
            steps: false,
        }
    }

    /// Sets the colour index.
    pub fn color(mut self, c: usize) -> Self {
        self.color = Some(c);
        self
    }

    /// Dashed line.
    pub fn dashed(mut self) -> Self {
        self.style = LineStyle::Dashed;
        self
    }

    /// Stroke width.
    pub fn width(mut self, w: u32) -> Self {
        self.width = w;
        self
    }

    /// Staircase (zero-order hold) drawing.
    pub fn steps(mut self) -> Self {
        self.steps = true;
        self
    }

    /// Number of finite points.
    pub fn n_finite(&self) -> usize {
        self.x
            .iter()
            .zip(&self.y)
            .filter(|(a, b)| a.is_finite() && b.is_finite())
            .count()
    }
}

/// Marker shapes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Shape {
    /// x (poles).
    Cross,
    /// o (zeros).
    Circle,
    /// filled dot.
    Dot,
}

/// Points drawn as markers.
#[derive(Debug, Clone)]
pub struct Markers {
    /// Legend entry.
    pub label: Option<String>,
    /// The points.
    pub points: Vec<(f64, f64)>,
    /// Shape.
    pub shape: Shape,
    /// Index into [`PALETTE`] (none: the next colour).
    pub color: Option<usize>,
    /// Size in pixels.
    pub size: u32,
}

impl Markers {
    /// Markers with a label.
    pub fn new(label: impl Into<String>, points: Vec<(f64, f64)>, shape: Shape) -> Self {
        let label = label.into();
        Markers {
            label: if label.is_empty() { None } else { Some(label) },
            points,
            shape,
            color: None,
            size: 6,
        }
    }

    /// Sets the colour index.
    pub fn color(mut self, c: usize) -> Self {
        self.color = Some(c);
        self
    }
}

/// Where the legend goes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Legend {
    /// Upper right corner.
    #[default]
    UpperRight,
    /// Lower right corner.
    LowerRight,
    /// Upper left corner.
    UpperLeft,
    /// Lower left corner.
    LowerLeft,
    /// No legend.
    None,
}

/// One set of axes.
#[derive(Debug, Clone, Default)]
pub struct Panel {
    /// Title above the axes.
    pub title: String,
    /// x axis label, with unit.
    pub x_label: String,
    /// y axis label, with unit.
    pub y_label: String,
    /// Logarithmic x axis (values <= 0 are dropped).
    pub x_log: bool,
    /// The lines.
    pub series: Vec<Series>,
    /// The markers.
    pub markers: Vec<Markers>,
    /// Fixed x range (none: from the data).
    pub x_range: Option<(f64, f64)>,
    /// Fixed y range (none: from the data).
    pub y_range: Option<(f64, f64)>,
    /// Same scale on both axes (pole-zero maps, Nyquist).
    pub equal_aspect: bool,
    /// Legend position.
    pub legend: Legend,
    /// Lines at x = 0 and y = 0.
    pub zero_axes: bool,
}

impl Panel {
    /// A panel with a title and axis labels.
    pub fn new(title: impl Into<String>, x_label: impl Into<String>, y_label: impl Into<String>) -> Self {
        Panel {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            ..Default::default()
        }
    }

    /// Adds a series.
    pub fn with(mut self, s: Series) -> Self {
        self.series.push(s);
        self
    }

    /// Adds markers.
    pub fn with_markers(mut self, m: Markers) -> Self {
        self.markers.push(m);
        self
    }

    /// A second panel for a feature too small to see at the full scale: the same series on `x0..x1`, the y range
    /// fitted to the finite data there (5 % padding), titled `title`. Two-point series (reference lines) are kept
    /// but do not widen the range.
    pub fn zoomed(&self, title: impl Into<String>, x0: f64, x1: f64) -> Panel {
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for s in self.series.iter().filter(|s| s.x.len() > 2) {
            for (x, y) in s.x.iter().zip(&s.y) {
                if *x >= x0 && *x <= x1 && y.is_finite() {
                    lo = lo.min(*y);
                    hi = hi.max(*y);
                }
            }
        }
        let mut p = self.clone();
        p.title = title.into();
        p.x_range = Some((x0, x1));
        if lo.is_finite() && hi.is_finite() {
            let pad = 0.05 * (hi - lo).max(1e-12 * hi.abs().max(1.0));
            p.y_range = Some((lo - pad, hi + pad));
        }
        p
    }
}

/// A figure: panels stacked vertically.
#[derive(Debug, Clone)]
pub struct Figure {
    /// Figure title (drawn above the first panel; may be empty).
    pub title: String,
    /// The panels, top to bottom.
    pub panels: Vec<Panel>,
    /// Width in pixels.
    pub width: u32,
    /// Height of each panel in pixels.
    pub panel_height: u32,
}

impl Figure {
    /// A one-panel figure.
    pub fn single(panel: Panel) -> Self {
        Figure {
            title: String::new(),
            panels: vec![panel],
            width: 900,
            panel_height: 480,
        }
    }

    /// A figure of stacked panels.
    pub fn stacked(title: impl Into<String>, panels: Vec<Panel>) -> Self {
        Figure {
            title: title.into(),
            panels,
            width: 900,
            panel_height: 340,
        }
    }

    fn size(&self) -> (u32, u32) {
        let title = if self.title.is_empty() { 0 } else { 36 };
        (self.width, title + self.panel_height * self.panels.len().max(1) as u32)
    }
}

/// The files a figure was written to.
#[derive(Debug, Clone)]
pub struct FigureFiles {
    /// The SVG.
    pub svg: PathBuf,
    /// The PNG copy.
    pub png: PathBuf,
}

/// Writes `fig` as `path` (an `.svg`) and a PNG copy beside it (same stem, `.png`).
pub fn write_figure(fig: &Figure, path: &Path) -> Result<FigureFiles> {
    register_font();
    let svg = path.with_extension("svg");
    let png = path.with_extension("png");
    if let Some(dir) = svg.parent() {
        if !dir.as_os_str().is_empty() {
            std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
        }
    }
    let size = fig.size();
    {
        let root = SVGBackend::new(&svg, size).into_drawing_area();
        draw_figure(&root, fig).map_err(|e| anyhow!("drawing {}: {e}", svg.display()))?;
        root.present().map_err(|e| anyhow!("writing {}: {e}", svg.display()))?;
    }
    {
        let root = BitMapBackend::new(&png, size).into_drawing_area();
        draw_figure(&root, fig).map_err(|e| anyhow!("drawing {}: {e}", png.display()))?;
        root.present().map_err(|e| anyhow!("writing {}: {e}", png.display()))?;
    }
    Ok(FigureFiles { svg, png })
}

/// Renders `fig` as an SVG document in memory.
pub fn render_svg(fig: &Figure) -> Result<String> {
    register_font();
    let mut buf = String::new();
    {
        let root = SVGBackend::with_string(&mut buf, fig.size()).into_drawing_area();
        draw_figure(&root, fig).map_err(|e| anyhow!("drawing: {e}"))?;
        root.present().map_err(|e| anyhow!("drawing: {e}"))?;
    }
    Ok(buf)
}

type DrawResult<DB> = std::result::Result<(), DrawingAreaErrorKind<<DB as DrawingBackend>::ErrorType>>;

fn draw_figure<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, fig: &Figure) -> DrawResult<DB> {
    root.fill(&WHITE)?;
    let area = if fig.title.is_empty() {
        root.clone()
    } else {
        let (top, rest) = root.split_vertically(36);
        top.draw(&Text::new(
            fig.title.clone(),
            (fig.width as i32 / 2, 8),
            ("sans-serif", 22)
                .into_font()
                .color(&BLACK)
                .pos(plotters::style::text_anchor::Pos::new(
                    plotters::style::text_anchor::HPos::Center,
                    plotters::style::text_anchor::VPos::Top,
                )),
        ))?;
        rest
    };
    let n = fig.panels.len().max(1);
    let parts = area.split_evenly((n, 1));
    for (panel, part) in fig.panels.iter().zip(parts.iter()) {
        draw_panel(part, panel)?;
    }
    Ok(())
}

/// Finite points of a series, with x mapped to log10 when the axis is logarithmic; runs split at gaps.
fn runs(s: &Series, x_log: bool) -> Vec<Vec<(f64, f64)>> {
    let mut out = Vec::new();
    let mut cur: Vec<(f64, f64)> = Vec::new();
    let n = s.x.len().min(s.y.len());
    for i in 0..n {
        let x = if x_log {
            if s.x[i] > 0.0 {
                s.x[i].log10()
            } else {
                f64::NAN
            }
        } else {
            s.x[i]
        };
        let y = s.y[i];
        if x.is_finite() && y.is_finite() {
            if s.steps {
                if let Some(&(_, py)) = cur.last() {
                    cur.push((x, py));
                }
            }
            cur.push((x, y));
        } else if !cur.is_empty() {
            out.push(std::mem::take(&mut cur));
        }
    }
    if !cur.is_empty() {
        out.push(cur);
    }
    out
}

/// Liang-Barsky clipping of the segment p-q to the box.
fn clip_segment(p: (f64, f64), q: (f64, f64), b: (f64, f64, f64, f64)) -> Option<((f64, f64), (f64, f64))> {
    let (x0, x1, y0, y1) = b;
    let (dx, dy) = (q.0 - p.0, q.1 - p.1);
    let mut t0 = 0.0f64;
    let mut t1 = 1.0f64;
    for (pk, qk) in [(-dx, p.0 - x0), (dx, x1 - p.0), (-dy, p.1 - y0), (dy, y1 - p.1)] {
        if pk == 0.0 {
            if qk < 0.0 {
                return None;
            }
        } else {
            let r = qk / pk;
            if pk < 0.0 {
                t0 = t0.max(r);
            } else {
                t1 = t1.min(r);
            }
            if t0 > t1 {
                return None;
            }
        }
    }
    Some(((p.0 + t0 * dx, p.1 + t0 * dy), (p.0 + t1 * dx, p.1 + t1 * dy)))
}

/// Clips a polyline to the box, splitting it where it leaves.
fn clip_run(run: &[(f64, f64)], b: (f64, f64, f64, f64)) -> Vec<Vec<(f64, f64)>> {
    let inside = |p: &(f64, f64)| p.0 >= b.0 && p.0 <= b.1 && p.1 >= b.2 && p.1 <= b.3;
    if run.iter().all(inside) {
        return vec![run.to_vec()];
    }
    let mut out = Vec::new();
    let mut cur: Vec<(f64, f64)> = Vec::new();
    if run.len() == 1 {
        if inside(&run[0]) {
            out.push(run.to_vec());
        }
        return out;
    }
    for w in run.windows(2) {
        match clip_segment(w[0], w[1], b) {
            Some((a, c)) => {
                if cur.is_empty() {
                    cur.push(a);
                } else if let Some(last) = cur.last() {
                    if (last.0 - a.0).abs() > 0.0 || (last.1 - a.1).abs() > 0.0 {
                        out.push(std::mem::take(&mut cur));
                        cur.push(a);
                    }
                }
                cur.push(c);
                if !inside(&w[1]) {
                    out.push(std::mem::take(&mut cur));
                }
            }
            None => {
                if !cur.is_empty() {
                    out.push(std::mem::take(&mut cur));
                }
            }
        }
    }
    if !cur.is_empty() {
        out.push(cur);
    }
    out
}

fn data_range(vals: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    for v in vals.filter(|v| v.is_finite()) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if lo <= hi {
        Some((lo, hi))
    } else {
        None
    }
}

/// Widens a range by a margin; a degenerate range gets a sensible width.
fn pad(r: (f64, f64), frac: f64) -> (f64, f64) {
    let (lo, hi) = r;
    let w = hi - lo;
    if w <= 0.0 || !w.is_finite() {
        let d = if lo.abs() > 0.0 { lo.abs() * 0.1 } else { 1.0 };
        return (lo - d, hi + d);
    }
    (lo - frac * w, hi + frac * w)
}

/// Compact tick label: plain decimals in a readable range, scientific otherwise.
pub fn fmt_tick(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return "0".into();
    }
    let a = v.abs();
    if !(1e-3..1e5).contains(&a) {
        let s = format!("{v:.2e}");
        // 1.50e4 -> 1.5e4, 2.00e-3 -> 2e-3
        if let Some((m, e)) = s.split_once('e') {
            let m = m.trim_end_matches('0').trim_end_matches('.');
            return format!("{m}e{e}");
        }
        return s;
    }
    let s = format!("{v:.6}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    // limit significant digits for readability
    let sig: f64 = format!("{v:.4e}").parse().unwrap_or(v);
    let t = format!("{sig:.6}");
    let t = t.trim_end_matches('0').trim_end_matches('.');
    if t.len() < s.len() {
        t.to_string()
    } else {
        s.to_string()
    }
}

fn fmt_decade(v: f64) -> String {
    let k = v.round();
    if (v - k).abs() > 1e-6 {
        return fmt_tick(10f64.powf(v));
    }
    let k = k as i32;
    if (-3..=4).contains(&k) {
        fmt_tick(10f64.powi(k))
    } else {
        format!("1e{k}")
    }
}

fn panel_ranges(panel: &Panel, plot_w: f64, plot_h: f64) -> ((f64, f64), (f64, f64)) {
    let tx = |x: f64| {
        if panel.x_log {
            if x > 0.0 {
                x.log10()
            } else {
                f64::NAN
            }
        } else {
            x
        }
    };
    let xs = panel
        .series
        .iter()
        .flat_map(|s| {
            s.x.iter()
                .zip(&s.y)
                .filter(|(_, y)| y.is_finite())
                .map(|(x, _)| *x)
                .collect::<Vec<_>>()
        })
        .chain(panel.markers.iter().flat_map(|m| m.points.iter().map(|p| p.0)))
        .map(tx);
    let ys = panel
        .series
        .iter()
        .flat_map(|s| {
            s.x.iter()
                .zip(&s.y)
                .filter(|(x, _)| tx(**x).is_finite())
                .map(|(_, y)| *y)
                .collect::<Vec<_>>()
        })
        .chain(panel.markers.iter().flat_map(|m| m.points.iter().map(|p| p.1)));
    let mut xr = match panel.x_range {
        Some((a, b)) => (tx(a), tx(b)),
        None => {
            let r = data_range(xs).unwrap_or((0.0, 1.0));
            if panel.x_log {
                (r.0.floor(), r.1.ceil().max(r.0.floor() + 1.0))
            } else if panel.markers.is_empty() && !panel.equal_aspect {
                // time axes: exactly the data span
                if r.1 > r.0 {
                    r
                } else {
                    pad(r, 0.05)
                }
            } else {
                pad(r, 0.08)
            }
        }
    };
    let mut yr = match panel.y_range {
        Some(r) => r,
        None => pad(data_range(ys).unwrap_or((0.0, 1.0)), 0.06),
    };
    if !(xr.0.is_finite() && xr.1.is_finite() && xr.1 > xr.0) {
        xr = (0.0, 1.0);
    }
    if !(yr.0.is_finite() && yr.1.is_finite() && yr.1 > yr.0) {
        yr = pad(yr, 0.1);
        if !(yr.0.is_finite() && yr.1.is_finite() && yr.1 > yr.0) {
            yr = (-1.0, 1.0);
        }
    }
    if panel.equal_aspect && plot_w > 0.0 && plot_h > 0.0 {
        // same units per pixel on both axes: widen the tighter one around its centre
        let ux = (xr.1 - xr.0) / plot_w;
        let uy = (yr.1 - yr.0) / plot_h;
        if ux > uy {
            let c = 0.5 * (yr.0 + yr.1);
            let h = 0.5 * ux * plot_h;
            yr = (c - h, c + h);
        } else {
            let c = 0.5 * (xr.0 + xr.1);
            let h = 0.5 * uy * plot_w;
            xr = (c - h, c + h);
        }
    }
    (xr, yr)
}

const LABEL_AREA_X: u32 = 52;
const LABEL_AREA_Y: u32 = 92;

fn draw_panel<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, panel: &Panel) -> DrawResult<DB> {
    let (w, h) = area.dim_in_pixel();
    let title_h = if panel.title.is_empty() { 10.0 } else { 34.0 };
    let plot_w = w as f64 - LABEL_AREA_Y as f64 - 32.0;
    let plot_h = h as f64 - LABEL_AREA_X as f64 - title_h - 8.0;
    let (xr, yr) = panel_ranges(panel, plot_w, plot_h);
    let mut builder = ChartBuilder::on(area);
    builder
        .margin_right(20)
        .margin_left(12)
        .margin_top(8)
        .x_label_area_size(LABEL_AREA_X)
        .y_label_area_size(LABEL_AREA_Y);
    if !panel.title.is_empty() {
        builder.caption(panel.title.clone(), ("sans-serif", 19));
    }
    let mut chart = builder.build_cartesian_2d(xr.0..xr.1, yr.0..yr.1)?;

    // ticks within a rounding error of zero are zero
    let (xeps, yeps) = (1e-9 * (xr.1 - xr.0), 1e-9 * (yr.1 - yr.0));
    let xfmt_log = |v: &f64| fmt_decade(*v);
    let xfmt_lin = move |v: &f64| fmt_tick(if v.abs() < xeps { 0.0 } else { *v });
    let yfmt = move |v: &f64| fmt_tick(if v.abs() < yeps { 0.0 } else { *v });
    {
        let mut mesh = chart.configure_mesh();
        mesh.x_desc(panel.x_label.clone())
            .y_desc(panel.y_label.clone())
            .label_style(("sans-serif", 14))
            .axis_desc_style(("sans-serif", 16))
            .bold_line_style(RGBColor(200, 200, 200).stroke_width(1))
            .light_line_style(RGBColor(236, 236, 236).stroke_width(1))
            .y_label_formatter(&yfmt)
            .y_labels(8);
        if panel.x_log {
            let decades = (xr.1 - xr.0).round().max(1.0) as usize;
            mesh.x_labels((decades + 1).min(12))
                .x_max_light_lines(0)
                .x_label_formatter(&xfmt_log);
        } else {
            mesh.x_labels(10).x_label_formatter(&xfmt_lin);
        }
        mesh.draw()?;
    }
    let bbox = (xr.0, xr.1, yr.0, yr.1);
    if panel.x_log {
        // minor grid at 2..9 x 10^k
        let minor = RGBColor(232, 232, 232);
        let mut k = xr.0.floor() as i32;
        while (k as f64) <= xr.1 {
            for m in 2..10 {
                let x = (m as f64).log10() + k as f64;
                if x > xr.0 && x < xr.1 {
                    chart.draw_series(std::iter::once(PathElement::new(
                        vec![(x, yr.0), (x, yr.1)],
                        minor.stroke_width(1),
                    )))?;
                }
            }
            k += 1;
        }
    }
    if panel.zero_axes {
        let ax = RGBColor(120, 120, 120);
        if yr.0 < 0.0 && yr.1 > 0.0 {
            chart.draw_series(std::iter::once(PathElement::new(
                vec![(xr.0, 0.0), (xr.1, 0.0)],
                ax.stroke_width(1),
            )))?;
        }
        if !panel.x_log && xr.0 < 0.0 && xr.1 > 0.0 {
            chart.draw_series(std::iter::once(PathElement::new(
                vec![(0.0, yr.0), (0.0, yr.1)],
                ax.stroke_width(1),
            )))?;
        }
    }

    let mut next_color = 0usize;
    let mut any_label = false;
    for s in &panel.series {
        let ci = s.color.unwrap_or_else(|| {
            let c = next_color;
            next_color += 1;
            c
        });
        let col = color(ci);
        let style = col.stroke_width(s.width.max(1));
        let mut labelled = false;
        for run in runs(s, panel.x_log) {
            for piece in clip_run(&run, bbox) {
                if piece.len() < 2 {
                    continue;
                }
                let anno = match s.style {
                    LineStyle::Solid => chart.draw_series(LineSeries::new(piece, style))?,
                    LineStyle::Dashed => chart.draw_series(DashedLineSeries::new(piece, 8, 5, style))?,
                };
                if !labelled {
                    if let Some(l) = &s.label {
                        let dashed = s.style == LineStyle::Dashed;
                        anno.label(l.clone()).legend(move |(x, y)| {
                            if dashed {
                                PathElement::new(vec![(x, y), (x + 8, y)], style)
                            } else {
                                PathElement::new(vec![(x, y), (x + 20, y)], style)
                            }
                        });
                        any_label = true;
                    }
                    labelled = true;
                }
            }
        }
    }
    for m in &panel.markers {
        let ci = m.color.unwrap_or_else(|| {
            let c = next_color;
            next_color += 1;
            c
        });
        let col = color(ci);
        let size = m.size as i32;
        let pts: Vec<(f64, f64)> = m
            .points
            .iter()
            .copied()
            .filter(|p| p.0 >= xr.0 && p.0 <= xr.1 && p.1 >= yr.0 && p.1 <= yr.1)
            .collect();
        let shape = m.shape;
        let anno = match shape {
            Shape::Cross => chart.draw_series(pts.iter().map(|p| Cross::new(*p, size, col.stroke_width(2))))?,
            Shape::Circle => chart.draw_series(pts.iter().map(|p| Circle::new(*p, size, col.stroke_width(2))))?,
            Shape::Dot => chart.draw_series(pts.iter().map(|p| Circle::new(*p, size / 2 + 1, col.filled())))?,
        };
        if let Some(l) = &m.label {
            anno.label(l.clone())
                .legend(move |(x, y)| -> DynElement<'static, DB, (i32, i32)> {
                    match shape {
                        Shape::Cross => Cross::new((x + 10, y), size, col.stroke_width(2)).into_dyn(),
                        Shape::Circle => Circle::new((x + 10, y), size, col.stroke_width(2)).into_dyn(),
                        Shape::Dot => Circle::new((x + 10, y), size / 2 + 1, col.filled()).into_dyn(),
                    }
                });
            any_label = true;
        }
    }
    if any_label && panel.legend != Legend::None {
        let pos = match panel.legend {
            Legend::UpperRight | Legend::None => SeriesLabelPosition::UpperRight,
            Legend::LowerRight => SeriesLabelPosition::LowerRight,
            Legend::UpperLeft => SeriesLabelPosition::UpperLeft,
            Legend::LowerLeft => SeriesLabelPosition::LowerLeft,
        };
        chart
            .configure_series_labels()
            .position(pos)
            .background_style(WHITE.mix(0.85))
            .border_style(RGBColor(160, 160, 160))
            .label_font(("sans-serif", 14))
            .draw()?;
    }
    Ok(())
}

// ---------------------------------------------------------------------------------------------------------------
// Builders for the usual control figures
// ---------------------------------------------------------------------------------------------------------------

/// A time-response figure: one panel, several series over time.
pub fn time_figure(title: &str, y_label: &str, series: Vec<Series>) -> Figure {
    let mut p = Panel::new(title, "time (s)", y_label);
    p.series = series;
    Figure::single(p)
}

/// One system's frequency response for [`bode_figure`].
#[derive(Debug, Clone)]
pub struct BodeCurve {
    /// Legend label.
    pub label: String,
    /// Frequencies (rad/s).
    pub w: Vec<f64>,
    /// Magnitude (dB).
    pub mag_db: Vec<f64>,
    /// Phase (degrees, unwrapped).
    pub phase_deg: Vec<f64>,
}

/// A Bode diagram: magnitude (dB) above phase (degrees), both over a logarithmic frequency axis.
pub fn bode_figure(title: &str, curves: &[BodeCurve]) -> Figure {
    let mut mag = Panel::new("Magnitude", "frequency (rad/s)", "magnitude (dB)");
    let mut ph = Panel::new("Phase", "frequency (rad/s)", "phase (deg)");
    mag.x_log = true;
    ph.x_log = true;
    for (i, c) in curves.iter().enumerate() {
        mag.series
            .push(Series::new(c.label.clone(), c.w.clone(), c.mag_db.clone()).color(i));
        ph.series
            .push(Series::new(c.label.clone(), c.w.clone(), c.phase_deg.clone()).color(i));
    }
    ph.legend = Legend::None;
    if curves.len() <= 1 {
        mag.legend = Legend::None;
    }
    let mut f = Figure::stacked(title, vec![mag, ph]);
    f.panel_height = 360;
    f
}

/// One Nyquist curve for [`nyquist_figure`]: the positive-frequency branch (the mirror image is drawn dashed).
#[derive(Debug, Clone)]
pub struct NyquistCurve {
    /// Legend label.
    pub label: String,
    /// Real parts of L(jw), w > 0 increasing.
    pub re: Vec<f64>,
    /// Imaginary parts of L(jw).
    pub im: Vec<f64>,
}

/// A Nyquist diagram with the critical point -1 marked. When the curve is much larger than the unit disc, a
/// second panel zooms on the critical point.
pub fn nyquist_figure(title: &str, curves: &[NyquistCurve]) -> Figure {
    let make = |zoom: Option<f64>| {
        let mut p = Panel::new(
            if zoom.is_some() {
                "Around the critical point"
            } else {
                "Nyquist diagram"
            },
            "real axis",
            "imaginary axis",
        );
        p.zero_axes = true;
        for (i, c) in curves.iter().enumerate() {
            p.series
                .push(Series::new(format!("{} (ω > 0)", c.label), c.re.clone(), c.im.clone()).color(i));
            p.series.push(
                Series::new(
                    if curves.len() == 1 {
                        "mirror (ω < 0)".to_string()
                    } else {
                        String::new()
                    },
                    c.re.clone(),
                    c.im.iter().map(|v| -v).collect(),
                )
                .color(i)
                .dashed()
                .width(1),
            );
        }
        p.markers
            .push(Markers::new("critical point −1", vec![(-1.0, 0.0)], Shape::Cross).color(3));
        if let Some(r) = zoom {
            p.x_range = Some((-1.0 - r, -1.0 + r));
            p.y_range = Some((-r, r));
            // unit circle for reference
            let n = 200;
            let th: Vec<f64> = (0..=n)
                .map(|k| 2.0 * std::f64::consts::PI * k as f64 / n as f64)
                .collect();
            p.series.push(
                Series::new(
                    "unit circle",
                    th.iter().map(|t| t.cos()).collect(),
                    th.iter().map(|t| t.sin()).collect(),
                )
                .color(GREY)
                .dashed()
                .width(1),
            );
        }
        p.equal_aspect = true;
        p.legend = Legend::UpperLeft;
        p
    };
    let extent = curves
        .iter()
        .flat_map(|c| c.re.iter().chain(&c.im))
        .filter(|v| v.is_finite())
        .fold(0.0f64, |a, v| a.max(v.abs()));
    let mut f = if extent > 20.0 {
        Figure::stacked(title, vec![make(None), make(Some(2.0))])
    } else {
        let mut f = Figure::single(make(None));
        f.title = title.to_string();
        f
    };
    f.panel_height = 460;
    f
}

/// A root locus: branches of the closed-loop poles over the gain, open-loop poles (x) and zeros (o).
/// `branches[j]` holds the j-th pole's path `(re, im)` over increasing gain.
pub fn rlocus_figure(
    title: &str,
    branches: &[Vec<(f64, f64)>],
    poles: &[(f64, f64)],
    zeros: &[(f64, f64)],
    view: Option<((f64, f64), (f64, f64))>,
) -> Figure {
    let mut p = Panel::new(title, "real axis (1/s)", "imaginary axis (1/s)");
    p.zero_axes = true;
    for (j, b) in branches.iter().enumerate() {
        p.series.push(
            Series::new(
                if j == 0 { "closed-loop poles over gain" } else { "" },
                b.iter().map(|z| z.0).collect(),
                b.iter().map(|z| z.1).collect(),
            )
            .color(0)
            .width(2),
        );
    }
    p.markers
        .push(Markers::new("open-loop poles", poles.to_vec(), Shape::Cross).color(3));
    if !zeros.is_empty() {
        p.markers
            .push(Markers::new("open-loop zeros", zeros.to_vec(), Shape::Circle).color(2));
    }
    if let Some((xr, yr)) = view {
        p.x_range = Some(xr);
        p.y_range = Some(yr);
    }
    p.equal_aspect = true;
    p.legend = Legend::UpperLeft;
    let mut f = Figure::single(p);
    f.panel_height = 560;
    f
}

/// One system for [`pzmap_figure`].
#[derive(Debug, Clone)]
pub struct PzSet {
    /// Legend label prefix.
    pub label: String,
    /// Poles (re, im).
    pub poles: Vec<(f64, f64)>,
    /// Zeros (re, im).
    pub zeros: Vec<(f64, f64)>,
}

/// A pole-zero map: poles as crosses, zeros as circles, one colour per system; the unit circle when `discrete`.
pub fn pzmap_figure(title: &str, sets: &[PzSet], discrete: bool) -> Figure {
    let mut p = Panel::new(
        title,
        if discrete { "real axis" } else { "real axis (1/s)" },
        if discrete {
            "imaginary axis"
        } else {
            "imaginary axis (1/s)"
        },
    );
    p.zero_axes = true;
    for (i, s) in sets.iter().enumerate() {
        let pre = if sets.len() > 1 {
            format!("{}: ", s.label)
        } else {
            String::new()
        };
        p.markers
            .push(Markers::new(format!("{pre}poles"), s.poles.clone(), Shape::Cross).color(i));
        if !s.zeros.is_empty() {
            p.markers
                .push(Markers::new(format!("{pre}zeros"), s.zeros.clone(), Shape::Circle).color(i));
        }
    }
    if discrete {
        let n = 200;
        let th: Vec<f64> = (0..=n)
            .map(|k| 2.0 * std::f64::consts::PI * k as f64 / n as f64)
            .collect();
        p.series.push(
            Series::new(
                "unit circle",
                th.iter().map(|t| t.cos()).collect(),
                th.iter().map(|t| t.sin()).collect(),
            )
            .color(GREY)
            .dashed()
            .width(1),
        );
    }
    p.equal_aspect = true;
    p.legend = Legend::UpperLeft;
    let mut f = Figure::single(p);
    f.panel_height = 520;
    f
}

/// Complex numbers as `(re, im)` points.
pub fn points(v: &[cefas_lti::C64]) -> Vec<(f64, f64)> {
    v.iter().map(|c| (c.re, c.im)).collect()
}
