//! The iterative-steering supervisor: every replan period it takes the
//! estimated state along the path and replans the rest of the velocity
//! profile to the goal with the MTC planner.
//!
//! # What closed loop adds to the planner
//! - **Control authority**: a minimum-time plan uses the full acceleration
//!   and jerk limits, which would leave the tracking controller nothing to
//!   correct with; a robot a little ahead of such a plan can no longer stop
//!   at the goal. The supervisor plans with [`PLANNING_MARGIN`] less
//!   acceleration and jerk than the limits, and the command shaper allows
//!   the full limits.
//! - **Deviation-triggered replans**: besides every replan period, a replan
//!   happens as soon as the measured state leaves the active plan (see
//!   [`Supervisor::due`]).
//! - **Horizon sampling**: a replan covers the whole way to the goal at
//!   the world's `Ts` (`supervisor.horizon_sampling = "full"`, the
//!   default), with the planner's step gap of [`STEP_GAP`]: 98.8 % of the
//!   shipped suite's replans need no LP, the LPs of a failed attempt under
//!   the planning margin counted (95.7 % when minimality is proved too).
//!   `"adaptive"` is kept for comparison: when the time left exceeds
//!   [`MAX_PLAN_STEPS`] periods it samples with `Ts` doubled (up to 32
//!   `Ts`), and its hint, a few coarse steps above the continuous-time
//!   bound, costs an LP at `hint − 1` in nearly every replan; the 10 Hz
//!   figure-eight runs at 25× real time with it against 241× at full
//!   resolution, and arrives later (75.4 s against 68.7 s).
//! - **Bracket hint**: each replan passes the previous plan's steps minus
//!   the steps elapsed since; the certified search starts there when it
//!   lies above its lower bound (at a coarse `Ts` the sampled optimum sits
//!   a few steps above the continuous-time bound).
//! - **States outside the limits** (a push, noise, a curve cap that just
//!   dropped below the current speed): the planner's recovery brakes back
//!   inside as fast as the jerk limit allows; the supervisor logs it.
//! - **Estimation noise at the limits**: an estimated state outside the
//!   limits (or failing Proposition 1) by less than [`CLAMP_MARGIN`] of the
//!   limit or [`NOISE_SIGMAS`] standard deviations of the estimate is moved
//!   onto the limit before planning — the true state cannot be there, since
//!   the command shaper keeps the command within the limits; braking "as
//!   fast as the jerk allows" for noise would be worse than the excess.
//!   Larger excursions go to the recovery, and only a state outside the
//!   world's own limits counts as one: braking to a speed cap (a curve's
//!   lateral cap or a speed zone) that just came into the look-ahead
//!   window is a *slowdown*.
//! - **No horizon within the limits**: when no horizon is feasible within
//!   the planning margin (a state a little ahead of its plan that cannot
//!   quite stop at the goal with 90 % of the limits), the supervisor retries
//!   with the full limits; if that finds no horizon either, it takes the
//!   planner's least-violation plan ([`plan_least_violation`]), which gives
//!   up the goal position before a limit and says by how much
//!   ([`ReplanOutcome::Degraded`]). A real planner error keeps the previous
//!   plan ([`ReplanOutcome::Failed`]). After either, deviation-triggered
//!   replans wait for the next periodic one, so one episode counts once.
//! - **Final approach**: no replan closer to the goal than
//!   `min_replan_distance`, nor once the active plan has less time left than
//!   it takes to change the velocity from `v_max` to the goal's
//!   (`(v_max − v_goal)/a_max + a_max/j_max`): that last stretch of a
//!   minimum-time plan runs at the limits, where a state a hair off the plan
//!   has no minimum-time replan left. The last plan brings the robot to the
//!   goal and its zero-jerk extrapolation (standstill for a goal at rest)
//!   holds it, with the tracking controller absorbing the error.
//! - **Lateral-acceleration cap**: the MTC planner has one `v_max`. For a
//!   replan at `s` it uses `min(v_max, sqrt(a_lat / |κ|))` over the window
//!   `[s, s + W]`, with `W` the distance covered in one replan period plus
//!   the braking distance from `v_max` (plus 0.5 m). A curve therefore
//!   enters the window while there is still room to brake for it, and the
//!   plan holds its speed under the cap from then on; the parts of the path
//!   beyond the window are capped by later replans. When the cap drops below
//!   the current speed, the planner's recovery does the braking. The cost
//!   is conservatism: the robot slows at the window's distance before a
//!   curve rather than exactly at it.

