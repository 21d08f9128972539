// carmen_slam: offline 2D SLAM on a CARMEN log with the robot's own SLAM code, scored
// by the relation metric of Kuemmerle et al. 2009 against a relations file.
//
//   carmen_slam --log intel.clf.bz2 --relations intel.relations [--max-range 5]
//               [--scans N] [--options slam.json] [--no-odometry] [--no-loop-closure]
//               [--trajectory out.txt] [--map out.pgm] [--json out.json | --json -]
//               [--closures out.txt] [--progress N]
//
// Prints the relation errors of SLAM and of the log's odometry (dead reckoning), the
// time per scan and the optimisation times.
#include <algorithm>
#include <cmath>
#include <numbers>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "server/autonomy/slam/carmen_log.h"
#include "server/autonomy/slam/carmen_runner.h"
#include "server/autonomy/slam/map_renderer_2d.h"
#include "server/autonomy/slam/relation_metrics.h"
#include "server/autonomy/slam/slam_options.h"

namespace {

using namespace youbot::autonomy::slam;

void Usage() {
  std::fprintf(stderr,
               "usage: carmen_slam --log FILE[.bz2] [--relations FILE] [--max-range M] [--scans N]\n"
               "                   [--sensor-range-max M] [--options FILE.json] [--no-odometry]\n"
               "                   [--no-loop-closure] [--trajectory FILE] [--map FILE.pgm]\n"
               "                   [--json FILE|-] [--closures FILE] [--progress N]\n"
               "                   [--print-options]\n");
}

double Percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(q * (v.size() - 1) + 0.5))];
}

double Mean(const std::vector<double>& v) {
  double s = 0.0;
  for (double x : v) s += x;
  return v.empty() ? 0.0 : s / v.size();
}

nlohmann::json MetricsJson(const RelationMetrics& m) {
  return {{"relations", m.num_relations},         {"evaluated", m.num_evaluated},
          {"translation_mean_m", m.translation_mean}, {"translation_std_m", m.translation_std},
          {"translation_max_m", m.translation_max},   {"rotation_mean_deg", m.rotation_mean_deg},
          {"rotation_std_deg", m.rotation_std_deg},   {"rotation_max_deg", m.rotation_max_deg}};
}

bool WritePgm(const OccupancyGrid2D& map, const std::string& path) {
  std::ofstream out(path, std::ios::binary);
  if (!out) return false;
  out << "P5\n" << map.width << " " << map.height << "\n255\n";
  for (int y = map.height - 1; y >= 0; --y) {
    for (int x = 0; x < map.width; ++x) {
      const int8_t c = map.cells[static_cast<size_t>(y) * map.width + x];
      const unsigned char v = c < 0 ? 205 : static_cast<unsigned char>(255 - c * 255 / 100);
      out.put(static_cast<char>(v));
    }
  }
  return static_cast<bool>(out);
}

}  // namespace

