// Probe for docs/repeated-impacts.md ("What was tried"): does (r, h) predict the next impact? Run: scripts/history-probe/README.md
use nalgebra::Vector3;
use rayon::prelude::*;
use wallimpact::dem::{self, Agglomerate};
use wallimpact::model::table::Table;
use wallimpact::sweep::dem_runner::table_impact_config;

fn conc(a: &Agglomerate) -> f64 {
    if a.apis_m.is_empty() { return 0.0; }
    let mut s = Vector3::zeros();
    for p in &a.apis_m { s += Vector3::from(*p).normalize(); }
    s.norm() / a.apis_m.len() as f64
}

struct Sm(u64);
impl Sm { fn next_f64(&mut self) -> f64 { self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15); let mut z = self.0; z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9); z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB); ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64 } }

fn synth(fresh: &Agglomerate, keep: usize, sigma: f64, seed: u64) -> Agglomerate {
    let mut rng = Sm(seed ^ 0xabcdef);
    // random axis
    let axis = loop {
        let v = Vector3::new(rng.next_f64() * 2.0 - 1.0, rng.next_f64() * 2.0 - 1.0, rng.next_f64() * 2.0 - 1.0);
        if v.norm() > 0.1 && v.norm() <= 1.0 { break v.normalize(); }
    };
    let mut score: Vec<(f64, usize)> = fresh.apis_m.iter().enumerate().map(|(i, p)| {
        let u = Vector3::from(*p).normalize();
        // gaussian noise by Box-Muller
        let (a, b) = (rng.next_f64().max(1e-300), rng.next_f64());
        let g = (-2.0 * a.ln()).sqrt() * (2.0 * std::f64::consts::PI * b).cos();
        (u.dot(&axis) + sigma * g, i)
    }).collect();
    score.sort_by(|x, y| y.0.total_cmp(&x.0));
    let mut ids: Vec<usize> = score[..keep].iter().map(|s| s.1).collect();
    ids.sort();
    let mut out = fresh.clone();
    out.apis_m = ids.iter().map(|&i| fresh.apis_m[i]).collect();
    out.lattice_index = ids.iter().map(|&i| fresh.lattice_index[i]).collect();
    out.impacts = 1;
    out
}

fn coord(a: &Agglomerate) -> f64 {
    let ra = a.api_radius_m; let n = a.apis_m.len(); if n == 0 { return 0.0; }
    let seat = a.carrier_radius_m + ra;
    let u: Vec<Vector3<f64>> = a.apis_m.iter().map(|p| Vector3::from(*p).normalize() * seat).collect();
    let mut c = 0usize;
    for i in 0..n { for j in i+1..n { if (u[i]-u[j]).norm() < 2.0*ra*1.02 { c += 1; } } }
    2.0 * c as f64 / n as f64
}

fn bare(a: &Agglomerate) -> f64 {
    // fraction of directions with no API centre within alpha* (cos a* = R/(R+ra))
    let (rc, ra) = (a.carrier_radius_m, a.api_radius_m);
    let cos_a = rc / (rc + ra);
    let u: Vec<Vector3<f64>> = a.apis_m.iter().map(|p| Vector3::from(*p).normalize()).collect();
    let m = 4000;
    let mut c = 0;
    let ga = std::f64::consts::PI * (3.0 - 5f64.sqrt());
    for k in 0..m {
        let z = 1.0 - (2.0 * k as f64 + 1.0) / m as f64; let rr = (1.0 - z*z).sqrt(); let ph = ga * k as f64;
        let d = Vector3::new(rr * ph.cos(), rr * ph.sin(), z);
        if !u.iter().any(|x| x.dot(&d) > cos_a) { c += 1; }
    }
    c as f64 / m as f64
}

