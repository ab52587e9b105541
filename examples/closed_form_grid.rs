//! Print the closed form (Eq. 25–32) on the paper's grid as a markdown table:
//! `cargo run --release --example closed_form_grid [table1|tong2015]`.

use wallimpact::model::closed_form::ClosedForm;
use wallimpact::params::ParamSet;

fn main() {
    let preset = std::env::args().nth(1).unwrap_or_else(|| "table1".into());
    let params = ParamSet::preset(&preset).unwrap_or_else(|e| {
        eprintln!("{e}");
        std::process::exit(2)
    });
    let m = ClosedForm::new(params).expect("valid preset");
    let angles = [5.0, 10.0, 20.0, 30.0, 45.0, 60.0, 75.0, 90.0];
    println!("closed form, {preset}: η (north + south)\n");
    print!("| v \\ θ |");
    for a in angles {
        print!(" {a}° |");
    }
    println!("\n|---|{}", "---|".repeat(angles.len()));
    for v in [0.5, 1.0, 2.0, 3.0, 5.0, 7.0, 10.0, 15.0, 20.0] {
        print!("| {v} m/s |");
        for a in angles {
            print!(" {:.2} |", m.detachment(v, f64::to_radians(a)).fraction);
        }
        println!();
    }
}
