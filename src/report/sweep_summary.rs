//! What `wallimpact-dem sweep` says when it stops: how many impacts ran and were resumed, and,
//! for a shard, how to make the table once every shard is done; where its journal goes.

use std::path::Path;

use crate::sweep::{Shard, SweepReport};

/// Impacts done, resumed from `journal` and run now, and the time taken.
pub fn summary(report: &SweepReport, journal: &Path) -> String {
    format!(
        "wallimpact-dem sweep: {} impacts ({} resumed from {}, {} run now) in {:.1} s",
        report.results.len(),
        report.resumed,
        journal.display(),
        report.ran,
        report.wall_time_s
    )
}

/// After shard K of N: the `merge` command that joins the N journals into the table `out`.
pub fn shard_done(shard: Shard, out: &Path) -> String {
    format!(
        "shard {}/{} done; when all shards are done: wallimpact-dem merge --out {} <the {} journals>",
        shard.k,
        shard.n,
        out.display(),
        shard.n
    )
}

/// The journal a sweep writes to `out` by default: `OUT.journal.jsonl`, or
/// `OUT.shard-K-of-N.journal.jsonl` for a shard (so that the shards of one sweep never share one).
pub fn default_journal(out: &Path, shard: Shard) -> std::path::PathBuf {
    let mut p = out.to_path_buf().into_os_string();
    if shard == Shard::ALL {
        p.push(".journal.jsonl");
    } else {
        p.push(format!(".shard-{}-of-{}.journal.jsonl", shard.k, shard.n));
    }
    p.into()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_shard_has_a_journal_of_its_own() {
        let out = Path::new("tables/t.json");
        assert_eq!(default_journal(out, Shard::ALL), Path::new("tables/t.json.journal.jsonl"));
        assert_eq!(default_journal(out, Shard { k: 3, n: 8 }), Path::new("tables/t.json.shard-3-of-8.journal.jsonl"));
        let note = shard_done(Shard { k: 3, n: 8 }, out);
        assert!(note.starts_with("shard 3/8 done") && note.contains("merge --out tables/t.json <the 8 journals>"));
    }
}
