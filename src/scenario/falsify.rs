//! Falsification: search a world's [`Space`] for the parameters that make
//! it fail, then shrink the failure to a minimal one.
//!
//! The objective is a run's robustness margin ([`RunSummary::margin`], or
//! one named check's): negative is a failure. Without a named check, each
//! check's margin is divided by its margin in the nominal world before the
//! smallest is taken, so a check that rides its bound everywhere (the jerk
//! limit of a time-optimal plan) does not hide the one that moves. The search is CMA-ES (the
//! `cmaes` crate) over the parameters' quantiles, folded into `(0, 1)`, from
//! the nominal world, restarted with a doubled population (IPOP) when it
//! converges without a failure. [`Method::Random`] draws the quantiles
//! uniformly instead, as a baseline.
//!
//! Shrinking then moves each field back to its nominal value while the run
//! still fails, and bisects toward nominal the fields that cannot go all
//! the way: the result differs from nominal in as few fields, by as
//! little, as the search could show.
//!
//! Everything is deterministic for a settings seed: each generation's runs
//! go in parallel, and their evaluations are sorted by their quantiles before
//! anything reads them, so the outcome does not depend on the thread count.

use std::sync::{Arc, Mutex};

use cmaes::{CMAESOptions, DVector};
use rand::{RngCore, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use serde::Serialize;

use super::{run, NullRecorder, RunOptions, RunSummary};
use crate::world::{Check, Sampled, Space, World, WorldError};

/// The objective of a world that is no world (its draw failed
/// validation): far above any margin, so the search moves away.
const INVALID_OBJECTIVE: f64 = 1e3;

/// How the space is searched.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Method {
    /// The default: half the budget on a space-filling start
    /// ([`Method::SpaceFilling`]), then short local CMA-ES searches from
    /// its basins, best first, then CMA-ES with IPOP restarts from the
    /// best point of all.
    Portfolio,
    /// CMA-ES on the quantiles from the nominal world, with IPOP restarts.
    CmaEs,
    /// The cross-entropy method: a Gaussian over the quantiles, refitted
    /// each generation to its best tenth.
    CrossEntropy,
    /// The box's corners and face centres where the budget allows them,
    /// then Halton points with a seeded random shift.
    SpaceFilling,
    /// Uniform random quantiles: the baseline.
    Random,
}

impl Method {
    /// Every method, the default first.
    pub const ALL: [Method; 5] = [
        Method::Portfolio,
        Method::CmaEs,
        Method::CrossEntropy,
        Method::SpaceFilling,
        Method::Random,
    ];

    /// Its name, as `--method` takes it.
    pub fn name(self) -> &'static str {
        match self {
            Method::Portfolio => "portfolio",
            Method::CmaEs => "cmaes",
            Method::CrossEntropy => "cross-entropy",
            Method::SpaceFilling => "space-filling",
            Method::Random => "random",
        }
    }
}

/// Settings of a falsification.
#[derive(Clone, Debug)]
pub struct Settings {
    /// Runs the search may spend, shrinking not counted. Default 200.
    pub budget: usize,
    /// The check whose margin is minimised; `None` (the default): the
    /// smallest margin of every deciding check.
    pub check: Option<Check>,
    /// Seed of the search's own draws. Default 1.
    pub seed: u64,
    /// The search. Default [`Method::Portfolio`].
    pub method: Method,
    /// Bisection steps per field when shrinking: the value ends within
    /// `2^-steps` of its distance to nominal. Default 10.
    pub shrink_steps: u32,
    /// CMA-ES's initial step, in quantiles. Default 0.25.
    pub initial_step: f64,
    /// The share of the budget [`Method::Portfolio`] spends on its
    /// space-filling start before CMA-ES takes over. Default 0.5: of 0.25,
    /// 0.5 and 0.75, the best on the falsification benchmark.
    pub space_filling_share: f64,
    /// Whether the deepest failure is shrunk toward nominal. Default
    /// `true`. Off, a search only says whether and when it failed, which
    /// is all a failure rate over many searches needs.
    pub shrink: bool,
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            budget: 200,
            check: None,
            seed: 1,
            method: Method::Portfolio,
            shrink_steps: 10,
            initial_step: 0.25,
            space_filling_share: 0.5,
            shrink: true,
        }
    }
}

