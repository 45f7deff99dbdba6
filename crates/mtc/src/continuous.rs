//! The continuous-time problem (1)–(7): its exact minimum time, which
//! gives the search a rigorous lower bound on `kf*` (see
//! [`planner`](super::planner)), the profiles of a prescribed duration that
//! the [`certificate`](super::certificate) samples, and the closed form of
//! the rest-to-rest case, used as a test oracle.
//!
//! # The time-optimal velocity change
//! Changing `(v0, a0)` into `(v1, a1)` in minimum time under
//! `a_min ≤ a ≤ a_max`, `|j| ≤ J` (no position requirement) is a
//! double-integrator problem in `(v, a)`. Its solution has at most three
//! phases: jerk `±J` to a peak acceleration `ap`, a plateau at `ap` if `ap`
//! hits its bound, and jerk `∓J` to `a1`. Going straight from `a0` to `a1`
//! changes the velocity by `(a0 + a1)|a1 − a0| / (2J)`; a larger change
//! needs the "up" shape with `ap² = J Δv + (a0² + a1²)/2`, a smaller one the
//! "down" shape with `ap² = (a0² + a1²)/2 − J Δv`.
//!
//! # The position problem: two changes and a cruise
//! A time-optimal profile of the triple integrator under velocity,
//! acceleration and jerk limits has at most seven phases (Berscheid and
//! Kröger 2021, the profiles Ruckig enumerates): jerk `±J`, or zero on a
//! plateau of the acceleration at a bound or on a cruise at a velocity
//! bound. Cut such a profile at a *junction* `(vm, am)` between its second
//! and third bang; each side is then a bang, perhaps a plateau, and a bang,
//! and so it is a velocity change of the kind above. [`min_time`] searches
//! two families of junctions:
//! - **`am = 0`** (the velocity peaks or dips in the middle, the "UDDU"
//!   shapes): for each `vm` the cruise is `(Δs − D(vm)) / vm`, where `D` is
//!   the distance of the two changes, and where no cruise fits, the roots
//!   of `D(vm) = Δs`. `vm` is scanned on a grid that holds every velocity
//!   where a change switches shape (up/down, plateau or not), because the
//!   time of a velocity change jumps there (a change that starts with
//!   `a0 > 0` and asks for a little less velocity than going straight
//!   must first dip below `−a0`), and the roots are refined by Illinois
//!   steps.
//! - **one side a single bang** (the monotone velocity with large boundary
//!   accelerations, the "UDUD" shapes, and three-bang profiles whose middle
//!   bang does not cross zero): a single bang from `a0` to `am` fixes
//!   `vm = v0 + (a0 + am)|am − a0|/(2J)` (or into the goal, likewise), so
//!   the distance is a function of `am` alone, whose roots are found the
//!   same way.
//!
//! The fastest valid profile of both is the minimum. That these two
//! families hold the optimum is checked, not proved: against Ruckig (the
//! official C++ library, `tests/it/continuous_oracle.rs`) on 20 000 random
//! cases and 20 000 at the limits in CI, and on 300 000 more by hand, with
//! no disagreement above `1e-6 (1 + T)`. A general search over `(vm, am)`
//! found nothing faster on any of them and cost 0.1–2 ms, so it was
//! dropped.

use super::dynamics::{integrate, velocity_range};
use super::{Limits, State};

/// A phase of constant jerk: `(duration s, jerk m/s³)`.
pub type Phase = (f64, f64);

/// The time-optimal change of `(v0, a0)` into `(v1, a1)`; see the module
/// docs. `a0` and `a1` must lie in `[a_min, a_max]`.
pub fn velocity_transition(
    (v0, a0): (f64, f64),
    (v1, a1): (f64, f64),
    a_min: f64,
    a_max: f64,
    j_max: f64,
) -> [Phase; 3] {
    let dv = v1 - v0;
    let direct = (a0 + a1) * (a1 - a0).abs() / (2.0 * j_max);
    if dv >= direct {
        let ap = (j_max * dv + (a0 * a0 + a1 * a1) / 2.0).max(0.0).sqrt();
        if ap <= a_max {
            [
                ((ap - a0) / j_max, j_max),
                (0.0, 0.0),
                ((ap - a1) / j_max, -j_max),
            ]
        } else {
            let plateau = (dv - (2.0 * a_max * a_max - a0 * a0 - a1 * a1) / (2.0 * j_max)) / a_max;
            [
                ((a_max - a0) / j_max, j_max),
                (plateau.max(0.0), 0.0),
                ((a_max - a1) / j_max, -j_max),
            ]
        }
    } else {
        let ap = -((a0 * a0 + a1 * a1) / 2.0 - j_max * dv).max(0.0).sqrt();
        if ap >= a_min {
            [
                ((a0 - ap) / j_max, -j_max),
                (0.0, 0.0),
                ((a1 - ap) / j_max, j_max),
            ]
        } else {
            let plateau = (dv - (a0 * a0 + a1 * a1 - 2.0 * a_min * a_min) / (2.0 * j_max)) / a_min;
            [
                ((a0 - a_min) / j_max, -j_max),
                (plateau.max(0.0), 0.0),
                ((a1 - a_min) / j_max, j_max),
            ]
        }
    }
}

