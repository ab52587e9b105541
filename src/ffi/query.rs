//! The query call (docs/design.md §6, §8): one impact of one carrier in a [`WiQuery`] — its
//! remaining load, its diameter, its impact-history state — and everything the model answers
//! in a [`WiResult`]. Its core, [`evaluate`], is the one place the rules live: what is refused
//! ([`validate_query`]), what a bare carrier gets ([`bare`]), how the clamp flag becomes a
//! status; the older calls (`wi_detachment_fraction` …) are shorthands of it
//! (`super::calls`).

use super::calls::{to_world, world_outputs, Visit, WiImpact, WiModel};
use super::error::*;
use super::panic::guard;
use super::ptr::{try_mut, try_ref, try_slice, try_slice_mut};
use crate::model::{
    is_finite_bits, remaining_after, Answer, Detachment, DetachmentModel, Evaluation, Impact, InputError,
    MAX_CARRIER_DIAMETER_M,
};

/// One wall impact of one carrier, as a tracker knows it (docs/design.md §2, §8). A tracker
/// keeps two numbers per carrier between impacts, `remaining` and `history`: 1 and 0 for a
/// fresh carrier, then what the last call returned (`remaining_after`, `history_after`).
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct WiQuery {
    /// Impact speed |v| [m/s], in [0, WI_MAX_SPEED_M_S].
    pub speed_m_s: f64,
    /// Impact angle from the wall plane [rad], in [0, pi/2] (0 = grazing, pi/2 = head-on).
    pub angle_rad: f64,
    /// Spin about +y, the normal of the impact plane [rad/s], |spin| <= WI_MAX_SPIN_RAD_S.
    pub spin_y_rad_s: f64,
    /// API on the carrier now over its full load, in [0, 1]; 1 = fresh, 0 = stripped bare
    /// (every fraction 0, remaining_after 0).
    pub remaining: f64,
    /// The carrier's diameter [m]; 0 = the model's own carrier. Otherwise larger than the
    /// model's API and at most WI_MAX_CARRIER_DIAMETER_M; a diameter outside what the model
    /// answers for is answered at the nearest end of its range (WI_CLAMPED).
    pub carrier_diameter_m: f64,
    /// Impact-history state, opaque to the tracker: 0 for a fresh carrier, then the last
    /// history_after. Finite and >= 0. A history table (docs/repeated-impacts.md) reads it as
    /// the carrier's bare share in [0, 1] (above 1: answered at 1, WI_CLAMPED); every other
    /// model ignores it.
    pub history: f64,
}

/// What a model answers for one WiQuery. Fractions are of the API on the carrier before this
/// impact, each in [0, 1].
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct WiResult {
    /// Detached fraction eta = north + south.
    pub fraction: f64,
    /// Part of eta from the hemisphere facing away from the wall at first contact.
    pub north: f64,
    /// Part of eta from the hemisphere facing the wall at first contact.
    pub south: f64,
    /// Part of eta deposited on the wall (0 for the closed form and Weibull).
    pub deposited: f64,
    /// Remaining fraction of the full load after the impact: remaining * (1 - fraction).
    pub remaining_after: f64,
    /// Impact-history state to pass back in the next query of this carrier: a history table's
    /// bare share after the impact (a bare carrier keeps its history); 0 from every other model.
    pub history_after: f64,
    /// With WI_RESULT_REBOUND: the carrier's velocity after the impact over the impact speed,
    /// (x, y, z) in the impact frame; otherwise 0.
    pub velocity_over_speed: [f64; 3],
    /// With WI_RESULT_REBOUND: the carrier's angular velocity after the impact [rad/s],
    /// (x, y, z) in the impact frame; otherwise 0.
    pub spin_rad_s: [f64; 3],
    /// WI_RESULT_REBOUND | WI_RESULT_CLAMPED: which parts are filled, whether it was clamped.
    pub flags: u32,
}

/// The impact of a query, or why the query is refused. Cheap: one branch on the fast path.
#[inline(always)]
// `&` instead of `RangeInclusive::contains` (`&&`): one branch instead of several.
#[allow(clippy::manual_range_contains)]
pub(super) fn validate_query(q: &WiQuery, api_diameter_m: f64) -> Result<Impact, InputError> {
    let impact = Impact { speed_m_s: q.speed_m_s, angle_rad: q.angle_rad, spin_y_rad_s: q.spin_y_rad_s };
    impact.validate()?;
    // Finiteness on the bit patterns (a float compare on a NaN may raise FE_INVALID), then
    // ranges, which only see finite values.
    let finite = is_finite_bits;
    let (r, d, h) = (q.remaining, q.carrier_diameter_m, q.history);
    if finite(r) & finite(d) & finite(h)
        && (r >= 0.0) & (r <= 1.0) & (h >= 0.0) & (d >= 0.0) & (d <= MAX_CARRIER_DIAMETER_M)
        && ((d == 0.0) | (d > api_diameter_m))
    {
        return Ok(impact);
    }
    Err(why_invalid(q, api_diameter_m))
}

