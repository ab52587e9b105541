//! Bradley adhesion, Eq. 7 (the printed "z/z" is z/z0), docs/design.md §3.2.
//!
//! With surface gap g (negative when overlapping) and z = z0 + g:
//! F = F_c for z ≤ z0, else F = F_c · 4/3 · [(z/z0)^−2 − ¼ (z/z0)^−8], attractive. The factor
//! 4/3 is what ψ = F_c / (4π R_eff) gives; it makes F continuous (and flat) at z = z0. The force
//! is cut off where it falls below 1e-3 F_c (g ≈ 14 nm for z0 = 0.4 nm): that is the DEM's
//! range, not the closed form's z_cut-off of 1 nm.

use super::lanes::Lane;

/// Fraction of F_c below which the force is cut off.
pub const CUTOFF_FRACTION: f64 = 1e-3;

/// One pair type's Bradley law.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bradley {
    /// F_c = 4 π ψ R_eff: the force at contact [N].
    pub f_c_n: f64,
    pub z0_m: f64,
    /// Gap beyond which the force is zero [m].
    pub cutoff_gap_m: f64,
    /// x = z/z0 at the cut-off.
    x_cut: f64,
    /// Work from g = 0 to the cut-off [J].
    work_from_contact_j: f64,
}

/// Shape function of Eq. 7 beyond z0, f(x) = 4/3 (x^−2 − ¼ x^−8), f(1) = 1.
#[inline]
fn shape(x: f64) -> f64 {
    let i2 = 1.0 / (x * x);
    let i8 = (i2 * i2) * (i2 * i2);
    (4.0 / 3.0) * (i2 - 0.25 * i8)
}

/// Antiderivative of `shape`: 4/3 (−x^−1 + x^−7/28).
fn shape_integral(x: f64) -> f64 {
    (4.0 / 3.0) * (-1.0 / x + x.powi(-7) / 28.0)
}

