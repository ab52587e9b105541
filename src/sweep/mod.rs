//! Sweeps of DEM impacts over a grid (speed × angle × w_y × orientation seed), run in
//! parallel, journalled so that a killed sweep resumes, shardable for job arrays, and
//! aggregated into lookup tables.
//!
//! The sweep does not know how an impact is simulated: it calls a runner for each job
//! ([`dem_runner`] is the DEM one). That keeps the resumable, sharded bookkeeping testable
//! on its own and the DEM engine free of any sweep logic.

pub mod axis;
pub mod dem_runner;
pub mod journal;

pub use dem_runner::{dem_runner, to_grid, to_sized_table, to_table, JobError, ToTableError};

use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::Path;

use crate::batch::{self, Bar};
use crate::model::table::{NodeRebound, PointValues};
use crate::params::{ParamError, ParamSet};
use journal::{Journal, JournalError};

/// Everything that defines a sweep's results. Two sweeps with equal specs produce equal
/// tables; the journal refuses to mix different specs (see [`SweepSpec::fingerprint`]).
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct SweepSpec {
    pub params: ParamSet,
    /// Wall kind name as the DEM understands it ("elastic", "sticky", "sticky-damping").
    pub wall: String,
    pub speeds_m_s: Vec<f64>,
    pub angles_rad: Vec<f64>,
    pub spins_y_rad_s: Vec<f64>,
    /// Fixed spin about v̂ applied to every impact [rad/s] (the paper found it unimportant).
    pub spin_par_rad_s: f64,
    /// Fixed spin about y × v̂ applied to every impact [rad/s].
    pub spin_per_rad_s: f64,
    /// Orientation seeds averaged per grid point.
    pub seeds: Vec<u64>,
    /// API count (None: the parameter set's full monolayer).
    pub api_count: Option<u32>,
    /// The DEM settings, opaque here (settle time, time-step safety, …).
    pub dem_settings: serde_json::Value,
    /// Generator version: a journal from another version is not resumed.
    pub generator_version: String,
    /// Remaining API fractions of the full load, the outermost axis (the agglomerate is the
    /// full monolayer randomly thinned by the orientation seed). `[1.0]`, the default, is
    /// left out of the canonical JSON so that full-load journals keep their fingerprint.
    #[serde(default = "full_load", skip_serializing_if = "is_full_load")]
    pub coverages: Vec<f64>,
    /// Carrier diameters [m], the outermost axis (outside coverage); each impact's physics is
    /// `params.with_carrier_diameter(d)` (docs/design.md §8). Empty, the default: the
    /// parameter set's carrier alone, left out of the canonical JSON so that one-size journals
    /// keep their fingerprint.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub carrier_diameters_m: Vec<f64>,
    /// Record each impact's history transition (the cushion-free fraction of the APIs left,
    /// `dem::history`) so that the table is a history slice with `history_after`. False, the
    /// default, is left out of the canonical JSON (older journals keep their fingerprint).
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub track_history: bool,
}

fn full_load() -> Vec<f64> {
    vec![1.0]
}
fn is_full_load(c: &[f64]) -> bool {
    c == [1.0]
}

/// One impact of a sweep.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Job {
    pub index: usize,
    pub speed_m_s: f64,
    pub angle_rad: f64,
    pub spin_y_rad_s: f64,
    pub seed: u64,
    /// Grid indices (speed, angle, spin, seed).
    pub at: [usize; 4],
    /// Remaining API fraction of this impact and its index on the coverage axis.
    pub coverage: f64,
    pub i_coverage: usize,
    /// Carrier diameter of this impact [m] and its index on the diameter axis.
    pub carrier_diameter_m: f64,
    pub i_diameter: usize,
}

/// What the sweep keeps of one impact.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct JobResult {
    pub detached_fraction: f64,
    pub north_fraction: f64,
    pub south_fraction: f64,
    pub deposited_fraction: f64,
    pub restitution_normal: Option<f64>,
    pub restitution_tangential: Option<f64>,
    /// The runner's full outcome record (for figures and audits).
    #[serde(default)]
    pub outcome: serde_json::Value,
}

