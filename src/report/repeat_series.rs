//! `wallimpact-dem repeat`: K successive DEM impacts of one agglomerate per seed, followed
//! through its drug load — the remaining fraction, η of each impact and the coverage at each
//! impact, as the mean over seeds and per seed (markdown), and every impact in full (JSON).
//! (`report::repeat` is the other repeated-impact report: a coverage-aware table against it.)

use std::fmt::Write as _;

use serde_json::json;

use super::error::ReportError;
use crate::dem::{self, ImpactConfig, RepeatImpact, RepeatOptions};

/// Every seed's series under the same conditions.
pub struct RepeatSeries {
    /// The conditions of every impact (its `seed` is the last one run).
    pub cfg: ImpactConfig,
    pub opts: RepeatOptions,
    /// The impact angle as the user gave it [degrees] (the config holds radians).
    pub angle_deg: f64,
    /// Changing conditions (speed m/s, angle °, w_y rad/s) per impact, when given (then `cfg`'s
    /// speed, angle and spin are those of impact 1).
    pub sequence: Vec<(f64, f64, f64)>,
    pub runs: Vec<(u64, Vec<RepeatImpact>)>,
}

/// One line of the mean over seeds, after impact k.
struct MeanRow {
    impact: usize,
    remaining: Option<f64>,
    eta: Option<f64>,
    coverage: Option<f64>,
    seeds_with_apis: usize,
}

/// Runs `opts.impacts` impacts for each seed; `progress` hears of every impact.
pub fn run(
    cfg: &ImpactConfig,
    opts: RepeatOptions,
    angle_deg: f64,
    seeds: &[u64],
    progress: &mut dyn FnMut(u64, &RepeatImpact),
) -> Result<RepeatSeries, ReportError> {
    let mut cfg = cfg.clone();
    let mut runs = Vec::with_capacity(seeds.len());
    for &seed in seeds {
        cfg.seed = seed;
        let series = dem::repeat_impacts(&cfg, &opts, &mut |r| progress(seed, r))
            .map_err(|source| ReportError::Seed { seed, source })?;
        runs.push((seed, series));
    }
    Ok(RepeatSeries { cfg, opts, angle_deg, sequence: Vec::new(), runs })
}

/// A sequence of changing conditions (speed m/s, angle °, w_y rad/s per impact) for each seed
/// ([`dem::sequence_impacts`], the reference sequence of docs/repeated-impacts.md); `cfg`
/// gives everything else.
pub fn run_sequence(
    cfg: &ImpactConfig,
    sequence: &[(f64, f64, f64)],
    reorient: bool,
    seeds: &[u64],
    progress: &mut dyn FnMut(u64, &RepeatImpact),
) -> Result<RepeatSeries, ReportError> {
    let first = *sequence.first().ok_or(ReportError::Options("a sequence needs at least one impact".into()))?;
    let mut runs = Vec::with_capacity(seeds.len());
    let mut cfgs: Vec<ImpactConfig> = sequence
        .iter()
        .map(|&(v, a, w)| ImpactConfig { speed_m_s: v, angle_rad: a.to_radians(), spin_y_rad_s: w, ..cfg.clone() })
        .collect();
    for &seed in seeds {
        for c in &mut cfgs {
            c.seed = seed;
        }
        let series = dem::sequence_impacts(&cfgs, reorient, &mut |r| progress(seed, r))
            .map_err(|source| ReportError::Seed { seed, source })?;
        runs.push((seed, series));
    }
    let opts = RepeatOptions { impacts: sequence.len() as u32, reorient };
    Ok(RepeatSeries { cfg: cfgs[0].clone(), opts, angle_deg: first.1, sequence: sequence.to_vec(), runs })
}

// η is no datum for a bare carrier: its 0 is a convention, left out of the mean and shown as
// "bare".
fn remaining(r: &RepeatImpact) -> Option<f64> {
    r.remaining_fraction
}
fn eta(r: &RepeatImpact) -> Option<f64> {
    (r.apis_before > 0).then_some(r.detached_fraction)
}
fn coverage(r: &RepeatImpact) -> Option<f64> {
    Some(r.coverage)
}

impl RepeatSeries {
    /// The full lattice's API count (the coverage's denominator).
    pub fn full_api_count(&self) -> u32 {
        self.cfg.api_count.unwrap_or(self.cfg.params.api_count)
    }

    fn seeds(&self) -> Vec<u64> {
        self.runs.iter().map(|(s, _)| *s).collect()
    }

    /// Mean of `f` at impact k over the seeds where it is defined.
    fn mean(&self, f: fn(&RepeatImpact) -> Option<f64>, k: usize) -> Option<f64> {
        let v: Vec<f64> = self.runs.iter().filter_map(|(_, s)| f(&s[k])).collect();
        (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64)
    }

    fn per_seed(&self, f: fn(&RepeatImpact) -> Option<f64>, k: usize) -> String {
        self.runs
            .iter()
            .map(|(_, s)| f(&s[k]).map_or("bare".to_string(), |v| format!("{v:.4}")))
            .collect::<Vec<_>>()
            .join(" / ")
    }

