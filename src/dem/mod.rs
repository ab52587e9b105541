//! DEM engine: scene, contact search, integrator, outcome, counters.
