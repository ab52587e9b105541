//! Velocity Verlet for translation and rotation (LAMMPS order: half kick, drift, forces with
//! the half-step velocities, half kick). Spheres need no orientation, only ω. The first half
//! also measures how far the spheres have moved since the neighbour lists were built.
//!
//! The loops are plain arrays, compiled for AVX-512 or AVX2 when the CPU has it (chosen with
//! the force kernel's path) and portably otherwise; the operations are the same IEEE ones either
//! way, so both give the same bits.

use super::bodies::{Bodies, Xyz};
use super::forces::carrier_api::KernelPath;

/// Which neighbour lists the drift has made stale.
#[derive(Debug, Clone, Copy, Default)]
pub struct Staleness {
    /// Some API–API pair may have come within range unseen.
    pub pairs: bool,
    /// Some sphere has dropped by more than the wall list's margin.
    pub wall: bool,
}

/// What the lists were built from: positions relative to the carrier (valid within `skin_m`)
/// and heights (valid within `margin_m`).
pub struct ListRefs<'a> {
    pub ref_rel: &'a Xyz,
    pub skin_m: f64,
    pub z_ref: &'a [f64],
    pub margin_m: f64,
}

/// Half kick and drift of every sphere (spin: half kick); then the lists' validity: a pair's
/// distance has changed by at most the sum of the two largest displacements relative to the
/// carrier since the list was built.
///
/// With `pending`, the APIs (not the carrier, which [`close_carrier`] kicked already) first
/// take the closing half kick of the previous step, in the same pass: the same operations in
/// the same order as a separate pass, one sweep over the arrays less.
pub fn first_half(
    path: KernelPath,
    b: &mut Bodies,
    dt_s: f64,
    rotation: bool,
    pending: bool,
    refs: &ListRefs,
) -> Staleness {
    match path {
        #[cfg(target_arch = "x86_64")]
        // SAFETY: `Avx512` is only chosen when the CPU reports AVX-512F.
        KernelPath::Avx512 => unsafe { first_half_avx512(b, dt_s, rotation, pending, refs) },
        #[cfg(target_arch = "x86_64")]
        // SAFETY: `Avx2` is only chosen when the CPU reports AVX2.
        KernelPath::Avx2 => unsafe { first_half_avx2(b, dt_s, rotation, pending, refs) },
        _ => first_half_any(b, dt_s, rotation, pending, refs),
    }
}

/// The closing half kick of the carrier alone (the APIs' is left pending, see [`first_half`]).
pub fn close_carrier(b: &mut Bodies, dt_s: f64, rotation: bool) {
    let h = 0.5 * dt_s;
    let (s, r) = (b.inv_mass[0] * h, b.inv_inertia[0] * h);
    b.vel.x[0] += b.force.x[0] * s;
    b.vel.y[0] += b.force.y[0] * s;
    b.vel.z[0] += b.force.z[0] * s;
    if rotation {
        b.omega.x[0] += b.torque.x[0] * r;
        b.omega.y[0] += b.torque.y[0] * r;
        b.omega.z[0] += b.torque.z[0] * r;
    }
}