impl Bradley {
    /// The law for a pair with contact force F_c and equilibrium separation z0.
    pub fn new(f_c_n: f64, z0_m: f64) -> Self {
        // shape() decreases monotonically for x ≥ 1: bisect for shape(x) = CUTOFF_FRACTION.
        let (mut lo, mut hi) = (1.0_f64, 1e4_f64);
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if shape(mid) > CUTOFF_FRACTION {
                lo = mid
            } else {
                hi = mid
            }
        }
        let x_cut = 0.5 * (lo + hi);
        let work_from_contact_j = f_c_n * z0_m * (shape_integral(x_cut) - shape_integral(1.0));
        Bradley { f_c_n, z0_m, cutoff_gap_m: (x_cut - 1.0) * z0_m, x_cut, work_from_contact_j }
    }

    /// A pair with the same surface energy ψ as a reference pair (F_c at R_eff_ref) and its
    /// own R_eff: F_c scales with R_eff (API–API from carrier–API).
    pub fn same_psi(reference: &Bradley, r_eff_ref_m: f64, r_eff_m: f64) -> Self {
        Self::new(reference.f_c_n * r_eff_m / r_eff_ref_m, reference.z0_m)
    }

    /// Attractive force magnitude [N] at surface gap g (≥ 0; 0 beyond the cut-off).
    #[inline]
    pub fn force(&self, gap_m: f64) -> f64 {
        if gap_m <= 0.0 {
            self.f_c_n
        } else if gap_m >= self.cutoff_gap_m {
            0.0
        } else {
            self.f_c_n * shape(1.0 + gap_m / self.z0_m)
        }
    }

    /// [`Bradley::force`] on several contacts: the same value per lane; the tail of the law
    /// is evaluated only when some lane lies between contact and the cut-off.
    #[inline(always)]
    pub fn force_lanes<L: Lane>(&self, gap_m: L) -> L {
        let zero = L::splat(0.0);
        let tail = L::and(zero.lt(gap_m), gap_m.lt(L::splat(self.cutoff_gap_m)));
        let outside = if L::any(tail) {
            let x = L::splat(1.0) + gap_m / L::splat(self.z0_m);
            let i2 = L::splat(1.0) / (x * x);
            let i8 = (i2 * i2) * (i2 * i2);
            L::select(tail, L::splat(self.f_c_n) * (L::splat(4.0 / 3.0) * (i2 - L::splat(0.25) * i8)), zero)
        } else {
            zero
        };
        L::select(gap_m.le(zero), L::splat(self.f_c_n), outside)
    }

    /// Work needed to pull the pair from gap g out to the cut-off, ∫_g^cut F dg [J].
    pub fn work_to_cutoff(&self, gap_m: f64) -> f64 {
        if gap_m <= 0.0 {
            self.f_c_n * (-gap_m) + self.work_from_contact_j
        } else if gap_m >= self.cutoff_gap_m {
            0.0
        } else {
            self.f_c_n * self.z0_m * (shape_integral(self.x_cut) - shape_integral(1.0 + gap_m / self.z0_m))
        }
    }

    /// Largest |dF/dg| of the law [N/m], for the time-step rule: |d shape/dx| = 8/3 (x^−3 − x^−9)
    /// peaks at x^6 = 3, where it is 8/3 (3^−1/2 − 3^−3/2) ≈ 1.0264.
    pub fn max_gradient(&self) -> f64 {
        let x = 3f64.powf(1.0 / 6.0);
        (8.0 / 3.0) * (x.powi(-3) - x.powi(-9)) * self.f_c_n / self.z0_m
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn law() -> Bradley {
        Bradley::new(2.58e-7, 4e-10)
    }

    #[test]
    fn continuous_at_z0_and_flat_inside() {
        let b = law();
        assert_eq!(b.force(-1e-9), 2.58e-7);
        assert_eq!(b.force(0.0), 2.58e-7);
        assert!((b.force(1e-15) - 2.58e-7).abs() / 2.58e-7 < 1e-9);
        // The slope vanishes at z0 (from outside): F(z0 + h) − F_c is O(h²).
        let h = 1e-13;
        assert!((b.force(h) - 2.58e-7).abs() / 2.58e-7 < 1e-5);
    }

    #[test]
    fn value_beyond_z0_by_hand() {
        // z = 2 z0: 4/3 (1/4 − 1/(4·256)) = 0.33203 F_c.
        let b = law();
        assert!((b.force(4e-10) / 2.58e-7 - 0.332031).abs() < 1e-5);
    }

    #[test]
    fn cutoff_is_about_14_nm() {
        let b = law();
        assert!(b.cutoff_gap_m > 13.5e-9 && b.cutoff_gap_m < 14.6e-9, "{}", b.cutoff_gap_m);
        assert!((b.force(b.cutoff_gap_m * 0.999999) / b.f_c_n - CUTOFF_FRACTION).abs() < 1e-6);
        assert_eq!(b.force(b.cutoff_gap_m * 1.000001), 0.0);
        assert!(b.force(1e-9) > 0.0, "attractive magnitude is positive");
    }

    #[test]
    fn work_matches_quadrature() {
        let b = law();
        for g0 in [-1e-9, 0.0, 3e-10, 5e-9] {
            let n = 200000;
            let h = (b.cutoff_gap_m - g0) / n as f64;
            let w: f64 = (0..n).map(|k| b.force(g0 + (k as f64 + 0.5) * h) * h).sum();
            assert!((w - b.work_to_cutoff(g0)).abs() / w < 1e-4, "g0 {g0}: {w} vs {}", b.work_to_cutoff(g0));
        }
        assert_eq!(b.work_to_cutoff(1e-7), 0.0);
    }

    #[test]
    fn same_psi_scales_with_radius() {
        let b = law();
        let a = Bradley::same_psi(&b, 2.381e-6, 1.25e-6);
        assert!((a.f_c_n - 2.58e-7 * 1.25 / 2.381).abs() < 1e-15);
        assert_eq!(a.cutoff_gap_m, b.cutoff_gap_m);
        let g = b.max_gradient();
        assert!(g > 0.9 * 2.58e-7 / 4e-10 && g < 1.2 * 2.58e-7 / 4e-10, "{g}");
    }
}