// cap of area fraction q removed around a random axis, the rest thinned uniformly to keep
fn capuni(fresh: &Agglomerate, keep: usize, q: f64, seed: u64) -> Agglomerate {
    let mut rng = Sm(seed ^ 0x1234567);
    let axis = loop {
        let v = Vector3::new(rng.next_f64() * 2.0 - 1.0, rng.next_f64() * 2.0 - 1.0, rng.next_f64() * 2.0 - 1.0);
        if v.norm() > 0.1 && v.norm() <= 1.0 { break v.normalize(); }
    };
    let zc = 1.0 - 2.0 * q; // cap: u.axis < -zc ... directions with u.axis <= -zc are removed
    let mut out_ids: Vec<usize> = (0..fresh.apis_m.len()).filter(|&i| Vector3::from(fresh.apis_m[i]).normalize().dot(&axis) > -zc).collect();
    // uniform thinning of the rest to keep
    let mut keyed: Vec<(f64, usize)> = out_ids.iter().map(|&i| (rng.next_f64(), i)).collect();
    keyed.sort_by(|a, b| a.0.total_cmp(&b.0));
    keyed.truncate(keep.min(keyed.len()));
    out_ids = keyed.iter().map(|x| x.1).collect(); out_ids.sort();
    let mut out = fresh.clone();
    out.apis_m = out_ids.iter().map(|&i| fresh.apis_m[i]).collect();
    out.lattice_index = out_ids.iter().map(|&i| fresh.lattice_index[i]).collect();
    out.impacts = 1;
    out
}

fn family(fr: &Agglomerate, r: f64, hn: f64, seed: u64) -> Agglomerate {
    let keep = ((r * fr.api_count() as f64).round() as usize).min(fr.api_count());
    capuni(fr, keep, hn * (1.0 - r), seed)
}

fn hn_of(table: &Table, r: f64, b_target: f64) -> f64 {
    // mean bare of the family over 4 seeds, bisection on hn
    let fr: Vec<Agglomerate> = (1..=4u64).map(|s| Agglomerate::fresh(&table_impact_config(table, 5.0, 0.7, 0.0, 1.0, 900 + s).unwrap()).unwrap()).collect();
    let b = |hn: f64| fr.iter().enumerate().map(|(k, f)| bare(&family(f, r, hn, 900 + k as u64))).sum::<f64>() / fr.len() as f64;
    if b(1.0) <= b_target { return 1.0; }
    if b(0.0) >= b_target { return 0.0; }
    let (mut lo, mut hi) = (0.0, 1.0);
    for _ in 0..12 { let m = 0.5 * (lo + hi); if b(m) < b_target { lo = m } else { hi = m } }
    0.5 * (lo + hi)
}

