// Tables: the IdentifyTables behaviour in the MuJoCo world after a full exploration, on the
// default house and on generated houses (fixed seeds), scored against the scenario's tables.
// Beside each detection figure, the same-run baseline is the map-only estimate: the best
// Hough candidate of the explored map near each true table (no depth sensor).
// Modes GPS_ALWAYS, GPS_PERIODIC and NONE (SLAM from wheel encoders and lidar). Scoring
// frame: in GPS_ALWAYS the map frame is placed in the world where the GPS puts it. In
// GPS_PERIODIC and NONE the tables
// are scored as issue 4 defines the comparison: one rigid transform (Horn/Umeyama 2D,
// tests/unit/localization/rigid_alignment_2d.h) is fit on the robot's trajectory (the
// estimate in the map frame beside the true pose, once per second of sim time over the
// whole run; the tables play no part in the fit) and the table centres go into the world
// through it. The centre error through the map frame placed at the robot's true start pose
// (no extra alignment) is a secondary row. Beside it, the robot's position error at the end
// of the mission, after the same alignment. In GPS_PERIODIC and NONE the exploration is
// also scored alone (issue 4's aligned ATE, max and final heading) beside the wheel
// odometry alone (dead reckoning from the same encoder readings, aligned the same way).
//
// YOUBOT_TABLES_HOUSES (e.g. "default,4") and YOUBOT_TABLES_MODES ("gps,periodic,none")
// narrow the run for diagnosis; the full suite is the default house and seeds 1..10 in
// the three modes.
// YOUBOT_AUTONOMY_OPTIONS (JSON, AutonomyOptions) replaces the autonomy's defaults.
// YOUBOT_TABLES_NOISE_SEEDS (e.g. "1,2,3") runs each house once per sensor-noise seed, to
// see the spread of one house over noise draws; YOUBOT_TABLES_EXPLORE_ONLY=1 stops each
// run after the exploration (its ATE rows only).
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

#include "server/autonomy/autonomy.h"
#include "server/autonomy/localization/mecanum_odometry.h"
#include "server/autonomy/perception/table_detector.h"
#include "sim/scenario/generator.h"
#include "sim/scenario/scenario.h"
#include "sim/sim_robot_io.h"
#include "sim/world/world.h"
#include "tests/bench/bench_table.h"
#include "tests/bench/suites.h"
#include "tests/unit/localization/rigid_alignment_2d.h"

