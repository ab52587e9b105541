//! `wallimpact-dem eval`: a detachment model (closed form, table or Weibull fit) on a small
//! speed × angle grid as a markdown table, optionally beside a second model.

use std::fmt::Write;

use super::error::ReportError;
use crate::model::closed_form::ClosedForm;
use crate::model::weibull::Weibull;
use crate::model::{DetachmentModel, Impact};
use crate::params::ParamSet;

/// `closed-form` (of the parameter preset `preset`), a Weibull fit file (a name ending in
/// `.weibull.json`) or any table file (one carrier, a diameter axis, a history table).
pub fn load_model(name: &str, preset: &str) -> Result<Box<dyn DetachmentModel>, ReportError> {
    Ok(if name == "closed-form" {
        Box::new(ClosedForm::new(ParamSet::preset(preset)?)?)
    } else if name.ends_with(".weibull.json") {
        Box::new(Weibull::load(name)?)
    } else {
        // any table file: one carrier, a diameter axis (answered at its reference carrier) or a
        // history table (a fresh carrier)
        crate::model::table::load_model(name)?
    })
}

/// η of `model` at every speed [m/s] × angle [degrees] at spin `spin_y_rad_s`, as a markdown
/// table after the model's description; with `other`, each cell shows both and their
/// difference (other − model). `*` marks an input clamped to a table's axes.
pub fn markdown(
    model: &dyn DetachmentModel,
    other: Option<&dyn DetachmentModel>,
    speeds_m_s: &[f64],
    angles_deg: &[f64],
    spin_y_rad_s: f64,
) -> Result<String, ReportError> {
    let mut s = String::new();
    // Writing to a String cannot fail.
    let _ = writeln!(s, "{}", model.describe());
    if let Some(o) = other {
        let _ = writeln!(s, "against {}\n", o.describe());
        let _ = writeln!(
            s,
            "detached fraction η at w_y = {spin_y_rad_s} rad/s, each cell: first / second (second − first)"
        );
        let _ = writeln!(s, "(* = clamped to the table's axes)\n");
    } else {
        let _ = writeln!(s, "\ndetached fraction η at w_y = {spin_y_rad_s} rad/s (* = clamped to the table's axes)\n");
    }
    s.push_str("| v [m/s] \\ θ |");
    for th in angles_deg {
        let _ = write!(s, " {th}° |");
    }
    let _ = writeln!(s, "\n|---|{}", "---|".repeat(angles_deg.len()));
    let star = |c: bool| if c { "*" } else { "" };
    for &v in speeds_m_s {
        let _ = write!(s, "| {v} |");
        for &th in angles_deg {
            let imp = Impact { speed_m_s: v, angle_rad: th.to_radians(), spin_y_rad_s };
            imp.validate().map_err(|source| ReportError::Impact { speed_m_s: v, angle_deg: th, source })?;
            let e = model.evaluate(&imp);
            let (f, c) = (e.detachment.fraction, star(e.clamped));
            match other {
                None => {
                    let _ = write!(s, " {f:.3}{c} |");
                }
                Some(o) => {
                    let g = o.evaluate(&imp);
                    let d = g.detachment.fraction - f;
                    let _ = write!(s, " {f:.3}{c} / {:.3}{} ({d:+.3}) |", g.detachment.fraction, star(g.clamped));
                }
            }
        }
        s.push('\n');
    }
    Ok(s)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_grid_holds_each_models_answer_and_their_difference() {
        let cf = load_model("closed-form", "table1").unwrap();
        let text = markdown(cf.as_ref(), None, &[1.0, 20.0], &[45.0, 90.0], 0.0).unwrap();
        let rows: Vec<&str> = text.lines().filter(|l| l.starts_with("| ")).collect();
        assert_eq!(rows[0], "| v [m/s] \\ θ | 45° | 90° |");
        assert_eq!(rows.len(), 3, "{text}");
        let eta = |v: f64, th: f64| {
            cf.evaluate(&Impact { speed_m_s: v, angle_rad: th.to_radians(), spin_y_rad_s: 0.0 }).detachment.fraction
        };
        assert_eq!(rows[2], format!("| 20 | {:.3} | {:.3} |", eta(20.0, 45.0), eta(20.0, 90.0)));
        // Against itself: both values in every cell, no difference.
        let same = load_model("closed-form", "table1").unwrap();
        let text = markdown(cf.as_ref(), Some(same.as_ref()), &[10.0], &[30.0], 0.0).unwrap();
        let f = format!("{:.3}", eta(10.0, 30.0));
        assert!(text.contains(&format!("| 10 | {f} / {f} (+0.000) |")), "{text}");
        assert!(text.lines().nth(1).unwrap().starts_with("against closed form"), "{text}");
    }

    #[test]
    fn refusals_name_what_is_wrong() {
        let cf = load_model("closed-form", "table1").unwrap();
        let e = markdown(cf.as_ref(), None, &[-1.0], &[45.0], 0.0).unwrap_err();
        assert!(matches!(e, ReportError::Impact { speed_m_s, .. } if speed_m_s == -1.0), "{e}");
        assert!(matches!(load_model("closed-form", "nope"), Err(ReportError::Params(_))));
        let e = load_model("no-such-table.json", "table1").err().unwrap();
        assert!(matches!(e, ReportError::Table(_)) && e.to_string().contains("no-such-table.json"), "{e}");
        assert!(matches!(load_model("none.weibull.json", "table1"), Err(ReportError::Weibull(_))));
    }

    /// Every kind of shipped table file loads: one carrier, a diameter axis, a history table.
    #[test]
    fn any_table_kind_loads() {
        let root = env!("CARGO_MANIFEST_DIR");
        for (name, history) in [
            ("table1-elastic.json", false),
            ("table1-elastic-sizes.json", false),
            ("table1-elastic-history.json", true),
        ] {
            let m = load_model(&format!("{root}/tables/{name}"), "table1").unwrap_or_else(|e| panic!("{name}: {e}"));
            assert_eq!(m.has_history(), history, "{name}");
            assert!(markdown(m.as_ref(), None, &[10.0], &[45.0], 0.0).is_ok(), "{name}");
        }
    }
}
