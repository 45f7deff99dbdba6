//! Failure probability with confidence: how likely a run of a randomized
//! world is not to do what the world expects, `p = P(fail)` over its
//! distributions, with a 95 % interval.
//!
//! # The estimators
//! Every distribution is sampled through its quantile, so the world's
//! distributions are the uniform density on the quantile box `(0, 1)^d`,
//! and `p` is the box's failing volume.
//!
//! - [`Method::MonteCarlo`], the baseline, runs the worlds that seeds
//!   `(seed − 1)·budget + 1 ..= seed·budget` draw, exactly as
//!   `itersteer sweep --seeds` would, and gives `k / n` with its exact
//!   (Clopper–Pearson) interval.
//! - [`Method::ImportanceSampling`], the default, is adaptive importance
//!   sampling (the cross-entropy method for rare events, with a
//!   nonparametric proposal and a defensive mixture):
//!   1. **Exploration**, [`Settings::exploration_share`] of the budget in
//!      stages of [`Settings::stage_share`]: a stage of Halton points with a
//!      seeded shift, then stages drawn from the proposal, refitted after
//!      each. The proposal mixes a product of per-parameter kernel
//!      densities fitted to the failures so far (each weighing `1 / q`, its
//!      stage's failures weighing the same in all), and, with weight 0.2,
//!      one fitted to the passing draws at the last stage's lowest tenth of
//!      falsify's scaled margin: the cross-entropy level, which keeps
//!      looking where runs come close. Exploration draws keep weight 0.3 on
//!      the world's own distributions, to find other failing regions.
//!   2. **Estimation**: the rest of the budget is drawn independently from
//!      the last proposal, a *defensive mixture*
//!      `q(u) = α + (1 − α)·g(u)` with `α` = [`Settings::defensive`]: the
//!      world's own distributions keep weight `α`, so every weight
//!      `1 / q` is at most `1 / α` and no failing region has zero density.
//!      The estimate is `p̂ = mean(1[fail] / q)` over these draws only, so it
//!      is unbiased whatever exploration did.
//!
//!   The kernels are truncated normals on `[0, 1]` with Silverman's robust
//!   bandwidth per parameter; each parameter's density keeps at least a
//!   tenth on the uniform. A product of marginals covers a box, band or
//!   corner whole; a joint kernel density fitted to few failures shrinks
//!   onto them and leaves the rest of the region to heavy defensive draws
//!   (measured on the falsification benchmark, where it did).
//!
//! # The interval and its assumptions
//! The estimation draws are independent and identically distributed, so
//! `p̂` is a mean with a sample variance `s²/n`. The interval is the exact
//! binomial interval of the *effective counts* with that mean and variance:
//! `n_eff = p̂(1 − p̂)/(s²/n)` trials of which `p̂·n_eff` fail (the
//! Clopper–Pearson interval on real counts). For plain Monte Carlo,
//! `n_eff = n − 1`. With no failing estimation draw, the upper end is
//! Clopper–Pearson's for zero failures divided by `α`: a failure of
//! probability `p` under the world is drawn with probability at least
//! `α·p` under the mixture.
//!
//! What it assumes, and what it cannot see: a failing region that
//! exploration did not find is sampled only through the defensive share,
//! so its contribution is estimated from few, heavy draws; the variance,
//! and the interval, then understate the uncertainty. The failure modes
//! found say which regions the estimate rests on.
//!
//! A run that ends in an error, or a draw that is no valid world, counts as
//! a failure: it is not what the world expects.
//!
//! Everything is deterministic for a settings seed: draws come from one
//! seeded stream, runs go in parallel and are read in draw order.

use std::collections::BTreeMap;
use std::sync::Arc;

use rand::{RngCore, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use serde::Serialize;
use statrs::distribution::{Continuous, ContinuousCDF, Normal};

use super::falsify::{primes, radical_inverse, space_expecting_pass, Objective, Unfit};
use super::{run, NullRecorder, RunOptions, Verdict};
use crate::world::distribution::{quantile_of_bits, QUANTILE_MAX, QUANTILE_MIN};
use crate::world::{Check, Space, World, WorldError};

/// The estimator.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Method {
    /// The default: adaptive importance sampling (see the module docs).
    ImportanceSampling,
    /// Plain Monte Carlo over the seeds a sweep would run.
    MonteCarlo,
}

