//! The on-disk form (JSON, `docs/table-format.md`), its parsing in bounded memory and its
//! validation. Everything that makes a `Table` trustworthy is checked here, once, so the
//! interpolation can assume a well-formed grid.

use super::error::{excerpt, GridPoint, Problem};
use crate::model::{MAX_SPEED_M_S, MAX_SPIN_RAD_S};
use crate::params::ParamSet;
use serde::de::{self, Deserializer, IgnoredAny, SeqAccess, Visitor};
use serde::{Deserialize, Serialize};
use std::f64::consts::FRAC_PI_2;
use std::fmt;

/// Value of the `format` field.
pub const FORMAT_NAME: &str = "wallimpact-table";
/// The `format_version` the writer writes. Version 2 added the coverage axis and the
/// rebound grids, version 3 the carrier-diameter axis; the reader reads versions 1, 2 and 3
/// ([`SUPPORTED_VERSIONS`]).
pub const FORMAT_VERSION: u32 = 3;
/// Every `format_version` this reader reads.
pub const SUPPORTED_VERSIONS: [u32; 3] = [1, 2, 3];
/// How the versions read are named in messages.
const SUPPORTED_TEXT: &str = "1, 2 and 3";
/// Sanity bound of a rebound velocity component over the impact speed (not physics: it
/// refuses garbage; the DEM gives |v'|/V up to ≈ 6 at grazing angles with strong spin).
pub const REBOUND_VELOCITY_RANGE: f64 = 1e3;
/// Files larger than this are refused before they are read.
pub const MAX_FILE_BYTES: u64 = 64 * 1024 * 1024;
/// Declared grids with more points than this are refused before the values are parsed.
pub const MAX_GRID_POINTS: u64 = 10_000_000;
/// Longest list of orientation seeds accepted.
pub const MAX_SEEDS: usize = 1_000_000;
/// Tolerance of `north + south = detached` and `deposited <= detached` (absolute): the
/// sweep averages each over orientations separately, so they agree to rounding only.
pub const FRACTION_SUM_TOL: f64 = 1e-9;
/// Smallest spacing of neighbouring axis nodes, relative to max(1, |node|): closer nodes
/// would make the precomputed inverse spacing ill-conditioned (or overflow).
pub const MIN_REL_SPACING: f64 = 1e-9;
/// Sanity bounds of restitution coefficients (not physics: they refuse garbage).
/// e_n = −v_n'/v_n, e_t = v_t'/v_t. Both may leave [0, 1] physically: at grazing angles
/// spin energy turns into normal motion (the DEM gives e_n up to 6 at 1 m/s, 5°, w_y = ±1e5
/// on the sticky wall), a carrier held by APIs captured on a sticky wall can still move
/// towards it at the reading (e_n slightly < 0), and e_t < 0 is a tangential reversal.
pub const RESTITUTION_NORMAL_RANGE: (f64, f64) = (-1e3, 1e3);
pub const RESTITUTION_TANGENTIAL_RANGE: (f64, f64) = (-1e3, 1e3);
/// Angle nodes may exceed π/2 by this much (unit-conversion rounding), never more.
const ANGLE_TOP_TOL: f64 = 1e-12;

/// Which program made the table.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Generator {
    /// Program name, e.g. `wallimpact-dem`.
    pub name: String,
    /// Its version, e.g. the crate version `0.1.0` (plus a git hash if known).
    pub version: String,
    /// The exact command line that made the table (re-running it regenerates the table).
    pub command_line: String,
}

