//! `wallimpact-dem`: the DEM generator. A thin shell: parse → library call → print.
//! Subcommands live in [`Commands`]; each has its own args struct and function, so that
//! further subcommands (sweep, merge, plot) are added beside `run` without touching it.

use clap::{Args, Parser, Subcommand};
use std::path::PathBuf;
use std::process::ExitCode;

use wallimpact::dem::{self, DemSettings, ImpactConfig, WallKind};
use wallimpact::params::ParamSet;

#[derive(Parser)]
#[command(
    name = "wallimpact-dem",
    version,
    about = "DEM of a carrier–API agglomerate hitting a wall (docs/design.md §3)"
)]
struct Cli {
    #[command(subcommand)]
    command: Commands,
}

#[derive(Subcommand)]
enum Commands {
    /// Simulate one impact and print its outcome (η, its parts, restitution, cost).
    Run(RunArgs),
    /// Evaluate a detachment model (closed form or a table) on a small speed × angle grid.
    ///
    /// Example: wallimpact-dem eval --speeds 1,5,10,20 --angles-deg 10,45,90
    ///          wallimpact-dem eval --model tables/table1-elastic.json --spin-y 5e4
    Eval(EvalArgs),
    /// Run a grid of impacts in parallel and write a lookup table (resumable, shardable).
    ///
    /// Example (the paper's grid; the shipped default table, read at the settled end with the measured rolling resistance, tables/README.md): wallimpact-dem sweep --preset table1 --wall elastic --seeds 1,2 --reading settled --max-time-us 200 --rolling-resistance 0.01 --out tables/table1-elastic.json
    ///
    /// Results are appended to a journal (default: OUT.journal.jsonl) as they finish: a killed
    /// sweep started again with the same arguments redoes nothing that finished. With
    /// --shard K/N only every N-th impact runs (a SLURM array task); join the shards' journals
    /// with `wallimpact-dem merge`.
    Sweep(SweepArgs),
    /// Join the journals of a sharded sweep into one table.
    ///
    /// Example: wallimpact-dem merge --out table.json table.json.shard-*-of-8.journal.jsonl
    Merge(MergeArgs),
    /// Measure each model against DEM at points NOT on the table grids, with its cost per call.
    ///
    /// For each table: cell midpoints and random points (fixed seed) are simulated with the
    /// DEM under the table's own parameters, wall, settings and orientation seeds (cached in
    /// --cache, so a rerun redoes nothing); closed form, table and a coarsened table are
    /// evaluated there. Prints a markdown table (mean / p95 / max |Δη| by speed band).
    Accuracy(AccuracyArgs),
    /// Cost per call against error for every model variant (closed form, each table, the
    /// tables coarsened ×2, extra tables such as a refined one, the Weibull fit to each table),
    /// at random off-grid points.
    ///
    /// Example: wallimpact-dem cost-vs-error --variant tables/table1-elastic.json=refined.json --figure docs/figures/cost-vs-error
    CostVsError(CostVsErrorArgs),
    /// Re-impact one agglomerate K times per seed and follow its drug load.
    ///
    /// Example: wallimpact-dem repeat --preset table1 --wall elastic --speed 10 --angle-deg 45 --impacts 6 --seeds 1,2 --json out.json
    ///
    /// Impact 1 of each seed is the fresh lattice (orientation and --coverage thinning from the
    /// seed). After each impact the detached APIs are removed and the attached ones are put back
    /// at rest at the Eq. 12 overlap along their direction from the carrier centre (their motion
    /// relative to the carrier is dropped: in the ~ms of flight to the next wall air drag and
    /// rolling friction settle it; APIs that rolled together settle into one adhesive contact).
    /// Then the carrier tumbles: the agglomerate is turned by a random rotation from (seed,
    /// impact number); --no-reorient keeps its orientation, so the face that was stripped meets
    /// the next wall first. Every impact has the same speed, angle, spin and wall.
    ///
    /// Prints, per impact number k: the remaining fraction of the original load (after impact k),
    /// η of impact k (of the APIs on the carrier at impact k) and the coverage at impact k (APIs
    /// on the carrier / the full lattice's count: the `coverage` a fresh impact with that load
    /// would be given), as the mean over seeds and per seed. Progress on stderr. See
    /// docs/dem.md, "Coverage and repeated impacts".
    Repeat(RepeatArgs),
    /// Repeated impacts, tables against DEM: the remaining load after k impacts, at fixed
    /// (--cases) or changing (--sequence) conditions, from a coverage-aware table (each impact
    /// answered for the load the previous ones left), its full-load slice and a history table
    /// (--history-table: chained through the state it returns) beside a direct DEM of the same
    /// sequence of one agglomerate (tumbling between impacts, and the same face every time),
    /// under the table's own parameters, wall and DEM settings. Prints markdown with the
    /// largest and mean deviation of each chain; --figure writes PNG and SVG.
    ///
    /// Example: wallimpact-dem repeat-compare --table tables/table1-elastic-coverage.json --history-table tables/table1-elastic-history.json --cases 10:45:0,5:45:0 --sequence 10:90:0/5:45:0/20:20:0/2:70:0/10:45:0 --seeds 1,2,3,4,5,6,7,8 --figure docs/figures/repeated-impacts
    RepeatCompare(RepeatCompareArgs),
    /// Join history slices (tables made by `sweep --history --bare-share H`, one per H, the
    /// first at H = 0) into a history table: the model that takes a carrier's `history` and
    /// returns `history_after` (docs/repeated-impacts.md). Slices of one carrier give a history
    /// table file; slices with a carrier-diameter axis (`sweep --history
    /// --carrier-diameter-um …`) give the inhaler table, a format-4 table over history,
    /// diameter, remaining load, speed, angle and spin (tables/README.md, "The inhaler tables").
    ///
    /// Example: wallimpact-dem history-join --out tables/table1-elastic-history.json h0.json h0.5.json h1.json
    HistoryJoin(HistoryJoinArgs),
    /// Name a table's band in it: the same sweep at the low and the high end of one
    /// parameter's measured range (default: the rolling resistance μ_r, docs/physics.md).
    /// Each end is checked to be the same grid, parameters, wall, seeds and DEM settings with
    /// only that parameter changed, and must sit in the table's folder; the table is rewritten
    /// with a `band` field (file names and checksums), which `wi_model_describe` reports.
    ///
    /// Example: wallimpact-dem band --table tables/table1-elastic.json --low tables/table1-elastic-mur0.005.json --high tables/table1-elastic-mur0.02.json
    Band(BandArgs),
    /// Is a table read at the settled end settled? At --nodes random grid nodes (fixed
    /// --seed) the table's impacts are simulated again with its own parameters, wall, DEM
    /// settings and seeds (must give the stored η: an exact check for a table of this engine)
    /// and once more run on for --later-us past the reading (past the settled end, or past the
    /// time cap where the cap came first). Prints every node and the mean and largest
    /// |η later − η|. Cached in --cache (a rerun redoes nothing).
    ///
    /// Example: wallimpact-dem settled-check --table tables/table1-elastic.json --nodes 20 --later-us 50
    SettledCheck(SettledCheckArgs),
    /// The tables' rebound (carrier velocity and spin after the impact) and, on a
    /// coverage-aware table, η at a remaining fraction, against fresh DEM impacts at uniform
    /// random points on no grid node (the table's own parameters, wall, settings and seeds).
    ///
    /// Example: wallimpact-dem rebound-accuracy --tables tables/table1-elastic.json,tables/table1-elastic-coverage.json
    ReboundAccuracy(ReboundAccuracyArgs),
    /// Fit the Weibull model η = 1 − exp(−(E*/λ)^k) to a table and write a fit file.
    ///
    /// E* = E_imp / E_adh: the carrier's normal impact energy ½ m_carrier (V sin θ)² over the
    /// adhesion energy of the API layer, N_API · W_adh (W_adh: the work to pull one API from its
    /// Eq. 12 equilibrium out of the DEM's adhesion range, net of the stored Hertz energy). λ
    /// (scale, the E* where η = 0.632) and k (shape, the steepness) are fitted by least squares
    /// of η over the table's nodes at w_y = 0 with speed > 0 and angle > 0 (the boundary rows
    /// are not data). Spin is ignored by the model. Prints λ, k, the rmse and the largest error;
    /// --residuals adds the table against the fit node by node. The file is read by
    /// `eval --model FILE.weibull.json` and by `cost-vs-error`; docs/weibull.md explains it.
    ///
    /// Example: wallimpact-dem fit --table tables/table1-elastic.json --out tables/table1-elastic.weibull.json
    Fit(FitArgs),
    /// Draw the paper's figures from the shipped tables and a few DEM runs (PNG and SVG).
    ///
    /// Example: wallimpact-dem plot --tables tables --out docs/figures
    Plot(PlotArgs),
    /// Time-step study (the statistical dt_safety rule): η at every grid node and seed at s/4,
    /// s/2, s and 2s for each candidate safety factor s, against the s/4 result; a bare-carrier
    /// Hertz check; cost per safety value.
    ///
    /// Example (the paper's grid, both readings of the shipped tables): wallimpact-dem dt-study --preset table1 --wall elastic --candidates 1.8,1,0.5 --seeds 1,2 --reading settled --max-time-us 200 --rolling-resistance 0.01 --json target/dt/table1-elastic-settled.json
    ///
    /// Each distinct safety value is simulated once per seed (s/4 of s = 1 is s/2 of s = 0.5).
    /// η of a node is the mean over --seeds, its orientation spread max − min over them at s/4.
    /// s passes when, at t_off + --settle-us and (with --reading settled) at the settled end,
    /// (a) the grid-mean |η(s) − η(s/4)| ≤ 0.005 and (b) no node's |Δη| exceeds max(0.03, 2 ×
    /// its spread), and (c) the bare carrier's Hertz contact time and e_n (no damping or
    /// friction) are within 0.5 %; the rule picks the largest passing s. Safety values the
    /// engine refuses (it accepts (0, 1.8]) are reported and left out. Finished runs are cached
    /// in --cache: a rerun (other candidates, other output) redoes nothing cached; the key holds
    /// the crate version and the whole impact, not the engine's code: delete the cache after
    /// changing the engine. Markdown on stdout, progress on stderr. See docs/dem.md, "Time-step
    /// study".
    DtStudy(DtStudyArgs),
    /// What η means: the closed form against the DEM at every reading time a sweep recorded,
    /// the reading T* that matches it best above 7 m/s, and the paper's Fig. 3, 4, 7, 13
    /// statements re-checked at T* and at t_off + 2 µs.
    ///
    /// Example (the study of docs/physics.md; the two sweeps 8 and 14 min on 2 cores):
    ///   R=0,1,2,3,4,5,6,7,8,10,12.5,15,17.5,20,22.5,25,27.5,30,35,40,45,50
    ///   wallimpact-dem sweep --wall elastic --seeds 1,2 --settle-us 50 --readings-us $R --out e50.json
    ///   wallimpact-dem sweep --wall sticky  --seeds 1,2 --settle-us 50 --readings-us $R --out s50.json
    ///   wallimpact-dem reading-study e50.json.journal.jsonl --sticky s50.json.journal.jsonl --t-star-us 25 --figures docs/figures/reading
    ///
    /// Markdown on stdout. The sweeps' journals are read as they are (a sweep need not have
    /// written its table, but every impact must be done).
    ReadingStudy(ReadingStudyArgs),
    /// The settled end, checked, and η against the rolling resistance: from sweeps run at the
    /// settled reading, one per μ_r and wall, each with --run-after-settled-us 50 (η 50 µs
    /// after the settled end, to show it no longer moves).
    ///
    /// Example (the study of docs/dem.md and docs/physics.md; scripts/settled-study.sh runs it):
    ///   for mu in 0 0.001 0.003 0.01 0.02 0.03 0.05 0.1; do
    ///     wallimpact-dem sweep --wall elastic --speeds 1,3,5,10,20 --angles-deg 10,45,90 --spins-y 0 \
    ///       --seeds 1,2 --reading settled --run-after-settled-us 50 --max-time-us 200 \
    ///       --rolling-resistance $mu --out target/settled/e-$mu.json
    ///   done
    ///   wallimpact-dem settled-study target/settled/e-*.json.journal.jsonl --figure docs/figures/settled-mur
    ///
    /// Markdown on stdout.
    SettledStudy(SettledStudyArgs),
    /// The post-impact cascade: η, the API layer's kinetic energy relative to the carrier and
    /// API–API interactions against time after t_off, for Table 1 and for variants that add
    /// dissipation (rolling resistance 0.01/0.05/0.1, API contact restitution 0.99/0.9/0.7)
    /// or remove API–API adhesion, at a few impacts and lattice orientations.
    ///
    /// Example: wallimpact-dem cascade --points 1:90,10:45,20:10 --seeds 1,2 --figure docs/figures/cascade
    Cascade(CascadeArgs),
}

