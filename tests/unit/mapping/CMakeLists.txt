# Unit tests of server/autonomy/mapping on synthetic scans and grids.
include(GoogleTest)
add_executable(youbot_mapping_tests mapping_test.cc)
target_include_directories(youbot_mapping_tests PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(youbot_mapping_tests PRIVATE youbot_autonomy_mapping GTest::gtest_main)
gtest_discover_tests(youbot_mapping_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "unit;mapping")
