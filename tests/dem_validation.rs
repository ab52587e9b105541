//! Physics validation of the DEM engine (docs/design.md §3, issue 3): analytic Hertz impact, energy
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
    let d_eq = e.overlap_eq_m();
    assert!((d_eq - 1.445e-9).abs() < 0.01e-9, "Eq. 12 overlap {d_eq}");
    while e.time_s() < 10e-6 {
        e.step();
    }
    for i in 1..e.sphere_count() {
        let gap = e.carrier_api_gap(i);
        assert!((gap + d_eq).abs() < 1e-3 * d_eq, "API {i}: overlap {:.4e} vs Eq. 12 {:.4e}", -gap, d_eq);
        assert!((e.velocity(i) - e.velocity(0)).norm() < 1e-6, "API {i} moves relative to the carrier");
    }
}

/// Ramp an outward pull on one API to `frac` · F_c over 5 µs, hold 2 µs; is it still attached?
fn pulled_api_stays(frac: f64) -> bool {
    let mut c = cfg(0.0, 90.0, 1);
    c.settings.initial_gap_m = 1e-6;
    let mut e = Engine::new(&c).unwrap();
    let f_c = c.params.adhesion_force_n;
    let dir = (e.position(1) - e.position(0)).normalize();
    let (ramp, hold) = (5e-6, 2e-6);
    while e.time_s() < ramp + hold {
        let f = frac * f_c * (e.time_s() / ramp).min(1.0);
        e.set_external_force(1, dir * f);
        e.step();
    }
    e.carrier_api_gap(1) < e.ca_range_gap()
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
    let r0 = e.position(1) - e.position(0);
    let w = r0.cross(&Vector3::x()).normalize() * 1e5;
    let v0 = e.velocity(0);
    e.set_motion(0, v0, w);
    e.set_motion(1, v0 + w.cross(&r0), w);
    while e.time_s() < 10e-6 {
        e.step();
        assert!(e.carrier_api_gap(1) < 0.0, "contact lost at t = {}", e.time_s());
    }
    let rot = nalgebra::Rotation3::from_scaled_axis(w * e.time_s());
    let expect = rot * r0;
    let got = e.position(1) - e.position(0);
    let angle_err = (expect.normalize().cross(&got.normalize())).norm();
    assert!(angle_err < 1e-4, "API lags the carrier by {angle_err:.3e} rad");
    // With full radii as lever arms (the trap) the pair slips at ω δ, the history spring loads
    // and the API's spin drifts by ≈ ω δ / R_API ≈ 6e-4 ω; with the contact point at R − δ/2
    // nothing slips.
    let spin_err = (e.spin(1) - w).norm() / w.norm();
    assert!(spin_err < 1e-4, "API spin {:?} vs {:?} (relative error {spin_err:.2e})", e.spin(1), w);
    assert!((e.spin(0) - w).norm() < 1e-4 * w.norm());
    let k_t = e.laws().carrier_api.tangential.stiffness(-e.carrier_api_gap(1));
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
    for o in [&mut a, &mut b] {
        o.wall_time_s = 0.0;
        o.timers = Default::default();
    }
    assert_eq!(serde_json::to_string(&a).unwrap(), serde_json::to_string(&b).unwrap());
    let mut c2 = c.clone();
    c2.seed = 1;
    let mut d = simulate(&c2).unwrap();
    d.wall_time_s = 0.0;
    d.timers = Default::default();
    assert_ne!(serde_json::to_string(&a).unwrap(), serde_json::to_string(&d).unwrap());
}

/// The three 50 m/s, 1e6 rad/s impacts (here and in the momentum tests below): (angle°, w_y, w_par).
const FAST_SPINNING: [(f64, f64, f64); 3] = [(90.0, 1e6, 0.0), (30.0, -1e6, 1e6), (5.0, 0.0, -1e6)];

