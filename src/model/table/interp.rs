//! The one table model: multilinear interpolation over whatever axes a [`Grid`] has
//! (history, carrier diameter, remaining load, speed, angle, spin; `docs/table-format.md`).
//!
//! Per call: each axis is located once (clamped, bracketed, weighted), the three impact axes
//! give the 8 corners of a trilinear cell, and each outer axis with more than one node doubles
//! the cells read (at most 8 cells: history × diameter × remaining), summed with the products of
//! their weights. An axis of one node costs nothing: it is not located.
//!
//! Locating an axis: uniform axes by one multiplication, others through a precomputed index
//! table whose cells each lie in one interval (nodes commensurate with the cell width, e.g. the
//! paper's angles on a 5° table), then one compare that moves up a node when the product
//! rounded down at a node; only an axis too irregular for a table of [`MAX_MAP_CELLS`] cells is
//! bisected. No allocation, no lock, no division, no float→int conversion of an out-of-range
//! value (inputs are clamped first), so no floating-point exception flag for a validated impact.
//!
//! The one-carrier call (`fraction`: speed, angle, spin at the reference carrier, full load,
//! history 0) has its own path over an η-only array: 8 doubles per call.

use super::grid::{AxisName, Grid};
use super::{Table, TableError};
use crate::model::{
    outside_diameter_range, Answer, Detachment, DetachmentModel, Evaluation, Impact, ReboundState, DIAMETER_MATCH,
};

/// How an input is bracketed between two axis nodes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Bracketing {
    /// Uniform axes by one multiplication, others by a precomputed index table (binary search
    /// on an axis too irregular for one).
    IndexMap,
    /// Binary search over the nodes on every axis (kept for comparison).
    BinarySearch,
}

/// Largest index table per axis; a more irregular axis is bisected.
const MAX_MAP_CELLS: usize = 1 << 12;

/// Values per node of the full answer, interleaved so that one corner is three 4-wide loads:
/// [[η, north, south, deposited], [v'/V (x, y, z), ω'_x], [ω'_y, ω'_z, history after, 0]].
type Rec = [[f64; 4]; 3];

/// The interval that starts at one node: the node, 1/(x1 − x0), the node's flat offset and the
/// step to the upper node. The last node has an interval of its own (inverse 0, step 0), so an
/// input on the top node is at t = 0 and exact; one more cell, at +∞, ends the array so that the
/// rounding correction can always look one cell up.
#[derive(Debug, Clone, Copy)]
struct Cell {
    x0: f64,
    inv_dx: f64,
    offset: usize,
    step: usize,
}

/// What one cell of an axis's index table leads to: the interval the cell lies in and the one
/// above it (for the rounding correction), side by side in one cache line, so that an axis
/// lookup is one load after the product (the index table's entry and then the interval would
/// be two dependent loads). A uniform axis's table has one cell per interval.
#[derive(Debug, Clone, Copy)]
#[repr(align(64))]
struct Span([Cell; 2]);

