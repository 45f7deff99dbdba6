//! The world file's schema: what a `worlds/*.toml` file may say. Every
//! field, its unit and its default is documented in `worlds/README.md`;
//! unknown keys are errors.

use serde::{Deserialize, Serialize};

/// A whole world file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WorldSpec {
    /// Short name, used in results, recordings and file names.
    pub name: String,
    /// What the world is for.
    #[serde(default)]
    pub description: String,
    /// The robot.
    pub robot: RobotSpec,
    /// The fixed path.
    pub path: PathSpec,
    /// Velocity, acceleration and jerk limits along the path.
    pub limits: LimitsSpec,
    /// The start state.
    #[serde(default)]
    pub start: StartSpec,
    /// The goal state and arrival conditions.
    #[serde(default)]
    pub goal: GoalSpec,
    /// The iterative-steering supervisor and its tracking controller.
    #[serde(default)]
    pub supervisor: SupervisorSpec,
    /// The physics simulation.
    #[serde(default)]
    pub sim: SimSpec,
    /// Fixed obstacles.
    #[serde(default)]
    pub obstacles: Vec<ObstacleSpec>,
    /// Stretches of the route with a lower speed limit.
    #[serde(default)]
    pub speed_zones: Vec<SpeedZoneSpec>,
    /// Things that happen to the robot.
    #[serde(default)]
    pub disturbances: Vec<DisturbanceSpec>,
    /// The state estimator between the sensors and the supervisor.
    #[serde(default)]
    pub estimator: EstimatorSpec,
    /// Pass/fail thresholds of the scenario runner.
    #[serde(default)]
    pub criteria: CriteriaSpec,
}

impl WorldSpec {
    /// The sensor description: the last `sensor_noise` disturbance, if any.
    pub fn sensors(&self) -> Option<&SensorSpec> {
        self.disturbances.iter().rev().find_map(|d| match d {
            DisturbanceSpec::SensorNoise(spec) => Some(spec),
            _ => None,
        })
    }
}

impl SensorSpec {
    /// Whether a reading draws noise: the seed then changes the run.
    pub fn is_noisy(&self) -> bool {
        [
            self.position_std,
            self.heading_std,
            self.velocity_std,
            self.acceleration_std,
            self.gyro_std,
            self.acceleration_bias_walk,
        ]
        .iter()
        .any(|&std| std > 0.0)
    }
}

/// A part of the route with its own speed limit, `v ≤ v_max` there. It is
/// given either as a stretch of arc length, `s_start ≤ s ≤ s_end` (m from
/// the path's first waypoint, laps counted on a closed path), or as a
/// `polygon` of ground: the zone then covers every `s` whose path point
/// lies inside it (see [`crate::world::ZoneStretch`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SpeedZoneSpec {
    /// Where the zone starts, m of arc length (≥ 0); with `s_end`, and
    /// not with `polygon`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub s_start: Option<f64>,
    /// Where it ends, m (above `s_start`, at most the goal's arc length).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub s_end: Option<f64>,
    /// The zone's outline in the world frame, m (at least 3 vertices,
    /// enclosing some area and meeting the route); instead of `s_start`
    /// and `s_end`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub polygon: Option<Vec<[f64; 2]>>,
    /// The speed limit in it, m/s (positive, at most `limits.v_max`).
    pub v_max: f64,
}

/// The robot's body and drive.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobotSpec {
    /// Mass, kg.
    pub mass: f64,
    /// Yaw moment of inertia, kg·m²; derived from the footprint as a uniform
    /// body when absent.
    #[serde(default)]
    pub yaw_inertia: Option<f64>,
    /// Outline of the body.
    pub footprint: Footprint,
    /// Distance between the two wheels' contact points, m.
    pub wheel_track: f64,
    /// Wheel radius, m.
    pub wheel_radius: f64,
    /// Largest longitudinal force of one wheel, N.
    pub wheel_force_max: f64,
    /// Largest wheel speed, rad/s.
    pub wheel_speed_max: f64,
    /// Tyre–ground friction coefficient (dimensionless).
    pub tyre_friction: f64,
}

/// Outline of the robot, centred on its reference point.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "shape", rename_all = "snake_case", deny_unknown_fields)]
pub enum Footprint {
    /// A rectangle: `length` along the heading, `width` across, m.
    Box {
        /// Along the heading, m.
        length: f64,
        /// Across, m.
        width: f64,
    },
    /// A disc, m.
    Circle {
        /// Radius, m.
        radius: f64,
    },
}

