//! Reports made from tables and DEM runs, one file per `wallimpact-dem` subcommand or study:
//! the binary parses options and prints; what it prints is made here. Nothing here is on the
//! per-call path.
//!
//! - [`impact`]: `run` (one impact's summary, its snapshot dump);
//! - [`eval`]: `eval` (a model on a speed × angle grid; loading a model by name);
//! - [`sweep_summary`]: what `sweep` says when it stops, its default journal;
//! - [`accuracy`], [`sized_accuracy`]: `accuracy` and `cost-vs-error` (models against DEM
//!   off the grid, cost per call); [`dem_reference`]: the DEM answers they compare with, cached;
//! - [`rebound`]: `rebound-accuracy`; [`repeat`]: `repeat-compare`; [`repeat_series`]: `repeat`;
//! - [`fit`]: `fit` (the Weibull fit summarised);
//! - [`figures`], [`figures_sizes`]: `plot` (the paper's figures; the shared plotting);
//! - [`dt_study`], [`reading`], [`cascade`], [`settled`]: the time-step, reading-time, cascade and
//!   settled-end studies; [`settled_check`]: `settled-check` (does a settled table's η still move);
//! - [`error`]: [`ReportError`], why a report could not be made.

pub mod accuracy;
pub mod cascade;
pub mod dem_reference;
pub mod dt_study;
pub mod error;
pub mod eval;
pub mod figures;
pub mod figures_sizes;
pub mod fit;
pub mod impact;
pub mod reading;
pub mod rebound;
pub mod repeat;
pub mod repeat_series;
pub mod settled;
pub mod settled_check;
pub mod sized_accuracy;
pub mod sweep_summary;

pub use error::ReportError;

/// Writes a report's `text` to `path`, naming the file on failure.
pub fn write_text(path: &std::path::Path, text: &str) -> Result<(), ReportError> {
    std::fs::write(path, text).map_err(|source| ReportError::Write { path: path.to_path_buf(), source })
}
