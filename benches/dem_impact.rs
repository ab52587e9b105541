//! Cost of one whole DEM impact (scene build + time stepping + outcome), table1, 883 spheres,
//! 45°, no spin (DESIGN §7 "one DEM impact, table1, 883 spheres"; docs/dem-performance.md).
//! Run: `cargo bench --bench dem_impact`. Side by side with LIGGGHTS: scripts/liggghts-compare.sh.

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use std::time::Duration;
use wallimpact::dem::{self, ImpactConfig, WallKind};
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
}

criterion_group!(benches, bench);
criterion_main!(benches);
