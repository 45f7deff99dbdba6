# /estimate: the estimator's state along the path, its uncertainty, its error
# against the truth and the innovations of the step's updates.
#
# header.stamp is the message's simulated time; frame_id is empty (the
# values are along the path, in no spatial frame).
std_msgs/Header header

# Simulated time, s.
float64 t

# Estimated arc length, m.
float64 s

# Estimated forward velocity, m/s.
float64 v

# Estimated forward acceleration, m/s^2.
float64 a

# Standard deviation of s, m (0 for the raw estimator).
float64 std_s

# Standard deviation of v, m/s.
float64 std_v

# Standard deviation of a, m/s^2.
float64 std_a

# Covariance of s and v, m^2/s.
float64 cov_sv

# Covariance of s and a, m^2/s^2.
float64 cov_sa

# Covariance of v and a, m^2/s^3.
float64 cov_va

# Estimate minus truth: arc length, m.
float64 error_s

# Estimate minus truth: velocity, m/s.
float64 error_v

# Estimate minus truth: acceleration (over the last physics step), m/s^2.
float64 error_a

# Estimated odometry velocity bias, m/s.
float64 velocity_bias

# Estimated accelerometer bias, m/s^2.
float64 acceleration_bias

# Innovation of the pose fix's arc length, m (0 without a fix).
float64 innovation_s

# Innovation of the odometry velocity, m/s (0 without a reading).
float64 innovation_v

# Innovation of the accelerometer, m/s^2 (0 without a reading).
float64 innovation_a

# Whether a pose fix reached the estimator at this step.
bool pose_fix

# Whether an odometry reading did.
bool odometry

# Whether an IMU reading did.
bool imu