int main(int argc, char** argv) {
  std::string log_path, relations_path, options_path, trajectory_path, map_path, json_path, closures_path;
  CarmenRunOptions run;
  bool no_loop_closure = false;
  bool print_options = false;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "carmen_slam: %s needs a value\n", arg.c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    if (arg == "--log") log_path = next();
    else if (arg == "--relations") relations_path = next();
    else if (arg == "--max-range") run.max_range = std::atof(next().c_str());
    else if (arg == "--sensor-range-max") run.sensor_range_max = std::atof(next().c_str());
    else if (arg == "--scans") run.max_scans = static_cast<size_t>(std::atol(next().c_str()));
    else if (arg == "--options") options_path = next();
    else if (arg == "--no-odometry") run.use_odometry = false;
    else if (arg == "--no-loop-closure") no_loop_closure = true;
    else if (arg == "--trajectory") trajectory_path = next();
    else if (arg == "--map") map_path = next();
    else if (arg == "--closures") closures_path = next();
    else if (arg == "--progress") run.progress_every = static_cast<size_t>(std::atol(next().c_str()));
    else if (arg == "--json") json_path = next();
    else if (arg == "--print-options") print_options = true;
    else {
      Usage();
      return 2;
    }
  }
  run.slam = DefaultCarmenSlamOptions(run.max_range);
  try {
    if (!options_path.empty()) run.slam = LoadSlamOptionsFile(options_path, run.slam);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "carmen_slam: %s\n", e.what());
    return 2;
  }
  if (no_loop_closure) run.slam.pose_graph.loop_closure_enabled = false;
  if (print_options) {
    std::cout << SlamOptionsToJson(run.slam).dump(2) << "\n";
    if (log_path.empty()) return 0;
  }
  if (log_path.empty()) {
    Usage();
    return 2;
  }
  std::string error;
  const auto log = ReadCarmenLog(log_path, run.max_scans, &error);
  if (!log) {
    std::fprintf(stderr, "carmen_slam: %s\n", error.c_str());
    return 1;
  }
  std::vector<Relation> relations;
  if (!relations_path.empty()) {
    auto loaded = ReadRelations(relations_path, &error);
    if (!loaded) {
      std::fprintf(stderr, "carmen_slam: %s\n", error.c_str());
      return 1;
    }
    relations = std::move(*loaded);
  }

  run.render_map = !map_path.empty();
  const CarmenRunResult result = RunSlamOnCarmenLog(*log, run);
  const RelationMetrics slam_metrics = EvaluateRelations(result.slam, relations);
  const RelationMetrics odom_metrics = EvaluateRelations(result.odometry, relations);

  const PoseGraphStatistics& s = result.statistics;
  std::printf("log %s: %zu scans, max range %s\n", log_path.c_str(), log->scans.size(),
              run.max_range > 0 ? (std::to_string(run.max_range) + " m").c_str() : "full");
  std::printf("nodes %d, submaps %d, loop closures %d of %d searches, optimisations %d\n", s.num_nodes,
              s.num_submaps, s.num_loop_closures, s.num_searches, s.num_optimizations);
  std::printf("time per scan: mean %.3f ms, p50 %.3f, p99 %.3f, max %.3f; total %.1f s\n", Mean(result.scan_ms),
              Percentile(result.scan_ms, 0.5), Percentile(result.scan_ms, 0.99), Percentile(result.scan_ms, 1.0),
              result.total_seconds);
  std::printf("thread CPU per scan: mean %.3f ms, p50 %.3f, p99 %.3f, max %.3f; total %.1f s\n",
              Mean(result.scan_cpu_ms), Percentile(result.scan_cpu_ms, 0.5), Percentile(result.scan_cpu_ms, 0.99),
              Percentile(result.scan_cpu_ms, 1.0), result.total_cpu_seconds);
  std::printf("optimisation: mean %.2f ms, max %.2f ms; final (all searches + optimisation) %.1f ms\n",
              Mean(result.optimization_ms), Percentile(result.optimization_ms, 1.0), result.final_optimization_ms);
  const PoseGraphStatistics& b = result.statistics_before_final;
  std::printf("per scan, summed: local SLAM %.1f s, pose graph %.1f s (optimisations %.1f s, searches %.1f s, "
              "precomputations %.1f s); before the final optimisation: %d searches, %zu pending, %d precomputations\n",
              result.local_ms * 1e-3, result.global_ms * 1e-3, b.total_optimization_ms * 1e-3, b.search_ms * 1e-3,
              b.precomputation_ms * 1e-3, b.num_searches, b.pending_searches, b.num_precomputations);
  std::printf("matches: %d rejected by the free-space check, %d as degenerate; gate: %d accepted, %d rejected as implausible, %d "
              "confirmed by agreement, %d held\n",
              s.num_rejected_free_space, s.num_rejected_degenerate, s.loop_closure_gate.accepted, s.loop_closure_gate.rejected_implausible,
              s.loop_closure_gate.confirmed, s.loop_closure_gate.held);
  std::printf("final: %d searches, %d precomputations (%.1f s), searches %.1f s\n", s.num_searches - b.num_searches,
              s.num_precomputations - b.num_precomputations, (s.precomputation_ms - b.precomputation_ms) * 1e-3,
              (s.search_ms - b.search_ms) * 1e-3);
  if (!relations.empty()) {
    std::printf("relations evaluated %d of %d\n", slam_metrics.num_evaluated, slam_metrics.num_relations);
    std::printf("SLAM:     translation %.4f +- %.4f m (max %.3f), rotation %.3f +- %.3f deg\n",
                slam_metrics.translation_mean, slam_metrics.translation_std, slam_metrics.translation_max,
                slam_metrics.rotation_mean_deg, slam_metrics.rotation_std_deg);
    std::printf("odometry: translation %.4f +- %.4f m (max %.3f), rotation %.3f +- %.3f deg\n",
                odom_metrics.translation_mean, odom_metrics.translation_std, odom_metrics.translation_max,
                odom_metrics.rotation_mean_deg, odom_metrics.rotation_std_deg);
  }
  if (!trajectory_path.empty()) {
    std::ofstream out(trajectory_path);
    for (const int64_t t : result.timestamps_us) {
      const Rigid2d& p = result.slam.at(t);
      char line[128];
      std::snprintf(line, sizeof(line), "%lld.%06lld %.6f %.6f %.6f\n", static_cast<long long>(t / 1000000),
                    static_cast<long long>(t % 1000000), p.x(), p.y(), p.rotation());
      out << line;
    }
  }
  if (!closures_path.empty()) {
    std::ofstream out(closures_path);
    out << "# node node_time submap submap_first_time submap_last_time score measured_x measured_y measured_theta "
           "residual_m residual_deg\n";
    for (const CarmenLoopClosure& c : result.loop_closures) {
      const Rigid2d residual = c.measured.inverse() * c.optimized;
      char line[256];
      std::snprintf(line, sizeof(line), "%d %.6f %d %.6f %.6f %.3f %.4f %.4f %.5f %.4f %.3f\n", c.node_id,
                    c.node_time, c.submap_id, c.submap_first_time, c.submap_last_time, c.score, c.measured.x(),
                    c.measured.y(), c.measured.rotation(), residual.translation().norm(),
                    std::abs(residual.rotation()) * 180.0 / std::numbers::pi);
      out << line;
    }
  }
  if (!map_path.empty() && !WritePgm(result.map, map_path)) {
    std::fprintf(stderr, "carmen_slam: cannot write %s\n", map_path.c_str());
  }
  if (!json_path.empty()) {
    nlohmann::json j = {{"log", log_path},
                        {"scans", log->scans.size()},
                        {"max_range_m", run.max_range},
                        {"nodes", s.num_nodes},
                        {"submaps", s.num_submaps},
                        {"loop_closures", s.num_loop_closures},
                        {"searches", s.num_searches},
                        {"optimizations", s.num_optimizations},
                        {"scan_ms_mean", Mean(result.scan_ms)},
                        {"scan_ms_p50", Percentile(result.scan_ms, 0.5)},
                        {"scan_ms_p99", Percentile(result.scan_ms, 0.99)},
                        {"scan_ms_max", Percentile(result.scan_ms, 1.0)},
                        {"optimization_ms_mean", Mean(result.optimization_ms)},
                        {"optimization_ms_max", Percentile(result.optimization_ms, 1.0)},
                        {"final_optimization_ms", result.final_optimization_ms},
                        {"local_s", result.local_ms * 1e-3},
                        {"pose_graph_s", result.global_ms * 1e-3},
                        {"optimization_s", s.total_optimization_ms * 1e-3},
                        {"search_s", s.search_ms * 1e-3},
                        {"precomputation_s", s.precomputation_ms * 1e-3},
                        {"precomputations", s.num_precomputations},
                        {"total_s", result.total_seconds},
                        {"cpu_ms_mean", Mean(result.scan_cpu_ms)},
                        {"cpu_ms_p99", Percentile(result.scan_cpu_ms, 0.99)},
                        {"total_cpu_s", result.total_cpu_seconds},
                        {"slam", MetricsJson(slam_metrics)},
                        {"odometry", MetricsJson(odom_metrics)}};
    if (json_path == "-") {
      std::cout << j.dump(2) << "\n";
    } else {
      std::ofstream(json_path) << j.dump(2) << "\n";
    }
  }
  return 0;
}
