#include "server/autonomy/planning/theta_star_planner.h"

#include <algorithm>
#include <cmath>

namespace youbot::autonomy::planning {

using mapping::InflationCostmap;

std::vector<int> SmoothGridPath(const InflationCostmap& costmap, const std::vector<int>& cells, int cost_tolerance,
                                double escape_radius) {
  if (cells.size() <= 2) return cells;
  const auto& g = costmap.geometry();
  const Eigen::Vector2i escape_center = g.CellOf(cells.front());
  // As in the search: a traversable start needs no escape.
  const int escape_cells =
      costmap.IsTraversable(cells.front()) ? -1 : static_cast<int>(std::ceil(escape_radius / g.resolution));
  std::vector<int> out{cells.front()};
  size_t anchor = 0;
  int worst = costmap.cost(cells[0]) >= InflationCostmap::kInscribed ? 0 : costmap.cost(cells[0]);
  for (size_t i = anchor + 1; i < cells.size(); ++i) {
    const int cost = std::min<int>(costmap.cost(cells[i]), InflationCostmap::kInscribed - 1);
    const int worst_with = std::max(worst, cost);
    const uint8_t limit = static_cast<uint8_t>(std::min(InflationCostmap::kInscribed - 1, worst_with + cost_tolerance));
    if (i == anchor + 1 ||
        LineOfSight(costmap, g.CellOf(cells[anchor]), g.CellOf(cells[i]), limit, escape_center, escape_cells)) {
      worst = worst_with;
      continue;
    }
    // cells[i - 1] was the farthest visible: it becomes the new anchor.
    anchor = i - 1;
    out.push_back(cells[anchor]);
    worst = std::max<int>(std::min<int>(costmap.cost(cells[anchor]), InflationCostmap::kInscribed - 1), cost);
  }
  out.push_back(cells.back());
  return out;
}

Path CellsToPath(const mapping::GridGeometry& geometry, const std::vector<int>& cells, const Eigen::Vector2d& start) {
  Path path;
  path.reserve(cells.size() + 1);
  path.push_back(start);
  for (size_t i = 1; i < cells.size(); ++i) path.push_back(geometry.CenterOf(cells[i]));
  if (cells.size() == 1) path.push_back(geometry.CenterOf(cells[0]));
  return path;
}

ThetaStarPlanner::ThetaStarPlanner(const ThetaStarOptions& options) : options_(options), search_(options.search) {}

std::optional<Path> ThetaStarPlanner::Plan(const InflationCostmap& costmap, const Eigen::Vector2d& start,
                                           const Eigen::Vector2d& goal) {
  const auto& g = costmap.geometry();
  const Eigen::Vector2i start_cell = g.CellAt(start);
  const Eigen::Vector2i goal_cell = g.CellAt(goal);
  if (!g.Contains(start_cell) || !g.Contains(goal_cell)) return std::nullopt;
  const int s = g.Index(start_cell);
  const auto snapped = search_.Snap(costmap, s, g.Index(goal_cell));
  if (!snapped) return std::nullopt;
  auto cells = search_.AStar(costmap, s, *snapped);
  if (!cells) return std::nullopt;
  return Finish(costmap, std::move(*cells), start);
}

std::optional<Path> ThetaStarPlanner::PlanInField(const GridSearch& field, const InflationCostmap& costmap,
                                                  const Eigen::Vector2d& start, const Eigen::Vector2d& goal) {
  const auto& g = costmap.geometry();
  const Eigen::Vector2i start_cell = g.CellAt(start);
  const Eigen::Vector2i goal_cell = g.CellAt(goal);
  if (!(field.geometry() == g) || !(field.options() == options_.search) || !g.Contains(start_cell) ||
      !g.Contains(goal_cell) || field.source() != g.Index(start_cell) || !field.settled(g.Index(goal_cell))) {
    return Plan(costmap, start, goal);
  }
  return Finish(costmap, field.PathTo(g.Index(goal_cell)), start);
}

Path ThetaStarPlanner::Finish(const InflationCostmap& costmap, std::vector<int> cells, const Eigen::Vector2d& start) {
  last_grid_path_ = std::move(cells);
  const std::vector<int> vertices =
      options_.smooth
          ? SmoothGridPath(costmap, last_grid_path_, options_.cost_tolerance, options_.search.start_escape_radius)
          : last_grid_path_;
  return CellsToPath(costmap.geometry(), vertices, start);
}

}  // namespace youbot::autonomy::planning
