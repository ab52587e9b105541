//! The engine of one impact: the spheres ([`Bodies`]), the neighbour lists, the contact state,
//! and the step that ties the stages together:
//!
//! 1. integration, first half ([`integrator::first_half`]): half kick, drift, staleness;
//! 2. neighbour search ([`neighbors`]), only when a list is stale;
//! 3. forces: carrier–API batch ([`forces::carrier_api`]), API–API list
//!    ([`forces::api_api`]), wall ([`forces::wall`]), all through the one pair kernel
//!    ([`super::contact`]);
//! 4. integration, second half.
//!
//! Each stage's wall time is kept ([`StageTimers`]) beside the work counters. The step loop
//! allocates nothing. The state is private: read it through the accessors.
//!
//! What is skipped when the scene doesn't need it: API–API pairs come from a Verlet list; the
//! wall is tested only for spheres on its candidate list; adhesion is evaluated only inside its
//! cut-off (four carrier–API contacts all beyond it cost their distances only); friction only
//! for μ > 0; no spin arithmetic when nothing can spin (no initial spin, μ = 0, no rolling
//! resistance). Each skip can be switched off with a developer flag ([`DevFlags`]).

use nalgebra::{UnitQuaternion, Vector3};
use std::time::Instant;

use super::agglomerate::{Agglomerate, Reseat};
use super::bodies::{Bodies, Xyz, PAD};
use super::config::{DemError, DevFlags, ImpactConfig, WallKind};
use super::contact::{KernelOpts, PairLaw};
use super::counters::Counters;
use super::forces::api_api::{self, SlotHistory};
use super::forces::carrier_api::{self, Batch, CarrierApiState, KernelPath};
use super::forces::wall::{self, WallFlags, WallJob};
use super::integrator::{self, ListRefs};
use super::neighbors::{ApiPairList, WallList};
use super::scene::{self, Scene};
use super::timers::{lap, StageTimers};
use super::timestep::{self, StepRule};
use crate::physics::adhesion::Bradley;
use crate::physics::mixing;

pub(crate) type V3 = Vector3<f64>;

/// Largest overlap/radius seen, per contact kind.
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct OverlapMaxima {
    /// Carrier–API overlap / API radius.
    pub carrier_api: f64,
    /// API–API overlap / API radius.
    pub api_api: f64,
    /// API–wall overlap / API radius.
    pub api_wall: f64,
    /// Carrier–wall overlap / carrier radius.
    pub carrier_wall: f64,
}

impl OverlapMaxima {
    pub fn max(&self) -> f64 {
        self.carrier_api.max(self.api_api).max(self.api_wall).max(self.carrier_wall)
    }
}

/// The laws of the four contact kinds.
#[derive(Debug, Clone, Copy)]
pub struct Laws {
    pub carrier_api: PairLaw,
    pub api_api: PairLaw,
    pub carrier_wall: PairLaw,
    pub api_wall: PairLaw,
}

impl Laws {
    fn new(cfg: &ImpactConfig) -> Self {
        let p = &cfg.params;
        let (rc, ra) = (p.carrier.radius_m(), p.api.radius_m());
        let adh_ca = (p.adhesion_force_n > 0.0).then(|| Bradley::new(p.adhesion_force_n, p.z0_m));
        let r_ca = mixing::effective_radius(rc, ra);
        let adh_aa = adh_ca
            .filter(|_| p.api_api_adhesion)
            .map(|b| Bradley::same_psi(&b, r_ca, mixing::effective_radius(ra, ra)));
        let api_damping = p.api_contact_damping.unwrap_or(p.damping);
        let aw_damping = if cfg.wall == WallKind::StickyDamping { p.sticky_api_wall_damping } else { api_damping };
        Laws {
            carrier_api: PairLaw::new(&p.api, Some(&p.carrier), &p.wall, api_damping, p.friction, adh_ca),
            api_api: PairLaw::new(&p.api, Some(&p.api), &p.wall, api_damping, p.friction, adh_aa),
            carrier_wall: PairLaw::new(&p.carrier, None, &p.wall, p.damping, p.friction, None),
            api_wall: PairLaw::new(&p.api, None, &p.wall, aw_damping, p.friction, None),
        }
    }
}

