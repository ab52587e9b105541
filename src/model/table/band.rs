//! A table's band: the same grid swept at the two ends of one parameter's measured range
//! (today the rolling resistance μ_r, `docs/physics.md`), named in the table so that a user
//! sees how much η hangs on the one parameter the paper does not give.

use super::{Band, BandEnd, Table, TableError};
use std::path::Path;

/// Why a band cannot be attached.
#[derive(Debug, thiserror::Error)]
pub enum BandError {
    #[error(transparent)]
    Table(#[from] TableError),
    #[error(
        "{file}: {what} differs from the table's; a band end must be the same sweep with only `{parameter}` changed"
    )]
    Differs { file: String, what: String, parameter: String },
    #[error("{file}: `{parameter}` = {value} is not on the {side} side of the table's {own}")]
    WrongSide { file: String, parameter: String, value: f64, side: &'static str, own: f64 },
    #[error("{file}: the band ends must sit in the table's folder (they are named by file name)")]
    OtherFolder { file: String },
}

fn parameter_of(t: &Table, parameter: &str) -> f64 {
    t.dem_settings().get(parameter).and_then(|v| v.as_f64()).unwrap_or(0.0)
}

/// Check that `end` is `table` swept again with only `parameter` changed: same params, wall,
/// seeds, axes and DEM settings otherwise.
fn check_end(table: &Table, end: &Table, file: &str, parameter: &str) -> Result<(), BandError> {
    let differs = |what: &str| BandError::Differs { file: file.into(), what: what.into(), parameter: parameter.into() };
    if table.params() != end.params() {
        return Err(differs("the parameter set"));
    }
    if table.wall() != end.wall() {
        return Err(differs("the wall"));
    }
    if table.orientation_seeds() != end.orientation_seeds() {
        return Err(differs("the orientation seeds"));
    }
    let axes =
        |t: &Table| (t.speed_m_s().to_vec(), t.angle_rad().to_vec(), t.spin_y_rad_s().to_vec(), t.coverage().to_vec());
    if axes(table) != axes(end) {
        return Err(differs("the grid"));
    }
    let strip = |t: &Table| {
        let mut s = t.dem_settings().clone();
        if let Some(o) = s.as_object_mut() {
            o.remove(parameter);
        }
        s
    };
    if strip(table) != strip(end) {
        return Err(differs("the DEM settings"));
    }
    Ok(())
}

/// `table` with the band `low`/`high` attached, each checked to be the same sweep with only
/// `parameter` changed, `low` below and `high` above the table's own value.
pub fn attach_band(table: &Path, low: &Path, high: &Path, parameter: &str) -> Result<Table, BandError> {
    let t = Table::load(table)?;
    let own = parameter_of(&t, parameter);
    let folder = table.parent().unwrap_or(Path::new(""));
    let mut ends = Vec::new();
    for (path, side) in [(low, "low"), (high, "high")] {
        let file = path.display().to_string();
        if path.parent().unwrap_or(Path::new("")) != folder {
            return Err(BandError::OtherFolder { file });
        }
        let e = Table::load(path)?;
        check_end(&t, &e, &file, parameter)?;
        let value = parameter_of(&e, parameter);
        let right_side = if side == "low" { value < own } else { value > own };
        if !right_side {
            return Err(BandError::WrongSide { file, parameter: parameter.into(), value, side, own });
        }
        let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
        ends.push(BandEnd { value, file: name, checksum: e.checksum().to_string() });
    }
    let high_end = ends.pop().unwrap();
    let low_end = ends.pop().unwrap();
    Ok(t.with_band(Some(Band { parameter: parameter.into(), low: low_end, high: high_end })))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::table::synthetic::synthetic_table;
    use crate::model::table::{Axes, TableModel};
    use crate::model::DetachmentModel;

    fn with_mu(mut t: Table, mu: f64) -> Table {
        t.data.dem_settings = serde_json::json!({ "synthetic": true, "rolling_resistance": mu });
        t
    }

    fn write(dir: &Path, name: &str, t: &Table) -> std::path::PathBuf {
        let p = dir.join(name);
        t.write_json(&p).unwrap();
        p
    }

    #[test]
    fn a_band_is_named_in_the_table_and_its_description() {
        let dir = std::env::temp_dir().join(format!("wallimpact-band-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let base = synthetic_table(Axes::paper_default());
        let own = write(dir.as_path(), "own.json", &with_mu(base.clone(), 0.01));
        let low = write(dir.as_path(), "low.json", &with_mu(base.clone(), 0.005));
        let high = write(dir.as_path(), "high.json", &with_mu(base.clone(), 0.02));
        let t = attach_band(&own, &low, &high, "rolling_resistance").unwrap();
        let b = t.band().unwrap();
        assert_eq!(
            (b.low.value, b.low.file.as_str(), b.high.value, b.high.file.as_str()),
            (0.005, "low.json", 0.02, "high.json")
        );
        assert_eq!(b.high.checksum, Table::load(&high).unwrap().checksum());
        // metadata only: the numbers and their checksum are the table's own
        assert_eq!(t.checksum(), Table::load(&own).unwrap().checksum());
        t.write_json(&own).unwrap();
        let again = Table::load(&own).unwrap();
        assert_eq!(again.band(), Some(b));
        let d = TableModel::new(again).describe();
        assert!(d.contains("band: μ_r = 0.005 in `low.json`, μ_r = 0.02 in `high.json`"), "{d}");

        // the ends swapped, another grid, another folder: refused with the reason
        let e = attach_band(&own, &high, &low, "rolling_resistance").unwrap_err().to_string();
        assert!(e.contains("not on the low side"), "{e}");
        let mut axes = Axes::paper_default();
        axes.spin_y_rad_s = vec![0.0];
        let other = write(dir.as_path(), "other.json", &with_mu(synthetic_table(axes), 0.02));
        let e = attach_band(&own, &low, &other, "rolling_resistance").unwrap_err().to_string();
        assert!(e.contains("the grid differs"), "{e}");
        let sub = dir.as_path().join("sub");
        std::fs::create_dir(&sub).unwrap();
        let far = write(&sub, "high.json", &with_mu(base, 0.02));
        let e = attach_band(&own, &low, &far, "rolling_resistance").unwrap_err().to_string();
        assert!(e.contains("table's folder"), "{e}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
