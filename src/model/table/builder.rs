//! What the sweep fills: axes and metadata first, then one point at a time, then `finish`.

use super::error::{GridPoint, Problem, TableError};
use super::format::{self, check_point, Generator, PointValues, TableData, FORMAT_NAME, FORMAT_VERSION};
use super::Table;
use crate::params::ParamSet;

const BUILDER: &str = "<builder>";

/// The axes of a table, each strictly increasing.
#[derive(Debug, Clone, PartialEq)]
pub struct Axes {
    /// Impact speeds [m/s]; must start at 0 (the boundary row).
    pub speed_m_s: Vec<f64>,
    /// Impact angles from the wall plane [rad]; must start at 0 and stay ≤ π/2.
    pub angle_rad: Vec<f64>,
    /// Spins about +y [rad/s]; one node is allowed (a spin-free table).
    pub spin_y_rad_s: Vec<f64>,
    /// Remaining API fraction of the full load, in (0, 1], ending at 1; `[1.0]` for a table
    /// of fully loaded carriers only.
    pub coverage: Vec<f64>,
}

impl Axes {
    /// The paper's grid of docs/design.md §5 with the boundary rows: speed 0, 1…20 m/s; angle 0, 5,
    /// 10, 20, 30, 45, 60, 75, 90°; w_y ∈ {−1e5, −5e4, 0, 5e4, 1e5} rad/s.
    pub fn paper_default() -> Axes {
        Axes {
            speed_m_s: (0..=20).map(f64::from).collect(),
            angle_rad: [0.0, 5.0, 10.0, 20.0, 30.0, 45.0, 60.0, 75.0, 90.0]
                .iter()
                .map(|d: &f64| d.to_radians())
                .collect(),
            spin_y_rad_s: vec![-1e5, -5e4, 0.0, 5e4, 1e5],
            coverage: vec![1.0],
        }
    }

    /// Full-load axes (coverage `[1.0]`).
    pub fn new(speed_m_s: Vec<f64>, angle_rad: Vec<f64>, spin_y_rad_s: Vec<f64>) -> Axes {
        Axes { speed_m_s, angle_rad, spin_y_rad_s, coverage: vec![1.0] }
    }

    /// [n_speed, n_angle, n_spin] of one coverage slice.
    pub fn shape(&self) -> [usize; 3] {
        [self.speed_m_s.len(), self.angle_rad.len(), self.spin_y_rad_s.len()]
    }
}

/// Everything in a table that is not a grid value.
#[derive(Debug, Clone, PartialEq)]
pub struct TableMeta {
    pub generator: Generator,
    /// ISO 8601 UTC time of creation, e.g. from [`utc_now_iso8601`].
    pub created_utc: String,
    pub params: ParamSet,
    /// Wall kind as the DEM names it: "elastic", "sticky", …
    pub wall: String,
    /// The DEM settings the sweep ran with (settle time, dt safety, …), stored as given.
    pub dem_settings: serde_json::Value,
    /// Lattice orientation seeds averaged over at every point.
    pub orientation_seeds: Vec<u64>,
    pub notes: Option<String>,
}

/// Collects the values of a grid. Boundary rows (speed 0, angle 0) are filled on creation
/// with [`PointValues::BOUNDARY`]; every other point must be [`set`](Self::set) before
/// [`finish`](Self::finish). Rebound values are all-or-nothing: if any point carries one,
/// every non-boundary point must, and `finish` fills the boundary rows by the rule of
/// `docs/table-format.md` (angle 0: the carrier flies on unchanged; speed 0: the velocity
/// ratio of the first speed node, the spin unchanged).
#[derive(Debug, Clone)]
pub struct TableBuilder {
    data: TableData,
    is_set: Vec<bool>,
    /// Points whose rebound was given.
    with_rebound: Vec<bool>,
}

