//! Tangential contact law, Eq. 4: history spring + viscous damping, Coulomb-limited.
//!
//! `f_t = −√δ √R_eff (k_t ξ + m_eff γ_t v_t)`, `|f_t| ≤ μ f_n` with f_n the repulsive normal
//! force alone (Hertz + damping, not the adhesion). ξ is the accumulated tangential
//! displacement: it is kept in the current tangent plane (rotated with the contact, its length
//! preserved, as LAMMPS does) and truncated to the Coulomb limit while sliding.

use nalgebra::Vector3;
use std::ops::{Add, Neg, Sub};

type V3 = Vector3<f64>;

use super::lanes::{Lane, W3};

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TangentialLaw {
    /// k_t = 8 G* [Pa].
    pub k_t_pa: f64,
    pub r_eff_m: f64,
    pub m_eff_kg: f64,
    /// γ_t of Eq. 4 [1/(m·s)].
    pub gamma_t: f64,
    /// Coulomb coefficient μ.
    pub friction: f64,
    /// Effective mass of the relative tangential motion at the contact point, including both
    /// bodies' rotational inertia (1/m_t = Σ 1/m + R²/I; 2/7 m_eff for two solid spheres).
    /// It bounds the implicit damper: the damper may stop the slip within a step, not reverse it.
    pub m_t_kg: f64,
    k_sqrt_r: f64,
    c_sqrt_r: f64,
}

impl TangentialLaw {
    pub fn new(k_t_pa: f64, r_eff_m: f64, m_eff_kg: f64, gamma_t: f64, friction: f64, m_t_kg: f64) -> Self {
        let sr = r_eff_m.sqrt();
        TangentialLaw {
            k_t_pa,
            r_eff_m,
            m_eff_kg,
            gamma_t,
            friction,
            m_t_kg,
            k_sqrt_r: k_t_pa * sr,
            c_sqrt_r: m_eff_kg * gamma_t * sr,
        }
    }

    /// Tangent stiffness k_t √R √δ of the history spring [N/m].
    pub fn stiffness(&self, delta_m: f64) -> f64 {
        self.k_sqrt_r * delta_m.max(0.0).sqrt()
    }

    /// One step of the law for a live contact with normal `n` (unit), overlap δ, slip velocity
    /// `v_t` (tangential, at the contact point, body i relative to j), repulsive normal force
    /// `f_n` ≥ 0 and step dt. Updates the history ξ in place and returns the force on body i
    /// and whether the contact slides.
    #[inline]
    pub fn force(&self, xi: &mut V3, n: &V3, v_t: &V3, delta_m: f64, f_n: f64, dt_s: f64) -> (V3, bool) {
        let mut w = W3::from_v3(xi);
        let (f, slide) = self.force_lanes(&mut w, W3::from_v3(n), W3::from_v3(v_t), delta_m, f_n, dt_s);
        *xi = w.to_v3();
        (f.to_v3(), slide)
    }

    /// [`TangentialLaw::force`] on one or several contacts (same operations per lane). The
    /// sliding branch is taken only when some lane slides.
    #[inline(always)]
    pub fn force_lanes<L: Lane>(
        &self,
        xi: &mut W3<L>,
        n: W3<L>,
        v_t: W3<L>,
        delta_m: L,
        f_n: L,
        dt_s: f64,
    ) -> (W3<L>, L::Mask) {
        rotate_into_plane_lanes(xi, n);
        *xi = xi.add(v_t.scale(L::splat(dt_s)));
        let sd = delta_m.sqrt();
        let k = L::splat(self.k_sqrt_r) * sd;
        let c = crate::physics::normal::implicit_damping_lanes(L::splat(self.c_sqrt_r) * sd, self.m_t_kg, dt_s);
        let mut f = xi.scale(k).add(v_t.scale(c)).neg();
        let cap = L::splat(self.friction) * f_n;
        let f2 = f.norm_squared();
        let slide = f2.gt(cap * cap);
        if L::any(slide) {
            let zero = L::splat(0.0);
            let s = L::select(f2.gt(zero), cap / f2.sqrt(), zero);
            let fs = f.scale(s);
            let xs = W3::select(k.gt(zero), fs.add(v_t.scale(c)).neg().over(k), *xi);
            f = W3::select(slide, fs, f);
            *xi = W3::select(slide, xs, *xi);
        }
        (f, slide)
    }

