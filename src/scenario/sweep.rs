//! Sweeps: every world × parameter combination × seed, run in parallel and
//! judged, in a fixed order that shards split deterministically.
//!
//! The order of the cases is: worlds in the order given (a directory's
//! `*.toml` files sorted by name), then the cartesian product of the `--set`
//! values (first field slowest), then the seeds. Case `i` of `n` belongs to
//! shard `K/N` when `i mod N = K − 1`, so the shards are disjoint, cover the
//! sweep, and each gets a mix of worlds.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};
use thiserror::Error;

use super::{
    run_to_bag, run_to_bag_with, run_to_file, run_to_file_with, CheckResult, NullRecorder, Outcome,
    RunOptions, RunSummary, Verdict,
};
use crate::record::ros2::Distro;
use crate::record::RecordSettings;
use crate::steer::Supervisor;
use crate::world::{Check, Override, World, WorldError};

/// Why a sweep could not be set up.
#[derive(Debug, Error)]
pub enum SweepError {
    /// A world (with its overrides) is invalid.
    #[error(transparent)]
    World(#[from] WorldError),
    /// A command-line value does not parse.
    #[error("{option} {value}: {reason}")]
    Argument {
        /// The option.
        option: &'static str,
        /// Its value.
        value: String,
        /// Why it is refused.
        reason: String,
    },
    /// A path given is neither a world file nor a directory of them.
    #[error("{}: {reason}", path.display())]
    Input {
        /// The path.
        path: PathBuf,
        /// Why.
        reason: String,
    },
}

fn argument(option: &'static str, value: &str, reason: impl Into<String>) -> SweepError {
    SweepError::Argument {
        option,
        value: value.to_string(),
        reason: reason.into(),
    }
}

/// `K/N`: the K-th of N disjoint parts of a sweep, 1 ≤ K ≤ N.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    /// Which part, from 1.
    pub k: usize,
    /// How many parts.
    pub n: usize,
}

impl Shard {
    /// Parses `K/N`.
    pub fn parse(text: &str) -> Result<Shard, SweepError> {
        let bad = |reason: &str| argument("--shard", text, reason);
        let (k, n) = text.split_once('/').ok_or_else(|| bad("is not K/N"))?;
        let k: usize = k
            .trim()
            .parse()
            .map_err(|_| bad("K is not a whole number"))?;
        let n: usize = n
            .trim()
            .parse()
            .map_err(|_| bad("N is not a whole number"))?;
        if n == 0 || k == 0 || k > n {
            return Err(bad("needs 1 <= K <= N"));
        }
        Ok(Shard { k, n })
    }

    /// Whether case `index` belongs to this shard.
    pub fn holds(&self, index: usize) -> bool {
        index % self.n == self.k - 1
    }
}

/// Parses `--seeds`: `A..B` (inclusive), `A..=B`, or a list `1,2,5`.
pub fn parse_seeds(text: &str) -> Result<Vec<u64>, SweepError> {
    let bad = |reason: &str| argument("--seeds", text, reason);
    let number = |s: &str| {
        s.trim()
            .parse::<u64>()
            .map_err(|_| bad(&format!("`{}` is not a whole number", s.trim())))
    };
    let seeds: Vec<u64> = if let Some((a, b)) = text.split_once("..") {
        let (a, b) = (number(a)?, number(b.trim_start_matches('='))?);
        if b < a {
            return Err(bad("the range is empty"));
        }
        (a..=b).collect()
    } else {
        text.split(',').map(number).collect::<Result<_, _>>()?
    };
    if seeds.is_empty() {
        return Err(bad("names no seed"));
    }
    if seeds.len() > 1_000_000 {
        return Err(bad("names more than a million seeds"));
    }
    Ok(seeds)
}

/// Splits `a,b,[1, 2],"x,y"` at the commas outside brackets and quotes.
fn split_values(text: &str) -> Vec<String> {
    let (mut out, mut current, mut depth, mut quoted) = (Vec::new(), String::new(), 0i32, false);
    for ch in text.chars() {
        match ch {
            '"' => quoted = !quoted,
            '[' | '{' if !quoted => depth += 1,
            ']' | '}' if !quoted => depth -= 1,
            ',' if !quoted && depth == 0 => {
                out.push(std::mem::take(&mut current).trim().to_string());
                continue;
            }
            _ => {}
        }
        current.push(ch);
    }
    out.push(current.trim().to_string());
    out
}

