//! Figures of the paper made from our tables and DEM runs (PNG and SVG).
//!
//! [`make_figures`] reads the shipped tables (`table1-elastic.json`, `table1-sticky.json`,
//! `tong2015-elastic.json` in [`FigureOptions::tables_dir`]), runs the few DEM impacts the
//! energy and snapshot figures need, and writes `NAME.png` and `NAME.svg` for each name of
//! [`FIGURE_NAMES`] into [`FigureOptions::out_dir`]. Every figure names its data source (the
//! table file and the command that made it, or the DEM command) under its title; a table made
//! by the synthetic generator is labelled SYNTHETIC. Points are plotted at the table's grid
//! nodes only (no interpolation); the boundary rows (speed 0, angle 0), which hold η = 0 by
//! definition rather than DEM results, are left out. `docs/figures.md` shows the figures.

pub(crate) mod plot;

use crate::dem::{simulate, simulate_with_dump, DemError, ImpactConfig, Outcome, Snapshot, WallKind};
use crate::model::closed_form::ClosedForm;
use crate::model::table::synthetic::SYNTHETIC_GENERATOR;
use crate::model::table::{reading_of, Table, TableError};
use crate::params::{ParamError, ParamSet};
use crate::physics::adhesion::Bradley;
pub use plot::PlotError;
use plot::{speed_color, spin_color, ApiClass, Line, LineFigure, Marker, Panel, Series, SnapPanel, SnapshotFigure};
use std::path::PathBuf;

