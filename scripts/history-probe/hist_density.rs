// Probe for docs/repeated-impacts.md ("What the family misses"): descriptor test, strip profile, position test. Run: scripts/history-probe/README.md
use nalgebra::Vector3;
use rayon::prelude::*;
use wallimpact::dem::history::{capped_indices, cushion_free_fraction, BareShareMap};
use wallimpact::dem::scene::{fibonacci_sphere, kept_count};
use wallimpact::dem::{self, Agglomerate};
use wallimpact::model::table::Table;
use wallimpact::sweep::dem_runner::table_impact_config;

type V3 = Vector3<f64>;

/// Mean number of neighbours within `theta` of each point, over the points.
fn neighbours(dirs: &[V3], theta: f64) -> f64 {
    if dirs.is_empty() {
        return 0.0;
    }
    let c = theta.cos();
    let n: usize = dirs.iter().map(|u| dirs.iter().filter(|v| u.dot(v) >= c).count() - 1).sum();
    n as f64 / dirs.len() as f64
}

fn dirs_of(a: &Agglomerate) -> Vec<V3> {
    a.apis_m.iter().map(|p| V3::from(*p).normalize()).collect()
}

fn profile() {
    let table = Table::load("tables/table1-elastic-coverage.json").unwrap();
    let seeds: Vec<u64> = (1..=12).collect();
    println!("survival fraction by cos(angle from the contact point), 10 equal-area bands, contact side first");
    for &(v, a) in &[(2.0, 90.0), (2.5, 90.0), (3.0, 90.0), (5.0, 90.0), (10.0, 90.0), (5.0, 45.0), (10.0, 45.0), (20.0, 20.0)] {
        let hist: Vec<[f64; 20]> = seeds
            .par_iter()
            .map(|&s| {
                let c = table_impact_config(&table, v, f64::to_radians(a), 0.0, 1.0, s).unwrap();
                let fresh = Agglomerate::fresh(&c).unwrap();
                let q = fresh.rotation().unwrap();
                let lattice = fibonacci_sphere(fresh.api_count());
                let (_o, next) = dem::simulate_agglomerate(&c, None).unwrap();
                let mut alive = vec![false; lattice.len()];
                for &i in &next.lattice_index { alive[i as usize] = true; }
                let mut h = [0.0; 20];
                for (i, u) in lattice.iter().enumerate() {
                    let cz = -(q * u).z; // 1 at the contact point
                    let b = (((1.0 - cz) * 5.0) as usize).min(9);
                    h[b] += 1.0;
                    if alive[i] { h[10 + b] += 1.0; }
                }
                h
            })
            .collect();
        let row: Vec<String> = (0..10).map(|b| {
            let tot: f64 = hist.iter().map(|h| h[b]).sum();
            let al: f64 = hist.iter().map(|h| h[10 + b]).sum();
            format!("{:.2}", al / tot)
        }).collect();
        println!("{v:>4}/{a:<3} {}", row.join(" "));
    }
}

