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
//! - **Plans under the speed cap**: the world's speed cap along the path
//!   (`v_max`, the lateral-acceleration cap `sqrt(a_lat / |κ|)` and the
//!   speed zones), rounded down into pieces ([`cap::cap_profile`]), is
//!   inside the plan: the first replan plans every leg from the start to
//!   the goal ([`plan_road`]), so its `tf` is the arrival time the cap
//!   allows. Each later replan plans only the *head*, from the measured
//!   state to the end of the leg it is in, under that leg's cap, and keeps
//!   the first plan's later legs as they were.
//! - **Bounded cost, never caught unable to stop**: a head ends on a
//!   boundary state of the road plan, and from every boundary state the
//!   kept legs reach the goal within every cap and limit (the sweep of
//!   [`road`](crate::mtc::road) makes them so, and the planner verified
//!   each). So the active plan always runs to the goal, whatever happens to
//!   later replans, and a replan's cost depends on its leg, not on the
//!   route left. Near a leg's end (closer than `min_replan_distance`, or
//!   with less time left in it than a change from its cap to its end
//!   velocity takes), replans are skipped as on the final approach, and
//!   the active plan runs on into the next leg.

use crate::mtc::outside_limits::{ConditionViolation, LimitExcess, Recovery};
use crate::mtc::{
    plan, plan_least_violation, plan_road, tighten, windowed::replan_windowed, CapProfile, Leg,
    LegCap, Limits, Plan, PlanError, PlanRequest, PlannerSettings, RoadPlan, State,
};
use crate::world::{cap, HorizonSampling, World};

use super::controller::ceiling_lead;
use super::supervisor::{
    approach_time, deviates, ActiveView, Replan, ReplanOutcome, Supervisor, DEVIATION_HOLDOFF,
};

/// With a bracket hint of `h` steps, a replan searches at most
/// `2 h + HINT_EXTRA_STEPS` steps: an infeasible request need not walk far
/// beyond the previous plan's length.
pub const HINT_EXTRA_STEPS: usize = 200;

/// Excursions beyond a limit up to this fraction of it are clamped, not recovered.
pub const CLAMP_MARGIN: f64 = 0.05;
/// Share of the acceleration and jerk limits kept back for tracking.
pub const PLANNING_MARGIN: f64 = 0.1;

/// The plan being tracked: a head to the end of its leg, then the road
/// plan's later legs.
#[derive(Clone, Debug)]
pub struct ActivePlan {
    /// The head: the plan from the replan's state to the end of its leg.
    pub plan: Plan,
    /// The physics step at which it starts.
    pub start_step: u64,
    /// The road plan's leg the head ends.
    pub leg: usize,
}

/// Largest number of steps a replan's horizon is sampled with; beyond it
/// the sampling period doubles (see the module docs).
pub const MAX_PLAN_STEPS: usize = 64;

/// The planner's step gap in closed loop ([`PlannerSettings::step_gap`]):
/// a replan may last one `Ts` longer than the minimum, and is replaced a
/// replan period later anyway; in exchange it needs no LP to prove the
/// horizon below infeasible where the lower bound falls a step short.
pub const STEP_GAP: usize = 1;

