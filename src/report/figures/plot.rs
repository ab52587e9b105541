//! Drawing: line charts (one or more panels, a shared legend on the right) and impact
//! snapshots, each written as PNG and SVG from the same description.

use plotters::coord::ranged1d::ValueFormatter;
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::{Path, PathBuf};

/// How a series' points are joined.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Line {
    Solid,
    Dashed,
}

/// Marker drawn at each point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Marker {
    None,
    Circle,
    OpenCircle,
    Triangle,
    Square,
    Diamond,
}

#[derive(Debug, Clone)]
pub struct Series {
    /// Legend text; `None`: not in the legend. Equal labels appear once.
    pub label: Option<String>,
    pub points: Vec<(f64, f64)>,
    pub color: RGBColor,
    pub line: Line,
    pub width: u32,
    pub marker: Marker,
}

impl Series {
    pub fn new(label: impl Into<String>, points: Vec<(f64, f64)>, color: RGBColor) -> Self {
        Series { label: Some(label.into()), points, color, line: Line::Solid, width: 2, marker: Marker::Circle }
    }
    pub fn line(mut self, l: Line) -> Self {
        self.line = l;
        self
    }
    pub fn marker(mut self, m: Marker) -> Self {
        self.marker = m;
        self
    }
    pub fn width(mut self, w: u32) -> Self {
        self.width = w;
        self
    }
    pub fn unlabelled(mut self) -> Self {
        self.label = None;
        self
    }
}

#[derive(Debug, Clone)]
pub struct Panel {
    pub title: Option<String>,
    pub x_label: String,
    pub y_label: String,
    pub x_range: (f64, f64),
    pub y_range: (f64, f64),
    pub log_y: bool,
    pub series: Vec<Series>,
}

#[derive(Debug, Clone)]
pub struct LineFigure {
    pub title: String,
    /// Data source lines, printed small under the title.
    pub source: Vec<String>,
    pub panels: Vec<Panel>,
    pub width: u32,
    pub height: u32,
    /// Extra legend lines (text only) under the series entries.
    pub legend_notes: Vec<String>,
}

/// A picture that can be drawn onto any backend.
pub trait Figure {
    fn size(&self) -> (u32, u32);
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), PlotError>
    where
        DB::ErrorType: 'static;
}

/// Why a figure could not be drawn or written.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    /// plotters could not draw an element (the backend's own error, boxed: the drawing code is
    /// generic over the backend).
    #[error(transparent)]
    Draw(Box<dyn std::error::Error + Send + Sync>),
    /// Drawing or writing one of the two files failed.
    #[error("{}: {source}", path.display())]
    File { path: PathBuf, source: Box<PlotError> },
    #[error("{}: {source}", path.display())]
    Stat { path: PathBuf, source: std::io::Error },
    #[error("{}: written empty", path.display())]
    Empty { path: PathBuf },
}

fn err<E: std::error::Error + Send + Sync + 'static>(e: E) -> PlotError {
    PlotError::Draw(Box::new(e))
}

/// Write `base.png` and `base.svg`; returns both paths.
pub fn write_both<F: Figure>(fig: &F, base: &Path) -> Result<Vec<PathBuf>, PlotError> {
    let (w, h) = fig.size();
    let png = base.with_extension("png");
    let svg = base.with_extension("svg");
    let at = |path: &Path| {
        let path = path.to_path_buf();
        move |e: PlotError| PlotError::File { path, source: Box::new(e) }
    };
    {
        let root = BitMapBackend::new(&png, (w, h)).into_drawing_area();
        fig.draw(&root).map_err(at(&png))?;
        root.present().map_err(err).map_err(at(&png))?;
    }
    {
        let root = SVGBackend::new(&svg, (w, h)).into_drawing_area();
        fig.draw(&root).map_err(at(&svg))?;
        root.present().map_err(err).map_err(at(&svg))?;
    }
    for p in [&png, &svg] {
        let len = std::fs::metadata(p).map_err(|source| PlotError::Stat { path: p.clone(), source })?.len();
        if len == 0 {
            return Err(PlotError::Empty { path: p.clone() });
        }
    }
    Ok(vec![png, svg])
}

