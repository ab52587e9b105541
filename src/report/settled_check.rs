//! `settled-check`: is a table read at the settled end really settled? Random grid nodes of
//! the table are simulated again with the table's own parameters, wall, DEM settings and seeds
//! (run A: must give the stored η, to the last bit for a table of this engine), then once more
//! run on for `later_s` past the table's reading (run B): after the settled end when the impact
//! settled, after the time cap when it did not. The difference of the two η is how much the
//! table's answer would still move had it been read `later_s` later.

use super::dem_reference::{self, Cache, Each};
use super::error::ReportError;
use crate::dem::scene::SplitMix64;
use crate::dem::{self, ImpactConfig};
use crate::model::table::Table;
use crate::sweep::dem_runner::table_impact_config;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// One node: the table's η, the DEM's again (run A), and `later_s` after the reading (run B),
/// each the mean over the table's seeds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct NodeDrift {
    pub speed_m_s: f64,
    pub angle_rad: f64,
    pub spin_y_rad_s: f64,
    pub table_eta: f64,
    pub rerun_eta: f64,
    pub later_eta: f64,
    /// Seeds whose run A reached the time cap before the layer settled.
    pub capped_seeds: u32,
}

/// One seed's two runs: η at the table's reading, η `later_s` after it, and whether the cap
/// came first.
type Sample = (f64, f64, bool);

/// `nodes` distinct random non-boundary nodes of the table (speed > 0, angle > 0), drawn with
/// `seed`: (speed, angle, spin) index triples.
pub fn random_nodes(table: &Table, nodes: usize, seed: u64) -> Vec<(usize, usize, usize)> {
    let (ns, na, nw) = (table.speed_m_s().len(), table.angle_rad().len(), table.spin_y_rad_s().len());
    let all = (ns - 1) * (na - 1) * nw;
    let mut rng = SplitMix64::new(seed);
    let mut picked: Vec<usize> = Vec::new();
    while picked.len() < nodes.min(all) {
        let k = (rng.next_u64() % all as u64) as usize;
        if !picked.contains(&k) {
            picked.push(k);
        }
    }
    picked.iter().map(|&k| (1 + k / ((na - 1) * nw), 1 + (k / nw) % (na - 1), k % nw)).collect()
}

/// Runs A and B of one seed (see the module's text). With the settled rule, B is A run on: up
/// to A's reading it is the same run (deterministic, and the longer cap changes nothing before
/// it), so where B settles before A's cap it gives both η and A need not run.
fn sample(base: &ImpactConfig, later_s: f64) -> Result<Sample, ReportError> {
    let mut b = base.clone();
    b.settings.max_time_s += later_s;
    if matches!(b.settings.reading, dem::ReadingRule::AfterOff) {
        // a fixed reading: B reads `later_s` after A's moment
        b.settings.settle_s += later_s;
        let a = dem::simulate(base)?;
        return Ok((a.detached_fraction, dem::simulate(&b)?.detached_fraction, a.hit_time_cap));
    }
    b.settings.run_after_settled_s = later_s;
    let out = dem::simulate(&b)?;
    match out.settled_at_s {
        // Settled before A's cap: η there is A's, and B read it `later_s` on.
        Some(ts) if ts < base.settings.max_time_s => {
            Ok((out.detached_fraction, out.after_settled.map_or(out.detached_fraction, |r| r.detached_fraction), false))
        }
        // The cap came first in A (η read there): B ran `later_s` past it, to its own settled
        // end or cap.
        _ => {
            let a = dem::simulate(base)?;
            // (A settled after all when it did so at the very step that reached its cap)
            let later = match out.after_settled {
                Some(r) if !a.hit_time_cap => r.detached_fraction,
                _ => out.detached_fraction,
            };
            Ok((a.detached_fraction, later, a.hit_time_cap))
        }
    }
}