#[derive(Args, Debug)]
struct CostVsErrorArgs {
    /// Reference tables (comma list of files).
    #[arg(long, default_value = "tables/table1-elastic.json,tables/table1-sticky.json,tables/tong2015-elastic.json")]
    tables: String,
    /// An extra table evaluated on a reference table's points, as REFERENCE=FILE (repeatable).
    #[arg(long, value_name = "REFERENCE=FILE")]
    variant: Vec<String>,
    /// A Weibull fit file evaluated on a reference table's points, as REFERENCE=FILE
    /// (repeatable). Default: for each reference table T.json, T.weibull.json beside it when
    /// that file exists (the shipped fits, made by `fit`).
    #[arg(long, value_name = "REFERENCE=FILE", conflicts_with = "no_weibull")]
    weibull: Vec<String>,
    /// Evaluate no Weibull fit (not even the default ones).
    #[arg(long)]
    no_weibull: bool,
    /// Uniformly random reference points per table [count].
    #[arg(long, default_value_t = 200)]
    random: usize,
    /// Seed of the point placement (the first points coincide with `accuracy`'s random ones).
    #[arg(long, default_value_t = 7)]
    seed: u64,
    /// Cache of DEM reference results (JSON lines).
    #[arg(long, default_value = "target/accuracy-cache.jsonl")]
    cache: std::path::PathBuf,
    /// Also draw the figure to BASE.png and BASE.svg.
    #[arg(long, value_name = "BASE")]
    figure: Option<std::path::PathBuf>,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
}

#[derive(Args, Debug)]
struct FitArgs {
    /// The DEM table to fit to (JSON, e.g. tables/table1-elastic.json); it must have a w_y = 0 node.
    #[arg(long, value_name = "FILE")]
    table: std::path::PathBuf,
    /// The fit file to write [default: the table's name with `.json` replaced by `.weibull.json`].
    #[arg(long, value_name = "FILE")]
    out: Option<std::path::PathBuf>,
    /// Also print every node used: η of the table, η of the fit, and their difference (markdown).
    #[arg(long)]
    residuals: bool,
}

#[derive(Args, Debug)]
struct PlotArgs {
    /// Folder with table1-elastic.json, table1-sticky.json, tong2015-elastic.json.
    #[arg(long, default_value = "tables")]
    tables: std::path::PathBuf,
    /// Output folder for NAME.png and NAME.svg.
    #[arg(long, default_value = "docs/figures")]
    out: std::path::PathBuf,
    /// Only these figures (comma list); `--only list` prints the names.
    #[arg(long)]
    only: Option<String>,
    /// Fewer DEM runs (for a quick look).
    #[arg(long)]
    quick: bool,
}

#[derive(Args, Debug)]
struct AccuracyArgs {
    /// Tables to check (comma list of files) [default: tables/table1-elastic.json,
    /// tables/table1-sticky.json,tables/tong2015-elastic.json; with --sized:
    /// tables/table1-elastic-sizes.json,tables/table1-sticky-sizes.json].
    #[arg(long)]
    tables: Option<String>,
    /// Check tables with a carrier-diameter axis: --random uniformly random (d, v, θ, w_y)
    /// points per table against fresh DEM at each point's diameter (--midpoints is not used).
    #[arg(long)]
    sized: bool,
    /// Cell midpoints per table [count].
    #[arg(long, default_value_t = 60)]
    midpoints: usize,
    /// Uniformly random points per table [count].
    #[arg(long, default_value_t = 60)]
    random: usize,
    /// Seed of the point placement.
    #[arg(long, default_value_t = 7)]
    seed: u64,
    /// Cache of DEM reference results (JSON lines).
    #[arg(long, default_value = "target/accuracy-cache.jsonl")]
    cache: std::path::PathBuf,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
}

#[derive(Args, Debug)]
struct EvalArgs {
    /// `closed-form` (paper Eq. 25-32, no file needed), the path of a table file (any kind: one
    /// carrier; a diameter axis, answered at its reference carrier; a history table, answered
    /// for a fresh carrier), or of a Weibull fit file (a name ending in `.weibull.json`, made by `fit`).
    #[arg(long, default_value = "closed-form")]
    model: String,
    /// Parameter preset of the closed form: table1 or tong2015.
    #[arg(long, default_value = "table1")]
    preset: String,
    /// Impact speeds [m/s]: comma list and/or start:stop:step ranges.
    #[arg(long, default_value = "1,2,5,10,20")]
    speeds: String,
    /// Impact angles from the wall plane [degrees].
    #[arg(long, default_value = "5,10,20,30,45,60,75,90")]
    angles_deg: String,
    /// Spin about +y [rad/s] (ignored by the closed form).
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    spin_y: f64,
    /// A second model (same forms as --model), e.g. tables/table1-elastic.json: each cell
    /// shows both and their difference, second minus first.
    #[arg(long, value_name = "MODEL")]
    compare: Option<String>,
}

