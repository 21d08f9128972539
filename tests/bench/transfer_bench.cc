// Transfer: the full chain in the MuJoCo world through SimRobotIO (GPS_ALWAYS): explore,
// identify the tables, then move the easy table's objects onto the empty one. Scored
// against the simulator's ground truth after the objects came to rest:
//   - objects standing on the target (tilt < 10 deg) beside the objects the easy table held;
//   - objects on the floor, and the behaviour's reported "moved" beside the true count;
//   - grasp success on the first try (objects moved with one attempt, of all attempted);
//   - sim time per object and the total mission time (explore + identify + transfer);
//   - placement: the tilt of the placed objects, their clearance from the target table's
//     edge and the smallest spacing between them;
//   - placement error: for every object the behaviour released on the target, the distance
//     in the plane between the spot it reports (ObjectTransferReport::spot, map frame) and
//     the true final position of the object that ended nearest it (each true object
//     matched once); beside it the verifying scan's estimate of the object
//     (ObjectTransferReport::seen) against the same truth. The map frame goes into the
//     world through the autonomy's map_in_world (GPS modes) or, in NONE, through one rigid
//     transform (Horn/Umeyama 2D, tests/unit/localization/rigid_alignment_2d.h) fit on the
//     robot's trajectory (estimate beside truth once per second of sim time), as the
//     tables bench does.
// The default house, plus seeds 1-3 unless --quick; YOUBOT_TRANSFER_HOUSES (e.g.
// "default,1,5") picks the houses instead. YOUBOT_TRANSFER_MODE = gps (default), periodic or
// none picks the localization mode; YOUBOT_TRANSFER_SOURCE=hard moves the hard table's
// objects instead of the easy table's (its bar is 80 % on the target in any posture: a
// lying object is set down lying); YOUBOT_AUTONOMY_OPTIONS (JSON, AutonomyOptions) tunes the
// autonomy, e.g. '{"transfer":{"table_check":{"max_contradictions":1000000}}}'. While the server has no transfer
// behaviour built in, the transfer stage fails at once and the rows say so.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "server/autonomy/autonomy.h"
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
constexpr double kMaxTilt = 10.0 * M_PI / 180.0;
constexpr double kExploreLimit = 480.0, kIdentifyLimit = 900.0, kTransferLimit = 1800.0;  // s of sim time
const std::vector<uint32_t> kTransferSeeds = {1, 2, 3};

struct ChainRun {
  std::string failure;  // a stage that did not finish, or the transfer's error
  bool transferred = false;  // the transfer behaviour ended kSucceeded
  double explore_time = 0.0, identify_time = 0.0, transfer_time = 0.0;  // s of sim time
  int source_objects = 0;
  int standing_on_target = 0;
  int on_target = 0;        // any posture
  int on_floor = 0;
  int reported_moved = 0;   // on the target at its spot, any posture
  int reported_standing = 0;
  int attempted = 0;        // objects with at least one grasp attempt
  int first_try = 0;        // moved after exactly one attempt
  int attempts = 0;
  std::vector<double> tilt_deg, edge_clearance, spacing;  // placed objects
  std::vector<double> spot_error, seen_error;  // m, released objects: reported spot / scan estimate vs truth
  int released = 0, seen = 0;
  double wall = 0.0;
};

struct Mode {
  std::string name;
  autonomy::LocalizationMode autonomy;
  sim::LocalizationMode sim;
};

Mode ModeFromEnvironment() {
  const char* v = std::getenv("YOUBOT_TRANSFER_MODE");
  const std::string m = v ? v : "";
  if (m == "none") return {"NONE", autonomy::LocalizationMode::kNone, sim::LocalizationMode::kNone};
  if (m == "periodic")
    return {"GPS_PERIODIC", autonomy::LocalizationMode::kGpsPeriodic, sim::LocalizationMode::kGpsPeriodic};
  return {"GPS_ALWAYS", autonomy::LocalizationMode::kGpsAlways, sim::LocalizationMode::kGpsAlways};
}

