# /planner/stats: one replan, without wall-clock time.
#
# header.stamp is the message's simulated time; frame_id is empty (the
# values are along the path, in no spatial frame).
std_msgs/Header header

# Simulated time of the replan, s.
float64 t

# What the replan did: a [ReplanKind]'s name.
string outcome

# The planner's error, when it failed.
string error

# Planned steps.
uint32 kf_star

# Planned duration, recovery included, s.
float64 tf

# LP solves of the search.
uint32 lp_solves

# Interior-point iterations over all solves.
uint32 iterations

# Sampling time of the plan, s.
float64 ts

# Velocity limit planned against (margin, lateral cap), m/s.
float64 v_max

# The bracket hint handed to the search, steps; -1 without one.
int64 hint

# The search's first horizon, steps.
uint32 first_guess

# Where it came from: hint, continuous_time or lower_bound.
string guess_source

# The rigorous lower bound on kf*, steps.
uint32 lower_bound

# How kf* - 1 is known infeasible: tested, below_lower_bound, zero_steps, or
# within_gap (not proved: the plan is within the supervisor's step gap of the
# lower bound).
string minimality

# The condition of Proposition 1 that failed, when a recovery ran.
string recovery

# Steps of the recovery.
uint32 recovery_steps

# Whether Proposition 1 held for the measured state.
bool proposition1_holds

# Whether a noise-level excursion was clamped back into the limits.
bool clamped

# Whether the plan needed the full limits (no planning margin).
bool full_limits

# Whether the plan brakes to a speed cap ahead (a curve's lateral cap or a
# speed zone) below the current speed (not a recovery).
bool slowdown

# On a degraded plan, the constraint given up: velocity, acceleration, goal
# position, goal velocity, goal acceleration; empty otherwise.
string given_up

# How much it is given up by, in its unit (m, m/s or m/s^2).
float64 given_up_amount

# What proved kf* feasible: certificate or lp; empty without a plan.
string kf_star_by

# What proved kf* - 1 infeasible: lower_bound or lp; empty without a plan, at
# kf* = 0, or when it was left within the step gap.
string kf_star_minus_one_by

# Horizons shown feasible by a certificate, without an LP.
uint32 certificates
