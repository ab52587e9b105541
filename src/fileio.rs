//! File helpers shared by the model files (tables, Weibull fits): atomic writes and short
//! excerpts of untrusted text for messages.

use std::io::Write;
use std::path::{Path, PathBuf};

/// Why an atomic write failed: the step and the system's message. The message is kept as
/// text (with its kind) so that the model errors holding this stay `Clone` and `PartialEq`.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum WriteError {
    #[error("the path names no file")]
    NoFileName,
    #[error("{step}: {message}")]
    Io { step: WriteStep, kind: std::io::ErrorKind, message: String },
}

/// The step of [`write_atomic`] that failed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum WriteStep {
    Create,
    Write,
    Flush,
    Rename,
}

impl std::fmt::Display for WriteStep {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            WriteStep::Create => "create temporary file",
            WriteStep::Write => "write temporary file",
            WriteStep::Flush => "flush temporary file",
            WriteStep::Rename => "rename temporary file into place",
        })
    }
}

/// Write `bytes` to `path` atomically: a temporary file in the same directory, flushed, then
/// renamed into place, so a reader never sees half a file and a failed write leaves the old
/// one. The error says which step failed.
pub(crate) fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), WriteError> {
    let file_name = path.file_name().ok_or(WriteError::NoFileName)?;
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    // Unique per process and call, so concurrent writers never share a temporary.
    static COUNTER: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
    let n = COUNTER.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let tmp = dir.join(format!(".{}.tmp-{}-{n}", file_name.to_string_lossy(), std::process::id()));
    let at = |step: WriteStep| move |e: std::io::Error| WriteError::Io { step, kind: e.kind(), message: e.to_string() };
    let result = (|| {
        let mut f = std::fs::File::create(&tmp).map_err(at(WriteStep::Create))?;
        f.write_all(bytes).map_err(at(WriteStep::Write))?;
        f.sync_all().map_err(at(WriteStep::Flush))?;
        std::fs::rename(&tmp, path).map_err(at(WriteStep::Rename))
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

/// Shorten text copied from a file into a message, so a hostile file cannot flood a log.
pub(crate) fn excerpt(s: &str) -> String {
    const MAX: usize = 80;
    if s.chars().count() <= MAX {
        s.to_string()
    } else {
        let mut t: String = s.chars().take(MAX).collect();
        t.push('…');
        t
    }
}
