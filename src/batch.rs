//! The one runner of every list of DEM impacts — the sweep, `dt-study`, the DEM references
//! of `accuracy` and `settled-check`, `cascade`, `rebound-accuracy`: the jobs not yet done run
//! in rayon's pool, and each result is handed to a [`Store`] on the calling thread, whole and
//! in completion order, as it finishes — the sweep's journal, a study's JSON-lines cache
//! ([`JsonLines`]), or nothing ([`NoStore`]). A study started again with the jobs its store
//! already holds left out redoes nothing that finished (a killed run loses only the impacts
//! that were running). One progress bar, with rate and ETA, counts the jobs.
//!
//! What a job is, how its result is keyed and which of them are done is the caller's: the
//! runner only knows job indices.

use std::collections::BTreeMap;
use std::fs::{File, OpenOptions};
use std::io::{BufRead, BufReader, BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::mpsc;

use serde::de::DeserializeOwned;
use serde::Serialize;

/// Where finished jobs are kept. `keep` is called on the caller's thread only, one result at a
/// time, so a store needs no locking and writes whole lines.
pub trait Store<R> {
    type Error;
    fn keep(&mut self, job: usize, result: &R) -> Result<(), Self::Error>;
}

/// Keep nothing (a study that is fast enough to redo).
pub struct NoStore;

impl<R> Store<R> for NoStore {
    type Error = std::convert::Infallible;
    fn keep(&mut self, _: usize, _: &R) -> Result<(), Self::Error> {
        Ok(())
    }
}

/// The progress bar: what it says before the bar, what it counts, and how many of `total`
/// jobs were done before this run (shown done; the rate and ETA count this run's only).
pub struct Bar<'a> {
    pub label: &'a str,
    pub unit: &'a str,
    pub total: usize,
    pub done_before: usize,
}

/// What a run gave: the results of the jobs it ran, the jobs that failed (not kept), and the
/// store's first error (the runs after it went on but were not kept).
pub struct Ran<R, E, S> {
    pub results: BTreeMap<usize, R>,
    pub failures: Vec<(usize, E)>,
    pub store_error: Option<S>,
}

impl<R, E, S> Ran<R, E, S> {
    /// The first failure by job index and how many failed (taken out of `failures`).
    pub fn first_failure(&mut self) -> Option<(usize, E, usize)> {
        let failures = std::mem::take(&mut self.failures);
        let n = failures.len();
        failures.into_iter().min_by_key(|f| f.0).map(|(j, e)| (j, e, n))
    }
}

/// Run `jobs` (indices into the caller's list) with `work` in rayon's pool; each result is
/// given to `store` as it finishes, and returned. `bar`: `None` for no progress bar.
pub fn run<R, E, S>(
    jobs: &[usize],
    work: impl Fn(usize) -> Result<R, E> + Sync,
    store: &mut S,
    bar: Option<Bar>,
) -> Ran<R, E, S::Error>
where
    R: Send,
    E: Send,
    S: Store<R>,
{
    use rayon::prelude::*;
    let bar = match bar {
        Some(b) => {
            let pb = indicatif::ProgressBar::new(b.total as u64);
            pb.set_style(
                indicatif::ProgressStyle::with_template(&format!(
                    "{{prefix}} [{{elapsed_precise}}] {{wide_bar}} {{pos}}/{{len}} {}  {{per_sec}}  ETA {{eta}}",
                    b.unit
                ))
                .expect("a valid template"),
            );
            pb.set_prefix(b.label.to_string());
            pb.set_position(b.done_before as u64);
            pb.reset_eta();
            pb
        }
        None => indicatif::ProgressBar::hidden(),
    };
    let mut ran = Ran { results: BTreeMap::new(), failures: Vec::new(), store_error: None };
    let (tx, rx) = mpsc::channel::<(usize, Result<R, E>)>();
    std::thread::scope(|scope| {
        let work = &work;
        scope.spawn(move || {
            jobs.par_iter().for_each_with(tx, |tx, &j| {
                let _ = tx.send((j, work(j)));
            });
        });
        // The store is written by this thread alone: whole results, in completion order.
        for (j, r) in rx {
            match r {
                Ok(result) => {
                    if ran.store_error.is_none() {
                        if let Err(e) = store.keep(j, &result) {
                            ran.store_error = Some(e);
                        }
                    }
                    ran.results.insert(j, result);
                }
                Err(e) => ran.failures.push((j, e)),
            }
            bar.inc(1);
        }
    });
    bar.finish_and_clear();
    ran
}

