//! Why a report could not be made: typed, so that a caller can tell a missing file from a bad
//! table or a failed DEM run; the `wallimpact-dem` binary prints the message as it is.

use std::path::PathBuf;

use super::cascade::CascadeError;
use super::dt_study::DtStudyError;
use super::figures::{FigureError, PlotError};
use super::reading::ReadingError;
use super::rebound::ReboundError;
use crate::dem::{DemError, NameError};
use crate::model::table::TableError;
use crate::model::weibull::WeibullError;
use crate::model::InputError;
use crate::params::ParamError;
use crate::sweep::JobError;

#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    #[error("cannot write {}: {source}", path.display())]
    Write { path: PathBuf, source: std::io::Error },
    #[error("cannot create {}: {source}", path.display())]
    Create { path: PathBuf, source: std::io::Error },
    /// The DEM reference cache of an accuracy report cannot be opened or appended to.
    #[error("{}: {source}", path.display())]
    Cache { path: PathBuf, source: std::io::Error },
    #[error(transparent)]
    Json(#[from] serde_json::Error),
    #[error(transparent)]
    Params(#[from] ParamError),
    #[error(transparent)]
    Table(#[from] TableError),
    #[error(transparent)]
    Weibull(#[from] WeibullError),
    #[error(transparent)]
    Dem(#[from] DemError),
    /// An impact a report was asked to evaluate is outside the models' domain.
    #[error("speed {speed_m_s} m/s, angle {angle_deg}°: {source}")]
    Impact { speed_m_s: f64, angle_deg: f64, source: InputError },
    /// One seed of a repeated-impact series failed.
    #[error("seed {seed}: {source}")]
    Seed { seed: u64, source: DemError },
    /// The options of a report do not describe one (e.g. no seed given).
    #[error("{0}")]
    Options(String),
    /// The snapshots of `wallimpact-dem run` could not be written.
    #[error("writing {}: {source}", path.display())]
    Dump { path: PathBuf, source: serde_json::Error },
    /// A coarsened table's node is not a node of its source (a bug, not an input error).
    #[error("coarsen: node outside the table")]
    Coarsen,
    #[error(transparent)]
    Name(#[from] NameError),
    #[error(transparent)]
    Job(#[from] JobError),
    #[error(transparent)]
    Figure(#[from] FigureError),
    #[error(transparent)]
    Plot(#[from] PlotError),
    #[error(transparent)]
    Reading(#[from] ReadingError),
    #[error(transparent)]
    Rebound(#[from] ReboundError),
    #[error(transparent)]
    Cascade(#[from] CascadeError),
    #[error(transparent)]
    DtStudy(#[from] DtStudyError),
}
