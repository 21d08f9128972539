#include "server/autonomy/slam/fast_correlative_scan_matcher_2d.h"

#include <algorithm>
#include <functional>

namespace youbot::autonomy::slam {

FastCorrelativeScanMatcher2D::FastCorrelativeScanMatcher2D(const ProbabilityGrid& grid,
                                                           const FastCorrelativeScanMatcherOptions& options)
    : options_(options), limits_(grid.limits()), stack_(grid, std::max(1, options.branch_and_bound_depth)) {}

bool FastCorrelativeScanMatcher2D::Match(const Rigid2d& initial_pose, const PointCloud& points, float min_score,
                                         float* score, Rigid2d* pose_estimate) const {
  return MatchInWindow(initial_pose, points, options_.linear_search_window, options_.angular_search_window,
                       min_score, score, pose_estimate);
}

bool FastCorrelativeScanMatcher2D::MatchInWindow(const Rigid2d& initial_pose, const PointCloud& points,
                                                 double linear_window, double angular_window, float min_score,
                                                 float* score, Rigid2d* pose_estimate) const {
  const PointCloud rotated = TransformPointCloud(points, Rigid2d::Rotation(initial_pose.rotation()));
  SearchParameters parameters(linear_window, angular_window, rotated, limits_.resolution,
                              options_.max_range_for_angular_step);
  return MatchWithSearchParameters(std::move(parameters), initial_pose, points, min_score, false, score,
                                   pose_estimate);
}

bool FastCorrelativeScanMatcher2D::MatchWithSearchParameters(SearchParameters parameters,
                                                             const Rigid2d& initial_pose, const PointCloud& points,
                                                             float min_score, bool exhaustive, float* score,
                                                             Rigid2d* pose_estimate) const {
  if (points.empty()) return false;
  const PointCloud rotated = TransformPointCloud(points, Rigid2d::Rotation(initial_pose.rotation()));
  const std::vector<PointCloud> rotated_scans = GenerateRotatedScans(rotated, parameters);
  const std::vector<DiscreteScan2D> scans = DiscretizeScans(limits_, rotated_scans, initial_pose.translation());
  parameters.ShrinkToFit(scans, Eigen::Array2i(limits_.width, limits_.height));

  Candidate2D best(0, 0, 0, parameters);
  best.score = min_score;
  if (exhaustive) {
    std::vector<Candidate2D> all;
    for (int s = 0; s < parameters.num_scans; ++s) {
      const auto& b = parameters.linear_bounds[s];
      for (int x = b.min_x; x <= b.max_x; ++x) {
        for (int y = b.min_y; y <= b.max_y; ++y) all.emplace_back(s, x, y, parameters);
      }
    }
    ScoreCandidates(stack_.Get(0), scans, &all);
    for (const Candidate2D& c : all) {
      if (c.score > best.score) best = c;
    }
  } else {
    const std::vector<Candidate2D> lowest = ComputeLowestResolutionCandidates(scans, parameters);
    best = BranchAndBound(scans, parameters, lowest, stack_.max_depth(), min_score);
  }
  if (best.score <= min_score) return false;
  *score = best.score;
  *pose_estimate = Rigid2d(initial_pose.translation() + Eigen::Vector2d(best.x, best.y),
                           initial_pose.rotation() + best.orientation);
  return true;
}

std::vector<Candidate2D> FastCorrelativeScanMatcher2D::ComputeLowestResolutionCandidates(
    const std::vector<DiscreteScan2D>& scans, const SearchParameters& parameters) const {
  const int step = 1 << stack_.max_depth();
  std::vector<Candidate2D> candidates;
  for (int s = 0; s < parameters.num_scans; ++s) {
    const auto& b = parameters.linear_bounds[s];
    for (int x = b.min_x; x <= b.max_x; x += step) {
      for (int y = b.min_y; y <= b.max_y; y += step) candidates.emplace_back(s, x, y, parameters);
    }
  }
  ScoreCandidates(stack_.Get(stack_.max_depth()), scans, &candidates);
  return candidates;
}

void FastCorrelativeScanMatcher2D::ScoreCandidates(const PrecomputationGrid2D& grid,
                                                   const std::vector<DiscreteScan2D>& scans,
                                                   std::vector<Candidate2D>* candidates) const {
  for (Candidate2D& candidate : *candidates) {
    const DiscreteScan2D& scan = scans[candidate.scan_index];
    int sum = 0;
    const Eigen::Array2i offset(candidate.x_offset, candidate.y_offset);
    for (const Eigen::Array2i& cell : scan) sum += grid.GetValue(cell + offset);
    candidate.score = PrecomputationGrid2D::ToScore(static_cast<float>(sum) / static_cast<float>(scan.size()));
  }
  std::sort(candidates->begin(), candidates->end(), std::greater<Candidate2D>());
}

Candidate2D FastCorrelativeScanMatcher2D::BranchAndBound(const std::vector<DiscreteScan2D>& scans,
                                                         const SearchParameters& parameters,
                                                         const std::vector<Candidate2D>& candidates, int depth,
                                                         float min_score) const {
  if (depth == 0) return candidates.front();
  Candidate2D best(0, 0, 0, parameters);
  best.score = min_score;
  for (const Candidate2D& candidate : candidates) {
    if (candidate.score <= best.score) break;
    std::vector<Candidate2D> children;
    children.reserve(4);
    const int half = 1 << (depth - 1);
    const auto& b = parameters.linear_bounds[candidate.scan_index];
    for (const int dx : {0, half}) {
      if (candidate.x_offset + dx > b.max_x) break;
      for (const int dy : {0, half}) {
        if (candidate.y_offset + dy > b.max_y) break;
        children.emplace_back(candidate.scan_index, candidate.x_offset + dx, candidate.y_offset + dy, parameters);
      }
    }
    ScoreCandidates(stack_.Get(depth - 1), scans, &children);
    const Candidate2D found = BranchAndBound(scans, parameters, children, depth - 1, best.score);
    if (found.score > best.score) best = found;
  }
  return best;
}

}  // namespace youbot::autonomy::slam
