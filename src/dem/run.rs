//! The run loop of one impact: step the [`Engine`] from contact to the reading, take the
//! readings, and assemble the [`Outcome`]; the entry points [`simulate`],
//! [`simulate_agglomerate`] and [`simulate_with_dump`].

use std::time::Instant;

use super::agglomerate::{Agglomerate, Reseat};
use super::config::{DemError, DemSettings, ImpactConfig, SettledRule};
use super::counters::Counters;
use super::engine::Engine;
use super::outcome::{self, Outcome, Reading};
use super::sleep;
use super::timers::StageTimers;
use serde::{Deserialize, Serialize};

/// Positions at one moment, for `--dump` (a picture of the impact like the paper's Fig. 2).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Snapshot {
    pub time_s: f64,
    /// Sphere 0 is the carrier.
    pub positions_m: Vec<[f64; 3]>,
    pub velocities_m_s: Vec<[f64; 3]>,
    pub radii_m: Vec<f64>,
    /// Sticky wall: captured APIs.
    pub captured: Vec<bool>,
    /// The carrier's angular velocity [rad/s] (for motion relative to the carrier).
    pub carrier_spin_rad_s: [f64; 3],
    /// The engine's counters so far (e.g. API–API interactions between two snapshots).
    pub counters: Counters,
}

fn snapshot(e: &Engine) -> Snapshot {
    let n = e.sphere_count();
    Snapshot {
        time_s: e.time_s(),
        positions_m: (0..n).map(|i| e.position(i).into()).collect(),
        velocities_m_s: (0..n).map(|i| e.velocity(i).into()).collect(),
        radii_m: (0..n).map(|i| e.radius(i)).collect(),
        captured: (0..n).map(|i| e.is_captured(i)).collect(),
        carrier_spin_rad_s: e.spin(0).into(),
        counters: e.counters().clone(),
    }
}

/// Simulate one impact and read its outcome.
pub fn simulate(cfg: &ImpactConfig) -> Result<Outcome, DemError> {
    run(cfg, None, false, None).map(|(o, _)| o)
}

/// Simulate one impact starting from `start` (a re-impact) or, with `None`, from the fresh
/// lattice of `cfg` (then the outcome is [`simulate`]'s, bit for bit but `wall_time_s`), and
/// return the outcome with the agglomerate of the APIs still attached at the main reading
/// (t_off + settle; the hard cap, when it came first), in the carrier's body frame.
///
/// With a `start`, `cfg.api_count`, `cfg.coverage` and `cfg.seed` are not used: the agglomerate
/// says which APIs there are and how it is turned (turn it with [`Agglomerate::tumble`] first
/// to model a tumbling flight); its APIs are re-seated at rest (see [`agglomerate::reseat`]),
/// and the outcome's `reseat` reports how. The returned agglomerate's `impacts` is one more
/// than the start's; its APIs are the start's minus the detached ones
/// (`api_count` − `detached_count` of them).
pub fn simulate_agglomerate(
    cfg: &ImpactConfig,
    start: Option<&Agglomerate>,
) -> Result<(Outcome, Agglomerate), DemError> {
    let (o, a) = run(cfg, start, true, None)?;
    Ok((o, a.expect("tracked run returns its agglomerate")))
}

/// As [`simulate`], calling `sink` with a snapshot every `dump_every_s` of simulated time
/// (and at the start and the end).
pub fn simulate_with_dump(
    cfg: &ImpactConfig,
    dump_every_s: f64,
    sink: &mut dyn FnMut(&Snapshot),
) -> Result<Outcome, DemError> {
    if !(dump_every_s.is_finite() && dump_every_s > 0.0) {
        return Err(DemError::Config(format!("dump interval must be positive and finite, got {dump_every_s}")));
    }
    run(cfg, None, false, Some((dump_every_s, sink))).map(|(o, _)| o)
}

/// Snapshot interval [s] and the sink that receives each snapshot.
type DumpSink<'a> = (f64, &'a mut dyn FnMut(&Snapshot));