/// Parses `--set FIELD=V1,V2,...` into the field and its values.
pub fn parse_set(text: &str) -> Result<(String, Vec<String>), SweepError> {
    let o: Override = text
        .parse()
        .map_err(|e: String| argument("--set", text, e))?;
    let values = split_values(&o.value);
    if values.iter().any(String::is_empty) {
        return Err(argument("--set", text, "has an empty value"));
    }
    Ok((o.field, values))
}

/// The world files a path names: itself, or a directory's `*.toml` files
/// sorted by name.
pub fn world_files(path: &Path) -> Result<Vec<PathBuf>, SweepError> {
    if path.is_dir() {
        let entries = std::fs::read_dir(path).map_err(|e| SweepError::Input {
            path: path.to_path_buf(),
            reason: e.to_string(),
        })?;
        let mut files: Vec<PathBuf> = entries
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.extension().is_some_and(|e| e == "toml"))
            .collect();
        files.sort();
        if files.is_empty() {
            return Err(SweepError::Input {
                path: path.to_path_buf(),
                reason: "holds no .toml world files".into(),
            });
        }
        Ok(files)
    } else if path.is_file() {
        Ok(vec![path.to_path_buf()])
    } else {
        Err(SweepError::Input {
            path: path.to_path_buf(),
            reason: "no such file or directory".into(),
        })
    }
}

/// One run of a sweep.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Case {
    /// Position in the whole (unsharded) sweep.
    pub index: usize,
    /// File-safe name: `world-stem[__field=value...]__seedN`.
    pub id: String,
    /// The world file.
    pub world_file: String,
    /// The overrides, `field=value`.
    pub overrides: Vec<String>,
    /// The seed.
    pub seed: u64,
    /// Which world variant (file × overrides) it runs.
    #[serde(skip)]
    pub variant: usize,
}

/// A sweep's cases and the validated worlds they run.
pub struct Sweep {
    /// Every case of the whole sweep, in order.
    pub cases: Vec<Case>,
    /// The world variants (file × overrides), validated.
    pub worlds: Vec<World>,
}

fn file_safe(text: &str) -> String {
    text.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || "._=-".contains(c) {
                c
            } else {
                '_'
            }
        })
        .collect()
}

impl Sweep {
    /// Loads and validates every world variant before anything runs, so a
    /// bad file or override stops the sweep at once. `seeds`: `None` runs
    /// each world with its own seed.
    pub fn new(
        files: &[PathBuf],
        sets: &[(String, Vec<String>)],
        seeds: Option<&[u64]>,
    ) -> Result<Sweep, SweepError> {
        // The cartesian product of the set values, first field slowest.
        let mut combinations: Vec<Vec<Override>> = vec![Vec::new()];
        for (field, values) in sets {
            combinations = combinations
                .into_iter()
                .flat_map(|prefix| {
                    values.iter().map(move |v| {
                        let mut c = prefix.clone();
                        c.push(Override {
                            field: field.clone(),
                            value: v.clone(),
                        });
                        c
                    })
                })
                .collect();
        }
        let mut worlds = Vec::new();
        let mut cases = Vec::new();
        for file in files {
            let stem = file
                .file_stem()
                .map_or("world".into(), |s| s.to_string_lossy().to_string());
            for overrides in &combinations {
                let world = World::load_with(file, overrides)?;
                let variant = worlds.len();
                let own = [world.spec.sim.seed];
                for &seed in seeds.unwrap_or(&own) {
                    let mut id = stem.clone();
                    for o in overrides {
                        id.push_str("__");
                        id.push_str(&o.to_string());
                    }
                    id.push_str(&format!("__seed{seed}"));
                    cases.push(Case {
                        index: cases.len(),
                        id: file_safe(&id),
                        world_file: file.display().to_string(),
                        overrides: overrides.iter().map(Override::to_string).collect(),
                        seed,
                        variant,
                    });
                }
                worlds.push(world);
            }
        }
        Ok(Sweep { cases, worlds })
    }
}

/// Which runs keep their MCAP file.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RecordPolicy {
    /// None: runs are not recorded.
    None,
    /// Runs that did not do what their world expects (the default).
    Failed,
    /// Every run.
    All,
}

/// The format of a sweep's recordings.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Format {
    /// The default MCAP file, `<id>.mcap`.
    #[default]
    Mcap,
    /// A ROS 2 bag directory `<id>/` for the distribution.
    Ros2(Distro),
}

