//! Normal contact law, Eq. 3: Hertz spring plus viscous damping, clamped at zero.
//!
//! `f_n = √δ √R_eff (k_n δ − m_eff γ_n v_n)` with `v_n` the rate of separation (negative while
//! approaching, so damping adds to the repulsion on the way in). The sum is clamped at ≥ 0:
//! damping never pulls two bodies together (adhesion is a separate law).

use super::lanes::Lane;

/// One pair type's normal law, with the products the step loop needs precomputed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NormalLaw {
    /// k_n = 4/3 E* [Pa].
    pub k_n_pa: f64,
    pub r_eff_m: f64,
    pub m_eff_kg: f64,
    /// γ_n of Eq. 3 [1/(m·s)].
    pub gamma_n: f64,
    /// k_n √R_eff [N/m^1.5].
    pub k_sqrt_r: f64,
    /// m_eff γ_n √R_eff: damping coefficient per √δ [N·s/m^1.5].
    pub c_sqrt_r: f64,
}

impl NormalLaw {
    pub fn new(k_n_pa: f64, r_eff_m: f64, m_eff_kg: f64, gamma_n: f64) -> Self {
        let sr = r_eff_m.sqrt();
        NormalLaw { k_n_pa, r_eff_m, m_eff_kg, gamma_n, k_sqrt_r: k_n_pa * sr, c_sqrt_r: m_eff_kg * gamma_n * sr }
    }

    /// Elastic Hertz force k_n √R δ^{3/2} [N] (δ ≥ 0).
    #[inline]
    pub fn hertz_force(&self, delta_m: f64) -> f64 {
        self.k_sqrt_r * delta_m * delta_m.sqrt()
    }

    /// Eq. 3, repulsive part only, ≥ 0. `v_n` is the separation rate [m/s]. With `dt_s > 0` the
    /// damper is taken implicitly (backward Euler over one step of length dt):
    /// c → c / (1 + c dt / m_eff), so even an enormous γ_n can at most stop the relative normal
    /// motion within a step, never reverse it. `dt_s = 0` gives the literal explicit Eq. 3.
    #[inline]
    pub fn force(&self, delta_m: f64, v_n_m_s: f64, dt_s: f64) -> f64 {
        self.force_lanes(delta_m, v_n_m_s, dt_s)
    }

    /// [`NormalLaw::force`] on one or several contacts at once (same operations per lane).
    #[inline(always)]
    pub fn force_lanes<L: Lane>(&self, delta_m: L, v_n_m_s: L, dt_s: f64) -> L {
        let sd = delta_m.sqrt();
        let c = implicit_damping_lanes(L::splat(self.c_sqrt_r) * sd, self.m_eff_kg, dt_s);
        (L::splat(self.k_sqrt_r) * delta_m * sd - c * v_n_m_s).max(L::splat(0.0))
    }

    /// Elastic energy stored at overlap δ: ∫ k_n √R δ^{3/2} dδ = 2/5 k_n √R δ^{5/2} [J].
    #[inline]
    pub fn energy(&self, delta_m: f64) -> f64 {
        0.4 * self.k_sqrt_r * delta_m * delta_m * delta_m.sqrt()
    }

    /// Tangent stiffness d f / d δ = 3/2 k_n √R √δ [N/m].
    pub fn stiffness(&self, delta_m: f64) -> f64 {
        1.5 * self.k_sqrt_r * delta_m.max(0.0).sqrt()
    }

    /// Largest overlap of an undamped head-on impact at relative speed u:
    /// ½ m u² = 2/5 k_n √R δ^{5/2}.
    pub fn max_overlap(&self, speed_m_s: f64) -> f64 {
        (1.25 * self.m_eff_kg * speed_m_s * speed_m_s / self.k_sqrt_r).powf(0.4)
    }

    /// Hertz's analytic contact duration of an undamped impact at relative speed v:
    /// 2.87 (m*² / (R* E*² v))^{1/5}, E* = 3/4 k_n.
    pub fn contact_time(&self, speed_m_s: f64) -> f64 {
        let e_star = 0.75 * self.k_n_pa;
        2.87 * (self.m_eff_kg * self.m_eff_kg / (self.r_eff_m * e_star * e_star * speed_m_s)).powf(0.2)
    }

    /// Normal coefficient of restitution of a head-on impact at relative speed u [m/s] under
    /// this law alone (no adhesion, no friction): the two bodies' relative motion, integrated
    /// through the contact with a step of 1/4000 of Hertz's contact time. With this damping
    /// (∝ √δ v) 1 − e grows as γ_n u^{1/5} while it is small, so e must be quoted at a speed.
    pub fn restitution(&self, speed_m_s: f64) -> f64 {
        if !(speed_m_s.is_finite() && speed_m_s > 0.0) {
            return 1.0;
        }
        let dt = self.contact_time(speed_m_s) / 4000.0;
        // δ grows while the bodies approach: dδ/dt = −v_n, v_n the separation rate.
        let (mut delta, mut v_n) = (0.0_f64, -speed_m_s);
        let accel = |d: f64, v: f64| self.force(d.max(0.0), v, 0.0) / self.m_eff_kg;
        // A heavily damped contact takes longer than Hertz's time; one that has not ended
        // after 100 of them has, for a rebound, stopped.
        for _ in 0..400_000 {
            // Velocity Verlet with the damping evaluated at the half-step velocity.
            let v_half = v_n + 0.5 * dt * accel(delta, v_n);
            delta -= dt * v_half;
            if delta <= 0.0 {
                return (v_half / speed_m_s).clamp(0.0, 1.0);
            }
            v_n = v_half + 0.5 * dt * accel(delta, v_half);
        }
        0.0
    }
}