pub const FONT: &str = "sans-serif";
pub const GREY: RGBColor = RGBColor(90, 90, 90);

/// Title and source lines at the top; returns the area below them.
pub fn draw_header<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    source: &[String],
) -> Result<DrawingArea<DB, Shift>, PlotError>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE).map_err(err)?;
    let h = 40 + 18 * source.len() as u32;
    let (top, rest) = root.split_vertically(h);
    top.draw(&Text::new(title.to_string(), (16, 8), (FONT, 24).into_font().color(&BLACK))).map_err(err)?;
    for (i, s) in source.iter().enumerate() {
        top.draw(&Text::new(s.clone(), (16, 38 + 18 * i as i32), (FONT, 14).into_font().color(&GREY))).map_err(err)?;
    }
    Ok(rest)
}

fn style(c: RGBColor, w: u32) -> ShapeStyle {
    ShapeStyle { color: c.to_rgba(), filled: false, stroke_width: w }
}

/// One marker at a backend pixel (for legends).
fn marker_at<DB: DrawingBackend>(
    a: &DrawingArea<DB, Shift>,
    m: Marker,
    c: RGBColor,
    p: (i32, i32),
) -> Result<(), PlotError>
where
    DB::ErrorType: 'static,
{
    let fill = ShapeStyle { color: c.to_rgba(), filled: true, stroke_width: 1 };
    let line = style(c, 2);
    match m {
        Marker::None => Ok(()),
        Marker::Circle => a.draw(&Circle::new(p, 4, fill)).map_err(err),
        Marker::OpenCircle => a.draw(&Circle::new(p, 4, line)).map_err(err),
        Marker::Square => a.draw(&Rectangle::new([(p.0 - 4, p.1 - 4), (p.0 + 4, p.1 + 4)], fill)).map_err(err),
        Marker::Triangle => a.draw(&TriangleMarker::new(p, 5, fill)).map_err(err),
        Marker::Diamond => a
            .draw(&Polygon::new(vec![(p.0, p.1 - 5), (p.0 + 5, p.1), (p.0, p.1 + 5), (p.0 - 5, p.1)], fill))
            .map_err(err),
    }
}

fn draw_panel<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, p: &Panel) -> Result<(), PlotError>
where
    DB::ErrorType: 'static,
{
    let mut b = ChartBuilder::on(area);
    b.margin(12).x_label_area_size(48).y_label_area_size(78);
    if let Some(t) = &p.title {
        b.caption(t.clone(), (FONT, 18));
    }
    let x = p.x_range.0..p.x_range.1;
    if p.log_y {
        let chart = b.build_cartesian_2d(x, (p.y_range.0..p.y_range.1).log_scale()).map_err(err)?;
        fill_panel(chart, p, &|v: &f64| format!("{v:.0e}"))
    } else {
        let chart = b.build_cartesian_2d(x, p.y_range.0..p.y_range.1).map_err(err)?;
        fill_panel(chart, p, &|v: &f64| trim(*v))
    }
}

/// Tick label without trailing zeros ("0.25", "1", "20").
fn trim(v: f64) -> String {
    let s = format!("{v:.3}");
    let s = s.trim_end_matches('0').trim_end_matches('.').to_string();
    if s == "-0" {
        "0".into()
    } else {
        s
    }
}

