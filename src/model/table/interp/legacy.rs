//! The table model's interpolation as it was before the per-call speed-up, kept verbatim
//! (test builds only) so that tests can check the fast path against it bit for bit.
#![allow(dead_code)]

use crate::model::table::{Bracketing, Table, TableError};
use crate::model::{Detachment, DetachmentModel, Evaluation, Impact, ReboundState};

/// Largest index map per axis; a more irregular axis is bracketed by binary search.
const MAX_MAP_CELLS: usize = 1 << 16;

/// One node interval: its ends and 1/(x1 − x0).
#[derive(Debug, Clone, Copy)]
struct Cell {
    x0: f64,
    x1: f64,
    inv_dx: f64,
}

#[derive(Debug, Clone)]
struct Axis {
    nodes: Box<[f64]>,
    /// n − 1 cells (one degenerate cell when the axis has one node).
    cells: Box<[Cell]>,
    lo: f64,
    hi: f64,
    /// Offset of this axis' index in the flat grid.
    stride: usize,
    /// Offset between neighbouring nodes in the flat grid; 0 on a one-node axis so that
    /// the "upper" corner is the node itself.
    step: usize,
    /// Uniform map: cell c = ⌊(x − lo)·inv_map⌋ → interval index at that cell's start.
    map: Box<[u32]>,
    inv_map: f64,
    /// Equally spaced nodes (to 1e-12): the interval is ⌊(x − lo)·inv_h⌋ directly, no map.
    uniform: bool,
    inv_h: f64,
}

impl Axis {
    fn new(nodes: &[f64], stride: usize, bracketing: Bracketing) -> Axis {
        let n = nodes.len();
        let (lo, hi) = (nodes[0], nodes[n - 1]);
        let cells: Box<[Cell]> = if n == 1 {
            Box::new([Cell { x0: lo, x1: lo, inv_dx: 0.0 }])
        } else {
            // Validation guarantees x1 − x0 ≥ 1e-9·max(1,|x|): the inverse is finite.
            nodes.windows(2).map(|w| Cell { x0: w[0], x1: w[1], inv_dx: 1.0 / (w[1] - w[0]) }).collect()
        };
        let step = if n == 1 { 0 } else { stride };
        let mut axis = Axis {
            nodes: nodes.into(),
            cells,
            lo,
            hi,
            stride,
            step,
            map: Box::new([]),
            inv_map: 0.0,
            uniform: false,
            inv_h: 0.0,
        };
        if bracketing == Bracketing::IndexMap && n > 2 {
            let h = (hi - lo) / (n - 1) as f64;
            if nodes.windows(2).all(|w| ((w[1] - w[0]) - h).abs() <= 1e-12 * h) {
                axis.uniform = true;
                axis.inv_h = 1.0 / h;
            }
        }
        if bracketing == Bracketing::IndexMap && !axis.uniform {
            if n == 1 {
                axis.map = Box::new([0]);
            } else {
                let min_gap = nodes.windows(2).map(|w| w[1] - w[0]).fold(f64::INFINITY, f64::min);
                // Map cells of at most a third of the smallest gap: whatever the rounding of
                // ⌊(x − lo)·inv_map⌋, the true interval is the mapped one or a neighbour.
                let m = (3.0 * (hi - lo) / min_gap).ceil();
                if m.is_finite() && m >= 1.0 && m <= MAX_MAP_CELLS as f64 {
                    let m = m as usize;
                    let w = (hi - lo) / m as f64;
                    let last = n - 2;
                    axis.map = (0..m)
                        .map(|c| {
                            let x = lo + c as f64 * w;
                            (nodes.partition_point(|&v| v <= x).saturating_sub(1).min(last)) as u32
                        })
                        .collect();
                    axis.inv_map = m as f64 / (hi - lo);
                }
            }
        }
        axis
    }

