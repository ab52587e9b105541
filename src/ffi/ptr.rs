//! Pointer helpers: turn C pointers into Rust references or a NULL-pointer status.

use super::error::{fail, WI_ERR_NULL_POINTER};

/// `&T` from a possibly-NULL pointer; NULL → `Err(status)` with a message naming `what`.
///
/// # Safety
/// A non-NULL `p` must point to a valid, live `T`.
#[inline]
pub(crate) unsafe fn try_ref<'a, T>(p: *const T, what: &str) -> Result<&'a T, i32> {
    p.as_ref().ok_or_else(|| fail(WI_ERR_NULL_POINTER, format!("{what} is NULL")))
}

/// `&mut T` from a possibly-NULL pointer.
///
/// # Safety
/// A non-NULL `p` must point to a valid `T` that nothing else accesses during the call.
#[inline]
pub(crate) unsafe fn try_mut<'a, T>(p: *mut T, what: &str) -> Result<&'a mut T, i32> {
    p.as_mut().ok_or_else(|| fail(WI_ERR_NULL_POINTER, format!("{what} is NULL")))
}

/// A slice of `n` elements; NULL is allowed only for n == 0.
///
/// # Safety
/// A non-NULL `p` must point to `n` valid, initialised elements.
#[inline]
pub(crate) unsafe fn try_slice<'a, T>(p: *const T, n: usize, what: &str) -> Result<&'a [T], i32> {
    if n == 0 {
        Ok(&[])
    } else if p.is_null() {
        Err(fail(WI_ERR_NULL_POINTER, format!("{what} is NULL but n = {n}")))
    } else {
        Ok(std::slice::from_raw_parts(p, n))
    }
}

/// A mutable slice of `n` elements; NULL is allowed only for n == 0.
///
/// # Safety
/// A non-NULL `p` must point to `n` writable elements, not aliased during the call.
#[inline]
pub(crate) unsafe fn try_slice_mut<'a, T>(p: *mut T, n: usize, what: &str) -> Result<&'a mut [T], i32> {
    if n == 0 {
        Ok(&mut [])
    } else if p.is_null() {
        Err(fail(WI_ERR_NULL_POINTER, format!("{what} is NULL but n = {n}")))
    } else {
        Ok(std::slice::from_raw_parts_mut(p, n))
    }
}

/// Three doubles (x, y, z) from a possibly-NULL pointer.
///
/// # Safety
/// A non-NULL `p` must point to 3 valid doubles.
#[inline]
pub(crate) unsafe fn try_vec3(p: *const f64, what: &str) -> Result<[f64; 3], i32> {
    if p.is_null() {
        Err(fail(WI_ERR_NULL_POINTER, format!("{what} is NULL")))
    } else {
        Ok([*p, *p.add(1), *p.add(2)])
    }
}
