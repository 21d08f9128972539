# Unit tests of sim/: scenario loading, the house generator, occupancy truth, the World.
include(GoogleTest)

add_executable(sim_scenario_test scenario_test.cc generator_test.cc)
target_link_libraries(sim_scenario_test PRIVATE youbot_sim nlohmann_json::nlohmann_json GTest::gtest_main)
target_compile_definitions(sim_scenario_test PRIVATE YOUBOT_SIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}/sim")
gtest_discover_tests(sim_scenario_test DISCOVERY_TIMEOUT 60)

add_executable(sim_world_test world_test.cc)
target_link_libraries(sim_world_test PRIVATE youbot_sim GTest::gtest_main)
gtest_discover_tests(sim_world_test DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
