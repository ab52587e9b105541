//! wallimpact — a sub-scale wall-impact model for Euler/Lagrange CFD of dry powder inhalers.
//!
//! Layers (imports point one way, downwards):
//! - [`ffi`]: the C ABI, a thin shell over [`model`] and [`frame`] (never touches `dem`);
//! - [`sweep`]: grids of DEM impacts written as lookup tables (uses `dem` and `model::table`);
//! - [`batch`]: the one runner of every list of DEM impacts (parallel, kept as they finish,
//!   resumable, one progress bar), under the sweep and every study;
//! - [`model`]: the per-collision models (closed form Eq. 25–32, DEM lookup table, fitted Weibull);
//! - [`dem`]: the DEM engine, one agglomerate–wall impact sphere by sphere;
//! - [`frame`]: tracker vectors → impact speed, angle and spin (docs/design.md §2);
//! - [`physics`]: pure contact laws and mixing rules;
//! - [`params`]: parameter sets and presets.

#[cfg(feature = "generator")]
pub mod batch;
#[cfg(feature = "generator")]
pub mod dem;
pub mod ffi;
mod fileio;
pub mod frame;
pub mod model;
pub mod params;
pub mod physics;
#[cfg(feature = "figures")]
pub mod report;
#[cfg(feature = "generator")]
pub mod sweep;
