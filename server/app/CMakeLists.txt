# youbot-server: the server binary; youbot_server_app: the same server as a library for
# in-process tests.
add_library(youbot_server_app STATIC server_app.cc flags.cc)
target_include_directories(youbot_server_app PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(youbot_server_app PUBLIC youbot_server_api youbot_server_dashboard
  youbot_server_runtime youbot_sim)

add_executable(youbot-server main.cc)
target_link_libraries(youbot-server PRIVATE youbot_server_app)
# Defaults point into the source tree; flags override them.
target_compile_definitions(youbot-server PRIVATE
  YOUBOT_DEFAULT_SCENARIO="${PROJECT_SOURCE_DIR}/sim/scenarios/default_house.json"
  YOUBOT_WEB_ROOT="${PROJECT_SOURCE_DIR}/web"
  YOUBOT_PROTO_ROOT="${PROJECT_SOURCE_DIR}/proto")