/// The agglomerate of the APIs attached now (the same test as η), body frame from `q`.
fn attached_agglomerate(e: &Engine, q: &nalgebra::UnitQuaternion<f64>, start: Option<&Agglomerate>) -> Agglomerate {
    let xc = e.position(0);
    let (mut apis_m, mut lattice_index) = (Vec::new(), Vec::new());
    for i in 1..e.sphere_count() {
        if !outcome::api_status(e, i).0 {
            apis_m.push((q.inverse_transform_vector(&(e.position(i) - xc))).into());
            lattice_index.push(e.api_ids()[i - 1]);
        }
    }
    Agglomerate {
        carrier_radius_m: e.radius(0),
        api_radius_m: e.laws().carrier_api.r_sum_m - e.radius(0),
        apis_m,
        lattice_index,
        orientation: [q.w, q.i, q.j, q.k],
        impacts: start.map_or(0, |a| a.impacts) + 1,
        initial_api_count: start.map_or(e.api_count() as u32, |a| a.initial_api_count),
    }
}

/// When to read η after t_off: the configured readings plus settle, sorted, unique.
struct Schedule {
    marks: Vec<f64>,
    next: usize,
}

impl Schedule {
    fn new(s: &DemSettings) -> Self {
        let mut marks: Vec<f64> = s.readings_after_off_s.clone();
        if s.reading.is_after_off() {
            marks.push(s.settle_s);
        }
        marks.sort_by(|a, b| a.partial_cmp(b).unwrap());
        marks.dedup();
        Schedule { marks, next: 0 }
    }
    fn done(&self) -> bool {
        self.next >= self.marks.len()
    }
}

/// What the step loop has seen so far.
#[derive(Default)]
struct Watch {
    readings: Vec<Reading>,
    /// The main reading (t_off + settle) with the carrier's velocity and spin then.
    settle: Option<(Reading, [f64; 3], [f64; 3])>,
    agg: Option<Agglomerate>,
    t_off: Option<f64>,
    first_contact: Option<f64>,
    hit_cap: bool,
    /// The settled reading's moment, and the reading `run_after_settled_s` later.
    settled_at: Option<f64>,
    after_settled: Option<Reading>,
}

/// The quiet checks of the settled reading, and the sleep and retire decisions they carry.
struct Checks {
    rule: SettledRule,
    settled: bool,
    sleep: bool,
    watch: sleep::Watch,
    next_s: f64,
    detached: Option<u32>,
    changed_at_s: f64,
}

impl Checks {
    /// A check when one is due (after t_off). Returns true at the check where the layer is
    /// settled (only with the settled reading).
    fn due(&mut self, e: &mut Engine, t_off: f64) -> bool {
        let t = e.time_s();
        if t < self.next_s {
            return false;
        }
        self.next_s = t + self.rule.check_every_s;
        // free flight: the t_off test holds now (detached APIs may lie on the wall)
        let free = e.impact_over();
        let c = self.watch.check(e, &self.rule, self.sleep && free, free);
        if self.detached != Some(c.detached) {
            self.detached = Some(c.detached);
            self.changed_at_s = t;
        }
        self.settled
            && c.moving == 0
            && t - self.changed_at_s >= self.rule.window_s - 1e-3 * e.dt_s()
            && t - t_off >= self.rule.window_s - 1e-3 * e.dt_s()
    }
}

fn carrier_state(e: &Engine) -> (Reading, [f64; 3], [f64; 3]) {
    (outcome::reading(e, 0.0), e.velocity(0).into(), e.spin(0).into())
}

