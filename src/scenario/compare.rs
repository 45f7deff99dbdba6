//! Did a change make the robot worse? Two sweeps' results (or two variants
//! of one) compared figure by figure, with statistics.
//!
//! Runs are paired by world name, overrides and seed. For each world ×
//! variant and each per-run figure ([`FIGURES`], then every check's
//! margin), a row gives the base and new medians and the shift of new
//! against base:
//! - **paired** (the same seeds on both sides): the Hodges–Lehmann estimate
//!   of the paired differences with the signed-rank test's exact (or, past
//!   50 seeds, normal) interval, and the Wilcoxon signed-rank p-value
//!   ([`stats::paired_shift`], [`stats::wilcoxon`]). A rank interval is
//!   distribution-free and reproducible, which a bootstrap of 50 seeds is
//!   not;
//! - **unpaired** (the seed sets differ): Mann–Whitney and the Hodges–
//!   Lehmann shift of the pairwise differences;
//! - **single run** (a world whose seed changes nothing, on both sides):
//!   one pair, compared as `diff` does, without a test.
//!
//! The pass rate gets an exact McNemar test on the paired verdicts (Fisher's
//! exact test unpaired) and a Wilson interval per side. Holm's adjustment
//! holds the family of the whole table at `alpha`. Each row's class:
//! `unchanged` when its interval lies within ±`min_effect` of the base
//! median (with a floor per figure); else `regressed` or `improved` when
//! the adjusted p-value is below `alpha` and the interval excludes zero
//! (`changed` for a figure with no better direction, such as the replan
//! count); else `inconclusive`, with the paired seeds a test would need to
//! resolve a shift of the observed size at 80 % power, at the level Holm's
//! first step asks of one row (`alpha / m`), and never fewer than the exact
//! test needs to reach that level at all.

use std::collections::{BTreeMap, BTreeSet};

use serde::Serialize;
use thiserror::Error;

use super::results::SweepResults;
use super::sweep::CaseResult;
use super::Verdict;
use crate::stats;

/// Which way a figure is better.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Better {
    /// Smaller is better (an error, a time).
    Lower,
    /// Larger is better (a margin, a pass rate).
    Higher,
    /// Neither: a change is reported, never a regression.
    Neither,
}

/// A per-run figure `compare` knows.
#[derive(Clone, Copy, Debug)]
pub struct Figure {
    /// Its name in the table, JSON and `--metric`.
    pub name: &'static str,
    /// Its unit.
    pub unit: &'static str,
    /// Which way is better.
    pub better: Better,
    /// The smallest shift that counts, in its unit, whatever the base
    /// median: below it a shift is `unchanged`.
    pub floor: f64,
    /// Its value in a run; `None` when the results lack it.
    pub of: fn(&CaseResult) -> Option<f64>,
}

/// The figures of every run, in the table's order; each check's margin
/// follows as `margin:<check>`.
pub const FIGURES: [Figure; 16] = [
    figure("time_over_no_jerk_bound", "", Better::Lower, 1e-3, |c| {
        c.metrics.time_over_no_jerk_bound
    }),
    figure("cross_track_max", "m", Better::Lower, 1e-3, |c| {
        Some(c.metrics.cross_track_max)
    }),
    figure("cross_track_rms", "m", Better::Lower, 5e-4, |c| {
        Some(c.metrics.cross_track_rms)
    }),
    figure("heading_error_max", "rad", Better::Lower, 5e-3, |c| {
        Some(c.metrics.heading_error_max)
    }),
    figure("v_over_limit", "", Better::Lower, 1e-3, |c| {
        Some(c.metrics.v_ratio)
    }),
    figure("a_over_limit", "", Better::Lower, 1e-3, |c| {
        Some(c.metrics.a_ratio)
    }),
    figure("j_over_limit", "", Better::Lower, 1e-3, |c| {
        Some(c.metrics.j_ratio)
    }),
    figure("v_time_above", "", Better::Lower, 1e-3, |c| {
        c.metrics.v_time_above
    }),
    figure("a_time_above", "", Better::Lower, 1e-3, |c| {
        c.metrics.a_time_above
    }),
    figure("j_time_above", "", Better::Lower, 1e-3, |c| {
        c.metrics.j_time_above
    }),
    figure("recoveries", "", Better::Lower, 0.5, |c| {
        Some(f64::from(c.metrics.recoveries))
    }),
    figure("degraded_plans", "", Better::Lower, 0.5, |c| {
        c.metrics.degraded_plans.map(f64::from)
    }),
    figure("planner_failures", "", Better::Lower, 0.5, |c| {
        Some(f64::from(c.metrics.planner_failures))
    }),
    figure("lp_solves_per_replan", "", Better::Lower, 0.05, |c| {
        c.metrics.lp_solves_per_replan
    }),
    figure("replans", "", Better::Neither, 0.5, |c| {
        c.metrics.replans.map(f64::from)
    }),
    figure("margin", "", Better::Higher, 1e-3, |c| {
        Some(c.metrics.margin)
    }),
];

