// Suite "slam": the robot's 2D SLAM on real logs and in the facade.
//   - CARMEN intel and aces (Kuemmerle et al. 2009 relations), full ranges and ranges
//     clipped to 5 m: mean relation errors beside the logs' own odometry, time per scan
//     (wall and thread CPU). Without --quick these are the whole logs, four offline runs
//     of minutes each (see server/autonomy/slam/README.md); --quick takes 1500 scans.
//     Published anchors (mean translational error, intel / aces): graph mapping
//     0.031 / 0.044 m, Cartographer about 0.023 / 0.038 m.
//   - The facade exploring a synthetic house on slipping wheels in modes NONE and
//     GPS_PERIODIC: ATE beside dead reckoning alone, compute per tick for navigation
//     ticks and for ticks that optimise the pose graph, and the real-time factor.
// The logs are read from ../shared/datasets beside the source tree; rows are skipped
// when they are absent.
#include <chrono>
#include <cstdio>
#include <fstream>
#include <string>

#include "server/autonomy/slam/carmen_log.h"
#include "server/autonomy/slam/carmen_runner.h"
#include "server/autonomy/slam/relation_metrics.h"
#include "tests/bench/bench_table.h"
#include "tests/bench/suites.h"
#include "tests/unit/localization/slam_exploration.h"

namespace youbot::bench {
namespace {

using Clock = std::chrono::steady_clock;

bool Exists(const std::string& path) { return static_cast<bool>(std::ifstream(path)); }

bool RunCarmen(const std::string& datasets, const std::string& name, bool quick, BenchTable* table) {
  const std::string log_path = datasets + "/" + name + ".clf.bz2";
  const std::string relations_path = datasets + "/" + name + ".relations";
  if (!Exists(log_path) || !Exists(relations_path)) {
    std::printf("slam bench: %s not found under %s, skipped\n", name.c_str(), datasets.c_str());
    return true;
  }
  std::string error;
  const auto log = autonomy::slam::ReadCarmenLog(log_path, quick ? 1500 : 0, &error);
  const auto relations = autonomy::slam::ReadRelations(relations_path, &error);
  if (!log || !relations) {
    std::fprintf(stderr, "slam bench: %s\n", error.c_str());
    return false;
  }
  for (const double clip : {0.0, 5.0}) {
    autonomy::slam::CarmenRunOptions options;
    options.max_range = clip;
    options.slam = autonomy::slam::DefaultCarmenSlamOptions(clip);
    const autonomy::slam::CarmenRunResult run = autonomy::slam::RunSlamOnCarmenLog(*log, options);
    const auto slam = autonomy::slam::EvaluateRelations(run.slam, *relations);
    const auto odometry = autonomy::slam::EvaluateRelations(run.odometry, *relations);
    const std::string label = name + (clip > 0.0 ? " clipped to 5 m" : " full range") + " (" +
                              std::to_string(slam.num_evaluated) + " relations, " +
                              std::to_string(log->scans.size()) + " scans)";
    table->Add(label + ": translation error mean", slam.translation_mean, "m", "log odometry", odometry.translation_mean);
    table->Add(label + ": translation error std", slam.translation_std, "m", "log odometry", odometry.translation_std);
    table->Add(label + ": rotation error mean", slam.rotation_mean_deg, "deg", "log odometry", odometry.rotation_mean_deg);
    table->Add(label + ": time per scan mean", run.total_seconds * 1e3 / log->scans.size(), "ms");
    table->Add(label + ": time per scan p99", Quantile(run.scan_ms, 0.99), "ms");
    table->Add(label + ": thread CPU per scan mean", run.total_cpu_seconds * 1e3 / log->scans.size(), "ms");
    table->Add(label + ": thread CPU per scan p99", Quantile(run.scan_cpu_ms, 0.99), "ms");
    table->Add(label + ": wall time of the run", run.total_seconds, "s");
    table->Add(label + ": loop closures", run.statistics.num_loop_closures, "");
  }
  return true;
}

}  // namespace

bool RunSlam(const BenchOptions& options) {
  bool ok = true;
  BenchTable carmen("SLAM on CARMEN logs (anchors, mean translational error intel/aces: graph mapping "
                    "0.031/0.044 m, Cartographer ~0.023/0.038 m)");
  const std::string datasets = options.source_dir + "/../shared/datasets";
  ok = RunCarmen(datasets, "intel", options.quick, &carmen) && ok;
  ok = RunCarmen(datasets, "aces", options.quick, &carmen) && ok;
  carmen.Print();

  using autonomy::LocalizationMode;
  const autonomy::testing::WorldLayout house = autonomy::testing::MakeHouse(10.0, 8.0, 3, 2, 1);
  BenchTable facade("SLAM in the facade (synthetic 10 x 8 m house, explore, slipping wheels)");
  for (const auto& [mode, name] : {std::pair{LocalizationMode::kNone, "NONE"},
                                   std::pair{LocalizationMode::kGpsPeriodic, "GPS_PERIODIC"}}) {
    const auto start = Clock::now();
    const auto r = autonomy::testing::RunSlamExploration(house, mode, "", options.quick ? 60.0 : 400.0);
    const double wall = std::chrono::duration<double>(Clock::now() - start).count();
    const std::string m = name;
    facade.Add(m + ": ATE RMSE", r.ate_rmse, "m", "dead reckoning alone", r.odometry_rmse);
    facade.Add(m + ": ATE max", r.ate_max, "m");
    facade.Add(m + ": final heading error", r.heading_error_deg, "deg");
    facade.Add(m + ": coverage", r.coverage, "");
    facade.Add(m + ": tick p50, navigation", Quantile(r.navigation_ms, 0.5), "ms");
    facade.Add(m + ": tick p99, navigation", Quantile(r.navigation_ms, 0.99), "ms");
    facade.Add(m + ": tick max, navigation", Quantile(r.navigation_ms, 1.0), "ms");
    facade.Add(m + ": tick p50, optimisation", Quantile(r.optimization_ms, 0.5), "ms");
    facade.Add(m + ": tick p99, optimisation", Quantile(r.optimization_ms, 0.99), "ms");
    facade.Add(m + ": tick max, optimisation", Quantile(r.optimization_ms, 1.0), "ms");
    facade.Add(m + ": tick p50, navigation, thread CPU", Quantile(r.navigation_cpu_ms, 0.5), "ms");
    facade.Add(m + ": tick p99, navigation, thread CPU", Quantile(r.navigation_cpu_ms, 0.99), "ms");
    facade.Add(m + ": tick p99, optimisation, thread CPU", Quantile(r.optimization_cpu_ms, 0.99), "ms");
    facade.Add(m + ": real-time factor (autonomy + synthetic world)", wall > 0.0 ? r.time / wall : 0.0, "x");
  }
  facade.Print();
  return ok;
}

}  // namespace youbot::bench
