//! Optional rolling resistance (off by default, as in the paper): a constant torque
//! μ_r R_eff f_n opposing the relative rolling of two bodies (EPSD-type model), taken so that
//! it can at most stop the relative rotation within a step.

use nalgebra::Vector3;

type V3 = Vector3<f64>;

/// Torque on body i (body j gets the opposite) for relative angular velocity
/// ω_rel = ω_i − ω_j, contact normal n, repulsive normal force f_n, coefficient μ_r,
/// R_eff, the pair's effective moment of inertia (1/I = 1/I_i + 1/I_j) and step dt.
#[inline]
pub fn rolling_torque(w_rel: &V3, n: &V3, f_n: f64, mu_r: f64, r_eff_m: f64, i_eff_kg_m2: f64, dt_s: f64) -> V3 {
    let w_roll = w_rel - n * n.dot(w_rel);
    let w = w_roll.norm();
    if w == 0.0 || mu_r == 0.0 {
        return V3::zeros();
    }
    let m = (mu_r * r_eff_m * f_n).min(i_eff_kg_m2 * w / dt_s);
    -w_roll * (m / w)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn opposes_rolling_and_is_capped() {
        let n = V3::z();
        let t = rolling_torque(&V3::new(10.0, 0.0, 5.0), &n, 1e-7, 0.1, 1e-6, 1e-24, 1e-9);
        assert!(t.x < 0.0 && t.z == 0.0, "twist about n is not rolling");
        assert!((t.norm() - 1e-14).abs() < 1e-20);
        // Tiny inertia: torque limited to what stops the relative spin in one step.
        let t2 = rolling_torque(&V3::new(10.0, 0.0, 0.0), &n, 1e-7, 0.1, 1e-6, 1e-30, 1e-9);
        assert!((t2.norm() - 1e-30 * 10.0 / 1e-9).abs() < 1e-30);
    }
}