/// The worst figures of one run, for the sweep's table.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct CaseMetrics {
    /// Largest cross-track error, m.
    pub cross_track_max: f64,
    /// RMS cross-track error, m.
    pub cross_track_rms: f64,
    /// Largest heading error, rad.
    pub heading_error_max: f64,
    /// True max `|v|` over its limit.
    pub v_ratio: f64,
    /// True max `|a|` over its limit.
    pub a_ratio: f64,
    /// True max `|j|` over its limit.
    pub j_ratio: f64,
    /// Recoveries.
    pub recoveries: u32,
    /// Planner failures.
    pub planner_failures: u32,
    /// Time to the end over the first plan's `tf` (1 = on time).
    pub time_over_first_plan: f64,
    /// The smallest margin of the checks that decide the verdict
    /// ([`RunSummary::margin`]).
    #[serde(default)]
    pub margin: f64,
    /// Time to the end over the no-jerk bound (1 = as fast as any profile
    /// within the speed caps and the acceleration limits could be).
    /// `None` in an `itersteer.sweep/1` results file, as are the figures below.
    #[serde(default)]
    pub time_over_no_jerk_bound: Option<f64>,
    /// Share of the run with the true `|v|` above its bare limit.
    #[serde(default)]
    pub v_time_above: Option<f64>,
    /// Share of the run with the true `|a|` above its bare limit.
    #[serde(default)]
    pub a_time_above: Option<f64>,
    /// Share of the run with the true `|j|` above its bare limit.
    #[serde(default)]
    pub j_time_above: Option<f64>,
    /// Least-violation plans.
    #[serde(default)]
    pub degraded_plans: Option<u32>,
    /// Replans.
    #[serde(default)]
    pub replans: Option<u32>,
    /// Mean LP solves per replan.
    #[serde(default)]
    pub lp_solves_per_replan: Option<f64>,
}

impl CaseMetrics {
    fn of(s: &RunSummary) -> Self {
        CaseMetrics {
            cross_track_max: s.cross_track_max,
            cross_track_rms: s.cross_track_rms,
            heading_error_max: s.heading_error_max,
            v_ratio: s.velocity.true_max / s.velocity.limit,
            a_ratio: s.acceleration.true_max / s.acceleration.limit,
            j_ratio: s.jerk.true_max / s.jerk.limit,
            recoveries: s.recoveries,
            planner_failures: s.planner_failures,
            time_over_first_plan: s.first_plan_tf.map_or(0.0, |tf| s.duration / tf),
            margin: s.margin(),
            time_over_no_jerk_bound: (s.no_jerk_bound > 0.0).then(|| s.duration / s.no_jerk_bound),
            v_time_above: Some(s.velocity.share_above),
            a_time_above: Some(s.acceleration.share_above),
            j_time_above: Some(s.jerk.share_above),
            degraded_plans: Some(s.degraded_plans),
            replans: Some(s.replans),
            lp_solves_per_replan: Some(s.lp_solves_mean),
        }
    }

    /// The worse of each figure of `self` and `other`.
    pub fn worst(&self, other: &CaseMetrics) -> CaseMetrics {
        CaseMetrics {
            cross_track_max: self.cross_track_max.max(other.cross_track_max),
            cross_track_rms: self.cross_track_rms.max(other.cross_track_rms),
            heading_error_max: self.heading_error_max.max(other.heading_error_max),
            v_ratio: self.v_ratio.max(other.v_ratio),
            a_ratio: self.a_ratio.max(other.a_ratio),
            j_ratio: self.j_ratio.max(other.j_ratio),
            recoveries: self.recoveries.max(other.recoveries),
            planner_failures: self.planner_failures.max(other.planner_failures),
            time_over_first_plan: self.time_over_first_plan.max(other.time_over_first_plan),
            margin: self.margin.min(other.margin),
            time_over_no_jerk_bound: worse(
                self.time_over_no_jerk_bound,
                other.time_over_no_jerk_bound,
                f64::max,
            ),
            v_time_above: worse(self.v_time_above, other.v_time_above, f64::max),
            a_time_above: worse(self.a_time_above, other.a_time_above, f64::max),
            j_time_above: worse(self.j_time_above, other.j_time_above, f64::max),
            degraded_plans: worse(self.degraded_plans, other.degraded_plans, u32::max),
            replans: worse(self.replans, other.replans, u32::max),
            lp_solves_per_replan: worse(
                self.lp_solves_per_replan,
                other.lp_solves_per_replan,
                f64::max,
            ),
        }
    }
}