    /// Interval index, weight of the upper node in [0, 1], and whether x was clamped.
    #[inline(always)]
    fn locate(&self, x: f64) -> (usize, f64, bool) {
        let clamped = x < self.lo || x > self.hi;
        let x = x.max(self.lo).min(self.hi);
        let last = self.cells.len() - 1;
        let i = if self.uniform {
            // x ∈ [lo, hi]: the product is in [0, n − 1], the conversion exact and safe. A
            // rounding that lands one interval off only moves t to 0 or 1 at a node, where
            // both intervals give the node's value (the `x >= x1` test below keeps nodes exact).
            (((x - self.lo) * self.inv_h) as usize).min(last)
        } else if !self.map.is_empty() {
            // x ∈ [lo, hi], so the product is in [0, m]: the conversion is exact and safe.
            let c = (((x - self.lo) * self.inv_map) as usize).min(self.map.len() - 1);
            let mut i = self.map[c] as usize;
            if i > 0 && x < self.cells[i].x0 {
                i -= 1;
            }
            if i < last && x >= self.cells[i].x1 {
                i += 1;
            }
            i
        } else {
            self.nodes.partition_point(|&v| v <= x).saturating_sub(1).min(last)
        };
        let c = self.cells[i];
        // The upper node is hit exactly (t = 1), not through (x1 − x0)·inv_dx ≈ 1.
        let t = if x >= c.x1 { 1.0 } else { ((x - c.x0) * c.inv_dx).clamp(0.0, 1.0) };
        (i, t, clamped)
    }
}

/// a + t (b − a): exact at t = 0, monotone in t; t = 1 gives b exactly.
#[inline(always)]
fn lerp(a: f64, b: f64, t: f64) -> f64 {
    if t >= 1.0 {
        b
    } else {
        a + t * (b - a)
    }
}

#[inline(always)]
fn lerp4(a: [f64; 4], b: [f64; 4], t: f64) -> [f64; 4] {
    [lerp(a[0], b[0], t), lerp(a[1], b[1], t), lerp(a[2], b[2], t), lerp(a[3], b[3], t)]
}

#[inline(always)]
fn lerp_n<const N: usize>(a: [f64; N], b: [f64; N], t: f64) -> [f64; N] {
    std::array::from_fn(|i| lerp(a[i], b[i], t))
}

/// Trilinear interpolation of N interleaved quantities from base `b` (same lerp order as
/// `evaluate`: spin innermost, speed outermost).
#[inline(always)]
fn tri<const N: usize>(v: &[[f64; N]], b: usize, [ts, ta, tw]: [f64; 3], [ds, da, dw]: [usize; 3]) -> [f64; N] {
    let a0 = lerp_n(lerp_n(v[b], v[b + dw], tw), lerp_n(v[b + da], v[b + da + dw], tw), ta);
    let a1 = lerp_n(lerp_n(v[b + ds], v[b + ds + dw], tw), lerp_n(v[b + ds + da], v[b + ds + da + dw], tw), ta);
    lerp_n(a0, a1, ts)
}

/// Interpolated rebound of the carrier; `None` where a contributing node has it undefined.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Rebound {
    /// e_n = −v_n'/v_n.
    pub normal: Option<f64>,
    /// e_t = v_t'/v_t.
    pub tangential: Option<f64>,
    pub clamped: bool,
}

/// The corners of an impact in two neighbouring coverage slices: base of the lower slice,
/// offset to the upper one and its weight, the three in-slice weights and steps, and whether
/// any input (remaining fraction included) was clamped.
struct SliceCorners {
    base: usize,
    dc: usize,
    tc: f64,
    t: [f64; 3],
    d: [usize; 3],
    clamped: bool,
}

/// Interpolated [detached, north, south, deposited] as fractions (clamped to [0, 1]).
#[inline(always)]
fn detachment_of(r: [f64; 4]) -> Detachment {
    Detachment {
        fraction: r[0].clamp(0.0, 1.0),
        north: r[1].clamp(0.0, 1.0),
        south: r[2].clamp(0.0, 1.0),
        deposited: r[3].clamp(0.0, 1.0),
    }
}

