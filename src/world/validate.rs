//! From a parsed [`WorldSpec`] to a [`World`]: every check names the file,
//! the field (with its line), the value and the reason.

use parry2d::math::Vector as ParryVector;

use super::overrides::{segments, Segment};
use super::{
    geometry, line_column, zones, Check, DisturbanceSpec, Footprint, ObstacleSpec, SensorKind,
    SensorSpec, World, WorldError, WorldSpec, ZoneStretch, MAX_ENCODER_TICKS,
};
use crate::path::{Path, PathError, Pose, PoseProjection};

/// Largest coordinate magnitude accepted, m: keeps the f32 collision
/// geometry accurate to well under a millimetre.
const MAX_COORDINATE: f64 = 1e4;
/// Largest heading error of a start pose, rad.
const MAX_START_HEADING_ERROR: f64 = std::f64::consts::FRAC_PI_4;

/// Collects the context every error needs.
struct Checker<'a> {
    text: &'a str,
    file: &'a str,
    table: Option<toml::Spanned<toml::de::DeTable<'a>>>,
}

/// Line of the deepest part of `field` that `text` spells out.
pub(super) fn line_of(text: &str, field: &str) -> Option<usize> {
    line_in(&toml::de::DeTable::parse(text).ok()?, text, field)
}

fn line_in(root: &toml::Spanned<toml::de::DeTable<'_>>, text: &str, field: &str) -> Option<usize> {
    use toml::de::DeValue;
    let mut span: Option<std::ops::Range<usize>> = None;
    let mut table = Some(root.get_ref());
    let mut array: Option<&[toml::Spanned<DeValue>]> = None;
    for seg in segments(field).ok()? {
        let value = match seg {
            Segment::Key(k) => table.and_then(|t| t.get(k)),
            Segment::Index(i) => array.and_then(|a| a.get(i)),
        };
        let Some(value) = value else { break };
        span = Some(value.span());
        table = None;
        array = None;
        match value.get_ref() {
            DeValue::Table(t) => table = Some(t),
            DeValue::Array(a) => array = Some(a),
            _ => {}
        }
    }
    span.map(|s| line_column(text, s.start).0)
}

impl<'a> Checker<'a> {
    fn new(text: &'a str, file: &'a str) -> Self {
        Self {
            text,
            file,
            table: toml::de::DeTable::parse(text).ok(),
        }
    }

    /// Line of the deepest part of `field` the file spells out.
    fn line(&self, field: &str) -> Option<usize> {
        line_in(self.table.as_ref()?, self.text, field)
    }

    fn error(
        &self,
        field: &str,
        value: impl std::fmt::Display,
        reason: impl Into<String>,
    ) -> WorldError {
        WorldError::Invalid {
            file: self.file.to_string(),
            line: self.line(field),
            field: field.to_string(),
            value: value.to_string(),
            reason: reason.into(),
        }
    }

    fn finite(&self, field: &str, v: f64) -> Result<f64, WorldError> {
        if !v.is_finite() {
            return Err(self.error(field, v, "must be a finite number"));
        }
        if v.abs() > MAX_COORDINATE * 100.0 {
            return Err(self.error(field, v, "is implausibly large"));
        }
        Ok(v)
    }
    fn positive(&self, field: &str, v: f64) -> Result<f64, WorldError> {
        self.finite(field, v)?;
        if v <= 0.0 {
            return Err(self.error(field, v, "must be positive"));
        }
        Ok(v)
    }
    fn non_negative(&self, field: &str, v: f64) -> Result<f64, WorldError> {
        self.finite(field, v)?;
        if v < 0.0 {
            return Err(self.error(field, v, "must not be negative"));
        }
        Ok(v)
    }
    fn coordinate(&self, field: &str, v: f64) -> Result<f64, WorldError> {
        self.finite(field, v)?;
        if v.abs() > MAX_COORDINATE {
            return Err(self.error(
                field,
                v,
                format!("lies beyond the ±{MAX_COORDINATE} m the world may span"),
            ));
        }
        Ok(v)
    }
    /// `v` must be a whole multiple of `step`.
    fn multiple(&self, field: &str, v: f64, step: f64, step_name: &str) -> Result<(), WorldError> {
        let ratio = v / step;
        if (ratio - ratio.round()).abs() > 1e-6 * ratio.max(1.0) || ratio.round() < 1.0 {
            return Err(self.error(
                field,
                v,
                format!("must be a whole multiple of {step_name} = {step} s"),
            ));
        }
        Ok(())
    }
}