/// The paper's grid of impacts, shared by `sweep` and `dt-study`.
#[derive(Args, Debug)]
struct GridArgs {
    /// Impact speeds [m/s]: comma list and/or start:stop:step ranges.
    #[arg(long, default_value = "1:20:1", allow_hyphen_values = true)]
    speeds: String,
    /// Impact angles from the wall plane [degrees], comma list and/or ranges.
    #[arg(long, default_value = "5,10,20,30,45,60,75,90", allow_hyphen_values = true)]
    angles_deg: String,
    /// Spins about +y [rad/s], comma list and/or ranges (tong2015's shipped table uses
    /// -1e4,-5e3,0,5e3,1e4).
    #[arg(long, default_value = "-1e5,-5e4,0,5e4,1e5", allow_hyphen_values = true)]
    spins_y: String,
}

/// Speeds [m/s], angles [rad], spins about y [rad/s].
type GridAxes = (Vec<f64>, Vec<f64>, Vec<f64>);

impl GridArgs {
    fn axes(&self) -> Result<GridAxes, String> {
        let axis = |s: &str, name: &str| wallimpact::sweep::axis::parse_axis(s).map_err(|e| format!("--{name}: {e}"));
        let angles = axis(&self.angles_deg, "angles-deg")?.iter().map(|d| d.to_radians()).collect();
        Ok((axis(&self.speeds, "speeds")?, angles, axis(&self.spins_y, "spins-y")?))
    }
}

#[derive(Args, Debug)]
struct SweepArgs {
    #[command(flatten)]
    params: ParamArgs,
    /// Wall kind: elastic, sticky or sticky-damping.
    #[arg(long, default_value = "elastic")]
    wall: WallKind,
    /// Hard cap on each impact's simulated time [µs] (a safeguard, reported per impact when
    /// hit; default: the engine's 100 µs). The settled reading of a cascade that lasts longer
    /// needs more (table1 at 20 m/s, μ_r = 0.03 settles ≈ 130 µs after t_off).
    #[arg(long)]
    max_time_us: Option<f64>,
    #[command(flatten)]
    grid: GridArgs,
    /// Fixed spin about v̂ for every impact [rad/s].
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    spin_par: f64,
    /// Fixed spin about y × v̂ for every impact [rad/s].
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    spin_per: f64,
    /// Lattice orientation seeds averaged at every point (comma list of integers).
    #[arg(long, default_value = "1")]
    seeds: String,
    /// Number of APIs [count]; default: the preset's full monolayer.
    #[arg(long)]
    apis: Option<u32>,
    /// Remaining API fractions of the full load, comma list and/or ranges, ending at 1 —
    /// a coverage-aware table for carriers that hit walls repeatedly (e.g. 0.25,0.5,0.75,1).
    /// Each agglomerate is the full monolayer randomly thinned by its orientation seed.
    #[arg(long, default_value = "1")]
    coverages: String,
    /// Carrier diameters [µm], comma list and/or start:stop:step ranges, e.g. 50,75,100,140,200:
    /// a table with a diameter axis, each slice built from the preset by docs/design.md §8
    /// (density, Eq. 8 coverage and surface energy kept). Default: the preset's carrier alone.
    #[arg(long)]
    carrier_diameter_um: Option<String>,
    /// Make the table a history slice: every impact also records the bare share of the carrier
    /// it leaves (`history_after`, docs/repeated-impacts.md); pair with --bare-share and join
    /// the slices with `history-join`. With --carrier-diameter-um the slice holds every carrier
    /// size (one state of an inhaler table) and is written as a format-4 table (no --csv).
    #[arg(long)]
    history: bool,
    /// Coulomb friction coefficient μ [-] (default: the preset's).
    #[arg(long)]
    friction: Option<f64>,
    #[command(flatten)]
    dem: DemArgs,
    /// Extra η readings after t_off [µs], comma list; none by default (each reading beyond
    /// settle lengthens every impact).
    #[arg(long, default_value = "")]
    readings_us: String,
    /// Output table (JSON). Written only when every impact of the sweep is done.
    #[arg(long, value_name = "FILE")]
    out: std::path::PathBuf,
    /// Also write the table as CSV.
    #[arg(long, value_name = "FILE")]
    csv: Option<std::path::PathBuf>,
    /// Journal file [default: OUT.journal.jsonl, or OUT.shard-K-of-N.journal.jsonl].
    #[arg(long, value_name = "FILE")]
    journal: Option<std::path::PathBuf>,
    /// Run only shard K of N (1-based), e.g. 3/8; the table is then made by `merge`.
    #[arg(long, value_name = "K/N")]
    shard: Option<String>,
    /// Worker threads [count] (default: all cores).
    #[arg(long)]
    threads: Option<usize>,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
}

#[derive(Args, Debug)]
struct MergeArgs {
    /// Output table (JSON).
    #[arg(long, value_name = "FILE")]
    out: std::path::PathBuf,
    /// Also write the table as CSV.
    #[arg(long, value_name = "FILE")]
    csv: Option<std::path::PathBuf>,
    /// The shard journals (all of one sweep).
    #[arg(required = true, value_name = "JOURNAL")]
    journals: Vec<std::path::PathBuf>,
}

/// The DEM settings every impact subcommand shares, declared once; each subcommand adds its
/// own readings, caps and developer switches on top of [`DemArgs::settings`].
#[derive(Args, Debug)]
struct DemArgs {
    /// η is read at t_off + settle [µs] (repeat: the agglomerate is taken there too).
    #[arg(long, default_value_t = 2.0)]
    settle_us: f64,
    /// Time-step safety factor: dt = dt_safety × τ_min of the stiffest contact [-].
    #[arg(long, default_value_t = 0.5)]
    dt_safety: f64,
    /// Rolling-resistance coefficient μ_r [-] (0 = off, as in the paper). The shipped default
    /// tables use 0.01, measured on micron adhesive spheres, and their band 0.005 and 0.02
    /// (docs/physics.md, "Rolling resistance as a physical input"). A table records it in its
    /// DEM settings.
    #[arg(long, default_value_t = 0.0)]
    rolling_resistance: f64,
    /// Bare share h ∈ [0, 1] of thinned starts (--coverages below 1): the missing load is a
    /// bare cap of area h·(1 − coverage) plus a uniform thinning, the state a tracker's
    /// `history` names (docs/repeated-impacts.md); 0 = uniform thinning. Recorded like μ_r.
    #[arg(long, default_value_t = 0.0)]
    bare_share: f64,
    /// When η is read: `after-off` (at t_off + --settle-us) or `settled` (once the API layer
    /// has settled: no API detached or re-attached for --settled-window-us and every attached
    /// API quiet; docs/dem.md "The settled end"; the time cap stays a safeguard, reported when
    /// hit). A table records it in its DEM settings.
    #[arg(long, default_value = "after-off", value_parser = ["after-off", "settled"])]
    reading: String,
    /// Settled reading: how long nothing may detach or re-attach [µs].
    #[arg(long, default_value_t = 5.0)]
    settled_window_us: f64,
    /// Settled reading: run on this long after the settled end and report η then too [µs]
    /// (shows that the settled η no longer moves; 0 = stop at the settled end).
    #[arg(long, default_value_t = 0.0)]
    run_after_settled_us: f64,
    /// Settled reading and sleeping: largest tangential shift of a quiet API between two checks
    /// (0.25 µs apart) [nm].
    #[arg(long, default_value_t = 2.5)]
    quiet_shift_nm: f64,
    /// Keep every API awake (no sleeping APIs; slower, the reference the sleeping rules are
    /// checked against). Detached APIs that cannot come back retire either way.
    #[arg(long)]
    no_sleep: bool,
    /// Keep the impact's time step after t_off (no free-flight step).
    #[arg(long)]
    no_free_flight_step: bool,
}

impl DemArgs {
    /// The DEM settings of every subcommand, built here only: the shared options, the
    /// subcommand's readings after t_off [s] and time cap [µs] (default: the engine's), and the
    /// developer switches of `WALLIMPACT_DEM_DEV` where the subcommand honours them (`run`,
    /// `repeat`; a sweep records its settings in the table and takes none).
    fn settings(
        &self,
        readings_after_off_s: Vec<f64>,
        max_time_us: Option<f64>,
        dev_from_env: bool,
    ) -> Result<DemSettings, String> {
        let mu = self.rolling_resistance;
        if !(mu.is_finite() && mu >= 0.0) {
            return Err(format!("--rolling-resistance must be a finite number >= 0, got {mu}"));
        }
        if !(self.bare_share.is_finite() && (0.0..=1.0).contains(&self.bare_share)) {
            return Err(format!("--bare-share must lie in [0, 1], got {}", self.bare_share));
        }
        let defaults = DemSettings::default();
        let reading = match self.reading.as_str() {
            "settled" => dem::ReadingRule::Settled(dem::SettledRule {
                window_s: self.settled_window_us * 1e-6,
                quiet_shift_m: self.quiet_shift_nm * 1e-9,
                ..dem::SettledRule::default()
            }),
            _ => dem::ReadingRule::AfterOff,
        };
        Ok(DemSettings {
            reading,
            sleep: !self.no_sleep,
            free_flight_step: !self.no_free_flight_step,
            run_after_settled_s: self.run_after_settled_us * 1e-6,
            settle_s: self.settle_us * 1e-6,
            dt_safety: self.dt_safety,
            rolling_resistance: mu,
            bare_share: self.bare_share,
            readings_after_off_s,
            max_time_s: max_time_us.map_or(defaults.max_time_s, |t| t * 1e-6),
            // Developer switches for measuring the skips (docs/dem-performance.md).
            dev: if dev_from_env { dem::DevFlags::from_env().map_err(|e| e.to_string())? } else { defaults.dev },
            ..defaults
        })
    }
}

