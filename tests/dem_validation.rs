//! Physics validation of the DEM engine (DESIGN §3, issue 3): analytic Hertz impact, energy
//! conservation, equilibrium at rest, pull-off at F_c, co-rotation at size ratio 20, time-step
//! convergence, determinism, robustness. Each test checks physics, not a stored snapshot.

use nalgebra::Vector3;
use std::f64::consts::FRAC_PI_2;
use wallimpact::dem::{simulate, DemError, Engine, ImpactConfig, WallKind};
use wallimpact::params::ParamSet;
use wallimpact::physics::mixing;

fn cfg(speed: f64, angle_deg: f64, apis: u32) -> ImpactConfig {
    let mut c = ImpactConfig::new(ParamSet::table1(), speed, angle_deg.to_radians());
    c.api_count = Some(apis);
    c
}

#[test]
fn bare_carrier_head_on_matches_hertz() {
    for speed in [1.0, 5.0, 20.0] {
        let mut c = cfg(speed, 90.0, 0);
        c.params.damping.normal = 0.0;
        c.params.damping.tangential = 0.0;
        c.params.friction = 0.0;
        c.settings.dt_safety = 0.25;
        let o = simulate(&c).unwrap();
        let p = &c.params;
        let m = p.carrier.mass_kg;
        let r = p.carrier.radius_m();
        let e = mixing::effective_youngs_modulus(&p.carrier, &p.wall);
        let t_hertz = 2.87 * (m * m / (r * e * e * speed)).powf(0.2);
        let rel = (o.contact_duration_s - t_hertz).abs() / t_hertz;
        assert!(
            rel < 0.02,
            "{speed} m/s: contact {:.4e} s vs Hertz {:.4e} s ({:.2} %)",
            o.contact_duration_s,
            t_hertz,
            100.0 * rel
        );
        let en = o.restitution_normal.unwrap();
        assert!((en - 1.0).abs() < 0.01, "{speed} m/s: e_n = {en}");
        assert!(o.restitution_tangential.is_none(), "head-on: e_t undefined");
        assert_eq!(o.detached_fraction, 0.0);
    }
}

#[test]
fn undamped_non_adhesive_impact_conserves_energy() {
    let mut c = cfg(5.0, 45.0, 60);
    c.params.damping.normal = 0.0;
    c.params.damping.tangential = 0.0;
    c.params.friction = 0.0;
    c.params.adhesion_force_n = 0.0;
    let o = simulate(&c).unwrap();
    let drift = (o.energy_final_j - o.energy_initial_j).abs() / o.energy_initial_j;
    assert!(o.t_off_s.is_some() && o.first_contact_s.is_some());
    assert!(drift < 1e-3, "energy drift {:.3e} ({} -> {})", drift, o.energy_initial_j, o.energy_final_j);
}

#[test]
fn agglomerate_at_rest_keeps_eq12_overlap_for_10_us() {
    let mut c = cfg(0.0, 90.0, 882);
    c.settings.initial_gap_m = 1e-6;
    let mut e = Engine::new(&c).unwrap();
    let d_eq = e.overlap_eq_m;
    assert!((d_eq - 1.445e-9).abs() < 0.01e-9, "Eq. 12 overlap {d_eq}");
    while e.t < 10e-6 {
        e.step();
    }
    for i in 1..e.n {
        let gap = e.gap_ca[i];
        assert!((gap + d_eq).abs() < 1e-3 * d_eq, "API {i}: overlap {:.4e} vs Eq. 12 {:.4e}", -gap, d_eq);
        assert!((e.vel[i] - e.vel[0]).norm() < 1e-6, "API {i} moves relative to the carrier");
    }
}

/// Ramp an outward pull on one API to `frac` · F_c over 5 µs, hold 2 µs; is it still attached?
fn pulled_api_stays(frac: f64) -> bool {
    let mut c = cfg(0.0, 90.0, 1);
    c.settings.initial_gap_m = 1e-6;
    let mut e = Engine::new(&c).unwrap();
    let f_c = c.params.adhesion_force_n;
    let dir = (e.pos[1] - e.pos[0]).normalize();
    let (ramp, hold) = (5e-6, 2e-6);
    while e.t < ramp + hold {
        let f = frac * f_c * (e.t / ramp).min(1.0);
        e.set_external_force(1, dir * f);
        e.step();
    }
    e.gap_ca[1] < e.ca_range_gap()
}

#[test]
fn single_api_pull_off_needs_fc() {
    assert!(pulled_api_stays(0.97), "0.97 F_c pulled the API off");
    assert!(!pulled_api_stays(1.03), "1.03 F_c did not pull the API off");
}

