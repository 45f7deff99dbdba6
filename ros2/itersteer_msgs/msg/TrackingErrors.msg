# /tracking: errors of the true pose against the path and the plan.
#
# header.stamp is the message's simulated time; frame_id is empty (the
# values are along the path, in no spatial frame).
std_msgs/Header header

# Simulated time, s.
float64 t

# Signed distance from the path, left positive, m.
float64 cross_track

# Heading minus the path's tangent, rad.
float64 heading

# The plan's arc length minus the true one, m.
float64 along_track

# Lateral (sideways) slip velocity, m/s.
float64 slip_velocity