/// The parameter set of every DEM subcommand, declared once.
#[derive(Args, Debug)]
struct ParamArgs {
    /// Parameter preset: table1 (the paper's Table 1) or tong2015 (the paper's Sec. 3).
    #[arg(long, default_value = "table1")]
    preset: String,
    /// JSON file with a full parameter set (a serialised `ParamSet`); overrides --preset.
    #[arg(long = "params", value_name = "FILE")]
    file: Option<std::path::PathBuf>,
}

impl ParamArgs {
    fn load(&self) -> Result<ParamSet, String> {
        match &self.file {
            Some(path) => {
                let text = std::fs::read_to_string(path).map_err(|e| format!("cannot read {}: {e}", path.display()))?;
                serde_json::from_str::<ParamSet>(&text)
                    .map_err(|e| format!("bad parameter file {}: {e}", path.display()))
            }
            None => ParamSet::preset(&self.preset).map_err(|e| e.to_string()),
        }
    }
}

/// The non-empty, trimmed items of a comma-separated CLI list.
fn comma_list(s: &str) -> impl Iterator<Item = &str> {
    s.split(',').map(str::trim).filter(|s| !s.is_empty())
}

fn parse_readings_us(s: &str) -> Result<Vec<f64>, String> {
    comma_list(s)
        .map(|s| s.parse::<f64>().map(|x| x * 1e-6).map_err(|e| format!("bad readings entry `{s}`: {e}")))
        .collect()
}

/// `--seeds`: a comma list of integers.
/// One impact condition SPEED:ANGLE_DEG:SPIN_Y (m/s, degrees, rad/s) of option `what`.
fn parse_condition(c: &str, what: &str) -> Result<(f64, f64, f64), String> {
    let bad = || format!("{what}: `{c}` is not SPEED:ANGLE_DEG:SPIN_Y (three numbers, e.g. 10:45:0)");
    let f: Vec<f64> = c.split(':').map(|x| x.trim().parse::<f64>()).collect::<Result<_, _>>().map_err(|_| bad())?;
    match f[..] {
        [v, a, w] => Ok((v, a, w)),
        _ => Err(bad()),
    }
}

fn parse_seeds(list: &str) -> Result<Vec<u64>, String> {
    comma_list(list).map(|s| s.parse::<u64>().map_err(|_| format!("--seeds: `{s}` is not an integer"))).collect()
}

fn command_line() -> String {
    std::env::args()
        .map(|a| if a.contains(' ') || a.is_empty() { format!("'{a}'") } else { a })
        .collect::<Vec<_>>()
        .join(" ")
}

fn eval_cmd(a: &EvalArgs) -> Result<(), String> {
    use wallimpact::report::eval;
    use wallimpact::sweep::axis::parse_axis;
    let model = eval::load_model(&a.model, &a.preset).map_err(|e| e.to_string())?;
    let other = a.compare.as_deref().map(|m| eval::load_model(m, &a.preset)).transpose().map_err(|e| e.to_string())?;
    let speeds = parse_axis(&a.speeds).map_err(|e| format!("--speeds: {e}"))?;
    let angles = parse_axis(&a.angles_deg).map_err(|e| format!("--angles-deg: {e}"))?;
    let text =
        eval::markdown(model.as_ref(), other.as_deref(), &speeds, &angles, a.spin_y).map_err(|e| e.to_string())?;
    print!("{text}");
    Ok(())
}

fn sweep_cmd(a: &SweepArgs) -> Result<(), String> {
    use wallimpact::report::sweep_summary;
    use wallimpact::sweep::{self, axis::parse_axis, Shard, SweepSpec};
    let mut params = a.params.load()?;
    if let Some(mu) = a.friction {
        params.friction = mu;
    }
    let params = params.validate().map_err(|e| e.to_string())?;
    let seeds = parse_seeds(&a.seeds)?;
    let settings = a.dem.settings(parse_readings_us(&a.readings_us)?, a.max_time_us, false)?;
    let (speeds_m_s, angles_rad, spins_y_rad_s) = a.grid.axes()?;
    let spec = SweepSpec {
        params,
        wall: a.wall.to_string(),
        speeds_m_s,
        angles_rad,
        spins_y_rad_s,
        spin_par_rad_s: a.spin_par,
        spin_per_rad_s: a.spin_per,
        seeds,
        api_count: a.apis,
        dem_settings: serde_json::to_value(&settings).map_err(|e| e.to_string())?,
        generator_version: sweep::dem_runner::generator_version(),
        coverages: parse_axis(&a.coverages).map_err(|e| format!("--coverages: {e}"))?,
        carrier_diameters_m: match &a.carrier_diameter_um {
            Some(s) => {
                parse_axis(s).map_err(|e| format!("--carrier-diameter-um: {e}"))?.iter().map(|d| d / 1e6).collect()
            }
            None => Vec::new(),
        },
        track_history: a.history,
    };
    // Refused before the sweep runs, not after it.
    refuse_csv_for_grid(&spec, &a.csv)?;
    spec.validate().map_err(|e| format!("bad sweep: {e}"))?;
    let shard = match &a.shard {
        Some(s) => Shard::parse(s).map_err(|e| e.to_string())?,
        None => Shard::ALL,
    };
    let journal = a.journal.clone().unwrap_or_else(|| sweep_summary::default_journal(&a.out, shard));
    if let Some(t) = a.threads {
        rayon::ThreadPoolBuilder::new().num_threads(t).build_global().map_err(|e| e.to_string())?;
    }
    let runner = sweep::dem_runner(&spec);
    let report = sweep::run(&spec, &journal, shard, runner, !a.quiet).map_err(|e| e.to_string())?;
    eprintln!("{}", sweep_summary::summary(&report, &journal));
    if shard != Shard::ALL {
        eprintln!("{}", sweep_summary::shard_done(shard, &a.out));
        return Ok(());
    }
    write_sweep_table(&spec, &report.results, None, &a.out, &a.csv)
}

/// A history slice with a carrier-diameter axis is written as a format-4 table, which has no CSV form.
fn refuse_csv_for_grid(spec: &wallimpact::sweep::SweepSpec, csv: &Option<std::path::PathBuf>) -> Result<(), String> {
    if spec.makes_grid() && csv.is_some() {
        return Err("--csv: a history slice with a carrier-diameter axis is written as a format-4 table \
                    (docs/table-format.md), which has no CSV form; leave --csv out"
            .into());
    }
    Ok(())
}

/// The table of a complete sweep, written: a sized (or one-carrier) table, or — for a history
/// slice with a carrier-diameter axis — a format-4 grid (no CSV form).
fn write_sweep_table(
    spec: &wallimpact::sweep::SweepSpec,
    results: &std::collections::BTreeMap<usize, wallimpact::sweep::JobResult>,
    notes: Option<String>,
    out: &std::path::Path,
    csv: &Option<std::path::PathBuf>,
) -> Result<(), String> {
    refuse_csv_for_grid(spec, csv)?;
    if spec.makes_grid() {
        let g = wallimpact::sweep::to_grid(spec, results, &command_line(), notes).map_err(|e| e.to_string())?;
        g.write_json(out).map_err(|e| e.to_string())?;
        eprintln!("wrote {} (format 4: {})", out.display(), g.checksum());
        return Ok(());
    }
    let table = wallimpact::sweep::to_sized_table(spec, results, &command_line(), notes).map_err(|e| e.to_string())?;
    write_table(&table, out, csv)
}

fn write_table(
    table: &wallimpact::model::table::SizedTable,
    out: &std::path::Path,
    csv: &Option<std::path::PathBuf>,
) -> Result<(), String> {
    table.write_json(out).map_err(|e| e.to_string())?;
    eprintln!("wrote {}", out.display());
    if let Some(c) = csv {
        table.write_csv(c).map_err(|e| e.to_string())?;
        eprintln!("wrote {}", c.display());
    }
    Ok(())
}

