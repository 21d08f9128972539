// Explore (GPS_ALWAYS) in the MuJoCo world: the autonomy's explore behaviour on the default
// house and on generated houses, scored against the true occupancy raster. Every figure
// sits beside two baselines run on the same houses in the same run: nearest-frontier goal
// choice, and the source report's strategy (goal = the frontier cell nearest the lidar point
// straight ahead; A* over a visibility graph of inflated wall corners).
//
// Compute per tick is given twice: the wall time of Observe + Act (the autonomy's own
// last_tick_ms), and the CPU time the thread spent in them (CLOCK_THREAD_CPUTIME_ID). On
// a shared 2-core machine under load the wall figure's tail is the scheduler's (a
// preempted tick waits a 4 ms time slice or more), the CPU figure is the work itself.
#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include <time.h>

#include "server/autonomy/autonomy.h"
#include "sim/scenario/generator.h"
#include "sim/scenario/scenario.h"
#include "sim/sim_robot_io.h"
#include "sim/world/occupancy_truth.h"
#include "sim/world/world.h"
#include "tests/bench/bench_table.h"
#include "tests/bench/suites.h"

namespace youbot::bench {
namespace {

using Clock = std::chrono::steady_clock;

// CPU time of the calling thread, ms.
double ThreadCpuMs() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) * 1e3 + static_cast<double>(t.tv_nsec) * 1e-6;
}

// The generated houses (fixed seeds): those of tests/e2e/test_explore.py, and seed 7 of
// tests/e2e/test_scenarios.py (explore_seeds.py).
const std::vector<uint32_t> kExploreSeeds = {1, 2, 3, 4, 5, 7};

// For working on one house: YOUBOT_EXPLORE_BENCH_HOUSES="default,7" runs only those
// houses ("default" is the default house), YOUBOT_EXPLORE_BENCH_BASELINES=0 skips the two
// baselines (then only the per-run lines on stderr are printed, no table).
std::vector<std::string> SplitList(const char* text) {
  std::vector<std::string> out;
  if (text == nullptr) return out;
  std::string item;
  for (const char* c = text;; ++c) {
    if (*c == ',' || *c == '\0') {
      if (!item.empty()) out.push_back(item);
      item.clear();
      if (*c == '\0') break;
    } else {
      item += *c;
    }
  }
  return out;
}

struct Config {
  const char* name;
  const char* options;
};

// The stack as configured by default, then the two baselines.
constexpr Config kConfigs[] = {
    {"default", ""},
    {"nearest_frontier", R"({"explore":{"strategy":"nearest_frontier"}})"},
    {"report (lidar_ahead + visibility graph)",
     R"({"explore":{"strategy":"lidar_ahead","planner":"visibility_graph"}})"},
};

struct House {
  std::string name;
  sim::Scenario scenario;
};

struct RunResult {
  bool finished = false;       // the behaviour ended (succeeded or failed) within the limit
  bool succeeded = false;
  double time = 0.0;           // s of sim time at the end
  double path_length = 0.0;    // m, by odometry
  double coverage = 0.0;       // final, 0..1
  double coverage_at[3] = {0, 0, 0};  // at 60, 120, 180 s
  double contacts = 0.0;
  double plan_p50 = 0.0, plan_p99 = 0.0;  // ms per global plan
  double tick_p50 = 0.0, tick_p99 = 0.0;  // ms per Observe+Act, wall time
  double tick_max = 0.0;
  double cpu_p50 = 0.0, cpu_p99 = 0.0, cpu_max = 0.0;  // ms per Observe+Act, thread CPU time
  double cpu_over_5ms = 0.0;   // fraction of ticks above 5 ms of CPU time
  double wall = 0.0;           // s of wall time for the run
};

double Score(const autonomy::Autonomy& a, const sim::OccupancyTruth& truth, const sim::Scenario& s) {
  const autonomy::MapView map = a.map();
  sim::MapRaster raster;
  raster.resolution = map.resolution;
  raster.width = map.width;
  raster.height = map.height;
  raster.origin = map.origin;
  raster.cells = map.cells.data();
  raster.cell_count = map.cells.size();
  raster.map_in_world = a.map_in_world().value_or(s.robot_start);
  return sim::ScoreCoverage(truth, raster).coverage;
}