/// The worse of two optional figures by `pick`; either one alone.
fn worse<T: Copy>(a: Option<T>, b: Option<T>, pick: fn(T, T) -> T) -> Option<T> {
    match (a, b) {
        (Some(a), Some(b)) => Some(pick(a, b)),
        (a, b) => a.or(b),
    }
}

/// What one case did.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CaseResult {
    /// The case.
    #[serde(flatten)]
    pub case: Case,
    /// The world's name.
    pub world: String,
    /// What it came to ([`Verdict`]).
    pub verdict: Verdict,
    /// Whether it did what the world expects (PASS or EXPECTED_FAIL).
    pub ok: bool,
    /// How it ended, e.g. `goal reached at 18.669 s`.
    pub outcome: String,
    /// How it ended, typed; `None` for a run that could not finish.
    #[serde(default)]
    pub ended: Option<Outcome>,
    /// Simulated duration, s.
    pub duration: f64,
    /// Every check.
    pub checks: Vec<CheckResult>,
    /// The non-optional checks that failed.
    pub failed_checks: Vec<Check>,
    /// Worst figures.
    pub metrics: CaseMetrics,
    /// The error, for `ERROR`.
    pub error: Option<String>,
    /// The recording kept for it, if any: its MCAP file, or its ROS 2
    /// bag's directory.
    pub mcap: Option<String>,
    /// The values its seed drew for the world's distributions.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub parameters: Vec<crate::world::Sampled>,
    /// SHA-256 of the world's text, `--set` overrides applied, in hex: two
    /// sweeps of a changed world file pair their runs and say so. `None`
    /// in an `itersteer.sweep/1` results file.
    #[serde(default)]
    pub world_sha256: Option<String>,
    /// Whether the seed changes the run ([`World::is_seeded`]); `None` in
    /// an `itersteer.sweep/1` results file.
    #[serde(default)]
    pub seeded: Option<bool>,
    /// The world's `criteria.max_failure_rate`: when the seed changes the
    /// run, the sweep judges the world by its rate, not by this run alone
    /// ([`super::rate`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_failure_rate: Option<f64>,
}

impl CaseResult {
    /// A result with nothing run yet: an `ERROR` until filled in.
    fn blank(case: &Case, world: &World) -> CaseResult {
        CaseResult {
            case: case.clone(),
            world: world.spec.name.clone(),
            verdict: Verdict::Error,
            ok: false,
            outcome: String::new(),
            ended: None,
            duration: 0.0,
            checks: Vec::new(),
            failed_checks: Vec::new(),
            metrics: CaseMetrics::default(),
            error: None,
            mcap: None,
            parameters: world.sampled.clone(),
            world_sha256: Some(sha256_hex(&world.source)),
            seeded: Some(world.is_seeded()),
            max_failure_rate: world.spec.criteria.max_failure_rate,
        }
    }
}

