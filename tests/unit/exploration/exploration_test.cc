// Frontier exploration on synthetic grids: frontier detection and clustering (small
// clusters dropped), the evaluation of clusters into reachable goal candidates (path
// length, information gain, the blacklist), and the three goal strategies: ours
// (information gain against path length and turning, with hysteresis), nearest frontier,
// and the source report's lidar-ahead.
#include <algorithm>
#include <array>
#include <cmath>
#include <random>
#include <string>
#include <functional>
#include <numbers>

#include <gtest/gtest.h>

#include "server/autonomy/exploration/exploration_strategy.h"
#include "server/autonomy/exploration/frontier_detector.h"
#include "server/autonomy/exploration/frontier_evaluator.h"
#include "tests/unit/mapping/test_grids.h"

namespace youbot::autonomy::exploration {
namespace {

using testing::TestGrid;

// Sets every cell from a function of (x, y): '#' occupied, '.' free, '?' left unknown.
void Paint(TestGrid* t, const std::function<char(int, int)>& cell) {
  for (int y = 0; y < t->height(); ++y)
    for (int x = 0; x < t->width(); ++x) {
      const char c = cell(x, y);
      if (c == '#') t->SetOccupied(x, y);
      if (c == '.') t->SetFree(x, y);
    }
}

bool In(int x, int y, int x0, int y0, int x1, int y1) { return x >= x0 && x <= x1 && y >= y0 && y <= y1; }

TEST(FrontierDetector, FrontiersAreUnknownCellsNextToFreeOnes) {
  TestGrid t(30);  // 60 x 60
  t.FillFree(20, 20, 39, 39);
  const auto frontiers = FindFrontiers(t.grid());
  ASSERT_EQ(frontiers.size(), 1u) << "the ring around a free square is one 8-connected cluster";
  // The 4-neighbours of the square: 4 sides of 20 cells (corners are not 4-adjacent).
  EXPECT_EQ(frontiers[0].size(), 80);
  for (int c : frontiers[0].cells) EXPECT_TRUE(IsFrontierCell(t.grid(), c));
  EXPECT_NEAR((frontiers[0].centroid - t.geometry().CenterOf(Eigen::Vector2i(29, 29))).norm(), 0.05, 0.06);
  // Every frontier cell of the grid is in the cluster.
  int count = 0;
  for (int i = 0; i < t.geometry().size(); ++i) count += IsFrontierCell(t.grid(), i);
  EXPECT_EQ(count, 80);
}

TEST(FrontierDetector, ClustersOpeningsAndDropsSmallOnes) {
  TestGrid t(30);
  // A walled room with a wide opening (12 cells) on top, a narrow one (3 cells) on the
  // left, and a one-cell unknown hole inside.
  Paint(&t, [](int x, int y) {
    if (In(x, y, 10, 10, 40, 40)) {
      if (y == 40 && x >= 20 && x < 32) return '.';
      if (x == 10 && y >= 25 && y < 28) return '.';
      if (x == 10 || x == 40 || y == 10 || y == 40) return '#';
      if (x == 30 && y == 30) return '?';
      return '.';
    }
    return '?';
  });
  FrontierOptions options;
  options.min_cluster_size = 8;
  const auto frontiers = FindFrontiers(t.grid(), options);
  ASSERT_EQ(frontiers.size(), 1u) << "the 3-cell opening and the hole are too small to matter";
  EXPECT_EQ(frontiers[0].size(), 12);
  const Eigen::Vector2d opening = t.geometry().CenterOf(Eigen::Vector2i(25, 41)) + Eigen::Vector2d(0.025, 0.0);
  EXPECT_NEAR((frontiers[0].centroid - opening).norm(), 0.0, 0.03);
  options.min_cluster_size = 1;
  EXPECT_EQ(FindFrontiers(t.grid(), options).size(), 3u);
  // Diagonal contact joins clusters (8-connectivity).
  TestGrid d(10);
  d.SetFree(5, 5);
  d.SetFree(6, 6);
  FrontierOptions all;
  all.min_cluster_size = 1;
  EXPECT_EQ(FindFrontiers(d.grid(), all).size(), 1u);
  // An unknown grid has none.
  TestGrid empty(10);
  EXPECT_TRUE(FindFrontiers(empty.grid(), all).empty());
}

// Room A (the robot's, 3 m square) opens at the top onto a large unknown area and on
// the left onto a small unknown pocket; room B opens onto unknown space too but joins
// room A only by a 0.3 m gap the base cannot pass.
class Rooms : public ::testing::Test {
 protected:
  void SetUp() override {
    Paint(&t, [](int x, int y) {
      // Big unknown region above room A.
      if (In(x, y, 20, 72, 80, 155)) return '?';
      // The pocket left of room A: 10 x 10 cells.
      if (In(x, y, 0, 30, 9, 39)) return '?';
      if (In(x, y, 10, 10, 70, 71)) {
        if (y == 71 && x >= 30 && x < 50) return '.';  // the top opening, 1 m
        if (x == 10 && y >= 30 && y < 40) return '.';  // the pocket's opening, 0.5 m
        if (x == 10 || x == 70 || y == 10 || y == 71) return '#';
        return '.';
      }
      if (In(x, y, 71, 38, 89, 42)) {
        if (y == 40) return '.';  // the gap: 1 free row between walls, 0.05 m... (and
        return '#';               // inflation closes it for the base)
      }
      if (In(x, y, 90, 10, 150, 71)) {
        if (y == 71 && x >= 110 && x < 130) return '?';
        if (x == 90 || x == 150 || y == 10 || y == 71) return '#';
        if (x >= 110 && x < 130 && y == 70) return '.';
        return '.';
      }
      if (In(x, y, 110, 72, 130, 155)) return '?';
      return '#';
    });
    // Open the gap through both walls.
    t.SetFree(70, 40);
    t.SetFree(90, 40);
    costmap = t.Costmap();
    frontiers = FindFrontiers(t.grid());
    robot = t.geometry().CenterOf(Eigen::Vector2i(40, 40));
  }

