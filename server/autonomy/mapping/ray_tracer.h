// Ray tracing on a grid.
//  - TraceLine: Bresenham, the 8-connected cells of the digital line from `begin` to
//    `end` cell, both included, in order from `begin` (line-of-sight checks).
//  - TraceRay: Amanatides & Woo ("A fast voxel traversal algorithm", 1987), every cell
//    the segment between two points in metres passes through, in order (4-connected).
//    Rays less than a cell apart leave no cell between them untouched, which the digital
//    lines of neighbouring Bresenham rays do (a moire of holes in the free space).
#ifndef YOUBOT_SERVER_AUTONOMY_MAPPING_RAY_TRACER_H_
#define YOUBOT_SERVER_AUTONOMY_MAPPING_RAY_TRACER_H_

#include <cmath>
#include <cstdlib>
#include <limits>
#include <vector>

#include <Eigen/Core>

#include "server/autonomy/mapping/grid_2d.h"

namespace youbot::autonomy::mapping {

// Calls visit(x, y) for each cell; stops early when visit returns false.
// Returns false when it stopped early.
template <typename Visit>
bool TraceLine(const Eigen::Vector2i& begin, const Eigen::Vector2i& end, Visit&& visit) {
  int x = begin.x();
  int y = begin.y();
  const int dx = std::abs(end.x() - x);
  const int dy = -std::abs(end.y() - y);
  const int sx = x < end.x() ? 1 : -1;
  const int sy = y < end.y() ? 1 : -1;
  int error = dx + dy;
  while (true) {
    if (!visit(x, y)) return false;
    if (x == end.x() && y == end.y()) return true;
    const int e2 = 2 * error;
    if (e2 >= dy) {
      error += dy;
      x += sx;
    }
    if (e2 <= dx) {
      error += dx;
      y += sy;
    }
  }
}

// Calls visit(x, y) for every cell the segment from `from` to `to` (map frame, metres)
// passes through, in order, the cells of both ends included; stops early when visit
// returns false (and returns false). Cells may lie outside the grid.
template <typename Visit>
bool TraceRay(const GridGeometry& geometry, const Eigen::Vector2d& from, const Eigen::Vector2d& to,
              Visit&& visit) {
  const Eigen::Vector2d a = (from - geometry.origin) / geometry.resolution;
  const Eigen::Vector2d b = (to - geometry.origin) / geometry.resolution;
  int x = static_cast<int>(std::floor(a.x()));
  int y = static_cast<int>(std::floor(a.y()));
  const int end_x = static_cast<int>(std::floor(b.x()));
  const int end_y = static_cast<int>(std::floor(b.y()));
  const Eigen::Vector2d d = b - a;
  constexpr double kInf = std::numeric_limits<double>::infinity();
  const int sx = end_x > x ? 1 : -1;
  const int sy = end_y > y ? 1 : -1;
  // Ray parameter (0..1) at the next vertical and horizontal cell boundary, and per cell.
  double next_x = d.x() != 0.0 ? (sx > 0 ? x + 1 - a.x() : a.x() - x) / std::abs(d.x()) : kInf;
  double next_y = d.y() != 0.0 ? (sy > 0 ? y + 1 - a.y() : a.y() - y) / std::abs(d.y()) : kInf;
  const double step_x = d.x() != 0.0 ? 1.0 / std::abs(d.x()) : kInf;
  const double step_y = d.y() != 0.0 ? 1.0 / std::abs(d.y()) : kInf;
  // Counting the steps per axis makes the walk end in the end cell whatever the rounding.
  int left_x = std::abs(end_x - x);
  int left_y = std::abs(end_y - y);
  if (!visit(x, y)) return false;
  while (left_x > 0 || left_y > 0) {
    if (left_y == 0 || (left_x > 0 && next_x < next_y)) {
      x += sx;
      next_x += step_x;
      --left_x;
    } else {
      y += sy;
      next_y += step_y;
      --left_y;
    }
    if (!visit(x, y)) return false;
  }
  return true;
}

// The cells of the line, for tests and tools.
inline std::vector<Eigen::Vector2i> LineCells(const Eigen::Vector2i& begin, const Eigen::Vector2i& end) {
  std::vector<Eigen::Vector2i> cells;
  TraceLine(begin, end, [&](int x, int y) {
    cells.emplace_back(x, y);
    return true;
  });
  return cells;
}

inline std::vector<Eigen::Vector2i> RayCells(const GridGeometry& geometry, const Eigen::Vector2d& from,
                                             const Eigen::Vector2d& to) {
  std::vector<Eigen::Vector2i> cells;
  TraceRay(geometry, from, to, [&](int x, int y) {
    cells.emplace_back(x, y);
    return true;
  });
  return cells;
}

}  // namespace youbot::autonomy::mapping

#endif  // YOUBOT_SERVER_AUTONOMY_MAPPING_RAY_TRACER_H_