fn snap() {
    let table = Table::load("tables/table1-elastic-coverage.json").unwrap();
    let seeds: Vec<u64> = (1..=16).collect();
    println!("eta of the 2nd impact: real state / same survivors snapped to their lattice sites / family h=1 (mean, sd over seeds)");
    for &(v, a) in &[(2.5, 90.0), (3.0, 90.0), (5.0, 90.0), (5.0, 45.0), (10.0, 45.0), (20.0, 20.0)] {
        let rows: Vec<[f64; 3]> = seeds
            .par_iter()
            .map(|&s| {
                let c = table_impact_config(&table, v, f64::to_radians(a), 0.0, 1.0, s).unwrap();
                let fresh = Agglomerate::fresh(&c).unwrap();
                let (_o, mut next) = dem::simulate_agglomerate(&c, None).unwrap();
                let r1 = next.api_count() as f64 / next.initial_api_count as f64;
                let mut snapped = next.clone();
                for (k, &i) in next.lattice_index.iter().enumerate() {
                    snapped.apis_m[k] = fresh.apis_m[i as usize];
                }
                next.tumble(s).unwrap();
                snapped.tumble(s).unwrap();
                let c2 = table_impact_config(&table, v, f64::to_radians(a), 0.0, 1.0, s + 1000).unwrap();
                let e_real = dem::simulate_agglomerate(&c2, Some(&next)).unwrap().0.detached_fraction;
                let e_snap = dem::simulate_agglomerate(&c2, Some(&snapped)).unwrap().0.detached_fraction;
                let mut cf = table_impact_config(&table, v, f64::to_radians(a), 0.0, r1, s + 500).unwrap();
                cf.settings.bare_share = 1.0;
                let e_fam = dem::simulate_agglomerate(&cf, None).unwrap().0.detached_fraction;
                [e_real, e_snap, e_fam]
            })
            .collect();
        let n = rows.len() as f64;
        let st: Vec<String> = (0..3).map(|k| {
            let m = rows.iter().map(|x| x[k]).sum::<f64>() / n;
            let sd = (rows.iter().map(|x| (x[k] - m).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
            format!("{m:.3} ({sd:.3})")
        }).collect();
        println!("{v:>4}/{a:<3} {}", st.join("   "));
    }
}

fn main() {
    if std::env::args().nth(1).as_deref() == Some("snap") { return snap(); }
    if std::env::args().nth(1).as_deref() == Some("profile") { return profile(); }
    let table = Table::load("tables/table1-elastic-history.json")
        .or_else(|_| Table::load("tables/table1-elastic-coverage.json"))
        .unwrap();
    let cfg = |v: f64, a: f64, cov: f64, h: f64, seed: u64| {
        let mut c = table_impact_config(&table, v, a.to_radians(), 0.0, cov, seed).unwrap();
        c.settings.bare_share = h;
        c
    };
    let fresh = Agglomerate::fresh(&cfg(5.0, 45.0, 1.0, 0.0, 1)).unwrap();
    let n = fresh.api_count();
    let (rc, ra) = (fresh.carrier_radius_m, fresh.api_radius_m);
    let lattice = fibonacci_sphere(n);
    let theta = 1.6 * (4.0 * std::f64::consts::PI / n as f64).sqrt();
    let full_nb = neighbours(&lattice, theta);
    let rho = |d: &[V3]| neighbours(d, theta) / full_nb;
    let map = BareShareMap::new(n, rc, ra);
    // family's density at (r, h): mean over 3 seeds
    let fam_rho = |r: f64, h: f64| {
        (1..=3u64)
            .map(|s| {
                let ids = capped_indices(n, kept_count(n, r), h, 0x7000 + s);
                let d: Vec<V3> = ids.iter().map(|&i| lattice[i as usize]).collect();
                rho(&d)
            })
            .sum::<f64>()
            / 3.0
    };
    let h_of_rho = |r: f64, target: f64| {
        let hs: Vec<f64> = (0..=10).map(|k| k as f64 / 10.0).collect();
        let rs: Vec<f64> = hs.iter().map(|&h| fam_rho(r, h)).collect();
        if target <= rs[0] {
            return 0.0;
        }
        for k in 0..10 {
            if target <= rs[k + 1] {
                return hs[k] + 0.1 * (target - rs[k]) / (rs[k + 1] - rs[k]).max(1e-12);
            }
        }
        1.0
    };
    let seeds: Vec<u64> = (1..=12).collect();
    println!("cond      r1     b1    rho1  h_b   h_rho | eta2: real  fam(h_b) fam(h_rho) fam(1) unif");
    for &(v, a) in &[(2.0, 90.0), (2.5, 90.0), (3.0, 90.0), (5.0, 90.0), (10.0, 90.0), (5.0, 45.0), (10.0, 45.0), (20.0, 20.0), (3.0, 20.0)] {
        let rows: Vec<[f64; 10]> = seeds
            .par_iter()
            .map(|&s| {
                let (_o, mut next) = dem::simulate_agglomerate(&cfg(v, a, 1.0, 0.0, s), None).unwrap();
                let r1 = next.api_count() as f64 / next.initial_api_count as f64;
                let b1 = cushion_free_fraction(&next.apis_m, rc, ra);
                let rho1 = rho(&dirs_of(&next));
                let hb = map.share_for(r1, b1);
                let hr = h_of_rho(r1, rho1);
                next.tumble(s).unwrap();
                let (o2, _) = dem::simulate_agglomerate(&cfg(v, a, 1.0, 0.0, s + 1000), Some(&next)).unwrap();
                let fam = |h: f64| dem::simulate_agglomerate(&cfg(v, a, r1, h, s + 500), None).unwrap().0.detached_fraction;
                [r1, b1, rho1, hb, hr, o2.detached_fraction, fam(hb), fam(hr), fam(1.0), fam(0.0)]
            })
            .collect();
        let m: Vec<f64> = (0..10).map(|k| rows.iter().map(|x| x[k]).sum::<f64>() / rows.len() as f64).collect();
        println!(
            "{v:>4}/{a:<3} {:.3}  {:.3}  {:.3}  {:.2}  {:.2}  |       {:.3}  {:.3}    {:.3}      {:.3}  {:.3}",
            m[0], m[1], m[2], m[3], m[4], m[5], m[6], m[7], m[8], m[9]
        );
    }
}
