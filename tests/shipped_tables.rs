//! The shipped tables load, carry their provenance, and their values are what the DEM gives
//! now: a few grid points per table are re-simulated with the table's own parameters, wall,
//! DEM settings and orientation seeds and must match the stored mean.

use std::path::Path;
#[cfg(feature = "generator")]
use wallimpact::dem::{self, DemSettings, ImpactConfig, WallKind};
use wallimpact::model::table::{Table, TableModel};
use wallimpact::model::{DetachmentModel, Impact};

/// When a shipped table's η is read.
#[derive(Clone, Copy, PartialEq)]
enum Reading {
    /// At the settled end (the product's default).
    Settled,
    /// At t_off + this many µs (the impact-only reading 2 µs, the paper-consistent T* 25 µs).
    AfterOff(f64),
}
use Reading::*;

/// A shipped table and what its name promises: reading, rolling resistance, spin nodes.
struct Shipped {
    name: &'static str,
    reading: Reading,
    mu_r: f64,
    spins: usize,
}

const fn shipped(name: &'static str, reading: Reading, mu_r: f64, spins: usize) -> Shipped {
    Shipped { name, reading, mu_r, spins }
}

/// The default tables (settled, μ_r = 0.01, docs/physics.md) and their bands (μ_r at the
/// measured range's ends), the impact-only (`-t2us`) and paper-consistent (`-t25us`) variants,
/// and the damped T* variant (μ_r = 0.1, three spins).
const TABLES: [Shipped; 15] = [
    shipped("tables/table1-elastic.json", Settled, 0.01, 5),
    shipped("tables/table1-sticky.json", Settled, 0.01, 5),
    shipped("tables/tong2015-elastic.json", Settled, 0.01, 5),
    shipped("tables/table1-elastic-mur0.005.json", Settled, 0.005, 5),
    shipped("tables/table1-elastic-mur0.02.json", Settled, 0.02, 5),
    shipped("tables/table1-sticky-mur0.005.json", Settled, 0.005, 5),
    shipped("tables/table1-sticky-mur0.02.json", Settled, 0.02, 5),
    shipped("tables/tong2015-elastic-mur0.005.json", Settled, 0.005, 5),
    shipped("tables/tong2015-elastic-mur0.02.json", Settled, 0.02, 5),
    shipped("tables/table1-elastic-t2us.json", AfterOff(2.0), 0.0, 5),
    shipped("tables/table1-sticky-t2us.json", AfterOff(2.0), 0.0, 5),
    shipped("tables/tong2015-elastic-t2us.json", AfterOff(2.0), 0.0, 5),
    shipped("tables/table1-elastic-t25us.json", AfterOff(25.0), 0.0, 5),
    shipped("tables/table1-sticky-t25us.json", AfterOff(25.0), 0.0, 5),
    shipped("tables/tong2015-elastic-t25us.json", AfterOff(25.0), 0.0, 5),
];

/// The damped T* variant: three spins (−1e5, 0, 1e5).
const DAMPED: Shipped = shipped("tables/table1-elastic-mur0.1-t25us.json", AfterOff(25.0), 0.1, 3);

fn all_tables() -> impl Iterator<Item = &'static Shipped> {
    TABLES.iter().chain(std::iter::once(&DAMPED))
}

/// What `wi_model_describe` says of a table's reading.
fn reading_text(r: Reading) -> String {
    match r {
        Settled => "η read at the settled end".to_string(),
        AfterOff(us) => format!("t_off + {us} µs"),
    }
}

/// A table is re-simulated and compared (exactly) only by the engine version that made it; a
/// table of an older engine is named on stderr and counted, not compared with a looser bound.
#[cfg(feature = "generator")]
fn made_by_this_engine(name: &str, dem_settings: &serde_json::Value) -> bool {
    let v = dem::engine_version_of(dem_settings);
    if v != dem::ENGINE_VERSION {
        eprintln!(
            "OLDER ENGINE: {name} was made by engine {v}, this is engine {}: not re-simulated",
            dem::ENGINE_VERSION
        );
    }
    v == dem::ENGINE_VERSION
}

