//! The one interpolator against a straightforward multilinear reference over every axis,
//! its fast paths against its full path bit for bit, AVX2 against portable bit for bit.

use super::*;
use crate::model::table::synthetic::{synthetic_inhaler_grid, synthetic_table};
use crate::model::table::Axes;

fn shipped(name: &str) -> Grid {
    Grid::load(format!("{}/tables/{name}", env!("CARGO_MANIFEST_DIR"))).unwrap()
}

fn inhaler() -> Grid {
    let mut axes = Axes::paper_default();
    axes.spin_y_rad_s = vec![-1e5, 0.0, 1e5];
    axes.coverage = vec![0.1, 0.25, 0.5, 0.75, 1.0];
    synthetic_inhaler_grid(axes, &[50e-6, 75e-6, 100e-6, 140e-6, 200e-6], &[0.0, 0.25, 0.5, 0.75, 1.0])
}

fn grids() -> Vec<Grid> {
    let mut cov = Axes::paper_default();
    cov.coverage = vec![0.1, 0.25, 0.5, 0.75, 1.0];
    let mut single_spin = Axes::paper_default();
    single_spin.spin_y_rad_s = vec![0.0];
    vec![
        shipped("table1-elastic.json"),
        shipped("table1-elastic-coverage.json"),
        shipped("table1-elastic-sizes.json"),
        shipped("table1-elastic-history.json"),
        Grid::from(synthetic_table(cov)),
        Grid::from(synthetic_table(single_spin)),
        inhaler(),
    ]
}

