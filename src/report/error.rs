//! Why a report could not be made: typed, so that a caller can tell a missing file from a bad
//! table or a failed DEM run; the `wallimpact-dem` binary prints the message as it is.

use std::path::PathBuf;

use crate::dem::DemError;
use crate::model::table::TableError;
use crate::model::weibull::WeibullError;
use crate::model::InputError;
use crate::params::ParamError;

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
    /// A failure reported by a study whose functions give their reasons as text.
    #[error("{0}")]
    Study(String),
}

impl From<String> for ReportError {
    fn from(reason: String) -> Self {
        ReportError::Study(reason)
    }
}
