# Unit tests of server/autonomy on synthetic data (no simulator).
set(autonomy_tests
  explore_behavior_test
  exploration_e2e_test)
foreach(test ${autonomy_tests})
  add_executable(${test} ${test}.cc)
  target_link_libraries(${test} PRIVATE youbot_autonomy youbot_autonomy_missions GTest::gtest_main)
  gtest_discover_tests(${test} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900)
endforeach()
