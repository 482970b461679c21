# A ROS 2 interface package (colcon build inside a ROS 2 workspace; not part of drcmpc's build).
# The messages are idl/drcmpc.idl's structs field for field: ROS 2 names the DDS type of
# drcmpc_msgs/msg/X "drcmpc_msgs::msg::dds_::X_", the name drcmpc-service uses.
cmake_minimum_required(VERSION 3.8)
project(drcmpc_msgs)

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)

rosidl_generate_interfaces(${PROJECT_NAME}
  msg/State.msg
  msg/Control.msg
  msg/Point.msg
  msg/Obstacle.msg
  msg/PlanRequest.msg
  msg/ObstaclePrediction.msg
  msg/PlanAttempt.msg
  msg/StepSupport.msg
  msg/Float64Sequence.msg
  msg/PlanResponse.msg
  msg/ModelEvent.msg
)

ament_package()