Eigen::Vector2d ToWorld(const Eigen::Vector3d& map_in_world, const Eigen::Vector2d& p) {
  return map_in_world.head<2>() + Eigen::Rotation2Dd(map_in_world.z()) * p;
}

// The table the objects come from: YOUBOT_TRANSFER_SOURCE=hard, else the easy one.
sim::TableKind SourceFromEnvironment() {
  const char* v = std::getenv("YOUBOT_TRANSFER_SOURCE");
  return v != nullptr && std::string(v) == "hard" ? sim::TableKind::kHard : sim::TableKind::kEasy;
}

ChainRun RunChain(sim::Scenario scenario, const Mode& mode, sim::TableKind source_kind) {
  ChainRun r;
  scenario.localization = mode.sim;
  std::string error;
  auto world = sim::World::Create(scenario, &error);
  if (!world) {
    r.failure = error;
    return r;
  }
  const sim::Table* source = nullptr;
  const sim::Table* target = nullptr;
  for (const sim::Table& t : scenario.tables) {
    if (t.kind == source_kind) source = &t;
    if (t.kind == sim::TableKind::kEmpty) target = &t;
  }
  if (source == nullptr || target == nullptr) {
    r.failure = "the scenario has no source or no empty table";
    return r;
  }
  for (const sim::Object& o : scenario.objects) r.source_objects += o.table == source->name;

  const auto start = Clock::now();
  sim::SimRobotIO io(*world);
  const char* options_json = std::getenv("YOUBOT_AUTONOMY_OPTIONS");
  autonomy::Autonomy a(mode.autonomy, options_json ? options_json : "{}");
  std::vector<Eigen::Vector2d> estimated, true_path;  // the trajectory, once per second
  int64_t ticks = 0;
  enum class Stage { kExplore, kIdentify, kTransfer, kDone } stage = Stage::kExplore;
  double stage_start = 0.0;
  bool started = false;
  std::string last_phase;
  while (!world->diverged() && stage != Stage::kDone) {
    const autonomy::SensorFrame& sensors = io.Tick();
    a.Observe(sensors);
    if (ticks++ % 20 == 0) {
      estimated.push_back(a.pose().pose.head<2>());
      true_path.push_back(world->TrueRobotPose().head<2>());
    }
    if (!started) {
      a.StartExplore({});
      started = true;
    }
    io.Command(a.Act(sensors));
    const autonomy::BehaviorStatus& st = a.status();
    const double elapsed = world->time() - stage_start;
    const bool running = st.state == autonomy::BehaviorState::kRunning || st.state == autonomy::BehaviorState::kIdle;
    if (stage == Stage::kExplore) {
      if (st.state == autonomy::BehaviorState::kSucceeded) {
        r.explore_time = elapsed;
        a.StartIdentifyTables();
        stage = Stage::kIdentify;
        stage_start = world->time();
      } else if (!running || elapsed > kExploreLimit) {
        r.failure = "explore did not finish: " + st.error;
        stage = Stage::kDone;
      }
    } else if (stage == Stage::kIdentify) {
      if (st.state == autonomy::BehaviorState::kSucceeded) {
        r.identify_time = elapsed;
        autonomy::TransferRequest request;
        for (const autonomy::TableReport& t : a.tables()) {
          const autonomy::TableKind wanted =
              source_kind == sim::TableKind::kHard ? autonomy::TableKind::kHard : autonomy::TableKind::kEasy;
          if (t.kind == wanted) request.source_table_id = t.id;
          if (t.kind == autonomy::TableKind::kEmpty) request.target_table_id = t.id;
        }
        if (request.source_table_id.empty() || request.target_table_id.empty()) {
          r.failure = "identification found no easy or no empty table";
          stage = Stage::kDone;
        } else {
          a.StartTransferObjects(request);
          stage = Stage::kTransfer;
          stage_start = world->time();
        }
      } else if (!running || elapsed > kIdentifyLimit) {
        r.failure = "identify did not finish: " + st.error;
        stage = Stage::kDone;
      }
    } else if (stage == Stage::kTransfer) {
      // Diagnostics: the pose estimate's error (map frame placed by map_in_world) when an
      // object is set down and when the verifying scan starts; a jump between the two moves
      // the object away from its spot in the map frame.
      if (st.phase != last_phase && (st.phase == "placing" || st.phase == "verifying")) {
        const Eigen::Vector3d frame = a.map_in_world().value_or(scenario.robot_start);
        const Eigen::Vector2d e = ToWorld(frame, a.pose().pose.head<2>()) - world->TrueRobotPose().head<2>();
        std::fprintf(stderr, "    %7.1f s %-9s item %d: pose error (%+.1f %+.1f) mm\n", world->time(), st.phase.c_str(),
                     a.transfer_progress().item, 1e3 * e.x(), 1e3 * e.y());
      }
      last_phase = st.phase;
      if (!running || elapsed > kTransferLimit) {
        r.transfer_time = elapsed;
        r.transferred = st.state == autonomy::BehaviorState::kSucceeded;
        if (!r.transferred) r.failure = st.error.empty() ? "transfer did not finish" : st.error;
        stage = Stage::kDone;
      }
    }
    io.StepControlPeriod();
  }
  if (world->diverged()) r.failure = "physics diverged";
  for (const autonomy::ObjectTransferReport& rep : a.transfers()) {
    r.reported_moved += rep.moved ? 1 : 0;
    r.reported_standing += rep.moved && rep.standing ? 1 : 0;
    r.attempts += rep.attempts;
    r.attempted += rep.attempts > 0 ? 1 : 0;
    r.first_try += rep.moved && rep.attempts == 1 ? 1 : 0;
  }
  // Let everything come to rest, then score.
  for (int i = 0; i < 20 && !world->diverged(); ++i) {
    io.Tick();
    io.StepControlPeriod();
  }
  const sim::GroundTruth truth = world->Truth();
  std::vector<Eigen::Vector2d> placed;
  for (const autonomy::ObjectTransferReport& rep : a.transfers())
    std::fprintf(stderr, "    object %d: %s after %d attempt(s)%s%s\n", rep.index, rep.moved ? "moved" : "not moved",
                 rep.attempts, rep.reason.empty() ? "" : ": ", rep.reason.c_str());
  for (const sim::ObjectTruth& t : truth.objects) {
    bool from_source = false;
    for (const sim::Object& o : scenario.objects) from_source = from_source || (o.name == t.name && o.table == source->name);
    if (from_source)
      std::fprintf(stderr, "    %-18s now on '%s', tilt %.1f deg%s\n", t.name.c_str(), t.on_table.c_str(),
                   t.tilt * 180.0 / M_PI, t.on_floor ? ", ON THE FLOOR" : "");
    r.on_floor += t.on_floor ? 1 : 0;
    if (t.on_table != target->name) continue;
    ++r.on_target;
    r.tilt_deg.push_back(t.tilt * 180.0 / M_PI);
    if (t.tilt < kMaxTilt) ++r.standing_on_target;
    const Eigen::Vector2d p = t.position.head<2>();
    r.edge_clearance.push_back(target->radius - (p - target->center).norm() - 0.5 * t.size.head<2>().maxCoeff());
    for (const Eigen::Vector2d& q : placed) r.spacing.push_back((p - q).norm());
    placed.push_back(p);
  }
  // Placement error, in the world: the reported spots and scan estimates through the map frame.
  estimated.push_back(a.pose().pose.head<2>());
  true_path.push_back(world->TrueRobotPose().head<2>());
  const Eigen::Vector3d frame = mode.autonomy == autonomy::LocalizationMode::kNone
                                    ? test::AlignRigid2D(estimated, true_path)
                                    : a.map_in_world().value_or(scenario.robot_start);
  std::vector<bool> matched(truth.objects.size(), false);
  for (const autonomy::ObjectTransferReport& rep : a.transfers()) {
    if (!rep.spot) continue;
    ++r.released;
    const Eigen::Vector2d spot = ToWorld(frame, rep.spot->head<2>());
    int best = -1;
    for (size_t i = 0; i < truth.objects.size(); ++i) {
      bool from_source = false;
      for (const sim::Object& o : scenario.objects)
        from_source = from_source || (o.name == truth.objects[i].name && o.table == source->name);
      if (!from_source || matched[i]) continue;
      if (best < 0 || (truth.objects[i].position.head<2>() - spot).norm() <
                          (truth.objects[best].position.head<2>() - spot).norm())
        best = static_cast<int>(i);
    }
    if (best < 0) continue;
    matched[best] = true;
    const Eigen::Vector2d t = truth.objects[best].position.head<2>();
    r.spot_error.push_back((spot - t).norm());
    std::fprintf(stderr, "    object %d: spot (%.3f %.3f), %s at (%.3f %.3f): %.1f mm", rep.index, spot.x(), spot.y(),
                 truth.objects[best].name.c_str(), t.x(), t.y(), 1e3 * r.spot_error.back());
    if (rep.seen) {
      ++r.seen;
      r.seen_error.push_back((ToWorld(frame, rep.seen->center.head<2>()) - t).norm());
      std::fprintf(stderr, ", scan estimate %.1f mm off", 1e3 * r.seen_error.back());
    }
    std::fprintf(stderr, "\n");
  }
  r.wall = std::chrono::duration<double>(Clock::now() - start).count();
  return r;
}

}  // namespace

