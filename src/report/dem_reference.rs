//! The DEM answers a report compares the models with: one reference per off-grid point, the
//! mean η over a table's orientation seeds, run by the one runner (`crate::batch`: parallel,
//! one progress bar) and cached in a JSON-lines file keyed by the table's checksum, so that a
//! rerun (or a killed run) redoes nothing. Shared by `accuracy` (3-axis tables) and `accuracy --sized` (a diameter axis).

use std::collections::BTreeMap;
use std::path::Path;

use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};

use super::error::ReportError;
use crate::batch::{self, Bar, JsonLines, Store};
use crate::dem::{self, ImpactConfig};

/// One line of the cache: which table, which point of its placement, the DEM's answer there.
#[derive(Serialize, Deserialize)]
struct CacheLine<R> {
    table_checksum: String,
    index: usize,
    reference: R,
}

/// Where references are cached and which table they belong to.
pub struct Cache<'a> {
    pub path: &'a Path,
    pub table_checksum: &'a str,
}

/// How one point becomes a reference.
pub struct Job<'a, P, R> {
    /// The table's orientation seeds: a reference is the mean over them.
    pub seeds: &'a [u64],
    /// The DEM impact at a point and seed (the table's own physics).
    pub config: &'a (dyn Fn(&P, u64) -> Result<ImpactConfig, ReportError> + Sync),
    /// The reference of a point from its mean η.
    pub reference: &'a (dyn Fn(&P, f64) -> R + Sync),
    /// Whether a cached reference was made at this point (a cache line of another placement
    /// with the same index is not).
    pub same_point: &'a (dyn Fn(&R, &P) -> bool + Sync),
}

/// The references at every point, in order: cached ones read back, the others simulated (in
/// rayon's pool) and appended to the cache as they finish. `progress`: the bar's label, or
/// `None` for no bar.
pub fn references<P: Sync, R: Serialize + DeserializeOwned + Clone + Send>(
    cache: &Cache,
    points: &[P],
    job: &Job<P, R>,
    progress: Option<&str>,
) -> Result<Vec<R>, ReportError> {
    let sample = |p: &P, seed: u64| Ok(dem::simulate(&(job.config)(p, seed)?)?.detached_fraction);
    let reference = |p: &P, etas: &[f64]| (job.reference)(p, etas.iter().sum::<f64>() / etas.len() as f64);
    let each = Each { seeds: job.seeds, sample: &sample, reference: &reference, same_point: job.same_point };
    references_of(cache, points, &each, progress)
}

/// How one point becomes a reference when a seed's sample is more than its η (e.g. two runs,
/// or several readings of one): the general form of [`Job`].
pub struct Each<'a, P, S, R> {
    pub seeds: &'a [u64],
    /// What one seed's DEM gives at a point.
    pub sample: &'a (dyn Fn(&P, u64) -> Result<S, ReportError> + Sync),
    /// The reference of a point from its seeds' samples (in seed order).
    pub reference: &'a (dyn Fn(&P, &[S]) -> R + Sync),
    pub same_point: &'a (dyn Fn(&R, &P) -> bool + Sync),
}