const fn figure(
    name: &'static str,
    unit: &'static str,
    better: Better,
    floor: f64,
    of: fn(&CaseResult) -> Option<f64>,
) -> Figure {
    Figure {
        name,
        unit,
        better,
        floor,
        of,
    }
}

/// The floor of a check's margin row (margins are shares of a bound).
const MARGIN_FLOOR: f64 = 1e-3;
/// The power an inconclusive row's seed count is for.
const POWER: f64 = 0.8;
/// The name of the pass-rate row.
pub const PASS_RATE: &str = "as_expected";

/// One side of a comparison of variants within one sweep: the override
/// that picks its runs, e.g. `supervisor.kind=mtc`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Variant(pub String);

/// Settings of a comparison.
#[derive(Clone, Debug)]
pub struct Settings {
    /// Level of the tests and of the intervals (`1 − alpha`), after Holm's
    /// adjustment over the table. Default 0.05.
    pub alpha: f64,
    /// The smallest shift that counts, as a share of the base median
    /// (each figure has an absolute floor too). Default 0.01 (1 %).
    pub min_effect: f64,
    /// The figures compared (`--metric`); empty, the default: all.
    pub metrics: Vec<String>,
    /// With `new_variant`: compare two variants of one sweep. Default none.
    pub base_variant: Option<Variant>,
    /// See `base_variant`.
    pub new_variant: Option<Variant>,
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            alpha: 0.05,
            min_effect: 0.01,
            metrics: Vec::new(),
            base_variant: None,
            new_variant: None,
        }
    }
}

impl Settings {
    /// Sets [`Settings::alpha`].
    pub fn with_alpha(mut self, alpha: f64) -> Self {
        self.alpha = alpha;
        self
    }
    /// Sets [`Settings::min_effect`].
    pub fn with_min_effect(mut self, min_effect: f64) -> Self {
        self.min_effect = min_effect;
        self
    }
    /// Sets [`Settings::metrics`].
    pub fn with_metrics(mut self, metrics: Vec<String>) -> Self {
        self.metrics = metrics;
        self
    }
    /// Sets both variants.
    pub fn with_variants(mut self, base: Variant, new: Variant) -> Self {
        self.base_variant = Some(base);
        self.new_variant = Some(new);
        self
    }
}

/// Why two results files could not be compared.
#[derive(Debug, Error, PartialEq)]
pub enum CompareError {
    /// No world × variant × seed is on both sides.
    #[error("{base} and {new} have no runs in common (paired by world, overrides and seed)")]
    NoRunsInCommon {
        /// The base results.
        base: String,
        /// The new results.
        new: String,
    },
    /// A variant picks no run.
    #[error("{flag} {variant}: no run of {file} has that override")]
    NoSuchVariant {
        /// `--base-variant` or `--new-variant`.
        flag: &'static str,
        /// The override.
        variant: String,
        /// The results file.
        file: String,
    },
    /// A setting is out of its range.
    #[error("{field} = {value}: {reason}")]
    Setting {
        /// The setting.
        field: &'static str,
        /// Its value.
        value: String,
        /// Why.
        reason: &'static str,
    },
    /// `--metric` names no figure.
    #[error("--metric {0}: not a figure; expected one of {1}")]
    UnknownMetric(String, String),
}

