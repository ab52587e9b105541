//! What one impact is and how the engine runs it: the wall kind, the numerical settings
//! ([`DemSettings`], [`DevFlags`]), the impact ([`ImpactConfig`]), its validation and the
//! engine's errors. Every stage of `dem` imports these; this file imports none of them.

use serde::{Deserialize, Serialize};

use crate::params::{ParamError, ParamSet};

/// What the wall does (docs/design.md §3.7).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum WallKind {
    /// Every sphere meets the wall with the Table 1 damping (γn 0.3, γt 0.15); no wall adhesion.
    Elastic,
    /// An API that touches the wall is captured (fixed where it touched, still acting on the
    /// carrier and other APIs); the carrier meets the wall with the Table 1 damping.
    Sticky,
    /// Table 1's literal API–wall damping (γn 6e14, γt 6e20), for comparison with the paper.
    StickyDamping,
}

/// A name the DEM settings do not know: a wall kind or a developer flag.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum NameError {
    #[error("unknown wall kind `{0}` (known: elastic, sticky, sticky-damping)")]
    WallKind(String),
    #[error("unknown {env} flag `{0}` (known: {known}, all)", env = DevFlags::ENV, known = DevFlags::NAMES.join(", "))]
    DevFlag(String),
}

impl std::str::FromStr for WallKind {
    type Err = NameError;
    fn from_str(s: &str) -> Result<Self, NameError> {
        match s {
            "elastic" => Ok(WallKind::Elastic),
            "sticky" => Ok(WallKind::Sticky),
            "sticky-damping" => Ok(WallKind::StickyDamping),
            o => Err(NameError::WallKind(o.to_string())),
        }
    }
}

impl std::fmt::Display for WallKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            WallKind::Elastic => "elastic",
            WallKind::Sticky => "sticky",
            WallKind::StickyDamping => "sticky-damping",
        })
    }
}

/// Numerical settings of the engine. `Default` gives the documented defaults (docs/dem.md).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct DemSettings {
    /// η is read at t_off + settle [s] (default 2 µs).
    pub settle_s: f64,
    /// dt = dt_safety · τ_min (see [`timestep`]); default 0.5: the largest factor whose Hertz
    /// contact time stays within 0.1 %, and whose η moves no more than 0.25 against 0.125 does
    /// over the paper grid (`wallimpact-dem dt-study`, docs/dem.md).
    pub dt_safety: f64,
    /// Hard cap on simulated time, a safeguard only (reported when hit) [s]; default 100 µs.
    pub max_time_s: f64,
    /// Rolling-resistance coefficient μ_r (0 = off, as in the paper).
    pub rolling_resistance: f64,
    /// Extra η readings after t_off [s] (default 0, 1, 2, 5 µs). The run lasts until
    /// t_off + max(settle, largest reading); an empty list stops at t_off + settle.
    pub readings_after_off_s: Vec<f64>,
    /// Gap between the lowest sphere and the wall at t = 0 [m] (default 10 nm).
    pub initial_gap_m: f64,
    /// Verlet skin of the API–API list and margin of the wall candidate list [m] (0.25 µm).
    pub neighbor_skin_m: f64,
    /// Bare share h of a thinned start (coverage < 1): the missing load is a bare cap of area
    /// h · (1 − coverage) plus a uniform thinning (`dem::history`; 0 = uniform thinning, the
    /// coverage tables). Left out of the serialised settings while 0.
    #[serde(skip_serializing_if = "is_zero")]
    pub bare_share: f64,
    /// Developer switches that turn the engine's skips off, to measure what each one saves
    /// (docs/dem-performance.md). All off by default, and left out of the serialised settings
    /// while all off.
    #[serde(skip_serializing_if = "DevFlags::is_off")]
    pub dev: DevFlags,
    /// When η is read: at t_off + `settle_s` (the default, left out of the serialised settings)
    /// or once the API layer has settled ([`ReadingRule::Settled`]).
    #[serde(skip_serializing_if = "ReadingRule::is_after_off")]
    pub reading: ReadingRule,
    /// Quiet APIs sleep (move rigidly with the carrier, no contact work) once the carrier is in
    /// free flight (docs/dem.md "The settled end …"). Detached APIs that cannot come back retire
    /// there either way (exact: they are force-free). Left out of the serialised settings while on.
    #[serde(skip_serializing_if = "is_true")]
    pub sleep: bool,
    /// After t_off the step follows the contacts that can still occur (carrier–API, API–API,
    /// API–wall at the impact speed; no carrier–wall squeeze): [`super::StepRule`]'s
    /// `free_dt_s`. Left out of the serialised settings while on.
    #[serde(skip_serializing_if = "is_true")]
    pub free_flight_step: bool,
    /// With the settled reading: run on this long after the layer settled and record η then
    /// (`Outcome::after_settled`), to show that the settled η no longer moves [s]; 0 = stop.
    #[serde(skip_serializing_if = "is_zero")]
    pub run_after_settled_s: f64,
}

