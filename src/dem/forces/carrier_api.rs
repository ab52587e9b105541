//! Carrier–API contacts: one per API, every step — the engine's main cost.
//!
//! Run as a batch over the structure of arrays: 16 APIs at a time compiled for AVX-512, 8 for
//! AVX2 (chosen at run time from what the CPU has), 4 portably (SSE2). A batch whose APIs are
//! all beyond the adhesion range costs only their distances. The carrier's share (the sum of
//! the reactions) is added API by API in index order, as a scalar loop would, so every path —
//! AVX-512, AVX2, portable, and the one-contact path [`scalar`] (used with rolling resistance)
//! — gives the same bits.

use nalgebra::Vector3;
use std::ops::{Add, Sub};

use super::super::bodies::{Bodies, Xyz, PAD};
use super::super::contact::{pair_force, KernelOpts, PairIn, PairLaw};
use crate::physics::lanes::{Fv, Lane, W3};

type V3 = Vector3<f64>;

/// Which implementation runs the batch.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum KernelPath {
    /// 16 lanes (two 512-bit registers per value: two independent chains hide the divider's latency).
    Avx512,
    /// 8 lanes (two 256-bit registers per value).
    Avx2,
    /// Four lanes, SSE2 (any x86-64, and other targets).
    Portable,
    /// One contact at a time (the developer switch `scalar_pairs`).
    Scalar,
}

impl KernelPath {
    /// The fastest path this CPU runs (`portable`: never AVX2).
    pub fn detect(portable: bool) -> Self {
        #[cfg(target_arch = "x86_64")]
        if !portable {
            if std::arch::is_x86_feature_detected!("avx512f") {
                return KernelPath::Avx512;
            }
            if std::arch::is_x86_feature_detected!("avx2") {
                return KernelPath::Avx2;
            }
        }
        let _ = portable;
        KernelPath::Portable
    }
}

/// Per-API state of its carrier contact.
pub struct CarrierApiState {
    /// Tangential history spring ξ [m]; while `held`, the gathered copy holds the active APIs'
    /// (read them through [`CarrierApiState::history`]).
    hist: Xyz,
    /// Surface gap at the last evaluation (∞ beyond range) [m].
    pub gap: Vec<f64>,
    /// APIs that may come within range before the neighbour lists' next rebuild, ascending
    /// (see [`CarrierApiState::set_active`]); `None`: every API.
    active: Option<Vec<u32>>,
    /// The active APIs gathered (carrier at 0), when they are few enough to be worth it.
    gathered: Option<Box<(Bodies, Contacts)>>,
    /// Some API sleeps: the batch always runs gathered (on every path), so that no sleeper's
    /// contact is evaluated or reacts on the carrier.
    sleepers: bool,
    /// The gathered set holds the active APIs' history springs and radii (gathered once, after
    /// the active set last changed): only the batch reads and writes them, so between two
    /// changes of the set (list rebuilds, sleeps, wakes) they need neither a gather nor a scatter
    /// per step; [`CarrierApiState::release`] writes them back before anything else needs them.
    held: bool,
    /// While `held`: each active API's place in the gathered set (k + 1 for `active[k]`), 0 for
    /// every other sphere.
    slot: Vec<u32>,
    /// The gathered positions, velocities and spins equal the full arrays' (true after each
    /// gather; kept true by an integrator that writes both, see [`CarrierApiState::mirror`];
    /// anything else that moves a sphere clears it with [`CarrierApiState::invalidate`]).
    synced: bool,
}

/// Per-API contact state of a gathered set.
pub struct Contacts {
    hist: Xyz,
    gap: Vec<f64>,
    ext: Xyz,
}

/// Below this fraction of APIs active, the batch gathers them first (a gather and a scatter
/// cost about as much as one contact).
const GATHER_BELOW: f64 = 0.5;

