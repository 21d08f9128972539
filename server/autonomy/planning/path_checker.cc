#include "server/autonomy/planning/path_checker.h"

#include "server/autonomy/mapping/ray_tracer.h"

namespace youbot::autonomy::planning {

double PathLength(const Path& path) {
  double length = 0.0;
  for (size_t i = 1; i < path.size(); ++i) length += (path[i] - path[i - 1]).norm();
  return length;
}

bool PathIsClear(const mapping::InflationCostmap& costmap, const Path& path, size_t segment,
                 const Eigen::Vector2d& from, double escape_radius, double max_length) {
  const auto& g = costmap.geometry();
  const double escape2 = escape_radius * escape_radius;
  double travelled = 0.0;
  Eigen::Vector2d a = from;
  for (size_t i = segment + 1; i < path.size() && travelled < max_length; ++i) {
    Eigen::Vector2d b = path[i];
    const double length = (b - a).norm();
    if (travelled + length > max_length && length > 1e-9) b = a + (b - a) * ((max_length - travelled) / length);
    const bool clear = mapping::TraceLine(g.CellAt(a), g.CellAt(b), [&](int x, int y) {
      if (x < 0 || y < 0 || x >= g.width || y >= g.height) return false;
      if (costmap.IsTraversable(g.Index(x, y))) return true;
      return (g.CenterOf(Eigen::Vector2i(x, y)) - from).squaredNorm() <= escape2;
    });
    if (!clear) return false;
    travelled += (b - a).norm();
    a = b;
  }
  return true;
}

}  // namespace youbot::autonomy::planning
