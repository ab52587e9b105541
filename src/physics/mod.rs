//! Physics laws as small pure functions: material mixing rules and the contact laws
//! (normal Hertz + damping, tangential history + Coulomb, Bradley adhesion, optional rolling
//! resistance), each in its own file so that a law can be changed or skipped alone
//! (as LAMMPS `pair granular`). Used by both the DEM engine and the closed-form model;
//! depends only on `params`. The laws the DEM step evaluates per contact are written once over
//! [`lanes::Lane`], so that one contact (`f64`) and several at a time (`lanes::Fv`) give the same bits.

pub mod adhesion;
pub mod lanes;
pub mod mixing;
pub mod normal;
pub mod rolling;
pub mod tangential;
