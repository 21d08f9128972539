#include "server/autonomy/slam/map_renderer_2d.h"

#include <cmath>

namespace youbot::autonomy::slam {

ProbabilityGrid RenderProbabilityGrid(const std::vector<PoseGraphNode>& nodes, const MapRenderOptions& options) {
  MapLimits limits;
  limits.resolution = options.resolution;
  limits.width = 64;
  limits.height = 64;
  if (!nodes.empty()) limits.origin = nodes.front().global_pose.translation() - Eigen::Vector2d::Constant(1.6);
  ProbabilityGrid grid(limits);
  const RangeDataInserter2D inserter(options.range_data_inserter);
  for (const PoseGraphNode& node : nodes) {
    if (!node.range_data) continue;
    inserter.Insert(TransformRangeData(*node.range_data, node.global_pose), &grid);
  }
  return grid.ComputeCroppedGrid();
}

OccupancyGrid2D ToOccupancyGrid(const ProbabilityGrid& grid) {
  OccupancyGrid2D out;
  out.resolution = grid.limits().resolution;
  out.origin = grid.limits().origin;
  out.width = grid.limits().width;
  out.height = grid.limits().height;
  out.cells.resize(grid.cells().size());
  for (size_t i = 0; i < out.cells.size(); ++i) {
    const uint16_t v = grid.cells()[i];
    out.cells[i] = v == kUnknownValue ? int8_t{-1}
                                      : static_cast<int8_t>(std::lround(100.0f * ValueToProbability(v)));
  }
  return out;
}

}  // namespace youbot::autonomy::slam
