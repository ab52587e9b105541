//! Lanes for the pair kernel: the kernel is written once, generic over [`Lane`], and runs on
//! one contact (`f64`) or on several at a time ([`Fv`], plain arrays the compiler turns into
//! SSE2 or, inside an AVX2 / AVX-512 function, 256- or 512-bit instructions).
//!
//! Every lane operation is the IEEE operation of its scalar counterpart (Rust never contracts
//! to FMA), so a contact gives the same bits whichever lane type computed it. [`W3`] repeats
//! nalgebra's operation order (dot = x·x′ + y·y′ + z·z′ left to right, its cross product) so
//! that the engine reproduces the results of the nalgebra-based one before it.

// Lane loops index several arrays by lane on purpose: that is the form the compiler vectorises.
#![allow(clippy::needless_range_loop)]

use std::ops::{Add, Div, Mul, Neg, Sub};

/// A number type the pair kernel runs on: one contact (`f64`, mask `bool`) or several.
pub trait Lane:
    Copy + Add<Output = Self> + Sub<Output = Self> + Mul<Output = Self> + Div<Output = Self> + Neg<Output = Self>
{
    type Mask: Copy;
    fn splat(x: f64) -> Self;
    fn sqrt(self) -> Self;
    /// `f64::max` per lane.
    fn max(self, o: Self) -> Self;
    fn lt(self, o: Self) -> Self::Mask;
    fn le(self, o: Self) -> Self::Mask;
    fn gt(self, o: Self) -> Self::Mask;
    fn ne(self, o: Self) -> Self::Mask;
    /// `m ? a : b` per lane.
    fn select(m: Self::Mask, a: Self, b: Self) -> Self;
    fn and(a: Self::Mask, b: Self::Mask) -> Self::Mask;
    fn any(m: Self::Mask) -> bool;
}

impl Lane for f64 {
    type Mask = bool;
    #[inline(always)]
    fn splat(x: f64) -> Self {
        x
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        f64::sqrt(self)
    }
    #[inline(always)]
    fn max(self, o: Self) -> Self {
        f64::max(self, o)
    }
    #[inline(always)]
    fn lt(self, o: Self) -> bool {
        self < o
    }
    #[inline(always)]
    fn le(self, o: Self) -> bool {
        self <= o
    }
    #[inline(always)]
    fn gt(self, o: Self) -> bool {
        self > o
    }
    #[inline(always)]
    fn ne(self, o: Self) -> bool {
        self != o
    }
    #[inline(always)]
    fn select(m: bool, a: Self, b: Self) -> Self {
        if m {
            a
        } else {
            b
        }
    }
    #[inline(always)]
    fn and(a: bool, b: bool) -> bool {
        a && b
    }
    #[inline(always)]
    fn any(m: bool) -> bool {
        m
    }
}

/// `N` contacts at once: plain arrays whose loops the compiler turns into vector instructions
/// (SSE2 by default; AVX2 or AVX-512 inside functions compiled for them).
#[derive(Debug, Clone, Copy, PartialEq)]
#[repr(C, align(64))]
pub struct Fv<const N: usize>(pub [f64; N]);

/// Per-lane mask of [`Fv`]: all ones (true) or zero, so that `select` is a bit blend.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(C, align(64))]
pub struct Mv<const N: usize>(pub [u64; N]);

/// Four lanes.
pub type F4 = Fv<4>;

impl<const N: usize> Mv<N> {
    #[inline(always)]
    pub fn lane(&self, k: usize) -> bool {
        self.0[k] != 0
    }
    /// Lanes set.
    #[inline(always)]
    pub fn count(&self) -> u64 {
        self.0.iter().map(|&m| m & 1).sum()
    }
}

