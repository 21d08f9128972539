// Shortest paths on the costmap's 8-connected grid: the shared cost model, an A*
// search between two cells and a Dijkstra distance field from one cell to all.
//
// Moving between neighbouring cells costs step * (1 + cost_weight * c / 252), where
// step is the centre distance (res or sqrt(2) res) and c the entered cell's cost, so
// paths keep away from walls where there is room. A cell may be entered when its cost is
// below kInscribed; when the start itself is not traversable, inscribed cells within
// start_escape_radius of it may be entered too, so a robot standing close to a wall can
// drive away from it. Cells on the
// grid's border are never entered (so neighbours need no bounds checks).
//
// Dijkstra uses Dial's bucket queue (buckets as wide as the cheapest step, which makes
// it exact), A* a binary heap ordered by g + octile distance (consistent, so exact).
// Dijkstra can stop once a set of target cells is settled (their distances are then
// final; cells farther away are left unsettled).
#ifndef YOUBOT_SERVER_AUTONOMY_PLANNING_GRID_SEARCH_H_
#define YOUBOT_SERVER_AUTONOMY_PLANNING_GRID_SEARCH_H_

#include <cstdint>
#include <limits>
#include <optional>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "server/autonomy/mapping/costmap.h"

namespace youbot::autonomy::planning {

struct GridSearchOptions {
  double cost_weight = 3.0;            // extra cost per metre at cost 252, in metres
  double start_escape_radius = 0.6;    // m (out of the unknown band behind the robot at the start)
  double goal_snap_radius = 0.3;       // m, a blocked goal moves to a free cell this close

  bool operator==(const GridSearchOptions&) const = default;
};
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(GridSearchOptions, cost_weight, start_escape_radius,
                                                goal_snap_radius)

// Reusable search state: arrays sized to the grid, reset lazily by a stamp.
class GridSearch {
 public:
  explicit GridSearch(const GridSearchOptions& options = {});

  // A* from start to goal (cell indices); the cells of the optimal path, start first.
  std::optional<std::vector<int>> AStar(const mapping::InflationCostmap& costmap, int start, int goal);
  // Dijkstra from start to every reachable cell (or until `stop_at` is settled, or the
  // distances pass `max_distance`); afterwards distance()/parent() hold it.
  void Dijkstra(const mapping::InflationCostmap& costmap, int start, int stop_at = -1,
                float max_distance = std::numeric_limits<float>::infinity());
  // The same, stopping once every cell of `targets` is settled (or the reachable region
  // is exhausted): afterwards a target is settled exactly when it is reachable.
  void DijkstraToAll(const mapping::InflationCostmap& costmap, int start, const std::vector<int>& targets);
  // After a search: the path cost to `cell` (kUnreached when unreached) and the path.
  // For Dijkstra, a reached cell's distance is final once settled (always so after a full search).
  float distance(int cell) const { return mark_[cell] >= open_mark() ? g_[cell] : kUnreached; }
  bool reached(int cell) const { return mark_[cell] >= open_mark() && g_[cell] < kUnreached; }
  bool settled(int cell) const { return mark_[cell] == closed_mark(); }
  std::vector<int> PathTo(int cell) const;
  // The start cell and the grid of the last search.
  int source() const { return source_; }
  const mapping::GridGeometry& geometry() const { return geometry_; }
  // Cells settled by the last search.
  int expanded() const { return expanded_; }

  // True when the search may enter `cell` on a search from `start`.
  bool Enterable(const mapping::InflationCostmap& costmap, int start, int cell) const;
  // The cost of stepping into `cell` over `step` metres.
  double StepCost(const mapping::InflationCostmap& costmap, int cell, double step) const;
  // The nearest enterable cell to `cell` within goal_snap_radius, or nullopt.
  std::optional<int> Snap(const mapping::InflationCostmap& costmap, int start, int cell) const;

  const GridSearchOptions& options() const { return options_; }

  static constexpr float kUnreached = 1e30f;

 private:
  void Prepare(const mapping::InflationCostmap& costmap, int start);
  uint32_t open_mark() const { return 2 * current_; }
  uint32_t closed_mark() const { return 2 * current_ + 1; }
  // True when a search from the last start may enter `cell` at (x, y) of cost `cost`.
  bool MayEnter(int cell, int x, int y, uint8_t cost) const;
  // The search behind Dijkstra and DijkstraToAll: stops when `remaining` target cells
  // (marked in target_ with the current stamp) are settled, when it is 0 from the start
  // never.
  void RunDijkstra(const mapping::InflationCostmap& costmap, int start, int remaining, float max_distance);

  GridSearchOptions options_;
  mapping::GridGeometry geometry_;
  std::vector<float> g_;
  std::vector<int> parent_;
  std::vector<uint32_t> mark_;  // 2 * current_: reached this search, + 1: settled
  std::vector<uint8_t> border_;  // 1 on the grid's outer ring
  std::vector<uint32_t> target_;  // current_: a target of this search
  uint32_t current_ = 0;
  int escape_cells_ = 0;
  Eigen::Vector2i start_cell_ = Eigen::Vector2i::Zero();
  int source_ = -1;
  int expanded_ = 0;
  float step_cost_[2][256];
  std::vector<std::pair<float, int>> heap_;
  std::vector<std::vector<int>> buckets_;
};

// True when every cell of the Bresenham line between the cells has a cost no higher
// than max_cost (at most kInscribed - 1); inscribed cells within escape_cells of
// `escape_center` pass too (the start region).
bool LineOfSight(const mapping::InflationCostmap& costmap, const Eigen::Vector2i& a, const Eigen::Vector2i& b,
                 uint8_t max_cost, const Eigen::Vector2i& escape_center = Eigen::Vector2i::Zero(),
                 int escape_cells = -1);

}  // namespace youbot::autonomy::planning

#endif  // YOUBOT_SERVER_AUTONOMY_PLANNING_GRID_SEARCH_H_