/// The serialized table, field order = file order = `docs/table-format.md`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct TableData {
    pub format: String,
    pub format_version: u32,
    pub generator: Generator,
    pub created_utc: String,
    pub params: ParamSet,
    pub wall: String,
    pub dem_settings: serde_json::Value,
    #[serde(deserialize_with = "de_seeds")]
    pub orientation_seeds: Vec<u64>,
    /// [n_speed, n_angle, n_spin] (version 1), [n_speed, n_angle, n_spin, n_coverage]
    /// (version 2) or [n_speed, n_angle, n_spin, n_coverage, n_diameter] (version 3), redundant with the axes so that a reader can bound the memory before
    /// parsing any array.
    #[serde(deserialize_with = "de_shape")]
    pub grid_shape: Vec<u64>,
    #[serde(deserialize_with = "de_f64s")]
    pub speed_m_s: Vec<f64>,
    #[serde(deserialize_with = "de_f64s")]
    pub angle_rad: Vec<f64>,
    #[serde(deserialize_with = "de_f64s")]
    pub spin_y_rad_s: Vec<f64>,
    /// Version 2: remaining API fraction of the full load (the parameter set's API count),
    /// strictly increasing in (0, 1], last node 1. Empty in version 1 (full load only).
    #[serde(default, skip_serializing_if = "Vec::is_empty", deserialize_with = "de_f64s")]
    pub coverage: Vec<f64>,
    /// Version 3: carrier diameters [m], strictly increasing, the outermost axis. Slice `i`
    /// holds the DEM of `params.with_carrier_diameter(carrier_diameter_m[i])` (docs/design.md
    /// §8); `params` is the reference set. Empty in versions 1 and 2 (one node: the params'
    /// carrier).
    #[serde(default, skip_serializing_if = "Vec::is_empty", deserialize_with = "de_f64s")]
    pub carrier_diameter_m: Vec<f64>,
    #[serde(deserialize_with = "de_f64s")]
    pub detached_fraction: Vec<f64>,
    #[serde(deserialize_with = "de_f64s")]
    pub north_fraction: Vec<f64>,
    #[serde(deserialize_with = "de_f64s")]
    pub south_fraction: Vec<f64>,
    #[serde(deserialize_with = "de_f64s")]
    pub deposited_fraction: Vec<f64>,
    #[serde(deserialize_with = "de_f64s")]
    pub detached_spread: Vec<f64>,
    #[serde(deserialize_with = "de_opt_f64s")]
    pub restitution_normal: Vec<Option<f64>>,
    #[serde(deserialize_with = "de_opt_f64s")]
    pub restitution_tangential: Vec<Option<f64>>,
    /// Version 2, optional (both rebound grids or neither): the carrier's velocity after the
    /// impact over the impact speed, (x, y, z) in the impact frame.
    #[serde(default, skip_serializing_if = "Vec::is_empty", deserialize_with = "de_triples")]
    pub rebound_velocity_over_speed: Vec<[f64; 3]>,
    /// The carrier's spin after the impact [rad/s], (x, y, z) in the impact frame.
    #[serde(default, skip_serializing_if = "Vec::is_empty", deserialize_with = "de_triples")]
    pub rebound_spin_rad_s: Vec<[f64; 3]>,
    /// Versions 2 and 3 (one carrier), optional: the bare share h′ after the impact at each node (a history slice
    /// of a history table, `docs/repeated-impacts.md`), in [0, 1]; the slice's own bare share
    /// is `dem_settings.bare_share`. Empty in every other table.
    #[serde(default, skip_serializing_if = "Vec::is_empty", deserialize_with = "de_f64s")]
    pub history_after: Vec<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub notes: Option<String>,
    /// Optional (settled reading): how the table's impacts ended. Metadata: not in the checksum.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reading_outcome: Option<ReadingOutcome>,
    /// Optional: the tables of the same grid at the ends of a parameter's measured range.
    /// Metadata: not in the checksum.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub band: Option<Band>,
    pub checksum: String,
}

/// How the impacts of a table read at the settled end ended (`docs/table-format.md`): how
/// many settled, how many reached the time cap first (η read at the cap), and when the
/// settled ones settled.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReadingOutcome {
    /// Impacts simulated for the table (nodes × orientation seeds).
    pub impacts: u64,
    /// Of them, the ones that reached the time cap before the layer settled.
    pub hit_time_cap: u64,
    /// Settled impacts: time from t_off to the settled end [s], median and largest.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub settled_after_off_median_s: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub settled_after_off_max_s: Option<f64>,
}

/// The band of a table: the same grid swept at the low and high end of one parameter's
/// measured range (today the rolling resistance, `docs/physics.md`), named by file so that a
/// user can answer with either end and see how much η hangs on that parameter.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Band {
    /// The `dem_settings` key that differs, e.g. `rolling_resistance`.
    pub parameter: String,
    pub low: BandEnd,
    pub high: BandEnd,
}

/// One end of a [`Band`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BandEnd {
    pub value: f64,
    /// File name, relative to the folder of the table that names it.
    pub file: String,
    /// That file's checksum when the band was attached.
    pub checksum: String,
}

// ---------------------------------------------------------------------------------------
// Bounded arrays: refuse an array longer than a limit while parsing it, so that no array
// can grow past the limit, whatever the file says.

pub(crate) struct BoundedVec<T>(usize, std::marker::PhantomData<T>);

impl<T> BoundedVec<T> {
    /// A visitor that refuses an array of more than `limit` entries.
    pub(crate) fn new(limit: usize) -> Self {
        BoundedVec(limit, std::marker::PhantomData)
    }
}