fn fill_panel<DB: DrawingBackend, Y>(
    mut chart: ChartContext<'_, DB, Cartesian2d<RangedCoordf64, Y>>,
    p: &Panel,
    y_fmt: &dyn Fn(&f64) -> String,
) -> Result<(), PlotError>
where
    DB::ErrorType: 'static,
    Y: Ranged<ValueType = f64> + ValueFormatter<f64>,
{
    chart
        .configure_mesh()
        .x_desc(p.x_label.clone())
        .y_desc(p.y_label.clone())
        .axis_desc_style((FONT, 17))
        .label_style((FONT, 14))
        .x_label_formatter(&|v: &f64| trim(*v))
        .y_label_formatter(y_fmt)
        .light_line_style(RGBColor(235, 235, 235))
        .bold_line_style(RGBColor(210, 210, 210))
        .draw()
        .map_err(err)?;
    for s in &p.series {
        let pts: Vec<(f64, f64)> = s
            .points
            .iter()
            .copied()
            .filter(|&(x, y)| x.is_finite() && y.is_finite() && (!p.log_y || y > 0.0))
            .collect();
        let st = style(s.color, s.width);
        match s.line {
            Line::Solid => {
                chart.draw_series(LineSeries::new(pts.clone(), st)).map_err(err)?;
            }
            Line::Dashed => {
                chart.draw_series(DashedLineSeries::new(pts.clone(), 9, 6, st)).map_err(err)?;
            }
        }
        let fill = ShapeStyle { color: s.color.to_rgba(), filled: true, stroke_width: 1 };
        let open = style(s.color, 2);
        match s.marker {
            Marker::None => {}
            Marker::Circle => {
                chart.draw_series(pts.iter().map(|&q| Circle::new(q, 4, fill))).map_err(err)?;
            }
            Marker::OpenCircle => {
                chart.draw_series(pts.iter().map(|&q| Circle::new(q, 4, open))).map_err(err)?;
            }
            Marker::Triangle => {
                chart.draw_series(pts.iter().map(|&q| TriangleMarker::new(q, 5, fill))).map_err(err)?;
            }
            Marker::Square => {
                chart
                    .draw_series(pts.iter().map(|&q| EmptyElement::at(q) + Rectangle::new([(-4, -4), (4, 4)], fill)))
                    .map_err(err)?;
            }
            Marker::Diamond => {
                chart
                    .draw_series(
                        pts.iter()
                            .map(|&q| EmptyElement::at(q) + Polygon::new(vec![(0, -5), (5, 0), (0, 5), (-5, 0)], fill)),
                    )
                    .map_err(err)?;
            }
        }
    }
    Ok(())
}

/// Legend entries (label, a series to copy the look from), first occurrence of each label.
fn legend_entries(panels: &[Panel]) -> Vec<(String, Series)> {
    let mut out: Vec<(String, Series)> = Vec::new();
    for p in panels {
        for s in &p.series {
            if let Some(l) = &s.label {
                if !out.iter().any(|(o, _)| o == l) {
                    out.push((l.clone(), s.clone()));
                }
            }
        }
    }
    out
}

pub fn draw_legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    entries: &[(String, Series)],
    notes: &[String],
) -> Result<(), PlotError>
where
    DB::ErrorType: 'static,
{
    let mut y = 30;
    for (label, s) in entries {
        let st = style(s.color, s.width);
        match s.line {
            Line::Solid => area.draw(&PathElement::new(vec![(8, y), (48, y)], st)).map_err(err)?,
            Line::Dashed => {
                area.draw(&PathElement::new(vec![(8, y), (20, y)], st)).map_err(err)?;
                area.draw(&PathElement::new(vec![(28, y), (48, y)], st)).map_err(err)?;
            }
        }
        marker_at(area, s.marker, s.color, (28, y))?;
        area.draw(&Text::new(label.clone(), (56, y - 8), (FONT, 15).into_font().color(&BLACK))).map_err(err)?;
        y += 24;
    }
    y += 8;
    for n in notes {
        area.draw(&Text::new(n.clone(), (8, y - 8), (FONT, 13).into_font().color(&GREY))).map_err(err)?;
        y += 18;
    }
    Ok(())
}

pub const LEGEND_WIDTH: u32 = 250;

/// The legend's width: [`LEGEND_WIDTH`], or wider where a label or note needs it (measured
/// with the font it is drawn in), never more than half the figure.
fn legend_width<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    entries: &[(String, Series)],
    notes: &[String],
) -> u32 {
    let (w, _) = area.dim_in_pixel();
    let text =
        |t: &str, size: u32| area.estimate_text_size(t, &(FONT, size).into_font().into()).map_or(0, |(tw, _)| tw);
    let labels = entries.iter().map(|(l, _)| 56 + text(l, 15) + 12);
    let lines = notes.iter().map(|n| 8 + text(n, 13) + 12);
    labels.chain(lines).fold(LEGEND_WIDTH, u32::max).min(w / 2)
}

