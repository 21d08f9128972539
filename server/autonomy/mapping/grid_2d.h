// GridGeometry: the placement of a regular 2D grid in the map frame.
//
// Cell (i, j) covers [origin.x + i*res, origin.x + (i+1)*res) x [origin.y + j*res, ...);
// cells are stored row-major from the origin (index = j * width + i), as in ROS's
// nav_msgs/OccupancyGrid.
#ifndef YOUBOT_SERVER_AUTONOMY_MAPPING_GRID_2D_H_
#define YOUBOT_SERVER_AUTONOMY_MAPPING_GRID_2D_H_

#include <algorithm>
#include <cmath>

#include <Eigen/Core>

namespace youbot::autonomy::mapping {

// An axis-aligned box of cells, inclusive on both ends; empty when min > max.
struct CellBox {
  Eigen::Vector2i min{1, 1};
  Eigen::Vector2i max{0, 0};

  bool empty() const { return min.x() > max.x() || min.y() > max.y(); }
  void Extend(const Eigen::Vector2i& cell) {
    if (empty()) {
      min = max = cell;
    } else {
      min = min.cwiseMin(cell);
      max = max.cwiseMax(cell);
    }
  }
  void Extend(const CellBox& other) {
    if (other.empty()) return;
    Extend(other.min);
    Extend(other.max);
  }
  CellBox Grown(int cells) const {
    if (empty()) return *this;
    return {min.array() - cells, max.array() + cells};
  }
  CellBox Clipped(int width, int height) const {
    CellBox box{min.cwiseMax(Eigen::Vector2i::Zero()), max.cwiseMin(Eigen::Vector2i(width - 1, height - 1))};
    return box;
  }
  int width() const { return empty() ? 0 : max.x() - min.x() + 1; }
  int height() const { return empty() ? 0 : max.y() - min.y() + 1; }
};

struct GridGeometry {
  double resolution = 0.05;                          // m/cell
  Eigen::Vector2d origin = Eigen::Vector2d::Zero();  // outer corner of cell (0, 0), map frame
  int width = 0;
  int height = 0;

  int size() const { return width * height; }
  bool Contains(const Eigen::Vector2i& cell) const {
    return cell.x() >= 0 && cell.y() >= 0 && cell.x() < width && cell.y() < height;
  }
  int Index(const Eigen::Vector2i& cell) const { return cell.y() * width + cell.x(); }
  int Index(int x, int y) const { return y * width + x; }
  Eigen::Vector2i CellOf(int index) const { return {index % width, index / width}; }
  Eigen::Vector2i CellAt(const Eigen::Vector2d& point) const {
    return {static_cast<int>(std::floor((point.x() - origin.x()) / resolution)),
            static_cast<int>(std::floor((point.y() - origin.y()) / resolution))};
  }
  Eigen::Vector2d CenterOf(const Eigen::Vector2i& cell) const {
    return origin + (cell.cast<double>().array() + 0.5).matrix() * resolution;
  }
  Eigen::Vector2d CenterOf(int index) const { return CenterOf(CellOf(index)); }
  bool operator==(const GridGeometry& other) const {
    return resolution == other.resolution && origin == other.origin && width == other.width &&
           height == other.height;
  }
};

}  // namespace youbot::autonomy::mapping

#endif  // YOUBOT_SERVER_AUTONOMY_MAPPING_GRID_2D_H_