/// Why the figures could not be made.
#[derive(Debug, thiserror::Error)]
pub enum FigureError {
    #[error("unknown figure `{0}` (known: {known})", known = FIGURE_NAMES.join(", "))]
    UnknownName(String),
    #[error("figure `{0}` has no drawing code")]
    NoDrawingCode(String),
    #[error("{}: {source}", path.display())]
    OutDir { path: PathBuf, source: std::io::Error },
    /// A table the figure is drawn from cannot be loaded.
    #[error("cannot draw without {}: {source}", path.display())]
    Table { path: PathBuf, source: Box<TableError> },
    /// A sized table of the diameter figure cannot be loaded.
    #[error("cannot draw {}: {source}", super::figures_sizes::NAME)]
    SizedTable { source: Box<TableError> },
    /// The diameter figure's speed, angle or w_y = 0 is not a node of a slice.
    #[error("no node at {0}")]
    NoNode(f64),
    #[error("outside the grid")]
    OutsideGrid,
    #[error("closed form for the parameters of {table:?}: {source}")]
    ClosedForm { table: Option<PathBuf>, source: ParamError },
    /// A DEM run a figure needs failed (`what`: which run).
    #[error("DEM run for {what}: {source}")]
    Dem { what: String, source: DemError },
    #[error("fig16: no positive energy change in the DEM runs")]
    NoEnergyChange,
    #[error("fig02: the DEM run produced no snapshot")]
    NoSnapshot,
    #[error(transparent)]
    Plot(#[from] PlotError),
}

/// What to draw and where.
#[derive(Debug, Clone)]
pub struct FigureOptions {
    /// Directory holding `table1-elastic.json`, `table1-sticky.json`, `tong2015-elastic.json`.
    pub tables_dir: PathBuf,
    /// Where `NAME.png` and `NAME.svg` are written (created if missing).
    pub out_dir: PathBuf,
    /// Only these figures (names from [`FIGURE_NAMES`]); `None`: all.
    pub only: Option<Vec<String>>,
    /// Fewer DEM runs (3 speeds in fig16, a shorter snapshot run), for tests.
    pub quick: bool,
}

/// Every figure [`make_figures`] can draw, in the order it draws them.
pub const FIGURE_NAMES: &[&str] = &[
    "fig02-snapshot",
    "fig03-eta-vs-angle",
    "fig04-spin-5ms",
    "fig07-elastic-vs-sticky",
    "fig13-closed-form-vs-dem",
    "fig14-north-south",
    "fig16-energy-vs-speed",
    "tong2015-eta-vs-angle",
    "restitution-vs-angle",
    super::figures_sizes::NAME,
];

/// Table files read from [`FigureOptions::tables_dir`].
pub const TABLE1_ELASTIC: &str = "table1-elastic.json";
pub const TABLE1_STICKY: &str = "table1-sticky.json";
pub const TONG2015_ELASTIC: &str = "tong2015-elastic.json";

/// Speeds drawn in η-against-angle figures where the table has them [m/s] (the paper's Fig. 3
/// shows 1–20 m/s; these are a readable subset). A table without most of them (a small test
/// table) gets up to 7 of its own speeds instead.
const SPEEDS_FIG03: &[f64] = &[1.0, 3.0, 5.0, 7.0, 10.0, 15.0, 20.0];
const SPEEDS_FIG07: &[f64] = &[1.0, 5.0, 10.0, 19.0];
const SPEEDS_FIG13: &[f64] = &[1.0, 3.0, 5.0, 7.0, 10.0, 20.0];
const SPEEDS_FIG14: &[f64] = &[5.0, 10.0, 20.0];
/// The spin figure's speed (the paper's Fig. 4).
const SPEED_FIG04: f64 = 5.0;
/// Fig. 16: 45°, speeds, and the paper's three initial spins w0 [rad/s].
const ANGLE_FIG16_DEG: f64 = 45.0;
const SPEEDS_FIG16: &[f64] = &[1.0, 2.0, 4.0, 7.0, 10.0, 15.0, 20.0];
const SPEEDS_FIG16_QUICK: &[f64] = &[1.0, 7.0, 20.0];
const SPINS_FIG16: &[f64] = &[-1e5, 0.0, 1e5];
/// Fig. 2: the impact shown (table1, elastic wall).
const SNAP_SPEED: f64 = 5.0;
const SNAP_ANGLE_DEG: f64 = 45.0;
/// Snapshot interval of the dump [s].
const SNAP_EVERY_S: f64 = 20e-9;

/// `base` with `suffix` appended to its last component (`docs/figures/reading` + `-vs-time`).
pub fn with_suffix(base: &std::path::Path, suffix: &str) -> PathBuf {
    let mut p = base.as_os_str().to_os_string();
    p.push(suffix);
    PathBuf::from(p)
}

/// Write a line figure made elsewhere in `report` to BASE.png and BASE.svg.
pub fn write_line_figure(fig: &LineFigure, base: &std::path::Path) -> Result<Vec<PathBuf>, PlotError> {
    plot::write_both(fig, base)
}

/// Draw the figures; `progress` gets one line per step. Returns the files written. With
/// `only: None`, figures whose table file is missing are skipped (with a progress line); a
/// figure named in `only` whose table is missing or invalid is an error naming the file.
pub fn make_figures(opts: &FigureOptions, progress: &mut dyn FnMut(&str)) -> Result<Vec<PathBuf>, FigureError> {
    let names: Vec<&str> = match &opts.only {
        None => FIGURE_NAMES.to_vec(),
        Some(list) => {
            let mut v = Vec::new();
            for n in list {
                match FIGURE_NAMES.iter().find(|k| **k == n.as_str()) {
                    Some(k) => v.push(*k),
                    None => return Err(FigureError::UnknownName(n.clone())),
                }
            }
            v
        }
    };
    std::fs::create_dir_all(&opts.out_dir)
        .map_err(|source| FigureError::OutDir { path: opts.out_dir.clone(), source })?;
    let mut tables = Tables { dir: opts.tables_dir.clone(), t1e: None, t1s: None, t2e: None };
    let mut written = Vec::new();
    for name in names {
        // With no explicit list, a figure whose table is missing is skipped (said so);
        // a figure asked for by name needs its table.
        if opts.only.is_none() {
            if let Some(missing) = needs(name).iter().find(|f| !opts.tables_dir.join(f).exists()) {
                progress(&format!("figure {name}: skipped, {} not found", opts.tables_dir.join(missing).display()));
                continue;
            }
        }
        progress(&format!("figure {name}"));
        let base = opts.out_dir.join(name);
        let files = match name {
            "fig02-snapshot" => plot::write_both(&fig02(opts.quick, progress)?, &base)?,
            "fig03-eta-vs-angle" => plot::write_both(&fig03(tables.get(TABLE1_ELASTIC)?)?, &base)?,
            "fig04-spin-5ms" => plot::write_both(&fig04(tables.get(TABLE1_ELASTIC)?)?, &base)?,
            "fig07-elastic-vs-sticky" => {
                let e = tables.get(TABLE1_ELASTIC)?.clone();
                plot::write_both(&fig07(&e, tables.get(TABLE1_STICKY)?)?, &base)?
            }
            "fig13-closed-form-vs-dem" => plot::write_both(&fig13(tables.get(TABLE1_ELASTIC)?)?, &base)?,
            "fig14-north-south" => plot::write_both(&fig14(tables.get(TABLE1_ELASTIC)?)?, &base)?,
            "fig16-energy-vs-speed" => plot::write_both(&fig16(opts.quick, progress)?, &base)?,
            "tong2015-eta-vs-angle" => plot::write_both(&tong2015(tables.get(TONG2015_ELASTIC)?)?, &base)?,
            "restitution-vs-angle" => {
                let e = tables.get(TABLE1_ELASTIC)?.clone();
                // The sticky table is drawn too when it is there.
                let s = if opts.tables_dir.join(TABLE1_STICKY).exists() {
                    Some(tables.get(TABLE1_STICKY)?.clone())
                } else {
                    None
                };
                plot::write_both(&restitution(&e, s.as_ref())?, &base)?
            }
            super::figures_sizes::NAME => plot::write_both(&super::figures_sizes::figure(&opts.tables_dir)?, &base)?,
            other => return Err(FigureError::NoDrawingCode(other.to_string())),
        };
        for f in &files {
            progress(&format!("  wrote {}", f.display()));
        }
        written.extend(files);
    }
    Ok(written)
}

/// The table files a figure cannot be drawn without.
fn needs(name: &str) -> &'static [&'static str] {
    match name {
        "fig02-snapshot" | "fig16-energy-vs-speed" => &[],
        "fig07-elastic-vs-sticky" => &[TABLE1_ELASTIC, TABLE1_STICKY],
        "tong2015-eta-vs-angle" => &[TONG2015_ELASTIC],
        super::figures_sizes::NAME => &[super::figures_sizes::ELASTIC],
        _ => &[TABLE1_ELASTIC],
    }
}

