//! Tables with a carrier-diameter axis (format 3, docs/design.md §8, `docs/table-format.md`).
//!
//! A [`SizedTable`] is a stack of one-carrier tables, one per diameter node, sharing axes,
//! wall, DEM settings and seeds; its `params` is the reference set and slice `i` holds the DEM
//! of `params.with_carrier_diameter(d_i)`. A [`SizedTableModel`] holds one [`TableModel`] per
//! node (through its public API only) and interpolates linearly between the two nodes around
//! the queried diameter. [`load_model`] returns the right model for any table file.

use super::format::{self, TableData, FORMAT_VERSION};
use super::history::{HistoryTable, HistoryTableModel};
use super::{
    csv, load_data, parse_data, parse_file_bytes, read_file, write_atomic, Problem, Table, TableError, TableModel,
    MEMORY,
};
use crate::model::{DetachmentModel, Evaluation, Impact, ReboundState, DIAMETER_MATCH};
use crate::params::ParamSet;
use std::path::{Path, PathBuf};

/// A validated table of any format version, with or without a carrier-diameter axis.
#[derive(Debug, Clone)]
pub struct SizedTable {
    data: TableData,
    source: Option<PathBuf>,
}

impl PartialEq for SizedTable {
    fn eq(&self, other: &Self) -> bool {
        self.data == other.data
    }
}

impl From<Table> for SizedTable {
    fn from(t: Table) -> Self {
        SizedTable { data: t.data, source: t.source }
    }
}

impl SizedTable {
    /// Read and validate any table file (the limits of [`Table::load`]).
    pub fn load(path: impl AsRef<Path>) -> Result<SizedTable, TableError> {
        let path = path.as_ref();
        Ok(SizedTable { data: load_data(path)?, source: Some(path.to_path_buf()) })
    }

    /// Parse and validate any table from bytes.
    pub fn from_slice(bytes: &[u8]) -> Result<SizedTable, TableError> {
        Ok(SizedTable { data: parse_data(bytes)?, source: None })
    }

    /// Join one-carrier tables (one per diameter, in increasing diameter) into a table with a
    /// diameter axis. `reference` becomes the file's `params`; each slice must hold exactly
    /// `reference.with_carrier_diameter(d)` for its own diameter d, and all slices the same
    /// axes, wall, DEM settings, seeds and grids (rebound or not). Generator, creation time and
    /// notes are the first slice's.
    pub fn from_slices(reference: ParamSet, slices: &[Table]) -> Result<SizedTable, TableError> {
        let bad = |detail: String| TableError::new("<builder>", Problem::Builder(detail));
        let first = slices.first().ok_or_else(|| bad("no diameter slices given".into()))?;
        if slices.iter().any(|t| !t.data.history_after.is_empty()) {
            return Err(bad("a history slice (with `history_after`) cannot be a diameter slice".into()));
        }
        let f = &first.data;
        let mut data = TableData {
            format_version: FORMAT_VERSION,
            params: reference.clone(),
            carrier_diameter_m: Vec::with_capacity(slices.len()),
            detached_fraction: vec![],
            history_after: vec![],
            north_fraction: vec![],
            south_fraction: vec![],
            deposited_fraction: vec![],
            detached_spread: vec![],
            restitution_normal: vec![],
            restitution_tangential: vec![],
            rebound_velocity_over_speed: vec![],
            rebound_spin_rad_s: vec![],
            checksum: String::new(),
            ..f.clone()
        };
        for (i, s) in slices.iter().enumerate() {
            let d = &s.data;
            let dia = d.params.carrier.diameter_m;
            let want = reference.with_carrier_diameter(dia).map_err(|e| bad(format!("slice {i}: {e}")))?;
            if d.params != want {
                return Err(bad(format!(
                    "slice {i} ({dia} m): its params are not the reference's scaled to its diameter (docs/design.md §8)"
                )));
            }
            let same = d.speed_m_s == f.speed_m_s
                && d.angle_rad == f.angle_rad
                && d.spin_y_rad_s == f.spin_y_rad_s
                && d.coverage_nodes() == f.coverage_nodes()
                && d.wall == f.wall
                && d.dem_settings == f.dem_settings
                && d.orientation_seeds == f.orientation_seeds
                && d.has_rebound() == f.has_rebound()
                && d.n_diameter() == 1;
            if !same {
                return Err(bad(format!(
                    "slice {i} ({dia} m) differs from slice 0 in axes, wall, DEM settings, seeds or rebound grids"
                )));
            }
            data.carrier_diameter_m.push(dia);
            data.detached_fraction.extend(&d.detached_fraction);
            data.north_fraction.extend(&d.north_fraction);
            data.south_fraction.extend(&d.south_fraction);
            data.deposited_fraction.extend(&d.deposited_fraction);
            data.detached_spread.extend(&d.detached_spread);
            data.restitution_normal.extend(&d.restitution_normal);
            data.restitution_tangential.extend(&d.restitution_tangential);
            data.rebound_velocity_over_speed.extend(&d.rebound_velocity_over_speed);
            data.rebound_spin_rad_s.extend(&d.rebound_spin_rad_s);
        }
        let (ns, na, nw) = data.n();
        let nc = data.coverage_nodes().len();
        // A version-2 slice has no coverage field when full-load only; version 3 always has it.
        data.coverage = data.coverage_nodes().to_vec();
        data.grid_shape = vec![ns as u64, na as u64, nw as u64, nc as u64, slices.len() as u64];
        data.checksum = format::checksum(&data);
        format::validate(&data).map_err(|p| TableError::new("<builder>", p))?;
        Ok(SizedTable { data, source: None })
    }

