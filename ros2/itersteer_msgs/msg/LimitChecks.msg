# /limits: the true v, a, j against their limits.
#
# header.stamp is the message's simulated time; frame_id is empty (the
# values are along the path, in no spatial frame).
std_msgs/Header header

# Simulated time, s.
float64 t

# m/s.
itersteer_msgs/LimitCheck velocity

# m/s^2.
itersteer_msgs/LimitCheck acceleration

# m/s^3.
itersteer_msgs/LimitCheck jerk