impl Footprint {
    /// Half the width across the direction of travel, m.
    pub fn half_width(&self) -> f64 {
        match *self {
            Footprint::Box { width, .. } => width / 2.0,
            Footprint::Circle { radius } => radius,
        }
    }
}

/// The fixed path through waypoints.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PathSpec {
    /// Waypoints `[x, y]` in the world frame, m.
    pub waypoints: Vec<[f64; 2]>,
    /// Join the last waypoint back to the first. Default false.
    #[serde(default)]
    pub closed: bool,
    /// Laps to drive on a closed path before the goal. Default 1.
    #[serde(default = "one")]
    pub laps: u32,
    /// Accept obstacles closer to the path than the robot's half-width, for
    /// worlds that test collisions. Default false.
    #[serde(default)]
    pub allow_obstacles_on_path: bool,
}

fn one() -> u32 {
    1
}

/// Limits along the path.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LimitsSpec {
    /// Largest velocity, m/s.
    pub v_max: f64,
    /// Largest acceleration, m/s².
    pub a_max: f64,
    /// Largest jerk, m/s³.
    pub j_max: f64,
    /// Smallest velocity, m/s. Default 0: the robot does not reverse.
    #[serde(default)]
    pub v_min: f64,
    /// Smallest acceleration, m/s². Default `-a_max`.
    #[serde(default)]
    pub a_min: Option<f64>,
    /// Largest lateral acceleration `κ v²`, m/s². Default: tyre friction × g.
    #[serde(default)]
    pub a_lat_max: Option<f64>,
}

/// The start state.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct StartSpec {
    /// Start position, m. Default: the path's start.
    #[serde(default)]
    pub x: Option<f64>,
    /// Start position, m. Default: the path's start.
    #[serde(default)]
    pub y: Option<f64>,
    /// Start heading, rad. Default: the path's heading there.
    #[serde(default)]
    pub theta: Option<f64>,
    /// Start velocity along the path, m/s. Default 0.
    #[serde(default)]
    pub v: f64,
    /// Start acceleration along the path, m/s². Default 0.
    #[serde(default)]
    pub a: f64,
}

/// The goal: the path's end (or the end of the last lap).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GoalSpec {
    /// Velocity at the goal, m/s. Default 0.
    #[serde(default)]
    pub v: f64,
    /// Acceleration at the goal, m/s². Default 0.
    #[serde(default)]
    pub a: f64,
    /// Arrival tolerance along the path, m. Default 0.05.
    #[serde(default = "GoalSpec::default_tolerance")]
    pub tolerance: f64,
    /// Simulated time after which the run is a time-out, s. Default 60.
    #[serde(default = "GoalSpec::default_timeout")]
    pub timeout: f64,
}

impl GoalSpec {
    fn default_tolerance() -> f64 {
        0.05
    }
    fn default_timeout() -> f64 {
        60.0
    }
}

impl Default for GoalSpec {
    fn default() -> Self {
        Self {
            v: 0.0,
            a: 0.0,
            tolerance: Self::default_tolerance(),
            timeout: Self::default_timeout(),
        }
    }
}

/// The supervisor and its tracking controller.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SupervisorSpec {
    /// Which supervisor replans. Default [`SupervisorKind::Mtc`].
    #[serde(default)]
    pub kind: SupervisorKind,
    /// Time between replans, s. Default 0.2.
    #[serde(default = "SupervisorSpec::default_replan_period")]
    pub replan_period: f64,
    /// Planner sampling period `Ts`, s. Default 0.01.
    #[serde(default = "SupervisorSpec::default_ts")]
    pub ts: f64,
    /// No replan closer to the goal than this, m. Default 0.2.
    #[serde(default = "SupervisorSpec::default_min_replan_distance")]
    pub min_replan_distance: f64,
    /// How a replan samples a long horizon. Default
    /// [`HorizonSampling::Full`].
    #[serde(default)]
    pub horizon_sampling: HorizonSampling,
    /// Tracking-controller gains.
    #[serde(default)]
    pub gains: GainsSpec,
}

