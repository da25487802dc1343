//! A small plotting layer over [`plotters`]: line and point series on linear or log10 axes,
//! legends, axis labels with units, one or more panels, and the same figure written as SVG and
//! PNG.
//!
//! The text is drawn with the DejaVu Sans font embedded in the library
//! (`assets/DejaVuSans.ttf`, licence in `assets/LICENSE-DejaVu.txt`), registered once as the
//! `sans-serif` family: the `ab_glyph` backend of plotters has no access to system fonts.
//!
//! Points that an axis cannot show (non-finite values, or values `<= 0` on a log axis) break a
//! line into separate pieces, so a series may carry `NaN` separators on purpose (interval
//! markers, several short segments under one legend entry).

use std::path::{Path, PathBuf};
use std::sync::Once;

use plotters::coord::Shift;
use plotters::coord::combinators::LogCoord;
use plotters::coord::ranged1d::{
    AsRangedCoord, DefaultFormatting, KeyPointHint, Ranged, ValueFormatter,
};
use plotters::prelude::*;
use plotters::style::FontStyle;

/// The embedded font (DejaVu Sans, Bitstream Vera licence).
static FONT: &[u8] = include_bytes!("../../assets/DejaVuSans.ttf");

static REGISTER: Once = Once::new();

/// Registers the embedded font as `sans-serif` (once per process).
pub fn register_font() {
    REGISTER.call_once(|| {
        // The bytes are a valid TrueType font (checked by a unit test); a failure here would
        // only mean text is not drawn, never wrong numbers.
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT);
    });
}

/// Errors of the plotting layer.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum PlotError {
    /// The output folder or file could not be written.
    #[error("cannot write figure {path}: {message}")]
    Write {
        /// The file that failed.
        path: PathBuf,
        /// What the backend said.
        message: String,
    },
    /// A panel has no point that its axes can show.
    #[error("figure {figure}: panel '{panel}' has no drawable point")]
    Empty {
        /// The figure's file stem.
        figure: String,
        /// The panel title.
        panel: String,
    },
}

/// Axis scale.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Scale {
    /// Linear.
    Linear,
    /// Base-10 logarithmic (values `<= 0` are not drawn).
    Log,
}

/// One axis: label (with the unit), scale and an optional fixed range.
#[derive(Debug, Clone, PartialEq)]
pub struct Axis {
    /// Label, with the unit in brackets, e.g. `"x (m)"`.
    pub label: String,
    /// Scale.
    pub scale: Scale,
    /// Fixed range; `None` fits the data.
    pub range: Option<(f64, f64)>,
}

impl Axis {
    /// A linear axis fitted to the data.
    pub fn linear(label: impl Into<String>) -> Self {
        Self {
            label: label.into(),
            scale: Scale::Linear,
            range: None,
        }
    }

    /// A log10 axis fitted to the data.
    pub fn log(label: impl Into<String>) -> Self {
        Self {
            label: label.into(),
            scale: Scale::Log,
            range: None,
        }
    }

    /// The same axis with a fixed range.
    pub fn with_range(mut self, lo: f64, hi: f64) -> Self {
        self.range = Some((lo, hi));
        self
    }

    fn accepts(&self, v: f64) -> bool {
        v.is_finite() && (self.scale == Scale::Linear || v > 0.0)
    }
}

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Style {
    /// A solid line of the given width (px).
    Line(u32),
    /// A dashed line of the given width (px).
    Dashed(u32),
    /// Filled circles of the given radius (px).
    Points(u32),
    /// A solid line with circles at the points.
    LinePoints(u32),
}

/// A named series of `(x, y)` points.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Legend entry (empty: no legend entry).
    pub name: String,
    /// Abscissae.
    pub x: Vec<f64>,
    /// Ordinates (same length as `x`).
    pub y: Vec<f64>,
    /// Drawing style.
    pub style: Style,
    /// Colour index into the palette (wraps).
    pub colour: usize,
}