impl<const N: usize> Fv<N> {
    /// Lanes `at..at + N` of `s` (which must hold them).
    #[inline(always)]
    pub fn load(s: &[f64], at: usize) -> Self {
        Fv(s[at..at + N].try_into().unwrap())
    }
    #[inline(always)]
    pub fn store(self, s: &mut [f64], at: usize) {
        s[at..at + N].copy_from_slice(&self.0);
    }
    /// Largest lane (no NaN expected).
    #[inline(always)]
    pub fn max_lane(self) -> f64 {
        self.0.iter().fold(f64::NEG_INFINITY, |m, &x| m.max(x))
    }
    #[inline(always)]
    fn map2(self, o: Self, f: impl Fn(f64, f64) -> f64) -> Self {
        let mut r = [0.0; N];
        for k in 0..N {
            r[k] = f(self.0[k], o.0[k]);
        }
        Fv(r)
    }
    #[inline(always)]
    fn cmp(self, o: Self, f: impl Fn(f64, f64) -> bool) -> Mv<N> {
        let mut r = [0u64; N];
        for k in 0..N {
            r[k] = (f(self.0[k], o.0[k]) as u64).wrapping_neg();
        }
        Mv(r)
    }
}

macro_rules! fv_binop {
    ($tr:ident, $f:ident, $op:tt) => {
        impl<const N: usize> $tr for Fv<N> {
            type Output = Fv<N>;
            #[inline(always)]
            fn $f(self, o: Fv<N>) -> Fv<N> {
                self.map2(o, |a, b| a $op b)
            }
        }
    };
}
fv_binop!(Add, add, +);
fv_binop!(Sub, sub, -);
fv_binop!(Mul, mul, *);
fv_binop!(Div, div, /);

impl<const N: usize> Neg for Fv<N> {
    type Output = Fv<N>;
    #[inline(always)]
    fn neg(self) -> Fv<N> {
        let mut r = self.0;
        for x in &mut r {
            *x = -*x;
        }
        Fv(r)
    }
}

impl<const N: usize> Lane for Fv<N> {
    type Mask = Mv<N>;
    #[inline(always)]
    fn splat(x: f64) -> Self {
        Fv([x; N])
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        let mut r = self.0;
        for x in &mut r {
            *x = x.sqrt();
        }
        Fv(r)
    }
    #[inline(always)]
    fn max(self, o: Self) -> Self {
        self.map2(o, f64::max)
    }
    #[inline(always)]
    fn lt(self, o: Self) -> Mv<N> {
        self.cmp(o, |a, b| a < b)
    }
    #[inline(always)]
    fn le(self, o: Self) -> Mv<N> {
        self.cmp(o, |a, b| a <= b)
    }
    #[inline(always)]
    fn gt(self, o: Self) -> Mv<N> {
        self.cmp(o, |a, b| a > b)
    }
    #[inline(always)]
    fn ne(self, o: Self) -> Mv<N> {
        self.cmp(o, |a, b| a != b)
    }
    #[inline(always)]
    fn select(m: Mv<N>, a: Self, b: Self) -> Self {
        let mut r = [0.0; N];
        for k in 0..N {
            r[k] = f64::from_bits((a.0[k].to_bits() & m.0[k]) | (b.0[k].to_bits() & !m.0[k]));
        }
        Fv(r)
    }
    #[inline(always)]
    fn and(a: Mv<N>, b: Mv<N>) -> Mv<N> {
        let mut r = a.0;
        for k in 0..N {
            r[k] &= b.0[k];
        }
        Mv(r)
    }
    #[inline(always)]
    fn any(m: Mv<N>) -> bool {
        m.0.iter().fold(0, |a, &b| a | b) != 0
    }
}

/// A 3-vector of lanes, with nalgebra's operation order.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct W3<L> {
    pub x: L,
    pub y: L,
    pub z: L,
}

