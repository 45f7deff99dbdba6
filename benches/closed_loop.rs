//! Closed-loop run time: simulated seconds per wall second, and the
//! planner's share. `cargo bench --bench closed_loop`.

use std::time::Duration;

use criterion::measurement::WallTime;
use criterion::{criterion_group, criterion_main, BenchmarkGroup, BenchmarkId, Criterion};
use itersteer::record::live::{LiveChannel, LiveServer, LiveSettings};
use itersteer::record::ros2::Distro;
use itersteer::record::RecordSettings;
use itersteer::scenario::{run, McapRecorder, NullRecorder, Ros2Recorder, RunOptions};
use itersteer::world::World;

/// One run's speed, printed beside criterion's timing.
fn print_speed(label: &str, summary: &itersteer::scenario::RunSummary) {
    let wall = summary.timing.wall.as_secs_f64();
    eprintln!(
        "{label}: {:.1} s simulated, {:.2} s wall, {:.1}x real time, planner {:.0} % ({} replans, {:.2} LP solves each)",
        summary.duration,
        wall,
        summary.duration / wall,
        100.0 * summary.timing.planner_total() / wall,
        summary.replans,
        summary.lp_solves_mean
    );
}

/// A shipped world file's path.
fn world_file(name: &str) -> String {
    format!(
        "{}/worlds/{name}.toml",
        concat!(env!("CARGO_MANIFEST_DIR"), "/..")
    )
}

fn closed_loop(c: &mut Criterion) {
    let mut group = c.benchmark_group("closed_loop");
    group
        .sample_size(10)
        .measurement_time(Duration::from_secs(20));
    for name in ["paper_example_1", "corridor", "s_curve", "realistic_robot"] {
        let world = World::load(std::path::Path::new(&world_file(name))).unwrap();
        print_speed(name, &run(&world, RunOptions::default(), &mut NullRecorder));
        group.bench_with_input(BenchmarkId::new("run", name), &world, |b, w| {
            b.iter(|| run(w, RunOptions::default(), &mut NullRecorder))
        });
    }
    // The trapezoidal baseline on the S-curve: the loop with a planner
    // that solves no LP (`supervisor.kind = "trapezoid"`).
    let set = ["supervisor.kind=trapezoid".parse().unwrap()];
    let world = World::load_with(std::path::Path::new(&world_file("s_curve")), &set).unwrap();
    print_speed(
        "s_curve trapezoid",
        &run(&world, RunOptions::default(), &mut NullRecorder),
    );
    group.bench_function("run_trapezoid/s_curve", |b| {
        b.iter(|| run(&world, RunOptions::default(), &mut NullRecorder))
    });
    let world = World::load(std::path::Path::new(&world_file("s_curve"))).unwrap();
    recorded(&mut group, &world);
    served(&mut group, &world);
    group.finish();
}

/// The S-curve's run recorded to MCAP and as a ROS 2 bag's file (Jazzy),
/// in memory: the cost of recording. The bag's target is at least 0.9
/// times the speed of the default recording.
fn recorded(group: &mut BenchmarkGroup<'_, WallTime>, world: &World) {
    let mcap = |w: &World| {
        let sink = std::io::Cursor::new(Vec::with_capacity(1 << 20));
        let mut mcap = McapRecorder::new(sink, w, 1, RecordSettings::default()).unwrap();
        let summary = run(w, RunOptions::default(), &mut mcap);
        mcap.finish(&summary).unwrap().into_inner().len()
    };
    group.bench_function("run_recorded/s_curve", |b| b.iter(|| mcap(world)));
    let bag = |w: &World| {
        let sink = std::io::Cursor::new(Vec::with_capacity(1 << 20));
        let settings = RecordSettings::default();
        let mut bag = Ros2Recorder::new(sink, "b_0.mcap", (w, 1), Distro::Jazzy, settings).unwrap();
        let summary = run(w, RunOptions::default(), &mut bag);
        let (sink, contents) = bag.finish(&summary).unwrap();
        (sink.into_inner().len(), contents.metadata_yaml().len())
    };
    let mcap_bytes = mcap(world);
    let (bag_bytes, yaml_bytes) = bag(world);
    println!(
        "s_curve: default recording {mcap_bytes} bytes; ROS 2 bag {bag_bytes} bytes + metadata.yaml {yaml_bytes} bytes"
    );
    group.bench_function("run_bag/s_curve", |b| b.iter(|| bag(world).0));
}

