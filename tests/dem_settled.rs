//! The settled end, sleeping and retired APIs, and the free-flight step (docs/dem.md "The
//! settled end"): a settled run stops before its cap and its η no longer moves; sleeping and
//! retiring do their work (counters) without changing what the impact releases beyond the
//! lattice-orientation scale; the settings say what they did.

use wallimpact::dem::{self, DemSettings, ImpactConfig, ReadingRule, SettledRule, WallKind};
use wallimpact::params::ParamSet;

fn settled(speed: f64, angle_deg: f64, mu_r: f64) -> ImpactConfig {
    let mut cfg = ImpactConfig::new(ParamSet::table1(), speed, angle_deg.to_radians());
    cfg.wall = WallKind::Elastic;
    cfg.seed = 1;
    cfg.settings.rolling_resistance = mu_r;
    cfg.settings.reading = ReadingRule::Settled(SettledRule::default());
    cfg.settings.readings_after_off_s = vec![2e-6];
    cfg.settings.max_time_s = 300e-6;
    cfg
}

/// 10 m/s at 45° with μ_r = 0.03: the layer settles before the cap, η 30 µs later is the same
/// to within 1 % of the load, the cascade released more than the t_off + 2 µs reading saw,
/// detached APIs retired and quiet ones slept.
#[test]
fn a_settled_run_stops_before_the_cap_and_its_eta_stays() {
    let mut cfg = settled(10.0, 45.0, 0.03);
    cfg.settings.run_after_settled_s = 30e-6;
    let o = dem::simulate(&cfg).unwrap();
    assert!(!o.hit_time_cap, "{o:?}");
    let (ts, to) = (o.settled_at_s.expect("settled"), o.t_off_s.unwrap());
    assert!(ts - to >= SettledRule::default().window_s, "settled {:.2} µs after t_off", (ts - to) * 1e6);
    assert_eq!(o.read_at_s, ts);
    let after = o.after_settled.expect("a reading after the settled end");
    assert!((after.time_s - ts - 30e-6).abs() < 2.0 * o.step_rule.free_dt_s);
    assert!((after.detached_fraction - o.detached_fraction).abs() <= 0.01, "{after:?} vs {}", o.detached_fraction);
    let early = o.readings[0].detached_fraction;
    assert!(o.detached_fraction > early + 0.1, "the cascade: {early} at t_off + 2 µs, {} settled", o.detached_fraction);
    assert!(o.counters.retired > 0 && o.counters.sleeps > 0, "{:?}", o.counters);
    assert!(o.counters.free_flight_steps > 0);
}

/// Sleeping, retiring and the free-flight step change the cost, and what the impact releases
/// by no more than 2 % of the load at these impacts (a chaotic cascade: the same order as the
/// lattice orientation's spread, docs/dem.md), at a fraction of the steps and contact work.
#[test]
fn sleeping_and_the_free_flight_step_keep_eta_and_cut_the_work() {
    // 10 m/s, 10° is where a too-loose retire rule once showed (−0.07: retired APIs were hit
    // by attached ones turning with the carrier).
    for (v, a) in [(1.0, 45.0), (5.0, 90.0), (10.0, 10.0)] {
        let fast = settled(v, a, 0.03);
        let mut slow = fast.clone();
        slow.settings.sleep = false;
        slow.settings.free_flight_step = false;
        let (of, os) = (dem::simulate(&fast).unwrap(), dem::simulate(&slow).unwrap());
        assert!(!of.hit_time_cap && !os.hit_time_cap, "{v} m/s {a}°");
        let d = (of.detached_fraction - os.detached_fraction).abs();
        assert!(d <= 0.02, "{v} m/s {a}°: η {} with sleeping, {} without", of.detached_fraction, os.detached_fraction);
        assert_eq!(os.counters.sleeps + os.counters.free_flight_steps, 0);
        assert!(
            of.counters.carrier_api_evaluated < os.counters.carrier_api_evaluated,
            "{v} m/s {a}°: no contact work saved"
        );
        assert!(of.step_rule.free_dt_s > of.step_rule.dt_s, "{:?}", of.step_rule);
    }
}

/// Without a rolling resistance the cascade does not end: the run reaches its cap, says so, and
/// reads η there.
#[test]
fn an_unending_cascade_reaches_the_cap_and_says_so() {
    let mut cfg = settled(10.0, 45.0, 0.0);
    cfg.settings.max_time_s = 30e-6;
    let o = dem::simulate(&cfg).unwrap();
    assert!(o.hit_time_cap && o.settled_at_s.is_none(), "{o:?}");
    assert!(o.simulated_time_s >= 30e-6);
    // Read at the cap, not at the extra reading t_off + 2 µs (= the default `settle_s`: once
    // taken for the main one).
    assert_eq!(o.read_at_s, o.simulated_time_s);
    let early = o.readings[0].detached_fraction;
    assert!(o.detached_fraction > early + 0.1, "η {} at the cap, {early} at t_off + 2 µs", o.detached_fraction);
}

/// The settled reading is recorded in the serialised settings (a table's `dem_settings`); the
/// fixed reading, sleeping and the free-flight step (the defaults) leave no trace, so the
/// settings of older tables read back as they were written.
#[test]
fn the_reading_rule_is_recorded_and_round_trips() {
    let cfg = settled(1.0, 45.0, 0.01);
    let json = serde_json::to_value(&cfg.settings).unwrap();
    assert_eq!(json["reading"]["rule"], "settled", "{json}");
    assert_eq!(json["reading"]["window_s"], 5e-6);
    let back: DemSettings = serde_json::from_value(json).unwrap();
    assert_eq!(back, cfg.settings);
    let plain = serde_json::to_string(&DemSettings::default()).unwrap();
    for key in ["reading", "sleep", "free_flight_step", "run_after_settled_s"] {
        assert!(!plain.contains(&format!("\"{key}\"")), "{key} in {plain}");
    }
    let mut bad = cfg.clone();
    bad.settings.reading = ReadingRule::Settled(SettledRule { window_s: f64::NAN, ..SettledRule::default() });
    let e = dem::simulate(&bad).unwrap_err().to_string();
    assert!(e.contains("window_s"), "{e}");
}

/// A retired API is where its straight path puts it. tong2015 at 14 m/s, 60°, w_y = −1e4 sheds
/// every API by t_off + 10 µs; none can come back (the retired ones are beyond reach and moving
/// away), so η stays 1. Engine 2 stored an API retired while the others drifted lazily as if it
/// had been retired when the lazy drift began: it was shown ahead of itself, and 20 such
/// phantoms, passed through by the carrier, counted as attached again (η 0.917 at 20 µs).
#[test]
fn retired_apis_stay_where_their_paths_put_them() {
    let mut cfg = ImpactConfig::new(ParamSet::tong2015(), 14.0, 60f64.to_radians());
    cfg.wall = WallKind::Elastic;
    cfg.spin_y_rad_s = -1e4;
    cfg.seed = 1;
    cfg.settings.rolling_resistance = 0.01;
    cfg.settings.readings_after_off_s = vec![10e-6, 15e-6, 20e-6, 25e-6, 30e-6, 40e-6];
    cfg.settings.max_time_s = 100e-6;
    let o = dem::simulate(&cfg).unwrap();
    assert!(o.counters.retired > 0, "{:?}", o.counters);
    let etas: Vec<f64> = o.readings.iter().map(|r| r.detached_fraction).collect();
    assert_eq!(etas[0], 1.0, "every API shed by t_off + 10 µs: {etas:?}");
    assert!(etas.iter().all(|&e| e == 1.0), "a shed API counted as attached again: {etas:?}");
}
