// Template implementation of TraverseGrid; include range_data_inserter_2d.h instead.
#ifndef YOUBOT_SERVER_AUTONOMY_SLAM_RANGE_DATA_INSERTER_2D_IMPL_H_
#define YOUBOT_SERVER_AUTONOMY_SLAM_RANGE_DATA_INSERTER_2D_IMPL_H_

#include <cmath>
#include <cstdlib>
#include <limits>

namespace youbot::autonomy::slam {

template <typename Visit>
void TraverseGrid(double bx, double by, double ex, double ey, Visit&& visit) {
  int x = static_cast<int>(std::floor(bx));
  int y = static_cast<int>(std::floor(by));
  const int end_x = static_cast<int>(std::floor(ex));
  const int end_y = static_cast<int>(std::floor(ey));
  const double dx = ex - bx;
  const double dy = ey - by;
  const int step_x = dx > 0 ? 1 : -1;
  const int step_y = dy > 0 ? 1 : -1;
  constexpr double kInf = std::numeric_limits<double>::infinity();
  double t_max_x = dx != 0.0 ? ((x + (step_x > 0 ? 1 : 0)) - bx) / dx : kInf;
  double t_max_y = dy != 0.0 ? ((y + (step_y > 0 ? 1 : 0)) - by) / dy : kInf;
  const double t_delta_x = dx != 0.0 ? step_x / dx : kInf;
  const double t_delta_y = dy != 0.0 ? step_y / dy : kInf;
  int steps = std::abs(end_x - x) + std::abs(end_y - y);
  while (true) {
    if (!visit(x, y)) return;
    if (steps-- <= 0) return;
    if (t_max_x < t_max_y) {
      t_max_x += t_delta_x;
      x += step_x;
    } else {
      t_max_y += t_delta_y;
      y += step_y;
    }
  }
}

}  // namespace youbot::autonomy::slam

#endif  // YOUBOT_SERVER_AUTONOMY_SLAM_RANGE_DATA_INSERTER_2D_IMPL_H_