impl Settings {
    /// Sets [`Settings::budget`].
    pub fn with_budget(mut self, budget: usize) -> Self {
        self.budget = budget;
        self
    }
    /// Sets [`Settings::check`].
    pub fn with_check(mut self, check: Option<Check>) -> Self {
        self.check = check;
        self
    }
    /// Sets [`Settings::seed`].
    pub fn with_seed(mut self, seed: u64) -> Self {
        self.seed = seed;
        self
    }
    /// Sets [`Settings::method`].
    pub fn with_method(mut self, method: Method) -> Self {
        self.method = method;
        self
    }
    /// Sets [`Settings::space_filling_share`], clamped to `[0, 1]`.
    pub fn with_space_filling_share(mut self, share: f64) -> Self {
        self.space_filling_share = share.clamp(0.0, 1.0);
        self
    }
    /// Sets [`Settings::shrink`].
    pub fn with_shrink(mut self, shrink: bool) -> Self {
        self.shrink = shrink;
        self
    }
}

/// One run of the search.
#[derive(Clone, Debug, Serialize)]
pub struct Evaluation {
    /// Its place among the search's runs, from 0.
    pub index: usize,
    /// Its generation, from 0.
    pub generation: usize,
    /// The parameters' values.
    pub parameters: Vec<Sampled>,
    /// The run's margin (the named check's, or the smallest); `None` when
    /// the draw was no valid world.
    pub margin: Option<f64>,
    /// What the search minimised: the margin, without `--check` each
    /// check's divided by its nominal-world margin (see the module docs).
    pub objective: f64,
    /// Why the draw was no valid world.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub invalid: Option<String>,
}

impl Evaluation {
    /// Whether the run failed: its margin is negative.
    pub fn failed(&self) -> bool {
        self.margin.is_some_and(|m| m < 0.0)
    }
}

/// What a falsification found.
#[derive(Clone, Debug, Serialize)]
pub struct Falsification {
    /// The search that was run.
    pub method: Method,
    /// The objective: a check's name, or `smallest margin`.
    pub objective: String,
    /// The search's runs, in order.
    pub evaluations: Vec<Evaluation>,
    /// The smallest margin of each generation (`+inf` for one of only
    /// invalid draws).
    pub best_per_generation: Vec<f64>,
    /// The first failing run, if any.
    pub found: Option<usize>,
    /// The deepest failure (smallest margin) after shrinking, if one was
    /// found and [`Settings::shrink`] is on.
    pub shrunk: Option<Shrunk>,
}

/// A failure shrunk toward nominal.
#[derive(Clone, Debug, Serialize)]
pub struct Shrunk {
    /// The failing parameters the search found.
    pub before: Vec<Sampled>,
    /// After shrinking.
    pub after: Vec<Sampled>,
    /// The fields that still differ from nominal.
    pub differing: Vec<String>,
    /// The margin of the shrunk failure.
    pub margin: f64,
    /// Runs spent shrinking.
    pub runs: usize,
    /// Its quantiles, to rebuild the world with [`Space::world_at`].
    pub quantiles: Vec<f64>,
}

/// Why a world cannot be falsified.
#[derive(Debug, thiserror::Error)]
pub enum FalsifyError {
    /// The world file has no distribution.
    #[error("{0}: has no distribution to search: give a field a uniform, normal or choice (see worlds/README.md)")]
    NoSpace(String),
    /// The world expects a failure already.
    #[error("{file}: criteria.expected_failures = [{expected}]: falsify searches for failures of a world expected to pass")]
    ExpectsFailure {
        /// The world file.
        file: String,
        /// Its expected failures.
        expected: String,
    },
    /// The named check is not one of the world's.
    #[error("{file}: --check {check}: the world does not check it")]
    UnknownCheck {
        /// The world file.
        file: String,
        /// The check.
        check: Check,
    },
    /// The nominal world is invalid.
    #[error(transparent)]
    World(#[from] WorldError),
}

/// The objective: runs a world and reads its margin.
pub(super) struct Objective<'a> {
    pub(super) space: &'a Arc<Space>,
    check: Option<Check>,
    /// Each deciding check's margin in the nominal world, when positive:
    /// what the search divides that check's margin by.
    nominal: Vec<(Check, f64)>,
}