impl Method {
    /// Its name, as `--method` takes it.
    pub fn name(self) -> &'static str {
        match self {
            Method::ImportanceSampling => "importance-sampling",
            Method::MonteCarlo => "monte-carlo",
        }
    }
}

/// Settings of an estimate.
#[derive(Clone, Debug)]
pub struct Settings {
    /// Runs the estimate may spend, exploration included. Default 2000;
    /// importance sampling needs at least [`MIN_BUDGET`].
    pub budget: usize,
    /// Seed of the estimate's draws. Default 1.
    pub seed: u64,
    /// The estimator. Default [`Method::ImportanceSampling`].
    pub method: Method,
    /// `α`: the world's own distributions' weight in the proposal, in
    /// `(0, 1]`. Default 0.1, so no draw weighs more than 10.
    pub defensive: f64,
    /// The share of the budget in each exploration stage. Default 0.1.
    pub stage_share: f64,
    /// The share of the budget exploration takes. Default 0.5.
    pub exploration_share: f64,
    /// The interval's confidence. Default 0.95.
    pub confidence: f64,
}

/// The smallest budget importance sampling takes: ten stages of ten.
pub const MIN_BUDGET: usize = 100;

impl Default for Settings {
    fn default() -> Self {
        Settings {
            budget: 2000,
            seed: 1,
            method: Method::ImportanceSampling,
            defensive: 0.1,
            stage_share: 0.1,
            exploration_share: 0.5,
            confidence: 0.95,
        }
    }
}

impl Settings {
    /// Sets [`Settings::budget`].
    pub fn with_budget(mut self, budget: usize) -> Self {
        self.budget = budget;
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
    /// Sets [`Settings::defensive`].
    pub fn with_defensive(mut self, defensive: f64) -> Self {
        self.defensive = defensive;
        self
    }

    fn validate(&self) -> Result<(), RiskError> {
        let bad = |name: &'static str, value: String, reason: &str| {
            Err(RiskError::Setting {
                name,
                value,
                reason: reason.into(),
            })
        };
        let min = match self.method {
            Method::ImportanceSampling => MIN_BUDGET,
            Method::MonteCarlo => 1,
        };
        if self.budget < min {
            let reason = format!("{} needs at least {min} runs", self.method.name());
            return bad("budget", self.budget.to_string(), &reason);
        }
        if !(self.defensive > 0.0 && self.defensive <= 1.0) {
            return bad(
                "defensive",
                self.defensive.to_string(),
                "must lie in (0, 1]",
            );
        }
        if !(self.confidence > 0.0 && self.confidence < 1.0) {
            return bad(
                "confidence",
                self.confidence.to_string(),
                "must lie in (0, 1)",
            );
        }
        Ok(())
    }
}

/// Why an estimate cannot be made.
#[derive(Debug, thiserror::Error)]
pub enum RiskError {
    /// The world file has no distribution.
    #[error("{0}: has no distribution to estimate a failure probability over: give a field a uniform, normal or choice (see worlds/README.md)")]
    NoSpace(String),
    /// The world expects failures.
    #[error("{file}: criteria.expected_failures = [{expected}]: risk estimates how often a world expected to pass fails")]
    ExpectsFailure {
        /// The world file.
        file: String,
        /// Its expected failures.
        expected: String,
    },
    /// A setting out of its range.
    #[error("{name} {value}: {reason}")]
    Setting {
        /// The setting.
        name: &'static str,
        /// Its value.
        value: String,
        /// Why it is refused.
        reason: String,
    },
    /// The nominal world is invalid.
    #[error(transparent)]
    World(#[from] WorldError),
}

/// The part of an estimate a draw belongs to.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Phase {
    /// Fitting the proposal; not in the estimate.
    Exploration,
    /// Drawn from the final proposal; the estimate is their mean.
    Estimation,
}

/// One drawn world and its run.
#[derive(Clone, Debug, Serialize)]
pub struct Draw {
    /// Its place among the estimate's runs, from 0.
    pub index: usize,
    /// Its stage, from 0.
    pub stage: usize,
    /// Exploration or estimation.
    pub phase: Phase,
    /// The parameters' quantiles.
    pub quantiles: Vec<f64>,
    /// The density it was drawn from, at it (the world's is 1).
    pub density: f64,
    /// The run's seed (sensor noise).
    pub seed: u64,
    /// Falsify's objective: negative for a failing run.
    pub objective: f64,
    /// Whether the run did not do what the world expects.
    pub failed: bool,
    /// The deciding checks that failed.
    pub checks: Vec<Check>,
    /// The error, for a run that could not finish or a draw that is no
    /// valid world.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub error: Option<String>,
}