/// The table model: trilinear interpolation in (speed, angle, w_y), linear between coverage
/// slices, clamped to the axes.
#[derive(Debug, Clone)]
pub struct LegacyModel {
    table: Table,
    speed: Axis,
    angle: Axis,
    spin: Axis,
    coverage: Axis,
    /// Flat offset of the full-load slice (the last coverage node).
    top: usize,
    /// Per node [v'/V (x, y, z), ω' (x, y, z)]; empty when the table has no rebound.
    state: Box<[[f64; 6]]>,
    /// Per node, interleaved for one load per corner: [detached, north, south, deposited].
    values: Box<[[f64; 4]]>,
    /// Per node, η alone: the C ABI's single-value call touches 8 doubles, not 32.
    fraction: Box<[f64]>,
    spread: Box<[f64]>,
    /// Per node [e_n, e_t], NaN where undefined (never used in arithmetic: see `rebound`).
    rebound: Box<[[f64; 2]]>,
    bracketing: Bracketing,
}

impl LegacyModel {
    /// Build the model from a validated table, bracketing by index maps.
    pub fn new(table: Table) -> LegacyModel {
        Self::with_bracketing(table, Bracketing::IndexMap)
    }

    pub fn with_bracketing(table: Table, bracketing: Bracketing) -> LegacyModel {
        let [_, na, nw] = table.shape();
        let d = &table.data;
        let speed = Axis::new(&d.speed_m_s, na * nw, bracketing);
        let angle = Axis::new(&d.angle_rad, nw, bracketing);
        let spin = Axis::new(&d.spin_y_rad_s, 1, bracketing);
        let slice = d.slice_len();
        let coverage = Axis::new(d.coverage_nodes(), slice, bracketing);
        let top = (d.coverage_nodes().len() - 1) * slice;
        let n = d.detached_fraction.len();
        let state = if d.has_rebound() {
            (0..n)
                .map(|k| {
                    let (v, w) = (d.rebound_velocity_over_speed[k], d.rebound_spin_rad_s[k]);
                    [v[0], v[1], v[2], w[0], w[1], w[2]]
                })
                .collect()
        } else {
            Box::new([]) as Box<[[f64; 6]]>
        };
        let values = (0..n)
            .map(|k| [d.detached_fraction[k], d.north_fraction[k], d.south_fraction[k], d.deposited_fraction[k]])
            .collect();
        let rebound = (0..n)
            .map(|k| [d.restitution_normal[k].unwrap_or(f64::NAN), d.restitution_tangential[k].unwrap_or(f64::NAN)])
            .collect();
        let spread = d.detached_spread.clone().into_boxed_slice();
        let fraction = d.detached_fraction.clone().into_boxed_slice();
        LegacyModel { speed, angle, spin, coverage, top, state, values, fraction, spread, rebound, bracketing, table }
    }

    /// Load a table file and build its model (errors as [`Table::load`]).
    pub fn load(path: impl AsRef<std::path::Path>) -> Result<LegacyModel, TableError> {
        Table::load(path).map(LegacyModel::new)
    }

    pub fn table(&self) -> &Table {
        &self.table
    }

    pub fn bracketing(&self) -> Bracketing {
        self.bracketing
    }

    /// Base flat index (in the full-load slice), weights and the three steps for an impact.
    #[inline(always)]
    fn corners(&self, impact: &Impact) -> (usize, [f64; 3], [usize; 3], bool) {
        let (b, t, d, c) = self.corners_in_slice(impact);
        (b + self.top, t, d, c)
    }

    /// As `corners`, relative to the start of a coverage slice.
    #[inline(always)]
    fn corners_in_slice(&self, impact: &Impact) -> (usize, [f64; 3], [usize; 3], bool) {
        let (is, ts, cs) = self.speed.locate(impact.speed_m_s);
        let (ia, ta, ca) = self.angle.locate(impact.angle_rad);
        let (iw, tw, cw) = self.spin.locate(impact.spin_y_rad_s);
        let base = is * self.speed.stride + ia * self.angle.stride + iw * self.spin.stride;
        (base, [ts, ta, tw], [self.speed.step, self.angle.step, self.spin.step], cs || ca || cw)
    }