impl<'de, T: Deserialize<'de>> Visitor<'de> for BoundedVec<T> {
    type Value = Vec<T>;
    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        write!(f, "an array of at most {} entries", self.0)
    }
    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Vec<T>, A::Error> {
        // No size hint is trusted: grow as entries actually arrive.
        let mut v = Vec::with_capacity(seq.size_hint().unwrap_or(0).min(4096));
        while let Some(x) = seq.next_element()? {
            if v.len() == self.0 {
                return Err(de::Error::custom(format_args!("array longer than the limit of {} entries", self.0)));
            }
            v.push(x);
        }
        Ok(v)
    }
}

pub(crate) fn de_f64s<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<f64>, D::Error> {
    d.deserialize_seq(BoundedVec::<f64>(MAX_GRID_POINTS as usize, Default::default()))
}
pub(crate) fn de_opt_f64s<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<Option<f64>>, D::Error> {
    d.deserialize_seq(BoundedVec::<Option<f64>>(MAX_GRID_POINTS as usize, Default::default()))
}
pub(crate) fn de_triples<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<[f64; 3]>, D::Error> {
    d.deserialize_seq(BoundedVec::<[f64; 3]>(MAX_GRID_POINTS as usize, Default::default()))
}
fn de_shape<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<u64>, D::Error> {
    d.deserialize_seq(BoundedVec::<u64>(5, Default::default()))
}
pub(crate) fn de_seeds<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<u64>, D::Error> {
    d.deserialize_seq(BoundedVec::<u64>(MAX_SEEDS, Default::default()))
}

/// First pass: only what decides whether to read further. Other fields are skipped
/// without being stored (serde ignores unknown fields here).
#[derive(Deserialize)]
struct Probe {
    format: Option<serde_json::Value>,
    format_version: Option<serde_json::Value>,
    grid_shape: Option<serde_json::Value>,
}

/// Line and column (1-based) of the last byte, as serde_json counts them.
fn end_position(bytes: &[u8]) -> (usize, usize) {
    let line = 1 + bytes.iter().filter(|&&b| b == b'\n').count();
    let column = bytes.len() - bytes.iter().rposition(|&b| b == b'\n').map_or(0, |i| i + 1);
    (line, column)
}

fn json_problem(bytes: &[u8], e: &serde_json::Error, data_stage: bool) -> Problem {
    use serde_json::error::Category;
    // A syntax error at the very end of the input (e.g. a number cut after its `.`) is a
    // truncation too.
    let at_end = {
        let (line, column) = end_position(bytes);
        e.line() == line && e.column() >= column
    };
    match e.classify() {
        Category::Eof => Problem::Truncated { line: e.line(), column: e.column() },
        Category::Syntax if at_end => Problem::Truncated { line: e.line(), column: e.column() },
        Category::Syntax => {
            Problem::NotJson { line: e.line(), column: e.column(), detail: with_hint(strip_position(e)) }
        }
        Category::Io => Problem::Unreadable(e.to_string()),
        Category::Data if data_stage => Problem::Malformed(hint(e)),
        Category::Data => Problem::NotATable(hint(e)),
    }
}

fn strip_position(e: &serde_json::Error) -> String {
    let s = e.to_string();
    match s.rfind(" at line ") {
        Some(i) => s[..i].to_string(),
        None => s,
    }
}

fn hint(e: &serde_json::Error) -> String {
    with_hint(e.to_string())
}

/// serde_json's message, with a hint for the case people meet: JSON has no NaN/inf.
fn with_hint(s: String) -> String {
    if s.contains("number out of range") {
        format!("{s} (a number too large for f64, e.g. 1e999: JSON cannot hold NaN or infinity, and a table must not)")
    } else {
        s
    }
}

/// Parse bytes into validated table data. Memory: the bytes (≤ [`MAX_FILE_BYTES`]) plus
/// at most 8–16 bytes per number actually in them, every array capped at
/// [`MAX_GRID_POINTS`] entries; nothing is allocated from a declared size.
pub(crate) fn parse(bytes: &[u8]) -> Result<TableData, Problem> {
    if bytes.len() as u64 > MAX_FILE_BYTES {
        return Err(Problem::FileTooLarge { bytes: bytes.len() as u64, limit: MAX_FILE_BYTES });
    }
    let first = bytes.iter().find(|b| !b.is_ascii_whitespace());
    match first {
        None => return Err(Problem::Empty),
        Some(b'{') => {}
        Some(_) => {
            // Distinguish "some other JSON" from "not JSON at all" for the message.
            return Err(match serde_json::from_slice::<IgnoredAny>(bytes) {
                Ok(_) => Problem::NotATable("the top level is not a JSON object".into()),
                Err(e) => json_problem(bytes, &e, false),
            });
        }
    }
    let probe: Probe = serde_json::from_slice(bytes).map_err(|e| json_problem(bytes, &e, false))?;
    match &probe.format {
        Some(serde_json::Value::String(s)) if s == FORMAT_NAME => {}
        Some(v) => {
            return Err(Problem::NotATable(format!(
                "field `format` is {}, expected \"{FORMAT_NAME}\"",
                excerpt(&v.to_string())
            )))
        }
        None => return Err(Problem::NotATable(format!("no field `format` (expected \"{FORMAT_NAME}\")"))),
    }
    match &probe.format_version {
        Some(v) if v.as_u64().is_some_and(|n| SUPPORTED_VERSIONS.iter().any(|&s| s as u64 == n)) => {}
        Some(v) => {
            return Err(Problem::UnsupportedVersion { found: excerpt(&v.to_string()), supported: SUPPORTED_TEXT })
        }
        None => return Err(Problem::Malformed("missing field `format_version`".into())),
    }
    check_declared_shape(probe.grid_shape.as_ref())?;
    serde_json::from_slice::<TableData>(bytes).map_err(|e| json_problem(bytes, &e, true))
}