/// A linear damper c acting on a relative motion of effective mass m, taken implicitly over a
/// step dt: c / (1 + c dt / m). It tends to m/dt (stop within one step) as c → ∞ and equals c
/// when c dt/m ≪ 1; dt = 0 returns c unchanged.
#[inline]
pub fn implicit_damping(c: f64, m_kg: f64, dt_s: f64) -> f64 {
    implicit_damping_lanes(c, m_kg, dt_s)
}

/// [`implicit_damping`] per lane.
#[inline(always)]
pub fn implicit_damping_lanes<L: Lane>(c: L, m_kg: f64, dt_s: f64) -> L {
    c / (L::splat(1.0) + c * L::splat(dt_s) / L::splat(m_kg))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::ParamSet;
    use crate::physics::mixing::*;

    fn ca_law(gamma: f64) -> NormalLaw {
        let p = ParamSet::table1();
        NormalLaw::new(
            normal_stiffness(&p.carrier, &p.api),
            effective_radius(p.carrier.radius_m(), p.api.radius_m()),
            effective_mass(p.carrier.mass_kg, p.api.mass_kg),
            gamma,
        )
    }

    /// e(γ = 0) = 1; while small, 1 − e is linear in γ_n and grows as u^{1/5} (the
    /// dimensionless damping of Eq. 3's √δ v damper, m γ u / (k_n δ_max) ∝ u^{1/5}).
    #[test]
    fn restitution_follows_the_damping_scaling() {
        assert!((ca_law(0.0).restitution(1.0) - 1.0).abs() < 1e-6);
        let loss = |g: f64, u: f64| 1.0 - ca_law(g).restitution(u);
        // γ_n in Eq. 3's units [1/(m·s)]: 1e12 gives a loss of a few 1e-3 at 1 m/s.
        let g = 1e12;
        let (l1, l2) = (loss(g, 1.0), loss(2.0 * g, 1.0));
        assert!(l1 > 1e-4 && l1 < 0.05, "{l1}");
        assert!((l2 / l1 - 2.0).abs() < 0.05, "{}", l2 / l1);
        let l32 = loss(g, 32.0);
        assert!((l32 / l1 - 2.0).abs() < 0.05, "{}", l32 / l1);
        assert!(ca_law(1e14).restitution(1.0) < ca_law(1e13).restitution(1.0));
    }

    #[test]
    fn hertz_value_by_hand() {
        // k_n √R = 3.0426e9 · √2.381e-6 = 4.6948e6; at δ = 1 nm: 4.6948e6 · 1e-9^1.5 = 1.4846e-7 N.
        let l = ca_law(0.0);
        assert!((l.hertz_force(1e-9) - 1.4846e-7).abs() / 1.4846e-7 < 1e-3, "{}", l.hertz_force(1e-9));
        // Eq. 12 balance: at the equilibrium overlap the Hertz force is F_c.
        let d = equilibrium_overlap(2.58e-7, l.k_n_pa, l.r_eff_m);
        assert!((l.hertz_force(d) - 2.58e-7).abs() / 2.58e-7 < 1e-12);
    }

    #[test]
    fn continuous_at_contact_and_clamped() {
        let l = ca_law(1e12);
        assert_eq!(l.force(0.0, -1.0, 0.0), 0.0);
        // Continuous at contact: the force (Hertz and damping, both ∝ √δ or faster) vanishes with δ.
        assert!(l.force(1e-20, -1.0, 0.0) < 1e-12);
        assert!(l.force(1e-18, -1.0, 0.0) < l.force(1e-15, -1.0, 0.0));
        // Separating fast with strong damping: the law would pull, the clamp keeps it at 0.
        assert_eq!(l.force(1e-9, 100.0, 0.0), 0.0);
        // Approaching: damping adds to the repulsion.
        assert!(l.force(1e-9, -1.0, 0.0) > l.hertz_force(1e-9));
    }

    #[test]
    fn implicit_damper_never_exceeds_stopping_force() {
        let (m, dt) = (1e-13, 1e-9);
        for c in [0.0, 1e-6, 1e-3, 1.0, 1e6, 1e30] {
            let ce = implicit_damping(c, m, dt);
            assert!(ce <= c && ce * dt / m <= 1.0, "c = {c}: c_eff dt/m = {}", ce * dt / m);
        }
        // Weak damper (c dt/m = 1e-8): unchanged to that order.
        assert!((implicit_damping(1e-12, m, dt) - 1e-12).abs() / 1e-12 < 1e-7);
    }

    #[test]
    fn energy_is_integral_of_force() {
        let l = ca_law(0.0);
        let (d, n) = (3e-9, 10000);
        let h = d / n as f64;
        let w: f64 = (0..n).map(|k| l.hertz_force((k as f64 + 0.5) * h) * h).sum();
        assert!((w - l.energy(d)).abs() / l.energy(d) < 1e-6);
        // Undamped impact: ½ m u² stored at the largest overlap.
        let u = 2.0;
        assert!((l.energy(l.max_overlap(u)) - 0.5 * l.m_eff_kg * u * u).abs() / (0.5 * l.m_eff_kg * u * u) < 1e-12);
    }
}