fn fmt_point(p: [f64; 2]) -> String {
    format!("[{}, {}]", p[0], p[1])
}

/// A failure rate needs a world whose seed changes the run: a file
/// without distributions and without noisy sensors runs the same world at
/// every seed, and its rate could only be 0 or 1.
pub(super) fn rate_needs_seeds(world: &World) -> Result<(), WorldError> {
    match world.spec.criteria.max_failure_rate {
        Some(rate) if !world.is_seeded() => {
            let c = Checker::new(&world.source, &world.file);
            Err(c.error(
                "criteria.max_failure_rate",
                rate,
                "the world draws nothing and has no sensor noise, so every seed runs the same world: give a field a distribution (see worlds/README.md)",
            ))
        }
        _ => Ok(()),
    }
}

pub(super) fn validate(spec: WorldSpec, text: &str, file: &str) -> Result<World, WorldError> {
    let c = Checker::new(text, file);
    let yaw_inertia = robot(&c, &spec)?;
    limits(&c, &spec)?;
    let path = path(&c, &spec)?;
    let goal_s = path.length() * spec.path.laps as f64;
    let (start_pose, start_proj) = start(&c, &spec, &path, goal_s)?;
    timing(&c, &spec)?;
    obstacles(&c, &spec, &path)?;
    disturbances(&c, &spec)?;
    criteria(&c, &spec)?;
    let speed_zones = speed_zones(&c, &spec, &path, (start_proj.s, goal_s))?;
    Ok(World {
        file: file.to_string(),
        source: text.to_string(),
        start_s: start_proj.s,
        goal_s,
        start_pose,
        yaw_inertia,
        path,
        spec,
        speed_zones,
        no_jerk_bound: std::sync::OnceLock::new(),
        space: None,
        sampled: Vec::new(),
    })
}

/// The robot's body and drive; its yaw inertia, given or derived.
fn robot(c: &Checker, spec: &WorldSpec) -> Result<f64, WorldError> {
    let r = &spec.robot;
    c.positive("robot.mass", r.mass)?;
    if let Some(i) = r.yaw_inertia {
        c.positive("robot.yaw_inertia", i)?;
    }
    match r.footprint {
        Footprint::Box { length, width } => {
            c.positive("robot.footprint.length", length)?;
            c.positive("robot.footprint.width", width)?;
        }
        Footprint::Circle { radius } => {
            c.positive("robot.footprint.radius", radius)?;
        }
    }
    c.positive("robot.wheel_track", r.wheel_track)?;
    c.positive("robot.wheel_radius", r.wheel_radius)?;
    c.positive("robot.wheel_force_max", r.wheel_force_max)?;
    c.positive("robot.wheel_speed_max", r.wheel_speed_max)?;
    c.positive("robot.tyre_friction", r.tyre_friction)?;
    if r.tyre_friction > 3.0 {
        return Err(c.error(
            "robot.tyre_friction",
            r.tyre_friction,
            "is above 3, beyond any tyre",
        ));
    }
    Ok(r.yaw_inertia.unwrap_or(match r.footprint {
        Footprint::Box { length, width } => r.mass * (length * length + width * width) / 12.0,
        Footprint::Circle { radius } => r.mass * radius * radius / 2.0,
    }))
}

