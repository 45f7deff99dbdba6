mod common;
use common::random_plans::case;
use itersteer::mtc::{plan, PlannerSettings, Proof};
#[test]
fn share() {
    let s = PlannerSettings::default().max_steps(3000);
    let (mut n, mut gap, mut certfail, mut recov, mut goal_a) = (0, 0, 0, 0, 0);
    let mut shown = 0;
    for i in 0..2000 {
        let r = case(1, i);
        let Ok(p) = plan(&r, &s) else { continue };
        n += 1;
        if p.lp_solves() == 0 {
            continue;
        }
        if p.recovery.is_some() {
            recov += 1;
        }
        if r.goal.a != 0.0 {
            goal_a += 1;
        }
        if p.kf_star > p.stats.lower_bound {
            gap += 1;
        }
        if p.stats.feasible_by(p.kf_star) == Some(Proof::Lp) {
            certfail += 1;
            if shown < 6 && p.kf_star == p.stats.lower_bound {
                shown += 1;
                println!(
                    "certfail at lb: {r:?} kf {} lb {}",
                    p.kf_star, p.stats.lower_bound
                );
            }
        }
    }
    println!("n {n} gap {gap} certfail {certfail} recov {recov} goal_a {goal_a}");
}
