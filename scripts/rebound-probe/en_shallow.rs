// Probe for docs/dem.md ("e_n can exceed 1 at shallow angles"): the shipped tables' rebound at
// shallow angles, e_n = v'_z / (V sin θ) and |v'|/V. Run: scripts/rebound-probe/README.md
use wallimpact::model::table::{HistoryTableModel, TableModel};
use wallimpact::model::{DetachmentModel, Impact};

fn main() {
    let t = TableModel::load("tables/table1-elastic-coverage.json").unwrap();
    let h = HistoryTableModel::load("tables/table1-elastic-history.json").unwrap();
    let norm = |v: [f64; 3]| v.iter().map(|x| x * x).sum::<f64>().sqrt();
    println!("v [m/s]  θ [°] | coverage table, full load: e_n  |v'|/V | history table, remaining 0.5, h 0.5: e_n  |v'|/V");
    for &v in &[1.0, 3.0, 10.0] {
        for &a in &[0.5f64, 1.0, 2.0, 3.0, 5.0, 8.0, 10.0, 15.0] {
            let imp = Impact { speed_m_s: v, angle_rad: a.to_radians(), spin_y_rad_s: 0.0 };
            let s = a.to_radians().sin();
            let (_, r) = t.evaluate_rebound(&imp, 1.0).unwrap();
            let hr = h.evaluate_history(&imp, 0.5, 0.5).rebound.unwrap();
            println!(
                "{v:6} {a:6} | {:.3}  {:.5} | {:.3}  {:.5}",
                r.velocity_over_speed[2] / s,
                norm(r.velocity_over_speed),
                hr.velocity_over_speed[2] / s,
                norm(hr.velocity_over_speed)
            );
        }
    }
}