impl Series {
    /// A series from abscissae and ordinates (the shorter length is used).
    pub fn new(
        name: impl Into<String>,
        x: Vec<f64>,
        y: Vec<f64>,
        style: Style,
        colour: usize,
    ) -> Self {
        Self {
            name: name.into(),
            x,
            y,
            style,
            colour,
        }
    }
}

/// Where the legend sits.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LegendPos {
    /// Upper left corner.
    UpperLeft,
    /// Upper right corner.
    UpperRight,
    /// Lower left corner.
    LowerLeft,
    /// Lower right corner.
    LowerRight,
}

/// A horizontal or vertical reference line across the whole panel.
#[derive(Debug, Clone, PartialEq)]
pub struct RefLine {
    /// Legend entry.
    pub name: String,
    /// Position on the y axis (horizontal line) or x axis (vertical line).
    pub value: f64,
    /// True for a vertical line at `x = value`.
    pub vertical: bool,
    /// Colour index.
    pub colour: usize,
}

/// One chart: axes, series, reference lines and a legend.
#[derive(Debug, Clone, PartialEq)]
pub struct Panel {
    /// Panel title (may be empty).
    pub title: String,
    /// Horizontal axis.
    pub x: Axis,
    /// Vertical axis.
    pub y: Axis,
    /// Series, drawn in order.
    pub series: Vec<Series>,
    /// Reference lines, dashed, across the panel.
    pub lines: Vec<RefLine>,
    /// Legend position.
    pub legend: LegendPos,
}

impl Panel {
    /// An empty panel.
    pub fn new(title: impl Into<String>, x: Axis, y: Axis) -> Self {
        Self {
            title: title.into(),
            x,
            y,
            series: Vec::new(),
            lines: Vec::new(),
            legend: LegendPos::UpperRight,
        }
    }

    /// Adds a series.
    pub fn with(mut self, s: Series) -> Self {
        self.series.push(s);
        self
    }

    /// Adds a horizontal reference line at `y`.
    pub fn hline(mut self, name: impl Into<String>, y: f64, colour: usize) -> Self {
        self.lines.push(RefLine {
            name: name.into(),
            value: y,
            vertical: false,
            colour,
        });
        self
    }

    /// Adds a vertical reference line at `x`.
    pub fn vline(mut self, name: impl Into<String>, x: f64, colour: usize) -> Self {
        self.lines.push(RefLine {
            name: name.into(),
            value: x,
            vertical: true,
            colour,
        });
        self
    }

    /// Sets the legend position.
    pub fn legend_at(mut self, pos: LegendPos) -> Self {
        self.legend = pos;
        self
    }

    /// The data range of the panel on each axis (only points both axes can show, plus the
    /// reference lines); `None` when nothing is drawable.
    pub fn data_range(&self) -> Option<((f64, f64), (f64, f64))> {
        let mut xr = (f64::INFINITY, f64::NEG_INFINITY);
        let mut yr = (f64::INFINITY, f64::NEG_INFINITY);
        let mut any = false;
        for s in &self.series {
            for (&x, &y) in s.x.iter().zip(&s.y) {
                if self.x.accepts(x) && self.y.accepts(y) {
                    any = true;
                    xr = (xr.0.min(x), xr.1.max(x));
                    yr = (yr.0.min(y), yr.1.max(y));
                }
            }
        }
        if !any {
            return None;
        }
        for l in &self.lines {
            if l.vertical && self.x.accepts(l.value) {
                xr = (xr.0.min(l.value), xr.1.max(l.value));
            } else if !l.vertical && self.y.accepts(l.value) {
                yr = (yr.0.min(l.value), yr.1.max(l.value));
            }
        }
        Some((xr, yr))
    }
}

/// A figure: a title and panels on a grid, written as SVG and PNG of the same size.
#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    /// File stem (`fig05_envelopes` gives `fig05_envelopes.svg` and `.png`).
    pub stem: String,
    /// Title over the whole figure.
    pub title: String,
    /// Panels, row by row.
    pub panels: Vec<Panel>,
    /// Panels per row.
    pub cols: usize,
    /// Size in pixels (width, height).
    pub size: (u32, u32),
}

