//! The custom protobuf messages of the channels no Foxglove schema fits.
//! Their `FileDescriptorSet` schemas are derived by `foxglove::Encode`.
//! The derived schema name is the struct's name in a package of its
//! lowercased name (`robotstate.RobotState`). Every field is SI: s, m, m/s, m/s², m/s³, rad; `t` is simulated time
//! since the start of the run.

use foxglove::Encode;

/// `/state`: the estimated state (the `*_measured` fields: what the
/// supervisor and the controller act on) and the true state next to the
/// active plan's reference. The field names are kept from before the
/// estimator existed, so that consumers do not break.
#[derive(Encode)]
pub struct RobotState {
    /// Simulated time, s.
    pub t: f64,
    /// Estimated arc length along the path, m.
    pub s_measured: f64,
    /// Estimated forward velocity, m/s.
    pub v_measured: f64,
    /// Estimated forward acceleration, m/s².
    pub a_measured: f64,
    /// Estimated jerk (10 ms difference of the estimated acceleration), m/s³.
    pub j_measured: f64,
    /// True arc length, m.
    pub s_true: f64,
    /// True forward velocity, m/s.
    pub v_true: f64,
    /// True acceleration (10 ms difference), m/s².
    pub a_true: f64,
    /// True jerk (10 ms difference), m/s³.
    pub j_true: f64,
    /// The active plan's arc length now, m.
    pub s_reference: f64,
    /// The active plan's velocity now, m/s.
    pub v_reference: f64,
    /// The active plan's acceleration now, m/s².
    pub a_reference: f64,
    /// The active plan's jerk now, m/s³.
    pub j_reference: f64,
}

/// One of `v`, `a`, `j` against its limit.
#[derive(Encode)]
pub struct LimitCheck {
    /// The true value (signed).
    pub value: f64,
    /// Its limit (a magnitude).
    pub limit: f64,
    /// `|value| / limit`.
    pub ratio: f64,
    /// `|value| > limit`.
    pub violated: bool,
}

/// `/limits`: the true `v`, `a`, `j` against their limits.
#[derive(Encode)]
pub struct LimitChecks {
    /// Simulated time, s.
    pub t: f64,
    /// m/s.
    pub velocity: LimitCheck,
    /// m/s².
    pub acceleration: LimitCheck,
    /// m/s³.
    pub jerk: LimitCheck,
}

/// `/plan/profile`: a new plan's profile, decimated to at most 500 samples.
#[derive(Encode)]
pub struct PlanProfile {
    /// Simulated time the plan starts at, s.
    pub t_start: f64,
    /// Planned steps.
    pub kf_star: u32,
    /// Planned duration, s.
    pub tf: f64,
    /// Sampling time, s.
    pub ts: f64,
    /// Start state: arc length, m.
    pub start_s: f64,
    /// Start state: velocity, m/s.
    pub start_v: f64,
    /// Start state: acceleration, m/s².
    pub start_a: f64,
    /// Sample times from `t_start`, s.
    pub t: Vec<f64>,
    /// Arc length, m.
    pub s: Vec<f64>,
    /// Velocity, m/s.
    pub v: Vec<f64>,
    /// Acceleration, m/s².
    pub a: Vec<f64>,
    /// Jerk held from each sample to the next, m/s³.
    pub j: Vec<f64>,
}

/// `/cmd_vel`: the controller's command, as a body twist and as the wheel
/// speeds it turns into.
#[derive(Encode)]
pub struct VelocityCommand {
    /// Simulated time, s.
    pub t: f64,
    /// Forward velocity, m/s.
    pub v: f64,
    /// Yaw rate, rad/s.
    pub omega: f64,
    /// Left wheel speed, rad/s.
    pub left_wheel: f64,
    /// Right wheel speed, rad/s.
    pub right_wheel: f64,
}

/// `/tracking`: errors of the true pose against the path and the plan.
#[derive(Encode)]
pub struct TrackingErrors {
    /// Simulated time, s.
    pub t: f64,
    /// Signed distance from the path, left positive, m.
    pub cross_track: f64,
    /// Heading minus the path's tangent, rad.
    pub heading: f64,
    /// The plan's arc length minus the true one, m.
    pub along_track: f64,
    /// Lateral (sideways) slip velocity, m/s.
    pub slip_velocity: f64,
}

/// `/estimate`: the estimator's state along the path, its uncertainty, its
/// error against the truth and the innovations of the step's updates.
#[derive(Encode)]
pub struct EstimatorState {
    /// Simulated time, s.
    pub t: f64,
    /// Estimated arc length, m.
    pub s: f64,
    /// Estimated forward velocity, m/s.
    pub v: f64,
    /// Estimated forward acceleration, m/s².
    pub a: f64,
    /// Standard deviation of `s`, m (0 for the raw estimator).
    pub std_s: f64,
    /// Standard deviation of `v`, m/s.
    pub std_v: f64,
    /// Standard deviation of `a`, m/s².
    pub std_a: f64,
    /// Covariance of `s` and `v`, m²/s.
    pub cov_sv: f64,
    /// Covariance of `s` and `a`, m²/s².
    pub cov_sa: f64,
    /// Covariance of `v` and `a`, m²/s³.
    pub cov_va: f64,
    /// Estimate minus truth: arc length, m.
    pub error_s: f64,
    /// Estimate minus truth: velocity, m/s.
    pub error_v: f64,
    /// Estimate minus truth: acceleration (over the last physics step), m/s².
    pub error_a: f64,
    /// Estimated odometry velocity bias, m/s.
    pub velocity_bias: f64,
    /// Estimated accelerometer bias, m/s².
    pub acceleration_bias: f64,
    /// Innovation of the pose fix's arc length, m (0 without a fix).
    pub innovation_s: f64,
    /// Innovation of the odometry velocity, m/s (0 without a reading).
    pub innovation_v: f64,
    /// Innovation of the accelerometer, m/s² (0 without a reading).
    pub innovation_a: f64,
    /// Whether a pose fix reached the estimator at this step.
    pub pose_fix: bool,
    /// Whether an odometry reading did.
    pub odometry: bool,
    /// Whether an IMU reading did.
    pub imu: bool,
}

