#include "server/autonomy/slam/real_time_correlative_scan_matcher_2d.h"

#include <algorithm>
#include <cmath>

namespace youbot::autonomy::slam {

RealTimeCorrelativeScanMatcher2D::RealTimeCorrelativeScanMatcher2D(
    const RealTimeCorrelativeScanMatcherOptions& options)
    : options_(options) {}

double RealTimeCorrelativeScanMatcher2D::Match(const Rigid2d& initial_pose, const PointCloud& points,
                                               const ProbabilityGrid& grid, Rigid2d* pose_estimate) const {
  *pose_estimate = initial_pose;
  if (points.empty()) return 0.0;
  const PointCloud rotated = TransformPointCloud(points, Rigid2d::Rotation(initial_pose.rotation()));
  const SearchParameters parameters(options_.linear_search_window, options_.angular_search_window, rotated,
                                    grid.limits().resolution, options_.max_range_for_angular_step);
  const std::vector<PointCloud> rotated_scans = GenerateRotatedScans(rotated, parameters);
  const std::vector<DiscreteScan2D> discrete_scans =
      DiscretizeScans(grid.limits(), rotated_scans, initial_pose.translation());
  std::vector<Candidate2D> candidates;
  for (int s = 0; s < parameters.num_scans; ++s) {
    const SearchParameters::LinearBounds& b = parameters.linear_bounds[s];
    for (int x = b.min_x; x <= b.max_x; ++x) {
      for (int y = b.min_y; y <= b.max_y; ++y) candidates.emplace_back(s, x, y, parameters);
    }
  }
  ScoreCandidates(grid, discrete_scans, &candidates);
  const auto best = std::max_element(candidates.begin(), candidates.end());
  *pose_estimate = Rigid2d(initial_pose.translation() + Eigen::Vector2d(best->x, best->y),
                           initial_pose.rotation() + best->orientation);
  return best->score;
}

void RealTimeCorrelativeScanMatcher2D::ScoreCandidates(const ProbabilityGrid& grid,
                                                       const std::vector<DiscreteScan2D>& discrete_scans,
                                                       std::vector<Candidate2D>* candidates) const {
  const MapLimits& limits = grid.limits();
  const std::vector<uint16_t>& cells = grid.cells();
  const std::vector<float>& table = ValueToProbabilityTable();
  for (Candidate2D& candidate : *candidates) {
    const DiscreteScan2D& scan = discrete_scans[candidate.scan_index];
    float sum = 0.0f;
    for (const Eigen::Array2i& cell : scan) {
      const int x = cell.x() + candidate.x_offset;
      const int y = cell.y() + candidate.y_offset;
      if (x < 0 || y < 0 || x >= limits.width || y >= limits.height) {
        sum += kMinProbability;
      } else {
        sum += table[cells[static_cast<size_t>(y) * limits.width + x]];
      }
    }
    candidate.score = scan.empty() ? 0.0f : sum / static_cast<float>(scan.size());
    candidate.score *= static_cast<float>(std::exp(-std::pow(
        std::hypot(candidate.x, candidate.y) * options_.translation_delta_cost_weight +
            std::abs(candidate.orientation) * options_.rotation_delta_cost_weight,
        2.0)));
  }
}

}  // namespace youbot::autonomy::slam