impl Figure {
    /// A one-panel figure of 1000 x 700 px.
    pub fn single(stem: impl Into<String>, title: impl Into<String>, panel: Panel) -> Self {
        Self {
            stem: stem.into(),
            title: title.into(),
            panels: vec![panel],
            cols: 1,
            size: (1000, 700),
        }
    }

    /// A figure of several panels, `cols` a row; the height grows with the rows.
    pub fn grid(
        stem: impl Into<String>,
        title: impl Into<String>,
        panels: Vec<Panel>,
        cols: usize,
    ) -> Self {
        let cols = cols.max(1);
        let rows = panels.len().div_ceil(cols).max(1) as u32;
        let height = if rows == 1 { 700 } else { 80 + 420 * rows };
        Self {
            stem: stem.into(),
            title: title.into(),
            panels,
            cols,
            size: (if cols == 1 { 1000 } else { 700 * cols as u32 }, height),
        }
    }

    /// Writes `<dir>/<stem>.svg` and `<dir>/<stem>.png`; returns both paths.
    pub fn save(&self, dir: &Path) -> Result<(PathBuf, PathBuf), PlotError> {
        register_font();
        for p in &self.panels {
            if p.data_range().is_none() {
                return Err(PlotError::Empty {
                    figure: self.stem.clone(),
                    panel: p.title.clone(),
                });
            }
        }
        std::fs::create_dir_all(dir).map_err(|e| PlotError::Write {
            path: dir.to_path_buf(),
            message: e.to_string(),
        })?;
        let svg = dir.join(format!("{}.svg", self.stem));
        let png = dir.join(format!("{}.png", self.stem));
        {
            let root = SVGBackend::new(&svg, self.size).into_drawing_area();
            self.draw(&root)
                .and_then(|_| root.present().map_err(|e| e.to_string()))
                .map_err(|message| PlotError::Write {
                    path: svg.clone(),
                    message,
                })?;
        }
        // Drawn into an RGB buffer and encoded by the png crate (plotters' own encoder would
        // pull in the whole `image` crate for one format).
        let (w, h) = self.size;
        let mut rgb = vec![0u8; w as usize * h as usize * 3];
        {
            let root = BitMapBackend::with_buffer(&mut rgb, self.size).into_drawing_area();
            self.draw(&root)
                .and_then(|_| root.present().map_err(|e| e.to_string()))
                .map_err(|message| PlotError::Write {
                    path: png.clone(),
                    message,
                })?;
        }
        write_png(&png, w, h, &rgb).map_err(|message| PlotError::Write {
            path: png.clone(),
            message,
        })?;
        Ok((svg, png))
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        root.fill(&WHITE).map_err(|e| e.to_string())?;
        let body = root
            .titled(&self.title, ("sans-serif", 28).into_font().color(&BLACK))
            .map_err(|e| e.to_string())?;
        let rows = self.panels.len().div_ceil(self.cols).max(1);
        let areas = body.split_evenly((rows, self.cols));
        for (panel, area) in self.panels.iter().zip(areas.iter()) {
            draw_panel_scaled(area, panel)?;
        }
        Ok(())
    }
}

/// The colour palette (Okabe-Ito, safe for colour-blind readers, plus black and grey).
pub const PALETTE: [RGBColor; 9] = [
    RGBColor(0, 114, 178),   // blue
    RGBColor(213, 94, 0),    // vermillion
    RGBColor(0, 158, 115),   // bluish green
    RGBColor(204, 121, 167), // reddish purple
    RGBColor(230, 159, 0),   // orange
    RGBColor(86, 180, 233),  // sky blue
    RGBColor(0, 0, 0),       // black
    RGBColor(120, 120, 120), // grey
    RGBColor(180, 150, 0),   // dark yellow
];