/// The full state of one impact simulation.
pub struct Engine {
    bodies: Bodies,
    laws: Laws,
    opts: KernelOpts,
    path: KernelPath,
    wall: WallKind,
    rule: StepRule,
    t: f64,
    v0: V3,
    w0: V3,
    overlap_eq_m: f64,
    orientation0: UnitQuaternion<f64>,
    api_ids: Vec<u32>,
    ext_force: Option<Xyz>,
    carrier_api: CarrierApiState,
    slots: SlotHistory,
    hist_wall: Vec<V3>,
    captured_list: Vec<u32>,
    pairs: ApiPairList,
    wall_list: WallList,
    flags: WallFlags,
    dev: DevFlags,
    pair_marks: Vec<u64>,
    counters: Counters,
    overlaps: OverlapMaxima,
    timers: StageTimers,
    /// The APIs' closing half kick of the last step is still to be applied (it is merged into
    /// the next step's first pass; the accessors add it on the fly).
    pending_kick: bool,
    /// Carrier orientation, body → lab, integrated every step from its spin.
    q: UnitQuaternion<f64>,
    /// Sleeping and retired APIs (the mechanism; `dem::sleep` decides who).
    rest: RestSet,
    /// The step is the free-flight one ([`StepRule::free_dt_s`]).
    free_flight: bool,
    /// The APIs integrated on the listed path (not asleep, retired or captured), and whether it
    /// is stale; the listed path runs in free flight while they are fewer than a quarter.
    live: Vec<u32>,
    live_dirty: bool,
    /// This step runs the listed path.
    listed: bool,
    /// Retired APIs' stored positions are those of this time (they drift force-free: the
    /// accessors add v · (t − this)); `None` while the contiguous path drifts them every step.
    retired_at_s: Option<f64>,
    /// When the last step (or the setup) ended: the run loop's outcome stage is lapped from
    /// here ([`Engine::lap_outcome`]) instead of reading the clock twice itself.
    step_end: Instant,
}

/// Below this share of the APIs live, free flight integrates the live ones by index.
const LIVE_LIST_BELOW: f64 = 0.25;

/// APIs that cost nothing: asleep (moving rigidly with the carrier, no contact work, woken when
/// a contact of theirs changes) or retired (detached for good: drifting, out of every list).
struct RestSet {
    asleep: Vec<bool>,
    /// The sleeping APIs, in the order they fell asleep.
    sleepers: Vec<u32>,
    /// Each sleeper's offset from the carrier's centre and its carrier-contact history spring,
    /// in the carrier's body frame.
    offset_body: Vec<V3>,
    hist_body: Vec<V3>,
    retired: Vec<bool>,
}

impl Engine {
    /// The engine of a fresh impact: the lattice of `cfg` (thinned by `cfg.coverage`).
    pub fn new(cfg: &ImpactConfig) -> Result<Self, DemError> {
        Self::start(cfg, None).map(|(e, _)| e)
    }

    /// The engine of an impact that starts from `start` (re-seated, see
    /// [`super::agglomerate::reseat`]; the report is returned) or, with `None`, from the fresh
    /// lattice of `cfg`.
    pub fn start(cfg: &ImpactConfig, start: Option<&Agglomerate>) -> Result<(Self, Option<Reseat>), DemError> {
        let clock = Instant::now();
        super::validate(cfg)?;
        let p = &cfg.params;
        let (sc, reseat): (Scene, Option<Reseat>) = match start {
            None => (scene::build(cfg, cfg.api_count.unwrap_or(p.api_count) as usize)?, None),
            Some(a) => {
                let (sc, r) = scene::build_from(cfg, a)?;
                (sc, Some(r))
            }
        };
        let n = sc.pos.len();
        let laws = Laws::new(cfg);
        let rule = timestep::time_step(
            cfg,
            &laws.carrier_api,
            &laws.api_api,
            &laws.carrier_wall,
            &laws.api_wall,
            n - 1,
            sc.overlap_eq_m,
        );
        let bodies = Bodies::new(
            &sc,
            (p.carrier.radius_m(), p.carrier.mass_kg, p.carrier.inertia_kg_m2()),
            (p.api.radius_m(), p.api.mass_kg, p.api.inertia_kg_m2()),
        );
        let mu_roll = cfg.settings.rolling_resistance;
        let dev = cfg.settings.dev;
        let rotation = dev.always_spin || sc.w0.norm() > 0.0 || p.friction > 0.0 || mu_roll > 0.0;
        let path = if dev.scalar_pairs { KernelPath::Scalar } else { KernelPath::detect(dev.no_avx2) };
        let skin = cfg.settings.neighbor_skin_m;
        let mut e = Engine {
            bodies,
            laws,
            opts: KernelOpts { dt_s: rule.dt_s, rotation, mu_roll },
            path,
            wall: cfg.wall,
            rule,
            t: 0.0,
            v0: sc.v0,
            w0: sc.w0,
            overlap_eq_m: sc.overlap_eq_m,
            orientation0: sc.orientation,
            api_ids: sc.api_ids,
            ext_force: None,
            carrier_api: CarrierApiState::new(n),
            slots: SlotHistory::new(n),
            hist_wall: vec![V3::zeros(); n],
            captured_list: Vec::new(),
            pairs: ApiPairList::new(n, skin),
            wall_list: WallList::new(n, skin),
            flags: WallFlags::default(),
            dev,
            pair_marks: Vec::new(),
            counters: Counters::default(),
            overlaps: OverlapMaxima::default(),
            timers: StageTimers::default(),
            pending_kick: false,
            q: sc.orientation,
            rest: RestSet {
                asleep: vec![false; n + PAD],
                sleepers: Vec::new(),
                offset_body: vec![V3::zeros(); n],
                hist_body: vec![V3::zeros(); n],
                retired: vec![false; n + PAD],
            },
            free_flight: false,
            live: Vec::new(),
            live_dirty: true,
            listed: false,
            retired_at_s: None,
            step_end: clock,
        };
        e.build_pairs();
        if reseat.is_none() {
            e.check_monolayer()?;
        }
        e.build_wall_list();
        e.compute_forces(&mut Instant::now());
        e.step_end = Instant::now();
        e.timers = StageTimers { setup_s: e.step_end.duration_since(clock).as_secs_f64(), ..StageTimers::default() };
        Ok((e, reseat))
    }

