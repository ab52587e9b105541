//! The one in-memory form of every table, and format 4 on disk (`docs/table-format.md`).
//!
//! A [`Grid`] has up to six named axes, always in one order, outermost first —
//! `history`, `carrier_diameter_m`, `remaining`, `speed_m_s`, `angle_rad`, `spin_y_rad_s` — and
//! named quantities over their flat product (the innermost axis varies fastest). An axis a
//! table does not have holds its one implied node (history 0, the params' carrier, the full
//! load), so the interpolator sees six axes and skips the one-node ones.
//!
//! [`Grid::from_slice`] / [`Grid::load`] are the one reader: format 4 is read as it is; formats
//! 1–3 (`wallimpact-table`) and history tables v1 (`wallimpact-history-table`) are read by their
//! own validated parsers and carried over unchanged (same nodes, same values, same flat
//! order), so old files load without conversion.

use super::error::{excerpt, GridPoint, Problem, TableError};
use super::format::{
    self, de_f64s, de_opt_f64s, de_seeds, de_triples, Band, BoundedVec, Generator, ReadingOutcome, TableData,
};
use super::history::HistoryTable;
use super::{read_file, write_atomic, SizedTable, Table, FORMAT_NAME, MAX_GRID_POINTS};
use crate::model::{MAX_SPEED_M_S, MAX_SPIN_RAD_S};
use crate::params::ParamSet;
use serde::{Deserialize, Deserializer, Serialize};
use std::f64::consts::FRAC_PI_2;
use std::path::{Path, PathBuf};

/// The `format_version` of a table with named axes.
pub const GRID_FORMAT_VERSION: u32 = 4;
/// Most nodes one axis may have (a sanity bound; the grid bound is [`MAX_GRID_POINTS`]).
pub const MAX_AXIS_NODES: usize = 100_000;

/// The axes a table may have, in their one order (outermost first).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AxisName {
    /// Impact-history state: the bare share h in [0, 1] (`docs/repeated-impacts.md`).
    History = 0,
    /// Carrier diameter [m]; each node is the params scaled to it (docs/design.md §8).
    CarrierDiameter = 1,
    /// Remaining API fraction of the full load, in (0, 1], ending at 1.
    Remaining = 2,
    /// Impact speed [m/s], from 0 (the boundary row).
    Speed = 3,
    /// Impact angle from the wall plane [rad], from 0 (the boundary row) to at most π/2.
    Angle = 4,
    /// Spin about +y [rad/s].
    Spin = 5,
}

impl AxisName {
    /// Every axis, in axis order: `AxisName::ALL[a as usize] == a`.
    pub const ALL: [AxisName; 6] = [
        AxisName::History,
        AxisName::CarrierDiameter,
        AxisName::Remaining,
        AxisName::Speed,
        AxisName::Angle,
        AxisName::Spin,
    ];
}

/// The axis names as files spell them, in axis order.
pub const AXIS_NAMES: [&str; 6] =
    ["history", "carrier_diameter_m", "remaining", "speed_m_s", "angle_rad", "spin_y_rad_s"];

/// Angle nodes may exceed π/2 by this much (unit-conversion rounding), never more.
const ANGLE_TOP_TOL: f64 = 1e-12;

/// The named quantities at every node, flat in axis order. Fractions, spread and the
/// bare share after are required to be in [0, 1]; restitution is `null` where undefined.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct Quantities {
    #[serde(deserialize_with = "de_f64s")]
    pub detached_fraction: Vec<f64>,
    #[serde(deserialize_with = "de_f64s")]
    pub north_fraction: Vec<f64>,
    #[serde(deserialize_with = "de_f64s")]
    pub south_fraction: Vec<f64>,
    #[serde(deserialize_with = "de_f64s")]
    pub deposited_fraction: Vec<f64>,
    #[serde(deserialize_with = "de_f64s")]
    pub detached_spread: Vec<f64>,
    #[serde(default, deserialize_with = "de_opt_f64s")]
    pub restitution_normal: Vec<Option<f64>>,
    #[serde(default, deserialize_with = "de_opt_f64s")]
    pub restitution_tangential: Vec<Option<f64>>,
    /// Both rebound grids or neither.
    #[serde(default, skip_serializing_if = "Vec::is_empty", deserialize_with = "de_triples")]
    pub rebound_velocity_over_speed: Vec<[f64; 3]>,
    #[serde(default, skip_serializing_if = "Vec::is_empty", deserialize_with = "de_triples")]
    pub rebound_spin_rad_s: Vec<[f64; 3]>,
    /// Required with a history axis (it chains the state), absent otherwise.
    #[serde(default, skip_serializing_if = "Vec::is_empty", deserialize_with = "de_f64s")]
    pub history_after: Vec<f64>,
}

