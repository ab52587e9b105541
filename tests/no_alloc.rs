//! "No call allocates on the success path" (include/wallimpact.h), counted: a global allocator
//! that counts every alloc / alloc_zeroed / realloc made by this thread while counting is on,
//! around the per-collision calls of every model kind (OK and WI_CLAMPED results), the query
//! call `wi_evaluate` and its batch included, on every kind of table (one carrier, coverage,
//! sized, history, and a 5-axis diameter × history table). The
//! failure path does allocate (its message); a refused call is counted as a control, so a
//! counter that never counts cannot pass. One test function: the harness's own threads
//! allocate, and only the counting thread is counted.

use std::ffi::CString;
use wallimpact::ffi::{self, WiImpact, WiRebound, WI_CLAMPED, WI_OK};

mod alloc_support;
use alloc_support::allocations_in;

fn table(name: &str) -> *mut ffi::WiModel {
    let p = CString::new(format!("{}/tables/{name}", env!("CARGO_MANIFEST_DIR"))).unwrap();
    let m = if name.ends_with(".weibull.json") {
        unsafe { ffi::wi_model_weibull(p.as_ptr()) }
    } else {
        unsafe { ffi::wi_model_from_table(p.as_ptr()) }
    };
    assert!(!m.is_null(), "{name}");
    m
}

/// A SYNTHETIC 5-axis table (speed, angle, spin, carrier diameter, history; formula, not DEM),
/// loaded through the C ABI like a shipped one.
fn five_axis_table() -> *mut ffi::WiModel {
    use wallimpact::model::table::synthetic::synthetic_inhaler_grid;
    use wallimpact::model::table::Axes;
    let mut axes = Axes::paper_default();
    axes.spin_y_rad_s = vec![-1e5, 0.0, 1e5];
    let grid = synthetic_inhaler_grid(axes, &[50e-6, 100e-6, 200e-6], &[0.0, 0.5, 1.0]);
    let path = std::env::temp_dir().join(format!("wallimpact-no-alloc-5axis-{}.json", std::process::id()));
    grid.write_json(&path).unwrap();
    let p = CString::new(path.to_str().unwrap()).unwrap();
    let m = unsafe { ffi::wi_model_from_table(p.as_ptr()) };
    let _ = std::fs::remove_file(&path);
    assert!(!m.is_null());
    m
}

/// Impacts spread over and beyond the tables' axes (speeds to 40 m/s, spins to ±3e5 rad/s:
/// some clamp), each with a remaining load, and a tracker's world vectors.
fn impacts() -> Vec<[f64; 4]> {
    let mut s = 7u64;
    let mut u = || {
        s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (s >> 11) as f64 / (1u64 << 53) as f64
    };
    (0..2000).map(|_| [40.0 * u(), std::f64::consts::FRAC_PI_2 * u(), 6e5 * (u() - 0.5), u()]).collect()
}