/// How a row's runs were compared.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Pairing {
    /// The same seeds on both sides.
    Paired,
    /// Different seeds: the samples are compared as wholes.
    Unpaired,
    /// The seed changes nothing: one run each.
    SingleRun,
}

/// A row's class.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Class {
    /// Worse, significantly.
    Regressed,
    /// A figure with no better direction moved, significantly.
    Changed,
    /// Neither shown to differ nor shown the same.
    Inconclusive,
    /// Better, significantly.
    Improved,
    /// Within the smallest shift that counts.
    Unchanged,
}

impl Class {
    /// Every class, worst first.
    pub const ALL: [Class; 5] = [
        Class::Regressed,
        Class::Changed,
        Class::Inconclusive,
        Class::Improved,
        Class::Unchanged,
    ];

    /// The name in the table and JSON.
    pub const fn name(self) -> &'static str {
        match self {
            Class::Regressed => "regressed",
            Class::Changed => "changed",
            Class::Inconclusive => "inconclusive",
            Class::Improved => "improved",
            Class::Unchanged => "unchanged",
        }
    }
}

/// One figure of one world × variant.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Row {
    /// The world's name.
    pub world: String,
    /// Its overrides (the compared variants' removed), space-separated.
    pub variant: String,
    /// The figure, `margin:<check>`, or [`PASS_RATE`].
    pub figure: String,
    /// Which way is better.
    pub better: Better,
    /// How the runs were compared.
    pub pairing: Pairing,
    /// Runs on each side.
    pub runs: [usize; 2],
    /// Base and new medians (the pass rates, for [`PASS_RATE`]).
    pub medians: [f64; 2],
    /// New against base: the Hodges–Lehmann shift (the difference of the
    /// rates for [`PASS_RATE`]; of the values for a single run).
    pub shift: f64,
    /// Its interval at `1 − alpha` (the whole line when too few runs).
    pub interval: [f64; 2],
    /// The test's name.
    pub test: &'static str,
    /// Its two-sided p-value; `None` without a test.
    pub p: Option<f64>,
    /// After Holm's adjustment over the table.
    pub p_holm: Option<f64>,
    /// The class.
    pub class: Class,
    /// For an inconclusive paired row: the paired seeds that would resolve
    /// a shift of the observed size at 80 % power.
    pub seeds_needed: Option<u64>,
    /// The values compared, base and new, by seed (empty for
    /// [`PASS_RATE`]); the dashboard draws them, the JSON leaves them out.
    #[serde(skip)]
    pub samples: [Vec<f64>; 2],
}

/// A run whose verdict differs between the sides.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct VerdictChange {
    /// The world's name.
    pub world: String,
    /// The variant.
    pub variant: String,
    /// The seed.
    pub seed: u64,
    /// Base and new verdicts.
    pub verdicts: [Verdict; 2],
    /// Their MCAP files, where they were kept.
    pub mcap: [Option<String>; 2],
}

/// A world × variant's runs on each side.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Group {
    /// The world's name.
    pub world: String,
    /// The variant.
    pub variant: String,
    /// How its runs were compared.
    pub pairing: Pairing,
    /// Whether the world's text differs between the sides.
    pub world_changed: bool,
    /// Runs as expected and runs, per side.
    pub as_expected: [[usize; 2]; 2],
    /// Wilson intervals of the pass rates at `1 − alpha`.
    pub pass_rate_intervals: [[f64; 2]; 2],
}

