# server/: the autonomy stack, the gRPC API, the mission runner and the dashboard gateway.
add_subdirectory(autonomy)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/app/CMakeLists.txt)
  add_subdirectory(app)
endif()
