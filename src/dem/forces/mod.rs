//! The contact stages of one step, each through the one pair kernel ([`super::contact`]):
//! carrier–API (a batch over all APIs, four at a time), API–API (the Verlet list's pairs) and
//! sphere–wall (the wall list's spheres).

pub mod api_api;
pub mod carrier_api;
pub mod wall;