/// Writes an 8-bit RGB image as PNG.
fn write_png(path: &Path, w: u32, h: u32, rgb: &[u8]) -> Result<(), String> {
    let file = std::fs::File::create(path).map_err(|e| e.to_string())?;
    let mut enc = png::Encoder::new(std::io::BufWriter::new(file), w, h);
    enc.set_color(png::ColorType::Rgb);
    enc.set_depth(png::BitDepth::Eight);
    let mut writer = enc.write_header().map_err(|e| e.to_string())?;
    writer.write_image_data(rgb).map_err(|e| e.to_string())?;
    writer.finish().map_err(|e| e.to_string())
}

fn colour(i: usize) -> RGBColor {
    PALETTE[i % PALETTE.len()]
}

/// A tick label: plain decimals for moderate magnitudes, `1e-4` style otherwise.
pub fn tick_label(v: f64) -> String {
    if v == 0.0 {
        return "0".to_string();
    }
    let a = v.abs();
    if (1e-2..1e5).contains(&a) {
        let s = format!("{v:.4}");
        let s = s.trim_end_matches('0').trim_end_matches('.');
        if s == "-0" {
            "0".to_string()
        } else {
            s.to_string()
        }
    } else {
        let e = a.log10().floor() as i32;
        let m = v / 10f64.powi(e);
        if (m.abs() - 1.0).abs() < 1e-9 {
            format!("{}1e{e}", if v < 0.0 { "-" } else { "" })
        } else {
            let s = format!("{m:.2}");
            let s = s.trim_end_matches('0').trim_end_matches('.');
            format!("{s}e{e}")
        }
    }
}

fn padded(lo: f64, hi: f64, scale: Scale) -> (f64, f64) {
    match scale {
        Scale::Linear => {
            let span = hi - lo;
            let pad = if span > 0.0 {
                0.04 * span
            } else {
                lo.abs().max(1e-12) * 0.1
            };
            (lo - pad, hi + pad)
        }
        Scale::Log => {
            if hi > lo {
                (lo / 1.3, hi * 1.3)
            } else {
                (lo / 2.0, hi * 2.0)
            }
        }
    }
}

fn draw_panel_scaled<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    panel: &Panel,
) -> Result<(), String> {
    let ((x0, x1), (y0, y1)) = panel.data_range().ok_or("empty panel")?;
    let (x0, x1) = panel
        .x
        .range
        .unwrap_or_else(|| padded(x0, x1, panel.x.scale));
    let (y0, y1) = panel
        .y
        .range
        .unwrap_or_else(|| padded(y0, y1, panel.y.scale));
    match (panel.x.scale, panel.y.scale) {
        (Scale::Linear, Scale::Linear) => {
            draw_panel(area, panel, x0..x1, y0..y1, (x0, x1), (y0, y1))
        }
        (Scale::Log, Scale::Linear) => {
            draw_panel(area, panel, Log125::new(x0, x1), y0..y1, (x0, x1), (y0, y1))
        }
        (Scale::Linear, Scale::Log) => {
            draw_panel(area, panel, x0..x1, Log125::new(y0, y1), (x0, x1), (y0, y1))
        }
        (Scale::Log, Scale::Log) => draw_panel(
            area,
            panel,
            Log125::new(x0, x1),
            Log125::new(y0, y1),
            (x0, x1),
            (y0, y1),
        ),
    }
}

/// A log10 axis whose labelled (bold) ticks are 1-2-5 multiples when the range spans few
/// decades (plotters' own log axis labels decades only), and whose light grid lines are the
/// 1..9 multiples.
struct Log125 {
    inner: LogCoord<f64>,
    lo: f64,
    hi: f64,
}

impl Log125 {
    fn new(lo: f64, hi: f64) -> Self {
        Self {
            inner: (lo..hi).log_scale().into(),
            lo: lo.min(hi),
            hi: hi.max(lo),
        }
    }

    /// The values `m 10^k` inside the range for the mantissas `ms`, every `every` decades.
    fn ticks(&self, ms: &[f64], every: i32) -> Vec<f64> {
        let (k0, k1) = (
            self.lo.log10().floor() as i32,
            self.hi.log10().ceil() as i32,
        );
        let mut out = Vec::new();
        for k in k0..=k1 {
            if k.rem_euclid(every) != 0 {
                continue;
            }
            for m in ms {
                let v = m * 10f64.powi(k);
                if v >= self.lo * (1.0 - 1e-12) && v <= self.hi * (1.0 + 1e-12) {
                    out.push(v);
                }
            }
        }
        out
    }
}