/// The reason a query with a valid impact failed [`validate_query`] (cold path).
#[cold]
fn why_invalid(q: &WiQuery, api_diameter_m: f64) -> InputError {
    let (r, d, h) = (q.remaining, q.carrier_diameter_m, q.history);
    if let Err(e) = crate::model::validate_remaining(r) {
        return e;
    }
    if !is_finite_bits(h) {
        return InputError::NotFinite("history");
    }
    if h < 0.0 {
        return InputError::HistoryOutOfRange;
    }
    if !is_finite_bits(d) {
        return InputError::NotFinite("carrier_diameter");
    }
    if !(0.0..=MAX_CARRIER_DIAMETER_M).contains(&d) {
        return InputError::CarrierDiameterOutOfRange;
    }
    debug_assert!(d <= api_diameter_m);
    InputError::CarrierNotLargerThanApi
}

/// The message of a refused query (failure path only: it allocates).
#[cold]
#[inline(never)]
pub(super) fn refuse_query(q: &WiQuery, e: InputError, api_diameter_m: f64, element: Option<usize>) -> i32 {
    let what = match element {
        Some(i) => format!("batch element {i}"),
        None => "invalid query".to_string(),
    };
    let api = if e == InputError::CarrierNotLargerThanApi {
        format!(" (the model's API is {api_diameter_m} m)")
    } else {
        String::new()
    };
    let tail = if element.is_some() { "; its result was set to 0" } else { "" };
    fail(
        input_status(&e),
        format!(
            "{what} (speed {} m/s, angle {} rad, spin_y {} rad/s, remaining {}, carrier_diameter {} m, history {}): \
             {e}{api}{tail}",
            q.speed_m_s, q.angle_rad, q.spin_y_rad_s, q.remaining, q.carrier_diameter_m, q.history
        ),
    )
}

/// How much of the answer a call writes: the older calls ask for less, so the model does less
/// (η alone reads 8 doubles per cell, not the 96 of the full record).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Want {
    Fraction,
    Detachment,
    Full,
}

impl WiResult {
    /// WI_CLAMPED when an input was answered at the edge of the model's range, else WI_OK.
    #[inline(always)]
    pub(super) fn status(&self) -> i32 {
        if self.flags & WI_RESULT_CLAMPED != 0 {
            WI_CLAMPED
        } else {
            WI_OK
        }
    }
}

/// The one core of every per-impact call: the query checked, then answered by the model.
#[inline(always)]
pub(super) fn evaluate(m: &WiModel, q: &WiQuery, want: Want) -> Result<WiResult, InputError> {
    let impact = validate_query(q, m.api_diameter_m)?;
    Ok(m.visit(Query { impact: &impact, q, want }))
}

/// A validated query on whichever model the handle holds.
struct Query<'a> {
    impact: &'a Impact,
    q: &'a WiQuery,
    want: Want,
}

impl Visit for Query<'_> {
    type Out = WiResult;
    #[inline(always)]
    fn visit<M: DetachmentModel>(self, m: &M) -> WiResult {
        answer(m, self.impact, self.q, self.want)
    }
}

/// The result of a validated query on one model (monomorphised: the model's call inlines).
#[inline(always)]
fn answer<M: DetachmentModel>(m: &M, impact: &Impact, q: &WiQuery, want: Want) -> WiResult {
    let d = (q.carrier_diameter_m != 0.0).then_some(q.carrier_diameter_m);
    if q.remaining == 0.0 {
        return bare(m, impact, q, d);
    }
    if want == Want::Fraction {
        let (fraction, clamped) = m.answer_fraction(impact, q.remaining, d, q.history);
        let flags = if clamped { WI_RESULT_CLAMPED } else { 0 };
        return WiResult {
            fraction,
            remaining_after: remaining_after(q.remaining, fraction),
            flags,
            ..WiResult::default()
        };
    }
    if want == Want::Detachment {
        // wi_detachment returns the four fractions: nothing else is interpolated.
        let e = m.answer_detachment(impact, q.remaining, d, q.history);
        let a = Answer { evaluation: e, rebound: None, history_after: None };
        return result(q, &a, false);
    }
    result(q, &m.answer(impact, q.remaining, d, q.history), m.has_history())
}

