//! CSV export for spreadsheet users: provenance as `#` comment lines, then one row per node.

use super::format::TableData;
use super::Table;
use std::fmt::Write;

pub(crate) const COLUMNS: &str = "speed_m_s,angle_deg,spin_y_rad_s,detached_fraction,north_fraction,south_fraction,\
deposited_fraction,detached_spread,restitution_normal,restitution_tangential";
/// Appended on tables with a coverage axis.
const COVERAGE_COLUMN: &str = ",coverage";
/// Appended on tables with more than one carrier diameter.
const DIAMETER_COLUMN: &str = ",carrier_diameter_m";
/// Appended on tables with rebound grids.
const REBOUND_COLUMNS: &str = ",velocity_x_over_speed,velocity_y_over_speed,velocity_z_over_speed,\
spin_x_rad_s,spin_y_after_rad_s,spin_z_rad_s";

/// Shortest round-trip text; exponent form only where plain decimals would get long.
pub(crate) fn num(x: f64) -> String {
    let a = x.abs();
    if x == 0.0 || (1e-4..1e15).contains(&a) {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

/// A comment line cannot contain a line break: escape it.
fn one_line(s: &str) -> String {
    s.replace('\\', "\\\\").replace('\r', "\\r").replace('\n', "\\n")
}

pub(crate) fn to_csv(t: &Table) -> String {
    to_csv_data(&t.data)
}

pub(crate) fn to_csv_data(d: &TableData) -> String {
    let mut s = String::new();
    let g = &d.generator;
    let _ =
        writeln!(s, "# {} format_version {} (CSV export; the JSON file is the reference)", d.format, d.format_version);
    let _ = writeln!(s, "# generator: {} {}", one_line(&g.name), one_line(&g.version));
    let _ = writeln!(s, "# command_line: {}", one_line(&g.command_line));
    let _ = writeln!(s, "# created_utc: {}", one_line(&d.created_utc));
    let _ = writeln!(s, "# params: {}", one_line(&d.params.name));
    let _ = writeln!(s, "# params_json: {}", serde_json::to_string(&d.params).unwrap_or_default());
    let _ = writeln!(s, "# wall: {}", one_line(&d.wall));
    let _ = writeln!(s, "# dem_settings: {}", d.dem_settings);
    let seeds: Vec<String> = d.orientation_seeds.iter().map(u64::to_string).collect();
    let _ = writeln!(s, "# orientation_seeds: {}", seeds.join(" "));
    let shape: Vec<String> = d.grid_shape.iter().map(u64::to_string).collect();
    let axes = match d.grid_shape.len() {
        5 => "speed x angle x spin x coverage x carrier diameter",
        4 => "speed x angle x spin x coverage",
        _ => "speed x angle x spin",
    };
    let _ = writeln!(s, "# grid_shape: {} ({axes})", shape.join(" x "));
    if let Some(n) = &d.notes {
        let _ = writeln!(s, "# notes: {}", one_line(n));
    }
    let _ = writeln!(s, "# checksum: {}", d.checksum);
    let _ = writeln!(s, "# detached_spread = max - min over orientation seeds; empty restitution = undefined");
    let with_coverage = d.coverage.len() > 1;
    let with_diameter = d.carrier_diameter_m.len() > 1;
    if with_diameter {
        let _ = writeln!(
            s,
            "# carrier_diameter_m: slice physics = params.with_carrier_diameter(d) (density, Eq. 8 coverage, \
             surface energy kept)"
        );
    }
    s.push_str(COLUMNS);
    if with_coverage {
        s.push_str(COVERAGE_COLUMN);
    }
    if with_diameter {
        s.push_str(DIAMETER_COLUMN);
    }
    if d.has_rebound() {
        s.push_str(REBOUND_COLUMNS);
    }
    s.push('\n');
    let opt = |x: Option<f64>| x.map(num).unwrap_or_default();
    let n = d.detached_fraction.len();
    for k in 0..n {
        let p = d.point(k);
        let v = d.values(k);
        let _ = write!(
            s,
            "{},{},{},{},{},{},{},{},{},{}",
            num(p.speed_m_s),
            num(p.angle_rad.to_degrees()),
            num(p.spin_y_rad_s),
            num(v.detached_fraction),
            num(v.north_fraction),
            num(v.south_fraction),
            num(v.deposited_fraction),
            num(v.detached_spread),
            opt(v.restitution_normal),
            opt(v.restitution_tangential),
        );
        if with_coverage {
            let _ = write!(s, ",{}", num(p.coverage));
        }
        if with_diameter {
            let _ = write!(s, ",{}", num(d.carrier_diameter_m[k / d.diameter_slice_len()]));
        }
        if let Some(r) = v.rebound {
            for x in r.velocity_over_speed.iter().chain(&r.spin_rad_s) {
                let _ = write!(s, ",{}", num(*x));
            }
        }
        s.push('\n');
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_round_trip_and_stay_short() {
        for x in [0.0, 1.0, 0.25, 1e5, -5e4, 1e-12, 0.1 + 0.2, 1e300, -0.0] {
            let t = num(x);
            assert_eq!(t.parse::<f64>().unwrap().to_bits(), x.to_bits(), "{x} -> {t}");
            assert!(t.len() <= 24, "{t}");
        }
    }

    #[test]
    fn comment_lines_stay_single() {
        assert_eq!(one_line("a\nb\\c"), "a\\nb\\\\c");
    }
}
