//! Coverage thinning and re-impacting an outcome (issue #7 part 2, docs/dem.md "Coverage and
//! repeated impacts"). Every check states the physics or the bookkeeping it rests on.

use nalgebra::{UnitQuaternion, Vector3};
use wallimpact::dem::{
    repeat_impacts, scene, simulate, simulate_agglomerate, Agglomerate, DemError, Engine, ImpactConfig, Outcome,
    RepeatOptions, WallKind,
};
use wallimpact::params::ParamSet;
use wallimpact::physics::mixing;

type V3 = Vector3<f64>;

fn cfg(speed: f64, angle_deg: f64) -> ImpactConfig {
    let mut c = ImpactConfig::new(ParamSet::table1(), speed, angle_deg.to_radians());
    // Only the main reading (t_off + 2 µs): each impact stops there.
    c.settings.readings_after_off_s = vec![];
    c
}

/// The outcome as JSON without the one field that differs between identical runs.
fn comparable(o: &Outcome) -> serde_json::Value {
    let mut v = serde_json::to_value(o).unwrap();
    let m = v.as_object_mut().unwrap();
    m.remove("wall_time_s");
    m.remove("timers");
    v
}

fn fractions(o: &Outcome) -> Vec<f64> {
    let mut f = vec![o.detached_fraction, o.north_fraction, o.south_fraction, o.deposited_fraction];
    for r in &o.readings {
        f.extend([r.detached_fraction, r.north_fraction, r.south_fraction, r.deposited_fraction]);
    }
    f
}

#[test]
fn thinning_keeps_round_c_n_in_lattice_order_seeded() {
    let n = 882usize;
    for c in [0.0, 0.001, 0.3, 0.5, 0.77, 0.9995, 1.0] {
        let mut k = cfg(10.0, 45.0);
        k.coverage = c;
        k.seed = 5;
        let want = (c * n as f64).round() as usize;
        let a = Agglomerate::fresh(&k).unwrap();
        assert_eq!(a.api_count(), want, "coverage {c}");
        assert_eq!(a.initial_api_count as usize, want);
        assert!(a.lattice_index.windows(2).all(|w| w[0] < w[1]), "kept APIs stay in lattice order");
        assert!(a.lattice_index.iter().all(|&i| (i as usize) < n));
        let e = Engine::new(&k).unwrap();
        assert_eq!(e.api_count(), want, "the engine simulates the kept APIs");
        assert_eq!(e.api_ids(), &a.lattice_index[..]);
    }
    // The kept APIs are the full lattice's own spheres (same rotation, same Eq. 12 seat), not a
    // new lattice of fewer points: positions relative to the carrier agree with the full scene's
    // at the kept indices to rounding (the carrier centre moves with the lowest kept sphere).
    let full = Engine::new(&cfg(10.0, 45.0)).unwrap();
    let mut k = cfg(10.0, 45.0);
    k.coverage = 0.4;
    let thin = Engine::new(&k).unwrap();
    for (slot, &id) in thin.api_ids().iter().enumerate() {
        let a = thin.position(slot + 1) - thin.position(0);
        let b = full.position(id as usize + 1) - full.position(0);
        assert!((a - b).norm() < 1e-15, "API {id}: {a:?} vs {b:?}");
    }
    // Deterministic per seed, different between seeds.
    let ids = |seed: u64| {
        let mut k = cfg(10.0, 45.0);
        k.coverage = 0.5;
        k.seed = seed;
        Agglomerate::fresh(&k).unwrap().lattice_index
    };
    assert_eq!(ids(3), ids(3));
    assert_ne!(ids(3), ids(4));
    // An explicit API count is the full lattice that coverage thins.
    let mut k = cfg(10.0, 45.0);
    k.api_count = Some(400);
    k.coverage = 0.25;
    assert_eq!(Engine::new(&k).unwrap().api_count(), 100);
    // Uniform thinning: every lattice site is kept with probability c. Over 40 seeds at c = 0.5
    // the southern half of the lattice (sites n/2..n have z < 0 before rotation) holds half the
    // kept APIs: 40 · 441 = 17 640 picks, binomial σ ≈ 66, so ±400 is a > 6σ bound.
    let south: usize = (0..40u64).map(|s| ids(s).iter().filter(|&&i| i as usize >= n / 2).count()).sum();
    assert!((south as i64 - 40 * 441 / 2).abs() < 400, "southern picks {south} of {}", 40 * 441);
}

