// TransferObjectsBehavior on synthetic frames: requests that cannot run fail at once with a
// reason, Cancel() makes the arm safe before the behaviour reports kCanceled, and the
// navigation legs reach the staging pose in a kinematic world (tests/unit/autonomy's
// SyntheticWorld, mapped with the default costmap): a staging pose behind the base, and
// a leg whose replans outnumber max_plans while the base keeps getting closer.
#include "server/autonomy/missions/transfer_objects_behavior.h"

#include <cmath>
#include <cstdio>
#include <numbers>

#include <gtest/gtest.h>

#include "tests/unit/autonomy/synthetic_world.h"

namespace youbot::autonomy::missions {
namespace {

std::vector<TableReport> Tables() {
  TableReport a;
  a.id = "table-1";
  a.center = {2.0, 0.0};
  a.radius = 0.4;
  a.height = 0.185;
  a.kind = TableKind::kEasy;
  TableReport b = a;
  b.id = "table-2";
  b.center = {-2.0, 0.0};
  b.kind = TableKind::kEmpty;
  return {a, b};
}

TEST(TransferObjectsBehaviorTest, FailsAtOnceWithoutTables) {
  TransferObjectsBehavior b({}, {}, {"table-1", "table-2"}, 0.0);
  EXPECT_EQ(b.status().state, BehaviorState::kFailed);
  EXPECT_NE(b.status().error.find("IdentifyTables"), std::string::npos) << b.status().error;
}

TEST(TransferObjectsBehaviorTest, FailsOnAnUnknownOrRepeatedId) {
  TransferObjectsBehavior unknown({}, Tables(), {"table-1", "table-9"}, 0.0);
  EXPECT_EQ(unknown.status().state, BehaviorState::kFailed);
  EXPECT_NE(unknown.status().error.find("table-9"), std::string::npos);
  EXPECT_NE(unknown.status().error.find("table-1, table-2"), std::string::npos) << unknown.status().error;
  TransferObjectsBehavior same({}, Tables(), {"table-1", "table-1"}, 0.0);
  EXPECT_EQ(same.status().state, BehaviorState::kFailed);
}

TEST(TransferObjectsBehaviorTest, CancelWithTheArmHomeEndsAtOnce) {
  TransferObjectsBehavior b({}, Tables(), {"table-1", "table-2"}, 0.0);
  ASSERT_EQ(b.status().state, BehaviorState::kRunning);
  mapping::Mapper mapper;
  SensorFrame s;
  TransferTickInput input;
  input.sensors = &s;
  b.Cancel();
  const CommandFrame c = b.Tick(input, mapper);
  EXPECT_EQ(b.status().state, BehaviorState::kCanceled);
  EXPECT_EQ(c.base.forward, 0.0);
  EXPECT_EQ(c.base.lateral, 0.0);
  EXPECT_EQ(c.base.yaw_rate, 0.0);
}

TEST(TransferObjectsBehaviorTest, CancelWithTheArmOutHomesItFirst) {
  TransferObjectsBehavior b({}, Tables(), {"table-1", "table-2"}, 0.0);
  mapping::Mapper mapper;
  SensorFrame s;
  s.arm.joints = {0.3, 0.4, 0.5, 0.3, 0.0};
  TransferTickInput input;
  input.sensors = &s;
  b.Cancel();
  bool opened = false;
  int ticks = 0;
  // The arm follows its targets at once (an ideal servo).
  for (; ticks < 400 && b.status().state == BehaviorState::kRunning; ++ticks) {
    s.time = input.time = 0.05 * ticks;
    const CommandFrame c = b.Tick(input, mapper);
    EXPECT_EQ(c.base.forward, 0.0);
    EXPECT_EQ(c.base.yaw_rate, 0.0);
    if (b.status().state == BehaviorState::kRunning) {
      EXPECT_EQ(b.status().phase, "stowing (canceling)");
    }
    if (c.gripper_closed && !*c.gripper_closed) opened = true;
    if (c.arm_targets) s.arm.joints = *c.arm_targets;
  }
  EXPECT_EQ(b.status().state, BehaviorState::kCanceled);
  EXPECT_TRUE(opened);
  EXPECT_GT(ticks, 5);
  for (double q : s.arm.joints) EXPECT_NEAR(q, 0.0, 1e-6);
}

// ---- Navigation legs in a kinematic world ----------------------------------------------

// A 10 x 4 m room, the source table at (8.5, 2), the target at (1.5, 2).
testing::WorldLayout Room(const Eigen::Vector3d& start) {
  testing::WorldLayout w;
  w.min = {0, 0};
  w.max = {10, 4};
  testing::AddWall(&w, {0, 0}, {10, 0});
  testing::AddWall(&w, {10, 0}, {10, 4});
  testing::AddWall(&w, {10, 4}, {0, 4});
  testing::AddWall(&w, {0, 4}, {0, 0});
  w.tables = {{{8.5, 2.0}, 0.4}, {{1.5, 2.0}, 0.4}};
  w.start = start;
  return w;
}

std::vector<TableReport> RoomTables() {
  std::vector<TableReport> t = Tables();
  t[0].center = {8.5, 2.0};
  t[1].center = {1.5, 2.0};
  return t;
}

struct LegResult {
  bool docking = false;  // the leg ended at the staging pose and docking began
  BehaviorStatus status;
  int plans = 0;         // plan_version changes while approaching
  double distance = 0.0; // m from the base to the source's staging ring at the end
};

// Maps the room, then ticks the behaviour on the
// kinematic base (GPS pose) until it starts docking, ends, or `limit` s pass.
// As after an exploration: scans all round from a few places, the base's own footprint
// seen from elsewhere (only the table tops stay unknown, and the tables' far sides).
void MapRoom(mapping::Mapper* mapper) {
  for (const Eigen::Vector2d& at : {Eigen::Vector2d(3.0, 1.0), Eigen::Vector2d(3.0, 3.0), Eigen::Vector2d(5.5, 1.0),
                                    Eigen::Vector2d(5.5, 3.0), Eigen::Vector2d(7.0, 0.8), Eigen::Vector2d(7.0, 3.2)}) {
    for (int k = 0; k < 8; ++k) {
      testing::SyntheticWorld look(Room({at.x(), at.y(), k * std::numbers::pi / 4}));
      const SensorFrame f = look.Sensors();
      mapper->Insert(*f.scan, look.pose());
    }
    mapper->ClearFootprint({at.x(), at.y(), 0.0});
  }
}

TEST(TransferObjectsBehaviorTest, StagingPosesOfAMappedTableLieOutsideTheLethalBand) {
  // The costmap's lethal radius (0.37 m from an obstacle cell centre, and as far from a
  // never-seen cell such as the table top) against the staging offsets: on the mapped
  // side of the source table every staging pose is traversable and cheaper than the
  // circumscribed cost (PlanLeg's test); the dock pose itself is not (docking is closed
  // loop, not planned).
  mapping::Mapper mapper;
  MapRoom(&mapper);
  const auto& costmap = mapper.costmap();
  const auto& g = costmap.geometry();
  const TransferObjectsOptions o;
  const manipulation::TableEstimate table{{8.5, 2.0}, 0.4, 0.185};
  for (double bearing = 2.4; bearing <= 3.9; bearing += 0.3) {
    for (double offset : o.staging_offsets) {
      const Eigen::Vector3d pose = manipulation::StagingPose(table, bearing, offset, {}, o.dock);
      const int cell = g.Index(g.CellAt(pose.head<2>()));
      EXPECT_TRUE(costmap.IsTraversable(cell)) << "bearing " << bearing << " offset " << offset;
      EXPECT_LT(costmap.cost(cell), costmap.circumscribed_cost()) << "bearing " << bearing << " offset " << offset;
      if (bearing == 2.4) {
        std::printf("offset %.2f m: %.3f m from the table centre, cost %d (circumscribed %d)\n", offset,
                    (pose.head<2>() - table.center).norm(), costmap.cost(cell), costmap.circumscribed_cost());
      }
    }
    const Eigen::Vector3d dock = manipulation::DockPose(table, bearing, {}, o.dock);
    EXPECT_FALSE(costmap.IsTraversable(g.Index(g.CellAt(dock.head<2>())))) << "bearing " << bearing;
  }
}

// `phantom_from`..`phantom_to` (s): the scans inserted show a wall across the room at x = 5
// that is not there (as a scan taken with a wrong pose can), so the map blocks every path
// to the source table until later scans clear it.
LegResult RunLeg(const TransferObjectsOptions& options, const Eigen::Vector3d& start, double limit,
                 double phantom_from = -1.0, double phantom_to = -1.0) {
  mapping::Mapper mapper;
  MapRoom(&mapper);
  testing::SyntheticWorld world(Room(start));
  TransferObjectsBehavior b(options, RoomTables(), {"table-1", "table-2"}, 0.0);
  LegResult r;
  BaseVelocity previous;
  uint64_t version = b.plan_version();
  for (int tick = 0; tick * 0.05 < limit && b.status().state == BehaviorState::kRunning; ++tick) {
    SensorFrame s = world.Sensors();
    if (world.time() >= phantom_from && world.time() < phantom_to) {
      testing::WorldLayout ghost = Room(world.pose());
      testing::AddWall(&ghost, {5.0, 0.0}, {5.0, 4.0});
      testing::SyntheticWorld seen(ghost);
      mapper.Insert(*seen.Sensors().scan, world.pose());
    } else {
      mapper.Insert(*s.scan, world.pose());
    }
    TransferTickInput input;
    input.time = world.time();
    input.pose = world.pose();
    input.previous = previous;
    input.measured = previous;
    input.sensors = &s;
    const CommandFrame c = b.Tick(input, mapper);
    if (b.plan_version() != version) {
      version = b.plan_version();
      if (b.goal()) ++r.plans;
    }
    if (b.status().phase == "docking") {
      r.docking = true;
      break;
    }
    world.Apply(c.base, 0.05);
    previous = c.base;
  }
  r.status = b.status();
  r.distance = (world.pose().head<2>() - Eigen::Vector2d(8.5, 2.0)).norm();
  return r;
}

TEST(TransferObjectsBehaviorTest, ReachesAStagingPoseThatLiesBehindTheBase) {
  // The first dock faces the robot's side of the source table; its staging pose (0.35 m
  // out) lies about 0.45 m behind a base that faces away from the table. The last stretch
  // of a path is shorter than the follower's face_travel_distance: the base used to keep
  // its yaw there and the blind-sector limit held it still until the replans ran out.
  const LegResult r = RunLeg({}, {7.1, 2.1, std::numbers::pi}, 60.0);
  EXPECT_TRUE(r.docking) << r.status.phase << ": " << r.status.error;
  EXPECT_EQ(r.status.state, BehaviorState::kRunning) << r.status.error;
}

TEST(TransferObjectsBehaviorTest, ReplansWhileTheBaseGetsCloserDoNotSpendTheBudget) {
  // A stuck_timeout shorter than the time to cover stuck_progress at speed: the leg
  // replans every second or so while the base drives steadily to the source. The budget
  // (max_plans) counts replans without progress: these must not fail the leg.
  TransferObjectsOptions o;
  o.stuck_timeout = 1.0;
  o.stuck_progress = 0.6;
  o.max_plans = 3;
  const LegResult r = RunLeg(o, {2.5, 0.8, 0.0}, 120.0);
  EXPECT_GT(r.plans, o.max_plans) << "the leg must replan more often than the budget";
  EXPECT_TRUE(r.docking) << r.status.phase << ": " << r.status.error;
  EXPECT_EQ(r.status.state, BehaviorState::kRunning) << r.status.error;
}

TEST(TransferObjectsBehaviorTest, ReplansWithoutProgressStillFailTheLeg) {
  // The budget still ends a leg that gets nowhere: a stuck_progress the base can never
  // make within stuck_timeout (it stops short, held by the tiny speed limit).
  TransferObjectsOptions o;
  o.follower.limits.max_speed = 0.01;
  o.stuck_timeout = 1.0;
  o.max_plans = 3;
  const LegResult r = RunLeg(o, {2.5, 0.8, 0.0}, 120.0);
  EXPECT_FALSE(r.docking);
  EXPECT_EQ(r.status.state, BehaviorState::kFailed);
  EXPECT_NE(r.status.error.find("no path to the source table"), std::string::npos) << r.status.error;
}

TEST(TransferObjectsBehaviorTest, APathBlockedForAMomentDoesNotFailTheLeg) {
  // Generated house 10 in mode NONE: on the way back to the source the leg failed "no path
  // to the source table" 0.7 s after its path was found blocked; the replans (or failed
  // plans) came one per tick and spent max_plans at once. Here the map shows a wall that is
  // not there for 1 s of driving; scans clear it within a few seconds of standing still.
  const LegResult r = RunLeg({}, {2.5, 0.8, 0.0}, 120.0, 2.0, 3.0);
  EXPECT_TRUE(r.docking) << r.status.phase << ": " << r.status.error;
  EXPECT_EQ(r.status.state, BehaviorState::kRunning) << r.status.error;
  // A wall that stays fails the leg, after max_plans attempts replan_wait apart.
  const TransferObjectsOptions o;
  const LegResult stays = RunLeg(o, {2.5, 0.8, 0.0}, 120.0, 2.0, 1e9);
  EXPECT_FALSE(stays.docking);
  EXPECT_EQ(stays.status.state, BehaviorState::kFailed);
  EXPECT_NE(stays.status.error.find("no path to the source table"), std::string::npos) << stays.status.error;
}

TEST(TransferObjectsBehaviorTest, CarriesAnObjectTravellingForward) {
  // Generated house 9, hard table: the base crossed a doorway sideways, the stowed object
  // (0.4 m ahead of the base centre, beyond the footprint the costmap keeps clear) hit the
  // door frame and fell. Holding an object, a path off to the side is driven facing it,
  // turning no faster than the carry limit.
  const TransferObjectsOptions o;
  for (bool holding : {false, true}) {
    control::HolonomicPathFollower follower(LegFollowerOptions(o, holding));
    follower.SetPath({{0.0, 0.0}, {0.0, 4.0}});
    Eigen::Vector3d pose(0.0, 0.0, 0.0);
    BaseVelocity previous;
    double fastest_turn = 0.0;
    for (int tick = 0; tick < 100; ++tick) {
      previous = follower.Compute(pose, previous, 2.0, 0.05);
      fastest_turn = std::max(fastest_turn, std::abs(previous.yaw_rate));
      const double c = std::cos(pose.z()), s = std::sin(pose.z());
      pose += 0.05 * Eigen::Vector3d(c * previous.forward - s * previous.lateral,
                                     s * previous.forward + c * previous.lateral, previous.yaw_rate);
    }
    if (holding) {
      EXPECT_EQ(follower.state().travel_axis, 0);
      EXPECT_NEAR(pose.z(), std::numbers::pi / 2, 0.2);
      // A held object fell in a 0.84 rad/s turn: turns while holding stay gentle.
      EXPECT_LE(fastest_turn, o.carry.yaw_rate + 1e-9);
    } else {
      EXPECT_NE(follower.state().travel_axis, 0);  // empty-handed it goes sideways
      EXPECT_NEAR(pose.z(), 0.0, 0.2);
    }
  }
}

}  // namespace
}  // namespace youbot::autonomy::missions