use crate::mtc::{
    plan, plan_least_violation, Degradation, Limits, Plan, PlanError, PlanRequest, PlannerSettings,
    Recovery, State,
};
use crate::world::{HorizonSampling, World};

/// Spacing of the precomputed lateral speed cap, m.
const CAP_SPACING: f64 = 0.05;
/// The cap is rounded down to this grid, m/s, so that consecutive replans
/// mostly share one `v_max` and the bracket hint stays exact.
const CAP_GRID: f64 = 0.02;
/// Excursions beyond a limit up to this fraction of it are clamped, not recovered.
pub const CLAMP_MARGIN: f64 = 0.05;
/// Share of the acceleration and jerk limits kept back for tracking.
pub const PLANNING_MARGIN: f64 = 0.1;
/// Velocity deviation from the active plan that triggers a replan, m/s.
pub const DEVIATION_V: f64 = 0.05;
/// Acceleration deviation that triggers a replan, as a fraction of `a_max`.
pub const DEVIATION_A: f64 = 0.5;
/// Least time between two deviation-triggered replans, s.
pub const DEVIATION_HOLDOFF: f64 = 0.05;

/// The plan being tracked.
#[derive(Clone, Debug)]
pub struct ActivePlan {
    /// The plan.
    pub plan: Plan,
    /// The physics step at which it starts.
    pub start_step: u64,
}

/// Largest number of steps a replan's horizon is sampled with; beyond it
/// the sampling period doubles (see the module docs).
pub const MAX_PLAN_STEPS: usize = 64;

/// The planner's step gap in closed loop ([`PlannerSettings::step_gap`]):
/// a replan may last one `Ts` longer than the minimum, and is replaced a
/// replan period later anyway; in exchange it needs no LP to prove the
/// horizon below infeasible where the lower bound falls a step short.
pub const STEP_GAP: usize = 1;

/// What one replan did.
#[derive(Clone, Debug)]
pub enum ReplanOutcome {
    /// A new plan replaced the old one.
    Planned {
        /// Its `kf*`.
        kf_star: usize,
        /// Its duration, recovery included, s.
        tf: f64,
        /// LP solves it took.
        lp_solves: usize,
        /// The recovery, when the measured state was outside the world's
        /// limits.
        recovery: Option<Recovery>,
        /// Whether the plan starts by braking to a speed cap (a curve's
        /// lateral cap or a speed zone) that came into the look-ahead
        /// window below the current speed: the state is inside the world's
        /// limits, only the coming cap is lower (see the module docs). Not
        /// a recovery.
        slowdown: bool,
        /// Whether Proposition 1 held for the measured state.
        proposition1_holds: bool,
    },
    /// No horizon met every limit from the measured state (noise or a
    /// disturbance put it where the goal cannot be reached within them):
    /// the least-violation plan replaced the old one.
    Degraded {
        /// Its horizon, steps.
        kf_star: usize,
        /// Its duration, recovery included, s.
        tf: f64,
        /// LP solves it took, the failed search included.
        lp_solves: usize,
        /// What it gives up, and by how much.
        degradation: Degradation,
    },
    /// Too close to the goal to replan.
    FinalApproach,
    /// The planner failed; the previous plan stays active.
    Failed {
        /// The planner's message.
        error: String,
    },
}

/// One replan.
#[derive(Clone, Debug)]
pub struct Replan {
    /// Physics step.
    pub step: u64,
    /// The measured state.
    pub measured: State,
    /// The state it planned from: the measured one, or that clamped onto
    /// the limits (see the module docs).
    pub start: State,
    /// Whether the measured state was clamped.
    pub clamped: bool,
    /// Whether the plan needed the full limits (the planning margin given up).
    pub relaxed: bool,
    /// The velocity limit used (lateral cap applied), m/s.
    pub v_max: f64,
    /// The bracket hint given, steps.
    pub hint: Option<usize>,
    /// The sampling period of the plan, s.
    pub ts: f64,
    /// What happened.
    pub outcome: ReplanOutcome,
}