#[test]
fn coverage_one_is_the_default_engine_bit_for_bit() {
    // The shipped tables are re-simulated to 1e-12 by tests/shipped_tables.rs with the default
    // coverage; here: coverage 1 (and any coverage that rounds to N) draws no random number and
    // builds the same scene, and simulate_agglomerate(cfg, None) is simulate(cfg).
    let base = cfg(10.0, 45.0);
    assert_eq!(base.coverage, 1.0, "default");
    let json = serde_json::to_string(&base).unwrap();
    assert!(!json.contains("coverage"), "a full-coverage config serialises as before");
    let back: ImpactConfig = serde_json::from_str(&json).unwrap();
    assert_eq!(back, base, "configs written before coverage existed read as coverage 1");
    assert_eq!(scene::thinned_indices(882, 882, 9), (0..882).collect::<Vec<u32>>());

    let o = simulate(&base).unwrap();
    let mut near = base.clone();
    near.coverage = 1.0 - 0.4 / 882.0; // round(c · 882) = 882
    assert_eq!(comparable(&simulate(&near).unwrap()), comparable(&o));
    let (oa, agg) = simulate_agglomerate(&base, None).unwrap();
    assert_eq!(comparable(&oa), comparable(&o));
    assert_eq!(agg.api_count() as u32, o.api_count - o.detached_count);
}

#[test]
fn coverage_zero_is_a_bare_carrier_with_eta_zero() {
    let mut c = cfg(10.0, 45.0);
    c.coverage = 0.0;
    c.settings.readings_after_off_s = vec![0.0, 1e-6, 2e-6, 5e-6];
    let o = simulate(&c).unwrap();
    assert_eq!(o.api_count, 0);
    assert_eq!((o.detached_count, o.deposited_count), (0, 0));
    // η of nothing is defined as 0: no 0/0 anywhere in the fractions.
    assert!(fractions(&o).iter().all(|&f| f == 0.0), "{:?}", fractions(&o));
    assert!(o.restitution_normal.unwrap().is_finite() && o.restitution_tangential.unwrap().is_finite());
    // The same scene as an explicit count of 0: bit for bit.
    let mut zero = c.clone();
    zero.coverage = 1.0;
    zero.api_count = Some(0);
    assert_eq!(comparable(&simulate(&zero).unwrap()), comparable(&o));
    // A bare carrier re-impacted stays bare and keeps η = 0.
    let (_, agg) = simulate_agglomerate(&c, None).unwrap();
    assert_eq!(agg.api_count(), 0);
    let (o2, agg2) = simulate_agglomerate(&c, Some(&agg)).unwrap();
    assert_eq!(o2.api_count, 0);
    assert!(fractions(&o2).iter().all(|&f| f == 0.0));
    assert_eq!((agg2.impacts, agg2.initial_api_count), (2, 0));
    let series = repeat_impacts(&c, &RepeatOptions { impacts: 2, reorient: true }, &mut |_| {}).unwrap();
    assert!(series.iter().all(|r| r.remaining_fraction.is_none() && r.coverage == 0.0 && r.detached_fraction == 0.0));
}

#[test]
fn coverage_out_of_range_is_refused() {
    for bad in [-0.01, 1.01, f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let mut c = cfg(10.0, 45.0);
        c.coverage = bad;
        match simulate(&c) {
            Err(DemError::Config(m)) => assert!(m.contains("coverage"), "{m}"),
            other => panic!("coverage {bad}: {other:?}"),
        }
        assert!(Agglomerate::fresh(&c).is_err());
    }
}