fn load(name: &str) -> Table {
    Table::load(Path::new(env!("CARGO_MANIFEST_DIR")).join(name)).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn shipped_tables_load_with_provenance_on_the_paper_grid() {
    for sh in all_tables() {
        let name = sh.name;
        let t = load(name);
        assert_eq!(t.speed_m_s().len(), 21, "{name}: speeds 0, 1..20");
        assert_eq!(t.angle_rad().len(), 9, "{name}: angles 0, 5..90 deg");
        assert_eq!(t.spin_y_rad_s().len(), sh.spins, "{name}: {} spins", sh.spins);
        assert!(t.generator().command_line.contains("sweep"), "{name}: command line recorded");
        assert!(!t.orientation_seeds().is_empty());
        let rule = t.dem_settings().get("reading").and_then(|r| r["rule"].as_str()).unwrap_or("after-off");
        match sh.reading {
            Settled => {
                assert_eq!(rule, "settled", "{name}");
                assert!(t.generator().command_line.contains("--reading settled"), "{name}");
                let o = t.reading_outcome().unwrap_or_else(|| panic!("{name}: no reading_outcome"));
                assert_eq!(o.impacts as usize, 20 * 8 * sh.spins * t.orientation_seeds().len(), "{name}");
                assert!(o.hit_time_cap <= o.impacts, "{name}");
            }
            AfterOff(us) => {
                assert_eq!(rule, "after-off", "{name}");
                let settle_us = t.dem_settings()["settle_s"].as_f64().unwrap() * 1e6;
                assert!((settle_us - us).abs() < 1e-9, "{name}: read at {settle_us} µs");
            }
        }
        assert_eq!(t.dem_settings()["rolling_resistance"].as_f64(), Some(sh.mu_r), "{name}: rolling resistance");
        if sh.mu_r > 0.0 {
            assert!(t.generator().command_line.contains("--rolling-resistance"), "{name}");
        }
        let m = TableModel::new(t.clone());
        let d = m.describe();
        assert!(d.contains(name.rsplit('/').next().unwrap()));
        assert!(d.contains(&reading_text(sh.reading)), "{name}: describe does not say its reading: {d}");
        let mu = format!("rolling resistance μ_r = {}", sh.mu_r);
        assert_eq!(d.contains(&mu), sh.mu_r > 0.0, "{name}: {d}");
        // A table that names a band: both ends exist beside it, at its checksums, μ_r either side.
        if let Some(b) = t.band() {
            assert_eq!(b.parameter, "rolling_resistance");
            for (end, below) in [(&b.low, true), (&b.high, false)] {
                let e = load(&format!("tables/{}", end.file));
                assert_eq!(e.checksum(), end.checksum, "{name}: band end {} changed", end.file);
                assert_eq!((end.value < sh.mu_r), below, "{name}: {}", end.file);
                assert!(d.contains(&format!("`{}`", end.file)), "{name}: describe does not name {}", end.file);
            }
        }
    }
    // Every default names its band.
    for name in ["tables/table1-elastic.json", "tables/table1-sticky.json", "tables/tong2015-elastic.json"] {
        assert!(load(name).band().is_some(), "{name} names no band");
    }
}

/// Every shipped table, at either reading, loads through the C ABI, says its reading in
/// `wi_model_describe` and answers.
#[test]
fn shipped_tables_load_through_the_c_abi_with_their_reading() {
    use std::ffi::{CStr, CString};
    use wallimpact::ffi;
    for sh in all_tables() {
        let name = sh.name;
        let path = CString::new(Path::new(env!("CARGO_MANIFEST_DIR")).join(name).to_str().unwrap()).unwrap();
        let m = unsafe { ffi::wi_model_from_table(path.as_ptr()) };
        assert!(!m.is_null(), "{name}");
        let d = unsafe { CStr::from_ptr(ffi::wi_model_describe(m)) }.to_str().unwrap().to_string();
        assert!(d.contains(&reading_text(sh.reading)), "{name}: {d}");
        let mut eta = -1.0;
        let s = unsafe { ffi::wi_detachment_fraction(m, 10.0, 0.7, 0.0, &mut eta) };
        assert!(s == 0 && (0.0..=1.0).contains(&eta), "{name}: status {s}, η {eta}");
        unsafe { ffi::wi_model_free(m) };
    }
}

#[cfg(feature = "generator")] // re-simulates with the DEM
#[test]
fn grid_points_regenerate_to_the_stored_values() {
    use rayon::prelude::*;
    let mut older = 0;
    let mut cases = Vec::new();
    for (k, sh) in all_tables().enumerate() {
        let t = load(sh.name);
        if !made_by_this_engine(sh.name, t.dem_settings()) {
            older += 1;
            continue;
        }
        // Nodes spread over the grid (boundary rows excluded): three per fixed-reading table,
        // two per default settled table, one per band end (a settled impact costs 1–5 s).
        let nw = t.spin_y_rad_s().len();
        let nodes = [(3 + k % 4, 5, 2 % nw), (12, 2 + k % 4, 4 % nw), (20 - k % 4, 8, 0)];
        let n = match (sh.reading, sh.name.contains("-mur")) {
            (AfterOff(_), _) => 3,
            (Settled, false) => 2,
            (Settled, true) => 1,
        };
        for &node in &nodes[..n] {
            cases.push((sh.name, node));
        }
    }
    cases.par_iter().for_each(|&(name, (i_s, i_a, i_w))| {
        let t = load(name);
        let settings: DemSettings = serde_json::from_value(t.dem_settings().clone()).unwrap();
        let wall: WallKind = t.wall().parse().unwrap();
        let api_count = t.dem_settings().get("api_count").and_then(|v| v.as_u64()).map(|n| n as u32);
        {
            let stored = t.values_at(i_s, i_a, i_w).unwrap();
            let (v, th, w) = (t.speed_m_s()[i_s], t.angle_rad()[i_a], t.spin_y_rad_s()[i_w]);
            let (mut sum, mut vel, mut spin) = (0.0, [0.0; 3], [0.0; 3]);
            for &seed in t.orientation_seeds() {
                let cfg = ImpactConfig {
                    params: t.params().clone(),
                    speed_m_s: v,
                    angle_rad: th,
                    spin_y_rad_s: w,
                    spin_par_rad_s: 0.0,
                    spin_per_rad_s: 0.0,
                    wall,
                    api_count,
                    coverage: 1.0,
                    seed,
                    settings: settings.clone(),
                };
                let out = dem::simulate(&cfg).unwrap();
                sum += out.detached_fraction;
                let u = out.velocity_over_speed.unwrap();
                for i in 0..3 {
                    vel[i] += u[i];
                    spin[i] += out.carrier_spin_rad_s[i];
                }
            }
            let n = t.orientation_seeds().len() as f64;
            let mean = sum / n;
            let r = stored.rebound.expect("shipped tables carry the rebound");
            for i in 0..3 {
                assert!((vel[i] / n - r.velocity_over_speed[i]).abs() < 1e-12, "{name}: rebound velocity [{i}]");
                assert!(
                    (spin[i] / n - r.spin_rad_s[i]).abs() <= 1e-12 * r.spin_rad_s[i].abs().max(1.0),
                    "{name}: spin [{i}]"
                );
            }
            assert!(
                (mean - stored.detached_fraction).abs() < 1e-12,
                "{name} at {v} m/s, {:.0} deg, w_y {w}: DEM now {mean}, table {}",
                th.to_degrees(),
                stored.detached_fraction
            );
            let model = TableModel::new(t.clone());
            let e = model.evaluate(&Impact { speed_m_s: v, angle_rad: th, spin_y_rad_s: w });
            assert_eq!(e.detachment.fraction, stored.detached_fraction, "interpolation is exact at a node");
        }
    });
    eprintln!("{older} of {} tables made by an older engine; {} nodes re-simulated", TABLES.len() + 1, cases.len());
}

/// The coverage-aware table: its thinned slices are what the engine's thinning gives now
/// (two nodes per slice below full load, every orientation/thinning seed), and a call with a
/// remaining fraction reads them exactly at the nodes.
#[cfg(feature = "generator")] // re-simulates with the DEM
#[test]
fn coverage_table_slices_regenerate_to_the_stored_values() {
    let name = "tables/table1-elastic-coverage.json";
    let reading_us = 2.0; // the impact-only reading, t_off + 2 µs
    let t = load(name);
    if !made_by_this_engine(name, t.dem_settings()) {
        return;
    }
    let settle_us = t.dem_settings()["settle_s"].as_f64().unwrap() * 1e6;
    assert!((settle_us - reading_us).abs() < 1e-9, "{name}: read at {settle_us} µs");
    assert!(TableModel::new(t.clone()).describe().contains(&format!("t_off + {reading_us} µs")));
    assert_eq!(t.coverage(), &[0.1, 0.25, 0.5, 0.75, 1.0]);
    let path = std::ffi::CString::new(Path::new(env!("CARGO_MANIFEST_DIR")).join(name).to_str().unwrap()).unwrap();
    let abi = unsafe { wallimpact::ffi::wi_model_from_table(path.as_ptr()) };
    assert!(!abi.is_null(), "{name}");
    assert!(t.has_rebound() && t.generator().command_line.contains("--coverages"));
    let settings: DemSettings = serde_json::from_value(t.dem_settings().clone()).unwrap();
    let model = TableModel::new(t.clone());
    for (i_c, &c) in t.coverage().iter().enumerate().take(4) {
        for (i_s, i_a, i_w) in [(4 + i_c, 5, 1), (15 - i_c, 2 + i_c, 2)] {
            let stored = t.values_at_coverage(i_c, i_s, i_a, i_w).unwrap();
            let (v, th, w) = (t.speed_m_s()[i_s], t.angle_rad()[i_a], t.spin_y_rad_s()[i_w]);
            let mut sum = 0.0;
            for &seed in t.orientation_seeds() {
                let mut cfg = ImpactConfig::new(t.params().clone(), v, th);
                cfg.spin_y_rad_s = w;
                cfg.coverage = c;
                cfg.seed = seed;
                cfg.settings = settings.clone();
                sum += dem::simulate(&cfg).unwrap().detached_fraction;
            }
            let mean = sum / t.orientation_seeds().len() as f64;
            assert!(
                (mean - stored.detached_fraction).abs() < 1e-12,
                "{name}: coverage {c} at {v} m/s: {mean} vs {stored:?}"
            );
            let e = model.evaluate_remaining(&Impact { speed_m_s: v, angle_rad: th, spin_y_rad_s: w }, c);
            assert_eq!(e.detachment.fraction, stored.detached_fraction);
            assert!(!e.clamped);
            // The same node through the C ABI.
            let mut eta = -1.0;
            let s = unsafe { wallimpact::ffi::wi_detachment_fraction_remaining(abi, v, th, w, c, &mut eta) };
            assert_eq!((s, eta), (wallimpact::ffi::WI_OK, stored.detached_fraction), "{name} through the C ABI");
        }
    }
    unsafe { wallimpact::ffi::wi_model_free(abi) };
}

/// The sized tables (carrier diameters 50–200 µm): every slice is the preset scaled to its
/// diameter, two nodes per slice re-simulate to the stored values, and `evaluate_sized` reads
/// them exactly at the nodes.
#[cfg(feature = "generator")] // re-simulates with the DEM
#[test]
fn sized_tables_slices_regenerate_to_the_stored_values() {
    use wallimpact::model::table::{SizedTable, SizedTableModel};
    for (k, name) in ["tables/table1-elastic-sizes.json", "tables/table1-sticky-sizes.json"].iter().enumerate() {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(name);
        let t = SizedTable::load(&path).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(t.carrier_diameter_m(), vec![50e-6, 75e-6, 100e-6, 140e-6, 200e-6], "{name}");
        assert!(t.generator().command_line.contains("--carrier-diameter-um"), "{name}");
        if !made_by_this_engine(name, t.dem_settings()) {
            continue;
        }
        let settings: DemSettings = serde_json::from_value(t.dem_settings().clone()).unwrap();
        let wall: WallKind = t.wall().parse().unwrap();
        let model = SizedTableModel::new(t.clone());
        for (i_d, s) in t.slices().iter().enumerate() {
            assert_eq!(s.params(), &t.params().with_carrier_diameter(s.carrier_diameter_m()).unwrap());
            assert_eq!((s.speed_m_s().len(), s.angle_rad().len(), s.spin_y_rad_s().len()), (21, 9, 3));
            for (i_s, i_a, i_w) in [(2 + 3 * i_d + k, 4, (i_d + k) % 3), (18 - i_d, 7 - k, 2 - i_d % 3)] {
                let stored = s.values_at(i_s, i_a, i_w).unwrap();
                let (v, th, w) = (s.speed_m_s()[i_s], s.angle_rad()[i_a], s.spin_y_rad_s()[i_w]);
                let mut sum = 0.0;
                for &seed in s.orientation_seeds() {
                    let mut cfg = ImpactConfig::new(s.params().clone(), v, th);
                    cfg.spin_y_rad_s = w;
                    cfg.wall = wall;
                    cfg.seed = seed;
                    cfg.settings = settings.clone();
                    sum += dem::simulate(&cfg).unwrap().detached_fraction;
                }
                let mean = sum / s.orientation_seeds().len() as f64;
                let d_um = s.carrier_diameter_m() * 1e6;
                assert!(
                    (mean - stored.detached_fraction).abs() < 1e-12,
                    "{name} {d_um} µm at {v} m/s: {mean} vs {stored:?}"
                );
                let imp = Impact { speed_m_s: v, angle_rad: th, spin_y_rad_s: w };
                let (e, _) = model.evaluate_sized(&imp, 1.0, s.carrier_diameter_m());
                assert_eq!(e.detachment.fraction, stored.detached_fraction);
                assert!(!e.clamped);
            }
        }
    }
}

/// A sized table loads through `wi_model_from_table`, and `wi_evaluate` answers a carrier
/// between its diameter nodes as `SizedTableModel::evaluate_sized` does, unclamped; beyond the
/// axis it is clamped.
#[test]
fn sized_table_answers_through_wi_evaluate() {
    use std::ffi::CString;
    use wallimpact::ffi;
    use wallimpact::model::table::SizedTableModel;
    let name = "tables/table1-elastic-sizes.json";
    let full = Path::new(env!("CARGO_MANIFEST_DIR")).join(name);
    let rust = SizedTableModel::load(&full).unwrap();
    let path = CString::new(full.to_str().unwrap()).unwrap();
    let m = unsafe { ffi::wi_model_from_table(path.as_ptr()) };
    assert!(!m.is_null(), "{name}");
    let imp = Impact { speed_m_s: 10.0, angle_rad: 0.7, spin_y_rad_s: 0.0 };
    for (d, clamped) in [(120e-6, false), (60e-6, false), (300e-6, true)] {
        let q = ffi::WiQuery {
            speed_m_s: imp.speed_m_s,
            angle_rad: imp.angle_rad,
            spin_y_rad_s: 0.0,
            remaining: 1.0,
            carrier_diameter_m: d,
            history: 0.0,
        };
        let mut out = ffi::WiResult::default();
        let s = unsafe { ffi::wi_evaluate(m, &q, &mut out) };
        let (e, _) = rust.evaluate_sized(&imp, 1.0, d);
        assert_eq!(s == ffi::WI_CLAMPED, clamped, "{d}: status {s}");
        assert_eq!(out.fraction, e.detachment.fraction, "{d}");
    }
    unsafe { ffi::wi_model_free(m) };
}

/// Provenance that reruns: no shipped table, figure or page names a path of the machine that
/// made it (a scratch folder, a scratch binary). Every recorded command line runs from the
/// repository root; system install paths (`/usr/...`) are not provenance and are allowed.
#[test]
fn no_shipped_file_names_a_path_outside_the_repository() {
    // A machine's scratch and home folders; system locations (`/usr`, `/etc`, `/var`) are not.
    const SCRATCH: [&str; 7] = ["/work/", "/home/", "/root/", "/tmp/", "/mnt/", "/scratch/", "/data/"];
    fn walk(dir: &Path, out: &mut Vec<std::path::PathBuf>) {
        for e in std::fs::read_dir(dir).unwrap().flatten() {
            let p = e.path();
            if p.is_dir() {
                walk(&p, out);
            } else {
                out.push(p);
            }
        }
    }
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut files = vec![root.join("README.md")];
    for d in ["tables", "docs", "openfoam-example", "code_saturne-example"] {
        walk(&root.join(d), &mut files);
    }
    let shipped = |p: &Path| {
        let n = p.to_string_lossy();
        // Journals are a sweep's scratch (ignored by git); build trees are not shipped.
        let ext = p.extension().and_then(|e| e.to_str()).unwrap_or("");
        !n.ends_with(".journal.jsonl")
            && !n.contains("/build/")
            && ["json", "csv", "md", "svg", "sh", "py", "txt"].contains(&ext)
            || n.ends_with("/Allrun")
            || n.ends_with("/Allclean")
    };
    let mut found = Vec::new();
    for f in files.iter().filter(|p| shipped(p)) {
        let Ok(text) = std::fs::read_to_string(f) else { continue };
        for (line_no, line) in text.lines().enumerate() {
            for s in SCRATCH {
                for (i, _) in line.match_indices(s) {
                    let before = line[..i].chars().next_back();
                    if before.map_or(true, |c| c.is_whitespace() || "\"'=(,[:`".contains(c)) {
                        let rel = f.strip_prefix(root).unwrap().display().to_string();
                        found.push(format!(
                            "{rel}:{}: {}",
                            line_no + 1,
                            line[i..].chars().take(60).collect::<String>()
                        ));
                    }
                }
            }
        }
    }
    assert!(found.is_empty(), "shipped files name paths outside the repository:\n{}", found.join("\n"));
}
