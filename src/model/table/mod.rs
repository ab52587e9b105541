//! DEM lookup tables: format, loading, interpolation (docs/design.md §5, `docs/table-format.md`).
//!
//! - [`Grid`]: any table in memory — up to six named axes (history, carrier diameter, remaining
//!   load, speed, angle, spin) and named quantities over them. [`Grid::load`] is the one reader:
//!   format 4 (named axes) and every older file (formats 1–3, history tables v1) load into it.
//! - [`TableModel`]: the one model, multilinear over whatever axes the table has, a
//!   [`DetachmentModel`]; `SizedTableModel` and `HistoryTableModel` are its older names.
//! - [`Table`], [`SizedTable`], [`HistoryTable`]: the older one-kind forms the sweep writes
//!   ([`TableBuilder`] fills a [`Table`] point by point); each converts into a [`Grid`].
//!
//! [`DetachmentModel`]: crate::model::DetachmentModel

pub mod band;
mod builder;
mod csv;
mod error;
mod format;
pub mod grid;
pub mod history;
mod interp;
mod sized;
pub mod synthetic;

pub use crate::fileio::{WriteError, WriteStep};
pub use crate::model::Answer;
pub use crate::model::ReboundState;
pub use builder::{utc_now_iso8601, Axes, TableBuilder, TableMeta};
pub use error::{GridPoint, Problem, TableError};
pub use format::MAX_CARRIER_DIAMETER_M;
pub use format::{
    Band, BandEnd, Generator, NodeRebound, PointValues, ReadingOutcome, FORMAT_NAME, FORMAT_VERSION, FRACTION_SUM_TOL,
    MAX_FILE_BYTES, MAX_GRID_POINTS, SUPPORTED_VERSIONS,
};
pub use grid::{AxisName, Grid, GRID_FORMAT_VERSION};
pub use history::HistoryTable;
/// What `wi_model_describe` says of a table's reading (figure captions say the same).
pub(crate) use interp::reading_of;
pub use interp::{Bracketing, HistoryEvaluation, Rebound, TableModel};
pub use sized::{load_model, SizedTable};

/// The one model under the name it had when tables with a diameter axis had their own.
pub type SizedTableModel = TableModel;
/// The one model under the name it had when history tables had their own.
pub type HistoryTableModel = TableModel;

use format::TableData;
use std::io::Read;
use std::path::{Path, PathBuf};

const MEMORY: &str = "<memory>";

/// A validated lookup table. Equality compares content, not where it was read from.
#[derive(Debug, Clone)]
pub struct Table {
    data: TableData,
    source: Option<PathBuf>,
}

impl PartialEq for Table {
    fn eq(&self, other: &Self) -> bool {
        self.data == other.data
    }
}

impl Table {
    /// Read and validate a table file. Refuses files over [`MAX_FILE_BYTES`] before reading
    /// them and declared grids over [`MAX_GRID_POINTS`] before parsing their values.
    /// A file with a carrier-diameter axis of more than one node (or whose one node is not
    /// its params' carrier) is refused: read it with [`SizedTable::load`] or [`load_model`].
    pub fn load(path: impl AsRef<Path>) -> Result<Table, TableError> {
        let path = path.as_ref();
        let data = load_data(path)?;
        one_diameter(&data).map_err(|p| TableError::new(path.display().to_string(), p))?;
        Ok(Table { data, source: Some(path.to_path_buf()) })
    }

    /// Parse and validate a table from bytes (errors name the file `<memory>`); refuses a
    /// diameter axis as [`Table::load`] does.
    pub fn from_slice(bytes: &[u8]) -> Result<Table, TableError> {
        let data = parse_data(bytes)?;
        one_diameter(&data).map_err(|p| TableError::new(MEMORY, p))?;
        Ok(Table { data, source: None })
    }
}

/// Read and validate any table file (every format version, any diameter axis).
pub(crate) fn load_data(path: &Path) -> Result<TableData, TableError> {
    parse_file_bytes(&read_file(path)?, path)
}

/// Parse and validate the bytes of the table file `path` (errors name it).
pub(crate) fn parse_file_bytes(bytes: &[u8], path: &Path) -> Result<TableData, TableError> {
    parse_named(bytes, path.display().to_string())
}