#[test]
fn api_on_spinning_carrier_co_rotates() {
    // Size ratio 20 with static friction (arXiv 2410.14798 trap): an API on the spin equator
    // of a carrier turning at 1e5 rad/s for 10 µs (1 rad) must stay where it sat and spin with
    // the carrier. (Off the equator a single contact cannot supply the centripetal force
    // without a torque on the API, so there it physically starts to roll: not a test case.)
    let mut c = cfg(0.0, 90.0, 1);
    c.settings.initial_gap_m = 20e-6; // nowhere near the wall while it turns
    c.spin_y_rad_s = 1.0; // any spin, so that the engine integrates rotation; replaced below
    let mut e = Engine::new(&c).unwrap();
    let r0 = e.pos[1] - e.pos[0];
    let w = r0.cross(&Vector3::x()).normalize() * 1e5;
    e.omega[0] = w;
    e.omega[1] = w;
    e.vel[1] = e.vel[0] + w.cross(&r0);
    while e.t < 10e-6 {
        e.step();
        assert!(e.gap_ca[1] < 0.0, "contact lost at t = {}", e.t);
    }
    let rot = nalgebra::Rotation3::from_scaled_axis(w * e.t);
    let expect = rot * r0;
    let got = e.pos[1] - e.pos[0];
    let angle_err = (expect.normalize().cross(&got.normalize())).norm();
    assert!(angle_err < 1e-4, "API lags the carrier by {angle_err:.3e} rad");
    // With full radii as lever arms (the trap) the pair slips at ω δ, the history spring loads
    // and the API's spin drifts by ≈ ω δ / R_API ≈ 6e-4 ω; with the contact point at R − δ/2
    // nothing slips.
    let spin_err = (e.omega[1] - w).norm() / w.norm();
    assert!(spin_err < 1e-4, "API spin {:?} vs {:?} (relative error {spin_err:.2e})", e.omega[1], w);
    assert!((e.omega[0] - w).norm() < 1e-4 * w.norm());
    let k_t = e.ca.tangential.stiffness(-e.gap_ca[1]);
    let f_t = k_t * e.carrier_api_history(1).norm();
    eprintln!("co-rotation: spin error {spin_err:.2e}, history spring {f_t:.3e} N");
    assert!(f_t < 1e-2 * c.params.friction * c.params.adhesion_force_n, "history spring loaded to {f_t:.3e} N");
}

#[test]
fn halving_dt_changes_neither_eta_nor_restitution() {
    let mut a = cfg(5.0, 45.0, 882);
    a.settings.readings_after_off_s = vec![];
    let mut b = a.clone();
    b.settings.dt_safety = 0.5 * a.settings.dt_safety;
    let (oa, ob) = (simulate(&a).unwrap(), simulate(&b).unwrap());
    assert!(oa.detached_fraction > 0.1, "η = {}", oa.detached_fraction);
    assert!(
        (oa.detached_fraction - ob.detached_fraction).abs() <= 1.5 / 882.0,
        "η {} vs {}",
        oa.detached_fraction,
        ob.detached_fraction
    );
    let (ea, eb) = (oa.restitution_normal.unwrap(), ob.restitution_normal.unwrap());
    assert!((ea - eb).abs() / eb < 0.005, "e_n {ea} vs {eb}");
    let (ta, tb) = (oa.restitution_tangential.unwrap(), ob.restitution_tangential.unwrap());
    assert!((ta - tb).abs() / tb < 0.005, "e_t {ta} vs {tb}");
    assert!(ob.steps > oa.steps * 19 / 10);
}

#[test]
fn same_seed_same_outcome_other_seed_other_lattice() {
    let c = cfg(8.0, 60.0, 300);
    let mut a = simulate(&c).unwrap();
    let mut b = simulate(&c).unwrap();
    a.wall_time_s = 0.0;
    b.wall_time_s = 0.0;
    assert_eq!(serde_json::to_string(&a).unwrap(), serde_json::to_string(&b).unwrap());
    let mut c2 = c.clone();
    c2.seed = 1;
    let mut d = simulate(&c2).unwrap();
    d.wall_time_s = 0.0;
    assert_ne!(serde_json::to_string(&a).unwrap(), serde_json::to_string(&d).unwrap());
}