impl Quantities {
    fn of(d: &TableData) -> Quantities {
        Quantities {
            detached_fraction: d.detached_fraction.clone(),
            north_fraction: d.north_fraction.clone(),
            south_fraction: d.south_fraction.clone(),
            deposited_fraction: d.deposited_fraction.clone(),
            detached_spread: d.detached_spread.clone(),
            restitution_normal: d.restitution_normal.clone(),
            restitution_tangential: d.restitution_tangential.clone(),
            rebound_velocity_over_speed: d.rebound_velocity_over_speed.clone(),
            rebound_spin_rad_s: d.rebound_spin_rad_s.clone(),
            history_after: d.history_after.clone(),
        }
    }
    fn append(&mut self, o: &Quantities) {
        self.detached_fraction.extend(&o.detached_fraction);
        self.north_fraction.extend(&o.north_fraction);
        self.south_fraction.extend(&o.south_fraction);
        self.deposited_fraction.extend(&o.deposited_fraction);
        self.detached_spread.extend(&o.detached_spread);
        self.restitution_normal.extend(&o.restitution_normal);
        self.restitution_tangential.extend(&o.restitution_tangential);
        self.rebound_velocity_over_speed.extend(&o.rebound_velocity_over_speed);
        self.rebound_spin_rad_s.extend(&o.rebound_spin_rad_s);
        self.history_after.extend(&o.history_after);
    }
    pub fn has_rebound(&self) -> bool {
        !self.rebound_velocity_over_speed.is_empty()
    }
    fn values(&self, k: usize) -> format::PointValues {
        format::PointValues {
            detached_fraction: self.detached_fraction[k],
            north_fraction: self.north_fraction[k],
            south_fraction: self.south_fraction[k],
            deposited_fraction: self.deposited_fraction[k],
            detached_spread: self.detached_spread[k],
            restitution_normal: self.restitution_normal[k],
            restitution_tangential: self.restitution_tangential[k],
            rebound: self.has_rebound().then(|| format::NodeRebound {
                velocity_over_speed: self.rebound_velocity_over_speed[k],
                spin_rad_s: self.rebound_spin_rad_s[k],
            }),
        }
    }
}

/// One named axis as a format-4 file holds it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct NamedAxis {
    name: String,
    #[serde(deserialize_with = "de_nodes")]
    nodes: Vec<f64>,
}

fn de_nodes<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<f64>, D::Error> {
    d.deserialize_seq(BoundedVec::<f64>::new(MAX_AXIS_NODES))
}
fn de_axes<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<NamedAxis>, D::Error> {
    d.deserialize_seq(BoundedVec::<NamedAxis>::new(AXIS_NAMES.len()))
}

/// A format-4 file, field order = file order = `docs/table-format.md`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct GridFile {
    format: String,
    format_version: u32,
    generator: Generator,
    created_utc: String,
    params: ParamSet,
    wall: String,
    dem_settings: serde_json::Value,
    #[serde(deserialize_with = "de_seeds")]
    orientation_seeds: Vec<u64>,
    /// The axes the table has, in axis order (outermost first).
    #[serde(deserialize_with = "de_axes")]
    axes: Vec<NamedAxis>,
    quantities: Quantities,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    notes: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    reading_outcome: Option<ReadingOutcome>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    band: Option<Band>,
    checksum: String,
}

/// First pass over a format-4 file: the axes alone (bounded), so that a declared grid over
/// [`MAX_GRID_POINTS`] is refused before any quantity is parsed.
#[derive(Deserialize)]
struct AxesProbe {
    #[serde(deserialize_with = "de_axes")]
    axes: Vec<NamedAxis>,
}

/// A validated table of any kind: the six axes (one-node ones implied), the quantities over
/// them, where it came from.
#[derive(Debug, Clone)]
pub struct Grid {
    file: GridFile,
    /// Nodes of every axis in axis order; an absent axis holds its implied node.
    nodes: [Vec<f64>; 6],
    /// Which axes the table has (an absent one is not written back).
    present: [bool; 6],
    /// What the file was: "wallimpact-table v2", "wallimpact-history-table v1", …
    origin: String,
    source: Option<PathBuf>,
}

impl PartialEq for Grid {
    fn eq(&self, other: &Self) -> bool {
        self.nodes == other.nodes
            && self.file.quantities == other.file.quantities
            && self.file.params == other.file.params
    }
}