fn main() {
    if std::env::args().nth(1).as_deref() == Some("chain") { return chain_main(); }
    if std::env::args().nth(1).as_deref() == Some("bare") { return bare_main(); }
    if std::env::args().nth(1).as_deref() == Some("coord") { return coord_main(); }
    let table = Table::load("tables/table1-elastic-coverage.json").unwrap();
    let cfg = |v: f64, a: f64, w: f64, seed: u64| table_impact_config(&table, v, a.to_radians(), w, 1.0, seed).unwrap();
    let firsts = [(2.0, 90.0), (5.0, 45.0), (10.0, 45.0), (20.0, 20.0), (10.0, 90.0), (20.0, 70.0), (5.0, 90.0)];
    let seconds = [(5.0, 45.0), (10.0, 45.0), (20.0, 20.0)];
    let seeds: Vec<u64> = (1..=8).collect();
    let t0 = std::time::Instant::now();
    for &(v1, a1) in &firsts {
        // real states
        let states: Vec<(u64, Agglomerate)> = seeds.par_iter().map(|&s| {
            let (_o, mut ag) = dem::simulate_agglomerate(&cfg(v1, a1, 0.0, s), None).unwrap();
            ag.tumble(s).unwrap();
            (s, ag)
        }).collect();
        let n0 = states[0].1.initial_api_count as f64;
        let rs: Vec<f64> = states.iter().map(|(_, a)| a.api_count() as f64 / n0).collect();
        let hs: Vec<f64> = states.iter().map(|(_, a)| conc(a)).collect();
        let rm = rs.iter().sum::<f64>() / 8.0; let hm = hs.iter().sum::<f64>() / 8.0;
        println!("first {v1} m/s {a1}°: r {:.3} (min {:.3} max {:.3}) h {:.3} (min {:.3} max {:.3}) hn {:.3}  [{:.1}s]", rm,
            rs.iter().cloned().fold(1.0, f64::min), rs.iter().cloned().fold(0.0, f64::max), hm,
            hs.iter().cloned().fold(1.0, f64::min), hs.iter().cloned().fold(0.0, f64::max), hm / (1.0 - rm).max(1e-9), t0.elapsed().as_secs_f64());
        for &(v2, a2) in &seconds {
            let eta_real: Vec<f64> = states.par_iter().map(|(s, ag)| {
                let (o, _) = dem::simulate_agglomerate(&cfg(v2, a2, 0.0, *s + 100), Some(ag)).unwrap();
                o.detached_fraction
            }).collect();
            // synthetic: uniform thinning and caps with sigma tuned to each state's h
            let eta_syn = |sig: Option<f64>| -> (f64, f64) {
                let v: Vec<(f64, f64)> = states.par_iter().map(|(s, ag)| {
                    let fresh = Agglomerate::fresh(&cfg(v2, a2, 0.0, *s + 200)).unwrap();
                    let keep = ag.api_count();
                    let target = conc(ag);
                    let syn = match sig {
                        Some(sg) => synth(&fresh, keep, sg, *s),
                        None => {
                            // bisection on sigma to match h
                            let (mut lo, mut hi) = (0.0f64, 5.0f64);
                            for _ in 0..25 { let m = 0.5 * (lo + hi); if conc(&synth(&fresh, keep, m, *s)) > target { lo = m } else { hi = m } }
                            synth(&fresh, keep, 0.5 * (lo + hi), *s)
                        }
                    };
                    let hsyn = conc(&syn);
                    let (o, _) = dem::simulate_agglomerate(&cfg(v2, a2, 0.0, *s + 100), Some(&syn)).unwrap();
                    (o.detached_fraction, hsyn)
                }).collect();
                (v.iter().map(|x| x.0).sum::<f64>() / 8.0, v.iter().map(|x| x.1).sum::<f64>() / 8.0)
            };
            let (eu, hu) = eta_syn(Some(100.0));
            let (em, hmatch) = eta_syn(None);
            let (ec, hcap) = eta_syn(Some(0.0));
            println!("   then {v2} m/s {a2}°: η real {:.3}  uniform {:.3} (h {:.3})  h-matched {:.3} (h {:.3})  sharp cap {:.3} (h {:.3})",
                eta_real.iter().sum::<f64>() / 8.0, eu, hu, em, hmatch, ec, hcap);
        }
    }
}

fn coord_main() {
    let table = Table::load("tables/table1-elastic-coverage.json").unwrap();
    let cfg = |v: f64, a: f64, w: f64, seed: u64| table_impact_config(&table, v, a.to_radians(), w, 1.0, seed).unwrap();
    let fresh = Agglomerate::fresh(&cfg(5.0, 45.0, 0.0, 1)).unwrap();
    println!("fresh lattice: coordination {:.3}", coord(&fresh));
    for &(v1, a1) in &[(1.0, 90.0), (2.0, 90.0), (5.0, 45.0), (10.0, 45.0), (20.0, 20.0), (10.0, 90.0)] {
        let res: Vec<(f64, f64, f64, f64, f64, f64)> = (1..=8u64).into_par_iter().map(|s| {
            let (_o, mut ag) = dem::simulate_agglomerate(&cfg(v1, a1, 0.0, s), None).unwrap();
            let r1 = ag.api_count() as f64 / ag.initial_api_count as f64;
            let c1 = coord(&ag);
            ag.tumble(s).unwrap();
            let (o2, mut ag2) = dem::simulate_agglomerate(&cfg(10.0, 45.0, 0.0, s + 100), Some(&ag)).unwrap();
            let r2 = ag2.api_count() as f64 / ag2.initial_api_count as f64;
            let c2 = coord(&ag2);
            ag2.tumble(s).unwrap();
            let (o3, _) = dem::simulate_agglomerate(&cfg(10.0, 45.0, 0.0, s + 300), Some(&ag2)).unwrap();
            (r1, c1, o2.detached_fraction, r2, c2, o3.detached_fraction)
        }).collect();
        let m = |f: &dyn Fn(&(f64, f64, f64, f64, f64, f64)) -> f64| res.iter().map(f).sum::<f64>() / res.len() as f64;
        println!("first {v1}/{a1}: r1 {:.3} coord1 {:.3} | η2(10/45) {:.3} r2 {:.3} coord2 {:.3} | η3(10/45) {:.3}",
            m(&|x| x.0), m(&|x| x.1), m(&|x| x.2), m(&|x| x.3), m(&|x| x.4), m(&|x| x.5));
    }
    // uniform thinned fresh lattices at several r, at 10/45
    for &c in &[0.75, 0.5, 0.25, 0.1] {
        let e: Vec<f64> = (1..=8u64).into_par_iter().map(|s| { let mut k = cfg(10.0, 45.0, 0.0, s); k.coverage = c; dem::simulate_agglomerate(&k, None) }.unwrap().0.detached_fraction).collect();
        println!("uniform c {c}: η(10/45) {:.3}", e.iter().sum::<f64>() / 8.0);
    }
}

