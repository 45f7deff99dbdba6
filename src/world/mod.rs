//! World files: the TOML format ([`spec`]), parsing with file, line and
//! field in every error, and validation into a [`World`] ready to run.

pub mod bound;
pub mod cap;
pub mod distribution;
pub mod envelope;
pub mod geometry;
mod overrides;
pub mod randomized;
pub mod spec;
mod validate;
mod verdict;
pub mod zones;

use std::path::Path as FsPath;

use serde::Serialize;
use thiserror::Error;

use crate::mtc::outside_limits::Proposition1;
use crate::path::{Path, Pose, SpeedCapStretch};
pub use distribution::{Sampled, SampledValue};
pub use overrides::{label as override_label, Override};
pub use randomized::Space;
pub use spec::*;
pub use verdict::Verdict;

/// The world that `itersteer run` uses when none is given: the S-curve.
pub const DEFAULT_WORLD: &str = include_str!("../../worlds/s_curve.toml");
/// The name under which the default world is reported.
pub const DEFAULT_WORLD_NAME: &str = "<embedded>/s_curve.toml";

/// Standard gravity, m/s², for the friction-limited lateral acceleration.
pub const GRAVITY: f64 = 9.81;

/// Why a world file was refused.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum WorldError {
    /// The file could not be read.
    #[error("{file}: cannot read the world file: {reason}")]
    Io {
        /// File name.
        file: String,
        /// The operating system's words.
        reason: String,
    },
    /// Not TOML, a wrong type, a missing or unknown key.
    #[error("{file}:{line}:{column}: {context}{message}")]
    Syntax {
        /// File name.
        file: String,
        /// 1-based line.
        line: usize,
        /// 1-based column.
        column: usize,
        /// The enclosing table, as `in [robot]: `, or empty.
        context: String,
        /// The parser's message.
        message: String,
    },
    /// A value is out of its domain, or the world does not hold together.
    #[error("{file}{}: {field} = {value}: {reason}", line.map(|l| format!(":{l}")).unwrap_or_default())]
    Invalid {
        /// File name.
        file: String,
        /// 1-based line of the field, when the file has it.
        line: Option<usize>,
        /// Dotted field path, e.g. `robot.mass` or `obstacles[2].radius`.
        field: String,
        /// The value, as written.
        value: String,
        /// Why it is refused.
        reason: String,
    },
    /// A `--set` override does not fit the file.
    #[error("{file}: --set {set}: {reason}")]
    Override {
        /// File name.
        file: String,
        /// The override, `field=value`.
        set: String,
        /// Why it does not fit.
        reason: String,
    },
}

/// A validated world.
#[derive(Clone, Debug)]
pub struct World {
    /// What the file says.
    pub spec: WorldSpec,
    /// Where it came from (a path, or [`DEFAULT_WORLD_NAME`]).
    pub file: String,
    /// The file's text, for attaching to recordings.
    pub source: String,
    /// The fixed path.
    pub path: Path,
    /// The start pose, world frame.
    pub start_pose: Pose,
    /// The start's arc length, m.
    pub start_s: f64,
    /// The goal's arc length, m (`laps × L` on a closed path).
    pub goal_s: f64,
    /// Yaw inertia, given or derived, kg·m².
    pub yaw_inertia: f64,
    /// The speed zones as stretches of the route, in order of the zones
    /// and, within a polygon zone, of arc length.
    pub speed_zones: Vec<ZoneStretch>,
    /// [`World::no_jerk_bound`], computed on first use: every seed of a
    /// sweep's variant shares it.
    pub(crate) no_jerk_bound: std::sync::OnceLock<f64>,
    /// The space of worlds the file describes, when it has distributions.
    pub space: Option<std::sync::Arc<Space>>,
    /// The distributed fields' values in this world, in document order;
    /// empty for a file without distributions.
    pub sampled: Vec<Sampled>,
}

/// A stretch of the route under one speed zone: all of a stretch zone, or
/// one pass of the path through a polygon zone.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct ZoneStretch {
    /// The zone's index in `speed_zones`.
    pub zone: usize,
    /// Where the stretch starts, m of arc length along the route.
    pub s_start: f64,
    /// Where it ends, m.
    pub s_end: f64,
    /// The zone's speed limit, m/s.
    pub v_max: f64,
}