    /// At t = 0 nothing may interact but carrier–API: a lattice too dense for a monolayer would
    /// start with APIs pushing or pulling each other. (A re-impact may start with adhesive
    /// API–API contacts: APIs that rolled together, settled by the re-seating.)
    fn check_monolayer(&self) -> Result<(), DemError> {
        let aa = &self.laws.api_api;
        let reach = aa.reach_m();
        for &(i, j) in &self.pairs.pairs {
            let d = (self.bodies.pos.get(i as usize) - self.bodies.pos.get(j as usize)).norm();
            if d < reach {
                return Err(DemError::Config(format!(
                    "{} APIs do not fit as a monolayer: two start {:.3e} m apart (surface gap {:.3e} m, within the {:.3e} m interaction range)",
                    self.api_count(),
                    d,
                    d - aa.r_sum_m,
                    aa.range_gap_m
                )));
            }
        }
        Ok(())
    }

    fn build_pairs(&mut self) {
        self.counters.neighbor_rebuilds += 1;
        self.pairs.build(&self.bodies, &self.laws.api_api, self.opts.dt_s, &self.rest.retired);
        if self.dev.all_api_pairs && self.bodies.n >= 3 {
            self.pairs.append_all_other_pairs(self.bodies.n, &mut self.pair_marks);
        }
        self.refresh_active();
    }

    /// The carrier–API batch's active set (after a list rebuild, a sleep or a wake).
    fn refresh_active(&mut self) {
        if self.dev.beyond_cutoff {
            self.carrier_api.set_all_active();
        } else {
            let reach = self.laws.carrier_api.reach_m();
            let r = &self.rest;
            self.carrier_api.set_active(&self.bodies, reach, self.pairs.skin_m, &r.asleep, &r.retired);
        }
    }

    fn build_wall_list(&mut self) {
        self.counters.wall_list_rebuilds += 1;
        self.wall_list.build(&self.bodies, self.dev.all_wall, &self.rest.retired);
    }