/// A comparison's result.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Comparison {
    /// The level.
    pub alpha: f64,
    /// Every world × variant compared.
    pub groups: Vec<Group>,
    /// Every row, regressions first.
    pub rows: Vec<Row>,
    /// Runs whose verdict changed.
    pub verdict_changes: Vec<VerdictChange>,
    /// World × variants only in the base, and only in the new results.
    pub unmatched: [Vec<String>; 2],
}

impl Comparison {
    /// Whether a row regressed: the exit code's 3.
    pub fn regressed(&self) -> bool {
        self.rows.iter().any(|r| r.class == Class::Regressed)
    }
}

/// A run's place: its group (world and the overrides left) and its seed.
type Key = (String, String);

/// The runs of one side, by group and seed.
type Side<'a> = BTreeMap<Key, BTreeMap<u64, &'a CaseResult>>;

/// The runs of `results` that `variant` picks (all without one), by group
/// and seed; the variant's override is left out of the group's name.
fn side<'a>(
    results: &'a SweepResults,
    variant: Option<&Variant>,
    flag: &'static str,
    file: &str,
) -> Result<Side<'a>, CompareError> {
    let mut out: Side = BTreeMap::new();
    for c in results.cases.iter().filter(|c| c.error.is_none()) {
        let overrides: Vec<&str> = match variant {
            Some(Variant(v)) if !c.case.overrides.contains(v) => continue,
            Some(Variant(v)) => c
                .case
                .overrides
                .iter()
                .map(String::as_str)
                .filter(|o| o != v)
                .collect(),
            None => c.case.overrides.iter().map(String::as_str).collect(),
        };
        let key = (c.world.clone(), overrides.join(" "));
        out.entry(key).or_default().insert(c.case.seed, c);
    }
    if let (Some(Variant(v)), true) = (variant, out.is_empty()) {
        return Err(CompareError::NoSuchVariant {
            flag,
            variant: v.clone(),
            file: file.to_string(),
        });
    }
    Ok(out)
}

fn validate(settings: &Settings) -> Result<(), CompareError> {
    if !(settings.alpha > 0.0 && settings.alpha < 1.0) {
        return Err(CompareError::Setting {
            field: "--alpha",
            value: settings.alpha.to_string(),
            reason: "must lie strictly between 0 and 1",
        });
    }
    if !(settings.min_effect >= 0.0 && settings.min_effect.is_finite()) {
        return Err(CompareError::Setting {
            field: "--min-effect",
            value: settings.min_effect.to_string(),
            reason: "must be a finite share, at least 0",
        });
    }
    let known: Vec<&str> = FIGURES.iter().map(|f| f.name).collect();
    for m in &settings.metrics {
        if !known.contains(&m.as_str()) && m != PASS_RATE && !m.starts_with("margin:") {
            let mut names = known.clone();
            names.extend([PASS_RATE, "margin:<check>"]);
            return Err(CompareError::UnknownMetric(m.clone(), names.join(", ")));
        }
    }
    Ok(())
}

/// Compares `new` against `base` (each named by its file in errors).
pub fn compare(
    (base_file, base): (&str, &SweepResults),
    (new_file, new): (&str, &SweepResults),
    settings: &Settings,
) -> Result<Comparison, CompareError> {
    validate(settings)?;
    let b = side(
        base,
        settings.base_variant.as_ref(),
        "--base-variant",
        base_file,
    )?;
    let n = side(
        new,
        settings.new_variant.as_ref(),
        "--new-variant",
        new_file,
    )?;
    let mut comparison = Comparison {
        alpha: settings.alpha,
        groups: Vec::new(),
        rows: Vec::new(),
        verdict_changes: Vec::new(),
        unmatched: [unmatched(&b, &n), unmatched(&n, &b)],
    };
    for (key, base_runs) in &b {
        let Some(new_runs) = n.get(key) else { continue };
        compare_group(key, [base_runs, new_runs], settings, &mut comparison);
    }
    if comparison.groups.is_empty() {
        return Err(CompareError::NoRunsInCommon {
            base: base_file.to_string(),
            new: new_file.to_string(),
        });
    }
    adjust(&mut comparison.rows, settings);
    comparison.rows.sort_by(|a, b| {
        a.class
            .cmp(&b.class)
            .then(a.p_holm.unwrap_or(1.0).total_cmp(&b.p_holm.unwrap_or(1.0)))
    });
    Ok(comparison)
}