/// A bare carrier (remaining = 0): nothing detaches and it keeps its history state (nothing
/// on it to change); the rebound is the least-loaded slice's, and only speed, angle, spin and
/// diameter count as clamps (a remaining below a table's lowest slice is not one here).
#[cold]
fn bare<M: DetachmentModel>(m: &M, impact: &Impact, q: &WiQuery, d: Option<f64>) -> WiResult {
    let loaded = m.answer(impact, f64::MIN_POSITIVE, d, q.history);
    let clamped = m.answer(impact, 1.0, d, q.history).evaluation.clamped;
    let a = Answer {
        evaluation: Evaluation { detachment: Detachment::default(), clamped },
        rebound: loaded.rebound.map(|r| crate::model::ReboundState { clamped, ..r }),
        history_after: loaded.history_after.map(|_| q.history),
    };
    result(q, &a, m.has_history())
}

/// A model's answer as a WiResult: the history after is the model's own (0 from a model
/// without history), the remaining after r (1 − η), the flags what is filled and clamped.
#[inline(always)]
fn result(q: &WiQuery, a: &Answer, has_history: bool) -> WiResult {
    let d = a.evaluation.detachment;
    let mut flags = if a.evaluation.clamped { WI_RESULT_CLAMPED } else { 0 };
    let (velocity_over_speed, spin_rad_s) = match a.rebound {
        Some(r) => {
            flags |= WI_RESULT_REBOUND | if r.clamped { WI_RESULT_CLAMPED } else { 0 };
            (r.velocity_over_speed, r.spin_rad_s)
        }
        None => ([0.0; 3], [0.0; 3]),
    };
    WiResult {
        fraction: d.fraction,
        north: d.north,
        south: d.south,
        deposited: d.deposited,
        remaining_after: remaining_after(q.remaining, d.fraction),
        history_after: if has_history { a.history_after.unwrap_or(0.0) } else { 0.0 },
        velocity_over_speed,
        spin_rad_s,
        flags,
    }
}

/// Everything the model answers for one impact of one carrier (docs/design.md §6, §8): the
/// detached fraction and its parts, the remaining load after the impact, the history state to
/// pass back, and, where the model has it (a DEM table with rebound grids, flag
/// WI_RESULT_REBOUND), the carrier's velocity over the impact speed and its spin after the
/// impact in the impact frame (wi_result_to_world turns them into world vectors).
/// Returns WI_OK, or WI_CLAMPED (flag WI_RESULT_CLAMPED) when an input lay outside the model's
/// range — a table's axes, its coverage slices, or the carrier diameters it answers for (a
/// table or fit made for one carrier answers every other diameter at its own) — and was
/// answered at the edge, never extrapolated. Errors: a NULL pointer; an impact refused as by
/// wi_detachment_fraction; a remaining outside [0, 1]; a negative history; a carrier diameter
/// that is negative, above WI_MAX_CARRIER_DIAMETER_M or not larger than the model's API; NaN
/// or inf in any field (WI_ERR_NOT_FINITE). On error *out is untouched and wi_last_error says
/// which field. The older calls are its shorthands (remaining 1, diameter 0, history 0).
///
/// # Safety
/// `model` must be NULL or a live model, `query` NULL or readable, `out` NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn wi_evaluate(model: *const WiModel, query: *const WiQuery, out: *mut WiResult) -> i32 {
    guard(|| {
        let (m, q, out) = match (try_ref(model, "model"), try_ref(query, "query"), try_mut(out, "out")) {
            (Ok(m), Ok(q), Ok(o)) => (m, q, o),
            (Err(s), _, _) | (_, Err(s), _) | (_, _, Err(s)) => return s,
        };
        match evaluate(m, q, Want::Full) {
            Ok(r) => {
                *out = r;
                r.status()
            }
            Err(e) => refuse_query(q, e, m.api_diameter_m, None),
        }
    })
}