/// What `itersteer check` prints.
#[derive(Clone, Debug, Serialize)]
pub struct WorldFacts {
    /// World name.
    pub name: String,
    /// Path length, m.
    pub path_length: f64,
    /// Whether the path is closed, and its laps.
    pub closed: bool,
    /// Laps driven.
    pub laps: u32,
    /// Smallest and largest curvature, 1/m.
    pub curvature_range: (f64, f64),
    /// The lateral acceleration that caps the speed on curves, m/s².
    pub a_lat_max: f64,
    /// Where that cap is below `v_max`.
    pub speed_caps: Vec<SpeedCapStretch>,
    /// The world's speed zones as stretches of the route.
    pub speed_zones: Vec<ZoneStretch>,
    /// The speed the wheels reach, m/s.
    pub wheel_speed_cap: f64,
    /// Smallest clearance between the path and an obstacle, m, with its `s`
    /// and the obstacle index; `None` without obstacles.
    pub min_clearance: Option<(f64, f64, usize)>,
    /// The robot's half-width, m.
    pub half_width: f64,
    /// Start and goal arc lengths, m.
    pub start_s: f64,
    /// Goal arc length, m.
    pub goal_s: f64,
    /// The limits.
    pub limits: crate::mtc::Limits,
    /// Proposition 1 for the nominal start and goal.
    pub proposition1: Proposition1,
    /// Where the world is outside the supported envelope
    /// ([`envelope`]), one line each.
    pub envelope_warnings: Vec<String>,
    /// The no-jerk time-optimal bound on the time to goal ([`bound`]), s.
    pub no_jerk_bound: f64,
}

impl World {
    /// Reads and validates a world file.
    pub fn load(file: impl AsRef<FsPath>) -> Result<World, WorldError> {
        World::load_with(file, &[])
    }

    /// The embedded default world.
    pub fn default_world() -> World {
        World::parse(DEFAULT_WORLD, DEFAULT_WORLD_NAME)
            .expect("the embedded default world is valid")
    }

    /// Reads a world file, applies `overrides` (see [`Override`]) and
    /// validates the result like a file; errors name the file with its
    /// overrides, e.g. `worlds/x.toml (with --set supervisor.ts=0.02):25: …`.
    pub fn load_with(
        file: impl AsRef<FsPath>,
        overrides: &[Override],
    ) -> Result<World, WorldError> {
        let file = file.as_ref();
        let name = file.display().to_string();
        let text = std::fs::read_to_string(file).map_err(|e| WorldError::Io {
            file: name.clone(),
            reason: e.to_string(),
        })?;
        if overrides.is_empty() {
            World::parse(&text, &name)
        } else {
            World::parse_with(&text, &name, overrides)
        }
    }

    /// [`World::parse`] after applying `overrides`.
    pub fn parse_with(text: &str, file: &str, overrides: &[Override]) -> Result<World, WorldError> {
        let edited = overrides::apply(text, file, overrides)?;
        World::parse(&edited, &overrides::label(file, overrides))
    }

    /// Parses and validates world text; `file` names it in errors. A file
    /// with distributions ([`distribution`]) is checked over their whole
    /// support and drawn at its own `sim.seed`; [`World::at_seed`] draws
    /// it at another.
    pub fn parse(text: &str, file: &str) -> Result<World, WorldError> {
        let Some(space) = Space::of(text, file)? else {
            let world = World::parse_concrete(text, file)?;
            validate::rate_needs_seeds(&world)?;
            return Ok(world);
        };
        let space = std::sync::Arc::new(space);
        let nominal = space.world_at(&space.nominal(), "at nominal")?;
        space.check_support()?;
        space.world_of_seed(nominal.spec.sim.seed)
    }

    /// Parses and validates a world without distributions.
    pub(crate) fn parse_concrete(text: &str, file: &str) -> Result<World, WorldError> {
        let spec: WorldSpec = toml::from_str(text).map_err(|e| {
            validate::check_names(text, file)
                .err()
                .unwrap_or_else(|| syntax_error(text, file, &e))
        })?;
        validate::validate(spec, text, file)
    }

    /// Whether the seed changes the run: the file has distributions, or its
    /// sensors draw noise. Without, every seed gives the same run.
    pub fn is_seeded(&self) -> bool {
        self.space.is_some() || self.spec.sensors().is_some_and(SensorSpec::is_noisy)
    }