/// The supervisor.
pub struct Supervisor {
    goal: State,
    limits: Limits,
    full_limits: Limits,
    final_approach_time: f64,
    timeout: f64,
    ts: f64,
    sampling: HorizonSampling,
    dt: f64,
    replan_steps: u64,
    min_replan_distance: f64,
    settings: PlannerSettings,
    caps: Vec<f64>,
    lookahead: f64,
    active: Option<ActivePlan>,
    /// The last replan failed or was degraded: no deviation-triggered
    /// replan until the next periodic one, so one episode counts once.
    holding: bool,
    /// Standard deviations of the estimate at the last replan.
    sigma: State,
}

/// Standard deviations of the estimate by which a state outside a limit is
/// taken for noise and clamped onto it.
pub const NOISE_SIGMAS: f64 = 3.0;

impl Supervisor {
    /// The supervisor of `world`.
    pub fn new(world: &World) -> Supervisor {
        let spec = &world.spec;
        let full = world.limits();
        let keep = 1.0 - PLANNING_MARGIN;
        // The margin never excludes the goal's own acceleration.
        let limits = Limits {
            a_max: (full.a_max * keep).max(spec.goal.a),
            a_min: (full.a_min * keep).min(spec.goal.a),
            j_max: full.j_max * keep,
            ..full
        };
        let sup = &spec.supervisor;
        let lookahead = limits.v_max * (sup.replan_period + limits.a_max / limits.j_max)
            + limits.v_max * limits.v_max / (2.0 * -limits.a_min)
            + 0.5;
        let n = ((world.goal_s + lookahead) / CAP_SPACING).ceil() as usize + 1;
        // Only what lies below v_max is a cap (v_max itself is not rounded).
        let caps = (0..n)
            .map(|k| world.speed_cap(k as f64 * CAP_SPACING))
            .map(|cap| if cap < full.v_max { cap } else { f64::INFINITY })
            .collect();
        let max_steps = (spec.goal.timeout / sup.ts).ceil() as usize + 100;
        Supervisor {
            goal: State::new(world.goal_s, spec.goal.v, spec.goal.a),
            limits,
            full_limits: full,
            timeout: spec.goal.timeout,
            final_approach_time: (full.v_max - spec.goal.v).max(0.0) / full.a_max
                + full.a_max / full.j_max,
            ts: sup.ts,
            sampling: sup.horizon_sampling,
            dt: spec.sim.dt,
            replan_steps: (sup.replan_period / spec.sim.dt).round() as u64,
            min_replan_distance: sup.min_replan_distance,
            settings: PlannerSettings::default()
                .max_steps(max_steps)
                .continuous_velocity_limit(true)
                .step_gap(STEP_GAP),
            caps,
            lookahead,
            active: None,
            holding: false,
            sigma: State::new(0.0, 0.0, 0.0),
        }
    }

    /// The physics step, s.
    pub fn dt(&self) -> f64 {
        self.dt
    }

    /// The sampling period for a horizon of `remaining` seconds.
    pub fn sampling_period(&self, remaining: f64) -> f64 {
        let mut ts = self.ts;
        if self.sampling == HorizonSampling::Full {
            return ts;
        }
        for _ in 0..5 {
            if remaining / ts <= MAX_PLAN_STEPS as f64 {
                break;
            }
            ts *= 2.0;
        }
        ts
    }

    /// Whether to replan at physics step `step`: every replan period, and
    /// at once (at most every [`DEVIATION_HOLDOFF`] s) when the measured
    /// state leaves the active plan by more than [`DEVIATION_V`] in
    /// velocity or [`DEVIATION_A`] of `a_max` in acceleration — a push
    /// should not wait for the next period.
    pub fn due(&self, step: u64, measured: State) -> bool {
        if step % self.replan_steps == 0 {
            return true;
        }
        // Without a plan (the first one failed), or after a failed or
        // degraded replan, retry every period only.
        let Some(active) = &self.active else {
            return false;
        };
        if self.holding {
            return false;
        }
        let holdoff = (DEVIATION_HOLDOFF / self.dt).round() as u64;
        if step < active.start_step + holdoff {
            return false;
        }
        let elapsed = (step - active.start_step) as f64 * self.dt;
        // No deviation-triggered replans on the final approach either.
        if active.plan.tf() - elapsed < self.final_approach_time
            || self.goal.s - measured.s < self.min_replan_distance
        {
            return false;
        }
        let (reference, _) = active.plan.evaluate(elapsed);
        (measured.v - reference.v).abs() > DEVIATION_V
            || (measured.a - reference.a).abs() > DEVIATION_A * self.limits.a_max
    }