    fn means(&self) -> Vec<MeanRow> {
        (0..self.opts.impacts as usize)
            .map(|k| MeanRow {
                impact: k + 1,
                remaining: self.mean(remaining, k),
                eta: self.mean(eta, k),
                coverage: self.mean(coverage, k),
                seeds_with_apis: self.runs.iter().filter(|(_, s)| s[k].apis_before > 0).count(),
            })
            .collect()
    }

    /// The conditions in one line, then per impact k the means over seeds and every seed's value.
    pub fn markdown(&self) -> String {
        let (cfg, opts) = (&self.cfg, &self.opts);
        let fmt = |x: Option<f64>| x.map_or("n/a".to_string(), |v| format!("{v:.4}"));
        let mut s = String::new();
        // Writing to a String cannot fail.
        let conditions = if self.sequence.is_empty() {
            format!("{} m/s {}° w_y {} rad/s", cfg.speed_m_s, self.angle_deg, cfg.spin_y_rad_s)
        } else {
            let each: Vec<String> = self.sequence.iter().map(|(v, a, w)| format!("{v} m/s {a}° w_y {w}")).collect();
            format!("impacts {}", each.join(" → "))
        };
        let _ = writeln!(
            s,
            "{} {conditions}, {} wall, full lattice {} APIs, coverage at impact 1 {}, {} between impacts; seeds {}\n",
            cfg.params.name,
            cfg.wall,
            self.full_api_count(),
            cfg.coverage,
            if opts.reorient { "random reorientation" } else { "no reorientation" },
            self.seeds().iter().map(u64::to_string).collect::<Vec<_>>().join(", ")
        );
        s.push_str(
            "| k | remaining after k (mean) | per seed | η of impact k (mean over loaded carriers) | per seed | coverage at k (mean) | per seed |\n",
        );
        s.push_str("|---|---|---|---|---|---|---|\n");
        for (k, m) in self.means().iter().enumerate() {
            let _ = writeln!(
                s,
                "| {} | {} | {} | {} | {} | {} | {} |",
                m.impact,
                fmt(m.remaining),
                self.per_seed(remaining, k),
                fmt(m.eta),
                self.per_seed(eta, k),
                fmt(m.coverage),
                self.per_seed(coverage, k)
            );
        }
        s
    }

    /// Every impact (summary and full outcome) and the means, as one JSON document.
    pub fn json(&self, command_line: &str) -> serde_json::Value {
        let (cfg, opts) = (&self.cfg, &self.opts);
        let mean_rows: Vec<_> = self
            .means()
            .iter()
            .map(|m| {
                json!({
                    "impact": m.impact,
                    "remaining_fraction": m.remaining,
                    "detached_fraction": m.eta,
                    "seeds_with_apis": m.seeds_with_apis,
                    "coverage": m.coverage,
                })
            })
            .collect();
        json!({
            "command_line": command_line,
            "params": cfg.params,
            "speed_m_s": cfg.speed_m_s,
            "angle_rad": cfg.angle_rad,
            "spin_y_rad_s": cfg.spin_y_rad_s,
            "wall": cfg.wall,
            "full_api_count": self.full_api_count(),
            "initial_coverage": cfg.coverage,
            "reorient": opts.reorient,
            "impacts": opts.impacts,
            "seeds": self.seeds(),
            "dem_settings": cfg.settings,
            "mean": mean_rows,
            "runs": self.runs.iter().map(|(seed, s)| json!({ "seed": seed, "impacts": s })).collect::<Vec<_>>(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::ParamSet;

    fn series(apis: u32, seeds: &[u64]) -> RepeatSeries {
        let mut cfg = ImpactConfig::new(ParamSet::table1(), 10.0, 45f64.to_radians());
        cfg.api_count = Some(apis);
        cfg.settings.readings_after_off_s = vec![];
        let mut heard = 0;
        let s = run(&cfg, RepeatOptions { impacts: 2, reorient: true }, 45.0, seeds, &mut |_, _| heard += 1).unwrap();
        assert_eq!(heard, 2 * seeds.len(), "progress hears every impact");
        s
    }

    #[test]
    fn means_are_over_the_seeds_and_a_bare_carrier_has_no_eta() {
        let s = series(40, &[1, 2]);
        let text = s.markdown();
        let rows: Vec<&str> = text.lines().filter(|l| l.starts_with("| 1 ") || l.starts_with("| 2 ")).collect();
        assert_eq!(rows.len(), 2, "{text}");
        let mean = (s.runs[0].1[0].remaining_fraction.unwrap() + s.runs[1].1[0].remaining_fraction.unwrap()) / 2.0;
        assert!(rows[0].starts_with(&format!("| 1 | {mean:.4} | ")), "{text}");
        let doc = s.json("cmd");
        assert_eq!(doc["mean"].as_array().unwrap().len(), 2);
        assert_eq!(doc["seeds"], json!([1, 2]));
        assert_eq!(doc["full_api_count"], json!(40));
        assert!((doc["mean"][0]["remaining_fraction"].as_f64().unwrap() - mean).abs() < 1e-15);

        // No APIs: η is no datum (shown "bare", left out of the mean: n/a), the coverage is 0.
        let bare = series(0, &[1]);
        let text = bare.markdown();
        assert!(text.contains("| 1 | n/a | bare | n/a | bare | 0.0000 | 0.0000 |"), "{text}");
        assert!(bare.json("cmd")["mean"][0]["detached_fraction"].is_null());
    }
}