/// Runs phases from `state`: the end state, the duration and the velocity
/// range passed through.
pub fn run_phases(state: State, phases: &[Phase]) -> (State, f64, (f64, f64)) {
    let mut x = state;
    let mut duration = 0.0;
    let mut range = (state.v, state.v);
    for &(dt, j) in phases {
        let dt = dt.max(0.0);
        if dt == 0.0 {
            continue;
        }
        let (lo, hi) = velocity_range(x, j, dt);
        range = (range.0.min(lo), range.1.max(hi));
        x = integrate(x, j, dt);
        duration += dt;
    }
    (x, duration, range)
}

/// A continuous-time motion: constant-jerk phases from a start state.
#[derive(Clone, Debug, PartialEq)]
pub struct Profile {
    /// Where it starts.
    pub start: State,
    /// Its phases, in order.
    pub phases: Vec<Phase>,
}

impl Profile {
    /// Duration, s.
    pub fn duration(&self) -> f64 {
        self.phases.iter().map(|p| p.0.max(0.0)).sum()
    }
    /// The state at its end.
    pub fn end(&self) -> State {
        run_phases(self.start, &self.phases).0
    }
}

/// Velocities of the `am = 0` search in [`min_time`].
const ZERO_FAMILY_GRID: usize = 128;
/// Accelerations of the single-bang curves' root search.
const CURVE_GRID: usize = 48;

/// The profiles through junctions `(vm, am)` between a start and a goal.
struct Junctions<'a> {
    start: State,
    goal: State,
    limits: &'a Limits,
    slack: f64,
}

/// One junction's two velocity changes.
#[derive(Clone, Copy)]
struct Through {
    first: [Phase; 3],
    second: [Phase; 3],
    /// Time of the two changes, s.
    time: f64,
    /// Distance left for a cruise, m.
    remaining: f64,
}

