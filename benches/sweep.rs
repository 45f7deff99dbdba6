//! Sweep throughput: the shipped suite (every world once, its own seed) on
//! `--jobs 1` and `--jobs 2`; drawing a randomized world; and one whole
//! falsification (search and shrinking) on 2 jobs. `cargo bench --bench
//! sweep`.

use std::path::{Path, PathBuf};
use std::time::Duration;

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use itersteer::scenario::sweep::{run_case, world_files, Format, RecordPolicy, Sweep};
use rayon::prelude::*;

fn sweep(c: &mut Criterion) {
    let files =
        world_files(&Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/..")).join("worlds")).unwrap();
    let sweep = Sweep::new(&files, &[], None).unwrap();
    let out = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/..")).join("target/bench-sweep");
    let mut group = c.benchmark_group("sweep_shipped_suite");
    group
        .sample_size(10)
        .measurement_time(Duration::from_secs(40));
    for jobs in [1, 2] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(jobs)
            .build()
            .unwrap();
        group.bench_with_input(BenchmarkId::new("jobs", jobs), &jobs, |b, _| {
            b.iter(|| {
                pool.install(|| {
                    sweep
                        .cases
                        .par_iter()
                        .map(|case| {
                            run_case(
                                &sweep.worlds[case.variant],
                                case,
                                (RecordPolicy::None, Format::Mcap),
                                &out,
                                &|| false,
                            )
                            .ok
                        })
                        .filter(|ok| *ok)
                        .count()
                })
            })
        });
    }
    group.finish();
}

/// Drawing one world of the randomized S-curve (substitution, parse and
/// validation), and a falsification that finds and shrinks its failure
/// (seed 8: 21 search runs, 53 shrinking runs).
fn falsify(c: &mut Criterion) {
    let path = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/.."))
        .join("worlds/randomized_s_curve.toml");
    let world = itersteer::world::World::load(&path).unwrap();
    let mut group = c.benchmark_group("randomized_s_curve");
    group.bench_function("draw_world", |b| {
        let mut seed = 0;
        b.iter(|| {
            seed += 1;
            world.at_seed(seed).unwrap().sampled.len()
        })
    });
    group
        .sample_size(10)
        .measurement_time(Duration::from_secs(60));
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .unwrap();
    let settings = itersteer::scenario::falsify::Settings::default().with_seed(8);
    group.bench_function("falsify_seed8_jobs2", |b| {
        b.iter(|| {
            pool.install(|| {
                let f = itersteer::scenario::falsify::falsify(&world, &settings, &|_, _| {});
                f.unwrap().shrunk.unwrap().runs
            })
        })
    });
    group.finish();
}

criterion_group!(benches, sweep, falsify);
criterion_main!(benches);
