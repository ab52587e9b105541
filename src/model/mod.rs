//! Per-collision detachment models. All answer to [`DetachmentModel`]:
//! - [`closed_form`]: the paper's Eq. 25–32, no data;
//! - [`table`]: multilinear interpolation in a DEM-precomputed lookup table;
//! - [`weibull`]: a cumulative Weibull function of impact over adhesion energy, fitted to a table.
//!
//! Nothing here touches the DEM engine: the per-collision path is `ffi` → `model`.

pub mod closed_form;
pub mod table;
pub mod weibull;

use std::f64::consts::FRAC_PI_2;

/// Largest impact speed accepted by the models [m/s]. Far above anything in an inhaler
/// (≈ 1–50 m/s); refusing above it keeps every product in the per-call arithmetic finite.
pub const MAX_SPEED_M_S: f64 = 1.0e6;

/// Largest |spin| accepted [rad/s]; tables clamp far below this, the closed form ignores spin.
pub const MAX_SPIN_RAD_S: f64 = 1.0e12;

/// Largest carrier diameter a query may name [m]: 1 cm, fifty times the largest lactose
/// carriers (~200 µm), far beyond anything the models were made for; refusing above it keeps
/// every per-call product finite. The smallest is the API's own diameter (refused at or below).
pub const MAX_CARRIER_DIAMETER_M: f64 = 1.0e-2;

/// The diameters a model in closed form in the carrier size answers for [m]: from just above
/// the API (a carrier must be larger than what it carries) to [`MAX_CARRIER_DIAMETER_M`] (or
/// the model's own carrier, if larger).
pub fn sized_range_m(api_diameter_m: f64, own_diameter_m: f64) -> (f64, f64) {
    (f64::from_bits(api_diameter_m.to_bits() + 1), MAX_CARRIER_DIAMETER_M.max(own_diameter_m))
}

/// One wall impact in the docs/design.md §2 frame.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Impact {
    pub speed_m_s: f64,
    /// From the wall plane: 0 = grazing, π/2 = head-on.
    pub angle_rad: f64,
    /// Spin about +y (normal to the impact plane) [rad/s].
    pub spin_y_rad_s: f64,
}

/// What a model answers for one impact. Fractions are of the APIs on the carrier before it.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Detachment {
    /// Detached fraction η = north + south, in [0, 1].
    pub fraction: f64,
    /// Part of η from APIs initially on the northern hemisphere (facing away from the wall).
    pub north: f64,
    /// Part of η from APIs initially on the southern hemisphere (facing the wall).
    pub south: f64,
    /// Part of η that ends on the wall (0 for the closed form, which has no deposition).
    pub deposited: f64,
}

/// A model's answer and whether the impact had to be clamped to the model's range.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Evaluation {
    pub detachment: Detachment,
    /// True when an input lay outside the model's axes and was clamped to them.
    pub clamped: bool,
}

/// Why an impact was refused.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum InputError {
    #[error("{0} is not finite (NaN or infinite)")]
    NotFinite(&'static str),
    #[error("speed must be >= 0 m/s")]
    NegativeSpeed,
    #[error("speed exceeds the physical bound of 1e6 m/s")]
    SpeedTooHigh,
    #[error("angle must lie in [0, pi/2] rad (0 = grazing, pi/2 = head-on)")]
    AngleOutOfRange,
    #[error("|spin_y| exceeds the bound of 1e12 rad/s")]
    SpinTooHigh,
    #[error("remaining API fraction must lie in [0, 1] (1 = fully loaded carrier)")]
    RemainingOutOfRange,
    #[error("history must be >= 0 (0 = a fresh carrier; pass back what the last call returned)")]
    HistoryOutOfRange,
    #[error("carrier diameter must be 0 (the model's own carrier) or in (0, 1e-2] m")]
    CarrierDiameterOutOfRange,
    #[error("carrier diameter must be larger than the API's")]
    CarrierNotLargerThanApi,
}

/// Whether `x` is finite (not NaN, not ±∞), read from its bit pattern: integer operations
/// only, because a float compare on a signalling NaN may raise FE_INVALID (OpenFOAM traps it).
/// The one finiteness check of every input (impact, remaining, diameter, history).
#[inline(always)]
pub fn is_finite_bits(x: f64) -> bool {
    const EXP: u64 = 0x7ff0_0000_0000_0000;
    (x.to_bits() & EXP) != EXP
}

