//! A fitted Weibull model: the detached fraction as a cumulative Weibull function of the
//! normal impact energy over the adhesion energy (`docs/weibull.md`).
//!
//! ```text
//! η = 1 − exp(−(E*/λ)^k),   E* = E_imp / E_adh,
//! E_imp = ½ m_carrier (V sin θ)²        (normal impact energy of the carrier),
//! E_adh = N_API · W_adh                 (adhesion energy of the whole API layer),
//! ```
//!
//! with `W_adh` the work to separate one carrier–API contact from its Eq. 12 equilibrium
//! overlap δ out to the DEM's adhesion cut-off, net of the Hertz energy stored at δ — the same
//! energy the DEM's detachment test (b) charges an API (docs/design.md §3.6, [`separation_work_j`]).
//! λ (scale) and k (shape) are fitted to a DEM table ([`fit`], `wallimpact-dem fit`).
//!
//! The form follows the DEM literature on carrier-based inhalers: the dispersion ratio "can be
//! closely approximated using a cumulative Weibull distribution function that is governed by
//! the ratio of overall impact energy and adhesion energy" (Int. J. Pharm. 2015, pp. 32–38,
//! "DEM analysis of the effect of particle–wall impact on the dispersion performance in
//! carrier-based dry powder inhalers"), which our paper credits to Tong et al. together with
//! their finding that the normal component of the impact velocity dominates. The exact
//! expression and energies of that paper were not available to us; the form above is the
//! standard two-parameter cumulative Weibull, with the normal energy (see `docs/weibull.md`).
//!
//! Spin is ignored (as by the closed form), nothing is deposited, and the fraction does not
//! depend on how much API a carrier still holds (each API detaches independently). The split
//! into hemispheres follows the DEM's observation that the south fills to 0.5 before the
//! north starts: `south = min(η, ½)`, `north = η − south`.
//!
//! Per call: one sine polynomial, one `ln`, two `exp`, a clamp — no allocation,
//! no lock, and no FE_INVALID / FE_DIVBYZERO / FE_OVERFLOW for any validated impact:
//! `ln` is taken only of a positive normal speed, and the exponent is clamped so that
//! `(E*/λ)^k` stays in [e^−700, 700] whatever the speed (up to [`super::MAX_SPEED_M_S`]) and
//! whatever the fitted constants allow ([`MAX_SHAPE`]).

mod file;
mod fit;

pub use file::{FitSummary, FittedTo, WeibullFile, ENERGY_DEFINITION, FORMAT_NAME, FORMAT_VERSION, MAX_FILE_BYTES};
pub use fit::{fit, fit_table, FitOutcome, TableFit, FIT_METHOD};

use super::closed_form::sin_0_to_half_pi;
use super::{Detachment, DetachmentModel, Evaluation, Impact};
use crate::params::ParamSet;
use crate::physics::adhesion::Bradley;
use crate::physics::mixing::{effective_mass, effective_radius, equilibrium_overlap, normal_stiffness};
use crate::physics::normal::NormalLaw;

/// Largest shape k accepted. Beyond it the curve is a step to within 1e-3 of E*/λ, and the
/// bound keeps every product of the per-call exponent finite.
pub const MAX_SHAPE: f64 = 1.0e3;

/// Exponent t = k ln(E*/λ) is clamped to [T_MIN, T_MAX]: (E*/λ)^k = e^t then lies in
/// [e^−700 ≈ 1e-304, 700], both normal numbers, so neither `exp` can underflow or overflow.
/// At the top η = 1 − e^−700, which rounds to exactly 1.
const T_MIN: f64 = -700.0;
/// ln 700.
const T_MAX: f64 = 6.551_080_335_043_404;

/// Why a Weibull model could not be made, read, written or fitted.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum WeibullError {
    /// The parameter set or the constants λ, k are unusable.
    #[error("Weibull model: {0}")]
    Invalid(String),
    /// A fit file could not be read or written, or is not a valid fit file.
    #[error("Weibull fit file `{file}`: {problem}")]
    File { file: String, problem: String },
    /// The data do not determine a fit.
    #[error("Weibull fit: {0}")]
    Fit(String),
}