    /// This world as `seed` draws it: itself for a file without
    /// distributions, else a fresh draw from its [`Space`].
    pub fn at_seed(&self, seed: u64) -> Result<std::borrow::Cow<'_, World>, WorldError> {
        match &self.space {
            None => Ok(std::borrow::Cow::Borrowed(self)),
            Some(space) => space.world_of_seed(seed).map(std::borrow::Cow::Owned),
        }
    }

    /// The concrete world file that reproduces a run of this world at
    /// `seed`: distributions replaced by their values, `sim.seed` set, and
    /// the drawn values listed in a closing comment.
    pub fn concrete_text(&self, seed: u64) -> Result<String, WorldError> {
        let sets = [Override {
            field: "sim.seed".into(),
            value: seed.to_string(),
        }];
        let mut text = overrides::apply(&self.source, &self.file, &sets)?;
        if self.spec.criteria.max_failure_rate.is_some()
            && !self.spec.sensors().is_some_and(SensorSpec::is_noisy)
        {
            // One drawn world without noise is the same run at every seed.
            text = overrides::remove(&text, &self.file, "criteria.max_failure_rate")?;
        }
        if !self.sampled.is_empty() {
            text.push_str(&format!("\n# Drawn from {} at seed {seed}:\n", self.file));
            for s in &self.sampled {
                text.push_str(&format!("#   {} = {}\n", s.field, s.value));
            }
        }
        Ok(text)
    }

    /// The limits as the planner takes them.
    pub fn limits(&self) -> crate::mtc::Limits {
        let l = &self.spec.limits;
        crate::mtc::Limits {
            v_max: l.v_max,
            v_min: l.v_min,
            a_max: l.a_max,
            a_min: l.a_min.unwrap_or(-l.a_max),
            j_max: l.j_max,
        }
    }

    /// The lateral acceleration limit: given, or tyre friction × g, m/s².
    pub fn a_lat_max(&self) -> f64 {
        self.spec
            .limits
            .a_lat_max
            .unwrap_or(self.spec.robot.tyre_friction * GRAVITY)
    }

    /// The speed limit at arc length `s` along the route (m/s): `v_max`,
    /// the lateral-acceleration cap `sqrt(a_lat_max / |κ(s)|)` and every
    /// speed zone over `s`.
    pub fn speed_cap(&self, s: f64) -> f64 {
        let kappa = self.path.curvature(s).abs();
        let lateral = (self.a_lat_max() / kappa).sqrt();
        self.speed_zones
            .iter()
            .filter(|z| (z.s_start..=z.s_end).contains(&s))
            .fold(self.spec.limits.v_max.min(lateral), |cap, z| {
                cap.min(z.v_max)
            })
    }

    /// The no-jerk time-optimal bound on the time to goal ([`bound`]) on
    /// its default grid, s.
    pub fn no_jerk_bound(&self) -> f64 {
        *self
            .no_jerk_bound
            .get_or_init(|| bound::no_jerk_bound(self, bound::GRID_SPACING).time)
    }

    /// The speed the wheels can reach, m/s.
    pub fn wheel_speed_cap(&self) -> f64 {
        self.spec.robot.wheel_speed_max * self.spec.robot.wheel_radius
    }

    /// The figures `itersteer check` reports.
    pub fn facts(&self) -> WorldFacts {
        let limits = self.limits();
        let start = crate::mtc::State::new(self.start_s, self.spec.start.v, self.spec.start.a);
        let goal = crate::mtc::State::new(self.goal_s, self.spec.goal.v, self.spec.goal.a);
        WorldFacts {
            name: self.spec.name.clone(),
            path_length: self.path.length(),
            closed: self.path.is_closed(),
            laps: self.spec.path.laps,
            curvature_range: self.path.curvature_range(0.01),
            a_lat_max: self.a_lat_max(),
            speed_caps: self
                .path
                .speed_cap_stretches(self.a_lat_max(), limits.v_max, 0.01),
            speed_zones: self.speed_zones.clone(),
            wheel_speed_cap: self.wheel_speed_cap(),
            min_clearance: validate::min_clearance(&self.path, &self.spec.obstacles),
            half_width: self.spec.robot.footprint.half_width(),
            start_s: self.start_s,
            goal_s: self.goal_s,
            limits,
            proposition1: crate::mtc::outside_limits::proposition1(start, goal, &limits),
            envelope_warnings: envelope::outside_envelope(&self.spec)
                .iter()
                .map(ToString::to_string)
                .collect(),
            no_jerk_bound: self.no_jerk_bound(),
        }
    }
}

/// 1-based line and column of a byte offset.
pub(crate) fn line_column(text: &str, offset: usize) -> (usize, usize) {
    let offset = offset.min(text.len());
    let before = &text.as_bytes()[..offset];
    let line = before.iter().filter(|&&b| b == b'\n').count() + 1;
    let column = before.iter().rev().take_while(|&&b| b != b'\n').count() + 1;
    (line, column)
}

fn syntax_error(text: &str, file: &str, e: &toml::de::Error) -> WorldError {
    let offset = e.span().map_or(0, |s| s.start);
    let (line, column) = line_column(text, offset);
    // The table the error sits in: the last header at or above its line.
    let context = text
        .lines()
        .take(line)
        .filter_map(|l| {
            let t = l.trim();
            t.starts_with('[')
                .then(|| t.split('#').next().unwrap_or(t).trim().to_string())
        })
        .last()
        .map(|h| format!("in {h}: "))
        .unwrap_or_default();
    WorldError::Syntax {
        file: file.to_string(),
        line,
        column,
        context,
        message: e.message().trim().to_string(),
    }
}