/// The limits, and that the wheels can reach them.
fn limits(c: &Checker, spec: &WorldSpec) -> Result<(), WorldError> {
    let r = &spec.robot;
    let l = &spec.limits;
    c.positive("limits.v_max", l.v_max)?;
    c.positive("limits.a_max", l.a_max)?;
    c.positive("limits.j_max", l.j_max)?;
    c.finite("limits.v_min", l.v_min)?;
    if l.v_min >= l.v_max {
        return Err(c.error(
            "limits.v_min",
            l.v_min,
            format!("must be below limits.v_max = {}", l.v_max),
        ));
    }
    if let Some(a_min) = l.a_min {
        c.finite("limits.a_min", a_min)?;
        if a_min >= 0.0 {
            return Err(c.error(
                "limits.a_min",
                a_min,
                "must be negative (the robot must be able to slow down)",
            ));
        }
    }
    if let Some(a_lat) = l.a_lat_max {
        c.positive("limits.a_lat_max", a_lat)?;
    }
    let wheel_cap = r.wheel_speed_max * r.wheel_radius;
    if l.v_max > wheel_cap {
        return Err(c.error(
            "limits.v_max",
            l.v_max,
            format!(
                "is above the {wheel_cap} m/s the wheels reach (robot.wheel_speed_max {} rad/s × robot.wheel_radius {} m)",
                r.wheel_speed_max, r.wheel_radius
            ),
        ));
    }
    let push_cap = 2.0 * r.wheel_force_max / r.mass;
    let a_lo = l.a_min.unwrap_or(-l.a_max);
    for (field, a) in [("limits.a_max", l.a_max), ("limits.a_min", -a_lo)] {
        if a > push_cap {
            return Err(c.error(
                field,
                if field == "limits.a_max" { a } else { -a },
                format!(
                    "needs more than the {push_cap} m/s² two wheels can push (2 × robot.wheel_force_max {} N / robot.mass {} kg)",
                    r.wheel_force_max, r.mass
                ),
            ));
        }
    }

    Ok(())
}

/// The waypoints and laps; the path through them.
fn path(c: &Checker, spec: &WorldSpec) -> Result<Path, WorldError> {
    for (k, w) in spec.path.waypoints.iter().enumerate() {
        c.coordinate(&format!("path.waypoints[{k}]"), w[0])?;
        c.coordinate(&format!("path.waypoints[{k}]"), w[1])?;
    }
    if spec.path.laps == 0 {
        return Err(c.error("path.laps", 0, "must be at least 1"));
    }
    if spec.path.laps > 1 && !spec.path.closed {
        return Err(c.error(
            "path.laps",
            spec.path.laps,
            "more than one lap needs path.closed = true",
        ));
    }
    Path::through(&spec.path.waypoints, spec.path.closed).map_err(|e| {
        let index = match &e {
            PathError::TooClose { next, .. } => Some(*next),
            PathError::DoublesBack { index, .. }
            | PathError::Cusp { index, .. }
            | PathError::NotFinite { index, .. } => Some(*index),
            _ => None,
        };
        match index {
            Some(k) => c.error(
                &format!("path.waypoints[{k}]"),
                fmt_point(spec.path.waypoints[k]),
                e.to_string(),
            ),
            None => c.error(
                "path.waypoints",
                format!("{} points", spec.path.waypoints.len()),
                e.to_string(),
            ),
        }
    })
}