/// Where an input lies on one axis: the flat offset of its lower node, the step to the upper
/// one, the upper node's weight, whether the input was clamped.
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
    cells: Box<[Cell]>,
    lo: f64,
    hi: f64,
    /// Index-table cells per unit of x (0 for one node).
    inv: f64,
    /// The index table (cell ⌊(x − lo)·inv⌋ → its spans); empty for an axis bisected instead.
    spans: Box<[Span]>,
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
        let mut cells: Vec<Cell> = (0..n)
            .map(|i| match nodes.get(i + 1) {
                Some(&x1) => Cell { x0: nodes[i], inv_dx: 1.0 / (x1 - nodes[i]), offset: i * stride, step: stride },
                None => Cell { x0: nodes[i], inv_dx: 0.0, offset: i * stride, step: 0 },
            })
            .collect();
        cells.push(Cell { x0: f64::INFINITY, inv_dx: 0.0, offset: (n - 1) * stride, step: 0 });
        let (inv, map) = match bracketing {
            Bracketing::IndexMap => Self::index(nodes).unwrap_or((0.0, vec![])),
            Bracketing::BinarySearch => (0.0, vec![]),
        };
        // Every map entry is an interval index < n and `cells` has n + 1 entries, so `i + 1`
        // is in bounds (what `locate`'s unchecked read relies on).
        debug_assert!(map.iter().all(|&i| (i as usize) < n));
        let spans = map.iter().map(|&i| Span([cells[i as usize], cells[i as usize + 1]])).collect();
        Axis { nodes: nodes.into(), cells: cells.into(), lo, hi, inv, spans }
    }

    /// The cheapest way to find an interval. Uniform nodes (each within a few ulps of
    /// lo + i·h): the cell is the interval. Otherwise the smallest m ≤ [`MAX_MAP_CELLS`] for
    /// which every node lies on lo + k·(hi − lo)/m (to 1e-9 of a cell): each table cell then
    /// lies in one interval (recorded at its middle), up to the rounding at its ends, which the
    /// correction of [`Axis::locate`] takes care of upwards and the weight's clamp to [0, 1]
    /// downwards (a product rounded up just below a node gives t < 0: that node's value).
    fn index(nodes: &[f64]) -> Option<(f64, Vec<u32>)> {
        let n = nodes.len();
        if n == 1 {
            return Some((0.0, vec![0]));
        }
        let (lo, hi) = (nodes[0], nodes[n - 1]);
        let h = (hi - lo) / (n - 1) as f64;
        let ulps = 4.0 * f64::EPSILON * lo.abs().max(hi.abs());
        if nodes.iter().enumerate().all(|(i, &x)| (x - (lo + i as f64 * h)).abs() <= ulps) {
            // One cell per interval (the top node's own cell included): the identity map.
            return Some((1.0 / h, (0..n as u32).collect()));
        }
        for m in n - 1..=MAX_MAP_CELLS {
            let w = (hi - lo) / m as f64;
            let on_grid = nodes.iter().all(|&x| {
                let k = (x - lo) / w;
                (k - k.round()).abs() <= 1e-9
            });
            if on_grid {
                let map = (0..=m)
                    .map(|c| {
                        let mid = lo + (c as f64 + 0.5) * w;
                        (nodes.partition_point(|&v| v <= mid).saturating_sub(1)).min(n - 1) as u32
                    })
                    .collect();
                return Some((m as f64 / (hi - lo), map));
            }
        }
        None
    }

    /// Where x lies: clamped to the axis, the interval found, the weight of its upper node.
    #[inline(always)]
    fn locate(&self, x: f64) -> Located {
        // `|` of the two compares, not `||`: no branch.
        let clamped = (x < self.lo) | (x > self.hi);
        let x = clamp_to(x, self.lo, self.hi);
        let s = if self.spans.is_empty() {
            let i = self.nodes.partition_point(|&v| v <= x).saturating_sub(1);
            &self.cells[i..i + 2]
        } else {
            // x ∈ [lo, hi]: the product is finite, in [0, cells + 1) (at most 10^5 nodes or
            // 2^12 cells), so the truncation is exact and raises nothing; `as u32` would add a
            // saturating clamp (four instructions per axis) that cannot apply.
            // SAFETY: the product is finite and within u32 (above); `spans` is not empty and
            // the index is at most its last.
            unsafe {
                let c: u32 = ((x - self.lo) * self.inv).to_int_unchecked();
                &self.spans.get_unchecked((c as usize).min(self.spans.len() - 1)).0[..]
            }
        };
        // A product that rounded down at a node lands one interval low: move up. The cell
        // above the top node is at +∞. The compare indexes the pair (one address, no branch
        // and no select of four field addresses).
        let cell = &s[(x >= s[1].x0) as usize];
        let t = clamp_to((x - cell.x0) * cell.inv_dx, 0.0, 1.0);
        Located { offset: cell.offset, step: cell.step, t, clamped }
    }

    /// Where a carrier diameter lies: as [`Axis::locate`], and within [`DIAMETER_MATCH`] of a
    /// node is the node (t = 0 of its own interval), so a diameter that went through single
    /// precision or a unit change reads the node's slice exactly; clamped only beyond that
    /// tolerance outside the axis.
    #[inline(always)]
    fn locate_diameter(&self, d: f64) -> Located {
        let mut k = self.locate(d);
        k.clamped = outside_diameter_range(d, (self.lo, self.hi));
        if let Some(i) = k.offset.checked_div(k.step) {
            let (x0, x1) = (self.nodes[i], self.nodes[i + 1]);
            if k.t * (x1 - x0) <= DIAMETER_MATCH * x0 {
                k.t = 0.0;
            } else if (1.0 - k.t) * (x1 - x0) <= DIAMETER_MATCH * x1 {
                let up = self.cells[i + 1];
                (k.offset, k.step, k.t) = (up.offset, up.step, 0.0);
            }
        }
        k
    }

    /// Node `i` exactly (offset, no step, weight 0).
    fn at_node(&self, i: usize, clamped: bool) -> Located {
        Located { offset: self.cells[i].offset, step: 0, t: 0.0, clamped }
    }
}

/// An interpolated fraction (η, its parts, the history after, the spread) limited to [0, 1]:
/// the one place answers are clamped, used by every path (one-carrier η, η-only query, full
/// answer, spread), so that they cannot drift apart. Weighted sums of values in [0, 1] can
/// round a few ulps outside it.
#[inline(always)]
fn unit(x: f64) -> f64 {
    clamp_to(x, 0.0, 1.0)
}