impl TableBuilder {
    /// Checks axes and metadata now, so that a sweep fails before it computes anything.
    pub fn new(axes: Axes, meta: TableMeta) -> Result<Self, TableError> {
        let [ns, na, nw] = axes.shape();
        let nc = axes.coverage.len();
        let mut data = TableData {
            format: FORMAT_NAME.into(),
            format_version: FORMAT_VERSION,
            generator: meta.generator,
            created_utc: meta.created_utc,
            params: meta.params.clone(),
            wall: meta.wall,
            dem_settings: meta.dem_settings,
            orientation_seeds: meta.orientation_seeds,
            // One carrier: the params' own diameter is the one node of the diameter axis
            // (a sized table joins such tables, `SizedTable::from_slices`).
            grid_shape: vec![ns as u64, na as u64, nw as u64, nc as u64, 1],
            speed_m_s: axes.speed_m_s,
            angle_rad: axes.angle_rad,
            spin_y_rad_s: axes.spin_y_rad_s,
            coverage: axes.coverage,
            carrier_diameter_m: vec![meta.params.carrier.diameter_m],
            detached_fraction: vec![],
            history_after: vec![],
            north_fraction: vec![],
            south_fraction: vec![],
            deposited_fraction: vec![],
            detached_spread: vec![],
            restitution_normal: vec![],
            restitution_tangential: vec![],
            rebound_velocity_over_speed: vec![],
            rebound_spin_rad_s: vec![],
            notes: meta.notes,
            reading_outcome: None,
            band: None,
            checksum: String::new(),
        };
        format::validate_header(&data).map_err(|p| TableError::new(BUILDER, p))?;
        let n = ns * na * nw * nc; // ≤ MAX_GRID_POINTS: checked by validate_header
        data.detached_fraction = vec![0.0; n];
        data.north_fraction = vec![0.0; n];
        data.south_fraction = vec![0.0; n];
        data.deposited_fraction = vec![0.0; n];
        data.detached_spread = vec![0.0; n];
        data.restitution_normal = vec![None; n];
        data.restitution_tangential = vec![None; n];
        let mut is_set = vec![false; n];
        for (k, s) in is_set.iter_mut().enumerate() {
            *s = TableData::is_boundary(&data.point(k));
        }
        Ok(TableBuilder { data, is_set, with_rebound: vec![false; n] })
    }

    /// [n_speed, n_angle, n_spin] of one coverage slice.
    pub fn shape(&self) -> [usize; 3] {
        let (a, b, c) = self.data.n();
        [a, b, c]
    }

    /// The coverage nodes (`[1.0]` for a full-load table).
    pub fn coverage(&self) -> &[f64] {
        self.data.coverage_nodes()
    }

    /// Coordinates of a grid point (speed [m/s], angle [rad], spin_y [rad/s]).
    pub fn coordinates(&self, i_speed: usize, i_angle: usize, i_spin: usize) -> Option<(f64, f64, f64)> {
        let d = &self.data;
        Some((*d.speed_m_s.get(i_speed)?, *d.angle_rad.get(i_angle)?, *d.spin_y_rad_s.get(i_spin)?))
    }

    fn index(&self, i_cov: usize, i_speed: usize, i_angle: usize, i_spin: usize) -> Result<usize, TableError> {
        let [ns, na, nw] = self.shape();
        let nc = self.coverage().len();
        if i_speed >= ns || i_angle >= na || i_spin >= nw || i_cov >= nc {
            return Err(TableError::new(
                BUILDER,
                Problem::Builder(format!(
                    "index [{i_speed}][{i_angle}][{i_spin}] at coverage [{i_cov}] outside the grid {ns}×{na}×{nw}×{nc}"
                )),
            ));
        }
        Ok(self.data.flat_c(i_cov, i_speed, i_angle, i_spin))
    }

    /// Store one point's values in the full-load slice (checked now; a later `set` of the
    /// same point replaces them). Boundary points accept only zero fractions.
    pub fn set(&mut self, i_speed: usize, i_angle: usize, i_spin: usize, v: PointValues) -> Result<(), TableError> {
        self.set_at(self.coverage().len() - 1, i_speed, i_angle, i_spin, v)
    }

    /// Store one point's values at coverage node `i_cov`.
    pub fn set_at(
        &mut self,
        i_cov: usize,
        i_speed: usize,
        i_angle: usize,
        i_spin: usize,
        v: PointValues,
    ) -> Result<(), TableError> {
        let k = self.index(i_cov, i_speed, i_angle, i_spin)?;
        let at = self.data.point(k);
        check_point(&v, at, TableData::is_boundary(&at)).map_err(|p| TableError::new(BUILDER, p))?;
        if v.rebound.is_some() && !self.data.has_rebound() {
            let n = self.is_set.len();
            self.data.rebound_velocity_over_speed = vec![[0.0; 3]; n];
            self.data.rebound_spin_rad_s = vec![[0.0; 3]; n];
        }
        self.data.put(k, &v);
        self.is_set[k] = true;
        self.with_rebound[k] = v.rebound.is_some();
        Ok(())
    }