/// Which supervisor a world runs: the one under test, so that a sweep
/// can compare them side by side (`--set supervisor.kind=...`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum SupervisorKind {
    /// Road plans with the MTC minimum-time planner.
    #[default]
    Mtc,
    /// The jerk-limited trapezoidal planner, replanned every period: a
    /// simple baseline.
    Trapezoid,
}

/// How a replan samples the horizon to the goal.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum HorizonSampling {
    /// `Ts` doubled (up to 32 times) while the time left exceeds 64
    /// periods: fewer steps per plan far from the goal, but a coarser
    /// optimum, and a hint that starts above the continuous-time bound
    /// costs an LP at most replans.
    Adaptive,
    /// The world's `Ts` over the whole horizon: the minimum time at full
    /// resolution, and most replans certified without an LP.
    #[default]
    Full,
}

impl SupervisorSpec {
    fn default_replan_period() -> f64 {
        0.2
    }
    fn default_ts() -> f64 {
        0.01
    }
    fn default_min_replan_distance() -> f64 {
        0.2
    }
}

impl Default for SupervisorSpec {
    fn default() -> Self {
        Self {
            kind: SupervisorKind::default(),
            replan_period: Self::default_replan_period(),
            ts: Self::default_ts(),
            min_replan_distance: Self::default_min_replan_distance(),
            horizon_sampling: HorizonSampling::default(),
            gains: GainsSpec::default(),
        }
    }
}

/// Gains of the path-following feedback.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GainsSpec {
    /// Lateral-error gain, 1/m². Default 4.
    #[serde(default = "GainsSpec::default_lateral")]
    pub k_lateral: f64,
    /// Heading-error gain, 1/m. Default 3.
    #[serde(default = "GainsSpec::default_heading")]
    pub k_heading: f64,
    /// Along-track error gain, 1/s. Default 1.
    #[serde(default = "GainsSpec::default_along")]
    pub k_along: f64,
}

impl GainsSpec {
    fn default_lateral() -> f64 {
        4.0
    }
    fn default_heading() -> f64 {
        3.0
    }
    fn default_along() -> f64 {
        1.0
    }
}

impl Default for GainsSpec {
    fn default() -> Self {
        Self {
            k_lateral: Self::default_lateral(),
            k_heading: Self::default_heading(),
            k_along: Self::default_along(),
        }
    }
}

/// The physics simulation.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SimSpec {
    /// Physics time step, s. Default 0.001.
    #[serde(default = "SimSpec::default_dt")]
    pub dt: f64,
    /// Seed of every random draw (sensor noise). Default 0.
    #[serde(default)]
    pub seed: u64,
}

impl SimSpec {
    fn default_dt() -> f64 {
        0.001
    }
}

impl Default for SimSpec {
    fn default() -> Self {
        Self {
            dt: Self::default_dt(),
            seed: 0,
        }
    }
}

/// A fixed obstacle, world frame.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "shape", rename_all = "snake_case", deny_unknown_fields)]
pub enum ObstacleSpec {
    /// A rectangle centred at `(x, y)` (m), turned by `theta` (rad).
    Box {
        /// Centre, m.
        x: f64,
        /// Centre, m.
        y: f64,
        /// Rotation, rad. Default 0.
        #[serde(default)]
        theta: f64,
        /// Along its own x axis, m.
        length: f64,
        /// Along its own y axis, m.
        width: f64,
    },
    /// A disc centred at `(x, y)`, m.
    Circle {
        /// Centre, m.
        x: f64,
        /// Centre, m.
        y: f64,
        /// Radius, m.
        radius: f64,
    },
    /// A polyline wall through `points` (m) of `thickness` (m, default 0.05).
    Wall {
        /// Vertices, m.
        points: Vec<[f64; 2]>,
        /// Thickness, m.
        #[serde(default = "default_wall_thickness")]
        thickness: f64,
    },
}

fn default_wall_thickness() -> f64 {
    0.05
}