    /// Corners of both coverage slices around `remaining`.
    #[inline(always)]
    fn corners_at(&self, impact: &Impact, remaining: f64) -> SliceCorners {
        let (b, t, d, c) = self.corners_in_slice(impact);
        let (ic, tc, cc) = self.coverage.locate(remaining);
        SliceCorners { base: b + ic * self.coverage.stride, dc: self.coverage.step, tc, t, d, clamped: c || cc }
    }

    /// [detached, north, south, deposited] between two coverage slices.
    #[inline(always)]
    fn detachment_between(&self, k: &SliceCorners) -> Detachment {
        let v = &self.values;
        detachment_of(lerp4(tri(v, k.base, k.t, k.d), tri(v, k.base + k.dc, k.t, k.d), k.tc))
    }

    /// The rebound between two coverage slices (the table must have rebound grids).
    #[inline(always)]
    fn state_between(&self, k: &SliceCorners) -> ReboundState {
        let v = &self.state;
        let r = lerp_n(tri(v, k.base, k.t, k.d), tri(v, k.base + k.dc, k.t, k.d), k.tc);
        ReboundState { velocity_over_speed: [r[0], r[1], r[2]], spin_rad_s: [r[3], r[4], r[5]], clamped: k.clamped }
    }

    /// Remaining-fraction nodes of the table (`[1.0]` without a coverage axis).
    pub fn coverage_nodes(&self) -> &[f64] {
        &self.coverage.nodes
    }

    /// Whether [`rebound_state`](Self::rebound_state) has data.
    pub fn has_rebound(&self) -> bool {
        !self.state.is_empty()
    }

    /// Interpolated spread of η over orientations (max − min), clamped like `evaluate`.
    pub fn spread(&self, impact: &Impact) -> f64 {
        let (b, [ts, ta, tw], [ds, da, dw], _) = self.corners(impact);
        let v = &self.spread;
        let s0 = lerp(lerp(v[b], v[b + dw], tw), lerp(v[b + da], v[b + da + dw], tw), ta);
        let s1 = lerp(lerp(v[b + ds], v[b + ds + dw], tw), lerp(v[b + ds + da], v[b + ds + da + dw], tw), ta);
        lerp(s0, s1, ts).clamp(0.0, 1.0)
    }

    /// Interpolated carrier restitution e_n, e_t. A quantity is `None` when any node with
    /// a non-zero weight has it undefined (e.g. next to the angle-0 row).
    pub fn rebound(&self, impact: &Impact) -> Rebound {
        let (b, [ts, ta, tw], [ds, da, dw], clamped) = self.corners(impact);
        let mut acc = [0.0f64; 2];
        let mut defined = [true; 2];
        for (ks, ws) in [(0, 1.0 - ts), (ds, ts)] {
            for (ka, wa) in [(0, 1.0 - ta), (da, ta)] {
                for (kw, ww) in [(0, 1.0 - tw), (dw, tw)] {
                    let w = ws * wa * ww;
                    if w == 0.0 {
                        continue;
                    }
                    let r = self.rebound[b + ks + ka + kw];
                    for q in 0..2 {
                        // `is_nan` is an unordered compare: no FE_INVALID on a quiet NaN.
                        if r[q].is_nan() {
                            defined[q] = false;
                        } else {
                            acc[q] += w * r[q];
                        }
                    }
                }
            }
        }
        Rebound { normal: defined[0].then_some(acc[0]), tangential: defined[1].then_some(acc[1]), clamped }
    }
}

