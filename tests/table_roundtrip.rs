//! Writing and reading tables: JSON round trip, CSV export, builder checks.

mod table_support;

use table_support::*;
use wallimpact::model::table::synthetic::synthetic_table;
use wallimpact::model::table::{Axes, PointValues, Problem, Table, TableBuilder, FORMAT_VERSION};

#[test]
fn json_round_trip_is_identical() {
    let t = synthetic_table(Axes::paper_default());
    let dir = scratch_dir("roundtrip");
    let path = dir.join("t.json");
    t.write_json(&path).unwrap();
    let u = Table::load(&path).unwrap();
    assert_eq!(t, u);
    assert_eq!(u.source(), Some(path.as_path()));
    // Bit-exact floats, not just close: re-serializing gives the same bytes.
    assert_eq!(t.to_json_vec(), std::fs::read(&path).unwrap());
    assert_eq!(u.to_json_vec(), t.to_json_vec());
    // Values with long mantissas survive too.
    let w = table_from(small_axes(), |v, th, w| ((v * 0.1 + th * 0.3 + w * 1e-7) / 3.0).clamp(0.0, 1.0) * (1.0 / 3.0));
    let p2 = dir.join("w.json");
    w.write_json(&p2).unwrap();
    assert_eq!(Table::load(&p2).unwrap(), w);
    // No temporary file is left behind.
    let left: Vec<_> = std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().file_name()).collect();
    assert_eq!(left.len(), 2, "{left:?}");
}

#[test]
fn written_file_is_self_describing() {
    let t = synthetic_table(small_axes());
    let v: serde_json::Value = serde_json::from_slice(&t.to_json_vec()).unwrap();
    assert_eq!(v["format"], "wallimpact-table");
    assert_eq!(v["format_version"], FORMAT_VERSION);
    assert_eq!(v["grid_shape"], serde_json::json!([6, 5, 3, 1, 1]));
    assert_eq!(v["carrier_diameter_m"], serde_json::json!([100e-6]));
    assert_eq!(v["coverage"], serde_json::json!([1.0]));
    assert_eq!(v["rebound_velocity_over_speed"].as_array().unwrap().len(), 90);
    assert_eq!(v["params"]["name"], "table1");
    assert_eq!(v["wall"], "synthetic");
    assert_eq!(v["detached_fraction"].as_array().unwrap().len(), 90);
    // Undefined restitution is null, not a number.
    assert!(v["restitution_normal"][0].is_null());
    assert!(v["checksum"].as_str().unwrap().starts_with("fnv1a64:"));
    assert!(v["notes"].as_str().unwrap().contains("SYNTHETIC"));
}

#[test]
fn overwriting_replaces_atomically() {
    let dir = scratch_dir("overwrite");
    let path = dir.join("t.json");
    synthetic_table(small_axes()).write_json(&path).unwrap();
    let t2 = table_from(small_axes(), |_, _, _| 0.25);
    t2.write_json(&path).unwrap();
    assert_eq!(Table::load(&path).unwrap(), t2);
    // A write into a missing directory fails with the file named, leaving nothing.
    let bad = dir.join("no-such-dir").join("t.json");
    let e = t2.write_json(&bad).unwrap_err();
    assert!(matches!(e.problem, Problem::Write(_)), "{e}");
    assert!(e.to_string().contains("no-such-dir"), "{e}");
}

#[test]
fn csv_export_has_provenance_and_one_row_per_node() {
    let t = synthetic_table(small_axes());
    let dir = scratch_dir("csv");
    let path = dir.join("t.csv");
    t.write_csv(&path).unwrap();
    let s = std::fs::read_to_string(&path).unwrap();
    let comments: Vec<&str> = s.lines().filter(|l| l.starts_with('#')).collect();
    assert!(comments.iter().any(|l| l.contains("command_line:") && l.contains("synthetic_table")));
    assert!(comments.iter().any(|l| l.starts_with("# wall: synthetic")));
    assert!(comments.iter().any(|l| l.starts_with("# params: table1")));
    assert!(comments.iter().any(|l| l.contains(t.checksum())));
    let rows: Vec<&str> = s.lines().filter(|l| !l.starts_with('#')).collect();
    assert_eq!(
        rows[0],
        "speed_m_s,angle_deg,spin_y_rad_s,detached_fraction,north_fraction,south_fraction,deposited_fraction,\
         detached_spread,restitution_normal,restitution_tangential,velocity_x_over_speed,velocity_y_over_speed,\
         velocity_z_over_speed,spin_x_rad_s,spin_y_after_rad_s,spin_z_rad_s"
    );
    assert_eq!(rows.len(), 1 + 90);
    // Row order is [speed][angle][spin]; cells parse back to the table's values.
    for (k, row) in rows[1..].iter().enumerate() {
        let c: Vec<&str> = row.split(',').collect();
        assert_eq!(c.len(), 16, "{row}");
        let (i, j, w) = (k / 15, (k / 3) % 5, k % 3);
        let pv = t.values_at(i, j, w).unwrap();
        assert_eq!(c[0].parse::<f64>().unwrap(), t.speed_m_s()[i]);
        assert_eq!(c[1].parse::<f64>().unwrap(), t.angle_rad()[j].to_degrees());
        assert_eq!(c[2].parse::<f64>().unwrap(), t.spin_y_rad_s()[w]);
        assert_eq!(c[3].parse::<f64>().unwrap(), pv.detached_fraction);
        assert_eq!(c[6].parse::<f64>().unwrap(), pv.deposited_fraction);
        match pv.restitution_tangential {
            Some(x) => assert_eq!(c[9].parse::<f64>().unwrap(), x),
            None => assert_eq!(c[9], ""),
        }
        let r = pv.rebound.unwrap();
        assert_eq!(c[12].parse::<f64>().unwrap(), r.velocity_over_speed[2]);
        assert_eq!(c[14].parse::<f64>().unwrap(), r.spin_rad_s[1]);
    }
    // The row at 45°, 10 m/s, spin 0 reads as a spreadsheet user would expect.
    assert!(rows.iter().any(|r| r.starts_with("10,45,0,")), "no row 10,45,0");
}

