// Runs the Autonomy facade's explore behaviour in a SyntheticWorld and scores it.
#ifndef YOUBOT_TESTS_UNIT_AUTONOMY_EXPLORATION_RUNNER_H_
#define YOUBOT_TESTS_UNIT_AUTONOMY_EXPLORATION_RUNNER_H_

#include <algorithm>
#include <cmath>
#include <ctime>
#include <queue>
#include <string>
#include <vector>

#include "server/autonomy/autonomy.h"
#include "server/autonomy/localization/pose_2d.h"
#include "tests/unit/autonomy/synthetic_world.h"

namespace youbot::autonomy::testing {

struct ExplorationResult {
  BehaviorState state = BehaviorState::kIdle;
  double time = 0.0;            // s of sim time to finish
  double coverage = 0.0;        // reachable free cells mapped (free or occupied)
  double free_coverage = 0.0;   // reachable free cells mapped free
  double coverage_at[3] = {0, 0, 0};  // at 60, 120, 180 s
  int contacts = 0;
  double min_clearance = 0.0;
  double distance = 0.0;
  double tick_p50 = 0.0, tick_p99 = 0.0, tick_max = 0.0;  // wall ms per Observe+Act (the facade's figure)
  double cpu_p50 = 0.0, cpu_p99 = 0.0, cpu_max = 0.0;     // thread CPU ms per Observe+Act (load-proof)
  double plan_p50 = 0.0, plan_p99 = 0.0;
};

// CPU time of the calling thread, ms: unlike wall time, other processes do not inflate it.
inline double ThreadCpuMs() {
  timespec t;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return t.tv_sec * 1e3 + t.tv_nsec * 1e-6;
}

inline double Percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(q * (v.size() - 1) + 0.5))];
}

// Reachable free cells of the layout at 5 cm: free centres 4-connected to the start.
inline std::vector<Eigen::Vector2d> ReachableFree(const SyntheticWorld& world, double resolution = 0.05) {
  const auto& l = world.layout();
  const int w = static_cast<int>(std::ceil((l.max.x() - l.min.x()) / resolution)) + 2;
  const int h = static_cast<int>(std::ceil((l.max.y() - l.min.y()) / resolution)) + 2;
  auto center = [&](int x, int y) { return Eigen::Vector2d(l.min.x() + (x - 0.5) * resolution, l.min.y() + (y - 0.5) * resolution); };
  std::vector<char> free(w * h, 0), seen(w * h, 0);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const Eigen::Vector2d c = center(x, y);
      free[y * w + x] = c.x() > l.min.x() && c.y() > l.min.y() && c.x() < l.max.x() && c.y() < l.max.y() &&
                        !world.InsideObstacle(c);
    }
  const int sx = static_cast<int>((l.start.x() - l.min.x()) / resolution + 0.5);
  const int sy = static_cast<int>((l.start.y() - l.min.y()) / resolution + 0.5);
  std::vector<Eigen::Vector2d> cells;
  std::queue<int> q;
  q.push(sy * w + sx);
  seen[sy * w + sx] = 1;
  while (!q.empty()) {
    const int c = q.front();
    q.pop();
    cells.push_back(center(c % w, c / w));
    const int x = c % w, y = c / w;
    const int n[4] = {c - 1, c + 1, c - w, c + w};
    const bool ok[4] = {x > 0, x + 1 < w, y > 0, y + 1 < h};
    for (int k = 0; k < 4; ++k)
      if (ok[k] && free[n[k]] && !seen[n[k]]) {
        seen[n[k]] = 1;
        q.push(n[k]);
      }
  }
  return cells;
}

inline void ScoreCoverage(const Autonomy& autonomy, const std::vector<Eigen::Vector2d>& truth, double* mapped,
                          double* mapped_free) {
  const MapView map = autonomy.map();
  const Eigen::Vector3d map_in_world = autonomy.map_in_world().value_or(Eigen::Vector3d::Zero());
  int known = 0, free = 0;
  for (const auto& p : truth) {
    const Eigen::Vector2d m = localization::Between(map_in_world, Eigen::Vector3d(p.x(), p.y(), 0)).head<2>();
    const int x = static_cast<int>(std::floor((m.x() - map.origin.x()) / map.resolution));
    const int y = static_cast<int>(std::floor((m.y() - map.origin.y()) / map.resolution));
    if (x < 0 || y < 0 || x >= map.width || y >= map.height) continue;
    const int8_t v = map.cells[y * map.width + x];
    if (v >= 0) ++known;
    if (v >= 0 && v < 50) ++free;
  }
  *mapped = static_cast<double>(known) / truth.size();
  *mapped_free = static_cast<double>(free) / truth.size();
}

inline ExplorationResult RunExploration(const WorldLayout& layout, const std::string& options_json = "",
                                        double time_limit = 600.0) {
  SyntheticWorld world(layout);
  Autonomy autonomy(LocalizationMode::kGpsAlways, options_json);
  const auto truth = ReachableFree(world);
  ExplorationResult result;
  std::vector<double> ticks, cpu;
  constexpr double kDt = 0.05;
  bool started = false;
  int checkpoint = 0;
  while (world.time() < time_limit) {
    const SensorFrame sensors = world.Sensors();
    const double cpu_start = ThreadCpuMs();
    autonomy.Observe(sensors);
    if (!started) {
      autonomy.StartExplore({});
      started = true;
    }
    const CommandFrame command = autonomy.Act(sensors);
    cpu.push_back(ThreadCpuMs() - cpu_start);
    ticks.push_back(autonomy.last_tick_ms());
    world.Apply(command.base, kDt);
    if (checkpoint < 3 && world.time() >= 60.0 * (checkpoint + 1)) {
      double free;
      ScoreCoverage(autonomy, truth, &result.coverage_at[checkpoint], &free);
      ++checkpoint;
    }
    if (autonomy.status().state != BehaviorState::kRunning) break;
  }
  result.state = autonomy.status().state;
  result.time = world.time();
  ScoreCoverage(autonomy, truth, &result.coverage, &result.free_coverage);
  for (; checkpoint < 3; ++checkpoint) result.coverage_at[checkpoint] = result.coverage;
  result.contacts = world.contacts();
  result.min_clearance = world.min_clearance();
  result.distance = autonomy.status().distance_travelled;
  result.tick_p50 = Percentile(ticks, 0.5);
  result.tick_p99 = Percentile(ticks, 0.99);
  result.tick_max = Percentile(ticks, 1.0);
  result.cpu_p50 = Percentile(cpu, 0.5);
  result.cpu_p99 = Percentile(cpu, 0.99);
  result.cpu_max = Percentile(cpu, 1.0);
  result.plan_p50 = Percentile(autonomy.planning_times_ms(), 0.5);
  result.plan_p99 = Percentile(autonomy.planning_times_ms(), 0.99);
  return result;
}

}  // namespace youbot::autonomy::testing

#endif  // YOUBOT_TESTS_UNIT_AUTONOMY_EXPLORATION_RUNNER_H_
