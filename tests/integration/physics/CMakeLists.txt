# Physics proof for the youBot model: friction-only grasps of a cube and a cylinder.
add_executable(grasp_physics_test grasp_physics_test.cc)
target_link_libraries(grasp_physics_test PRIVATE mujoco::mujoco GTest::gtest_main Eigen3::Eigen)
target_compile_definitions(grasp_physics_test PRIVATE YOUBOT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
include(GoogleTest)
gtest_discover_tests(grasp_physics_test PROPERTIES LABELS "integration;physics" TIMEOUT 300)

# The manipulation planner (grasp, carry, place) run through the arm servos in physics.
if(TARGET youbot_autonomy_manipulation)
  add_executable(manipulation_physics_test manipulation_physics_test.cc)
  target_link_libraries(manipulation_physics_test PRIVATE youbot_autonomy_manipulation mujoco::mujoco GTest::gtest_main)
  target_compile_definitions(manipulation_physics_test PRIVATE YOUBOT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(manipulation_physics_test PROPERTIES LABELS "integration;physics" TIMEOUT 300)
endif()

# Pick and place through RobotIO (SimRobotIO) in the default house.
if(TARGET youbot_autonomy_manipulation AND TARGET youbot_sim)
  add_executable(arm_sequence_physics_test arm_sequence_physics_test.cc)
  target_link_libraries(arm_sequence_physics_test PRIVATE youbot_autonomy_manipulation youbot_sim GTest::gtest_main)
  gtest_discover_tests(arm_sequence_physics_test PROPERTIES LABELS "integration;physics" TIMEOUT 300)
endif()

# Nudge an out-of-reach object outwards, then pick it, through RobotIO in the default house.
if(TARGET youbot_autonomy_manipulation AND TARGET youbot_sim)
  add_executable(nudge_physics_test nudge_physics_test.cc)
  target_link_libraries(nudge_physics_test PRIVATE youbot_autonomy_manipulation youbot_sim GTest::gtest_main)
  gtest_discover_tests(nudge_physics_test PROPERTIES LABELS "integration;physics" TIMEOUT 300)
endif()

# TransferObjects end to end: explore, identify, then the transfer behaviour in the default house.
if(TARGET youbot_autonomy AND TARGET youbot_sim)
  add_executable(transfer_behavior_physics_test transfer_behavior_physics_test.cc)
  target_link_libraries(transfer_behavior_physics_test PRIVATE youbot_autonomy youbot_sim GTest::gtest_main)
  gtest_discover_tests(transfer_behavior_physics_test PROPERTIES LABELS "integration;physics" TIMEOUT 1800)
endif()

# The default house's hard table: per object what the planner can do, and runs of it.
if(TARGET youbot_autonomy_manipulation AND TARGET youbot_sim)
  add_executable(hard_table_physics_test hard_table_physics_test.cc)
  target_link_libraries(hard_table_physics_test PRIVATE youbot_autonomy_manipulation youbot_sim GTest::gtest_main)
  gtest_discover_tests(hard_table_physics_test PROPERTIES LABELS "integration;physics" TIMEOUT 300)
endif()

# The nudge on the easy tables of generated houses.
if(TARGET youbot_autonomy_manipulation AND TARGET youbot_sim)
  add_executable(nudge_generated_houses_test nudge_generated_houses_test.cc)
  target_link_libraries(nudge_generated_houses_test PRIVATE youbot_autonomy_manipulation youbot_sim GTest::gtest_main)
  gtest_discover_tests(nudge_generated_houses_test PROPERTIES LABELS "integration;physics" TIMEOUT 600)
endif()