#[inline(always)]
fn lerp(a: f64, b: f64, t: f64) -> f64 {
    a + t * (b - a)
}

/// A node's value and its difference to the next spin node's (0 at the top spin node), both
/// stored at load for the η-only arrays of the one-carrier call: a spin lerp a + t·(b − a)
/// then reads (a, b − a) and skips the subtraction, with the same bits (b − a is the same IEEE
/// operation at load as per call), and a trilinear cell is 4 pairs, the same bytes as its 8
/// corners. Spin is the innermost axis, so a node's spin neighbour is the next value; the top
/// spin node's step is 0, its difference 0.
type Pair<T> = [T; 2];

/// The pairs of the 4 lower-spin corners of a trilinear cell from base `b` and steps (speed,
/// angle): [00, 01, 10, 11] in (speed, angle). One bounds check for the cell instead of four.
#[inline(always)]
fn corner_pairs<T>(v: &[T], b: usize, ds: usize, da: usize) -> [&T; 4] {
    let far = b + ds + da;
    assert!(far < v.len(), "a located cell lies inside its grid");
    // SAFETY: every corner index is b plus a sub-sum of (ds, da), so at most `far`, which the
    // assert has just bounded by the length.
    unsafe { [v.get_unchecked(b), v.get_unchecked(b + da), v.get_unchecked(b + ds), v.get_unchecked(far)] }
}

/// The spin lerp from a stored pair: a + t·(b − a), the difference read, not computed.
#[inline(always)]
fn lerp_pair(a: f64, b_minus_a: f64, t: f64) -> f64 {
    a + t * b_minus_a
}

#[inline(always)]
fn lerp4(a: [f64; 4], b: [f64; 4], t: f64) -> [f64; 4] {
    [lerp(a[0], b[0], t), lerp(a[1], b[1], t), lerp(a[2], b[2], t), lerp(a[3], b[3], t)]
}

/// References to the 8 corners of a trilinear cell from base `b` and steps (speed, angle,
/// spin), in the order [000, 001, 010, 011, 100, 101, 110, 111]; one bounds check.
#[inline(always)]
fn corner_refs<T>(v: &[T], b: usize, [ds, da, dw]: [usize; 3]) -> [&T; 8] {
    let far = b + ds + da + dw;
    assert!(far < v.len(), "a located cell lies inside its grid");
    // SAFETY: every corner index is b plus a sub-sum of (ds, da, dw), so at most `far`,
    // which the assert has just bounded by the length.
    unsafe {
        [
            v.get_unchecked(b),
            v.get_unchecked(b + dw),
            v.get_unchecked(b + da),
            v.get_unchecked(b + da + dw),
            v.get_unchecked(b + ds),
            v.get_unchecked(b + ds + dw),
            v.get_unchecked(b + ds + da),
            v.get_unchecked(far),
        ]
    }
}

/// Trilinear interpolation of the first `CH` chunks of the records from base `b`: spin
/// innermost, speed outermost, so that along speed (the axis users sweep most) the result is
/// exactly monotone when the data are. Chunks past `CH` are left 0. The records are not stored
/// as [`Pair`]s: that would double the largest array of a table (13.6 MB for the 6-axis
/// inhaler table instead of 6.8) for 4 subtractions of 21 operations per chunk, and the calls
/// on such tables wait on memory as much as on arithmetic.
#[inline(always)]
fn tri_rec<const CH: usize>(v: &[Rec], b: usize, [ts, ta, tw]: [f64; 3], d: [usize; 3]) -> Rec {
    let c = corner_refs(v, b, d);
    let mut out = [[0.0; 4]; 3];
    for (j, o) in out.iter_mut().enumerate().take(CH) {
        let a0 = lerp4(lerp4(c[0][j], c[1][j], tw), lerp4(c[2][j], c[3][j], tw), ta);
        let a1 = lerp4(lerp4(c[4][j], c[5][j], tw), lerp4(c[6][j], c[7][j], tw), ta);
        *o = lerp4(a0, a1, ts);
    }
    out
}

/// Trilinear interpolation of one scalar quantity (the lerp order of `tri_rec`).
#[inline(always)]
fn tri1(v: &[Pair<f64>], b: usize, [ts, ta, tw]: [f64; 3], [ds, da, _dw]: [usize; 3]) -> f64 {
    let c = corner_pairs(v, b, ds, da);
    let s = |k: usize| lerp_pair(c[k][0], c[k][1], tw);
    let a0 = lerp(s(0), s(1), ta);
    let a1 = lerp(s(2), s(3), ta);
    lerp(a0, a1, ts)
}

/// Each value with its difference to the next spin node's (0 at the top spin node, `nw` spin
/// nodes): what [`Pair`] stores.
fn pairs<T: Copy>(v: &[T], nw: usize, minus: impl Fn(T, T) -> T, zero: T) -> Box<[Pair<T>]> {
    (0..v.len()).map(|k| [v[k], if k % nw + 1 < nw { minus(v[k + 1], v[k]) } else { zero }]).collect()
}