/// The groups of `a` that `b` lacks, named `world [variant]`.
fn unmatched(a: &Side, b: &Side) -> Vec<String> {
    a.keys()
        .filter(|k| !b.contains_key(*k))
        .map(|(w, v)| group_name(w, v))
        .collect()
}

/// `world`, or `world [variant]`.
pub fn group_name(world: &str, variant: &str) -> String {
    if variant.is_empty() {
        world.to_string()
    } else {
        format!("{world} [{variant}]")
    }
}

/// The runs of one group, base and new.
type Runs<'a, 'b> = [&'b BTreeMap<u64, &'a CaseResult>; 2];

fn pairing_of(runs: Runs) -> Pairing {
    let seeded = |r: &BTreeMap<u64, &CaseResult>| r.values().any(|c| c.seeded != Some(false));
    if !seeded(runs[0]) && !seeded(runs[1]) {
        Pairing::SingleRun
    } else if runs[0].keys().eq(runs[1].keys()) {
        Pairing::Paired
    } else {
        Pairing::Unpaired
    }
}

/// The runs of a side that a comparison uses: one stands for all when
/// the seed changes nothing.
fn used<'a>(runs: &BTreeMap<u64, &'a CaseResult>, pairing: Pairing) -> Vec<&'a CaseResult> {
    match pairing {
        Pairing::SingleRun => runs.values().take(1).copied().collect(),
        _ => runs.values().copied().collect(),
    }
}

fn compare_group(key: &Key, runs: Runs, settings: &Settings, out: &mut Comparison) {
    let (world, variant) = key;
    let pairing = pairing_of(runs);
    let sides = [used(runs[0], pairing), used(runs[1], pairing)];
    let hashes = |s: &[&CaseResult]| -> BTreeSet<Option<String>> {
        s.iter().map(|c| c.world_sha256.clone()).collect()
    };
    let (hb, hn) = (hashes(&sides[0]), hashes(&sides[1]));
    // Two variants of one sweep differ in their override by design: only
    // two sweeps can say that a world file changed.
    let world_changed =
        settings.base_variant.is_none() && !hb.contains(&None) && !hn.contains(&None) && hb != hn;
    let ok = |s: &[&CaseResult]| [s.iter().filter(|c| c.ok).count(), s.len()];
    let as_expected = [ok(&sides[0]), ok(&sides[1])];
    let wilson = |[k, n]: [usize; 2]| {
        let (lo, hi) = stats::wilson(k as u64, n as u64, settings.alpha);
        [lo, hi]
    };
    out.groups.push(Group {
        world: world.clone(),
        variant: variant.clone(),
        pairing,
        world_changed,
        as_expected,
        pass_rate_intervals: [wilson(as_expected[0]), wilson(as_expected[1])],
    });
    let row = Template {
        world,
        variant,
        pairing,
        settings,
    };
    if pairing == Pairing::Paired {
        out.verdict_changes.extend(verdict_changes(key, runs));
    }
    if wanted(settings, PASS_RATE) {
        out.rows.push(row.pass_rate(&sides, runs));
    }
    for f in FIGURES.iter().filter(|f| wanted(settings, f.name)) {
        if let Some(r) = row.figure(f.name, f.better, f.floor, &sides, |c| (f.of)(c)) {
            out.rows.push(r);
        }
    }
    for check in check_names(&sides) {
        let name = format!("margin:{check}");
        if !wanted(settings, &name) {
            continue;
        }
        let of = |c: &CaseResult| {
            c.checks
                .iter()
                .find(|k| k.name.name() == check)
                .map(|k| k.margin)
        };
        if let Some(r) = row.figure(&name, Better::Higher, MARGIN_FLOOR, &sides, of) {
            out.rows.push(r);
        }
    }
}