/// Why a `--shard K/N` was refused (the text as given).
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum ShardError {
    #[error("shard `{0}` must look like K/N, e.g. 3/8")]
    Form(String),
    #[error("shard `{0}`: {1} is not a number")]
    NotANumber(String, char),
    #[error("shard `{0}`: need 1 <= K <= N")]
    Range(String),
}

/// Why a sweep's spec was refused before any work started.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SpecError {
    #[error("{0}: empty axis")]
    EmptyAxis(&'static str),
    #[error("{axis}: every value must be finite and within [{lo}, {hi}]")]
    OutOfRange { axis: &'static str, lo: f64, hi: f64 },
    #[error("{0}: values must be strictly increasing")]
    NotIncreasing(&'static str),
    #[error("coverages: the last value must be 1 (the full load); a table answers a fully loaded carrier")]
    CoverageNotFull,
    #[error(
        "carrier diameters: the API count follows each diameter (Eq. 8 coverage kept); leave the API count at the parameter set's"
    )]
    ApiCountWithDiameters,
    #[error("carrier diameters: {0}")]
    Diameter(ParamError),
    #[error("seeds: give at least one orientation seed")]
    NoSeeds,
    #[error("seeds: repeated seed")]
    RepeatedSeed,
}

/// `--shard K/N`: this process runs the jobs whose index ≡ K−1 (mod N).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    pub k: usize,
    pub n: usize,
}

impl Shard {
    pub const ALL: Shard = Shard { k: 1, n: 1 };

    pub fn parse(s: &str) -> Result<Shard, ShardError> {
        let (k, n) = s.split_once('/').ok_or_else(|| ShardError::Form(s.to_string()))?;
        let number =
            |x: &str, which| x.trim().parse::<usize>().map_err(|_| ShardError::NotANumber(s.to_string(), which));
        let (k, n) = (number(k, 'K')?, number(n, 'N')?);
        if n == 0 || k == 0 || k > n {
            return Err(ShardError::Range(s.to_string()));
        }
        Ok(Shard { k, n })
    }

    pub fn owns(&self, job: usize) -> bool {
        job % self.n == self.k - 1
    }
}

impl SweepSpec {
    /// [n_speed, n_angle, n_spin, n_seed] of one coverage slice.
    pub fn grid_shape(&self) -> [usize; 4] {
        [self.speeds_m_s.len(), self.angles_rad.len(), self.spins_y_rad_s.len(), self.seeds.len()]
    }

    /// Jobs of one coverage slice.
    fn slice_jobs(&self) -> usize {
        self.grid_shape().iter().product()
    }

    /// Jobs of one diameter slice (every coverage).
    fn diameter_jobs(&self) -> usize {
        self.slice_jobs() * self.coverages.len()
    }

    /// A history sweep with a carrier-diameter axis: one bare-share state of an inhaler table,
    /// made as a format-4 grid (`dem_runner::to_grid`), not a sized table.
    pub fn makes_grid(&self) -> bool {
        self.track_history && !self.carrier_diameters_m.is_empty()
    }

    pub fn job_count(&self) -> usize {
        self.diameter_jobs() * self.diameters_m().len()
    }

    /// The carrier diameters swept [m]: the axis, or the parameter set's carrier alone.
    pub fn diameters_m(&self) -> Vec<f64> {
        if self.carrier_diameters_m.is_empty() {
            vec![self.params.carrier.diameter_m]
        } else {
            self.carrier_diameters_m.clone()
        }
    }

    /// The physics of diameter slice `i_diameter` (docs/design.md §8).
    pub fn params_at(&self, i_diameter: usize) -> Result<ParamSet, ParamError> {
        match self.carrier_diameters_m.get(i_diameter) {
            Some(&d) => self.params.with_carrier_diameter(d),
            None => Ok(self.params.clone()),
        }
    }

