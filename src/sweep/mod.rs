//! Sweeps of DEM impacts over a grid: grid, journal, shards, merge.
