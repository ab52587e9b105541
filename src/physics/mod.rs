//! Physics laws as small pure functions: material mixing rules and the contact laws
//! (normal Hertz + damping, tangential history + Coulomb, Bradley adhesion, optional rolling
//! resistance), each in its own file so that a law can be changed or skipped alone
//! (as LAMMPS `pair granular`). Used by both the DEM engine and the closed-form model;
//! depends only on `params`.

pub mod adhesion;
pub mod mixing;
pub mod normal;
pub mod rolling;
pub mod tangential;
