# youbot_server_api: the gRPC services, health, reflection and map export.
add_library(youbot_server_api STATIC
  grpc_server.cc
  simulation_service.cc
  robot_service.cc
  mission_service.cc
  map_service.cc
  map_export.cc)
target_include_directories(youbot_server_api PUBLIC ${PROJECT_SOURCE_DIR} ${OpenCV_INCLUDE_DIRS})
target_link_libraries(youbot_server_api PUBLIC youbot_server_runtime youbot_server_missions
  youbot_proto gRPC::grpc++ gRPC::grpc++_reflection ${OpenCV_LIBS})