impl Ranged for Log125 {
    type FormatOption = DefaultFormatting;
    type ValueType = f64;

    fn map(&self, value: &f64, limit: (i32, i32)) -> i32 {
        self.inner.map(value, limit)
    }

    fn key_points<Hint: KeyPointHint>(&self, hint: Hint) -> Vec<f64> {
        let max = hint.max_num_points().max(2);
        if hint.weight().allow_light_points() {
            let all = self.ticks(&[1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0], 1);
            if all.len() <= max {
                return all;
            }
        }
        for ms in [&[1.0, 2.0, 5.0][..], &[1.0, 3.0][..], &[1.0][..]] {
            let t = self.ticks(ms, 1);
            if t.len() <= max && t.len() >= 2 {
                return t;
            }
            if t.len() < 2 {
                continue;
            }
        }
        let mut every = 2;
        loop {
            let t = self.ticks(&[1.0], every);
            if t.len() <= max || every > 100 {
                return t;
            }
            every += 1;
        }
    }

    fn range(&self) -> std::ops::Range<f64> {
        self.inner.range()
    }
}

/// Splits a series into the runs of points both axes can show (and inside the range).
fn pieces(panel: &Panel, s: &Series) -> Vec<Vec<(f64, f64)>> {
    let mut out = Vec::new();
    let mut cur = Vec::new();
    for (&x, &y) in s.x.iter().zip(&s.y) {
        if panel.x.accepts(x) && panel.y.accepts(y) {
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

fn draw_panel<DB, X, Y>(
    area: &DrawingArea<DB, Shift>,
    panel: &Panel,
    xr: X,
    yr: Y,
    xlim: (f64, f64),
    ylim: (f64, f64),
) -> Result<(), String>
where
    DB: DrawingBackend,
    X: AsRangedCoord<Value = f64>,
    Y: AsRangedCoord<Value = f64>,
    X::CoordDescType: ValueFormatter<f64>,
    Y::CoordDescType: ValueFormatter<f64>,
{
    let e = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    let mut builder = ChartBuilder::on(area);
    builder
        .margin(14)
        .x_label_area_size(58)
        .y_label_area_size(92);
    if !panel.title.is_empty() {
        builder.caption(&panel.title, ("sans-serif", 22));
    }
    let mut chart = builder.build_cartesian_2d(xr, yr).map_err(e)?;
    let fmt = |v: &f64| tick_label(*v);
    chart
        .configure_mesh()
        .x_desc(panel.x.label.as_str())
        .y_desc(panel.y.label.as_str())
        .axis_desc_style(("sans-serif", 20))
        .label_style(("sans-serif", 16))
        .x_label_formatter(&fmt)
        .y_label_formatter(&fmt)
        .x_labels(8)
        .y_labels(8)
        .light_line_style(RGBColor(235, 235, 235))
        .bold_line_style(RGBColor(205, 205, 205))
        .draw()
        .map_err(e)?;

    let series_labelled = draw_series_pieces(&mut chart, panel)?;
    let lines_labelled = draw_reference_lines(&mut chart, panel, xlim, ylim)?;
    if series_labelled || lines_labelled {
        draw_legend(&mut chart, panel.legend)?;
    }
    Ok(())
}

/// Draws the panel's series, each split into the pieces both axes can show; true when one
/// has a legend entry.
fn draw_series_pieces<'a, DB, X, Y>(
    chart: &mut ChartContext<'a, DB, Cartesian2d<X, Y>>,
    panel: &Panel,
) -> Result<bool, String>
where
    DB: DrawingBackend + 'a,
    X: Ranged<ValueType = f64>,
    Y: Ranged<ValueType = f64>,
{
    let e = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    let mut labelled = false;
    for s in &panel.series {
        let c = colour(s.colour);
        let mut first = true;
        for piece in pieces(panel, s) {
            let name = if first && !s.name.is_empty() {
                Some(s.name.clone())
            } else {
                None
            };
            first = false;
            let anno = match s.style {
                Style::Line(w) => chart
                    .draw_series(LineSeries::new(piece, c.stroke_width(w)))
                    .map_err(e)?,
                Style::Dashed(w) => chart
                    .draw_series(DashedLineSeries::new(piece, 10, 6, c.stroke_width(w)))
                    .map_err(e)?,
                Style::Points(r) => chart
                    .draw_series(piece.into_iter().map(|p| Circle::new(p, r, c.filled())))
                    .map_err(e)?,
                Style::LinePoints(w) => {
                    chart
                        .draw_series(LineSeries::new(piece.clone(), c.stroke_width(w)))
                        .map_err(e)?;
                    chart
                        .draw_series(piece.into_iter().map(|p| Circle::new(p, w + 3, c.filled())))
                        .map_err(e)?
                }
            };
            if let Some(name) = name {
                labelled = true;
                let style = s.style;
                anno.label(name)
                    .legend(move |at| legend_element(c, style, at));
            }
        }
    }
    Ok(labelled)
}

/// Draws the panel's dashed reference lines across the axis limits; true when one has a
/// legend entry.
fn draw_reference_lines<'a, DB, X, Y>(
    chart: &mut ChartContext<'a, DB, Cartesian2d<X, Y>>,
    panel: &Panel,
    xlim: (f64, f64),
    ylim: (f64, f64),
) -> Result<bool, String>
where
    DB: DrawingBackend + 'a,
    X: Ranged<ValueType = f64>,
    Y: Ranged<ValueType = f64>,
{
    let e = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    let mut labelled = false;
    for l in &panel.lines {
        let c = colour(l.colour);
        let pts = if l.vertical {
            if !panel.x.accepts(l.value) {
                continue;
            }
            vec![(l.value, ylim.0), (l.value, ylim.1)]
        } else {
            if !panel.y.accepts(l.value) {
                continue;
            }
            vec![(xlim.0, l.value), (xlim.1, l.value)]
        };
        let anno = chart
            .draw_series(DashedLineSeries::new(pts, 8, 6, c.stroke_width(2)))
            .map_err(e)?;
        if !l.name.is_empty() {
            labelled = true;
            anno.label(l.name.clone())
                .legend(move |at| legend_element(c, Style::Dashed(2), at));
        }
    }
    Ok(labelled)
}

/// Draws the legend box at `legend`.
fn draw_legend<'a, DB, X, Y>(
    chart: &mut ChartContext<'a, DB, Cartesian2d<X, Y>>,
    legend: LegendPos,
) -> Result<(), String>
where
    DB: DrawingBackend + 'a,
    X: Ranged<ValueType = f64>,
    Y: Ranged<ValueType = f64>,
{
    let e = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    let pos = match legend {
        LegendPos::UpperLeft => SeriesLabelPosition::UpperLeft,
        LegendPos::UpperRight => SeriesLabelPosition::UpperRight,
        LegendPos::LowerLeft => SeriesLabelPosition::LowerLeft,
        LegendPos::LowerRight => SeriesLabelPosition::LowerRight,
    };
    chart
        .configure_series_labels()
        .position(pos)
        .label_font(("sans-serif", 17))
        .background_style(WHITE.mix(0.85))
        .border_style(RGBColor(150, 150, 150))
        .margin(10)
        .draw()
        .map_err(e)?;
    Ok(())
}