    /// All forces and torques at the current positions and (half-step) velocities. `clock` is
    /// the step's stage clock (the sub-stages' laps are added to `forces_s` here, so that the
    /// step needs no clock reading of its own at the start of this stage).
    fn compute_forces(&mut self, clock: &mut Instant) {
        let n = self.bodies.n;
        let job = Batch {
            law: &self.laws.carrier_api,
            opts: self.opts,
            ext: self.ext_force.as_ref(),
            beyond_cutoff: self.dev.beyond_cutoff,
            base_only: self.listed.then_some(self.live.as_slice()),
        };
        let ca = carrier_api::evaluate(self.path, &mut self.bodies, &mut self.carrier_api, job);
        let b = &mut self.bodies;
        let ext0 = self.ext_force.as_ref().map_or(V3::zeros(), |e| e.get(0));
        b.force.set(0, &(V3::zeros() + ext0 + ca.f_carrier));
        if self.opts.rotation {
            b.torque.set(0, &(V3::zeros() + ca.t_carrier));
        }
        let mut flags = WallFlags {
            carrier_near_captured: self.captured_list.iter().any(|&i| self.carrier_api.gap[i as usize].is_finite()),
            ..WallFlags::default()
        };
        self.overlaps.carrier_api = self.overlaps.carrier_api.max(ca.max_overlap);
        self.counters.carrier_api_tests += (n - 1) as u64;
        self.counters.carrier_api_interactions += ca.interactions;
        self.counters.carrier_api_evaluated += ca.evaluated;
        let s = lap(clock);
        self.timers.carrier_api_s += s;
        self.timers.forces_s += s;

        let aa = api_api::evaluate(b, &self.pairs.pairs, &mut self.slots, &self.laws.api_api, self.opts);
        self.overlaps.api_api = self.overlaps.api_api.max(aa.max_overlap);
        self.counters.api_api_pair_tests += self.pairs.pairs.len() as u64;
        self.counters.api_api_interactions += aa.interactions;
        self.counters.history_slot_overflows = self.slots.overflows;
        let s = lap(clock);
        self.timers.api_api_s += s;
        self.timers.forces_s += s;

        let job = WallJob {
            carrier: &self.laws.carrier_wall,
            api: &self.laws.api_wall,
            kind: self.wall,
            ca_range_gap_m: self.laws.carrier_api.range_gap_m,
            opts: self.opts,
        };
        let cands = &self.wall_list.candidates;
        let wl = wall::evaluate(
            b,
            cands,
            &mut self.hist_wall,
            &self.carrier_api.gap,
            &mut self.captured_list,
            &job,
            &mut flags,
        );
        self.overlaps.api_wall = self.overlaps.api_wall.max(wl.max_overlap_api);
        self.overlaps.carrier_wall = self.overlaps.carrier_wall.max(wl.max_overlap_carrier);
        self.counters.wall_tests += cands.len() as u64;
        self.counters.captured += wl.captured;
        if wl.captured > 0 {
            self.live_dirty = true;
        }
        let s = lap(clock);
        self.timers.wall_s += s;
        self.timers.forces_s += s;

        let live = ca.live + aa.live + wl.live;
        self.counters.contact_steps += live;
        self.counters.max_live_contacts = self.counters.max_live_contacts.max(live);
        self.flags = flags;
    }

    /// One velocity-Verlet step.
    pub fn step(&mut self) {
        if self.free_flight && self.flags.carrier_on_wall {
            // back on the wall: the impact step, and everyone awake
            self.close_pending();
            self.opts.dt_s = self.rule.dt_s;
            self.free_flight = false;
            self.wake_all();
        }
        let mut clock = Instant::now();
        let w_before = self.bodies.omega.get(0);
        let (dt, rotation) = (self.opts.dt_s, self.opts.rotation);
        if self.live_dirty {
            self.live.clear();
            let (b, r) = (&self.bodies, &self.rest);
            self.live.extend((1..b.n).filter(|&i| !r.asleep[i] && !r.retired[i] && !b.captured[i]).map(|i| i as u32));
            self.live_dirty = false;
            // a capture, retirement or sleep since the last batch may have moved an active API
            self.carrier_api.invalidate();
        }
        let listed = self.free_flight && (self.live.len() as f64) < LIVE_LIST_BELOW * (self.bodies.n - 1) as f64;
        self.listed = listed;
        if listed {
            self.retired_at_s.get_or_insert(self.t);
        } else {
            // the contiguous path drifts the retired APIs again: from where they are now
            self.sync_retired();
        }
        let refs = ListRefs {
            ref_rel: &self.pairs.ref_rel,
            skin_m: self.pairs.skin_m,
            z_ref: &self.wall_list.z_ref,
            margin_m: self.wall_list.margin_m,
        };
        let stale = if listed {
            let (live, also) = (&self.live, &self.rest.sleepers);
            // the listed APIs' new state also into the batch's gathered set, saving its gather
            let mirror = self.carrier_api.mirror();
            integrator::first_half_live(&mut self.bodies, dt, rotation, self.pending_kick, &refs, live, also, mirror)
        } else {
            self.carrier_api.invalidate();
            integrator::first_half(self.path, &mut self.bodies, dt, rotation, self.pending_kick, &refs)
        };
        self.timers.integration_s += lap(&mut clock);
        // Stage clock readings cost ~40 ns each on this kind of VM (vdso clock_gettime), a few
        // per cent of a late free-flight step: a stage that did nothing is not lapped (its few
        // ns go to the next stage).
        if stale.pairs || stale.wall {
            if stale.pairs {
                self.build_pairs();
            }
            if stale.wall {
                self.build_wall_list();
            }
            self.timers.neighbor_s += lap(&mut clock);
        }
        self.compute_forces(&mut clock);
        if !self.rest.sleepers.is_empty() {
            self.wake_touched();
            self.timers.forces_s += lap(&mut clock);
        }
        integrator::close_carrier(&mut self.bodies, dt, rotation);
        self.pending_kick = true;
        // Mid-step carrier spin (exact for a constant spin; the carrier's spin changes only at
        // wall contacts and through its APIs, slowly on the scale of one step).
        self.q = UnitQuaternion::from_scaled_axis((w_before + self.bodies.omega.get(0)) * (0.5 * dt)) * self.q;
        if !self.rest.sleepers.is_empty() {
            self.move_sleepers();
        }
        self.timers.integration_s += lap(&mut clock);
        self.step_end = clock;
        self.t += dt;
        self.counters.steps += 1;
        if self.free_flight {
            self.counters.free_flight_steps += 1;
        }
        if rotation {
            self.counters.spin_steps += 1;
        }
    }