impl Junctions<'_> {
    fn new<'a>(start: State, goal: State, limits: &'a Limits) -> Junctions<'a> {
        let slack = 1e-9 * (1.0 + limits.v_max.abs().max(limits.v_min.abs()));
        Junctions {
            start,
            goal,
            limits,
            slack,
        }
    }

    /// The changes through `(vm, am)`, or `None` when they leave the
    /// velocity limits.
    fn through(&self, vm: f64, am: f64) -> Option<Through> {
        let l = self.limits;
        let first = velocity_transition(
            (self.start.v, self.start.a),
            (vm, am),
            l.a_min,
            l.a_max,
            l.j_max,
        );
        let second = velocity_transition(
            (vm, am),
            (self.goal.v, self.goal.a),
            l.a_min,
            l.a_max,
            l.j_max,
        );
        self.compose(vm, am, first, second)
    }

    /// The junction on a single-bang curve: the change into `(vm, am)`
    /// (`first`) or out of it is one bang, which fixes `vm` by `am`.
    /// Evaluated directly, because at such a junction the shape of the
    /// velocity change is on its switch, where the time jumps.
    fn on_curve(&self, am: f64, first: bool) -> Option<Through> {
        let l = self.limits;
        let jm = l.j_max;
        let bang = |from: f64, to: f64| -> [Phase; 3] {
            [
                ((to - from).abs() / jm, (to - from).signum() * jm),
                (0.0, 0.0),
                (0.0, 0.0),
            ]
        };
        let direct = |from: f64, to: f64| (from + to) * (to - from).abs() / (2.0 * jm);
        let (a0, af) = (self.start.a, self.goal.a);
        if first {
            let vm = self.start.v + direct(a0, am);
            let second = velocity_transition((vm, am), (self.goal.v, af), l.a_min, l.a_max, jm);
            self.compose(vm, am, bang(a0, am), second)
        } else {
            let vm = self.goal.v - direct(am, af);
            let first = velocity_transition((self.start.v, a0), (vm, am), l.a_min, l.a_max, jm);
            self.compose(vm, am, first, bang(am, af))
        }
    }

    fn compose(&self, vm: f64, am: f64, first: [Phase; 3], second: [Phase; 3]) -> Option<Through> {
        let l = self.limits;
        if !(l.v_min..=l.v_max).contains(&vm) {
            return None;
        }
        let (mid, t1, r1) = run_phases(self.start, &first);
        let (end, t2, r2) = run_phases(State::new(mid.s, vm, am), &second);
        if r1.0.min(r2.0) < l.v_min - self.slack || r1.1.max(r2.1) > l.v_max + self.slack {
            return None;
        }
        Some(Through {
            first,
            second,
            time: t1 + t2,
            remaining: self.goal.s - end.s,
        })
    }

    fn remaining(&self, vm: f64, am: f64) -> Option<f64> {
        self.through(vm, am).map(|t| t.remaining)
    }

    /// Total time through `(vm, 0)` with the cruise that covers what is
    /// left, if a cruise at `vm` can.
    fn with_cruise(&self, vm: f64) -> Option<(f64, Through)> {
        self.cruise_after(vm, self.through(vm, 0.0)?)
    }

    /// [`Junctions::with_cruise`] of the changes `t` through `(vm, 0)`.
    fn cruise_after(&self, vm: f64, t: Through) -> Option<(f64, Through)> {
        let scale = 1.0 + (self.goal.s - self.start.s).abs();
        if t.remaining.abs() <= 1e-12 * scale {
            Some((t.time, t))
        } else if (vm > 1e-12 && t.remaining > 0.0) || (vm < -1e-12 && t.remaining < 0.0) {
            Some((t.time + t.remaining / vm, t))
        } else {
            None
        }
    }

    /// `n + 1` velocities across the limits, the boundary velocities, and
    /// the junction velocities where a change through `(vm, am)` switches
    /// shape (up or down, plateau or not): between those the distance is
    /// smooth in `vm`, so a root is not missed between two close ones.
    fn velocity_grid(&self, n: usize, am: f64) -> Vec<f64> {
        let l = self.limits;
        let span = l.v_max - l.v_min;
        let mut grid: Vec<f64> = (0..=n)
            .map(|i| l.v_min + span * i as f64 / n as f64)
            .collect();
        // The bounds themselves: the grid's ends may round past them.
        grid.extend([l.v_min, l.v_max, self.start.v, self.goal.v, 0.0]);
        let j = l.j_max;
        let (a0, af) = (self.start.a, self.goal.a);
        let direct = |from: f64, to: f64| (from + to) * (to - from).abs() / (2.0 * j);
        let up_plateau = |x: f64, y: f64| (l.a_max * l.a_max - (x * x + y * y) / 2.0) / j;
        let down_plateau = |x: f64, y: f64| ((x * x + y * y) / 2.0 - l.a_min * l.a_min) / j;
        for (v_from, sign, x, y) in [(self.start.v, 1.0, a0, am), (self.goal.v, -1.0, am, af)] {
            for dv in [direct(x, y), up_plateau(x, y), down_plateau(x, y)] {
                let vm = v_from + sign * dv;
                grid.extend([
                    vm,
                    vm - 1e-9 * (1.0 + vm.abs()),
                    vm + 1e-9 * (1.0 + vm.abs()),
                ]);
            }
        }
        grid.retain(|v| *v >= l.v_min && *v <= l.v_max);
        grid.sort_by(f64::total_cmp);
        grid.dedup();
        grid
    }

    /// Every root `vm` of `D(vm, am) = Δs` on `grid` with its time:
    /// `(vm, time)`.
    fn roots(&self, am: f64, grid: &[f64]) -> Vec<(f64, f64)> {
        let values: Vec<Option<f64>> = grid.iter().map(|&vm| self.remaining(vm, am)).collect();
        self.roots_of(am, grid, &values)
    }

    /// [`Junctions::roots`] from the remainders `values` on `grid`.
    fn roots_of(&self, am: f64, grid: &[f64], values: &[Option<f64>]) -> Vec<(f64, f64)> {
        let mut found = Vec::new();
        for w in 0..grid.len().saturating_sub(1) {
            let (Some(r_lo), Some(r_hi)) = (values[w], values[w + 1]) else {
                continue;
            };
            let root = if r_lo == 0.0 {
                Some(grid[w])
            } else if r_lo.signum() == r_hi.signum() {
                None
            } else {
                self.refine_root(am, (grid[w], r_lo), (grid[w + 1], r_hi))
            };
            if let Some(t) = root.and_then(|vm| self.through(vm, am).map(|t| (vm, t.time))) {
                found.push(t);
            }
        }
        found
    }

    /// A root of `D(vm, am) = Δs` between two velocities of opposite
    /// remainders: Illinois steps, bisection where the profile is invalid.
    fn refine_root(&self, am: f64, lo: (f64, f64), hi: (f64, f64)) -> Option<f64> {
        let root = illinois(&|vm| self.remaining(vm, am), lo, hi)?;
        let scale = 1.0 + (self.goal.s - self.start.s).abs();
        let residual = self.remaining(root, am)?;
        (residual.abs() <= 1e-9 * scale).then_some(root)
    }
}

/// The fastest profile through `am = 0` (cruise included).
fn zero_family(j: &Junctions) -> Option<(f64, Profile)> {
    let (t, vm, cruise) = zero_optimum(j, &j.velocity_grid(ZERO_FAMILY_GRID, 0.0))?;
    let through = j.through(vm, 0.0)?;
    Some((t, profile_of(j.start, &through, cruise.max(0.0))))
}