impl Figure for LineFigure {
    fn size(&self) -> (u32, u32) {
        (self.width, self.height)
    }
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), PlotError>
    where
        DB::ErrorType: 'static,
    {
        let rest = draw_header(root, &self.title, &self.source)?;
        let (w, _) = rest.dim_in_pixel();
        let entries = legend_entries(&self.panels);
        let (plots, legend) =
            rest.split_horizontally(w.saturating_sub(legend_width(&rest, &entries, &self.legend_notes)));
        // One row of up to 5 panels; more wrap onto further rows.
        let n = self.panels.len().max(1);
        let rows = n.div_ceil(5);
        let areas = plots.split_evenly((rows, n.div_ceil(rows)));
        for (a, p) in areas.iter().zip(&self.panels) {
            draw_panel(a, p)?;
        }
        draw_legend(&legend, &entries, &self.legend_notes)
    }
}

/// Colour of an impact speed, the same in every figure: a fixed piecewise-linear ramp
/// through distinct hues at the speeds the figures use (violet at 1 m/s to dark red at
/// 20 m/s); speeds in between get the blend of their neighbours.
pub fn speed_color(v: f64) -> RGBColor {
    const RAMP: &[(f64, (u8, u8, u8))] = &[
        (0.0, (60, 0, 110)),
        (1.0, (120, 40, 180)),
        (2.0, (70, 70, 210)),
        (3.0, (30, 110, 230)),
        (4.0, (0, 150, 210)),
        (5.0, (0, 165, 165)),
        (7.0, (40, 160, 50)),
        (10.0, (170, 150, 0)),
        (15.0, (240, 120, 0)),
        (19.0, (225, 40, 40)),
        (20.0, (140, 0, 30)),
    ];
    let v = v.clamp(RAMP[0].0, RAMP[RAMP.len() - 1].0);
    for w in RAMP.windows(2) {
        let ((a, ca), (b, cb)) = (w[0], w[1]);
        if v <= b {
            let t = if b > a { (v - a) / (b - a) } else { 0.0 };
            let mix = |x: u8, y: u8| (x as f64 + t * (y as f64 - x as f64)).round() as u8;
            return RGBColor(mix(ca.0, cb.0), mix(ca.1, cb.1), mix(ca.2, cb.2));
        }
    }
    let c = RAMP[RAMP.len() - 1].1;
    RGBColor(c.0, c.1, c.2)
}

/// Colour of a spin w_y relative to the largest |w| plotted: blue negative, black zero,
/// red positive, paler for smaller magnitudes.
pub fn spin_color(w: f64, w_max: f64) -> RGBColor {
    if w == 0.0 || w_max <= 0.0 {
        return RGBColor(0, 0, 0);
    }
    let t = (w.abs() / w_max).clamp(0.0, 1.0);
    let light = 0.70 - 0.30 * t;
    if w < 0.0 {
        hsl(220.0, 0.85, light)
    } else {
        hsl(5.0, 0.85, light)
    }
}

fn hsl(h: f64, s: f64, l: f64) -> RGBColor {
    let c = (1.0 - (2.0 * l - 1.0).abs()) * s;
    let hp = (h / 60.0) % 6.0;
    let x = c * (1.0 - (hp % 2.0 - 1.0).abs());
    let (r, g, b) = match hp as u32 {
        0 => (c, x, 0.0),
        1 => (x, c, 0.0),
        2 => (0.0, c, x),
        3 => (0.0, x, c),
        4 => (x, 0.0, c),
        _ => (c, 0.0, x),
    };
    let m = l - c / 2.0;
    let u = |v: f64| ((v + m) * 255.0).round().clamp(0.0, 255.0) as u8;
    RGBColor(u(r), u(g), u(b))
}

// ---------------------------------------------------------------------------------------
// Snapshots of one impact (x–z projection)

/// One API in one panel: position [m] (x, y, z), and its class.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ApiClass {
    SouthAttached,
    NorthAttached,
    SouthSeparated,
    NorthSeparated,
}

