# youbot_bench: `make bench`. Not a test: it prints figures beside same-run baselines.
add_executable(youbot_bench bench_main.cc sim_speed_bench.cc)
target_include_directories(youbot_bench PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(youbot_bench PRIVATE YOUBOT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(youbot_bench PRIVATE youbot_sim)

# Suite "slam" (slam_bench.cc): CARMEN logs and the facade without continuous GPS.
target_sources(youbot_bench PRIVATE slam_bench.cc)
target_link_libraries(youbot_bench PRIVATE youbot_autonomy youbot_autonomy_localization youbot_slam_carmen)

# Suite "tables" (tables_bench.cc): IdentifyTables after a full exploration, scored
# against the scenario's tables.
target_sources(youbot_bench PRIVATE tables_bench.cc)
target_link_libraries(youbot_bench PRIVATE youbot_autonomy youbot_perception)

# Suite "api" (api_bench.cc): the in-process server under the tests/load load generator.
target_sources(youbot_bench PRIVATE api_bench.cc)
target_link_libraries(youbot_bench PRIVATE youbot_server_app youbot_load_gen)

# Suite "dashboard" (dashboard_bench.cc): the in-process server with WebSocket viewers.
target_sources(youbot_bench PRIVATE dashboard_bench.cc)
target_link_libraries(youbot_bench PRIVATE youbot_server_app)

# Suite "explore" (explore_bench.cc): Explore in the MuJoCo world on the default house and
# generated houses, beside the nearest-frontier and report-strategy baselines.
target_sources(youbot_bench PRIVATE explore_bench.cc)
target_link_libraries(youbot_bench PRIVATE youbot_autonomy)

# Suite "transfer" (transfer_bench.cc): the full chain (explore, identify, transfer from the
# easy table) in the MuJoCo world, scored against the simulator's ground truth.
target_sources(youbot_bench PRIVATE transfer_bench.cc)
target_link_libraries(youbot_bench PRIVATE youbot_autonomy)

# youbot_bench_viewers (dashboard_viewers.cc): the dashboard suite's WebSocket viewers in a
# process of their own at nice 19, so the suite measures the server's cost, not theirs.
add_executable(youbot_bench_viewers dashboard_viewers.cc)
target_include_directories(youbot_bench_viewers PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(youbot_bench_viewers PRIVATE youbot_proto Boost::boost Threads::Threads)
add_dependencies(youbot_bench youbot_bench_viewers)
target_compile_definitions(youbot_bench PRIVATE
  YOUBOT_BENCH_VIEWERS="$<TARGET_FILE:youbot_bench_viewers>")