    pub fn energy(&self, xi: &V3, delta_m: f64) -> f64 {
        0.5 * self.stiffness(delta_m) * xi.norm_squared()
    }
}

/// Keep ξ in the tangent plane of n with its length preserved: the spring turns with the
/// contact instead of shrinking as the pair rolls round each other.
#[inline]
pub fn rotate_into_plane(xi: &mut V3, n: &V3) {
    let mut w = W3::from_v3(xi);
    rotate_into_plane_lanes(&mut w, W3::from_v3(n));
    *xi = w.to_v3();
}

/// [`rotate_into_plane`] per lane.
#[inline(always)]
pub fn rotate_into_plane_lanes<L: Lane>(xi: &mut W3<L>, n: W3<L>) {
    let zero = L::splat(0.0);
    let l2 = xi.norm_squared();
    let set = l2.ne(zero);
    if !L::any(set) {
        return;
    }
    let p = xi.sub(n.scale(n.dot(*xi)));
    let p2 = p.norm_squared();
    let rotated = W3::select(p2.gt(zero), p.scale((l2 / p2).sqrt()), W3::zero());
    *xi = W3::select(set, rotated, *xi);
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::ParamSet;
    use crate::physics::mixing::*;

    fn law(gamma_t: f64, mu: f64) -> TangentialLaw {
        let p = ParamSet::table1();
        let m = effective_mass(p.carrier.mass_kg, p.api.mass_kg);
        TangentialLaw::new(
            tangential_stiffness(&p.carrier, &p.api),
            effective_radius(p.carrier.radius_m(), p.api.radius_m()),
            m,
            gamma_t,
            mu,
            m * 2.0 / 7.0,
        )
    }

    #[test]
    fn spring_opposes_displacement_and_value() {
        let l = law(0.0, 10.0);
        let n = V3::z();
        let mut xi = V3::new(1e-10, 0.0, 0.0);
        let (f, slide) = l.force(&mut xi, &n, &V3::zeros(), 1e-9, 1.0, 1e-9);
        assert!(!slide);
        let expect = -l.k_t_pa * (l.r_eff_m * 1e-9).sqrt() * 1e-10;
        assert!((f.x - expect).abs() < 1e-12 * expect.abs() && f.y == 0.0 && f.z == 0.0, "{f:?} vs {expect}");
    }

    #[test]
    fn coulomb_cap_and_truncation() {
        let l = law(0.0, 0.3);
        let n = V3::z();
        let mut xi = V3::new(0.0, 1e-6, 0.0);
        let f_n = 1e-7;
        let (f, slide) = l.force(&mut xi, &n, &V3::zeros(), 1e-9, f_n, 1e-9);
        assert!(slide);
        assert!((f.norm() - 0.3 * f_n).abs() < 1e-20);
        assert!(f.y < 0.0);
        // The truncated spring alone now gives exactly the cap.
        let k = l.k_t_pa * (l.r_eff_m * 1e-9).sqrt();
        assert!((xi.norm() * k - 0.3 * f_n).abs() < 1e-18);
        // No normal force: no friction.
        let (f0, _) = l.force(&mut xi, &n, &V3::zeros(), 1e-9, 0.0, 1e-9);
        assert_eq!(f0.norm(), 0.0);
    }

    #[test]
    fn history_stays_in_tangent_plane_with_its_length() {
        let mut xi = V3::new(3.0, 4.0, 0.0);
        let n = V3::new(0.0, 0.6, 0.8);
        rotate_into_plane(&mut xi, &n);
        assert!(xi.dot(&n).abs() < 1e-12);
        assert!((xi.norm() - 5.0).abs() < 1e-12);
    }

    #[test]
    fn huge_damping_cannot_reverse_slip() {
        // Table 1's sticky γt = 6e20: the damping impulse over dt stays below m_t |v_t|.
        let l = law(6e20, 1e9);
        let n = V3::z();
        let v = V3::new(1.0, 0.0, 0.0);
        let dt = 1e-9;
        let mut xi = V3::zeros();
        let (f, _) = l.force(&mut xi, &n, &v, 1e-8, 1.0, dt);
        let spring = -l.k_t_pa * (l.r_eff_m * 1e-8).sqrt() * xi.x;
        let damp = f.x - spring;
        assert!(damp < 0.0 && -damp * dt < l.m_t_kg * 1.0, "damping impulse {} vs m_t v {}", -damp * dt, l.m_t_kg);
    }
}