/// [`references`] for any per-seed sample: the one cached, parallel, resumable loop.
pub fn references_of<P: Sync, S, R: Serialize + DeserializeOwned + Clone + Send>(
    cache: &Cache,
    points: &[P],
    job: &Each<P, S, R>,
    progress: Option<&str>,
) -> Result<Vec<R>, ReportError> {
    let mut done: BTreeMap<usize, R> = BTreeMap::new();
    for c in JsonLines::read::<CacheLine<R>>(cache.path) {
        if c.table_checksum == cache.table_checksum
            && c.index < points.len()
            && (job.same_point)(&c.reference, &points[c.index])
        {
            done.insert(c.index, c.reference);
        }
    }
    let todo: Vec<usize> = (0..points.len()).filter(|i| !done.contains_key(i)).collect();
    let cache_error = |source| ReportError::Cache { path: cache.path.to_path_buf(), source };
    let mut store =
        References { file: JsonLines::open(cache.path).map_err(cache_error)?, table_checksum: cache.table_checksum };
    let bar = progress.map(|label| Bar { label, unit: "points", total: points.len(), done_before: done.len() });
    let point = |i: usize| -> Result<R, ReportError> {
        let samples = job.seeds.iter().map(|&seed| (job.sample)(&points[i], seed)).collect::<Result<Vec<S>, _>>()?;
        Ok((job.reference)(&points[i], &samples))
    };
    let mut ran = batch::run(&todo, point, &mut store, bar);
    if let Some((_, e, _)) = ran.first_failure() {
        return Err(e);
    }
    if let Some(e) = ran.store_error {
        return Err(cache_error(e));
    }
    done.extend(ran.results);
    Ok((0..points.len()).map(|i| done[&i].clone()).collect())
}

/// The references' cache: one line per point as it finishes.
struct References<'a> {
    file: JsonLines,
    table_checksum: &'a str,
}

impl<R: Serialize> Store<R> for References<'_> {
    type Error = std::io::Error;
    fn keep(&mut self, index: usize, reference: &R) -> std::io::Result<()> {
        self.file.append(&CacheLine { table_checksum: self.table_checksum.to_string(), index, reference })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::table::Table;
    use crate::sweep::dem_runner::table_impact_config;

    #[test]
    fn a_rerun_reads_the_cache_back_and_other_tables_lines_are_ignored() {
        let table = Table::load(concat!(env!("CARGO_MANIFEST_DIR"), "/tables/tong2015-elastic-t2us.json")).unwrap();
        let base = table_impact_config(&table, 0.0, 0.0, 0.0, 1.0, 0).unwrap();
        let points = [(12.5, 0.6), (17.5, 1.2)];
        let simulated = std::sync::atomic::AtomicUsize::new(0);
        let config = |p: &(f64, f64), seed: u64| {
            simulated.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
            Ok(ImpactConfig { speed_m_s: p.0, angle_rad: p.1, seed, ..base.clone() })
        };
        let job = Job {
            seeds: table.orientation_seeds(),
            config: &config,
            reference: &|p: &(f64, f64), eta: f64| (p.0, eta),
            same_point: &|r: &(f64, f64), p: &(f64, f64)| r.0 == p.0,
        };
        let path = std::env::temp_dir().join(format!("wallimpact-ref-cache-{}.jsonl", std::process::id()));
        let _ = std::fs::remove_file(&path);
        // A line of another table at index 0 must not be taken for this one's.
        std::fs::write(&path, "{\"table_checksum\":\"other\",\"index\":0,\"reference\":[12.5,0.5]}\n").unwrap();
        let cache = Cache { path: &path, table_checksum: table.checksum() };
        let first = references(&cache, &points, &job, None).unwrap();
        let seeds = table.orientation_seeds().len();
        assert_eq!(simulated.load(std::sync::atomic::Ordering::Relaxed), 2 * seeds);
        let mut eta = 0.0;
        for &seed in table.orientation_seeds() {
            eta += dem::simulate(&config(&points[0], seed).unwrap()).unwrap().detached_fraction;
        }
        assert_eq!(first[0], (12.5, eta / seeds as f64), "the mean over the table's seeds");
        let lines = std::fs::read_to_string(&path).unwrap().lines().count();
        simulated.store(0, std::sync::atomic::Ordering::Relaxed);
        let again = references(&cache, &points, &job, None).unwrap();
        let lines_after = std::fs::read_to_string(&path).unwrap().lines().count();
        let _ = std::fs::remove_file(&path);
        assert_eq!(again, first);
        assert_eq!(simulated.load(std::sync::atomic::Ordering::Relaxed), 0, "nothing simulated again");
        assert_eq!((lines, lines_after), (3, 3), "nothing appended again");
    }
}