/// Parse and validate table bytes; errors name them `name`.
fn parse_named(bytes: &[u8], name: String) -> Result<TableData, TableError> {
    format::parse(bytes).and_then(|d| format::validate(&d).map(|()| d)).map_err(|p| TableError::new(name, p))
}

/// A table file's bytes, refused over [`MAX_FILE_BYTES`] before and while reading.
pub(crate) fn read_file(path: &Path) -> Result<Vec<u8>, TableError> {
    let name = path.display().to_string();
    let err = |p| TableError::new(name.clone(), p);
    let io = |e: std::io::Error| match e.kind() {
        std::io::ErrorKind::NotFound => Problem::NotFound,
        _ => Problem::Unreadable(e.to_string()),
    };
    let file = std::fs::File::open(path).map_err(|e| err(io(e)))?;
    if let Ok(m) = file.metadata() {
        if m.is_dir() {
            return Err(err(Problem::Unreadable("it is a directory".into())));
        }
        if m.len() > MAX_FILE_BYTES {
            return Err(err(Problem::FileTooLarge { bytes: m.len(), limit: MAX_FILE_BYTES }));
        }
    }
    // The size may lie (a pipe, a growing file): never read more than the limit + 1.
    let mut bytes = Vec::new();
    file.take(MAX_FILE_BYTES + 1).read_to_end(&mut bytes).map_err(|e| err(io(e)))?;
    if bytes.len() as u64 > MAX_FILE_BYTES {
        return Err(err(Problem::FileTooLarge { bytes: bytes.len() as u64, limit: MAX_FILE_BYTES }));
    }
    Ok(bytes)
}

/// Parse and validate any table from bytes (errors name the file `<memory>`).
pub(crate) fn parse_data(bytes: &[u8]) -> Result<TableData, TableError> {
    parse_named(bytes, MEMORY.to_string())
}

/// A [`Table`] is one carrier: no diameter axis, or one node that is its params' carrier.
fn one_diameter(d: &TableData) -> Result<(), Problem> {
    let nodes = &d.carrier_diameter_m;
    if nodes.is_empty() || (nodes.len() == 1 && nodes[0] == d.params.carrier.diameter_m) {
        return Ok(());
    }
    Err(Problem::Axis {
        axis: "carrier_diameter_m",
        detail: format!(
            "{} carrier diameter node(s) beside the reference params' {} m: a sized table (read it with \
             `SizedTable::load` or `model::table::load_model`)",
            nodes.len(),
            d.params.carrier.diameter_m
        ),
    })
}

impl Table {
    /// The table as pretty-printed JSON (floats in shortest round-trip form).
    pub fn to_json_vec(&self) -> Vec<u8> {
        let mut v = serde_json::to_vec_pretty(&self.data).expect("a validated table serializes");
        v.push(b'\n');
        v
    }

    /// Write the JSON file atomically (temporary file in the same directory, then rename),
    /// so a reader never sees half a table and a failed write leaves the old file.
    pub fn write_json(&self, path: impl AsRef<Path>) -> Result<(), TableError> {
        write_atomic(path.as_ref(), &self.to_json_vec())
    }

    /// Write the CSV export atomically (see [`Table::to_csv_string`]).
    pub fn write_csv(&self, path: impl AsRef<Path>) -> Result<(), TableError> {
        write_atomic(path.as_ref(), self.to_csv_string().as_bytes())
    }

    /// One row per grid point: speed_m_s, angle_deg, spin_y_rad_s and every value; `#`
    /// comment lines with the provenance first. Undefined restitution is an empty cell.
    pub fn to_csv_string(&self) -> String {
        csv::to_csv(self)
    }