/// SHA-256 of `text`, in lower-case hex.
pub(crate) fn sha256_hex(text: &str) -> String {
    use sha2::{Digest, Sha256};
    Sha256::digest(text.as_bytes())
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

/// Runs `cases` of `sweep` in parallel on the current rayon pool, calling
/// `done` after each. After `stop` turns true the runs under way end as
/// interrupted and the rest do not start: the results hold what ran.
pub fn run_cases(
    sweep: &Sweep,
    cases: &[&Case],
    (policy, format): (RecordPolicy, Format),
    out_dir: &Path,
    stop: &(dyn Fn() -> bool + Sync),
    done: &(dyn Fn(&CaseResult) + Sync),
) -> Vec<CaseResult> {
    use rayon::prelude::*;
    cases
        .par_iter()
        .filter(|_| !stop())
        .map(|case| {
            let world = &sweep.worlds[case.variant];
            let r = run_case(world, case, (policy, format), out_dir, stop);
            done(&r);
            r
        })
        .collect()
}

/// Runs one case; with a recording policy other than `None`, into
/// `out_dir/<id>.mcap` (or the bag `out_dir/<id>/`), kept as the policy
/// says.
pub fn run_case(
    world: &World,
    case: &Case,
    record: (RecordPolicy, Format),
    out_dir: &Path,
    stop: &dyn Fn() -> bool,
) -> CaseResult {
    run_case_by(world, case, record, out_dir, stop, None)
}

/// Makes the supervisor of one case, for the world its seed drew.
pub type SupervisorFactory<'a> = dyn FnMut(&World) -> Box<dyn Supervisor> + 'a;

/// [`run_case`] with the supervisor `make` gives for the case's world
/// instead of the one the world selects (a Python supervisor's sweep).
pub fn run_case_with(
    world: &World,
    case: &Case,
    record: (RecordPolicy, Format),
    out_dir: &Path,
    stop: &dyn Fn() -> bool,
    make: &mut SupervisorFactory<'_>,
) -> CaseResult {
    run_case_by(world, case, record, out_dir, stop, Some(make))
}

fn run_case_by(
    world: &World,
    case: &Case,
    (policy, format): (RecordPolicy, Format),
    out_dir: &Path,
    stop: &dyn Fn() -> bool,
    make: Option<&mut SupervisorFactory<'_>>,
) -> CaseResult {
    // The variant's file, not the world its seed drew.
    let (world_sha256, seeded) = (sha256_hex(&world.source), world.is_seeded());
    let drawn = match world.at_seed(case.seed) {
        Ok(w) => w,
        Err(e) => {
            let mut r = CaseResult::blank(case, world);
            r.parameters = world
                .space
                .as_ref()
                .map_or_else(Vec::new, |s| s.values(&s.draw(case.seed)));
            r.error = Some(e.to_string());
            return r;
        }
    };
    let world = &*drawn;
    let options = RunOptions {
        seed: Some(case.seed),
    };
    let file = match format {
        Format::Mcap => out_dir.join(format!("{}.mcap", case.id)),
        Format::Ros2(_) => out_dir.join(&case.id),
    };
    let mut supervisor = make.map(|make| make(world));
    let result = match (policy, supervisor.as_deref_mut()) {
        // A panic in the loop is this run's error, not the sweep's end (with
        // a recording, `run_to_file` catches it and finishes the file).
        (RecordPolicy::None, supervisor) => {
            std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| match supervisor {
                Some(s) => super::run_with_until(world, options, s, &mut NullRecorder, stop),
                None => super::run_until(world, options, &mut NullRecorder, stop),
            }))
            .map_err(|payload| {
                let reason = super::recorder::panic_message(payload.as_ref());
                format!("the run failed: {reason}")
            })
        }
        (_, supervisor) => record_case(world, options, (&file, format), supervisor, stop),
    };
    let mut r = CaseResult::blank(case, world);
    r.world_sha256 = Some(world_sha256);
    r.seeded = Some(seeded);
    match result {
        Ok(s) => {
            r.verdict = s.verdict();
            r.ok = r.verdict.as_expected();
            r.outcome = s.outcome.describe();
            r.ended = Some(s.outcome);
            r.duration = s.duration;
            r.metrics = CaseMetrics::of(&s);
            r.failed_checks = s.failed_checks.clone();
            r.error = s.supervisor_error.clone();
            r.checks = s.checks;
        }
        Err(e) => r.error = Some(e),
    }
    if policy != RecordPolicy::None && file.exists() {
        if policy == RecordPolicy::All || !r.ok {
            r.mcap = Some(file.display().to_string());
        } else if format == Format::Mcap {
            let _ = std::fs::remove_file(&file);
        } else {
            let _ = std::fs::remove_dir_all(&file);
        }
    }
    r
}

/// One case's run into its recording `path` in `format`.
fn record_case(
    world: &World,
    options: RunOptions,
    (path, format): (&Path, Format),
    supervisor: Option<&mut (dyn Supervisor + 'static)>,
    stop: &dyn Fn() -> bool,
) -> Result<RunSummary, String> {
    let settings = RecordSettings::default();
    let null = &mut NullRecorder;
    let result = match (format, supervisor) {
        (Format::Mcap, Some(s)) => run_to_file_with(world, options, s, path, settings, null, stop),
        (Format::Mcap, None) => run_to_file(world, options, path, settings, null, stop),
        (Format::Ros2(d), Some(s)) => {
            run_to_bag_with(world, options, s, path, d, settings, null, stop).map(|(r, _)| r)
        }
        (Format::Ros2(d), None) => {
            run_to_bag(world, options, path, d, settings, null, stop).map(|(r, _)| r)
        }
    };
    result.map_err(|e| e.to_string())
}