/// Something that happens to the robot.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum DisturbanceSpec {
    /// A push: a linear impulse (N·s, world frame) and an angular one
    /// (N·m·s) applied at simulated time `time` (s).
    Impulse {
        /// When, s.
        time: f64,
        /// Linear impulse `[x, y]`, N·s.
        impulse: [f64; 2],
        /// Angular impulse, N·m·s. Default 0.
        #[serde(default)]
        angular: f64,
    },
    /// A polygon of ground (m) with its own tyre friction coefficient.
    FrictionZone {
        /// Vertices, m.
        polygon: Vec<[f64; 2]>,
        /// Friction coefficient there.
        friction: f64,
    },
    /// The robot's sensors: noise, bias, resolution, rate, dropouts and
    /// delay of what the estimator reads.
    SensorNoise(SensorSpec),
    /// A delay between a wheel command and its effect, s.
    ActuatorDelay {
        /// Delay, s.
        delay: f64,
    },
}

/// The robot's sensors (the `sensor_noise` disturbance).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct SensorSpec {
    /// Standard deviation of measured position, m. Default 0.
    #[serde(default)]
    pub position_std: f64,
    /// Standard deviation of measured heading, rad. Default 0.
    #[serde(default)]
    pub heading_std: f64,
    /// Standard deviation of measured velocity, m/s. Default 0.
    #[serde(default)]
    pub velocity_std: f64,
    /// Standard deviation of measured acceleration, m/s². Default 0.
    #[serde(default)]
    pub acceleration_std: f64,
    /// Constant velocity bias, m/s. Default 0.
    #[serde(default)]
    pub velocity_bias: f64,
    /// Constant acceleration bias, m/s². Default 0.
    #[serde(default)]
    pub acceleration_bias: f64,
    /// Measurement delay, s: every reading reaches the estimator this
    /// late. Default 0.
    #[serde(default)]
    pub delay: f64,
    /// Encoder resolution, ticks per wheel revolution; 0 for ideal
    /// encoders. The odometry velocity is the tick count over
    /// [`ODOMETRY_WINDOW`] s. Default 0.
    #[serde(default)]
    pub encoder_ticks: i64,
    /// Random walk of the accelerometer bias, m/s² per √s (the bias
    /// starts at `acceleration_bias`). Default 0.
    #[serde(default)]
    pub acceleration_bias_walk: f64,
    /// Standard deviation of the gyro's yaw rate, rad/s. Default 0.
    #[serde(default)]
    pub gyro_std: f64,
    /// Constant gyro bias, rad/s. Default 0.
    #[serde(default)]
    pub gyro_bias: f64,
    /// Rate of the pose fixes (localization), Hz; 0 for a fix every
    /// physics step. Default 0.
    #[serde(default)]
    pub pose_rate: f64,
    /// Intervals in which one sensor gives nothing. Default: none.
    #[serde(default)]
    pub dropouts: Vec<DropoutSpec>,
}

/// Largest encoder resolution accepted, ticks per revolution.
pub const MAX_ENCODER_TICKS: i64 = 1 << 24;

/// Window of the odometry's tick count, s.
pub const ODOMETRY_WINDOW: f64 = 0.01;

/// A sensor of the robot.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SensorKind {
    /// The pose fixes (localization).
    Pose,
    /// The wheel encoders.
    Odometry,
    /// The accelerometer and the gyro.
    Imu,
}

impl SensorKind {
    /// Every sensor, by its name in world files.
    pub const ALL: [(&'static str, SensorKind); 3] = [
        ("pose", SensorKind::Pose),
        ("odometry", SensorKind::Odometry),
        ("imu", SensorKind::Imu),
    ];

    /// The sensor called `name` in a world file.
    pub fn named(name: &str) -> Option<SensorKind> {
        Self::ALL.iter().find(|(n, _)| *n == name).map(|(_, k)| *k)
    }
}

/// An interval in which one sensor gives nothing.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DropoutSpec {
    /// The sensor: `pose`, `odometry` or `imu` ([`SensorKind::named`];
    /// a name, so that a wrong one is reported with its field).
    pub sensor: String,
    /// Start, s of simulated time.
    pub start: f64,
    /// Length, s.
    pub duration: f64,
}

/// Which state estimator the loop runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum EstimatorKind {
    /// The Kalman filter along the path (the default).
    #[default]
    Kalman,
    /// The readings as they come, first-order filtered: for comparison.
    Raw,
}

/// The state estimator.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EstimatorSpec {
    /// `kalman` or `raw`. Default `kalman`.
    #[serde(default)]
    pub kind: EstimatorKind,
    /// How fast the true acceleration may drift from what the commanded
    /// jerk predicts (actuator lag, friction, slope), as the random walk of
    /// the unmodelled jerk, m/s² per √s. Default 0.1.
    #[serde(default = "EstimatorSpec::default_acceleration_walk")]
    pub acceleration_walk: f64,
}

