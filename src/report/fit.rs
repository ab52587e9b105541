//! `wallimpact-dem fit`: the Weibull fit to a table, summarised (λ, k, errors, the adhesion
//! energy E* is taken against) and, node by node, beside the table.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use crate::model::weibull::TableFit;

/// Where a table's fit file lives by default: `T.json` → `T.weibull.json` beside it.
pub fn fit_path_beside(table: &Path) -> PathBuf {
    let s = table.to_string_lossy();
    PathBuf::from(format!("{}.weibull.json", s.strip_suffix(".json").unwrap_or(&s)))
}

/// The fit's constants and errors; with `residuals`, every node used as a markdown table.
pub fn summary(table: &Path, fit: &TableFit, residuals: bool) -> String {
    let o = &fit.outcome;
    let mut s = String::new();
    // Writing to a String cannot fail.
    let _ = writeln!(
        s,
        "{}: lambda = {:.6e}, k = {:.6}, rmse = {:.4}, max |error| = {:.4} over {} nodes at w_y = 0 ({} LM iterations)",
        table.display(),
        o.scale_lambda,
        o.shape_k,
        o.rmse,
        o.max_abs_error,
        o.points,
        o.iterations
    );
    let _ = writeln!(
        s,
        "  E* = E_imp / E_adh, E_adh = {} APIs x W_adh {:.4e} J = {:.4e} J",
        fit.model.params().api_count,
        fit.model.separation_work_j(),
        fit.model.adhesion_energy_j()
    );
    if residuals {
        s.push_str("\n| v [m/s] | angle [deg] | E* | eta table | eta fit | fit - table |\n|---|---|---|---|---|---|\n");
        for &(v, th, eta, f) in &fit.nodes {
            let _ = writeln!(
                s,
                "| {v} | {:.0} | {:.4e} | {eta:.4} | {f:.4} | {:+.4} |",
                th.to_degrees(),
                fit.model.energy_ratio(v, th),
                f - eta
            );
        }
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_fit_file_goes_beside_its_table() {
        assert_eq!(fit_path_beside(Path::new("tables/a.json")), Path::new("tables/a.weibull.json"));
        assert_eq!(fit_path_beside(Path::new("a.table")), Path::new("a.table.weibull.json"));
    }
}