fn accuracy_cmd(a: &AccuracyArgs) -> Result<(), String> {
    use wallimpact::report::accuracy;
    if a.sized {
        use wallimpact::report::sized_accuracy;
        let tables = a.tables.as_deref().unwrap_or("tables/table1-elastic-sizes.json,tables/table1-sticky-sizes.json");
        let opts = sized_accuracy::SizedAccuracyOptions {
            tables: comma_list(tables).map(Into::into).collect(),
            random: a.random,
            seed: a.seed,
            cache: a.cache.clone(),
            progress: !a.quiet,
        };
        let rows = sized_accuracy::run(&opts).map_err(|e| e.to_string())?;
        println!("<!-- printed by: {} -->", command_line());
        print!("{}", accuracy::markdown(&rows));
        return Ok(());
    }
    let tables = a
        .tables
        .as_deref()
        .unwrap_or("tables/table1-elastic.json,tables/table1-sticky.json,tables/tong2015-elastic.json");
    let opts = accuracy::AccuracyOptions {
        tables: comma_list(tables).map(Into::into).collect(),
        midpoints: a.midpoints,
        random: a.random,
        seed: a.seed,
        cache: a.cache.clone(),
        progress: !a.quiet,
    };
    let rows = accuracy::run(&opts).map_err(|e| e.to_string())?;
    println!("<!-- printed by: {} -->", command_line());
    print!("{}", accuracy::markdown(&rows));
    Ok(())
}

fn cost_vs_error_cmd(a: &CostVsErrorArgs) -> Result<(), String> {
    use wallimpact::report::accuracy;
    let pairs = |list: &[String], option: &str| {
        list.iter()
            .map(|v| {
                v.split_once('=')
                    .map(|(r, f)| (r.into(), f.into()))
                    .ok_or_else(|| format!("--{option} `{v}` must be REFERENCE=FILE"))
            })
            .collect::<Result<Vec<(std::path::PathBuf, std::path::PathBuf)>, _>>()
    };
    let variants = pairs(&a.variant, "variant")?;
    let tables: Vec<std::path::PathBuf> = comma_list(&a.tables).map(Into::into).collect();
    let weibull = if a.no_weibull {
        Vec::new()
    } else if a.weibull.is_empty() {
        // Default: the fit beside each reference table, where there is one.
        accuracy::default_weibull_fits(&tables)
    } else {
        pairs(&a.weibull, "weibull")?
    };
    let opts = accuracy::CostVsErrorOptions {
        tables,
        variants,
        weibull,
        random: a.random,
        seed: a.seed,
        cache: a.cache.clone(),
        progress: !a.quiet,
    };
    let rows = accuracy::cost_vs_error(&opts).map_err(|e| e.to_string())?;
    println!("<!-- printed by: {} -->", command_line());
    print!("{}", accuracy::markdown(&rows));
    if let Some(base) = &a.figure {
        let src = vec![format!("made by: {}", command_line())];
        for w in accuracy::cost_vs_error_figure(&rows, base, src).map_err(|e| e.to_string())? {
            eprintln!("wrote {}", w.display());
        }
    }
    Ok(())
}

fn fit_cmd(a: &FitArgs) -> Result<(), String> {
    use wallimpact::model::table::{Generator, Table};
    use wallimpact::model::weibull::fit_table;
    use wallimpact::report::fit;
    let table = Table::load(&a.table).map_err(|e| e.to_string())?;
    let table_fit = fit_table(&table).map_err(|e| e.to_string())?;
    let out = a.out.clone().unwrap_or_else(|| fit::fit_path_beside(&a.table));
    let generator = Generator {
        name: "wallimpact-dem".into(),
        version: wallimpact::sweep::dem_runner::generator_version(),
        command_line: command_line(),
    };
    let file = table_fit.to_file(&table, &a.table.to_string_lossy(), generator);
    file.write(&out).map_err(|e| e.to_string())?;
    print!("{}", fit::summary(&a.table, &table_fit, a.residuals));
    eprintln!("wrote {}", out.display());
    Ok(())
}

fn plot_cmd(a: &PlotArgs) -> Result<(), String> {
    use wallimpact::report::figures::{make_figures, FigureOptions, FIGURE_NAMES};
    if a.only.as_deref() == Some("list") {
        println!("{}", FIGURE_NAMES.join("\n"));
        return Ok(());
    }
    let opts = FigureOptions {
        tables_dir: a.tables.clone(),
        out_dir: a.out.clone(),
        only: a.only.as_deref().map(|s| comma_list(s).map(str::to_string).collect()),
        quick: a.quick,
    };
    let written = make_figures(&opts, &mut |msg| eprintln!("plot: {msg}")).map_err(|e| e.to_string())?;
    for w in written {
        eprintln!("wrote {}", w.display());
    }
    Ok(())
}

fn merge_cmd(a: &MergeArgs) -> Result<(), String> {
    let paths: Vec<&std::path::Path> = a.journals.iter().map(|p| p.as_path()).collect();
    let (spec, results) = wallimpact::sweep::merge_journals(&paths).map_err(|e| e.to_string())?;
    let notes = format!("merged from {} shard journals", paths.len());
    write_sweep_table(&spec, &results, Some(notes), &a.out, &a.csv)
}

#[derive(Args, Debug)]
struct RunArgs {
    #[command(flatten)]
    params: ParamArgs,
    /// Impact speed [m/s].
    #[arg(long, allow_hyphen_values = true)]
    speed: f64,
    /// Impact angle from the wall plane [degrees]: 0 = grazing, 90 = head-on.
    #[arg(long, default_value_t = 90.0)]
    angle_deg: f64,
    /// Spin about +y, the normal of the impact plane [rad/s]; positive makes the contact point move backwards (−x).
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    spin_y: f64,
    /// Spin about the direction of motion v̂ [rad/s].
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    spin_par: f64,
    /// Spin about y × v̂ (in the impact plane, normal to v) [rad/s].
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    spin_per: f64,
    /// Wall kind: elastic, sticky (captures APIs that touch it) or sticky-damping (Table 1's literal API–wall damping).
    #[arg(long, default_value = "elastic")]
    wall: WallKind,
    /// Number of APIs of the full lattice [count] (0 = bare carrier); default: the preset's (882 for table1).
    #[arg(long, conflicts_with = "alpha")]
    apis: Option<u32>,
    /// Degree of coverage α of Eq. 8 [fraction, 0–1]: sets the full lattice's API count (table1: 0.5 = 882).
    #[arg(long)]
    alpha: Option<f64>,
    /// Fraction of the full lattice's APIs kept on the carrier [0–1, default 1]: the lattice
    /// (of --apis / --alpha / the preset's count) is built, then randomly thinned to
    /// round(coverage × count) APIs, the subset drawn from --seed.
    #[arg(long)]
    coverage: Option<f64>,
    /// Coulomb friction coefficient μ [-] (default: the preset's, 0.3).
    #[arg(long)]
    friction: Option<f64>,
    /// Carrier diameter [µm] (default: the preset's, 100 for table1): the preset's density,
    /// Eq. 8 coverage and surface energy are kept (docs/design.md §8), so the API count and
    /// F_c follow the size (table1: 338 APIs at 60 µm, 1682 at 140 µm).
    #[arg(long)]
    carrier_diameter_um: Option<f64>,
    /// Multiplies every damping coefficient γn, γt [-]; 0 switches damping off.
    #[arg(long)]
    damping_scale: Option<f64>,
    /// Switch adhesion off (F_c = 0).
    #[arg(long)]
    no_adhesion: bool,
    /// Carrier–API adhesion force F_c [N] (overrides the preset).
    #[arg(long)]
    adhesion_force: Option<f64>,
    /// Seed of the lattice orientation [integer].
    #[arg(long, default_value_t = 0)]
    seed: u64,
    #[command(flatten)]
    dem: DemArgs,
    /// Extra readings of η after t_off, comma-separated [µs]; an empty string gives none.
    #[arg(long, default_value = "0,1,2,5")]
    readings_us: String,
    /// Hard cap on simulated time, a safeguard [µs].
    #[arg(long, default_value_t = 100.0)]
    max_time_us: f64,
    /// Write snapshots (positions, velocities, radii) as JSON lines to FILE.
    #[arg(long, value_name = "FILE")]
    dump: Option<std::path::PathBuf>,
    /// Interval between snapshots for --dump [ns].
    #[arg(long, default_value_t = 50.0)]
    dump_every_ns: f64,
    /// Print the full outcome as one JSON object (otherwise a short summary).
    #[arg(long)]
    json: bool,
}

