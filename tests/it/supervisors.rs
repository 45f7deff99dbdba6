//! The supervisor interface: the world selects the supervisor, a user's
//! own supervisor or planner runs in the same loop, and the shipped
//! trapezoidal baseline keeps its limits and reaches its goal.

use std::cell::Cell;
use std::process::Command;

use itersteer::mtc::{CapProfile, Limits, State, Trajectory};
use itersteer::scenario::{run, run_with, MemoryRecorder, Outcome, RunOptions, RunSummary};
use itersteer::steer::trapezoid::END_TOLERANCE;
use itersteer::steer::{
    ActiveView, PeriodicSupervisor, PlanTask, Planner, Replan, Supervisor, TrapezoidPlanner,
};
use itersteer::world::{Override, SupervisorKind, World};

fn world(file: &str, set: &[&str]) -> World {
    let overrides: Vec<Override> = set.iter().map(|s| s.parse().unwrap()).collect();
    World::load_with(format!("worlds/{file}.toml"), &overrides).unwrap()
}

fn arrival(summary: &RunSummary) -> f64 {
    match summary.outcome {
        Outcome::GoalReached { time } => time,
        other => panic!("{other:?}"),
    }
}

const LIMITS: Limits = Limits {
    v_max: 1.0,
    v_min: 0.0,
    a_max: 0.5,
    a_min: -0.5,
    j_max: 1.0,
};

fn trapezoid(start: State, goal: State, caps: &[(f64, f64)]) -> Trajectory {
    let caps = CapProfile::from_steps(caps).unwrap();
    let task = PlanTask {
        start,
        goal,
        limits: LIMITS,
        caps: &caps,
        ts: 0.01,
    };
    TrapezoidPlanner.plan(&task).unwrap()
}

#[test]
fn a_trapezoid_plan_runs_from_its_start_to_rest_at_the_goal_within_the_limits() {
    let start = State::new(0.0, 0.3, 0.2);
    let p = trapezoid(start, State::at_rest(10.0), &[(0.0, 1.0)]);
    assert_eq!(p.start(), start);
    let end = p.end();
    assert!(
        (end.s - 10.0).abs() < 0.02 && end.s >= 10.0 - END_TOLERANCE,
        "{end:?}"
    );
    assert!(end.v.abs() < 1e-3 && end.a.abs() < 1e-2, "{end:?}");
    let e = p.continuous_extremes();
    assert!(e.v_max <= LIMITS.v_max + 1e-9 && e.v_min >= -1e-9, "{e:?}");
    assert!(e.a_max <= LIMITS.a_max + 1e-9 && e.a_min >= LIMITS.a_min - 1e-9);
    assert!(e.j_abs_max <= LIMITS.j_max + 1e-9);
    // It cruises at the cap, as a trapezoid does.
    assert!(e.v_max > 0.99, "{e:?}");
}

#[test]
fn a_trapezoid_plan_slows_to_a_lower_cap_before_it_starts() {
    let p = trapezoid(
        State::at_rest(0.0),
        State::at_rest(20.0),
        &[(0.0, 1.0), (10.0, 0.3), (14.0, 1.0)],
    );
    let inside: Vec<f64> = p
        .states()
        .iter()
        .filter(|x| (10.0..14.0).contains(&x.s))
        .map(|x| x.v)
        .collect();
    assert!(!inside.is_empty());
    let fastest = inside.iter().fold(0.0_f64, |m, &v| m.max(v));
    assert!(fastest <= 0.3 * 1.01, "{fastest} m/s in the 0.3 m/s piece");
    // And speeds up again after it.
    assert!(p.states().iter().any(|x| x.s > 15.0 && x.v > 0.9));
}

#[test]
fn a_world_selects_its_supervisor() {
    let w = world("s_curve", &[]);
    assert_eq!(w.spec.supervisor.kind, SupervisorKind::Mtc);
    let mtc = run(&w, RunOptions::default(), &mut MemoryRecorder::default());
    let w = world("s_curve", &["supervisor.kind=trapezoid"]);
    assert_eq!(w.spec.supervisor.kind, SupervisorKind::Trapezoid);
    let trapezoid = run(&w, RunOptions::default(), &mut MemoryRecorder::default());
    assert!(mtc.passed && trapezoid.passed, "{mtc:?}\n{trapezoid:?}");
    // The baseline solves no LP and arrives later than the minimum-time plans.
    assert_eq!(trapezoid.lp_solves_max, 0);
    assert!(
        arrival(&trapezoid) > arrival(&mtc) + 1.0,
        "trapezoid {} s, MTC {} s",
        arrival(&trapezoid),
        arrival(&mtc)
    );
}

#[test]
fn an_unknown_supervisor_kind_is_refused_with_the_choices() {
    let err = World::load_with(
        "worlds/s_curve.toml",
        &["supervisor.kind=rrt".parse().unwrap()],
    )
    .unwrap_err()
    .to_string();
    assert_eq!(
        err,
        "worlds/s_curve.toml (with --set supervisor.kind=rrt):36:8: in [supervisor]: \
         unknown variant `rrt`, expected `mtc` or `trapezoid`"
    );
}

