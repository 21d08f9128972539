# sim/: MuJoCo world, youBot model, sensors with noise, scenarios, ground truth.

# Debian's mujoco config lists include folders of optional packages (e.g. libqhull_r) that
# need not be installed; CMake refuses imported targets with missing include paths.
get_target_property(_mujoco_includes mujoco::mujoco INTERFACE_INCLUDE_DIRECTORIES)
if(_mujoco_includes)
  set(_mujoco_existing)
  foreach(_dir IN LISTS _mujoco_includes)
    if(EXISTS "${_dir}")
      list(APPEND _mujoco_existing "${_dir}")
    endif()
  endforeach()
  set_target_properties(mujoco::mujoco PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${_mujoco_existing}")
endif()

add_library(youbot_sim
  scenario/scenario.cc
  scenario/generator.cc
  world/world.cc
  world/ray_caster.cc
  world/occupancy_truth.cc
  sim_robot_io.cc)
target_include_directories(youbot_sim PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(youbot_sim
  PUBLIC youbot_robot_io Eigen3::Eigen mujoco::mujoco
  PRIVATE nlohmann_json::nlohmann_json)
target_compile_definitions(youbot_sim PRIVATE
  YOUBOT_SIM_MODELS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/models"
  YOUBOT_SIM_SCENARIOS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/scenarios")

add_executable(youbot-house tools/house_main.cc)
target_link_libraries(youbot-house PRIVATE youbot_sim)
