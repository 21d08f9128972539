// ThetaStarPlanner: A* on the 8-connected costmap grid, then a line-of-sight pass that
// turns the grid path into an any-angle path (as Theta*'s parent shortcut, done once
// over the optimal grid path, "A* post-smoothing" in Daniel et al., JAIR 2010).
//
// The pass keeps an anchor vertex and extends a straight segment along the grid path
// while the Bresenham line from the anchor stays on cells no costlier than the worst
// cell of the grid path it replaces (plus `cost_tolerance`), so shortcuts never bring
// the path closer to walls than A* chose to go. Every shortcut replaces a polyline by a
// straight segment, so the result is never longer than the grid path.
#ifndef YOUBOT_SERVER_AUTONOMY_PLANNING_THETA_STAR_PLANNER_H_
#define YOUBOT_SERVER_AUTONOMY_PLANNING_THETA_STAR_PLANNER_H_

#include <nlohmann/json.hpp>

#include "server/autonomy/planning/global_planner.h"
#include "server/autonomy/planning/grid_search.h"

namespace youbot::autonomy::planning {

struct ThetaStarOptions {
  GridSearchOptions search;
  int cost_tolerance = 20;  // cost units a shortcut may exceed the replaced path's worst cell by
  bool smooth = true;
};
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(ThetaStarOptions, search, cost_tolerance, smooth)

// The any-angle pass alone: the vertex cells kept from `cells` (first and last included).
std::vector<int> SmoothGridPath(const mapping::InflationCostmap& costmap, const std::vector<int>& cells,
                                int cost_tolerance, double escape_radius);

class ThetaStarPlanner final : public GlobalPlanner {
 public:
  explicit ThetaStarPlanner(const ThetaStarOptions& options = {});

  std::optional<Path> Plan(const mapping::InflationCostmap& costmap, const Eigen::Vector2d& start,
                           const Eigen::Vector2d& goal) override;
  // Reads the grid path off the field when it was computed from the start's cell with
  // this planner's search options and reaches the goal's cell; else Plan().
  std::optional<Path> PlanInField(const GridSearch& field, const mapping::InflationCostmap& costmap,
                                  const Eigen::Vector2d& start, const Eigen::Vector2d& goal) override;
  std::string_view name() const override { return "theta_star"; }

  // The grid path of the last successful plan (cells), before smoothing.
  const std::vector<int>& last_grid_path() const { return last_grid_path_; }

 private:
  Path Finish(const mapping::InflationCostmap& costmap, std::vector<int> cells, const Eigen::Vector2d& start);

  ThetaStarOptions options_;
  GridSearch search_;
  std::vector<int> last_grid_path_;
};

// Converts vertex cells to a path in metres, starting exactly at `start` and ending at
// the goal cell's centre.
Path CellsToPath(const mapping::GridGeometry& geometry, const std::vector<int>& cells, const Eigen::Vector2d& start);

}  // namespace youbot::autonomy::planning

#endif  // YOUBOT_SERVER_AUTONOMY_PLANNING_THETA_STAR_PLANNER_H_