/// Work to separate one carrier–API contact from its Eq. 12 equilibrium to the DEM's
/// adhesion cut-off [J]: the Bradley work from overlap δ (gap −δ) to the cut-off gap
/// (`Bradley::work_to_cutoff(−δ)` = F_c δ + ∫_contact^cut-off F dg), less the Hertz energy
/// 2/5 k_n √R_eff δ^{5/2} stored at δ. This is the energy the DEM's detachment test (b) asks of
/// an API at rest at equilibrium (docs/design.md §3.6). Zero without adhesion.
pub fn separation_work_j(p: &ParamSet) -> f64 {
    if p.adhesion_force_n <= 0.0 {
        return 0.0;
    }
    let r_eff = effective_radius(p.carrier.radius_m(), p.api.radius_m());
    let k_n = normal_stiffness(&p.carrier, &p.api);
    let delta = equilibrium_overlap(p.adhesion_force_n, k_n, r_eff);
    let hertz = NormalLaw::new(k_n, r_eff, effective_mass(p.carrier.mass_kg, p.api.mass_kg), 0.0);
    Bradley::new(p.adhesion_force_n, p.z0_m).work_to_cutoff(-delta) - hertz.energy(delta)
}

/// The energy scale of E* for one parameter set: ln E* = 2 ln(V sin θ) + ln(m_c/2) − ln E_adh.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct EnergyScale {
    /// W_adh of one contact [J].
    pub separation_work_j: f64,
    /// E_adh = N_API · W_adh [J].
    pub adhesion_energy_j: f64,
    /// ln(m_c / 2) − ln E_adh [ln(s²/m²)].
    pub ln_offset: f64,
}

impl EnergyScale {
    pub fn new(p: &ParamSet) -> Result<EnergyScale, WeibullError> {
        let p = p.clone().validate().map_err(|e| WeibullError::Invalid(e.to_string()))?;
        if p.api_count == 0 {
            return Err(WeibullError::Invalid("the parameter set has no APIs (api_count = 0)".into()));
        }
        let w = separation_work_j(&p);
        if !(w.is_finite() && w > 0.0) {
            return Err(WeibullError::Invalid(format!(
                "the adhesion energy must be positive and finite, got W_adh = {w:e} J per contact \
                 (the model needs adhesion, F_c > 0)"
            )));
        }
        let e_adh = p.api_count as f64 * w;
        // In logs: neither m_c/2 nor E_adh is ever divided, so no ratio can overflow.
        let ln_offset = (0.5 * p.carrier.mass_kg).ln() - e_adh.ln();
        if !ln_offset.is_finite() {
            return Err(WeibullError::Invalid("the energy scale m_c / (2 E_adh) is not finite".into()));
        }
        Ok(EnergyScale { separation_work_j: w, adhesion_energy_j: e_adh, ln_offset })
    }

    /// ln E* for an impact, `None` when it has no normal speed (E* = 0). Uses the same sine
    /// as the per-call path, so a fit sees exactly the energies the model evaluates.
    #[inline]
    pub fn ln_ratio(&self, speed_m_s: f64, angle_rad: f64) -> Option<f64> {
        let a = speed_m_s * sin_0_to_half_pi(angle_rad);
        (a > 0.0).then(|| 2.0 * a.ln() + self.ln_offset)
    }
}

/// Where a model loaded from a fit file came from (absent for [`Weibull::new`]).
#[derive(Debug, Clone, PartialEq)]
struct Provenance {
    source: String,
    wall: String,
    fitted_to: FittedTo,
    fit: FitSummary,
}

/// The Weibull model for one parameter set and one (λ, k). Immutable, `Clone + Send + Sync`.
#[derive(Debug, Clone, PartialEq)]
pub struct Weibull {
    params: ParamSet,
    scale_lambda: f64,
    shape_k: f64,
    energy: EnergyScale,
    /// 2k: t = 2k ln(V sin θ) + t_offset.
    two_k: f64,
    /// k (ln(m_c/2) − ln E_adh − ln λ).
    t_offset: f64,
    provenance: Option<Provenance>,
}

impl Weibull {
    /// The model for a parameter set (validated here) and fitted constants: λ > 0 finite,
    /// 0 < k ≤ [`MAX_SHAPE`]. Refuses a parameter set without adhesion or without APIs.
    pub fn new(params: &ParamSet, scale_lambda: f64, shape_k: f64) -> Result<Weibull, WeibullError> {
        if !(scale_lambda.is_finite() && scale_lambda > 0.0) {
            return Err(WeibullError::Invalid(format!("scale_lambda must be positive and finite, got {scale_lambda}")));
        }
        if !(shape_k.is_finite() && shape_k > 0.0 && shape_k <= MAX_SHAPE) {
            return Err(WeibullError::Invalid(format!("shape_k must lie in (0, {MAX_SHAPE}], got {shape_k}")));
        }
        let energy = EnergyScale::new(params)?;
        // |t_offset| ≤ k (|ln_offset| + 710): finite for finite inputs (checked anyway).
        let t_offset = shape_k * (energy.ln_offset - scale_lambda.ln());
        if !t_offset.is_finite() {
            return Err(WeibullError::Invalid("k ln(m_c / (2 E_adh λ)) is not finite".into()));
        }
        Ok(Weibull {
            params: params.clone(),
            scale_lambda,
            shape_k,
            energy,
            two_k: 2.0 * shape_k,
            t_offset,
            provenance: None,
        })
    }