/// Tables loaded on first use.
struct Tables {
    dir: PathBuf,
    t1e: Option<Table>,
    t1s: Option<Table>,
    t2e: Option<Table>,
}

impl Tables {
    fn get(&mut self, file: &str) -> Result<&Table, FigureError> {
        let slot = match file {
            TABLE1_ELASTIC => &mut self.t1e,
            TABLE1_STICKY => &mut self.t1s,
            _ => &mut self.t2e,
        };
        if slot.is_none() {
            let path = self.dir.join(file);
            let t = Table::load(&path)
                .map_err(|source| FigureError::Table { path: path.clone(), source: Box::new(source) })?;
            *slot = Some(t);
        }
        Ok(slot.as_ref().expect("just loaded"))
    }
}

// ---------------------------------------------------------------------------------------
// Helpers on tables

fn is_synthetic(t: &Table) -> bool {
    t.generator().name == SYNTHETIC_GENERATOR
}

/// Source lines for a table: file, generator, wall, seeds, reading time, command line.
fn table_source(t: &Table) -> Vec<String> {
    let file = t.source().map_or_else(|| "<memory>".to_string(), |p| p.display().to_string());
    let mut first =
        if is_synthetic(t) { "SYNTHETIC TEST TABLE (a formula, NOT DEM data): ".to_string() } else { String::new() };
    first.push_str(&format!(
        "table {file} — {} {}, preset {}, wall {}, {} orientation seed(s)",
        t.generator().name,
        t.generator().version,
        t.params().name,
        t.wall(),
        t.orientation_seeds().len()
    ));
    // The reading as `wi_model_describe` says it (rule, cap, μ_r, band), then the whole command.
    let mut lines = vec![first];
    lines.extend(wrap(&reading_of(t.dem_settings(), t.reading_outcome(), t.band()), 170));
    lines.extend(wrap(&format!("made by: {}", t.generator().command_line), 170));
    lines
}

/// `s` in lines of at most `n` characters, broken at spaces (the whole command line stays
/// legible: a cut one would not rerun).
fn wrap(s: &str, n: usize) -> Vec<String> {
    let mut out = vec![String::new()];
    for word in s.split(' ') {
        let cur = out.last_mut().unwrap();
        if !cur.is_empty() && cur.chars().count() + 1 + word.chars().count() > n {
            out.push(format!("    {word}"));
        } else {
            if !cur.is_empty() {
                cur.push(' ');
            }
            cur.push_str(word);
        }
    }
    out
}

fn deg(r: f64) -> f64 {
    r.to_degrees()
}

/// Indices of the wanted speeds present on the table's speed axis; when fewer than half are
/// there, up to 7 of the table's non-zero speeds spread over the axis.
fn pick_speeds(t: &Table, wanted: &[f64]) -> Vec<usize> {
    let axis = t.speed_m_s();
    let found: Vec<usize> =
        wanted.iter().filter_map(|w| axis.iter().position(|s| (s - w).abs() < 1e-9 * w.abs().max(1.0))).collect();
    if 2 * found.len() >= wanted.len() && !found.is_empty() {
        return found;
    }
    let nonzero: Vec<usize> = (0..axis.len()).filter(|&i| axis[i] > 0.0).collect();
    if nonzero.len() <= 7 {
        return nonzero;
    }
    let mut out: Vec<usize> = (0..7).map(|k| nonzero[k * (nonzero.len() - 1) / 6]).collect();
    out.dedup();
    out
}