/// The start pose near the path and before the goal, start and goal
/// states within the limits; the start pose and its projection.
fn start(
    c: &Checker,
    spec: &WorldSpec,
    path: &Path,
    goal_s: f64,
) -> Result<(Pose, PoseProjection), WorldError> {
    let l = &spec.limits;
    let half_width = spec.robot.footprint.half_width();
    let a_lo = l.a_min.unwrap_or(-l.a_max);
    let st = &spec.start;
    let path_start = path.pose(0.0);
    let start_pose = Pose {
        x: c.coordinate("start.x", st.x.unwrap_or(path_start.x))?,
        y: c.coordinate("start.y", st.y.unwrap_or(path_start.y))?,
        theta: c.finite("start.theta", st.theta.unwrap_or(path_start.theta))?,
    };
    let start_proj = path.project_pose(start_pose, Some(0.0));
    if start_proj.lateral.abs() > half_width {
        return Err(c.error(
            "start",
            format!("({}, {})", start_pose.x, start_pose.y),
            format!(
                "is {:.3} m off the path, more than the robot's half-width {half_width} m",
                start_proj.lateral.abs()
            ),
        ));
    }
    if start_proj.heading_error.abs() > MAX_START_HEADING_ERROR {
        return Err(c.error(
            "start.theta",
            start_pose.theta,
            format!(
                "points {:.1}° away from the path, more than {:.0}°",
                start_proj.heading_error.abs().to_degrees(),
                MAX_START_HEADING_ERROR.to_degrees()
            ),
        ));
    }
    let (v_lo, v_hi, a_lo_lim, a_hi) = (l.v_min, l.v_max, a_lo, l.a_max);
    for (field, v, lo, hi) in [
        ("start.v", c.finite("start.v", st.v)?, v_lo, v_hi),
        ("start.a", c.finite("start.a", st.a)?, a_lo_lim, a_hi),
        ("goal.v", c.finite("goal.v", spec.goal.v)?, v_lo, v_hi),
        ("goal.a", c.finite("goal.a", spec.goal.a)?, a_lo_lim, a_hi),
    ] {
        if v > hi || v < lo {
            return Err(c.error(field, v, format!("is outside the limits [{lo}, {hi}]")));
        }
    }
    c.positive("goal.tolerance", spec.goal.tolerance)?;
    c.positive("goal.timeout", spec.goal.timeout)?;
    if start_proj.s > goal_s - spec.goal.tolerance {
        return Err(c.error(
            "start",
            format!("({}, {})", start_pose.x, start_pose.y),
            format!(
                "lies at s = {:.3} m, already at the goal s = {goal_s:.3} m",
                start_proj.s
            ),
        ));
    }

    Ok((start_pose, start_proj))
}

/// Time: everything is counted in whole physics steps.
fn timing(c: &Checker, spec: &WorldSpec) -> Result<(), WorldError> {
    let dt = spec.sim.dt;
    c.positive("sim.dt", dt)?;
    if dt > 0.05 {
        return Err(c.error(
            "sim.dt",
            dt,
            "is above 0.05 s, too coarse for the wheel dynamics",
        ));
    }
    let sup = &spec.supervisor;
    c.positive("supervisor.ts", sup.ts)?;
    c.positive("supervisor.replan_period", sup.replan_period)?;
    c.multiple("supervisor.ts", sup.ts, dt, "sim.dt")?;
    c.multiple("supervisor.replan_period", sup.replan_period, dt, "sim.dt")?;
    c.non_negative("supervisor.min_replan_distance", sup.min_replan_distance)?;
    c.positive("supervisor.gains.k_lateral", sup.gains.k_lateral)?;
    c.positive("supervisor.gains.k_heading", sup.gains.k_heading)?;
    c.positive("supervisor.gains.k_along", sup.gains.k_along)?;

    Ok(())
}