  int FrontierNear(int x, int y) const {
    const Eigen::Vector2d p = t.geometry().CenterOf(Eigen::Vector2i(x, y));
    for (size_t i = 0; i < frontiers.size(); ++i) {
      if ((frontiers[i].centroid - p).norm() < 0.6) return static_cast<int>(i);
    }
    return -1;
  }

  TestGrid t{80};  // 160 x 160 cells, 8 m
  mapping::InflationCostmap costmap;
  std::vector<Frontier> frontiers;
  Eigen::Vector2d robot;
};

TEST_F(Rooms, OnlyReachableFrontiersBecomeCandidates) {
  const int top = FrontierNear(40, 72);
  const int pocket = FrontierNear(9, 35);
  const int far_room = FrontierNear(120, 72);
  ASSERT_GE(top, 0);
  ASSERT_GE(pocket, 0);
  ASSERT_GE(far_room, 0);
  FrontierEvaluator evaluator;
  const auto candidates = evaluator.Evaluate(t.grid(), costmap, frontiers, robot, {});
  auto find = [&](int frontier) {
    return std::find_if(candidates.begin(), candidates.end(),
                        [&](const FrontierCandidate& c) { return c.frontier == frontier; });
  };
  ASSERT_NE(find(top), candidates.end());
  ASSERT_NE(find(pocket), candidates.end());
  EXPECT_EQ(find(far_room), candidates.end()) << "room B is behind a gap the base cannot pass";
  const FrontierCandidate& c = *find(top);
  // The goal is a traversable cell near the frontier, reached by a path no shorter than
  // the straight line.
  EXPECT_TRUE(costmap.IsTraversable(costmap.geometry().Index(costmap.geometry().CellAt(c.goal))));
  EXPECT_LE((c.goal - frontiers[top].centroid).norm(), evaluator.options().view_radius + 0.6);
  EXPECT_GE(c.path_length, c.straight_distance - 1e-6);
  EXPECT_GT(c.path_length, 0.5);
  EXPECT_FALSE(c.viewpoints.empty());
  // The big unknown area beyond the top opening promises more than the small pocket.
  EXPECT_GT(c.information_gain, find(pocket)->information_gain);
  EXPECT_GT(find(pocket)->information_gain, 0.0);
}

// The Dijkstra that stops at the farthest viewpoint gives the candidates of the full one.
void ExpectSameCandidates(const mapping::LogOddsGrid& grid, const mapping::InflationCostmap& costmap,
                          const std::vector<Frontier>& frontiers, const Eigen::Vector2d& robot,
                          const std::string& where) {
  FrontierEvaluatorOptions full_options;
  full_options.stop_at_viewpoints = false;
  FrontierEvaluator full(full_options);
  FrontierEvaluator bounded;
  ASSERT_TRUE(bounded.options().stop_at_viewpoints);
  const auto a = full.Evaluate(grid, costmap, frontiers, robot, {});
  const auto b = bounded.Evaluate(grid, costmap, frontiers, robot, {});
  ASSERT_EQ(a.size(), b.size()) << where;
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].frontier, b[i].frontier) << where;
    EXPECT_EQ(a[i].goal, b[i].goal) << where;
    EXPECT_FLOAT_EQ(a[i].path_length, b[i].path_length) << where;
    EXPECT_EQ(a[i].information_gain, b[i].information_gain) << where;
    EXPECT_EQ(a[i].viewpoints, b[i].viewpoints) << where;
    // The planner reads the goal's path off the field: settled, with the same distance.
    const auto& g = costmap.geometry();
    const int goal = g.Index(g.CellAt(b[i].goal));
    EXPECT_TRUE(bounded.field().settled(goal)) << where;
    EXPECT_EQ(bounded.field().PathTo(goal).size(), full.field().PathTo(goal).size()) << where;
  }
}

