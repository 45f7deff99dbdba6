//! Plan one minimum-time velocity profile with the MTC planner and look at it.
//! `cargo run --example 01_plan_a_profile`

use itersteer::mtc::{plan, Limits, PlanRequest, PlannerSettings, State};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    // From rest at s = 0 to rest at s = 2 m: v ≤ 0.8 m/s, |a| ≤ 0.5 m/s², |j| ≤ 1 m/s³.
    let limits = Limits::symmetric(0.8, 0.5, 1.0).with_v_min(0.0);
    let request = PlanRequest::new(
        State::new(0.0, 0.0, 0.0),
        State::new(2.0, 0.0, 0.0),
        limits,
        0.01, // Ts, s
    );
    let plan = plan(&request, &PlannerSettings::default())?;
    println!(
        "kf* = {} steps, tf = {:.2} s, {} LP solves",
        plan.kf_star,
        plan.tf(),
        plan.lp_solves()
    );

    // The exact motion between samples, every half second.
    for k in 0..=(plan.tf() / 0.5).floor() as usize {
        let (x, jerk) = plan.evaluate(k as f64 * 0.5);
        println!(
            "t = {:4.1} s  s = {:.3} m  v = {:.3} m/s  a = {:+.3} m/s²  j = {:+.2} m/s³",
            k as f64 * 0.5,
            x.s,
            x.v,
            x.a,
            jerk
        );
    }
    let extremes = plan.continuous_extremes();
    assert!(extremes.v_max <= limits.v_max + 1e-6 && extremes.j_abs_max <= limits.j_max + 1e-9);
    let end = plan.trajectory.end();
    assert!((end.s - 2.0).abs() < 1e-6 && end.v.abs() < 1e-6);
    Ok(())
}