/// What a header check needs of either form.
fn check_axis(name: &'static str, v: &[f64]) -> Result<(), Problem> {
    let (min_len, lo, hi) = match name {
        "speed_m_s" => (2, 0.0, MAX_SPEED_M_S),
        "angle_rad" => (2, 0.0, FRAC_PI_2 + ANGLE_TOP_TOL),
        "spin_y_rad_s" => (1, -MAX_SPIN_RAD_S, MAX_SPIN_RAD_S),
        "remaining" => (1, 0.0, 1.0),
        "carrier_diameter_m" => (1, 0.0, format::MAX_CARRIER_DIAMETER_M),
        _ => (1, 0.0, 1.0), // history
    };
    format::check_axis(name, v, min_len, lo, hi)?;
    let bad = |detail: String| Err(Problem::Axis { axis: name, detail });
    match name {
        "speed_m_s" | "angle_rad" if v[0] != 0.0 => Err(Problem::MissingBoundary { axis: name, first: v[0] }),
        "remaining" if v[0] <= 0.0 => {
            bad("nodes must be > 0 (η is a fraction of the APIs present: a bare carrier has none)".into())
        }
        "remaining" if v[v.len() - 1] != 1.0 => {
            bad(format!("must end at 1 (the full load of the parameter set), ends at {}", v[v.len() - 1]))
        }
        "history" if v[0] != 0.0 || v.len() < 2 => {
            bad(format!("needs at least 2 nodes from 0 (a fresh carrier), got {v:?}"))
        }
        _ => Ok(()),
    }
}

impl Grid {
    /// Read and validate any table file: format 4, formats 1–3, history tables v1. Refuses
    /// files over [`super::MAX_FILE_BYTES`] before reading them and declared grids over
    /// [`MAX_GRID_POINTS`] before parsing their values; errors name the file.
    pub fn load(path: impl AsRef<Path>) -> Result<Grid, TableError> {
        let path = path.as_ref();
        let name = path.display().to_string();
        let mut g = Self::parse(&read_file(path)?).map_err(|p| TableError::new(name, p))?;
        g.source = Some(path.to_path_buf());
        Ok(g)
    }

    /// Parse and validate any table from bytes (errors name it `<memory>`).
    pub fn from_slice(bytes: &[u8]) -> Result<Grid, TableError> {
        Self::parse(bytes).map_err(|p| TableError::new(super::MEMORY, p))
    }

    /// The one reader: which kind of file, then its own bounded parse and validation.
    fn parse(bytes: &[u8]) -> Result<Grid, Problem> {
        #[derive(Deserialize)]
        struct Head {
            format: Option<serde_json::Value>,
            format_version: Option<serde_json::Value>,
        }
        if bytes.len() as u64 > super::MAX_FILE_BYTES {
            return Err(Problem::FileTooLarge { bytes: bytes.len() as u64, limit: super::MAX_FILE_BYTES });
        }
        // Anything that is not a recognisable format-4 header goes to the old reader, whose
        // messages say what is wrong (not JSON, truncated, not a table, wrong version).
        let head = serde_json::from_slice::<Head>(bytes).ok();
        let (format, version) = match &head {
            Some(h) => (h.format.as_ref().and_then(|f| f.as_str()), h.format_version.as_ref().and_then(|v| v.as_u64())),
            None => (None, None),
        };
        if format == Some(super::history::HISTORY_FORMAT_NAME) {
            return HistoryTable::from_slice(bytes).map(|t| Grid::from(&t)).map_err(|e| e.problem);
        }
        if format == Some(FORMAT_NAME) && version == Some(GRID_FORMAT_VERSION as u64) {
            return parse_v4(bytes);
        }
        let d = format::parse(bytes).and_then(|d| format::validate(&d).map(|()| d))?;
        Ok(Grid::from_data(&d, format!("{FORMAT_NAME} v{}", d.format_version)))
    }

    fn from_data(d: &TableData, origin: String) -> Grid {
        let has_d = !d.carrier_diameter_m.is_empty();
        let has_c = !d.coverage.is_empty();
        let nodes = [
            vec![0.0],
            d.diameter_nodes(),
            d.coverage_nodes().to_vec(),
            d.speed_m_s.clone(),
            d.angle_rad.clone(),
            d.spin_y_rad_s.clone(),
        ];
        // A diameter axis of one node at the params' own carrier is no axis (a one-carrier v3 file).
        let own = d.carrier_diameter_m.len() == 1 && d.carrier_diameter_m[0] == d.params.carrier.diameter_m;
        let present = [false, has_d && !own, has_c, true, true, true];
        let file = GridFile {
            format: FORMAT_NAME.into(),
            format_version: GRID_FORMAT_VERSION,
            generator: d.generator.clone(),
            created_utc: d.created_utc.clone(),
            params: d.params.clone(),
            wall: d.wall.clone(),
            dem_settings: d.dem_settings.clone(),
            orientation_seeds: d.orientation_seeds.clone(),
            axes: vec![],
            quantities: Quantities::of(d),
            notes: d.notes.clone(),
            reading_outcome: d.reading_outcome.clone(),
            band: d.band.clone(),
            checksum: d.checksum.clone(),
        };
        let mut g = Grid { file, nodes, present, origin, source: None };
        // A lone slice of a history table keeps its `history_after`, but has no history axis:
        // it is one state, answered as such.
        g.file.axes = g.named_axes();
        g
    }