impl<L: Lane> W3<L> {
    #[inline(always)]
    pub fn new(x: L, y: L, z: L) -> Self {
        W3 { x, y, z }
    }
    #[inline(always)]
    pub fn zero() -> Self {
        let z = L::splat(0.0);
        W3 { x: z, y: z, z }
    }
    #[inline(always)]
    pub fn splat(v: [f64; 3]) -> Self {
        W3 { x: L::splat(v[0]), y: L::splat(v[1]), z: L::splat(v[2]) }
    }
    /// Every component times `s` (nalgebra's `v * s`).
    #[inline(always)]
    pub fn scale(self, s: L) -> Self {
        W3 { x: self.x * s, y: self.y * s, z: self.z * s }
    }
    /// Every component over `s` (nalgebra's `v / s`).
    #[inline(always)]
    pub fn over(self, s: L) -> Self {
        W3 { x: self.x / s, y: self.y / s, z: self.z / s }
    }
    #[inline(always)]
    pub fn dot(self, o: Self) -> L {
        self.x * o.x + self.y * o.y + self.z * o.z
    }
    #[inline(always)]
    pub fn norm_squared(self) -> L {
        self.dot(self)
    }
    #[inline(always)]
    pub fn cross(self, b: Self) -> Self {
        W3 { x: self.y * b.z - self.z * b.y, y: self.z * b.x - self.x * b.z, z: self.x * b.y - self.y * b.x }
    }
    #[inline(always)]
    pub fn select(m: L::Mask, a: Self, b: Self) -> Self {
        W3 { x: L::select(m, a.x, b.x), y: L::select(m, a.y, b.y), z: L::select(m, a.z, b.z) }
    }
}

impl<L: Lane> Add for W3<L> {
    type Output = Self;
    #[inline(always)]
    fn add(self, o: Self) -> Self {
        W3 { x: self.x + o.x, y: self.y + o.y, z: self.z + o.z }
    }
}

impl<L: Lane> Sub for W3<L> {
    type Output = Self;
    #[inline(always)]
    fn sub(self, o: Self) -> Self {
        W3 { x: self.x - o.x, y: self.y - o.y, z: self.z - o.z }
    }
}

impl<L: Lane> Neg for W3<L> {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        W3 { x: -self.x, y: -self.y, z: -self.z }
    }
}

impl W3<f64> {
    #[inline(always)]
    pub fn from_v3(v: &nalgebra::Vector3<f64>) -> Self {
        W3 { x: v.x, y: v.y, z: v.z }
    }
    #[inline(always)]
    pub fn to_v3(self) -> nalgebra::Vector3<f64> {
        nalgebra::Vector3::new(self.x, self.y, self.z)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector3;

    #[test]
    fn w3_matches_nalgebra_bit_for_bit() {
        let a = Vector3::new(0.1, -2.7e-6, 3.3e5);
        let b = Vector3::new(-1.9e-3, 4.4, 0.7);
        let (wa, wb) = (W3::from_v3(&a), W3::from_v3(&b));
        assert_eq!(wa.dot(wb).to_bits(), a.dot(&b).to_bits());
        assert_eq!(wa.norm_squared().to_bits(), a.norm_squared().to_bits());
        assert_eq!(wa.cross(wb).to_v3(), a.cross(&b));
        assert_eq!(wa.over(0.3).to_v3(), a / 0.3);
        assert_eq!(wa.scale(0.3).to_v3(), a * 0.3);
    }

    #[test]
    fn f4_lanes_are_scalar_ops() {
        let a = Fv([1.0, -2.0, 3.5, 1e-300]);
        let b = Fv([3.0, 0.5, -7.0, 1e300]);
        for k in 0..4 {
            assert_eq!((a / b).0[k].to_bits(), (a.0[k] / b.0[k]).to_bits());
            assert_eq!(F4::sqrt(a * a).0[k].to_bits(), (a.0[k] * a.0[k]).sqrt().to_bits());
        }
        let m = a.lt(b);
        assert_eq!(m.count(), 3);
        assert_eq!(F4::select(m, a, b).0, [1.0, -2.0, -7.0, 1e-300]);
        assert!(F4::any(m) && !F4::any(F4::and(m, b.lt(a))));
    }
}
