//! Trilinear interpolation in a [`Table`], the per-collision path of the table model.
//! Coverage-aware tables (format 2) hold one (speed, angle, w_y) slice per remaining-fraction
//! node; a call with a remaining fraction interpolates linearly between two slices, a call
//! without one reads the full-load slice alone (the same eight corners as a format-1 table).
//!
//! Per call: three brackets, eight corner loads, seven lerps per quantity. No allocation,
//! no lock, no division (inverse spacings are precomputed), no float→int conversion of an
//! out-of-range value (inputs are clamped to the axis before the index map is read), so no
//! floating-point exception flag is raised for a validated impact. No branch depends on the
//! input either: clamping, bracketing, weights and lerps are selects (min/max, compare and
//! blend), so random impacts cost no mispredicted branch — that, not arithmetic, was most of
//! a call (docs/performance.md).

use super::format::TableData;
use super::{Table, TableError};
use crate::model::{
    outside_diameter_range, Detachment, DetachmentModel, Evaluation, Impact, ReboundState, DIAMETER_MATCH,
};

#[cfg(test)]
mod legacy;

/// How an input is bracketed between two axis nodes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Bracketing {
    /// Equally spaced axes by one multiplication, others by a precomputed uniform-cell map
    /// and one branch-free correction step. Falls back to binary search on an axis too
    /// irregular for a small map.
    IndexMap,
    /// Binary search over the nodes (kept for comparison and as the fallback).
    BinarySearch,
}

/// Largest index map per axis; a more irregular axis is bracketed by binary search.
const MAX_MAP_CELLS: usize = 1 << 16;

/// The interval that starts at one node: the node, 1/(x1 − x0), the node's offset in the
/// flat grid and the offset to the interval's upper node. The last node has an interval of
/// its own (inverse 0, step 0: both "corners" are the node), so that an input on a node,
/// the top one included, is always at t = 0 of the node's interval and comes out exact
/// without a select in every lerp.
#[derive(Debug, Clone, Copy)]
struct Cell {
    x0: f64,
    inv_dx: f64,
    offset: usize,
    step: usize,
}

/// One cell of an index map: the lowest interval any x mapped to this cell can lie in, and
/// the node above it. x ≥ `next` means the interval above.
#[derive(Debug, Clone, Copy)]
struct MapCell {
    next: f64,
    i: usize,
}

/// Where an input lies on one axis: the flat offsets of its lower node and of the step to
/// the upper one, the weight of the upper node, whether the input was clamped.
#[derive(Debug, Clone, Copy)]
struct Located {
    offset: usize,
    step: usize,
    t: f64,
    clamped: bool,
}

#[derive(Debug, Clone)]
struct Axis {
    nodes: Box<[f64]>,
    /// One interval per node (see [`Cell`]): n − 1 real ones and the last node's.
    cells: Box<[Cell]>,
    lo: f64,
    hi: f64,
    /// Index map: cell c = ⌊(x − lo)·inv_map⌋ (c ≤ m: one entry per cell and one for x = hi).
    /// Empty when the axis is bracketed by binary search.
    map: Box<[MapCell]>,
    inv_map: f64,
}

/// x limited to [lo, hi] (x is never NaN here): `maxsd`/`minsd`, no branch.
#[inline(always)]
fn clamp_to(x: f64, lo: f64, hi: f64) -> f64 {
    let x = if x < lo { lo } else { x };
    if x > hi {
        hi
    } else {
        x
    }
}

impl Axis {
    fn new(nodes: &[f64], stride: usize, bracketing: Bracketing) -> Axis {
        let n = nodes.len();
        let (lo, hi) = (nodes[0], nodes[n - 1]);
        // Validation guarantees x1 − x0 ≥ 1e-9·max(1,|x|): the inverses are finite.
        let cells = (0..n)
            .map(|i| match nodes.get(i + 1) {
                Some(&x1) => Cell { x0: nodes[i], inv_dx: 1.0 / (x1 - nodes[i]), offset: i * stride, step: stride },
                None => Cell { x0: nodes[i], inv_dx: 0.0, offset: i * stride, step: 0 },
            })
            .collect();
        let mut axis = Axis { nodes: nodes.into(), cells, lo, hi, map: Box::new([]), inv_map: 0.0 };
        if bracketing == Bracketing::IndexMap {
            if let Some((map, inv_map)) = Self::index_map(nodes) {
                (axis.map, axis.inv_map) = (map, inv_map);
            }
        }
        axis
    }

