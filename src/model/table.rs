//! DEM lookup tables: format, loading, interpolation.
