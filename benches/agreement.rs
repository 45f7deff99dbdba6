//! The certified search against the LP-only search on 10 000 seeded random
//! cases (`tests/it/common/random_plans.rs`; CI runs the first 2 000): every
//! `kf*` must agree; reported are the share decided without an LP, how often
//! each proof decided `kf*` and `kf* − 1`, and what the plans cost.
//!
//! `cargo bench --bench agreement` (about 7 minutes on 2 cores; the LP-only
//! reference takes most of it).

#[path = "../tests/it/common/random_plans.rs"]
mod random_plans;

use std::time::{Duration, Instant};

use itersteer::mtc::{plan, Method, PlanError, PlannerSettings, Proof};

const CASES: u64 = 10_000;

fn main() {
    let certified = PlannerSettings::default().max_steps(3000);
    let lp = certified.method(Method::Lp).smooth_lp_jerk(false); // kf* only
    let (mut planned, mut without_lp, mut disagreements) = (0u64, 0u64, 0u64);
    let (mut by_certificate, mut below_bound) = (0u64, 0u64);
    let (mut time_certified, mut time_lp) = (Duration::ZERO, Duration::ZERO);
    let mut time_with_lp = Duration::ZERO;
    for index in 0..CASES {
        let request = random_plans::case(1, index);
        let t0 = Instant::now();
        let ours = plan(&request, &certified);
        let t1 = Instant::now();
        let reference = plan(&request, &lp);
        let t2 = Instant::now();
        match (&ours, &reference) {
            (Ok(a), Ok(b)) => {
                planned += 1;
                time_certified += t1 - t0;
                time_lp += t2 - t1;
                if a.lp_solves() == 0 {
                    without_lp += 1;
                } else {
                    time_with_lp += t1 - t0;
                }
                by_certificate +=
                    u64::from(a.stats.feasible_by(a.kf_star) == Some(Proof::Certificate));
                below_bound += u64::from(a.stats.infeasible_by() == Some(Proof::LowerBound));
                if a.kf_star != b.kf_star {
                    disagreements += 1;
                    eprintln!(
                        "case {index}: kf* {} against {}: {request:?}",
                        a.kf_star, b.kf_star
                    );
                }
            }
            (Err(a), Err(b)) if refused(a) && refused(b) => {}
            _ => {
                disagreements += 1;
                eprintln!("case {index}: {ours:?} against {reference:?}");
            }
        }
    }
    let share = |n: u64| 100.0 * n as f64 / planned as f64;
    let mean = |t: Duration, n: u64| t.as_secs_f64() * 1e3 / n.max(1) as f64;
    println!("{CASES} cases, {planned} planned, {disagreements} disagreements on kf*");
    println!(
        "decided without an LP: {without_lp} ({:.1} %)",
        share(without_lp)
    );
    println!(
        "kf* by a certificate: {by_certificate} ({:.1} %)",
        share(by_certificate)
    );
    println!(
        "kf* - 1 below the lower bound: {below_bound} ({:.1} %)",
        share(below_bound)
    );
    println!(
        "mean plan time: certified {:.3} ms (those with an LP {:.3} ms), LP-only {:.3} ms",
        mean(time_certified, planned),
        mean(time_with_lp, planned - without_lp),
        mean(time_lp, planned)
    );
    assert_eq!(
        disagreements, 0,
        "the certified search disagrees with the LP"
    );
}

fn refused(e: &PlanError) -> bool {
    matches!(
        e,
        PlanError::NoFeasibleHorizon { .. } | PlanError::HorizonTooShort { .. }
    )
}
