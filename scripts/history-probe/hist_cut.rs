// Probe for docs/repeated-impacts.md ("What the family misses"): a family of states cut by real
// DEM impacts instead of from the lattice, chained with exact DEM answers. Run: scripts/history-probe/README.md
use rayon::prelude::*;
use wallimpact::dem::history::{cushion_free_fraction, BareShareMap};
use wallimpact::dem::scene::thinned_indices;
use wallimpact::dem::{self, Agglomerate};
use wallimpact::model::table::Table;
use wallimpact::sweep::dem_runner::table_impact_config;

const SPEEDS: [f64; 14] = [0.5, 1.0, 1.5, 2.0, 2.5, 3.0, 4.0, 5.0, 6.0, 8.0, 10.0, 12.0, 15.0, 20.0];

struct Probe {
    table: Table,
    /// mean stripped fraction of a head-on impact at SPEEDS (seeds 1-4)
    strip: Vec<f64>,
}

impl Probe {
    fn cfg(&self, v: f64, a_deg: f64, w: f64, cov: f64, h: f64, seed: u64) -> dem::ImpactConfig {
        let mut c = table_impact_config(&self.table, v, a_deg.to_radians(), w, cov, seed).unwrap();
        c.settings.bare_share = h;
        c
    }
    /// The state holding r of the load with a share h of the missing load stripped by a real
    /// head-on impact (the speed whose mean strip is h·(1 − r)), the rest thinned uniformly;
    /// None for the fresh carrier. Below the slowest strip: the lattice family.
    fn cut_state(&self, r: f64, h: f64, seed: u64) -> Option<Agglomerate> {
        if r >= 0.999 {
            return None;
        }
        let q = h * (1.0 - r);
        let mut st = if q < self.strip[0] {
            let c = self.cfg(5.0, 90.0, 0.0, r, h, seed);
            let mut a = Agglomerate::fresh(&c).unwrap();
            let n0 = c.params.api_count;
            a.initial_api_count = n0;
            a.impacts = 1;
            a
        } else {
            let k = (0..SPEEDS.len() - 1).find(|&k| q <= self.strip[k + 1]).unwrap_or(SPEEDS.len() - 2);
            let t = ((q - self.strip[k]) / (self.strip[k + 1] - self.strip[k]).max(1e-9)).clamp(0.0, 1.0);
            let v = SPEEDS[k] + t * (SPEEDS[k + 1] - SPEEDS[k]);
            let (_o, mut a) = dem::simulate_agglomerate(&self.cfg(v, 90.0, 0.0, 1.0, 0.0, seed), None).unwrap();
            let n0 = a.initial_api_count as usize;
            let keep = ((r * n0 as f64).round() as usize).min(a.api_count());
            let picks = thinned_indices(a.api_count(), keep, seed ^ 0x5eed);
            a.apis_m = picks.iter().map(|&i| a.apis_m[i as usize]).collect();
            a.lattice_index = picks.iter().map(|&i| a.lattice_index[i as usize]).collect();
            a
        };
        st.tumble(seed ^ 0x7777).unwrap();
        Some(st)
    }
}

