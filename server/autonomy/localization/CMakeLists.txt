add_library(youbot_autonomy_localization
  localizer.cc
  mecanum_odometry.cc)
target_link_libraries(youbot_autonomy_localization PUBLIC youbot_robot_io nlohmann_json::nlohmann_json)