/// The grid speed nearest to `v`.
fn nearest(axis: &[f64], v: f64) -> usize {
    let mut best = 0;
    for (i, a) in axis.iter().enumerate() {
        if (a - v).abs() < (axis[best] - v).abs() {
            best = i;
        }
    }
    best
}

/// Angle indices of real (non-boundary) nodes.
fn angle_nodes(t: &Table) -> Vec<usize> {
    (0..t.angle_rad().len()).filter(|&j| t.angle_rad()[j] > 0.0).collect()
}

/// (angle °, value) over the angle axis at a speed and spin node.
fn along_angle(
    t: &Table,
    i_s: usize,
    i_w: usize,
    f: impl Fn(&crate::model::table::PointValues) -> Option<f64>,
) -> Vec<(f64, f64)> {
    angle_nodes(t)
        .into_iter()
        .filter_map(|j| {
            let v = t.values_at(i_s, j, i_w)?;
            f(&v).map(|y| (deg(t.angle_rad()[j]), y))
        })
        .collect()
}

fn fmt_speed(v: f64) -> String {
    format!("{} m/s", plot_num(v))
}

fn plot_num(v: f64) -> String {
    if v == v.round() {
        format!("{v:.0}")
    } else {
        format!("{v}")
    }
}

fn fmt_spin(w: f64) -> String {
    if w == 0.0 {
        "w_y = 0".into()
    } else {
        format!("w_y = {}{:e} rad/s", if w > 0.0 { "+" } else { "" }, w)
    }
}

fn angle_panel(title: Option<String>, y_label: &str, series: Vec<Series>) -> Panel {
    Panel {
        title,
        x_label: "impact angle θ [°] (0 = grazing, 90 = head-on)".into(),
        y_label: y_label.into(),
        x_range: (0.0, 92.0),
        y_range: (0.0, 1.0),
        log_y: false,
        series,
    }
}

const ETA: &str = "detached fraction η [-]";

fn wall_source_note(t: &Table) -> String {
    format!("{} wall, w_y = {}", t.wall(), fmt_spin(t.spin_y_rad_s()[zero_spin(t)]).trim_start_matches("w_y = "))
}

fn zero_spin(t: &Table) -> usize {
    nearest(t.spin_y_rad_s(), 0.0)
}

// ---------------------------------------------------------------------------------------
// The figures

fn fig03(t: &Table) -> Result<LineFigure, FigureError> {
    let iw = zero_spin(t);
    let series = pick_speeds(t, SPEEDS_FIG03)
        .into_iter()
        .map(|i| {
            let v = t.speed_m_s()[i];
            Series::new(fmt_speed(v), along_angle(t, i, iw, |p| Some(p.detached_fraction)), speed_color(v))
        })
        .collect();
    Ok(LineFigure {
        title: format!("η against impact angle, one line per speed (cf. paper Fig. 3) — DEM, {}", wall_source_note(t)),
        source: table_source(t),
        panels: vec![angle_panel(None, ETA, series)],
        width: 1200,
        height: 720,
        legend_notes: vec!["points: table grid nodes".into(), "(mean over orientation seeds)".into()],
    })
}

fn fig04(t: &Table) -> Result<LineFigure, FigureError> {
    let is = nearest(t.speed_m_s(), SPEED_FIG04);
    let v = t.speed_m_s()[is];
    let spins = t.spin_y_rad_s();
    let w_max = spins.iter().fold(0.0_f64, |m, w| m.max(w.abs()));
    let n = spins.len() as f64;
    let mut series = Vec::new();
    for (k, &w) in spins.iter().enumerate() {
        // Spread bars side by side: shift each spin's points by a fraction of a degree.
        let dx = (k as f64 - (n - 1.0) / 2.0) * 0.7;
        let pts = along_angle(t, is, k, |p| Some(p.detached_fraction));
        let bars: Vec<(f64, f64, f64)> = angle_nodes(t)
            .into_iter()
            .filter_map(|j| {
                t.values_at(is, j, k).map(|p| (deg(t.angle_rad()[j]) + dx, p.detached_fraction, p.detached_spread))
            })
            .collect();
        let c = spin_color(w, w_max);
        series.push(Series::new(fmt_spin(w), pts, c).width(if w == 0.0 { 3 } else { 2 }));
        for (x, y, s) in bars {
            if s > 0.0 {
                series.push(
                    Series::new("", vec![(x, y - s / 2.0), (x, y + s / 2.0)], c)
                        .marker(Marker::None)
                        .width(2)
                        .unlabelled(),
                );
            }
        }
    }
    let mut panel = angle_panel(None, ETA, series);
    panel.y_range = (0.0, y_top(&panel.series));
    Ok(LineFigure {
        title: format!("Effect of the spin w_y on η at {} (cf. paper Fig. 4) — DEM, {} wall", fmt_speed(v), t.wall()),
        source: table_source(t),
        panels: vec![panel],
        width: 1200,
        height: 720,
        legend_notes: vec![
            "bars: max − min of η over the".into(),
            "table's orientation seeds".into(),
            "(bars shifted sideways per spin)".into(),
        ],
    })
}