    /// The axes the table has, as a format-4 file lists them.
    fn named_axes(&self) -> Vec<NamedAxis> {
        (0..6)
            .filter(|&i| self.present[i])
            .map(|i| NamedAxis { name: AXIS_NAMES[i].into(), nodes: self.nodes[i].clone() })
            .collect()
    }

    /// Join grids with the same axes along a new outer axis: `History` (each grid one
    /// bare-share state, with `history_after`; `nodes` their states) or `CarrierDiameter`
    /// (each grid the params scaled to its node; `reference` becomes the params). The grids
    /// must share every other axis, the wall, the seeds and which quantities they hold. This
    /// is how the inhaler tables (diameter × history) are put together from one-carrier sweeps.
    pub fn stack(
        axis: AxisName,
        nodes: &[f64],
        grids: &[Grid],
        reference: Option<ParamSet>,
    ) -> Result<Grid, TableError> {
        let bad = |d: String| TableError::new("<builder>", Problem::Builder(d));
        let first = grids.first().ok_or_else(|| bad("no grids to stack".into()))?;
        if nodes.len() != grids.len() {
            return Err(bad(format!("{} nodes for {} grids", nodes.len(), grids.len())));
        }
        let a = axis as usize;
        if !matches!(axis, AxisName::History | AxisName::CarrierDiameter) {
            return Err(bad("only the history and carrier_diameter_m axes are stacked".into()));
        }
        if (0..=a).any(|i| first.present[i]) {
            return Err(bad(format!("the grids already have an axis at or outside `{}`", AXIS_NAMES[a])));
        }
        // The DEM settings must be the same in every grid; a history stack's grids differ in
        // their own bare share, which is what the new axis holds.
        let settings = |g: &Grid| {
            let mut s = g.file.dem_settings.clone();
            if let (AxisName::History, Some(o)) = (axis, s.as_object_mut()) {
                o.remove("bare_share");
            }
            s
        };
        let mut out = first.clone();
        out.file.quantities = Quantities::default();
        for (i, g) in grids.iter().enumerate() {
            if settings(g) != settings(first) {
                let but = if axis == AxisName::History { " in more than the bare share" } else { "" };
                return Err(bad(format!("grid {i}: its DEM settings differ from grid 0's{but}")));
            }
            let same = (0..6).all(|k| k == a || g.nodes[k] == first.nodes[k])
                && g.present == first.present
                && g.file.wall == first.file.wall
                && g.file.orientation_seeds == first.file.orientation_seeds
                && g.file.quantities.has_rebound() == first.file.quantities.has_rebound()
                && g.file.quantities.history_after.is_empty() == first.file.quantities.history_after.is_empty();
            if !same {
                return Err(bad(format!("grid {i} differs from grid 0 in axes, wall, seeds or the quantities held")));
            }
            if axis == AxisName::CarrierDiameter {
                let r = reference.as_ref().ok_or_else(|| bad("a diameter stack needs the reference params".into()))?;
                let want = r.with_carrier_diameter(nodes[i]).map_err(|e| bad(format!("grid {i}: {e}")))?;
                if g.file.params != want {
                    return Err(bad(format!("grid {i}: its params are not the reference's scaled to {} m", nodes[i])));
                }
            } else if g.file.params != first.file.params {
                return Err(bad(format!("grid {i}: its params differ from grid 0's")));
            }
            out.file.quantities.append(&g.file.quantities);
        }
        if axis == AxisName::History && out.file.quantities.history_after.is_empty() {
            return Err(bad("a history stack needs `history_after` in every grid".into()));
        }
        if let Some(r) = reference {
            out.file.params = r;
        }
        if axis == AxisName::History {
            if let Some(o) = out.file.dem_settings.as_object_mut() {
                o.remove("bare_share");
            }
        }
        out.nodes[a] = nodes.to_vec();
        out.present[a] = true;
        out.file.axes = out.named_axes();
        out.file.checksum = checksum(&out.file);
        out.origin = format!("{FORMAT_NAME} v{GRID_FORMAT_VERSION}");
        out.source = None;
        validate_v4(&out.file).map_err(|p| TableError::new("<builder>", p))?;
        Ok(out)
    }