/// What stays on a carrier that held `remaining` of its full load after an impact that
/// detached `fraction` of it: remaining · (1 − η). The one place it is computed.
#[inline(always)]
pub fn remaining_after(remaining: f64, fraction: f64) -> f64 {
    remaining * (1.0 - fraction)
}

/// Refuse a remaining API fraction that is not a fraction.
#[inline]
pub fn validate_remaining(remaining: f64) -> Result<(), InputError> {
    if !is_finite_bits(remaining) {
        return Err(InputError::NotFinite("remaining"));
    }
    if !(0.0..=1.0).contains(&remaining) {
        return Err(InputError::RemainingOutOfRange);
    }
    Ok(())
}

/// The carrier after an impact, in the impact frame (docs/design.md §2).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ReboundState {
    /// Velocity after the impact over the impact speed (x, y, z).
    pub velocity_over_speed: [f64; 3],
    /// Angular velocity after the impact [rad/s] (x, y, z).
    pub spin_rad_s: [f64; 3],
    /// True when an input (including the remaining fraction) was clamped to the table.
    pub clamped: bool,
}

impl Impact {
    /// Refuse what no model can answer: non-finite values, negative speed, angle outside
    /// [0, π/2], magnitudes beyond the stated bounds. Cheap: a few compares.
    #[inline]
    // `&` instead of `RangeInclusive::contains` (`&&`): one branch instead of five.
    #[allow(clippy::manual_range_contains)]
    pub fn validate(&self) -> Result<(), InputError> {
        // Fast path, one branch: finiteness on the bit patterns (integer ops: a float compare
        // on a NaN may be a signalling one and raise FE_INVALID), then the ranges, which can
        // only see finite values.
        let finite = is_finite_bits;
        let (v, a, w) = (self.speed_m_s, self.angle_rad, self.spin_y_rad_s);
        if finite(v) & finite(a) & finite(w)
            && (v >= 0.0) & (v <= MAX_SPEED_M_S) & (a >= 0.0) & (a <= FRAC_PI_2) & (w.abs() <= MAX_SPIN_RAD_S)
        {
            return Ok(());
        }
        self.why_invalid()
    }

    /// The reason an impact failed [`Impact::validate`] (cold path).
    #[cold]
    fn why_invalid(&self) -> Result<(), InputError> {
        if !is_finite_bits(self.speed_m_s) {
            return Err(InputError::NotFinite("speed"));
        }
        if !is_finite_bits(self.angle_rad) {
            return Err(InputError::NotFinite("angle"));
        }
        if !is_finite_bits(self.spin_y_rad_s) {
            return Err(InputError::NotFinite("spin_y"));
        }
        if self.speed_m_s < 0.0 {
            return Err(InputError::NegativeSpeed);
        }
        if self.speed_m_s > MAX_SPEED_M_S {
            return Err(InputError::SpeedTooHigh);
        }
        if !(0.0..=FRAC_PI_2).contains(&self.angle_rad) {
            return Err(InputError::AngleOutOfRange);
        }
        if self.spin_y_rad_s.abs() > MAX_SPIN_RAD_S {
            return Err(InputError::SpinTooHigh);
        }
        Ok(())
    }
}