RunResult RunOne(const sim::Scenario& scenario, const sim::OccupancyTruth& truth, const char* options,
                 double time_limit) {
  RunResult r;
  std::string error;
  auto world = sim::World::Create(scenario, &error);
  if (!world) {
    std::fprintf(stderr, "explore bench: %s\n", error.c_str());
    return r;
  }
  sim::SimRobotIO io(*world);
  autonomy::Autonomy autonomy(autonomy::LocalizationMode::kGpsAlways, options);
  std::vector<double> ticks;
  std::vector<double> cpu_ticks;
  double contacts_seen = 0.0;
  const auto start = Clock::now();
  bool started = false;
  int checkpoint = 0;
  while (world->time() < time_limit && !world->diverged()) {
    const autonomy::SensorFrame& sensors = io.Tick();
    // CPU time of Observe and Act only, as last_tick_ms (not the mission's start).
    const double observe_start = ThreadCpuMs();
    autonomy.Observe(sensors);
    const double observe_cpu = ThreadCpuMs() - observe_start;
    if (!started) {
      autonomy.StartExplore({});
      started = true;
    }
    const double act_start = ThreadCpuMs();
    const autonomy::CommandFrame command = autonomy.Act(sensors);
    cpu_ticks.push_back(observe_cpu + ThreadCpuMs() - act_start);
    io.Command(command);
    ticks.push_back(autonomy.last_tick_ms());
    if (autonomy.status().state != autonomy::BehaviorState::kRunning) break;
    io.StepControlPeriod();
    if (const double c = static_cast<double>(world->Truth().wall_contacts); c > contacts_seen) {
      contacts_seen = c;
      const Eigen::Vector3d p = world->Truth().robot_pose;
      std::fprintf(stderr, "explore bench: contact %.0f at %.2f s, base at (%.2f, %.2f, %.2f)\n", c, world->time(),
                   p.x(), p.y(), p.z());
    }
    while (checkpoint < 3 && world->time() >= 60.0 * (checkpoint + 1)) {
      r.coverage_at[checkpoint++] = Score(autonomy, truth, scenario);
    }
  }
  r.wall = std::chrono::duration<double>(Clock::now() - start).count();
  const autonomy::BehaviorState state = autonomy.status().state;
  r.finished = state == autonomy::BehaviorState::kSucceeded || state == autonomy::BehaviorState::kFailed;
  r.succeeded = state == autonomy::BehaviorState::kSucceeded;
  r.time = world->time();
  r.path_length = autonomy.status().distance_travelled;
  r.coverage = Score(autonomy, truth, scenario);
  for (; checkpoint < 3; ++checkpoint) r.coverage_at[checkpoint] = r.coverage;
  r.contacts = static_cast<double>(world->Truth().wall_contacts);
  r.plan_p50 = Quantile(autonomy.planning_times_ms(), 0.5);
  r.plan_p99 = Quantile(autonomy.planning_times_ms(), 0.99);
  r.tick_p50 = Quantile(ticks, 0.5);
  r.tick_p99 = Quantile(ticks, 0.99);
  r.tick_max = Quantile(ticks, 1.0);
  r.cpu_p50 = Quantile(cpu_ticks, 0.5);
  r.cpu_p99 = Quantile(cpu_ticks, 0.99);
  r.cpu_max = Quantile(cpu_ticks, 1.0);
  r.cpu_over_5ms = cpu_ticks.empty() ? 0.0
                                     : static_cast<double>(std::count_if(cpu_ticks.begin(), cpu_ticks.end(),
                                                                         [](double t) { return t > 5.0; })) /
                                           static_cast<double>(cpu_ticks.size());
  return r;
}

}  // namespace