/// Largest distance between an agglomerate's APIs and the same lattice sites of another one
/// (body frame) [m].
fn max_body_shift(a: &Agglomerate, b: &Agglomerate) -> f64 {
    let mut worst = 0.0_f64;
    for (k, id) in a.lattice_index.iter().enumerate() {
        let j = b.lattice_index.binary_search(id).expect("same site");
        worst = worst.max((V3::from(a.apis_m[k]) - V3::from(b.apis_m[j])).norm());
    }
    worst
}

#[test]
fn soft_impact_keeps_every_api_and_reimpacts_like_a_fresh_lattice() {
    // 0.1 m/s head-on: the carrier's peak deceleration is far below F_c / m_API ≈ 3e6 m/s² (it
    // stays below it even at 1 m/s, docs/design.md §3.9), so no API is pulled off. (At 0.2 m/s one API of
    // 882 already leaves for seeds 1 and 2, so 0.1 m/s is the soft case.)
    let soft = cfg(0.1, 90.0);
    let fresh = Agglomerate::fresh(&soft).unwrap();
    let (o, after) = simulate_agglomerate(&soft, None).unwrap();
    assert_eq!(o.detached_count, 0, "η = {}", o.detached_fraction);
    assert_eq!(after.api_count(), 882);
    assert_eq!(after.lattice_index, (0..882).collect::<Vec<u32>>());
    assert_eq!((after.impacts, after.initial_api_count), (1, 882));
    // The lattice survives in the body frame. Not frozen: the carrier's deceleration (~2v / t_c
    // ≈ 5e4 m/s²) loads every API tangentially where the surface is vertical, and an API with
    // no rolling resistance rolls under any tangential load (friction, far from its μ f_n cap,
    // only makes it roll instead of slide). So the APIs near the equator roll south and back,
    // and are still rolling at the reading (0.65 µm off their site for seed 0, 0.26 R_API). The
    // lattice gap between API surfaces is ≈ 1.3 µm (882 sites on a 52.5 µm sphere: 6.3 µm
    // apart): half a radius is the bound under which no API reached a neighbour.
    let shift = max_body_shift(&after, &fresh);
    println!("soft impact: largest body-frame move of an API {shift:.3e} m");
    assert!(shift < 0.5 * soft.params.api.radius_m(), "{shift:.3e} m");
    // Head-on without spin: the wall exerts no torque; only the friction of the rolling APIs
    // (angular momentum exchanged with the layer, not symmetric on a finite lattice) turns the
    // carrier: ≈ 190 rad/s at the reading, 8e-4 rad by then for seed 0. 0.01 rad moves a site
    // by 0.5 µm, below the lattice gap: "the same orientation" for the re-impact below.
    let turned = fresh.rotation().unwrap().angle_to(&after.rotation().unwrap());
    assert!(turned < 1e-2, "carrier turned by {turned:.3e} rad");

    // Re-impact at 10 m/s 45°. Without reorientation the re-seated agglomerate is the fresh
    // seed-0 lattice in the same orientation, moved by < 0.05 R_API: the same impact up to that
    // perturbation, which changes η by a few APIs at most (halving dt, a comparable perturbation
    // of the trajectories, moves η by ≤ 2 APIs, docs/dem.md).
    let hard = cfg(10.0, 45.0);
    let eta_fresh = |seed: u64| {
        let mut c = hard.clone();
        c.seed = seed;
        simulate(&c).unwrap().detached_fraction
    };
    let e1 = eta_fresh(0);
    let (same, _) = simulate_agglomerate(&hard, Some(&after)).unwrap();
    println!("10 m/s 45°: fresh seed 0 η {e1:.4}, re-impact kept orientation {:.4}", same.detached_fraction);
    assert!((same.detached_fraction - e1).abs() <= 4.0 / 882.0, "{} vs {e1}", same.detached_fraction);
    let r = same.reseat.unwrap();
    assert_eq!(r.bonded_pairs, 0, "an intact lattice has no API–API contacts");
    assert!(r.max_reseat_shift_m < 0.05 * hard.params.api.radius_m());

    // With a tumble the re-impact is the intact lattice in another random orientation: η within
    // the orientation spread of fresh lattices (docs/design.md §3.9: ≤ 0.03 over orientations; the shipped
    // table1-elastic table's largest two-seed spread is 0.047).
    let fresh_mean = (e1 + eta_fresh(1) + eta_fresh(2)) / 3.0;
    for seed in [11u64, 12] {
        let mut t = after.clone();
        t.tumble(seed).unwrap();
        let (o, _) = simulate_agglomerate(&hard, Some(&t)).unwrap();
        println!("tumbled re-impact (seed {seed}) η {:.4}, fresh mean {fresh_mean:.4}", o.detached_fraction);
        assert!((o.detached_fraction - fresh_mean).abs() < 0.04, "{} vs {fresh_mean}", o.detached_fraction);
    }
}