impl CarrierApiState {
    pub fn new(n: usize) -> Self {
        let len = n + PAD;
        CarrierApiState {
            hist: Xyz { x: vec![0.0; len], y: vec![0.0; len], z: vec![0.0; len] },
            gap: vec![f64::INFINITY; len],
            active: None,
            gathered: None,
            sleepers: false,
            held: false,
            slot: vec![0; len],
            synced: false,
        }
    }

    /// The gathered positions, velocities and spins may differ from the full arrays now (some
    /// sphere moved other than through [`CarrierApiState::mirror`]): the next batch gathers them.
    pub fn invalidate(&mut self) {
        self.synced = false;
    }

    /// For an integrator that moves the spheres in the full arrays: each active API's place in
    /// the gathered set (0: none) and the gathered set, to write the new positions, velocities
    /// and spins into as well. Then the next batch gathers only the carrier. `None` when the
    /// gathered set is not in step with the full arrays (it is gathered in full then).
    ///
    /// The integrator must write every active API that it moves, and only APIs it moves may
    /// have moved since the last batch: the others (captured or retired, which the listed
    /// integrator does not move) keep the values of the last gather.
    pub fn mirror(&mut self) -> Option<(&[u32], &mut Bodies)> {
        if !(self.held && self.synced) {
            return None;
        }
        self.gathered.as_deref_mut().map(|g| (self.slot.as_slice(), &mut g.0))
    }

    /// The gathered history springs back into `hist` (before the active set changes, or a path
    /// that reads `hist` directly runs).
    fn release(&mut self) {
        self.synced = false;
        if !std::mem::take(&mut self.held) {
            return;
        }
        let (Some(active), Some(g)) = (self.active.as_deref(), self.gathered.as_deref()) else { return };
        let gh = &g.1.hist;
        for (k, &i) in active.iter().enumerate() {
            self.hist.set(i as usize, &gh.get(k + 1));
            self.slot[i as usize] = 0;
        }
    }

    /// Tangential history spring ξ of API i's carrier contact [m].
    pub fn history(&self, i: usize) -> V3 {
        if self.held {
            if let (Some(active), Some(g)) = (self.active.as_deref(), self.gathered.as_deref()) {
                if let Ok(k) = active.binary_search(&(i as u32)) {
                    return g.1.hist.get(k + 1);
                }
            }
        }
        self.hist.get(i)
    }

    /// Set API i's history spring (an API that wakes: not active, so not held).
    pub fn set_history(&mut self, i: usize, h: &V3) {
        self.release();
        self.hist.set(i, h);
    }

    /// Mark the APIs that can reach the carrier's range before the lists are rebuilt: no API
    /// moves by more than `skin_m` relative to the carrier until then, so one farther than
    /// reach + skin now stays out of range, and its contact stays empty (gap ∞, no history).
    ///
    /// Sleeping APIs (`asleep[i]`) are not active either, but keep their gap and history: they
    /// move rigidly with the carrier, and their contact resumes where it stood when they wake.
    #[allow(clippy::needless_range_loop)] // one index into several per-sphere arrays
    ///
    /// Retired APIs (`retired[i]`) never come back within range: never active (their stored
    /// position may lag, see `Engine::position`).
    pub fn set_active(&mut self, b: &Bodies, reach_m: f64, skin_m: f64, asleep: &[bool], retired: &[bool]) {
        self.release();
        let far = reach_m + 1.01 * skin_m + 1e-12;
        let (far2, xc) = (far * far, b.pos.get(0));
        let mut active = self.active.take().unwrap_or_default();
        active.clear();
        self.sleepers = false;
        for i in 1..b.n {
            if asleep[i] {
                self.sleepers = true;
                continue;
            }
            if retired[i] {
                self.gap[i] = f64::INFINITY;
                self.hist.set(i, &V3::zeros());
                continue;
            }
            if (b.pos.get(i) - xc).norm_squared() <= far2 {
                active.push(i as u32);
            } else {
                self.gap[i] = f64::INFINITY;
                self.hist.set(i, &V3::zeros());
            }
        }
        self.active = Some(active);
    }

    /// Every API active (the developer switch `beyond_cutoff`, or before the first list).
    pub fn set_all_active(&mut self) {
        self.release();
        self.active = None;
        self.sleepers = false;
    }