    /// Join history slices into one table with a history axis: `grids[i]` made by
    /// `sweep --history --bare-share h_i` (with `history_after`), given in increasing bare share
    /// from 0; [`Grid::stack`] checks the rest (DEM settings equal but for the bare share, every
    /// other axis, the params, wall and seeds shared). `names` name the slices in errors.
    /// Slices with a carrier-diameter axis give the inhaler table (history × diameter ×
    /// remaining × speed × angle × spin); one-carrier slices are joined by
    /// `HistoryTable::from_slices` instead (the history-table file).
    pub fn join_history_slices(grids: &[Grid], names: &[String]) -> Result<Grid, TableError> {
        let bad = |d: String| TableError::new("<history-join>", Problem::Builder(d));
        let share = |g: &Grid| g.dem_settings().get("bare_share").and_then(|v| v.as_f64()).unwrap_or(0.0);
        if grids.is_empty() {
            return Err(bad("no slices to join".into()));
        }
        if let Some(i) = grids.iter().position(|g| !g.has_history_after()) {
            let name = names.get(i).cloned().unwrap_or_else(|| format!("slice {i}"));
            return Err(bad(format!("{name}: no `history_after`: not a history slice (sweep --history)")));
        }
        let nodes: Vec<f64> = grids.iter().map(share).collect();
        if nodes[0] != 0.0 || nodes.windows(2).any(|w| w[0].partial_cmp(&w[1]) != Some(std::cmp::Ordering::Less)) {
            return Err(bad(format!(
                "the slices must be given in increasing bare share from 0 (a fresh carrier), got {nodes:?}"
            )));
        }
        Grid::stack(AxisName::History, &nodes, grids, None)
    }

    /// The table as a format-4 file (pretty-printed JSON, floats in shortest round-trip form).
    pub fn to_json_vec(&self) -> Vec<u8> {
        let mut f = self.file.clone();
        f.format_version = GRID_FORMAT_VERSION;
        f.axes = self.named_axes();
        // Format 4 binds the axes' names into the checksum: a converted file gets its own.
        f.checksum = checksum(&f);
        let mut v = serde_json::to_vec_pretty(&f).expect("a validated table serializes");
        v.push(b'\n');
        v
    }

    /// Write the format-4 file atomically (the converter of an old file: load, write).
    pub fn write_json(&self, path: impl AsRef<Path>) -> Result<(), TableError> {
        write_atomic(path.as_ref(), &self.to_json_vec())
    }

    /// The nodes of `axis` (its one implied node when the table does not have it).
    pub fn nodes(&self, axis: AxisName) -> &[f64] {
        &self.nodes[axis as usize]
    }
    /// Whether the table has `axis` (an absent one holds its implied node).
    pub fn has_axis(&self, axis: AxisName) -> bool {
        self.present[axis as usize]
    }
    /// The reference parameter set (a diameter node's physics is it scaled to the node).
    pub fn params(&self) -> &ParamSet {
        &self.file.params
    }
    pub fn has_rebound(&self) -> bool {
        self.file.quantities.has_rebound()
    }
    pub fn has_history_after(&self) -> bool {
        !self.file.quantities.history_after.is_empty()
    }
    pub fn checksum(&self) -> &str {
        &self.file.checksum
    }
    pub fn source(&self) -> Option<&Path> {
        self.source.as_deref()
    }
    /// What the file was read as, e.g. "wallimpact-table v2".
    pub fn origin(&self) -> &str {
        &self.origin
    }
    pub(crate) fn quantities(&self) -> &Quantities {
        &self.file.quantities
    }
    /// The DEM settings the table records.
    pub fn dem_settings(&self) -> &serde_json::Value {
        &self.file.dem_settings
    }
    pub(crate) fn reading_outcome(&self) -> Option<&ReadingOutcome> {
        self.file.reading_outcome.as_ref()
    }

    /// Record how the impacts of a settled-reading sweep ended (provenance: not checksummed).
    pub fn set_reading_outcome(&mut self, outcome: Option<ReadingOutcome>) {
        self.file.reading_outcome = outcome;
    }
    pub(crate) fn band(&self) -> Option<&Band> {
        self.file.band.as_ref()
    }
    /// Name for messages: the source path or `<memory>`.
    pub fn display_name(&self) -> String {
        self.source.as_ref().map_or_else(|| super::MEMORY.to_string(), |p| p.display().to_string())
    }
    /// Number of nodes of each axis, in axis order.
    pub fn shape(&self) -> [usize; 6] {
        std::array::from_fn(|i| self.nodes[i].len())
    }