/// Each obstacle's shape, and none on the path (unless allowed).
fn obstacles(c: &Checker, spec: &WorldSpec, path: &Path) -> Result<(), WorldError> {
    let half_width = spec.robot.footprint.half_width();
    for (k, o) in spec.obstacles.iter().enumerate() {
        let f = |name: &str| format!("obstacles[{k}].{name}");
        match o {
            ObstacleSpec::Box {
                x,
                y,
                theta,
                length,
                width,
            } => {
                c.coordinate(&f("x"), *x)?;
                c.coordinate(&f("y"), *y)?;
                c.finite(&f("theta"), *theta)?;
                c.positive(&f("length"), *length)?;
                c.positive(&f("width"), *width)?;
            }
            ObstacleSpec::Circle { x, y, radius } => {
                c.coordinate(&f("x"), *x)?;
                c.coordinate(&f("y"), *y)?;
                c.positive(&f("radius"), *radius)?;
            }
            ObstacleSpec::Wall { points, thickness } => {
                if points.len() < 2 {
                    return Err(c.error(
                        &f("points"),
                        format!("{} points", points.len()),
                        "a wall needs at least 2",
                    ));
                }
                for (i, p) in points.iter().enumerate() {
                    c.coordinate(&format!("obstacles[{k}].points[{i}]"), p[0])?;
                    c.coordinate(&format!("obstacles[{k}].points[{i}]"), p[1])?;
                }
                c.positive(&f("thickness"), *thickness)?;
            }
        }
    }
    if let Some((clearance, s, k)) = min_clearance(path, &spec.obstacles) {
        if clearance < half_width && !spec.path.allow_obstacles_on_path {
            return Err(c.error(
                &format!("obstacles[{k}]"),
                describe(&spec.obstacles[k]),
                if clearance <= 0.0 {
                    format!("lies on the path: the path enters it at s = {s:.2} m")
                } else {
                    format!(
                        "is {clearance:.3} m from the path at s = {s:.2} m, less than the robot's half-width {half_width} m"
                    )
                },
            ));
        }
    }

    Ok(())
}

/// Pushes, friction zones, sensors and the actuator delay; the estimator.
fn disturbances(c: &Checker, spec: &WorldSpec) -> Result<(), WorldError> {
    let dt = spec.sim.dt;
    for (k, d) in spec.disturbances.iter().enumerate() {
        let f = |name: &str| format!("disturbances[{k}].{name}");
        match d {
            DisturbanceSpec::Impulse {
                time,
                impulse,
                angular,
            } => {
                c.non_negative(&f("time"), *time)?;
                c.finite(&f("impulse"), impulse[0])?;
                c.finite(&f("impulse"), impulse[1])?;
                c.finite(&f("angular"), *angular)?;
                if *time > spec.goal.timeout {
                    return Err(c.error(
                        &f("time"),
                        time,
                        format!("comes after goal.timeout = {} s", spec.goal.timeout),
                    ));
                }
            }
            DisturbanceSpec::FrictionZone { polygon, friction } => {
                if polygon.len() < 3 {
                    return Err(c.error(
                        &f("polygon"),
                        format!("{} points", polygon.len()),
                        "a zone needs at least 3",
                    ));
                }
                for (i, p) in polygon.iter().enumerate() {
                    c.coordinate(&format!("disturbances[{k}].polygon[{i}]"), p[0])?;
                    c.coordinate(&format!("disturbances[{k}].polygon[{i}]"), p[1])?;
                }
                c.non_negative(&f("friction"), *friction)?;
                if *friction > 3.0 {
                    return Err(c.error(&f("friction"), friction, "is above 3, beyond any tyre"));
                }
            }
            DisturbanceSpec::SensorNoise(sensors) => {
                sensor_noise(c, k, sensors, dt, spec.goal.timeout)?
            }
            DisturbanceSpec::ActuatorDelay { delay } => {
                c.non_negative(&f("delay"), *delay)?;
                if *delay > 0.0 {
                    c.multiple(&f("delay"), *delay, dt, "sim.dt")?;
                }
            }
        }
    }

    c.positive(
        "estimator.acceleration_walk",
        spec.estimator.acceleration_walk,
    )?;

    Ok(())
}

