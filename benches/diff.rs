//! `itersteer diff` on two 60 s recordings: the figure-eight (67 s
//! simulated) recorded twice, at replan periods 0.2 s and 0.5 s, read back
//! from their bytes and compared, as the CLI does. `cargo bench --bench
//! diff`.

use std::io::Cursor;
use std::path::Path;

use criterion::{criterion_group, criterion_main, Criterion};
use itersteer::record::diff::{compare, Tolerances};
use itersteer::record::{read::read, RecordSettings};
use itersteer::scenario::{run, McapRecorder, RunOptions};
use itersteer::world::{Override, World};

fn recording(period: &str) -> Vec<u8> {
    let file =
        Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/..")).join("worlds/figure_eight.toml");
    let set: Override = format!("supervisor.replan_period={period}")
        .parse()
        .unwrap();
    let world = World::load_with(file, &[set]).unwrap();
    let options = RunOptions::default();
    let mut rec = McapRecorder::new(
        Cursor::new(Vec::new()),
        &world,
        world.spec.sim.seed,
        RecordSettings::default(),
    )
    .unwrap();
    let summary = run(&world, options, &mut rec);
    assert!(summary.duration > 60.0);
    rec.finish(&summary).unwrap().into_inner()
}

fn diff(c: &mut Criterion) {
    let (a, b) = (recording("0.2"), recording("0.5"));
    let mut group = c.benchmark_group("diff");
    group.sample_size(20);
    group.bench_function("figure_eight_67s_two_periods", |bench| {
        bench.iter(|| {
            let (ra, rb) = (read(&a).unwrap(), read(&b).unwrap());
            compare(&ra, &rb, &Tolerances::default()).same
        })
    });
    group.finish();
    eprintln!(
        "recordings: {:.1} MB and {:.1} MB",
        a.len() as f64 / 1e6,
        b.len() as f64 / 1e6
    );
}

criterion_group!(benches, diff);
criterion_main!(benches);