impl Draw {
    /// Its importance weight `1 / q(u)`.
    pub fn weight(&self) -> f64 {
        1.0 / self.density
    }
}

/// Where in the box a failure mode's draws lie, for one parameter.
#[derive(Clone, Debug, Serialize)]
pub struct Span {
    /// The field.
    pub field: String,
    /// The weighted 5th percentile of its quantile.
    pub low: f64,
    /// The weighted 95th percentile.
    pub high: f64,
}

/// The failing draws that share their failing checks.
#[derive(Clone, Debug, Serialize)]
pub struct FailureMode {
    /// The checks that fail; empty for errors.
    pub checks: Vec<Check>,
    /// Whether these runs ended in an error.
    pub error: bool,
    /// Its failing draws, both phases.
    pub draws: usize,
    /// Its share of the estimate.
    pub share: f64,
    /// Where its draws lie, every parameter.
    pub spans: Vec<Span>,
}

impl FailureMode {
    /// Its name: the checks joined with `+`, or `error`.
    pub fn name(&self) -> String {
        match self.error {
            true => "error".into(),
            false => Check::list(&self.checks).replace(", ", " + "),
        }
    }
}

/// An estimate of a world's failure probability.
#[derive(Clone, Debug, Serialize)]
pub struct Risk {
    /// The world file.
    pub world: String,
    /// The estimator.
    pub method: Method,
    /// `p̂`.
    pub estimate: f64,
    /// Its interval at [`Risk::confidence`], `[lower, upper]`.
    pub interval: [f64; 2],
    /// The interval's confidence.
    pub confidence: f64,
    /// Runs spent, exploration included.
    pub runs: usize,
    /// Of those, exploration's.
    pub exploration_runs: usize,
    /// Failing draws in the estimation phase.
    pub failing_runs: usize,
    /// Kish's effective sample size of the failing estimation draws'
    /// weights, `(Σw)² / Σw²`: how many equally weighted failures they
    /// are worth.
    pub effective_sample_size: f64,
    /// The plain Monte Carlo runs whose binomial variance equals this
    /// estimate's, `p̂(1 − p̂)/var(p̂)`: what Monte Carlo would need for the
    /// same precision.
    pub monte_carlo_runs: f64,
    /// The defensive weight `α`.
    pub defensive: f64,
    /// The distributed fields, in the draws' quantile order.
    pub fields: Vec<String>,
    /// The failure modes, largest share first.
    pub modes: Vec<FailureMode>,
    /// Every draw.
    pub draws: Vec<Draw>,
}

impl Risk {
    /// Half the interval's width over the estimate; `inf` at 0.
    pub fn relative_half_width(&self) -> f64 {
        (self.interval[1] - self.interval[0]) / 2.0 / self.estimate
    }
}

/// Estimates `world`'s failure probability; `progress` hears the runs
/// spent and the failures seen after every stage.
pub fn risk(
    world: &World,
    settings: &Settings,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<Risk, RiskError> {
    settings.validate()?;
    let space = space_of(world)?;
    let mut objective = Objective::new(&space, None);
    objective.calibrate()?;
    let mut sampler = Sampler {
        objective: &objective,
        settings,
        progress,
        rng: ChaCha8Rng::seed_from_u64(settings.seed),
        draws: Vec::new(),
    };
    let proposal = match settings.method {
        Method::ImportanceSampling => sampler.importance_sampling(),
        Method::MonteCarlo => {
            sampler.monte_carlo();
            Proposal::nominal()
        }
    };
    Ok(estimate_from(
        world,
        &space,
        settings,
        &proposal,
        sampler.draws,
    ))
}

/// The space of a world `risk` can estimate over.
fn space_of(world: &World) -> Result<Arc<Space>, RiskError> {
    space_expecting_pass(world).map_err(|unfit| match unfit {
        Unfit::NoSpace => RiskError::NoSpace(world.file.clone()),
        Unfit::ExpectsFailure(expected) => RiskError::ExpectsFailure {
            file: world.file.clone(),
            expected,
        },
    })
}

/// Draws and runs: the estimate's moving parts.
struct Sampler<'a> {
    objective: &'a Objective<'a>,
    settings: &'a Settings,
    progress: &'a (dyn Fn(usize, usize) + Sync),
    rng: ChaCha8Rng,
    draws: Vec<Draw>,
}

