//! `wallimpact-dem`: the DEM generator. A thin shell: parse → library call → print.
//! Subcommands live in [`Commands`]; each has its own args struct and function, so that
//! further subcommands (sweep, merge, plot) are added beside `run` without touching it.

use clap::{Args, Parser, Subcommand};
use std::io::Write;
use std::process::ExitCode;

use wallimpact::dem::{self, DemSettings, ImpactConfig, WallKind};
use wallimpact::params::ParamSet;

#[derive(Parser)]
#[command(name = "wallimpact-dem", version, about = "DEM of a carrier–API agglomerate hitting a wall (DESIGN §3)")]
struct Cli {
    #[command(subcommand)]
    command: Commands,
}

#[derive(Subcommand)]
enum Commands {
    /// Simulate one impact and print its outcome (η, its parts, restitution, cost).
    Run(RunArgs),
}

#[derive(Args, Debug)]
struct RunArgs {
    /// Parameter preset: table1 (the paper's Table 1) or tong2015 (the paper's Sec. 3).
    #[arg(long, default_value = "table1")]
    preset: String,
    /// JSON file with a full parameter set (a serialised `ParamSet`); overrides --preset.
    #[arg(long, value_name = "FILE")]
    params: Option<std::path::PathBuf>,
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
    /// Number of APIs [count] (0 = bare carrier); default: the preset's (882 for table1).
    #[arg(long, conflicts_with = "coverage")]
    apis: Option<u32>,
    /// Coverage α of Eq. 8 [fraction, 0–1]; sets the API count.
    #[arg(long)]
    coverage: Option<f64>,
    /// Coulomb friction coefficient μ [-] (default: the preset's, 0.3).
    #[arg(long)]
    friction: Option<f64>,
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
    /// η is read at t_off + settle [µs].
    #[arg(long, default_value_t = 2.0)]
    settle_us: f64,
    /// Extra readings of η after t_off, comma-separated [µs]; an empty string gives none.
    #[arg(long, default_value = "0,1,2,5")]
    readings_us: String,
    /// Time-step safety factor: dt = dt_safety × τ_min of the stiffest contact [-].
    #[arg(long, default_value_t = 0.5)]
    dt_safety: f64,
    /// Hard cap on simulated time, a safeguard [µs].
    #[arg(long, default_value_t = 100.0)]
    max_time_us: f64,
    /// Rolling-resistance coefficient μ_r [-] (0 = off, as in the paper).
    #[arg(long, default_value_t = 0.0)]
    rolling_resistance: f64,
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
    let mut params = match &a.params {
        Some(path) => {
            let text = std::fs::read_to_string(path).map_err(|e| format!("cannot read {}: {e}", path.display()))?;
            serde_json::from_str::<ParamSet>(&text).map_err(|e| format!("bad parameter file {}: {e}", path.display()))?
        }
        None => ParamSet::preset(&a.preset).map_err(|e| e.to_string())?,
    };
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
    let api_count = match a.coverage {
        Some(c) if !(c.is_finite() && (0.0..=1.0).contains(&c)) => return Err(format!("--coverage must lie in [0, 1], got {c}")),
        Some(c) => Some(params.api_count_for_coverage(c)),
        None => a.apis,
    };
    let readings_after_off_s = a
        .readings_us
        .split(',')
        .map(str::trim)
        .filter(|s| !s.is_empty())
        .map(|s| s.parse::<f64>().map(|x| x * 1e-6).map_err(|e| format!("bad --readings-us entry `{s}`: {e}")))
        .collect::<Result<Vec<_>, _>>()?;
    let settings = DemSettings {
        settle_s: a.settle_us * 1e-6,
        dt_safety: a.dt_safety,
        max_time_s: a.max_time_us * 1e-6,
        rolling_resistance: a.rolling_resistance,
        readings_after_off_s,
        ..DemSettings::default()
    };
    Ok(ImpactConfig {
        params,
        speed_m_s: a.speed,
        angle_rad: a.angle_deg.to_radians(),
        spin_y_rad_s: a.spin_y,
        spin_par_rad_s: a.spin_par,
        spin_per_rad_s: a.spin_per,
        wall: a.wall,
        api_count,
        seed: a.seed,
        settings,
    })
}

fn run(a: &RunArgs) -> Result<(), String> {
    let cfg = build_config(a)?;
    let out = match &a.dump {
        Some(path) => {
            let f = std::fs::File::create(path).map_err(|e| format!("cannot create {}: {e}", path.display()))?;
            let mut w = std::io::BufWriter::new(f);
            let mut err: Option<String> = None;
            let mut sink = |s: &dem::Snapshot| {
                if err.is_none() {
                    if let Err(e) = serde_json::to_writer(&mut w, s).map_err(|e| e.to_string()).and_then(|_| writeln!(w).map_err(|e| e.to_string())) {
                        err = Some(e);
                    }
                }
            };
            let out = dem::simulate_with_dump(&cfg, a.dump_every_ns * 1e-9, &mut sink).map_err(|e| e.to_string())?;
            if let Some(e) = err {
                return Err(format!("writing {}: {e}", path.display()));
            }
            w.flush().map_err(|e| e.to_string())?;
            out
        }
        None => dem::simulate(&cfg).map_err(|e| e.to_string())?,
    };
    if a.json {
        println!("{}", serde_json::to_string(&out).map_err(|e| e.to_string())?);
    } else {
        let opt = |x: Option<f64>| x.map_or("n/a".to_string(), |v| format!("{v:.4}"));
        println!(
            "{} {} m/s {}° wall {}: η = {:.4} (north {:.4}, south {:.4}), deposited {:.4}",
            cfg.params.name, cfg.speed_m_s, a.angle_deg, cfg.wall, out.detached_fraction, out.north_fraction, out.south_fraction, out.deposited_fraction
        );
        for r in &out.readings {
            println!("  η at t_off + {:.1} µs: {:.4}", r.after_off_s * 1e6, r.detached_fraction);
        }
        println!(
            "  e_n {}  e_t {}  contact {:.4} µs  max overlap/radius {:.3}",
            opt(out.restitution_normal),
            opt(out.restitution_tangential),
            out.contact_duration_s * 1e6,
            out.max_overlap_over_radius
        );
        println!(
            "  dt {:.3e} s ({}), {} steps, {:.3} µs simulated, {:.3} s wall{}",
            out.dt_s,
            out.step_rule.limiting,
            out.steps,
            out.simulated_time_s * 1e6,
            out.wall_time_s,
            if out.hit_time_cap { "  [HIT TIME CAP]" } else { "" }
        );
    }
    Ok(())
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match &cli.command {
        Commands::Run(a) => run(a),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("wallimpact-dem: {e}");
            ExitCode::FAILURE
        }
    }
}