fn build_config(a: &RunArgs) -> Result<ImpactConfig, String> {
    let mut params = a.params.load()?;
    if let Some(d_um) = a.carrier_diameter_um {
        params = params.with_carrier_diameter(d_um / 1e6).map_err(|e| format!("--carrier-diameter-um: {e}"))?;
    }
    if let Some(mu) = a.friction {
        params.friction = mu;
    }
    if let Some(s) = a.damping_scale {
        if !(s.is_finite() && s >= 0.0) {
            return Err(format!("--damping-scale must be >= 0, got {s}"));
        }
        for d in [&mut params.damping, &mut params.sticky_api_wall_damping] {
            d.normal *= s;
            d.tangential *= s;
        }
    }
    if let Some(f) = a.adhesion_force {
        params.adhesion_force_n = f;
    }
    if a.no_adhesion {
        params.adhesion_force_n = 0.0;
    }
    let api_count = match a.alpha {
        Some(c) if !(c.is_finite() && (0.0..=1.0).contains(&c)) => {
            return Err(format!("--alpha must lie in [0, 1], got {c}"))
        }
        Some(c) => Some(params.api_count_for_coverage(c)),
        None => a.apis,
    };
    let settings = a.dem.settings(parse_readings_us(&a.readings_us)?, Some(a.max_time_us), true)?;
    Ok(ImpactConfig {
        params,
        speed_m_s: a.speed,
        angle_rad: a.angle_deg.to_radians(),
        spin_y_rad_s: a.spin_y,
        spin_par_rad_s: a.spin_par,
        spin_per_rad_s: a.spin_per,
        wall: a.wall,
        api_count,
        coverage: a.coverage.unwrap_or(1.0),
        seed: a.seed,
        settings,
    })
}

fn run(a: &RunArgs) -> Result<(), String> {
    use wallimpact::report::impact;
    let cfg = build_config(a)?;
    let out = match &a.dump {
        Some(path) => impact::simulate_to_dump_file(&cfg, path, a.dump_every_ns * 1e-9).map_err(|e| e.to_string())?,
        None => dem::simulate(&cfg).map_err(|e| e.to_string())?,
    };
    if a.json {
        println!("{}", serde_json::to_string(&out).map_err(|e| e.to_string())?);
    } else {
        print!("{}", impact::summary(&cfg, a.angle_deg, &out));
    }
    Ok(())
}

#[derive(Args, Debug)]
struct ReboundAccuracyArgs {
    /// Tables (comma list of files) with rebound grids (format 2).
    #[arg(
        long,
        default_value = "tables/table1-elastic.json,tables/table1-sticky.json,tables/tong2015-elastic.json,tables/table1-elastic-coverage.json"
    )]
    tables: String,
    /// Random points per table [count].
    #[arg(long, default_value_t = 100)]
    points: usize,
    /// Seed of the point placement.
    #[arg(long, default_value_t = 11)]
    seed: u64,
}

fn rebound_accuracy_cmd(a: &ReboundAccuracyArgs) -> Result<(), String> {
    let mut rows = Vec::new();
    for name in comma_list(&a.tables) {
        let m = wallimpact::model::table::TableModel::load(name).map_err(|e| e.to_string())?;
        rows.push(
            wallimpact::report::rebound::rebound_errors(&m, name, a.points, a.seed, &mut |s| eprintln!("{s}"))
                .map_err(|e| e.to_string())?,
        );
    }
    println!("<!-- printed by: {} -->", command_line());
    print!("{}", wallimpact::report::rebound::markdown(&rows));
    Ok(())
}

#[derive(Args, Debug)]
struct HistoryJoinArgs {
    /// The history table to write (JSON).
    #[arg(long, value_name = "FILE")]
    out: std::path::PathBuf,
    /// The history slices, in increasing bare share, the first at 0.
    #[arg(required = true, value_name = "SLICE")]
    slices: Vec<std::path::PathBuf>,
}

#[derive(Args, Debug)]
struct SettledCheckArgs {
    /// Tables to check (comma list of files).
    #[arg(long, default_value = "tables/table1-elastic.json,tables/table1-sticky.json,tables/tong2015-elastic.json")]
    tables: String,
    /// Random non-boundary grid nodes per table [count].
    #[arg(long, default_value_t = 20)]
    nodes: usize,
    /// How long after the table's reading η is read again [µs].
    #[arg(long, default_value_t = 50.0)]
    later_us: f64,
    /// Seed of the node draw.
    #[arg(long, default_value_t = 11)]
    seed: u64,
    /// Cache of the runs (JSON lines).
    #[arg(long, default_value = "target/settled-check-cache.jsonl")]
    cache: std::path::PathBuf,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
}

fn settled_check_cmd(a: &SettledCheckArgs) -> Result<(), String> {
    use wallimpact::report::settled_check;
    if !(a.later_us.is_finite() && a.later_us > 0.0) {
        return Err(format!("--later-us must be a positive number of µs, got {}", a.later_us));
    }
    println!("<!-- printed by: {} -->", command_line());
    for name in comma_list(&a.tables) {
        let t = wallimpact::model::table::Table::load(name).map_err(|e| e.to_string())?;
        let d = settled_check::settled_check(&t, a.nodes, a.later_us * 1e-6, a.seed, &a.cache, !a.quiet)
            .map_err(|e| format!("{name}: {e}"))?;
        println!("\n### {name}\n");
        print!("{}", settled_check::report(name, a.later_us * 1e-6, t.orientation_seeds().len(), &d));
    }
    Ok(())
}

#[derive(Args, Debug)]
struct BandArgs {
    /// The table to name its band in (rewritten in place, its CSV export untouched).
    #[arg(long, value_name = "FILE")]
    table: std::path::PathBuf,
    /// The same sweep at the low end of the range.
    #[arg(long, value_name = "FILE")]
    low: std::path::PathBuf,
    /// The same sweep at the high end of the range.
    #[arg(long, value_name = "FILE")]
    high: std::path::PathBuf,
    /// The `dem_settings` key the ends differ in.
    #[arg(long, default_value = "rolling_resistance")]
    parameter: String,
}

fn band_cmd(a: &BandArgs) -> Result<(), String> {
    let t = wallimpact::model::table::band::attach_band(&a.table, &a.low, &a.high, &a.parameter)
        .map_err(|e| e.to_string())?;
    t.write_json(&a.table).map_err(|e| e.to_string())?;
    let b = t.band().expect("attached");
    eprintln!(
        "wrote {}: band of {} = {} ({}) … {} ({})",
        a.table.display(),
        b.parameter,
        b.low.value,
        b.low.file,
        b.high.value,
        b.high.file
    );
    Ok(())
}

fn history_join_cmd(a: &HistoryJoinArgs) -> Result<(), String> {
    use wallimpact::model::table::{AxisName, Grid, HistoryTable, Table};
    let grids = a.slices.iter().map(Grid::load).collect::<Result<Vec<_>, _>>().map_err(|e| e.to_string())?;
    if grids.iter().any(|g| g.has_axis(AxisName::CarrierDiameter)) {
        // Slices of carriers of every size (`sweep --history --carrier-diameter-um …`): one
        // format-4 inhaler table, history × diameter × remaining × speed × angle × spin.
        let names: Vec<String> = a.slices.iter().map(|p| p.display().to_string()).collect();
        let t = Grid::join_history_slices(&grids, &names).map_err(|e| e.to_string())?;
        t.write_json(&a.out).map_err(|e| e.to_string())?;
        eprintln!(
            "wrote {} (format 4, bare-share slices {:?}, {})",
            a.out.display(),
            t.nodes(AxisName::History),
            t.checksum()
        );
        return Ok(());
    }
    let slices = a.slices.iter().map(Table::load).collect::<Result<Vec<_>, _>>().map_err(|e| e.to_string())?;
    let t = HistoryTable::from_slices(&slices).map_err(|e| e.to_string())?;
    t.write_json(&a.out).map_err(|e| e.to_string())?;
    eprintln!("wrote {} (bare-share slices {:?}, {})", a.out.display(), t.bare_share(), t.checksum());
    Ok(())
}

#[derive(Args, Debug)]
struct RepeatCompareArgs {
    /// The coverage-aware table (made by `sweep --coverages …`).
    #[arg(long, value_name = "FILE")]
    table: std::path::PathBuf,
    /// Conditions, comma list of SPEED:ANGLE_DEG:SPIN_Y (m/s, degrees, rad/s): one sequence of
    /// --impacts equal impacts each. Empty ("") for changing sequences only.
    #[arg(long, default_value = "5:45:0,10:45:0,20:20:0", allow_hyphen_values = true)]
    cases: String,
    /// A sequence of changing conditions, SPEED:ANGLE_DEG:SPIN_Y per impact joined by `/`, e.g.
    /// 10:90:0/5:45:0/20:20:0/2:70:0/10:45:0 (repeatable; --impacts impacts each).
    #[arg(long, allow_hyphen_values = true)]
    sequence: Vec<String>,
    /// A history table (`history-join`): its chain through (remaining, history) is compared too.
    #[arg(long, value_name = "FILE")]
    history_table: Option<std::path::PathBuf>,
    /// Successive impacts K [count].
    #[arg(long, default_value_t = 5)]
    impacts: u32,
    /// DEM seeds (comma list): one agglomerate each.
    #[arg(long, default_value = "1,2")]
    seeds: String,
    /// Write the figure to BASE.png and BASE.svg.
    #[arg(long, value_name = "BASE")]
    figure: Option<std::path::PathBuf>,
    /// No progress lines on stderr.
    #[arg(long)]
    quiet: bool,
}