fn check_declared_shape(v: Option<&serde_json::Value>) -> Result<(), Problem> {
    let v = v.ok_or_else(|| Problem::Malformed("missing field `grid_shape`".into()))?;
    let bad = || {
        Problem::Malformed(format!(
            "`grid_shape` must be [n_speed, n_angle, n_spin] (version 1), [n_speed, n_angle, n_spin, n_coverage] \
             (version 2) or [n_speed, n_angle, n_spin, n_coverage, n_diameter] (version 3), got {}",
            excerpt(&v.to_string())
        ))
    };
    let a = v.as_array().ok_or_else(bad)?;
    if !(3..=5).contains(&a.len()) {
        return Err(bad());
    }
    let mut n: u64 = 1;
    for x in a {
        let k = x.as_u64().ok_or_else(bad)?;
        n = n.saturating_mul(k);
    }
    if n > MAX_GRID_POINTS {
        return Err(Problem::GridTooLarge { declared: excerpt(&v.to_string()), limit: MAX_GRID_POINTS });
    }
    Ok(())
}

// ---------------------------------------------------------------------------------------
// Validation

impl TableData {
    pub fn n(&self) -> (usize, usize, usize) {
        (self.speed_m_s.len(), self.angle_rad.len(), self.spin_y_rad_s.len())
    }
    /// Coverage nodes: the stored axis, or the full load alone (version 1).
    pub fn coverage_nodes(&self) -> &[f64] {
        if self.coverage.is_empty() {
            &[1.0]
        } else {
            &self.coverage
        }
    }
    /// Carrier-diameter nodes [m]: the stored axis, or the params' carrier alone (versions
    /// 1 and 2).
    pub fn diameter_nodes(&self) -> Vec<f64> {
        if self.carrier_diameter_m.is_empty() {
            vec![self.params.carrier.diameter_m]
        } else {
            self.carrier_diameter_m.clone()
        }
    }
    /// Number of carrier-diameter nodes.
    pub fn n_diameter(&self) -> usize {
        self.carrier_diameter_m.len().max(1)
    }
    /// Points of one coverage slice (n_speed · n_angle · n_spin).
    pub fn slice_len(&self) -> usize {
        let (ns, na, nw) = self.n();
        ns * na * nw
    }
    /// Points of one diameter slice (every coverage).
    pub fn diameter_slice_len(&self) -> usize {
        self.slice_len() * self.coverage_nodes().len()
    }
    /// Flat index within one diameter slice: coverage outermost, then speed, angle, spin
    /// (`docs/table-format.md`); diameter slice `i` starts at `i · diameter_slice_len()`.
    pub fn flat_c(&self, i_c: usize, i_s: usize, i_a: usize, i_w: usize) -> usize {
        let (_, na, nw) = self.n();
        i_c * self.slice_len() + (i_s * na + i_a) * nw + i_w
    }
    pub fn point(&self, k: usize) -> GridPoint {
        let (_, na, nw) = self.n();
        let slice = self.slice_len().max(1);
        // Within its diameter slice (the diameter is named by `validate_values`).
        let k = k % self.diameter_slice_len().max(1);
        let (i_c, r) = (k / slice, k % slice);
        let (i_s, i_a, i_w) = (r / (na * nw), (r / nw) % na, r % nw);
        GridPoint {
            i_speed: i_s as u32,
            i_angle: i_a as u32,
            i_spin: i_w as u32,
            i_coverage: i_c as u32,
            speed_m_s: self.speed_m_s[i_s],
            angle_rad: self.angle_rad[i_a],
            spin_y_rad_s: self.spin_y_rad_s[i_w],
            coverage: self.coverage_nodes()[i_c],
        }
    }
    /// A point on which nothing can detach: speed 0 (no impact) or angle 0 (no normal
    /// velocity). Coverage has no such row: η is a fraction of the APIs present, and a lone
    /// API detaches with a finite probability, so η does not go to 0 with the coverage.
    pub fn is_boundary(at: &GridPoint) -> bool {
        at.i_speed == 0 || at.i_angle == 0
    }
    pub fn has_rebound(&self) -> bool {
        !self.rebound_velocity_over_speed.is_empty()
    }
}

