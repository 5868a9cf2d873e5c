cmake_minimum_required(VERSION 3.8)
project(rl_nav_msgs)

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(builtin_interfaces REQUIRED)
find_package(geometry_msgs REQUIRED)
find_package(std_msgs REQUIRED)
find_package(action_msgs REQUIRED)

rosidl_generate_interfaces(${PROJECT_NAME}
  "msg/Contact.msg"
  "msg/EpisodeResult.msg"
  "msg/PolicyWeights.msg"
  "msg/Tensor.msg"
  "msg/TrainingStats.msg"
  "msg/Transition.msg"
  "msg/TransitionBatch.msg"
  "srv/ResetEpisode.srv"
  "action/NavigateToGoal.action"
  DEPENDENCIES builtin_interfaces geometry_msgs std_msgs action_msgs
)

ament_export_dependencies(rosidl_default_runtime)
ament_package()