    /// The carrier-diameter nodes [m] (the params' carrier alone for a table without the axis).
    pub fn carrier_diameter_m(&self) -> Vec<f64> {
        self.data.diameter_nodes()
    }

    /// The reference parameter set (each slice's physics derives from it).
    pub fn params(&self) -> &ParamSet {
        &self.data.params
    }
    pub fn wall(&self) -> &str {
        &self.data.wall
    }
    pub fn dem_settings(&self) -> &serde_json::Value {
        &self.data.dem_settings
    }
    pub fn orientation_seeds(&self) -> &[u64] {
        &self.data.orientation_seeds
    }
    pub fn format_version(&self) -> u32 {
        self.data.format_version
    }
    pub fn checksum(&self) -> &str {
        &self.data.checksum
    }
    pub fn generator(&self) -> &super::Generator {
        &self.data.generator
    }
    pub fn source(&self) -> Option<&Path> {
        self.source.as_deref()
    }

    /// Whether this is a plain one-carrier table (no axis, or one node at the params' carrier).
    pub fn is_one_carrier(&self) -> bool {
        let n = &self.data.carrier_diameter_m;
        n.is_empty() || (n.len() == 1 && n[0] == self.data.params.carrier.diameter_m)
    }

    /// The one-carrier table of each diameter node, in order: params scaled to the node, the
    /// node's slice of every grid, checksum recomputed. A one-carrier table gives itself back.
    pub fn slices(&self) -> Vec<Table> {
        if self.is_one_carrier() {
            return vec![Table { data: self.data.clone(), source: self.source.clone() }];
        }
        let d = &self.data;
        let per = d.diameter_slice_len();
        let (ns, na, nw) = d.n();
        let nc = d.coverage_nodes().len();
        d.carrier_diameter_m
            .iter()
            .enumerate()
            .map(|(i, &dia)| {
                let r = i * per..(i + 1) * per;
                let mut s = TableData {
                    format_version: FORMAT_VERSION,
                    // Validated: every node scales (format::validate_diameter_axis).
                    params: d.params.with_carrier_diameter(dia).expect("validated diameter node"),
                    grid_shape: vec![ns as u64, na as u64, nw as u64, nc as u64, 1],
                    coverage: d.coverage_nodes().to_vec(),
                    carrier_diameter_m: vec![dia],
                    detached_fraction: d.detached_fraction[r.clone()].to_vec(),
                    history_after: vec![],
                    north_fraction: d.north_fraction[r.clone()].to_vec(),
                    south_fraction: d.south_fraction[r.clone()].to_vec(),
                    deposited_fraction: d.deposited_fraction[r.clone()].to_vec(),
                    detached_spread: d.detached_spread[r.clone()].to_vec(),
                    restitution_normal: d.restitution_normal[r.clone()].to_vec(),
                    restitution_tangential: d.restitution_tangential[r.clone()].to_vec(),
                    rebound_velocity_over_speed: if d.has_rebound() {
                        d.rebound_velocity_over_speed[r.clone()].to_vec()
                    } else {
                        vec![]
                    },
                    rebound_spin_rad_s: if d.has_rebound() { d.rebound_spin_rad_s[r].to_vec() } else { vec![] },
                    checksum: String::new(),
                    ..d.clone()
                };
                s.checksum = format::checksum(&s);
                Table { data: s, source: self.source.clone() }
            })
            .collect()
    }