pub(crate) fn check_axis(axis: &'static str, v: &[f64], min_len: usize, lo: f64, hi: f64) -> Result<(), Problem> {
    let e = |detail: String| Err(Problem::Axis { axis, detail });
    if v.len() < min_len {
        return e(format!("has {} nodes, needs at least {min_len}", v.len()));
    }
    for (i, &x) in v.iter().enumerate() {
        if !x.is_finite() {
            return e(format!("node {i} is not finite"));
        }
        if !(lo..=hi).contains(&x) {
            return e(format!("node {i} = {x} outside the accepted range [{lo}, {hi}]"));
        }
    }
    for (i, w) in v.windows(2).enumerate() {
        // NaN was refused above, so `<=` is the negation of strictly increasing.
        if w[1] <= w[0] {
            return e(format!("not strictly increasing: node {} = {} follows node {i} = {}", i + 1, w[1], w[0]));
        }
        let scale = 1f64.max(w[0].abs()).max(w[1].abs());
        if w[1] - w[0] < MIN_REL_SPACING * scale {
            return e(format!(
                "nodes {i} and {} ({} and {}) are closer than {MIN_REL_SPACING} (relative)",
                i + 1,
                w[0],
                w[1]
            ));
        }
    }
    Ok(())
}

/// Check everything a model relies on. The checksum is checked last, so that a file with
/// a recognisable problem gets the specific message.
pub(crate) fn validate(t: &TableData) -> Result<(), Problem> {
    validate_header(t)?;
    validate_values(t)?;
    let computed = checksum(t);
    if t.checksum != computed {
        return Err(Problem::ChecksumMismatch { stored: excerpt(&t.checksum), computed });
    }
    Ok(())
}

/// Format, metadata, parameters and axes: everything but the value grids.
pub(crate) fn validate_header(t: &TableData) -> Result<(), Problem> {
    if t.format != FORMAT_NAME {
        return Err(Problem::NotATable(format!("field `format` is \"{}\"", excerpt(&t.format))));
    }
    if !SUPPORTED_VERSIONS.contains(&t.format_version) {
        return Err(Problem::UnsupportedVersion { found: t.format_version.to_string(), supported: SUPPORTED_TEXT });
    }
    t.params.clone().validate().map_err(|e| Problem::Params(e.to_string()))?;
    if t.generator.name.trim().is_empty() {
        return Err(Problem::Metadata("`generator.name` is empty".into()));
    }
    if t.wall.trim().is_empty() {
        return Err(Problem::Metadata("`wall` is empty".into()));
    }
    if t.orientation_seeds.is_empty() {
        return Err(Problem::Metadata(
            "`orientation_seeds` is empty (a table averages over at least one orientation)".into(),
        ));
    }
    let mut seeds = t.orientation_seeds.clone();
    seeds.sort_unstable();
    if let Some(w) = seeds.windows(2).find(|w| w[0] == w[1]) {
        return Err(Problem::Metadata(format!("orientation seed {} appears twice", w[0])));
    }

    check_axis("speed_m_s", &t.speed_m_s, 2, 0.0, MAX_SPEED_M_S)?;
    check_axis("angle_rad", &t.angle_rad, 2, 0.0, FRAC_PI_2 + ANGLE_TOP_TOL)?;
    check_axis("spin_y_rad_s", &t.spin_y_rad_s, 1, -MAX_SPIN_RAD_S, MAX_SPIN_RAD_S)?;
    if t.speed_m_s[0] != 0.0 {
        return Err(Problem::MissingBoundary { axis: "speed_m_s", first: t.speed_m_s[0] });
    }
    if t.angle_rad[0] != 0.0 {
        return Err(Problem::MissingBoundary { axis: "angle_rad", first: t.angle_rad[0] });
    }
    let (ns, na, nw) = t.n();
    let nc = if t.format_version == 1 {
        if !t.coverage.is_empty()
            || t.has_rebound()
            || !t.rebound_spin_rad_s.is_empty()
            || !t.carrier_diameter_m.is_empty()
        {
            return Err(Problem::Malformed(
                "`coverage` and the rebound grids need format_version 2, `carrier_diameter_m` version 3 \
                 (this file says 1)"
                    .into(),
            ));
        }
        if t.grid_shape != [ns as u64, na as u64, nw as u64] {
            return Err(Problem::ShapeMismatch(format!(
                "grid_shape {:?} but the axes have {ns}, {na}, {nw} nodes",
                t.grid_shape
            )));
        }
        1
    } else {
        if t.format_version == 2 && !t.carrier_diameter_m.is_empty() {
            return Err(Problem::Malformed("`carrier_diameter_m` needs format_version 3 (this file says 2)".into()));
        }
        check_axis("coverage", &t.coverage, 1, 0.0, 1.0)?;
        if t.coverage[0] <= 0.0 {
            return Err(Problem::Axis {
                axis: "coverage",
                detail: "nodes must be > 0 (η is a fraction of the APIs present: a bare carrier has none)".into(),
            });
        }
        let last = t.coverage[t.coverage.len() - 1];
        if last != 1.0 {
            return Err(Problem::Axis {
                axis: "coverage",
                detail: format!("must end at 1 (the full load of the parameter set), ends at {last}"),
            });
        }
        let nc = t.coverage.len();
        if t.format_version == 2 && t.grid_shape != [ns as u64, na as u64, nw as u64, nc as u64] {
            return Err(Problem::ShapeMismatch(format!(
                "grid_shape {:?} but the axes have {ns}, {na}, {nw}, {nc} nodes (speed, angle, spin, coverage)",
                t.grid_shape
            )));
        }
        nc
    };
    let nd = if t.format_version >= 3 { validate_diameter_axis(t)? } else { 1 };
    if t.format_version >= 3 && t.grid_shape != [ns as u64, na as u64, nw as u64, nc as u64, nd as u64] {
        return Err(Problem::ShapeMismatch(format!(
            "grid_shape {:?} but the axes have {ns}, {na}, {nw}, {nc}, {nd} nodes (speed, angle, spin, coverage, \
             carrier diameter)",
            t.grid_shape
        )));
    }
    let n = (ns as u64)
        .saturating_mul(na as u64)
        .saturating_mul(nw as u64)
        .saturating_mul(nc as u64)
        .saturating_mul(nd as u64);
    if n > MAX_GRID_POINTS {
        return Err(Problem::GridTooLarge { declared: format!("{:?}", t.grid_shape), limit: MAX_GRID_POINTS });
    }
    Ok(())
}

