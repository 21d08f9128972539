// youbot_bench: prints every benchmark table. `--quick` shortens the runs,
// `--suite NAME` runs one suite.
#include <cstdio>
#include <cstring>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "tests/bench/suites.h"

int main(int argc, char** argv) {
  youbot::bench::BenchOptions options;
  options.source_dir = YOUBOT_SOURCE_DIR;
  options.default_house = options.source_dir + "/sim/scenarios/default_house.json";
  std::string only;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--quick") == 0) {
      options.quick = true;
    } else if (std::strcmp(argv[i], "--suite") == 0 && i + 1 < argc) {
      only = argv[++i];
    } else {
      std::fprintf(stderr, "usage: youbot_bench [--quick] [--suite NAME]\n");
      return 2;
    }
  }
  const std::vector<std::pair<std::string, std::function<bool(const youbot::bench::BenchOptions&)>>>
      suites = {{"sim", youbot::bench::RunSimSpeed}, {"api", youbot::bench::RunApi}, {"slam", youbot::bench::RunSlam}, {"tables", youbot::bench::RunTables}, {"dashboard", youbot::bench::RunDashboard}, {"explore", youbot::bench::RunExplore}, {"transfer", youbot::bench::RunTransfer}};
  bool ok = true;
  for (const auto& [name, run] : suites) {
    if (!only.empty() && only != name) continue;
    ok = run(options) && ok;
  }
  return ok ? 0 : 1;
}