bool RunExplore(const BenchOptions& options) {
  std::vector<House> houses;
  const sim::ScenarioResult loaded = sim::LoadScenarioFile(options.default_house);
  if (!loaded.scenario) {
    std::fprintf(stderr, "explore bench: %s\n", loaded.error.c_str());
    return false;
  }
  const std::vector<std::string> only = SplitList(std::getenv("YOUBOT_EXPLORE_BENCH_HOUSES"));
  const auto wanted = [&](const std::string& name) {
    return only.empty() || std::find(only.begin(), only.end(), name) != only.end();
  };
  if (wanted("default")) houses.push_back({"default house", *loaded.scenario});
  const std::vector<uint32_t> seeds = options.quick ? std::vector<uint32_t>{} : kExploreSeeds;
  for (uint32_t seed : seeds) {
    if (wanted(std::to_string(seed))) houses.push_back({"seed " + std::to_string(seed), sim::GenerateHouse(seed)});
  }
  const char* baselines_env = std::getenv("YOUBOT_EXPLORE_BENCH_BASELINES");
  const int configs = baselines_env != nullptr && std::string(baselines_env) == "0" ? 1 : 3;
  for (House& h : houses) h.scenario.localization = sim::LocalizationMode::kGpsAlways;
  const double time_limit = options.quick ? 120.0 : 480.0;

  bool ok = true;
  std::vector<std::array<RunResult, 3>> all;
  for (const House& house : houses) {
    const sim::OccupancyTruth truth = sim::ComputeOccupancyTruth(house.scenario);
    RunResult runs[3];
    for (int c = 0; c < configs; ++c) {
      runs[c] = RunOne(house.scenario, truth, kConfigs[c].options, time_limit);
      std::fprintf(stderr, "explore bench: %s, %s: %s at %.1f s, coverage %.4f, %.0f contacts (%.0f s wall)\n",
                   house.name.c_str(), kConfigs[c].name,
                   runs[c].succeeded ? "done" : (runs[c].finished ? "failed" : "time limit"), runs[c].time,
                   runs[c].coverage, runs[c].contacts, runs[c].wall);
      std::fprintf(stderr,
                   "explore bench: %s, %s: tick p50 %.3f ms, p99 %.3f ms, max %.2f ms; CPU p50 %.3f ms, p99 %.3f ms, "
                   "max %.2f ms, %.2f%% over 5 ms; plan p50 %.2f ms, p99 %.2f ms\n",
                   house.name.c_str(), kConfigs[c].name, runs[c].tick_p50, runs[c].tick_p99, runs[c].tick_max,
                   runs[c].cpu_p50, runs[c].cpu_p99, runs[c].cpu_max, 100.0 * runs[c].cpu_over_5ms,
                   runs[c].plan_p50, runs[c].plan_p99);
      ok = ok && runs[c].time > 0.0;
    }
    if (configs < 3) continue;
    BenchTable table("Explore, GPS_ALWAYS, " + house.name + " (limit " +
                     std::to_string(static_cast<int>(time_limit)) + " s of sim time; reachable free area " +
                     std::to_string(truth.reachable_free_area()).substr(0, 5) + " m^2)");
    const auto add = [&](const std::string& figure, const std::string& unit, auto&& get) {
      for (int b = 1; b < 3; ++b) {
        table.Add(figure, get(runs[0]), unit, kConfigs[b].name, get(runs[b]));
      }
    };
    add("sim time to finish exploring (limit if unfinished)", "s", [](const RunResult& r) { return r.time; });
    add("finished (1 = no reachable frontier left)", "", [](const RunResult& r) { return r.succeeded ? 1.0 : 0.0; });
    add("path length", "m", [](const RunResult& r) { return r.path_length; });
    add("coverage of the reachable free area, final", "%", [](const RunResult& r) { return 100 * r.coverage; });
    add("coverage at 60 s", "%", [](const RunResult& r) { return 100 * r.coverage_at[0]; });
    add("coverage at 120 s", "%", [](const RunResult& r) { return 100 * r.coverage_at[1]; });
    add("coverage at 180 s", "%", [](const RunResult& r) { return 100 * r.coverage_at[2]; });
    add("wall/table contacts", "", [](const RunResult& r) { return r.contacts; });
    add("planning time per replan p50", "ms", [](const RunResult& r) { return r.plan_p50; });
    add("planning time per replan p99", "ms", [](const RunResult& r) { return r.plan_p99; });
    add("autonomy compute per tick p50", "ms", [](const RunResult& r) { return r.tick_p50; });
    add("autonomy compute per tick p99", "ms", [](const RunResult& r) { return r.tick_p99; });
    add("autonomy compute per tick max", "ms", [](const RunResult& r) { return r.tick_max; });
    add("autonomy CPU time per tick p50", "ms", [](const RunResult& r) { return r.cpu_p50; });
    add("autonomy CPU time per tick p99", "ms", [](const RunResult& r) { return r.cpu_p99; });
    add("autonomy CPU time per tick max", "ms", [](const RunResult& r) { return r.cpu_max; });
    add("ticks over 5 ms of CPU time", "%", [](const RunResult& r) { return 100 * r.cpu_over_5ms; });
    table.Print();
    all.push_back({runs[0], runs[1], runs[2]});
  }
  if (configs < 3) return ok;
  // Over every house: the worst case and the totals.
  BenchTable summary("Explore, GPS_ALWAYS, all " + std::to_string(houses.size()) + " houses");
  const auto over = [&](const std::string& figure, const std::string& unit, auto&& reduce) {
    double v[3];
    for (int c = 0; c < 3; ++c) {
      std::vector<RunResult> column;
      for (const auto& h : all) column.push_back(h[c]);
      v[c] = reduce(column);
    }
    for (int b = 1; b < 3; ++b) summary.Add(figure, v[0], unit, kConfigs[b].name, v[b]);
  };
  over("houses finished", "", [](const std::vector<RunResult>& rs) {
    double n = 0;
    for (const auto& r : rs) n += r.succeeded;
    return n;
  });
  over("worst final coverage", "%", [](const std::vector<RunResult>& rs) {
    double v = 100;
    for (const auto& r : rs) v = std::min(v, 100 * r.coverage);
    return v;
  });
  over("houses with coverage >= 99% and no contact", "", [](const std::vector<RunResult>& rs) {
    double n = 0;
    for (const auto& r : rs) n += r.coverage >= 0.99 && r.contacts == 0;
    return n;
  });
  over("wall/table contacts, total", "", [](const std::vector<RunResult>& rs) {
    double n = 0;
    for (const auto& r : rs) n += r.contacts;
    return n;
  });
  over("sim time to finish, mean", "s", [](const std::vector<RunResult>& rs) {
    double t = 0;
    for (const auto& r : rs) t += r.time;
    return rs.empty() ? 0.0 : t / static_cast<double>(rs.size());
  });
  over("sim time to finish, worst", "s", [](const std::vector<RunResult>& rs) {
    double t = 0;
    for (const auto& r : rs) t = std::max(t, r.time);
    return t;
  });
  over("autonomy compute per tick p99, worst house", "ms", [](const std::vector<RunResult>& rs) {
    double t = 0;
    for (const auto& r : rs) t = std::max(t, r.tick_p99);
    return t;
  });
  over("autonomy CPU time per tick p99, worst house", "ms", [](const std::vector<RunResult>& rs) {
    double t = 0;
    for (const auto& r : rs) t = std::max(t, r.cpu_p99);
    return t;
  });
  over("planning time per replan p99, worst house", "ms", [](const std::vector<RunResult>& rs) {
    double t = 0;
    for (const auto& r : rs) t = std::max(t, r.plan_p99);
    return t;
  });
  over("path length, mean", "m", [](const std::vector<RunResult>& rs) {
    double d = 0;
    for (const auto& r : rs) d += r.path_length;
    return rs.empty() ? 0.0 : d / static_cast<double>(rs.size());
  });
  summary.Print();
  return ok;
}

}  // namespace youbot::bench