/// One point to run: its quantiles, the density it was drawn from, its seed.
type Point = (Vec<f64>, f64, u64);

impl Sampler<'_> {
    fn dimension(&self) -> usize {
        self.objective.space.parameters.len()
    }

    fn stage_size(&self) -> usize {
        ((self.settings.budget as f64 * self.settings.stage_share) as usize).max(10)
    }

    /// Runs `points` as one stage, in parallel, and files them in order.
    fn stage(&mut self, points: Vec<Point>, phase: Phase) {
        let stage = self.draws.last().map_or(0, |d| d.stage + 1);
        let first = self.draws.len();
        let runs: Vec<Draw> = points
            .into_par_iter()
            .enumerate()
            .map(|(i, (u, density, seed))| self.run(first + i, stage, phase, u, density, seed))
            .collect();
        self.draws.extend(runs);
        let failed = self.draws.iter().filter(|d| d.failed).count();
        (self.progress)(self.draws.len(), failed);
    }

    fn run(
        &self,
        index: usize,
        stage: usize,
        phase: Phase,
        u: Vec<f64>,
        density: f64,
        seed: u64,
    ) -> Draw {
        let mut draw = Draw {
            index,
            stage,
            phase,
            quantiles: Vec::new(),
            density,
            seed,
            objective: f64::NEG_INFINITY,
            failed: true,
            checks: Vec::new(),
            error: None,
        };
        match self
            .objective
            .space
            .world_at(&u, &format!("risk draw {index}"))
        {
            Err(e) => draw.error = Some(e.to_string()),
            Ok(world) => {
                let summary = run(&world, RunOptions { seed: Some(seed) }, &mut NullRecorder);
                draw.objective = self.objective.objective(&summary);
                draw.failed = summary.verdict() != Verdict::Pass;
                draw.checks = summary.failed_checks.clone();
                draw.error = summary.supervisor_error.clone();
            }
        }
        draw.quantiles = u;
        draw
    }

    /// Plain Monte Carlo over the seeds a sweep would run.
    fn monte_carlo(&mut self) {
        let (n, stage) = (self.settings.budget as u64, self.stage_size() as u64);
        let first = (self.settings.seed - 1).saturating_mul(n) + 1;
        let mut seed = first;
        while seed < first + n {
            let end = (seed + stage).min(first + n);
            let points = (seed..end)
                .map(|s| (self.objective.space.draw(s), 1.0, s))
                .collect();
            self.stage(points, Phase::Estimation);
            seed = end;
        }
    }

    /// Exploration, then estimation from the last proposal; that proposal.
    fn importance_sampling(&mut self) -> Proposal {
        let d = self.dimension();
        let stage = self.stage_size();
        let points = self.halton(stage);
        self.stage(points, Phase::Exploration);
        let exploration_budget =
            (self.settings.budget as f64 * self.settings.exploration_share) as usize;
        let explore = self.settings.defensive.max(EXPLORATION_DEFENSIVE);
        let mut proposal = self.refit(explore);
        while self.draws.len() + stage <= exploration_budget {
            let points = self.sample(&proposal, stage, d);
            self.stage(points, Phase::Exploration);
            let last = self.draws.len() + stage > exploration_budget;
            proposal = self.refit(if last {
                self.settings.defensive
            } else {
                explore
            });
        }
        while self.draws.len() < self.settings.budget {
            let n = stage.min(self.settings.budget - self.draws.len());
            let points = self.sample(&proposal, n, d);
            self.stage(points, Phase::Estimation);
        }
        proposal
    }

    /// `n` Halton points with a seeded shift, each with a fresh run seed.
    fn halton(&mut self, n: usize) -> Vec<Point> {
        let d = self.dimension();
        let shift: Vec<f64> = (0..d)
            .map(|_| quantile_of_bits(self.rng.next_u64()))
            .collect();
        let bases = primes(d);
        (1..=n as u64)
            .map(|i| {
                let u = (0..d)
                    .map(|k| (radical_inverse(i, bases[k]) + shift[k]).fract())
                    .map(|x| x.clamp(QUANTILE_MIN, QUANTILE_MAX))
                    .collect();
                (u, 1.0, self.rng.next_u64())
            })
            .collect()
    }

    fn sample(&mut self, proposal: &Proposal, n: usize, d: usize) -> Vec<Point> {
        (0..n)
            .map(|_| {
                let u = proposal.draw(&mut self.rng, d);
                let density = proposal.density(&u);
                (u, density, self.rng.next_u64())
            })
            .collect()
    }

    /// The proposal fitted to the draws so far: a component fitted to the
    /// failures, and one to the passing draws at or below the last stage's
    /// lowest tenth by objective (the cross-entropy method's level, which
    /// falls stage by stage as the proposal closes in) with weight
    /// [`NEAR_MISS_SHARE`]: while the first closes in on the failures
    /// found, the second keeps looking where runs come close.
    ///
    /// Each failure weighs `1 / q`, so that within a stage the weights
    /// correct the proposal's shape toward the failing region as the
    /// world's distributions weigh it (the cross-entropy update); each
    /// stage's failures weigh the same in all, so that a region found once,
    /// early, is not outweighed by the later stages that close in elsewhere.
    fn refit(&self, defensive: f64) -> Proposal {
        let level = self.last_stage_level();
        let mut per_stage: BTreeMap<usize, f64> = BTreeMap::new();
        for d in self.draws.iter().filter(|d| d.failed) {
            *per_stage.entry(d.stage).or_default() += d.weight();
        }
        let failures: Vec<(&[f64], f64)> = self
            .draws
            .iter()
            .filter(|d| d.failed)
            .map(|d| (d.quantiles.as_slice(), d.weight() / per_stage[&d.stage]))
            .collect();
        let near: Vec<(&[f64], f64)> = self
            .draws
            .iter()
            .filter(|d| !d.failed && d.objective <= level)
            .map(|d| (d.quantiles.as_slice(), 1.0))
            .collect();
        Proposal::fit(&failures, &near, self.dimension(), defensive)
    }

    /// The lowest tenth of the objectives of the last stage's passing runs.
    fn last_stage_level(&self) -> f64 {
        let last = self.draws.last().map_or(0, |d| d.stage);
        let mut objectives: Vec<f64> = self
            .draws
            .iter()
            .filter(|d| d.stage == last && !d.failed)
            .map(|d| d.objective)
            .collect();
        objectives.sort_by(f64::total_cmp);
        objectives
            .get(objectives.len() / 10)
            .copied()
            .unwrap_or(0.0)
    }
}

