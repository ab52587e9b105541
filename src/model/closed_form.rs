//! The paper's closed-form model, Eq. 25–32.
