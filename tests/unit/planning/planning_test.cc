// Global planning on small random grids against a brute-force shortest path
// (Bellman-Ford relaxation on the 8-connected grid): the Dijkstra field and A* are
// exact under the cost model, Theta*'s any-angle path is never longer than the
// brute-force grid path (times a small factor when it trades length for clearance) and
// never crosses a blocked cell; the visibility-graph baseline; the path checker that
// triggers replans.
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "server/autonomy/mapping/costmap.h"
#include "server/autonomy/mapping/ray_tracer.h"
#include "server/autonomy/planning/grid_search.h"
#include "server/autonomy/planning/path_checker.h"
#include "server/autonomy/planning/theta_star_planner.h"
#include "server/autonomy/planning/visibility_graph_planner.h"
#include "tests/unit/mapping/test_grids.h"

namespace youbot::autonomy::planning {
namespace {

using mapping::InflationCostmap;
using testing::TestGrid;

constexpr double kInf = std::numeric_limits<double>::infinity();

// A costmap scaled to small grids: 5 cm cells, lethal 0.12 m, inflation 0.3 m.
mapping::CostmapOptions SmallCostmap() {
  mapping::CostmapOptions o;
  o.lethal_radius = 0.12;
  o.unknown_radius = 0.12;  // the same small robot: its unknown band is as wide as its lethal one
  o.circumscribed_radius = 0.15;
  o.inflation_radius = 0.3;
  o.cost_scaling_factor = 8.0;
  return o;
}

// Brute force: relax every edge of the 8-connected grid until nothing changes. The step
// into cell c costs len * (1 + weight * min(cost, 252) / 252) and is allowed when c is
// traversable (cost < kInscribed) and not on the grid's border.
std::vector<double> BruteForce(const InflationCostmap& costmap, int start, double weight) {
  const auto& g = costmap.geometry();
  std::vector<double> d(g.size(), kInf);
  d[start] = 0.0;
  const double res = g.resolution;
  bool changed = true;
  while (changed) {
    changed = false;
    for (int y = 1; y + 1 < g.height; ++y) {
      for (int x = 1; x + 1 < g.width; ++x) {
        const int c = g.Index(x, y);
        if (d[c] == kInf) continue;
        for (int dy = -1; dy <= 1; ++dy) {
          for (int dx = -1; dx <= 1; ++dx) {
            if (dx == 0 && dy == 0) continue;
            const int nx = x + dx, ny = y + dy;
            if (nx < 1 || ny < 1 || nx + 1 >= g.width || ny + 1 >= g.height) continue;
            const int n = g.Index(nx, ny);
            const uint8_t cost = costmap.cost(n);
            if (cost >= InflationCostmap::kInscribed) continue;
            const double step = (dx != 0 && dy != 0 ? std::sqrt(2.0) : 1.0) * res;
            const double nd = d[c] + step * (1.0 + weight * std::min<int>(cost, 252) / 252.0);
            if (nd < d[n] - 1e-12) {
              d[n] = nd;
              changed = true;
            }
          }
        }
      }
    }
  }
  return d;
}

struct Scenario {
  TestGrid grid{20};  // 40 x 40 cells, 2 m x 2 m
  InflationCostmap costmap{SmallCostmap()};
  int start = 0, goal = 0;
};

// Random obstacles, a start and a goal on traversable cells far apart.
bool MakeScenario(uint32_t seed, double density, Scenario* s) {
  s->grid.Random(density, seed);
  s->costmap = s->grid.Costmap(SmallCostmap());
  std::mt19937 rng(seed * 7 + 1);
  std::uniform_int_distribution<int> coordinate(1, s->grid.width() - 2);
  std::vector<int> open;
  for (int i = 0; i < s->costmap.geometry().size(); ++i) {
    const Eigen::Vector2i c = s->costmap.geometry().CellOf(i);
    if (c.minCoeff() >= 1 && c.x() + 1 < s->grid.width() && c.y() + 1 < s->grid.height() &&
        s->costmap.IsTraversable(i)) {
      open.push_back(i);
    }
  }
  if (open.size() < 10) return false;
  std::uniform_int_distribution<size_t> pick(0, open.size() - 1);
  for (int tries = 0; tries < 50; ++tries) {
    s->start = open[pick(rng)];
    s->goal = open[pick(rng)];
    const auto& g = s->costmap.geometry();
    if ((g.CellOf(s->start) - g.CellOf(s->goal)).cast<double>().norm() > 15) return true;
  }
  return false;
}

double GridPathLength(const mapping::GridGeometry& g, const std::vector<int>& cells) {
  double length = 0.0;
  for (size_t i = 1; i < cells.size(); ++i) length += (g.CenterOf(cells[i]) - g.CenterOf(cells[i - 1])).norm();
  return length;
}

double GridPathCost(const InflationCostmap& costmap, const std::vector<int>& cells, double weight) {
  const auto& g = costmap.geometry();
  double cost = 0.0;
  for (size_t i = 1; i < cells.size(); ++i) {
    const double step = (g.CenterOf(cells[i]) - g.CenterOf(cells[i - 1])).norm();
    cost += step * (1.0 + weight * std::min<int>(costmap.cost(cells[i]), 252) / 252.0);
  }
  return cost;
}

// Every cell of every segment's Bresenham raster is traversable (beyond the start's
// escape radius, where the robot may stand close to a wall).
void ExpectClear(const InflationCostmap& costmap, const Path& path, double escape_radius = 0.0) {
  const auto& g = costmap.geometry();
  ASSERT_GE(path.size(), 2u);
  for (size_t i = 1; i < path.size(); ++i) {
    for (const auto& c : mapping::LineCells(g.CellAt(path[i - 1]), g.CellAt(path[i]))) {
      if ((g.CenterOf(c) - path.front()).norm() <= escape_radius) continue;
      ASSERT_TRUE(g.Contains(c));
      ASSERT_TRUE(costmap.IsTraversable(g.Index(c)))
          << "segment " << i << " crosses cell (" << c.x() << ", " << c.y() << ") of cost "
          << int(costmap.cost(g.Index(c)));
    }
  }
}

TEST(GridSearch, DijkstraAndAStarAreExactAgainstBruteForce) {
  int compared = 0;
  for (uint32_t seed = 1; seed <= 40; ++seed) {
    Scenario s;
    if (!MakeScenario(seed, 0.015 + 0.001 * (seed % 10), &s)) continue;
    const GridSearchOptions options;  // the cost weight of the planners
    const auto truth = BruteForce(s.costmap, s.start, options.cost_weight);
    GridSearch search(options);
    search.Dijkstra(s.costmap, s.start);
    for (int i = 0; i < s.costmap.geometry().size(); ++i) {
      if (truth[i] == kInf) {
        ASSERT_FALSE(search.reached(i)) << "seed " << seed << " cell " << i;
      } else {
        ASSERT_TRUE(search.settled(i));
        ASSERT_NEAR(search.distance(i), truth[i], 1e-4 * (1.0 + truth[i])) << "seed " << seed << " cell " << i;
      }
    }
    // Early exit at a goal settles it with the same distance.
    GridSearch bounded(options);
    bounded.Dijkstra(s.costmap, s.start, s.goal);
    if (truth[s.goal] < kInf) {
      EXPECT_TRUE(bounded.settled(s.goal));
      EXPECT_NEAR(bounded.distance(s.goal), truth[s.goal], 1e-4 * (1.0 + truth[s.goal]));
      EXPECT_LE(bounded.expanded(), search.expanded());
    }
    const auto cells = search.AStar(s.costmap, s.start, s.goal);
    if (truth[s.goal] == kInf) {
      EXPECT_FALSE(cells) << "seed " << seed;
      continue;
    }
    ASSERT_TRUE(cells) << "seed " << seed;
    EXPECT_EQ(cells->front(), s.start);
    EXPECT_EQ(cells->back(), s.goal);
    EXPECT_NEAR(GridPathCost(s.costmap, *cells, options.cost_weight), truth[s.goal], 1e-4 * (1.0 + truth[s.goal]));
    for (size_t i = 1; i < cells->size(); ++i) {
      const Eigen::Vector2i step = s.costmap.geometry().CellOf((*cells)[i]) - s.costmap.geometry().CellOf((*cells)[i - 1]);
      ASSERT_LE(step.cwiseAbs().maxCoeff(), 1);
      ASSERT_TRUE(s.costmap.IsTraversable((*cells)[i]));
    }
    ++compared;
  }
  EXPECT_GE(compared, 25);
}

TEST(GridSearch, DijkstraToAllSettlesEveryTargetWithItsFullSearchDistance) {
  int compared = 0;
  for (uint32_t seed = 1; seed <= 30; ++seed) {
    Scenario s;
    if (!MakeScenario(seed, 0.015 + 0.001 * (seed % 10), &s)) continue;
    const GridSearchOptions options;
    GridSearch full(options);
    full.Dijkstra(s.costmap, s.start);
    // Random targets, reachable or not, some repeated.
    std::mt19937 rng(seed);
    std::uniform_int_distribution<int> cell(0, s.costmap.geometry().size() - 1);
    std::vector<int> targets;
    for (int k = 0; k < 12; ++k) targets.push_back(cell(rng));
    targets.push_back(targets.front());
    GridSearch bounded(options);
    bounded.DijkstraToAll(s.costmap, s.start, targets);
    for (int t : targets) {
      ASSERT_EQ(bounded.reached(t), full.reached(t)) << "seed " << seed << " cell " << t;
      ASSERT_EQ(bounded.settled(t), full.settled(t)) << "seed " << seed << " cell " << t;
      if (full.reached(t)) {
        ASSERT_FLOAT_EQ(bounded.distance(t), full.distance(t));
      }
    }
    EXPECT_LE(bounded.expanded(), full.expanded());
    // Near targets only: the search stops early.
    const auto& g = s.costmap.geometry();
    std::vector<int> near;
    for (int i = 0; i < g.size(); ++i) {
      if (full.reached(i) && full.distance(i) < 0.3f && i != s.start) near.push_back(i);
    }
    if (near.empty()) continue;
    bounded.DijkstraToAll(s.costmap, s.start, near);
    for (int t : near) ASSERT_FLOAT_EQ(bounded.distance(t), full.distance(t));
    EXPECT_LT(bounded.expanded(), full.expanded());
    ++compared;
  }
  EXPECT_GE(compared, 20);
}

TEST(ThetaStar, NeverLongerThanTheBruteForceGridPathAndNeverThroughABlockedCell) {
  int planned = 0, unreachable = 0;
  double worst_ratio = 0.0, ratio_sum = 0.0;
  for (uint32_t seed = 100; seed < 160; ++seed) {
    Scenario s;
    if (!MakeScenario(seed, 0.01 + 0.002 * (seed % 8), &s)) continue;
    const auto& g = s.costmap.geometry();
    const Eigen::Vector2d start = g.CenterOf(s.start);
    const Eigen::Vector2d goal = g.CenterOf(s.goal);
    const auto shortest = BruteForce(s.costmap, s.start, 0.0);  // geometric 8-connected length
    // Pure length (no clearance weight): any-angle beats the 8-connected optimum.
    ThetaStarOptions plain;
    plain.search.cost_weight = 0.0;
    ThetaStarPlanner plain_planner(plain);
    const auto plain_path = plain_planner.Plan(s.costmap, start, goal);
    // The defaults trade a little length for clearance.
    ThetaStarPlanner planner;
    const auto path = planner.Plan(s.costmap, start, goal);
    if (shortest[s.goal] == kInf) {
      EXPECT_FALSE(plain_path);
      EXPECT_FALSE(path);
      ++unreachable;
      continue;
    }
    ASSERT_TRUE(plain_path) << "seed " << seed;
    ASSERT_TRUE(path) << "seed " << seed;
    EXPECT_EQ(plain_path->front(), start);
    EXPECT_NEAR((plain_path->back() - goal).norm(), 0.0, 1e-9);
    const double straight = (goal - start).norm();
    EXPECT_GE(PathLength(*plain_path), straight - 1e-9);
    EXPECT_LE(PathLength(*plain_path), shortest[s.goal] + 1e-6) << "seed " << seed;
    // The any-angle bound: an 8-connected path is at most 1 / cos(pi / 8) (8.2%) longer
    // than the straight segments it follows, so no path that stays in free space can be
    // shorter than the brute-force optimum divided by that (less a cell for the ends).
    EXPECT_GE(PathLength(*plain_path), shortest[s.goal] * std::cos(M_PI / 8.0) - g.resolution) << "seed " << seed;
    EXPECT_LE(PathLength(*plain_path), GridPathLength(g, plain_planner.last_grid_path()) + 1e-6);
    const double ratio = PathLength(*path) / shortest[s.goal];
    worst_ratio = std::max(worst_ratio, ratio);
    // In random clutter the clearance weight makes detours around narrow gaps (the
    // length can grow at most by the factor 1 + cost_weight; in a house it does not, see
    // below); on average it stays close to the shortest.
    EXPECT_LE(ratio, 1.7) << "seed " << seed;
    ratio_sum += ratio;
    ExpectClear(s.costmap, *plain_path);
    ExpectClear(s.costmap, *path);
    ++planned;
  }
  EXPECT_GE(planned, 30);
  EXPECT_LE(ratio_sum / planned, 1.15);
  RecordProperty("worst_length_ratio", std::to_string(worst_ratio));
  std::printf("theta*: %d planned, %d unreachable, length / brute force: mean %.3f, worst %.3f\n", planned,
              unreachable, ratio_sum / planned, worst_ratio);
}

// Rooms with doors, as the houses have.
void Rooms(TestGrid* t) {
  t->FillFree(1, 1, t->width() - 2, t->height() - 2);
  t->FillOccupied(0, 0, t->width() - 1, 0);
  t->FillOccupied(0, t->height() - 1, t->width() - 1, t->height() - 1);
  t->FillOccupied(0, 0, 0, t->height() - 1);
  t->FillOccupied(t->width() - 1, 0, t->width() - 1, t->height() - 1);
  // A wall at x = 30 with a door at y 8..16, a wall at y = 40 with a door at x 44..52.
  t->FillOccupied(30, 0, 31, 7);
  t->FillOccupied(30, 17, 31, t->height() - 1);
  t->FillOccupied(32, 40, 43, 41);
  t->FillOccupied(53, 40, t->width() - 1, 41);
}

TEST(VisibilityGraph, FindsCornerHuggingPathsThroughDoors) {
  TestGrid t(32);  // 64 x 64 cells
  Rooms(&t);
  const InflationCostmap costmap = t.Costmap(SmallCostmap());
  const auto& g = costmap.geometry();
  const Eigen::Vector2d start = g.CenterOf(Eigen::Vector2i(8, 50));
  const Eigen::Vector2d goal = g.CenterOf(Eigen::Vector2i(55, 55));
  VisibilityGraphPlanner vg;
  const auto path = vg.Plan(costmap, start, goal);
  ASSERT_TRUE(path);
  ExpectClear(costmap, *path);
  ThetaStarOptions plain;
  plain.search.cost_weight = 0.0;
  ThetaStarPlanner theta(plain);
  const auto reference = theta.Plan(costmap, start, goal);
  ASSERT_TRUE(reference);
  // Shortest among the paths over inflated corners: no longer than the any-angle grid path.
  EXPECT_LE(PathLength(*path), PathLength(*reference) * 1.02);
  const auto shortest = BruteForce(costmap, g.Index(g.CellAt(start)), 0.0);
  EXPECT_LE(PathLength(*path), shortest[g.Index(g.CellAt(goal))] + 1e-6);
  // In a house, Theta* with its clearance weight is within a few percent of the shortest.
  ThetaStarPlanner default_planner;
  const auto with_clearance = default_planner.Plan(costmap, start, goal);
  ASSERT_TRUE(with_clearance);
  EXPECT_LE(PathLength(*with_clearance), shortest[g.Index(g.CellAt(goal))] * 1.1);
  ExpectClear(costmap, *with_clearance);
  // Its corners: traversable cells with a blocked diagonal neighbour.
  const auto corners = FindCorners(costmap);
  EXPECT_GT(corners.size(), 4u);
  for (int c : corners) EXPECT_TRUE(costmap.IsTraversable(c));
  // A walled-off goal has no path.
  TestGrid closed(16);
  closed.FillFree(1, 1, 30, 30);
  closed.FillOccupied(15, 0, 16, 31);
  const InflationCostmap closed_costmap = closed.Costmap(SmallCostmap());
  const auto& cg = closed_costmap.geometry();
  EXPECT_FALSE(vg.Plan(closed_costmap, cg.CenterOf(Eigen::Vector2i(5, 5)), cg.CenterOf(Eigen::Vector2i(25, 25))));
  ThetaStarPlanner default_theta;
  EXPECT_FALSE(
      default_theta.Plan(closed_costmap, cg.CenterOf(Eigen::Vector2i(5, 5)), cg.CenterOf(Eigen::Vector2i(25, 25))));
}

TEST(ThetaStar, ReadsThePathOffADijkstraFieldFromTheStart) {
  TestGrid t(32);
  Rooms(&t);
  const InflationCostmap costmap = t.Costmap(SmallCostmap());
  const auto& g = costmap.geometry();
  const Eigen::Vector2d start = g.CenterOf(Eigen::Vector2i(8, 50));
  const Eigen::Vector2d goal = g.CenterOf(Eigen::Vector2i(55, 55));
  ThetaStarPlanner planner;
  const auto planned = planner.Plan(costmap, start, goal);
  ASSERT_TRUE(planned);
  GridSearch field;
  field.Dijkstra(costmap, g.Index(g.CellAt(start)));
  const std::vector<int> planned_cells = planner.last_grid_path();
  const auto from_field = planner.PlanInField(field, costmap, start, goal);
  ASSERT_TRUE(from_field);
  // Both grid paths are optimal (they may differ between equal-cost ties).
  const double weight = GridSearchOptions{}.cost_weight;
  EXPECT_NEAR(GridPathCost(costmap, planner.last_grid_path(), weight), GridPathCost(costmap, planned_cells, weight),
              1e-4);
  EXPECT_NEAR(PathLength(*from_field), PathLength(*planned), 0.02 * PathLength(*planned));
  ExpectClear(costmap, *from_field);
  // A field from elsewhere is not used (the planner searches itself).
  GridSearch other;
  other.Dijkstra(costmap, g.Index(Eigen::Vector2i(10, 10)));
  const auto fallback = planner.PlanInField(other, costmap, start, goal);
  ASSERT_TRUE(fallback);
  EXPECT_NEAR(GridPathCost(costmap, planner.last_grid_path(), weight), GridPathCost(costmap, planned_cells, weight),
              1e-4);
}

TEST(ThetaStar, EscapesFromNearAWallAndSnapsABlockedGoal) {
  TestGrid t(20);
  t.FillFree(1, 1, 38, 38);
  t.FillOccupied(0, 0, 39, 0);
  const InflationCostmap costmap = t.Costmap(SmallCostmap());
  const auto& g = costmap.geometry();
  // The start is in the inscribed band of the wall at y = 0.
  const Eigen::Vector2d start = g.CenterOf(Eigen::Vector2i(20, 2));
  ASSERT_FALSE(costmap.IsTraversable(g.Index(g.CellAt(start))));
  // The goal too, near the same wall further on (beyond the start's escape radius): it is
  // moved to a traversable cell nearby.
  const Eigen::Vector2d goal = g.CenterOf(Eigen::Vector2i(36, 2));
  ASSERT_GT((goal - start).norm(), ThetaStarOptions{}.search.start_escape_radius);
  ThetaStarPlanner planner;
  const auto path = planner.Plan(costmap, start, goal);
  ASSERT_TRUE(path);
  EXPECT_EQ(path->front(), start);
  EXPECT_TRUE(costmap.IsTraversable(g.Index(g.CellAt(path->back()))));
  EXPECT_LT((path->back() - goal).norm(), ThetaStarOptions{}.search.goal_snap_radius + 1e-9);
  ExpectClear(costmap, *path, ThetaStarOptions{}.search.start_escape_radius);
}

TEST(PathChecker, DetectsNewObstaclesOnTheRestOfThePath) {
  TestGrid t(32);
  t.FillFree(1, 1, 62, 62);
  InflationCostmap costmap(SmallCostmap());
  costmap.Rebuild(t.grid());
  t.grid().TakeObstacleChanges();
  t.grid().TakeStateChanges();
  const auto& g = costmap.geometry();
  const Path path{g.CenterOf(Eigen::Vector2i(5, 10)), g.CenterOf(Eigen::Vector2i(30, 10)),
                  g.CenterOf(Eigen::Vector2i(30, 50))};
  const Eigen::Vector2d robot = g.CenterOf(Eigen::Vector2i(20, 10));  // on segment 0
  EXPECT_TRUE(PathIsClear(costmap, path, 0, robot, 0.1));
  auto add = [&](int x, int y) {
    t.SetOccupied(x, y);
    costmap.Update(t.grid(), t.grid().TakeObstacleChanges(), t.grid().TakeStateChanges());
  };
  // A wall behind the robot, on the part already driven: no replan.
  add(10, 10);
  EXPECT_TRUE(PathIsClear(costmap, path, 0, robot, 0.1));
  // A wall far ahead, on the second segment: replan.
  add(30, 40);
  EXPECT_FALSE(PathIsClear(costmap, path, 0, robot, 0.1));
  // ... unless the check looks only a short way ahead.
  EXPECT_TRUE(PathIsClear(costmap, path, 0, robot, 0.1, 1.0));
  // Inflation alone cuts the path: an obstacle cell beside it, within the lethal radius.
  TestGrid t2(32);
  t2.FillFree(1, 1, 62, 62);
  t2.SetOccupied(40, 12);  // 2 cells from the path at y = 10: inside the 0.12 m lethal radius
  const InflationCostmap inflated = t2.Costmap(SmallCostmap());
  const Path straight{g.CenterOf(Eigen::Vector2i(5, 10)), g.CenterOf(Eigen::Vector2i(60, 10))};
  EXPECT_FALSE(PathIsClear(inflated, straight, 0, straight.front(), 0.1));
  // Blocked cells within escape_radius of the robot are ignored (it may stand near a wall).
  const Path away{g.CenterOf(Eigen::Vector2i(40, 11)), g.CenterOf(Eigen::Vector2i(40, 40))};
  EXPECT_FALSE(PathIsClear(inflated, away, 0, away.front(), 0.0));
  EXPECT_TRUE(PathIsClear(inflated, away, 0, away.front(), 0.2));
}

}  // namespace
}  // namespace youbot::autonomy::planning
