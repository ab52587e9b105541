//! `wallimpact-dem sweep` / `merge` end to end on a small grid: a sharded sweep merged gives
//! the unsharded table, a killed sweep resumes without redoing finished impacts, and a
//! journal from other arguments is refused.

use std::path::{Path, PathBuf};
use std::process::Command;
use wallimpact::model::table::Table;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_wallimpact-dem"))
}

fn tmpdir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("wallimpact-sweep-cli-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

const GRID: [&str; 12] = [
    "--speeds",
    "2,6",
    "--angles-deg",
    "20,90",
    "--spins-y",
    "-5e4,0",
    "--apis",
    "120",
    "--seeds",
    "1,2",
    "--threads",
    "2",
];

fn sweep(out: &Path, extra: &[&str]) -> std::process::Output {
    let o = bin().arg("sweep").args(GRID).arg("--quiet").arg("--out").arg(out).args(extra).output().unwrap();
    o
}

fn values(t: &Table) -> String {
    // Everything but creation time and the command line (which names different files).
    let mut v: serde_json::Value = serde_json::from_slice(&t.to_json_vec()).unwrap();
    let o = v.as_object_mut().unwrap();
    o.remove("created_utc");
    o.remove("generator");
    o.remove("notes");
    v.to_string()
}

#[test]
fn shards_merge_to_the_unsharded_table_and_sweeps_resume() {
    let d = tmpdir("shards");
    let whole = d.join("whole.json");
    let o = sweep(&whole, &[]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let t_whole = Table::load(&whole).unwrap();
    assert!(t_whole.generator().command_line.contains("sweep"));

    let part = d.join("part.json");
    let mut journals = Vec::new();
    for k in 1..=3 {
        let o = sweep(&part, &["--shard", &format!("{k}/3")]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        assert!(!part.exists(), "a shard must not write the table");
        journals.push(d.join(format!("part.json.shard-{k}-of-3.journal.jsonl")));
    }
    // Two of three shards: refused, naming what is missing.
    let o = bin().args(["merge", "--out"]).arg(&part).args(&journals[..2]).output().unwrap();
    assert!(!o.status.success() && String::from_utf8_lossy(&o.stderr).contains("missing"));
    let o = bin().args(["merge", "--out"]).arg(&part).args(&journals).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(values(&Table::load(&part).unwrap()), values(&t_whole), "merged shards differ from the unsharded sweep");

    // Kill simulation: cut the journal mid-line, drop the table, rerun: only the cut job runs.
    let journal = d.join("whole.json.journal.jsonl");
    let text = std::fs::read_to_string(&journal).unwrap();
    std::fs::write(&journal, &text[..text.len() - 20]).unwrap();
    std::fs::remove_file(&whole).unwrap();
    let o = sweep(&whole, &[]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    assert!(err.contains("15 resumed") && err.contains("1 run now"), "{err}");
    assert_eq!(values(&Table::load(&whole).unwrap()), values(&t_whole));

    // Other arguments against the same journal: refused with what to do.
    let o = bin().arg("sweep").args(GRID).args(["--quiet", "--settle-us", "3", "--out"]).arg(&whole).output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && err.contains("different sweep"), "{err}");
}

/// A sweep with a carrier-diameter axis (30 and 40 µm: 98 and 162 APIs): shards merged give the
/// unsharded sized table, whose slices are the preset scaled to each diameter.
#[test]
fn sized_shards_merge_to_the_unsharded_sized_table() {
    use wallimpact::model::table::SizedTable;
    let d = tmpdir("sized");
    let grid = [
        "--speeds",
        "3",
        "--angles-deg",
        "30,90",
        "--spins-y",
        "0",
        "--carrier-diameter-um",
        "30,40",
        "--threads",
        "2",
    ];
    let sized = |out: &Path, extra: &[&str]| {
        bin().arg("sweep").args(grid).arg("--quiet").arg("--out").arg(out).args(extra).output().unwrap()
    };
    let whole = d.join("whole.json");
    let o = sized(&whole, &["--csv", d.join("whole.csv").to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let t = SizedTable::load(&whole).unwrap();
    assert_eq!(t.carrier_diameter_m(), vec![30e-6, 40e-6]);
    assert!(Table::load(&whole).is_err());
    let counts: Vec<u32> = t.slices().iter().map(|s| s.params().api_count).collect();
    assert_eq!(counts, vec![98, 162]);
    assert!(std::fs::read_to_string(d.join("whole.csv")).unwrap().contains(",carrier_diameter_m"));

    let part = d.join("part.json");
    let mut journals = Vec::new();
    for k in 1..=3 {
        let o = sized(&part, &["--shard", &format!("{k}/3")]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        journals.push(d.join(format!("part.json.shard-{k}-of-3.journal.jsonl")));
    }
    let o = bin().args(["merge", "--out"]).arg(&part).args(&journals).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let strip = |t: &SizedTable| {
        let mut v: serde_json::Value = serde_json::from_slice(&t.to_json_vec()).unwrap();
        let o = v.as_object_mut().unwrap();
        o.remove("created_utc");
        o.remove("generator");
        o.remove("notes");
        v.to_string()
    };
    assert_eq!(strip(&SizedTable::load(&part).unwrap()), strip(&t), "merged sized shards differ");
    // A fixed API count cannot go with a diameter axis (it follows each diameter).
    let o = sized(&d.join("x.json"), &["--apis", "50"]);
    assert!(!o.status.success() && String::from_utf8_lossy(&o.stderr).contains("API count follows"));
}

#[test]
fn bad_arguments_say_what_is_wrong() {
    let d = tmpdir("bad");
    let o = bin().args(["sweep", "--speeds", "3,2", "--out"]).arg(d.join("x.json")).output().unwrap();
    assert!(!o.status.success() && String::from_utf8_lossy(&o.stderr).contains("strictly increasing"));
    let o = bin().args(["sweep", "--shard", "4/3", "--out"]).arg(d.join("x.json")).output().unwrap();
    assert!(!o.status.success() && String::from_utf8_lossy(&o.stderr).contains("K <= N"));
}

/// `--rolling-resistance` reaches the sweep's impacts: the table records μ_r in its DEM
/// settings (so its checksum differs) and η changes (5 m/s, 45°, 120 APIs, read at t_off + 15 µs:
/// 0.67 free, 0.34 with μ_r = 0.1); a negative μ_r is refused.
#[test]
fn rolling_resistance_is_a_sweep_setting() {
    let d = tmpdir("rolling");
    let grid = ["--speeds", "5", "--angles-deg", "45", "--spins-y", "0", "--apis", "120", "--seeds", "1"];
    let run = |out: &Path, extra: &[&str]| {
        let o = bin()
            .arg("sweep")
            .args(grid)
            .args(["--quiet", "--settle-us", "15", "--out"])
            .arg(out)
            .args(extra)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        Table::load(out).unwrap()
    };
    let free = run(&d.join("free.json"), &[]);
    let damped = run(&d.join("damped.json"), &["--rolling-resistance", "0.1"]);
    assert_eq!(free.dem_settings()["rolling_resistance"], 0.0);
    assert_eq!(damped.dem_settings()["rolling_resistance"], 0.1);
    assert_ne!(free.checksum(), damped.checksum());
    let eta = |t: &Table| t.values_at(1, 1, 0).unwrap().detached_fraction;
    assert_ne!(eta(&free), eta(&damped), "μ_r = 0.1 left η unchanged");
    let o = bin().args(["sweep", "--rolling-resistance=-0.1", "--out"]).arg(d.join("x.json")).output().unwrap();
    assert!(!o.status.success() && String::from_utf8_lossy(&o.stderr).contains("--rolling-resistance"));
}

/// The inhaler table's pipeline on a tiny grid: history slices with a carrier-diameter axis
/// (one `sweep --history --bare-share H --carrier-diameter-um …` per H; sharded and merged for
/// one of them, as a SLURM array would), joined by `history-join` into one format-4 table that
/// the C ABI answers at every carrier size and history: exactly a slice's value at its nodes,
/// linear in the history between them. Slices out of order and `--csv` are refused.
#[test]
fn inhaler_history_slices_shard_merge_and_join() {
    use wallimpact::ffi;
    use wallimpact::model::table::{AxisName, Grid, TableModel};
    use wallimpact::model::Impact;
    let d = tmpdir("inhaler");
    let grid = [
        "--speeds",
        "5",
        "--angles-deg",
        "45",
        "--spins-y",
        "0",
        "--seeds",
        "1",
        "--coverages",
        "0.5,1",
        "--carrier-diameter-um",
        "30,40",
        "--history",
        "--quiet",
        "--threads",
        "2",
    ];
    let run = |args: &[&str]| bin().args(args).output().unwrap();
    let ok = |o: &std::process::Output| assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let p = |name: &str| d.join(name).to_str().unwrap().to_string();
    // H = 0 whole, and as 2 shards merged: the same grid.
    ok(&run(&[&["sweep"][..], &grid, &["--bare-share", "0", "--out", &p("h0.json")]].concat()));
    for k in ["1/2", "2/2"] {
        ok(&run(&[&["sweep"][..], &grid, &["--bare-share", "0", "--shard", k, "--out", &p("h0m.json")]].concat()));
    }
    let journals: Vec<String> =
        ["1", "2"].iter().map(|k| p(&format!("h0m.json.shard-{k}-of-2.journal.jsonl"))).collect();
    ok(&run(
        &[&["merge", "--out", &p("h0m.json")][..], &journals.iter().map(String::as_str).collect::<Vec<_>>()].concat()
    ));
    let (g0, g0m) = (Grid::load(p("h0.json")).unwrap(), Grid::load(p("h0m.json")).unwrap());
    assert!(g0.has_axis(AxisName::CarrierDiameter) && g0.has_history_after() && !g0.has_axis(AxisName::History));
    assert_eq!(g0.checksum(), g0m.checksum(), "the merged shards give the unsharded slice");
    ok(&run(&[&["sweep"][..], &grid, &["--bare-share", "1", "--out", &p("h1.json")]].concat()));
    let csv =
        run(&[&["sweep"][..], &grid, &["--bare-share", "1", "--out", &p("x.json"), "--csv", &p("x.csv")]].concat());
    assert!(!csv.status.success() && String::from_utf8_lossy(&csv.stderr).contains("no CSV form"));
    let wrong = run(&["history-join", "--out", &p("bad.json"), &p("h1.json"), &p("h0.json")]);
    assert!(!wrong.status.success() && String::from_utf8_lossy(&wrong.stderr).contains("increasing bare share"));
    // A slice whose DEM differs in more than its bare share (here μ_r) is refused by the join.
    ok(&run(&[&["sweep"][..], &grid, &["--bare-share", "1", "--rolling-resistance", "0.01", "--out", &p("h1r.json")]]
        .concat()));
    let other = run(&["history-join", "--out", &p("bad.json"), &p("h0.json"), &p("h1r.json")]);
    assert!(
        !other.status.success() && String::from_utf8_lossy(&other.stderr).contains("in more than the bare share"),
        "{}",
        String::from_utf8_lossy(&other.stderr)
    );
    ok(&run(&["history-join", "--out", &p("inhaler.json"), &p("h0.json"), &p("h1.json")]));
    let joined = Grid::load(p("inhaler.json")).unwrap();
    assert_eq!(joined.nodes(AxisName::History), [0.0, 1.0]);
    assert_eq!(joined.nodes(AxisName::CarrierDiameter), [30e-6, 40e-6]);

    // The C ABI on the joined table against each slice's own model, at nodes and between.
    let path = std::ffi::CString::new(p("inhaler.json")).unwrap();
    let m = unsafe { ffi::wi_model_from_table(path.as_ptr()) };
    assert!(!m.is_null());
    let slices = [TableModel::load(p("h0.json")).unwrap(), TableModel::load(p("h1.json")).unwrap()];
    let imp = Impact { speed_m_s: 5.0, angle_rad: 45f64.to_radians(), spin_y_rad_s: 0.0 };
    for (dia, rem) in [(30e-6, 0.5), (40e-6, 0.5), (40e-6, 1.0), (30e-6, 0.75)] {
        let s: Vec<_> = slices.iter().map(|t| t.query(&imp, rem, Some(dia), None)).collect();
        for (h, want) in [
            (0.0, s[0].evaluation.detachment.fraction),
            (1.0, s[1].evaluation.detachment.fraction),
            (0.5, 0.5 * (s[0].evaluation.detachment.fraction + s[1].evaluation.detachment.fraction)),
        ] {
            let q = ffi::WiQuery {
                speed_m_s: imp.speed_m_s,
                angle_rad: imp.angle_rad,
                spin_y_rad_s: 0.0,
                remaining: rem,
                carrier_diameter_m: dia,
                history: h,
            };
            let mut r = ffi::WiResult::default();
            let st = unsafe { ffi::wi_evaluate(m, &q, &mut r) };
            assert_eq!(st, ffi::WI_OK, "{dia} m, remaining {rem}, history {h}");
            assert!(
                (r.fraction - want).abs() <= 1e-12,
                "{dia} m, remaining {rem}, history {h}: {} vs {want}",
                r.fraction
            );
            assert!((0.0..=1.0).contains(&r.history_after));
        }
    }
    unsafe { ffi::wi_model_free(m) };
}