    /// The index map of an axis, `None` if it would exceed [`MAX_MAP_CELLS`].
    ///
    /// Equally spaced nodes (to 1e-12): one map cell per interval, c = ⌊(x − lo)·inv_h⌋,
    /// corrected upwards when x ≥ node c + 1 (a product rounded down at a node). A product
    /// rounded up just below node c gives t < 0, clamped to 0: that node's value, as before.
    ///
    /// Other axes: cells of width w ≤ min_gap / 2; cell c records the interval of
    /// lo + (c − ¼)·w. An x that ⌊(x − lo)·inv_map⌋ sends to c lies in [lo + (c − ¼)w,
    /// lo + (c + 1¼)w) whatever the rounding (far below ¼ cell), a span of 1½·w ≤ ¾·min_gap
    /// that holds at most one node: the interval is the recorded one or the next, decided by
    /// one compare with `next`.
    ///
    /// Either way an x on a node lands on that node's interval at t = 0, x = hi on the top
    /// node's own interval.
    fn index_map(nodes: &[f64]) -> Option<(Box<[MapCell]>, f64)> {
        let n = nodes.len();
        let (lo, hi) = (nodes[0], nodes[n - 1]);
        if n == 1 {
            // (x − lo)·0 = 0, and x = lo = hi is the node's own interval.
            return Some((vec![MapCell { next: f64::INFINITY, i: 0 }; 2].into(), 0.0));
        }
        let last = n - 2;
        let cell = |i: usize| MapCell { next: nodes[i + 1], i };
        let h = (hi - lo) / (n - 1) as f64;
        if nodes.windows(2).all(|w| ((w[1] - w[0]) - h).abs() <= 1e-12 * h) {
            let map = (0..=last + 1).map(|c| cell(c.min(last))).collect();
            return Some((map, 1.0 / h));
        }
        let min_gap = nodes.windows(2).map(|w| w[1] - w[0]).fold(f64::INFINITY, f64::min);
        let m = (2.0 * (hi - lo) / min_gap).ceil();
        if !(m.is_finite() && m >= 1.0 && m <= MAX_MAP_CELLS as f64) {
            return None;
        }
        let m = m as usize;
        let w = (hi - lo) / m as f64;
        let map = (0..=m)
            .map(|c| {
                let probe = (lo + (c as f64 - 0.25) * w).max(lo);
                cell(nodes.partition_point(|&v| v <= probe).saturating_sub(1).min(last))
            })
            .collect();
        Some((map, m as f64 / (hi - lo)))
    }

    /// Where x lies, by the index map if the axis has one, else by binary search.
    #[inline(always)]
    fn locate(&self, x: f64) -> Located {
        if self.map.is_empty() {
            self.locate_searched(x)
        } else {
            self.locate_mapped(x)
        }
    }

    /// `locate` through the index map (the map must exist).
    #[inline(always)]
    fn locate_mapped(&self, x: f64) -> Located {
        // `|` of the two compares, not `||`: no branch.
        let clamped = (x < self.lo) | (x > self.hi);
        let x = clamp_to(x, self.lo, self.hi);
        // x ∈ [lo, hi], so the product is in [0, m] (m ≤ 2^16): the conversion is exact and
        // raises nothing. `as u32` saturates in fewer instructions than `as usize`.
        let e = self.map[((x - self.lo) * self.inv_map) as u32 as usize];
        self.weight(x, e.i + (x >= e.next) as usize, clamped)
    }

    #[inline(always)]
    fn locate_searched(&self, x: f64) -> Located {
        let clamped = (x < self.lo) | (x > self.hi);
        let x = clamp_to(x, self.lo, self.hi);
        // The last node ≤ x: x ≥ lo, so there is one; x = hi is the top node's interval.
        self.weight(x, self.nodes.partition_point(|&v| v <= x).saturating_sub(1), clamped)
    }

    #[inline(always)]
    fn weight(&self, x: f64, i: usize, clamped: bool) -> Located {
        let c = self.cells[i];
        // x ∈ [x0, x1) up to the rounding of a uniform map: t ∈ [0, 1] after the clamp, 0 on a
        // node and on the top node's own interval (inverse 0).
        let t = clamp_to((x - c.x0) * c.inv_dx, 0.0, 1.0);
        Located { offset: c.offset, step: c.step, t, clamped }
    }
}