    /// Switch to the free-flight step (`dem::run` calls it at t_off; a no-op when the rule
    /// gives the same step). The pending half kick is closed with the old step first.
    pub(crate) fn enter_free_flight(&mut self) {
        if !self.free_flight && self.rule.free_dt_s > self.opts.dt_s {
            self.close_pending();
            self.opts.dt_s = self.rule.free_dt_s;
            self.free_flight = true;
        }
    }

    /// Verlet skin of the API–API list now [m].
    pub fn neighbor_skin_m(&self) -> f64 {
        self.pairs.skin_m
    }

    /// Carrier orientation now, body → lab.
    pub fn orientation(&self) -> UnitQuaternion<f64> {
        self.q
    }

    pub fn is_asleep(&self, i: usize) -> bool {
        self.rest.asleep[i]
    }
    pub fn is_retired(&self, i: usize) -> bool {
        self.rest.retired[i]
    }

    /// Put API i to sleep: from now on it moves rigidly with the carrier (position, velocity and
    /// spin from the carrier's), costs no contact work, and exerts no force on the carrier. Its
    /// carrier-contact spring is kept in the body frame; `dem::sleep` decides who sleeps.
    pub(crate) fn sleep_api(&mut self, i: usize) {
        debug_assert!(i > 0 && !self.rest.asleep[i] && !self.bodies.captured[i]);
        let rel = self.bodies.pos.get(i) - self.bodies.pos.get(0);
        let qi = self.q.inverse();
        self.rest.offset_body[i] = qi * rel;
        self.rest.hist_body[i] = qi * self.carrier_api.history(i);
        self.rest.asleep[i] = true;
        self.rest.sleepers.push(i as u32);
        self.counters.sleeps += 1;
        self.live_dirty = true;
        self.set_rigid(i, &rel);
    }

    /// Sleepers done: rebuild the carrier–API batch's active set once, and give the carrier
    /// the sleepers' inertia.
    pub(crate) fn sleepers_changed(&mut self) {
        self.refresh_active();
        self.carry_sleepers();
    }

    /// The carrier carries its sleepers rigidly: it moves and turns as one body with them, so
    /// its mass and moment of inertia include theirs — m_c + Σ m_s and I_c + Σ (I_s + ⅔ m_s r_s²),
    /// the isotropic part of the sleepers' inertia tensor about the carrier's centre (exact for
    /// a uniform shell). Without it, an awake API's torque would turn the carrier and its
    /// sleepers as if the sleepers had no inertia (a small effect at the impacts measured: it is
    /// there for momentum's sake, docs/dem.md).
    fn carry_sleepers(&mut self) {
        let b = &mut self.bodies;
        let (mut m, mut i) = (b.mass[0], b.inertia[0]);
        for &k in &self.rest.sleepers {
            let s = k as usize;
            m += b.mass[s];
            i += b.inertia[s] + 2.0 / 3.0 * b.mass[s] * self.rest.offset_body[s].norm_squared();
        }
        b.inv_mass[0] = 1.0 / m;
        b.inv_inertia[0] = 1.0 / i;
    }

    /// Retire API i (detached for good, checked by `dem::sleep`): out of the neighbour and wall
    /// lists from their next rebuild on; it drifts force-free as before.
    pub(crate) fn retire_api(&mut self, i: usize) {
        if !self.rest.retired[i] {
            self.rest.retired[i] = true;
            self.counters.retired += 1;
            self.live_dirty = true;
            // force-free from now on (it is in no list): nothing left over for a later kick
            self.bodies.force.set(i, &V3::zeros());
            self.bodies.torque.set(i, &V3::zeros());
            // While the retired drift lazily from `retired_at_s` (t0), one retired now must be
            // stored where it was at t0 on its straight path, so that `position` (stored +
            // v (t − t0)) puts it where it is: stored as now, it was shown v (t_now − t0) ahead
            // of itself, a phantom the carrier could fly through (counted attached there).
            if let Some(t0) = self.retired_at_s {
                let x = self.bodies.pos.get(i) - self.bodies.vel.get(i) * (self.t - t0);
                self.bodies.pos.set(i, &x);
            }
        }
    }

