//! The sweep journal: an append-only JSON-lines file, one line per finished impact, so that
//! a killed sweep restarted with the same arguments redoes nothing that finished.
//!
//! Line 1 is a header with the sweep's fingerprint (a hash of its canonical spec) and the
//! spec itself; a journal from other arguments is refused. Every later line is one
//! [`JournalEntry`], written whole and flushed. A last line cut short by a kill is dropped
//! (and truncated away before appending), so nothing else is lost.

use super::{JobResult, SweepSpec};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::fs::{File, OpenOptions};
use std::io::{BufRead, BufReader, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};

/// One finished impact.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct JournalEntry {
    /// Job index in the sweep's enumeration (see [`SweepSpec::job`]).
    pub job: usize,
    pub result: JobResult,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
struct Header {
    journal: String,
    fingerprint: String,
    spec: SweepSpec,
}

const MAGIC: &str = "wallimpact-sweep-journal-v1";

#[derive(Debug, thiserror::Error)]
pub enum JournalError {
    #[error("journal {path}: {source}")]
    Io { path: PathBuf, source: std::io::Error },
    #[error(
        "journal {path} belongs to a different sweep (fingerprint {found}, these arguments give {expected}); \
         use the arguments that started it, or another --out / --journal, or delete the journal to start over"
    )]
    Mismatch { path: PathBuf, found: String, expected: String },
    #[error("journal {path}: {reason}")]
    Corrupt { path: PathBuf, reason: String },
}

/// An open journal: what is already done, and a handle to append to.
pub struct Journal {
    path: PathBuf,
    file: File,
    done: BTreeMap<usize, JobResult>,
}

impl Journal {
    /// Open (or create) the journal for `spec` at `path`, reading what finished before.
    pub fn open(path: &Path, spec: &SweepSpec) -> Result<Journal, JournalError> {
        let io = |source| JournalError::Io { path: path.to_path_buf(), source };
        let fingerprint = spec.fingerprint();
        let mut done = BTreeMap::new();
        if path.exists() {
            let (entries, good_len) = read_entries(path, Some(&fingerprint))?;
            done = entries;
            let file = OpenOptions::new().read(true).write(true).open(path).map_err(io)?;
            // Drop a torn last line (killed mid-write) so appends start on a clean line.
            file.set_len(good_len).map_err(io)?;
            let mut file = file;
            file.seek(SeekFrom::End(0)).map_err(io)?;
            return Ok(Journal { path: path.to_path_buf(), file, done });
        }
        if let Some(dir) = path.parent() {
            if !dir.as_os_str().is_empty() {
                std::fs::create_dir_all(dir).map_err(io)?;
            }
        }
        let mut file = OpenOptions::new().create_new(true).write(true).open(path).map_err(io)?;
        let header = Header { journal: MAGIC.into(), fingerprint, spec: spec.clone() };
        writeln!(file, "{}", serde_json::to_string(&header).expect("header serialises")).map_err(io)?;
        file.sync_data().map_err(io)?;
        Ok(Journal { path: path.to_path_buf(), file, done })
    }

    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Results finished so far, by job index.
    pub fn done(&self) -> &BTreeMap<usize, JobResult> {
        &self.done
    }

    /// Append one finished job (one whole line, flushed to the OS).
    pub fn append(&mut self, entry: JournalEntry) -> Result<(), JournalError> {
        let mut line = serde_json::to_string(&entry).expect("entry serialises");
        line.push('\n');
        self.file
            .write_all(line.as_bytes())
            .and_then(|_| self.file.flush())
            .map_err(|source| JournalError::Io { path: self.path.clone(), source })?;
        self.done.insert(entry.job, entry.result);
        Ok(())
    }
}

/// The sweep's jobs are kept in its journal as the runner hands them over.
impl crate::batch::Store<JobResult> for Journal {
    type Error = JournalError;
    fn keep(&mut self, job: usize, result: &JobResult) -> Result<(), JournalError> {
        self.append(JournalEntry { job, result: result.clone() })
    }
}

/// Read a journal: its spec and entries. With `expect`, refuse a different fingerprint.
/// Returns the entries and the byte length of the well-formed part.
fn read_entries(path: &Path, expect: Option<&str>) -> Result<(BTreeMap<usize, JobResult>, u64), JournalError> {
    let (_, entries, len) = read_full(path, expect)?;
    Ok((entries, len))
}

fn read_full(path: &Path, expect: Option<&str>) -> Result<(SweepSpec, BTreeMap<usize, JobResult>, u64), JournalError> {
    let io = |source| JournalError::Io { path: path.to_path_buf(), source };
    let corrupt = |reason: String| JournalError::Corrupt { path: path.to_path_buf(), reason };
    let mut reader = BufReader::new(File::open(path).map_err(io)?);
    let mut line = String::new();
    let mut good_len: u64 = 0;
    let n = reader.read_line(&mut line).map_err(io)?;
    if n == 0 || !line.ends_with('\n') {
        return Err(corrupt("no complete header line; delete it to start over".into()));
    }
    let header: Header = serde_json::from_str(line.trim_end())
        .map_err(|e| corrupt(format!("not a sweep journal ({e}); delete it or choose another path")))?;
    if header.journal != MAGIC {
        return Err(corrupt(format!("unknown journal format `{}`", header.journal)));
    }
    if let Some(expected) = expect {
        if header.fingerprint != expected {
            return Err(JournalError::Mismatch {
                path: path.to_path_buf(),
                found: header.fingerprint,
                expected: expected.to_string(),
            });
        }
    }
    good_len += n as u64;
    let n_jobs = header.spec.job_count();
    let mut entries = BTreeMap::new();
    loop {
        line.clear();
        let n = reader.read_line(&mut line).map_err(io)?;
        if n == 0 {
            break;
        }
        if !line.ends_with('\n') {
            break; // torn last line: the job is simply redone
        }
        match serde_json::from_str::<JournalEntry>(line.trim_end()) {
            Ok(e) if e.job < n_jobs => {
                entries.insert(e.job, e.result);
            }
            Ok(e) => return Err(corrupt(format!("job index {} out of range (sweep has {n_jobs})", e.job))),
            Err(e) => {
                // A complete but unparsable line is damage, not a kill: refuse rather than guess.
                return Err(corrupt(format!("line after byte {good_len} is not a journal entry: {e}")));
            }
        }
        good_len += n as u64;
    }
    Ok((header.spec, entries, good_len))
}

/// Read a finished (or partial) journal without opening it for writing: its spec and results.
pub fn read(path: &Path) -> Result<(SweepSpec, BTreeMap<usize, JobResult>), JournalError> {
    let (spec, entries, _) = read_full(path, None)?;
    Ok((spec, entries))
}
