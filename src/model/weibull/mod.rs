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

pub use file::{
    FileProblem, FitSummary, FittedTo, WeibullFile, ENERGY_DEFINITION, FORMAT_NAME, FORMAT_VERSION, MAX_FILE_BYTES,
};
pub use fit::{fit, fit_table, FitOutcome, TableFit, FIT_METHOD};

use super::closed_form::sin_0_to_half_pi;
use super::{Detachment, DetachmentModel, Evaluation, Impact, ReboundState};
use crate::params::ParamSet;
use crate::physics::adhesion::Bradley;
use crate::physics::mixing::{effective_mass, effective_radius, equilibrium_overlap, normal_stiffness};
use crate::physics::normal::NormalLaw;
use std::f64::consts::PI;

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
    File { file: String, problem: FileProblem },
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
    /// What a carrier of another diameter is made from.
    sizing: Sizing,
    provenance: Option<Provenance>,
}

/// The diameter-independent inputs of E* for a carrier of diameter d built as
/// `ParamSet::with_carrier_diameter` builds it (docs/design.md §8): the same density (m_c ∝ d³),
/// coverage α (Eq. 8 API count), surface energy ψ (F_c = 4π ψ R_eff), APIs and materials.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Sizing {
    own_diameter_m: f64,
    own_mass_kg: f64,
    api_diameter_m: f64,
    coverage: f64,
    surface_energy_psi: f64,
    normal_stiffness_pa: f64,
    z0_m: f64,
    /// ∫ of the Bradley shape from contact to the cut-off, in units of F_c z0 (diameter-free).
    bradley_tail_per_fc_z0: f64,
    range_m: (f64, f64),
}

impl Sizing {
    fn new(p: &ParamSet) -> Sizing {
        Sizing {
            own_diameter_m: p.carrier.diameter_m,
            own_mass_kg: p.carrier.mass_kg,
            api_diameter_m: p.api.diameter_m,
            coverage: p.coverage(p.api_count),
            surface_energy_psi: p.surface_energy_psi(),
            normal_stiffness_pa: normal_stiffness(&p.carrier, &p.api),
            z0_m: p.z0_m,
            // F_c z0 = 1 · 1: Bradley's work from contact is then the bare shape integral.
            bradley_tail_per_fc_z0: Bradley::new(1.0, 1.0).work_to_cutoff(0.0),
            range_m: super::sized_range_m(p.api.diameter_m, p.carrier.diameter_m),
        }
    }