TEST_F(Rooms, StoppingAtTheFarthestViewpointGivesTheSameCandidates) {
  ExpectSameCandidates(t.grid(), costmap, frontiers, robot, "rooms");
  // Random clutter with unknown patches: many small frontiers at all distances.
  int evaluated = 0;
  for (uint32_t seed = 1; seed <= 10; ++seed) {
    TestGrid r(40);
    std::mt19937 rng(seed);
    std::bernoulli_distribution wall(0.02), unknown(0.004);
    std::uniform_int_distribution<int> size(2, 6);
    Paint(&r, [&](int x, int y) { return x == 0 || y == 0 || wall(rng) ? '#' : '.'; });
    TestGrid u(40);
    // Unknown patches: a fresh grid painted the same way except in the patches.
    std::vector<std::array<int, 3>> patches;
    for (int y = 0; y < r.height(); ++y)
      for (int x = 0; x < r.width(); ++x)
        if (unknown(rng)) patches.push_back({x, y, size(rng)});
    Paint(&u, [&](int x, int y) {
      for (const auto& p : patches)
        if (std::abs(x - p[0]) <= p[2] && std::abs(y - p[1]) <= p[2]) return '?';
      const auto& g = r.geometry();
      return r.grid().IsOccupied(g.Index(x, y)) ? '#' : '.';
    });
    const auto fs = FindFrontiers(u.grid(), FrontierOptions{1});
    if (fs.size() < 3) continue;
    const Eigen::Vector2d start = u.geometry().CenterOf(Eigen::Vector2i(40, 40));
    ExpectSameCandidates(u.grid(), u.Costmap(), fs, start, "seed " + std::to_string(seed));
    ++evaluated;
  }
  EXPECT_GE(evaluated, 8);
}

TEST_F(Rooms, BlacklistedPlacesAreNotCandidates) {
  const int top = FrontierNear(40, 72);
  FrontierEvaluator evaluator;
  const auto before = evaluator.Evaluate(t.grid(), costmap, frontiers, robot, {});
  const size_t n = before.size();
  ASSERT_GE(n, 2u);
  // Blacklist the whole top opening: its candidate disappears, the pocket remains.
  const std::vector<BlacklistEntry> blacklist{{frontiers[top].centroid, 1.5}};
  const auto after = evaluator.Evaluate(t.grid(), costmap, frontiers, robot, blacklist);
  EXPECT_EQ(after.size(), n - 1);
  for (const auto& c : after) EXPECT_NE(c.frontier, top);
  // A small blacklist entry at the goal only moves the goal to another viewpoint.
  const auto it = std::find_if(before.begin(), before.end(), [&](const auto& c) { return c.frontier == top; });
  const auto moved = evaluator.Evaluate(t.grid(), costmap, frontiers, robot, {{it->goal, 0.2}});
  const auto again = std::find_if(moved.begin(), moved.end(), [&](const auto& c) { return c.frontier == top; });
  ASSERT_NE(again, moved.end());
  EXPECT_GT((again->goal - it->goal).norm(), 0.2);
}

// Hand-made candidates for the strategies.
FrontierCandidate Candidate(int frontier, Eigen::Vector2d goal, double path, double gain, int size = 20) {
  FrontierCandidate c;
  c.frontier = frontier;
  c.size = size;
  c.goal = goal;
  c.centroid = goal + Eigen::Vector2d(0.3, 0.0);
  c.path_length = path;
  c.straight_distance = goal.norm();
  c.information_gain = gain;
  c.viewpoints = {goal};
  return c;
}

ExplorationContext Context(const std::vector<Frontier>* frontiers, const std::vector<FrontierCandidate>* candidates,
                           double yaw = 0.0) {
  ExplorationContext context;
  context.frontiers = frontiers;
  context.candidates = candidates;
  context.robot_pose = Eigen::Vector3d(0, 0, yaw);
  return context;
}

