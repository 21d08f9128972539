# youbot_server_dashboard: the Beast HTTP + WebSocket gateway for the browser dashboard
# (HTTPS/WSS through OpenSSL, Debian libssl-dev, when the server has a certificate).
find_package(OpenSSL REQUIRED)
add_library(youbot_server_dashboard STATIC
  dashboard.cc
  commands.cc
  static_files.cc
  map_tiles.cc
  history.cc)
target_include_directories(youbot_server_dashboard PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(youbot_server_dashboard PUBLIC youbot_server_runtime youbot_server_missions
  youbot_proto Boost::boost OpenSSL::SSL OpenSSL::Crypto nlohmann_json::nlohmann_json Threads::Threads)