/// The smallest kernel bandwidth, in quantiles.
const BANDWIDTH_MIN: f64 = 0.005;
/// The largest, in quantiles: wider is as good as uniform.
const BANDWIDTH_MAX: f64 = 0.5;
/// The elite's effective size at which each parameter's density keeps
/// half its weight on the uniform: `β = 1 / (1 + m / BREADTH)`.
const BREADTH: f64 = 5.0;

/// The smallest weight of the uniform in each parameter's density, so
/// that the edges of a failing region the kernels undersample are still
/// drawn.
const UNIFORM_MIN: f64 = 0.1;
/// The uniform's weight in the proposals exploration draws from: more
/// than the estimate's, to find failing regions away from the first ones.
const EXPLORATION_DEFENSIVE: f64 = 0.3;

/// One parameter's density on `[0, 1]`: uniform with weight `uniform`,
/// else a weighted kernel density of truncated normals.
#[derive(Clone, Debug)]
struct Marginal {
    uniform: f64,
    bandwidth: f64,
    centres: Vec<f64>,
    /// The kernels' weights, summing to 1, and cumulated for drawing.
    weights: Vec<f64>,
    cumulative: Vec<f64>,
    /// Per kernel: `Φ` at the box's lower end, and the mass inside it.
    lower: Vec<f64>,
    mass: Vec<f64>,
}

