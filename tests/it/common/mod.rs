//! Checks shared by the planner's integration tests.
#![allow(dead_code)]

pub mod python;

use itersteer::mtc::{feasibility, Plan, PlanRequest, PlannerSettings};

/// The plan ends at the goal within `tol` in s, v and a.
pub fn assert_reaches_goal(request: &PlanRequest, plan: &Plan, tol: f64) {
    let end = plan.trajectory.end();
    let g = request.goal;
    assert!(
        (end.s - g.s).abs() <= tol && (end.v - g.v).abs() <= tol && (end.a - g.a).abs() <= tol,
        "end {end:?} misses goal {g:?} by more than {tol}"
    );
}

/// Every sample of the planned part is within the limits (plus `tol`), and
/// every jerk within its bound.
pub fn assert_sampled_limits(request: &PlanRequest, plan: &Plan, tol: f64) {
    let l = request.limits;
    for (k, x) in plan.trajectory.states().iter().enumerate() {
        assert!(
            x.v <= l.v_max + tol && x.v >= l.v_min - tol,
            "v[{k}] = {} outside limits",
            x.v
        );
        assert!(
            x.a <= l.a_max + tol && x.a >= l.a_min - tol,
            "a[{k}] = {} outside limits",
            x.a
        );
    }
    for (k, j) in plan.trajectory.jerk().iter().enumerate() {
        assert!(
            j.abs() <= l.j_max * (1.0 + 1e-12),
            "j[{k}] = {j} above j_max"
        );
    }
}

/// `kf* − 1` steps cannot do it: the LP at that horizon is infeasible.
pub fn assert_minimal(request: &PlanRequest, plan: &Plan, settings: &PlannerSettings) {
    assert!(
        plan.recovery.is_none(),
        "minimality is checked on plans without recovery"
    );
    if plan.kf_star == 0 {
        return;
    }
    let below = feasibility(request, plan.kf_star - 1, settings).expect("LP at kf* - 1 solves");
    assert!(
        !below.is_feasible(),
        "LP(kf* - 1 = {}) is feasible: kf* = {} is not minimal",
        plan.kf_star - 1,
        plan.kf_star
    );
}

/// Every `<text>` element's content of an SVG document, in order.
pub fn svg_texts(svg: &str) -> Vec<String> {
    use quick_xml::events::Event;
    let mut reader = quick_xml::Reader::from_str(svg);
    let (mut out, mut inside) = (Vec::new(), false);
    loop {
        match reader.read_event().unwrap() {
            Event::Start(e) if e.name().as_ref() == b"text" => inside = true,
            Event::End(e) if e.name().as_ref() == b"text" => inside = false,
            Event::Text(t) if inside => out.push(t.decode().unwrap().trim().to_string()),
            Event::Eof => break,
            _ => {}
        }
    }
    out
}
pub mod random_plans;

/// Runs the `itersteer` binary with `args`.
pub fn itersteer(args: &[&str]) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_itersteer"))
        .args(args)
        .output()
        .unwrap()
}

/// An empty directory `name` under the tests' scratch directory.
pub fn fresh_dir(name: &str) -> std::path::PathBuf {
    let d = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Messages per topic of the MCAP file `path`, from its statistics.
pub fn message_counts(path: &std::path::Path) -> std::collections::BTreeMap<String, u64> {
    let bytes = std::fs::read(path).unwrap();
    let summary = mcap::Summary::read(&bytes).unwrap().unwrap();
    let stats = summary.stats.unwrap();
    summary
        .channels
        .iter()
        .map(|(id, c)| (c.topic.clone(), stats.channel_message_counts[id]))
        .collect()
}