TEST(Strategies, EachChoosesByItsOwnRule) {
  const std::vector<Frontier> frontiers(3);
  // 0: near, small gain, ahead; 1: a bit farther, large gain, ahead; 2: far, behind.
  const std::vector<FrontierCandidate> candidates{Candidate(0, {1.0, 0.2}, 1.0, 0.5),
                                                  Candidate(1, {2.5, -0.3}, 2.6, 8.0),
                                                  Candidate(2, {-3.0, 0.0}, 3.0, 9.0)};
  const auto context = Context(&frontiers, &candidates);
  NearestFrontierStrategy nearest;
  EXPECT_EQ(nearest.Select(context)->candidate, 0);
  InformationGainStrategy gain;
  EXPECT_EQ(gain.Select(context)->candidate, 1) << "a little farther for much more gain";
  // Facing the other way, the big frontier behind the base wins over the one now behind.
  const auto facing_back = Context(&frontiers, &candidates, std::numbers::pi);
  EXPECT_EQ(gain.Select(facing_back)->candidate, 2);
  EXPECT_EQ(nearest.Select(facing_back)->candidate, 0) << "nearest ignores heading and gain";
  // Costs: lower is better, gain is capped, turning costs.
  EXPECT_LT(gain.Cost(context, candidates[1]), gain.Cost(context, candidates[0]));
  EXPECT_GT(gain.Cost(context, candidates[2]), gain.Cost(facing_back, candidates[2]));
  EXPECT_EQ(MakeExplorationStrategy("nearest_frontier")->name(), "nearest_frontier");
  EXPECT_EQ(MakeExplorationStrategy("lidar_ahead")->name(), "lidar_ahead");
  EXPECT_EQ(MakeExplorationStrategy("information_gain")->name(), "information_gain");
  EXPECT_EQ(MakeExplorationStrategy("")->name(), "information_gain");
  EXPECT_EQ(MakeExplorationStrategy("random"), nullptr);
}

TEST(Strategies, InformationGainKeepsItsGoalRatherThanSwitchBackAndForth) {
  const std::vector<Frontier> frontiers(2);
  std::vector<FrontierCandidate> candidates{Candidate(0, {2.0, 0.0}, 2.0, 4.0), Candidate(1, {2.0, 1.0}, 2.3, 4.5)};
  auto context = Context(&frontiers, &candidates);
  InformationGainStrategy gain;
  const int first = gain.Select(context)->candidate;
  // The other becomes slightly better: the current goal is kept (hysteresis).
  context.current_goal = candidates[first].goal;
  candidates[1 - first].path_length -= 0.4;
  EXPECT_EQ(gain.Select(context)->candidate, first);
  // Much better: it switches.
  candidates[1 - first].path_length -= 2.0;
  candidates[1 - first].information_gain += 6.0;
  EXPECT_EQ(gain.Select(context)->candidate, 1 - first);
}

TEST(Strategies, LidarAheadTakesTheFrontierCellNearestTheRayEnd) {
  TestGrid t(40);
  const auto& g = t.geometry();
  std::vector<Frontier> frontiers(2);
  for (int k = 0; k < 10; ++k) frontiers[0].cells.push_back(g.Index(60, 30 + k));  // ahead-right
  for (int k = 0; k < 10; ++k) frontiers[1].cells.push_back(g.Index(42 + k, 75));   // left, nearer
  std::vector<FrontierCandidate> candidates{Candidate(0, g.CenterOf(Eigen::Vector2i(55, 34)), 2.0, 1.0),
                                            Candidate(1, g.CenterOf(Eigen::Vector2i(46, 70)), 1.5, 9.0)};
  candidates[0].viewpoints = {g.CenterOf(Eigen::Vector2i(55, 30)), g.CenterOf(Eigen::Vector2i(55, 38))};
  ExplorationContext context = Context(&frontiers, &candidates);
  context.geometry = &g;
  // The straight-ahead ray ends at cell (61, 37): near the top of frontier 0.
  context.lidar_ahead = g.CenterOf(Eigen::Vector2i(61, 37));
  LidarAheadStrategy ahead;
  const auto choice = ahead.Select(context);
  ASSERT_TRUE(choice);
  EXPECT_EQ(choice->candidate, 0);
  EXPECT_NEAR((choice->look_at - g.CenterOf(Eigen::Vector2i(60, 37))).norm(), 0.0, 1e-9);
  EXPECT_NEAR((choice->goal - g.CenterOf(Eigen::Vector2i(55, 38))).norm(), 0.0, 1e-9)
      << "the viewpoint nearest that frontier cell";
  InformationGainStrategy gain;
  EXPECT_EQ(gain.Select(context)->candidate, 1);
  // No candidates: no goal.
  const std::vector<FrontierCandidate> none;
  EXPECT_FALSE(ahead.Select(Context(&frontiers, &none)));
  EXPECT_FALSE(gain.Select(Context(&frontiers, &none)));
}

}  // namespace
}  // namespace youbot::autonomy::exploration