    /// The table as pretty-printed JSON.
    pub fn to_json_vec(&self) -> Vec<u8> {
        let mut v = serde_json::to_vec_pretty(&self.data).expect("a validated table serializes");
        v.push(b'\n');
        v
    }
    /// Write the JSON file atomically.
    pub fn write_json(&self, path: impl AsRef<Path>) -> Result<(), TableError> {
        write_atomic(path.as_ref(), &self.to_json_vec())
    }
    /// One row per grid point; a `carrier_diameter_m` column when there is more than one node.
    pub fn to_csv_string(&self) -> String {
        csv::to_csv_data(&self.data)
    }
    /// Write the CSV export atomically.
    pub fn write_csv(&self, path: impl AsRef<Path>) -> Result<(), TableError> {
        write_atomic(path.as_ref(), self.to_csv_string().as_bytes())
    }
    fn display_name(&self) -> String {
        self.source.as_ref().map_or_else(|| MEMORY.to_string(), |p| p.display().to_string())
    }
}

/// The model of any table file, as the file declares it.
// Held once per process, moved into its final home (a Box or the C ABI's model): the
// variants' sizes do not matter.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone)]
pub enum AnyTableModel {
    /// A table of one carrier (formats 1–3).
    One(TableModel),
    /// A table with a carrier-diameter axis (format 3).
    Sized(SizedTableModel),
    /// A history table (bare-share slices, `docs/repeated-impacts.md`).
    History(HistoryTableModel),
}

impl AnyTableModel {
    /// Read a table file once and build the model it declares; errors name the file.
    pub fn load(path: impl AsRef<Path>) -> Result<AnyTableModel, TableError> {
        let path = path.as_ref();
        let bytes = read_file(path)?;
        if HistoryTable::declared_in(&bytes) {
            return Ok(AnyTableModel::History(HistoryTableModel::new(HistoryTable::from_file_bytes(&bytes, path)?)));
        }
        let t = SizedTable { data: parse_file_bytes(&bytes, path)?, source: Some(path.to_path_buf()) };
        Ok(if t.is_one_carrier() {
            AnyTableModel::One(TableModel::new(t.slices().remove(0)))
        } else {
            AnyTableModel::Sized(SizedTableModel::new(t))
        })
    }

    /// The model behind the trait.
    pub fn boxed(self) -> Box<dyn DetachmentModel> {
        match self {
            AnyTableModel::One(m) => Box::new(m),
            AnyTableModel::Sized(m) => Box::new(m),
            AnyTableModel::History(m) => Box::new(m),
        }
    }
}

/// The model of any table file: a [`TableModel`] for a one-carrier table, a
/// [`SizedTableModel`] for one with a carrier-diameter axis, a [`HistoryTableModel`] for a
/// history table ([`AnyTableModel::load`]).
pub fn load_model(path: impl AsRef<Path>) -> Result<Box<dyn DetachmentModel>, TableError> {
    AnyTableModel::load(path).map(AnyTableModel::boxed)
}

/// Linear interpolation between diameter slices: the one-diameter calls go to the reference
/// slice's own [`TableModel`], `evaluate_sized` to one model over every slice (the impact
/// bracketed once for both slices around the diameter).
#[derive(Debug, Clone)]
pub struct SizedTableModel {
    models: Box<[TableModel]>,
    /// Every diameter slice in one grid (`TableModel::over_diameters`).
    grid: TableModel,
    nodes: Box<[f64]>,
    /// The node the one-diameter methods answer at: the reference diameter's, or the nearest.
    reference: usize,
    /// Whether the reference diameter is that node (within [`DIAMETER_MATCH`]).
    reference_is_node: bool,
    name: String,
    table: SizedTable,
}

impl SizedTableModel {
    pub fn new(table: SizedTable) -> SizedTableModel {
        let nodes: Box<[f64]> = table.carrier_diameter_m().into();
        let models: Box<[TableModel]> = table.slices().into_iter().map(TableModel::new).collect();
        let d_ref = table.params().carrier.diameter_m;
        let reference = (0..nodes.len())
            .min_by(|&a, &b| (nodes[a] / d_ref).ln().abs().total_cmp(&(nodes[b] / d_ref).ln().abs()))
            .expect("at least one node");
        let reference_is_node = ((nodes[reference] - d_ref) / d_ref).abs() <= DIAMETER_MATCH;
        let grid = TableModel::over_diameters(&table.data, reference, models[reference].table().clone());
        SizedTableModel { models, grid, nodes, reference, reference_is_node, name: table.display_name(), table }
    }

