//! Planner benchmarks: the paper's examples (cold, hinted, replanning;
//! certified vs LP-only; sparse vs dense LP) and plan time against the
//! horizon `kf`; road plans of the shipped routes, with and without their
//! legs of varying cap.
//!
//! `cargo bench --bench planner`; `python3 benches/fit_growth.py` then fits
//! the growth exponent from criterion's estimates.

use std::time::Duration;

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use itersteer::mtc::continuous::rest_to_rest_min_time;
use itersteer::mtc::{
    feasibility, paper_example, plan, Formulation, Limits, Method, PlanRequest, PlannerSettings,
    State,
};

fn examples(c: &mut Criterion) {
    let mut group = c.benchmark_group("examples");
    group
        .sample_size(20)
        .measurement_time(Duration::from_secs(4));
    let certified = PlannerSettings::default();
    // The paper's search: LPs only, the feasibility LP's own sequence.
    let sparse = certified.method(Method::Lp).smooth_lp_jerk(false);
    // What the smoothing LP adds where an LP decides kf*.
    let smoothed = certified.method(Method::Lp);
    let ex1 = paper_example(1, 0.01).unwrap();
    group.bench_function("cold_sparse_smoothed/ex1/ts=0.01", |b| {
        b.iter(|| plan(&ex1, &smoothed).unwrap())
    });
    for ts in [0.01, 0.001] {
        for n in 1..=3u8 {
            let request = paper_example(n, ts).unwrap();
            let reference = plan(&request, &sparse).unwrap();
            let label = format!("ex{n}/ts={ts}");
            // A replan halfway along the plan, as the supervisor makes it.
            let half = reference.kf_star / 2;
            let replan = PlanRequest {
                start: reference.trajectory.states()[half],
                ..request
            }
            .with_kf_hint(reference.kf_star - half);
            for (method, settings) in [("certified", &certified), ("sparse", &sparse)] {
                group.bench_function(BenchmarkId::new(format!("cold_{method}"), &label), |b| {
                    b.iter(|| plan(&request, settings).unwrap())
                });
                group.bench_function(
                    BenchmarkId::new(format!("replan_half_{method}"), &label),
                    |b| b.iter(|| plan(&replan, settings).unwrap()),
                );
            }
        }
    }
    group.finish();

    // The dense form holds 2 kf² non-zeros: at Ts = 0.001 (kf ≈ 5000) that is
    // some 50 million, beyond a benchmark's patience, so it runs at 0.01 only.
    let mut dense_group = c.benchmark_group("examples_dense");
    dense_group
        .sample_size(10)
        .measurement_time(Duration::from_secs(20));
    let dense = sparse.formulation(Formulation::Dense);
    for n in 1..=3u8 {
        let request = paper_example(n, 0.01).unwrap();
        let kf = plan(&request, &sparse).unwrap().kf_star;
        let label = format!("ex{n}/ts=0.01");
        dense_group.bench_function(BenchmarkId::new("cold_dense", &label), |b| {
            b.iter(|| plan(&request, &dense).unwrap())
        });
        let hinted = request.with_kf_hint(kf);
        dense_group.bench_function(BenchmarkId::new("hinted_dense", &label), |b| {
            b.iter(|| plan(&hinted, &dense).unwrap())
        });
    }
    dense_group.finish();
}

/// The rest-to-rest distance whose optimum under example 1's limits takes
/// `steps` periods of 0.01 s.
fn distance_for_steps(steps: usize, limits: &Limits, ts: f64) -> f64 {
    let target = steps as f64 * ts - 0.5 * ts;
    let (mut lo, mut hi) = (1e-6, 1e4);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if rest_to_rest_min_time(mid, limits.v_max, limits.a_max, limits.j_max).time < target {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    lo
}

fn growth(c: &mut Criterion) {
    let mut group = c.benchmark_group("growth");
    group
        .sample_size(10)
        .measurement_time(Duration::from_secs(6));
    let ts = 0.01;
    let limits = Limits::symmetric(0.65, 0.5, 0.5);
    let certified = PlannerSettings::default();
    // The paper's search, without the smoothing LP.
    let lp = certified.method(Method::Lp).smooth_lp_jerk(false);
    let smoothed = certified.method(Method::Lp);
    for steps in [100usize, 300, 1000, 3000, 10000] {
        let d = distance_for_steps(steps, &limits, ts);
        let request = PlanRequest::new(State::at_rest(0.0), State::at_rest(d), limits, ts);
        let kf = plan(&request, &lp).unwrap().kf_star;
        assert_eq!(plan(&request, &certified).unwrap().lp_solves(), 0);
        group.bench_with_input(BenchmarkId::new("cold_certified", kf), &request, |b, r| {
            b.iter(|| plan(r, &certified).unwrap())
        });
        group.bench_with_input(BenchmarkId::new("cold_plan", kf), &request, |b, r| {
            b.iter(|| plan(r, &lp).unwrap())
        });
        group.bench_with_input(BenchmarkId::new("one_lp", kf), &request, |b, r| {
            b.iter(|| feasibility(r, kf, &lp).unwrap())
        });
        if steps <= 3000 {
            // The search plus the total-variation LP at kf*.
            group.bench_with_input(
                BenchmarkId::new("cold_plan_smoothed", kf),
                &request,
                |b, r| b.iter(|| plan(r, &smoothed).unwrap()),
            );
        }
    }
    group.finish();
}

/// The road plan of a world under its full limits: the legs of constant
/// cap (`plan_road`), then joined into legs of varying cap under the
/// tracking cap (`tighten`, the sequential LP), as the supervisor does
/// with its planning margin.
fn road(c: &mut Criterion) {
    use itersteer::mtc::{plan_road, tighten};
    use itersteer::steer::controller::ceiling_lead;
    use itersteer::world::{cap, World};
    let mut group = c.benchmark_group("road");
    group
        .sample_size(10)
        .measurement_time(Duration::from_secs(20));
    for name in ["s_curve", "figure_eight", "zigzag_route"] {
        let path = format!(
            "{}/worlds/{name}.toml",
            concat!(env!("CARGO_MANIFEST_DIR"), "/..")
        );
        let world = World::load(std::path::Path::new(&path)).unwrap();
        let lead = ceiling_lead(&world.limits());
        let (pieces, cells) = (cap::cap_profile(&world), cap::tracking_cap(&world, lead));
        let request = PlanRequest::new(
            State::at_rest(world.start_s),
            State::at_rest(world.goal_s),
            world.limits(),
            world.spec.supervisor.ts,
        );
        let settings = PlannerSettings::default().continuous_velocity_limit(true);
        let constant = plan_road(&request, &pieces, &settings).unwrap();
        let varying = tighten(constant.clone(), &request, &cells, &settings);
        eprintln!(
            "{name}: tf {:.2} s with legs of constant cap, {:.2} s joined ({} LP solves)",
            constant.tf(),
            varying.tf(),
            varying.lp_solves()
        );
        group.bench_function(BenchmarkId::new("constant", name), |b| {
            b.iter(|| plan_road(&request, &pieces, &settings).unwrap())
        });
        group.bench_function(BenchmarkId::new("varying", name), |b| {
            b.iter(|| tighten(constant.clone(), &request, &cells, &settings))
        });
    }
    group.finish();
}

criterion_group!(benches, examples, growth, road);
criterion_main!(benches);