/// The one interface every model answers to. Implementations assume a validated impact
/// ([`Impact::validate`]); they never allocate, lock or raise a floating-point exception
/// for one.
pub trait DetachmentModel: Send + Sync {
    fn evaluate(&self, impact: &Impact) -> Evaluation;
    /// η alone and whether the impact was clamped; models override it with a leaner path
    /// that must give exactly `evaluate(impact).detachment.fraction`.
    #[inline]
    fn fraction(&self, impact: &Impact) -> (f64, bool) {
        let e = self.evaluate(impact);
        (e.detachment.fraction, e.clamped)
    }
    /// Detachment of a carrier that still holds `remaining` ∈ [0, 1] of its full API load
    /// (validated with [`validate_remaining`]); fractions are of the APIs on it now. Models in
    /// which each API detaches independently of its neighbours (closed form, Weibull) answer
    /// as for a full load; coverage-aware tables interpolate between their coverage slices.
    #[inline]
    fn evaluate_remaining(&self, impact: &Impact, remaining: f64) -> Evaluation {
        let _ = remaining;
        self.evaluate(impact)
    }
    /// η alone for a carrier holding `remaining`; models override it with a leaner path that
    /// must give exactly `evaluate_remaining(impact, remaining)`'s fraction and flag.
    #[inline]
    fn fraction_remaining(&self, impact: &Impact, remaining: f64) -> (f64, bool) {
        let e = self.evaluate_remaining(impact, remaining);
        (e.detachment.fraction, e.clamped)
    }
    /// The carrier's velocity and spin after the impact, `None` for a model without them.
    #[inline]
    fn rebound_state(&self, impact: &Impact, remaining: f64) -> Option<ReboundState> {
        let _ = (impact, remaining);
        None
    }
    /// `evaluate_remaining` and `rebound_state` together, `None` for a model without a
    /// rebound (a table brackets the impact once for both).
    #[inline]
    fn evaluate_rebound(&self, impact: &Impact, remaining: f64) -> Option<(Evaluation, ReboundState)> {
        let r = self.rebound_state(impact, remaining)?;
        Some((self.evaluate_remaining(impact, remaining), r))
    }
    /// The carrier diameters this model answers for [m], (smallest, largest); a model made
    /// for one carrier gives its diameter twice (docs/design.md §8).
    fn carrier_diameter_range_m(&self) -> (f64, f64);
    /// Detachment (and, where the model has it, the rebound) of a carrier of diameter
    /// `carrier_diameter_m` (positive and finite, checked by the caller) that holds `remaining`
    /// of its full load. A diameter outside [`carrier_diameter_range_m`] is answered at the
    /// nearest end of the range and flagged clamped, never extrapolated. This default, for a
    /// one-size model, answers at its own diameter; models with a diameter axis or a closed
    /// form in the diameter override it.
    ///
    /// [`carrier_diameter_range_m`]: DetachmentModel::carrier_diameter_range_m
    #[inline]
    fn evaluate_sized(
        &self,
        impact: &Impact,
        remaining: f64,
        carrier_diameter_m: f64,
    ) -> (Evaluation, Option<ReboundState>) {
        let outside = outside_diameter_range(carrier_diameter_m, self.carrier_diameter_range_m());
        let (mut e, mut r) = match self.evaluate_rebound(impact, remaining) {
            Some((e, r)) => (e, Some(r)),
            None => (self.evaluate_remaining(impact, remaining), None),
        };
        e.clamped |= outside;
        if let Some(r) = r.as_mut() {
            r.clamped |= outside;
        }
        (e, r)
    }
    /// Whether the model carries the impact-history state (a history table): then
    /// [`DetachmentModel::evaluate_history`] answers and `history_after` chains.
    fn has_history(&self) -> bool {
        false
    }

    /// A history model's answer for a carrier in history state `history` holding `remaining`
    /// (∈ (0, 1]), with the state after the impact; `None` for a model without history.
    fn evaluate_history(
        &self,
        _impact: &Impact,
        _remaining: f64,
        _history: f64,
    ) -> Option<crate::model::table::HistoryEvaluation> {
        None
    }

    /// Everything the model answers for one carrier: its `remaining` load (∈ (0, 1]), its
    /// diameter (`None`: the model's own carrier) and its history state (read by a model with
    /// a history axis, ignored by the others). The C ABI asks this alone; the default composes
    /// the methods above, a table answers it in one pass.
    #[inline]
    fn answer(&self, impact: &Impact, remaining: f64, carrier_diameter_m: Option<f64>, history: f64) -> Answer {
        if let Some(h) = self.evaluate_history(impact, remaining, history) {
            let off_size =
                carrier_diameter_m.is_some_and(|d| outside_diameter_range(d, self.carrier_diameter_range_m()));
            let evaluation = Evaluation { clamped: h.evaluation.clamped | off_size, ..h.evaluation };
            let rebound = h.rebound.map(|r| ReboundState { clamped: r.clamped | off_size, ..r });
            return Answer { evaluation, rebound, history_after: Some(h.history_after) };
        }
        let (evaluation, rebound) = match carrier_diameter_m {
            Some(d) => self.evaluate_sized(impact, remaining, d),
            None => match self.evaluate_rebound(impact, remaining) {
                Some((e, r)) => (e, Some(r)),
                None => (self.evaluate_remaining(impact, remaining), None),
            },
        };
        Answer { evaluation, rebound, history_after: None }
    }

    /// The detachment and the clamp flag of [`DetachmentModel::answer`] (the same bits), for
    /// the calls that return no rebound (`wi_detachment`); a table interpolates its four
    /// fractions alone instead of all eleven quantities.
    #[inline]
    fn answer_detachment(
        &self,
        impact: &Impact,
        remaining: f64,
        carrier_diameter_m: Option<f64>,
        history: f64,
    ) -> Evaluation {
        self.answer(impact, remaining, carrier_diameter_m, history).evaluation
    }