fn fig07(e: &Table, s: &Table) -> Result<LineFigure, FigureError> {
    let mut series = Vec::new();
    let (iwe, iws) = (zero_spin(e), zero_spin(s));
    for i in pick_speeds(e, SPEEDS_FIG07) {
        let v = e.speed_m_s()[i];
        let c = speed_color(v);
        series.push(
            Series::new(
                format!("{} elastic η", fmt_speed(v)),
                along_angle(e, i, iwe, |p| Some(p.detached_fraction)),
                c,
            )
            .marker(Marker::OpenCircle),
        );
        let j = s.speed_m_s().iter().position(|x| (x - v).abs() < 1e-9);
        if let Some(j) = j {
            series.push(
                Series::new(
                    format!("{} sticky η", fmt_speed(v)),
                    along_angle(s, j, iws, |p| Some(p.detached_fraction)),
                    c,
                )
                .marker(Marker::Triangle)
                .width(3),
            );
            series.push(
                Series::new(
                    format!("{} sticky, deposited", fmt_speed(v)),
                    along_angle(s, j, iws, |p| Some(p.deposited_fraction)),
                    c,
                )
                .line(Line::Dashed)
                .marker(Marker::Square)
                .width(2),
            );
        }
    }
    let mut source = table_source(e);
    source.extend(table_source(s));
    Ok(LineFigure {
        title: "Elastic against sticky wall (cf. paper Fig. 7) — DEM, w_y = 0".into(),
        source,
        panels: vec![angle_panel(None, "fraction of the APIs [-]", series)],
        width: 1250,
        height: 780,
        legend_notes: vec!["deposited: detached APIs".into(), "on the sticky wall at the reading".into()],
    })
}

/// Top of a fraction axis: the largest value plotted, rounded up to a tenth, at most 1.
fn y_top(series: &[Series]) -> f64 {
    let m = series.iter().flat_map(|s| s.points.iter().map(|p| p.1)).fold(0.0_f64, f64::max);
    ((m * 10.0).floor() / 10.0 + 0.1).min(1.0)
}

fn closed_form_for(t: &Table) -> Result<ClosedForm, FigureError> {
    ClosedForm::new(t.params().clone())
        .map_err(|source| FigureError::ClosedForm { table: t.source().map(PathBuf::from), source })
}

/// Fine angle grid for closed-form curves [rad] (0.25° steps).
fn fine_angles() -> Vec<f64> {
    (1..=360).map(|k| (k as f64 * 0.25).to_radians()).collect()
}

/// The paper's speed above which the closed form is "more accurate" (Sec. 4.3) [m/s]; fig13
/// puts the slower speeds in a left panel and the rest in a right one.
const FIG13_SPLIT_M_S: f64 = 7.0;

fn fig13(t: &Table) -> Result<LineFigure, FigureError> {
    let cf = closed_form_for(t)?;
    let iw = zero_spin(t);
    let (mut slow, mut fast) = (Vec::new(), Vec::new());
    for i in pick_speeds(t, SPEEDS_FIG13) {
        let v = t.speed_m_s()[i];
        let c = speed_color(v);
        let dest = if v < FIG13_SPLIT_M_S { &mut slow } else { &mut fast };
        dest.push(Series::new(
            format!("{} DEM table", fmt_speed(v)),
            along_angle(t, i, iw, |p| Some(p.detached_fraction)),
            c,
        ));
        let pts = fine_angles().into_iter().map(|a| (deg(a), cf.detachment(v, a).fraction)).collect();
        dest.push(Series::new(format!("{} closed form", fmt_speed(v)), pts, c).line(Line::Dashed).marker(Marker::None));
    }
    let mut panels = Vec::new();
    let split = plot_num(FIG13_SPLIT_M_S);
    if !slow.is_empty() {
        panels.push(angle_panel(Some(format!("v < {split} m/s")), ETA, slow));
    }
    if !fast.is_empty() {
        panels.push(angle_panel(Some(format!("v ≥ {split} m/s")), ETA, fast));
    }
    let mut source = table_source(t);
    source.push(format!(
        "closed form: Eq. 25–32 (ClosedForm::new with the table's parameters, preset {})",
        t.params().name
    ));
    Ok(LineFigure {
        title: format!("Closed form against DEM (cf. paper Fig. 13) — {}", wall_source_note(t)),
        source,
        panels,
        width: 1600,
        height: 700,
        legend_notes: vec!["closed form on a 0.25° grid,".into(), "DEM at the table's nodes".into()],
    })
}