    /// Mark the APIs that are on the current API–API list (`listed`) and those within
    /// interaction range of an awake API now (`near_awake`).
    pub(crate) fn pair_marks(&self, listed: &mut [bool], near_awake: &mut [bool]) {
        let reach2 = self.laws.api_api.reach_m().powi(2);
        let b = &self.bodies;
        for &(i, j) in &self.pairs.pairs {
            let (iu, ju) = (i as usize, j as usize);
            listed[iu] = true;
            listed[ju] = true;
            if (b.pos.get(iu) - b.pos.get(ju)).norm_squared() <= reach2 {
                if !self.rest.asleep[ju] {
                    near_awake[iu] = true;
                }
                if !self.rest.asleep[iu] {
                    near_awake[ju] = true;
                }
            }
        }
    }

    /// API i may touch the wall before the wall list's next rebuild.
    pub(crate) fn near_wall(&self, i: usize) -> bool {
        self.bodies.pos.z[i] - self.bodies.radius[i] < self.wall_list.margin_m
    }

    /// Position, velocity and spin of the carrier's rigid motion at offset `rel`; no force.
    fn set_rigid(&mut self, i: usize, rel: &V3) {
        let b = &mut self.bodies;
        let (xc, vc, wc) = (b.pos.get(0), b.vel.get(0), b.omega.get(0));
        b.pos.set(i, &(xc + rel));
        b.vel.set(i, &(vc + wc.cross(rel)));
        b.omega.set(i, &wc);
        b.force.set(i, &V3::zeros());
        b.torque.set(i, &V3::zeros());
    }

    /// Every sleeper to the carrier's rigid motion (end of a step).
    fn move_sleepers(&mut self) {
        let rot = self.q.to_rotation_matrix();
        for k in 0..self.rest.sleepers.len() {
            let i = self.rest.sleepers[k] as usize;
            let rel = rot * self.rest.offset_body[i];
            self.set_rigid(i, &rel);
        }
        self.counters.sleeping_api_steps += self.rest.sleepers.len() as u64;
    }

    /// Wake API i: its carrier-contact spring back in the lab frame; it moves with the carrier's
    /// rigid motion, from which its own dynamics resume.
    fn wake_api(&mut self, i: usize) {
        self.rest.asleep[i] = false;
        if let Some(k) = self.rest.sleepers.iter().position(|&s| s as usize == i) {
            self.rest.sleepers.remove(k);
        }
        self.carrier_api.set_history(i, &(self.q * self.rest.hist_body[i]));
        self.counters.wakes += 1;
        self.live_dirty = true;
    }

    fn wake_all(&mut self) {
        if self.rest.sleepers.is_empty() {
            return;
        }
        for i in std::mem::take(&mut self.rest.sleepers) {
            self.rest.sleepers.push(i);
            self.wake_api(i as usize);
        }
        self.refresh_active();
        self.carry_sleepers();
    }

    /// After the forces of a step: a sleeper that an awake API has come within interaction range
    /// of, or that touches the wall, wakes — and with it, the sleepers within range of it (an
    /// island wakes whole). A woken API's carrier contact is evaluated at once, so that this
    /// step's forces hold it.
    fn wake_touched(&mut self) {
        // Detached APIs on the wall do not concern the sleepers (one that flies into a sleeper
        // wakes it through the pair test below); the carrier or an attached API on it does.
        if self.flags.carrier_on_wall || self.flags.attached_api_on_wall {
            let woken: Vec<u32> = self.rest.sleepers.clone();
            self.wake_all();
            self.add_carrier_contacts(&woken);
            return;
        }
        let reach2 = self.laws.api_api.reach_m().powi(2);
        let mut woken: Vec<u32> = Vec::new();
        loop {
            let mut changed = false;
            for k in 0..self.pairs.pairs.len() {
                let (i, j) = self.pairs.pairs[k];
                let (iu, ju) = (i as usize, j as usize);
                if self.rest.asleep[iu] == self.rest.asleep[ju] {
                    continue;
                }
                let b = &self.bodies;
                if (b.pos.get(iu) - b.pos.get(ju)).norm_squared() <= reach2 {
                    let s = if self.rest.asleep[iu] { iu } else { ju };
                    self.wake_api(s);
                    woken.push(s as u32);
                    changed = true;
                }
            }
            if !changed {
                break;
            }
        }
        if !woken.is_empty() {
            self.refresh_active();
            self.carry_sleepers();
            self.add_carrier_contacts(&woken);
        }
    }

