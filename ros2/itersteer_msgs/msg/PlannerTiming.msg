# /planner/timing: the wall-clock solve time of one replan; recorded only when
# asked, since it differs from run to run.
#
# header.stamp is the message's simulated time; frame_id is empty (the
# values are along the path, in no spatial frame).
std_msgs/Header header

# Simulated time of the replan, s.
float64 t

# Wall-clock solve time, ms.
float64 solve_time_ms
