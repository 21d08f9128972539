// The explore behaviour's failure handling, driven tick by tick against synthetic worlds:
// a robot whose wheels spin in place recovers (backs off) and blacklists the goals it
// cannot reach, then ends the exploration instead of hanging or failing; a glass door
// (the lidar sees through, the base cannot pass) is given up the same way while the rest
// is explored; in an open house it ends only when no frontier is reachable; the
// strategies and planners are chosen by options JSON.
#include <cmath>
#include <memory>
#include <set>
#include <string>

#include <gtest/gtest.h>

#include "server/autonomy/autonomy.h"
#include "server/autonomy/autonomy_options.h"
#include "server/autonomy/control/safety_layer.h"
#include "server/autonomy/exploration/frontier_detector.h"
#include "server/autonomy/exploration/frontier_evaluator.h"
#include "server/autonomy/localization/localizer.h"
#include "server/autonomy/mapping/mapper.h"
#include "server/autonomy/missions/explore_behavior.h"
#include "tests/unit/autonomy/exploration_runner.h"
#include "tests/unit/autonomy/synthetic_world.h"

namespace youbot::autonomy::testing {
namespace {

// The facade's tick, by hand, so the test can look inside the behaviour.
struct Stack {
  explicit Stack(const std::string& json = "")
      : options(json.empty() ? AutonomyOptions{} : nlohmann::json::parse(json).get<AutonomyOptions>()),
        localizer(LocalizationMode::kGpsAlways, options.localization),
        mapper(options.mapping),
        safety(options.safety) {}

  // One tick; `move` false keeps the robot where it is (its wheels spin in place).
  BaseVelocity Tick(SyntheticWorld* world, bool move = true) {
    const SensorFrame sensors = world->Sensors();
    localizer.Update(sensors);
    const Eigen::Vector3d pose = localizer.estimate().pose;
    mapper.ClearFootprint(pose);
    mapper.Insert(*sensors.scan, pose);
    safety.AddScan(*sensors.scan, localizer.odometry().pose(), sensors.time);
    if (!explore) {
      explore = std::make_unique<missions::ExploreBehavior>(options.explore, ExploreOptions{}, sensors.time, 0.0);
    }
    missions::ExploreTickInput input;
    input.time = sensors.time;
    input.pose = pose;
    input.previous = previous;
    input.dt = 0.05;
    const BaseVelocity raw = explore->Tick(input, mapper, safety, localizer.odometry().distance_travelled());
    previous = safety.Limit(raw, localizer.odometry().pose());
    if (move) {
      world->Apply(previous, 0.05);
    } else {
      world->Apply({}, 0.05);  // time passes, nothing moves
    }
    return previous;
  }