/// The `am = 0` optimum over `grid` and its roots: `(time, vm, cruise)`.
fn zero_optimum(j: &Junctions, grid: &[f64]) -> Option<(f64, f64, f64)> {
    let mut best: Option<(f64, f64, f64)> = None;
    let mut keep = |t: f64, vm: f64, cruise: f64| {
        if t.is_finite() && best.is_none_or(|b| t < b.0) {
            best = Some((t, vm, cruise));
        }
    };
    // Each junction's changes once, for its cruise and for the roots.
    let throughs: Vec<Option<Through>> = grid.iter().map(|&vm| j.through(vm, 0.0)).collect();
    for (&vm, through) in grid.iter().zip(&throughs) {
        if let Some((t, through)) = through.and_then(|t| j.cruise_after(vm, t)) {
            keep(t, vm, t - through.time);
        }
    }
    let remainders: Vec<Option<f64>> = throughs.iter().map(|t| t.map(|t| t.remaining)).collect();
    let fastest = j
        .roots_of(0.0, grid, &remainders)
        .into_iter()
        .min_by(|a, b| a.1.total_cmp(&b.1));
    if let Some((vm, t)) = fastest {
        keep(t, vm, 0.0);
    }
    best
}

/// The fastest profile whose junction is on a single-bang curve
/// ([`Junctions::on_curve`]): the roots of the distance over `am`.
fn single_bang_family(j: &Junctions) -> Option<(f64, Profile)> {
    let l = j.limits;
    let mut ams: Vec<f64> = (0..=CURVE_GRID)
        .map(|i| l.a_min + (l.a_max - l.a_min) * i as f64 / CURVE_GRID as f64)
        .collect();
    ams.extend([l.a_min, l.a_max, j.start.a, j.goal.a, 0.0]);
    ams.retain(|am| *am >= l.a_min && *am <= l.a_max);
    ams.sort_by(f64::total_cmp);
    ams.dedup();
    let scale = 1.0 + (j.goal.s - j.start.s).abs();
    let mut best: Option<(f64, Through)> = None;
    for first in [true, false] {
        let f = |am: f64| j.on_curve(am, first).map(|t| t.remaining);
        let values: Vec<Option<f64>> = ams.iter().map(|&am| f(am)).collect();
        for w in 0..ams.len() {
            let Some(r) = values[w] else { continue };
            let root = if r.abs() <= 1e-12 * scale {
                Some(ams[w])
            } else {
                match values.get(w + 1).copied().flatten() {
                    Some(r1) if r1.signum() != r.signum() => {
                        illinois(&f, (ams[w], r), (ams[w + 1], r1))
                    }
                    _ => None,
                }
            };
            let Some(through) = root.and_then(|am| j.on_curve(am, first)) else {
                continue;
            };
            if through.remaining.abs() <= 1e-9 * scale && best.is_none_or(|b| through.time < b.0) {
                best = Some((through.time, through));
            }
        }
    }
    best.map(|(t, through)| (t, profile_of(j.start, &through, 0.0)))
}

fn profile_of(start: State, through: &Through, cruise: f64) -> Profile {
    let mut phases: Vec<Phase> = through.first.to_vec();
    if cruise > 0.0 {
        phases.push((cruise, 0.0));
    }
    phases.extend(through.second);
    phases.retain(|p| p.0 > 0.0);
    Profile { start, phases }
}

/// The time-optimal profile of the continuous-time problem from `start` to
/// `goal` (see the module docs); `None` when no profile fits, e.g. when the
/// start cannot keep its velocity limit.
pub fn min_time_profile(start: State, goal: State, limits: &Limits) -> Option<Profile> {
    let j = Junctions::new(start, goal, limits);
    [zero_family(&j), single_bang_family(&j)]
        .into_iter()
        .flatten()
        .min_by(|a, b| a.0.total_cmp(&b.0))
        .map(|p| p.1)
}

/// The minimum time (s) of the continuous-time problem from `start` to
/// `goal`; `None` when no profile fits.
pub fn min_time(start: State, goal: State, limits: &Limits) -> Option<f64> {
    min_time_profile(start, goal, limits).map(|p| p.duration())
}

/// Velocities of the cruise a profile of prescribed duration tries.
const STRETCH_GRID: usize = 64;

/// A profile from `start` to `goal` that lasts exactly `duration` s: two
/// velocity changes through `(vm, 0)` and a cruise at `vm`, with
/// `|vm| ≤ cruise_cap` (m/s), `vm` found by Illinois steps on the total
/// time. Of the cruise velocities that fit, the fastest is taken: it is the
/// one nearest the time-optimal profile. `None` when no such profile lasts
/// `duration` (e.g. one of the `am ≠ 0` shapes is needed).
pub fn profile_of_duration(
    start: State,
    goal: State,
    limits: &Limits,
    cruise_cap: f64,
    duration: f64,
) -> Option<Profile> {
    profile_of_duration_near(start, goal, limits, cruise_cap, duration, None).map(|p| p.0)
}

