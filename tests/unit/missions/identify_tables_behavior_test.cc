// IdentifyTablesBehavior on a kinematic base (tests/unit/autonomy's SyntheticWorld, GPS
// pose) with the safety layer between the behaviour and the wheels, as the facade has it:
// a base that ends an exploration with its nose at a wall and the table behind it can
// neither turn (the safety layer stops a corner swinging into the wall) nor drive off
// backwards (the follower never travels into the lidar's blind sector); it backs off and
// gets to the viewing pose.
#include "server/autonomy/missions/identify_tables_behavior.h"

#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>

#include <gtest/gtest.h>

#include "server/autonomy/control/safety_layer.h"
#include "tests/unit/autonomy/synthetic_world.h"

namespace youbot::autonomy::missions {
namespace {

// A 6 x 4 m room with one table at (1.5, 2).
testing::WorldLayout Room(const Eigen::Vector3d& start) {
  testing::WorldLayout w;
  w.min = {0, 0};
  w.max = {6, 4};
  testing::AddWall(&w, {0, 0}, {6, 0});
  testing::AddWall(&w, {6, 0}, {6, 4});
  testing::AddWall(&w, {6, 4}, {0, 4});
  testing::AddWall(&w, {0, 4}, {0, 0});
  w.tables = {{{1.5, 2.0}, 0.4}};
  w.start = start;
  return w;
}

// As after an exploration: scans all round from a few places.
void MapRoom(mapping::Mapper* mapper) {
  for (const Eigen::Vector2d& at : {Eigen::Vector2d(3.0, 1.0), Eigen::Vector2d(3.0, 3.0), Eigen::Vector2d(4.5, 2.0),
                                    Eigen::Vector2d(0.6, 0.6), Eigen::Vector2d(0.6, 3.4)}) {
    for (int k = 0; k < 8; ++k) {
      testing::SyntheticWorld look(Room({at.x(), at.y(), k * std::numbers::pi / 4}));
      mapper->Insert(*look.Sensors().scan, look.pose());
    }
    mapper->ClearFootprint({at.x(), at.y(), 0.0});
  }
}

TEST(IdentifyTablesBehaviorTest, BacksOffAWallItCannotTurnAtToReachAViewBehindIt) {
  // The nose 4.5 cm from the east wall's face at x = 5.95 (stop_margin is 4 cm), the table behind the base.
  const Eigen::Vector3d start(5.95 - testing::SyntheticWorld::kHalfLength - 0.045, 2.0, 0.0);
  mapping::Mapper mapper;
  MapRoom(&mapper);
  testing::SyntheticWorld world(Room(start));
  control::SafetyLayer safety;

  IdentifyTablesBehavior b({}, 0.0);
  BaseVelocity previous;
  bool scanning = false, backed_off = false;
  double closest = 1e9;  // m from the base centre to the view pose, the nearest it got
  for (int tick = 0; tick * 0.05 < 90.0 && b.status().state == BehaviorState::kRunning; ++tick) {
    const SensorFrame s = world.Sensors();
    mapper.Insert(*s.scan, world.pose());
    safety.AddScan(*s.scan, world.pose(), s.time);
    IdentifyTickInput input;
    input.time = world.time();
    input.pose = world.pose();
    input.previous = previous;
    input.measured = previous;
    input.sensors = &s;
    CommandFrame c = b.Tick(input, mapper, safety);
    const std::string& phase = b.status().phase;
    backed_off = backed_off || phase.rfind("backing off", 0) == 0;
    if (phase.rfind("scanning", 0) == 0) {
      scanning = true;
      break;
    }
    if (b.goal()) closest = std::min(closest, (world.pose().head<2>() - *b.goal()).norm());
    previous = safety.Limit(c.base, world.pose());
    world.Apply(previous, 0.05);
  }
  std::printf("at %.1f s: %s, %s, base (%.2f %.2f %.2f), %d contacts\n", world.time(), b.status().phase.c_str(),
              b.status().error.c_str(), world.pose().x(), world.pose().y(), world.pose().z(), world.contacts());
  EXPECT_TRUE(scanning) << "phase " << b.status().phase << ": " << b.status().error << "; closest to the view "
                        << closest << " m";
  EXPECT_TRUE(backed_off);
  EXPECT_EQ(world.contacts(), 0);
}

}  // namespace
}  // namespace youbot::autonomy::missions