/// The legend entry of a style at `at`: a line in two pieces (a gap for a dashed style) and
/// a circle (points), 24 pixels wide.
fn legend_element<'a, DB: DrawingBackend + 'a>(
    c: RGBColor,
    style: Style,
    at: (i32, i32),
) -> impl IntoDynElement<'a, DB, (i32, i32)> {
    let (ls, gap, cs, r) = legend_glyph(c, style);
    EmptyElement::at(at)
        + PathElement::new(vec![(0, 0), (12 - gap / 2, 0)], ls)
        + PathElement::new(vec![(12 + gap / 2, 0), (24, 0)], ls)
        + Circle::new((12, 0), r, cs)
}

/// The legend glyph of a style: the shape styles and sizes of two path pieces and a
/// circle (some transparent), so that every style draws as the same element type.
fn legend_glyph(c: RGBColor, style: Style) -> (ShapeStyle, i32, ShapeStyle, u32) {
    let none = c.mix(0.0);
    let (gap, w, r, line) = match style {
        Style::Line(w) => (0, w, 0, true),
        Style::Dashed(w) => (6, w, 0, true),
        Style::Points(r) => (0, 1, r.max(3), false),
        Style::LinePoints(w) => (0, w, w + 3, true),
    };
    let ls = if line {
        c.stroke_width(w)
    } else {
        none.stroke_width(1)
    };
    let cs = if r > 0 { c.filled() } else { none.filled() };
    (ls, gap, cs, r)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tmp(name: &str) -> PathBuf {
        let d =
            std::env::temp_dir().join(format!("tyre-contact-plot-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        d
    }

    #[test]
    fn embedded_font_parses() {
        assert!(FONT.len() > 100_000);
        assert!(plotters::style::register_font("test-font", FontStyle::Normal, FONT).is_ok());
    }

    #[test]
    fn tick_labels() {
        assert_eq!(tick_label(0.0), "0");
        assert_eq!(tick_label(0.25), "0.25");
        assert_eq!(tick_label(2.0), "2");
        assert_eq!(tick_label(1e-4), "1e-4");
        assert_eq!(tick_label(2.5e5), "2.5e5");
        assert_eq!(tick_label(-3e-6), "-3e-6");
    }

    #[test]
    fn log_axis_drops_non_positive_and_breaks_lines() {
        let p = Panel::new("t", Axis::log("x (m)"), Axis::linear("y (m)")).with(Series::new(
            "s",
            vec![1.0, 2.0, 0.0, 4.0, f64::NAN, 6.0],
            vec![1.0; 6],
            Style::Line(2),
            0,
        ));
        let pc = pieces(&p, &p.series[0]);
        assert_eq!(pc.len(), 3);
        assert_eq!(pc[0], vec![(1.0, 1.0), (2.0, 1.0)]);
        assert_eq!(p.data_range(), Some(((1.0, 6.0), (1.0, 1.0))));
    }

    #[test]
    fn writes_svg_and_png_with_text() {
        let dir = tmp("write");
        let x: Vec<f64> = (1..=50).map(|i| i as f64 * 1e-5).collect();
        let y: Vec<f64> = x.iter().map(|v| 1e12 * v * v).collect();
        let lin = Panel::new("linear", Axis::linear("x (m)"), Axis::linear("y (Pa)"))
            .with(Series::new(
                "quadratic",
                x.clone(),
                y.clone(),
                Style::Line(2),
                0,
            ))
            .hline("level", 1e3, 1);
        let log = Panel::new("log", Axis::log("x (m)"), Axis::log("y (Pa)"))
            .with(Series::new("points", x, y, Style::Points(3), 2))
            .legend_at(LegendPos::LowerRight);
        let fig = Figure::grid("test_fig", "A test figure", vec![lin, log], 2);
        let (svg, png) = fig.save(&dir).unwrap();
        let svg_text = std::fs::read_to_string(&svg).unwrap();
        assert!(svg_text.contains("A test figure"));
        assert!(svg_text.contains("quadratic"));
        assert!(svg_text.contains("y (Pa)"));
        let png_len = std::fs::metadata(&png).unwrap().len();
        assert!(png_len > 20_000, "png only {png_len} bytes");
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn empty_panel_is_an_error() {
        let p = Panel::new("none", Axis::log("x (m)"), Axis::log("y (m)")).with(Series::new(
            "neg",
            vec![-1.0],
            vec![1.0],
            Style::Line(1),
            0,
        ));
        let e = Figure::single("e", "e", p).save(&tmp("empty")).unwrap_err();
        assert!(matches!(e, PlotError::Empty { .. }));
    }
}