    /// The lookahead window of the speed caps, m.
    pub fn lookahead(&self) -> f64 {
        self.lookahead
    }

    /// The velocity limit for a plan from `s`: `v_max` capped by the curves
    /// and speed zones within the lookahead window, never below the goal's
    /// velocity.
    pub fn capped_v_max(&self, s: f64) -> f64 {
        let lo = ((s.max(0.0)) / CAP_SPACING).floor() as usize;
        let hi = (((s + self.lookahead) / CAP_SPACING).ceil() as usize).min(self.caps.len());
        let cap = self.caps[lo.min(hi)..hi]
            .iter()
            .copied()
            .fold(f64::INFINITY, f64::min);
        let cap = (cap / CAP_GRID).floor() * CAP_GRID;
        self.limits.v_max.min(cap).max(self.goal.v)
    }

    /// The clamp margins of velocity and acceleration (m/s, m/s²): the
    /// larger of [`CLAMP_MARGIN`] of the limit and [`NOISE_SIGMAS`] standard
    /// deviations of the estimate.
    fn margins(&self, limits: &Limits) -> (f64, f64) {
        (
            (CLAMP_MARGIN * limits.v_max).max(NOISE_SIGMAS * self.sigma.v),
            (CLAMP_MARGIN * limits.a_abs_max()).max(NOISE_SIGMAS * self.sigma.a),
        )
    }

    /// Moves a state that is outside `limits` by less than the clamp
    /// margins onto them; returns it and whether it moved.
    fn clamp(&self, x: State, limits: &Limits) -> (State, bool) {
        let (mv, ma) = self.margins(limits);
        let j = limits.j_max;
        let mut y = x;
        if y.v > limits.v_max && y.v <= limits.v_max + mv {
            y.v = limits.v_max;
        }
        if y.v < limits.v_min && y.v >= limits.v_min - mv {
            y.v = limits.v_min;
        }
        if y.a > limits.a_max && y.a <= limits.a_max + ma {
            y.a = limits.a_max;
        }
        if y.a < limits.a_min && y.a >= limits.a_min - ma {
            y.a = limits.a_min;
        }
        // Proposition 1, (14)/(15): the acceleration that just stops at the bound.
        let stop = y.v + y.a * y.a.abs() / (2.0 * j);
        if y.a > 0.0 && stop > limits.v_max && stop <= limits.v_max + mv && y.v <= limits.v_max {
            y.a = (2.0 * j * (limits.v_max - y.v)).max(0.0).sqrt();
        }
        if y.a < 0.0 && stop < limits.v_min && stop >= limits.v_min - mv && y.v >= limits.v_min {
            y.a = -(2.0 * j * (y.v - limits.v_min)).max(0.0).sqrt();
        }
        (y, y != x)
    }