/// The interpolated [η, north, south, deposited] as a detachment, each clamped by [`unit`].
#[inline(always)]
fn detachment_of(f: [f64; 4]) -> Detachment {
    Detachment { fraction: unit(f[0]), north: unit(f[1]), south: unit(f[2]), deposited: unit(f[3]) }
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

/// A located query: the trilinear cell of the impact (base offset, weights, steps) and up to
/// 8 outer cells (history × diameter × remaining) with their weights, and whether any input
/// was clamped.
#[derive(Debug, Clone, Copy)]
pub(super) struct Corners {
    base: usize,
    t: [f64; 3],
    d: [usize; 3],
    outer: [(usize, f64); 8],
    n_outer: usize,
    clamped: bool,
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

/// The table model: multilinear in every axis the table has, clamped to the axes.
#[derive(Debug, Clone)]
pub struct TableModel {
    grid: Grid,
    /// The one-carrier table the one-carrier calls answer from (history 0, the reference
    /// diameter node): what `table()` shows.
    table: Table,
    /// Axes in grid order (history, diameter, remaining, speed, angle, spin).
    axes: [Axis; 6],
    /// Outer axes located per query: those of history, diameter, remaining with > 1 node.
    outer: Box<[usize]>,
    /// The diameter node the one-carrier calls answer at (the params' carrier or the nearest),
    /// and whether it is the params' carrier (else those calls are flagged clamped).
    reference: usize,
    reference_is_node: bool,
    /// Flat offset of the reference block's full-load slice (history 0, reference diameter).
    top: usize,
    rec: Box<[Rec]>,
    /// Chunks of `Rec` that hold data: 1 (fractions only) or 3 (rebound or history after).
    chunks: usize,
    /// η alone: the one-carrier call touches 8 doubles, not 96.
    fraction: Box<[Pair<f64>]>,
    spread: Box<[Pair<f64>]>,
    /// Per node [e_n, e_t], NaN where undefined (never used in arithmetic: see `rebound`).
    restitution: Box<[[f64; 2]]>,
    has_rebound: bool,
    has_history_after: bool,
    bracketing: Bracketing,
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
    /// The model of any table (a one-carrier [`Table`], a `SizedTable`, a `HistoryTable` or a
    /// [`Grid`] of any axes), bracketing by index tables.
    pub fn new(table: impl Into<Grid>) -> TableModel {
        Self::with_bracketing(table, Bracketing::IndexMap)
    }

    pub fn with_bracketing(table: impl Into<Grid>, bracketing: Bracketing) -> TableModel {
        Self::build(table.into(), bracketing)
    }

    fn build(grid: Grid, bracketing: Bracketing) -> TableModel {
        let shape = grid.shape();
        let mut stride = [1usize; 6];
        for i in (0..5).rev() {
            stride[i] = stride[i + 1] * shape[i + 1];
        }
        let axes: [Axis; 6] = std::array::from_fn(|i| Axis::new(grid.nodes(AxisName::ALL[i]), stride[i], bracketing));
        let outer = (0..3).filter(|&i| shape[i] > 1).collect();
        let nodes = grid.nodes(AxisName::CarrierDiameter);
        let d_ref = grid.params().carrier.diameter_m;
        let reference = (0..nodes.len())
            .min_by(|&a, &b| (nodes[a] / d_ref).ln().abs().total_cmp(&(nodes[b] / d_ref).ln().abs()))
            .expect("at least one node");
        let reference_is_node = ((nodes[reference] - d_ref) / d_ref).abs() <= DIAMETER_MATCH;
        let block = reference * stride[1];
        let top = block + (shape[2] - 1) * stride[2];
        let q = grid.quantities();
        let n = q.detached_fraction.len();
        let has_rebound = q.has_rebound();
        let has_history_after = !q.history_after.is_empty();
        let rec = (0..n)
            .map(|k| {
                let (v, w) = if has_rebound {
                    (q.rebound_velocity_over_speed[k], q.rebound_spin_rad_s[k])
                } else {
                    ([0.0; 3], [0.0; 3])
                };
                let h = if has_history_after { q.history_after[k] } else { 0.0 };
                [
                    [q.detached_fraction[k], q.north_fraction[k], q.south_fraction[k], q.deposited_fraction[k]],
                    [v[0], v[1], v[2], w[0]],
                    [w[1], w[2], h, 0.0],
                ]
            })
            .collect();
        let nw = shape[5];
        let restitution = (0..n)
            .map(|k| [q.restitution_normal[k].unwrap_or(f64::NAN), q.restitution_tangential[k].unwrap_or(f64::NAN)])
            .collect();
        TableModel {
            table: grid.slice_table(0, reference),
            fraction: pairs(&q.detached_fraction, nw, |b, a| b - a, 0.0),
            spread: pairs(&q.detached_spread, nw, |b, a| b - a, 0.0),
            restitution,
            rec,
            chunks: if has_rebound || has_history_after { 3 } else { 1 },
            axes,
            outer,
            reference,
            reference_is_node,
            top,
            has_rebound,
            has_history_after,
            bracketing,
            avx2: cpu_has_avx2(),
            grid,
        }
    }

    /// Load any table file (every format, any axes) and build its model.
    pub fn load(path: impl AsRef<std::path::Path>) -> Result<TableModel, TableError> {
        Grid::load(path).map(TableModel::new)
    }

    /// The one-carrier table of the reference carrier at history 0 (every remaining slice).
    pub fn table(&self) -> &Table {
        &self.table
    }

    /// The whole table, every axis.
    pub fn grid(&self) -> &Grid {
        &self.grid
    }

    pub fn bracketing(&self) -> Bracketing {
        self.bracketing
    }

    /// Remaining-fraction nodes of the table (`[1.0]` without a remaining axis).
    pub fn coverage_nodes(&self) -> &[f64] {
        &self.axes[AxisName::Remaining as usize].nodes
    }

    /// The carrier-diameter nodes [m] (the params' carrier alone without the axis).
    pub fn carrier_diameter_nodes_m(&self) -> &[f64] {
        &self.axes[AxisName::CarrierDiameter as usize].nodes
    }

    /// Whether the table carries the carrier's rebound (velocity and spin after impact).
    pub fn has_rebound(&self) -> bool {
        self.has_rebound
    }

    /// The trilinear cell of an impact, relative to the start of a remaining slice.
    #[inline(always)]
    fn cell(&self, impact: &Impact) -> (usize, [f64; 3], [usize; 3], bool) {
        let s = self.axes[3].locate(impact.speed_m_s);
        let a = self.axes[4].locate(impact.angle_rad);
        let w = self.axes[5].locate(impact.spin_y_rad_s);
        (s.offset + a.offset + w.offset, [s.t, a.t, w.t], [s.step, a.step, w.step], s.clamped | a.clamped | w.clamped)
    }

    /// Locate a query. `carrier_diameter_m` `None` is the reference carrier (flagged when it
    /// is not a node); `history` `None` (or a table without a history axis) is history 0.
    #[inline(always)]
    pub(super) fn corners(
        &self,
        impact: &Impact,
        remaining: f64,
        carrier_diameter_m: Option<f64>,
        history: Option<f64>,
    ) -> Corners {
        let (base, t, d, mut clamped) = self.cell(impact);
        let mut outer = [(0usize, 1.0f64); 8];
        let mut n_outer = 1;
        for &i in self.outer.iter() {
            let k = match i {
                0 => match history {
                    Some(h) => self.axes[0].locate(h),
                    None => self.axes[0].at_node(0, false),
                },
                1 => match carrier_diameter_m {
                    Some(dia) => self.axes[1].locate_diameter(dia),
                    None => self.axes[1].at_node(self.reference, !self.reference_is_node),
                },
                _ => self.axes[2].locate(remaining),
            };
            clamped |= k.clamped;
            for j in 0..n_outer {
                let (o, w) = outer[j];
                outer[j] = (o + k.offset, w * (1.0 - k.t));
                outer[j + n_outer] = (o + k.offset + k.step, w * k.t);
            }
            n_outer *= 2;
        }
        // One-node outer axes: their one node, and what clamping means for them.
        let [nh, nd, nc] = [0, 1, 2].map(|i| self.axes[i].nodes.len());
        if nd == 1 {
            clamped |= match carrier_diameter_m {
                Some(dia) => outside_diameter_range(dia, (self.axes[1].lo, self.axes[1].hi)),
                None => false,
            };
        }
        if nc == 1 {
            clamped |= remaining < 1.0;
        }
        let _ = nh; // a table without a history axis ignores the history
        Corners { base, t, d, outer, n_outer, clamped }
    }

    /// The first `CH` chunks of the record at located corners: the sum over the outer cells
    /// of weight × trilinear (written chunk by chunk as 4-wide lerps: one instruction each).
    #[inline(always)]
    fn sum<const CH: usize>(&self, k: &Corners) -> Rec {
        let mut acc = tri_rec::<CH>(&self.rec, k.base + k.outer[0].0, k.t, k.d);
        if k.n_outer > 1 {
            let w0 = k.outer[0].1;
            for a in acc.iter_mut().take(CH) {
                *a = [a[0] * w0, a[1] * w0, a[2] * w0, a[3] * w0];
            }
            for &(o, w) in &k.outer[1..k.n_outer] {
                let c = tri_rec::<CH>(&self.rec, k.base + o, k.t, k.d);
                for (a, c) in acc.iter_mut().zip(&c).take(CH) {
                    *a = [a[0] + w * c[0], a[1] + w * c[1], a[2] + w * c[2], a[3] + w * c[3]];
                }
            }
        }
        acc
    }

    /// Everything at located corners; fractions and the history after clamped to [0, 1]
    /// ([`unit`]).
    #[inline(always)]
    fn answer_portable(&self, k: &Corners) -> Answer {
        let r = if self.chunks == 1 { self.sum::<1>(k) } else { self.sum::<3>(k) };
        let [f, v, w] = r;
        Answer {
            evaluation: Evaluation { detachment: detachment_of(f), clamped: k.clamped },
            rebound: self.has_rebound.then_some(ReboundState {
                velocity_over_speed: [v[0], v[1], v[2]],
                spin_rad_s: [v[3], w[0], w[1]],
                clamped: k.clamped,
            }),
            history_after: self.has_history_after.then_some(unit(w[2])),
        }
    }

    /// The four fractions at located corners (the first chunk of the record alone).
    #[inline(always)]
    fn detachment_at(&self, k: &Corners) -> Evaluation {
        Evaluation { detachment: detachment_of(self.sum::<1>(k)[0]), clamped: k.clamped }
    }

    // The same body compiled for AVX2: one 4-quantity lerp is one instruction instead of two.
    // Rust never contracts a·b + c into an FMA, so both compilations round alike (tested).
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn answer_avx2(&self, k: &Corners) -> Answer {
        self.answer_portable(k)
    }

    /// The full answer of one query (see [`TableModel::corners`] for `None`).
    #[inline]
    pub fn query(
        &self,
        impact: &Impact,
        remaining: f64,
        carrier_diameter_m: Option<f64>,
        history: Option<f64>,
    ) -> Answer {
        let k = self.corners(impact, remaining, carrier_diameter_m, history);
        wide!(self, answer_portable, answer_avx2(&k))
    }

    /// η alone of one query (the same sums over an η-only array: 8 doubles per cell).
    #[inline(always)]
    pub fn query_fraction(
        &self,
        impact: &Impact,
        remaining: f64,
        carrier_diameter_m: Option<f64>,
        history: Option<f64>,
    ) -> (f64, bool) {
        let k = self.corners(impact, remaining, carrier_diameter_m, history);
        let mut f = tri1(&self.fraction, k.base + k.outer[0].0, k.t, k.d);
        if k.n_outer > 1 {
            f *= k.outer[0].1;
            for &(o, w) in &k.outer[1..k.n_outer] {
                f += w * tri1(&self.fraction, k.base + o, k.t, k.d);
            }
        }
        (unit(f), k.clamped)
    }

    /// Detachment, rebound and history after of a carrier in state `history` holding
    /// `remaining` (a history outside the table's nodes is clamped and flagged).
    pub fn evaluate_history(&self, impact: &Impact, remaining: f64, history: f64) -> HistoryEvaluation {
        let a = self.query(impact, remaining, None, Some(history));
        HistoryEvaluation {
            evaluation: a.evaluation,
            rebound: a.rebound,
            history_after: a.history_after.unwrap_or(0.0),
        }
    }

    /// The bare share after the impact of a carrier holding `remaining` at history 0,
    /// interpolated like η; `None` unless the table has `history_after`.
    pub fn history_after(&self, impact: &Impact, remaining: f64) -> Option<f64> {
        self.query(impact, remaining, None, None).history_after
    }

    /// Interpolated spread of η over orientations (max − min) at the reference carrier, full
    /// load, history 0; clamped like `evaluate`.
    pub fn spread(&self, impact: &Impact) -> f64 {
        let (b, t, d, _) = self.cell(impact);
        unit(tri1(&self.spread, self.top + b, t, d))
    }

    /// Interpolated carrier restitution e_n, e_t (reference carrier, full load). A quantity is
    /// `None` when any node with a non-zero weight has it undefined (e.g. next to angle 0).
    pub fn rebound(&self, impact: &Impact) -> Rebound {
        let (b, [ts, ta, tw], [ds, da, dw], clamped) = self.cell(impact);
        let b = self.top + b;
        let mut acc = [0.0f64; 2];
        let mut defined = [true; 2];
        for (ks, ws) in [(0, 1.0 - ts), (ds, ts)] {
            for (ka, wa) in [(0, 1.0 - ta), (da, ta)] {
                for (kw, ww) in [(0, 1.0 - tw), (dw, tw)] {
                    let w = ws * wa * ww;
                    if w == 0.0 {
                        continue;
                    }
                    let r = self.restitution[b + ks + ka + kw];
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

/// A diameter in µm to the nm, for messages.
fn um(d_m: f64) -> f64 {
    (d_m * 1e9).round() / 1e3
}

/// What a history table answers for one impact.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HistoryEvaluation {
    pub evaluation: Evaluation,
    pub rebound: Option<ReboundState>,
    /// The carrier's history state after the impact.
    pub history_after: f64,
}

impl DetachmentModel for TableModel {
    /// η alone at the reference carrier, full load, history 0: the three impact axes only.
    #[inline(always)]
    fn fraction(&self, impact: &Impact) -> (f64, bool) {
        let (b, t, d, clamped) = self.cell(impact);
        (unit(tri1(&self.fraction, self.top + b, t, d)), clamped | !self.reference_is_node)
    }

    #[inline]
    fn evaluate(&self, impact: &Impact) -> Evaluation {
        self.query(impact, 1.0, None, None).evaluation
    }

    /// Detachment of a carrier that still holds `remaining` (∈ [0, 1]) of the full API load;
    /// fractions are of the APIs on it now. Linear between remaining slices; outside them (any
    /// `remaining` < 1 on a table without the axis) the nearest slice answers, flagged.
    #[inline]
    fn evaluate_remaining(&self, impact: &Impact, remaining: f64) -> Evaluation {
        self.query(impact, remaining, None, None).evaluation
    }

    #[inline]
    fn fraction_remaining(&self, impact: &Impact, remaining: f64) -> (f64, bool) {
        self.query_fraction(impact, remaining, None, None)
    }

    /// The carrier's velocity and spin after the impact, `None` without rebound grids.
    #[inline]
    fn rebound_state(&self, impact: &Impact, remaining: f64) -> Option<ReboundState> {
        self.query(impact, remaining, None, None).rebound
    }

    #[inline]
    fn evaluate_rebound(&self, impact: &Impact, remaining: f64) -> Option<(Evaluation, ReboundState)> {
        let a = self.query(impact, remaining, None, None);
        a.rebound.map(|r| (a.evaluation, r))
    }

    /// The diameter axis's ends (a one-carrier table: its own diameter twice).
    fn carrier_diameter_range_m(&self) -> (f64, f64) {
        let ax = &self.axes[AxisName::CarrierDiameter as usize];
        (ax.lo, ax.hi)
    }

    /// Linear in the diameter between the neighbouring diameter nodes; beyond the axis the
    /// end node answers, flagged clamped (a one-carrier table: its own, flagged for others).
    #[inline]
    fn evaluate_sized(
        &self,
        impact: &Impact,
        remaining: f64,
        carrier_diameter_m: f64,
    ) -> (Evaluation, Option<ReboundState>) {
        let a = self.query(impact, remaining, Some(carrier_diameter_m), None);
        (a.evaluation, a.rebound)
    }

    fn has_history(&self) -> bool {
        self.grid.has_axis(AxisName::History)
    }

    fn evaluate_history(&self, impact: &Impact, remaining: f64, history: f64) -> Option<HistoryEvaluation> {
        self.has_history().then(|| TableModel::evaluate_history(self, impact, remaining, history))
    }

    /// One pass over every axis the table has (history read only when it has the axis).
    #[inline]
    fn answer(&self, impact: &Impact, remaining: f64, carrier_diameter_m: Option<f64>, history: f64) -> Answer {
        self.query(impact, remaining, carrier_diameter_m, Some(history))
    }

    /// The four fractions alone (one chunk of the record, not three), same bits as `answer`.
    #[inline]
    fn answer_detachment(
        &self,
        impact: &Impact,
        remaining: f64,
        carrier_diameter_m: Option<f64>,
        history: f64,
    ) -> Evaluation {
        let k = self.corners(impact, remaining, carrier_diameter_m, Some(history));
        self.detachment_at(&k)
    }

    /// The one-carrier fast path when the query is the one-carrier call, else the η-only pass.
    #[inline(always)]
    fn answer_fraction(
        &self,
        impact: &Impact,
        remaining: f64,
        carrier_diameter_m: Option<f64>,
        history: f64,
    ) -> (f64, bool) {
        if remaining == 1.0 && carrier_diameter_m.is_none() && (history == 0.0 || !self.has_history()) {
            return self.fraction(impact);
        }
        self.query_fraction(impact, remaining, carrier_diameter_m, Some(history))
    }

    fn describe(&self) -> String {
        let g = &self.grid;
        let t = &self.table;
        // "21 speeds [0, 20] m/s × 9 angles [0, 90]° × …", each axis the table has.
        let axes: Vec<String> = (0..6)
            // a remaining axis of the one full-load node is no axis to a reader
            .filter(|&i| i >= 3 || (g.has_axis(AxisName::ALL[i]) && !(i == 2 && self.axes[i].nodes[..] == [1.0])))
            .map(|i| {
                let v = &self.axes[i].nodes;
                let (a, b) = (v[0], v[v.len() - 1]);
                let n = v.len();
                match i {
                    0 => format!("{n} history states (bare-share slices) [{a}, {b}]"),
                    1 => format!("{n} carrier diameters [{}, {}] µm", um(a), um(b)),
                    2 => format!("{n} remaining-fraction slices [{a}, {b}]"),
                    3 => format!("{n} speeds [{a}, {b}] m/s"),
                    4 => format!("{n} angles [{}, {}]°", a.to_degrees(), b.to_degrees()),
                    _ => format!("{n} spins [{a}, {b}] rad/s"),
                }
            })
            .collect();
        let gen = t.generator();
        format!(
            "DEM lookup table `{}` (read as {}, {}): parameter set `{}`, wall `{}`, generated by {} {} on {}; axes {}; \
             {} orientation seed(s); {}; {}{}; multilinear interpolation, inputs outside the axes clamped and flagged{}.",
            g.display_name(),
            g.origin(),
            g.checksum(),
            g.params().name,
            t.wall(),
            gen.name,
            gen.version,
            t.created_utc(),
            axes.join(" × "),
            t.orientation_seeds().len(),
            if self.has_rebound { "rebound velocity and spin" } else { "no rebound" },
            reading_of(g.dem_settings(), g.reading_outcome(), g.band()),
            if g.has_axis(AxisName::History) {
                "; history = the bare share (docs/repeated-impacts.md), `history_after` chains it"
            } else {
                ""
            },
            if self.reference_is_node {
                String::new()
            } else {
                format!(
                    "; the reference carrier {} µm is not a node: calls without a diameter answer at the nearest, {} \
                     µm (flagged clamped)",
                    um(g.params().carrier.diameter_m),
                    um(self.carrier_diameter_nodes_m()[self.reference])
                )
            }
        )
    }
}

/// When the table's η was read, from its DEM settings (docs/physics.md, "What η means"),
/// and for a settled table how its impacts ended. A rolling resistance the DEM ran with (none
/// in the paper) is named too, with the band's files when the table names them.
pub(crate) fn reading_of(
    dem_settings: &serde_json::Value,
    outcome: Option<&super::ReadingOutcome>,
    band: Option<&super::Band>,
) -> String {
    let rule = dem_settings.get("reading").and_then(|r| r.get("rule")).and_then(|v| v.as_str());
    let reading = if rule == Some("settled") {
        let r = &dem_settings["reading"];
        let us =
            |v: &serde_json::Value| v.as_f64().map_or("?".to_string(), |s| format!("{}", (s * 1e8).round() / 100.0));
        let cap = dem_settings.get("max_time_s").map_or("?".into(), us);
        let ended = match outcome {
            Some(o) => format!(
                "; {} of {} impacts reached the {cap} µs cap first (η read there){}",
                o.hit_time_cap,
                o.impacts,
                o.settled_after_off_median_s.zip(o.settled_after_off_max_s).map_or(String::new(), |(m, x)| format!(
                    ", the others settled {} µs (median) and at most {} µs after t_off",
                    (m * 1e7).round() / 10.0,
                    (x * 1e7).round() / 10.0
                ))
            ),
            None => String::new(),
        };
        format!(
            "η read at the settled end (the product's default reading: nothing detached or re-attached for {} µs \
             and every attached API quiet; capped at {cap} µs of simulated time{ended})",
            us(&r["window_s"])
        )
    } else {
        match dem_settings.get("settle_s").and_then(|v| v.as_f64()) {
            Some(s) if (s - 2e-6).abs() < 1e-12 => "η read at t_off + 2 µs (the impact-only reading)".to_string(),
            Some(s) if (s - 25e-6).abs() < 1e-12 => {
                "η read at t_off + 25 µs (the paper-consistent reading T*)".to_string()
            }
            Some(s) => format!("η read at t_off + {:.3} µs", s * 1e6),
            None => "η reading not stated (settle_s missing)".to_string(),
        }
    };
    let band_text = match band {
        Some(b) if b.parameter == "rolling_resistance" => {
            format!("; band: μ_r = {} in `{}`, μ_r = {} in `{}`", b.low.value, b.low.file, b.high.value, b.high.file)
        }
        Some(b) => format!(
            "; band of {}: {} in `{}`, {} in `{}`",
            b.parameter, b.low.value, b.low.file, b.high.value, b.high.file
        ),
        None => String::new(),
    };
    match dem_settings.get("rolling_resistance").and_then(|v| v.as_f64()) {
        Some(mu) if mu > 0.0 => format!("{reading}, with rolling resistance μ_r = {mu} (not in the paper){band_text}"),
        _ => format!("{reading}{band_text}"),
    }
}

#[cfg(test)]
mod tests;
