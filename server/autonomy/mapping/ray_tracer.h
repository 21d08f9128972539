// Bresenham ray tracing on a grid: visits the 8-connected cells of the digital line
// from `begin` to `end`, both included, in order from `begin`.
#ifndef YOUBOT_SERVER_AUTONOMY_MAPPING_RAY_TRACER_H_
#define YOUBOT_SERVER_AUTONOMY_MAPPING_RAY_TRACER_H_

#include <cstdlib>
#include <vector>

#include <Eigen/Core>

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

// The cells of the line, for tests and tools.
inline std::vector<Eigen::Vector2i> LineCells(const Eigen::Vector2i& begin, const Eigen::Vector2i& end) {
  std::vector<Eigen::Vector2i> cells;
  TraceLine(begin, end, [&](int x, int y) {
    cells.emplace_back(x, y);
    return true;
  });
  return cells;
}

}  // namespace youbot::autonomy::mapping

#endif  // YOUBOT_SERVER_AUTONOMY_MAPPING_RAY_TRACER_H_
