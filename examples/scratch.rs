use itersteer::mtc::*;
fn main() {
    for ts in [0.01, 0.001] {
        for n in 1..=3 {
            let r = paper_example(n, ts).unwrap();
            for f in [Formulation::Sparse, Formulation::Dense] {
                if ts < 0.005 && f == Formulation::Dense {
                    continue;
                }
                let t0 = std::time::Instant::now();
                let p = plan(&r, &PlannerSettings::default().formulation(f)).unwrap();
                let dt = t0.elapsed();
                let e = p.trajectory.end();
                println!("ex{n} ts={ts} {f:?}: kf*={} tf={:.4} solves={} cont={:?} guess={} {:?} err=({:.1e},{:.1e},{:.1e}) {:?} ext={:?}", p.kf_star, p.tf(), p.lp_solves(), p.stats.continuous_time, p.stats.first_guess, p.stats.minimality, e.s-r.goal.s, e.v-r.goal.v, e.a-r.goal.a, dt, p.continuous_extremes());
                for pr in &p.stats.probes {
                    println!("    {:?}", pr);
                }
            }
        }
    }
}
