# youbot_server_runtime: the sim thread (SimRunner), the snapshot Hub, proto conversion
# and the token check shared by the gRPC API and the dashboard.
add_library(youbot_server_runtime STATIC
  hub.cc
  proto_convert.cc
  sim_runner.cc)
target_include_directories(youbot_server_runtime PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(youbot_server_runtime PUBLIC
  youbot_server_missions youbot_sim youbot_proto youbot_robot_io Eigen3::Eigen Threads::Threads)