/// The MTC supervisor: road plans, heads to the end of their leg, and
/// the closed-loop rules of the module docs.
pub struct MtcSupervisor {
    goal: State,
    limits: Limits,
    full_limits: Limits,
    timeout: f64,
    ts: f64,
    sampling: HorizonSampling,
    dt: f64,
    replan_steps: u64,
    min_replan_distance: f64,
    settings: PlannerSettings,
    caps: CapProfile,
    /// The cap that legs of varying cap meet at every sample
    /// ([`cap::tracking_cap`]), m/s.
    cells: CapProfile,
    /// The road plan of the first replan; its legs after the head's are
    /// the active plan's continuation.
    road: Option<RoadPlan>,
    /// `tail[i]`: the duration of the road plan's legs after leg `i`, s.
    tail: Vec<f64>,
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

impl MtcSupervisor {
    /// The supervisor of `world`.
    pub fn new(world: &World) -> MtcSupervisor {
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
        let max_steps = (spec.goal.timeout / sup.ts).ceil() as usize + 100;
        MtcSupervisor {
            goal: State::new(world.goal_s, spec.goal.v, spec.goal.a),
            limits,
            full_limits: full,
            timeout: spec.goal.timeout,
            ts: sup.ts,
            sampling: sup.horizon_sampling,
            dt: spec.sim.dt,
            replan_steps: (sup.replan_period / spec.sim.dt).round() as u64,
            min_replan_distance: sup.min_replan_distance,
            settings: PlannerSettings::default()
                .max_steps(max_steps)
                .continuous_velocity_limit(true)
                .step_gap(STEP_GAP),
            caps: cap::cap_profile(world),
            cells: cap::tracking_cap(world, ceiling_lead(&full)),
            road: None,
            tail: Vec::new(),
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
    pub(crate) fn sampling_period(&self, remaining: f64) -> f64 {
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

    /// The world's speed cap along the path, as the planner takes it.
    pub fn caps(&self) -> &CapProfile {
        &self.caps
    }

    /// The road plan of the first replan.
    pub fn road(&self) -> Option<&RoadPlan> {
        self.road.as_ref()
    }

    /// The road plan's legs after the active head: what the active plan
    /// runs on into. Empty without a plan.
    pub(crate) fn tail(&self) -> &[Leg] {
        match (&self.road, &self.active) {
            (Some(road), Some(active)) => &road.legs[(active.leg + 1).min(road.legs.len())..],
            _ => &[],
        }
    }

    /// The road plan's leg that `s` (m) lies in.
    fn leg_at(&self, s: f64) -> Option<usize> {
        let legs = &self.road.as_ref()?.legs;
        Some(
            legs.partition_point(|l| l.piece.s_end <= s)
                .min(legs.len() - 1),
        )
    }

    /// Where leg `leg` ends: the next leg's start, or the goal.
    fn leg_goal(&self, leg: usize) -> State {
        let legs = &self.road.as_ref().expect("a road plan").legs;
        legs.get(leg + 1)
            .map_or(self.goal, |next| next.plan.trajectory.start())
    }

    /// The time `active` has left in leg `leg` at step `step`, s.
    fn left_in_leg(&self, active: &ActivePlan, step: u64, leg: usize) -> f64 {
        let elapsed = step.saturating_sub(active.start_step) as f64 * self.dt;
        active.plan.tf() + self.tail[active.leg] - elapsed - self.tail[leg]
    }

    /// Whether `measured` is too close to the end of its leg to replan:
    /// nearer than `min_replan_distance`, or with less time left in the
    /// leg than the change from its cap to its end velocity takes plus the
    /// [`grid_absorption`](Self::grid_absorption) (see the module docs).
    fn near_leg_end(&self, step: u64, measured: State) -> bool {
        let (Some(active), Some(leg)) = (&self.active, self.leg_at(measured.s)) else {
            return false;
        };
        let piece = self.road.as_ref().expect("a road plan").legs[leg].piece;
        let end_v = self.leg_goal(leg).v;
        let approach = approach_time(piece.v_cap, end_v, &self.full_limits)
            + self.grid_absorption(piece.v_cap);
        piece.s_end - measured.s < self.min_replan_distance
            || self.left_in_leg(active, step, leg) < approach
    }

    /// The time (s) a plan at up to `v` (m/s) needs to shift its arrival
    /// by two sampling periods: a dip in velocity of duration `T` with
    /// four jerk bangs of `T/4` loses `J T³ / 32` of distance, and a head
    /// must end on its boundary state at a sample, from a measured state
    /// up to a period's distance off the plan. With less time than this
    /// left in its leg, a replan could not absorb that and would degrade.
    fn grid_absorption(&self, v: f64) -> f64 {
        (32.0 * 2.0 * v * self.ts / self.limits.j_max).cbrt()
    }

    /// The reference of `active` at step `step`: its head, then the road
    /// plan's later legs.
    fn evaluate(&self, active: &ActivePlan, step: u64) -> (State, f64) {
        let t = step.saturating_sub(active.start_step) as f64 * self.dt;
        let head = active.plan.tf();
        match &self.road {
            Some(road) if t >= head && active.leg + 1 < road.legs.len() => {
                road.evaluate_from(active.leg + 1, t - head)
            }
            _ => active.plan.evaluate(t),
        }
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

    /// The first replan: the road plan from `measured` to the goal.
    fn replan_road(&mut self, step: u64, measured: State) -> Replan {
        let v_max = self.caps.at(measured.s).min(self.limits.v_max);
        let (start, clamped, road) = self.road_from(measured, self.limits, true);
        let mut relaxed = false;
        let road = road.or_else(|_| {
            // The margin is a preference, as for every replan.
            relaxed = true;
            let full = self.full_limits_capped(self.full_limits.v_max);
            self.road_from(measured, full, true).2
        });
        let outcome = match road {
            Ok(road) => self.adopt_road(step, measured, road, 0),
            Err(e) => self.failed(e),
        };
        Replan {
            step,
            measured,
            start,
            clamped,
            relaxed,
            v_max,
            hint: None,
            ts: self.ts,
            outcome,
        }
    }

    /// The road plan from `measured` to the goal under `limits`: the state
    /// it starts from (clamped onto the cap there), whether that moved, and
    /// the plan; with `varying`, its legs joined into legs of varying cap
    /// where that is faster ([`tighten`]).
    fn road_from(
        &self,
        measured: State,
        limits: Limits,
        varying: bool,
    ) -> (State, bool, Result<RoadPlan, PlanError>) {
        let capped = Limits {
            v_max: self.caps.at(measured.s).min(limits.v_max),
            ..limits
        };
        let (start, clamped) = self.clamp(measured, &capped);
        let request = PlanRequest::new(start, self.goal, limits, self.ts);
        let settings = self
            .settings
            .max_steps((self.timeout / self.ts).ceil() as usize + 100);
        let road = plan_road(&request, &self.caps, &settings);
        let road = match road {
            Ok(road) if varying => Ok(tighten(road, &request, &self.cells, &settings)),
            other => other,
        };
        (start, clamped, road)
    }

    /// Makes `road` the road plan, its first leg the active head.
    fn adopt_road(
        &mut self,
        step: u64,
        measured: State,
        road: RoadPlan,
        spent: usize,
    ) -> ReplanOutcome {
        let mut after = 0.0;
        let mut tail: Vec<f64> = road
            .legs
            .iter()
            .rev()
            .map(|l| {
                let t = after;
                after += l.plan.tf();
                t
            })
            .collect();
        tail.reverse();
        self.tail = tail;
        let head = road.legs[0].plan.clone();
        let spent = spent + road.lp_solves() - head.lp_solves();
        self.road = Some(road);
        self.adopt(step, measured, head, spent, 0)
    }

    /// After a head found no horizon under the planning margin: the full
    /// limits, else the least-violation plan (see the module docs).
    fn retry(
        &mut self,
        step: u64,
        measured: State,
        request: PlanRequest,
        settings: &PlannerSettings,
        e: PlanError,
        leg: usize,
    ) -> ReplanOutcome {
        // What the failed attempt cost counts with the replan.
        let spent = e.lp_solves();
        let full = self.full_limits_capped(request.limits.v_max);
        let (start, _) = self.clamp(measured, &full);
        let retry = PlanRequest {
            start,
            limits: full,
            ..request
        };
        let result = plan_least_violation(&retry, settings);
        let result = match result {
            Ok(p) if p.degradation.is_none() => return self.adopt(step, measured, p, spent, leg),
            other => other,
        };
        // No head ends on the boundary state within the limits (a push
        // that carried the robot fast towards its leg's end): a new road
        // plan from where it is, whose first leg ends wherever the sweep
        // allows. Only where that fails too, the least-violation head.
        let spent = spent
            + result
                .as_ref()
                .map_or_else(PlanError::lp_solves, Plan::lp_solves);
        let full = self.full_limits_capped(self.full_limits.v_max);
        match (self.road_from(measured, full, false).2, result) {
            (Ok(road), _) => self.adopt_road(step, measured, road, spent),
            (Err(_), fallback) => {
                self.after_shock(step, measured, retry, settings, (fallback, spent), leg)
            }
        }
    }

    /// The last resort for a measured acceleration outside the limits that
    /// no plan can start from: a shock (a push, a bump), which the
    /// accelerometer reads as the impulse itself. Once it has passed, the
    /// drive, not the state, sets the acceleration, so the head starts from
    /// the nearest acceleration the limits allow ([`held_acceleration`]);
    /// the replan counts as a recovery from the violated limit. Otherwise
    /// the least-violation plan (degraded), or a planner failure.
    fn after_shock(
        &mut self,
        step: u64,
        measured: State,
        request: PlanRequest,
        settings: &PlannerSettings,
        (fallback, spent): (Result<Plan, PlanError>, usize),
        leg: usize,
    ) -> ReplanOutcome {
        let l = request.limits;
        if let Some(cause) = acceleration_violation(request.start.a, &l) {
            let start = State {
                a: held_acceleration(request.start, &l),
                ..request.start
            };
            if let Ok(mut p) = plan(&PlanRequest { start, ..request }, settings) {
                if p.degradation.is_none() {
                    if p.recovery.is_none() {
                        p.recovery = Some(shock_recovery(cause, start, measured.a, &l));
                    }
                    return self.adopt(step, measured, p, spent, leg);
                }
            }
        }
        match fallback {
            Ok(p) => self.adopt(step, measured, p, spent, leg),
            Err(e) => self.failed(e),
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

    /// Makes `p` the active head of leg `leg` from step `step`; its
    /// outcome, with the `spent` LPs of a failed attempt before it. Its
    /// `tf` is the time to goal: the head and the legs after it.
    fn adopt(
        &mut self,
        step: u64,
        measured: State,
        p: Plan,
        spent: usize,
        leg: usize,
    ) -> ReplanOutcome {
        let lp_solves = p.lp_solves() + spent;
        let time_after = self.tail[leg];
        let outcome = match p.degradation {
            Some(degradation) => ReplanOutcome::Degraded {
                kf_star: p.kf_star,
                tf: p.tf() + time_after,
                lp_solves,
                degradation,
            },
            None => {
                let outside = self.outside_world_limits(measured);
                ReplanOutcome::Planned {
                    kf_star: p.kf_star,
                    tf: p.tf() + time_after,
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
            leg,
        });
        outcome
    }

    /// A replan in a leg of varying cap: none while the measured state is
    /// on the active plan (within the deviation thresholds), as such a
    /// leg's replan solves LPs; else [`replan_windowed`] from it, at the
    /// sampled cap there. Where that finds nothing, a road plan of
    /// constant legs from the measured state.
    fn replan_varying(
        &mut self,
        step: u64,
        measured: State,
        leg: usize,
        limits: Limits,
    ) -> ReplanOutcome {
        let active = self.active.as_ref().expect("a road plan is active");
        if !deviates(measured, self.evaluate(active, step).0, self.limits.a_max) {
            return ReplanOutcome::OnPlan;
        }
        let local = Limits {
            v_max: self.cells.at(measured.s).min(limits.v_max),
            ..limits
        };
        let (start, _) = self.clamp(measured, &local);
        let request = PlanRequest::new(start, self.leg_goal(leg), limits, self.ts);
        let left = self.left_in_leg(active, step, leg).max(self.ts);
        let dt = self.dt;
        let reference = |t: f64| self.evaluate(active, step + (t / dt).round() as u64).0.s;
        match replan_windowed(&request, &self.cells, &reference, left, &self.settings) {
            Some(p) => self.adopt(step, measured, p, 0, leg),
            None => {
                let full = self.full_limits_capped(self.full_limits.v_max);
                match self.road_from(measured, full, false).2 {
                    Ok(road) => self.adopt_road(step, measured, road, 0),
                    Err(e) => self.failed(e),
                }
            }
        }
    }

    fn failed(&mut self, e: PlanError) -> ReplanOutcome {
        self.holding = true;
        ReplanOutcome::Failed { error: e }
    }

    /// The active plan: its head, and the road leg the head ends.
    pub fn active_plan(&self) -> Option<&ActivePlan> {
        self.active.as_ref()
    }
}

impl Supervisor for MtcSupervisor {
    /// Whether to replan at physics step `step`: every replan period, and
    /// at once (at most every [`DEVIATION_HOLDOFF`] s) when the measured
    /// state leaves the active plan by more than [`DEVIATION_V`](super::DEVIATION_V) in
    /// velocity or [`DEVIATION_A`](super::DEVIATION_A) of `a_max` in acceleration — a push
    /// should not wait for the next period.
    fn due(&self, step: u64, measured: State) -> bool {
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
        // No deviation-triggered replans near a leg's end either.
        if step < active.start_step + holdoff || self.near_leg_end(step, measured) {
            return false;
        }
        let (reference, _) = self.evaluate(active, step);
        deviates(measured, reference, self.limits.a_max)
    }

    /// Replans from the measured state at physics step `step`; `sigma`
    /// holds the estimate's standard deviations of `s`, `v` and `a`
    /// (m, m/s, m/s²; zero when unknown), which widen the clamp margins.
    /// The first replan plans the whole road; later ones the head of the
    /// leg the state is in (see the module docs).
    fn replan(&mut self, step: u64, measured: State, sigma: State) -> Replan {
        self.sigma = sigma;
        let Some(leg) = self.leg_at(measured.s) else {
            return self.replan_road(step, measured);
        };
        let v_max = self.road.as_ref().expect("a road plan").legs[leg]
            .piece
            .v_cap;
        let active = self.active.as_ref().expect("a road plan is active");
        let left = self.left_in_leg(active, step, leg).max(0.0);
        let ts = self.sampling_period(left);
        let h = (left / ts).round() as usize;
        let hint = Some(h);
        let limits = Limits {
            v_max,
            ..self.limits
        };
        let (start, clamped) = self.clamp(measured, &limits);
        let mut replan = Replan {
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
        if self.near_leg_end(step, measured) {
            return replan;
        }
        if self.road.as_ref().expect("a road plan").legs[leg].cap == LegCap::Varying {
            replan.outcome = self.replan_varying(step, measured, leg, limits);
            return replan;
        }
        let mut request = PlanRequest::new(start, self.leg_goal(leg), limits, ts);
        request.kf_hint = hint;
        // With a hint, an infeasible request need not walk far beyond it.
        let settings = self
            .settings
            .max_steps((2 * h + HINT_EXTRA_STEPS).min(self.settings.max_steps));
        let outcome = match plan(&request, &settings) {
            Ok(p) => self.adopt(step, measured, p, 0, leg),
            Err(e) => {
                replan.relaxed = true;
                self.retry(step, measured, request, &settings, e, leg)
            }
        };
        replan.outcome = outcome;
        replan
    }

    /// The reference state and jerk at physics step `step`.
    fn reference(&self, step: u64) -> Option<(State, f64)> {
        self.active.as_ref().map(|a| self.evaluate(a, step))
    }

    fn active(&self) -> Option<ActiveView<'_>> {
        let active = self.active.as_ref()?;
        Some(ActiveView {
            head: &active.plan.trajectory,
            kf_star: active.plan.kf_star,
            tail: self.tail().iter().map(|l| &l.plan.trajectory).collect(),
            search: Some(&active.plan.stats),
        })
    }
}

/// The acceleration a drive holds after a shock at `x`: `x.a` within the
/// limits, and no more than what still stops at the velocity limit
/// (Proposition 1, (14)/(15)) from `x.v`.
fn held_acceleration(x: State, l: &Limits) -> f64 {
    let a = x.a.clamp(l.a_min, l.a_max);
    let up = (2.0 * l.j_max * (l.v_max - x.v)).max(0.0).sqrt();
    let down = -(2.0 * l.j_max * (x.v - l.v_min)).max(0.0).sqrt();
    a.clamp(down.min(0.0), up.max(0.0))
}

/// The acceleration limit `a` violates, if any.
fn acceleration_violation(a: f64, l: &Limits) -> Option<ConditionViolation> {
    let (condition, bound) = if a > l.a_max {
        ("start.a <= limits.a_max", l.a_max)
    } else if a < l.a_min {
        ("start.a >= limits.a_min", l.a_min)
    } else {
        return None;
    };
    Some(ConditionViolation {
        condition,
        quantity: "a0",
        value: a,
        bound,
    })
}

/// A shock's recovery: none of the head's steps are spent on it, it
/// hands over at once at the acceleration limit.
fn shock_recovery(cause: ConditionViolation, handover: State, a: f64, l: &Limits) -> Recovery {
    Recovery {
        cause,
        steps: 0,
        duration: 0.0,
        handover,
        excess: LimitExcess {
            a_above_max: (a - l.a_max).max(0.0),
            a_below_min: (l.a_min - a).max(0.0),
            ..LimitExcess::default()
        },
    }
}
