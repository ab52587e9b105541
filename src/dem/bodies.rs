//! The spheres' state as structure of arrays: sphere 0 is the carrier, 1..=N the APIs.
//!
//! One array per component (x, y, z of position, velocity, spin, force and torque), so that
//! the carrier–API batch and the integrator read consecutive memory. Every array has [`PAD`]
//! slots beyond the last sphere: a batch of lanes may run past it (the padding lies far away
//! and is never integrated).

use nalgebra::Vector3;

use super::scene::Scene;

type V3 = Vector3<f64>;

/// Slots after the last sphere (≥ lanes − 1 of the widest batch).
pub const PAD: usize = 16;
/// Where padding spheres sit: beyond any interaction range, finite when squared.
const FAR_M: f64 = 1e30;

/// Three components of one per-sphere vector quantity.
#[derive(Debug, Clone)]
pub struct Xyz {
    pub x: Vec<f64>,
    pub y: Vec<f64>,
    pub z: Vec<f64>,
}

impl Xyz {
    /// `len` zero vectors.
    pub fn zeros(len: usize) -> Self {
        Xyz::filled(len, 0.0)
    }
    fn filled(len: usize, v: f64) -> Self {
        Xyz { x: vec![v; len], y: vec![v; len], z: vec![v; len] }
    }
    fn from_vecs(vs: &[V3], pad_value: f64) -> Self {
        let mut s = Xyz::filled(vs.len() + PAD, pad_value);
        for (i, v) in vs.iter().enumerate() {
            s.set(i, v);
        }
        s
    }
    #[inline(always)]
    pub fn get(&self, i: usize) -> V3 {
        V3::new(self.x[i], self.y[i], self.z[i])
    }
    #[inline(always)]
    pub fn set(&mut self, i: usize, v: &V3) {
        self.x[i] = v.x;
        self.y[i] = v.y;
        self.z[i] = v.z;
    }
    /// Zero the vectors `from..to`.
    pub fn fill_zero_from(&mut self, from: usize, to: usize) {
        self.x[from..to].fill(0.0);
        self.y[from..to].fill(0.0);
        self.z[from..to].fill(0.0);
    }
}

/// Per-sphere state and constants.
#[derive(Debug, Clone)]
pub struct Bodies {
    /// Spheres (carrier + APIs), without the padding.
    pub n: usize,
    pub pos: Xyz,
    pub vel: Xyz,
    pub omega: Xyz,
    pub force: Xyz,
    pub torque: Xyz,
    pub radius: Vec<f64>,
    pub mass: Vec<f64>,
    pub inertia: Vec<f64>,
    /// 1/m, 0 for a captured API (the integrator leaves it where it is).
    pub inv_mass: Vec<f64>,
    pub inv_inertia: Vec<f64>,
    pub captured: Vec<bool>,
    /// Initially on the half facing the wall.
    pub south: Vec<bool>,
}

impl Bodies {
    /// The scene's spheres: carrier of radius/mass/inertia `carrier`, APIs of `api`.
    pub fn new(sc: &Scene, carrier: (f64, f64, f64), api: (f64, f64, f64)) -> Self {
        let n = sc.pos.len();
        let len = n + PAD;
        let per = |c: f64, a: f64| {
            let mut v = vec![a; len];
            v[0] = c;
            v
        };
        let radius = per(carrier.0, api.0);
        let mass = per(carrier.1, api.1);
        let inertia = per(carrier.2, api.2);
        let inv_mass = mass.iter().map(|m| 1.0 / m).collect();
        let inv_inertia = inertia.iter().map(|i| 1.0 / i).collect();
        Bodies {
            n,
            pos: Xyz::from_vecs(&sc.pos, FAR_M),
            vel: Xyz::from_vecs(&sc.vel, 0.0),
            omega: Xyz::from_vecs(&sc.omega, 0.0),
            force: Xyz::filled(len, 0.0),
            torque: Xyz::filled(len, 0.0),
            radius,
            mass,
            inertia,
            inv_mass,
            inv_inertia,
            captured: vec![false; len],
            south: sc.south.clone(),
        }
    }

    /// Room for `len` spheres plus padding, all at rest far away (a scratch set).
    pub fn scratch(len: usize) -> Self {
        let l = len + PAD;
        Bodies {
            n: 0,
            pos: Xyz::filled(l, FAR_M),
            vel: Xyz::zeros(l),
            omega: Xyz::zeros(l),
            force: Xyz::zeros(l),
            torque: Xyz::zeros(l),
            radius: vec![0.0; l],
            mass: vec![0.0; l],
            inertia: vec![0.0; l],
            inv_mass: vec![0.0; l],
            inv_inertia: vec![0.0; l],
            captured: vec![false; l],
            south: vec![false; l],
        }
    }

    /// Park slots `from..from + PAD` far away (after a scratch set has shrunk).
    pub fn park_padding(&mut self, from: usize) {
        for k in from..from + PAD {
            self.pos.set(k, &V3::repeat(FAR_M));
        }
    }

    /// Fix API i where it is (sticky wall capture).
    pub fn capture(&mut self, i: usize) {
        self.captured[i] = true;
        self.vel.set(i, &V3::zeros());
        self.omega.set(i, &V3::zeros());
        self.inv_mass[i] = 0.0;
        self.inv_inertia[i] = 0.0;
    }

    /// True when every position, velocity, spin, force and torque is finite.
    pub fn all_finite(&self) -> bool {
        let n = self.n;
        [&self.pos, &self.vel, &self.omega, &self.force, &self.torque]
            .iter()
            .all(|q| q.x[..n].iter().chain(&q.y[..n]).chain(&q.z[..n]).all(|v| v.is_finite()))
    }
}