/// The carrier-diameter axis of a version-3 table: present, strictly increasing, each node a
/// carrier the reference params can be scaled to (`ParamSet::with_carrier_diameter`).
fn validate_diameter_axis(t: &TableData) -> Result<usize, Problem> {
    check_axis("carrier_diameter_m", &t.carrier_diameter_m, 1, 0.0, MAX_CARRIER_DIAMETER_M)?;
    for (i, &d) in t.carrier_diameter_m.iter().enumerate() {
        if let Err(e) = t.params.with_carrier_diameter(d) {
            return Err(Problem::Axis {
                axis: "carrier_diameter_m",
                detail: format!("node {i} = {d} m: the reference params cannot be scaled to it: {e}"),
            });
        }
    }
    Ok(t.carrier_diameter_m.len())
}

/// Largest carrier diameter a table may hold [m] (a sanity bound: carriers are ~50–200 µm).
pub const MAX_CARRIER_DIAMETER_M: f64 = 0.01;

/// The values at one grid point, as the builder takes them and the reader checks them.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PointValues {
    /// Detached fraction η (mean over orientations).
    pub detached_fraction: f64,
    /// Part of η from APIs initially on the northern hemisphere.
    pub north_fraction: f64,
    /// Part of η from APIs initially on the southern hemisphere.
    pub south_fraction: f64,
    /// Part of η that ended on the wall.
    pub deposited_fraction: f64,
    /// max − min of η over the orientation seeds (0 with one seed).
    pub detached_spread: f64,
    /// Carrier e_n = −v_n'/v_n; `None` where undefined (no impact).
    pub restitution_normal: Option<f64>,
    /// Carrier e_t = v_t'/v_t; `None` where undefined (no tangential velocity, or no impact).
    pub restitution_tangential: Option<f64>,
    /// The carrier's state after the impact (format 2 tables made by the DEM).
    pub rebound: Option<NodeRebound>,
}

/// The carrier after the impact, in the impact frame (docs/design.md §2).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct NodeRebound {
    /// Velocity after the impact over the impact speed (x, y, z).
    pub velocity_over_speed: [f64; 3],
    /// Angular velocity after the impact [rad/s] (x, y, z).
    pub spin_rad_s: [f64; 3],
}

impl PointValues {
    /// What a boundary row holds: nothing detached, rebound undefined.
    pub const BOUNDARY: PointValues = PointValues {
        detached_fraction: 0.0,
        north_fraction: 0.0,
        south_fraction: 0.0,
        deposited_fraction: 0.0,
        detached_spread: 0.0,
        restitution_normal: None,
        restitution_tangential: None,
        rebound: None,
    };
}