fn bare_main() {
    let table = Table::load("tables/table1-elastic-coverage.json").unwrap();
    let cfg = |v: f64, a: f64, w: f64, seed: u64| table_impact_config(&table, v, a.to_radians(), w, 1.0, seed).unwrap();
    let fresh = Agglomerate::fresh(&cfg(5.0, 45.0, 0.0, 1)).unwrap();
    println!("fresh: bare {:.3}", bare(&fresh));
    let seconds = [(5.0, 45.0), (10.0, 45.0), (20.0, 20.0)];
    for &(v1, a1) in &[(2.0, 90.0), (5.0, 45.0), (10.0, 45.0), (20.0, 20.0), (10.0, 90.0), (5.0, 90.0), (3.0, 20.0)] {
        let states: Vec<(u64, Agglomerate)> = (1..=8u64).into_par_iter().map(|s| {
            let (_o, mut ag) = dem::simulate_agglomerate(&cfg(v1, a1, 0.0, s), None).unwrap();
            ag.tumble(s).unwrap(); (s, ag) }).collect();
        let r: f64 = states.iter().map(|(_, a)| a.api_count() as f64 / a.initial_api_count as f64).sum::<f64>() / 8.0;
        let b: f64 = states.iter().map(|(_, a)| bare(a)).sum::<f64>() / 8.0;
        let mut line = format!("first {v1}/{a1}: r {r:.3} bare {b:.3} |");
        for &(v2, a2) in &seconds {
            let res: Vec<(f64, f64, f64)> = states.par_iter().map(|(s, ag)| {
                let (o, _) = dem::simulate_agglomerate(&cfg(v2, a2, 0.0, *s + 100), Some(ag)).unwrap();
                let fr = Agglomerate::fresh(&cfg(v2, a2, 0.0, *s + 200)).unwrap();
                let target = bare(ag); let keep = ag.api_count();
                // bisection on q in [0, 1 - r]
                let qmax = 1.0 - keep as f64 / fr.api_count() as f64;
                let (mut lo, mut hi) = (0.0, qmax);
                for _ in 0..14 { let m = 0.5*(lo+hi); if bare(&capuni(&fr, keep, m, *s)) < target { lo = m } else { hi = m } }
                let syn = capuni(&fr, keep, 0.5*(lo+hi), *s);
                let (o2, _) = dem::simulate_agglomerate(&cfg(v2, a2, 0.0, *s + 100), Some(&syn)).unwrap();
                (o.detached_fraction, o2.detached_fraction, bare(&syn))
            }).collect();
            let m = |f: &dyn Fn(&(f64, f64, f64)) -> f64| res.iter().map(f).sum::<f64>() / 8.0;
            line += &format!(" {v2}/{a2}: real {:.3} syn {:.3} (b {:.3}) |", m(&|x| x.0), m(&|x| x.1), m(&|x| x.2));
        }
        println!("{line}");
    }
}