/// A user's supervisor: the trapezoidal one, counting what the loop asks.
struct Counting {
    inner: PeriodicSupervisor<TrapezoidPlanner>,
    replans: Cell<u32>,
    references: Cell<u64>,
}

impl Supervisor for Counting {
    fn due(&self, step: u64, estimated: State) -> bool {
        self.inner.due(step, estimated)
    }
    fn replan(&mut self, step: u64, estimated: State, sigma: State) -> Replan {
        self.replans.set(self.replans.get() + 1);
        self.inner.replan(step, estimated, sigma)
    }
    fn reference(&self, step: u64) -> Option<(State, f64)> {
        self.references.set(self.references.get() + 1);
        self.inner.reference(step)
    }
    fn active(&self) -> Option<ActiveView<'_>> {
        self.inner.active()
    }
}

#[test]
fn run_with_puts_a_users_supervisor_into_the_loop() {
    let w = world("s_curve", &[]);
    let mut mine = Counting {
        inner: PeriodicSupervisor::new(&w, TrapezoidPlanner),
        replans: Cell::new(0),
        references: Cell::new(0),
    };
    let mut rec = MemoryRecorder::default();
    let summary = run_with(&w, RunOptions::default(), &mut mine, &mut rec);
    assert!(summary.passed, "{summary:?}");
    assert_eq!(mine.replans.get(), summary.replans);
    assert_eq!(rec.replans.len() as u32, summary.replans);
    // One reference per physics step, the last one included.
    let steps = (arrival(&summary) / w.spec.sim.dt).round() as u64 + 1;
    assert_eq!(mine.references.get(), steps);
    // The same supervisor chosen by the world gives the same run.
    let chosen = world("s_curve", &["supervisor.kind=trapezoid"]);
    let by_world = run(
        &chosen,
        RunOptions::default(),
        &mut MemoryRecorder::default(),
    );
    assert_eq!(arrival(&by_world), arrival(&summary));
    assert_eq!(by_world.replans, summary.replans);
}

#[test]
fn a_periodic_supervisor_replans_every_period_until_its_final_approach() {
    let w = world("s_curve", &["supervisor.kind=trapezoid"]);
    let mut rec = MemoryRecorder {
        keep_steps: true,
        ..MemoryRecorder::default()
    };
    run(&w, RunOptions::default(), &mut rec);
    let period = (w.spec.supervisor.replan_period / w.spec.sim.dt).round() as u64;
    let dt = w.spec.sim.dt;
    let l = w.limits();
    let approach = l.v_max / l.a_max + l.a_max / l.j_max;
    let near = |s: f64| w.goal_s - s < w.spec.supervisor.min_replan_distance;
    let replanned: Vec<u64> = rec.replans.iter().map(|(r, _)| r.step).collect();
    // The time the plan active before `step` has left, s.
    let left = |step: u64| {
        let (r, head) = rec
            .replans
            .iter()
            .rev()
            .find(|(r, _)| r.step < step)
            .unwrap();
        head.as_ref().unwrap().duration() - (step - r.step) as f64 * dt
    };
    let mut periods = 0;
    for x in rec
        .steps
        .iter()
        .filter(|x| x.step % period == 0 && x.step > 0)
    {
        let expected = !near(x.estimate.s) && left(x.step) >= approach;
        assert_eq!(replanned.contains(&x.step), expected, "step {}", x.step);
        periods += usize::from(expected);
    }
    assert!(periods > 50, "{periods} periodic replans");
    assert!(
        periods < rec.steps.len() / period as usize - 5,
        "no final approach"
    );
    for (r, head) in &rec.replans {
        assert!(
            !near(r.measured.s),
            "replan at step {} near the goal",
            r.step
        );
        assert_eq!(head.as_ref().unwrap().start(), r.measured);
    }
}

#[test]
fn a_sweep_compares_supervisors_side_by_side() {
    let out = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("supervisor_sweep");
    let _ = std::fs::remove_dir_all(&out);
    let o = Command::new(env!("CARGO_BIN_EXE_itersteer"))
        .args([
            "sweep",
            "worlds/s_curve.toml",
            "--set",
            "supervisor.kind=mtc,trapezoid",
        ])
        .args([
            "--record",
            "none",
            "--quiet",
            "--out",
            out.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let table = String::from_utf8(o.stdout).unwrap();
    let rows: Vec<&str> = table.lines().filter(|l| l.starts_with("s-curve")).collect();
    assert_eq!(rows.len(), 2, "{table}");
    assert!(
        rows[0].starts_with("s-curve supervisor.kind=mtc "),
        "{table}"
    );
    assert!(
        rows[1].starts_with("s-curve supervisor.kind=trapezoid "),
        "{table}"
    );
    let json = std::fs::read_to_string(out.join("results.json")).unwrap();
    let results: serde_json::Value = serde_json::from_str(&json).unwrap();
    let ends: Vec<f64> = results["cases"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c["duration"].as_f64().unwrap())
        .collect();
    assert_eq!(ends.len(), 2);
    assert!(ends[1] > ends[0], "{ends:?}");
}