impl<'a> Objective<'a> {
    /// The objective of `space`'s runs: `check`'s margin, or the smallest;
    /// [`nominal_run`] then fills in the nominal margins.
    pub(super) fn new(space: &'a Arc<Space>, check: Option<Check>) -> Self {
        Objective {
            space,
            check,
            nominal: Vec::new(),
        }
    }

    /// Runs the nominal world and keeps each deciding check's positive
    /// margin there as the scale [`Objective::objective`] divides by.
    pub(super) fn calibrate(&mut self) -> Result<RunSummary, WorldError> {
        let summary = self.summary_at(&self.space.nominal(), "at nominal")?;
        self.nominal = summary
            .checks
            .iter()
            .filter(|c| c.margin.is_finite() && c.margin > 0.0)
            .map(|c| (c.name, c.margin))
            .collect();
        Ok(summary)
    }

    /// The run's margin: the named check's, or the smallest; negative
    /// exactly when the run fails.
    fn margin(&self, summary: &RunSummary) -> f64 {
        match self.check {
            None => summary.margin(),
            Some(name) => summary
                .checks
                .iter()
                .find(|c| c.name == name)
                .map_or(f64::INFINITY, |c| c.margin),
        }
    }

    /// What the search minimises: the named check's margin, or the
    /// smallest of the checks' margins each divided by its nominal one.
    /// The scaling keeps a check that rides its bound everywhere (the jerk
    /// limit, which a time-optimal plan rides) from hiding the check that
    /// moves; its sign, and so the failures, are the margin's.
    pub(super) fn objective(&self, summary: &RunSummary) -> f64 {
        if self.check.is_some() {
            return self.margin(summary);
        }
        summary
            .checks
            .iter()
            .filter(|c| !c.optional)
            .map(|c| {
                let scale = self
                    .nominal
                    .iter()
                    .find(|(name, _)| *name == c.name)
                    .map_or(1.0, |(_, m)| *m);
                c.margin / scale
            })
            .fold(f64::INFINITY, f64::min)
    }

    /// Runs the world at quantiles `u`; `how` names the draw in errors.
    fn summary_at(&self, u: &[f64], how: &str) -> Result<RunSummary, WorldError> {
        let world = self.space.world_at(u, how)?;
        let options = RunOptions {
            seed: Some(world.spec.sim.seed),
        };
        Ok(run(&world, options, &mut NullRecorder))
    }

    /// The evaluation of a run at `u`, or of a draw that was no world.
    fn scored(&self, u: &[f64], summary: Result<RunSummary, WorldError>) -> Evaluation {
        let (margin, objective, invalid) = match summary {
            Ok(s) => (Some(self.margin(&s)), self.objective(&s), None),
            Err(e) => (None, INVALID_OBJECTIVE, Some(e.to_string())),
        };
        Evaluation {
            index: 0,
            generation: 0,
            parameters: self.space.values(u),
            margin,
            objective,
            invalid,
        }
    }

    fn evaluate(&self, u: &[f64]) -> Evaluation {
        self.scored(u, self.summary_at(u, "falsify"))
    }

    fn fails(&self, u: &[f64]) -> Option<f64> {
        self.evaluate(u).margin.filter(|m| *m < 0.0)
    }
}

/// Why a world's distributions cannot be searched (`falsify`) or
/// estimated over (`risk`); each command words its own error.
pub(super) enum Unfit {
    /// The file has no distribution.
    NoSpace,
    /// It expects these failures already.
    ExpectsFailure(String),
}