    /// Job `index` in row-major order (diameter, coverage, speed, angle, spin, seed): a
    /// one-size, full-load sweep numbers its jobs as before either axis existed.
    pub fn job(&self, index: usize) -> Job {
        let [_, na, nw, nk] = self.grid_shape();
        let (i_d, index_in_d) = (index / self.diameter_jobs(), index % self.diameter_jobs());
        let (c, r) = (index_in_d / self.slice_jobs(), index_in_d % self.slice_jobs());
        let k = r % nk;
        let w = (r / nk) % nw;
        let a = (r / (nk * nw)) % na;
        let s = r / (nk * nw * na);
        Job {
            index,
            speed_m_s: self.speeds_m_s[s],
            angle_rad: self.angles_rad[a],
            spin_y_rad_s: self.spins_y_rad_s[w],
            seed: self.seeds[k],
            at: [s, a, w, k],
            coverage: self.coverages[c],
            i_coverage: c,
            carrier_diameter_m: self.diameters_m()[i_d],
            i_diameter: i_d,
        }
    }

    /// Check the axes before any work starts.
    pub fn validate(&self) -> Result<(), SpecError> {
        let axis = |name: &'static str, v: &[f64], lo: f64, hi: f64| -> Result<(), SpecError> {
            if v.is_empty() {
                return Err(SpecError::EmptyAxis(name));
            }
            if v.iter().any(|x| !x.is_finite() || *x < lo || *x > hi) {
                return Err(SpecError::OutOfRange { axis: name, lo, hi });
            }
            if v.windows(2).any(|w| w[0] >= w[1]) {
                return Err(SpecError::NotIncreasing(name));
            }
            Ok(())
        };
        axis("speeds", &self.speeds_m_s, 1e-6, 1e3)?;
        axis("angles", &self.angles_rad, 1e-6, std::f64::consts::FRAC_PI_2)?;
        axis("spins-y", &self.spins_y_rad_s, -1e8, 1e8)?;
        axis("coverages", &self.coverages, 1e-6, 1.0)?;
        if self.coverages.last() != Some(&1.0) {
            return Err(SpecError::CoverageNotFull);
        }
        if !self.carrier_diameters_m.is_empty() {
            axis("carrier diameters", &self.carrier_diameters_m, 1e-9, 1.0)?;
            if self.api_count.is_some() {
                return Err(SpecError::ApiCountWithDiameters);
            }
            for i in 0..self.carrier_diameters_m.len() {
                self.params_at(i).map_err(SpecError::Diameter)?;
            }
        }
        if self.seeds.is_empty() {
            return Err(SpecError::NoSeeds);
        }
        let mut s = self.seeds.clone();
        s.sort_unstable();
        s.dedup();
        if s.len() != self.seeds.len() {
            return Err(SpecError::RepeatedSeed);
        }
        Ok(())
    }

    /// FNV-1a hash of the canonical JSON of the spec: equal specs, equal fingerprints.
    pub fn fingerprint(&self) -> String {
        let text = serde_json::to_string(self).expect("spec serialises");
        let mut h: u64 = 0xcbf2_9ce4_8422_2325;
        for b in text.bytes() {
            h ^= b as u64;
            h = h.wrapping_mul(0x0000_0100_0000_01b3);
        }
        format!("{h:016x}")
    }
}

#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    #[error("{0}")]
    Spec(#[from] SpecError),
    #[error(transparent)]
    Journal(#[from] JournalError),
    /// Some jobs' runner failed; `first_error` is the runner's error of the lowest such job.
    #[error("{failed} impact(s) failed (first: job {first_job}: {first_error}); finished ones are kept in the journal, rerun the same command to retry")]
    Jobs { failed: usize, first_job: usize, first_error: Box<dyn std::error::Error + Send + Sync> },
}

/// A job of a complete sweep without a result (what [`aggregate`] needs is missing).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("job {job} (speed {speed_m_s} m/s, angle {angle_deg:.2} deg, spin_y {spin_y_rad_s} rad/s, seed {seed}) has no result")]
pub struct MissingResult {
    pub job: usize,
    pub speed_m_s: f64,
    pub angle_deg: f64,
    pub spin_y_rad_s: f64,
    pub seed: u64,
}

/// Why the journals of a sharded sweep do not make one table.
#[derive(Debug, thiserror::Error)]
pub enum MergeError {
    #[error(transparent)]
    Journal(#[from] JournalError),
    #[error("{} is a journal of a different sweep than {}", journal.display(), first.display())]
    OtherSweep { journal: std::path::PathBuf, first: std::path::PathBuf },
    #[error("no journals given")]
    NoJournals,
    #[error(
        "{missing} of {jobs} impacts are missing (first: job {first_job}); run the missing shards (or rerun them: they resume)"
    )]
    Missing { missing: usize, jobs: usize, first_job: usize },
}