impl EstimatorSpec {
    fn default_acceleration_walk() -> f64 {
        0.1
    }
}

impl Default for EstimatorSpec {
    fn default() -> Self {
        Self {
            kind: EstimatorKind::default(),
            acceleration_walk: Self::default_acceleration_walk(),
        }
    }
}

/// Pass/fail thresholds of the scenario runner.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CriteriaSpec {
    /// The goal must be reached before the time-out. Default true.
    #[serde(default = "yes")]
    pub reach_goal: bool,
    /// Largest cross-track error, m. Default 0.1.
    #[serde(default = "CriteriaSpec::default_cross_track")]
    pub max_cross_track_error: f64,
    /// Largest true `|v|`, `|a|`, `|j|` over their limits, as a fraction of
    /// the limit. Default 0.02: the command shaper keeps the command within
    /// every limit and the drive follows it; what is left is the 10 ms
    /// differencing of rapier's velocities and the drive's settling.
    #[serde(default = "CriteriaSpec::default_limit_tolerance")]
    pub limit_tolerance: f64,
    /// No contact with an obstacle. Default true.
    #[serde(default = "yes")]
    pub no_collision: bool,
    /// Largest number of failed replans (planner errors). Default 0.
    #[serde(default)]
    pub max_planner_failures: u32,
    /// Largest number of least-violation plans: replans from a state where
    /// no horizon met every limit. Default 0.
    #[serde(default)]
    pub max_degraded_plans: u32,
    /// Largest RMS true cross-track error, m. Default: not checked.
    #[serde(default)]
    pub max_rms_cross_track_error: Option<f64>,
    /// Largest true heading error against the path's tangent, rad.
    /// Default: not checked.
    #[serde(default)]
    pub max_heading_error: Option<f64>,
    /// Largest share of the judged time any of the true `|v|`, `|a|`, `|j|`
    /// spends above its bare limit, as a fraction (0.05 = 5 %). Default: not
    /// checked.
    #[serde(default)]
    pub max_time_over_limit: Option<f64>,
    /// Largest number of replans that needed a recovery. Default: not
    /// checked.
    #[serde(default)]
    pub max_recoveries: Option<u32>,
    /// The time to the goal may exceed the first plan's `tf` by at most this
    /// fraction (0.1 = 10 %). Default: not checked.
    #[serde(default)]
    pub max_time_over_first_plan: Option<f64>,
    /// The share of seeds (0–1) allowed to miss the other criteria, for a
    /// world whose seed changes the run (distributions, or noisy sensors).
    /// A sweep then judges the world by its failure rate, not by each run:
    /// it fails when the rate's exact (Clopper–Pearson) 95 % interval lies
    /// wholly above this, passes when it lies wholly below, and passes
    /// with a warning when it straddles it. Default: not declared, every
    /// run is judged.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_failure_rate: Option<f64>,
    /// Names of checks that are reported but do not decide the verdict.
    /// Default: none.
    #[serde(default)]
    pub optional: Vec<Check>,
    /// Names of the checks this world is meant to fail (a negative
    /// scenario, like a wall across the path). When exactly these checks
    /// fail, the verdict is `EXPECTED_FAIL`, a run that does what its world
    /// expects; when none does, `UNEXPECTED_PASS`. Default: none.
    #[serde(default)]
    pub expected_failures: Vec<Check>,
}