impl Marginal {
    /// Kernels at `centres` of normalised `weights`, of Silverman's robust
    /// bandwidth for the weighted spread and effective size `m`.
    fn fit(centres: Vec<f64>, weights: Vec<f64>, m: f64) -> Self {
        let mean: f64 = centres.iter().zip(&weights).map(|(c, w)| w * c).sum();
        let var: f64 = centres
            .iter()
            .zip(&weights)
            .map(|(c, w)| w * (c - mean).powi(2))
            .sum();
        let spread = var.sqrt().min(interquartile(&centres, &weights) / 1.34);
        let bandwidth = (1.06 * spread * m.powf(-0.2)).clamp(BANDWIDTH_MIN, BANDWIDTH_MAX);
        let normal = Normal::standard();
        let (lower, mass) = centres
            .iter()
            .map(|c| {
                let lower = normal.cdf(-c / bandwidth);
                (lower, normal.cdf((1.0 - c) / bandwidth) - lower)
            })
            .unzip();
        let cumulative = weights
            .iter()
            .scan(0.0, |acc, w| {
                *acc += w;
                Some(*acc)
            })
            .collect();
        Marginal {
            uniform: (1.0 / (1.0 + m / BREADTH)).max(UNIFORM_MIN),
            bandwidth,
            centres,
            weights,
            cumulative,
            lower,
            mass,
        }
    }

    fn density(&self, x: f64) -> f64 {
        let normal = Normal::standard();
        let h = self.bandwidth;
        let kde: f64 = (0..self.centres.len())
            .map(|j| self.weights[j] * normal.pdf((x - self.centres[j]) / h) / (h * self.mass[j]))
            .sum();
        self.uniform + (1.0 - self.uniform) * kde
    }

    fn draw(&self, rng: &mut ChaCha8Rng) -> f64 {
        let mut uniform = || quantile_of_bits(rng.next_u64());
        if uniform() < self.uniform {
            return uniform();
        }
        let pick = uniform();
        let j = self
            .cumulative
            .partition_point(|c| *c < pick)
            .min(self.centres.len() - 1);
        let p = self.lower[j] + uniform() * self.mass[j];
        let x = self.centres[j] + self.bandwidth * Normal::standard().inverse_cdf(p);
        match x.is_nan() {
            true => self.centres[j],
            false => x.clamp(QUANTILE_MIN, QUANTILE_MAX),
        }
    }
}

/// The weighted interquartile range of `values`.
fn interquartile(values: &[f64], weights: &[f64]) -> f64 {
    let mut points: Vec<(f64, f64)> = values
        .iter()
        .copied()
        .zip(weights.iter().copied())
        .collect();
    points.sort_by(|a, b| a.0.total_cmp(&b.0));
    weighted_quantile(&points, 0.75) - weighted_quantile(&points, 0.25)
}

/// A defensive mixture over the quantile box: the uniform density with
/// weight `defensive`, else independent [`Marginal`]s. Failing regions in
/// these worlds are boxes, bands and corners, which a product of
/// marginals covers whole; a joint kernel density fitted to few failures
/// would shrink onto the first ones and leave the rest to the heavy
/// defensive draws.
#[derive(Clone, Debug)]
struct Proposal {
    defensive: f64,
    /// Each product density and its weight, the weights summing to 1.
    components: Vec<(f64, Vec<Marginal>)>,
}

/// The weight of the near misses' component once failures are found.
const NEAR_MISS_SHARE: f64 = 0.2;

impl Proposal {
    /// The world's own distributions.
    fn nominal() -> Self {
        Proposal {
            defensive: 1.0,
            components: Vec::new(),
        }
    }

    /// Product densities fitted to the weighted failures and near misses.
    fn fit(failures: &[(&[f64], f64)], near: &[(&[f64], f64)], d: usize, defensive: f64) -> Self {
        let product = |points: &[(&[f64], f64)]| -> Vec<Marginal> {
            let total: f64 = points.iter().map(|p| p.1).sum();
            let weights: Vec<f64> = points.iter().map(|p| p.1 / total).collect();
            let m = 1.0 / weights.iter().map(|w| w * w).sum::<f64>();
            (0..d)
                .map(|k| Marginal::fit(points.iter().map(|p| p.0[k]).collect(), weights.clone(), m))
                .collect()
        };
        let mut components = Vec::new();
        match (failures.is_empty(), near.is_empty()) {
            (true, true) => return Proposal::nominal(),
            (false, true) => components.push((1.0, product(failures))),
            (true, false) => components.push((1.0, product(near))),
            (false, false) => {
                components.push((1.0 - NEAR_MISS_SHARE, product(failures)));
                components.push((NEAR_MISS_SHARE, product(near)));
            }
        }
        Proposal {
            defensive: defensive.min(1.0),
            components,
        }
    }

