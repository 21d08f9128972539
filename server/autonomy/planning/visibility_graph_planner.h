// VisibilityGraphPlanner: the source report's baseline, A* over a visibility graph whose
// nodes are the start, the goal and the convex corners of the inflated obstacles.
//
// A corner is a traversable cell whose diagonal neighbour is blocked while the two cells
// beside that diagonal are traversable (the outside of a convex corner of the blocked
// region). Edges join nodes in line of sight over traversable cells and are found
// lazily when A* expands a node. Paths hug the inflated corners: shortest, with the
// least clearance the costmap allows.
#ifndef YOUBOT_SERVER_AUTONOMY_PLANNING_VISIBILITY_GRAPH_PLANNER_H_
#define YOUBOT_SERVER_AUTONOMY_PLANNING_VISIBILITY_GRAPH_PLANNER_H_

#include <vector>

#include <nlohmann/json.hpp>

#include "server/autonomy/planning/global_planner.h"

namespace youbot::autonomy::planning {

struct VisibilityGraphOptions {
  double max_edge_length = 10.0;  // m, longer sight lines are not edges
  double start_escape_radius = 0.6;
  double goal_snap_radius = 0.3;
};
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(VisibilityGraphOptions, max_edge_length, start_escape_radius,
                                                goal_snap_radius)

// The corner cells of the blocked region (cost >= kInscribed, unknown included).
std::vector<int> FindCorners(const mapping::InflationCostmap& costmap);

class VisibilityGraphPlanner final : public GlobalPlanner {
 public:
  explicit VisibilityGraphPlanner(const VisibilityGraphOptions& options = {});

  std::optional<Path> Plan(const mapping::InflationCostmap& costmap, const Eigen::Vector2d& start,
                           const Eigen::Vector2d& goal) override;
  std::string_view name() const override { return "visibility_graph"; }

 private:
  VisibilityGraphOptions options_;
  uint64_t corners_version_ = ~uint64_t{0};
  std::vector<int> corners_;
};

}  // namespace youbot::autonomy::planning

#endif  // YOUBOT_SERVER_AUTONOMY_PLANNING_VISIBILITY_GRAPH_PLANNER_H_