/// A JSON-lines cache: one serialised line per finished job, appended and flushed as each
/// finishes; read back whole lines only (a line cut short by a kill, or one from an older
/// layout, is skipped: its job is simply run again).
pub struct JsonLines {
    path: PathBuf,
    file: BufWriter<File>,
}

impl JsonLines {
    /// The lines of `path` that parse as `L` (none when the file does not exist).
    pub fn read<L: DeserializeOwned>(path: &Path) -> Vec<L> {
        let Ok(f) = File::open(path) else { return Vec::new() };
        BufReader::new(f)
            .lines()
            .map_while(Result::ok)
            .filter_map(|line| serde_json::from_str::<L>(&line).ok())
            .collect()
    }

    /// Open `path` for appending (created, with its folder, when missing).
    pub fn open(path: &Path) -> std::io::Result<Self> {
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir)?;
        }
        let mut f = OpenOptions::new().create(true).read(true).append(true).open(path)?;
        // A line torn by a kill is closed first, so that the next line starts on its own
        // (the torn one is then skipped by `read`, not glued to a good one).
        use std::io::{Read, Seek, SeekFrom};
        if f.seek(SeekFrom::End(0))? > 0 {
            f.seek(SeekFrom::End(-1))?;
            let mut last = [0u8; 1];
            f.read_exact(&mut last)?;
            if last[0] != b'\n' {
                f.write_all(b"\n")?;
            }
        }
        Ok(JsonLines { path: path.to_path_buf(), file: BufWriter::new(f) })
    }

    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Append one line, flushed (a torn line can only be the last one).
    pub fn append<L: Serialize>(&mut self, line: &L) -> std::io::Result<()> {
        let mut text = serde_json::to_string(line).map_err(std::io::Error::other)?;
        text.push('\n');
        self.file.write_all(text.as_bytes())?;
        self.file.flush()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    struct Kept(Vec<(usize, u64)>);
    impl Store<u64> for Kept {
        type Error = String;
        fn keep(&mut self, job: usize, r: &u64) -> Result<(), String> {
            if *r == 49 {
                return Err("disk full".into());
            }
            self.0.push((job, *r));
            Ok(())
        }
    }

    #[test]
    fn every_job_runs_once_failures_are_not_kept_and_a_store_error_is_reported() {
        let jobs: Vec<usize> = (0..40).collect();
        let mut kept = Kept(Vec::new());
        let mut ran = run(&jobs, |j| if j % 10 == 3 { Err(j) } else { Ok((j * j) as u64) }, &mut kept, None);
        assert_eq!(ran.results.len(), 36);
        assert!(ran.results.iter().all(|(&j, &r)| r == (j * j) as u64));
        let mut failed: Vec<usize> = ran.failures.iter().map(|f| f.0).collect();
        failed.sort();
        assert_eq!(failed, vec![3, 13, 23, 33]);
        // 7² = 49 was refused by the store: reported; what finished before it was kept, nothing
        // after it (a store that failed once is not trusted with more)
        assert_eq!(ran.store_error.as_deref(), Some("disk full"));
        assert!(kept.0.len() < 36);
        assert!(kept.0.iter().all(|&(j, r)| r == (j * j) as u64 && j != 7));
        assert_eq!(ran.first_failure().map(|f| (f.0, f.2)), Some((3, 4)));
    }

    #[test]
    fn json_lines_round_trip_and_a_torn_line_is_skipped() {
        let dir = std::env::temp_dir().join(format!("wallimpact-batch-{}", std::process::id()));
        let path = dir.join("sub/cache.jsonl");
        let _ = std::fs::remove_dir_all(&dir);
        let mut c = JsonLines::open(&path).unwrap();
        c.append(&(1u32, 2.5f64)).unwrap();
        c.append(&(2u32, 3.5f64)).unwrap();
        drop(c);
        // a kill mid-write leaves a torn last line
        std::fs::OpenOptions::new().append(true).open(&path).unwrap().write_all(b"[3,4.").unwrap();
        let back: Vec<(u32, f64)> = JsonLines::read(&path);
        assert_eq!(back, vec![(1, 2.5), (2, 3.5)]);
        // reopened after the kill: the next line is not glued to the torn one
        let mut c = JsonLines::open(&path).unwrap();
        c.append(&(5u32, 6.5f64)).unwrap();
        drop(c);
        let back: Vec<(u32, f64)> = JsonLines::read(&path);
        assert_eq!(back, vec![(1, 2.5), (2, 3.5), (5, 6.5)]);
        assert!(JsonLines::read::<(u32, f64)>(&dir.join("missing")).is_empty());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
