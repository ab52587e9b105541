//! The glue between a sweep job and the DEM engine, and from sweep results to a table.

use super::{aggregate, Job, JobResult, MissingResult, SweepSpec};
use crate::dem::{self, history, DemError, DemSettings, ImpactConfig, NameError, WallKind};
use crate::model::table::{
    utc_now_iso8601, Axes, AxisName, Generator, Grid, ReadingOutcome, SizedTable, Table, TableBuilder, TableError,
    TableMeta,
};
use crate::params::ParamError;
use std::collections::BTreeMap;

/// Why the DEM impact of a sweep job (or of a table's point) could not be set up or run.
#[derive(Debug, thiserror::Error)]
pub enum JobError {
    #[error(transparent)]
    Wall(#[from] NameError),
    /// The DEM settings recorded in a sweep spec or a table do not parse.
    #[error("{whose} DEM settings: {source}")]
    Settings { whose: &'static str, source: serde_json::Error },
    #[error(transparent)]
    Params(#[from] ParamError),
    #[error(transparent)]
    Dem(#[from] DemError),
    /// The outcome could not be turned into the journal's JSON record.
    #[error(transparent)]
    Outcome(#[from] serde_json::Error),
}

/// Why a sweep's results do not make a table.
#[derive(Debug, thiserror::Error)]
pub enum ToTableError {
    #[error("the sweep has a carrier-diameter axis: make its table with to_sized_table")]
    DiameterAxis,
    /// A history sweep with a carrier-diameter axis makes a format-4 grid, not a sized table.
    #[error("a history sweep with a carrier-diameter axis: make its table with to_grid")]
    HistoryWithDiameters,
    #[error(transparent)]
    Missing(#[from] MissingResult),
    #[error(transparent)]
    Params(#[from] ParamError),
    #[error(transparent)]
    Table(#[from] TableError),
    /// A history sweep's DEM settings do not parse.
    #[error("sweep DEM settings: {0}")]
    Settings(serde_json::Error),
    /// A history sweep's journal entry without the transition it must record.
    #[error("job {0} has no `{CUSHION_FREE_AFTER}`: not a history sweep's journal")]
    NotHistory(usize),
}

/// Key of the journal's outcome record that holds the cushion-free fraction of the APIs an
/// impact left (history sweeps only).
pub const CUSHION_FREE_AFTER: &str = "cushion_free_after";

/// The generator version tables record (the crate version).
pub fn generator_version() -> String {
    env!("CARGO_PKG_VERSION").to_string()
}

/// The DEM impact of one job.
pub fn impact_config(spec: &SweepSpec, job: &Job) -> Result<ImpactConfig, JobError> {
    let wall: WallKind = spec.wall.parse()?;
    let settings: DemSettings = serde_json::from_value(spec.dem_settings.clone())
        .map_err(|source| JobError::Settings { whose: "sweep", source })?;
    Ok(ImpactConfig {
        params: spec.params_at(job.i_diameter)?,
        speed_m_s: job.speed_m_s,
        angle_rad: job.angle_rad,
        spin_y_rad_s: job.spin_y_rad_s,
        spin_par_rad_s: spec.spin_par_rad_s,
        spin_per_rad_s: spec.spin_per_rad_s,
        wall,
        api_count: spec.api_count,
        coverage: job.coverage,
        seed: job.seed,
        settings,
    })
}

/// The DEM impact behind a point of a table made by [`to_table`]: the table's parameters,
/// wall, DEM settings, API count and fixed w_par / w_per (all recorded by `to_table`), at
/// the given speed, angle, w_y, coverage and orientation seed.
pub fn table_impact_config(
    table: &Table,
    speed_m_s: f64,
    angle_rad: f64,
    spin_y_rad_s: f64,
    coverage: f64,
    seed: u64,
) -> Result<ImpactConfig, JobError> {
    let extra = table.dem_settings();
    let settings: DemSettings =
        serde_json::from_value(extra.clone()).map_err(|source| JobError::Settings { whose: "the table's", source })?;
    let get = |key: &str| extra.get(key).and_then(|v| v.as_f64()).unwrap_or(0.0);
    Ok(ImpactConfig {
        params: table.params().clone(),
        speed_m_s,
        angle_rad,
        spin_y_rad_s,
        spin_par_rad_s: get("spin_par_rad_s"),
        spin_per_rad_s: get("spin_per_rad_s"),
        wall: table.wall().parse()?,
        api_count: extra.get("api_count").and_then(|v| v.as_u64()).map(|n| n as u32),
        coverage,
        seed,
        settings,
    })
}

/// A runner for [`super::run`] that simulates each job with the DEM engine.
pub fn dem_runner(spec: &SweepSpec) -> impl Fn(&Job) -> Result<JobResult, JobError> + Sync + '_ {
    move |job: &Job| {
        let cfg = impact_config(spec, job)?;
        let (out, left) = if spec.track_history {
            let (o, agg) = dem::simulate_agglomerate(&cfg, None)?;
            (o, Some(agg))
        } else {
            (dem::simulate(&cfg)?, None)
        };
        let mut outcome = serde_json::to_value(&out)?;
        // Keep the journal a function of the spec alone (wall time is in the progress bar).
        if let Some(o) = outcome.as_object_mut() {
            o.remove("wall_time_s");
            o.remove("timers");
            if let Some(a) = &left {
                let b = history::cushion_free_fraction(&a.apis_m, a.carrier_radius_m, a.api_radius_m);
                o.insert(CUSHION_FREE_AFTER.into(), b.into());
            }
        }
        Ok(JobResult {
            detached_fraction: out.detached_fraction,
            north_fraction: out.north_fraction,
            south_fraction: out.south_fraction,
            deposited_fraction: out.deposited_fraction,
            restitution_normal: out.restitution_normal,
            restitution_tangential: out.restitution_tangential,
            outcome,
        })
    }
}

/// A table from a complete one-carrier sweep (no diameter axis): the boundary rows speed 0
/// and angle 0 (η = 0) are added in front of the swept axes; every other node is the mean over
/// the orientation seeds. A sweep with a diameter axis is refused: use [`to_sized_table`].
pub fn to_table(
    spec: &SweepSpec,
    results: &BTreeMap<usize, JobResult>,
    command_line: &str,
    notes: Option<String>,
) -> Result<Table, ToTableError> {
    if !spec.carrier_diameters_m.is_empty() {
        return Err(ToTableError::DiameterAxis);
    }
    let stats = aggregate(spec, results)?;
    let mut settings = spec.dem_settings.clone();
    if let Some(o) = settings.as_object_mut() {
        o.insert("api_count".into(), spec.api_count.unwrap_or(spec.params.api_count).into());
    }
    let after = if spec.track_history { Some(history_after(spec, results, &stats, 0)?) } else { None };
    let table = slice_table(spec, &spec.params, settings, stats, command_line, notes)?
        .with_reading_outcome(reading_outcome(spec, results));
    match after {
        Some(h) => table.with_history_after(h).map_err(ToTableError::from),
        None => Ok(table),
    }
}

/// How the impacts of a settled-reading sweep ended (None at a fixed reading): counted from
/// the outcomes the journal keeps (`hit_time_cap`, `settled_at_s`, `t_off_s`).
fn reading_outcome(spec: &SweepSpec, results: &BTreeMap<usize, JobResult>) -> Option<ReadingOutcome> {
    let rule = spec.dem_settings.get("reading").and_then(|r| r.get("rule")).and_then(|v| v.as_str());
    if rule != Some("settled") {
        return None;
    }
    let mut after: Vec<f64> = results
        .values()
        .filter_map(|r| {
            let o = &r.outcome;
            Some(o.get("settled_at_s")?.as_f64()? - o.get("t_off_s")?.as_f64()?)
        })
        .collect();
    after.sort_by(f64::total_cmp);
    let capped = results.values().filter(|r| r.outcome.get("hit_time_cap").and_then(|v| v.as_bool()) == Some(true));
    Some(ReadingOutcome {
        impacts: results.len() as u64,
        hit_time_cap: capped.count() as u64,
        settled_after_off_median_s: after.get(after.len() / 2).copied(),
        settled_after_off_max_s: after.last().copied(),
    })
}

/// The `history_after` grid of a history sweep, in the table's flat order (coverage, speed,
/// angle, spin; the boundary rows included): at each node the bare share whose family state
/// has the remaining load c · (1 − η) and the seeds' mean cushion-free fraction of the APIs
/// the impacts left ([`history::BareShareMap`]); a boundary row (no impact) keeps the slice's
/// own bare share.
fn history_after(
    spec: &SweepSpec,
    results: &BTreeMap<usize, JobResult>,
    stats: &[crate::model::table::PointValues],
    i_diameter: usize,
) -> Result<Vec<f64>, ToTableError> {
    let settings: DemSettings = serde_json::from_value(spec.dem_settings.clone()).map_err(ToTableError::Settings)?;
    // The slice's own carrier: its lattice (Eq. 8 count) and radii map the DEM's outcome to a
    // bare share; its jobs follow the slices before it.
    let p = &spec.params_at(i_diameter)?;
    let first_job = i_diameter * spec.diameter_jobs();
    let n = spec.api_count.unwrap_or(p.api_count) as usize;
    let map = history::BareShareMap::new(n, p.carrier.radius_m(), p.api.radius_m());
    let [ns, na, nw, nk] = spec.grid_shape();
    let mut out = Vec::with_capacity(spec.coverages.len() * (ns + 1) * (na + 1) * nw);
    for (i_c, &c) in spec.coverages.iter().enumerate() {
        for i_s in 0..=ns {
            for i_a in 0..=na {
                for i_w in 0..nw {
                    if i_s == 0 || i_a == 0 {
                        out.push(settings.bare_share);
                        continue;
                    }
                    let point = ((i_c * ns + i_s - 1) * na + i_a - 1) * nw + i_w;
                    let mut b = 0.0;
                    for k in 0..nk {
                        let j = first_job + point * nk + k;
                        b += results
                            .get(&j)
                            .and_then(|r| r.outcome.get(CUSHION_FREE_AFTER))
                            .and_then(|v| v.as_f64())
                            .ok_or(ToTableError::NotHistory(j))?;
                    }
                    let eta = stats[point].detached_fraction;
                    out.push(map.share_for(c * (1.0 - eta), b / nk as f64));
                }
            }
        }
    }
    Ok(out)
}

/// The table of any complete sweep: one slice per carrier diameter (each built from
/// `spec.params_at(i)`), joined with the reference `spec.params` ([`SizedTable::from_slices`]);
/// a sweep without a diameter axis gives the table of [`to_table`].
pub fn to_sized_table(
    spec: &SweepSpec,
    results: &BTreeMap<usize, JobResult>,
    command_line: &str,
    notes: Option<String>,
) -> Result<SizedTable, ToTableError> {
    if spec.carrier_diameters_m.is_empty() {
        return to_table(spec, results, command_line, notes).map(SizedTable::from);
    }
    if spec.makes_grid() {
        return Err(ToTableError::HistoryWithDiameters);
    }
    let slices = diameter_slices(spec, results, command_line, notes)?;
    Ok(SizedTable::from_slices(spec.params.clone(), &slices)?)
}

/// One one-carrier table per carrier diameter of a sweep with a diameter axis, each built from
/// `spec.params_at(i)` and its own results; a history sweep's slices carry `history_after`
/// from their own carrier.
fn diameter_slices(
    spec: &SweepSpec,
    results: &BTreeMap<usize, JobResult>,
    command_line: &str,
    notes: Option<String>,
) -> Result<Vec<Table>, ToTableError> {
    let mut stats = aggregate(spec, results)?;
    let [ns, na, nw, _] = spec.grid_shape();
    let per = ns * na * nw * spec.coverages.len();
    let mut slices = Vec::with_capacity(spec.carrier_diameters_m.len());
    for i in 0..spec.carrier_diameters_m.len() {
        let rest = stats.split_off(per);
        let after = if spec.track_history { Some(history_after(spec, results, &stats, i)?) } else { None };
        let params = spec.params_at(i)?;
        // No `api_count` in the shared settings: it follows each slice's params (Eq. 8).
        let t = slice_table(spec, &params, spec.dem_settings.clone(), stats, command_line, notes.clone())?;
        slices.push(match after {
            Some(h) => t.with_history_after(h)?,
            None => t,
        });
        stats = rest;
    }
    Ok(slices)
}

/// The table of a history sweep with a carrier-diameter axis: one history slice per diameter
/// (each built from `spec.params_at(i)`, with its `history_after`), stacked along the
/// diameter axis into a format-4 [`Grid`] whose params are `spec.params` — one bare-share
/// state of an inhaler table; `history-join` stacks such grids along the history axis.
/// Any other sweep's table is [`to_sized_table`]'s, as a grid.
pub fn to_grid(
    spec: &SweepSpec,
    results: &BTreeMap<usize, JobResult>,
    command_line: &str,
    notes: Option<String>,
) -> Result<Grid, ToTableError> {
    if !spec.makes_grid() {
        return to_sized_table(spec, results, command_line, notes).map(Grid::from);
    }
    let slices: Vec<Grid> = diameter_slices(spec, results, command_line, notes)?.into_iter().map(Grid::from).collect();
    let mut g = Grid::stack(AxisName::CarrierDiameter, &spec.carrier_diameters_m, &slices, Some(spec.params.clone()))?;
    g.set_reading_outcome(reading_outcome(spec, results));
    Ok(g)
}

/// One carrier's table from its aggregated points (coverage, speed, angle, spin row-major).
fn slice_table(
    spec: &SweepSpec,
    params: &crate::params::ParamSet,
    mut settings: serde_json::Value,
    stats: Vec<crate::model::table::PointValues>,
    command_line: &str,
    notes: Option<String>,
) -> Result<Table, TableError> {
    let mut speeds = vec![0.0];
    speeds.extend(&spec.speeds_m_s);
    let mut angles = vec![0.0];
    angles.extend(&spec.angles_rad);
    let axes = Axes {
        speed_m_s: speeds,
        angle_rad: angles,
        spin_y_rad_s: spec.spins_y_rad_s.clone(),
        coverage: spec.coverages.clone(),
    };
    if let Some(o) = settings.as_object_mut() {
        o.insert("spin_par_rad_s".into(), spec.spin_par_rad_s.into());
        o.insert("spin_per_rad_s".into(), spec.spin_per_rad_s.into());
        // which engine made it: a re-simulation is compared exactly only by the same engine
        o.insert("engine".into(), crate::dem::ENGINE_VERSION.into());
    }
    let meta = TableMeta {
        generator: Generator {
            name: "wallimpact-dem".into(),
            version: spec.generator_version.clone(),
            command_line: command_line.into(),
        },
        created_utc: utc_now_iso8601(),
        params: params.clone(),
        wall: spec.wall.clone(),
        dem_settings: settings,
        orientation_seeds: spec.seeds.clone(),
        notes,
    };
    let mut b = TableBuilder::new(axes, meta)?;
    let [ns, na, nw, _] = spec.grid_shape();
    for (p, v) in stats.into_iter().enumerate() {
        let (i_c, r) = (p / (ns * na * nw), p % (ns * na * nw));
        let (i_s, i_a, i_w) = (r / (na * nw), (r / nw) % na, r % nw);
        b.set_at(i_c, i_s + 1, i_a + 1, i_w, v)?;
    }
    b.finish()
}
