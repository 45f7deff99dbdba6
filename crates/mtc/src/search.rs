//! The search over the horizon of the planner's module docs: a prober
//! that runs feasibility tests (a certificate first, then the LP) and
//! keeps their statistics, and the bracket that closes on `kf*`.

use super::certificate::{certify, Certificate};
use super::lp::{test_horizon, Feasibility, LpProbe, LpStatus, Proof, SampledProblem};
use super::planner::Minimality;
use super::{Method, PlanError, PlannerSettings};

/// Runs feasibility tests and keeps their statistics in order of `kf`
/// within each batch, so that the record does not depend on thread timing.
pub(crate) struct Prober<'a> {
    pub(crate) problem: &'a SampledProblem,
    pub(crate) settings: &'a PlannerSettings,
    pub(crate) probes: Vec<LpProbe>,
    /// Horizons whose certificate already failed (within the step gap):
    /// the search does not build it again.
    pub(crate) uncertified: Vec<usize>,
}

pub(crate) enum SearchError {
    Plan(PlanError),
    /// Every horizon up to the largest is infeasible; the violation there.
    Exhausted(f64),
}

impl Prober<'_> {
    pub(crate) fn run(&self, kf: usize) -> Result<(Feasibility, LpProbe), PlanError> {
        if self.settings.method == Method::Certified && !self.uncertified.contains(&kf) {
            if let Some(Certificate { jerk, violation }) =
                certify(self.problem, kf, self.settings.tolerance)
            {
                let probe = certified_probe(kf, violation);
                return Ok((Feasibility::Feasible { jerk, violation }, probe));
            }
        }
        test_horizon(
            self.problem,
            kf,
            self.settings.formulation,
            self.settings.tolerance,
            self.settings.max_solver_iterations,
        )
    }

    /// The first horizon of `lb ..= lb + gap` a certificate shows
    /// feasible, with its jerk; LPs are left to the search.
    pub(crate) fn within_gap(
        &mut self,
        lb: usize,
        gap: usize,
        max_steps: usize,
    ) -> Option<(usize, Vec<f64>)> {
        for kf in lb..=(lb + gap).min(max_steps) {
            if let Some(certificate) = certify(self.problem, kf, self.settings.tolerance) {
                self.probes.push(certified_probe(kf, certificate.violation));
                return Some((kf, certificate.jerk));
            }
            self.uncertified.push(kf);
        }
        None
    }

    /// The LPs solved so far.
    pub(crate) fn lp_solves(&self) -> usize {
        self.probes.iter().filter(|p| p.by == Proof::Lp).count()
    }

    pub(crate) fn one(&mut self, kf: usize) -> Result<Feasibility, SearchError> {
        let (verdict, probe) = self.run(kf).map_err(SearchError::Plan)?;
        self.probes.push(probe);
        Ok(verdict)
    }

    /// Tests `a < b` together, on two threads when the settings allow.
    pub(crate) fn two(
        &mut self,
        a: usize,
        b: usize,
    ) -> Result<(Feasibility, Feasibility), SearchError> {
        let (ra, rb) = if self.settings.parallel_probes {
            rayon::join(|| self.run(a), || self.run(b))
        } else {
            (self.run(a), self.run(b))
        };
        let (fa, pa) = ra.map_err(SearchError::Plan)?;
        let (fb, pb) = rb.map_err(SearchError::Plan)?;
        self.probes.push(pa);
        self.probes.push(pb);
        Ok((fa, fb))
    }
}

/// The record of a horizon a certificate showed feasible.
fn certified_probe(kf: usize, violation: f64) -> LpProbe {
    LpProbe {
        kf,
        by: Proof::Certificate,
        feasible: true,
        violation,
        iterations: 0,
        status: LpStatus::NotSolved,
        retried: false,
    }
}

/// The search of the module docs. `lb ≥ 1`, `lb ≤ g ≤ max_steps`.
pub(crate) fn search(
    prober: &mut Prober,
    lb: usize,
    g: usize,
    max_steps: usize,
) -> Result<(usize, Vec<f64>, Minimality), SearchError> {
    let mut bracket = Bracket {
        lo: lb - 1,
        lo_tested: false,
        hi: None,
        violation_at_lo: f64::INFINITY,
    };
    match bracket.guess(prober, lb, g)? {
        Walk::Down(from) => bracket.walk_down(prober, from)?,
        Walk::Up => bracket.walk_up(prober, g, max_steps)?,
        Walk::Bracketed => {}
    }
    bracket.bisect(prober)
}

