//! Parameter sets: every physical input of the carrier–API–wall system (docs/design.md §3.1).
//!
//! One type describes a closed-form model, a DEM scene and the provenance of a table, so that
//! a table always carries the exact physics it was made with. Two presets exist:
//! [`ParamSet::table1`] (the paper's Table 1) and [`ParamSet::tong2015`] (the paper's Sec. 3).
//! Construction through [`ParamSet::validate`] rejects unphysical values with a message instead
//! of letting a NaN appear later.

use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// Errors in a parameter set: which field, what is wrong.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("invalid parameter `{field}`: {reason}")]
pub struct ParamError {
    pub field: String,
    pub reason: String,
}

fn err(field: &str, reason: impl Into<String>) -> ParamError {
    ParamError { field: field.to_string(), reason: reason.into() }
}

/// One sphere's (or the wall's) material and size.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Material {
    pub diameter_m: f64,
    pub mass_kg: f64,
    pub youngs_modulus_pa: f64,
    pub poisson_ratio: f64,
}

impl Material {
    pub fn radius_m(&self) -> f64 {
        0.5 * self.diameter_m
    }
    /// Shear modulus G = E / (2 (1 + ν)).
    pub fn shear_modulus_pa(&self) -> f64 {
        self.youngs_modulus_pa / (2.0 * (1.0 + self.poisson_ratio))
    }
    /// Moment of inertia of a solid sphere, 2/5 m R².
    pub fn inertia_kg_m2(&self) -> f64 {
        0.4 * self.mass_kg * self.radius_m() * self.radius_m()
    }
    /// A sphere of the given diameter and density.
    pub fn from_density(diameter_m: f64, density_kg_m3: f64, youngs_modulus_pa: f64, poisson_ratio: f64) -> Self {
        let r = 0.5 * diameter_m;
        Material { diameter_m, mass_kg: density_kg_m3 * 4.0 / 3.0 * PI * r * r * r, youngs_modulus_pa, poisson_ratio }
    }

    fn validate(&self, name: &str, needs_size: bool) -> Result<(), ParamError> {
        let f = |s: &str| format!("{name}.{s}");
        if needs_size {
            if !(self.diameter_m.is_finite() && self.diameter_m > 0.0) {
                return Err(err(
                    &f("diameter_m"),
                    format!("must be a positive finite length, got {}", self.diameter_m),
                ));
            }
            if !(self.mass_kg.is_finite() && self.mass_kg > 0.0) {
                return Err(err(&f("mass_kg"), format!("must be a positive finite mass, got {}", self.mass_kg)));
            }
        }
        if !(self.youngs_modulus_pa.is_finite() && self.youngs_modulus_pa > 0.0) {
            return Err(err(
                &f("youngs_modulus_pa"),
                format!("must be positive and finite, got {}", self.youngs_modulus_pa),
            ));
        }
        if !(self.poisson_ratio.is_finite() && self.poisson_ratio > -1.0 && self.poisson_ratio < 0.5) {
            return Err(err(&f("poisson_ratio"), format!("must lie in (-1, 0.5), got {}", self.poisson_ratio)));
        }
        Ok(())
    }
}

/// Damping coefficients γn, γt of Eq. 3–4 (the paper's convention: f = √δ √R_eff m_eff γ v,
/// so γ has units 1/(m·s)).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Damping {
    pub normal: f64,
    pub tangential: f64,
}

/// The full physical parameter set of one carrier–API system and its wall.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ParamSet {
    /// Preset name or a user label ("table1", "tong2015", "custom").
    pub name: String,
    pub carrier: Material,
    pub api: Material,
    /// Wall material: only E and ν are used (diameter and mass are ignored, set them to 0).
    pub wall: Material,
    /// Number of APIs on a full monolayer (Eq. 8 gives the coverage).
    pub api_count: u32,
    /// Maximum carrier–API adhesion force F_c of Eq. 7, at z ≤ z0 [N].
    pub adhesion_force_n: f64,
    /// Bradley equilibrium separation z0 [m].
    pub z0_m: f64,
    /// The closed form's adhesion cut-off distance (Eq. 16, 25–30) [m]; not the DEM's range.
    pub z_cutoff_m: f64,
    /// Coulomb friction coefficient μ (the paper gives none; ours is 0.3).
    pub friction: f64,
    /// Damping of every sphere–sphere contact and of the carrier–wall contact.
    pub damping: Damping,
    /// Table 1's literal API–wall damping for the sticky wall (used only by the
    /// `sticky-damping` wall option, kept for comparison with the paper).
    pub sticky_api_wall_damping: Damping,
    /// Damping of the contacts an API takes part in (carrier–API, API–API, API on the elastic
    /// wall), when it differs from `damping` (a lossier API contact, docs/physics.md); `None`
    /// (the presets): `damping`. Left out of the file while `None`, so older tables keep
    /// their checksums.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub api_contact_damping: Option<Damping>,
    /// Whether two APIs adhere to each other (Bradley with the carrier–API surface energy);
    /// true in the presets. Left out of the file while true.
    #[serde(default = "yes", skip_serializing_if = "is_true")]
    pub api_api_adhesion: bool,
}