/// A check of a run against the world's `[criteria]`. Its name
/// ([`Check::name`], `Display`, `FromStr`, serde) is the stable one that
/// world files, JSON, JUnit and MCAP metadata use.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Check {
    /// The goal is reached within its tolerance before the time-out.
    /// Margin: the share of the time-out left; not reached, minus the
    /// share of the route left.
    ReachGoal,
    /// The largest cross-track error. Margin: the share of its bound left.
    MaxCrossTrackError,
    /// The RMS cross-track error. Margin: the share of its bound left.
    MaxRmsCrossTrackError,
    /// The largest heading error. Margin: the share of its bound left.
    MaxHeadingError,
    /// The true speed against `v_max`. Margin: the share of
    /// `v_max (1 + limit_tolerance)` left.
    VelocityLimit,
    /// The true acceleration against its limits. Margin: as for the speed.
    AccelerationLimit,
    /// The true jerk against `j_max`. Margin: as for the speed.
    JerkLimit,
    /// The share of the run above a limit. Margin: the share of its bound
    /// left.
    MaxTimeOverLimit,
    /// No contact with an obstacle. Margin: +1 without contact (no
    /// clearance is measured yet), minus the steps in contact with it.
    NoCollision,
    /// Planner failures. Margin: allowed − failures + ½.
    MaxPlannerFailures,
    /// Degraded (least-violation) plans. Margin: allowed − count + ½.
    MaxDegradedPlans,
    /// Recoveries from states outside the limits. Margin: allowed −
    /// count + ½.
    MaxRecoveries,
    /// The time to goal against the first plan's `tf`. Margin: the share
    /// of `tf (1 + margin)` left; goal not reached, as for `reach_goal`.
    MaxTimeOverFirstPlan,
}

impl Check {
    /// Every check, in the order they are reported.
    pub const ALL: [Check; 13] = [
        Check::ReachGoal,
        Check::MaxCrossTrackError,
        Check::MaxRmsCrossTrackError,
        Check::MaxHeadingError,
        Check::VelocityLimit,
        Check::AccelerationLimit,
        Check::JerkLimit,
        Check::MaxTimeOverLimit,
        Check::NoCollision,
        Check::MaxPlannerFailures,
        Check::MaxDegradedPlans,
        Check::MaxRecoveries,
        Check::MaxTimeOverFirstPlan,
    ];

    /// The names of `checks`, joined by `, `.
    pub fn list(checks: &[Check]) -> String {
        let names: Vec<&str> = checks.iter().map(|c| c.name()).collect();
        names.join(", ")
    }

    /// The check's stable name, e.g. `max_cross_track_error`.
    pub const fn name(self) -> &'static str {
        match self {
            Check::ReachGoal => "reach_goal",
            Check::MaxCrossTrackError => "max_cross_track_error",
            Check::MaxRmsCrossTrackError => "max_rms_cross_track_error",
            Check::MaxHeadingError => "max_heading_error",
            Check::VelocityLimit => "velocity_limit",
            Check::AccelerationLimit => "acceleration_limit",
            Check::JerkLimit => "jerk_limit",
            Check::MaxTimeOverLimit => "max_time_over_limit",
            Check::NoCollision => "no_collision",
            Check::MaxPlannerFailures => "max_planner_failures",
            Check::MaxDegradedPlans => "max_degraded_plans",
            Check::MaxRecoveries => "max_recoveries",
            Check::MaxTimeOverFirstPlan => "max_time_over_first_plan",
        }
    }
}

impl std::fmt::Display for Check {
    /// The name, padded to the formatter's width (`{:<25}` aligns columns).
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.pad(self.name())
    }
}

impl std::str::FromStr for Check {
    type Err = String;

    /// The check of that name; the error lists the names.
    fn from_str(name: &str) -> Result<Check, String> {
        Check::ALL
            .into_iter()
            .find(|c| c.name() == name)
            .ok_or_else(|| format!("is not a check; expected one of {}", CHECK_NAMES.join(", ")))
    }
}

/// The names of every check, in the order they are reported.
pub const CHECK_NAMES: [&str; 13] = {
    let mut names = [""; 13];
    let mut i = 0;
    while i < names.len() {
        names[i] = Check::ALL[i].name();
        i += 1;
    }
    names
};

fn yes() -> bool {
    true
}

impl CriteriaSpec {
    fn default_cross_track() -> f64 {
        0.1
    }
    fn default_limit_tolerance() -> f64 {
        0.02
    }
}

impl Default for CriteriaSpec {
    fn default() -> Self {
        Self {
            reach_goal: true,
            max_cross_track_error: Self::default_cross_track(),
            limit_tolerance: Self::default_limit_tolerance(),
            no_collision: true,
            max_planner_failures: 0,
            max_degraded_plans: 0,
            max_rms_cross_track_error: None,
            max_heading_error: None,
            max_time_over_limit: None,
            max_recoveries: None,
            max_time_over_first_plan: None,
            max_failure_rate: None,
            optional: Vec::new(),
            expected_failures: Vec::new(),
        }
    }
}