/// What one replan did, as `/planner/stats.outcome` names it: the
/// recording's side of the supervisor's replan outcome.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ReplanKind {
    /// A new plan replaced the old one.
    Planned,
    /// The least-violation plan replaced the old one.
    Degraded,
    /// Too close to the end of its leg to replan.
    FinalApproach,
    /// On the plan of a leg of varying cap: the plan runs on.
    OnPlan,
    /// The planner failed; the previous plan stays active.
    Failed,
    /// The supervisor kept its active plan.
    Kept,
}

impl ReplanKind {
    /// Every kind, in the order of the declaration.
    pub const ALL: [ReplanKind; 6] = [
        ReplanKind::Planned,
        ReplanKind::Degraded,
        ReplanKind::FinalApproach,
        ReplanKind::OnPlan,
        ReplanKind::Failed,
        ReplanKind::Kept,
    ];

    /// The recorded name, e.g. `final_approach`.
    pub const fn name(self) -> &'static str {
        match self {
            ReplanKind::Planned => "planned",
            ReplanKind::Degraded => "degraded",
            ReplanKind::FinalApproach => "final_approach",
            ReplanKind::OnPlan => "on_plan",
            ReplanKind::Failed => "failed",
            ReplanKind::Kept => "kept",
        }
    }

    /// Whether a new plan took over (a degraded one included).
    pub const fn took_over(self) -> bool {
        matches!(self, ReplanKind::Planned | ReplanKind::Degraded)
    }
}

impl std::str::FromStr for ReplanKind {
    type Err = String;

    /// The kind of that recorded name.
    fn from_str(name: &str) -> Result<ReplanKind, String> {
        ReplanKind::ALL
            .into_iter()
            .find(|k| k.name() == name)
            .ok_or_else(|| format!("{name:?} is not a replan outcome"))
    }
}

impl std::fmt::Display for ReplanKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.pad(self.name())
    }
}

/// `/planner/stats`: one replan, without wall-clock time.
#[derive(Default, Encode)]
pub struct PlannerStats {
    /// Simulated time of the replan, s.
    pub t: f64,
    /// What the replan did: a [`ReplanKind`]'s name.
    pub outcome: String,
    /// The planner's error, when it failed.
    pub error: String,
    /// Planned steps.
    pub kf_star: u32,
    /// Planned duration, recovery included, s.
    pub tf: f64,
    /// LP solves of the search.
    pub lp_solves: u32,
    /// Interior-point iterations over all solves.
    pub iterations: u32,
    /// Sampling time of the plan, s.
    pub ts: f64,
    /// Velocity limit planned against (margin, lateral cap), m/s.
    pub v_max: f64,
    /// The bracket hint handed to the search, steps; −1 without one.
    pub hint: i64,
    /// The search's first horizon, steps.
    pub first_guess: u32,
    /// Where it came from: `hint`, `continuous_time` or `lower_bound`.
    pub guess_source: String,
    /// The rigorous lower bound on `kf*`, steps.
    pub lower_bound: u32,
    /// How `kf* − 1` is known infeasible: `tested`, `below_lower_bound`,
    /// `zero_steps`, or `within_gap` (not proved: the plan is within the
    /// supervisor's step gap of the lower bound).
    pub minimality: String,
    /// The condition of Proposition 1 that failed, when a recovery ran.
    pub recovery: String,
    /// Steps of the recovery.
    pub recovery_steps: u32,
    /// Whether Proposition 1 held for the measured state.
    pub proposition1_holds: bool,
    /// Whether a noise-level excursion was clamped back into the limits.
    pub clamped: bool,
    /// Whether the plan needed the full limits (no planning margin).
    pub full_limits: bool,
    /// Whether the plan brakes to a speed cap ahead (a curve's lateral cap
    /// or a speed zone) below the current speed (not a recovery).
    pub slowdown: bool,
    /// On a degraded plan, the constraint given up: `velocity`,
    /// `acceleration`, `goal position`, `goal velocity`, `goal
    /// acceleration`; empty otherwise.
    pub given_up: String,
    /// How much it is given up by, in its unit (m, m/s or m/s²).
    pub given_up_amount: f64,
    /// What proved `kf*` feasible: `certificate` or `lp`; empty without a plan.
    pub kf_star_by: String,
    /// What proved `kf* − 1` infeasible: `lower_bound` or `lp`; empty
    /// without a plan, at `kf* = 0`, or when it was left within the step
    /// gap.
    pub kf_star_minus_one_by: String,
    /// Horizons shown feasible by a certificate, without an LP.
    pub certificates: u32,
}

/// `/planner/timing`: the wall-clock solve time of one replan; recorded only
/// when asked, since it differs from run to run.
#[derive(Encode)]
pub struct PlannerTiming {
    /// Simulated time of the replan, s.
    pub t: f64,
    /// Wall-clock solve time, ms.
    pub solve_time_ms: f64,
}