    /// The one-carrier table at history node `i_h` and diameter node `i_d` (every remaining
    /// slice), the params scaled to that diameter: what the one-carrier API shows.
    pub fn slice_table(&self, i_h: usize, i_d: usize) -> Table {
        let [_, nd, nc, ns, na, nw] = self.shape();
        let per = nc * ns * na * nw;
        let r = (i_h * nd + i_d) * per..(i_h * nd + i_d + 1) * per;
        let q = &self.file.quantities;
        let cut = |v: &Vec<f64>| if v.is_empty() { vec![] } else { v[r.clone()].to_vec() };
        let cut3 = |v: &Vec<[f64; 3]>| if v.is_empty() { vec![] } else { v[r.clone()].to_vec() };
        let dia = self.nodes[1][i_d];
        let params = if self.present[1] {
            self.file.params.with_carrier_diameter(dia).expect("validated diameter node")
        } else {
            self.file.params.clone()
        };
        let mut dem_settings = self.file.dem_settings.clone();
        if self.present[0] && self.nodes[0][i_h] != 0.0 {
            if let Some(o) = dem_settings.as_object_mut() {
                o.insert("bare_share".into(), self.nodes[0][i_h].into());
            }
        }
        let mut d = TableData {
            format: FORMAT_NAME.into(),
            format_version: format::FORMAT_VERSION,
            generator: self.file.generator.clone(),
            created_utc: self.file.created_utc.clone(),
            params,
            wall: self.file.wall.clone(),
            dem_settings,
            orientation_seeds: self.file.orientation_seeds.clone(),
            grid_shape: vec![ns as u64, na as u64, nw as u64, nc as u64, 1],
            speed_m_s: self.nodes[3].clone(),
            angle_rad: self.nodes[4].clone(),
            spin_y_rad_s: self.nodes[5].clone(),
            coverage: self.nodes[2].clone(),
            carrier_diameter_m: vec![dia],
            detached_fraction: cut(&q.detached_fraction),
            north_fraction: cut(&q.north_fraction),
            south_fraction: cut(&q.south_fraction),
            deposited_fraction: cut(&q.deposited_fraction),
            detached_spread: cut(&q.detached_spread),
            restitution_normal: q.restitution_normal[r.clone()].to_vec(),
            restitution_tangential: q.restitution_tangential[r.clone()].to_vec(),
            rebound_velocity_over_speed: cut3(&q.rebound_velocity_over_speed),
            rebound_spin_rad_s: cut3(&q.rebound_spin_rad_s),
            history_after: cut(&q.history_after),
            notes: self.file.notes.clone(),
            reading_outcome: self.file.reading_outcome.clone(),
            band: self.file.band.clone(),
            checksum: String::new(),
        };
        d.checksum = format::checksum(&d);
        Table { data: d, source: self.source.clone() }
    }
}

impl From<&Table> for Grid {
    fn from(t: &Table) -> Grid {
        let mut g = Grid::from_data(&t.data, format!("{FORMAT_NAME} v{}", t.data.format_version));
        g.source = t.source.clone();
        g
    }
}

impl From<Table> for Grid {
    fn from(t: Table) -> Grid {
        Grid::from(&t)
    }
}

impl From<&SizedTable> for Grid {
    fn from(t: &SizedTable) -> Grid {
        let mut g = Grid::from_data(t.data(), format!("{FORMAT_NAME} v{}", t.format_version()));
        g.source = t.source().map(Path::to_path_buf);
        g
    }
}

impl From<SizedTable> for Grid {
    fn from(t: SizedTable) -> Grid {
        Grid::from(&t)
    }
}

impl From<&HistoryTable> for Grid {
    /// The slices stacked along the history axis (their flat order already is axis order).
    fn from(t: &HistoryTable) -> Grid {
        let slices = t.slice_data();
        let mut g = Grid::from_data(&slices[0], format!("{} v1", super::history::HISTORY_FORMAT_NAME));
        g.file.quantities = Quantities::default();
        for s in slices {
            g.file.quantities.append(&Quantities::of(s));
        }
        if let Some(o) = g.file.dem_settings.as_object_mut() {
            o.remove("bare_share");
        }
        g.nodes[0] = t.bare_share().to_vec();
        g.present[0] = true;
        g.file.axes = g.named_axes();
        g.file.checksum = t.checksum().to_string();
        g.source = t.source().map(Path::to_path_buf);
        g
    }
}

impl From<HistoryTable> for Grid {
    fn from(t: HistoryTable) -> Grid {
        Grid::from(&t)
    }
}