/// Check one point's values; `boundary`: the point lies on the speed-0 or angle-0 row.
pub(crate) fn check_point(v: &PointValues, at: GridPoint, boundary: bool) -> Result<(), Problem> {
    let fractions = [
        ("detached_fraction", v.detached_fraction),
        ("north_fraction", v.north_fraction),
        ("south_fraction", v.south_fraction),
        ("deposited_fraction", v.deposited_fraction),
        ("detached_spread", v.detached_spread),
    ];
    for (grid, x) in fractions {
        if !x.is_finite() {
            return Err(Problem::NotFinite { grid, at });
        }
        if !(0.0..=1.0).contains(&x) {
            return Err(Problem::ValueOutOfRange { grid, at, value: x, range: "[0, 1]" });
        }
    }
    let rest = [
        ("restitution_normal", v.restitution_normal, RESTITUTION_NORMAL_RANGE, "[-1000, 1000]"),
        ("restitution_tangential", v.restitution_tangential, RESTITUTION_TANGENTIAL_RANGE, "[-1000, 1000]"),
    ];
    for (grid, x, (lo, hi), range) in rest {
        if let Some(x) = x {
            if !x.is_finite() {
                return Err(Problem::NotFinite { grid, at });
            }
            if !(lo..=hi).contains(&x) {
                return Err(Problem::ValueOutOfRange { grid, at, value: x, range });
            }
        }
    }
    if let Some(r) = &v.rebound {
        for (grid, xs, bound, range) in [
            ("rebound_velocity_over_speed", r.velocity_over_speed, REBOUND_VELOCITY_RANGE, "[-1000, 1000]"),
            ("rebound_spin_rad_s", r.spin_rad_s, MAX_SPIN_RAD_S, "[-1e12, 1e12]"),
        ] {
            for x in xs {
                if !x.is_finite() {
                    return Err(Problem::NotFinite { grid, at });
                }
                if x.abs() > bound {
                    return Err(Problem::ValueOutOfRange { grid, at, value: x, range });
                }
            }
        }
    }
    let (f, no, so, de) = (v.detached_fraction, v.north_fraction, v.south_fraction, v.deposited_fraction);
    if (no + so - f).abs() > FRACTION_SUM_TOL {
        return Err(Problem::Inconsistent {
            at,
            detail: format!(
                "north {no} + south {so} = {} differs from detached {f} by more than {FRACTION_SUM_TOL:e}",
                no + so
            ),
        });
    }
    if de > f + FRACTION_SUM_TOL {
        return Err(Problem::Inconsistent { at, detail: format!("deposited {de} exceeds detached {f}") });
    }
    // Boundary rows: no impact (speed 0) or no normal velocity (angle 0) detaches nothing.
    if boundary {
        for (grid, x) in &fractions[..4] {
            if *x != 0.0 {
                return Err(Problem::BoundaryNotZero { grid, at, value: *x });
            }
        }
    }
    Ok(())
}

/// The value grids: lengths, then every point. Needs a valid header.
pub(crate) fn validate_values(t: &TableData) -> Result<(), Problem> {
    let (ns, na, nw) = t.n();
    let nc = t.coverage_nodes().len() * t.n_diameter();
    let n = ns * na * nw * nc;
    if t.has_rebound() || !t.rebound_spin_rad_s.is_empty() {
        for (name, len) in [
            ("rebound_velocity_over_speed", t.rebound_velocity_over_speed.len()),
            ("rebound_spin_rad_s", t.rebound_spin_rad_s.len()),
        ] {
            if len != n {
                return Err(Problem::ShapeMismatch(format!(
                    "`{name}` has {len} values, the grid {ns}×{na}×{nw}×{nc} needs {n} (both rebound grids or neither)"
                )));
            }
        }
    }
    let lens = [
        ("detached_fraction", t.detached_fraction.len()),
        ("north_fraction", t.north_fraction.len()),
        ("south_fraction", t.south_fraction.len()),
        ("deposited_fraction", t.deposited_fraction.len()),
        ("detached_spread", t.detached_spread.len()),
        ("restitution_normal", t.restitution_normal.len()),
        ("restitution_tangential", t.restitution_tangential.len()),
    ];
    for (name, len) in lens {
        if len != n {
            return Err(Problem::ShapeMismatch(format!(
                "`{name}` has {len} values, the grid {ns}×{na}×{nw}×{nc} needs {n}"
            )));
        }
    }
    if !t.history_after.is_empty() {
        if t.format_version < 2 || t.carrier_diameter_m.len() > 1 {
            return Err(Problem::Malformed(
                "`history_after` needs format_version 2 or 3 and one carrier diameter".into(),
            ));
        }
        if t.history_after.len() != n {
            return Err(Problem::ShapeMismatch(format!(
                "`history_after` has {} values, the grid {ns}×{na}×{nw}×{nc} needs {n}",
                t.history_after.len()
            )));
        }
        if let Some(k) = t.history_after.iter().position(|h| !(h.is_finite() && (0.0..=1.0).contains(h))) {
            return Err(Problem::ValueOutOfRange {
                grid: "history_after",
                at: t.point(k),
                value: t.history_after[k],
                range: "[0, 1]",
            });
        }
    }
    let per_d = t.diameter_slice_len().max(1);
    for k in 0..n {
        let at = t.point(k);
        check_point(&t.values(k), at, TableData::is_boundary(&at)).map_err(|p| {
            if t.carrier_diameter_m.len() > 1 {
                // GridPoint has no diameter (it keeps `TableError` small): say it here.
                let d_um = (t.carrier_diameter_m[k / per_d] * 1e9).round() / 1e3;
                Problem::Axis { axis: "carrier_diameter_m", detail: format!("in the slice at {d_um} µm: {p}") }
            } else {
                p
            }
        })?;
    }
    Ok(())
}

