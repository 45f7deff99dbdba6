//! Closed-loop run time: simulated seconds per wall second, and the
//! planner's share. `cargo bench --bench closed_loop`.

use std::time::Duration;

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use itersteer::scenario::{run, NullRecorder, RunOptions};
use itersteer::world::World;

fn closed_loop(c: &mut Criterion) {
    let mut group = c.benchmark_group("closed_loop");
    group
        .sample_size(10)
        .measurement_time(Duration::from_secs(20));
    for name in ["paper_example_1", "corridor", "s_curve"] {
        let path = format!("{}/worlds/{name}.toml", env!("CARGO_MANIFEST_DIR"));
        let world = World::load(std::path::Path::new(&path)).unwrap();
        let summary = run(&world, RunOptions::default(), &mut NullRecorder);
        let wall = summary.timing.wall.as_secs_f64();
        eprintln!(
            "{name}: {:.1} s simulated, {:.2} s wall, {:.1}x real time, planner {:.0} % ({} replans)",
            summary.duration,
            wall,
            summary.duration / wall,
            100.0 * summary.timing.planner_total() / wall,
            summary.replans
        );
        group.bench_with_input(BenchmarkId::new("run", name), &world, |b, w| {
            b.iter(|| run(w, RunOptions::default(), &mut NullRecorder))
        });
    }
    group.finish();
}

criterion_group!(benches, closed_loop);
criterion_main!(benches);