#[test]
fn no_nan_at_50_m_s_and_spin_1e6() {
    for (angle, wy, wpar) in FAST_SPINNING {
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

/// Total linear momentum Σ m v of carrier and APIs [kg m/s].
fn momentum(e: &Engine) -> Vector3<f64> {
    (0..e.sphere_count()).map(|i| e.velocity(i) * e.mass(i)).sum()
}

/// Total angular momentum about the centre of mass, Σ m (x − X) × (v − V) + I ω [kg m²/s].
fn angular_momentum_about_cm(e: &Engine) -> Vector3<f64> {
    let m: f64 = (0..e.sphere_count()).map(|i| e.mass(i)).sum();
    let x_cm: Vector3<f64> = (0..e.sphere_count()).map(|i| e.position(i) * e.mass(i)).sum::<Vector3<f64>>() / m;
    let v_cm = momentum(e) / m;
    (0..e.sphere_count())
        .map(|i| (e.position(i) - x_cm).cross(&(e.velocity(i) - v_cm)) * e.mass(i) + e.spin(i) * e.inertia(i))
        .sum()
}

/// Undamped and frictionless (γn = γt = 0, μ = 0; adhesion kept, it is internal): the wall's
/// only force is along its normal z, applied on the line through each sphere's centre, and every
/// carrier–API and API–API force is an equal and opposite pair. So through the whole impact —
/// wall contact, APIs flung off at 1e6 rad/s and hitting the wall at up to 100 m/s — the total
/// wall-parallel momentum (p_x, p_y) and the angular momentum about the vertical axis through the
/// centre of mass (L_z) are conserved; only p_z and L_x, L_y change. Tolerance: 1e-12 of the
/// natural scales |p| and |p| R_c + I_c |ω| (rounding gives < 1e-14, docs/robustness.md); with the
/// default μ = 0.3 the wall's friction moves (p_x, p_y) by 2e-3 to 0.4 |p| and the check fails.
#[test]
fn undamped_frictionless_50_m_s_impact_conserves_wall_parallel_momentum() {
    for (angle, wy, wpar) in FAST_SPINNING {
        let mut c = cfg(50.0, angle, 300);
        c.spin_y_rad_s = wy;
        c.spin_par_rad_s = wpar;
        c.params.damping.normal = 0.0;
        c.params.damping.tangential = 0.0;
        c.params.friction = 0.0;
        let mut e = Engine::new(&c).unwrap();
        let p0 = momentum(&e);
        let l0 = angular_momentum_about_cm(&e);
        let p_scale = p0.norm();
        let l_scale = p_scale * e.radius(0) + e.inertia(0) * e.spin(0).norm();
        let (mut dp, mut dl) = (0.0_f64, 0.0_f64);
        let mut end: Option<f64> = None;
        let mut touched = false;
        while end.map_or(true, |t| e.time_s() < t) {
            e.step();
            touched |= e.flags().any_on_wall;
            if touched && end.is_none() && e.impact_over() {
                end = Some(e.time_s() + c.settings.settle_s);
            }
            let (p, l) = (momentum(&e), angular_momentum_about_cm(&e));
            dp = dp.max((p.x - p0.x).abs()).max((p.y - p0.y).abs());
            dl = dl.max((l.z - l0.z).abs());
            assert!(e.time_s() < c.settings.max_time_s, "{angle}°: no t_off within the time cap");
        }
        let p = momentum(&e);
        eprintln!(
            "frictionless 50 m/s {angle}° w_y {wy:e} w_par {wpar:e}: {} steps, max |Δp_x|, |Δp_y| = {:.1e} |p|, \
             max |ΔL_z| = {:.1e} L_scale; p_z {:.3e} -> {:.3e}",
            e.counters().steps,
            dp / p_scale,
            dl / l_scale,
            p0.z,
            p.z
        );
        assert!(
            p.z > 0.5 * p0.z.abs(),
            "{angle}°: the wall must have turned the momentum round: p_z {} -> {}",
            p0.z,
            p.z
        );
        assert!(dp <= 1e-12 * p_scale, "{angle}°: wall-parallel momentum drifted by {:.3e} |p|", dp / p_scale);
        assert!(dl <= 1e-12 * l_scale, "{angle}°: L_z drifted by {:.3e} of its scale", dl / l_scale);
    }
}

/// Free flight of the full table1 agglomerate (882 APIs, μ = 0.3, Table 1 damping, adhesion),
/// started 2.5 µs × speed above the wall and followed until the first sphere touches the wall
/// (or 2 µs): every force and torque is internal (carrier–API and API–API contacts, their
/// friction, damping and adhesion, rolling resistance in one case), so the total momentum and
/// the total angular momentum about the centre of mass, spins included, are conserved to
/// rounding — while at 1e6 rad/s the layer flies apart, and at 1e5 rad/s the off-equator APIs
/// roll, friction handing angular momentum between carrier and APIs. For the torques this holds
/// because friction acts at the common contact point at R − δ/2 from each centre: the lever arms
/// add up to the centre distance, so the moment (x_i − x_j) × f_t of the force pair and the
/// torque pair −(a_i + a_j) n × f_t cancel exactly. Full radii as lever arms would leave
/// −δ n × f_t per contact (docs/robustness.md shows that failing). Tolerance 1e-12 of |P| and of
/// |L| (rounding gives < 1e-14).
#[test]
fn free_flight_at_high_spin_conserves_momentum_and_angular_momentum() {
    // (speed, angle°, w_y, w_par, rolling resistance): the three 1e6 rad/s impacts, the third with
    // rolling resistance, and the paper's largest spin, 1e5 rad/s, where the layer stays on.
    let mut runs: Vec<(f64, f64, f64, f64, f64)> =
        FAST_SPINNING.iter().map(|&(a, wy, wp)| (50.0, a, wy, wp, 0.0)).collect();
    runs[2].4 = 0.05;
    runs.push((20.0, 90.0, 1e5, 0.0, 0.0));
    for (speed, angle, wy, wpar, mu_r) in runs {
        let mut c = cfg(speed, angle, 882);
        c.spin_y_rad_s = wy;
        c.spin_par_rad_s = wpar;
        c.settings.rolling_resistance = mu_r;
        c.settings.initial_gap_m = 2.5e-6 * speed;
        let mut e = Engine::new(&c).unwrap();
        let (p0, l0) = (momentum(&e), angular_momentum_about_cm(&e));
        let (pc0, lc0) = (e.velocity(0) * e.mass(0), e.spin(0) * e.inertia(0));
        let (mut dp, mut dl) = (0.0_f64, 0.0_f64);
        let (mut moved_p, mut moved_l) = (0.0_f64, 0.0_f64);
        while e.time_s() < 2e-6 {
            e.step();
            if e.flags().any_on_wall {
                break;
            }
            dp = dp.max((momentum(&e) - p0).norm());
            dl = dl.max((angular_momentum_about_cm(&e) - l0).norm());
            moved_p = moved_p.max((e.velocity(0) * e.mass(0) - pc0).norm());
            moved_l = moved_l.max((e.spin(0) * e.inertia(0) - lc0).norm());
        }
        let attached = (1..e.sphere_count()).filter(|&i| e.carrier_api_gap(i) < e.ca_range_gap()).count();
        eprintln!(
            "free flight {speed} m/s {angle}° w_y {wy:e} w_par {wpar:e} mu_r {mu_r}: {:.3} µs, {} steps, {attached} of 882 APIs still \
             within range; max |ΔP| = {:.1e} |P|, max |ΔL| = {:.1e} |L|; carrier's own momentum moved by {:.1e} |P|, \
             its spin angular momentum by {:.1e} |L|",
            1e6 * e.time_s(),
            e.counters().steps,
            dp / p0.norm(),
            dl / l0.norm(),
            moved_p / p0.norm(),
            moved_l / l0.norm()
        );
        assert!(e.time_s() > 0.1e-6, "{angle}°: free flight too short to test anything");
        assert!(moved_l > 1e-9 * l0.norm(), "{angle}°: no angular momentum exchanged: the test would be vacuous");
        assert!(dp <= 1e-12 * p0.norm(), "{angle}°: momentum drifted by {:.3e} |P|", dp / p0.norm());
        assert!(dl <= 1e-12 * l0.norm(), "{angle}°: angular momentum drifted by {:.3e} |L|", dl / l0.norm());
    }
}

#[test]
fn no_tunnelling_at_20_m_s_head_on() {
    let mut c = cfg(20.0, 90.0, 882);
    c.settings.readings_after_off_s = vec![];
    let o = simulate(&c).unwrap();
    let m = o.max_overlaps;
    assert!(m.api_wall < 1.0 && m.carrier_api < 1.0 && m.api_api < 1.0 && m.carrier_wall < 0.1, "{m:?}");
    // APIs squeezed between carrier and wall do reach large overlaps (docs/design.md §3.9: ≈ 0.9 R_API).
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