fn repeat_compare_cmd(a: &RepeatCompareArgs) -> Result<(), String> {
    use wallimpact::report::repeat::{self, RepeatCase};
    let model = wallimpact::model::table::TableModel::load(&a.table).map_err(|e| e.to_string())?;
    let history = match &a.history_table {
        Some(p) => Some(wallimpact::model::table::HistoryTableModel::load(p).map_err(|e| e.to_string())?),
        None => None,
    };
    let seeds = parse_seeds(&a.seeds)?;
    let case = |c: &str, what: &str| -> Result<RepeatCase, String> {
        let (v, a, w) = parse_condition(c, what)?;
        Ok(RepeatCase { speed_m_s: v, angle_rad: a.to_radians(), spin_y_rad_s: w })
    };
    if a.impacts == 0 {
        return Err("--impacts must be at least 1".into());
    }
    let mut sequences = Vec::new();
    for c in comma_list(&a.cases).filter(|c| !c.is_empty()) {
        sequences.push(vec![case(c, "--cases")?; a.impacts as usize]);
    }
    for s in &a.sequence {
        let seq = s.split('/').map(|c| case(c.trim(), "--sequence")).collect::<Result<Vec<_>, _>>()?;
        if seq.len() != a.impacts as usize {
            return Err(format!("--sequence `{s}` has {} impacts, --impacts says {}", seq.len(), a.impacts));
        }
        sequences.push(seq);
    }
    if sequences.is_empty() {
        return Err("give --cases or --sequence".into());
    }
    let mut progress = |s: &str| {
        if !a.quiet {
            eprintln!("{s}");
        }
    };
    let rows =
        repeat::compare(&model, history.as_ref(), &sequences, &seeds, &mut progress).map_err(|e| e.to_string())?;
    let name = a.table.display().to_string();
    let hname = a.history_table.as_ref().map(|p| p.display().to_string());
    println!("<!-- printed by: {} -->", command_line());
    print!("{}", repeat::markdown(&rows, &name, hname.as_deref()));
    if let Some(base) = &a.figure {
        let source = vec![format!("table {name}; DEM seeds {}; made by: {}", a.seeds, command_line())];
        for f in wallimpact::report::figures::write_line_figure(&repeat::figure(&rows, source), base)
            .map_err(|e| e.to_string())?
        {
            eprintln!("wrote {}", f.display());
        }
    }
    Ok(())
}

#[derive(Args, Debug)]
struct RepeatArgs {
    #[command(flatten)]
    params: ParamArgs,
    /// Wall kind: elastic, sticky or sticky-damping (the same wall at every impact).
    #[arg(long, default_value = "elastic")]
    wall: WallKind,
    /// Impact speed of every impact [m/s] (or give --sequence).
    #[arg(long, allow_hyphen_values = true, required_unless_present = "sequence")]
    speed: Option<f64>,
    /// Changing conditions instead: SPEED:ANGLE_DEG:SPIN_Y per impact joined by `/`, e.g.
    /// 10:90:0/5:45:0/20:20:0 (overrides --speed, --angle-deg, --spin-y and --impacts).
    #[arg(long, allow_hyphen_values = true)]
    sequence: Option<String>,
    /// Impact angle from the wall plane [degrees]: 0 = grazing, 90 = head-on.
    #[arg(long, default_value_t = 90.0)]
    angle_deg: f64,
    /// Spin about +y at every impact [rad/s] (the carrier is given this spin anew at each wall).
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    spin_y: f64,
    /// Successive impacts K per seed [count].
    #[arg(long, default_value_t = 5)]
    impacts: u32,
    /// Seeds, one agglomerate each (comma list of integers): lattice orientation, thinning, tumbles.
    #[arg(long, default_value = "1")]
    seeds: String,
    /// Number of APIs of the full lattice [count]; default: the preset's (882 for table1).
    #[arg(long)]
    apis: Option<u32>,
    /// Fraction of the full lattice kept on the carrier at impact 1 [0–1].
    #[arg(long, default_value_t = 1.0)]
    coverage: f64,
    /// Keep the orientation between impacts (no tumble): the stripped face meets the next wall.
    #[arg(long)]
    no_reorient: bool,
    #[command(flatten)]
    dem: DemArgs,
    /// Also write every impact (summary and full outcome) as one JSON object to FILE.
    #[arg(long, value_name = "FILE")]
    json: Option<std::path::PathBuf>,
    /// No progress lines on stderr.
    #[arg(long)]
    quiet: bool,
}

fn repeat_cmd(a: &RepeatArgs) -> Result<(), String> {
    use wallimpact::report::repeat_series;
    let params = a.params.load()?;
    let seeds = parse_seeds(&a.seeds)?;
    if seeds.is_empty() {
        return Err("--seeds: give at least one seed".into());
    }
    // Only the main reading: each impact stops at t_off + settle.
    let settings = a.dem.settings(vec![], None, true)?;
    let mut cfg = ImpactConfig::new(params, a.speed.unwrap_or(0.0), a.angle_deg.to_radians());
    cfg.spin_y_rad_s = a.spin_y;
    cfg.wall = a.wall;
    cfg.api_count = a.apis;
    cfg.coverage = a.coverage;
    cfg.settings = settings;
    let opts = dem::RepeatOptions { impacts: a.impacts, reorient: !a.no_reorient };
    let total = a.sequence.as_ref().map_or(a.impacts, |s| s.split('/').count() as u32);
    let mut progress = |seed: u64, r: &dem::RepeatImpact| {
        if !a.quiet {
            eprintln!(
                "repeat: seed {seed} impact {}/{}: {} APIs on, η {:.4}, {} left ({:.3} s)",
                r.impact, total, r.apis_before, r.detached_fraction, r.apis_after, r.outcome.wall_time_s
            );
        }
    };
    let series = match &a.sequence {
        Some(text) => {
            let seq = text.split('/').map(|c| parse_condition(c, "--sequence")).collect::<Result<Vec<_>, _>>()?;
            repeat_series::run_sequence(&cfg, &seq, !a.no_reorient, &seeds, &mut progress)
        }
        None => repeat_series::run(&cfg, opts, a.angle_deg, &seeds, &mut progress),
    }
    .map_err(|e| e.to_string())?;
    println!("<!-- printed by: {} -->", command_line());
    print!("{}", series.markdown());
    if let Some(path) = &a.json {
        let text = serde_json::to_string_pretty(&series.json(&command_line())).map_err(|e| e.to_string())?;
        wallimpact::report::write_text(path, &(text + "\n")).map_err(|e| e.to_string())?;
        eprintln!("wrote {}", path.display());
    }
    Ok(())
}

#[derive(Args, Debug)]
struct DtStudyArgs {
    #[command(flatten)]
    params: ParamArgs,
    /// Wall kind: elastic, sticky or sticky-damping.
    #[arg(long, default_value = "elastic")]
    wall: WallKind,
    /// Candidate safety factors s [-], comma list; each is compared at s/4, s/2, s, 2s.
    #[arg(long, default_value = "1,0.5")]
    candidates: String,
    /// Orientation seeds (comma list): every safety value runs every node at each; η of a node
    /// is their mean, its orientation spread max − min over them (two or more for the node
    /// bound of the rule).
    #[arg(long, default_value = "1,2")]
    seeds: String,
    #[command(flatten)]
    grid: GridArgs,
    /// The impacts' DEM settings (the reading, μ_r, …); the step is the study's (--candidates):
    /// --dt-safety is refused. With `--reading settled` η is judged at t_off + --settle-us and
    /// at the settled end.
    #[command(flatten)]
    dem: DemArgs,
    /// Hard cap on each impact's simulated time [µs] (default: the engine's 100 µs).
    #[arg(long)]
    max_time_us: Option<f64>,
    /// Speeds of the bare-carrier Hertz check [m/s].
    #[arg(long, default_value = "1,10,20")]
    hertz_speeds: String,
    /// Angles of the bare-carrier Hertz check [degrees].
    #[arg(long, default_value = "90,45")]
    hertz_angles_deg: String,
    /// Only the Hertz check (no grid).
    #[arg(long)]
    skip_grid: bool,
    /// Cache of finished grid runs (JSON lines).
    #[arg(long, default_value = "target/dt-study-cache.jsonl")]
    cache: std::path::PathBuf,
    /// Write the whole study (every node and run, every comparison) as JSON to FILE.
    #[arg(long, value_name = "FILE")]
    json: Option<std::path::PathBuf>,
    /// Write every run as CSV to FILE.
    #[arg(long, value_name = "FILE")]
    csv: Option<std::path::PathBuf>,
    /// Worker threads [count] (default: all cores).
    #[arg(long)]
    threads: Option<usize>,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
}