fn fig14(t: &Table) -> Result<LineFigure, FigureError> {
    let cf = closed_form_for(t)?;
    let iw = zero_spin(t);
    let speeds = pick_speeds(t, SPEEDS_FIG14);
    let mut panels = Vec::new();
    for south in [true, false] {
        let mut series = Vec::new();
        for &i in &speeds {
            let v = t.speed_m_s()[i];
            let c = speed_color(v);
            let dem = along_angle(t, i, iw, |p| Some(if south { p.south_fraction } else { p.north_fraction }));
            series.push(Series::new(format!("{} DEM table", fmt_speed(v)), dem, c));
            let pts = fine_angles()
                .into_iter()
                .map(|a| {
                    let d = cf.detachment(v, a);
                    (deg(a), if south { d.south } else { d.north })
                })
                .collect();
            series.push(
                Series::new(format!("{} closed form", fmt_speed(v)), pts, c).line(Line::Dashed).marker(Marker::None),
            );
        }
        let name =
            if south { "η_south (APIs initially facing the wall)" } else { "η_north (APIs initially facing away)" };
        let mut p = angle_panel(Some(name.into()), if south { "η_south [-]" } else { "η_north [-]" }, series);
        p.y_range = (0.0, 0.55);
        panels.push(p);
    }
    let mut source = table_source(t);
    source.push(format!("closed form: Eq. 26–27 (south), 30–31 (north), parameters of preset {}", t.params().name));
    Ok(LineFigure {
        title: format!("North and south parts of η (cf. paper Fig. 14) — {}", wall_source_note(t)),
        source,
        panels,
        width: 1600,
        height: 700,
        legend_notes: vec!["each part is at most 0.5".into()],
    })
}

fn dem_fig16_config(v: f64, w: f64) -> ImpactConfig {
    let mut c = ImpactConfig::new(ParamSet::table1(), v, ANGLE_FIG16_DEG.to_radians());
    c.spin_y_rad_s = w;
    c.wall = WallKind::Elastic;
    c.seed = 0;
    // Stop at the reading (t_off + settle), as the sweep does (`--readings-us ""`).
    c.settings.readings_after_off_s = Vec::new();
    c
}

fn fig16(quick: bool, progress: &mut dyn FnMut(&str)) -> Result<LineFigure, FigureError> {
    let speeds = if quick { SPEEDS_FIG16_QUICK } else { SPEEDS_FIG16 };
    let w_max = SPINS_FIG16.iter().fold(0.0_f64, |m, w| m.max(w.abs()));
    let mut series = Vec::new();
    let mut lo = f64::INFINITY;
    let mut hi = 0.0_f64;
    let settle = dem_fig16_config(1.0, 0.0).settings.settle_s;
    for &w in SPINS_FIG16 {
        let mut dk = Vec::new();
        let mut da = Vec::new();
        for &v in speeds {
            let cfg = dem_fig16_config(v, w);
            let o: Outcome = simulate(&cfg)
                .map_err(|source| FigureError::Dem { what: format!("fig16 ({v} m/s, w_y {w})"), source })?;
            progress(&format!(
                "  DEM {v} m/s 45° w_y {w:e}: ΔK {:.3e} J, ΔA {:.3e} J, η {:.3} ({:.2} s)",
                o.delta_k_j, o.delta_a_j, o.detached_fraction, o.wall_time_s
            ));
            for e in [o.delta_k_j, o.delta_a_j] {
                if e > 0.0 {
                    lo = lo.min(e);
                    hi = hi.max(e);
                }
            }
            dk.push((v, o.delta_k_j));
            da.push((v, o.delta_a_j));
        }
        let c = spin_color(w, w_max);
        let tag = if w == 0.0 {
            "w0 = 0".to_string()
        } else {
            format!("w0 = {}{:e} rad/s", if w > 0.0 { "+" } else { "" }, w)
        };
        let k = Series::new(format!("ΔK, {tag}"), dk, c).marker(Marker::Circle).width(if w == 0.0 { 3 } else { 1 });
        series.push(if w == 0.0 { k } else { k.line(Line::Dashed).marker(Marker::OpenCircle) });
        series.push(Series::new(format!("ΔA, {tag}"), da, c).marker(Marker::Triangle).width(2));
    }
    if !(lo.is_finite() && hi > 0.0) {
        return Err(FigureError::NoEnergyChange);
    }
    let y_range = (10f64.powf(lo.log10().floor()), 10f64.powf(hi.log10().ceil()));
    let vmax = speeds.iter().fold(0.0_f64, |m, v| m.max(*v));
    let list = speeds.iter().map(|v| plot_num(*v)).collect::<Vec<_>>().join(",");
    let spins = SPINS_FIG16
        .iter()
        .map(|w| if *w == 0.0 { "0".to_string() } else { format!("{w:e}") })
        .collect::<Vec<_>>()
        .join(",");
    Ok(LineFigure {
        title: format!("Energy change of the carrier against speed at {ANGLE_FIG16_DEG}° (cf. paper Fig. 16) — DEM"),
        source: vec![
            format!(
                "DEM: wallimpact-dem run --preset table1 --wall elastic --angle-deg {ANGLE_FIG16_DEG} --speed V --spin-y W --seed 0 --readings-us \"\""
            ),
            format!(
                "V ∈ {{{list}}} m/s, W ∈ {{{spins}}} rad/s; ΔK = ½ m |v − v0|² (Eq. 34), ΔA = ½ I |ω − ω0|² (Eq. 35), read at t_off + {} µs",
                settle * 1e6
            ),
        ],
        panels: vec![Panel {
            title: None,
            x_label: "impact speed v0 [m/s]".into(),
            y_label: "energy change [J]".into(),
            x_range: (0.0, vmax + 1.0),
            y_range,
            log_y: true,
            series,
        }],
        width: 1200,
        height: 720,
        legend_notes: vec!["carrier only (APIs not included)".into()],
    })
}