/// Take every reading due now (at the first step at or after each mark; tolerance: rounding
/// of t). Returns true when the run may stop.
fn take_readings(
    e: &Engine,
    s: &DemSettings,
    sched: &mut Schedule,
    w: &mut Watch,
    track: Option<(&nalgebra::UnitQuaternion<f64>, Option<&Agglomerate>)>,
) -> bool {
    let Some(to) = w.t_off else { return false };
    while !sched.done() && e.time_s() >= to + sched.marks[sched.next] - 1e-3 * e.dt_s() {
        let mark = sched.marks[sched.next];
        let mut r = outcome::reading(e, mark);
        r.after_off_s = mark;
        // The main reading of a fixed reading only: with the settled rule it is the settled end
        // (or the cap), whatever extra readings fall on `settle_s`.
        if mark == s.settle_s && s.reading.is_after_off() {
            let (_, v, sp) = carrier_state(e);
            w.settle = Some((r, v, sp));
            if let Some((q, start)) = track {
                w.agg = Some(attached_agglomerate(e, q, start));
            }
        }
        if s.readings_after_off_s.contains(&mark) {
            w.readings.push(r);
        }
        sched.next += 1;
    }
    sched.done() && !e.dev_flags().fixed_end
}

fn non_finite(e: &Engine) -> DemError {
    DemError::Numerical { time_s: e.time_s(), what: "non-finite position or velocity".into() }
}

fn run(
    cfg: &ImpactConfig,
    start: Option<&Agglomerate>,
    track: bool,
    mut dump: Option<DumpSink<'_>>,
) -> Result<(Outcome, Option<Agglomerate>), DemError> {
    let clock = Instant::now();
    let (mut e, reseat) = Engine::start(cfg, start)?;
    // Carrier orientation (body → lab), integrated only when the agglomerate is wanted.
    let energy_initial_j = e.total_energy();
    let s = &cfg.settings;
    let mut sched = Schedule::new(s);
    let mut w = Watch::default();
    let mut checks = Checks {
        rule: s.reading.checks(),
        settled: !s.reading.is_after_off(),
        sleep: s.sleep,
        watch: sleep::Watch::new(e.sphere_count()),
        next_s: 0.0,
        detached: None,
        changed_at_s: 0.0,
    };
    let mut next_dump = 0.0;
    loop {
        if w.first_contact.is_none() && e.flags().any_on_wall {
            w.first_contact = Some(e.time_s());
        }
        if w.t_off.is_none() && e.impact_over() {
            w.t_off = Some(e.time_s());
            checks.next_s = e.time_s();
            if s.free_flight_step {
                e.enter_free_flight();
            }
        }
        if let Some(t_off) = w.t_off {
            if checks.due(&mut e, t_off) && w.settled_at.is_none() {
                w.settled_at = Some(e.time_s());
                let mut r = outcome::reading(&e, e.time_s() - t_off);
                r.after_off_s = e.time_s() - t_off;
                let (_, v, sp) = carrier_state(&e);
                w.settle = Some((r, v, sp));
                if track {
                    w.agg = Some(attached_agglomerate(&e, &e.orientation(), start));
                }
            }
        }
        let mut stop = take_readings(&e, s, &mut sched, &mut w, track.then_some((&e.orientation(), start)));
        if checks.settled {
            stop = stop
                && match w.settled_at {
                    None => false,
                    Some(ts) if e.time_s() >= ts + s.run_after_settled_s - 1e-3 * e.dt_s() => {
                        if s.run_after_settled_s > 0.0 {
                            let mut r = outcome::reading(&e, e.time_s() - w.t_off.unwrap_or(0.0));
                            r.after_off_s = e.time_s() - w.t_off.unwrap_or(0.0);
                            w.after_settled = Some(r);
                        }
                        true
                    }
                    Some(_) => false,
                };
        }
        e.lap_outcome();
        if stop {
            break;
        }
        if let Some((every, sink)) = dump.as_mut() {
            if e.time_s() >= next_dump {
                sink(&snapshot(&e));
                next_dump += *every;
            }
        }
        if e.time_s() >= s.max_time_s {
            // With `fixed_end` the cap is the planned end: only a missing reading is a hit.
            w.hit_cap = !sched.done() || w.t_off.is_none() || (checks.settled && w.settled_at.is_none());
            break;
        }
        e.step();
        let (x0, v0) = (e.position(0), e.velocity(0));
        if !(x0.iter().all(|x| x.is_finite()) && v0.iter().all(|x| x.is_finite()))
            || (e.counters().steps % 1024 == 0 && !e.all_finite())
        {
            return Err(non_finite(&e));
        }
    }
    if !e.all_finite() {
        return Err(non_finite(&e));
    }
    if let Some((_, sink)) = dump.as_mut() {
        sink(&snapshot(&e));
    }
    if track && w.agg.is_none() {
        w.agg = Some(attached_agglomerate(&e, &e.orientation(), start));
    }
    let t_out = Instant::now();
    let agg = w.agg.take();
    let mut outcome = finish(&e, cfg, w, energy_initial_j, reseat);
    e.add_outcome_time(t_out.elapsed().as_secs_f64());
    outcome.timers = e.timers();
    outcome.wall_time_s = clock.elapsed().as_secs_f64();
    Ok((outcome, agg))
}

