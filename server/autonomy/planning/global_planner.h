// GlobalPlanner: the interface of a path planner on the inflation costmap (as Nav2's
// nav2_core::GlobalPlanner). Implementations: ThetaStarPlanner (A* with a
// line-of-sight pass, ours) and VisibilityGraphPlanner (A* over the corners of the
// inflated obstacles, the source report's baseline).
#ifndef YOUBOT_SERVER_AUTONOMY_PLANNING_GLOBAL_PLANNER_H_
#define YOUBOT_SERVER_AUTONOMY_PLANNING_GLOBAL_PLANNER_H_

#include <optional>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "server/autonomy/mapping/costmap.h"

namespace youbot::autonomy::planning {

class GridSearch;

// A polyline in the map frame from the start to the goal, metres.
using Path = std::vector<Eigen::Vector2d>;

double PathLength(const Path& path);

class GlobalPlanner {
 public:
  virtual ~GlobalPlanner() = default;
  // A collision-free path from `start` to `goal` over known traversable cells, or
  // nullopt when there is none. The start may lie in the inscribed zone (the robot
  // can drive out of it); the goal is snapped to a traversable cell nearby.
  virtual std::optional<Path> Plan(const mapping::InflationCostmap& costmap, const Eigen::Vector2d& start,
                                   const Eigen::Vector2d& goal) = 0;
  // The same, given a Dijkstra field just computed from `start` on this costmap (the
  // exploration's reachability search): a planner may read the path off it instead of
  // searching again. By default it plans from scratch.
  virtual std::optional<Path> PlanInField(const GridSearch& field, const mapping::InflationCostmap& costmap,
                                          const Eigen::Vector2d& start, const Eigen::Vector2d& goal) {
    return Plan(costmap, start, goal);
  }
  virtual std::string_view name() const = 0;
};

}  // namespace youbot::autonomy::planning

#endif  // YOUBOT_SERVER_AUTONOMY_PLANNING_GLOBAL_PLANNER_H_