fn yes() -> bool {
    true
}

fn is_true(b: &bool) -> bool {
    *b
}

impl ParamSet {
    /// The paper's Table 1 (Cui et al. materials): 882 APIs, F_c = 2.58e-7 N.
    pub fn table1() -> Self {
        let carrier = Material { diameter_m: 100e-6, mass_kg: 1.31e-9, youngs_modulus_pa: 63e9, poisson_ratio: 0.24 };
        ParamSet {
            name: "table1".into(),
            carrier,
            api: Material { diameter_m: 5e-6, mass_kg: 8.44e-14, youngs_modulus_pa: 2.15e9, poisson_ratio: 0.3 },
            wall: Material { diameter_m: 0.0, mass_kg: 0.0, ..carrier },
            api_count: 882,
            adhesion_force_n: 2.58e-7,
            z0_m: 4e-10,
            z_cutoff_m: 1e-9,
            friction: 0.3,
            damping: Damping { normal: 0.3, tangential: 0.15 },
            sticky_api_wall_damping: Damping { normal: 6e14, tangential: 6e20 },
            api_contact_damping: None,
            api_api_adhesion: true,
        }
    }

    /// The paper's Sec. 3 set (Tong et al. 2015): one material, 2650 kg/m³, 24 GPa, ν 0.3,
    /// F_c = 2.99e-9 N, α = 15 % (242 APIs).
    pub fn tong2015() -> Self {
        let carrier = Material::from_density(100e-6, 2650.0, 24e9, 0.3);
        let api = Material::from_density(5e-6, 2650.0, 24e9, 0.3);
        ParamSet {
            name: "tong2015".into(),
            carrier,
            api,
            wall: Material { diameter_m: 0.0, mass_kg: 0.0, ..carrier },
            api_count: 242,
            adhesion_force_n: 2.99e-9,
            ..Self::table1()
        }
    }

    /// A preset by name: `table1` or `tong2015`.
    pub fn preset(name: &str) -> Result<Self, ParamError> {
        match name {
            "table1" => Ok(Self::table1()),
            "tong2015" => Ok(Self::tong2015()),
            other => Err(err("preset", format!("unknown preset `{other}` (known: table1, tong2015)"))),
        }
    }