bool RunTransfer(const BenchOptions& options) {
  struct House {
    std::string name;
    sim::Scenario scenario;
  };
  std::vector<House> houses;
  const sim::ScenarioResult loaded = sim::LoadScenarioFile(options.default_house);
  if (!loaded.scenario) {
    std::fprintf(stderr, "transfer bench: %s\n", loaded.error.c_str());
    return false;
  }
  if (const char* list = std::getenv("YOUBOT_TRANSFER_HOUSES")) {
    std::string item;
    for (const char* c = list;; ++c) {
      if (*c == ',' || *c == '\0') {
        if (item == "default") houses.push_back({"default house", *loaded.scenario});
        else if (!item.empty())
          houses.push_back({"seed " + item, sim::GenerateHouse(static_cast<uint32_t>(std::stoul(item)))});
        item.clear();
        if (*c == '\0') break;
      } else {
        item += *c;
      }
    }
  } else {
    houses.push_back({"default house", *loaded.scenario});
    if (!options.quick)
      for (uint32_t seed : kTransferSeeds) houses.push_back({"seed " + std::to_string(seed), sim::GenerateHouse(seed)});
  }

  const Mode mode = ModeFromEnvironment();
  int released = 0, seen = 0;
  std::vector<double> spot_error, seen_error;
  int source = 0, standing = 0, on_target = 0, floor = 0, reported = 0, reported_standing = 0, attempted = 0,
      first_try = 0, attempts = 0, succeeded = 0;
  const sim::TableKind source_kind = SourceFromEnvironment();
  const std::string source_name = source_kind == sim::TableKind::kHard ? "hard" : "easy";
  std::vector<double> per_object, total, tilt, clearance, spacing, explore, identify;
  bool any_transfer = false;
  for (const House& h : houses) {
    const ChainRun r = RunChain(h.scenario, mode, source_kind);
    std::fprintf(stderr,
                 "transfer bench: %s: explore %.0f s, identify %.0f s, transfer %.0f s of sim time; %d/%d standing "
                 "on the target, %d on the floor, %d reported moved, %d attempts (%.0f s wall)%s%s\n",
                 h.name.c_str(), r.explore_time, r.identify_time, r.transfer_time, r.standing_on_target,
                 r.source_objects, r.on_floor, r.reported_moved, r.attempts, r.wall, r.failure.empty() ? "" : ": ",
                 r.failure.c_str());
    source += r.source_objects;
    standing += r.standing_on_target;
    floor += r.on_floor;
    reported += r.reported_moved;
    reported_standing += r.reported_standing;
    on_target += r.on_target;
    attempted += r.attempted;
    first_try += r.first_try;
    attempts += r.attempts;
    succeeded += r.transferred ? 1 : 0;
    any_transfer = any_transfer || r.attempts > 0 || r.transferred;
    if (r.explore_time > 0) explore.push_back(r.explore_time);
    if (r.identify_time > 0) identify.push_back(r.identify_time);
    if (r.transfer_time > 0 && r.source_objects > 0 && r.attempts > 0)
      per_object.push_back(r.transfer_time / r.source_objects);
    if (r.transferred) total.push_back(r.explore_time + r.identify_time + r.transfer_time);
    tilt.insert(tilt.end(), r.tilt_deg.begin(), r.tilt_deg.end());
    clearance.insert(clearance.end(), r.edge_clearance.begin(), r.edge_clearance.end());
    spacing.insert(spacing.end(), r.spacing.begin(), r.spacing.end());
    spot_error.insert(spot_error.end(), r.spot_error.begin(), r.spot_error.end());
    seen_error.insert(seen_error.end(), r.seen_error.begin(), r.seen_error.end());
    released += r.released;
    seen += r.seen;
  }
  const auto max_of = [](const std::vector<double>& v) { return v.empty() ? 0.0 : Quantile(v, 1.0); };
  const auto min_of = [](const std::vector<double>& v) { return v.empty() ? 0.0 : Quantile(v, 0.0); };
  BenchTable table("Transfer from the " + source_name + " table, full chain, " + mode.name + ", " + std::to_string(houses.size()) +
                   " houses");
  table.Add("transfers that succeeded", succeeded, "", "houses", static_cast<double>(houses.size()));
  table.Add("objects standing on the target (tilt < 10 deg)", standing, "", "objects on the " + source_name + " tables",
            source);
  table.Add("objects on the target in any posture", on_target, "", "objects on the " + source_name + " tables", source);
  table.Add("objects on the floor", floor, "");
  table.Add("objects reported moved", reported, "", "on the target (truth)", on_target);
  table.Add("objects reported standing", reported_standing, "", "standing on the target (truth)", standing);
  table.Add("grasp success on the first try", first_try, "", "objects attempted", attempted);
  table.Add("grasp attempts", attempts, "", "objects attempted", attempted);
  table.Add("sim time per object p50", Quantile(per_object, 0.5), "s");
  table.Add("total mission time p50 (explore + identify + transfer)", Quantile(total, 0.5), "s",
            "explore + identify p50", Quantile(explore, 0.5) + Quantile(identify, 0.5));
  table.Add("placed tilt max", max_of(tilt), "deg");
  table.Add("placed clearance from the table edge min", 1e3 * min_of(clearance), "mm");
  table.Add("placed spacing between objects min", 1e3 * min_of(spacing), "mm");
  table.Add("objects released on the target (the placement error's samples)", released, "", "objects attempted",
            attempted);
  table.Add("placement error p50 (reported spot to the true final position)", 1e3 * Quantile(spot_error, 0.5), "mm");
  table.Add("placement error max", 1e3 * max_of(spot_error), "mm");
  table.Add("released objects the verifying scan saw at their spot", seen, "", "objects released", released);
  table.Add("verifying scan's estimate error p50 (to the same truth)", 1e3 * Quantile(seen_error, 0.5), "mm");
  table.Add("verifying scan's estimate error max", 1e3 * max_of(seen_error), "mm");
  table.Print();
  if (!any_transfer)
    std::printf("(no grasp was attempted: an earlier stage failed; see the lines on stderr)\n");
  return floor == 0 && !explore.empty();
}

}  // namespace youbot::bench