    /// ln(m_c / 2) − ln E_adh of a carrier of diameter d: the arithmetic of
    /// `EnergyScale::new(&p.with_carrier_diameter(d))` without building a parameter set (no
    /// allocation). `None` when the sized carrier holds no API (Eq. 8 rounds to 0).
    #[inline]
    fn ln_offset(&self, carrier_diameter_m: f64) -> Option<f64> {
        let (dc, da) = (carrier_diameter_m, self.api_diameter_m);
        let ratio = dc / self.own_diameter_m;
        let mass_kg = self.own_mass_kg * ratio * ratio * ratio;
        let api_count = (self.coverage * (dc + da) * (dc + da) / (0.25 * da * da)).round().max(0.0) as u32;
        let r_eff = effective_radius(0.5 * dc, 0.5 * da);
        let f_c = 4.0 * PI * self.surface_energy_psi * r_eff;
        let k_n = self.normal_stiffness_pa;
        let delta = equilibrium_overlap(f_c, k_n, r_eff);
        // separation_work_j: Bradley work from overlap δ to the cut-off, less the Hertz energy.
        let tail = f_c * self.z0_m * self.bradley_tail_per_fc_z0;
        let hertz = 0.4 * (k_n * r_eff.sqrt()) * delta * delta * delta.sqrt();
        let w = (f_c * delta + tail) - hertz;
        let e_adh = api_count as f64 * w;
        (api_count > 0 && e_adh > 0.0 && e_adh.is_finite()).then(|| (0.5 * mass_kg).ln() - e_adh.ln())
    }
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
            sizing: Sizing::new(params),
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
        let file_err = |problem: FileProblem| WeibullError::File { file: name.to_string(), problem };
        let mut m = Weibull::new(&f.params, f.scale_lambda, f.shape_k).map_err(|e| match e {
            WeibullError::Invalid(s) => file_err(FileProblem::Invalid(s)),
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
        self.fraction_at(self.t_offset, speed_m_s, angle_rad)
    }

    /// η with the exponent's offset of one carrier (`t_offset` finite).
    #[inline]
    fn fraction_at(&self, t_offset: f64, speed_m_s: f64, angle_rad: f64) -> f64 {
        let a = speed_m_s * sin_0_to_half_pi(angle_rad);
        if a > 0.0 {
            // a > 0 is positive and finite: ln a is finite; |2k ln a| ≤ 2e3 · 745 and
            // |t_offset| is finite, so t is finite before the clamp.
            let t = (self.two_k * a.ln() + t_offset).clamp(T_MIN, T_MAX);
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
        split(self.fraction(speed_m_s, angle_rad))
    }

    /// η and its parts for a carrier of diameter `d` in the model's range: the same λ and k,
    /// E* of the sized carrier (its mass, API count and W_adh). A carrier holding no API
    /// detaches nothing.
    #[inline]
    fn sized_detachment(&self, carrier_diameter_m: f64, speed_m_s: f64, angle_rad: f64) -> Detachment {
        match self.sizing.ln_offset(carrier_diameter_m) {
            // The same expression as Weibull::new's t_offset.
            Some(ln_offset) => {
                let t_offset = self.shape_k * (ln_offset - self.scale_lambda.ln());
                split(self.fraction_at(t_offset, speed_m_s, angle_rad))
            }
            None => Detachment::default(),
        }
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

/// South fills to ½ first, the rest is north; nothing deposited.
#[inline]
fn split(eta: f64) -> Detachment {
    let south = eta.min(0.5);
    Detachment { fraction: eta, north: eta - south, south, deposited: 0.0 }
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

    /// Just above the API to 1 cm (or the own carrier, if larger): E* is defined for any
    /// carrier larger than its APIs. λ and k stay those fitted at the own diameter, so away
    /// from it the answer rests on E* alone carrying the size (docs/design.md §8).
    fn carrier_diameter_range_m(&self) -> (f64, f64) {
        self.sizing.range_m
    }

    /// E* of the sized carrier (mass ∝ d³, Eq. 8 count, W_adh from its F_c and δ), same λ, k;
    /// the own diameter (to [`DIAMETER_MATCH`](crate::model::DIAMETER_MATCH)) takes the precomputed path. No rebound.
    #[inline]
    fn evaluate_sized(
        &self,
        impact: &Impact,
        _remaining: f64,
        carrier_diameter_m: f64,
    ) -> (Evaluation, Option<ReboundState>) {
        match crate::model::other_diameter(carrier_diameter_m, self.sizing.own_diameter_m, self.sizing.range_m) {
            None => (self.evaluate(impact), None),
            Some((d, clamped)) => {
                (Evaluation { detachment: self.sized_detachment(d, impact.speed_m_s, impact.angle_rad), clamped }, None)
            }
        }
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

    /// At another diameter the model answers as one made (same λ, k) for that carrier, to
    /// rounding: the per-call path forms the same quantities in the same order, except the
    /// Bradley tail, taken as F_c z0 times the shape integral.
    #[test]
    fn sized_equals_a_model_made_for_that_carrier() {
        for (p, lambda, k) in [(ParamSet::table1(), 0.8, 1.3), (ParamSet::tong2015(), 2.0, 0.9)] {
            let own = Weibull::new(&p, lambda, k).unwrap();
            for d_um in [5.01, 20.0, 50.0, 60.0, 99.99, 140.0, 200.0, 1000.0, 10_000.0] {
                let d = d_um * 1e-6;
                let q = p.with_carrier_diameter(d).unwrap();
                let made = Weibull::new(&q, lambda, k).unwrap();
                let ln_made = made.energy.ln_offset;
                let ln_sized = own.sizing.ln_offset(d).unwrap();
                assert!((ln_sized - ln_made).abs() < 1e-13 * ln_made.abs().max(1.0), "{d_um}: {ln_sized} vs {ln_made}");
                for &v in &[0.3, 1.0, 5.0, 13.0, 20.0, 100.0] {
                    for j in 1..=6 {
                        let i = Impact { speed_m_s: v, angle_rad: j as f64 * FRAC_PI_2 / 6.0, spin_y_rad_s: 0.0 };
                        let (e, r) = own.evaluate_sized(&i, 1.0, d);
                        let want = made.evaluate(&i).detachment;
                        assert!(!e.clamped && r.is_none());
                        assert!((e.detachment.fraction - want.fraction).abs() < 1e-12, "{d_um} µm {i:?}");
                        assert_eq!(e.detachment.north + e.detachment.south, e.detachment.fraction);
                    }
                }
            }
            let i = Impact { speed_m_s: 10.0, angle_rad: 1.0, spin_y_rad_s: 0.0 };
            assert_eq!(own.evaluate_sized(&i, 1.0, p.carrier.diameter_m).0, own.evaluate(&i));
            let (big, _) = own.evaluate_sized(&i, 1.0, 1.0);
            assert!(big.clamped && big.detachment == own.evaluate_sized(&i, 1.0, 1e-2).0.detachment);
        }
    }

    /// By hand: E* = ½ m_c V² / (N_API W_adh) with m_c ∝ d³, N_API ∝ (d + d_API)² and W_adh
    /// nearly constant (F_c and δ follow R_eff, which tends to R_API): E* grows about ∝ d, so
    /// η rises with d at a fixed impact (60 < 100 < 140 µm at 3 m/s head-on).
    #[test]
    fn sized_energy_ratio_grows_with_the_carrier() {
        let m = Weibull::new(&ParamSet::table1(), 2e4, 1.5).unwrap();
        let i = Impact { speed_m_s: 3.0, angle_rad: FRAC_PI_2, spin_y_rad_s: 0.0 };
        let eta = |d: f64| m.evaluate_sized(&i, 1.0, d).0.detachment.fraction;
        assert!(
            eta(60e-6) < eta(100e-6) && eta(100e-6) < eta(140e-6),
            "{} {} {}",
            eta(60e-6),
            eta(100e-6),
            eta(140e-6)
        );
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