/// Where a profile of prescribed duration joins its two velocity changes:
/// the warm start of the next [`profile_of_duration_near`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Junction {
    /// A cruise at `vm`, m/s.
    Cruise {
        /// Cruise velocity, m/s.
        vm: f64,
    },
    /// No cruise: the changes meet at velocity `vm` (m/s) and
    /// acceleration `am` (m/s²).
    Bent {
        /// Junction velocity, m/s.
        vm: f64,
        /// Junction acceleration, m/s².
        am: f64,
    },
}

/// [`profile_of_duration`], continued from the junction `near` of a
/// profile that solved a nearby problem: the root is bracketed by steps
/// that grow from `near`, so a small change of the goal (a certificate's
/// correction round) costs a few dozen evaluations instead of the grids'
/// hundreds or thousands. Without `near`, or where no root lies close to
/// it, the full search. Also gives the junction found, for the next call.
pub fn profile_of_duration_near(
    start: State,
    goal: State,
    limits: &Limits,
    cruise_cap: f64,
    duration: f64,
    near: Option<Junction>,
) -> Option<(Profile, Junction)> {
    let j = Junctions::new(start, goal, limits);
    let total = |vm: f64| j.with_cruise(vm).map(|(t, _)| t - duration);
    let lasting = |vm: f64| {
        let (t, through) = j.with_cruise(vm)?;
        ((t - duration).abs() <= 1e-9 * (1.0 + duration)).then(|| {
            (
                profile_of(start, &through, (t - through.time).max(0.0)),
                Junction::Cruise { vm },
            )
        })
    };
    let cruising = |v: f64, from: f64| v.abs() <= cruise_cap && v.signum() == from.signum();
    let warm = match near {
        Some(Junction::Cruise { vm }) => {
            root_near(&total, vm, |v| cruising(v, vm)).and_then(lasting)
        }
        Some(Junction::Bent { vm, am }) => bent_near(&j, duration, vm, am),
        None => None,
    };
    if warm.is_some() {
        return warm;
    }
    match cruise_of_duration(&j, cruise_cap, duration) {
        Some(vm) => lasting(vm),
        None => bent_profile_of_duration(&j, duration),
    }
}

/// Relative size of the first bracketing step of [`root_near`].
const NEAR_STEP: f64 = 1e-9;
/// Growths (×4 each) of that step before the full search takes over.
const NEAR_GROWTHS: usize = 12;

/// A root of `f` bracketed between `near` and a point stepped away from
/// it on the side the secant points to, the step growing fourfold while
/// the point stays `inside`.
fn root_near(
    f: &impl Fn(f64) -> Option<f64>,
    near: f64,
    inside: impl Fn(f64) -> bool,
) -> Option<f64> {
    let f0 = f(near)?;
    if f0 == 0.0 {
        return Some(near);
    }
    let mut step = NEAR_STEP * (1.0 + near.abs());
    let slope = (f(near + step)? - f0) / step;
    let toward = if slope * f0 > 0.0 { -1.0 } else { 1.0 };
    for _ in 0..NEAR_GROWTHS {
        let x = near + toward * step;
        if !inside(x) {
            return None;
        }
        let fx = f(x)?;
        if fx.signum() != f0.signum() {
            return illinois(f, (near, f0), (x, fx));
        }
        step *= 4.0;
    }
    None
}

/// The profile without cruise whose junction `(vm, am)` lies near the
/// given one: for each `am` the distance's root `vm` near the old one, and
/// over `am` the root of the time.
fn bent_near(j: &Junctions, duration: f64, vm: f64, am: f64) -> Option<(Profile, Junction)> {
    let l = j.limits;
    let velocity = |v: f64| (l.v_min..=l.v_max).contains(&v);
    let root_at = |a: f64| root_near(&|v| j.remaining(v, a), vm, velocity);
    let time = |a: f64| {
        let v = root_at(a)?;
        j.through(v, a).map(|t| t.time - duration)
    };
    let am = root_near(&time, am, |a| (l.a_min..=l.a_max).contains(&a))?;
    let vm = root_at(am)?;
    let through = j.through(vm, am)?;
    let scale = 1.0 + (j.goal.s - j.start.s).abs();
    ((through.time - duration).abs() <= 1e-9 * (1.0 + duration)
        && through.remaining.abs() <= 1e-9 * scale)
        .then(|| {
            (
                profile_of(j.start, &through, 0.0),
                Junction::Bent { vm, am },
            )
        })
}