/// The S-curve's run served live as well (`run --live`), unpaced and with
/// no viewer: the cost of handing every message to the WebSocket server.
fn served(group: &mut BenchmarkGroup<'_, WallTime>, world: &World) {
    let settings = LiveSettings::default()
        .with_address("127.0.0.1:0")
        .with_rate(1e9);
    let topics = itersteer::record::topics(world, &RecordSettings::default());
    let server = LiveServer::start(&settings, &LiveChannel::of_topics(&topics)).unwrap();
    group.bench_function("run_served/s_curve", |b| {
        b.iter(|| {
            let sink = std::io::Cursor::new(Vec::with_capacity(1 << 20));
            let mut mcap = McapRecorder::new(sink, world, 1, RecordSettings::default())
                .unwrap()
                .with_mirror(server.publisher());
            let summary = run(world, RunOptions::default(), &mut mcap);
            mcap.finish(&summary).unwrap().into_inner().len()
        })
    });
}

/// The yardstick: a scenario of about a minute, replanning at
/// 10 Hz, with the full and the adaptive horizon sampling.
fn closed_loop_minute(c: &mut Criterion) {
    let mut long = c.benchmark_group("closed_loop_minute");
    long.sample_size(10)
        .measurement_time(Duration::from_secs(60));
    let text = std::fs::read_to_string(world_file("figure_eight"))
        .unwrap()
        .replace("replan_period = 0.2", "replan_period = 0.1");
    let world = World::parse(&text, "figure_eight_10hz.toml").unwrap();
    print_speed(
        "figure_eight at 10 Hz (full sampling)",
        &run(&world, RunOptions::default(), &mut NullRecorder),
    );
    long.bench_function("figure_eight_10hz", |b| {
        b.iter(|| run(&world, RunOptions::default(), &mut NullRecorder))
    });
    // The adaptive sampling is coarser far from the goal.
    let adaptive = World::parse(
        &text.replace(
            "[supervisor]\n",
            "[supervisor]\nhorizon_sampling = \"adaptive\"\n",
        ),
        "figure_eight_10hz_adaptive.toml",
    )
    .unwrap();
    assert_eq!(
        adaptive.spec.supervisor.horizon_sampling,
        itersteer::world::HorizonSampling::Adaptive
    );
    print_speed(
        "figure_eight at 10 Hz, adaptive sampling",
        &run(&adaptive, RunOptions::default(), &mut NullRecorder),
    );
    long.bench_function("figure_eight_10hz_adaptive", |b| {
        b.iter(|| run(&adaptive, RunOptions::default(), &mut NullRecorder))
    });
    long.finish();
}

/// Plans under the speed cap: the 120 m zigzag and the 567 m route, whose
/// replans plan one leg each.
fn closed_loop_route(c: &mut Criterion) {
    let mut routes = c.benchmark_group("closed_loop_route");
    routes
        .sample_size(10)
        .measurement_time(Duration::from_secs(40));
    for name in ["zigzag_route", "long_route"] {
        let world = World::load(std::path::Path::new(&world_file(name))).unwrap();
        print_speed(name, &run(&world, RunOptions::default(), &mut NullRecorder));
        routes.bench_with_input(BenchmarkId::new("run", name), &world, |b, w| {
            b.iter(|| run(w, RunOptions::default(), &mut NullRecorder))
        });
    }
    routes.finish();
}

/// One physics step of each estimator on the realistic robot's readings:
/// the cost of the estimate stage.
fn estimator_step(c: &mut Criterion) {
    use itersteer::estimate::{Actuation, Estimator, Kalman, Raw};
    use itersteer::path::Pose;
    use itersteer::sim::{Sensors, TrueState};
    let world = World::load(std::path::Path::new(&world_file("realistic_robot"))).unwrap();
    let mut sensors = Sensors::new(&world, 1);
    let readings: Vec<_> = (0..2000)
        .map(|k| {
            let t = k as f64 * 1e-3;
            sensors.read(&TrueState {
                pose: Pose {
                    x: 0.1 * t * t,
                    y: 0.0,
                    theta: 0.0,
                },
                v_forward: 0.2 * t,
                v_lateral: 0.0,
                omega: 0.0,
                a_forward: 0.2,
            })
        })
        .collect();
    let mut group = c.benchmark_group("estimator");
    let run_all = |e: &mut dyn Estimator| {
        for (k, r) in readings.iter().enumerate() {
            std::hint::black_box(e.estimate(r));
            e.actuated(Actuation {
                v: 0.2 * k as f64 * 1e-3,
                a: 0.2,
                omega: 0.0,
            });
        }
    };
    group.bench_function("kalman_2000_steps", |b| {
        b.iter(|| run_all(&mut Kalman::new(&world)))
    });
    group.bench_function("raw_2000_steps", |b| {
        b.iter(|| run_all(&mut Raw::new(&world)))
    });
    group.finish();
}

criterion_group!(
    benches,
    closed_loop,
    closed_loop_minute,
    closed_loop_route,
    estimator_step
);
criterion_main!(benches);
