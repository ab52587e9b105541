//! The query call (docs/design.md §6, §8): one impact of one carrier in a [`WiQuery`] — its
//! remaining load, its diameter, its impact-history state — and everything the model answers
//! in a [`WiResult`]. The older calls are shorthands of it: `wi_detachment_fraction(m, v, a, w)`
//! is `wi_evaluate` with remaining = 1, carrier_diameter_m = 0 and history = 0.

use super::calls::{to_world, world_outputs, ModelKind, WiImpact, WiModel};
use super::error::*;
use super::panic::guard;
use super::ptr::{try_mut, try_ref, try_slice, try_slice_mut};
use crate::model::{Detachment, DetachmentModel, Evaluation, Impact, InputError, ReboundState, MAX_CARRIER_DIAMETER_M};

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
fn validate_query(q: &WiQuery, api_diameter_m: f64) -> Result<Impact, InputError> {
    let impact = Impact { speed_m_s: q.speed_m_s, angle_rad: q.angle_rad, spin_y_rad_s: q.spin_y_rad_s };
    impact.validate()?;
    // Finiteness on the bit patterns (a float compare on a NaN may raise FE_INVALID), then
    // ranges, which only see finite values.
    const EXP: u64 = 0x7ff0_0000_0000_0000;
    let finite = |x: f64| (x.to_bits() & EXP) != EXP;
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
    if !h.is_finite() {
        return InputError::NotFinite("history");
    }
    if h < 0.0 {
        return InputError::HistoryOutOfRange;
    }
    if !d.is_finite() {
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
fn refuse_query(q: &WiQuery, e: InputError, api_diameter_m: f64, element: Option<usize>) -> i32 {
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

/// The model's answer for a loaded carrier: diameter 0 is the model's own carrier (exactly
/// the older calls' path), any other goes through `evaluate_sized`.
#[inline(always)]
fn ask<M: DetachmentModel>(
    m: &M,
    impact: &Impact,
    remaining: f64,
    carrier_diameter_m: f64,
) -> (Evaluation, Option<ReboundState>) {
    if carrier_diameter_m == 0.0 {
        match m.evaluate_rebound(impact, remaining) {
            Some((e, r)) => (e, Some(r)),
            None => (m.evaluate_remaining(impact, remaining), None),
        }
    } else {
        m.evaluate_sized(impact, remaining, carrier_diameter_m)
    }
}

/// A bare carrier (remaining = 0): nothing detaches; the rebound is the least-loaded slice's
/// and only speed, angle, spin and diameter count as clamps (as wi_rebound answers it).
#[cold]
fn bare<M: DetachmentModel>(m: &M, impact: &Impact, carrier_diameter_m: f64) -> (Evaluation, Option<ReboundState>) {
    let (_, rebound) = ask(m, impact, f64::MIN_POSITIVE, carrier_diameter_m);
    let clamped = ask(m, impact, 1.0, carrier_diameter_m).0.clamped;
    let rebound = rebound.map(|r| ReboundState { clamped, ..r });
    (Evaluation { detachment: Detachment::default(), clamped }, rebound)
}

/// A history model's answer: one carrier size (another diameter is answered at its own and
/// flagged clamped), the carrier's history state in and out.
#[inline]
fn history_answer<M: DetachmentModel>(m: &M, impact: &Impact, q: &WiQuery) -> (Evaluation, Option<ReboundState>, f64) {
    let Some(h) = m.evaluate_history(impact, q.remaining, q.history) else {
        let (e, r) = ask(m, impact, q.remaining, q.carrier_diameter_m);
        return (e, r, 0.0);
    };
    let d = q.carrier_diameter_m;
    let off_size = d != 0.0 && crate::model::outside_diameter_range(d, m.carrier_diameter_range_m());
    let e = Evaluation { clamped: h.evaluation.clamped | off_size, ..h.evaluation };
    let r = h.rebound.map(|r| ReboundState { clamped: r.clamped | off_size, ..r });
    (e, r, h.history_after)
}

/// The result of a validated query on one model (monomorphised: the model's call inlines).
#[inline(always)]
fn answer<M: DetachmentModel>(m: &M, impact: &Impact, q: &WiQuery) -> WiResult {
    let (e, rebound, history_after) = if q.remaining == 0.0 {
        // A bare carrier keeps its state (nothing on it to change).
        let (e, r) = bare(m, impact, q.carrier_diameter_m);
        (e, r, if m.has_history() { q.history } else { 0.0 })
    } else if m.has_history() {
        history_answer(m, impact, q)
    } else {
        let (e, r) = ask(m, impact, q.remaining, q.carrier_diameter_m);
        (e, r, 0.0)
    };
    let d = e.detachment;
    let mut flags = if e.clamped { WI_RESULT_CLAMPED } else { 0 };
    let (velocity_over_speed, spin_rad_s) = match rebound {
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
        remaining_after: q.remaining * (1.0 - d.fraction),
        history_after,
        velocity_over_speed,
        spin_rad_s,
        flags,
    }
}

#[inline]
fn status_of(r: &WiResult) -> i32 {
    if r.flags & WI_RESULT_CLAMPED != 0 {
        WI_CLAMPED
    } else {
        WI_OK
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
        let impact = match validate_query(q, m.api_diameter_m) {
            Ok(i) => i,
            Err(e) => return refuse_query(q, e, m.api_diameter_m, None),
        };
        let r = match &m.kind {
            ModelKind::ClosedForm(cf) => answer(cf, &impact, q),
            ModelKind::Table(t) => answer(t, &impact, q),
            ModelKind::SizedTable(t) => answer(t, &impact, q),
            ModelKind::HistoryTable(t) => answer(t, &impact, q),
            ModelKind::Weibull(w) => answer(w, &impact, q),
        };
        *out = r;
        status_of(&r)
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
        match &m.kind {
            ModelKind::ClosedForm(cf) => batch(cf, m.api_diameter_m, q, out),
            ModelKind::Table(t) => batch(t, m.api_diameter_m, q, out),
            ModelKind::SizedTable(t) => batch(t, m.api_diameter_m, q, out),
            ModelKind::HistoryTable(t) => batch(t, m.api_diameter_m, q, out),
            ModelKind::Weibull(w) => batch(w, m.api_diameter_m, q, out),
        }
    })
}

/// The checked batch loop: the first invalid query decides the status.
#[inline]
fn batch<M: DetachmentModel>(m: &M, api_diameter_m: f64, queries: &[WiQuery], out: &mut [WiResult]) -> i32 {
    let mut first_error: Option<(usize, InputError)> = None;
    let mut any_clamped = false;
    for (i, (q, o)) in queries.iter().zip(out.iter_mut()).enumerate() {
        match validate_query(q, api_diameter_m) {
            Ok(impact) => {
                *o = answer(m, &impact, q);
                any_clamped |= o.flags & WI_RESULT_CLAMPED != 0;
            }
            Err(e) => {
                *o = WiResult::default();
                first_error = first_error.or(Some((i, e)));
            }
        }
    }
    match first_error {
        Some((i, e)) => refuse_query(&queries[i], e, api_diameter_m, Some(i)),
        None if any_clamped => WI_CLAMPED,
        None => WI_OK,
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