/// What the search knows: `lo`, the largest horizon known infeasible (by
/// test, or by the lower bound), and `hi`, the smallest known feasible
/// with its jerk.
struct Bracket {
    lo: usize,
    /// Whether `lo` was tested, not only bounded.
    lo_tested: bool,
    hi: Option<(usize, Vec<f64>)>,
    /// The least violation at `lo`, for a search that runs out of steps.
    violation_at_lo: f64,
}

/// Where the search goes after its first guess.
enum Walk {
    /// `kf*` is below the feasible guess `from`.
    Down(usize),
    /// `kf*` is above the guess.
    Up,
    /// The guess is `kf*`, the step below it tested infeasible.
    Bracketed,
}

impl Bracket {
    fn feasible(&mut self, kf: usize, jerk: Vec<f64>) {
        self.hi = Some((kf, jerk));
    }

    fn infeasible(&mut self, kf: usize, violation: f64) {
        self.lo = kf;
        self.lo_tested = true;
        self.violation_at_lo = violation;
    }

    /// Tests the guess `g` and the step below it together: with a good
    /// guess that is the whole search.
    fn guess(&mut self, prober: &mut Prober, lb: usize, g: usize) -> Result<Walk, SearchError> {
        use Feasibility::{Feasible, Infeasible};
        if g <= lb {
            return Ok(match prober.one(g)? {
                Feasible { jerk, .. } => {
                    self.feasible(g, jerk);
                    Walk::Bracketed
                }
                Infeasible { violation, .. } => {
                    self.infeasible(g, violation);
                    Walk::Up
                }
            });
        }
        Ok(match prober.two(g - 1, g)? {
            (Infeasible { violation, .. }, Feasible { jerk, .. }) => {
                self.infeasible(g - 1, violation);
                self.feasible(g, jerk);
                Walk::Bracketed
            }
            (Feasible { jerk, .. }, _) => {
                self.feasible(g - 1, jerk);
                Walk::Down(g - 1)
            }
            (Infeasible { .. }, Infeasible { violation, .. }) => {
                self.infeasible(g, violation);
                Walk::Up
            }
        })
    }

    /// Below a feasible `from`: steps of 1, 2, 4, … down to the first
    /// infeasible horizon.
    fn walk_down(&mut self, prober: &mut Prober, from: usize) -> Result<(), SearchError> {
        let mut step = 1;
        while from > self.lo + step {
            let c = from - step;
            match prober.one(c)? {
                Feasibility::Feasible { jerk, .. } => {
                    self.feasible(c, jerk);
                    step *= 2;
                }
                Feasibility::Infeasible { violation, .. } => {
                    self.infeasible(c, violation);
                    break;
                }
            }
        }
        Ok(())
    }

    /// Above an infeasible guess `g`: pairs at `g + step`, `g + 2 step`,
    /// with `step` growing fourfold, up to the first feasible horizon.
    fn walk_up(
        &mut self,
        prober: &mut Prober,
        g: usize,
        max_steps: usize,
    ) -> Result<(), SearchError> {
        let mut step = 1;
        while self.hi.is_none() {
            if self.lo >= max_steps {
                return Err(SearchError::Exhausted(self.violation_at_lo));
            }
            let a = (g + step).min(max_steps);
            let b = (g + 2 * step).min(max_steps);
            let verdicts = if a < b {
                let (fa, fb) = prober.two(a, b)?;
                vec![(a, fa), (b, fb)]
            } else {
                vec![(a, prober.one(a)?)]
            };
            for (kf, verdict) in verdicts {
                match verdict {
                    Feasibility::Feasible { jerk, .. } => {
                        self.feasible(kf, jerk);
                        break;
                    }
                    Feasibility::Infeasible { violation, .. } => self.infeasible(kf, violation),
                }
            }
            step *= 4;
        }
        Ok(())
    }

    /// Bisects between `lo` and `hi` to `kf*`, and says how its
    /// minimality is known.
    fn bisect(mut self, prober: &mut Prober) -> Result<(usize, Vec<f64>, Minimality), SearchError> {
        let (mut hi_kf, mut hi_jerk) = self
            .hi
            .take()
            .expect("the search ends with a feasible horizon");
        while hi_kf - self.lo > 1 {
            let m = self.lo + (hi_kf - self.lo) / 2;
            match prober.one(m)? {
                Feasibility::Feasible { jerk, .. } => {
                    hi_kf = m;
                    hi_jerk = jerk;
                }
                Feasibility::Infeasible { violation, .. } => self.infeasible(m, violation),
            }
        }
        let minimality = if self.lo_tested && self.lo + 1 == hi_kf {
            Minimality::Tested
        } else {
            Minimality::BelowLowerBound
        };
        Ok((hi_kf, hi_jerk, minimality))
    }
}