/// The criteria's bounds and the checks they name.
fn criteria(c: &Checker, spec: &WorldSpec) -> Result<(), WorldError> {
    c.non_negative(
        "criteria.max_cross_track_error",
        spec.criteria.max_cross_track_error,
    )?;
    c.non_negative("criteria.limit_tolerance", spec.criteria.limit_tolerance)?;
    let cr = &spec.criteria;
    for (field, value) in [
        (
            "criteria.max_rms_cross_track_error",
            cr.max_rms_cross_track_error,
        ),
        ("criteria.max_heading_error", cr.max_heading_error),
        ("criteria.max_time_over_limit", cr.max_time_over_limit),
        (
            "criteria.max_time_over_first_plan",
            cr.max_time_over_first_plan,
        ),
    ] {
        if let Some(v) = value {
            c.non_negative(field, v)?;
        }
    }
    if let Some(rate) = cr.max_failure_rate {
        c.finite("criteria.max_failure_rate", rate)?;
        if !(rate > 0.0 && rate < 1.0) {
            return Err(c.error(
                "criteria.max_failure_rate",
                rate,
                "is a share of the seeds and must lie between 0 and 1, both excluded",
            ));
        }
    }
    if let Some(share) = cr.max_time_over_limit {
        if share > 1.0 {
            return Err(c.error(
                "criteria.max_time_over_limit",
                share,
                "is a fraction of the run and must not exceed 1",
            ));
        }
    }
    Ok(())
}

/// Why a world file's check names do not deserialize, in the manner of
/// the other invalid fields (`criteria.optional[1] = "x": is not a
/// check; …`), or `Ok` when they are all checks. For the error of a file
/// that did not deserialize: serde's own message names neither the field
/// nor the list of checks.
pub(super) fn check_names(text: &str, file: &str) -> Result<(), WorldError> {
    let c = Checker::new(text, file);
    let Ok(root) = text.parse::<toml::Table>() else {
        return Ok(());
    };
    let Some(criteria) = root.get("criteria").and_then(|v| v.as_table()) else {
        return Ok(());
    };
    for key in ["optional", "expected_failures"] {
        let Some(names) = criteria.get(key).and_then(|v| v.as_array()) else {
            continue;
        };
        for (i, name) in names.iter().enumerate() {
            let Some(name) = name.as_str() else { continue };
            if let Err(reason) = name.parse::<Check>() {
                let field = format!("criteria.{key}[{i}]");
                return Err(c.error(&field, format!("\"{name}\""), reason));
            }
        }
    }
    Ok(())
}

/// Each speed zone is a stretch on the route or a polygon that meets it,
/// below `v_max`; the zones as stretches of the route.
fn speed_zones(
    c: &Checker,
    spec: &WorldSpec,
    path: &Path,
    (start_s, goal_s): (f64, f64),
) -> Result<Vec<ZoneStretch>, WorldError> {
    let mut stretches = Vec::new();
    for (k, z) in spec.speed_zones.iter().enumerate() {
        let f = |name: &str| format!("speed_zones[{k}].{name}");
        let found = match (&z.polygon, z.s_start, z.s_end) {
            (None, Some(s0), Some(s1)) => vec![zone_stretch(c, k, s0, s1, goal_s)?],
            (Some(polygon), None, None) => zone_polygon(c, k, polygon, path, (start_s, goal_s))?,
            (Some(_), Some(s0), _) => return Err(c.error(&f("s_start"), s0, NOT_BOTH)),
            (Some(_), None, Some(s1)) => return Err(c.error(&f("s_end"), s1, NOT_BOTH)),
            (None, Some(_), None) => return Err(c.error(&f("s_end"), "(missing)", STRETCH)),
            (None, None, Some(_)) => return Err(c.error(&f("s_start"), "(missing)", STRETCH)),
            (None, None, None) => return Err(c.error(&f("polygon"), "(missing)", EITHER)),
        };
        c.positive(&f("v_max"), z.v_max)?;
        if z.v_max > spec.limits.v_max {
            return Err(c.error(
                &f("v_max"),
                z.v_max,
                format!(
                    "is above limits.v_max = {}, which holds everywhere anyway",
                    spec.limits.v_max
                ),
            ));
        }
        stretches.extend(found.into_iter().map(|(s_start, s_end)| ZoneStretch {
            zone: k,
            s_start,
            s_end,
            v_max: z.v_max,
        }));
    }
    Ok(stretches)
}