/// What a sweep run did.
#[derive(Debug, Clone)]
pub struct SweepReport {
    /// Jobs of this shard already in the journal when the run started.
    pub resumed: usize,
    /// Jobs run now.
    pub ran: usize,
    /// All results of this shard, by job index.
    pub results: BTreeMap<usize, JobResult>,
    pub wall_time_s: f64,
}

/// Run the jobs of `shard` not yet in the journal, in parallel (rayon's pool), appending each
/// result as it finishes. `progress` shows a bar with rate and ETA on stderr.
pub fn run<R, E>(
    spec: &SweepSpec,
    journal_path: &Path,
    shard: Shard,
    runner: R,
    progress: bool,
) -> Result<SweepReport, SweepError>
where
    R: Fn(&Job) -> Result<JobResult, E> + Sync,
    E: std::error::Error + Send + Sync + 'static,
{
    spec.validate()?;
    let start = std::time::Instant::now();
    let mut journal = Journal::open(journal_path, spec)?;
    let mine: Vec<usize> = (0..spec.job_count()).filter(|&j| shard.owns(j)).collect();
    let pending: Vec<usize> = mine.iter().copied().filter(|j| !journal.done().contains_key(j)).collect();
    let resumed = mine.len() - pending.len();
    let label = format!("sweep {} {}", spec.params.name, spec.wall);
    let bar = progress.then(|| Bar { label: &label, unit: "impacts", total: mine.len(), done_before: resumed });
    let mut ran = batch::run(&pending, |j| runner(&spec.job(j)), &mut journal, bar);
    if let Some(e) = ran.store_error {
        return Err(e.into());
    }
    let ran_count = ran.results.len();
    if let Some((first_job, first, failed)) = ran.first_failure() {
        return Err(SweepError::Jobs { failed, first_job, first_error: Box::new(first) });
    }
    let results = journal.done().iter().filter(|(j, _)| shard.owns(**j)).map(|(j, r)| (*j, r.clone())).collect();
    Ok(SweepReport { resumed, ran: ran_count, results, wall_time_s: start.elapsed().as_secs_f64() })
}

/// The carrier's state after the impact from a DEM outcome record (`velocity_over_speed`,
/// `carrier_spin_rad_s`); `None` for results without one (e.g. test runners).
fn rebound_of(r: &JobResult) -> Option<NodeRebound> {
    let triple = |key: &str| -> Option<[f64; 3]> { serde_json::from_value(r.outcome.get(key)?.clone()).ok() };
    Some(NodeRebound { velocity_over_speed: triple("velocity_over_speed")?, spin_rad_s: triple("carrier_spin_rad_s")? })
}

/// Average the results of a complete sweep per (diameter, coverage, speed, angle, spin) point,
/// row-major: means over the orientation seeds, `detached_spread` = max − min of η over them
/// (0 for one seed), restitution averaged over the seeds where it is defined, the rebound
/// (velocity and spin after the impact) averaged when every seed has it.
/// Errors name the first missing job.
pub fn aggregate(spec: &SweepSpec, results: &BTreeMap<usize, JobResult>) -> Result<Vec<PointValues>, MissingResult> {
    let [ns, na, nw, nk] = spec.grid_shape();
    let points = ns * na * nw * spec.coverages.len() * spec.diameters_m().len();
    let mut out = Vec::with_capacity(points);
    for p in 0..points {
        let mut rs = Vec::with_capacity(nk);
        for k in 0..nk {
            let j = p * nk + k;
            let r = results.get(&j).ok_or_else(|| {
                let job = spec.job(j);
                MissingResult {
                    job: j,
                    speed_m_s: job.speed_m_s,
                    angle_deg: job.angle_rad.to_degrees(),
                    spin_y_rad_s: job.spin_y_rad_s,
                    seed: job.seed,
                }
            })?;
            rs.push(r);
        }
        let mean = |f: &dyn Fn(&JobResult) -> f64| rs.iter().map(|r| f(r)).sum::<f64>() / nk as f64;
        let mean_opt = |f: &dyn Fn(&JobResult) -> Option<f64>| {
            let v: Vec<f64> = rs.iter().filter_map(|r| f(r)).collect();
            if v.is_empty() {
                None
            } else {
                Some(v.iter().sum::<f64>() / v.len() as f64)
            }
        };
        let rebounds: Option<Vec<NodeRebound>> = rs.iter().map(|r| rebound_of(r)).collect();
        let rebound = rebounds.map(|v| {
            let mean3 = |f: &dyn Fn(&NodeRebound) -> [f64; 3]| -> [f64; 3] {
                std::array::from_fn(|i| v.iter().map(|r| f(r)[i]).sum::<f64>() / nk as f64)
            };
            NodeRebound { velocity_over_speed: mean3(&|r| r.velocity_over_speed), spin_rad_s: mean3(&|r| r.spin_rad_s) }
        });
        let (lo, hi) = rs.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), r| {
            (lo.min(r.detached_fraction), hi.max(r.detached_fraction))
        });
        out.push(PointValues {
            detached_fraction: mean(&|r| r.detached_fraction),
            north_fraction: mean(&|r| r.north_fraction),
            south_fraction: mean(&|r| r.south_fraction),
            deposited_fraction: mean(&|r| r.deposited_fraction),
            detached_spread: hi - lo,
            restitution_normal: mean_opt(&|r| r.restitution_normal),
            restitution_tangential: mean_opt(&|r| r.restitution_tangential),
            rebound,
        });
    }
    Ok(out)
}