/// The closing half kick of every API (what `pending` stands for).
pub fn close_apis(b: &mut Bodies, dt_s: f64, rotation: bool) {
    let (n, h) = (b.n, 0.5 * dt_s);
    for (q, a) in [(&mut b.vel.x, &b.force.x), (&mut b.vel.y, &b.force.y), (&mut b.vel.z, &b.force.z)] {
        kick(&mut q[1..n], &a[1..n], &b.inv_mass[1..n], h);
    }
    if rotation {
        for (q, a) in [(&mut b.omega.x, &b.torque.x), (&mut b.omega.y, &b.torque.y), (&mut b.omega.z, &b.torque.z)] {
            kick(&mut q[1..n], &a[1..n], &b.inv_inertia[1..n], h);
        }
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
unsafe fn first_half_avx512(b: &mut Bodies, dt_s: f64, rotation: bool, pending: bool, refs: &ListRefs) -> Staleness {
    first_half_any(b, dt_s, rotation, pending, refs)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn first_half_avx2(b: &mut Bodies, dt_s: f64, rotation: bool, pending: bool, refs: &ListRefs) -> Staleness {
    first_half_any(b, dt_s, rotation, pending, refs)
}

#[inline(always)]
fn first_half_any(b: &mut Bodies, dt_s: f64, rotation: bool, pending: bool, refs: &ListRefs) -> Staleness {
    let n = b.n;
    let h = 0.5 * dt_s;
    let im = &b.inv_mass;
    for (v, x, f) in [
        (&mut b.vel.x, &mut b.pos.x, &b.force.x),
        (&mut b.vel.y, &mut b.pos.y, &b.force.y),
        (&mut b.vel.z, &mut b.pos.z, &b.force.z),
    ] {
        kick_drift(&mut v[..1], &mut x[..1], &f[..1], &im[..1], h, dt_s, false);
        kick_drift(&mut v[1..n], &mut x[1..n], &f[1..n], &im[1..n], h, dt_s, pending);
    }
    if rotation {
        let ii = &b.inv_inertia;
        for (w, t) in [(&mut b.omega.x, &b.torque.x), (&mut b.omega.y, &b.torque.y), (&mut b.omega.z, &b.torque.z)] {
            kick(&mut w[..1], &t[..1], &ii[..1], h);
            if pending {
                kick2(&mut w[1..n], &t[1..n], &ii[1..n], h);
            } else {
                kick(&mut w[1..n], &t[1..n], &ii[1..n], h);
            }
        }
    }
    let d_max = largest_shift2(b, refs.ref_rel);
    // √d1 + √d2 ≤ 2√d1: only a list near its limit needs the exact second largest.
    let pairs = 2.0 * d_max.sqrt() > refs.skin_m && two_largest_sum(b, refs.ref_rel, 1..b.n) > refs.skin_m;
    let margin = refs.margin_m;
    let wall = refs.z_ref[..n].iter().zip(&b.pos.z[..n]).fold(false, |s, (r, z)| s | (r - z > margin));
    Staleness { pairs, wall }
}

/// [`first_half`] for the carrier and the listed APIs only (`live`: neither asleep, retired
/// nor captured; the engine takes this path in free flight when they are few). Each listed
/// sphere and each sleeper (`also`) gets the same operations as on the contiguous path; the
/// staleness is measured over both (the sleepers turn with the carrier, so their offsets from
/// it change; the retired are in no list).
///
/// One pass over the list: each sphere's kick, drift, spin kick, shift and height test in one
/// visit (the spheres are scattered over the arrays, so four passes paid the index and the cache
/// misses four times). Per sphere the operations and their order are those of separate passes,
/// and the two largest shifts are taken in the same sequence: the same bits.
///
/// With `mirror` (each sphere's place in the carrier–API batch's gathered set, 0 for none, and
/// that set), the new position, velocity and spin of each listed sphere with a place are
/// written there too, while they are at hand: the batch then need not gather them again
/// (`CarrierApiState::mirror`).
#[allow(clippy::too_many_arguments)]
pub fn first_half_live(
    b: &mut Bodies,
    dt_s: f64,
    rotation: bool,
    pending: bool,
    refs: &ListRefs,
    live: &[u32],
    also: &[u32],
    mirror: Option<(&[u32], &mut Bodies)>,
) -> Staleness {
    match (rotation, pending) {
        (true, true) => live_pass::<true, true>(b, dt_s, refs, live, also, mirror),
        (true, false) => live_pass::<true, false>(b, dt_s, refs, live, also, mirror),
        (false, true) => live_pass::<false, true>(b, dt_s, refs, live, also, mirror),
        (false, false) => live_pass::<false, false>(b, dt_s, refs, live, also, mirror),
    }
}

#[inline(always)]
fn live_pass<const ROT: bool, const PENDING: bool>(
    b: &mut Bodies,
    dt_s: f64,
    refs: &ListRefs,
    live: &[u32],
    also: &[u32],
    mut mirror: Option<(&[u32], &mut Bodies)>,
) -> Staleness {
    let h = 0.5 * dt_s;
    let one = |v: &mut f64, x: &mut f64, f: f64, m: f64, twice: bool| {
        *v += f * (m * h);
        if twice {
            *v += f * (m * h);
        }
        *x += *v * dt_s;
    };
    let kick1 = |w: &mut f64, t: f64, m: f64, twice: bool| {
        *w += t * (m * h);
        if twice {
            *w += t * (m * h);
        }
    };
    let im0 = b.inv_mass[0];
    one(&mut b.vel.x[0], &mut b.pos.x[0], b.force.x[0], im0, false);
    one(&mut b.vel.y[0], &mut b.pos.y[0], b.force.y[0], im0, false);
    one(&mut b.vel.z[0], &mut b.pos.z[0], b.force.z[0], im0, false);
    if ROT {
        let ii0 = b.inv_inertia[0];
        kick1(&mut b.omega.x[0], b.torque.x[0], ii0, false);
        kick1(&mut b.omega.y[0], b.torque.y[0], ii0, false);
        kick1(&mut b.omega.z[0], b.torque.z[0], ii0, false);
    }
    let c = (b.pos.x[0], b.pos.y[0], b.pos.z[0]);
    let (r, margin) = (refs.ref_rel, refs.margin_m);
    let mut wall = refs.z_ref[0] - b.pos.z[0] > margin;
    let (mut d1, mut d2) = (0.0_f64, 0.0_f64);
    // the sleepers drift too (force 0: their kicks add exact zeros), as on the contiguous path
    for &k in live.iter().chain(also) {
        let i = k as usize;
        let m = b.inv_mass[i];
        one(&mut b.vel.x[i], &mut b.pos.x[i], b.force.x[i], m, PENDING);
        one(&mut b.vel.y[i], &mut b.pos.y[i], b.force.y[i], m, PENDING);
        one(&mut b.vel.z[i], &mut b.pos.z[i], b.force.z[i], m, PENDING);
        if ROT {
            let m = b.inv_inertia[i];
            kick1(&mut b.omega.x[i], b.torque.x[i], m, PENDING);
            kick1(&mut b.omega.y[i], b.torque.y[i], m, PENDING);
            kick1(&mut b.omega.z[i], b.torque.z[i], m, PENDING);
        }
        if let Some((slot, g)) = mirror.as_mut() {
            let k = slot[i] as usize;
            if k != 0 {
                g.pos.set(k, &b.pos.get(i));
                g.vel.set(k, &b.vel.get(i));
                g.omega.set(k, &b.omega.get(i));
            }
        }
        keep_two_largest(shift2(b, r, i, c), &mut d1, &mut d2);
        wall |= refs.z_ref[i] - b.pos.z[i] > margin;
    }
    Staleness { pairs: d1.sqrt() + d2.sqrt() > refs.skin_m, wall }
}

/// v += f (1/m · h) (twice with `pending`: the previous closing kick, then this opening one);
/// x += v dt.
#[inline(always)]
fn kick_drift(v: &mut [f64], x: &mut [f64], f: &[f64], im: &[f64], h: f64, dt_s: f64, pending: bool) {
    if pending {
        for (((v, x), f), m) in v.iter_mut().zip(x.iter_mut()).zip(f).zip(im) {
            *v += f * (m * h);
            *v += f * (m * h);
            *x += *v * dt_s;
        }
    } else {
        for (((v, x), f), m) in v.iter_mut().zip(x.iter_mut()).zip(f).zip(im) {
            *v += f * (m * h);
            *x += *v * dt_s;
        }
    }
}

/// q += a · (inv · h).
#[inline(always)]
fn kick(q: &mut [f64], a: &[f64], inv: &[f64], h: f64) {
    for ((q, a), m) in q.iter_mut().zip(a).zip(inv) {
        *q += a * (m * h);
    }
}

/// Two kicks in one pass (pending closing + opening).
#[inline(always)]
fn kick2(q: &mut [f64], a: &[f64], inv: &[f64], h: f64) {
    for ((q, a), m) in q.iter_mut().zip(a).zip(inv) {
        *q += a * (m * h);
        *q += a * (m * h);
    }
}

/// Squared displacement of API i relative to the carrier since the list was built.
#[inline(always)]
fn shift2(b: &Bodies, r: &Xyz, i: usize, c: (f64, f64, f64)) -> f64 {
    let dx = (b.pos.x[i] - c.0) - r.x[i];
    let dy = (b.pos.y[i] - c.1) - r.y[i];
    let dz = (b.pos.z[i] - c.2) - r.z[i];
    dx * dx + dy * dy + dz * dz
}

/// Largest squared displacement of an API relative to the carrier since the list was built,
/// eight APIs at a time (a max is exact in any order).
#[allow(clippy::needless_range_loop)] // lanes by index: the form that vectorises
#[inline(always)]
fn largest_shift2(b: &Bodies, r: &Xyz) -> f64 {
    const W: usize = 8;
    let n = b.n;
    let c = (b.pos.x[0], b.pos.y[0], b.pos.z[0]);
    let m = n - 1;
    let (px, py, pz) = (&b.pos.x[1..n], &b.pos.y[1..n], &b.pos.z[1..n]);
    let (rx, ry, rz) = (&r.x[1..n], &r.y[1..n], &r.z[1..n]);
    let mut acc = [0.0_f64; W];
    let full = m / W * W;
    for k0 in (0..full).step_by(W) {
        for l in 0..W {
            let k = k0 + l;
            let dx = (px[k] - c.0) - rx[k];
            let dy = (py[k] - c.1) - ry[k];
            let dz = (pz[k] - c.2) - rz[k];
            acc[l] = acc[l].max(dx * dx + dy * dy + dz * dz);
        }
    }
    let mut d_max = acc.iter().fold(0.0_f64, |a, &x| a.max(x));
    for k in full..m {
        d_max = d_max.max(shift2(b, r, k + 1, c));
    }
    d_max
}

/// √d1 + √d2 of the two largest squared displacements relative to the carrier, over the APIs
/// `apis`.
fn two_largest_sum(b: &Bodies, r: &Xyz, apis: impl Iterator<Item = usize>) -> f64 {
    let c = (b.pos.x[0], b.pos.y[0], b.pos.z[0]);
    let (mut d1, mut d2) = (0.0_f64, 0.0_f64);
    for i in apis {
        keep_two_largest(shift2(b, r, i, c), &mut d1, &mut d2);
    }
    d1.sqrt() + d2.sqrt()
}

/// `d` into the two largest so far (d1 ≥ d2), in the order the lists' staleness test has always
/// taken them (the same comparisons, so the same bits).
#[inline(always)]
fn keep_two_largest(d: f64, d1: &mut f64, d2: &mut f64) {
    if d > *d2 {
        if d > *d1 {
            *d2 = *d1;
            *d1 = d;
        } else {
            *d2 = d;
        }
    }
}