/// The cruise velocity of [`profile_of_duration`] from the grid: of the
/// roots of the total time, the one nearest the time-optimal profile.
fn cruise_of_duration(j: &Junctions, cruise_cap: f64, duration: f64) -> Option<f64> {
    let limits = j.limits;
    let total = |vm: f64| j.with_cruise(vm).map(|(t, _)| t - duration);
    let mut grid = j.velocity_grid(STRETCH_GRID, 0.0);
    let (_, best, _) = zero_optimum(j, &grid)?;
    // The optimum and the fastest cruises allowed.
    grid.extend([
        best,
        cruise_cap.min(limits.v_max),
        (-cruise_cap).max(limits.v_min),
    ]);
    grid.retain(|v| v.abs() <= cruise_cap && *v != 0.0);
    grid.sort_by(f64::total_cmp);
    grid.dedup();
    let values: Vec<Option<f64>> = grid.iter().map(|&vm| total(vm)).collect();
    // Of the brackets of the root, the one nearest the optimum.
    let mut found: Option<(f64, f64)> = None; // (distance to the optimum, vm)
    for i in 0..grid.len() {
        let Some(fi) = values[i] else { continue };
        let root = if fi.abs() <= 1e-13 * (1.0 + duration) {
            Some(grid[i])
        } else {
            // The next velocity, or the last one with a profile on the way
            // to it: the valid cruise velocities end where the two changes
            // overshoot the distance, which is often where the root is.
            let next = match values.get(i + 1).copied() {
                Some(Some(fk)) => Some((grid[i + 1], fk)),
                Some(None) => last_defined(&total, (grid[i], fi), grid[i + 1]),
                None => None,
            };
            let before = match i.checked_sub(1).map(|k| values[k]) {
                Some(None) => last_defined(&total, (grid[i], fi), grid[i - 1]),
                _ => None,
            };
            [next, before].into_iter().flatten().find_map(|(v, fk)| {
                (fk.signum() != fi.signum())
                    .then(|| illinois(&total, (grid[i], fi), (v, fk)))
                    .flatten()
            })
        };
        if let Some(vm) = root {
            let near = (vm - best).abs();
            if found.is_none_or(|f| near < f.0) {
                found = Some((near, vm));
            }
        }
    }
    found.map(|f| f.1)
}

/// A profile from `start` to `goal` that lasts exactly `duration` s and
/// has no cruise: two time-optimal velocity changes through a junction
/// `(vm, am)`, `am ≠ 0` in general. The roots `vm(am)` of the distance form
/// branches over `am`; along a branch the time varies continuously, and
/// where it crosses `duration` between two accelerations of a grid the
/// crossing is refined by Illinois steps on `am`. This covers the
/// durations between the optimum and the fastest profile through `am = 0`
/// (e.g. a start on the optimum's last bang), which [`profile_of_duration`]
/// cannot stretch to.
fn bent_profile_of_duration(j: &Junctions, duration: f64) -> Option<(Profile, Junction)> {
    let l = j.limits;
    let ams: Vec<f64> = (0..=CURVE_GRID)
        .map(|i| l.a_min + (l.a_max - l.a_min) * i as f64 / CURVE_GRID as f64)
        .collect();
    let roots_at = |am: f64| j.roots(am, &j.velocity_grid(STRETCH_GRID, am));
    let branches: Vec<Vec<(f64, f64)>> = ams.iter().map(|&am| roots_at(am)).collect();
    let nearest = |roots: &[(f64, f64)], vm: f64| {
        roots
            .iter()
            .copied()
            .min_by(|a, b| (a.0 - vm).abs().total_cmp(&(b.0 - vm).abs()))
    };
    for w in 0..ams.len() - 1 {
        for &(vm, t) in &branches[w] {
            let Some((vm_next, t_next)) = nearest(&branches[w + 1], vm) else {
                continue;
            };
            if (t - duration).signum() == (t_next - duration).signum() {
                continue;
            }
            // The time along the branch, its root followed from the
            // velocity interpolated between the two ends.
            let (am0, am1) = (ams[w], ams[w + 1]);
            let along = |am: f64| {
                let guess = vm + (vm_next - vm) * (am - am0) / (am1 - am0);
                nearest(&roots_at(am), guess).map(|r| r.1 - duration)
            };
            let Some(am) = illinois(&along, (am0, t - duration), (am1, t_next - duration)) else {
                continue;
            };
            let guess = vm + (vm_next - vm) * (am - am0) / (am1 - am0);
            let Some((vm, _)) = nearest(&roots_at(am), guess) else {
                continue;
            };
            let through = j.through(vm, am)?;
            if (through.time - duration).abs() <= 1e-9 * (1.0 + duration) {
                return Some((
                    profile_of(j.start, &through, 0.0),
                    Junction::Bent { vm, am },
                ));
            }
        }
    }
    None
}