fn chain_main() {
    let table = Table::load("tables/table1-elastic-coverage.json").unwrap();
    let cfg = |v: f64, a: f64, w: f64, seed: u64| table_impact_config(&table, v, a.to_radians(), w, 1.0, seed).unwrap();
    let seqs: Vec<(&str, Vec<(f64, f64, f64)>)> = vec![
        ("5/45", vec![(5.0, 45.0, 0.0); 5]),
        ("10/45", vec![(10.0, 45.0, 0.0); 5]),
        ("20/20", vec![(20.0, 20.0, 0.0); 5]),
        ("2/90", vec![(2.0, 90.0, 0.0); 5]),
        ("mixed", vec![(10.0, 90.0, 0.0), (5.0, 45.0, 0.0), (20.0, 20.0, 0.0), (2.0, 70.0, 0.0), (10.0, 45.0, 0.0)]),
        ("rising", vec![(2.0, 45.0, 0.0), (5.0, 45.0, 0.0), (10.0, 45.0, 0.0), (15.0, 45.0, 0.0), (20.0, 45.0, 0.0)]),
    ];
    let seeds: Vec<u64> = (1..=8).collect();
    for (name, seq) in &seqs {
        // direct DEM
        let runs: Vec<Vec<f64>> = seeds.par_iter().map(|&s| {
            let mut ag: Option<Agglomerate> = None; let mut rem = vec![];
            for (k, &(v, a, w)) in seq.iter().enumerate() {
                let c = cfg(v, a, w, s + 1000 * k as u64);
                let (_o, mut next) = dem::simulate_agglomerate(&c, ag.as_ref()).unwrap();
                rem.push(next.api_count() as f64 / next.initial_api_count as f64);
                next.tumble(s).unwrap(); ag = Some(next);
            }
            rem }).collect();
        let dem_mean: Vec<f64> = (0..seq.len()).map(|k| runs.iter().map(|r| r[k]).sum::<f64>() / 8.0).collect();
        // model chain: state (r, hn)
        let (mut r, mut hn) = (1.0f64, 0.0f64);
        let mut model = vec![]; let mut hns = vec![];
        let mut unif = vec![]; let mut ru = 1.0f64;
        for &(v, a, w) in seq.iter() {
            let res: Vec<(f64, f64, f64, f64)> = seeds.par_iter().map(|&s| {
                let c = cfg(v, a, w, s + 500);
                let st = if r >= 1.0 { Agglomerate::fresh(&c).unwrap() } else { family(&Agglomerate::fresh(&cfg(v, a, w, s + 600)).unwrap(), r, hn, s) };
                let n_before = st.api_count() as f64;
                let (o, next) = dem::simulate_agglomerate(&c, if r >= 1.0 { None } else { Some(&st) }).unwrap();
                let _ = n_before;
                // uniform (coverage-table-like) for comparison
                let mut cu = cfg(v, a, w, s + 700); cu.coverage = ru;
                let (ou, _) = dem::simulate_agglomerate(&cu, None).unwrap();
                (o.detached_fraction, bare(&next), next.api_count() as f64 / st.api_count().max(1) as f64, ou.detached_fraction)
            }).collect();
            let eta = res.iter().map(|x| x.0).sum::<f64>() / 8.0;
            let b = res.iter().map(|x| x.1).sum::<f64>() / 8.0;
            let etau = res.iter().map(|x| x.3).sum::<f64>() / 8.0;
            r *= 1.0 - eta; ru *= 1.0 - etau;
            hn = hn_of(&table, r, b);
            model.push(r); hns.push(hn); unif.push(ru);
        }
        let f = |v: &Vec<f64>| v.iter().map(|x| format!("{x:.3}")).collect::<Vec<_>>().join(" ");
        println!("{name}: DEM   {}\n        model {}  (hn {})\n        unif  {}", f(&dem_mean), f(&model), f(&hns), f(&unif));
        let err: Vec<f64> = model.iter().zip(&dem_mean).map(|(a, b)| a - b).collect();
        println!("        err   {}", f(&err));
    }
}