/// FNV-1a 64 over what the model and its physics read — the parameter set, wall, DEM
/// settings and seeds (as compact JSON), the axes (name, node count, nodes) and the
/// quantities (in the order of `docs/table-format.md`) — so that no edit of them passes
/// unseen; provenance (generator, date, notes) is not covered.
fn checksum(f: &GridFile) -> String {
    let mut h = format::Fnv(format::FNV_OFFSET);
    let provenance_free = serde_json::json!([f.params, f.wall, f.dem_settings, f.orientation_seeds]);
    h.bytes(serde_json::to_string(&provenance_free).expect("serializable").as_bytes());
    for a in &f.axes {
        h.bytes(a.name.as_bytes());
        h.bytes(&(a.nodes.len() as u64).to_le_bytes());
        for x in &a.nodes {
            h.bytes(&x.to_bits().to_le_bytes());
        }
    }
    let q = &f.quantities;
    for v in [&q.detached_fraction, &q.north_fraction, &q.south_fraction, &q.deposited_fraction, &q.detached_spread] {
        for x in v {
            h.bytes(&x.to_bits().to_le_bytes());
        }
    }
    for v in [&q.restitution_normal, &q.restitution_tangential] {
        for x in v {
            h.bytes(&x.map_or(u64::MAX, f64::to_bits).to_le_bytes());
        }
    }
    for v in [&q.rebound_velocity_over_speed, &q.rebound_spin_rad_s] {
        for x in v.iter().flatten() {
            h.bytes(&x.to_bits().to_le_bytes());
        }
    }
    for x in &q.history_after {
        h.bytes(&x.to_bits().to_le_bytes());
    }
    format!("fnv1a64:{:016x}", h.0)
}

/// The axes of a format-4 file in axis order, each known and checked, at most once each;
/// the implied node of every absent one filled in.
fn axes_of(axes: &[NamedAxis], params: &ParamSet) -> Result<([Vec<f64>; 6], [bool; 6]), Problem> {
    let mut nodes: [Vec<f64>; 6] = [vec![0.0], vec![params.carrier.diameter_m], vec![1.0], vec![], vec![], vec![]];
    let mut present = [false; 6];
    let mut last = None;
    for a in axes {
        let Some(i) = AXIS_NAMES.iter().position(|&n| n == a.name) else {
            return Err(Problem::Malformed(format!(
                "unknown axis `{}` (the axes are {})",
                excerpt(&a.name),
                AXIS_NAMES.join(", ")
            )));
        };
        if last.is_some_and(|l| i <= l) {
            return Err(Problem::Malformed(format!(
                "axis `{}` is out of order or repeated (the order is {})",
                AXIS_NAMES[i],
                AXIS_NAMES.join(", ")
            )));
        }
        last = Some(i);
        check_axis(AXIS_NAMES[i], &a.nodes)?;
        nodes[i] = a.nodes.clone();
        present[i] = true;
    }
    for i in 3..6 {
        if !present[i] {
            return Err(Problem::Malformed(format!(
                "missing axis `{}` (every table has speed, angle and spin)",
                AXIS_NAMES[i]
            )));
        }
    }
    if present[1] {
        for (i, &d) in nodes[1].iter().enumerate() {
            if let Err(e) = params.with_carrier_diameter(d) {
                return Err(Problem::Axis {
                    axis: "carrier_diameter_m",
                    detail: format!("node {i} = {d} m: the reference params cannot be scaled to it: {e}"),
                });
            }
        }
    }
    Ok((nodes, present))
}

/// Number of grid points, saturating (a declared product over the bound is refused by it).
fn points(nodes: &[Vec<f64>; 6]) -> u64 {
    nodes.iter().fold(1u64, |n, v| n.saturating_mul(v.len() as u64))
}

fn parse_v4(bytes: &[u8]) -> Result<Grid, Problem> {
    let probe: AxesProbe =
        serde_json::from_slice(bytes).map_err(|e| Problem::Malformed(format!("format 4 `axes`: {e}")))?;
    let declared = probe.axes.iter().fold(1u64, |n, a| n.saturating_mul(a.nodes.len() as u64));
    if declared > MAX_GRID_POINTS {
        let shape: Vec<usize> = probe.axes.iter().map(|a| a.nodes.len()).collect();
        return Err(Problem::GridTooLarge { declared: format!("{shape:?}"), limit: MAX_GRID_POINTS });
    }
    let file: GridFile = serde_json::from_slice(bytes).map_err(|e| Problem::Malformed(format!("format 4: {e}")))?;
    let (nodes, present) = validate_v4(&file)?;
    Ok(Grid { file, nodes, present, origin: format!("{FORMAT_NAME} v{GRID_FORMAT_VERSION}"), source: None })
}