fn wanted(settings: &Settings, name: &str) -> bool {
    settings.metrics.is_empty() || settings.metrics.iter().any(|m| m == name)
}

/// The checks of the runs, in their first run's order.
fn check_names(sides: &[Vec<&CaseResult>; 2]) -> Vec<&'static str> {
    let mut names: Vec<&'static str> = Vec::new();
    for c in sides.iter().flatten() {
        for k in &c.checks {
            if !k.optional && !names.contains(&k.name.name()) {
                names.push(k.name.name());
            }
        }
    }
    names
}

fn verdict_changes(key: &Key, runs: Runs) -> Vec<VerdictChange> {
    runs[0]
        .iter()
        .filter_map(|(seed, b)| {
            let n = runs[1].get(seed)?;
            (b.verdict != n.verdict).then(|| VerdictChange {
                world: key.0.clone(),
                variant: key.1.clone(),
                seed: *seed,
                verdicts: [b.verdict, n.verdict],
                mcap: [b.mcap.clone(), n.mcap.clone()],
            })
        })
        .collect()
}

/// What every row of a group shares.
struct Template<'a> {
    world: &'a str,
    variant: &'a str,
    pairing: Pairing,
    settings: &'a Settings,
}

impl Template<'_> {
    fn row(&self, figure: &str, better: Better, runs: [usize; 2], medians: [f64; 2]) -> Row {
        Row {
            world: self.world.to_string(),
            variant: self.variant.to_string(),
            figure: figure.to_string(),
            better,
            pairing: self.pairing,
            runs,
            medians,
            shift: 0.0,
            interval: [f64::NEG_INFINITY, f64::INFINITY],
            test: "none",
            p: None,
            p_holm: None,
            class: Class::Inconclusive,
            seeds_needed: None,
            samples: [Vec::new(), Vec::new()],
        }
    }

    /// The row of one figure; `None` when a run lacks it.
    fn figure(
        &self,
        name: &str,
        better: Better,
        floor: f64,
        sides: &[Vec<&CaseResult>; 2],
        of: impl Fn(&CaseResult) -> Option<f64>,
    ) -> Option<Row> {
        let values = |s: &[&CaseResult]| s.iter().map(|c| of(c)).collect::<Option<Vec<f64>>>();
        let (b, n) = (values(&sides[0])?, values(&sides[1])?);
        if b.is_empty() || n.is_empty() || b.iter().chain(&n).any(|x| !x.is_finite()) {
            return None;
        }
        let medians = [stats::median(&b), stats::median(&n)];
        let mut row = self.row(name, better, [b.len(), n.len()], medians);
        let band = (self.settings.min_effect * medians[0].abs()).max(floor);
        match self.pairing {
            Pairing::SingleRun => {
                row.shift = n[0] - b[0];
                row.interval = [row.shift, row.shift];
                row.test = "single run";
            }
            Pairing::Paired => {
                let d: Vec<f64> = b.iter().zip(&n).map(|(b, n)| n - b).collect();
                let shift = stats::paired_shift(&d, self.settings.alpha)?;
                (row.shift, row.interval) = (shift.estimate, [shift.lo, shift.hi]);
                row.test = "wilcoxon";
                // All differences zero: nothing to test, nothing moved.
                row.p = Some(stats::wilcoxon(&d).map_or(1.0, |t| t.p));
            }
            Pairing::Unpaired => {
                let shift = stats::unpaired_shift(&b, &n, self.settings.alpha)?;
                (row.shift, row.interval) = (shift.estimate, [shift.lo, shift.hi]);
                row.test = "mann-whitney";
                row.p = stats::mann_whitney(&b, &n).map(|t| t.p);
            }
        }
        row.class = provisional(&row, band);
        row.samples = [b, n];
        Some(row)
    }

    /// The pass-rate row: McNemar's exact test on the paired verdicts,
    /// Fisher's unpaired.
    fn pass_rate(&self, sides: &[Vec<&CaseResult>; 2], runs: Runs) -> Row {
        let rate = |s: &[&CaseResult]| s.iter().filter(|c| c.ok).count() as f64 / s.len() as f64;
        let medians = [rate(&sides[0]), rate(&sides[1])];
        let mut row = self.row(
            PASS_RATE,
            Better::Higher,
            [sides[0].len(), sides[1].len()],
            medians,
        );
        row.shift = medians[1] - medians[0];
        row.interval = [row.shift, row.shift];
        match self.pairing {
            Pairing::SingleRun => row.test = "single run",
            Pairing::Paired => {
                let (mut lost, mut gained) = (0u64, 0u64);
                for (seed, b) in runs[0] {
                    if let Some(n) = runs[1].get(seed) {
                        lost += u64::from(b.ok && !n.ok);
                        gained += u64::from(!b.ok && n.ok);
                    }
                }
                row.test = "mcnemar";
                row.p = Some(stats::binomial_test(lost.min(gained), lost + gained));
            }
            Pairing::Unpaired => {
                let count = |s: &[&CaseResult]| {
                    let k = s.iter().filter(|c| c.ok).count() as u64;
                    [k, s.len() as u64 - k]
                };
                row.test = "fisher";
                row.p = Some(stats::fisher_exact([count(&sides[0]), count(&sides[1])]));
            }
        }
        row.class = provisional(&row, 0.0);
        row
    }
}