    /// The carrier contacts of APIs just woken, added to this step's forces.
    fn add_carrier_contacts(&mut self, woken: &[u32]) {
        let job =
            Batch { law: &self.laws.carrier_api, opts: self.opts, ext: None, beyond_cutoff: false, base_only: None };
        for &i in woken {
            let s = carrier_api::one(&mut self.bodies, &mut self.carrier_api, job, i as usize);
            let b = &mut self.bodies;
            b.force.set(0, &(b.force.get(0) + s.f_carrier));
            if self.opts.rotation {
                b.torque.set(0, &(b.torque.get(0) + s.t_carrier));
            }
        }
    }

    /// Add wall time spent reading the outcome (the caller's stage).
    pub(crate) fn add_outcome_time(&mut self, s: f64) {
        self.timers.outcome_s += s;
    }

    /// Book the wall time since the last step ended (or the last call) to the outcome stage: the
    /// run loop's readings and checks between two steps, one clock reading per step.
    pub(crate) fn lap_outcome(&mut self) {
        self.timers.outcome_s += lap(&mut self.step_end);
    }

    /// Apply a constant external force on sphere i from now on (tests: pull-off).
    pub fn set_external_force(&mut self, i: usize, f: V3) {
        let len = self.bodies.n + PAD;
        self.ext_force.get_or_insert_with(|| Xyz::zeros(len)).set(i, &f);
    }

    /// Set the velocity and spin of sphere i (tests: a prescribed motion; the forces of the
    /// next step see it).
    pub fn set_motion(&mut self, i: usize, velocity_m_s: V3, spin_rad_s: V3) {
        self.close_pending();
        self.carrier_api.invalidate();
        self.bodies.vel.set(i, &velocity_m_s);
        self.bodies.omega.set(i, &spin_rad_s);
    }

    /// Apply the APIs' pending closing half kick now.
    /// Bring the retired APIs' stored positions to now (they drift force-free).
    fn sync_retired(&mut self) {
        if let Some(t0) = self.retired_at_s.take() {
            let (b, dt) = (&mut self.bodies, self.t - t0);
            for i in (1..b.n).filter(|&i| self.rest.retired[i]) {
                let x = b.pos.get(i) + b.vel.get(i) * dt;
                b.pos.set(i, &x);
            }
        }
    }

    fn close_pending(&mut self) {
        if self.pending_kick {
            self.carrier_api.invalidate();
            integrator::close_apis(&mut self.bodies, self.opts.dt_s, self.opts.rotation);
            self.pending_kick = false;
        }
    }

    /// `q` of sphere i after the closing half kick with `a` (force or torque) and `inv`.
    fn closed(&self, i: usize, q: &Xyz, a: &Xyz, inv: &[f64]) -> V3 {
        let v = q.get(i);
        if self.pending_kick && i > 0 {
            v + a.get(i) * (inv[i] * (0.5 * self.opts.dt_s))
        } else {
            v
        }
    }