    /// η alone and the clamp flag of [`DetachmentModel::answer`] (the same bits); models
    /// override it with a leaner path.
    #[inline]
    fn answer_fraction(
        &self,
        impact: &Impact,
        remaining: f64,
        carrier_diameter_m: Option<f64>,
        history: f64,
    ) -> (f64, bool) {
        if carrier_diameter_m.is_none() && !self.has_history() {
            return if remaining == 1.0 { self.fraction(impact) } else { self.fraction_remaining(impact, remaining) };
        }
        let e = self.answer(impact, remaining, carrier_diameter_m, history).evaluation;
        (e.detachment.fraction, e.clamped)
    }

    /// η of many full-load impacts at the model's own carrier, all validated, by a vectorised
    /// path: `false` (nothing written) for a model without one, which then answers them one by
    /// one. No model here clamps on such a path.
    #[inline]
    fn fractions_full_load(&self, speed_m_s: &[f64], angle_rad: &[f64], out: &mut [f64]) -> bool {
        let _ = (speed_m_s, angle_rad, out);
        false
    }

    /// A one-paragraph human description: which model, which parameters or table.
    fn describe(&self) -> String;
}

/// Everything a model answers for one carrier's impact ([`DetachmentModel::answer`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Answer {
    pub evaluation: Evaluation,
    /// The carrier's rebound, when the model has it (flagged clamped like the evaluation).
    pub rebound: Option<ReboundState>,
    /// The history state after the impact, from a model with history (`None` otherwise).
    pub history_after: Option<f64>,
}

/// Relative tolerance within which a queried carrier diameter is the model's own (a tracker's
/// diameter has been through single precision or a unit conversion).
pub const DIAMETER_MATCH: f64 = 1e-6;

/// Whether a queried carrier diameter lies outside a model's diameter range by more than
/// [`DIAMETER_MATCH`] (then it is answered at the range's end, flagged clamped).
#[inline]
pub fn outside_diameter_range(carrier_diameter_m: f64, (lo, hi): (f64, f64)) -> bool {
    carrier_diameter_m < lo * (1.0 - DIAMETER_MATCH) || carrier_diameter_m > hi * (1.0 + DIAMETER_MATCH)
}

/// For a model with a precomputed own carrier and a formula in the diameter (closed form,
/// Weibull): `None` when the queried diameter is its own (within [`DIAMETER_MATCH`]: take the
/// precomputed path), else the diameter clamped into `range_m` and whether clamping moved it.
#[inline]
pub(crate) fn other_diameter(carrier_diameter_m: f64, own_m: f64, (lo, hi): (f64, f64)) -> Option<(f64, bool)> {
    if (carrier_diameter_m - own_m).abs() <= DIAMETER_MATCH * own_m {
        return None;
    }
    let d = carrier_diameter_m.clamp(lo, hi);
    Some((d, d != carrier_diameter_m))
}

#[cfg(test)]
mod sized_default_tests {
    use super::closed_form::ClosedForm;
    use super::*;

    /// A model made for one carrier that keeps the trait's default `evaluate_sized`.
    struct OneSize(ClosedForm);
    impl DetachmentModel for OneSize {
        fn evaluate(&self, impact: &Impact) -> Evaluation {
            self.0.evaluate(impact)
        }
        fn carrier_diameter_range_m(&self) -> (f64, f64) {
            let d = self.0.params().carrier.diameter_m;
            (d, d)
        }
        fn describe(&self) -> String {
            "one size".into()
        }
    }

    /// A one-size model answers any diameter at its own, and flags every other one.
    #[test]
    fn one_size_model_flags_other_diameters() {
        let m = OneSize(ClosedForm::new(crate::params::ParamSet::table1()).unwrap());
        assert_eq!(m.carrier_diameter_range_m(), (100e-6, 100e-6));
        let i = Impact { speed_m_s: 10.0, angle_rad: 0.7, spin_y_rad_s: 0.0 };
        let (own, r) = m.evaluate_sized(&i, 1.0, 100e-6 * (1.0 + 1e-9));
        assert!(!own.clamped && r.is_none());
        assert_eq!(own, m.evaluate(&i));
        let (other, _) = m.evaluate_sized(&i, 1.0, 150e-6);
        assert!(other.clamped);
        assert_eq!(other.detachment, own.detachment);
    }
}
