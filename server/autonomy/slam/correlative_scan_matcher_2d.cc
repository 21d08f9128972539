#include "server/autonomy/slam/correlative_scan_matcher_2d.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace youbot::autonomy::slam {

SearchParameters::SearchParameters(double linear_window, double angular_window, const PointCloud& points,
                                   double resolution, double max_range_for_step)
    : resolution(resolution) {
  float max_range = 3.0f * static_cast<float>(resolution);
  for (const Eigen::Vector2f& p : points) max_range = std::max(max_range, p.norm());
  double range = max_range;
  if (max_range_for_step > 0.0) range = std::min(range, max_range_for_step);
  range = std::max(range, 3.0 * resolution);
  constexpr double kSafetyMargin = 1.0 - 1e-3;
  angular_step = kSafetyMargin * std::acos(1.0 - resolution * resolution / (2.0 * range * range));
  num_angular_perturbations = std::max(0, static_cast<int>(std::ceil(angular_window / angular_step)));
  num_scans = 2 * num_angular_perturbations + 1;
  const int n = static_cast<int>(std::ceil(linear_window / resolution));
  linear_bounds.assign(num_scans, LinearBounds{-n, n, -n, n});
}

SearchParameters::SearchParameters(int num_linear_perturbations, int num_angular_perturbations,
                                   double angular_step, double resolution)
    : num_angular_perturbations(num_angular_perturbations),
      angular_step(angular_step),
      resolution(resolution),
      num_scans(2 * num_angular_perturbations + 1) {
  const int n = num_linear_perturbations;
  linear_bounds.assign(num_scans, LinearBounds{-n, n, -n, n});
}

void SearchParameters::ShrinkToFit(const std::vector<DiscreteScan2D>& scans, const Eigen::Array2i& grid_size) {
  for (int i = 0; i < num_scans; ++i) {
    if (scans[i].empty()) continue;
    Eigen::Array2i min_bound = Eigen::Array2i::Constant(std::numeric_limits<int>::max());
    Eigen::Array2i max_bound = Eigen::Array2i::Constant(std::numeric_limits<int>::min());
    for (const Eigen::Array2i& cell : scans[i]) {
      min_bound = min_bound.min(-cell);
      max_bound = max_bound.max(grid_size - 1 - cell);
    }
    LinearBounds& b = linear_bounds[i];
    b.min_x = std::max(b.min_x, min_bound.x());
    b.max_x = std::min(b.max_x, max_bound.x());
    b.min_y = std::max(b.min_y, min_bound.y());
    b.max_y = std::min(b.max_y, max_bound.y());
  }
}

std::vector<PointCloud> GenerateRotatedScans(const PointCloud& points, const SearchParameters& parameters) {
  std::vector<PointCloud> scans;
  scans.reserve(parameters.num_scans);
  for (int i = 0; i < parameters.num_scans; ++i) {
    const double delta = (i - parameters.num_angular_perturbations) * parameters.angular_step;
    scans.push_back(TransformPointCloud(points, Rigid2d::Rotation(delta)));
  }
  return scans;
}

std::vector<DiscreteScan2D> DiscretizeScans(const MapLimits& limits, const std::vector<PointCloud>& scans,
                                            const Eigen::Vector2d& initial_translation) {
  std::vector<DiscreteScan2D> out;
  out.reserve(scans.size());
  for (const PointCloud& scan : scans) {
    DiscreteScan2D cells;
    cells.reserve(scan.size());
    for (const Eigen::Vector2f& p : scan) cells.push_back(limits.CellIndex(p.cast<double>() + initial_translation));
    out.push_back(std::move(cells));
  }
  return out;
}

}  // namespace youbot::autonomy::slam