    /// Check every field; returns the set unchanged when it is physical.
    pub fn validate(self) -> Result<Self, ParamError> {
        self.carrier.validate("carrier", true)?;
        self.api.validate("api", true)?;
        self.wall.validate("wall", false)?;
        if self.api.diameter_m >= self.carrier.diameter_m {
            return Err(err("api.diameter_m", "an API must be smaller than its carrier"));
        }
        let pos = |v: f64, f: &str| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(err(f, format!("must be positive and finite, got {v}")))
            }
        };
        let nonneg = |v: f64, f: &str| {
            if v.is_finite() && v >= 0.0 {
                Ok(())
            } else {
                Err(err(f, format!("must be non-negative and finite, got {v}")))
            }
        };
        nonneg(self.adhesion_force_n, "adhesion_force_n")?;
        pos(self.z0_m, "z0_m")?;
        nonneg(self.z_cutoff_m, "z_cutoff_m")?;
        nonneg(self.friction, "friction")?;
        nonneg(self.damping.normal, "damping.normal")?;
        nonneg(self.damping.tangential, "damping.tangential")?;
        nonneg(self.sticky_api_wall_damping.normal, "sticky_api_wall_damping.normal")?;
        nonneg(self.sticky_api_wall_damping.tangential, "sticky_api_wall_damping.tangential")?;
        if let Some(d) = self.api_contact_damping {
            nonneg(d.normal, "api_contact_damping.normal")?;
            nonneg(d.tangential, "api_contact_damping.tangential")?;
        }
        Ok(self)
    }

    /// Degree of coverage α of Eq. 8 for a given API count.
    pub fn coverage(&self, api_count: u32) -> f64 {
        let (dc, da) = (self.carrier.diameter_m, self.api.diameter_m);
        api_count as f64 * 0.25 * da * da / ((dc + da) * (dc + da))
    }

    /// API count giving coverage α (Eq. 8 inverted, rounded to the nearest integer).
    pub fn api_count_for_coverage(&self, coverage: f64) -> u32 {
        let (dc, da) = (self.carrier.diameter_m, self.api.diameter_m);
        (coverage * (dc + da) * (dc + da) / (0.25 * da * da)).round().max(0.0) as u32
    }

    /// The same system with a carrier of diameter `diameter_m` (docs/design.md §8): the
    /// carrier keeps its density (mass ∝ d³) and material, the degree of coverage α of Eq. 8
    /// is kept (so `api_count` = 4α (d_c + d_API)² / d_API², rounded: 882 → 338 at 60 µm and
    /// 1682 at 140 µm for table1), F_c scales with R_eff of the carrier–API pair (the same
    /// surface energy ψ), and the APIs, the wall and every other field are unchanged. The
    /// preset's own diameter gives the set back bit for bit.
    pub fn with_carrier_diameter(&self, diameter_m: f64) -> Result<ParamSet, ParamError> {
        if !(diameter_m.is_finite() && diameter_m > 0.0) {
            return Err(err("carrier.diameter_m", format!("must be a positive finite length, got {diameter_m}")));
        }
        if diameter_m <= self.api.diameter_m {
            return Err(err(
                "carrier.diameter_m",
                format!("{diameter_m} m is not larger than the API ({} m)", self.api.diameter_m),
            ));
        }
        if diameter_m == self.carrier.diameter_m {
            return Ok(self.clone());
        }
        let ratio = diameter_m / self.carrier.diameter_m;
        let alpha = self.coverage(self.api_count);
        let psi = self.surface_energy_psi();
        let mut p = self.clone();
        p.carrier.diameter_m = diameter_m;
        p.carrier.mass_kg = self.carrier.mass_kg * ratio * ratio * ratio;
        p.api_count = p.api_count_for_coverage(alpha);
        p.adhesion_force_n =
            4.0 * PI * psi * crate::physics::mixing::effective_radius(p.carrier.radius_m(), p.api.radius_m());
        p.validate()
    }

    /// Bradley surface-energy parameter ψ from F_c of the carrier–API pair:
    /// F_c = (16/3) π ψ R_eff · (3/4) = 4 π ψ R_eff (Eq. 7 at z = z0).
    pub fn surface_energy_psi(&self) -> f64 {
        self.adhesion_force_n
            / (4.0 * PI * crate::physics::mixing::effective_radius(self.carrier.radius_m(), self.api.radius_m()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn presets_validate() {
        ParamSet::table1().validate().unwrap();
        ParamSet::tong2015().validate().unwrap();
    }

    #[test]
    fn table1_coverage_is_half() {
        let p = ParamSet::table1();
        assert!((p.coverage(882) - 0.5).abs() < 0.001);
        assert_eq!(p.api_count_for_coverage(0.5), 882);
        // tong2015: α = 15 % → 242 APIs
        // tong2015: the paper states α = 15 % and 242 APIs; Eq. 8 gives 13.7 % for 242
        // (15 % would be 265). We keep the stated count; docs/physics.md notes the mismatch.
        let t = ParamSet::tong2015();
        assert_eq!(t.api_count, 242);
        assert!((t.coverage(242) - 0.1372).abs() < 0.001);
    }

    #[test]
    fn bad_values_are_errors_with_field_names() {
        let mut p = ParamSet::table1();
        p.carrier.youngs_modulus_pa = -1.0;
        let e = p.validate().unwrap_err();
        assert_eq!(e.field, "carrier.youngs_modulus_pa");
        let mut p = ParamSet::table1();
        p.api.poisson_ratio = 0.5;
        assert_eq!(p.validate().unwrap_err().field, "api.poisson_ratio");
        let mut p = ParamSet::table1();
        p.friction = f64::NAN;
        assert!(p.validate().unwrap_err().to_string().contains("friction"));
        assert!(ParamSet::preset("nope").is_err());
    }

    #[test]
    fn carrier_diameter_keeps_density_coverage_and_surface_energy() {
        let p = ParamSet::table1();
        assert_eq!(p.with_carrier_diameter(100e-6).unwrap(), p);
        for (d_um, n) in [(60.0, 338), (140.0, 1682), (50.0, 242), (200.0, 3362)] {
            let q = p.with_carrier_diameter(d_um * 1e-6).unwrap();
            assert_eq!(q.api_count, n, "{d_um} µm");
            let r = d_um / 100.0;
            assert!((q.carrier.mass_kg / (p.carrier.mass_kg * r * r * r) - 1.0).abs() < 1e-12);
            assert!((q.surface_energy_psi() / p.surface_energy_psi() - 1.0).abs() < 1e-12);
            // R_eff = R1 R2 / (R1 + R2) by hand at 60 µm: 30·2.5/32.5 µm against 50·2.5/52.5 µm.
            if d_um == 60.0 {
                let want = 2.58e-7 * (30.0 * 2.5 / 32.5) / (50.0 * 2.5 / 52.5);
                assert!((q.adhesion_force_n / want - 1.0).abs() < 1e-12);
            }
            assert_eq!(q.api, p.api);
        }
        assert!(p.with_carrier_diameter(f64::NAN).is_err());
        assert!(p.with_carrier_diameter(-1e-6).is_err());
        assert!(p.with_carrier_diameter(5e-6).is_err());
    }

    #[test]
    fn tong2015_masses_from_density() {
        let t = ParamSet::tong2015();
        assert!((t.carrier.mass_kg - 1.3875e-9).abs() / 1.3875e-9 < 1e-3);
        assert!((t.api.mass_kg - 1.7344e-13).abs() / 1.7344e-13 < 1e-3);
    }

    #[test]
    fn serde_roundtrip() {
        let p = ParamSet::tong2015();
        let s = serde_json::to_string(&p).unwrap();
        let q: ParamSet = serde_json::from_str(&s).unwrap();
        assert_eq!(p, q);
    }
}
