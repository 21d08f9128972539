# Unit tests of server/autonomy/manipulation: kinematics, motions, grasp and placement
# planning on synthetic data; the FK check against the MJCF model loads it in MuJoCo.
include(GoogleTest)
if(NOT TARGET youbot_autonomy_manipulation)
  return()
endif()
add_executable(youbot_manipulation_tests
  arm_kinematics_test.cc
  arm_motion_test.cc
  grasp_planner_test.cc
  manipulation_json_test.cc
  arm_sequence_test.cc
  table_docking_test.cc)
target_link_libraries(youbot_manipulation_tests PRIVATE youbot_autonomy_manipulation GTest::gtest_main)
gtest_discover_tests(youbot_manipulation_tests DISCOVERY_TIMEOUT 60)

add_executable(youbot_arm_model_test arm_model_test.cc)
target_link_libraries(youbot_arm_model_test PRIVATE youbot_autonomy_manipulation mujoco::mujoco GTest::gtest_main)
target_compile_definitions(youbot_arm_model_test PRIVATE YOUBOT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(youbot_arm_model_test DISCOVERY_TIMEOUT 60)

# Nudge planning (an out-of-reach object slid outwards) on synthetic tables and objects.
add_executable(youbot_nudge_planner_test nudge_planner_test.cc push_planner_test.cc)
target_link_libraries(youbot_nudge_planner_test PRIVATE youbot_autonomy_manipulation GTest::gtest_main)
gtest_discover_tests(youbot_nudge_planner_test DISCOVERY_TIMEOUT 60)