/// Results of several shard journals of one sweep, joined. Refuses journals of different
/// sweeps and reports which jobs are still missing.
pub fn merge_journals(paths: &[&Path]) -> Result<(SweepSpec, BTreeMap<usize, JobResult>), MergeError> {
    let mut spec: Option<SweepSpec> = None;
    let mut all = BTreeMap::new();
    for p in paths {
        let (s, r) = journal::read(p)?;
        match &spec {
            None => spec = Some(s),
            Some(first) if first.fingerprint() != s.fingerprint() => {
                return Err(MergeError::OtherSweep { journal: p.to_path_buf(), first: paths[0].to_path_buf() });
            }
            _ => {}
        }
        all.extend(r);
    }
    let spec = spec.ok_or(MergeError::NoJournals)?;
    let missing = spec.job_count() - all.len();
    if missing > 0 {
        let first_job = (0..spec.job_count()).find(|j| !all.contains_key(j)).unwrap();
        return Err(MergeError::Missing { missing, jobs: spec.job_count(), first_job });
    }
    Ok((spec, all))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec() -> SweepSpec {
        SweepSpec {
            params: ParamSet::table1(),
            wall: "elastic".into(),
            speeds_m_s: vec![1.0, 2.0, 3.0],
            angles_rad: vec![0.1, 0.5, 1.0, 1.5],
            spins_y_rad_s: vec![-1e5, 0.0, 1e5],
            spin_par_rad_s: 0.0,
            spin_per_rad_s: 0.0,
            seeds: vec![1, 2],
            api_count: None,
            dem_settings: serde_json::json!({"settle_s": 2e-6}),
            generator_version: "test".into(),
            coverages: vec![1.0],
            carrier_diameters_m: vec![],
            track_history: false,
        }
    }

    /// A stand-in runner for testing the bookkeeping only: a smooth formula of the job.
    fn formula(job: &Job) -> Result<JobResult, std::convert::Infallible> {
        let e = (job.speed_m_s * job.angle_rad.sin() / 4.0 + job.seed as f64 * 1e-3).min(1.0);
        Ok(JobResult {
            detached_fraction: e,
            north_fraction: e / 3.0,
            south_fraction: e - e / 3.0,
            deposited_fraction: 0.0,
            restitution_normal: Some(0.9),
            restitution_tangential: None,
            outcome: serde_json::Value::Null,
        })
    }

    fn tmp(name: &str) -> std::path::PathBuf {
        let d = std::env::temp_dir().join(format!("wallimpact-sweep-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    #[test]
    fn job_enumeration_round_trips() {
        let s = spec();
        assert_eq!(s.job_count(), 3 * 4 * 3 * 2);
        let j = s.job(37);
        let [a, b, c, d] = j.at;
        assert_eq!(((a * 4 + b) * 3 + c) * 2 + d, 37);
    }

    #[test]
    fn resume_redoes_nothing_and_refuses_other_specs() {
        let d = tmp("resume");
        let path = d.join("j.jsonl");
        let s = spec();
        let count = std::sync::atomic::AtomicUsize::new(0);
        let counting = |j: &Job| {
            count.fetch_add(1, std::sync::atomic::Ordering::SeqCst);
            formula(j)
        };
        // First run only shard 1/2, then the whole sweep: only the other half runs.
        let r1 = run(&s, &path, Shard { k: 1, n: 2 }, counting, false).unwrap();
        assert_eq!(r1.ran, s.job_count() / 2);
        let r2 = run(&s, &path, Shard::ALL, counting, false).unwrap();
        assert_eq!(r2.resumed, s.job_count() / 2);
        assert_eq!(r2.ran, s.job_count() / 2);
        assert_eq!(count.load(std::sync::atomic::Ordering::SeqCst), s.job_count());
        let r3 = run(&s, &path, Shard::ALL, counting, false).unwrap();
        assert_eq!(r3.ran, 0);
        // A torn last line (a kill mid-write) loses only that job.
        let text = std::fs::read_to_string(&path).unwrap();
        std::fs::write(&path, &text[..text.len() - 10]).unwrap();
        let r4 = run(&s, &path, Shard::ALL, formula, false).unwrap();
        assert_eq!(r4.ran, 1);
        assert_eq!(r4.results, r2.results);
        // Different arguments: refused with a message that says what to do.
        let mut other = s.clone();
        other.speeds_m_s.push(4.0);
        let e = run(&other, &path, Shard::ALL, formula, false).unwrap_err().to_string();
        assert!(e.contains("different sweep") && e.contains("delete the journal"), "{e}");
    }

    #[test]
    fn shards_merge_to_the_unsharded_result() {
        let d = tmp("shards");
        let s = spec();
        let whole = run(&s, &d.join("all.jsonl"), Shard::ALL, formula, false).unwrap();
        let paths: Vec<_> = (1..=3).map(|k| d.join(format!("s{k}.jsonl"))).collect();
        for (k, p) in paths.iter().enumerate() {
            run(&s, p, Shard { k: k + 1, n: 3 }, formula, false).unwrap();
        }
        let refs: Vec<&Path> = paths.iter().map(|p| p.as_path()).collect();
        let err = merge_journals(&refs[..2]).unwrap_err().to_string();
        assert!(err.contains("missing"), "{err}");
        let (ms, merged) = merge_journals(&refs).unwrap();
        assert_eq!(ms, s);
        assert_eq!(merged, whole.results);
        assert_eq!(aggregate(&s, &merged).unwrap(), aggregate(&s, &whole.results).unwrap());
    }

    #[test]
    fn aggregate_means_and_spread() {
        let s = spec();
        let results: BTreeMap<usize, JobResult> =
            (0..s.job_count()).map(|j| (j, formula(&s.job(j)).unwrap())).collect();
        let a = aggregate(&s, &results).unwrap();
        assert_eq!(a.len(), 36);
        assert!((a[0].detached_spread - 1e-3).abs() < 1e-12);
        let mut partial = results.clone();
        partial.remove(&5);
        let e = aggregate(&s, &partial).unwrap_err();
        assert_eq!(e.job, 5);
        assert!(e.to_string().starts_with("job 5 (speed "), "{e}");
    }

    #[test]
    fn coverage_axis_is_outermost_and_full_load_keeps_the_fingerprint() {
        let s = spec();
        // `[1.0]` is left out of the canonical JSON: journals written before coverage existed
        // still resume.
        assert!(!serde_json::to_string(&s).unwrap().contains("coverages"));
        let mut c = s.clone();
        c.coverages = vec![0.25, 0.5, 1.0];
        assert_ne!(c.fingerprint(), s.fingerprint());
        assert_eq!(c.job_count(), 3 * s.job_count());
        for j in 0..s.job_count() {
            let (a, b) = (s.job(j), c.job(2 * s.job_count() + j));
            assert_eq!((a.at, a.seed, b.coverage, b.i_coverage), (b.at, b.seed, 1.0, 2));
        }
        assert_eq!(c.job(5).coverage, 0.25);
        let mut bad = s.clone();
        bad.coverages = vec![0.5];
        assert!(bad.validate().unwrap_err().to_string().contains("must be 1"));
        bad.coverages = vec![0.0, 1.0];
        assert!(bad.validate().is_err());
        // Aggregation keeps the coverage slices apart, full load last.
        let results: BTreeMap<usize, JobResult> =
            (0..c.job_count()).map(|j| (j, formula(&c.job(j)).unwrap())).collect();
        assert_eq!(aggregate(&c, &results).unwrap().len(), 3 * 36);
    }

    /// The diameter axis is outermost (outside coverage), a one-size spec keeps its
    /// fingerprint, each job carries its diameter's physics, and sized shards merge to the
    /// unsharded result.
    #[test]
    fn diameter_axis_is_outermost_and_sized_shards_merge() {
        let s = spec();
        assert!(!serde_json::to_string(&s).unwrap().contains("carrier_diameters_m"));
        let mut z = s.clone();
        z.carrier_diameters_m = vec![60e-6, 100e-6, 140e-6];
        z.coverages = vec![0.5, 1.0];
        assert_ne!(z.fingerprint(), s.fingerprint());
        assert_eq!(z.job_count(), 3 * 2 * s.job_count());
        for j in 0..s.job_count() {
            let (a, b) = (s.job(j), z.job(2 * 2 * s.job_count() + s.job_count() + j));
            assert_eq!((a.at, a.seed), (b.at, b.seed));
            assert_eq!((b.carrier_diameter_m, b.i_diameter, b.coverage), (140e-6, 2, 1.0));
        }
        let cfg = dem_runner::impact_config(&z, &z.job(0)).unwrap();
        assert_eq!((cfg.params.carrier.diameter_m, cfg.params.api_count), (60e-6, 338));
        assert_eq!(dem_runner::impact_config(&s, &s.job(0)).unwrap().params, s.params);
        let mut bad = z.clone();
        bad.api_count = Some(100);
        assert!(bad.validate().unwrap_err().to_string().contains("API count follows each diameter"));
        bad.api_count = None;
        bad.carrier_diameters_m = vec![100e-6, 60e-6];
        assert!(bad.validate().unwrap_err().to_string().contains("strictly increasing"));
        bad.carrier_diameters_m = vec![4e-6, 60e-6];
        assert!(bad.validate().unwrap_err().to_string().contains("not larger than the API"));

        let d = tmp("sized-shards");
        let whole = run(&z, &d.join("all.jsonl"), Shard::ALL, formula, false).unwrap();
        let paths: Vec<_> = (1..=4).map(|k| d.join(format!("s{k}.jsonl"))).collect();
        for (k, p) in paths.iter().enumerate() {
            run(&z, p, Shard { k: k + 1, n: 4 }, formula, false).unwrap();
        }
        let refs: Vec<&Path> = paths.iter().map(|p| p.as_path()).collect();
        let (ms, merged) = merge_journals(&refs).unwrap();
        assert_eq!(ms, z);
        assert_eq!(merged, whole.results);
        assert_eq!(aggregate(&z, &merged).unwrap(), aggregate(&z, &whole.results).unwrap());
        assert_eq!(aggregate(&z, &merged).unwrap().len(), 3 * 2 * 36);
    }

    #[test]
    fn shard_parsing() {
        assert_eq!(Shard::parse("3/8").unwrap(), Shard { k: 3, n: 8 });
        assert!(Shard::parse("0/8").is_err() && Shard::parse("9/8").is_err() && Shard::parse("x").is_err());
    }

    #[test]
    fn failing_jobs_are_not_journalled() {
        let d = tmp("fail");
        let path = d.join("j.jsonl");
        let s = spec();
        let flaky = |j: &Job| {
            if j.index == 7 {
                Err(std::io::Error::other("boom"))
            } else {
                formula(j).map_err(|never| match never {})
            }
        };
        let e = run(&s, &path, Shard::ALL, flaky, false).unwrap_err().to_string();
        assert!(e.contains("job 7") && e.contains("boom"), "{e}");
        let r = run(&s, &path, Shard::ALL, formula, false).unwrap();
        assert_eq!(r.ran, 1);
    }
}