    fn gather_set(&self, n_api: usize) -> Option<&[u32]> {
        self.active.as_deref().filter(|a| self.sleepers || (a.len() as f64) < GATHER_BELOW * n_api as f64)
    }
}

/// What the batch hands back to the step.
#[derive(Debug, Clone, Copy)]
pub struct CarrierApiSum {
    /// Force and torque on the carrier.
    pub f_carrier: V3,
    pub t_carrier: V3,
    /// APIs inside the range, APIs overlapping the carrier.
    pub interactions: u64,
    pub live: u64,
    /// Lanes run through the kernel.
    pub evaluated: u64,
    /// Largest overlap / API radius this step.
    pub max_overlap: f64,
}

impl CarrierApiSum {
    fn empty() -> Self {
        CarrierApiSum {
            f_carrier: V3::zeros(),
            t_carrier: V3::zeros(),
            interactions: 0,
            live: 0,
            evaluated: 0,
            max_overlap: 0.0,
        }
    }
}

/// Inputs of the batch that are not per-API state.
#[derive(Clone, Copy)]
pub struct Batch<'a> {
    pub law: &'a PairLaw,
    pub opts: KernelOpts,
    /// External force per sphere (tests), added before the contacts.
    pub ext: Option<&'a Xyz>,
    /// Developer switch `beyond_cutoff`: evaluate the law for every API, discard it beyond range.
    pub beyond_cutoff: bool,
    /// Gathered batch without external forces: only these APIs need their force base written
    /// (the engine's live list in free flight; every other API's force and torque are zero and
    /// stay so: asleep, retired or captured). `None`: every API's.
    pub base_only: Option<&'a [u32]>,
}

/// Every carrier–API contact: writes each API's force (and torque), returns the carrier's.
pub fn evaluate(path: KernelPath, b: &mut Bodies, st: &mut CarrierApiState, job: Batch) -> CarrierApiSum {
    if (path != KernelPath::Scalar || st.sleepers) && st.gather_set(b.n - 1).is_some() {
        return gathered(path, b, st, job);
    }
    st.release();
    run(path, b, st, job)
}

fn run(path: KernelPath, b: &mut Bodies, st: &mut CarrierApiState, job: Batch) -> CarrierApiSum {
    match path {
        #[cfg(target_arch = "x86_64")]
        // SAFETY: `Avx512` is only chosen when the CPU reports AVX-512F (KernelPath::detect).
        KernelPath::Avx512 => unsafe { lanes_avx512(b, st, job) },
        #[cfg(target_arch = "x86_64")]
        // SAFETY: `Avx2` is only chosen when the CPU reports AVX2 (KernelPath::detect).
        KernelPath::Avx2 => unsafe { lanes_avx2(b, st, job) },
        KernelPath::Scalar => scalar(b, st, job),
        _ => lanes_portable(b, st, job),
    }
}

