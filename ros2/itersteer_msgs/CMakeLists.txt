cmake_minimum_required(VERSION 3.8)
project(itersteer_msgs)

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(std_msgs REQUIRED)

# The .msg files are the definitions itersteer writes into its bags
# (src/record/ros2/itersteer.rs); tests/it/ros2_bags.rs keeps them equal.
rosidl_generate_interfaces(${PROJECT_NAME}
  "msg/EstimatorState.msg"
  "msg/LimitCheck.msg"
  "msg/LimitChecks.msg"
  "msg/PlanProfile.msg"
  "msg/PlannerStats.msg"
  "msg/PlannerTiming.msg"
  "msg/RobotState.msg"
  "msg/TrackingErrors.msg"
  DEPENDENCIES std_msgs
)

ament_export_dependencies(rosidl_default_runtime)
ament_package()