/// When an impact's η is read (docs/dem.md, "The settled end").
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case", tag = "rule")]
pub enum ReadingRule {
    /// At t_off + `DemSettings::settle_s`.
    AfterOff,
    /// When the layer has settled: for `window_s` no API has detached or re-attached, and at
    /// the check that ends it every attached API is asleep or quiet (moved less than
    /// `quiet_shift_m` over the carrier's surface since the check before, `check_every_s`
    /// earlier). The hard cap `max_time_s` stays a safeguard (reported when hit).
    Settled(SettledRule),
}

/// The settled end's parameters ([`ReadingRule::Settled`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct SettledRule {
    /// No detachment or re-attachment for this long [s] (default 5 µs).
    pub window_s: f64,
    /// Interval of the quiet checks (and of the sleep and retire decisions) [s] (0.25 µs).
    pub check_every_s: f64,
    /// Largest tangential shift over the carrier's surface between two checks of an API that
    /// counts as quiet [m] (default 2.5 nm: 0.01 m/s of rolling over 0.25 µs; the undamped
    /// ringing of an API in its adhesive well moves it by < 1 nm tangentially).
    pub quiet_shift_m: f64,
}

impl Default for SettledRule {
    fn default() -> Self {
        SettledRule { window_s: 5e-6, check_every_s: 0.25e-6, quiet_shift_m: 2.5e-9 }
    }
}

impl ReadingRule {
    pub fn is_after_off(&self) -> bool {
        matches!(self, ReadingRule::AfterOff)
    }
    /// The settled rule, or the defaults of its checks (which the sleep and retire decisions
    /// use with any reading).
    pub fn checks(&self) -> SettledRule {
        match self {
            ReadingRule::Settled(r) => *r,
            ReadingRule::AfterOff => SettledRule::default(),
        }
    }
}

fn is_true(b: &bool) -> bool {
    *b
}

/// Developer switches, each turning one "skip what a scene doesn't need" off (docs/design.md §3.5). They
/// change the cost, never the physics: a run with any of them gives the same outcome (η, e_n,
/// counters aside) as the default, only slower. Settable here or, for the `wallimpact-dem`
/// binary, through the environment variable `WALLIMPACT_DEM_DEV` (comma-separated flag names,
/// e.g. `WALLIMPACT_DEM_DEV=all_api_pairs,fixed_end`; `all` sets every one), which the
/// `wallimpact-dem` binary reads ([`DevFlags::from_env`]) and OR-s into these fields; the
/// library itself never reads the environment. An unknown name is a [`NameError::DevFlag`].
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(default)]
pub struct DevFlags {
    /// Test every API–API pair every step (the Verlet list is still built, and every other
    /// pair is appended to it, so the live pairs are met in the same order).
    pub all_api_pairs: bool,
    /// Test every sphere against the wall every step (no wall candidate list).
    pub all_wall: bool,
    /// Evaluate the full pair law (distance, normal, adhesion, contact) for every tested pair,
    /// also beyond the adhesion cut-off, discarding the result there (it is zero).
    pub beyond_cutoff: bool,
    /// Do the spin arithmetic (relative surface velocity, torques, ω updates) even when nothing
    /// can spin (no initial spin, μ = 0, no rolling resistance).
    pub always_spin: bool,
    /// Do not stop after the last reading: run on to `max_time_s` (a fixed end time, as a code
    /// without the t_off rule must choose). The readings are taken at the same moments.
    pub fixed_end: bool,
    /// Carrier–API contacts one at a time instead of the four-lane batch (same bits, slower).
    pub scalar_pairs: bool,
    /// The four-lane batch without AVX2 (SSE2 only; same bits).
    pub no_avx2: bool,
}

