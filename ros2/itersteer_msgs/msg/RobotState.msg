# /state: the estimated state (the *_measured fields: what the supervisor and
# the controller act on) and the true state next to the active plan's
# reference. The field names are kept from before the estimator existed, so
# that consumers do not break.
#
# header.stamp is the message's simulated time; frame_id is empty (the
# values are along the path, in no spatial frame).
std_msgs/Header header

# Simulated time, s.
float64 t

# Estimated arc length along the path, m.
float64 s_measured

# Estimated forward velocity, m/s.
float64 v_measured

# Estimated forward acceleration, m/s^2.
float64 a_measured

# Estimated jerk (10 ms difference of the estimated acceleration), m/s^3.
float64 j_measured

# True arc length, m.
float64 s_true

# True forward velocity, m/s.
float64 v_true

# True acceleration (10 ms difference), m/s^2.
float64 a_true

# True jerk (10 ms difference), m/s^3.
float64 j_true

# The active plan's arc length now, m.
float64 s_reference

# The active plan's velocity now, m/s.
float64 v_reference

# The active plan's acceleration now, m/s^2.
float64 a_reference

# The active plan's jerk now, m/s^3.
float64 j_reference