/// The class before Holm's adjustment: `unchanged` inside the band, a
/// single run by its shift alone, else `inconclusive` until [`adjust`].
fn provisional(row: &Row, band: f64) -> Class {
    let [lo, hi] = row.interval;
    if row.p.is_none() {
        // A single run: its shift is the whole answer.
        return if row.shift.abs() <= band {
            Class::Unchanged
        } else {
            direction(row.better, row.shift)
        };
    }
    // Inside the band; or, for the pass rate (no band), not moved at all.
    let inside =
        (band > 0.0 && -band <= lo && hi <= band) || (row.shift == 0.0 && lo == 0.0 && hi == 0.0);
    if inside {
        Class::Unchanged
    } else {
        Class::Inconclusive
    }
}

/// The class of a shift that is shown.
fn direction(better: Better, shift: f64) -> Class {
    match better {
        Better::Neither => Class::Changed,
        Better::Lower if shift > 0.0 => Class::Regressed,
        Better::Higher if shift < 0.0 => Class::Regressed,
        _ => Class::Improved,
    }
}

/// Holm's adjustment over every tested row, then the final classes.
fn adjust(rows: &mut [Row], settings: &Settings) {
    let tested: Vec<usize> = (0..rows.len()).filter(|&i| rows[i].p.is_some()).collect();
    let p: Vec<f64> = tested.iter().map(|&i| rows[i].p.unwrap_or(1.0)).collect();
    let level = seed_level(settings.alpha, tested.len());
    for (&i, q) in tested.iter().zip(stats::holm(&p)) {
        let row = &mut rows[i];
        row.p_holm = Some(q);
        row.seeds_needed = None;
        if row.class != Class::Inconclusive {
            continue;
        }
        let [lo, hi] = row.interval;
        let excludes_zero = lo > 0.0 || hi < 0.0 || row.figure == PASS_RATE;
        if q < settings.alpha && excludes_zero && row.shift != 0.0 {
            row.class = direction(row.better, row.shift);
        } else if row.pairing == Pairing::Paired && row.figure != PASS_RATE {
            row.seeds_needed = seeds_needed(row, level);
        }
    }
}

/// The level one row must reach for the table to call it: Holm's first
/// step, `alpha / m` over `m` tested rows (the most any row needs).
fn seed_level(alpha: f64, tested: usize) -> f64 {
    alpha / tested.max(1) as f64
}