impl DevFlags {
    /// Names accepted in `WALLIMPACT_DEM_DEV`.
    pub const NAMES: [&'static str; 7] =
        ["all_api_pairs", "all_wall", "beyond_cutoff", "always_spin", "fixed_end", "scalar_pairs", "no_avx2"];
    /// The environment variable read by [`DevFlags::from_env`].
    pub const ENV: &'static str = "WALLIMPACT_DEM_DEV";

    pub fn is_off(&self) -> bool {
        *self == DevFlags::default()
    }

    /// Parse a comma-separated list of flag names (`all` = every flag).
    pub fn parse(list: &str) -> Result<Self, NameError> {
        let mut f = DevFlags::default();
        for name in list.split(',').map(str::trim).filter(|s| !s.is_empty()) {
            match name {
                "all_api_pairs" => f.all_api_pairs = true,
                "all_wall" => f.all_wall = true,
                "beyond_cutoff" => f.beyond_cutoff = true,
                "always_spin" => f.always_spin = true,
                "fixed_end" => f.fixed_end = true,
                "scalar_pairs" => f.scalar_pairs = true,
                "no_avx2" => f.no_avx2 = true,
                "all" => {
                    f = DevFlags {
                        all_api_pairs: true,
                        all_wall: true,
                        beyond_cutoff: true,
                        always_spin: true,
                        fixed_end: true,
                        scalar_pairs: true,
                        no_avx2: true,
                    };
                }
                o => return Err(NameError::DevFlag(o.to_string())),
            }
        }
        Ok(f)
    }

    /// The flags in `WALLIMPACT_DEM_DEV` (none when it is unset or empty).
    pub fn from_env() -> Result<Self, NameError> {
        match std::env::var(Self::ENV) {
            Ok(s) => Self::parse(&s),
            Err(_) => Ok(DevFlags::default()),
        }
    }

    /// Every flag set in either.
    pub fn or(self, o: DevFlags) -> DevFlags {
        DevFlags {
            all_api_pairs: self.all_api_pairs || o.all_api_pairs,
            all_wall: self.all_wall || o.all_wall,
            beyond_cutoff: self.beyond_cutoff || o.beyond_cutoff,
            always_spin: self.always_spin || o.always_spin,
            fixed_end: self.fixed_end || o.fixed_end,
            scalar_pairs: self.scalar_pairs || o.scalar_pairs,
            no_avx2: self.no_avx2 || o.no_avx2,
        }
    }
}

impl Default for DemSettings {
    fn default() -> Self {
        DemSettings {
            settle_s: 2e-6,
            dt_safety: 0.5,
            max_time_s: 100e-6,
            rolling_resistance: 0.0,
            readings_after_off_s: vec![0.0, 1e-6, 2e-6, 5e-6],
            initial_gap_m: 10e-9,
            neighbor_skin_m: 0.25e-6,
            bare_share: 0.0,
            dev: DevFlags::default(),
            reading: ReadingRule::AfterOff,
            sleep: true,
            free_flight_step: true,
            run_after_settled_s: 0.0,
        }
    }
}

/// One impact: the physics, the impact in the docs/design.md §2 frame, the wall and the scene.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ImpactConfig {
    pub params: ParamSet,
    pub speed_m_s: f64,
    /// From the wall plane: 0 = grazing, π/2 = head-on.
    pub angle_rad: f64,
    /// Spin about +y (normal to the impact plane) [rad/s].
    pub spin_y_rad_s: f64,
    /// Spin about the direction of motion v̂ [rad/s].
    pub spin_par_rad_s: f64,
    /// Spin about y × v̂ [rad/s].
    pub spin_per_rad_s: f64,
    pub wall: WallKind,
    /// Number of APIs of the full lattice (None: the parameter set's `api_count`; 0: a bare
    /// carrier). `coverage` thins this count.
    pub api_count: Option<u32>,
    /// Fraction of the full lattice's APIs kept on the carrier, in [0, 1] (default 1): the
    /// lattice of `api_count` APIs is built as always and then randomly thinned to
    /// round(coverage · api_count) APIs, the subset drawn from a stream derived from `seed`
    /// ([`scene::thinned_indices`]). 1 is today's full lattice, bit for bit; 0 a bare carrier.
    /// Not Eq. 8's α (that is `ParamSet::coverage`, which is α = 0.5 for table1's 882 APIs).
    #[serde(default = "full_coverage", skip_serializing_if = "is_full_coverage")]
    pub coverage: f64,
    /// Seed of the lattice orientation (and of the coverage thinning).
    pub seed: u64,
    pub settings: DemSettings,
}

fn is_zero(x: &f64) -> bool {
    *x == 0.0
}

fn full_coverage() -> f64 {
    1.0
}

fn is_full_coverage(c: &f64) -> bool {
    *c == 1.0
}

