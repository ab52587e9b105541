//! The closed form's limits and properties (docs/design.md §4), through the Rust API.

use proptest::prelude::*;
use std::f64::consts::FRAC_PI_2;
use wallimpact::model::closed_form::ClosedForm;
use wallimpact::model::{DetachmentModel, Impact, MAX_SPEED_M_S};
use wallimpact::params::ParamSet;

fn models() -> Vec<ClosedForm> {
    vec![ClosedForm::table1(), ClosedForm::new(ParamSet::tong2015()).unwrap()]
}

#[test]
fn eq12_overlap_table1() {
    let d = ClosedForm::table1().overlap_m();
    assert!((d - 1.445e-9).abs() < 0.002e-9, "{d}");
}

#[test]
fn in_unit_interval_over_the_whole_range() {
    for m in models() {
        let mut v = 1e-9;
        while v <= 1e4 {
            for k in 0..=90 {
                let th = k as f64 * FRAC_PI_2 / 90.0;
                let d = m.detachment(v, th);
                assert!((0.0..=1.0).contains(&d.fraction), "v={v} th={th} {d:?}");
                assert!((0.0..=0.5).contains(&d.north) && (0.0..=0.5).contains(&d.south));
                assert_eq!(d.fraction, d.north + d.south);
            }
            v *= 1.07;
        }
    }
}

#[test]
fn monotone_in_speed_and_angle() {
    for m in models() {
        for k in 0..=180 {
            let th = k as f64 * FRAC_PI_2 / 180.0;
            let mut prev = 0.0;
            let mut v = 1e-3;
            while v <= 1e4 {
                let e = m.detachment(v, th).fraction;
                assert!(e >= prev, "not monotone in v at th={th} v={v}: {e} < {prev}");
                prev = e;
                v *= 1.01;
            }
        }
        for &v in &[0.5, 1.0, 3.0, 7.0, 20.0, 100.0] {
            let mut prev = 0.0;
            for k in 0..=2000 {
                let th = k as f64 * FRAC_PI_2 / 2000.0;
                let e = m.detachment(v, th).fraction;
                assert!(e >= prev, "not monotone in angle at v={v} th={th}");
                prev = e;
            }
        }
    }
}

#[test]
fn grazing_and_rest_give_zero_and_south_leads() {
    for m in models() {
        assert_eq!(m.detachment(50.0, 0.0).fraction, 0.0);
        assert_eq!(m.detachment(0.0, FRAC_PI_2).fraction, 0.0);
        // the south hemisphere detaches first (paper Fig. 14)
        for &v in &[0.5, 1.0, 2.0, 5.0, 20.0] {
            let d = m.detachment(v, FRAC_PI_2);
            assert!(d.south >= d.north, "{v}: {d:?}");
        }
    }
}

#[test]
fn spin_is_ignored() {
    let m = ClosedForm::table1();
    let a = m.evaluate(&Impact { speed_m_s: 5.0, angle_rad: 0.7, spin_y_rad_s: 0.0 });
    let b = m.evaluate(&Impact { speed_m_s: 5.0, angle_rad: 0.7, spin_y_rad_s: 1e5 });
    assert_eq!(a, b);
    assert!(!a.clamped);
}

fn any_f64() -> impl Strategy<Value = f64> {
    prop_oneof![
        any::<f64>(),
        Just(0.0),
        Just(-0.0),
        Just(f64::MIN_POSITIVE),
        Just(5e-324),
        Just(f64::MAX),
        Just(f64::NAN),
        Just(f64::INFINITY),
        Just(MAX_SPEED_M_S),
        Just(FRAC_PI_2),
        Just(FRAC_PI_2 + 1e-15),
        (-1e-300..1e-300f64),
        (0.0..60.0f64),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 20000, ..ProptestConfig::default() })]

    /// Any input: either refused by validation, or answered in [0, 1] (never NaN).
    #[test]
    fn any_input_is_refused_or_in_range(v in any_f64(), th in any_f64(), w in any_f64()) {
        let impact = Impact { speed_m_s: v, angle_rad: th, spin_y_rad_s: w };
        if impact.validate().is_ok() {
            for m in models() {
                let e = m.evaluate(&impact).detachment;
                prop_assert!(e.fraction >= 0.0 && e.fraction <= 1.0, "{impact:?} -> {e:?}");
            }
        } else {
            prop_assert!(!(v.is_finite() && (0.0..=MAX_SPEED_M_S).contains(&v) && (0.0..=FRAC_PI_2).contains(&th) && w.is_finite() && w.abs() <= 1e12));
        }
    }

    /// Monotone in v and θ for random pairs of valid impacts.
    #[test]
    fn monotone_pairs(v1 in 0.0..1e3f64, v2 in 0.0..1e3f64, t1 in 0.0..FRAC_PI_2, t2 in 0.0..FRAC_PI_2) {
        let m = ClosedForm::table1();
        let (vl, vh) = if v1 <= v2 { (v1, v2) } else { (v2, v1) };
        let (tl, th) = if t1 <= t2 { (t1, t2) } else { (t2, t1) };
        prop_assert!(m.detachment(vl, tl).fraction <= m.detachment(vh, th).fraction);
    }
}