#[test]
fn carrier_orientation_is_tracked_into_the_body_frame() {
    // No wall contact (speed 0: the impact is over at t = 0 and the reading is at 2 µs) and a spin
    // of 1e5 rad/s about y: the carrier turns by ω · t_read = 0.2 rad. Centrifugal pull on an API,
    // m ω² (R_c + R_API) = 4.4e-8 N, is well below F_c = 2.58e-7 N: all stay. In the body frame
    // the APIs must be where they started but for one physical drift: off the spin equator the
    // centripetal force has a component along the surface, ≤ ½ m ω² r = 2.2e-8 N, which makes an
    // API roll (docs/dem.md, physics note) at ≤ 5/7 · 2.6e5 m/s², i.e. ≤ ½ a t² ≈ 0.38 µm in
    // 2 µs. A lab-frame or inverted orientation would put the APIs 0.2 rad · 52 µm ≈ 10 µm off.
    let mut c = cfg(0.0, 90.0);
    c.spin_y_rad_s = 1e5;
    c.seed = 4;
    // Far from the wall: spinning at 5.5 m/s surface speed 10 nm above it, the APIs that turn
    // through the bottom would strike it.
    c.settings.initial_gap_m = 10e-6;
    let fresh = Agglomerate::fresh(&c).unwrap();
    let (o, after) = simulate_agglomerate(&c, None).unwrap();
    println!("spin-only: detached {} of {}, t_read {:e}", o.detached_count, o.api_count, o.read_at_s);
    assert_eq!(o.detached_count, 0);
    let q0 = fresh.rotation().unwrap();
    let turn = after.rotation().unwrap() * q0.inverse();
    let want = 1e5 * o.read_at_s;
    let axis = turn.axis().unwrap();
    println!("turned {:.6} rad (ω t = {want:.6}), axis {axis:?}", turn.angle());
    // The carrier's own spin changes by what the rolling APIs take up (2.5e-5 relative here).
    assert!((turn.angle() - want).abs() < 1e-3 * want, "{} vs {want}", turn.angle());
    assert!(axis.y > 0.999999, "{axis:?}");
    let shift = max_body_shift(&after, &fresh);
    println!("largest body-frame move {shift:.3e} m");
    assert!(shift < 0.5e-6, "{shift:.3e} m");
    // Re-seated and not turned, the next impact starts exactly in the orientation it ended in.
    let (e, _) = Engine::start(&c, Some(&after)).unwrap();
    assert!(e.orientation0().angle_to(&after.rotation().unwrap()) < 1e-12);
}