impl ApiClass {
    pub fn color(self) -> RGBColor {
        match self {
            ApiClass::SouthAttached => RGBColor(140, 175, 230),
            ApiClass::NorthAttached => RGBColor(200, 200, 200),
            ApiClass::SouthSeparated => RGBColor(20, 60, 200),
            ApiClass::NorthSeparated => RGBColor(220, 80, 0),
        }
    }
    pub fn label(self) -> &'static str {
        match self {
            ApiClass::SouthAttached => "south API, on carrier",
            ApiClass::NorthAttached => "north API, on carrier",
            ApiClass::SouthSeparated => "south API, separated",
            ApiClass::NorthSeparated => "north API, separated",
        }
    }
}

#[derive(Debug, Clone)]
pub struct SnapPanel {
    pub title: String,
    /// Carrier centre (x, y, z) [m] and radius [m].
    pub carrier: ([f64; 3], f64),
    /// APIs: (position, radius, class, captured by the wall).
    pub apis: Vec<([f64; 3], f64, ApiClass, bool)>,
    /// Carrier velocity (x, z) [m/s], drawn as an arrow.
    pub carrier_velocity: (f64, f64),
}

#[derive(Debug, Clone)]
pub struct SnapshotFigure {
    pub title: String,
    pub source: Vec<String>,
    pub panels: Vec<SnapPanel>,
    /// Half-width of each panel's window around the carrier, [m].
    pub half_width_m: f64,
    pub legend_notes: Vec<String>,
}