const NOT_BOTH: &str = "a zone is a stretch (s_start, s_end) or a polygon, not both";
const STRETCH: &str = "a stretch zone needs both s_start and s_end";
const EITHER: &str = "a zone needs s_start and s_end, or a polygon";

/// A stretch zone: `0 ≤ s_start < s_end ≤ goal_s`.
fn zone_stretch(
    c: &Checker,
    k: usize,
    s_start: f64,
    s_end: f64,
    goal_s: f64,
) -> Result<(f64, f64), WorldError> {
    let f = |name: &str| format!("speed_zones[{k}].{name}");
    c.finite(&f("s_start"), s_start)?;
    c.finite(&f("s_end"), s_end)?;
    if s_start < 0.0 {
        return Err(c.error(&f("s_start"), s_start, "must not be negative"));
    }
    if s_end <= s_start {
        return Err(c.error(
            &f("s_end"),
            s_end,
            format!("must be above s_start = {s_start}"),
        ));
    }
    if s_end > goal_s {
        return Err(c.error(
            &f("s_end"),
            s_end,
            format!("is beyond the goal at s = {goal_s:.3} m"),
        ));
    }
    Ok((s_start, s_end))
}

/// A polygon zone: at least 3 vertices in the world, some area, and a
/// route that passes through it between start and goal.
fn zone_polygon(
    c: &Checker,
    k: usize,
    polygon: &[[f64; 2]],
    path: &Path,
    (start_s, goal_s): (f64, f64),
) -> Result<Vec<(f64, f64)>, WorldError> {
    let field = format!("speed_zones[{k}].polygon");
    let points = format!("{} points", polygon.len());
    if polygon.len() < 3 {
        return Err(c.error(&field, points, "a zone needs at least 3"));
    }
    for (i, p) in polygon.iter().enumerate() {
        c.coordinate(&format!("{field}[{i}]"), p[0])?;
        c.coordinate(&format!("{field}[{i}]"), p[1])?;
    }
    if zones::area(polygon) < MIN_ZONE_AREA {
        return Err(c.error(&field, points, "encloses no area"));
    }
    let found = zones::polygon_stretches(polygon, path, start_s, goal_s);
    if found.is_empty() {
        return Err(c.error(
            &field,
            points,
            "never meets the route between the start and the goal",
        ));
    }
    Ok(found)
}

/// Smallest area of a polygon zone, m².
const MIN_ZONE_AREA: f64 = 1e-6;

fn describe(o: &ObstacleSpec) -> String {
    match o {
        ObstacleSpec::Box { x, y, .. } => format!("box at ({x}, {y})"),
        ObstacleSpec::Circle { x, y, .. } => format!("circle at ({x}, {y})"),
        ObstacleSpec::Wall { points, .. } => format!("wall from {}", fmt_point(points[0])),
    }
}

/// An obstacle as a parry2d shape, its pose, and how much to subtract from
/// a point distance (a wall's half thickness).
/// Smallest distance between the path (sampled every centimetre) and an
/// obstacle: `(distance m, s m, obstacle index)`.
pub(super) fn min_clearance(path: &Path, obstacles: &[ObstacleSpec]) -> Option<(f64, f64, usize)> {
    if obstacles.is_empty() {
        return None;
    }
    let samples = path.samples(0.01);
    let mut best: Option<(f64, f64, usize)> = None;
    for (k, o) in obstacles.iter().enumerate() {
        for solid in geometry::solids(o) {
            let (shape, pose) = solid.shape();
            for (s, p) in &samples {
                let point = ParryVector::new(p.x as f32, p.y as f32);
                let d = shape.distance_to_point(&pose, point, true) as f64;
                if best.is_none_or(|b| d < b.0) {
                    best = Some((d.max(0.0), *s, k));
                }
            }
        }
    }
    best
}