#[test]
fn repeated_impacts_conserve_the_drug_load() {
    // Elastic and sticky wall (captures and deposits), with and without tumbling. The
    // bookkeeping: an API is either still on the carrier or detached at exactly one impact, never
    // created nor re-attached: per impact before = detached + after, after(k) = before(k + 1),
    // and Σ detached + final = the original load; the agglomerate's sites only ever shrink.
    for (wall, reorient, impacts) in [(WallKind::Elastic, true, 4), (WallKind::Sticky, false, 3)] {
        let mut c = cfg(10.0, 45.0);
        c.wall = wall;
        c.seed = 3;
        let mut agg: Option<Agglomerate> = None;
        let mut total_detached = 0;
        let mut last_remaining = 1.0;
        for k in 1..=impacts {
            let (o, mut next) = simulate_agglomerate(&c, agg.as_ref()).unwrap();
            let before = agg.as_ref().map_or(882, |a| a.api_count() as u32);
            assert_eq!(o.api_count, before);
            assert_eq!(before, o.detached_count + next.api_count() as u32, "{wall} impact {k}");
            assert!(fractions(&o).iter().all(|f| (0.0..=1.0).contains(f)));
            if let Some(a) = &agg {
                assert!(next.lattice_index.iter().all(|i| a.lattice_index.binary_search(i).is_ok()));
            }
            assert_eq!(next.impacts, k);
            total_detached += o.detached_count;
            let remaining = next.api_count() as f64 / 882.0;
            assert!(remaining <= last_remaining);
            last_remaining = remaining;
            println!(
                "{wall} reorient {reorient} impact {k}: {before} on, η {:.4}, {} left",
                o.detached_fraction,
                next.api_count()
            );
            if reorient {
                next.tumble(c.seed).unwrap();
            }
            agg = Some(next);
        }
        assert_eq!(total_detached + agg.unwrap().api_count() as u32, 882);
    }
    // The driver does the same bookkeeping.
    let c = cfg(10.0, 45.0);
    let mut seen = 0;
    let s = repeat_impacts(&c, &RepeatOptions { impacts: 3, reorient: true }, &mut |_| seen += 1).unwrap();
    assert_eq!(seen, 3);
    let mut last = 1.0;
    for (k, r) in s.iter().enumerate() {
        assert_eq!(r.impact as usize, k + 1);
        assert_eq!(r.apis_before, r.detached_count + r.apis_after);
        assert_eq!(r.coverage, r.apis_before as f64 / 882.0);
        let rem = r.remaining_fraction.unwrap();
        assert_eq!(rem, r.apis_after as f64 / 882.0);
        assert!(rem <= last, "remaining fraction non-increasing");
        last = rem;
        if k > 0 {
            assert_eq!(r.apis_before, s[k - 1].apis_after);
            assert!(r.outcome.reseat.is_some());
        }
    }
    let detached: u32 = s.iter().map(|r| r.detached_count).sum();
    assert_eq!(detached + s.last().unwrap().apis_after, 882);
}