fn main() {
    let table = Table::load("tables/table1-elastic-coverage.json").unwrap();
    let mut p = Probe { table, strip: vec![] };
    p.strip = SPEEDS
        .iter()
        .map(|&v| {
            (1..=4u64)
                .into_par_iter()
                .map(|s| {
                    let (_o, a) = dem::simulate_agglomerate(&p.cfg(v, 90.0, 0.0, 1.0, 0.0, 9000 + s), None).unwrap();
                    1.0 - a.api_count() as f64 / a.initial_api_count as f64
                })
                .sum::<f64>()
                / 4.0
        })
        .collect();
    eprintln!("strip by head-on speed: {:?}", p.strip.iter().map(|x| format!("{x:.3}")).collect::<Vec<_>>());
    let fresh = Agglomerate::fresh(&p.cfg(5.0, 45.0, 0.0, 1.0, 0.0, 1)).unwrap();
    let (n, rc, ra) = (fresh.api_count(), fresh.carrier_radius_m, fresh.api_radius_m);
    let lattice_map = BareShareMap::new(n, rc, ra);
    // The cut family's map: b over (r, h), 3 seeds per entry.
    let rs: Vec<f64> = (1..=20).map(|k| k as f64 * 0.05).collect();
    let hs = [0.0, 0.25, 0.5, 0.75, 1.0];
    let grid: Vec<(usize, usize)> = (0..rs.len()).flat_map(|i| (0..hs.len()).map(move |j| (i, j))).collect();
    let bvals: Vec<f64> = grid
        .par_iter()
        .map(|&(i, j)| {
            (1..=3u64)
                .map(|s| match p.cut_state(rs[i], hs[j], 7000 + s) {
                    Some(a) => cushion_free_fraction(&a.apis_m, rc, ra),
                    None => 0.0,
                })
                .sum::<f64>()
                / 3.0
        })
        .collect();
    let b_at = |r: f64, h: f64| {
        let r = r.clamp(rs[0], 1.0);
        let i = ((r / 0.05).floor() as usize).clamp(1, 19) - 1;
        let tr = ((r - rs[i]) / 0.05).clamp(0.0, 1.0);
        let j = ((h * 4.0).floor() as usize).min(3);
        let th = (h * 4.0 - j as f64).clamp(0.0, 1.0);
        let v = |i: usize, j: usize| bvals[i * hs.len() + j];
        let lo = v(i, j) + th * (v(i, j + 1) - v(i, j));
        let hi = v(i + 1, j) + th * (v(i + 1, j + 1) - v(i + 1, j));
        lo + tr * (hi - lo)
    };
    let cut_share = |r: f64, b: f64| {
        if b_at(r, 0.0) >= b {
            return 0.0;
        }
        if b_at(r, 1.0) <= b {
            return 1.0;
        }
        let (mut lo, mut hi) = (0.0, 1.0);
        for _ in 0..30 {
            let m = 0.5 * (lo + hi);
            if b_at(r, m) < b {
                lo = m
            } else {
                hi = m
            }
        }
        0.5 * (lo + hi)
    };
    let c = |v: f64, a: f64, w: f64| (v, a, w);
    let seqs: Vec<(&str, Vec<(f64, f64, f64)>)> = vec![
        ("5 m/s 45° w_y 0 ×5", vec![c(5.0, 45.0, 0.0); 5]),
        ("10 m/s 45° w_y 0 ×5", vec![c(10.0, 45.0, 0.0); 5]),
        ("20 m/s 20° w_y 0 ×5", vec![c(20.0, 20.0, 0.0); 5]),
        ("2.5 m/s 90° w_y 0 ×5", vec![c(2.5, 90.0, 0.0); 5]),
        ("7.5 m/s 60° w_y 50000 ×5", vec![c(7.5, 60.0, 5e4); 5]),
        ("14 m/s 30° w_y -50000 ×5", vec![c(14.0, 30.0, -5e4); 5]),
        ("mixed", vec![c(10.0, 90.0, 0.0), c(5.0, 45.0, 0.0), c(20.0, 20.0, 0.0), c(2.0, 70.0, 0.0), c(10.0, 45.0, 0.0)]),
        ("rising", vec![c(2.0, 45.0, 0.0), c(5.0, 45.0, 0.0), c(10.0, 45.0, 0.0), c(15.0, 45.0, 0.0), c(20.0, 45.0, 0.0)]),
        ("varied", vec![c(3.5, 37.0, -5e4), c(12.0, 65.0, 2e4), c(8.0, 15.0, 0.0), c(17.0, 50.0, 0.0), c(6.0, 80.0, 0.0)]),
    ];
    let seeds: Vec<u64> = (1..=12).collect();
    for (name, seq) in &seqs {
        let mut out = String::new();
        for family in ["lattice", "cut"] {
            let (mut r, mut h) = (1.0f64, 0.0f64);
            let mut rem = vec![];
            for &(v, a, w) in seq {
                let res: Vec<(f64, f64)> = seeds
                    .par_iter()
                    .map(|&s| {
                        let (o, next) = if family == "lattice" {
                            dem::simulate_agglomerate(&p.cfg(v, a, w, r.min(1.0), h, s + 500), None).unwrap()
                        } else {
                            let st = p.cut_state(r, h, s + 600);
                            dem::simulate_agglomerate(&p.cfg(v, a, w, 1.0, 0.0, s + 500), st.as_ref()).unwrap()
                        };
                        let r_next = r * (1.0 - o.detached_fraction);
                        let b = cushion_free_fraction(&next.apis_m, rc, ra);
                        let hn = if family == "lattice" { lattice_map.share_for(r_next, b) } else { cut_share(r_next, b) };
                        (o.detached_fraction, hn)
                    })
                    .collect();
                let eta = res.iter().map(|x| x.0).sum::<f64>() / res.len() as f64;
                h = res.iter().map(|x| x.1).sum::<f64>() / res.len() as f64;
                r *= 1.0 - eta;
                rem.push(format!("{r:.3}({h:.2})"));
            }
            out.push_str(&format!("  {family:8} {}\n", rem.join(" ")));
        }
        println!("{name}\n{out}");
    }
}
