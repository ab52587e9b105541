//! Errors of reading, building and writing tables: always the file and the problem.

use std::fmt;

/// A grid point, named by its indices and its coordinates, for messages.
#[derive(Debug, Clone, Copy, PartialEq)]
/// Indices are u32 (grids hold at most 10^7 points) to keep errors small.
pub struct GridPoint {
    pub i_speed: u32,
    pub i_angle: u32,
    pub i_spin: u32,
    /// Index on the coverage axis (0 on a table without one).
    pub i_coverage: u32,
    pub speed_m_s: f64,
    pub angle_rad: f64,
    pub spin_y_rad_s: f64,
    /// Remaining API fraction of the full load (1 on a table without a coverage axis).
    pub coverage: f64,
}

impl fmt::Display for GridPoint {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "grid point [{}][{}][{}] (speed {} m/s, angle {}°, spin_y {} rad/s)",
            self.i_speed,
            self.i_angle,
            self.i_spin,
            self.speed_m_s,
            self.angle_rad.to_degrees(),
            self.spin_y_rad_s
        )?;
        if self.coverage != 1.0 {
            write!(f, " at coverage {} [{}]", self.coverage, self.i_coverage)?;
        }
        Ok(())
    }
}

/// What is wrong with a table. [`TableError`] adds which file.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum Problem {
    #[error("file not found")]
    NotFound,
    #[error("cannot read the file: {0}")]
    Unreadable(String),
    #[error("file is {bytes} bytes, over the limit of {limit} bytes for a table")]
    FileTooLarge { bytes: u64, limit: u64 },
    #[error("file is empty")]
    Empty,
    #[error("file is truncated (JSON ends early at line {line}, column {column})")]
    Truncated { line: usize, column: usize },
    #[error("not valid JSON at line {line}, column {column}: {detail}")]
    NotJson { line: usize, column: usize, detail: String },
    #[error("not a wallimpact table: {0}")]
    NotATable(String),
    #[error("unsupported format_version {found} (this reader reads versions {supported})")]
    UnsupportedVersion { found: String, supported: &'static str },
    #[error("grid_shape {declared} declares more than {limit} grid points; refused before reading the values")]
    GridTooLarge { declared: String, limit: u64 },
    #[error("malformed table: {0}")]
    Malformed(String),
    #[error("parameter set: {0}")]
    Params(String),
    #[error("metadata: {0}")]
    Metadata(String),
    #[error("axis `{axis}`: {detail}")]
    Axis { axis: &'static str, detail: String },
    #[error("axis `{axis}` must start with the boundary node 0 (where η = 0), but starts at {first}")]
    MissingBoundary { axis: &'static str, first: f64 },
    #[error("shape mismatch: {0}")]
    ShapeMismatch(String),
    #[error("`{grid}` at {at}: value {value} outside {range}")]
    ValueOutOfRange { grid: &'static str, at: GridPoint, value: f64, range: &'static str },
    #[error("`{grid}` at {at}: value is not finite")]
    NotFinite { grid: &'static str, at: GridPoint },
    #[error("`{grid}` at {at} is {value}, but on a boundary row (speed 0 or angle 0) it must be exactly 0")]
    BoundaryNotZero { grid: &'static str, at: GridPoint, value: f64 },
    #[error("inconsistent fractions at {at}: {detail}")]
    Inconsistent { at: GridPoint, detail: String },
    #[error("checksum mismatch: file says {stored}, its data gives {computed} (corrupted or edited by hand)")]
    ChecksumMismatch { stored: String, computed: String },
    #[error("builder: {0}")]
    Builder(String),
    #[error("incomplete: {missing} grid points never set, the first is {first}")]
    Incomplete { missing: usize, first: GridPoint },
    #[error("cannot write: {0}")]
    Write(crate::fileio::WriteError),
}

/// A table could not be read, built or written: which file and what is wrong.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("table `{file}`: {problem}")]
pub struct TableError {
    /// The path as given, or `<memory>` / `<builder>` when there is no file.
    pub file: String,
    pub problem: Problem,
}

impl TableError {
    pub(crate) fn new(file: impl Into<String>, problem: Problem) -> Self {
        TableError { file: file.into(), problem }
    }
}

pub(crate) use crate::fileio::excerpt;
