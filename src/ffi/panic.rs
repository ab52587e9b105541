//! The one panic boundary: every exported call runs its body through [`guard`], so a bug
//! becomes a status code and a message instead of unwinding into C (undefined behaviour).

use super::error::{fail, WI_ERR_PANIC};
use std::panic::{catch_unwind, AssertUnwindSafe};

fn panic_message(p: &(dyn std::any::Any + Send)) -> String {
    if let Some(s) = p.downcast_ref::<&str>() {
        s.to_string()
    } else if let Some(s) = p.downcast_ref::<String>() {
        s.clone()
    } else {
        "unknown panic".to_string()
    }
}

/// Run `f`; a panic becomes `WI_ERR_PANIC` with its message.
#[inline]
pub(crate) fn guard(f: impl FnOnce() -> i32) -> i32 {
    match catch_unwind(AssertUnwindSafe(f)) {
        Ok(s) => s,
        Err(p) => fail(WI_ERR_PANIC, format!("internal error (please report): {}", panic_message(&*p))),
    }
}

/// Run `f` returning a pointer; a panic becomes NULL with its message.
pub(crate) fn guard_ptr<T>(f: impl FnOnce() -> *mut T) -> *mut T {
    match catch_unwind(AssertUnwindSafe(f)) {
        Ok(p) => p,
        Err(p) => {
            fail(WI_ERR_PANIC, format!("internal error (please report): {}", panic_message(&*p)));
            std::ptr::null_mut()
        }
    }
}

/// Test hooks, not part of the C ABI (no `extern "C"`, not in the header, hidden from the
/// docs): no input can make a real call panic, so `tests/ffi_panic.rs` needs a panic to send
/// through the boundary. They run [`guard`] and [`guard_ptr`], the very functions every
/// exported call wraps its body in, around a body that panics with `message`, and return
/// what the boundary returned: the status (`WI_ERR_PANIC` expected), or whether the
/// pointer came back NULL.
#[doc(hidden)]
pub fn panic_inside_guard_for_tests(message: &str) -> i32 {
    guard(|| panic!("{message}"))
}

/// See [`panic_inside_guard_for_tests`].
#[doc(hidden)]
pub fn panic_inside_guard_ptr_for_tests(message: &str) -> bool {
    guard_ptr::<u8>(|| panic!("{message}")).is_null()
}