    pub fn is_set(&self, i_speed: usize, i_angle: usize, i_spin: usize) -> bool {
        self.index(self.coverage().len() - 1, i_speed, i_angle, i_spin).map(|k| self.is_set[k]).unwrap_or(false)
    }

    /// Number of points still to set.
    pub fn missing(&self) -> usize {
        self.is_set.iter().filter(|s| !**s).count()
    }

    /// The table, once every point is set. Validates the whole table as the reader would.
    pub fn finish(self) -> Result<Table, TableError> {
        if let Some(k) = self.is_set.iter().position(|s| !*s) {
            let first: GridPoint = self.data.point(k);
            return Err(TableError::new(BUILDER, Problem::Incomplete { missing: self.missing(), first }));
        }
        let mut data = self.data;
        if data.has_rebound() {
            fill_boundary_rebound(&mut data, &self.with_rebound)?;
        }
        data.checksum = format::checksum(&data);
        format::validate(&data).map_err(|p| TableError::new(BUILDER, p))?;
        Ok(Table { data, source: None })
    }
}

/// Rebound on the boundary rows, which the DEM does not run. Angle 0: no normal velocity,
/// no contact: the carrier flies on at (1, 0, 0)·V with its spin (0, w_y, 0). Speed 0: the
/// velocity ratio of the first speed node is held (so v' → 0 linearly as V → 0), the spin
/// stays (0, w_y, 0) (no impulse). Every other point must have its rebound.
fn fill_boundary_rebound(data: &mut TableData, given: &[bool]) -> Result<(), TableError> {
    for k in 0..given.len() {
        let at = data.point(k);
        if given[k] {
            continue;
        }
        if !TableData::is_boundary(&at) {
            return Err(TableError::new(
                BUILDER,
                Problem::Builder(format!(
                    "{at} has no rebound while other points have one (give every DEM point its rebound, or none)"
                )),
            ));
        }
        let spin = [0.0, at.spin_y_rad_s, 0.0];
        let velocity = if at.i_angle == 0 {
            [1.0, 0.0, 0.0]
        } else {
            let k1 = data.flat_c(at.i_coverage as usize, 1, at.i_angle as usize, at.i_spin as usize);
            if !given[k1] {
                return Err(TableError::new(
                    BUILDER,
                    Problem::Builder(format!("{} has no rebound to hold down to speed 0", data.point(k1))),
                ));
            }
            data.rebound_velocity_over_speed[k1]
        };
        data.rebound_velocity_over_speed[k] = velocity;
        data.rebound_spin_rad_s[k] = spin;
    }
    Ok(())
}

/// Current time as `YYYY-MM-DDTHH:MM:SSZ` (UTC), without a date crate.
pub fn utc_now_iso8601() -> String {
    let secs = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map(|d| d.as_secs()).unwrap_or(0);
    iso8601_from_unix(secs)
}

/// Seconds since 1970-01-01T00:00:00Z → ISO 8601 (H. Hinnant's civil-from-days).
pub(crate) fn iso8601_from_unix(secs: u64) -> String {
    let days = (secs / 86_400) as i64;
    let rem = secs % 86_400;
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + i64::from(m <= 2);
    format!("{y:04}-{m:02}-{d:02}T{:02}:{:02}:{:02}Z", rem / 3600, rem % 3600 / 60, rem % 60)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn iso8601_known_dates() {
        assert_eq!(iso8601_from_unix(0), "1970-01-01T00:00:00Z");
        assert_eq!(iso8601_from_unix(951_782_400), "2000-02-29T00:00:00Z");
        assert_eq!(iso8601_from_unix(1_700_000_000), "2023-11-14T22:13:20Z");
    }

    #[test]
    fn paper_axes_end_exactly_at_pi_over_2() {
        let a = Axes::paper_default();
        assert_eq!(*a.angle_rad.last().unwrap(), std::f64::consts::FRAC_PI_2);
        assert_eq!(a.shape(), [21, 9, 5]);
    }
}