/// Deterministic inputs over and beyond every axis (about a fifth clamped on each).
struct Points(u64);
impl Points {
    fn unit(&mut self) -> f64 {
        self.0 = self.0.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
    fn around(&mut self, nodes: &[f64]) -> f64 {
        let (lo, hi) = (nodes[0], nodes[nodes.len() - 1]);
        let span = if hi > lo { hi - lo } else { lo.abs().max(1.0) * 0.5 };
        lo - 0.2 * span + 1.4 * span * self.unit()
    }
    /// Impact, remaining, diameter, history.
    fn query(&mut self, g: &Grid) -> (Impact, f64, f64, f64) {
        let imp = Impact {
            speed_m_s: self.around(g.nodes(AxisName::Speed)).max(0.0),
            angle_rad: self.around(g.nodes(AxisName::Angle)).clamp(0.0, std::f64::consts::FRAC_PI_2),
            spin_y_rad_s: self.around(g.nodes(AxisName::Spin)),
        };
        let r = self.around(g.nodes(AxisName::Remaining)).clamp(0.0, 1.0);
        let d = self.around(g.nodes(AxisName::CarrierDiameter)).max(6e-6);
        let h = self.around(&[0.0, 1.0]).max(0.0);
        (imp, r, d, h)
    }
}

/// Interval by a linear scan, t = (x − x0)/(x1 − x0), clamped.
fn bracket(nodes: &[f64], x: f64) -> (usize, usize, f64, bool) {
    let clamped = x < nodes[0] || x > nodes[nodes.len() - 1];
    let x = x.clamp(nodes[0], nodes[nodes.len() - 1]);
    if nodes.len() == 1 {
        return (0, 0, 0.0, clamped);
    }
    let mut i = 0;
    while i + 2 < nodes.len() && x >= nodes[i + 1] {
        i += 1;
    }
    (i, i + 1, (x - nodes[i]) / (nodes[i + 1] - nodes[i]), clamped)
}

/// The sum over all 64 corners of value × product of weights, every axis bracketed by scan.
fn reference(g: &Grid, imp: &Impact, r: f64, d: f64, h: f64) -> ([f64; 4], bool) {
    let shape = g.shape();
    let hh = if g.has_axis(AxisName::History) { h } else { 0.0 };
    let xs = [hh, d, r, imp.speed_m_s, imp.angle_rad, imp.spin_y_rad_s];
    let b: Vec<_> = (0..6).map(|i| bracket(g.nodes(AxisName::ALL[i]), xs[i])).collect();
    let q = g.quantities();
    let mut acc = [0.0; 4];
    for corner in 0..64usize {
        let mut k = 0;
        let mut w = 1.0;
        for i in 0..6 {
            let up = corner >> (5 - i) & 1 == 1;
            let (i0, i1, t, _) = b[i];
            k = k * shape[i] + if up { i1 } else { i0 };
            w *= if up { t } else { 1.0 - t };
        }
        if w == 0.0 {
            continue;
        }
        let v = [q.detached_fraction[k], q.north_fraction[k], q.south_fraction[k], q.deposited_fraction[k]];
        for j in 0..4 {
            acc[j] += w * v[j];
        }
    }
    let clamped = (0..6).any(|i| b[i].3 && (i != 0 || g.has_axis(AxisName::History)));
    (acc.map(|x| x.clamp(0.0, 1.0)), clamped)
}

#[test]
fn matches_a_straightforward_multilinear_interpolation_over_every_axis() {
    for g in grids() {
        for br in [Bracketing::IndexMap, Bracketing::BinarySearch] {
            let m = TableModel::with_bracketing(g.clone(), br);
            let mut p = Points(11);
            let mut n_clamped = 0;
            for _ in 0..20_000 {
                let (imp, r, d, h) = p.query(&g);
                let (want, clamped) = reference(&g, &imp, r, d, h);
                let a = m.query(&imp, r, Some(d), Some(h));
                let e = a.evaluation.detachment;
                for (got, want) in [e.fraction, e.north, e.south, e.deposited].into_iter().zip(want) {
                    assert!(
                        (got - want).abs() <= 1e-14,
                        "{got} vs {want} at {imp:?} r {r} d {d} h {h} ({br:?}, {})",
                        g.origin()
                    );
                }
                // The reference flags a diameter just outside the axis that the model takes as
                // the end node (DIAMETER_MATCH); otherwise the flags agree.
                let (lo, hi) = m.carrier_diameter_range_m();
                let within_match = (d < lo || d > hi) && !outside_diameter_range(d, (lo, hi));
                assert!(a.evaluation.clamped == clamped || within_match, "{imp:?} r {r} d {d} h {h}");
                n_clamped += clamped as usize;
            }
            assert!(n_clamped > 2_000, "the points exercise clamping ({n_clamped})");
        }
    }
}

/// At every node of the impact axes the full-load, one-carrier answer is the stored value
/// exactly (bracketing puts an input on a node at t = 0 of that node's interval).
#[test]
fn exact_at_the_nodes() {
    for g in grids() {
        let m = TableModel::new(g.clone());
        let t = m.table().clone();
        let [ns, na, nw] = t.shape();
        for i in 0..ns {
            for j in 0..na {
                for k in 0..nw {
                    let imp = Impact {
                        speed_m_s: t.speed_m_s()[i],
                        angle_rad: t.angle_rad()[j],
                        spin_y_rad_s: t.spin_y_rad_s()[k],
                    };
                    let want = t.values_at(i, j, k).unwrap().detached_fraction;
                    assert_eq!(m.fraction(&imp).0, want, "{imp:?} {}", g.origin());
                    assert_eq!(m.evaluate(&imp).detachment.fraction, want);
                }
            }
        }
    }
}

/// The η-only and fractions-only paths give the full path's values and flag, bit for bit.
#[test]
fn fraction_paths_are_bit_identical_to_the_full_answer() {
    for g in grids() {
        let m = TableModel::new(g.clone());
        let mut p = Points(5);
        for _ in 0..20_000 {
            let (imp, r, d, h) = p.query(&g);
            let e = m.evaluate(&imp);
            let (f, c) = m.fraction(&imp);
            assert_eq!((f.to_bits(), c), (e.detachment.fraction.to_bits(), e.clamped), "{imp:?}");
            let a = m.query(&imp, r, Some(d), Some(h));
            let (f, c) = m.query_fraction(&imp, r, Some(d), Some(h));
            assert_eq!((f.to_bits(), c), (a.evaluation.detachment.fraction.to_bits(), a.evaluation.clamped));
            // The four-fraction path (wi_detachment) is the full answer's evaluation, bit for bit.
            assert_eq!(m.answer_detachment(&imp, r, Some(d), h), m.answer(&imp, r, Some(d), h).evaluation);
        }
    }
}

/// The AVX2 compilation rounds exactly like the portable one.
#[cfg(target_arch = "x86_64")]
#[test]
fn avx2_answers_are_bit_identical_to_portable_ones() {
    if !cpu_has_avx2() {
        return;
    }
    for g in grids() {
        let m = TableModel::new(g.clone());
        let mut p = Points(3);
        for _ in 0..5_000 {
            let (imp, r, d, h) = p.query(&g);
            let k = m.corners(&imp, r, Some(d), Some(h));
            // SAFETY: the CPU has AVX2 (checked above).
            assert_eq!(unsafe { m.answer_avx2(&k) }, m.answer_portable(&k));
        }
    }
}

/// A carrier diameter within DIAMETER_MATCH of a node reads that node's slice exactly.
#[test]
fn a_diameter_within_the_match_of_a_node_is_the_node() {
    let m = TableModel::new(inhaler());
    let imp = Impact { speed_m_s: 7.3, angle_rad: 0.61, spin_y_rad_s: 2.1e4 };
    for &d in m.carrier_diameter_nodes_m() {
        let at = m.query(&imp, 0.6, Some(d), Some(0.3));
        assert_eq!(m.query(&imp, 0.6, Some(d * (1.0 + 1e-7)), Some(0.3)), at);
        assert_eq!(m.query(&imp, 0.6, Some(d * (1.0 - 1e-7)), Some(0.3)), at);
    }
}

/// On the nodes, one ulp either side of them and at and beyond the ends of every axis (the
/// points where bracketing rounds, moves up a node or clamps), against the straightforward
/// interpolation: equal at the nodes (bit for bit), within 1e-14 elsewhere, same clamp flag.
#[test]
fn matches_the_reference_on_nodes_beside_them_and_at_the_edges() {
    for g in grids() {
        let m = TableModel::new(g.clone());
        let mut p = Points(23);
        // An input on axis `a`: a node (kind 0), one ulp below or above it (1, 2), beyond an end (3).
        let pick = |a: AxisName, p: &mut Points| -> (f64, bool) {
            let v = g.nodes(a);
            let x = v[((p.unit() * v.len() as f64) as usize).min(v.len() - 1)];
            match (p.unit() * 4.0) as u32 {
                0 => (x, true),
                1 => (f64::from_bits(x.to_bits().wrapping_sub(1)).min(x), false),
                2 => (f64::from_bits(x.to_bits() + 1), false),
                _ => (if p.unit() < 0.5 { v[0] - 1.0 } else { v[v.len() - 1] + 1.0 }, false),
            }
        };
        for _ in 0..20_000 {
            let (s, s_node) = pick(AxisName::Speed, &mut p);
            let (an, a_node) = pick(AxisName::Angle, &mut p);
            let (w, w_node) = pick(AxisName::Spin, &mut p);
            let (r, r_node) = pick(AxisName::Remaining, &mut p);
            let (d, d_node) = pick(AxisName::CarrierDiameter, &mut p);
            let (h, h_node) = if g.has_axis(AxisName::History) { pick(AxisName::History, &mut p) } else { (0.0, true) };
            let imp = Impact {
                speed_m_s: s.max(0.0),
                angle_rad: an.clamp(0.0, std::f64::consts::FRAC_PI_2),
                spin_y_rad_s: w,
            };
            let (r, d, h) = (r.clamp(0.0, 1.0), d.max(6e-6), h.max(0.0));
            let (want, clamped) = reference(&g, &imp, r, d, h);
            let a = m.query(&imp, r, Some(d), Some(h));
            let e = a.evaluation.detachment;
            let on_nodes = s_node && a_node && w_node && r_node && d_node && h_node;
            for (got, want) in [e.fraction, e.north, e.south, e.deposited].into_iter().zip(want) {
                if on_nodes {
                    assert_eq!(got, want, "on nodes {imp:?} r {r} d {d} h {h} ({})", g.origin());
                } else {
                    assert!((got - want).abs() <= 1e-14, "{got} vs {want} at {imp:?} r {r} d {d} h {h}");
                }
            }
            let (lo, hi) = m.carrier_diameter_range_m();
            let within_match = (d < lo || d > hi) && !outside_diameter_range(d, (lo, hi));
            assert!(a.evaluation.clamped == clamped || within_match, "{imp:?} r {r} d {d} h {h}");
        }
    }
}
