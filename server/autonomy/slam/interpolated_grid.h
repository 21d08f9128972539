// InterpolatedCostGrid: a probability grid read as a smooth correspondence-cost field
// 1 - p(x, y), by bicubic Catmull-Rom (cubic Hermite) interpolation between cell centres,
// the same interpolation as Ceres' BiCubicInterpolator that Cartographer's
// CeresScanMatcher2D uses. Outside the grid, and in unknown cells, the cost is the
// maximum 1 - kMinProbability. Returns the value and its gradient in world units.
#ifndef YOUBOT_SERVER_AUTONOMY_SLAM_INTERPOLATED_GRID_H_
#define YOUBOT_SERVER_AUTONOMY_SLAM_INTERPOLATED_GRID_H_

#include <cmath>

#include <Eigen/Core>

#include "server/autonomy/slam/probability_grid.h"

namespace youbot::autonomy::slam {

class InterpolatedCostGrid {
 public:
  explicit InterpolatedCostGrid(const ProbabilityGrid& grid)
      : grid_(grid), limits_(grid.limits()), table_(ValueToProbabilityTable()) {}

  // Cost at the world point (x, y); optionally its gradient d/dx, d/dy.
  double Evaluate(double x, double y, double* dcost_dx = nullptr, double* dcost_dy = nullptr) const {
    const double inv = 1.0 / limits_.resolution;
    const double u = (x - limits_.origin.x()) * inv - 0.5;
    const double v = (y - limits_.origin.y()) * inv - 0.5;
    const int iu = static_cast<int>(std::floor(u));
    const int iv = static_cast<int>(std::floor(v));
    const double fu = u - iu;
    const double fv = v - iv;
    double f_row[4];
    double df_row[4];
    for (int r = 0; r < 4; ++r) {
      const int cy = iv - 1 + r;
      Hermite(Cost(iu - 1, cy), Cost(iu, cy), Cost(iu + 1, cy), Cost(iu + 2, cy), fu, &f_row[r], &df_row[r]);
    }
    double f, df_dv, df_du, unused;
    Hermite(f_row[0], f_row[1], f_row[2], f_row[3], fv, &f, &df_dv);
    Hermite(df_row[0], df_row[1], df_row[2], df_row[3], fv, &df_du, &unused);
    if (dcost_dx != nullptr) *dcost_dx = df_du * inv;
    if (dcost_dy != nullptr) *dcost_dy = df_dv * inv;
    return f;
  }

 private:
  double Cost(int x, int y) const {
    if (x < 0 || y < 0 || x >= limits_.width || y >= limits_.height) return 1.0 - kMinProbability;
    return 1.0 - table_[grid_.cells()[static_cast<size_t>(y) * limits_.width + x] & 0x7fff];
  }

  static void Hermite(double p0, double p1, double p2, double p3, double t, double* f, double* dfdt) {
    const double a = 0.5 * (-p0 + 3.0 * p1 - 3.0 * p2 + p3);
    const double b = 0.5 * (2.0 * p0 - 5.0 * p1 + 4.0 * p2 - p3);
    const double c = 0.5 * (-p0 + p2);
    *f = p1 + t * (c + t * (b + t * a));
    *dfdt = c + t * (2.0 * b + 3.0 * a * t);
  }

  const ProbabilityGrid& grid_;
  const MapLimits& limits_;
  const std::vector<float>& table_;
};

}  // namespace youbot::autonomy::slam

#endif  // YOUBOT_SERVER_AUTONOMY_SLAM_INTERPOLATED_GRID_H_