/// wi_evaluate for n queries (arrays of length n). Every valid query gets its result in
/// out[i]; an invalid one gets an all-zero result and the others are still answered. Returns
/// WI_OK, WI_CLAMPED if any result was clamped, or the status of the first invalid query (its
/// index and fields are in wi_last_error), as wi_detachment_fraction_batch. n = 0 is valid.
///
/// # Safety
/// Non-NULL arrays must hold n elements; `out` must not alias `queries`.
#[no_mangle]
pub unsafe extern "C" fn wi_evaluate_batch(
    model: *const WiModel,
    n: usize,
    queries: *const WiQuery,
    out: *mut WiResult,
) -> i32 {
    guard(|| {
        let m = match try_ref(model, "model") {
            Ok(m) => m,
            Err(s) => return s,
        };
        let (q, out) = match (try_slice(queries, n, "queries"), try_slice_mut(out, n, "out")) {
            (Ok(q), Ok(o)) => (q, o),
            (Err(s), _) | (_, Err(s)) => return s,
        };
        m.visit(Batch { api_diameter_m: m.api_diameter_m, queries: q, out })
    })
}

/// The checked batch loop, inside the model's visit so that it is monomorphised once.
struct Batch<'a> {
    api_diameter_m: f64,
    queries: &'a [WiQuery],
    out: &'a mut [WiResult],
}

impl Visit for Batch<'_> {
    type Out = i32;
    fn visit<M: DetachmentModel>(self, m: &M) -> i32 {
        let mut first_error: Option<(usize, InputError)> = None;
        let mut any_clamped = false;
        for (i, (q, o)) in self.queries.iter().zip(self.out.iter_mut()).enumerate() {
            match validate_query(q, self.api_diameter_m) {
                Ok(impact) => {
                    *o = answer(m, &impact, q, Want::Full);
                    any_clamped |= o.flags & WI_RESULT_CLAMPED != 0;
                }
                Err(e) => {
                    *o = WiResult::default();
                    first_error = first_error.or(Some((i, e)));
                }
            }
        }
        match first_error {
            Some((i, e)) => refuse_query(&self.queries[i], e, self.api_diameter_m, Some(i)),
            None if any_clamped => WI_CLAMPED,
            None => WI_OK,
        }
    }
}

/// The carrier after the impact in world coordinates: `frame` is what wi_impact_frame wrote
/// for this impact, `result` what wi_evaluate wrote. Writes the velocity [m/s]
/// (velocity_over_speed times the frame's speed) to velocity_out[0..3] and the angular
/// velocity [rad/s] to angular_velocity_out[0..3]; the spin components the model was not
/// given (spin_par, spin_per of `frame`) pass through unchanged, as in wi_rebound_to_world.
/// Errors: NULL pointer, a result without WI_RESULT_REBOUND (WI_ERR_UNSUPPORTED), a frame
/// wi_impact_frame did not write or a non-finite value (WI_ERR_INVALID_ARGUMENT).
///
/// # Safety
/// `frame` and `result` NULL or readable; each output NULL or writable for 3 doubles.
#[no_mangle]
pub unsafe extern "C" fn wi_result_to_world(
    frame: *const WiImpact,
    result: *const WiResult,
    velocity_out: *mut f64,
    angular_velocity_out: *mut f64,
) -> i32 {
    guard(|| {
        let (f, r) = match (try_ref(frame, "frame"), try_ref(result, "result")) {
            (Ok(f), Ok(r)) => (f, r),
            (Err(s), _) | (_, Err(s)) => return s,
        };
        let (vo, wo) = match world_outputs(velocity_out, angular_velocity_out) {
            Ok(o) => o,
            Err(s) => return s,
        };
        if r.flags & WI_RESULT_REBOUND == 0 {
            return fail(
                WI_ERR_UNSUPPORTED,
                "wi_result_to_world: the result has no rebound (flags without WI_RESULT_REBOUND: the model has no \
                 rebound data)",
            );
        }
        // Bounded before the product, so that a junk frame cannot overflow it.
        let speed_ok = f.speed_m_s.is_finite() && (0.0..=crate::model::MAX_SPEED_M_S).contains(&f.speed_m_s);
        if !(speed_ok && r.velocity_over_speed.iter().all(|u| u.is_finite() && u.abs() <= 1e3)) {
            return fail(
                WI_ERR_INVALID_ARGUMENT,
                "wi_result_to_world: the frame's speed or the result's velocity_over_speed is not one the library \
                 wrote (non-finite, negative or out of bounds)",
            );
        }
        // The same product wi_rebound writes to WiRebound.velocity_m_s.
        let v = r.velocity_over_speed.map(|u| u * f.speed_m_s);
        to_world(f, &v, &r.spin_rad_s, vo, wo, "wi_result_to_world")
    })
}
