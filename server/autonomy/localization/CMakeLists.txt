add_library(youbot_autonomy_localization
  localizer.cc
  mecanum_odometry.cc
  slam_localizer.cc)
target_link_libraries(youbot_autonomy_localization PUBLIC youbot_robot_io nlohmann_json::nlohmann_json
  youbot_autonomy_mapping youbot_slam)
