//! Reports made from tables and DEM runs: figures (plotters) and accuracy / cost-vs-error
//! tables. Used by the `wallimpact-dem` binary only; nothing here is on the per-call path.

pub mod accuracy;
pub mod cascade;
pub mod dt_study;
pub mod figures;
pub mod figures_sizes;
pub mod reading;
pub mod rebound;
pub mod repeat;
pub mod sized_accuracy;
