// Probe for docs/repeated-impacts.md: the history table against the DEM of the family state, 8 seeds. Run: scripts/history-probe/README.md
use rayon::prelude::*;
use wallimpact::dem;
use wallimpact::model::table::{HistoryTableModel, Table};
use wallimpact::model::Impact;
use wallimpact::sweep::dem_runner::table_impact_config;
fn main() {
    let t = Table::load("tables/table1-elastic-coverage.json").unwrap();
    let m = HistoryTableModel::load("tables/table1-elastic-history.json").unwrap();
    let pts = [(2.5, 90.0, 0.0, 0.684, 0.7), (2.0, 90.0, 0.0, 0.684, 0.7), (3.0, 90.0, 0.0, 0.684, 0.7),
               (2.5, 90.0, 0.0, 0.75, 0.5), (2.5, 90.0, 0.0, 0.75, 1.0), (2.5, 90.0, 0.0, 0.5, 0.5), (2.5, 90.0, 0.0, 0.5, 1.0),
               (2.5, 90.0, 0.0, 0.684, 0.5), (2.5, 90.0, 0.0, 0.684, 1.0),
               (5.0, 45.0, 0.0, 0.598, 0.6), (5.0, 45.0, 0.0, 0.5, 0.5), (5.0, 45.0, 0.0, 0.75, 0.5),(5.0, 45.0, 0.0, 0.598, 0.5),(5.0, 45.0, 0.0, 0.598, 1.0)];
    for (v, a, w, r, h) in pts {
        let imp = Impact { speed_m_s: v, angle_rad: f64::to_radians(a), spin_y_rad_s: w };
        let e = m.evaluate_history(&imp, r, h);
        let res: Vec<f64> = (21..=28u64).into_par_iter().map(|s| {
            let mut c = table_impact_config(&t, v, imp.angle_rad, w, r, s).unwrap();
            c.settings.bare_share = h;
            dem::simulate(&c).unwrap().detached_fraction
        }).collect();
        let d = res.iter().sum::<f64>() / 8.0;
        let sd = (res.iter().map(|x| (x - d).powi(2)).sum::<f64>() / 7.0).sqrt();
        println!("{v} m/s {a}° r {r} h {h}: table η {:.3} h' {:.3} | DEM η {:.3} ± {:.3} (sd of 8)", e.evaluation.detachment.fraction, e.history_after, d, sd);
    }
}