fn fig02(quick: bool, progress: &mut dyn FnMut(&str)) -> Result<SnapshotFigure, FigureError> {
    let params = ParamSet::table1();
    let mut cfg = ImpactConfig::new(params.clone(), SNAP_SPEED, SNAP_ANGLE_DEG.to_radians());
    cfg.wall = WallKind::Elastic;
    cfg.seed = 0;
    if quick {
        cfg.settings.readings_after_off_s = Vec::new();
    }
    let mut snaps: Vec<Snapshot> = Vec::new();
    let o = simulate_with_dump(&cfg, SNAP_EVERY_S, &mut |s: &Snapshot| snaps.push(s.clone()))
        .map_err(|source| FigureError::Dem { what: "fig02".into(), source })?;
    progress(&format!(
        "  DEM {SNAP_SPEED} m/s {SNAP_ANGLE_DEG}°: η {:.3}, {} snapshots, {:.2} s",
        o.detached_fraction,
        snaps.len(),
        o.wall_time_s
    ));
    let first = snaps.first().ok_or(FigureError::NoSnapshot)?.clone();
    let last = snaps.last().expect("non-empty").clone();
    let t_contact = o.first_contact_s.unwrap_or(0.0);
    let t_off = o.t_off_s.unwrap_or(last.time_s);
    // Deepest point: the snapshot between contact and t_off where the carrier's v_z is
    // closest to 0 (the carrier at rest normal to the wall).
    let mid = snaps
        .iter()
        .filter(|s| s.time_s >= t_contact && s.time_s <= t_off)
        .min_by(|a, b| {
            a.velocities_m_s[0][2].abs().partial_cmp(&b.velocities_m_s[0][2].abs()).unwrap_or(std::cmp::Ordering::Equal)
        })
        .cloned()
        .unwrap_or_else(|| first.clone());
    let at_off = snaps
        .iter()
        .min_by(|a, b| {
            (a.time_s - t_off).abs().partial_cmp(&(b.time_s - t_off).abs()).unwrap_or(std::cmp::Ordering::Equal)
        })
        .cloned()
        .expect("non-empty");
    let law = Bradley::new(params.adhesion_force_n, params.z0_m);
    let south: Vec<bool> = first.positions_m.iter().map(|p| p[2] < first.positions_m[0][2]).collect();
    let panel = |s: &Snapshot, what: &str| -> SnapPanel {
        let c = s.positions_m[0];
        let rc = s.radii_m[0];
        let apis = (1..s.positions_m.len())
            .map(|i| {
                let p = s.positions_m[i];
                let d = ((p[0] - c[0]).powi(2) + (p[1] - c[1]).powi(2) + (p[2] - c[2]).powi(2)).sqrt();
                let gap = d - rc - s.radii_m[i];
                let sep = gap > law.cutoff_gap_m;
                let class = match (south[i], sep) {
                    (true, false) => ApiClass::SouthAttached,
                    (false, false) => ApiClass::NorthAttached,
                    (true, true) => ApiClass::SouthSeparated,
                    (false, true) => ApiClass::NorthSeparated,
                };
                (p, s.radii_m[i], class, s.captured.get(i).copied().unwrap_or(false))
            })
            .collect();
        let nsep = (1..s.positions_m.len())
            .filter(|&i| {
                let p = s.positions_m[i];
                let d = ((p[0] - c[0]).powi(2) + (p[1] - c[1]).powi(2) + (p[2] - c[2]).powi(2)).sqrt();
                d - rc - s.radii_m[i] > law.cutoff_gap_m
            })
            .count();
        SnapPanel {
            title: format!("t = {:.2} µs {what} — {nsep} separated", s.time_s * 1e6),
            carrier: (c, rc),
            apis,
            carrier_velocity: (s.velocities_m_s[0][0], s.velocities_m_s[0][2]),
        }
    };
    let panels = vec![
        panel(&first, "(start)"),
        panel(&mid, "(deepest)"),
        panel(&at_off, "(t_off, leaves wall)"),
        panel(&last, &format!("(t_off + {:.1} µs)", (last.time_s - t_off) * 1e6)),
    ];
    let readings_flag = if quick { " --readings-us \"\"" } else { "" };
    Ok(SnapshotFigure {
        title: format!(
            "One impact, {} at {SNAP_ANGLE_DEG}°, table1, elastic wall (cf. paper Fig. 2) — DEM, η = {:.3} at t_off + {} µs",
            fmt_speed(SNAP_SPEED),
            o.detached_fraction,
            cfg.settings.settle_s * 1e6
        ),
        source: vec![
            format!(
                "DEM: wallimpact-dem run --preset table1 --wall elastic --speed {SNAP_SPEED} --angle-deg {SNAP_ANGLE_DEG} --seed 0{readings_flag} --dump FILE --dump-every-ns {}",
                SNAP_EVERY_S * 1e9
            ),
            "projection on the x–z plane (viewer on −y); separated: gap to the carrier beyond the DEM adhesion range; south/north: initial hemisphere".into(),
        ],
        panels,
        half_width_m: 75e-6,
        legend_notes: vec![
            format!("adhesion range: {:.1} nm gap", law.cutoff_gap_m * 1e9),
            "'separated' is geometric; η uses".into(),
            "the energy test of docs/dem.md".into(),
        ],
    })
}

