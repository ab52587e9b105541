//! Wall time per stage of the step, beside the work counters: where an impact's cost goes.

use serde::{Deserialize, Serialize};
use std::time::Instant;

/// Seconds spent in each stage over one impact (setup: scene, lists and first forces).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct StageTimers {
    pub setup_s: f64,
    /// API–API Verlet list and wall list rebuilds.
    pub neighbor_s: f64,
    /// The force stage: carrier–API, API–API and wall contacts (split below) and their books.
    pub forces_s: f64,
    pub carrier_api_s: f64,
    pub api_api_s: f64,
    pub wall_s: f64,
    /// Kicks, drift and the lists' staleness test.
    pub integration_s: f64,
    /// Readings (the detachment test) and the outcome.
    pub outcome_s: f64,
}

impl StageTimers {
    /// Sum of the top-level stages.
    pub fn total_s(&self) -> f64 {
        self.setup_s + self.neighbor_s + self.forces_s + self.integration_s + self.outcome_s
    }
}

/// Seconds since `t`, and `t` moved to now.
#[inline]
pub(crate) fn lap(t: &mut Instant) -> f64 {
    let now = Instant::now();
    let s = now.duration_since(*t).as_secs_f64();
    *t = now;
    s
}
