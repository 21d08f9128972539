// A plain occupancy grid in ROS OccupancyGrid convention, owned by no other module.
#ifndef YOUBOT_SERVER_AUTONOMY_PERCEPTION_GRID_MAP_H_
#define YOUBOT_SERVER_AUTONOMY_PERCEPTION_GRID_MAP_H_

#include <cstdint>
#include <vector>

#include <Eigen/Core>

namespace youbot::autonomy::perception {

// cells[row * width + col], -1 unknown, 0..100 occupied probability. Column index grows
// along map x, row index along map y; `origin` is the outer corner of cell (0, 0).
struct GridMap {
  double resolution = 0.05;  // m/cell
  int width = 0;
  int height = 0;
  Eigen::Vector2d origin = Eigen::Vector2d::Zero();
  std::vector<int8_t> cells;

  bool Valid() const {
    return resolution > 0 && width > 0 && height > 0 &&
           cells.size() == static_cast<size_t>(width) * static_cast<size_t>(height);
  }
  int8_t At(int col, int row) const { return cells[static_cast<size_t>(row) * width + col]; }
  Eigen::Vector2d CellCenter(double col, double row) const {
    return origin + resolution * Eigen::Vector2d(col + 0.5, row + 0.5);
  }
  // Fractional (col, row) of a map point; the cell centre has integer coordinates.
  Eigen::Vector2d ToCell(const Eigen::Vector2d& p) const {
    return (p - origin) / resolution - Eigen::Vector2d(0.5, 0.5);
  }
};

}  // namespace youbot::autonomy::perception

#endif  // YOUBOT_SERVER_AUTONOMY_PERCEPTION_GRID_MAP_H_