impl ImpactConfig {
    /// A table1-style config with the given preset, speed and angle, no spin, elastic wall.
    pub fn new(params: ParamSet, speed_m_s: f64, angle_rad: f64) -> Self {
        ImpactConfig {
            params,
            speed_m_s,
            angle_rad,
            spin_y_rad_s: 0.0,
            spin_par_rad_s: 0.0,
            spin_per_rad_s: 0.0,
            wall: WallKind::Elastic,
            api_count: None,
            coverage: 1.0,
            seed: 0,
            settings: DemSettings::default(),
        }
    }
}

/// Why an impact could not be simulated.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DemError {
    #[error(transparent)]
    Params(#[from] ParamError),
    #[error("invalid impact config: {0}")]
    Config(String),
    #[error("numerical failure at t = {time_s:.4e} s: {what}")]
    Numerical { time_s: f64, what: String },
}

/// The engine's version: bumped whenever a change of the engine changes the bits of an outcome.
/// A table records the version that made it (`dem_settings.engine`; a table without one was
/// made by version 1), and a re-simulation can be compared with it exactly only when the
/// versions match. 1: the engine up to the settled end; 2: sleeping and retired APIs, the
/// free-flight step, rolling resistance on the lane path; 3: an API retired while the retired
/// drift lazily is stored where its straight path puts it (engine 2 showed it ahead of itself:
/// a phantom the carrier could pass through, counted attached there; `docs/dem.md`).
pub const ENGINE_VERSION: u32 = 3;

/// The engine version that made a table, from its `dem_settings` (1 when it names none).
pub fn engine_version_of(dem_settings: &serde_json::Value) -> u32 {
    dem_settings.get("engine").and_then(|v| v.as_u64()).map_or(1, |v| v as u32)
}

/// Highest impact speed the engine accepts [m/s] (the paper's range is 1–20; 50 is tested).
pub const MAX_SPEED_M_S: f64 = 200.0;
/// Highest spin component accepted [rad/s] (1e6 is tested; the paper uses ±1e5).
pub const MAX_SPIN_RAD_S: f64 = 1e7;
/// Largest `dt_safety` accepted (velocity Verlet is unstable beyond 2 for a linear spring).
pub const MAX_DT_SAFETY: f64 = 1.8;
/// Most APIs accepted.
pub const MAX_APIS: u32 = 20_000;

pub(crate) fn validate(cfg: &ImpactConfig) -> Result<(), DemError> {
    cfg.params.clone().validate()?;
    let bad = |m: String| Err(DemError::Config(m));
    if !(cfg.speed_m_s.is_finite() && (0.0..=MAX_SPEED_M_S).contains(&cfg.speed_m_s)) {
        return bad(format!("speed_m_s must lie in [0, {MAX_SPEED_M_S}] m/s, got {}", cfg.speed_m_s));
    }
    if !(cfg.angle_rad.is_finite() && (0.0..=std::f64::consts::FRAC_PI_2).contains(&cfg.angle_rad)) {
        return bad(format!("angle_rad must lie in [0, pi/2] (0 = grazing, pi/2 = head-on), got {}", cfg.angle_rad));
    }
    for (name, w) in [
        ("spin_y_rad_s", cfg.spin_y_rad_s),
        ("spin_par_rad_s", cfg.spin_par_rad_s),
        ("spin_per_rad_s", cfg.spin_per_rad_s),
    ] {
        if !(w.is_finite() && w.abs() <= MAX_SPIN_RAD_S) {
            return bad(format!("{name} must be finite with |w| <= {MAX_SPIN_RAD_S} rad/s, got {w}"));
        }
    }
    if !(cfg.coverage.is_finite() && (0.0..=1.0).contains(&cfg.coverage)) {
        return bad(format!(
            "coverage must be finite and lie in [0, 1] (the fraction of the lattice's APIs kept), got {}",
            cfg.coverage
        ));
    }
    if let Some(n) = cfg.api_count {
        if n > MAX_APIS {
            return bad(format!("api_count {n} exceeds {MAX_APIS}"));
        }
    }
    let s = &cfg.settings;
    if !(s.settle_s.is_finite() && s.settle_s >= 0.0) {
        return bad(format!("settle_s must be >= 0 and finite, got {}", s.settle_s));
    }
    if !(s.dt_safety.is_finite() && s.dt_safety > 0.0 && s.dt_safety <= MAX_DT_SAFETY) {
        return bad(format!("dt_safety must lie in (0, {MAX_DT_SAFETY}], got {}", s.dt_safety));
    }
    if !(s.max_time_s.is_finite() && s.max_time_s > 0.0) {
        return bad(format!("max_time_s must be positive and finite, got {}", s.max_time_s));
    }
    if !(s.rolling_resistance.is_finite() && s.rolling_resistance >= 0.0) {
        return bad(format!("rolling_resistance must be >= 0 and finite, got {}", s.rolling_resistance));
    }
    if s.readings_after_off_s.iter().any(|r| !(r.is_finite() && *r >= 0.0)) {
        return bad("readings_after_off_s must be finite and >= 0".into());
    }
    if !(s.initial_gap_m.is_finite() && s.initial_gap_m >= 0.0) {
        return bad(format!("initial_gap_m must be >= 0 and finite, got {}", s.initial_gap_m));
    }
    if !(s.neighbor_skin_m.is_finite() && s.neighbor_skin_m > 0.0) {
        return bad(format!("neighbor_skin_m must be positive and finite, got {}", s.neighbor_skin_m));
    }
    if !(s.run_after_settled_s.is_finite() && s.run_after_settled_s >= 0.0) {
        return bad(format!("run_after_settled_s must be >= 0 and finite, got {}", s.run_after_settled_s));
    }
    if let ReadingRule::Settled(r) = &s.reading {
        let ok = |x: f64| x.is_finite() && x > 0.0;
        if !(ok(r.window_s) && ok(r.check_every_s) && ok(r.quiet_shift_m)) {
            return bad(format!(
                "the settled reading needs positive, finite window_s, check_every_s and quiet_shift_m, got {r:?}"
            ));
        }
    }
    if !(s.bare_share.is_finite() && (0.0..=1.0).contains(&s.bare_share)) {
        return bad(format!("bare_share must lie in [0, 1], got {}", s.bare_share));
    }
    Ok(())
}

