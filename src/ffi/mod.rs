//! The C ABI: a thin shell over [`crate::model`] and [`crate::frame`] (docs/design.md §6), in the
//! style of rustls-ffi: one panic boundary ([`panic`]), one status enum with messages
//! ([`error`]), pointer helpers ([`ptr`]), the exported calls ([`calls`], and the query call [`query`]).
//! The header `include/wallimpact.h` is generated from these files by cbindgen.

pub mod calls;
pub mod error;
pub mod panic;
pub mod ptr;
pub mod query;

pub use calls::*;
pub use error::*;
pub use query::*;
