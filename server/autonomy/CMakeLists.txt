# server/autonomy: sees only RobotIO. No MuJoCo headers here.
add_library(youbot_robot_io INTERFACE)
target_include_directories(youbot_robot_io INTERFACE ${PROJECT_SOURCE_DIR})
target_link_libraries(youbot_robot_io INTERFACE Eigen3::Eigen)

foreach(module mapping localization slam exploration planning control perception manipulation missions)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()

# The facade the server codes against (autonomy.h).
add_library(youbot_autonomy autonomy.cc)
target_link_libraries(youbot_autonomy PUBLIC youbot_robot_io
  PRIVATE youbot_autonomy_localization youbot_autonomy_mapping youbot_autonomy_missions)