/// Everything a model relies on in a format-4 file; the checksum last, so that a file with a
/// recognisable problem gets the specific message.
fn validate_v4(f: &GridFile) -> Result<([Vec<f64>; 6], [bool; 6]), Problem> {
    if f.format != FORMAT_NAME || f.format_version != GRID_FORMAT_VERSION {
        return Err(Problem::NotATable(format!("expected \"{FORMAT_NAME}\" version {GRID_FORMAT_VERSION}")));
    }
    f.params.clone().validate().map_err(|e| Problem::Params(e.to_string()))?;
    if f.generator.name.trim().is_empty() {
        return Err(Problem::Metadata("`generator.name` is empty".into()));
    }
    if f.wall.trim().is_empty() {
        return Err(Problem::Metadata("`wall` is empty".into()));
    }
    let mut seeds = f.orientation_seeds.clone();
    seeds.sort_unstable();
    if seeds.is_empty() {
        return Err(Problem::Metadata("`orientation_seeds` is empty".into()));
    }
    if let Some(w) = seeds.windows(2).find(|w| w[0] == w[1]) {
        return Err(Problem::Metadata(format!("orientation seed {} appears twice", w[0])));
    }
    let (nodes, present) = axes_of(&f.axes, &f.params)?;
    let n64 = points(&nodes);
    if n64 > MAX_GRID_POINTS {
        return Err(Problem::GridTooLarge {
            declared: format!("{:?}", nodes.iter().map(Vec::len).collect::<Vec<_>>()),
            limit: MAX_GRID_POINTS,
        });
    }
    let n = n64 as usize;
    let q = &f.quantities;
    let mut lens = vec![
        ("detached_fraction", q.detached_fraction.len()),
        ("north_fraction", q.north_fraction.len()),
        ("south_fraction", q.south_fraction.len()),
        ("deposited_fraction", q.deposited_fraction.len()),
        ("detached_spread", q.detached_spread.len()),
        ("restitution_normal", q.restitution_normal.len()),
        ("restitution_tangential", q.restitution_tangential.len()),
    ];
    if q.has_rebound() || !q.rebound_spin_rad_s.is_empty() {
        lens.push(("rebound_velocity_over_speed", q.rebound_velocity_over_speed.len()));
        lens.push(("rebound_spin_rad_s", q.rebound_spin_rad_s.len()));
    }
    // A history axis needs the state after each impact (it chains); a table at one state
    // (a history slice) may carry it without the axis.
    if present[0] && q.history_after.is_empty() {
        return Err(Problem::Malformed("a `history` axis needs the quantity `history_after`".into()));
    }
    if !q.history_after.is_empty() {
        lens.push(("history_after", q.history_after.len()));
    }
    for (name, len) in lens {
        if len != n {
            return Err(Problem::ShapeMismatch(format!(
                "quantity `{name}` has {len} values, the axes {:?} need {n}",
                nodes.iter().map(Vec::len).collect::<Vec<_>>()
            )));
        }
    }
    let [_, nd, nc, ns, na, nw] = std::array::from_fn::<usize, 6, _>(|i| nodes[i].len());
    let _ = nd;
    for k in 0..n {
        let (i_w, i_a, i_s, i_c) = (k % nw, (k / nw) % na, (k / (nw * na)) % ns, (k / (nw * na * ns)) % nc);
        let at = GridPoint {
            i_speed: i_s as u32,
            i_angle: i_a as u32,
            i_spin: i_w as u32,
            i_coverage: i_c as u32,
            speed_m_s: nodes[3][i_s],
            angle_rad: nodes[4][i_a],
            spin_y_rad_s: nodes[5][i_w],
            coverage: nodes[2][i_c],
        };
        let outer = k / (nw * na * ns * nc);
        let in_slice = |p: Problem| {
            if outer == 0 {
                return p;
            }
            let (i_h, i_d) = (outer / nd, outer % nd);
            Problem::Axis {
                axis: "history",
                detail: format!(
                    "in the slice at history {} and carrier diameter {} m: {p}",
                    nodes[0][i_h], nodes[1][i_d]
                ),
            }
        };
        format::check_point(&q.values(k), at, i_s == 0 || i_a == 0).map_err(in_slice)?;
        if let Some(&h) = q.history_after.get(k) {
            if !(h.is_finite() && (0.0..=1.0).contains(&h)) {
                return Err(in_slice(Problem::ValueOutOfRange {
                    grid: "history_after",
                    at,
                    value: h,
                    range: "[0, 1]",
                }));
            }
        }
    }
    let computed = checksum(f);
    if f.checksum != computed {
        return Err(Problem::ChecksumMismatch { stored: excerpt(&f.checksum), computed });
    }
    Ok((nodes, present))
}