    /// Read and validate a fit file (`docs/weibull.md`): format, version, no unknown fields,
    /// a valid parameter set, finite positive λ and k, the energy definition this code uses.
    /// Files over [`MAX_FILE_BYTES`] are refused before they are read.
    pub fn load(path: impl AsRef<std::path::Path>) -> Result<Weibull, WeibullError> {
        let path = path.as_ref();
        let f = file::read(path)?;
        Self::from_file(&f, &path.display().to_string())
    }

    /// Parse and validate a fit file's bytes (errors name the file `<memory>`).
    pub fn from_slice(bytes: &[u8]) -> Result<Weibull, WeibullError> {
        let f = file::parse(bytes).map_err(|problem| WeibullError::File { file: "<memory>".into(), problem })?;
        Self::from_file(&f, "<memory>")
    }

    fn from_file(f: &WeibullFile, name: &str) -> Result<Weibull, WeibullError> {
        let file_err = |problem: String| WeibullError::File { file: name.to_string(), problem };
        let mut m = Weibull::new(&f.params, f.scale_lambda, f.shape_k).map_err(|e| match e {
            WeibullError::Invalid(s) => file_err(s),
            other => other,
        })?;
        m.provenance = Some(Provenance {
            source: name.to_string(),
            wall: f.wall.clone(),
            fitted_to: f.fitted_to.clone(),
            fit: f.fit.clone(),
        });
        Ok(m)
    }

    pub fn params(&self) -> &ParamSet {
        &self.params
    }
    /// λ, the E* at which η = 1 − 1/e ≈ 0.632.
    pub fn scale_lambda(&self) -> f64 {
        self.scale_lambda
    }
    /// k, the steepness of η against ln E*.
    pub fn shape_k(&self) -> f64 {
        self.shape_k
    }
    /// W_adh of one carrier–API contact [J] ([`separation_work_j`]).
    pub fn separation_work_j(&self) -> f64 {
        self.energy.separation_work_j
    }
    /// E_adh = N_API · W_adh [J].
    pub fn adhesion_energy_j(&self) -> f64 {
        self.energy.adhesion_energy_j
    }
    /// The wall of the table it was fitted to (`None` when made by [`Weibull::new`]).
    pub fn wall(&self) -> Option<&str> {
        self.provenance.as_ref().map(|p| p.wall.as_str())
    }
    /// What it was fitted to (`None` when made by [`Weibull::new`]).
    pub fn fitted_to(&self) -> Option<&FittedTo> {
        self.provenance.as_ref().map(|p| &p.fitted_to)
    }
    /// The fit's quality as the file states it (`None` when made by [`Weibull::new`]).
    pub fn fit_summary(&self) -> Option<&FitSummary> {
        self.provenance.as_ref().map(|p| &p.fit)
    }

    /// E* = E_imp / E_adh of an impact (for docs and tests; not the per-call path).
    pub fn energy_ratio(&self, speed_m_s: f64, angle_rad: f64) -> f64 {
        self.energy.ln_ratio(speed_m_s, angle_rad).map_or(0.0, f64::exp)
    }

    /// η for a validated impact (speed in [0, 1e6] m/s, angle in [0, π/2]).
    #[inline]
    pub fn fraction(&self, speed_m_s: f64, angle_rad: f64) -> f64 {
        let a = speed_m_s * sin_0_to_half_pi(angle_rad);
        if a > 0.0 {
            // a > 0 is positive and finite: ln a is finite; |2k ln a| ≤ 2e3 · 745 and
            // |t_offset| is finite, so t is finite before the clamp.
            let t = (self.two_k * a.ln() + self.t_offset).clamp(T_MIN, T_MAX);
            // 1 − e^−x rather than −expm1(−x): the same to 1e-16 absolute (only the relative
            // precision of η < 1e-8 differs), and `exp` is twice as fast as `exp_m1`.
            1.0 - (-t.exp()).exp()
        } else {
            0.0
        }
    }

    /// η with its parts: south fills to ½ first (as in the DEM), nothing is deposited.
    #[inline]
    pub fn detachment(&self, speed_m_s: f64, angle_rad: f64) -> Detachment {
        let eta = self.fraction(speed_m_s, angle_rad);
        let south = eta.min(0.5);
        Detachment { fraction: eta, north: eta - south, south, deposited: 0.0 }
    }

