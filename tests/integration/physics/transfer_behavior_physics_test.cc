// TransferObjects end to end in the MuJoCo world, through SimRobotIO only: the Autonomy
// explores the default house (GPS_ALWAYS), identifies the tables, then moves the easy
// table's objects onto the empty table. Ground truth is read only to score: every object
// that started on the easy table must end on the empty table standing (tilt < 10 deg) or
// still on the easy table, none on the floor; the reported outcomes must match the truth.
// The default house's easy table has one object 5 cm from its centre, which the arm
// cannot reach from any side-on dock (manipulation README): it is nudged outwards first.
// Each object reported moved carries the spot it was set down at and the verifying scan's
// estimate (map frame, placed in the world by the autonomy's map_in_world); both must lie
// near the true final position of the object that ended nearest the spot.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "server/autonomy/autonomy.h"
#include "sim/scenario/generator.h"
#include "sim/scenario/scenario.h"
#include "sim/sim_robot_io.h"
#include "sim/world/world.h"

namespace youbot {
namespace {

constexpr double kPi = 3.14159265358979323846;

struct Outcome {
  bool ran = false;
  std::string failure;
  int source_objects = 0;
  int on_target_standing = 0;
  int on_target = 0;  // any posture
  int on_floor = 0;
  int still_on_source = 0;
  int reported_moved = 0;    // on the target, any posture
  int reported_standing = 0;
  double explore_time = 0.0, identify_time = 0.0, transfer_time = 0.0;
  std::vector<autonomy::ObjectTransferReport> reports;
  std::vector<std::string> setbacks;  // TransferProgress::setback, each time it changed
  // Per report released on the target: the reported spot and the scan estimate (world
  // frame) against the true position of the source object nearest the spot (-1: none).
  std::vector<double> spot_error, seen_error;
  autonomy::BehaviorState state = autonomy::BehaviorState::kIdle;
  std::string error;
};

// YOUBOT_TRANSFER_LOCALIZATION=none runs the figure runs without GPS (SLAM).
bool SlamFromTheEnvironment() {
  const char* localization = std::getenv("YOUBOT_TRANSFER_LOCALIZATION");
  return localization != nullptr && std::string(localization) == "none";
}

// YOUBOT_AUTONOMY_OPTIONS (JSON, AutonomyOptions) tunes the autonomy for figure runs.
std::string OptionsFromTheEnvironment() {
  const char* options_json = std::getenv("YOUBOT_AUTONOMY_OPTIONS");
  return options_json ? options_json : "{}";
}

Outcome RunTransfer(sim::Scenario scenario, double transfer_limit, sim::TableKind source = sim::TableKind::kEasy,
                    bool slam = SlamFromTheEnvironment(), const std::string& options_json = OptionsFromTheEnvironment()) {
  Outcome out;
  scenario.localization = slam ? sim::LocalizationMode::kNone : sim::LocalizationMode::kGpsAlways;
  std::string error;
  auto world = sim::World::Create(scenario, &error);
  if (!world) {
    out.failure = error;
    return out;
  }
  std::string source_name, target_name;
  for (const sim::Table& t : scenario.tables) {
    if (t.kind == source) source_name = t.name;
    if (t.kind == sim::TableKind::kEmpty) target_name = t.name;
  }
  sim::SimRobotIO io(*world);
  autonomy::Autonomy a(slam ? autonomy::LocalizationMode::kNone : autonomy::LocalizationMode::kGpsAlways,
                       options_json);
  enum class Stage { kExplore, kIdentify, kTransfer } stage = Stage::kExplore;
  double stage_start = 0.0;
  std::string last_phase;
  std::vector<std::string> fallen;
  std::map<std::string, sim::ObjectTruth> on_a_table;  // each object's last truth on a table
  std::map<std::string, sim::ObjectTruth> at_phase_start;
  std::map<std::string, sim::ObjectTruth> in_air;
  long ticks = 0;
  a.StartExplore({});
  while (!world->diverged()) {
    const autonomy::SensorFrame& sensors = io.Tick();
    a.Observe(sensors);
    io.Command(a.Act(sensors));
    const autonomy::BehaviorStatus& st = a.status();
    if (stage == Stage::kTransfer && ++ticks % 2 == 0) {
      for (const sim::ObjectTruth& t : world->Truth().objects) {
        if (!t.on_table.empty()) on_a_table[t.name] = t;
        // Diagnostics: an object in the air (held) that starts to fall.
        const bool airborne = t.on_table.empty() && !t.on_floor;
        const bool was_airborne = in_air.count(t.name) > 0;
        if (airborne) {
          in_air[t.name] = t;
        } else if (was_airborne) {
          const sim::ObjectTruth& held = in_air[t.name];
          const Eigen::Vector3d robot = world->TrueRobotPose();
          std::printf("             %s left the gripper at z %.3f (phase '%s', robot at %.2f %.2f yaw %.2f), %s\n",
                      t.name.c_str(), held.position.z(), st.phase.c_str(), robot.x(), robot.y(), robot.z(),
                      t.on_floor ? "to the floor" : ("onto '" + t.on_table + "'").c_str());
          in_air.erase(t.name);
        }
      }
    }
    if (stage == Stage::kTransfer) {
      const std::string& setback = a.transfer_progress().setback;
      if (!setback.empty() && (out.setbacks.empty() || out.setbacks.back() != setback)) {
        out.setbacks.push_back(setback);
        std::printf("  %7.1f s  setback: %s\n", world->time(), setback.c_str());
      }
    }
    if (stage == Stage::kTransfer && st.phase != last_phase) {
      const autonomy::TransferProgress p = a.transfer_progress();
      std::printf("  %7.1f s  %-22s item %d/%d attempt %d\n", world->time(), st.phase.c_str(), p.item, p.item_count,
                  p.attempts);
      for (const sim::ObjectTruth& t : world->Truth().objects) {  // diagnostics: what the last phase moved
        const auto before = at_phase_start.find(t.name);
        if (before != at_phase_start.end() && !t.on_floor &&
            (t.position - before->second.position).norm() > 0.02) {
          double from_centre = -1.0;
          for (const sim::Table& table : scenario.tables) {
            if (table.name == t.on_table) from_centre = (t.position.head<2>() - table.center).norm();
          }
          std::printf("             %s moved %.3f m during '%s', now on '%s' %.3f m from its centre, z %.3f, tilt %.0f deg\n",
                      t.name.c_str(), (t.position - before->second.position).head<2>().norm(), last_phase.c_str(),
                      t.on_table.c_str(), from_centre, t.position.z(), t.tilt * 180 / kPi);
        }
        at_phase_start[t.name] = t;
      }
      for (const sim::ObjectTruth& t : world->Truth().objects) {  // diagnostics: what the gripper holds
        if (in_air.count(t.name) > 0) {
          std::printf("             %s held at z %.3f tilt %.0f deg, the pads %.1f mm apart\n", t.name.c_str(),
                      t.position.z(), t.tilt * 180 / kPi, 1e3 * sensors.arm.gripper_opening);
        }
      }
      for (const sim::ObjectTruth& t : world->Truth().objects) {  // diagnostics: when something falls
        if (t.on_floor && std::find(fallen.begin(), fallen.end(), t.name) == fallen.end()) {
          const sim::ObjectTruth& was = on_a_table[t.name];
          double from_centre = -1.0;
          for (const sim::Table& table : scenario.tables) {
            if (table.name == was.on_table) from_centre = (was.position.head<2>() - table.center).norm();
          }
          std::printf("             %s fell to the floor during '%s' (last on '%s' %.3f m from its centre, tilt %.0f deg)\n",
                      t.name.c_str(), last_phase.c_str(), was.on_table.c_str(), from_centre, was.tilt * 180 / kPi);
          fallen.push_back(t.name);
        }
      }
      if (last_phase == "verifying") {  // diagnostics: what the target holds now
        for (const sim::ObjectTruth& t : world->Truth().objects) {
          if (t.on_table == target_name) {
            std::printf("             %s at (%.3f %.3f) tilt %.1f deg\n", t.name.c_str(), t.position.x(),
                        t.position.y(), t.tilt * 180 / kPi);
          }
        }
      }
      last_phase = st.phase;
    }
    const double elapsed = world->time() - stage_start;
    if (stage == Stage::kExplore) {
      if (st.state == autonomy::BehaviorState::kSucceeded) {
        out.explore_time = elapsed;
        a.StartIdentifyTables();
        stage = Stage::kIdentify;
        stage_start = world->time();
      } else if (st.state != autonomy::BehaviorState::kRunning || elapsed > 480.0) {
        out.failure = "explore did not finish: " + st.error;
        return out;
      }
    } else if (stage == Stage::kIdentify) {
      if (st.state == autonomy::BehaviorState::kSucceeded) {
        out.identify_time = elapsed;
        autonomy::TransferRequest request;
        for (const autonomy::TableReport& t : a.tables()) {
          const autonomy::TableKind wanted =
              source == sim::TableKind::kHard ? autonomy::TableKind::kHard : autonomy::TableKind::kEasy;
          if (t.kind == wanted) request.source_table_id = t.id;
          if (t.kind == autonomy::TableKind::kEmpty) request.target_table_id = t.id;
        }
        if (request.source_table_id.empty() || request.target_table_id.empty()) {
          out.failure = "identification found no source or no empty table";
          return out;
        }
        a.StartTransferObjects(request);
        stage = Stage::kTransfer;
        stage_start = world->time();
      } else if (st.state != autonomy::BehaviorState::kRunning || elapsed > 600.0) {
        out.failure = "identify did not finish: " + st.error;
        return out;
      }
    } else if (st.state != autonomy::BehaviorState::kRunning || elapsed > transfer_limit) {
      out.transfer_time = elapsed;
      out.state = st.state;
      out.error = st.error;
      break;
    }
    io.StepControlPeriod();
  }
  out.ran = true;
  out.reports = a.transfers();
  for (const auto& r : out.reports) {
    out.reported_moved += r.moved ? 1 : 0;
    out.reported_standing += r.moved && r.standing ? 1 : 0;
  }
  // Let everything come to rest, then score.
  for (int i = 0; i < 20; ++i) {
    io.Tick();
    io.StepControlPeriod();
  }
  const sim::GroundTruth truth = world->Truth();
  for (const sim::Object& o : scenario.objects) {
    if (o.table != source_name) continue;
    ++out.source_objects;
    for (const sim::ObjectTruth& t : truth.objects) {
      if (t.name != o.name) continue;
      std::printf("  %-10s on '%s' tilt %.1f deg%s\n", t.name.c_str(), t.on_table.c_str(), t.tilt * 180 / kPi,
                  t.on_floor ? " ON THE FLOOR" : "");
      if (t.on_table == target_name && t.tilt < 10 * kPi / 180) ++out.on_target_standing;
      if (t.on_table == target_name) ++out.on_target;
      if (t.on_table == source_name) ++out.still_on_source;
    }
  }
  for (const sim::ObjectTruth& t : truth.objects) out.on_floor += t.on_floor ? 1 : 0;
  const Eigen::Vector3d frame = a.map_in_world().value_or(scenario.robot_start);
  const auto to_world = [&](const Eigen::Vector2d& p) -> Eigen::Vector2d {
    return frame.head<2>() + Eigen::Rotation2Dd(frame.z()) * p;
  };
  for (const auto& r : out.reports) {
    out.spot_error.push_back(-1.0);
    out.seen_error.push_back(-1.0);
    if (!r.spot) continue;
    const Eigen::Vector2d spot = to_world(r.spot->head<2>());
    const sim::ObjectTruth* nearest = nullptr;
    for (const sim::ObjectTruth& t : truth.objects) {
      bool from_source = false;
      for (const sim::Object& o : scenario.objects) from_source = from_source || (o.name == t.name && o.table == source_name);
      if (from_source && (!nearest || (t.position.head<2>() - spot).norm() < (nearest->position.head<2>() - spot).norm()))
        nearest = &t;
    }
    if (!nearest) continue;
    out.spot_error.back() = (nearest->position.head<2>() - spot).norm();
    if (r.seen) out.seen_error.back() = (nearest->position.head<2>() - to_world(r.seen->center.head<2>())).norm();
  }
  return out;
}

void Print(const char* house, const Outcome& o) {
  std::printf("%s: explore %.1f s, identify %.1f s, transfer %.1f s of sim time; %d of %d objects on the target "
              "standing (%d in any posture), %d still on the source, %d on the floor; reported moved %d (%d standing)\n",
              house, o.explore_time, o.identify_time, o.transfer_time, o.on_target_standing, o.source_objects,
              o.on_target, o.still_on_source, o.on_floor, o.reported_moved, o.reported_standing);
  for (size_t i = 0; i < o.reports.size(); ++i) {
    const auto& r = o.reports[i];
    std::printf("  object %d: %s after %d attempt(s)%s%s\n", r.index, r.moved ? "moved" : "not moved", r.attempts,
                r.reason.empty() ? "" : ": ", r.reason.c_str());
    if (r.spot) {
      std::printf("    set down at (%.3f %.3f) in the map: %.1f mm from the truth; scan estimate %.1f mm off\n", r.spot->x(),
                  r.spot->y(), 1e3 * o.spot_error[i], 1e3 * o.seen_error[i]);
    }
  }
  if (!o.error.empty()) std::printf("  error: %s\n", o.error.c_str());
}

TEST(TransferBehaviorPhysicsTest, MovesTheEasyTableObjectsOfTheDefaultHouse) {
  const sim::ScenarioResult r = sim::LoadScenarioFile(sim::DefaultScenarioPath());
  ASSERT_TRUE(r.scenario) << r.error;
  const Outcome o = RunTransfer(*r.scenario, 900.0);
  ASSERT_TRUE(o.ran) << o.failure;
  Print("default house", o);
  EXPECT_EQ(o.state, autonomy::BehaviorState::kSucceeded) << o.error;
  EXPECT_EQ(o.on_floor, 0);
  EXPECT_EQ(o.on_target_standing + o.still_on_source, o.source_objects);
  EXPECT_EQ(o.reported_moved, o.on_target);
  EXPECT_EQ(o.reported_standing, o.on_target_standing);
  // All five, including the one 5 cm from the centre (out of reach from any side-on dock
  // until it is nudged outwards).
  EXPECT_EQ(o.on_target_standing, o.source_objects);
  EXPECT_EQ(o.reported_moved, o.source_objects);
  // Every object reported moved says where it was set down, and the truth agrees within
  // the behaviour's verify_distance (4 cm), the bound its own check used.
  for (size_t i = 0; i < o.reports.size(); ++i) {
    const auto& r = o.reports[i];
    if (!r.moved) continue;
    EXPECT_TRUE(r.spot.has_value()) << "object " << r.index;
    ASSERT_TRUE(r.seen.has_value()) << "object " << r.index;  // moved = the scan saw it at the spot
    EXPECT_GE(o.spot_error[i], 0.0) << "object " << r.index;
    EXPECT_LT(o.spot_error[i], 0.04) << "object " << r.index;
    EXPECT_LT(o.seen_error[i], 0.04) << "object " << r.index;
  }
}

TEST(TransferBehaviorPhysicsTest, MovesTheEasyTableObjectsOfAGeneratedHouseWithoutGps) {
  // Generated house 10 in mode NONE: one object's reach from its ideal dock was marginal
  // and lost from the dock reached (2 cm off); the bearing retries brought it no nearer and
  // it was given up after three attempts. A nudge now brings it in.
  const Outcome o = RunTransfer(sim::GenerateHouse(10), 900.0, sim::TableKind::kEasy, true);
  ASSERT_TRUE(o.ran) << o.failure;
  Print("seed 10, no GPS", o);
  EXPECT_EQ(o.state, autonomy::BehaviorState::kSucceeded) << o.error;
  EXPECT_EQ(o.on_floor, 0);
  EXPECT_EQ(o.on_target_standing, o.source_objects);
  EXPECT_EQ(o.reported_moved, o.on_target);
  EXPECT_EQ(o.reported_standing, o.on_target_standing);
}

TEST(TransferBehaviorPhysicsTest, SetsAnObjectItCannotStowBackDownWhereItWas) {
  // No stow pose within reach (stow heights 0.9-1.0 m): each object is picked, set back
  // down where it was and reported; the transfer goes on with the others and none falls.
  const sim::ScenarioResult r = sim::LoadScenarioFile(sim::DefaultScenarioPath());
  ASSERT_TRUE(r.scenario) << r.error;
  const Outcome o = RunTransfer(*r.scenario, 900.0, sim::TableKind::kEasy, false,
                                R"({"transfer": {"stow": {"min_height": 0.9, "max_height": 1.0}}})");
  ASSERT_TRUE(o.ran) << o.failure;
  Print("default house, no stow pose", o);
  EXPECT_EQ(o.on_floor, 0);
  EXPECT_EQ(o.on_target, 0);
  EXPECT_EQ(o.still_on_source, o.source_objects);
  int set_back = 0;
  for (const auto& report : o.reports) {
    set_back += report.reason.find("set back down where it was") != std::string::npos ? 1 : 0;
  }
  EXPECT_GE(set_back, 4);  // the one near the centre may be nudged first and not picked
  EXPECT_EQ(o.reported_moved, 0);
  // The progress said why while each object was set back.
  EXPECT_TRUE(std::any_of(o.setbacks.begin(), o.setbacks.end(), [](const std::string& s) {
    return s.rfind("no stow pose for the held object", 0) == 0;
  }));
}

// Generated houses, when YOUBOT_TRANSFER_SEEDS lists seeds (e.g. "1,2,3"); a figure run,
// not part of the default suite's expectations beyond "none on the floor".
TEST(TransferBehaviorPhysicsTest, GeneratedHousesFromTheEnvironment) {
  const char* seeds = std::getenv("YOUBOT_TRANSFER_SEEDS");
  if (seeds == nullptr || *seeds == '\0') GTEST_SKIP() << "set YOUBOT_TRANSFER_SEEDS=1,2,3 to run";
  std::string list = seeds;
  size_t start = 0;
  while (start < list.size()) {
    const size_t end = list.find(',', start);
    const uint32_t seed = static_cast<uint32_t>(std::stoul(list.substr(start, end - start)));
    const Outcome o = RunTransfer(sim::GenerateHouse(seed), 900.0);
    ASSERT_TRUE(o.ran) << "seed " << seed << ": " << o.failure;
    Print(("seed " + std::to_string(seed)).c_str(), o);
    EXPECT_EQ(o.on_floor, 0) << "seed " << seed;
    EXPECT_EQ(o.reported_moved, o.on_target) << "seed " << seed;
    EXPECT_EQ(o.reported_standing, o.on_target_standing) << "seed " << seed;
    if (end == std::string::npos) break;
    start = end + 1;
  }
}

// The hard table, when YOUBOT_TRANSFER_HARD lists houses ("default" and/or seeds, e.g.
// "default,1,2"); a figure run (issue 6 asks for >= 80 % moved): none on the floor, and
// every object reported moved is on the target.
TEST(TransferBehaviorPhysicsTest, HardTablesFromTheEnvironment) {
  const char* houses = std::getenv("YOUBOT_TRANSFER_HARD");
  if (houses == nullptr || *houses == '\0') GTEST_SKIP() << "set YOUBOT_TRANSFER_HARD=default,1,2 to run";
  std::string list = houses;
  size_t start = 0;
  while (start < list.size()) {
    const size_t end = list.find(',', start);
    const std::string house = list.substr(start, end - start);
    sim::Scenario scenario;
    if (house == "default") {
      const sim::ScenarioResult r = sim::LoadScenarioFile(sim::DefaultScenarioPath());
      ASSERT_TRUE(r.scenario) << r.error;
      scenario = *r.scenario;
    } else {
      scenario = sim::GenerateHouse(static_cast<uint32_t>(std::stoul(house)));
    }
    const Outcome o = RunTransfer(scenario, 2400.0, sim::TableKind::kHard);
    ASSERT_TRUE(o.ran) << house << ": " << o.failure;
    Print(("hard table, " + house).c_str(), o);
    EXPECT_EQ(o.on_floor, 0) << house;
    EXPECT_EQ(o.reported_moved, o.on_target) << house;
    EXPECT_EQ(o.reported_standing, o.on_target_standing) << house;
    if (end == std::string::npos) break;
    start = end + 1;
  }
}

}  // namespace
}  // namespace youbot