    /// `q(u)`.
    fn density(&self, u: &[f64]) -> f64 {
        let mixture: f64 = self
            .components
            .iter()
            .map(|(weight, marginals)| {
                let product: f64 = marginals
                    .iter()
                    .zip(u)
                    .map(|(g, &x)| g.density(x))
                    .product();
                weight * product
            })
            .sum();
        match self.components.is_empty() {
            true => 1.0,
            false => self.defensive + (1.0 - self.defensive) * mixture,
        }
    }

    /// A draw from `q`.
    fn draw(&self, rng: &mut ChaCha8Rng, d: usize) -> Vec<f64> {
        let mut pick = quantile_of_bits(rng.next_u64());
        if self.components.is_empty() || pick < self.defensive {
            return (0..d).map(|_| quantile_of_bits(rng.next_u64())).collect();
        }
        pick = (pick - self.defensive) / (1.0 - self.defensive);
        let mut chosen = &self.components[self.components.len() - 1].1;
        for (weight, marginals) in &self.components {
            if pick < *weight {
                chosen = marginals;
                break;
            }
            pick -= weight;
        }
        chosen.iter().map(|g| g.draw(rng)).collect()
    }
}

/// The estimate, its interval and its failure modes from the draws.
fn estimate_from(
    world: &World,
    space: &Space,
    settings: &Settings,
    proposal: &Proposal,
    draws: Vec<Draw>,
) -> Risk {
    let estimation: Vec<&Draw> = draws
        .iter()
        .filter(|d| d.phase == Phase::Estimation)
        .collect();
    let y: Vec<f64> = estimation
        .iter()
        .map(|d| if d.failed { d.weight() } else { 0.0 })
        .collect();
    let (estimate, interval, monte_carlo_runs) =
        weighted_interval(&y, settings.confidence, proposal.defensive);
    let failing: Vec<f64> = y.iter().copied().filter(|w| *w > 0.0).collect();
    let sum: f64 = failing.iter().sum();
    let effective_sample_size = match failing.is_empty() {
        true => 0.0,
        false => sum * sum / failing.iter().map(|w| w * w).sum::<f64>(),
    };
    let fields: Vec<String> = space.parameters.iter().map(|p| p.field.clone()).collect();
    Risk {
        world: world.file.clone(),
        method: settings.method,
        estimate,
        interval,
        confidence: settings.confidence,
        runs: draws.len(),
        exploration_runs: draws.len() - estimation.len(),
        failing_runs: failing.len(),
        effective_sample_size,
        monte_carlo_runs,
        defensive: proposal.defensive,
        modes: modes(&draws, &fields),
        fields,
        draws,
    }
}

/// The mean of `y` (each `1[fail] / q`), its interval at `confidence`, and
/// the Monte Carlo runs of the same variance (see the module docs).
pub fn weighted_interval(y: &[f64], confidence: f64, defensive: f64) -> (f64, [f64; 2], f64) {
    let n = y.len() as f64;
    let alpha = 1.0 - confidence;
    let mean = y.iter().sum::<f64>() / n;
    if mean == 0.0 {
        let upper = crate::stats::clopper_pearson(0, y.len() as u64, alpha).1 / defensive;
        return (0.0, [0.0, upper.min(1.0)], 0.0);
    }
    let variance = y.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0).max(1.0) / n;
    let p = mean.min(1.0);
    let n_eff = match variance > 0.0 {
        true => p * (1.0 - p) / variance,
        false => n,
    };
    let (lo, hi) = crate::stats::clopper_pearson_effective(p * n_eff, n_eff, alpha);
    (mean, [lo, hi], n_eff)
}

/// The failing draws grouped by what failed, largest share first.
fn modes(draws: &[Draw], fields: &[String]) -> Vec<FailureMode> {
    let mut groups: BTreeMap<(bool, Vec<Check>), Vec<&Draw>> = BTreeMap::new();
    for d in draws.iter().filter(|d| d.failed) {
        let key = (d.error.is_some(), d.checks.clone());
        groups.entry(key).or_default().push(d);
    }
    let estimated = |d: &&&Draw| d.phase == Phase::Estimation;
    let total: f64 = draws
        .iter()
        .filter(|d| d.failed && d.phase == Phase::Estimation)
        .map(Draw::weight)
        .sum();
    let mut modes: Vec<FailureMode> = groups
        .into_iter()
        .map(|((error, checks), members)| {
            let share: f64 = members.iter().filter(estimated).map(|d| d.weight()).sum();
            FailureMode {
                checks,
                error,
                draws: members.len(),
                share: if total > 0.0 {
                    share / total + 0.0
                } else {
                    0.0
                },
                spans: spans(&members, fields),
            }
        })
        .collect();
    modes.sort_by(|a, b| b.share.total_cmp(&a.share).then(b.draws.cmp(&a.draws)));
    modes
}