/// The drift at `nodes` random nodes (cached in `cache`, keyed by the table's checksum).
pub fn settled_check(
    table: &Table,
    nodes: usize,
    later_s: f64,
    seed: u64,
    cache: &Path,
    progress: bool,
) -> Result<Vec<NodeDrift>, ReportError> {
    let base = table_impact_config(table, 0.0, 0.0, 0.0, 1.0, 0)?;
    let points: Vec<(usize, usize, usize)> = random_nodes(table, nodes, seed);
    let at = |&(i, j, k): &(usize, usize, usize)| (table.speed_m_s()[i], table.angle_rad()[j], table.spin_y_rad_s()[k]);
    let run = |p: &(usize, usize, usize), s: u64| {
        let (v, th, w) = at(p);
        sample(&ImpactConfig { speed_m_s: v, angle_rad: th, spin_y_rad_s: w, seed: s, ..base.clone() }, later_s)
    };
    let reference = |p: &(usize, usize, usize), samples: &[Sample]| {
        let (v, th, w) = at(p);
        let n = samples.len() as f64;
        NodeDrift {
            speed_m_s: v,
            angle_rad: th,
            spin_y_rad_s: w,
            table_eta: table.values_at(p.0, p.1, p.2).map_or(f64::NAN, |x| x.detached_fraction),
            rerun_eta: samples.iter().map(|s| s.0).sum::<f64>() / n,
            later_eta: samples.iter().map(|s| s.1).sum::<f64>() / n,
            capped_seeds: samples.iter().filter(|s| s.2).count() as u32,
        }
    };
    let same = |r: &NodeDrift, p: &(usize, usize, usize)| (r.speed_m_s, r.angle_rad, r.spin_y_rad_s) == at(p);
    let each = Each { seeds: table.orientation_seeds(), sample: &run, reference: &reference, same_point: &same };
    // A different `later_s` is another check: keep its lines apart in the cache.
    let key = format!("{}+later{}", table.checksum(), later_s);
    let cache = Cache { path: cache, table_checksum: &key };
    dem_reference::references_of(&cache, &points, &each, progress.then_some("settled-check"))
}

/// The markdown report of [`settled_check`]: one row per node and the summary line the gate
/// reads (mean and largest |η later − η|).
pub fn report(name: &str, later_s: f64, seeds: usize, drifts: &[NodeDrift]) -> String {
    use std::fmt::Write;
    let mut s = String::new();
    let later_us = (later_s * 1e9).round() / 1e3;
    let _ = writeln!(s, "| v [m/s] | θ | w_y [rad/s] | η table | η rerun | η {later_us} µs later | Δ | capped seeds |");
    let _ = writeln!(s, "|---|---|---|---|---|---|---|---|");
    for d in drifts {
        let _ = writeln!(
            s,
            "| {} | {:.0}° | {} | {:.4} | {:.4} | {:.4} | {:+.4} | {} |",
            d.speed_m_s,
            d.angle_rad.to_degrees(),
            d.spin_y_rad_s,
            d.table_eta,
            d.rerun_eta,
            d.later_eta,
            d.later_eta - d.rerun_eta,
            d.capped_seeds
        );
    }
    let n = drifts.len().max(1) as f64;
    let mean = drifts.iter().map(|d| (d.later_eta - d.rerun_eta).abs()).sum::<f64>() / n;
    let max = drifts.iter().map(|d| (d.later_eta - d.rerun_eta).abs()).fold(0.0, f64::max);
    let rerun = drifts.iter().map(|d| (d.rerun_eta - d.table_eta).abs()).fold(0.0, f64::max);
    let capped: u32 = drifts.iter().map(|d| d.capped_seeds).sum();
    let _ = writeln!(
        s,
        "\n{name}: {} nodes; |η {later_us} µs later − η at the reading|: mean {mean:.4}, max {max:.4}; \
         rerun − table: max {rerun:.1e}; {capped} of {} runs reached the time cap first",
        drifts.len(),
        drifts.len() * seeds
    );
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::table::synthetic::synthetic_table;
    use crate::model::table::Axes;

    #[test]
    fn random_nodes_are_distinct_inner_nodes_and_fixed_by_the_seed() {
        let t = synthetic_table(Axes::paper_default());
        let n = random_nodes(&t, 20, 11);
        assert_eq!(n.len(), 20);
        for (k, p) in n.iter().enumerate() {
            assert!(p.0 >= 1 && p.0 < 21 && p.1 >= 1 && p.1 < 9 && p.2 < 5, "{p:?}");
            assert!(!n[..k].contains(p), "{p:?} twice");
        }
        assert_eq!(n, random_nodes(&t, 20, 11));
        assert_ne!(n, random_nodes(&t, 20, 12));
        // more nodes asked than the grid has: every inner node once
        assert_eq!(random_nodes(&t, 10_000, 1).len(), 20 * 8 * 5);
    }
}