fn dt_study_cmd(a: &DtStudyArgs) -> Result<(), String> {
    use wallimpact::report::dt_study;
    use wallimpact::sweep::axis::parse_axis;
    let axis = |s: &str, name: &str| parse_axis(s).map_err(|e| format!("--{name}: {e}"));
    let degrees = |s: &str, name: &str| axis(s, name).map(|v| v.iter().map(|d| d.to_radians()).collect::<Vec<_>>());
    let (speeds_m_s, angles_rad, spins_y_rad_s) = a.grid.axes()?;
    if a.dem.dt_safety != DemSettings::default().dt_safety {
        return Err(
            "dt-study sets the step itself: give the safety factors to compare with --candidates, not --dt-safety"
                .into(),
        );
    }
    let opts = dt_study::StudyOptions {
        params: a.params.load()?.validate().map_err(|e| e.to_string())?,
        wall: a.wall,
        candidates: axis(&a.candidates, "candidates")?,
        seeds: parse_seeds(&a.seeds)?,
        speeds_m_s,
        angles_rad,
        spins_y_rad_s,
        settings: a.dem.settings(vec![], a.max_time_us, false)?,
        hertz_speeds_m_s: axis(&a.hertz_speeds, "hertz-speeds")?,
        hertz_angles_rad: degrees(&a.hertz_angles_deg, "hertz-angles-deg")?,
        skip_grid: a.skip_grid,
        cache: Some(a.cache.clone()),
        progress: !a.quiet,
    };
    if let Some(t) = a.threads {
        rayon::ThreadPoolBuilder::new().num_threads(t).build_global().map_err(|e| e.to_string())?;
    }
    let report = dt_study::run(&opts).map_err(|e| e.to_string())?;
    println!("<!-- printed by: {} -->", command_line());
    print!("{}", dt_study::markdown(&report));
    if let Some(path) = &a.json {
        let text = serde_json::to_string(&report).map_err(|e| e.to_string())?;
        wallimpact::report::write_text(path, &(text + "\n")).map_err(|e| e.to_string())?;
        eprintln!("wrote {}", path.display());
    }
    if let Some(path) = &a.csv {
        wallimpact::report::write_text(path, &dt_study::csv(&report)).map_err(|e| e.to_string())?;
        eprintln!("wrote {}", path.display());
    }
    Ok(())
}

#[derive(Args, Debug)]
struct ReadingStudyArgs {
    /// Journal of an elastic-wall sweep that recorded readings (--readings-us).
    elastic: PathBuf,
    /// Journal of the same sweep on the sticky wall (for the Fig. 7 check).
    #[arg(long)]
    sticky: Option<PathBuf>,
    /// Reading time T* after t_off [µs] to check the paper at; default: the reading with the
    /// smallest mean |DEM − closed form| above 7 m/s.
    #[arg(long)]
    t_star_us: Option<f64>,
    /// Write the figures (PNG and SVG) as BASE-vs-time and BASE-vs-angle.
    #[arg(long, value_name = "BASE")]
    figures: Option<PathBuf>,
}

fn reading_study_cmd(a: &ReadingStudyArgs) -> Result<(), String> {
    use wallimpact::report::reading::{self, ReadingSweep};
    let e = ReadingSweep::load(&a.elastic).map_err(|e| e.to_string())?;
    let s = a.sticky.as_deref().map(ReadingSweep::load).transpose().map_err(|e| e.to_string())?;
    let cf = wallimpact::model::closed_form::ClosedForm::new(e.spec.params.clone()).map_err(|e| e.to_string())?;
    let t_star = a.t_star_us.map(|t| t * 1e-6);
    println!("<!-- printed by: {} -->", command_line());
    print!("{}", reading::markdown(&e, s.as_ref(), &cf, t_star));
    if let Some(base) = &a.figures {
        for f in reading::write_figures(&e, &cf, t_star, base).map_err(|e| e.to_string())? {
            eprintln!("wrote {}", f.display());
        }
    }
    Ok(())
}

#[derive(Args, Debug)]
struct SettledStudyArgs {
    /// Journals of finished sweeps at the settled reading (any μ_r, either wall).
    #[arg(required = true, value_name = "JOURNAL")]
    journals: Vec<PathBuf>,
    /// Write the figure of η against μ_r (PNG and SVG) at BASE.
    #[arg(long, value_name = "BASE")]
    figure: Option<PathBuf>,
}

fn settled_study_cmd(a: &SettledStudyArgs) -> Result<(), String> {
    use wallimpact::report::settled;
    let rows = settled::load(&a.journals).map_err(|e| e.to_string())?;
    // the binary by its name, not this machine's path to it (a figure's caption reruns)
    let cmd = format!("wallimpact-dem {}", std::env::args().skip(1).collect::<Vec<_>>().join(" "));
    print!("{}", settled::report(&rows, &cmd));
    if let Some(base) = &a.figure {
        for f in settled::write_figure(&rows, &cmd, base).map_err(|e| e.to_string())? {
            eprintln!("wrote {}", f.display());
        }
    }
    Ok(())
}

#[derive(Args, Debug)]
struct CascadeArgs {
    #[command(flatten)]
    params: ParamArgs,
    /// Wall kind: elastic, sticky or sticky-damping.
    #[arg(long, default_value = "elastic")]
    wall: WallKind,
    /// Impacts as SPEED:ANGLE_DEG, comma list (w_y = 0).
    #[arg(long, default_value = "1:90,10:45,20:10")]
    points: String,
    /// Lattice orientation seeds (comma list).
    #[arg(long, default_value = "1,2")]
    seeds: String,
    /// Follow each impact to t_off + this [µs].
    #[arg(long, default_value_t = 50.0)]
    until_us: f64,
    /// Sample interval [µs].
    #[arg(long, default_value_t = 1.0)]
    every_us: f64,
    /// Reading times of the markdown table [µs], comma list.
    #[arg(long, default_value = "2,10,25,50")]
    table_at_us: String,
    /// Write the figure (PNG and SVG) of each point as BASE-<speed>-<angle>.
    #[arg(long, value_name = "BASE")]
    figure: Option<PathBuf>,
    #[arg(long)]
    quiet: bool,
}

fn cascade_cmd(a: &CascadeArgs) -> Result<(), String> {
    use wallimpact::report::cascade;
    let params = a.params.load()?;
    let seeds = parse_seeds(&a.seeds)?;
    let points = comma_list(&a.points)
        .map(|c| match c.split_once(':').map(|(v, d)| (v.trim().parse::<f64>(), d.trim().parse::<f64>())) {
            Some((Ok(v), Ok(d))) if v > 0.0 && (0.0..=90.0).contains(&d) => Ok((v, d.to_radians())),
            _ => Err(format!("--points: `{c}` is not SPEED:ANGLE_DEG (e.g. 10:45)")),
        })
        .collect::<Result<Vec<_>, _>>()?;
    let at = comma_list(&a.table_at_us)
        .map(|t| t.trim().parse::<f64>().map(|x| x * 1e-6).map_err(|_| format!("--table-at-us: `{t}` is not a number")))
        .collect::<Result<Vec<_>, _>>()?;
    if !(a.until_us > 0.0 && a.every_us > 0.0 && a.every_us <= a.until_us) {
        return Err("--until-us and --every-us must be positive, --every-us ≤ --until-us".into());
    }
    let quiet = a.quiet;
    let mut progress = |s: &str| {
        if !quiet {
            eprintln!("{s}");
        }
    };
    let rows = cascade::study(&params, a.wall, &points, &seeds, a.until_us * 1e-6, a.every_us * 1e-6, &mut progress)
        .map_err(|e| e.to_string())?;
    println!("<!-- printed by: {} -->", command_line());
    print!("{}", cascade::markdown(&params, &rows, &at));
    if let Some(base) = &a.figure {
        for f in cascade::write_figures(&rows, &points, base).map_err(|e| e.to_string())? {
            eprintln!("wrote {}", f.display());
        }
    }
    Ok(())
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match &cli.command {
        Commands::Run(a) => run(a),
        Commands::Eval(a) => eval_cmd(a),
        Commands::Sweep(a) => sweep_cmd(a),
        Commands::Merge(a) => merge_cmd(a),
        Commands::Accuracy(a) => accuracy_cmd(a),
        Commands::CostVsError(a) => cost_vs_error_cmd(a),
        Commands::Fit(a) => fit_cmd(a),
        Commands::Plot(a) => plot_cmd(a),
        Commands::Repeat(a) => repeat_cmd(a),
        Commands::RepeatCompare(a) => repeat_compare_cmd(a),
        Commands::HistoryJoin(a) => history_join_cmd(a),
        Commands::Band(a) => band_cmd(a),
        Commands::SettledCheck(a) => settled_check_cmd(a),
        Commands::ReboundAccuracy(a) => rebound_accuracy_cmd(a),
        Commands::DtStudy(a) => dt_study_cmd(a),
        Commands::ReadingStudy(a) => reading_study_cmd(a),
        Commands::SettledStudy(a) => settled_study_cmd(a),
        Commands::Cascade(a) => cascade_cmd(a),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("wallimpact-dem: {e}");
            ExitCode::FAILURE
        }
    }
}
