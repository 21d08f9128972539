// The benchmark suites of `make bench`. Each prints its own table and returns false on failure.
#ifndef YOUBOT_TESTS_BENCH_SUITES_H_
#define YOUBOT_TESTS_BENCH_SUITES_H_

#include <string>

namespace youbot::bench {

struct BenchOptions {
  std::string source_dir;    // the repository root
  std::string default_house; // sim/scenarios/default_house.json
  bool quick = false;        // shorter runs, for smoke-testing the bench itself
};

bool RunSimSpeed(const BenchOptions& options);
bool RunDashboard(const BenchOptions& options);  // dashboard_bench.cc: WebSocket viewers
bool RunApi(const BenchOptions& options);  // api_bench.cc: gRPC callers, StreamMap, RTF under load
bool RunSlam(const BenchOptions& options);  // slam_bench.cc: CARMEN logs, facade ATE and tick cost
bool RunTables(const BenchOptions& options);  // tables_bench.cc: IdentifyTables after exploring
bool RunExplore(const BenchOptions& options);  // explore_bench.cc: Explore beside two baselines
bool RunTransfer(const BenchOptions& options);  // transfer_bench.cc: explore, identify, transfer

}  // namespace youbot::bench

#endif  // YOUBOT_TESTS_BENCH_SUITES_H_
