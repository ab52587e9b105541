//! The Weibull model (`docs/weibull.md`): the fit recovers known constants, fit files round-trip
//! and hostile ones are refused with a clear message, η is monotone in speed and angle, and
//! extreme inputs give a finite fraction in [0, 1].

#[cfg(all(target_arch = "x86_64", target_os = "linux"))]
mod fenv_support;

use serde_json::{json, Value};
use std::f64::consts::FRAC_PI_2;
use std::path::{Path, PathBuf};
use wallimpact::model::table::{Axes, Generator, PointValues, Table, TableBuilder, TableMeta};
use wallimpact::model::weibull::{fit, fit_table, Weibull, WeibullError, MAX_FILE_BYTES, MAX_SHAPE};
use wallimpact::model::{DetachmentModel, Impact, MAX_SPEED_M_S};
use wallimpact::params::ParamSet;

const SHIPPED: [&str; 3] =
    ["tables/table1-elastic.weibull.json", "tables/table1-sticky.weibull.json", "tables/tong2015-elastic.weibull.json"];

fn root(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(name)
}

fn generator() -> Generator {
    Generator { name: "tests/weibull.rs".into(), version: "0".into(), command_line: "cargo test --test weibull".into() }
}

/// A table on the paper's axes whose η is the Weibull model itself (NOT DEM data).
fn table_from_model(m: &Weibull, params: ParamSet) -> Table {
    let meta = TableMeta {
        generator: generator(),
        created_utc: "2000-01-01T00:00:00Z".into(),
        params,
        wall: "synthetic".into(),
        dem_settings: json!({ "synthetic": true }),
        orientation_seeds: vec![0],
        notes: Some("synthetic: eta from a known Weibull model".into()),
    };
    let mut b = TableBuilder::new(Axes::paper_default(), meta).unwrap();
    let [ns, na, nw] = b.shape();
    for i in 0..ns {
        for j in 0..na {
            for k in 0..nw {
                let (v, th, _) = b.coordinates(i, j, k).unwrap();
                let v = if i == 0 || j == 0 {
                    PointValues::BOUNDARY
                } else {
                    let d = m.detachment(v, th);
                    PointValues {
                        detached_fraction: d.fraction,
                        north_fraction: d.north,
                        south_fraction: d.south,
                        deposited_fraction: 0.0,
                        ..PointValues::BOUNDARY
                    }
                };
                b.set(i, j, k, v).unwrap();
            }
        }
    }
    b.finish().unwrap()
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

#[test]
fn fit_recovers_known_constants() {
    // Shapes and scales that span the shipped fits and beyond; η spans (0, 1) on the grid.
    let cases = [
        (ParamSet::table1(), 1.0e5, 0.55),
        (ParamSet::table1(), 3.0e4, 1.7),
        (ParamSet::table1(), 2.0e5, 0.3),
        (ParamSet::tong2015(), 2.5e5, 0.45),
        (ParamSet::tong2015(), 1.0e6, 3.0),
    ];
    for (p, lambda, k) in cases {
        let truth = Weibull::new(&p, lambda, k).unwrap();
        // Through the table path (nodes at w_y = 0, boundary rows skipped) ...
        let t = table_from_model(&truth, p.clone());
        let f = fit_table(&t).unwrap();
        assert_eq!(f.outcome.points, 160);
        assert!(rel(f.outcome.scale_lambda, lambda) < 1e-6, "{} λ {lambda} k {k}: {:?}", p.name, f.outcome);
        assert!(rel(f.outcome.shape_k, k) < 1e-6, "{} λ {lambda} k {k}: {:?}", p.name, f.outcome);
        assert!(f.outcome.rmse < 1e-9 && f.outcome.max_abs_error < 1e-8, "{:?}", f.outcome);
        // ... and directly on (ln E*, η) points.
        let data: Vec<(f64, f64)> = (1..=40)
            .flat_map(|i| (1..=6).map(move |j| (0.5 * i as f64, j as f64 * FRAC_PI_2 / 6.0)))
            .map(|(v, th)| (truth.energy_ratio(v, th).ln(), truth.fraction(v, th)))
            .collect();
        let o = fit(&data).unwrap();
        assert!(rel(o.scale_lambda, lambda) < 1e-6 && rel(o.shape_k, k) < 1e-6, "{o:?}");
    }
}

#[test]
fn fit_is_deterministic_and_refuses_degenerate_data() {
    let p = ParamSet::table1();
    let t = table_from_model(&Weibull::new(&p, 5e4, 0.8).unwrap(), p);
    let (a, b) = (fit_table(&t).unwrap(), fit_table(&t).unwrap());
    assert_eq!(a.outcome, b.outcome);
    // All zeros, all ones, one energy only: λ or k undetermined.
    for data in [vec![(1.0, 0.0), (2.0, 0.0)], vec![(1.0, 1.0), (2.0, 1.0)], vec![(1.0, 0.3), (1.0, 0.3)]] {
        let e = fit(&data).unwrap_err();
        assert!(matches!(e, WeibullError::Fit(_)) && e.to_string().contains("do not determine"), "{e}");
    }
    assert!(fit(&[(f64::NAN, 0.3), (1.0, 0.5)]).is_err());
    assert!(fit(&[(0.0, 1.5), (1.0, 0.5)]).is_err());
}

#[test]
fn fit_needs_a_zero_spin_node() {
    let p = ParamSet::table1();
    let m = Weibull::new(&p, 5e4, 0.8).unwrap();
    let mut axes = Axes::paper_default();
    axes.spin_y_rad_s = vec![-1e5, 1e5];
    let meta = TableMeta {
        generator: generator(),
        created_utc: "2000-01-01T00:00:00Z".into(),
        params: p,
        wall: "synthetic".into(),
        dem_settings: json!({}),
        orientation_seeds: vec![0],
        notes: None,
    };
    let mut b = TableBuilder::new(axes, meta).unwrap();
    let [ns, na, nw] = b.shape();
    for i in 0..ns {
        for j in 0..na {
            for k in 0..nw {
                let (v, th, _) = b.coordinates(i, j, k).unwrap();
                let mut pv = PointValues::BOUNDARY;
                if i > 0 && j > 0 {
                    let d = m.detachment(v, th);
                    (pv.detached_fraction, pv.north_fraction, pv.south_fraction) = (d.fraction, d.north, d.south);
                }
                b.set(i, j, k, pv).unwrap();
            }
        }
    }
    let e = fit_table(&b.finish().unwrap()).unwrap_err();
    assert!(e.to_string().contains("no w_y = 0 node"), "{e}");
}

#[test]
fn shipped_fits_load_and_match_their_tables() {
    for name in SHIPPED {
        let m = Weibull::load(root(name)).unwrap_or_else(|e| panic!("{e}"));
        let to = m.fitted_to().unwrap().clone();
        let table = Table::load(root(&to.table)).unwrap();
        assert_eq!(to.checksum, table.checksum(), "{name} was fitted to another version of {}", to.table);
        assert_eq!(m.params(), table.params());
        assert_eq!(m.wall(), Some(table.wall()));
        // Refitting gives the committed constants and quality (the fit is deterministic).
        let f = fit_table(&table).unwrap();
        assert!(rel(f.outcome.scale_lambda, m.scale_lambda()) < 1e-12, "{name}");
        assert!(rel(f.outcome.shape_k, m.shape_k()) < 1e-12, "{name}");
        let s = m.fit_summary().unwrap();
        assert!((s.rmse - f.outcome.rmse).abs() < 1e-12 && (s.max_abs_error - f.outcome.max_abs_error).abs() < 1e-12);
        assert_eq!(to.nodes_used, 160);
        assert!(m.describe().contains(name.rsplit('/').next().unwrap()), "{}", m.describe());
    }
}

fn shipped_bytes() -> Vec<u8> {
    std::fs::read(root(SHIPPED[0])).unwrap()
}

fn edited(f: impl FnOnce(&mut Value)) -> Vec<u8> {
    let mut v: Value = serde_json::from_slice(&shipped_bytes()).unwrap();
    f(&mut v);
    serde_json::to_vec_pretty(&v).unwrap()
}

#[test]
fn file_round_trip() {
    let m = Weibull::load(root(SHIPPED[0])).unwrap();
    let dir = std::env::temp_dir().join(format!("wallimpact-weibull-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("round.weibull.json");
    let file =
        m.to_file(m.wall().unwrap(), m.fitted_to().unwrap().clone(), m.fit_summary().unwrap().clone(), generator());
    file.write(&out).unwrap();
    let back = Weibull::load(&out).unwrap();
    assert_eq!(back.scale_lambda().to_bits(), m.scale_lambda().to_bits());
    assert_eq!(back.shape_k().to_bits(), m.shape_k().to_bits());
    assert_eq!(back.params(), m.params());
    for (v, th) in [(0.3, 0.1), (5.0, 0.7), (19.0, 1.5)] {
        assert_eq!(back.fraction(v, th).to_bits(), m.fraction(v, th).to_bits());
    }
    // From bytes as well, and the bytes are stable.
    assert_eq!(Weibull::from_slice(&file.to_json_vec()).unwrap().shape_k(), m.shape_k());
    assert_eq!(std::fs::read(&out).unwrap(), file.to_json_vec());
    // An invalid model is not written.
    let mut bad = file.clone();
    bad.shape_k = -1.0;
    assert!(bad.write(dir.join("bad.weibull.json")).is_err());
    assert!(!dir.join("bad.weibull.json").exists());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn hostile_files_are_refused_with_the_reason() {
    let cases: Vec<(Vec<u8>, &str)> = vec![
        (Vec::new(), "empty"),
        (b"   \n".to_vec(), "empty"),
        (b"{\"format\": \"wallimpact-weibull\", \"format_ver".to_vec(), "truncated"),
        (b"not json".to_vec(), "not valid JSON"),
        (b"[1, 2]".to_vec(), "not a JSON object"),
        (edited(|v| v["format"] = json!("wallimpact-table")), "expected \"wallimpact-weibull\""),
        (edited(|v| v.as_object_mut().unwrap().remove("format").map(|_| ()).unwrap()), "no field `format`"),
        (edited(|v| v["format_version"] = json!(2)), "unsupported format_version 2"),
        (edited(|v| v["format_version"] = json!("1")), "unsupported format_version"),
        (edited(|v| v["scale_lambda"] = json!(0.0)), "scale_lambda must be positive"),
        (edited(|v| v["scale_lambda"] = json!(-3.0)), "scale_lambda must be positive"),
        (edited(|v| v["shape_k"] = json!(0.0)), "shape_k must lie in"),
        (edited(|v| v["shape_k"] = json!(MAX_SHAPE * 2.0)), "shape_k must lie in"),
        (edited(|v| v["shape_k"] = json!("1.0")), "malformed"),
        (edited(|v| v["surprise"] = json!(1)), "unknown field `surprise`"),
        (edited(|v| v["params"]["colour"] = json!("red")), "unknown field `params.colour`"),
        (edited(|v| v["fitted_to"]["extra"] = json!(0)), "extra"),
        (edited(|v| v["energy_definition"] = json!("overall kinetic energy")), "energy_definition"),
        (edited(|v| v["params"]["adhesion_force_n"] = json!(0.0)), "needs adhesion"),
        (edited(|v| v["params"]["api_count"] = json!(0)), "no APIs"),
        (edited(|v| v["params"]["carrier"]["mass_kg"] = json!(-1.0)), "carrier.mass_kg"),
        (edited(|v| v["fit"]["rmse"] = json!(2.0)), "fit.rmse"),
        (edited(|v| v["fitted_to"]["nodes_used"] = json!(0)), "nodes_used"),
        (edited(|v| v["wall"] = json!(" ")), "`wall` is empty"),
        (edited(|v| v.as_object_mut().unwrap().remove("shape_k").map(|_| ()).unwrap()), "missing field `shape_k`"),
        (
            String::from_utf8(shipped_bytes())
                .unwrap()
                .replacen("\"shape_k\": 0.", "\"shape_k\": 1e999, \"x\": 0.", 1)
                .into_bytes(),
            "NaN or infinity",
        ),
    ];
    for (bytes, expect) in cases {
        let e = Weibull::from_slice(&bytes).expect_err(expect);
        let s = e.to_string();
        assert!(s.contains("<memory>") && s.contains(expect), "expected `{expect}` in: {s}");
    }
}

#[test]
fn file_errors_name_the_file_and_size_is_bounded() {
    let dir = std::env::temp_dir().join(format!("wallimpact-weibull-hostile-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let missing = dir.join("missing.weibull.json");
    let e = Weibull::load(&missing).unwrap_err().to_string();
    assert!(e.contains("missing.weibull.json") && e.contains("not found"), "{e}");
    let e = Weibull::load(&dir).unwrap_err().to_string();
    assert!(e.contains("directory"), "{e}");
    let big = dir.join("big.weibull.json");
    let mut bytes = shipped_bytes();
    bytes.resize(MAX_FILE_BYTES as usize + 10, b' ');
    std::fs::write(&big, &bytes).unwrap();
    let e = Weibull::load(&big).unwrap_err().to_string();
    assert!(e.contains("over the limit"), "{e}");
    assert!(Weibull::from_slice(&bytes).unwrap_err().to_string().contains("over the limit"));
    // A table is not a fit file.
    let e = Weibull::load(root("tables/table1-elastic.json")).unwrap_err().to_string();
    assert!(e.contains("expected \"wallimpact-weibull\""), "{e}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn new_refuses_bad_constants() {
    let p = ParamSet::table1();
    for (l, k) in
        [(0.0, 1.0), (-1.0, 1.0), (f64::NAN, 1.0), (f64::INFINITY, 1.0), (1.0, 0.0), (1.0, f64::NAN), (1.0, 1e4)]
    {
        assert!(matches!(Weibull::new(&p, l, k), Err(WeibullError::Invalid(_))), "λ {l} k {k}");
    }
    let mut q = p.clone();
    q.friction = f64::NAN;
    assert!(Weibull::new(&q, 1.0, 1.0).is_err());
    // Extremes of the accepted range still make a model.
    for (l, k) in [(1e-300, 1e-3), (1e300, MAX_SHAPE), (f64::MIN_POSITIVE, 1.0), (f64::MAX, 1.0)] {
        Weibull::new(&p, l, k).unwrap();
    }
}

fn models() -> Vec<Weibull> {
    let mut v: Vec<Weibull> = SHIPPED.iter().map(|n| Weibull::load(root(n)).unwrap()).collect();
    let (t, g) = (ParamSet::table1(), ParamSet::tong2015());
    for (p, l, k) in
        [(&t, 1e-300, 1e-3), (&t, 1e300, MAX_SHAPE), (&t, 1.0, MAX_SHAPE), (&g, 1e-300, MAX_SHAPE), (&g, 1e300, 1e-3)]
    {
        v.push(Weibull::new(p, l, k).unwrap());
    }
    v
}

#[test]
fn monotone_in_speed_and_angle() {
    for m in models() {
        // Speed: geometric grid from 1e-9 to 1e6 m/s at several angles, then a fine linear one.
        let speeds: Vec<f64> = (0..=3000)
            .map(|i| 1e-9 * 10f64.powf(15.0 * i as f64 / 3000.0))
            .chain((0..=4000).map(|i| i as f64 * 0.01))
            .collect();
        for j in 0..=12 {
            let th = j as f64 * FRAC_PI_2 / 12.0;
            let mut prev = -1.0;
            let mut sorted = speeds.clone();
            sorted.sort_by(f64::total_cmp);
            for &v in &sorted {
                let e = m.fraction(v, th);
                assert!(e >= prev, "{}: v {v} θ {th}: {e} < {prev}", m.describe());
                prev = e;
            }
        }
        // Angle: fine grid over [0, π/2] at several speeds.
        for v in [1e-6, 0.3, 1.0, 3.0, 7.0, 15.0, 20.0, 100.0, 1e4, MAX_SPEED_M_S] {
            let mut prev = -1.0;
            for j in 0..=20_000 {
                let th = (j as f64 * FRAC_PI_2 / 20_000.0).min(FRAC_PI_2);
                let e = m.fraction(v, th);
                assert!(e >= prev, "v {v} θ {th}: {e} < {prev}");
                prev = e;
            }
        }
    }
}

#[test]
fn extreme_inputs_give_a_fraction_in_0_1() {
    let speeds = [0.0, 5e-324, 1e-300, 1e-150, 1e-9, 1.0, 20.0, 1e3, 1e5, MAX_SPEED_M_S];
    let angles = [0.0, 5e-324, 1e-300, 1e-150, 1e-8, 0.1, 1.0, FRAC_PI_2 - 1e-12, FRAC_PI_2];
    let spins = [0.0, -1e12, 1e12];
    for m in models() {
        for &v in &speeds {
            for &th in &angles {
                for &w in &spins {
                    let imp = Impact { speed_m_s: v, angle_rad: th, spin_y_rad_s: w };
                    imp.validate().unwrap();
                    let e = m.evaluate(&imp);
                    let d = e.detachment;
                    assert!(d.fraction.is_finite() && (0.0..=1.0).contains(&d.fraction), "v {v} θ {th}: {d:?}");
                    assert!(d.north >= 0.0 && d.south >= 0.0 && d.south <= 0.5 && d.deposited == 0.0, "{d:?}");
                    assert_eq!(d.north + d.south, d.fraction);
                    assert!(!e.clamped);
                    assert_eq!(DetachmentModel::fraction(&m, &imp), (d.fraction, false));
                    // Spin is ignored.
                    assert_eq!(d.fraction.to_bits(), m.fraction(v, th).to_bits());
                }
            }
            // No normal speed, nothing detaches.
            assert_eq!(m.fraction(v, 0.0), 0.0);
        }
        assert_eq!(m.fraction(0.0, FRAC_PI_2), 0.0);
    }
    // A shipped fit saturates at 1 (not beyond) at the speed bound.
    let m = Weibull::load(root(SHIPPED[0])).unwrap();
    assert_eq!(m.fraction(MAX_SPEED_M_S, FRAC_PI_2), 1.0);
}

#[test]
fn is_clone_send_sync() {
    fn check<T: Clone + Send + Sync + 'static>() {}
    check::<Weibull>();
    let m = Weibull::load(root(SHIPPED[1])).unwrap();
    let h = std::thread::spawn({
        let m = m.clone();
        move || m.fraction(10.0, 1.0)
    });
    assert_eq!(h.join().unwrap(), m.fraction(10.0, 1.0));
}

/// The flags OpenFOAM traps are never raised.
#[cfg(all(target_arch = "x86_64", target_os = "linux"))]
#[test]
fn no_floating_point_exception_flags() {
    fenv_support::assert_probe_sees_division_by_zero();
    let speeds = [0.0, 5e-324, f64::MIN_POSITIVE, 1e-300, 1e-9, 0.5, 1.0, 7.0, 20.0, 1e3, 1e5, MAX_SPEED_M_S];
    let angles = [0.0, 5e-324, f64::MIN_POSITIVE, 1e-300, 1e-8, 0.1, 1.0, FRAC_PI_2 - 1e-16, FRAC_PI_2];
    for m in models() {
        let mut sink = 0.0;
        let flags = fenv_support::trapped_flags_raised_by(|| {
            for &v in &speeds {
                for &th in &angles {
                    let imp = std::hint::black_box(Impact { speed_m_s: v, angle_rad: th, spin_y_rad_s: 1e12 });
                    let d = m.evaluate(&imp).detachment;
                    sink += d.fraction + d.north + d.south + DetachmentModel::fraction(&m, &imp).0;
                }
            }
        });
        std::hint::black_box(sink);
        assert_eq!(flags, 0, "FP exception flags {flags:#x} raised by {}", m.describe());
    }
}

#[cfg(feature = "cli")] // runs the wallimpact-dem binary
#[test]
fn fit_command_writes_what_load_reads_and_eval_uses_it() {
    use std::process::Command;
    let bin = env!("CARGO_BIN_EXE_wallimpact-dem");
    let dir = std::env::temp_dir().join(format!("wallimpact-weibull-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("t.weibull.json");
    let o = Command::new(bin)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args(["fit", "--table", "tables/tong2015-elastic.json", "--out", out.to_str().unwrap(), "--residuals"])
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{stdout}{}", String::from_utf8_lossy(&o.stderr));
    assert!(stdout.contains("lambda = ") && stdout.contains("k = ") && stdout.contains("rmse = "), "{stdout}");
    assert_eq!(stdout.lines().filter(|l| l.starts_with("| ") && !l.starts_with("| v ")).count(), 160, "{stdout}");
    let made = Weibull::load(&out).unwrap();
    let shipped = Weibull::load(root(SHIPPED[2])).unwrap();
    assert_eq!(made.scale_lambda(), shipped.scale_lambda());
    assert_eq!(made.shape_k(), shipped.shape_k());
    assert!(made.fitted_to().unwrap().table.ends_with("tong2015-elastic.json"));
    let o = Command::new(bin)
        .args(["eval", "--model", out.to_str().unwrap(), "--speeds", "1,20", "--angles-deg", "45"])
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success() && stdout.contains("Weibull model"), "{stdout}");
    // --help teaches the model and the command.
    let o = Command::new(bin).args(["fit", "--help"]).output().unwrap();
    let help = String::from_utf8_lossy(&o.stdout);
    for want in ["1 − exp(−(E*/λ)^k)", "w_y = 0", "--table", "--out", "--residuals", "docs/weibull.md"] {
        assert!(help.contains(want), "`{want}` missing from fit --help:\n{help}");
    }
    // A table without a w_y = 0 node, or a non-table, is refused with the reason.
    let o = Command::new(bin).args(["fit", "--table", out.to_str().unwrap()]).output().unwrap();
    assert!(!o.status.success() && String::from_utf8_lossy(&o.stderr).contains("not a wallimpact table"));
    std::fs::remove_dir_all(&dir).unwrap();
}