impl TableData {
    pub fn values(&self, k: usize) -> PointValues {
        PointValues {
            detached_fraction: self.detached_fraction[k],
            north_fraction: self.north_fraction[k],
            south_fraction: self.south_fraction[k],
            deposited_fraction: self.deposited_fraction[k],
            detached_spread: self.detached_spread[k],
            restitution_normal: self.restitution_normal[k],
            restitution_tangential: self.restitution_tangential[k],
            rebound: self.has_rebound().then(|| NodeRebound {
                velocity_over_speed: self.rebound_velocity_over_speed[k],
                spin_rad_s: self.rebound_spin_rad_s[k],
            }),
        }
    }
    pub fn put(&mut self, k: usize, v: &PointValues) {
        self.detached_fraction[k] = v.detached_fraction;
        self.north_fraction[k] = v.north_fraction;
        self.south_fraction[k] = v.south_fraction;
        self.deposited_fraction[k] = v.deposited_fraction;
        self.detached_spread[k] = v.detached_spread;
        self.restitution_normal[k] = v.restitution_normal;
        self.restitution_tangential[k] = v.restitution_tangential;
        if let Some(r) = v.rebound {
            self.rebound_velocity_over_speed[k] = r.velocity_over_speed;
            self.rebound_spin_rad_s[k] = r.spin_rad_s;
        }
    }
}

// ---------------------------------------------------------------------------------------
// Checksum: FNV-1a 64 over the numbers the model uses, in a form any language reproduces
// (see docs/table-format.md). It catches a bit flip that leaves valid JSON and in-range
// values behind; it is an integrity check, not a signature.

pub(crate) const FNV_OFFSET: u64 = 0xcbf2_9ce4_8422_2325;
const FNV_PRIME: u64 = 0x0000_0100_0000_01b3;
/// Stands for `null` in the checksum stream: a NaN bit pattern, never a valid value.
const NULL_BITS: u64 = u64::MAX;

pub(crate) struct Fnv(pub(crate) u64);
impl Fnv {
    pub(crate) fn bytes(&mut self, b: &[u8]) {
        for &x in b {
            self.0 ^= x as u64;
            self.0 = self.0.wrapping_mul(FNV_PRIME);
        }
    }
    fn u64(&mut self, x: u64) {
        self.bytes(&x.to_le_bytes());
    }
}

pub(crate) fn checksum(t: &TableData) -> String {
    let mut h = Fnv(FNV_OFFSET);
    for &k in &t.grid_shape {
        h.u64(k);
    }
    let plain = [
        &t.speed_m_s,
        &t.angle_rad,
        &t.spin_y_rad_s,
        &t.coverage,
        &t.carrier_diameter_m,
        &t.detached_fraction,
        &t.north_fraction,
        &t.south_fraction,
        &t.deposited_fraction,
        &t.detached_spread,
    ];
    for a in plain {
        for &x in a.iter() {
            h.u64(x.to_bits());
        }
    }
    for a in [&t.restitution_normal, &t.restitution_tangential] {
        for x in a.iter() {
            h.u64(x.map_or(NULL_BITS, f64::to_bits));
        }
    }
    for a in [&t.rebound_velocity_over_speed, &t.rebound_spin_rad_s] {
        for x in a.iter().flatten() {
            h.u64(x.to_bits());
        }
    }
    // Absent in every table made before it: their checksums are unchanged.
    for &x in &t.history_after {
        h.u64(x.to_bits());
    }
    format!("fnv1a64:{:016x}", h.0)
}
