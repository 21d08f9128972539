// Frontier detection: frontier cells are unknown cells with a known-free 4-neighbour;
// they are grouped into 8-connected clusters and clusters smaller than
// `min_cluster_size` cells are dropped (Yamauchi, "A frontier-based approach for
// autonomous exploration", 1997).
#ifndef YOUBOT_SERVER_AUTONOMY_EXPLORATION_FRONTIER_DETECTOR_H_
#define YOUBOT_SERVER_AUTONOMY_EXPLORATION_FRONTIER_DETECTOR_H_

#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "server/autonomy/mapping/occupancy_grid.h"

namespace youbot::autonomy::exploration {

struct FrontierOptions {
  int min_cluster_size = 8;  // cells
};
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(FrontierOptions, min_cluster_size)

struct Frontier {
  std::vector<int> cells;  // grid indices
  Eigen::Vector2d centroid = Eigen::Vector2d::Zero();  // m, map frame
  int size() const { return static_cast<int>(cells.size()); }
};

// True when `index` is a frontier cell of `grid`.
bool IsFrontierCell(const mapping::LogOddsGrid& grid, int index);

// All frontier clusters of at least min_cluster_size cells.
std::vector<Frontier> FindFrontiers(const mapping::LogOddsGrid& grid, const FrontierOptions& options = {});

}  // namespace youbot::autonomy::exploration

#endif  // YOUBOT_SERVER_AUTONOMY_EXPLORATION_FRONTIER_DETECTOR_H_