/// The space of a world with distributions that expects to pass.
pub(super) fn space_expecting_pass(world: &World) -> Result<Arc<Space>, Unfit> {
    let space = world.space.clone().ok_or(Unfit::NoSpace)?;
    let expected = &world.spec.criteria.expected_failures;
    match expected.is_empty() {
        true => Ok(space),
        false => Err(Unfit::ExpectsFailure(Check::list(expected))),
    }
}

/// Checks that `world` can be falsified: it has a space and expects to
/// pass.
pub fn space_of(world: &World) -> Result<Arc<Space>, FalsifyError> {
    space_expecting_pass(world).map_err(|unfit| match unfit {
        Unfit::NoSpace => FalsifyError::NoSpace(world.file.clone()),
        Unfit::ExpectsFailure(expected) => FalsifyError::ExpectsFailure {
            file: world.file.clone(),
            expected,
        },
    })
}

/// Searches `world`'s space and shrinks the deepest failure; `progress`
/// hears the runs spent and the best margin after every generation.
pub fn falsify(
    world: &World,
    settings: &Settings,
    progress: &(dyn Fn(usize, f64) + Sync),
) -> Result<Falsification, FalsifyError> {
    let space = space_of(world)?;
    let mut objective = Objective::new(&space, settings.check);
    let mut log = Log::default();
    let nominal = nominal_run(world, &mut objective, &space)?;
    log.generation(vec![nominal]);
    let search = Search {
        objective: &objective,
        settings,
        progress,
    };
    match settings.method {
        Method::Portfolio => {
            let start = (settings.budget as f64 * settings.space_filling_share) as usize;
            search.space_filling(&mut log, start);
            search.basins(&mut log);
            let best = log.best_point().unwrap_or_else(|| space.nominal());
            search.cma_es(&mut log, best);
        }
        Method::CmaEs => search.cma_es(&mut log, space.nominal()),
        Method::CrossEntropy => search.cross_entropy(&mut log),
        Method::SpaceFilling => search.space_filling(&mut log, settings.budget),
        Method::Random => search.random(&mut log),
    }
    let found = log.evaluations.iter().position(Evaluation::failed);
    // Shrink from the deepest failure: one barely over the boundary leaves
    // no room to move any field toward nominal.
    let deepest = log
        .evaluations
        .iter()
        .filter(|e| e.failed())
        .filter_map(|e| Some((e.margin?, e.index)))
        .min_by(|a, b| a.0.total_cmp(&b.0))
        .map(|(_, index)| index);
    let shrunk = deepest.filter(|_| settings.shrink).map(|i| {
        let e = &log.evaluations[i];
        let u: Vec<f64> = e.parameters.iter().map(|p| p.quantile).collect();
        let margin = e.margin.expect("a failed run has a margin");
        shrink(&objective, u, margin, settings.shrink_steps)
    });
    Ok(Falsification {
        method: settings.method,
        objective: settings
            .check
            .map_or("smallest margin".into(), |c| c.to_string()),
        evaluations: log.evaluations,
        best_per_generation: log.best,
        found,
        shrunk,
    })
}

/// Runs the nominal world, the search's generation 0, and checks that it
/// has the objective's check.
fn nominal_run(
    world: &World,
    objective: &mut Objective,
    space: &Space,
) -> Result<Evaluation, FalsifyError> {
    let u = space.nominal();
    let summary = objective.calibrate()?;
    if let Some(check) = objective.check {
        if !summary.checks.iter().any(|c| c.name == check) {
            return Err(FalsifyError::UnknownCheck {
                file: world.file.clone(),
                check,
            });
        }
    }
    Ok(objective.scored(&u, Ok(summary)))
}

/// The runs so far, by generation.
#[derive(Default)]
struct Log {
    evaluations: Vec<Evaluation>,
    best: Vec<f64>,
}

