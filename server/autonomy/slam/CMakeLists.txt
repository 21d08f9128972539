# youbot_slam: 2D SLAM (local scan-to-submap matching, loop closure by branch and bound,
# sparse pose-graph optimisation). Sees only RobotIO types; no MuJoCo here.
add_library(youbot_slam
  constraint_builder_2d.cc
  correlative_scan_matcher_2d.cc
  fast_correlative_scan_matcher_2d.cc
  gauss_newton_scan_matcher_2d.cc
  local_trajectory_builder_2d.cc
  loop_closure_gate_2d.cc
  map_renderer_2d.cc
  motion_filter.cc
  optimization_problem_2d.cc
  pose_extrapolator_2d.cc
  pose_graph_2d.cc
  precomputation_grid_2d.cc
  probability_grid.cc
  probability_values.cc
  range_data.cc
  range_data_inserter_2d.cc
  real_time_correlative_scan_matcher_2d.cc
  slam_2d.cc
  slam_options.cc
  submap_2d.cc
)
target_link_libraries(youbot_slam PUBLIC youbot_robot_io Eigen3::Eigen nlohmann_json::nlohmann_json)

# Offline evaluation on CARMEN logs (Kuemmerle et al. 2009 relations).
add_library(youbot_slam_carmen
  carmen_log.cc
  carmen_runner.cc
  relation_metrics.cc
)
target_link_libraries(youbot_slam_carmen PUBLIC youbot_slam)

add_executable(carmen_slam tools/carmen_slam.cc)
target_link_libraries(carmen_slam PRIVATE youbot_slam_carmen)