  AutonomyOptions options;
  localization::Localizer localizer;
  mapping::Mapper mapper;
  control::SafetyLayer safety;
  std::unique_ptr<missions::ExploreBehavior> explore;
  BaseVelocity previous;
};

TEST(ExploreBehavior, StuckRobotRecoversBlacklistsUnreachableGoalsAndStillFinishes) {
  SyntheticWorld world(MakeHouse(10.0, 8.0, 3, 2, 1));
  Stack stack;
  double first_recovery = -1.0;
  bool backed_off = false;
  std::set<std::string> phases;
  while (world.time() < 400.0) {
    const BaseVelocity command = stack.Tick(&world, /*move=*/false);
    const auto& status = stack.explore->status();
    phases.insert(status.phase);
    if (status.phase == "recovering") {
      if (first_recovery < 0.0) first_recovery = world.time();
      backed_off = backed_off || std::hypot(command.forward, command.lateral) > 0.05;
    }
    ASSERT_NE(status.state, BehaviorState::kFailed) << status.error;
    if (status.state != BehaviorState::kRunning) break;
  }
  const auto& b = *stack.explore;
  EXPECT_EQ(b.status().state, BehaviorState::kSucceeded) << "an unreachable goal is never the end of the run";
  // No progress for stuck_timeout: the first recovery starts soon after.
  ASSERT_GT(first_recovery, 0.0);
  EXPECT_LT(first_recovery, stack.options.explore.stuck_timeout + 5.0);
  EXPECT_TRUE(backed_off) << "a recovery backs off";
  EXPECT_TRUE(phases.count("navigating"));
  EXPECT_GE(b.recoveries(), stack.options.explore.max_failures);
  EXPECT_FALSE(b.blacklist().empty());
  std::printf("stuck robot: done at %.1f s after %d recoveries, %zu blacklisted goals\n", world.time(), b.recoveries(),
              b.blacklist().size());
}

// Two rooms of 5 x 5 m with an open door between them, a table in the second.
WorldLayout TwoRooms() {
  WorldLayout w;
  w.min = {0, 0};
  w.max = {10, 5};
  AddWall(&w, {0, 0}, {10, 0});
  AddWall(&w, {10, 0}, {10, 5});
  AddWall(&w, {10, 5}, {0, 5});
  AddWall(&w, {0, 5}, {0, 0});
  AddWall(&w, {5, 0}, {5, 5}, {{2.5, 1.0}});
  w.tables.push_back({{7.5, 3.5}, 0.4});
  w.start = {2.0, 2.5, 0.3};
  return w;
}

TEST(ExploreBehavior, EndsOnlyWhenNoReachableFrontierIsLeft) {
  SyntheticWorld world(TwoRooms());
  Stack stack;
  while (world.time() < 600.0) {
    stack.Tick(&world);
    if (stack.explore->status().state != BehaviorState::kRunning) break;
  }
  const auto& b = *stack.explore;
  ASSERT_EQ(b.status().state, BehaviorState::kSucceeded) << b.status().error;
  EXPECT_EQ(world.contacts(), 0);
  EXPECT_GT(world.pose().x(), 5.0) << "it went through the door into the second room";
  // An independent look at the final map, with nothing blacklisted or visited: no
  // frontier cluster has a reachable viewpoint.
  const auto frontiers = exploration::FindFrontiers(stack.mapper.grid(), stack.options.explore.frontiers);
  exploration::FrontierEvaluator evaluator(stack.options.explore.evaluator);
  const auto candidates = evaluator.Evaluate(stack.mapper.grid(), stack.mapper.costmap(), frontiers,
                                             stack.localizer.estimate().pose.head<2>(), {});
  for (const auto& c : candidates) {
    ADD_FAILURE() << "reachable frontier left at (" << c.centroid.x() << ", " << c.centroid.y() << "), "
                  << c.size << " cells, path " << c.path_length << " m";
  }
  std::printf("two rooms: done at %.1f s, %zu frontier clusters left, none reachable\n", world.time(),
              frontiers.size());
}

// Two rooms of 5 x 5 m; the door between them is closed by glass.
WorldLayout GlassDoorHouse() {
  WorldLayout w;
  w.min = {0, 0};
  w.max = {10, 5};
  AddWall(&w, {0, 0}, {10, 0});
  AddWall(&w, {10, 0}, {10, 5});
  AddWall(&w, {10, 5}, {0, 5});
  AddWall(&w, {0, 5}, {0, 0});
  AddWall(&w, {5, 0}, {5, 5}, {{2.5, 1.0}});
  w.glass.push_back({{5.0, 1.9}, {5.0, 3.1}, 0.04});
  w.tables.push_back({{7.5, 3.5}, 0.4});
  w.start = {2.0, 2.5, 0.3};
  return w;
}

TEST(ExploreBehavior, GlassDoorIsGivenUpAndTheRestIsExplored) {
  SyntheticWorld world(GlassDoorHouse());
  Stack stack;
  while (world.time() < 600.0) {
    stack.Tick(&world);
    if (stack.explore->status().state != BehaviorState::kRunning) break;
  }
  const auto& b = *stack.explore;
  EXPECT_EQ(b.status().state, BehaviorState::kSucceeded) << b.status().error;
  EXPECT_GT(world.glass_blocks(), 0) << "it did try the door";
  EXPECT_GT(b.recoveries(), 0);
  EXPECT_FALSE(b.blacklist().empty());
  EXPECT_EQ(world.contacts(), 0);
  EXPECT_LT(world.pose().x(), 5.0) << "never through the glass";
  // The first room is mapped completely.
  const auto& g = stack.mapper.grid().geometry();
  const Eigen::Vector3d map_in_world = *stack.localizer.map_in_world();
  int cells = 0, known = 0;
  for (double x = 0.1; x < 4.9; x += 0.05) {
    for (double y = 0.1; y < 4.9; y += 0.05) {
      const Eigen::Vector2d m = localization::Between(map_in_world, Eigen::Vector3d(x, y, 0)).head<2>();
      ++cells;
      known += !stack.mapper.grid().IsUnknown(g.Index(g.CellAt(m)));
    }
  }
  EXPECT_GE(static_cast<double>(known) / cells, 0.99);
  std::printf("glass door: done at %.1f s, %d recoveries, %zu blacklisted, %d pushes against the glass\n",
              world.time(), b.recoveries(), b.blacklist().size(), world.glass_blocks());
}

TEST(ExploreBehavior, StrategiesAndPlannersAreChosenByOptionsJson) {
  struct Case {
    std::string json, strategy, planner;
  };
  for (const Case& c : {Case{"", "information_gain", "theta_star"},
                        Case{R"({"explore":{"strategy":"nearest_frontier"}})", "nearest_frontier", "theta_star"},
                        Case{R"({"explore":{"strategy":"lidar_ahead","planner":"visibility_graph"}})", "lidar_ahead",
                             "visibility_graph"}}) {
    Stack stack(c.json);
    SyntheticWorld world(MakeHouse(10.0, 8.0, 3, 2, 1));
    stack.Tick(&world);
    EXPECT_EQ(stack.explore->strategy_name(), c.strategy) << c.json;
    EXPECT_EQ(stack.explore->planner_name(), c.planner) << c.json;
    EXPECT_NO_THROW(Autonomy(LocalizationMode::kGpsAlways, c.json));
  }
  // Unknown names are refused when the options are read, not silently replaced.
  EXPECT_THROW(Autonomy(LocalizationMode::kGpsAlways, R"({"explore":{"strategy":"random_walk"}})"),
               std::invalid_argument);
  EXPECT_THROW(Autonomy(LocalizationMode::kGpsAlways, R"({"explore":{"planner":"rrt"}})"), std::invalid_argument);
  EXPECT_THROW(Autonomy(LocalizationMode::kGpsAlways, R"({"explore":{"reselect_period":0}})"), std::invalid_argument);
  EXPECT_THROW(Autonomy(LocalizationMode::kGpsAlways, "{not json"), std::invalid_argument);
}

TEST(ExploreBehavior, CancelStopsAtOnceAndMaxDurationFailsWithAReason) {
  SyntheticWorld world(MakeHouse(10.0, 8.0, 3, 2, 1));
  Stack stack;
  for (int i = 0; i < 60; ++i) stack.Tick(&world);
  EXPECT_EQ(stack.explore->status().state, BehaviorState::kRunning);
  stack.explore->Cancel();
  EXPECT_EQ(stack.explore->status().state, BehaviorState::kCanceled);
  const BaseVelocity after = stack.Tick(&world);
  EXPECT_EQ(after.forward, 0.0);
  EXPECT_EQ(after.lateral, 0.0);
  EXPECT_EQ(after.yaw_rate, 0.0);
  EXPECT_TRUE(stack.explore->path().empty());

  Autonomy autonomy(LocalizationMode::kGpsAlways);
  SyntheticWorld world2(MakeHouse(10.0, 8.0, 3, 2, 1));
  autonomy.Observe(world2.Sensors());
  autonomy.StartExplore({.max_duration = 5.0});
  while (world2.time() < 10.0 && autonomy.status().state == BehaviorState::kRunning) {
    const SensorFrame sensors = world2.Sensors();
    autonomy.Observe(sensors);
    world2.Apply(autonomy.Act(sensors).base, 0.05);
  }
  EXPECT_EQ(autonomy.status().state, BehaviorState::kFailed);
  EXPECT_NE(autonomy.status().error.find("max_duration"), std::string::npos);
}

}  // namespace
}  // namespace youbot::autonomy::testing