/// The last point from `defined` towards `undefined` where `f` is
/// defined, by bisection, with its value.
fn last_defined(
    f: &impl Fn(f64) -> Option<f64>,
    defined: (f64, f64),
    undefined: f64,
) -> Option<(f64, f64)> {
    let (mut good, mut bad) = (defined, undefined);
    for _ in 0..EDGE_STEPS {
        let mid = 0.5 * (good.0 + bad);
        match f(mid) {
            Some(v) => good = (mid, v),
            None => bad = mid,
        }
    }
    (good.0 != defined.0).then_some(good)
}

/// Bisection steps to the edge of the valid cruise velocities.
const EDGE_STEPS: usize = 48;

/// A root of `f` between two points of opposite sign, by Illinois steps;
/// `None` if `f` is undefined on the way.
fn illinois(f: &impl Fn(f64) -> Option<f64>, lo: (f64, f64), hi: (f64, f64)) -> Option<f64> {
    let ((mut a, mut fa), (mut b, mut fb)) = (lo, hi);
    let mut side = 0;
    for _ in 0..200 {
        if (b - a).abs() <= 1e-15 * (1.0 + a.abs()) {
            break;
        }
        let secant = b - fb * (b - a) / (fb - fa);
        let mid = if secant.is_finite() && secant > a.min(b) && secant < a.max(b) {
            secant
        } else {
            0.5 * (a + b)
        };
        let fm = f(mid)?;
        if fm == 0.0 {
            return Some(mid);
        }
        if fm.signum() == fa.signum() {
            (a, fa) = (mid, fm);
            if side == -1 {
                fb *= 0.5;
            }
            side = -1;
        } else {
            (b, fb) = (mid, fm);
            if side == 1 {
                fa *= 0.5;
            }
            side = 1;
        }
    }
    Some(if fa.abs() < fb.abs() { a } else { b })
}

/// Which limit shapes a rest-to-rest profile.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum RestToRestRegime {
    /// It cruises at `v_max`.
    VelocityLimited,
    /// It reaches `a_max` but not `v_max`.
    AccelerationLimited,
    /// It reaches neither: jerk pulses only.
    JerkLimited,
}

/// The closed-form rest-to-rest optimum.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct RestToRest {
    /// Minimum time, s.
    pub time: f64,
    /// Highest velocity reached, m/s.
    pub peak_velocity: f64,
    /// The regime.
    pub regime: RestToRestRegime,
}