#[test]
fn builder_refuses_bad_points_and_incomplete_grids() {
    let mut b = TableBuilder::new(small_axes(), meta("builder")).unwrap();
    let ok = PointValues {
        detached_fraction: 0.3,
        north_fraction: 0.1,
        south_fraction: 0.2,
        deposited_fraction: 0.05,
        detached_spread: 0.01,
        restitution_normal: Some(0.7),
        restitution_tangential: None,
        rebound: None,
    };
    // Boundary rows are pre-filled: 6·5·3 − 5·4·3 = 30 set, 60 missing.
    assert_eq!(b.missing(), 60);
    assert!(b.is_set(0, 3, 1) && b.is_set(4, 0, 2) && !b.is_set(1, 1, 0));
    let e = b.set(0, 2, 1, ok).unwrap_err();
    assert!(matches!(e.problem, Problem::BoundaryNotZero { grid: "detached_fraction", .. }), "{e}");
    assert!(e.to_string().contains("speed 0 m/s"), "{e}");
    let e = b.set(6, 0, 0, ok).unwrap_err();
    assert!(matches!(e.problem, Problem::Builder(_)), "{e}");
    let e = b.set(1, 1, 0, PointValues { north_fraction: 0.2, ..ok }).unwrap_err();
    assert!(matches!(e.problem, Problem::Inconsistent { .. }), "{e}");
    let e = b.set(1, 1, 0, PointValues { deposited_fraction: 0.4, ..ok }).unwrap_err();
    assert!(matches!(e.problem, Problem::Inconsistent { .. }), "{e}");
    let e = b.set(1, 1, 0, PointValues { detached_fraction: f64::NAN, ..ok }).unwrap_err();
    assert!(matches!(e.problem, Problem::NotFinite { .. }), "{e}");
    let e = b.set(1, 1, 0, PointValues { restitution_normal: Some(3.0e3), ..ok }).unwrap_err();
    assert!(matches!(e.problem, Problem::ValueOutOfRange { grid: "restitution_normal", .. }), "{e}");
    b.set(1, 1, 0, ok).unwrap();
    assert_eq!(b.missing(), 59);
    let e = b.clone().finish().unwrap_err();
    match &e.problem {
        Problem::Incomplete { missing, first } => {
            assert_eq!(*missing, 59);
            assert_eq!((first.i_speed, first.i_angle, first.i_spin), (1, 1, 1));
        }
        p => panic!("{p}"),
    }
    let [ns, na, nw] = b.shape();
    for i in 1..ns {
        for j in 1..na {
            for k in 0..nw {
                b.set(i, j, k, ok).unwrap();
            }
        }
    }
    let t = b.finish().unwrap();
    assert_eq!(t.values_at(3, 2, 1), Some(ok));
    assert_eq!(t.values_at(0, 2, 1), Some(PointValues::BOUNDARY));
    assert_eq!(t.values_at(6, 0, 0), None);
}

#[test]
fn builder_refuses_bad_axes_and_metadata_up_front() {
    let mut a = small_axes();
    a.speed_m_s[0] = 0.5;
    let e = TableBuilder::new(a, meta("x")).unwrap_err();
    assert!(matches!(e.problem, Problem::MissingBoundary { axis: "speed_m_s", .. }), "{e}");
    let mut a = small_axes();
    a.angle_rad.push(2.0);
    let e = TableBuilder::new(a, meta("x")).unwrap_err();
    assert!(e.to_string().contains("angle_rad") && e.to_string().contains("outside"), "{e}");
    let mut a = small_axes();
    a.spin_y_rad_s = vec![];
    assert!(TableBuilder::new(a, meta("x")).is_err());
    let mut a = small_axes();
    a.speed_m_s.insert(2, 1.0 + 1e-12);
    let e = TableBuilder::new(a, meta("x")).unwrap_err();
    assert!(e.to_string().contains("closer than"), "{e}");
    let mut m = meta("x");
    m.orientation_seeds = vec![4, 7, 4];
    let e = TableBuilder::new(small_axes(), m).unwrap_err();
    assert!(e.to_string().contains("seed 4 appears twice"), "{e}");
    let mut m = meta("x");
    m.wall = " ".into();
    assert!(TableBuilder::new(small_axes(), m).is_err());
    let mut m = meta("x");
    m.params.friction = -1.0;
    let e = TableBuilder::new(small_axes(), m).unwrap_err();
    assert!(e.to_string().contains("friction"), "{e}");
    // A spin-free table (one spin node) is allowed.
    let mut a = small_axes();
    a.spin_y_rad_s = vec![0.0];
    assert!(TableBuilder::new(a, meta("x")).is_ok());
}
