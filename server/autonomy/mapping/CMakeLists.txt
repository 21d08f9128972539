add_library(youbot_autonomy_mapping
  costmap.cc
  mapper.cc
  occupancy_grid.cc
  scan_inserter.cc)
target_link_libraries(youbot_autonomy_mapping PUBLIC youbot_robot_io nlohmann_json::nlohmann_json)