    /// The file it was loaded from, if any.
    pub fn source(&self) -> Option<&Path> {
        self.source.as_deref()
    }
    pub fn generator(&self) -> &Generator {
        &self.data.generator
    }
    pub fn created_utc(&self) -> &str {
        &self.data.created_utc
    }
    pub fn params(&self) -> &crate::params::ParamSet {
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
    pub fn notes(&self) -> Option<&str> {
        self.data.notes.as_deref()
    }
    pub fn checksum(&self) -> &str {
        &self.data.checksum
    }
    /// How the impacts ended, for a table read at the settled end (None otherwise).
    pub fn reading_outcome(&self) -> Option<&ReadingOutcome> {
        self.data.reading_outcome.as_ref()
    }
    /// The tables at the ends of the measured range of one parameter, if attached.
    pub fn band(&self) -> Option<&Band> {
        self.data.band.as_ref()
    }
    /// The same table with its reading outcome (metadata: the checksum is unchanged).
    pub fn with_reading_outcome(mut self, outcome: Option<ReadingOutcome>) -> Table {
        self.data.reading_outcome = outcome;
        self
    }
    /// The same table with a band attached (metadata: the checksum is unchanged). The
    /// caller checks that the ends are the same grid ([`crate::model::table::check_band_end`]).
    pub fn with_band(mut self, band: Option<Band>) -> Table {
        self.data.band = band;
        self
    }
    pub fn speed_m_s(&self) -> &[f64] {
        &self.data.speed_m_s
    }
    pub fn angle_rad(&self) -> &[f64] {
        &self.data.angle_rad
    }
    pub fn spin_y_rad_s(&self) -> &[f64] {
        &self.data.spin_y_rad_s
    }
    /// Remaining-fraction nodes (`[1.0]` for a table of fully loaded carriers only).
    pub fn coverage(&self) -> &[f64] {
        self.data.coverage_nodes()
    }
    /// The carrier diameter this table answers for [m] (its params' carrier).
    pub fn carrier_diameter_m(&self) -> f64 {
        self.data.params.carrier.diameter_m
    }
    pub fn format_version(&self) -> u32 {
        self.data.format_version
    }
    /// The bare share after the impact at every node (flat order of `docs/table-format.md`),
    /// empty unless the table is a history slice.
    pub fn history_after(&self) -> &[f64] {
        &self.data.history_after
    }
    /// The bare share this table's thinned starts were made with (`dem_settings.bare_share`,
    /// 0 when absent: the uniform thinning).
    pub fn bare_share(&self) -> f64 {
        self.data.dem_settings.get("bare_share").and_then(|v| v.as_f64()).unwrap_or(0.0)
    }
    /// The same table with a `history_after` grid (one value per node, flat order), validated
    /// and checksummed again.
    pub fn with_history_after(mut self, history_after: Vec<f64>) -> Result<Table, TableError> {
        self.data.history_after = history_after;
        self.data.checksum = format::checksum(&self.data);
        format::validate(&self.data).map_err(|p| TableError::new(self.display_name(), p))?;
        Ok(self)
    }
    /// Whether the table carries the carrier's rebound (velocity and spin after impact).
    pub fn has_rebound(&self) -> bool {
        self.data.has_rebound()
    }
    /// [n_speed, n_angle, n_spin] of one coverage slice.
    pub fn shape(&self) -> [usize; 3] {
        let (a, b, c) = self.data.n();
        [a, b, c]
    }
    /// The values at a grid node of the full-load slice, `None` outside the grid.
    pub fn values_at(&self, i_speed: usize, i_angle: usize, i_spin: usize) -> Option<PointValues> {
        self.values_at_coverage(self.coverage().len() - 1, i_speed, i_angle, i_spin)
    }
    /// The values at a grid node of coverage slice `i_cov`, `None` outside the grid.
    pub fn values_at_coverage(
        &self,
        i_cov: usize,
        i_speed: usize,
        i_angle: usize,
        i_spin: usize,
    ) -> Option<PointValues> {
        let [ns, na, nw] = self.shape();
        (i_speed < ns && i_angle < na && i_spin < nw && i_cov < self.coverage().len())
            .then(|| self.data.values(self.data.flat_c(i_cov, i_speed, i_angle, i_spin)))
    }
    /// Name for messages: the source path or `<memory>`.
    pub(crate) fn display_name(&self) -> String {
        self.source.as_ref().map_or_else(|| MEMORY.to_string(), |p| p.display().to_string())
    }
}

fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), TableError> {
    crate::fileio::write_atomic(path, bytes).map_err(|e| TableError::new(path.display().to_string(), Problem::Write(e)))
}