/// The paired seeds that would resolve the row's shift at 80 % power at
/// `level`: Noether's estimate, and never fewer than the exact signed-rank
/// test needs to reach `level` at all (its smallest p-value is `2 / 2^n`).
fn seeds_needed(row: &Row, level: f64) -> Option<u64> {
    let [b, n] = &row.samples;
    let d: Vec<f64> = b.iter().zip(n).map(|(b, n)| n - b).collect();
    let estimate = stats::paired_seeds_needed(row.shift, stats::std_dev(&d), level, POWER)?;
    let attainable = (2.0 / level).log2().ceil() as u64;
    Some(estimate.max(attainable))
}

impl Comparison {
    /// The printed table: groups, then rows (regressions first), then the
    /// runs whose verdict changed and the unmatched worlds.
    pub fn table(&self) -> String {
        use std::fmt::Write as _;
        let mut out = String::new();
        for g in &self.groups {
            let [[kb, nb], [kn, nn]] = g.as_expected;
            let [[lb, hb], [ln, hn]] = g.pass_rate_intervals;
            let _ = writeln!(
                out,
                "{}: {} runs, as expected {kb}/{nb} [{:.0} %, {:.0} %] → {kn}/{nn} [{:.0} %, {:.0} %]{}",
                group_name(&g.world, &g.variant),
                pairing_name(g.pairing),
                lb * 100.0,
                hb * 100.0,
                ln * 100.0,
                hn * 100.0,
                if g.world_changed { "; the world file changed" } else { "" }
            );
        }
        let _ = writeln!(
            out,
            "\n{:<13} {:<32} {:<30} {:>11} {:>11} {:>11}  {:<25} {:>9}",
            "class", "world", "figure", "base", "new", "shift", "interval", "p (Holm)"
        );
        for r in &self.rows {
            let _ = writeln!(out, "{}", row_line(r));
        }
        for v in &self.verdict_changes {
            let _ = writeln!(
                out,
                "verdict changed: {} seed {}: {} → {}{}",
                group_name(&v.world, &v.variant),
                v.seed,
                v.verdicts[0],
                v.verdicts[1],
                v.mcap[1]
                    .as_deref()
                    .map_or(String::new(), |m| format!(" ({m})"))
            );
        }
        for (side, names) in ["base", "new"].iter().zip(&self.unmatched) {
            for name in names {
                let _ = writeln!(out, "unmatched: {name} only in the {side} results");
            }
        }
        out
    }
}

fn pairing_name(p: Pairing) -> &'static str {
    match p {
        Pairing::Paired => "paired",
        Pairing::Unpaired => "unpaired (the seed sets differ)",
        Pairing::SingleRun => "single (the seed changes nothing)",
    }
}

fn row_line(r: &Row) -> String {
    let interval = if r.interval[0].is_finite() && r.interval[1].is_finite() {
        format!("[{}, {}]", number(r.interval[0]), number(r.interval[1]))
    } else {
        "(too few runs)".to_string()
    };
    let p = p_value(r.p_holm);
    let mut line = format!(
        "{:<13} {:<32} {:<30} {:>11} {:>11} {:>11}  {:<25} {:>9}",
        r.class.name(),
        group_name(&r.world, &r.variant),
        r.figure,
        number(r.medians[0]),
        number(r.medians[1]),
        number(r.shift),
        interval,
        p
    );
    if let Some(n) = r.seeds_needed {
        line += &format!("  (~{n} paired seeds would resolve it)");
    }
    line
}

/// A p-value in the table: three decimals, or two digits below 0.001.
pub(super) fn p_value(p: Option<f64>) -> String {
    match p {
        None => "-".to_string(),
        Some(p) if p < 1e-3 => format!("{p:.1e}"),
        Some(p) => format!("{p:.3}"),
    }
}

/// A figure in the table: four significant digits.
pub(super) fn number(x: f64) -> String {
    if x == 0.0 {
        "0".to_string()
    } else if x.abs() >= 1e4 || x.abs() < 1e-3 {
        format!("{x:.3e}")
    } else {
        format!("{:.4}", x)
    }
}