/// a + t (b − a): exact at t = 0, monotone in t. No select for t = 1: bracketing puts an
/// input on a node at t = 0 of that node's interval (t = 1 only within rounding of a node,
/// where a + (b − a) is b to an ulp).
#[inline(always)]
fn lerp(a: f64, b: f64, t: f64) -> f64 {
    a + t * (b - a)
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

/// Trilinear interpolation of one scalar quantity from base `b` (the lerp order of `tri`).
#[inline(always)]
fn tri1(v: &[f64], b: usize, [ts, ta, tw]: [f64; 3], [ds, da, dw]: [usize; 3]) -> f64 {
    let a0 = lerp(lerp(v[b], v[b + dw], tw), lerp(v[b + da], v[b + da + dw], tw), ta);
    let a1 = lerp(lerp(v[b + ds], v[b + ds + dw], tw), lerp(v[b + ds + da], v[b + ds + da + dw], tw), ta);
    lerp(a0, a1, ts)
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
/// any input (remaining fraction included) was clamped. Valid in every table on the same
/// axes (the slices of a history table share them: one bracketing serves them all).
pub(super) struct SliceCorners {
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
        fraction: clamp_to(r[0], 0.0, 1.0),
        north: clamp_to(r[1], 0.0, 1.0),
        south: clamp_to(r[2], 0.0, 1.0),
        deposited: clamp_to(r[3], 0.0, 1.0),
    }
}

/// A rebound from its 6 interpolated quantities [v'/V (x, y, z), ω' (x, y, z)].
#[inline(always)]
fn state_of(r: [f64; 6], clamped: bool) -> ReboundState {
    ReboundState { velocity_over_speed: [r[0], r[1], r[2]], spin_rad_s: [r[3], r[4], r[5]], clamped }
}

/// Call the AVX2 compilation of a method when the CPU has AVX2 (detected once, when the
/// model is built), the portable one otherwise.
macro_rules! wide {
    ($self:ident, $portable:ident, $avx2:ident($($arg:expr),*)) => {{
        #[cfg(target_arch = "x86_64")]
        let r = if $self.avx2 {
            // SAFETY: `avx2` is set only when the CPU reports AVX2.
            unsafe { $self.$avx2($($arg),*) }
        } else {
            $self.$portable($($arg),*)
        };
        #[cfg(not(target_arch = "x86_64"))]
        let r = $self.$portable($($arg),*);
        r
    }};
}

/// The table model: trilinear interpolation in (speed, angle, w_y), linear between coverage
/// slices, clamped to the axes.
#[derive(Debug, Clone)]
pub struct TableModel {
    table: Table,
    speed: Axis,
    angle: Axis,
    spin: Axis,
    coverage: Axis,
    /// Carrier-diameter slices (one node for a one-carrier table), each a block of coverage
    /// slices; see [`TableModel::over_diameters`].
    diameter: Axis,
    /// Flat offset of the diameter block the one-diameter calls answer in (0 for a
    /// one-carrier table).
    block: usize,
    /// Flat offset of that block's full-load slice (its last coverage node).
    top: usize,
    /// One coverage node: the coverage lerp is skipped (it would be a + 0·(a − a) = a).
    one_coverage: bool,
    /// Per node [v'/V (x, y, z), ω' (x, y, z)]; empty when the table has no rebound.
    state: Box<[[f64; 6]]>,
    /// Per node, interleaved for one load per corner: [detached, north, south, deposited].
    values: Box<[[f64; 4]]>,
    /// Per node, η alone: the C ABI's single-value call touches 8 doubles, not 32.
    fraction: Box<[f64]>,
    spread: Box<[f64]>,
    /// Per node [e_n, e_t], NaN where undefined (never used in arithmetic: see `rebound`).
    rebound: Box<[[f64; 2]]>,
    /// Per node, the bare share after the impact (a history slice); empty otherwise.
    history_after: Box<[f64]>,
    bracketing: Bracketing,
    /// Every axis has an index map (the per-call fast path).
    mapped: bool,
    /// The CPU has AVX2 (the 4-quantity paths use it).
    avx2: bool,
}

fn cpu_has_avx2() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::arch::is_x86_feature_detected!("avx2")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

impl TableModel {
    /// Build the model from a validated table, bracketing by index maps.
    pub fn new(table: Table) -> TableModel {
        Self::with_bracketing(table, Bracketing::IndexMap)
    }

    pub fn with_bracketing(table: Table, bracketing: Bracketing) -> TableModel {
        Self::build(None, 0, table, bracketing)
    }

    /// One model over every diameter slice of a sized table's `data` (format 3), for
    /// `evaluate_sized`: the impact is bracketed once and the two diameter slices around the
    /// queried carrier are read from one flat grid. The one-diameter calls answer in slice
    /// `reference`, whose own one-carrier table `table` is (what `table()` and `describe`
    /// show).
    pub(super) fn over_diameters(data: &TableData, reference: usize, table: Table) -> TableModel {
        Self::build(Some(data), reference, table, Bracketing::IndexMap)
    }

    /// The model over `data`, or over `table`'s own data when `None`.
    fn build(data: Option<&TableData>, reference: usize, table: Table, bracketing: Bracketing) -> TableModel {
        let d = data.unwrap_or(&table.data);
        let (_, na, nw) = d.n();
        let speed = Axis::new(&d.speed_m_s, na * nw, bracketing);
        let angle = Axis::new(&d.angle_rad, nw, bracketing);
        let spin = Axis::new(&d.spin_y_rad_s, 1, bracketing);
        let slice = d.slice_len();
        let coverage = Axis::new(d.coverage_nodes(), slice, bracketing);
        // A handful of nodes, bracketed by a scan (`locate_diameter`): no index map.
        let diameter = Axis::new(&d.diameter_nodes(), d.diameter_slice_len(), Bracketing::BinarySearch);
        let block = reference * d.diameter_slice_len();
        let top = block + (d.coverage_nodes().len() - 1) * slice;
        let one_coverage = d.coverage_nodes().len() == 1;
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
        let history_after = d.history_after.clone().into_boxed_slice();
        let mapped = [&speed, &angle, &spin, &coverage].iter().all(|a| !a.map.is_empty());
        TableModel {
            speed,
            angle,
            spin,
            coverage,
            diameter,
            block,
            top,
            one_coverage,
            state,
            values,
            fraction,
            spread,
            rebound,
            history_after,
            bracketing,
            mapped,
            avx2: cpu_has_avx2(),
            table,
        }
    }

    /// Load a table file and build its model (errors as [`Table::load`]).
    pub fn load(path: impl AsRef<std::path::Path>) -> Result<TableModel, TableError> {
        Table::load(path).map(TableModel::new)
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
        // One predictable branch per call, not one per axis.
        if self.mapped {
            self.corners_by(impact, Axis::locate_mapped)
        } else {
            self.corners_by(impact, Axis::locate)
        }
    }

    #[inline(always)]
    fn corners_by(
        &self,
        impact: &Impact,
        locate: impl Fn(&Axis, f64) -> Located,
    ) -> (usize, [f64; 3], [usize; 3], bool) {
        let s = locate(&self.speed, impact.speed_m_s);
        let a = locate(&self.angle, impact.angle_rad);
        let w = locate(&self.spin, impact.spin_y_rad_s);
        (s.offset + a.offset + w.offset, [s.t, a.t, w.t], [s.step, a.step, w.step], s.clamped | a.clamped | w.clamped)
    }

    /// Corners of both coverage slices around `remaining`, in the one-diameter block;
    /// [`TableModel::answer_at`] of any table on the same axes reads them.
    #[inline(always)]
    pub(super) fn corners_at(&self, impact: &Impact, remaining: f64) -> SliceCorners {
        self.corners_in_block(impact, remaining, self.block)
    }

    /// Corners of both coverage slices around `remaining` in the diameter block at `block`.
    #[inline(always)]
    fn corners_in_block(&self, impact: &Impact, remaining: f64, block: usize) -> SliceCorners {
        let (b, t, d, c, k) = if self.mapped {
            let (b, t, d, c) = self.corners_by(impact, Axis::locate_mapped);
            (b, t, d, c, self.coverage.locate_mapped(remaining))
        } else {
            let (b, t, d, c) = self.corners_by(impact, Axis::locate);
            (b, t, d, c, self.coverage.locate(remaining))
        };
        SliceCorners { base: block + b + k.offset, dc: k.step, tc: k.t, t, d, clamped: c | k.clamped }
    }

    /// Where a carrier diameter lies on the diameter axis: the lower slice's block, the step to
    /// the upper one and its weight, and whether `d` lay outside the axis by more than
    /// [`DIAMETER_MATCH`]. Within that tolerance of a node is the node (t = 0 of its own
    /// block): a diameter that went through single precision or a unit change reads the node's
    /// slice exactly. A handful of nodes: a scan is cheapest.
    #[inline(always)]
    fn locate_diameter(&self, d: f64) -> Located {
        let ax = &self.diameter;
        let clamped = outside_diameter_range(d, (ax.lo, ax.hi));
        let x = clamp_to(d, ax.lo, ax.hi);
        let n = ax.nodes.len();
        let mut i = 0;
        while i + 1 < n && x >= ax.nodes[i + 1] {
            i += 1;
        }
        let c = ax.cells[i];
        let mut t = clamp_to((x - c.x0) * c.inv_dx, 0.0, 1.0);
        if i + 1 < n {
            let (x0, x1) = (ax.nodes[i], ax.nodes[i + 1]);
            if t * (x1 - x0) <= DIAMETER_MATCH * x0 {
                t = 0.0;
            } else if (1.0 - t) * (x1 - x0) <= DIAMETER_MATCH * x1 {
                let up = ax.cells[i + 1];
                return Located { offset: up.offset, step: up.step, t: 0.0, clamped };
            }
        }
        Located { offset: c.offset, step: c.step, t, clamped }
    }

    /// N interleaved quantities between the two coverage slices of `k`, from `base` (k.base
    /// or the same corners one diameter slice up).
    #[inline(always)]
    fn between<const N: usize>(&self, v: &[[f64; N]], k: &SliceCorners, base: usize) -> [f64; N] {
        if self.one_coverage {
            tri(v, base, k.t, k.d)
        } else {
            lerp_n(tri(v, base, k.t, k.d), tri(v, base + k.dc, k.t, k.d), k.tc)
        }
    }

    /// [detached, north, south, deposited] between two coverage slices.
    #[inline(always)]
    fn detachment_between(&self, k: &SliceCorners) -> Detachment {
        detachment_of(self.between(&self.values, k, k.base))
    }

    /// The rebound between two coverage slices (the table must have rebound grids).
    #[inline(always)]
    fn state_between(&self, k: &SliceCorners) -> ReboundState {
        state_of(self.between(&self.state, k, k.base), k.clamped)
    }

    /// η alone between two coverage slices (the same lerps as the first quantity of
    /// `detachment_between`, so the same bits).
    #[inline(always)]
    fn fraction_between(&self, k: &SliceCorners) -> f64 {
        self.scalar_between(&self.fraction, k)
    }

    /// One per-node scalar (η, the bare share after) between two coverage slices, clamped to
    /// [0, 1].
    #[inline(always)]
    fn scalar_between(&self, v: &[f64], k: &SliceCorners) -> f64 {
        let one = |b: usize| tri1(v, b, k.t, k.d);
        let f = if self.one_coverage { one(k.base) } else { lerp(one(k.base), one(k.base + k.dc), k.tc) };
        clamp_to(f, 0.0, 1.0)
    }

    /// Detachment and rebound of a carrier of diameter `d`: the coverage-slice answers of
    /// the two diameter slices around it, linear between them (one bracketing of the impact).
    #[inline(always)]
    fn evaluate_sized_portable(&self, impact: &Impact, remaining: f64, d: f64) -> (Evaluation, Option<ReboundState>) {
        let g = self.locate_diameter(d);
        let k = self.corners_in_block(impact, remaining, g.offset);
        let clamped = k.clamped | g.clamped;
        let e = Evaluation { detachment: detachment_of(self.across_diameter(&self.values, &k, &g)), clamped };
        if self.state.is_empty() {
            return (e, None);
        }
        (e, Some(state_of(self.across_diameter(&self.state, &k, &g), clamped)))
    }

    /// N quantities linear between the diameter slice at `k` and the one `g.step` above (the
    /// lower slice alone on a node).
    #[inline(always)]
    fn across_diameter<const N: usize>(&self, v: &[[f64; N]], k: &SliceCorners, g: &Located) -> [f64; N] {
        let lo = self.between(v, k, k.base);
        if g.t == 0.0 {
            lo
        } else {
            lerp_n(lo, self.between(v, k, k.base + g.step), g.t)
        }
    }

    #[inline(always)]
    fn evaluate_portable(&self, impact: &Impact) -> Evaluation {
        let (b, [ts, ta, tw], [ds, da, dw], clamped) = self.corners(impact);
        let v = &self.values;
        // Spin innermost, speed outermost: along speed (the axis users sweep most) the
        // result is exactly monotone when the data are.
        let a0 = lerp4(lerp4(v[b], v[b + dw], tw), lerp4(v[b + da], v[b + da + dw], tw), ta);
        let a1 = lerp4(lerp4(v[b + ds], v[b + ds + dw], tw), lerp4(v[b + ds + da], v[b + ds + da + dw], tw), ta);
        let r = lerp4(a0, a1, ts);
        Evaluation { detachment: detachment_of(r), clamped }
    }

    #[inline(always)]
    fn evaluate_remaining_portable(&self, impact: &Impact, remaining: f64) -> Evaluation {
        let k = self.corners_at(impact, remaining);
        Evaluation { detachment: self.detachment_between(&k), clamped: k.clamped }
    }

    #[inline(always)]
    fn rebound_state_portable(&self, impact: &Impact, remaining: f64) -> ReboundState {
        self.state_between(&self.corners_at(impact, remaining))
    }

    #[inline(always)]
    fn evaluate_rebound_portable(&self, impact: &Impact, remaining: f64) -> (Evaluation, ReboundState) {
        let k = self.corners_at(impact, remaining);
        (Evaluation { detachment: self.detachment_between(&k), clamped: k.clamped }, self.state_between(&k))
    }

    // The same bodies compiled for AVX2: one [detached, north, south, deposited] lerp is one
    // 4-wide instruction instead of two 2-wide ones. Rust never contracts a·b + c into an FMA,
    // so both compilations round alike: the answers are bit-identical (tested).
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn evaluate_avx2(&self, impact: &Impact) -> Evaluation {
        self.evaluate_portable(impact)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn evaluate_remaining_avx2(&self, impact: &Impact, remaining: f64) -> Evaluation {
        self.evaluate_remaining_portable(impact, remaining)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn rebound_state_avx2(&self, impact: &Impact, remaining: f64) -> ReboundState {
        self.rebound_state_portable(impact, remaining)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn evaluate_sized_avx2(&self, impact: &Impact, remaining: f64, d: f64) -> (Evaluation, Option<ReboundState>) {
        self.evaluate_sized_portable(impact, remaining, d)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn evaluate_rebound_avx2(&self, impact: &Impact, remaining: f64) -> (Evaluation, ReboundState) {
        self.evaluate_rebound_portable(impact, remaining)
    }

    /// Detachment, rebound (when the table has it) and bare share after (when it is a
    /// history slice) at corners located in a table on the same axes: the same arithmetic as
    /// `evaluate_rebound` / `evaluate_remaining` and `history_after`, so the same bits.
    #[inline]
    pub(super) fn answer_at(&self, k: &SliceCorners) -> (Evaluation, Option<ReboundState>, Option<f64>) {
        wide!(self, answer_at_portable, answer_at_avx2(k))
    }

    #[inline(always)]
    fn answer_at_portable(&self, k: &SliceCorners) -> (Evaluation, Option<ReboundState>, Option<f64>) {
        let e = Evaluation { detachment: self.detachment_between(k), clamped: k.clamped };
        let r = (!self.state.is_empty()).then(|| self.state_between(k));
        let h = (!self.history_after.is_empty()).then(|| self.scalar_between(&self.history_after, k));
        (e, r, h)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn answer_at_avx2(&self, k: &SliceCorners) -> (Evaluation, Option<ReboundState>, Option<f64>) {
        self.answer_at_portable(k)
    }

    /// Remaining-fraction nodes of the table (`[1.0]` without a coverage axis).
    /// The bare share after the impact of a carrier holding `remaining`, interpolated like η
    /// (same corners and weights); `None` unless the table is a history slice.
    pub fn history_after(&self, impact: &Impact, remaining: f64) -> Option<f64> {
        if self.history_after.is_empty() {
            return None;
        }
        Some(self.scalar_between(&self.history_after, &self.corners_at(impact, remaining)))
    }

    pub fn coverage_nodes(&self) -> &[f64] {
        &self.coverage.nodes
    }

    /// Whether [`rebound_state`](Self::rebound_state) has data.
    pub fn has_rebound(&self) -> bool {
        !self.state.is_empty()
    }

    /// Interpolated spread of η over orientations (max − min), clamped like `evaluate`.
    pub fn spread(&self, impact: &Impact) -> f64 {
        let (b, t, d, _) = self.corners(impact);
        tri1(&self.spread, b, t, d).clamp(0.0, 1.0)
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

impl DetachmentModel for TableModel {
    /// η alone, bit-identical to `evaluate(..).detachment.fraction` (same lerp order).
    #[inline]
    fn fraction(&self, impact: &Impact) -> (f64, bool) {
        let (b, t, d, clamped) = self.corners(impact);
        (clamp_to(tri1(&self.fraction, b, t, d), 0.0, 1.0), clamped)
    }

    #[inline]
    fn evaluate(&self, impact: &Impact) -> Evaluation {
        wide!(self, evaluate_portable, evaluate_avx2(impact))
    }

    /// Detachment of a carrier that still holds `remaining` (∈ [0, 1]) of the full API load;
    /// fractions are of the APIs on it now. Linear between coverage slices; outside the
    /// table's coverage nodes (any `remaining` < 1 on a table without a coverage axis) the
    /// nearest slice answers and `clamped` is set.
    #[inline]
    fn evaluate_remaining(&self, impact: &Impact, remaining: f64) -> Evaluation {
        wide!(self, evaluate_remaining_portable, evaluate_remaining_avx2(impact, remaining))
    }

    /// The carrier's velocity and spin after the impact, `None` when the table has no
    /// rebound grids (format 1, or a table made without them).
    #[inline]
    fn rebound_state(&self, impact: &Impact, remaining: f64) -> Option<ReboundState> {
        if self.state.is_empty() {
            return None;
        }
        Some(wide!(self, rebound_state_portable, rebound_state_avx2(impact, remaining)))
    }

    /// Both from one bracketing of the impact.
    #[inline]
    fn evaluate_rebound(&self, impact: &Impact, remaining: f64) -> Option<(Evaluation, ReboundState)> {
        if self.state.is_empty() {
            return None;
        }
        Some(wide!(self, evaluate_rebound_portable, evaluate_rebound_avx2(impact, remaining)))
    }

    /// η alone for a carrier holding `remaining`, bit-identical to
    /// `evaluate_remaining(..).detachment.fraction` (8 or 16 corners of η, not of 4 quantities).
    #[inline]
    fn fraction_remaining(&self, impact: &Impact, remaining: f64) -> (f64, bool) {
        let k = self.corners_at(impact, remaining);
        (self.fraction_between(&k), k.clamped)
    }

    /// A one-carrier table's own diameter twice; a model over diameter slices
    /// ([`TableModel::over_diameters`]) its axis.
    fn carrier_diameter_range_m(&self) -> (f64, f64) {
        (self.diameter.lo, self.diameter.hi)
    }

    /// One bracketing of the impact for both diameter slices around `carrier_diameter_m`
    /// (a one-carrier table: its own slice, flagged for any other diameter).
    #[inline]
    fn evaluate_sized(
        &self,
        impact: &Impact,
        remaining: f64,
        carrier_diameter_m: f64,
    ) -> (Evaluation, Option<ReboundState>) {
        wide!(self, evaluate_sized_portable, evaluate_sized_avx2(impact, remaining, carrier_diameter_m))
    }

    fn describe(&self) -> String {
        let t = &self.table;
        let [ns, na, nw] = t.shape();
        let (s, a, w) = (t.speed_m_s(), t.angle_rad(), t.spin_y_rad_s());
        let g = t.generator();
        format!(
            "DEM lookup table `{}` ({} v{}, {}): parameter set `{}`, wall `{}`, generated by {} {} on {}; \
             grid {ns} speeds [{}, {}] m/s × {na} angles [{}, {}]° × {nw} spins [{}, {}] rad/s, \
             {} orientation seed(s); {}; {}; {}; trilinear interpolation, inputs outside the axes clamped and flagged.",
            t.display_name(),
            super::FORMAT_NAME,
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
            reading_of(t.dem_settings()),
        )
    }
}

#[cfg(test)]
mod fraction_tests {
    use super::*;
    use crate::model::table::{synthetic::synthetic_table, Axes};

    /// Point i of a deterministic spread over and beyond the paper grid.
    fn point(i: usize) -> Impact {
        let x = i as f64;
        Impact {
            speed_m_s: (x * 0.37) % 25.0,
            angle_rad: (x * 0.0123) % std::f64::consts::FRAC_PI_2,
            spin_y_rad_s: ((x * 977.0) % 3e5) - 1.5e5,
        }
    }

    /// `fraction_remaining` is `evaluate_remaining`'s fraction and flag, bit for bit, on a
    /// table with and without a coverage axis, remaining fractions on and between the nodes
    /// and below the lowest.
    #[test]
    fn fraction_remaining_is_bit_identical_to_evaluate_remaining() {
        let mut cov = Axes::paper_default();
        cov.coverage = vec![0.1, 0.25, 0.5, 0.75, 1.0];
        for m in [TableModel::new(synthetic_table(Axes::paper_default())), TableModel::new(synthetic_table(cov))] {
            for i in 0..20_000 {
                let (imp, rem) = (point(i), [1.0, 0.75, 0.05, (i as f64 * 0.013) % 1.0][i % 4]);
                let e = m.evaluate_remaining(&imp, rem);
                let (f, c) = m.fraction_remaining(&imp, rem);
                assert_eq!((f.to_bits(), c), (e.detachment.fraction.to_bits(), e.clamped), "{imp:?} {rem}");
            }
        }
    }

    #[test]
    fn fraction_path_is_bit_identical_to_evaluate() {
        let m = TableModel::new(synthetic_table(Axes::paper_default()));
        for i in 0..20_000 {
            let imp = point(i);
            let e = m.evaluate(&imp);
            let (f, c) = m.fraction(&imp);
            assert_eq!(f.to_bits(), e.detachment.fraction.to_bits());
            assert_eq!(c, e.clamped);
        }
    }
}

#[cfg(test)]
mod fast_path_tests {
    use super::legacy::LegacyModel;
    use super::*;
    use crate::model::table::{synthetic::synthetic_table, Axes};

    fn shipped(name: &str) -> Table {
        Table::load(format!("{}/tables/{name}", env!("CARGO_MANIFEST_DIR"))).unwrap()
    }

    fn tables() -> Vec<Table> {
        let mut cov = Axes::paper_default();
        cov.coverage = vec![0.1, 0.25, 0.5, 0.75, 1.0];
        let mut single_spin = Axes::paper_default();
        single_spin.spin_y_rad_s = vec![0.0];
        vec![
            shipped("table1-elastic.json"),
            shipped("table1-elastic-coverage.json"),
            synthetic_table(Axes::paper_default()),
            synthetic_table(cov),
            synthetic_table(single_spin),
        ]
    }

    /// Deterministic inputs over and beyond every axis (about a fifth clamped on each).
    struct Points(u64);
    impl Points {
        fn unit(&mut self) -> f64 {
            self.0 = self.0.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (self.0 >> 11) as f64 / (1u64 << 53) as f64
        }
        fn around(&mut self, nodes: &[f64]) -> f64 {
            let (lo, hi) = (nodes[0], nodes[nodes.len() - 1]);
            let span = (hi - lo).max(1.0);
            lo - 0.2 * span + 1.4 * span * self.unit()
        }
        fn impact(&mut self, t: &Table) -> (Impact, f64) {
            let imp = Impact {
                speed_m_s: self.around(t.speed_m_s()).max(0.0),
                angle_rad: self.around(t.angle_rad()).clamp(0.0, std::f64::consts::FRAC_PI_2),
                spin_y_rad_s: self.around(t.spin_y_rad_s()),
            };
            (imp, self.around(t.coverage()).clamp(0.0, 1.0))
        }
    }

    fn bits(e: &Evaluation) -> [u64; 4] {
        let d = e.detachment;
        [d.fraction, d.north, d.south, d.deposited].map(f64::to_bits)
    }

    fn state_bits(r: &ReboundState) -> [u64; 6] {
        let v = r.velocity_over_speed;
        let w = r.spin_rad_s;
        [v[0], v[1], v[2], w[0], w[1], w[2]].map(f64::to_bits)
    }

    /// Off the nodes the fast path computes exactly what the previous implementation did
    /// (same interval, same weight, same lerp order), so the answers are the same bits.
    #[test]
    fn bit_identical_to_the_previous_interpolation_off_the_nodes() {
        for t in tables() {
            for br in [Bracketing::IndexMap, Bracketing::BinarySearch] {
                let (new, old) =
                    (TableModel::with_bracketing(t.clone(), br), LegacyModel::with_bracketing(t.clone(), br));
                let mut p = Points(7);
                for _ in 0..20_000 {
                    let (imp, rem) = p.impact(&t);
                    let (e, o) = (new.evaluate(&imp), old.evaluate(&imp));
                    assert_eq!((bits(&e), e.clamped), (bits(&o), o.clamped), "{imp:?} {br:?}");
                    let (f, c) = new.fraction(&imp);
                    assert_eq!((f.to_bits(), c), (o.detachment.fraction.to_bits(), o.clamped), "{imp:?}");
                    let (e, o) = (new.evaluate_remaining(&imp, rem), old.evaluate_remaining(&imp, rem));
                    assert_eq!((bits(&e), e.clamped), (bits(&o), o.clamped), "{imp:?} remaining {rem}");
                    assert_eq!(new.spread(&imp).to_bits(), old.spread(&imp).to_bits());
                    let (r, q) = (new.rebound(&imp), old.rebound(&imp));
                    assert_eq!(
                        (r.normal.map(f64::to_bits), r.tangential.map(f64::to_bits), r.clamped),
                        (q.normal.map(f64::to_bits), q.tangential.map(f64::to_bits), q.clamped)
                    );
                    match (new.evaluate_rebound(&imp, rem), old.evaluate_rebound(&imp, rem)) {
                        (Some((e, r)), Some((o, q))) => {
                            assert_eq!(bits(&e), bits(&o));
                            assert_eq!((state_bits(&r), r.clamped), (state_bits(&q), q.clamped), "{imp:?} {rem}");
                        }
                        (None, None) => {}
                        _ => panic!("rebound availability differs"),
                    }
                }
            }
        }
    }

    /// On a node and one ulp either side the previous code selected b at t = 1 where the
    /// fast path lands on the next interval at t = 0 (or rounds a + (b − a)): the same value
    /// to within an ulp of the quantity.
    #[test]
    fn within_an_ulp_of_the_previous_interpolation_at_nodes() {
        // x and the floats next to it (x = 0: the smallest positive one twice).
        let near = |x: f64| {
            let up = if x == 0.0 { 5e-324 } else { f64::from_bits(x.to_bits() + 1) };
            let down = if x == 0.0 { 5e-324 } else { f64::from_bits(x.to_bits() - 1) };
            [down, x, up]
        };
        for t in tables() {
            let (new, old) = (TableModel::new(t.clone()), LegacyModel::new(t.clone()));
            let (s, a, w) = (t.speed_m_s(), t.angle_rad(), t.spin_y_rad_s());
            for (k, &v) in s.iter().enumerate() {
                for &th in a {
                    for &wy in w {
                        for (vv, tt, ww) in near(v).into_iter().zip(near(th)).zip(near(wy)).map(|((x, y), z)| (x, y, z))
                        {
                            let imp = Impact {
                                speed_m_s: vv.max(0.0),
                                angle_rad: tt.clamp(0.0, std::f64::consts::FRAC_PI_2),
                                spin_y_rad_s: ww,
                            };
                            let rem = t.coverage()[k % t.coverage().len()];
                            let (e, o) = (new.evaluate_remaining(&imp, rem), old.evaluate_remaining(&imp, rem));
                            assert_eq!(e.clamped, o.clamped);
                            let (d, q) = (e.detachment, o.detachment);
                            for (x, y) in [
                                (d.fraction, q.fraction),
                                (d.north, q.north),
                                (d.south, q.south),
                                (d.deposited, q.deposited),
                            ] {
                                assert!((x - y).abs() <= 2.3e-16, "{x} vs {y} at {imp:?}");
                            }
                        }
                    }
                }
            }
        }
    }

    /// A straightforward reference: the interval by a linear scan, t = (x − x0)/(x1 − x0),
    /// the sum of the 8 (16) corner values times the products of their weights.
    fn reference(t: &Table, imp: &Impact, rem: f64) -> ([f64; 4], bool) {
        fn bracket(nodes: &[f64], x: f64) -> (usize, usize, f64, bool) {
            let clamped = x < nodes[0] || x > nodes[nodes.len() - 1];
            let x = x.clamp(nodes[0], nodes[nodes.len() - 1]);
            if nodes.len() == 1 {
                return (0, 0, 0.0, clamped);
            }
            let mut i = 0;
            while i + 2 < nodes.len() && x >= nodes[i + 1] {
                i += 1;
            }
            (i, i + 1, (x - nodes[i]) / (nodes[i + 1] - nodes[i]), clamped)
        }
        let (s0, s1, ts, cs) = bracket(t.speed_m_s(), imp.speed_m_s);
        let (a0, a1, ta, ca) = bracket(t.angle_rad(), imp.angle_rad);
        let (w0, w1, tw, cw) = bracket(t.spin_y_rad_s(), imp.spin_y_rad_s);
        let (c0, c1, tc, cc) = bracket(t.coverage(), rem);
        let mut acc = [0.0; 4];
        for (ic, wc) in [(c0, 1.0 - tc), (c1, tc)] {
            for (is, ws) in [(s0, 1.0 - ts), (s1, ts)] {
                for (ia, wa) in [(a0, 1.0 - ta), (a1, ta)] {
                    for (iw, ww) in [(w0, 1.0 - tw), (w1, tw)] {
                        let v = t.values_at_coverage(ic, is, ia, iw).unwrap();
                        let q = [v.detached_fraction, v.north_fraction, v.south_fraction, v.deposited_fraction];
                        for k in 0..4 {
                            acc[k] += wc * ws * wa * ww * q[k];
                        }
                    }
                }
            }
        }
        (acc.map(|x| x.clamp(0.0, 1.0)), cs || ca || cw || cc)
    }

    #[test]
    fn matches_a_straightforward_interpolation_at_random_points() {
        for t in tables() {
            for br in [Bracketing::IndexMap, Bracketing::BinarySearch] {
                let m = TableModel::with_bracketing(t.clone(), br);
                let mut p = Points(11);
                let mut n_clamped = 0;
                for _ in 0..20_000 {
                    let (imp, rem) = p.impact(&t);
                    let (want, clamped) = reference(&t, &imp, rem);
                    let e = m.evaluate_remaining(&imp, rem);
                    let d = e.detachment;
                    for (got, want) in [d.fraction, d.north, d.south, d.deposited].into_iter().zip(want) {
                        assert!((got - want).abs() <= 1e-15, "{got} vs {want} at {imp:?}, remaining {rem}, {br:?}");
                    }
                    assert_eq!(e.clamped, clamped, "{imp:?} {rem}");
                    n_clamped += clamped as usize;
                    if rem == 1.0 || t.coverage().len() == 1 {
                        let (f, c) = m.fraction(&imp);
                        let (full, cl) = reference(&t, &imp, 1.0);
                        assert!((f - full[0]).abs() <= 1e-15 && c == cl, "{f} vs {} at {imp:?}", full[0]);
                    }
                }
                assert!(n_clamped > 2_000, "the points exercise clamping ({n_clamped})");
            }
        }
    }

    /// The AVX2 compilation of the 4-quantity paths rounds exactly like the portable one.
    #[cfg(target_arch = "x86_64")]
    #[test]
    fn avx2_paths_are_bit_identical_to_portable_ones() {
        if !cpu_has_avx2() {
            return;
        }
        for t in tables() {
            let m = TableModel::new(t.clone());
            let mut p = Points(3);
            for _ in 0..5_000 {
                let (imp, rem) = p.impact(&t);
                // SAFETY: the CPU has AVX2 (checked above).
                unsafe {
                    assert_eq!(bits(&m.evaluate_avx2(&imp)), bits(&m.evaluate_portable(&imp)));
                    assert_eq!(
                        bits(&m.evaluate_remaining_avx2(&imp, rem)),
                        bits(&m.evaluate_remaining_portable(&imp, rem))
                    );
                    if m.has_rebound() {
                        let (e, r) = m.evaluate_rebound_avx2(&imp, rem);
                        let (f, q) = m.evaluate_rebound_portable(&imp, rem);
                        assert_eq!((bits(&e), state_bits(&r)), (bits(&f), state_bits(&q)));
                        assert_eq!(state_bits(&m.rebound_state_avx2(&imp, rem)), state_bits(&q));
                    }
                }
            }
        }
    }
}

/// When the table's η was read, from its DEM settings (docs/physics.md, "What η means").
/// A rolling resistance the DEM ran with (none in the paper) is named too: it changes what
/// the reading means (it stops the post-impact cascade).
pub(crate) fn reading_of(dem_settings: &serde_json::Value) -> String {
    let reading = match dem_settings.get("settle_s").and_then(|v| v.as_f64()) {
        Some(s) if (s - 2e-6).abs() < 1e-12 => "η read at t_off + 2 µs (the impact-only reading)".to_string(),
        Some(s) if (s - 25e-6).abs() < 1e-12 => "η read at t_off + 25 µs (the paper-consistent reading T*)".to_string(),
        Some(s) => format!("η read at t_off + {:.3} µs", s * 1e6),
        None => "η reading not stated (settle_s missing)".to_string(),
    };
    match dem_settings.get("rolling_resistance").and_then(|v| v.as_f64()) {
        Some(mu) if mu > 0.0 => format!("{reading}, with rolling resistance μ_r = {mu} (not in the paper)"),
        _ => reading,
    }
}