impl Log {
    /// Files one generation's runs, sorted by their quantiles (they ran in
    /// parallel, in no fixed order).
    fn generation(&mut self, mut runs: Vec<Evaluation>) {
        let key = |e: &Evaluation| -> Vec<u64> {
            e.parameters.iter().map(|p| p.quantile.to_bits()).collect()
        };
        runs.sort_by_key(key);
        let generation = self.best.len();
        let best = runs
            .iter()
            .filter_map(|e| e.margin)
            .fold(f64::INFINITY, f64::min);
        for mut e in runs {
            e.index = self.evaluations.len();
            e.generation = generation;
            self.evaluations.push(e);
        }
        self.best.push(best);
    }

    /// The quantiles of the run with the smallest objective so far.
    fn best_point(&self) -> Option<Vec<f64>> {
        let best = self
            .evaluations
            .iter()
            .filter(|e| e.invalid.is_none())
            .min_by(|a, b| a.objective.total_cmp(&b.objective))?;
        Some(best.parameters.iter().map(|p| p.quantile).collect())
    }

    /// The quantiles of the best valid run farther than `radius` (in the
    /// largest quantile difference) from every one of `starts`.
    fn best_point_away_from(&self, starts: &[Vec<f64>], radius: f64) -> Option<Vec<f64>> {
        let far = |u: &[f64]| {
            starts.iter().all(|s| {
                s.iter()
                    .zip(u)
                    .map(|(a, b)| (a - b).abs())
                    .fold(0.0, f64::max)
                    > radius
            })
        };
        self.evaluations
            .iter()
            .filter(|e| e.invalid.is_none())
            .map(|e| {
                (
                    e.objective,
                    e.parameters.iter().map(|p| p.quantile).collect::<Vec<_>>(),
                )
            })
            .filter(|(_, u)| far(u))
            .min_by(|a, b| a.0.total_cmp(&b.0))
            .map(|(_, u)| u)
    }

    fn best_so_far(&self) -> f64 {
        self.best.iter().copied().fold(f64::INFINITY, f64::min)
    }

    fn done(&self, budget: usize, next: usize) -> bool {
        self.evaluations.iter().any(Evaluation::failed) || self.evaluations.len() + next > budget
    }
}

/// CMA-ES's default population for `d` parameters.
fn population(d: usize) -> usize {
    4 + (3.0 * (d as f64).ln()).floor() as usize
}

/// A search point folded into the quantiles' open box: reflected at 0 and
/// 1, so CMA-ES needs no bounds.
fn fold(x: &[f64]) -> Vec<f64> {
    x.iter()
        .map(|&x| {
            let t = x.rem_euclid(2.0);
            let u = if t > 1.0 { 2.0 - t } else { t };
            u.clamp(
                crate::world::distribution::QUANTILE_MIN,
                crate::world::distribution::QUANTILE_MAX,
            )
        })
        .collect()
}

/// A search's fixed parts: what it minimises, its settings, and who hears
/// its progress.
struct Search<'a> {
    objective: &'a Objective<'a>,
    settings: &'a Settings,
    progress: &'a (dyn Fn(usize, f64) + Sync),
}