#[test]
fn no_nan_at_50_m_s_and_spin_1e6() {
    for (angle, wy, wpar) in [(90.0, 1e6, 0.0), (30.0, -1e6, 1e6), (5.0, 0.0, -1e6)] {
        let mut c = cfg(50.0, angle, 300);
        c.spin_y_rad_s = wy;
        c.spin_par_rad_s = wpar;
        c.settings.readings_after_off_s = vec![];
        let o = simulate(&c).unwrap();
        for x in [o.detached_fraction, o.north_fraction, o.south_fraction, o.deposited_fraction] {
            assert!((0.0..=1.0).contains(&x), "fraction {x}");
        }
        assert!(o.carrier_velocity_m_s.iter().all(|v| v.is_finite()));
        assert!(!o.hit_time_cap);
        // 1e6 rad/s: the centrifugal pull m ω² R ≈ 4e-6 N is 17 F_c: the layer flies apart.
        assert!(o.detached_fraction > 0.9, "η = {} at spin 1e6", o.detached_fraction);
    }
}

#[test]
fn no_tunnelling_at_20_m_s_head_on() {
    let mut c = cfg(20.0, 90.0, 882);
    c.settings.readings_after_off_s = vec![];
    let o = simulate(&c).unwrap();
    let m = o.max_overlaps;
    assert!(m.api_wall < 1.0 && m.carrier_api < 1.0 && m.api_api < 1.0 && m.carrier_wall < 0.1, "{m:?}");
    // APIs squeezed between carrier and wall do reach large overlaps (DESIGN: ≈ 0.9 R_API).
    assert!(o.max_overlap_over_radius > 0.5, "{m:?}");
    let en = o.restitution_normal.unwrap();
    assert!(en > 0.0 && en <= 1.01, "the carrier rebounds: e_n = {en}");
}

#[test]
fn south_detaches_first_and_low_speed_releases_little() {
    let mut c = cfg(5.0, 90.0, 882);
    c.settings.readings_after_off_s = vec![];
    let o = simulate(&c).unwrap();
    assert!(
        o.south_fraction > 0.3 && o.north_fraction < 0.05,
        "5 m/s head-on: south {} north {}",
        o.south_fraction,
        o.north_fraction
    );
    let mut c1 = cfg(1.0, 5.0, 882);
    c1.settings.readings_after_off_s = vec![];
    let o1 = simulate(&c1).unwrap();
    assert!(o1.detached_fraction < 0.02, "1 m/s 5°: η = {}", o1.detached_fraction);
}

#[test]
fn sticky_wall_captures_and_releases_more() {
    let mut c = cfg(5.0, 45.0, 882);
    c.settings.readings_after_off_s = vec![];
    let elastic = simulate(&c).unwrap();
    c.wall = WallKind::Sticky;
    let sticky = simulate(&c).unwrap();
    assert!(sticky.counters.captured > 0);
    assert!(sticky.deposited_fraction > 0.0);
    assert!(
        sticky.detached_fraction >= elastic.detached_fraction,
        "sticky {} elastic {}",
        sticky.detached_fraction,
        elastic.detached_fraction
    );
    // Table 1's literal API–wall damping (γt = 6e20) stays stable with the implicit dampers.
    c.wall = WallKind::StickyDamping;
    let damp = simulate(&c).unwrap();
    assert!(damp.detached_fraction.is_finite() && damp.max_overlap_over_radius < 1.0);
}

#[test]
fn bad_configs_are_errors_not_panics() {
    let mut c = cfg(5.0, 45.0, 10);
    c.speed_m_s = -1.0;
    assert!(matches!(simulate(&c), Err(DemError::Config(_))));
    let mut c = cfg(5.0, 45.0, 10);
    c.angle_rad = f64::NAN;
    assert!(simulate(&c).unwrap_err().to_string().contains("angle"));
    let mut c = cfg(5.0, 45.0, 10);
    c.angle_rad = FRAC_PI_2 + 0.1;
    assert!(simulate(&c).is_err());
    let mut c = cfg(5.0, 45.0, 5000);
    c.api_count = Some(5000);
    assert!(simulate(&c).unwrap_err().to_string().contains("monolayer"));
    let mut c = cfg(5.0, 45.0, 10);
    c.params.carrier.mass_kg = 0.0;
    assert!(matches!(simulate(&c), Err(DemError::Params(_))));
    let mut c = cfg(5.0, 45.0, 10);
    c.settings.dt_safety = 0.0;
    assert!(simulate(&c).is_err());
}

#[test]
fn grazing_without_normal_speed_is_no_impact() {
    let c = cfg(5.0, 0.0, 100);
    let o = simulate(&c).unwrap();
    assert_eq!(o.detached_fraction, 0.0);
    assert!(o.restitution_normal.is_none());
    assert_eq!(o.t_off_s, Some(0.0));
    let _ = Vector3::<f64>::zeros();
}