namespace youbot::bench {
namespace {

using Clock = std::chrono::steady_clock;
namespace perception = autonomy::perception;

const std::vector<uint32_t> kTableSeeds = {1, 2, 3, 4, 5, 6, 7, 8, 9, 10};

struct TableScore {
  bool found = false;
  double center_error = 0.0;  // m, through the scoring frame
  double raw_center_error = 0.0;  // m, through the map frame at the true start pose
  double radius_error = 0.0;  // m
  double hough_error = -1.0;  // m, map-only baseline (-1 = no candidate near)
  int truth = 0;              // 0 empty, 1 easy, 2 hard
  int predicted = 3;          // 0..2, 3 = unknown / not found
  const autonomy::TableReport* report = nullptr;  // while scoring only
};

struct HouseRun {
  bool explored = false;
  bool identified = false;
  double explore_time = 0.0;   // s of sim time
  double identify_time = 0.0;  // s of sim time
  std::vector<TableScore> tables;
  double wall = 0.0;
  double position_error = 0.0;  // m, the pose estimate against the truth at the end, scoring frame
  // The exploration's own trajectory score (issue 4's, NONE): aligned on its samples alone.
  double explore_ate = 0.0;      // m, RMSE
  double explore_max = 0.0;      // m
  double explore_heading = 0.0;  // rad, at the end of the exploration
  double dead_reckoning_ate = 0.0;  // m, RMSE of the wheel odometry alone, aligned the same way
  // Once per second: the position error through the map frame (no alignment) over the
  // reported position sigma (sqrt of the covariance's x entry).
  std::vector<double> error_over_sigma;
};

int KindIndex(autonomy::TableKind k) {
  switch (k) {
    case autonomy::TableKind::kEmpty: return 0;
    case autonomy::TableKind::kEasy: return 1;
    case autonomy::TableKind::kHard: return 2;
    default: return 3;
  }
}

int KindIndex(sim::TableKind k) {
  switch (k) {
    case sim::TableKind::kEmpty: return 0;
    case sim::TableKind::kEasy: return 1;
    default: return 2;
  }
}

Eigen::Vector2d ToWorld(const Eigen::Vector3d& map_in_world, const Eigen::Vector2d& p) {
  const double c = std::cos(map_in_world.z()), s = std::sin(map_in_world.z());
  return map_in_world.head<2>() + Eigen::Vector2d(c * p.x() - s * p.y(), s * p.x() + c * p.y());
}

// RMSE of `estimated` carried into the world through `frame` against `truth`.
double RmseThrough(const Eigen::Vector3d& frame, const std::vector<Eigen::Vector2d>& estimated,
                   const std::vector<Eigen::Vector2d>& truth, double* max_error = nullptr) {
  double sum = 0.0, worst = 0.0;
  for (size_t k = 0; k < estimated.size(); ++k) {
    const double e = (ToWorld(frame, estimated[k]) - truth[k]).norm();
    sum += e * e;
    worst = std::max(worst, e);
  }
  if (max_error) *max_error = worst;
  return estimated.empty() ? 0.0 : std::sqrt(sum / static_cast<double>(estimated.size()));
}

HouseRun RunHouse(const sim::Scenario& scenario, autonomy::LocalizationMode mode, double explore_limit,
                  double identify_limit, bool explore_only) {
  HouseRun r;
  std::string error;
  auto world = sim::World::Create(scenario, &error);
  if (!world) {
    std::fprintf(stderr, "tables bench: %s\n", error.c_str());
    return r;
  }
  const auto start = Clock::now();
  sim::SimRobotIO io(*world);
  const char* options_json = std::getenv("YOUBOT_AUTONOMY_OPTIONS");
  autonomy::Autonomy a(mode, options_json ? options_json : "");
  bool started = false, identifying = false;
  double identify_start = 0.0;
  std::vector<perception::TableCandidate> hough;
  std::vector<Eigen::Vector2d> estimated, truth;  // the trajectory, once per second
  std::vector<Eigen::Vector2d> dead_reckoning;     // the wheel odometry alone, the same instants
  autonomy::localization::MecanumOdometry odometry;
  int64_t ticks = 0;
  while (!world->diverged()) {
    const autonomy::SensorFrame& sensors = io.Tick();
    a.Observe(sensors);
    odometry.Update(sensors.wheels);
    if (ticks++ % 20 == 0) {
      estimated.push_back(a.pose().pose.head<2>());
      truth.push_back(world->Truth().robot_pose.head<2>());
      dead_reckoning.push_back(odometry.pose().head<2>());
      const Eigen::Vector3d frame = a.map_in_world().value_or(scenario.robot_start);
      const double sigma = std::sqrt(std::max(a.pose().covariance(0, 0), 1e-12));
      r.error_over_sigma.push_back((ToWorld(frame, estimated.back()) - truth.back()).norm() / sigma);
    }
    if (!started) {
      a.StartExplore({});
      started = true;
    }
    io.Command(a.Act(sensors));
    const autonomy::BehaviorState state = a.status().state;
    if (!identifying) {
      if (state == autonomy::BehaviorState::kSucceeded) {
        r.explored = true;
        r.explore_time = world->time();
        estimated.push_back(a.pose().pose.head<2>());
        truth.push_back(world->Truth().robot_pose.head<2>());
        dead_reckoning.push_back(odometry.pose().head<2>());
        const Eigen::Vector3d fit = test::AlignRigid2D(estimated, truth);
        r.explore_ate = RmseThrough(fit, estimated, truth, &r.explore_max);
        r.dead_reckoning_ate = RmseThrough(test::AlignRigid2D(dead_reckoning, truth), dead_reckoning, truth);
        r.explore_heading =
            std::abs(std::remainder(a.pose().pose.z() + fit.z() - world->Truth().robot_pose.z(), 2 * M_PI));
        const autonomy::MapView map = a.map();
        perception::GridMap grid;
        grid.resolution = map.resolution;
        grid.width = map.width;
        grid.height = map.height;
        grid.origin = map.origin;
        grid.cells = map.cells;
        hough = perception::DetectTableCandidates(grid);
        if (explore_only) break;
        a.StartIdentifyTables();
        identifying = true;
        identify_start = world->time();
      } else if (state != autonomy::BehaviorState::kRunning || world->time() > explore_limit) {
        break;
      }
    } else if (state != autonomy::BehaviorState::kRunning || world->time() - identify_start > identify_limit) {
      r.identified = state == autonomy::BehaviorState::kSucceeded;
      r.identify_time = world->time() - identify_start;
      if (!r.identified) std::fprintf(stderr, "identify did not succeed: %s\n", a.status().error.c_str());
      break;
    }
    io.StepControlPeriod();
  }
  r.wall = std::chrono::duration<double>(Clock::now() - start).count();
  const Eigen::Vector3d map_frame = a.map_in_world().value_or(scenario.robot_start);
  estimated.push_back(a.pose().pose.head<2>());
  truth.push_back(world->Truth().robot_pose.head<2>());
  const Eigen::Vector3d frame =
      mode == autonomy::LocalizationMode::kGpsAlways ? map_frame : test::AlignRigid2D(estimated, truth);
  r.position_error = (ToWorld(frame, a.pose().pose.head<2>()) - world->Truth().robot_pose.head<2>()).norm();
  if (std::getenv("YOUBOT_TABLES_TRACE")) {
    for (size_t k = 0; k < estimated.size(); k += 5) {
      const Eigen::Vector2d e = ToWorld(frame, estimated[k]) - truth[k];
      std::fprintf(stderr, "TRACE %zu s err %.3f (%.3f %.3f)\n", k, e.norm(), e.x(), e.y());
    }
  }
  for (const sim::Table& t : scenario.tables) {
    TableScore s;
    s.truth = KindIndex(t.kind);
    double best = 1e9;
    for (const autonomy::TableReport& f : a.tables()) {
      const double d = (ToWorld(frame, f.center) - t.center).norm();
      if (d < best && d < 0.3) {
        best = d;
        s.found = true;
        s.center_error = d;
        s.raw_center_error = (ToWorld(map_frame, f.center) - t.center).norm();
        s.radius_error = std::abs(f.radius - t.radius);
        s.predicted = KindIndex(f.kind);
        s.report = &f;
      }
    }
    if (s.found && s.predicted != s.truth) {
      // A wrong class: the deciding cue, what was seen and what is there.
      std::fprintf(stderr, "tables bench: %s misclassified (%s, confidence %.2f)\n", t.name.c_str(),
                   s.report->reason.c_str(), s.report->confidence);
      for (const autonomy::ObservedObjectReport& o : s.report->objects) {
        const Eigen::Vector2d w = ToWorld(frame, o.center.head<2>());
        std::fprintf(stderr, "    seen (%.3f %.3f) length %.3f %s %s\n", w.x(), w.y(), o.size.z(),
                     o.shape == autonomy::ObjectShapeGuess::kBox ? "box" : "cylinder",
                     o.standing ? "standing" : "not standing");
      }
      for (const sim::Object& o : scenario.objects) {
        if (o.table != t.name) continue;
        std::fprintf(stderr, "    truth (%.3f %.3f) height %.3f %s rpy (%.2f %.2f %.2f)\n", o.position.x(),
                     o.position.y(), o.size.z(), o.shape == sim::ObjectShape::kBox ? "box" : "cylinder", o.rpy.x(),
                     o.rpy.y(), o.rpy.z());
      }
    }
    double best_h = 0.3;
    for (const perception::TableCandidate& c : hough) {
      const double d = (ToWorld(frame, c.center) - t.center).norm();
      if (d < best_h) {
        best_h = d;
        s.hough_error = d;
      }
    }
    s.report = nullptr;  // it points into this run's autonomy
    r.tables.push_back(s);
  }
  return r;
}

// The comma-separated items of an environment variable, or `fallback` when it is unset.
std::vector<std::string> EnvList(const char* name, std::vector<std::string> fallback) {
  const char* v = std::getenv(name);
  if (!v || !*v) return fallback;
  std::vector<std::string> out;
  std::stringstream in(v);
  for (std::string item; std::getline(in, item, ',');) {
    if (!item.empty()) out.push_back(item);
  }
  return out;
}

}  // namespace

bool RunTables(const BenchOptions& options) {
  struct House {
    std::string name;
    sim::Scenario scenario;
  };
  std::vector<std::string> wanted = {"default"};
  if (!options.quick) {
    for (uint32_t seed : kTableSeeds) wanted.push_back(std::to_string(seed));
  }
  wanted = EnvList("YOUBOT_TABLES_HOUSES", wanted);
  std::vector<House> houses;
  for (const std::string& w : wanted) {
    if (w == "default") {
      const sim::ScenarioResult loaded = sim::LoadScenarioFile(options.default_house);
      if (!loaded.scenario) {
        std::fprintf(stderr, "tables bench: %s\n", loaded.error.c_str());
        return false;
      }
      houses.push_back({"default house", *loaded.scenario});
    } else {
      const uint32_t seed = static_cast<uint32_t>(std::strtoul(w.c_str(), nullptr, 10));
      houses.push_back({"seed " + std::to_string(seed), sim::GenerateHouse(seed)});
    }
  }
  const std::vector<std::string> noise_seeds = EnvList("YOUBOT_TABLES_NOISE_SEEDS", {});
  if (!noise_seeds.empty()) {
    std::vector<House> draws;
    for (const House& h : houses) {
      for (const std::string& n : noise_seeds) {
        House d = h;
        d.scenario.noise.seed = static_cast<uint32_t>(std::strtoul(n.c_str(), nullptr, 10));
        d.name += " noise seed " + n;
        draws.push_back(std::move(d));
      }
    }
    houses = std::move(draws);
  }
  const char* explore_only_env = std::getenv("YOUBOT_TABLES_EXPLORE_ONLY");
  const bool explore_only = explore_only_env && std::string(explore_only_env) == "1";
  struct Mode {
    std::string name;
    autonomy::LocalizationMode autonomy;
    sim::LocalizationMode sim;
  };
  std::vector<Mode> modes;
  for (const std::string& m : EnvList("YOUBOT_TABLES_MODES", {"gps", "periodic", "none"})) {
    if (m == "gps") modes.push_back({"GPS_ALWAYS", autonomy::LocalizationMode::kGpsAlways, sim::LocalizationMode::kGpsAlways});
    if (m == "periodic") {
      modes.push_back({"GPS_PERIODIC", autonomy::LocalizationMode::kGpsPeriodic, sim::LocalizationMode::kGpsPeriodic});
    }
    if (m == "none") modes.push_back({"NONE", autonomy::LocalizationMode::kNone, sim::LocalizationMode::kNone});
  }

  bool ok = true;
  for (const Mode& mode : modes) {
    int confusion[3][4] = {};
    std::vector<double> center, raw_center, radius, hough, per_table, pose_error, walls, explore_ate, explore_max,
        explore_heading, dead_reckoning_ate, real_time_factor, error_over_sigma;
    int found = 0, total = 0, right = 0, hough_found = 0, within = 0;
    for (const House& h : houses) {
      sim::Scenario scenario = h.scenario;
      scenario.localization = mode.sim;
      const HouseRun r = RunHouse(scenario, mode.autonomy, 480.0, 900.0, explore_only);
      int house_found = 0, house_right = 0;
      double house_center = 0.0, house_radius = 0.0;
      for (const TableScore& s : r.tables) {
        ++total;
        ++confusion[s.truth][s.predicted];
        if (s.hough_error >= 0) {
          ++hough_found;
          hough.push_back(s.hough_error);
        }
        if (!s.found) continue;
        ++found;
        ++house_found;
        right += s.truth == s.predicted;
        house_right += s.truth == s.predicted;
        within += s.truth == s.predicted && s.center_error < 0.05 && s.radius_error < 0.02;
        center.push_back(s.center_error);
        raw_center.push_back(s.raw_center_error);
        radius.push_back(s.radius_error);
        house_center = std::max(house_center, s.center_error);
        house_radius = std::max(house_radius, s.radius_error);
      }
      if (r.identified && house_found > 0) per_table.push_back(r.identify_time / house_found);
      pose_error.push_back(r.position_error);
      if (r.explored) {
        explore_ate.push_back(r.explore_ate);
        explore_max.push_back(r.explore_max);
        explore_heading.push_back(r.explore_heading);
        dead_reckoning_ate.push_back(r.dead_reckoning_ate);
      }
      walls.push_back(r.wall);
      error_over_sigma.insert(error_over_sigma.end(), r.error_over_sigma.begin(), r.error_over_sigma.end());
      if (r.wall > 0.0) real_time_factor.push_back((r.explore_time + r.identify_time) / r.wall);
      std::fprintf(stderr,
                   "tables bench %s: %s: explored %d at %.0f s, identified %d in %.0f s, %d/%zu tables found, "
                   "%d right, centre error max %.1f mm, radius error max %.1f mm, final position error %.1f mm "
                   "(%.0f s wall); exploration: aligned ATE %.2f cm, max %.2f cm, final heading %.2f deg "
                   "(dead reckoning alone %.2f cm)\n",
                   mode.name.c_str(), h.name.c_str(), r.explored, r.explore_time, r.identified, r.identify_time,
                   house_found, r.tables.size(), house_right, 1e3 * house_center, 1e3 * house_radius,
                   1e3 * r.position_error, r.wall, 100 * r.explore_ate, 100 * r.explore_max,
                   r.explore_heading * 180 / M_PI, 100 * r.dead_reckoning_ate);
      ok = ok && r.explored;
    }
    const auto max_of = [](const std::vector<double>& v) { return v.empty() ? 0.0 : Quantile(v, 1.0); };
    BenchTable table("Tables, " + mode.name + ", " + std::to_string(houses.size()) + " houses (" +
                     std::to_string(total) + " tables)");
    table.Add("tables found (centre within 0.3 m)", found, "", "map-only Hough candidates", hough_found);
    table.Add("centre error p50", 1e3 * Quantile(center, 0.5), "mm", "Hough candidate", 1e3 * Quantile(hough, 0.5));
    table.Add("centre error max", 1e3 * max_of(center), "mm", "Hough candidate", 1e3 * max_of(hough));
    table.Add("centre error p50 through the map frame, no alignment", 1e3 * Quantile(raw_center, 0.5), "mm");
    table.Add("radius error max", 1e3 * max_of(radius), "mm");
    table.Add("classified right", right, "", "tables", total);
    table.Add("right with centre < 5 cm and radius < 2 cm", within, "", "tables", total);
    table.Add("identify mission time per table p50", Quantile(per_table, 0.5), "s");
    table.Add("identify mission time per table max", max_of(per_table), "s");
    table.Add("final position error p50", 1e3 * Quantile(pose_error, 0.5), "mm");
    table.Add("final position error max", 1e3 * max_of(pose_error), "mm");
    if (mode.autonomy != autonomy::LocalizationMode::kGpsAlways) {
      table.Add("exploration aligned ATE p50", 100 * Quantile(explore_ate, 0.5), "cm", "dead reckoning alone",
                100 * Quantile(dead_reckoning_ate, 0.5));
      table.Add("exploration aligned ATE max", 100 * max_of(explore_ate), "cm", "dead reckoning alone",
                100 * max_of(dead_reckoning_ate));
      table.Add("exploration max error, worst house", 100 * max_of(explore_max), "cm");
      table.Add("exploration final heading error, worst house", max_of(explore_heading) * 180 / M_PI, "deg");
      // A consistent sigma puts 95 % of the 2D errors within 2.45 sigma.
      table.Add("position error over the reported sigma p50", Quantile(error_over_sigma, 0.5), "");
      table.Add("position error over the reported sigma p95", Quantile(error_over_sigma, 0.95), "");
    }
    table.Add("wall time per house p50", Quantile(walls, 0.5), "s");
    table.Add("real-time factor p50 (MuJoCo and the autonomy, one thread)", Quantile(real_time_factor, 0.5), "x");
    table.Add("real-time factor min", Quantile(real_time_factor, 0.0), "x");
    table.Print();
    std::printf("Classification confusion, %s (rows truth, columns predicted empty/easy/hard/not found)\n",
                mode.name.c_str());
    const char* names[3] = {"empty", "easy", "hard"};
    for (int t = 0; t < 3; ++t) {
      std::printf("  %6s: %3d %3d %3d %3d\n", names[t], confusion[t][0], confusion[t][1], confusion[t][2],
                  confusion[t][3]);
    }
  }
  return ok;
}

}  // namespace youbot::bench