    /// Load a table file (any version, with or without a diameter axis).
    pub fn load(path: impl AsRef<Path>) -> Result<SizedTableModel, TableError> {
        SizedTable::load(path).map(SizedTableModel::new)
    }

    pub fn table(&self) -> &SizedTable {
        &self.table
    }
    /// The per-diameter models, in node order.
    pub fn slice_models(&self) -> &[TableModel] {
        &self.models
    }
    pub fn carrier_diameter_nodes_m(&self) -> &[f64] {
        &self.nodes
    }

    /// `flag` set on a one-diameter answer when the reference diameter is not a node.
    #[inline(always)]
    fn flag(&self, mut e: Evaluation) -> Evaluation {
        e.clamped |= !self.reference_is_node;
        e
    }
}

impl DetachmentModel for SizedTableModel {
    #[inline]
    fn evaluate(&self, impact: &Impact) -> Evaluation {
        self.flag(self.models[self.reference].evaluate(impact))
    }
    #[inline]
    fn fraction(&self, impact: &Impact) -> (f64, bool) {
        let (f, c) = self.models[self.reference].fraction(impact);
        (f, c | !self.reference_is_node)
    }
    #[inline]
    fn evaluate_remaining(&self, impact: &Impact, remaining: f64) -> Evaluation {
        self.flag(self.models[self.reference].evaluate_remaining(impact, remaining))
    }
    #[inline]
    fn rebound_state(&self, impact: &Impact, remaining: f64) -> Option<ReboundState> {
        let mut r = self.models[self.reference].rebound_state(impact, remaining)?;
        r.clamped |= !self.reference_is_node;
        Some(r)
    }
    #[inline]
    fn evaluate_rebound(&self, impact: &Impact, remaining: f64) -> Option<(Evaluation, ReboundState)> {
        let (e, mut r) = self.models[self.reference].evaluate_rebound(impact, remaining)?;
        r.clamped |= !self.reference_is_node;
        Some((self.flag(e), r))
    }
    fn carrier_diameter_range_m(&self) -> (f64, f64) {
        (self.nodes[0], self.nodes[self.nodes.len() - 1])
    }
    /// Linear in the diameter between the two neighbouring slices' answers (detachment and
    /// rebound); outside the axis the end slice answers, flagged clamped.
    #[inline]
    fn evaluate_sized(
        &self,
        impact: &Impact,
        remaining: f64,
        carrier_diameter_m: f64,
    ) -> (Evaluation, Option<ReboundState>) {
        self.grid.evaluate_sized(impact, remaining, carrier_diameter_m)
    }
    #[inline]
    fn fraction_remaining(&self, impact: &Impact, remaining: f64) -> (f64, bool) {
        let (f, c) = self.models[self.reference].fraction_remaining(impact, remaining);
        (f, c | !self.reference_is_node)
    }
    fn describe(&self) -> String {
        let t = &self.table;
        let um_of = |d: f64| (d * 1e9).round() / 1e3;
        let um: Vec<String> = self.nodes.iter().map(|&d| format!("{}", um_of(d))).collect();
        format!(
            "Sized DEM lookup table `{}` (format v{}, {}): carrier-diameter axis carrier_diameter_m with {} nodes \
             [{}] µm, linear between neighbouring diameter slices, clamped and flagged outside [{}, {}] µm; \
             reference parameter set `{}` ({} µm carrier{}), each slice = the reference scaled to its diameter \
             (density, Eq. 8 coverage and surface energy kept, docs/design.md §8); calls without a diameter answer \
             at the {} µm slice{}. Per slice: {}",
            self.name,
            t.format_version(),
            t.checksum(),
            self.nodes.len(),
            um.join(", "),
            um_of(self.nodes[0]),
            um_of(self.nodes[self.nodes.len() - 1]),
            t.params().name,
            um_of(t.params().carrier.diameter_m),
            if self.reference_is_node { ", a node" } else { ", not a node" },
            um_of(self.nodes[self.reference]),
            if self.reference_is_node { "" } else { " (the nearest node; flagged clamped)" },
            self.models[self.reference].describe()
        )
    }
}