/// The checks of one `sensor_noise` disturbance, `disturbances[k]`.
fn sensor_noise(
    c: &Checker,
    k: usize,
    spec: &SensorSpec,
    dt: f64,
    timeout: f64,
) -> Result<(), WorldError> {
    let SensorSpec {
        position_std,
        heading_std,
        velocity_std,
        acceleration_std,
        velocity_bias,
        acceleration_bias,
        delay,
        encoder_ticks,
        acceleration_bias_walk,
        gyro_std,
        gyro_bias,
        pose_rate,
        dropouts,
    } = spec;
    let f = |name: &str| format!("disturbances[{k}].{name}");
    for (name, value) in [
        ("position_std", position_std),
        ("heading_std", heading_std),
        ("velocity_std", velocity_std),
        ("acceleration_std", acceleration_std),
        ("acceleration_bias_walk", acceleration_bias_walk),
        ("gyro_std", gyro_std),
        ("pose_rate", pose_rate),
        ("delay", delay),
    ] {
        c.non_negative(&f(name), *value)?;
    }
    for (name, value) in [
        ("velocity_bias", velocity_bias),
        ("acceleration_bias", acceleration_bias),
        ("gyro_bias", gyro_bias),
    ] {
        c.finite(&f(name), *value)?;
    }
    if *delay > 0.0 {
        c.multiple(&f("delay"), *delay, dt, "sim.dt")?;
    }
    encoder(c, &f("encoder_ticks"), *encoder_ticks)?;
    pose_period(c, &f("pose_rate"), *pose_rate, dt)?;
    for (i, dropout) in dropouts.iter().enumerate() {
        self::dropout(
            c,
            &format!("disturbances[{k}].dropouts[{i}]"),
            dropout,
            timeout,
        )?;
    }
    Ok(())
}

/// Encoder ticks per revolution: 0 (no quantization) up to
/// [`MAX_ENCODER_TICKS`].
fn encoder(c: &Checker, field: &str, encoder_ticks: i64) -> Result<(), WorldError> {
    if encoder_ticks < 0 {
        return Err(c.error(field, encoder_ticks, "must not be negative"));
    }
    if encoder_ticks > MAX_ENCODER_TICKS {
        return Err(c.error(
            field,
            encoder_ticks,
            format!("is implausibly large (above {MAX_ENCODER_TICKS} per revolution)"),
        ));
    }
    Ok(())
}

/// A pose-fix rate at most the physics rate, its period a whole number of
/// physics steps.
fn pose_period(c: &Checker, field: &str, pose_rate: f64, dt: f64) -> Result<(), WorldError> {
    if pose_rate > 1.0 / dt {
        return Err(c.error(
            field,
            pose_rate,
            format!("is above the physics rate 1/sim.dt = {} Hz", 1.0 / dt),
        ));
    }
    let period_steps = 1.0 / (pose_rate * dt);
    if pose_rate > 0.0 && (period_steps - period_steps.round()).abs() > 1e-6 * period_steps {
        return Err(c.error(
            field,
            pose_rate,
            format!(
                "its period {:.6} s is not a whole number of sim.dt = {dt} s",
                1.0 / pose_rate
            ),
        ));
    }
    Ok(())
}

/// One dropout: a known sensor, from a time within the run, for a positive
/// duration; `field` is its dotted path.
fn dropout(
    c: &Checker,
    field: &str,
    dropout: &super::DropoutSpec,
    timeout: f64,
) -> Result<(), WorldError> {
    let g = |name: &str| format!("{field}.{name}");
    if SensorKind::named(&dropout.sensor).is_none() {
        return Err(c.error(
            &g("sensor"),
            format!("{:?}", dropout.sensor),
            "must be \"pose\", \"odometry\" or \"imu\"",
        ));
    }
    c.non_negative(&g("start"), dropout.start)?;
    c.positive(&g("duration"), dropout.duration)?;
    if dropout.start > timeout {
        return Err(c.error(
            &g("start"),
            dropout.start,
            format!("comes after goal.timeout = {timeout} s"),
        ));
    }
    Ok(())
}
