//! Mixing rules for a pair of bodies i, j (docs/design.md §3.2): effective radius, mass and moduli.

use crate::params::Material;

/// R_eff = R_i R_j / (R_i + R_j); a wall (infinite radius) is `f64::INFINITY` → R_eff = R_i.
pub fn effective_radius(r_i_m: f64, r_j_m: f64) -> f64 {
    if r_j_m.is_infinite() {
        r_i_m
    } else if r_i_m.is_infinite() {
        r_j_m
    } else {
        r_i_m * r_j_m / (r_i_m + r_j_m)
    }
}

/// m_eff = m_i m_j / (m_i + m_j); a wall (infinite mass) gives m_eff = m_i.
pub fn effective_mass(m_i_kg: f64, m_j_kg: f64) -> f64 {
    if m_j_kg.is_infinite() {
        m_i_kg
    } else if m_i_kg.is_infinite() {
        m_j_kg
    } else {
        m_i_kg * m_j_kg / (m_i_kg + m_j_kg)
    }
}

/// E*: 1/E* = (1 − ν_i²)/E_i + (1 − ν_j²)/E_j.
pub fn effective_youngs_modulus(i: &Material, j: &Material) -> f64 {
    1.0 / ((1.0 - i.poisson_ratio * i.poisson_ratio) / i.youngs_modulus_pa
        + (1.0 - j.poisson_ratio * j.poisson_ratio) / j.youngs_modulus_pa)
}

/// G*: 1/G* = (2 − ν_i)/G_i + (2 − ν_j)/G_j.
pub fn effective_shear_modulus(i: &Material, j: &Material) -> f64 {
    1.0 / ((2.0 - i.poisson_ratio) / i.shear_modulus_pa() + (2.0 - j.poisson_ratio) / j.shear_modulus_pa())
}

/// Normal stiffness of Eq. 3: k_n = 4/3 E* (Eq. 5 for identical materials).
pub fn normal_stiffness(i: &Material, j: &Material) -> f64 {
    4.0 / 3.0 * effective_youngs_modulus(i, j)
}

/// Tangential stiffness of Eq. 4: k_t = 8 G* (Eq. 6 for identical materials).
pub fn tangential_stiffness(i: &Material, j: &Material) -> f64 {
    8.0 * effective_shear_modulus(i, j)
}

/// Eq. 12: the overlap at which Hertz balances an adhesion force F at rest,
/// δ = (F / (k_n √R_eff))^(2/3).
pub fn equilibrium_overlap(adhesion_force_n: f64, k_n_pa: f64, r_eff_m: f64) -> f64 {
    (adhesion_force_n / (k_n_pa * r_eff_m.sqrt())).powf(2.0 / 3.0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::ParamSet;

    #[test]
    fn identical_materials_reduce_to_eq5_eq6() {
        let m = ParamSet::tong2015().api;
        let (e, nu) = (m.youngs_modulus_pa, m.poisson_ratio);
        let kn5 = 2.0 * e / (3.0 * (1.0 - nu * nu));
        let kt6 = 2.0 * e / ((2.0 - nu) * (1.0 + nu));
        assert!((normal_stiffness(&m, &m) - kn5).abs() / kn5 < 1e-14);
        assert!((tangential_stiffness(&m, &m) - kt6).abs() / kt6 < 1e-14);
    }

    #[test]
    fn eq12_table1_by_hand() {
        // Hand computation: E* = 1/(0.9424/63e9 + 0.91/2.15e9) = 2.2820e9 Pa, k_n = 3.0426e9 Pa,
        // R_eff = 50·2.5/52.5 µm = 2.381e-6 m, δ = (2.58e-7/(3.0426e9·1.5430e-3))^(2/3) = 1.445e-9 m.
        let p = ParamSet::table1();
        let estar = effective_youngs_modulus(&p.carrier, &p.api);
        assert!((estar - 2.2820e9).abs() / 2.2820e9 < 1e-4, "E* = {estar}");
        let r = effective_radius(p.carrier.radius_m(), p.api.radius_m());
        assert!((r - 2.38095e-6).abs() < 1e-11);
        let d = equilibrium_overlap(p.adhesion_force_n, normal_stiffness(&p.carrier, &p.api), r);
        assert!((d - 1.445e-9).abs() < 0.002e-9, "δ = {d}");
    }

    #[test]
    fn wall_limits() {
        assert_eq!(effective_radius(2.0, f64::INFINITY), 2.0);
        assert_eq!(effective_mass(3.0, f64::INFINITY), 3.0);
    }
}
