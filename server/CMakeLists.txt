# server/: the autonomy stack, the gRPC API, the mission runner and the dashboard gateway.
foreach(dir autonomy runtime missions api dashboard app)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