    /// Spheres: 1 carrier + the APIs.
    pub fn sphere_count(&self) -> usize {
        self.bodies.n
    }
    pub fn api_count(&self) -> usize {
        self.bodies.n - 1
    }
    pub fn position(&self, i: usize) -> V3 {
        match self.retired_at_s {
            Some(t0) if self.rest.retired[i] => self.bodies.pos.get(i) + self.bodies.vel.get(i) * (self.t - t0),
            _ => self.bodies.pos.get(i),
        }
    }
    pub fn velocity(&self, i: usize) -> V3 {
        let b = &self.bodies;
        self.closed(i, &b.vel, &b.force, &b.inv_mass)
    }
    pub fn spin(&self, i: usize) -> V3 {
        let b = &self.bodies;
        if self.opts.rotation {
            self.closed(i, &b.omega, &b.torque, &b.inv_inertia)
        } else {
            b.omega.get(i)
        }
    }
    pub fn radius(&self, i: usize) -> f64 {
        self.bodies.radius[i]
    }
    pub fn mass(&self, i: usize) -> f64 {
        self.bodies.mass[i]
    }
    pub fn inertia(&self, i: usize) -> f64 {
        self.bodies.inertia[i]
    }
    pub fn is_captured(&self, i: usize) -> bool {
        self.bodies.captured[i]
    }
    /// API i started on the half facing the wall.
    pub fn is_south(&self, i: usize) -> bool {
        self.bodies.south[i]
    }
    /// Index of API i (at i − 1) in the full lattice of its first impact.
    pub fn api_ids(&self) -> &[u32] {
        &self.api_ids
    }
    /// Carrier body frame → lab frame at t = 0.
    pub fn orientation0(&self) -> UnitQuaternion<f64> {
        self.orientation0
    }
    /// Surface gap of API i to the carrier at the last force evaluation (∞ beyond range).
    pub fn carrier_api_gap(&self, i: usize) -> f64 {
        self.carrier_api.gap[i]
    }
    /// Tangential history spring ξ of API i's contact with the carrier [m].
    pub fn carrier_api_history(&self, i: usize) -> V3 {
        self.carrier_api.history(i)
    }
    /// Adhesion cut-off gap of the carrier–API pair (0 without adhesion).
    pub fn ca_range_gap(&self) -> f64 {
        self.laws.carrier_api.range_gap_m
    }
    pub fn laws(&self) -> &Laws {
        &self.laws
    }
    pub fn wall_kind(&self) -> WallKind {
        self.wall
    }
    pub fn time_s(&self) -> f64 {
        self.t
    }
    pub fn dt_s(&self) -> f64 {
        self.opts.dt_s
    }
    pub fn step_rule(&self) -> &StepRule {
        &self.rule
    }
    /// Impact velocity and spin of the agglomerate.
    pub fn initial_motion(&self) -> (V3, V3) {
        (self.v0, self.w0)
    }
    /// Carrier–API equilibrium overlap of Eq. 12 [m].
    pub fn overlap_eq_m(&self) -> f64 {
        self.overlap_eq_m
    }
    pub fn flags(&self) -> WallFlags {
        self.flags
    }
    pub fn counters(&self) -> &Counters {
        &self.counters
    }
    pub fn overlaps(&self) -> OverlapMaxima {
        self.overlaps
    }
    pub fn timers(&self) -> StageTimers {
        self.timers
    }
    pub fn dev_flags(&self) -> DevFlags {
        self.dev
    }
    /// The implementation running the carrier–API contacts.
    pub fn kernel_path(&self) -> KernelPath {
        self.path
    }
    /// True when every position, velocity, spin and force is finite.
    pub fn all_finite(&self) -> bool {
        self.bodies.all_finite()
    }

    /// Kinetic energy, translation + rotation [J].
    pub fn kinetic_energy(&self) -> f64 {
        let b = &self.bodies;
        (0..b.n)
            .filter(|&i| !b.captured[i])
            .map(|i| {
                0.5 * b.mass[i] * self.velocity(i).norm_squared() + 0.5 * b.inertia[i] * self.spin(i).norm_squared()
            })
            .sum()
    }

    /// Stored energy: Hertz, adhesion potential (−work to the cut-off) and the history springs [J].
    pub fn potential_energy(&self) -> f64 {
        let b = &self.bodies;
        let pair_e = |law: &PairLaw, gap: f64, hist: &V3| -> f64 {
            let mut u = 0.0;
            if let Some(a) = &law.adhesion {
                u -= a.work_to_cutoff(gap);
            }
            if gap < 0.0 {
                u += law.normal.energy(-gap) + law.tangential.energy(hist, -gap);
            }
            u
        };
        let (ca, aa) = (&self.laws.carrier_api, &self.laws.api_api);
        let mut e = 0.0;
        for i in 1..b.n {
            let gap = (self.position(i) - b.pos.get(0)).norm() - ca.r_sum_m;
            if gap < ca.range_gap_m {
                e += pair_e(ca, gap, &self.carrier_api.history(i));
            }
        }
        for &(i, j) in &self.pairs.pairs {
            let (iu, ju) = (i as usize, j as usize);
            let gap = (b.pos.get(iu) - b.pos.get(ju)).norm() - aa.r_sum_m;
            if gap < aa.range_gap_m {
                e += pair_e(aa, gap, &self.slots.get(iu, j).to_v3());
            }
        }
        for i in 0..b.n {
            let gap = self.position(i).z - b.radius[i];
            if gap < 0.0 && !b.captured[i] {
                let law = if i == 0 { &self.laws.carrier_wall } else { &self.laws.api_wall };
                e += pair_e(law, gap, &self.hist_wall[i]);
            }
        }
        e
    }

    pub fn total_energy(&self) -> f64 {
        self.kinetic_energy() + self.potential_energy()
    }

    /// The t_off test (docs/dem.md): the carrier moves away from the wall (or never approached
    /// it), is off it, no API within its adhesion range touches the wall, and it is clear of
    /// every captured API.
    pub fn impact_over(&self) -> bool {
        self.bodies.vel.z[0] >= 0.0
            && !self.flags.carrier_on_wall
            && !self.flags.attached_api_on_wall
            && !self.flags.carrier_near_captured
    }
}