    /// Replans from the measured state at physics step `step`; `sigma`
    /// holds the estimate's standard deviations of `s`, `v` and `a`
    /// (m, m/s, m/s²; zero when unknown), which widen the clamp margins.
    pub fn replan(&mut self, step: u64, measured: State, sigma: State) -> Replan {
        self.sigma = sigma;
        let v_max = self.capped_v_max(measured.s);
        let remaining = match &self.active {
            Some(a) => (a.plan.tf() - (step - a.start_step) as f64 * self.dt).max(0.0),
            None => {
                let limits = Limits {
                    v_max,
                    ..self.limits
                };
                crate::mtc::continuous::min_time(measured, self.goal, &limits)
                    .unwrap_or((self.goal.s - measured.s).abs() / v_max)
            }
        };
        let ts = self.sampling_period(remaining);
        let hint = self
            .active
            .as_ref()
            .map(|_| (remaining / ts).round() as usize);
        let limits = Limits {
            v_max,
            ..self.limits
        };
        let (start, clamped) = self.clamp(measured, &limits);
        let in_final_approach = self.active.as_ref().is_some_and(|a| {
            let left = a.plan.tf() - (step - a.start_step) as f64 * self.dt;
            left < self.final_approach_time
        });
        if self.active.is_some()
            && (self.goal.s - measured.s < self.min_replan_distance || in_final_approach)
        {
            return Replan {
                step,
                measured,
                start,
                clamped,
                relaxed: false,
                v_max,
                hint,
                ts,
                outcome: ReplanOutcome::FinalApproach,
            };
        }
        let mut request = PlanRequest::new(start, self.goal, limits, ts);
        request.kf_hint = hint;
        // With a hint, an infeasible request need not walk far beyond it.
        let settings = match hint {
            Some(h) => self
                .settings
                .max_steps((2 * h + 200).min(self.settings.max_steps)),
            None => self
                .settings
                .max_steps((self.timeout / ts).ceil() as usize + 100),
        };
        let mut relaxed = false;
        let outcome = match plan(&request, &settings) {
            Ok(p) => self.adopt(step, measured, p, 0),
            Err(e) => {
                // What the failed attempt cost counts with the replan.
                let spent = e.lp_solves();
                // The margin is a preference: a state that needs the full
                // limits to reach the goal gets them, and where no horizon
                // meets even those, the least-violation plan.
                relaxed = true;
                let full = self.full_limits_capped(v_max);
                let (start, _) = self.clamp(measured, &full);
                let retry = PlanRequest {
                    start,
                    limits: full,
                    ..request
                };
                match plan_least_violation(&retry, &settings) {
                    Ok(p) => self.adopt(step, measured, p, spent),
                    Err(e) => self.failed(e),
                }
            }
        };
        Replan {
            step,
            measured,
            start,
            clamped,
            relaxed,
            v_max,
            hint,
            ts,
            outcome,
        }
    }

    /// The full limits with the capped `v_max`, never excluding the goal's
    /// own acceleration.
    fn full_limits_capped(&self, v_max: f64) -> Limits {
        let full = Limits {
            v_max,
            ..self.full_limits
        };
        Limits {
            a_max: full.a_max.max(self.goal.a),
            a_min: full.a_min.min(self.goal.a),
            ..full
        }
    }

    /// Whether `x` is outside the world's own limits (not a curve's cap):
    /// beyond a bound, or where the jerk limit can no longer keep the
    /// velocity within `[v_min, v_max]` (Proposition 1, (14)/(15)).
    /// Beyond the clamp margins, that is: noise is not a recovery.
    fn outside_world_limits(&self, x: State) -> bool {
        let l = &self.full_limits;
        let (mv, ma) = self.margins(l);
        let stop = x.v + x.a * x.a.abs() / (2.0 * l.j_max);
        x.v > l.v_max + mv
            || x.v < l.v_min - mv
            || x.a > l.a_max.max(self.goal.a) + ma
            || x.a < l.a_min.min(self.goal.a) - ma
            || stop > l.v_max + mv
            || stop < l.v_min - mv
    }

    /// Makes `p` the active plan from step `step`; its outcome, with the
    /// `spent` LPs of a failed attempt before it.
    fn adopt(&mut self, step: u64, measured: State, p: Plan, spent: usize) -> ReplanOutcome {
        let lp_solves = p.lp_solves() + spent;
        let outcome = match p.degradation {
            Some(degradation) => ReplanOutcome::Degraded {
                kf_star: p.kf_star,
                tf: p.tf(),
                lp_solves,
                degradation,
            },
            None => {
                let outside = self.outside_world_limits(measured);
                ReplanOutcome::Planned {
                    kf_star: p.kf_star,
                    tf: p.tf(),
                    lp_solves,
                    recovery: p.recovery.clone().filter(|_| outside),
                    slowdown: p.recovery.is_some() && !outside,
                    proposition1_holds: p.proposition1.holds,
                }
            }
        };
        self.holding = matches!(outcome, ReplanOutcome::Degraded { .. });
        self.active = Some(ActivePlan {
            plan: p,
            start_step: step,
        });
        outcome
    }

    fn failed(&mut self, e: PlanError) -> ReplanOutcome {
        self.holding = true;
        ReplanOutcome::Failed {
            error: e.to_string(),
        }
    }

    /// The active plan.
    pub fn active(&self) -> Option<&ActivePlan> {
        self.active.as_ref()
    }

    /// The reference state and jerk at physics step `step`.
    pub fn reference(&self, step: u64) -> Option<(State, f64)> {
        self.active.as_ref().map(|a| {
            let t = (step.saturating_sub(a.start_step)) as f64 * self.dt;
            a.plan.evaluate(t)
        })
    }
}