impl DetachmentModel for LegacyModel {
    /// η alone, bit-identical to `evaluate(..).detachment.fraction` (same lerp order).
    #[inline]
    fn fraction(&self, impact: &Impact) -> (f64, bool) {
        let (b, [ts, ta, tw], [ds, da, dw], clamped) = self.corners(impact);
        let v = &self.fraction;
        let a0 = lerp(lerp(v[b], v[b + dw], tw), lerp(v[b + da], v[b + da + dw], tw), ta);
        let a1 = lerp(lerp(v[b + ds], v[b + ds + dw], tw), lerp(v[b + ds + da], v[b + ds + da + dw], tw), ta);
        (lerp(a0, a1, ts).clamp(0.0, 1.0), clamped)
    }

    #[inline]
    fn evaluate(&self, impact: &Impact) -> Evaluation {
        let (b, [ts, ta, tw], [ds, da, dw], clamped) = self.corners(impact);
        let v = &self.values;
        // Spin innermost, speed outermost: along speed (the axis users sweep most) the
        // result is exactly monotone when the data are.
        let a0 = lerp4(lerp4(v[b], v[b + dw], tw), lerp4(v[b + da], v[b + da + dw], tw), ta);
        let a1 = lerp4(lerp4(v[b + ds], v[b + ds + dw], tw), lerp4(v[b + ds + da], v[b + ds + da + dw], tw), ta);
        let r = lerp4(a0, a1, ts);
        Evaluation { detachment: detachment_of(r), clamped }
    }

    /// Detachment of a carrier that still holds `remaining` (∈ [0, 1]) of the full API load;
    /// fractions are of the APIs on it now. Linear between coverage slices; outside the
    /// table's coverage nodes (any `remaining` < 1 on a table without a coverage axis) the
    /// nearest slice answers and `clamped` is set.
    #[inline]
    fn evaluate_remaining(&self, impact: &Impact, remaining: f64) -> Evaluation {
        let k = self.corners_at(impact, remaining);
        Evaluation { detachment: self.detachment_between(&k), clamped: k.clamped }
    }

    /// The carrier's velocity and spin after the impact, `None` when the table has no
    /// rebound grids (format 1, or a table made without them).
    #[inline]
    fn rebound_state(&self, impact: &Impact, remaining: f64) -> Option<ReboundState> {
        if self.state.is_empty() {
            return None;
        }
        Some(self.state_between(&self.corners_at(impact, remaining)))
    }

    /// Both from one bracketing of the impact.
    #[inline]
    fn evaluate_rebound(&self, impact: &Impact, remaining: f64) -> Option<(Evaluation, ReboundState)> {
        if self.state.is_empty() {
            return None;
        }
        let k = self.corners_at(impact, remaining);
        Some((Evaluation { detachment: self.detachment_between(&k), clamped: k.clamped }, self.state_between(&k)))
    }

    fn carrier_diameter_range_m(&self) -> (f64, f64) {
        let d = self.table().params().carrier.diameter_m;
        (d, d)
    }

    fn describe(&self) -> String {
        let t = &self.table;
        let [ns, na, nw] = t.shape();
        let (s, a, w) = (t.speed_m_s(), t.angle_rad(), t.spin_y_rad_s());
        let g = t.generator();
        format!(
            "DEM lookup table `{}` ({} v{}, {}): parameter set `{}`, wall `{}`, generated by {} {} on {}; \
             grid {ns} speeds [{}, {}] m/s × {na} angles [{}, {}]° × {nw} spins [{}, {}] rad/s, \
             {} orientation seed(s); {}; {}; trilinear interpolation, inputs outside the axes clamped and flagged.",
            t.display_name(),
            crate::model::table::FORMAT_NAME,
            t.format_version(),
            t.checksum(),
            t.params().name,
            t.wall(),
            g.name,
            g.version,
            t.created_utc(),
            s[0],
            s[ns - 1],
            a[0].to_degrees(),
            a[na - 1].to_degrees(),
            w[0],
            w[nw - 1],
            t.orientation_seeds().len(),
            match t.coverage() {
                [_] => "full load only".to_string(),
                c => format!("{} remaining-fraction slices [{}, {}]", c.len(), c[0], c[c.len() - 1]),
            },
            if t.has_rebound() { "rebound velocity and spin" } else { "no rebound" },
        )
    }
}