fn tong2015(t: &Table) -> Result<LineFigure, FigureError> {
    let mut f = fig03(t)?;
    f.title = format!("η against impact angle, tong2015 parameters (paper Sec. 3) — DEM, {}", wall_source_note(t));
    Ok(f)
}

fn restitution(e: &Table, s: Option<&Table>) -> Result<LineFigure, FigureError> {
    let mut panels = Vec::new();
    for normal in [true, false] {
        let mut series = Vec::new();
        for (t, sticky) in std::iter::once((e, false)).chain(s.map(|s| (s, true))) {
            let iw = zero_spin(t);
            for i in pick_speeds(t, SPEEDS_FIG07) {
                let v = t.speed_m_s()[i];
                let pts =
                    along_angle(t, i, iw, |p| if normal { p.restitution_normal } else { p.restitution_tangential });
                let ser = Series::new(format!("{} {}", fmt_speed(v), t.wall()), pts, speed_color(v));
                series.push(if sticky { ser.line(Line::Dashed).marker(Marker::Triangle) } else { ser });
            }
        }
        let (lo, hi) = series
            .iter()
            .flat_map(|s| s.points.iter().map(|p| p.1))
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), y| (a.min(y), b.max(y)));
        let (lo, hi) =
            if lo.is_finite() { ((lo * 10.0).floor() / 10.0, (hi * 10.0).ceil() / 10.0) } else { (0.0, 1.0) };
        let mut p = angle_panel(
            Some(
                if normal {
                    "normal restitution e_n = −v′_z / v_z"
                } else {
                    "tangential restitution e_t = v′_x / v_x"
                }
                .into(),
            ),
            if normal { "e_n [-]" } else { "e_t [-]" },
            series,
        );
        p.y_range = (lo.min(hi - 0.1), hi.max(lo + 0.1));
        panels.push(p);
    }
    let mut source = table_source(e);
    if let Some(s) = s {
        source.extend(table_source(s));
    }
    Ok(LineFigure {
        title: "Carrier restitution from the DEM tables, w_y = 0".into(),
        source,
        panels,
        width: 1600,
        height: 760,
        legend_notes: if s.is_some() {
            vec!["e_t undefined at 90°".into(), "dashed: sticky wall".into()]
        } else {
            vec!["e_t undefined at 90°".into()]
        },
    })
}