/// The outcome from the engine's final state and what the loop saw.
fn finish(e: &Engine, cfg: &ImpactConfig, w: Watch, energy_initial_j: f64, reseat: Option<Reseat>) -> Outcome {
    let t = e.time_s();
    let (main, v, sp) = w.settle.unwrap_or_else(|| {
        let (mut r, v, sp) = carrier_state(e);
        r.after_off_s = t - w.t_off.unwrap_or(t);
        (r, v, sp)
    });
    let n_api = e.api_count() as u32;
    let speed = cfg.speed_m_s;
    let (v_in, w_in) = e.initial_motion();
    let (vx0, vz0) = (v_in.x, v_in.z);
    let tiny = 1e-12 * speed.max(f64::MIN_POSITIVE);
    let (vel, spin) = (nalgebra::Vector3::from(v), nalgebra::Vector3::from(sp));
    let rc = e.radius(0);
    let count = |f: f64| (f * n_api.max(1) as f64).round() as u32;
    Outcome {
        detached_fraction: main.detached_fraction,
        north_fraction: main.north_fraction,
        south_fraction: main.south_fraction,
        deposited_fraction: main.deposited_fraction,
        api_count: n_api,
        detached_count: if n_api == 0 { 0 } else { count(main.detached_fraction) },
        deposited_count: if n_api == 0 { 0 } else { count(main.deposited_fraction) },
        readings: w.readings,
        wall: cfg.wall,
        first_contact_s: w.first_contact,
        t_off_s: w.t_off,
        read_at_s: main.time_s,
        contact_duration_s: match (w.first_contact, w.t_off) {
            (Some(a), Some(b)) => b - a,
            (Some(a), None) => t - a,
            _ => 0.0,
        },
        carrier_velocity_m_s: v,
        carrier_spin_rad_s: sp,
        velocity_over_speed: (speed > 0.0).then(|| [v[0] / speed, v[1] / speed, v[2] / speed]),
        spin_radius_over_speed: (speed > 0.0).then(|| [sp[0] * rc / speed, sp[1] * rc / speed, sp[2] * rc / speed]),
        restitution_normal: (vz0.abs() > tiny).then(|| -v[2] / vz0),
        restitution_tangential: (vx0.abs() > tiny).then(|| v[0] / vx0),
        delta_k_j: 0.5 * e.mass(0) * (vel - v_in).norm_squared(),
        delta_a_j: 0.5 * e.inertia(0) * (spin - w_in).norm_squared(),
        max_overlap_over_radius: e.overlaps().max(),
        max_overlaps: e.overlaps(),
        energy_initial_j,
        energy_final_j: e.total_energy(),
        dt_s: e.step_rule().dt_s,
        step_rule: e.step_rule().clone(),
        steps: e.counters().steps,
        simulated_time_s: t,
        hit_time_cap: w.hit_cap,
        settled_at_s: w.settled_at,
        after_settled: w.after_settled,
        counters: e.counters().clone(),
        wall_time_s: 0.0,
        timers: StageTimers::default(),
        reseat,
    }
}
