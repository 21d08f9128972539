# The server in-process (SimRunner + gRPC + dashboard on ephemeral ports, speed 0),
# against the real sim and autonomy: every RPC and its status codes, and the WebSocket.
include(GoogleTest)
add_executable(youbot_server_integration_tests
  test_server.cc
  grpc_api_test.cc
  missions_test.cc
  map_test.cc
  dashboard_test.cc
  flags_test.cc
  ground_truth_test.cc)
target_link_libraries(youbot_server_integration_tests PRIVATE
  youbot_server_app youbot_sim GTest::gtest GTest::gtest_main ${OpenCV_LIBS})
target_include_directories(youbot_server_integration_tests PRIVATE ${OpenCV_INCLUDE_DIRS})
target_compile_definitions(youbot_server_integration_tests PRIVATE
  YOUBOT_TEST_SCENARIO="${PROJECT_SOURCE_DIR}/sim/scenarios/default_house.json"
  YOUBOT_TEST_WEB_ROOT="${PROJECT_SOURCE_DIR}/web"
  YOUBOT_TEST_PROTO_ROOT="${PROJECT_SOURCE_DIR}/proto")
gtest_discover_tests(youbot_server_integration_tests
  PROPERTIES TIMEOUT 300 LABELS integration
  DISCOVERY_TIMEOUT 60)

# IdentifyTables on the default house (explore, identify, score against ground truth).
add_executable(youbot_identify_tables_integration_test test_server.cc identify_tables_test.cc)
target_link_libraries(youbot_identify_tables_integration_test PRIVATE
  youbot_server_app youbot_sim GTest::gtest GTest::gtest_main)
target_compile_definitions(youbot_identify_tables_integration_test PRIVATE
  YOUBOT_TEST_SCENARIO="${PROJECT_SOURCE_DIR}/sim/scenarios/default_house.json"
  YOUBOT_TEST_WEB_ROOT="${PROJECT_SOURCE_DIR}/web"
  YOUBOT_TEST_PROTO_ROOT="${PROJECT_SOURCE_DIR}/proto")
gtest_discover_tests(youbot_identify_tables_integration_test
  PROPERTIES TIMEOUT 900 LABELS integration
  DISCOVERY_TIMEOUT 60)

# TransferObjects on the default house (explore, identify, transfer from the easy table,
# score against ground truth).
add_executable(youbot_transfer_objects_integration_test test_server.cc transfer_objects_test.cc)
target_link_libraries(youbot_transfer_objects_integration_test PRIVATE
  youbot_server_app youbot_sim GTest::gtest GTest::gtest_main)
target_compile_definitions(youbot_transfer_objects_integration_test PRIVATE
  YOUBOT_TEST_SCENARIO="${PROJECT_SOURCE_DIR}/sim/scenarios/default_house.json"
  YOUBOT_TEST_WEB_ROOT="${PROJECT_SOURCE_DIR}/web"
  YOUBOT_TEST_PROTO_ROOT="${PROJECT_SOURCE_DIR}/proto")
gtest_discover_tests(youbot_transfer_objects_integration_test
  PROPERTIES TIMEOUT 1800 LABELS integration
  DISCOVERY_TIMEOUT 60)

# E-stop mid-grasp on the default house (full-chain transfer, e-stop while grasping, checks
# on the base, arm, gripper, ground truth and the latch, then a new transfer after release).
add_executable(youbot_estop_integration_test test_server.cc estop_test.cc)
target_link_libraries(youbot_estop_integration_test PRIVATE
  youbot_server_app youbot_sim GTest::gtest GTest::gtest_main)
target_compile_definitions(youbot_estop_integration_test PRIVATE
  YOUBOT_TEST_SCENARIO="${PROJECT_SOURCE_DIR}/sim/scenarios/default_house.json"
  YOUBOT_TEST_WEB_ROOT="${PROJECT_SOURCE_DIR}/web"
  YOUBOT_TEST_PROTO_ROOT="${PROJECT_SOURCE_DIR}/proto")
gtest_discover_tests(youbot_estop_integration_test
  PROPERTIES TIMEOUT 1800 LABELS integration
  DISCOVERY_TIMEOUT 60)