/// The active APIs only: gathered (in index order, so the carrier's share is summed in the
/// same order), run as a batch, scattered back; the others get their force base and no torque.
fn gathered(path: KernelPath, b: &mut Bodies, st: &mut CarrierApiState, job: Batch) -> CarrierApiSum {
    let n = b.n;
    let mut g = st.gathered.take().unwrap_or_else(|| {
        Box::new((
            Bodies::scratch(n),
            Contacts { hist: Xyz::zeros(n + PAD), gap: vec![0.0; n + PAD], ext: Xyz::zeros(n + PAD) },
        ))
    });
    let active = st.active.as_deref().unwrap_or(&[]);
    let (gb, gc) = &mut *g;
    let m = active.len() + 1;
    let pick = |dst: &mut [f64], src: &[f64]| {
        dst[0] = src[0];
        for (d, &i) in dst[1..m].iter_mut().zip(active) {
            *d = src[i as usize];
        }
    };
    if st.held && st.synced {
        // the integrator has written the active APIs' new state here already (`mirror`)
        for (d, s) in [(&mut gb.pos, &b.pos), (&mut gb.vel, &b.vel), (&mut gb.omega, &b.omega)] {
            d.set(0, &s.get(0));
        }
        // (debug builds) the mirror's contract: every active API as the full arrays have it
        if cfg!(debug_assertions) {
            let bits = |v: V3| v.map(f64::to_bits);
            for (k, &i) in active.iter().enumerate() {
                for (d, s) in [(&gb.pos, &b.pos), (&gb.vel, &b.vel), (&gb.omega, &b.omega)] {
                    assert_eq!(bits(d.get(k + 1)), bits(s.get(i as usize)), "gathered API {i} out of step");
                }
            }
        }
    } else {
        for (d, s) in [(&mut gb.pos, &b.pos), (&mut gb.vel, &b.vel), (&mut gb.omega, &b.omega)] {
            pick(&mut d.x, &s.x);
            pick(&mut d.y, &s.y);
            pick(&mut d.z, &s.z);
        }
    }
    if !st.held {
        // the set is new: its springs and radii, and the padding behind it (held from now on)
        pick(&mut gc.hist.x, &st.hist.x);
        pick(&mut gc.hist.y, &st.hist.y);
        pick(&mut gc.hist.z, &st.hist.z);
        pick(&mut gb.radius, &b.radius);
        gb.park_padding(m);
        for (k, &i) in active.iter().enumerate() {
            st.slot[i as usize] = (k + 1) as u32;
        }
        st.held = true;
    }
    st.synced = true;
    if let Some(e) = job.ext {
        pick(&mut gc.ext.x, &e.x);
        pick(&mut gc.ext.y, &e.y);
        pick(&mut gc.ext.z, &e.z);
    }
    gb.n = m;
    // Everyone's base; the active APIs' contacts are written over it below.
    match job.ext {
        Some(e) => {
            for (f, e) in [(&mut b.force.x, &e.x), (&mut b.force.y, &e.y), (&mut b.force.z, &e.z)] {
                for (f, e) in f[1..n].iter_mut().zip(&e[1..n]) {
                    *f = 0.0 + e;
                }
            }
        }
        None => match job.base_only {
            Some(list) => {
                for &i in list {
                    b.force.set(i as usize, &V3::zeros());
                    if job.opts.rotation {
                        b.torque.set(i as usize, &V3::zeros());
                    }
                }
            }
            None => b.force.fill_zero_from(1, n),
        },
    }
    if job.opts.rotation && (job.base_only.is_none() || job.ext.is_some()) {
        b.torque.fill_zero_from(1, n);
    }
    let mut gst = CarrierApiState {
        hist: std::mem::replace(&mut gc.hist, Xyz::zeros(0)),
        gap: std::mem::take(&mut gc.gap),
        active: None,
        gathered: None,
        sleepers: false,
        held: false,
        slot: Vec::new(),
        synced: false,
    };
    let sum = run(path, gb, &mut gst, Batch { ext: job.ext.map(|_| &gc.ext), ..job });
    let put = |dst: &mut [f64], src: &[f64]| {
        for (&v, &i) in src[1..m].iter().zip(active) {
            dst[i as usize] = v;
        }
    };
    put(&mut b.force.x, &gb.force.x);
    put(&mut b.force.y, &gb.force.y);
    put(&mut b.force.z, &gb.force.z);
    if job.opts.rotation {
        put(&mut b.torque.x, &gb.torque.x);
        put(&mut b.torque.y, &gb.torque.y);
        put(&mut b.torque.z, &gb.torque.z);
    }
    put(&mut st.gap, &gst.gap);
    gc.hist = gst.hist;
    gc.gap = gst.gap;
    st.gathered = Some(g);
    sum
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
unsafe fn lanes_avx512(b: &mut Bodies, st: &mut CarrierApiState, job: Batch) -> CarrierApiSum {
    lanes::<16>(b, st, job)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn lanes_avx2(b: &mut Bodies, st: &mut CarrierApiState, job: Batch) -> CarrierApiSum {
    lanes::<8>(b, st, job)
}

fn lanes_portable(b: &mut Bodies, st: &mut CarrierApiState, job: Batch) -> CarrierApiSum {
    lanes::<4>(b, st, job)
}

#[inline(always)]
fn load3<const N: usize>(q: &Xyz, i: usize) -> W3<Fv<N>> {
    W3::new(Fv::load(&q.x, i), Fv::load(&q.y, i), Fv::load(&q.z, i))
}

#[inline(always)]
fn store3<const N: usize>(q: &mut Xyz, i: usize, v: W3<Fv<N>>) {
    v.x.store(&mut q.x, i);
    v.y.store(&mut q.y, i);
    v.z.store(&mut q.z, i);
}

/// Force base of sphere i: 0 + the external force (exactly what a zeroed accumulator holds).
#[inline(always)]
fn base3<const N: usize>(ext: Option<&Xyz>, i: usize) -> W3<Fv<N>> {
    let z = W3::<Fv<N>>::zero();
    match ext {
        Some(e) => z.add(load3(e, i)),
        None => z,
    }
}

#[inline(always)]
fn lanes<const N: usize>(b: &mut Bodies, st: &mut CarrierApiState, job: Batch) -> CarrierApiSum {
    let law = job.law;
    let reach2 = Fv::<N>::splat(law.reach_m() * law.reach_m());
    let (xc, vc, wc) = (b.pos.get(0), b.vel.get(0), b.omega.get(0));
    let (pc, vcw, wcw) = (W3::<Fv<N>>::splat(xc.into()), W3::splat(vc.into()), W3::splat(wc.into()));
    let splat = Fv::<N>::splat;
    let (rc, r_sum, inf, zero) = (splat(b.radius[0]), splat(law.r_sum_m), splat(f64::INFINITY), splat(0.0));
    let mut sum = CarrierApiSum::empty();
    let mut max_overlap = 0.0_f64;
    let mut i = 1;
    while i < b.n {
        let d = load3(&b.pos, i).sub(pc);
        let r2 = d.norm_squared();
        let in_range = r2.le(reach2);
        let base = base3(job.ext, i);
        if !Fv::any(in_range) && !job.beyond_cutoff {
            store3(&mut b.force, i, base.add(W3::zero()));
            if job.opts.rotation {
                store3(&mut b.torque, i, W3::<Fv<N>>::zero());
            }
            inf.store(&mut st.gap, i);
            store3(&mut st.hist, i, W3::<Fv<N>>::zero());
            i += N;
            continue;
        }
        sum.evaluated += N as u64;
        let r = r2.sqrt();
        let gap_raw = r - r_sum;
        let gap = Fv::select(in_range, gap_raw, inf);
        let touching = gap.lt(zero);
        let ri = Fv::load(&b.radius, i);
        let c = PairIn {
            n: d.over(r),
            gap: if job.beyond_cutoff { gap_raw } else { gap },
            ri,
            rj: rc,
            vi: load3(&b.vel, i),
            vj: vcw,
            wi: load3(&b.omega, i),
            wj: wcw,
        };
        let mut h = W3::select(touching, load3(&st.hist, i), W3::zero());
        let out = pair_force(law, &c, &mut h, job.opts);
        let f = W3::select(in_range, out.f_i, W3::zero());
        store3(&mut b.force, i, base.add(f));
        if job.opts.rotation {
            store3(&mut b.torque, i, W3::<Fv<N>>::zero().add(W3::select(in_range, out.t_i, W3::zero())));
        }
        gap.store(&mut st.gap, i);
        store3(&mut st.hist, i, W3::select(touching, h, W3::zero()));
        let tj = W3::select(in_range, out.t_j, W3::zero());
        // The carrier's share in index order (padding lanes add exact zeros).
        for k in 0..N {
            sum.f_carrier -= V3::new(f.x.0[k], f.y.0[k], f.z.0[k]);
            sum.t_carrier += V3::new(tj.x.0[k], tj.y.0[k], tj.z.0[k]);
        }
        sum.interactions += in_range.count();
        sum.live += touching.count();
        // Largest overlap; over the (common) API radius once at the end: division by a positive
        // constant is monotone, so max(δ)/R is max(δ/R) exactly.
        max_overlap = max_overlap.max(Fv::select(touching, -gap, zero).max_lane());
        i += N;
    }
    if b.n > 1 {
        debug_assert!(b.radius[1..b.n].iter().all(|&r| r == b.radius[1]), "APIs share one radius");
        sum.max_overlap = max_overlap / b.radius[1];
    }
    sum
}

/// One contact at a time, in index order: the reference the batch reproduces, and the path
/// with rolling resistance.
pub fn scalar(b: &mut Bodies, st: &mut CarrierApiState, job: Batch) -> CarrierApiSum {
    st.release();
    let law = job.law;
    let reach2 = law.reach_m() * law.reach_m();
    let (xc, vc, wc, rc) = (b.pos.get(0), b.vel.get(0), b.omega.get(0), b.radius[0]);
    let mut sum = CarrierApiSum::empty();
    for i in 1..b.n {
        let base = job.ext.map_or(V3::zeros(), |e| V3::zeros() + e.get(i));
        if job.opts.rotation {
            b.torque.set(i, &V3::zeros());
        }
        b.force.set(i, &base);
        contact_one(b, st, job, i, reach2, (xc, vc, wc, rc), &mut sum);
    }
    sum
}

/// API i's carrier contact now (an API that has just woken, see `dem::sleep`): its force and
/// torque are added to what API i already holds; the carrier's share is returned.
pub fn one(b: &mut Bodies, st: &mut CarrierApiState, job: Batch, i: usize) -> CarrierApiSum {
    st.release();
    let law = job.law;
    let reach2 = law.reach_m() * law.reach_m();
    let (xc, vc, wc, rc) = (b.pos.get(0), b.vel.get(0), b.omega.get(0), b.radius[0]);
    let mut sum = CarrierApiSum::empty();
    contact_one(b, st, job, i, reach2, (xc, vc, wc, rc), &mut sum);
    sum
}

/// One carrier–API contact, added to API i's force and torque and to the carrier's share.
#[inline(always)]
fn contact_one(
    b: &mut Bodies,
    st: &mut CarrierApiState,
    job: Batch,
    i: usize,
    reach2: f64,
    (xc, vc, wc, rc): (V3, V3, V3, f64),
    sum: &mut CarrierApiSum,
) {
    let law = job.law;
    {
        let d = b.pos.get(i) - xc;
        let r2 = d.norm_squared();
        // `<=` keeps a pair exactly at contact without adhesion (range 0) live.
        if r2 > reach2 {
            st.gap[i] = f64::INFINITY;
            st.hist.set(i, &V3::zeros());
            return;
        }
        sum.interactions += 1;
        sum.evaluated += 1;
        let r = r2.sqrt();
        let gap = r - law.r_sum_m;
        st.gap[i] = gap;
        if gap >= 0.0 {
            st.hist.set(i, &V3::zeros());
        } else {
            sum.live += 1;
            sum.max_overlap = sum.max_overlap.max(-gap / b.radius[i]);
        }
        let c = PairIn {
            n: W3::from_v3(&(d / r)),
            gap,
            ri: b.radius[i],
            rj: rc,
            vi: W3::from_v3(&b.vel.get(i)),
            vj: W3::from_v3(&vc),
            wi: W3::from_v3(&b.omega.get(i)),
            wj: W3::from_v3(&wc),
        };
        let mut h = W3::from_v3(&st.hist.get(i));
        let o = pair_force(law, &c, &mut h, job.opts);
        st.hist.set(i, &h.to_v3());
        let f = o.f_i.to_v3();
        b.force.set(i, &(b.force.get(i) + f));
        sum.f_carrier -= f;
        if job.opts.rotation {
            b.torque.set(i, &(b.torque.get(i) + o.t_i.to_v3()));
            sum.t_carrier += o.t_j.to_v3();
        }
    }
}
