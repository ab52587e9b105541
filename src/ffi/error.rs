//! Status codes and the thread-local last-error message.

use std::cell::RefCell;
use std::ffi::{c_char, CString};

/// Success: the output was written.
pub const WI_OK: i32 = 0;
/// Success with a warning: an input lay outside a table's axes and was clamped to them; the
/// output was written (the table's value at the nearest edge).
pub const WI_CLAMPED: i32 = 1;
/// A required pointer argument was NULL.
pub const WI_ERR_NULL_POINTER: i32 = 2;
/// An input was NaN or infinite.
pub const WI_ERR_NOT_FINITE: i32 = 3;
/// An input was outside its domain: negative speed, angle outside [0, pi/2], speed above
/// WI_MAX_SPEED_M_S, |spin| above WI_MAX_SPIN_RAD_S; in a WiQuery also a remaining fraction
/// outside [0, 1], a negative history, a carrier diameter that is negative, above
/// WI_MAX_CARRIER_DIAMETER_M or not larger than the model's API.
pub const WI_ERR_OUT_OF_RANGE: i32 = 4;
/// An argument was malformed, e.g. a zero wall normal or an invalid UTF-8 path.
pub const WI_ERR_INVALID_ARGUMENT: i32 = 5;
/// A table could not be loaded (missing, unreadable, corrupt, wrong version, bad values).
pub const WI_ERR_TABLE: i32 = 6;
/// An internal error was caught at the boundary (a bug: please report the message).
pub const WI_ERR_PANIC: i32 = 7;
/// The model cannot answer this call: e.g. wi_rebound on the closed form or on a table
/// without rebound grids (format 1). Nothing was written.
pub const WI_ERR_UNSUPPORTED: i32 = 8;

/// Largest accepted impact speed [m/s] (a physical bound far above inhaler speeds).
pub const WI_MAX_SPEED_M_S: f64 = 1.0e6;
/// Largest accepted |spin| component [rad/s].
pub const WI_MAX_SPIN_RAD_S: f64 = 1.0e12;
/// Largest accepted WiQuery.carrier_diameter_m [m] (1 cm; 0 means the model's own carrier).
pub const WI_MAX_CARRIER_DIAMETER_M: f64 = 1.0e-2;

/// WiResult.flags: velocity_over_speed and spin_rad_s hold the model's rebound (a DEM table
/// with rebound grids); without it they are 0.
pub const WI_RESULT_REBOUND: u32 = 1;
/// WiResult.flags: an input (speed, angle, spin, remaining or carrier diameter) lay outside
/// the model's range and was answered at its edge (the call returned WI_CLAMPED).
pub const WI_RESULT_CLAMPED: u32 = 2;

const _: () = assert!(
    WI_MAX_SPEED_M_S == crate::model::MAX_SPEED_M_S
        && WI_MAX_SPIN_RAD_S == crate::model::MAX_SPIN_RAD_S
        && WI_MAX_CARRIER_DIAMETER_M == crate::model::MAX_CARRIER_DIAMETER_M
);

thread_local! {
    static LAST_ERROR: RefCell<CString> = RefCell::new(CString::default());
}

/// Record `msg` as this thread's last error and return `status` (failure paths only:
/// the success path never allocates).
pub(crate) fn fail(status: i32, msg: impl Into<String>) -> i32 {
    let mut s = msg.into();
    s.retain(|c| c != '\0');
    let c = CString::new(s).unwrap_or_default();
    LAST_ERROR.with(|e| *e.borrow_mut() = c);
    status
}

/// Pointer to this thread's last error message (empty string if none).
pub(crate) fn last_error_ptr() -> *const c_char {
    LAST_ERROR.with(|e| e.borrow().as_ptr())
}

/// Status code for a rejected impact.
pub(crate) fn input_status(e: &crate::model::InputError) -> i32 {
    use crate::model::InputError::*;
    match e {
        NotFinite(_) => WI_ERR_NOT_FINITE,
        NegativeSpeed
        | SpeedTooHigh
        | AngleOutOfRange
        | SpinTooHigh
        | RemainingOutOfRange
        | HistoryOutOfRange
        | CarrierDiameterOutOfRange
        | CarrierNotLargerThanApi => WI_ERR_OUT_OF_RANGE,
    }
}

/// Status code for rejected tracker vectors.
pub(crate) fn frame_status(e: &crate::frame::FrameError) -> i32 {
    use crate::frame::FrameError::*;
    match e {
        NotFinite(_) => WI_ERR_NOT_FINITE,
        ZeroNormal => WI_ERR_INVALID_ARGUMENT,
        SpeedTooHigh | SpinTooHigh => WI_ERR_OUT_OF_RANGE,
    }
}
