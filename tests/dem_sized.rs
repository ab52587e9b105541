//! A carrier of another size in the DEM (docs/design.md §8): the bare carrier's Hertz impact
//! against the analytic contact time, and the API count a sized run reports.

use wallimpact::dem::{simulate, ImpactConfig};
use wallimpact::params::ParamSet;
use wallimpact::physics::mixing;

/// Hertz: t = 2.87 (m² / (R E*² v))^(1/5) for a sphere on a flat wall, with the sized mass
/// (∝ d³) and radius; e_n = 1 without damping.
#[test]
fn bare_sized_carrier_head_on_matches_hertz() {
    for d_um in [60.0, 200.0] {
        let p = ParamSet::table1().with_carrier_diameter(d_um * 1e-6).unwrap();
        for speed in [1.0, 20.0] {
            let mut c = ImpactConfig::new(p.clone(), speed, std::f64::consts::FRAC_PI_2);
            c.api_count = Some(0);
            c.params.damping.normal = 0.0;
            c.params.damping.tangential = 0.0;
            c.params.friction = 0.0;
            c.settings.dt_safety = 0.25;
            let o = simulate(&c).unwrap();
            let r = d_um * 0.5e-6;
            let m = 1.31e-9 * (d_um / 100.0f64).powi(3);
            let e = mixing::effective_youngs_modulus(&c.params.carrier, &c.params.wall);
            let t_hertz = 2.87 * (m * m / (r * e * e * speed)).powf(0.2);
            let rel = (o.contact_duration_s - t_hertz).abs() / t_hertz;
            assert!(
                rel < 0.02,
                "{d_um} µm, {speed} m/s: contact {:.4e} s vs Hertz {t_hertz:.4e} s",
                o.contact_duration_s
            );
            let en = o.restitution_normal.unwrap();
            assert!((en - 1.0).abs() < 0.01, "{d_um} µm, {speed} m/s: e_n = {en}");
        }
    }
}

#[test]
fn sized_run_reports_its_api_count() {
    let p = ParamSet::table1().with_carrier_diameter(60e-6).unwrap();
    let o = simulate(&ImpactConfig::new(p, 5.0, 45f64.to_radians())).unwrap();
    assert_eq!(o.api_count, 338);
    assert!(o.detached_fraction > 0.0 && o.detached_fraction < 1.0, "η = {}", o.detached_fraction);
}