impl Search<'_> {
    /// Runs `points` as one generation, in parallel, and files it.
    fn generation(&self, log: &mut Log, points: &[Vec<f64>]) {
        let runs = points
            .par_iter()
            .map(|u| self.objective.evaluate(u))
            .collect();
        log.generation(runs);
        (self.progress)(log.evaluations.len(), log.best_so_far());
    }

    /// CMA-ES from `start`, restarted from the best point so far with a
    /// doubled population (IPOP) each time it converges without a failure.
    fn cma_es(&self, log: &mut Log, start: Vec<f64>) {
        let mut lambda = population(start.len());
        let mut start = start;
        for restart in 0u64.. {
            let seed = self.settings.seed.wrapping_mul(1000).wrapping_add(restart);
            let step = self.settings.initial_step;
            if let Stop::Search = self.cma_run(log, start.clone(), step, lambda, seed, None) {
                return;
            }
            lambda *= 2;
            start = log.best_point().unwrap_or(start);
        }
    }

    /// Local CMA-ES searches from the space-filling start's basins, best
    /// first: each from the best run not within [`BASIN_RADIUS`] of an
    /// earlier start, with the step [`BASIN_STEP`], until it converges or
    /// has not bettered its best for [`BASIN_PATIENCE`] generations. A
    /// plateau next to its bound (the jerk limit's, say) holds the best
    /// point of the start but gives a local search nothing to follow, so
    /// the search moves on to the next basin instead of wandering it.
    fn basins(&self, log: &mut Log) {
        let mut starts: Vec<Vec<f64>> = Vec::new();
        while let Some(start) = log.best_point_away_from(&starts, BASIN_RADIUS) {
            starts.push(start.clone());
            let lambda = population(start.len());
            let seed = self.settings.seed.wrapping_mul(1000);
            let seed = seed.wrapping_add(500 + starts.len() as u64);
            let patience = Some(BASIN_PATIENCE);
            if let Stop::Search = self.cma_run(log, start, BASIN_STEP, lambda, seed, patience) {
                return;
            }
        }
    }

    /// One CMA-ES run from `start` with `step` (quantiles) and population
    /// `lambda`, a generation at a time, until the budget would be passed
    /// or a run failed ([`Stop::Search`]), or CMA-ES converged or, with
    /// `patience`, that many generations have not bettered its best
    /// ([`Stop::Run`]).
    fn cma_run(
        &self,
        log: &mut Log,
        start: Vec<f64>,
        step: f64,
        lambda: usize,
        seed: u64,
        patience: Option<usize>,
    ) -> Stop {
        let runs = Mutex::new(Vec::new());
        let f = |x: &DVector<f64>| -> f64 {
            let e = self.objective.evaluate(&fold(x.as_slice()));
            let value = e.objective;
            runs.lock().expect("no panic holds it").push(e);
            value
        };
        let built = CMAESOptions::new(start, step)
            .population_size(lambda)
            .seed(seed)
            .build(f);
        let Ok(mut cma) = built else {
            return Stop::Search;
        };
        let (mut best, mut stalled) = (f64::INFINITY, 0);
        loop {
            if log.done(self.settings.budget, lambda) {
                return Stop::Search;
            }
            let ended = cma.next_parallel();
            let generation = std::mem::take(&mut *runs.lock().expect("no panic holds it"));
            let low = generation
                .iter()
                .map(|e| e.objective)
                .fold(f64::INFINITY, f64::min);
            log.generation(generation);
            (self.progress)(log.evaluations.len(), log.best_so_far());
            if low < best {
                (best, stalled) = (low, 0);
            } else {
                stalled += 1;
            }
            if ended.is_some() || patience.is_some_and(|p| stalled >= p) {
                return Stop::Run;
            }
        }
    }

    /// The cross-entropy method: draws a generation from independent
    /// Gaussians over the quantiles (folded into the box), refits their
    /// means and spreads to the best tenth, smoothed, and repeats.
    fn cross_entropy(&self, log: &mut Log) {
        let d = self.objective.space.parameters.len();
        let size = (10 * population(d))
            .min(self.settings.budget.div_ceil(4))
            .max(population(d));
        let elite = (size / 10).max(2);
        let mut mean = self.objective.space.nominal();
        let mut spread = vec![CE_SPREAD; d];
        let mut rng = ChaCha8Rng::seed_from_u64(self.settings.seed);
        loop {
            // The last generation takes what is left of the budget.
            let size = size.min(self.settings.budget.saturating_sub(log.evaluations.len()));
            if size < elite || log.done(self.settings.budget, size) {
                return;
            }
            let points: Vec<Vec<f64>> = (0..size)
                .map(|_| {
                    let x: Vec<f64> = (0..d)
                        .map(|k| mean[k] + spread[k] * normal(&mut rng))
                        .collect();
                    fold(&x)
                })
                .collect();
            let first = log.evaluations.len();
            self.generation(log, &points);
            let mut best: Vec<&Evaluation> = log.evaluations[first..].iter().collect();
            best.sort_by(|a, b| a.objective.total_cmp(&b.objective));
            for k in 0..d {
                let q: Vec<f64> = best[..elite]
                    .iter()
                    .map(|e| e.parameters[k].quantile)
                    .collect();
                let m = q.iter().sum::<f64>() / elite as f64;
                let v = q.iter().map(|x| (x - m).powi(2)).sum::<f64>() / elite as f64;
                mean[k] = CE_SMOOTHING * m + (1.0 - CE_SMOOTHING) * mean[k];
                spread[k] =
                    (CE_SMOOTHING * v.sqrt() + (1.0 - CE_SMOOTHING) * spread[k]).max(CE_MIN_SPREAD);
            }
        }
    }

    /// Up to `runs` space-filling points: the box's corners when they take
    /// at most half of them, its face centres when they fit in half of
    /// what is left, then Halton points shifted by a seeded offset
    /// (a Cranley–Patterson rotation, so that seeds give other points).
    fn space_filling(&self, log: &mut Log, runs: usize) {
        let space = self.objective.space;
        let d = space.parameters.len();
        let runs = runs.min(self.settings.budget.saturating_sub(log.evaluations.len()));
        let mut points = Vec::with_capacity(runs);
        if d < 20 && (1usize << d) <= runs / 2 {
            points.extend(
                (0..1usize << d).map(|c| (0..d).map(|k| extreme(c >> k & 1 == 1)).collect()),
            );
        }
        if 2 * d <= (runs - points.len()) / 2 {
            for k in 0..d {
                for high in [false, true] {
                    let mut u = vec![0.5; d];
                    u[k] = extreme(high);
                    points.push(u);
                }
            }
        }
        let mut rng = ChaCha8Rng::seed_from_u64(self.settings.seed);
        let shift: Vec<f64> = (0..d)
            .map(|_| crate::world::distribution::quantile_of_bits(rng.next_u64()))
            .collect();
        let bases = primes(d);
        let mut i = 1u64;
        while points.len() < runs {
            let u = (0..d).map(|k| (radical_inverse(i, bases[k]) + shift[k]).fract());
            points.push(fold(&u.collect::<Vec<_>>()));
            i += 1;
        }
        let lambda = population(d);
        for chunk in points.chunks(lambda) {
            if log.done(self.settings.budget, chunk.len()) {
                return;
            }
            self.generation(log, chunk);
        }
    }

    /// Uniform random quantiles, a generation at a time.
    fn random(&self, log: &mut Log) {
        let d = self.objective.space.parameters.len();
        let lambda = population(d);
        let mut rng = ChaCha8Rng::seed_from_u64(self.settings.seed);
        let mut draw = || crate::world::distribution::quantile_of_bits(rng.next_u64());
        while !log.done(self.settings.budget, lambda) {
            let points: Vec<Vec<f64>> = (0..lambda)
                .map(|_| (0..d).map(|_| draw()).collect())
                .collect();
            self.generation(log, &points);
        }
    }
}