#[cfg(test)]
mod dev_flag_tests {
    use super::*;
    use crate::dem::simulate;

    #[test]
    fn parse_names_and_reject_unknown() {
        assert_eq!(DevFlags::parse("").unwrap(), DevFlags::default());
        let f = DevFlags::parse("all_wall, fixed_end").unwrap();
        assert!(f.all_wall && f.fixed_end && !f.all_api_pairs && !f.beyond_cutoff && !f.always_spin);
        let all = DevFlags::parse("all").unwrap();
        assert!(all.all_api_pairs && all.all_wall && all.beyond_cutoff && all.always_spin && all.fixed_end);
        let e = DevFlags::parse("all_walls").unwrap_err();
        assert_eq!(e, NameError::DevFlag("all_walls".into()));
        assert!(e.to_string().contains("unknown WALLIMPACT_DEM_DEV flag `all_walls`"), "{e}");
    }

    #[test]
    fn default_settings_serialise_without_dev() {
        let s = serde_json::to_string(&DemSettings::default()).unwrap();
        assert!(!s.contains("dev"), "{s}");
        let back: DemSettings = serde_json::from_str(&s).unwrap();
        assert_eq!(back, DemSettings::default());
    }

    /// Every skip switched off gives the same outcome as the default, bit for bit (run-length
    /// quantities aside for `fixed_end`), with more work in the counters.
    #[test]
    fn skips_off_change_cost_not_result() {
        if std::env::var_os(DevFlags::ENV).is_some() {
            return; // the default run would not be the default
        }
        let mut cfg = ImpactConfig::new(ParamSet::table1(), 10.0, 45f64.to_radians());
        cfg.api_count = Some(120);
        cfg.params.friction = 0.0; // so that always_spin has something to switch on
        cfg.settings.readings_after_off_s = vec![];
        cfg.settings.settle_s = 0.5e-6;
        let base = simulate(&cfg).unwrap();
        let mut off = cfg.clone();
        off.settings.dev = DevFlags::parse("all").unwrap();
        off.settings.max_time_s = base.simulated_time_s + 0.3e-6;
        let o = simulate(&off).unwrap();
        assert_eq!(o.detached_fraction, base.detached_fraction);
        assert_eq!(o.restitution_normal, base.restitution_normal);
        assert_eq!(o.restitution_tangential, base.restitution_tangential);
        assert_eq!(o.carrier_velocity_m_s, base.carrier_velocity_m_s);
        assert_eq!(o.t_off_s, base.t_off_s);
        assert!(!o.hit_time_cap);
        assert!(o.steps > base.steps);
        assert!(o.counters.api_api_pair_tests > base.counters.api_api_pair_tests);
        assert!(o.counters.wall_tests > base.counters.wall_tests);
        assert_eq!(base.counters.spin_steps, 0);
        assert_eq!(o.counters.spin_steps, o.steps);
    }
}
