//! Figures of the paper made from our tables and DEM runs (PNG and SVG).