    /// The model as a fit file, with the given provenance.
    pub fn to_file(
        &self,
        wall: &str,
        fitted_to: FittedTo,
        fit: FitSummary,
        generator: super::table::Generator,
    ) -> WeibullFile {
        WeibullFile {
            format: FORMAT_NAME.into(),
            format_version: FORMAT_VERSION,
            params: self.params.clone(),
            wall: wall.into(),
            scale_lambda: self.scale_lambda,
            shape_k: self.shape_k,
            energy_definition: ENERGY_DEFINITION.into(),
            fitted_to,
            fit,
            generator,
        }
    }
}

impl DetachmentModel for Weibull {
    #[inline]
    fn fraction(&self, impact: &Impact) -> (f64, bool) {
        (Weibull::fraction(self, impact.speed_m_s, impact.angle_rad), false)
    }

    #[inline]
    fn evaluate(&self, impact: &Impact) -> Evaluation {
        Evaluation { detachment: self.detachment(impact.speed_m_s, impact.angle_rad), clamped: false }
    }

    fn carrier_diameter_range_m(&self) -> (f64, f64) {
        let d = self.params.carrier.diameter_m;
        (d, d)
    }

    fn describe(&self) -> String {
        let p = &self.params;
        let origin = match &self.provenance {
            Some(pr) => format!(
                "fit file `{}`, fitted to table `{}` ({}, wall `{}`, {} nodes at w_y = {} rad/s; rmse {:.4}, max |error| {:.4}, {})",
                pr.source,
                pr.fitted_to.table,
                pr.fitted_to.checksum,
                pr.wall,
                pr.fitted_to.nodes_used,
                pr.fitted_to.spin_y_rad_s,
                pr.fit.rmse,
                pr.fit.max_abs_error,
                pr.fit.method
            ),
            None => "constants given directly (no fit file)".to_string(),
        };
        format!(
            "Weibull model eta = 1 - exp(-(E*/lambda)^k), E* = (1/2 m_carrier (V sin theta)^2) / (N_API W_adh), \
             parameter set `{}`: lambda {:.6e}, k {:.6}, m_carrier {:.3e} kg, N_API {}, W_adh {:.4e} J per contact \
             (Eq. 12 overlap to the DEM adhesion cut-off, net of Hertz energy), E_adh {:.4e} J; {}; \
             spin ignored, nothing deposited, south fills to 0.5 first; no range clamping (valid where fitted)",
            p.name,
            self.scale_lambda,
            self.shape_k,
            p.carrier.mass_kg,
            p.api_count,
            self.energy.separation_work_j,
            self.energy.adhesion_energy_j,
            origin
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::FRAC_PI_2;

    #[test]
    fn separation_work_by_hand() {
        // table1: δ = 1.445 nm; F_c δ − 2/5 F_c δ = 0.6 F_c δ (Hertz balances F_c at δ) plus the
        // Bradley tail from contact to the cut-off: F_c z0 · 4/3 (1 − 1/x_c − 1/28 + x_c^−7/28).
        let p = ParamSet::table1();
        let w = separation_work_j(&p);
        let b = Bradley::new(p.adhesion_force_n, p.z0_m);
        let x_c = 1.0 + b.cutoff_gap_m / p.z0_m;
        let tail = p.adhesion_force_n * p.z0_m * 4.0 / 3.0 * (1.0 - 1.0 / x_c - 1.0 / 28.0 + x_c.powi(-7) / 28.0);
        let delta = 1.4452e-9;
        let hand = 0.6 * p.adhesion_force_n * delta + tail;
        assert!((w - hand).abs() / hand < 1e-3, "{w} vs {hand}");
        let mut q = ParamSet::table1();
        q.adhesion_force_n = 0.0;
        assert_eq!(separation_work_j(&q), 0.0);
        assert!(Weibull::new(&q, 1.0, 1.0).is_err());
    }

    #[test]
    fn value_at_the_scale_is_one_minus_one_over_e() {
        let p = ParamSet::table1();
        let m = Weibull::new(&p, 1.0, 2.0).unwrap();
        // Find v with E* = λ = 1 at 90°: ½ m v² = E_adh.
        let v = (2.0 * m.adhesion_energy_j() / p.carrier.mass_kg).sqrt();
        let m = Weibull::new(&p, m.energy_ratio(v, FRAC_PI_2), 2.0).unwrap();
        assert!((m.fraction(v, FRAC_PI_2) - (1.0 - (-1f64).exp())).abs() < 1e-13);
    }

    #[test]
    fn parts_add_up_and_south_fills_first() {
        let m = Weibull::new(&ParamSet::table1(), 1e3, 1.5).unwrap();
        for v in [0.0, 0.5, 2.0, 5.0, 10.0, 40.0] {
            let d = m.detachment(v, 1.0);
            assert_eq!(d.north + d.south, d.fraction);
            assert!(d.south <= 0.5 && (d.north == 0.0 || d.south == 0.5));
            assert_eq!(d.deposited, 0.0);
        }
    }
}
