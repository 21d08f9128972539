# youbot_autonomy_manipulation: arm kinematics, arm motions, grasp and placement planning.
# Pure functions on plain data; no simulator.
add_library(youbot_autonomy_manipulation
  arm_kinematics.cc
  arm_motion.cc
  arm_sequence.cc
  grasp_planner.cc
  nudge_planner.cc
  table_docking.cc)
target_include_directories(youbot_autonomy_manipulation PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(youbot_autonomy_manipulation
  PUBLIC youbot_robot_io youbot_perception Eigen3::Eigen nlohmann_json::nlohmann_json)
