//! Sweep throughput: the shipped suite (every world once, its own seed) on
//! `--jobs 1` and `--jobs 2`. `cargo bench --bench sweep`.

use std::path::{Path, PathBuf};
use std::time::Duration;

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use itersteer::scenario::sweep::{run_case, world_files, RecordPolicy, Sweep};
use rayon::prelude::*;

fn sweep(c: &mut Criterion) {
    let files = world_files(&Path::new(env!("CARGO_MANIFEST_DIR")).join("worlds")).unwrap();
    let sweep = Sweep::new(&files, &[], None).unwrap();
    let out = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("target/bench-sweep");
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
                                RecordPolicy::None,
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

criterion_group!(benches, sweep);
criterion_main!(benches);
