// Renders a global occupancy map from the optimised trajectory: every node's range data
// inserted at its global pose into one probability grid (same inserter as the submaps),
// then exported in ROS OccupancyGrid convention (-1 unknown, 0..100 occupied).
// Re-render after an optimisation moved the poses.
#ifndef YOUBOT_SERVER_AUTONOMY_SLAM_MAP_RENDERER_2D_H_
#define YOUBOT_SERVER_AUTONOMY_SLAM_MAP_RENDERER_2D_H_

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "server/autonomy/slam/pose_graph_2d.h"
#include "server/autonomy/slam/probability_grid.h"
#include "server/autonomy/slam/range_data_inserter_2d.h"

namespace youbot::autonomy::slam {

struct OccupancyGrid2D {
  double resolution = 0.05;                          // m per cell
  Eigen::Vector2d origin = Eigen::Vector2d::Zero();  // outer corner of cell (0, 0)
  int width = 0;
  int height = 0;
  std::vector<int8_t> cells;  // row-major from the origin: -1 unknown, 0..100 occupied
};

struct MapRenderOptions {
  double resolution = 0.05;
  RangeDataInserterOptions range_data_inserter;
};

ProbabilityGrid RenderProbabilityGrid(const std::vector<PoseGraphNode>& nodes, const MapRenderOptions& options);
OccupancyGrid2D ToOccupancyGrid(const ProbabilityGrid& grid);
inline OccupancyGrid2D RenderOccupancyGrid(const std::vector<PoseGraphNode>& nodes, const MapRenderOptions& options) {
  return ToOccupancyGrid(RenderProbabilityGrid(nodes, options));
}

}  // namespace youbot::autonomy::slam

#endif  // YOUBOT_SERVER_AUTONOMY_SLAM_MAP_RENDERER_2D_H_
