# /plan/profile: a new plan's profile, decimated to at most 500 samples.
#
# header.stamp is the message's simulated time; frame_id is empty (the
# values are along the path, in no spatial frame).
std_msgs/Header header

# Simulated time the plan starts at, s.
float64 t_start

# Planned steps.
uint32 kf_star

# Planned duration, s.
float64 tf

# Sampling time, s.
float64 ts

# Start state: arc length, m.
float64 start_s

# Start state: velocity, m/s.
float64 start_v

# Start state: acceleration, m/s^2.
float64 start_a

# Sample times from t_start, s.
float64[] t

# Arc length, m.
float64[] s

# Velocity, m/s.
float64[] v

# Acceleration, m/s^2.
float64[] a

# Jerk held from each sample to the next, m/s^3.
float64[] j
