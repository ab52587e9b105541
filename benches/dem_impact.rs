//! Cost of one whole DEM impact (scene build + time stepping + outcome), table1, 883 spheres,
//! 45°, no spin (docs/design.md §7 "one DEM impact, table1, 883 spheres"; docs/dem-performance.md).
//! Run: `cargo bench --bench dem_impact`. Side by side with LIGGGHTS: scripts/liggghts-compare.sh.
//!
//! Groups: whole impacts with the run's default readings (to t_off + 5 µs) and as a table's
//! sweep runs them (to t_off + 2 µs only); and 100 steps of the agglomerate in free flight at
//! rest (882 live carrier–API contacts every step) per kernel path, for the cost per contact
//! per step (docs/dem-performance.md).

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use std::time::Duration;
use wallimpact::dem::{self, DevFlags, Engine, ImpactConfig, WallKind};
use wallimpact::params::ParamSet;

fn cfg(speed: f64, wall: WallKind) -> ImpactConfig {
    let mut c = ImpactConfig::new(ParamSet::table1(), speed, 45f64.to_radians());
    c.wall = wall;
    c
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("dem_impact_table1_45deg");
    g.sample_size(10).warm_up_time(Duration::from_secs(1)).measurement_time(Duration::from_secs(4));
    for (name, speed, wall) in [
        ("10ms_elastic", 10.0, WallKind::Elastic),
        ("10ms_sticky", 10.0, WallKind::Sticky),
        ("1ms_elastic", 1.0, WallKind::Elastic),
        ("20ms_elastic", 20.0, WallKind::Elastic),
    ] {
        let cfg = cfg(speed, wall);
        let o = dem::simulate(&cfg).expect("impact");
        eprintln!(
            "{name}: {} steps, dt {:.4e} s, {:.3} µs simulated, η {:.4}",
            o.steps,
            o.dt_s,
            o.simulated_time_s * 1e6,
            o.detached_fraction
        );
        g.bench_function(name, |b| b.iter(|| dem::simulate(black_box(&cfg)).expect("impact")));
    }
    g.finish();

    let mut g = c.benchmark_group("dem_impact_table1_45deg_table_reading");
    g.sample_size(10).warm_up_time(Duration::from_secs(1)).measurement_time(Duration::from_secs(4));
    for (name, speed) in [("1ms", 1.0), ("10ms", 10.0), ("20ms", 20.0)] {
        let mut cfg = cfg(speed, WallKind::Elastic);
        cfg.settings.readings_after_off_s = vec![];
        let o = dem::simulate(&cfg).expect("impact");
        eprintln!("{name} (t_off + 2 µs): {} steps, η {:.4}", o.steps, o.detached_fraction);
        g.bench_function(name, |b| b.iter(|| dem::simulate(black_box(&cfg)).expect("impact")));
    }
    g.finish();

    // 100 steps in free flight, every API at rest on the carrier: 882 live contacts per step.
    let mut g = c.benchmark_group("dem_100_steps_882_live_contacts");
    g.sample_size(20).warm_up_time(Duration::from_secs(1)).measurement_time(Duration::from_secs(3));
    for (name, flags) in [("default_path", ""), ("no_avx2", "no_avx2"), ("scalar_pairs", "scalar_pairs")] {
        let mut cfg = cfg(1.0, WallKind::Elastic);
        cfg.settings.initial_gap_m = 50e-6;
        cfg.settings.dev = DevFlags::parse(flags).unwrap();
        let path = Engine::new(&cfg).unwrap().kernel_path();
        eprintln!("{name}: kernel path {path:?}");
        g.bench_function(name, |b| {
            b.iter_batched(
                || Engine::new(&cfg).unwrap(),
                |mut e| {
                    for _ in 0..100 {
                        e.step();
                    }
                    e
                },
                criterion::BatchSize::LargeInput,
            )
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