impl Figure for SnapshotFigure {
    fn size(&self) -> (u32, u32) {
        (1700, 480)
    }
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), PlotError>
    where
        DB::ErrorType: 'static,
    {
        let rest = draw_header(root, &self.title, &self.source)?;
        let (w, _) = rest.dim_in_pixel();
        let (plots, legend) = rest.split_horizontally(w.saturating_sub(LEGEND_WIDTH));
        let n = self.panels.len().max(1);
        let areas = plots.split_evenly((1, n));
        let um = 1e6;
        for (a, p) in areas.iter().zip(&self.panels) {
            let (c, rc) = p.carrier;
            let hw = self.half_width_m;
            let (cap, body) = a.split_vertically(26);
            cap.draw(&Text::new(p.title.clone(), (8, 4), (FONT, 15).into_font().color(&BLACK))).map_err(err)?;
            // Equal scales on x and z: the plotting area is the body less the margins and
            // the label areas; the z window follows from its aspect ratio.
            const MARGIN: u32 = 8;
            const XLAB: u32 = 40;
            const YLAB: u32 = 50;
            let (bw, bh) = body.dim_in_pixel();
            let pw = bw.saturating_sub(2 * MARGIN + YLAB).max(1) as f64;
            let ph = bh.saturating_sub(2 * MARGIN + XLAB).max(1) as f64;
            let (x0, x1) = ((c[0] - hw) * um, (c[0] + hw) * um);
            let z_span = (x1 - x0) * ph / pw;
            let z_lo = -0.06 * z_span;
            let (z0, z1) = (z_lo, z_lo + z_span);
            let mut chart = ChartBuilder::on(&body)
                .margin(MARGIN)
                .x_label_area_size(XLAB)
                .y_label_area_size(YLAB)
                .build_cartesian_2d(x0..x1, z0..z1)
                .map_err(err)?;
            chart
                .configure_mesh()
                .disable_mesh()
                .x_desc("x [µm]")
                .y_desc("z [µm]")
                .axis_desc_style((FONT, 15))
                .label_style((FONT, 12))
                .x_label_formatter(&|v: &f64| format!("{v:.0}"))
                .y_label_formatter(&|v: &f64| format!("{v:.0}"))
                .draw()
                .map_err(err)?;
            // Pixels per µm (x and z scales are equal by construction only approximately).
            let (px0, _) = chart.backend_coord(&(x0, 0.0));
            let (px1, _) = chart.backend_coord(&(x1, 0.0));
            let ppu = (px1 - px0) as f64 / (x1 - x0);
            let wall = ShapeStyle { color: RGBColor(60, 60, 60).to_rgba(), filled: true, stroke_width: 1 };
            chart.draw_series(std::iter::once(Rectangle::new([(x0, z0), (x1, 0.0)], wall))).map_err(err)?;
            let api_px = |r: f64| ((r * um * ppu).round() as i32).max(2);
            let draw_apis = |chart: &mut ChartContext<'_, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>,
                             behind: bool|
             -> Result<(), PlotError> {
                let mut list: Vec<_> = p.apis.iter().filter(|a| (a.0[1] > c[1]) == behind).collect();
                // Far ones first (painter's order along −y: the viewer looks along +y).
                list.sort_by(|a, b| b.0[1].partial_cmp(&a.0[1]).unwrap_or(std::cmp::Ordering::Equal));
                for (pos, r, class, captured) in list {
                    let col = class.color();
                    let fill = ShapeStyle { color: col.to_rgba(), filled: true, stroke_width: 1 };
                    let edge = style(
                        if *captured { RGBColor(0, 0, 0) } else { RGBColor(70, 70, 70) },
                        if *captured { 2 } else { 1 },
                    );
                    let q = (pos[0] * um, pos[2] * um);
                    chart.draw_series(std::iter::once(Circle::new(q, api_px(*r), fill))).map_err(err)?;
                    chart.draw_series(std::iter::once(Circle::new(q, api_px(*r), edge))).map_err(err)?;
                }
                Ok(())
            };
            draw_apis(&mut chart, true)?;
            let carrier_fill = ShapeStyle { color: RGBColor(245, 225, 170).to_rgba(), filled: true, stroke_width: 1 };
            let cq = (c[0] * um, c[2] * um);
            let rc_px = (rc * um * ppu).round() as i32;
            chart.draw_series(std::iter::once(Circle::new(cq, rc_px, carrier_fill))).map_err(err)?;
            chart
                .draw_series(std::iter::once(Circle::new(cq, rc_px, style(RGBColor(120, 100, 40), 1))))
                .map_err(err)?;
            draw_apis(&mut chart, false)?;
            // Carrier velocity arrow: length 0.6 R_c per impact speed unit is not meaningful;
            // draw it as a direction with length ∝ |v| / |v0| (v0 the first panel's speed).
            let (vx, vz) = p.carrier_velocity;
            let sp = (vx * vx + vz * vz).sqrt();
            if sp > 0.0 {
                let len = 0.6 * rc * um * (sp / self.reference_speed()).min(1.5);
                let tip = (cq.0 + len * vx / sp, cq.1 + len * vz / sp);
                chart
                    .draw_series(std::iter::once(PathElement::new(vec![cq, tip], style(RGBColor(0, 0, 0), 3))))
                    .map_err(err)?;
                chart
                    .draw_series(std::iter::once(Circle::new(
                        tip,
                        4,
                        ShapeStyle { color: BLACK.to_rgba(), filled: true, stroke_width: 1 },
                    )))
                    .map_err(err)?;
            }
        }
        // Legend.
        let mut y = 30;
        for class in
            [ApiClass::SouthAttached, ApiClass::NorthAttached, ApiClass::SouthSeparated, ApiClass::NorthSeparated]
        {
            let col = class.color();
            legend
                .draw(&Circle::new((20, y), 6, ShapeStyle { color: col.to_rgba(), filled: true, stroke_width: 1 }))
                .map_err(err)?;
            legend.draw(&Circle::new((20, y), 6, style(RGBColor(70, 70, 70), 1))).map_err(err)?;
            legend
                .draw(&Text::new(class.label().to_string(), (36, y - 8), (FONT, 15).into_font().color(&BLACK)))
                .map_err(err)?;
            y += 24;
        }
        legend.draw(&PathElement::new(vec![(10, y), (34, y)], style(BLACK, 3))).map_err(err)?;
        legend
            .draw(&Text::new("carrier velocity".to_string(), (36, y - 8), (FONT, 15).into_font().color(&BLACK)))
            .map_err(err)?;
        y += 32;
        for n in &self.legend_notes {
            legend.draw(&Text::new(n.clone(), (8, y - 8), (FONT, 13).into_font().color(&GREY))).map_err(err)?;
            y += 18;
        }
        Ok(())
    }
}

impl SnapshotFigure {
    fn reference_speed(&self) -> f64 {
        self.panels
            .first()
            .map(|p| (p.carrier_velocity.0.powi(2) + p.carrier_velocity.1.powi(2)).sqrt())
            .filter(|v| *v > 0.0)
            .unwrap_or(1.0)
    }
}