/// What ended a CMA-ES run ([`Search::cma_run`]).
enum Stop {
    /// The whole search: the budget, a failing run, or CMA-ES refused its
    /// start.
    Search,
    /// This run alone: it converged, or stopped improving.
    Run,
}

/// How far, in the largest quantile difference, a local search's start
/// lies from every earlier one ([`Search::basins`]).
const BASIN_RADIUS: f64 = 0.1;
/// A local search's initial step, in quantiles.
const BASIN_STEP: f64 = 0.05;
/// Generations without a better run after which a local search moves on.
const BASIN_PATIENCE: usize = 3;

/// The cross-entropy method's first spread of each quantile.
const CE_SPREAD: f64 = 0.3;
/// Its smallest spread, so that it keeps looking around its mean.
const CE_MIN_SPREAD: f64 = 0.02;
/// The weight of each generation's refit against the last.
const CE_SMOOTHING: f64 = 0.7;

/// The quantile of a box's face: its lowest or its highest.
fn extreme(high: bool) -> f64 {
    match high {
        true => crate::world::distribution::QUANTILE_MAX,
        false => crate::world::distribution::QUANTILE_MIN,
    }
}

/// A standard normal draw (Box–Muller).
fn normal(rng: &mut ChaCha8Rng) -> f64 {
    let u1 = crate::world::distribution::quantile_of_bits(rng.next_u64());
    let u2 = crate::world::distribution::quantile_of_bits(rng.next_u64());
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

/// The first `n` primes: the Halton sequence's bases.
pub(super) fn primes(n: usize) -> Vec<u64> {
    let mut found: Vec<u64> = Vec::with_capacity(n);
    let mut candidate = 2u64;
    while found.len() < n {
        if found
            .iter()
            .take_while(|p| *p * *p <= candidate)
            .all(|p| candidate % p != 0)
        {
            found.push(candidate);
        }
        candidate += 1;
    }
    found
}

/// The van der Corput radical inverse of `i` in `base`: its digits
/// mirrored about the point.
pub(super) fn radical_inverse(mut i: u64, base: u64) -> f64 {
    let (mut inverse, mut scale) = (0.0, 1.0 / base as f64);
    while i > 0 {
        inverse += (i % base) as f64 * scale;
        i /= base;
        scale /= base as f64;
    }
    inverse
}

/// Moves each field of the failing `u` (of `margin`) back to nominal while
/// the run still fails, then bisects toward nominal the fields that must
/// stay.
fn shrink(objective: &Objective, mut u: Vec<f64>, mut margin: f64, steps: u32) -> Shrunk {
    let space = objective.space;
    let before = space.values(&u);
    let nominal = space.nominal();
    let mut runs = 0;
    // Drop whole fields first, until no more can go.
    let mut dropped = true;
    while dropped {
        dropped = false;
        for k in 0..u.len() {
            if u[k] == nominal[k] {
                continue;
            }
            let mut trial = u.clone();
            trial[k] = nominal[k];
            runs += 1;
            if let Some(m) = objective.fails(&trial) {
                (u, margin, dropped) = (trial, m, true);
            }
        }
    }
    for (k, p) in space.parameters.iter().enumerate() {
        if u[k] == nominal[k] {
            continue;
        }
        let value = |q: f64| numeric(p, q);
        let (Some(mut pass), Some(mut fail)) = (value(nominal[k]), value(u[k])) else {
            continue;
        };
        for _ in 0..steps {
            let mid = 0.5 * (pass + fail);
            let mut trial = u.clone();
            trial[k] = p.distribution.rank(mid).expect("numeric");
            runs += 1;
            match objective.fails(&trial) {
                Some(m) => (u, margin, fail) = (trial, m, mid),
                None => pass = mid,
            }
        }
    }
    let differing = space
        .parameters
        .iter()
        .zip(u.iter().zip(&nominal))
        .filter(|(_, (a, b))| a != b)
        .map(|(p, _)| p.field.clone())
        .collect();
    Shrunk {
        before,
        after: space.values(&u),
        differing,
        margin,
        runs,
        quantiles: u,
    }
}

/// The number a numeric parameter takes at quantile `q`; `None` for a
/// choice.
fn numeric(p: &crate::world::distribution::Parameter, q: f64) -> Option<f64> {
    match p.distribution {
        crate::world::distribution::Distribution::Choice(_) => None,
        _ => p.distribution.quantile(q).as_float(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn halton_bases_are_the_primes_and_their_radical_inverses_mirror_the_digits() {
        assert_eq!(primes(6), [2, 3, 5, 7, 11, 13]);
        let base2: Vec<f64> = (1..=4).map(|i| radical_inverse(i, 2)).collect();
        assert_eq!(base2, [0.5, 0.25, 0.75, 0.125]);
        assert!((radical_inverse(5, 3) - 7.0 / 9.0).abs() < 1e-15); // 12 in base 3
    }

    #[test]
    fn fold_reflects_into_the_open_box() {
        let u = fold(&[-0.25, 1.25, 2.5, 0.5]);
        assert_eq!(u, [0.25, 0.75, 0.5, 0.5]);
        let edge = fold(&[0.0, 1.0]);
        assert!(edge[0] > 0.0 && edge[1] < 1.0);
    }
}
