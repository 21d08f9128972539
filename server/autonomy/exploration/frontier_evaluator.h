// FrontierEvaluator: turns frontier clusters into goal candidates the robot can reach.
//
// Steps:
//   1. A breadth-first search from the frontier cells, through known free cells up to
//      `view_radius`, labels the traversable cells near each cluster (its viewpoint
//      cells).
//   2. One Dijkstra from the robot over the costmap gives the path length to them; it
//      stops once every viewpoint cell is settled (`stop_at_viewpoints`; the cells
//      beyond the farthest one are never needed), else it covers every reachable cell.
//   3. A cluster's viewpoints are its reachable viewpoint cells outside the blacklist;
//      the one with the shortest path is its goal. A cluster with none is no candidate.
//   4. The expected information gain of a cluster is the unknown area within
//      `gain_radius` of its centroid.
// The result does not depend on stop_at_viewpoints; the field() read by the planner
// holds final distances for every viewpoint either way.
#ifndef YOUBOT_SERVER_AUTONOMY_EXPLORATION_FRONTIER_EVALUATOR_H_
#define YOUBOT_SERVER_AUTONOMY_EXPLORATION_FRONTIER_EVALUATOR_H_

#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "server/autonomy/exploration/frontier_detector.h"
#include "server/autonomy/mapping/costmap.h"
#include "server/autonomy/mapping/occupancy_grid.h"
#include "server/autonomy/planning/grid_search.h"

namespace youbot::autonomy::exploration {

struct FrontierEvaluatorOptions {
  planning::GridSearchOptions search;
  double view_radius = 0.8;   // m, a viewpoint is at most this far (in steps) from its frontier
  double gain_radius = 1.5;   // m, half-size of the square counted for information gain
  int max_viewpoints = 64;    // kept per cluster, evenly spread
  bool stop_at_viewpoints = true;  // the Dijkstra stops once every viewpoint cell is settled
};
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(FrontierEvaluatorOptions, search, view_radius, gain_radius,
                                                max_viewpoints, stop_at_viewpoints)

// A place a goal must not be set: within `radius` of `point`.
struct BlacklistEntry {
  Eigen::Vector2d point = Eigen::Vector2d::Zero();
  double radius = 0.5;
};

struct FrontierCandidate {
  int frontier = 0;                // index into the frontier list
  int size = 0;                    // frontier cells
  Eigen::Vector2d centroid = Eigen::Vector2d::Zero();
  Eigen::Vector2d goal = Eigen::Vector2d::Zero();  // the closest viewpoint by path
  double path_length = 0.0;        // m, the cost-weighted path length to the goal
  double straight_distance = 0.0;  // m, robot to goal
  double information_gain = 0.0;   // m^2 of unknown space near the frontier
  std::vector<Eigen::Vector2d> viewpoints;
};

class FrontierEvaluator {
 public:
  explicit FrontierEvaluator(const FrontierEvaluatorOptions& options = {});

  // `blacklist` excludes viewpoints (goal places); `excluded_frontiers` excludes whole
  // clusters whose centroid lies in an entry.
  std::vector<FrontierCandidate> Evaluate(const mapping::LogOddsGrid& grid, const mapping::InflationCostmap& costmap,
                                          const std::vector<Frontier>& frontiers, const Eigen::Vector2d& robot,
                                          const std::vector<BlacklistEntry>& blacklist,
                                          const std::vector<BlacklistEntry>& excluded_frontiers = {});

  // The Dijkstra field of the last evaluation.
  const planning::GridSearch& field() const { return search_; }
  const FrontierEvaluatorOptions& options() const { return options_; }

 private:
  FrontierEvaluatorOptions options_;
  planning::GridSearch search_;
  std::vector<int> label_;
  std::vector<uint16_t> depth_;
  std::vector<uint32_t> stamp_;
  std::vector<int> queue_;
  std::vector<int> targets_;
  uint32_t current_ = 0;
};

}  // namespace youbot::autonomy::exploration

#endif  // YOUBOT_SERVER_AUTONOMY_EXPLORATION_FRONTIER_EVALUATOR_H_