#[test]
fn overlapping_apis_are_settled_not_exploded() {
    // Two APIs pressed 30 % of a radius into each other store 2/5 k_n √R δ^{5/2} ≈ 3e-10 J of
    // Hertz energy, six orders of magnitude above the carrier–API adhesion work 4/3 F_c z0 ≈
    // 1.4e-16 J: left so, they would fly apart and off the carrier at once. The re-seating settles
    // every API–API pair within the adhesion range to the API–API Eq. 12 overlap, where Hertz and
    // adhesion balance: the pair rests, bonded, and nothing detaches while the agglomerate floats.
    // The worst case, two APIs on one spot (overlap 2 R), has no chord to push along: any
    // direction on the surface will do.
    let p = ParamSet::table1();
    let ra = p.api.radius_m();
    let mut c = cfg(0.0, 90.0);
    c.api_count = Some(200);
    let mut agg = Agglomerate::fresh(&c).unwrap();
    let seat = V3::from(agg.apis_m[0]).norm();
    // API 1 pressed into API 0 (overlap 0.3 R), API 3 at a 5 nm gap from API 2 (within the
    // 14 nm range): both placed along the surface, at the seat distance.
    let place_near = |a: V3, d: f64| -> V3 {
        let t = a.cross(&V3::z()).normalize();
        let ang = d / seat;
        (a * ang.cos() + t * seat * ang.sin()).normalize() * seat
    };
    let a0 = V3::from(agg.apis_m[0]);
    let a2 = V3::from(agg.apis_m[100]);
    agg.apis_m[1] = place_near(a0, 2.0 * ra - 0.3 * ra).into();
    agg.apis_m[101] = place_near(a2, 2.0 * ra + 5e-9).into();
    // And two APIs on the same spot (no chord direction at all).
    agg.apis_m[151] = agg.apis_m[150];
    let (o, after) = simulate_agglomerate(&c, Some(&agg)).unwrap();
    let r = o.reseat.unwrap();
    println!("{r:?}");
    assert!((r.max_api_api_overlap_reseated - 2.0).abs() < 1e-9, "coincident pair: overlap 2 R, {r:?}");
    let eq = r.api_api_equilibrium_overlap;
    let ca = mixing::effective_radius(ra, ra);
    let b = wallimpact::physics::adhesion::Bradley::new(p.adhesion_force_n, p.z0_m);
    let f_aa =
        wallimpact::physics::adhesion::Bradley::same_psi(&b, mixing::effective_radius(p.carrier.radius_m(), ra), ca)
            .f_c_n;
    let want = mixing::equilibrium_overlap(f_aa, mixing::normal_stiffness(&p.api, &p.api), ca) / ra;
    assert!((eq - want).abs() < 1e-12 * want);
    assert!(r.max_api_api_overlap_start <= 1.011 * eq && r.max_api_api_overlap_start >= 0.989 * eq, "{r:?}");
    assert_eq!((r.bonded_pairs, r.settled_pairs), (3, 3), "{r:?}");
    assert!(r.settle_sweeps < 200);
    assert_eq!(o.detached_count, 0, "nothing explodes");
    assert_eq!(after.api_count(), 200);
    // Settled pairs sit at the bonded distance 2 R − δ_eq, on the seat sphere (to 1 %).
    let r_ca = mixing::effective_radius(p.carrier.radius_m(), ra);
    let d_ca = mixing::equilibrium_overlap(p.adhesion_force_n, mixing::normal_stiffness(&p.carrier, &p.api), r_ca);
    let (rs, _) = wallimpact::dem::agglomerate::reseat(&p, &agg, d_ca).unwrap();
    for (i, j) in [(0usize, 1usize), (100, 101), (150, 151)] {
        let gap = (rs[i] - rs[j]).norm() - 2.0 * ra;
        assert!((gap + eq * ra).abs() <= 0.011 * eq * ra, "pair {i}-{j}: gap {gap:.3e} m");
        assert!((rs[i].norm() - seat).abs() < 1e-15 && (rs[j].norm() - seat).abs() < 1e-15);
    }
    // The overlap the engine saw never exceeded a few times the equilibrium one.
    assert!(o.max_overlaps.api_api < 0.01, "{:?}", o.max_overlaps);
}

#[test]
fn agglomerate_round_trips_through_json_and_checks_its_carrier() {
    let mut c = cfg(10.0, 45.0);
    c.api_count = Some(150);
    let (_, agg) = simulate_agglomerate(&c, None).unwrap();
    let text = serde_json::to_string(&agg).unwrap();
    let back: Agglomerate = serde_json::from_str(&text).unwrap();
    assert_eq!(back, agg);
    let (a, _) = simulate_agglomerate(&c, Some(&agg)).unwrap();
    let (b, _) = simulate_agglomerate(&c, Some(&back)).unwrap();
    assert_eq!(comparable(&a), comparable(&b), "a re-impact from the file is the same impact");
    // Another carrier size: refused, not silently re-seated on the wrong sphere.
    let mut big = c.clone();
    big.params.carrier.diameter_m = 120e-6;
    match simulate_agglomerate(&big, Some(&agg)) {
        Err(DemError::Config(m)) => assert!(m.contains("radii"), "{m}"),
        o => panic!("{o:?}"),
    }
    let mut broken = agg.clone();
    broken.orientation = [0.0; 4];
    assert!(simulate_agglomerate(&c, Some(&broken)).is_err());
    let mut broken = agg.clone();
    broken.apis_m[0] = [0.0, 0.0, 0.0];
    assert!(simulate_agglomerate(&c, Some(&broken)).is_err());
    // A tumble is a rotation from (seed, impact number): deterministic, seed-dependent.
    let (mut t1, mut t2, mut t3) = (agg.clone(), agg.clone(), agg.clone());
    t1.tumble(7).unwrap();
    t2.tumble(7).unwrap();
    t3.tumble(8).unwrap();
    assert_eq!(t1.orientation, t2.orientation);
    assert_ne!(t1.orientation, t3.orientation);
    let q: UnitQuaternion<f64> = t1.rotation().unwrap();
    assert!((q.quaternion().norm() - 1.0).abs() < 1e-12);
}