/// Every per-collision call of one model on every impact; returns how many were OK / clamped.
fn per_call_path(
    m: *const ffi::WiModel,
    rebound: bool,
    imp: &[[f64; 4]],
    speeds: &[f64],
    angles: &[f64],
) -> [usize; 2] {
    let mut n = [0usize; 2];
    let mut tally = |s: i32| match s {
        WI_OK => n[0] += 1,
        WI_CLAMPED => n[1] += 1,
        _ => panic!("status {s}"),
    };
    let mut batch_out = vec![0.0; speeds.len()];
    // The query call and its batch: a carrier of any size and state (the remaining load,
    // a diameter 40–220 µm, a history 0–1.2: some clamp on every table axis).
    let queries: Vec<ffi::WiQuery> = imp
        .iter()
        .enumerate()
        .map(|(k, &[v, a, w, r])| ffi::WiQuery {
            speed_m_s: v,
            angle_rad: a,
            spin_y_rad_s: w,
            remaining: r,
            carrier_diameter_m: if k % 7 == 0 { 0.0 } else { 40e-6 + 180e-6 * ((k * 389) % 1000) as f64 / 1000.0 },
            history: 1.2 * ((k * 613) % 1000) as f64 / 1000.0,
        })
        .collect();
    let mut results = vec![ffi::WiResult::default(); queries.len()];
    let n_alloc = allocations_in(|| unsafe {
        for &[v, a, w, r] in imp {
            let (mut e, mut d, mut rb) = (0.0, ffi::WiDetachment::default(), WiRebound::default());
            tally(ffi::wi_detachment_fraction(m, v, a, w, &mut e));
            tally(ffi::wi_detachment(m, v, a, w, &mut d));
            tally(ffi::wi_detachment_fraction_remaining(m, v, a, w, r, &mut e));
            if rebound {
                tally(ffi::wi_rebound(m, v, a, w, r, &mut rb));
                // The tracker's side of a collision: frame in, rebound out to world vectors.
                let (vel, spin, normal) =
                    ([v * a.cos(), 0.3 * v, -v * a.sin()], [w, -0.5 * w, 0.25 * w], [0.0, 0.0, 2.0]);
                let mut f = WiImpact::default();
                tally(ffi::wi_impact_frame(vel.as_ptr(), spin.as_ptr(), normal.as_ptr(), &mut f));
                let (mut vo, mut wo) = ([0.0; 3], [0.0; 3]);
                tally(ffi::wi_rebound_to_world(&f, &rb, vo.as_mut_ptr(), wo.as_mut_ptr()));
            }
        }
        for (q, o) in queries.iter().zip(results.iter_mut()) {
            tally(ffi::wi_evaluate(m, q, o));
        }
        tally(ffi::wi_evaluate_batch(m, queries.len(), queries.as_ptr(), results.as_mut_ptr()));
        tally(ffi::wi_detachment_fraction_batch(
            m,
            speeds.len(),
            speeds.as_ptr(),
            angles.as_ptr(),
            std::ptr::null(),
            batch_out.as_mut_ptr(),
        ));
    });
    assert_eq!(n_alloc, 0, "{n_alloc} allocations on the success path ({} OK, {} clamped calls)", n[0], n[1]);
    n
}

#[test]
fn the_per_call_path_never_allocates() {
    let imp = impacts();
    let speeds: Vec<f64> = imp.iter().map(|x| x[0]).collect();
    let angles: Vec<f64> = imp.iter().map(|x| x[1]).collect();

    // Control: the counter counts this thread's allocations, and a refused call (whose
    // message is a new string) is seen.
    assert!(allocations_in(|| drop(std::hint::black_box(vec![1u8; 16]))) >= 1, "the counter does not count");
    let cf = ffi::wi_model_closed_form();
    let mut e = 0.0;
    let refused = allocations_in(|| {
        assert_ne!(unsafe { ffi::wi_detachment_fraction(cf, f64::NAN, 1.0, 0.0, &mut e) }, WI_OK);
    });
    assert!(refused >= 1, "a refused call (it formats its message) counted {refused} allocations");

    let tong = unsafe { ffi::wi_model_closed_form_preset(c"tong2015".as_ptr()) };
    let models = [
        ("closed form", cf, false),
        ("closed form tong2015", tong, false),
        ("table1-elastic", table("table1-elastic.json"), true),
        ("table1-elastic-coverage", table("table1-elastic-coverage.json"), true),
        ("table1-sticky", table("table1-sticky.json"), true),
        ("table1-elastic-sizes", table("table1-elastic-sizes.json"), true),
        ("table1-elastic-history", table("table1-elastic-history.json"), true),
        ("table-5axis (synthetic: speed, angle, spin, diameter, history)", five_axis_table(), true),
        ("Weibull", table("table1-elastic.weibull.json"), false),
    ];
    for (name, m, rebound) in models {
        let [ok, clamped] = per_call_path(m, rebound, &imp, &speeds, &angles);
        println!("{name}: {ok} OK and {clamped} clamped calls, no allocation");
        if name.starts_with("table") {
            assert!(clamped > 0 && ok > 0, "{name}: both statuses exercised ({ok} OK, {clamped} clamped)");
        }
        unsafe { ffi::wi_model_free(m) };
    }
}
