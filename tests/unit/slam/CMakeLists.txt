include(GoogleTest)
add_executable(slam_unit_tests
  carmen_test.cc
  grid_test.cc
  loop_closure_gate_test.cc
  optimization_test.cc
  range_data_test.cc
  scan_matcher_test.cc
  slam_test.cc
)
target_include_directories(slam_unit_tests PRIVATE ${PROJECT_SOURCE_DIR})
# The real logs live beside the repository, in ../shared/datasets.
get_filename_component(YOUBOT_SLAM_DATASETS_DIR "${PROJECT_SOURCE_DIR}/../shared/datasets" ABSOLUTE)
target_compile_definitions(slam_unit_tests PRIVATE YOUBOT_SLAM_DATASETS_DIR="${YOUBOT_SLAM_DATASETS_DIR}")
target_link_libraries(slam_unit_tests PRIVATE youbot_slam_carmen GTest::gtest GTest::gtest_main)
gtest_discover_tests(slam_unit_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "unit;slam" TIMEOUT 120)
