//! η against carrier diameter from the sized tables (docs/design.md §8): one panel per impact
//! angle, one colour per speed, elastic wall solid and sticky wall dashed. Points are the
//! tables' diameter nodes at speed, angle and w_y = 0 nodes (no interpolation).

use super::figures::plot::{speed_color, Line, LineFigure, Panel, Series};
use super::figures::FigureError;
use crate::model::table::{SizedTable, Table};
use std::path::Path;

/// The figure's name and its table files (read from the tables directory).
pub const NAME: &str = "sizes-eta-vs-diameter";
pub const ELASTIC: &str = "table1-elastic-sizes.json";
pub const STICKY: &str = "table1-sticky-sizes.json";
const SPEEDS: [f64; 3] = [5.0, 10.0, 20.0];
const ANGLES_DEG: [f64; 2] = [45.0, 90.0];

fn node(axis: &[f64], x: f64) -> Result<usize, FigureError> {
    axis.iter().position(|&a| (a - x).abs() <= 1e-9 * x.abs().max(1.0)).ok_or(FigureError::NoNode(x))
}

/// η at (v, θ, w_y = 0) on each diameter slice: (d [µm], η).
fn along_diameter(slices: &[Table], v: f64, theta_rad: f64) -> Result<Vec<(f64, f64)>, FigureError> {
    slices
        .iter()
        .map(|s| {
            let (i, j, k) = (node(s.speed_m_s(), v)?, node(s.angle_rad(), theta_rad)?, node(s.spin_y_rad_s(), 0.0)?);
            let eta = s.values_at(i, j, k).ok_or(FigureError::OutsideGrid)?.detached_fraction;
            Ok((s.carrier_diameter_m() * 1e6, eta))
        })
        .collect()
}

/// The figure from the sized tables in `dir` (the sticky one is drawn when present).
pub fn figure(dir: &Path) -> Result<LineFigure, FigureError> {
    let load =
        |f: &str| SizedTable::load(dir.join(f)).map_err(|source| FigureError::SizedTable { source: Box::new(source) });
    let elastic = load(ELASTIC)?;
    let sticky = if dir.join(STICKY).exists() { Some(load(STICKY)?) } else { None };
    let mut walls = vec![("elastic", Line::Solid, elastic.slices())];
    if let Some(s) = &sticky {
        walls.push(("sticky", Line::Dashed, s.slices()));
    }
    let d = elastic.carrier_diameter_m();
    let (lo, hi) = (d[0] * 1e6, d[d.len() - 1] * 1e6);
    let mut panels = Vec::new();
    for th in ANGLES_DEG {
        let mut series = Vec::new();
        for (wall, line, slices) in &walls {
            for v in SPEEDS {
                let pts = along_diameter(slices, v, th.to_radians())?;
                series.push(Series::new(format!("{v} m/s, {wall}"), pts, speed_color(v)).line(*line));
            }
        }
        panels.push(Panel {
            title: Some(format!("θ = {th}°, w_y = 0")),
            x_label: "carrier diameter d_c [µm]".into(),
            y_label: "detached fraction η [-]".into(),
            x_range: (lo - 0.05 * (hi - lo), hi + 0.05 * (hi - lo)),
            y_range: (0.0, 1.0),
            log_y: false,
            series,
        });
    }
    let mut source = Vec::new();
    for t in std::iter::once(&elastic).chain(sticky.as_ref()) {
        let synthetic = t.generator().name == crate::model::table::synthetic::SYNTHETIC_GENERATOR;
        source.push(format!(
            "{}table {} — preset {} scaled per diameter (density, Eq. 8 coverage, surface energy kept), wall {}, {} seed(s); {}",
            if synthetic { "SYNTHETIC TEST TABLE (a formula, NOT DEM data): " } else { "" },
            t.source().map_or_else(String::new, |p| p.display().to_string()),
            t.params().name,
            t.wall(),
            t.orientation_seeds().len(),
            crate::model::table::reading_of(t.dem_settings(), None, None)
        ));
    }
    Ok(LineFigure {
        title: "η against carrier diameter (table1 materials; APIs 5 µm, 242 at 50 µm … 3362 at 200 µm) — DEM".into(),
        source,
        panels,
        width: 1400,
        height: 640,
        legend_notes: vec!["points: the tables' diameter nodes".into(), "solid: elastic wall, dashed: sticky".into()],
    })
}
