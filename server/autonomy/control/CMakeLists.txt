add_library(youbot_autonomy_control
  holonomic_path_follower.cc
  safety_layer.cc
  velocity_limits.cc)
target_link_libraries(youbot_autonomy_control PUBLIC youbot_robot_io nlohmann_json::nlohmann_json)
