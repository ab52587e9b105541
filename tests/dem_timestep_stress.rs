//! Time-step stress (issue 6): paper cases across the grid's corners and middle, both walls,
//! with and without spin, at 0.5×, 1× and 2× the default time-step safety factor (η read at
//! t_off + 2 µs, nothing NaN, no time cap). Stated tolerances: the default step agrees with the
//! halved one within 2 APIs of 882 (converged), and all three agree within 0.006 (DESIGN §3's
//! "η changes by < 0.006 when dt is halved"; measured worst spread: 0.0045 = 4 APIs, 1 m/s
//! head-on with w_y = 1e5, between the halved and the doubled step).

use wallimpact::dem::{simulate, ImpactConfig, WallKind};
use wallimpact::params::ParamSet;

#[test]
fn paper_cases_agree_at_half_and_double_time_step() {
    let tol_converged = 2.0 / 882.0 + 1e-12;
    let tol_all = 0.006;
    let mut worst: f64 = 0.0;
    for (v, deg, w_y, wall) in [
        (1.0, 10.0, 0.0, WallKind::Elastic),
        (1.0, 90.0, 1e5, WallKind::Elastic),
        (5.0, 45.0, -1e5, WallKind::Elastic),
        (10.0, 20.0, 0.0, WallKind::Sticky),
        (20.0, 5.0, 5e4, WallKind::Elastic),
        (20.0, 90.0, 0.0, WallKind::Sticky),
    ] {
        let mut etas = Vec::new();
        for scale in [0.5, 1.0, 2.0] {
            let mut cfg = ImpactConfig::new(ParamSet::table1(), v, f64::to_radians(deg));
            cfg.spin_y_rad_s = w_y;
            cfg.wall = wall;
            cfg.seed = 1;
            cfg.settings.readings_after_off_s = vec![];
            cfg.settings.dt_safety *= scale;
            let out = simulate(&cfg).unwrap();
            assert!(out.detached_fraction.is_finite() && out.restitution_normal.is_none_or(f64::is_finite));
            assert!(!out.hit_time_cap, "{v} m/s {deg}°: hit the time cap");
            etas.push(out.detached_fraction);
        }
        let spread = etas.iter().cloned().fold(f64::MIN, f64::max) - etas.iter().cloned().fold(f64::MAX, f64::min);
        worst = worst.max(spread);
        println!("{v} m/s {deg}° w_y {w_y} {wall}: η at dt×0.5/1/2 = {etas:.4?}");
        assert!((etas[0] - etas[1]).abs() <= tol_converged, "{v} m/s {deg}° w_y {w_y} {wall}: not converged: {etas:?}");
        assert!(spread <= tol_all, "{v} m/s {deg}° w_y {w_y} {wall}: η at dt×0.5/1/2 = {etas:?}");
    }
    println!("largest η difference across 0.5×/1×/2× dt: {worst}");
}
