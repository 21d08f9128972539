add_library(youbot_autonomy_planning
  grid_search.cc
  path_checker.cc
  theta_star_planner.cc
  visibility_graph_planner.cc)
target_link_libraries(youbot_autonomy_planning PUBLIC youbot_autonomy_mapping)