/// Each parameter's weighted 5th and 95th percentile over `members`.
fn spans(members: &[&Draw], fields: &[String]) -> Vec<Span> {
    fields
        .iter()
        .enumerate()
        .map(|(k, field)| {
            let mut points: Vec<(f64, f64)> = members
                .iter()
                .map(|d| (d.quantiles[k], d.weight()))
                .collect();
            points.sort_by(|a, b| a.0.total_cmp(&b.0));
            Span {
                field: field.clone(),
                low: weighted_quantile(&points, 0.05),
                high: weighted_quantile(&points, 0.95),
            }
        })
        .collect()
}

/// The smallest value whose cumulative weight reaches `q` of the total, of
/// points sorted by value.
fn weighted_quantile(points: &[(f64, f64)], q: f64) -> f64 {
    let total: f64 = points.iter().map(|p| p.1).sum();
    let mut acc = 0.0;
    for &(x, w) in points {
        acc += w;
        if acc >= q * total {
            return x;
        }
    }
    points.last().map_or(f64::NAN, |p| p.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A proposal of two components on the unit square, one tight.
    fn proposal() -> Proposal {
        let failures: Vec<Vec<f64>> = (0..20)
            .map(|i| vec![0.02 + 0.001 * i as f64, 0.7 + 0.01 * i as f64])
            .collect();
        let near: Vec<Vec<f64>> = (0..30).map(|i| vec![0.1 + 0.02 * i as f64, 0.5]).collect();
        let weigh = |points: &[Vec<f64>]| -> Vec<(Vec<f64>, f64)> {
            points.iter().map(|p| (p.clone(), 1.0)).collect()
        };
        let (f, n) = (weigh(&failures), weigh(&near));
        let f: Vec<(&[f64], f64)> = f.iter().map(|(p, w)| (p.as_slice(), *w)).collect();
        let n: Vec<(&[f64], f64)> = n.iter().map(|(p, w)| (p.as_slice(), *w)).collect();
        Proposal::fit(&f, &n, 2, 0.1)
    }

    #[test]
    fn proposal_density_integrates_to_one_over_the_box() {
        let q = proposal();
        let cells = 800;
        let h = 1.0 / cells as f64;
        let total: f64 = (0..cells * cells)
            .map(|i| {
                let u = [
                    (i / cells) as f64 * h + h / 2.0,
                    (i % cells) as f64 * h + h / 2.0,
                ];
                q.density(&u) * h * h
            })
            .sum();
        assert!((total - 1.0).abs() < 2e-3, "{total}");
    }

    #[test]
    fn proposal_draws_have_the_density_it_states() {
        // E_q[1 / q] = 1 exactly when the draws follow q: the identity the
        // estimate's unbiasedness rests on.
        let q = proposal();
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let n = 200_000;
        let mean = (0..n)
            .map(|_| 1.0 / q.density(&q.draw(&mut rng, 2)))
            .sum::<f64>()
            / n as f64;
        assert!((mean - 1.0).abs() < 0.01, "{mean}");
        // And the tight corner is drawn far more often than its area.
        let tight = (0..10_000)
            .filter(|_| {
                let u = q.draw(&mut rng, 2);
                u[0] < 0.05 && u[1] > 0.6
            })
            .count();
        assert!(tight > 3000, "{tight}");
    }

    #[test]
    fn no_failing_draw_bounds_the_estimate_by_the_defensive_share() {
        let (mean, [lo, hi], runs) = weighted_interval(&[0.0; 1000], 0.95, 0.1);
        assert_eq!((mean, lo, runs), (0.0, 0.0, 0.0));
        let zero = crate::stats::clopper_pearson(0, 1000, 0.05).1;
        assert!((hi - zero / 0.1).abs() < 1e-15, "{hi}");
    }
}