/// Minimum time to move `distance` (m, > 0) from rest to rest with
/// symmetric limits `v_max`, `a_max`, `j_max`.
///
/// The profile is symmetric: a speed-up from rest to a peak `vp` with the
/// acceleration back at zero, an optional cruise, and its mirror image.
/// The speed-up lasts `t_acc(vp) = vp/a_max + a_max/j_max` when
/// `vp ≥ a_max²/j_max` (the acceleration saturates) and
/// `t_acc(vp) = 2 √(vp/j_max)` otherwise; by symmetry it and its mirror
/// cover `vp · t_acc(vp)` together. So:
/// - if `distance ≥ v_max t_acc(v_max)`: cruise, `T = t_acc(v_max) + distance / v_max`;
/// - else, if the root of `vp² + vp a_max²/j_max − a_max distance = 0` is
///   at least `a_max²/j_max`: `T = 2 t_acc(vp)`;
/// - else `T = 4 (distance / (2 j_max))^(1/3)`.
///
/// Example 1 of the paper gives `2.3 + 2/0.65 = 5.3769 s`.
pub fn rest_to_rest_min_time(distance: f64, v_max: f64, a_max: f64, j_max: f64) -> RestToRest {
    let saturating = a_max * a_max / j_max;
    let t_acc = |vp: f64| {
        if vp >= saturating {
            vp / a_max + a_max / j_max
        } else {
            2.0 * (vp / j_max).sqrt()
        }
    };
    let full = v_max * t_acc(v_max);
    if distance >= full {
        return RestToRest {
            time: t_acc(v_max) + distance / v_max,
            peak_velocity: v_max,
            regime: RestToRestRegime::VelocityLimited,
        };
    }
    let vp = 0.5 * (-saturating + (saturating * saturating + 4.0 * a_max * distance).sqrt());
    if vp >= saturating {
        return RestToRest {
            time: 2.0 * t_acc(vp),
            peak_velocity: vp,
            regime: RestToRestRegime::AccelerationLimited,
        };
    }
    let tau = (distance / (2.0 * j_max)).cbrt();
    RestToRest {
        time: 4.0 * tau,
        peak_velocity: j_max * tau * tau,
        regime: RestToRestRegime::JerkLimited,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn example_one_closed_form_matches_the_paper() {
        let r = rest_to_rest_min_time(2.0, 0.65, 0.5, 0.5);
        assert_eq!(r.regime, RestToRestRegime::VelocityLimited);
        assert!((r.time - (2.3 + 2.0 / 0.65)).abs() < 1e-12);
    }

    #[test]
    fn transition_reaches_its_target() {
        let cases = [
            ((0.0, 0.0), (1.0, 0.0)),
            ((1.0, 0.4), (0.2, -0.3)),
            ((-0.5, -0.5), (-0.4, -0.3)),
            ((0.3, 0.5), (0.3, 0.5)),
            ((0.0, 0.2), (2.0, 0.1)),
        ];
        for ((v0, a0), (v1, a1)) in cases {
            let phases = velocity_transition((v0, a0), (v1, a1), -0.5, 0.5, 0.7);
            assert!(phases.iter().all(|p| p.0 >= -1e-12), "{phases:?}");
            let (end, _, _) = run_phases(State::new(0.0, v0, a0), &phases);
            assert!(
                (end.v - v1).abs() < 1e-9 && (end.a - a1).abs() < 1e-9,
                "{end:?}"
            );
        }
    }

    #[test]
    fn general_estimate_agrees_with_rest_to_rest_closed_form() {
        for (d, v, a, j) in [
            (2.0, 0.65, 0.5, 0.5),
            (0.3, 2.0, 1.0, 0.5),
            (0.01, 1.0, 1.0, 1.0),
            (5.0, 3.0, 0.4, 2.0),
        ] {
            let exact = rest_to_rest_min_time(d, v, a, j).time;
            let estimate = min_time(
                State::at_rest(0.0),
                State::at_rest(d),
                &Limits::symmetric(v, a, j),
            )
            .unwrap();
            assert!(
                (estimate - exact).abs() < 1e-7,
                "{d} {v} {a} {j}: {estimate} vs {exact}"
            );
        }
    }

    fn assert_same_profile(a: &Profile, b: &Profile) {
        assert_eq!(a.phases.len(), b.phases.len(), "{a:?} vs {b:?}");
        for (x, y) in a.phases.iter().zip(&b.phases) {
            assert!((x.0 - y.0).abs() < 1e-9 && x.1 == y.1, "{a:?} vs {b:?}");
        }
    }

    #[test]
    fn a_warm_start_finds_the_profile_of_the_full_search() {
        let limits = Limits::symmetric(0.65, 0.5, 0.5);
        let start = State::at_rest(0.0);
        // Example 1 (optimum 5.3769 s) stretched to 5.5 s: a cruise below 0.65.
        let duration = 5.5;
        let (_, vm) =
            profile_of_duration_near(start, State::at_rest(2.0), &limits, 0.65, duration, None)
                .unwrap();
        let Junction::Cruise { vm } = vm else {
            panic!("{vm:?} has no cruise");
        };
        assert!(vm > 0.5 && vm < 0.65, "{vm}");
        let vm = Junction::Cruise { vm };
        // A correction round's small move of the goal.
        let moved = State::at_rest(2.0 + 1e-6);
        let scratch = profile_of_duration(start, moved, &limits, 0.65, duration).unwrap();
        let (near, _) =
            profile_of_duration_near(start, moved, &limits, 0.65, duration, Some(vm)).unwrap();
        assert_same_profile(&near, &scratch);
        // A hint far from every root: the full search takes over.
        let (far, _) = profile_of_duration_near(
            start,
            moved,
            &limits,
            0.65,
            duration,
            Some(Junction::Cruise { vm: 0.01 }),
        )
        .unwrap();
        assert_same_profile(&far, &scratch);
        assert!((scratch.duration() - duration).abs() < 1e-9);
    }

    #[test]
    fn a_warm_start_follows_a_profile_without_cruise() {
        // Example 3 half-way: on the optimum's last bang, so a profile of a
        // longer duration bends its junction off `am = 0`.
        let limits = Limits::symmetric(1.0, 0.5, 0.5);
        let start = State::new(
            1.496_988_555_682_928,
            0.500_850_511_188_557,
            -0.481_942_163_825_303,
        );
        let goal = State::new(2.167, 0.5, 0.5);
        let duration = 2.01;
        let (_, junction) =
            profile_of_duration_near(start, goal, &limits, 1.0, duration, None).unwrap();
        assert!(matches!(junction, Junction::Bent { .. }), "{junction:?}");
        let moved = State::new(2.167 + 1e-6, 0.5 - 1e-7, 0.5);
        let scratch = profile_of_duration(start, moved, &limits, 1.0, duration).unwrap();
        let (near, _) =
            profile_of_duration_near(start, moved, &limits, 1.0, duration, Some(junction)).unwrap();
        assert_same_profile(&near, &scratch);
        assert!((near.duration() - duration).abs() < 1e-9);
        let end = near.end();
        assert!(
            (end.s - moved.s).abs() < 1e-8 && (end.v - moved.v).abs() < 1e-8,
            "{end:?}"
        );
    }
}
