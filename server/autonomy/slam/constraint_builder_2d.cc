#include "server/autonomy/slam/constraint_builder_2d.h"

#include <chrono>

namespace youbot::autonomy::slam {
namespace {

double MillisecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace

ConstraintBuilder2D::ConstraintBuilder2D(const ConstraintBuilderOptions& options)
    : options_(options), refiner_(options.gauss_newton_scan_matcher) {}

PointCloud ConstraintBuilder2D::FilterPoints(const PointCloud& returns) const {
  return AdaptiveVoxelFilter(returns, options_.adaptive_voxel_filter);
}

const FastCorrelativeScanMatcher2D& ConstraintBuilder2D::MatcherFor(int submap_id, const Submap2D& submap) {
  for (auto it = cache_.begin(); it != cache_.end(); ++it) {
    if (it->first == submap_id) {
      cache_.splice(cache_.begin(), cache_, it);
      return *cache_.front().second;
    }
  }
  const auto start = std::chrono::steady_clock::now();
  cache_.emplace_front(submap_id, std::make_unique<FastCorrelativeScanMatcher2D>(
                                      submap.grid(), options_.fast_correlative_scan_matcher));
  ++num_precomputations_;
  precomputation_ms_ += MillisecondsSince(start);
  while (static_cast<int>(cache_.size()) > std::max(1, options_.max_cached_submaps)) cache_.pop_back();
  return *cache_.front().second;
}

double ConstraintBuilder2D::FreeSpaceFraction(const ProbabilityGrid& grid, const PointCloud& points,
                                              const Rigid2d& pose, double free_space_probability) {
  if (points.empty()) return 0.0;
  int on_free = 0;
  for (const Eigen::Vector2f& p : points) {
    const Eigen::Array2i cell = grid.limits().CellIndex(pose * Eigen::Vector2d(p.cast<double>()));
    if (grid.IsKnown(cell) && grid.GetProbability(cell) < free_space_probability) ++on_free;
  }
  return static_cast<double>(on_free) / static_cast<double>(points.size());
}

std::optional<LoopClosureMatch> ConstraintBuilder2D::Match(int submap_id, const Submap2D& submap,
                                                           const PointCloud& points,
                                                           const Rigid2d& initial_relative_pose) {
  if (points.empty()) return std::nullopt;
  ++num_searches_;
  const FastCorrelativeScanMatcher2D& matcher = MatcherFor(submap_id, submap);
  const auto start = std::chrono::steady_clock::now();
  struct AddElapsed {
    std::chrono::steady_clock::time_point start;
    double* total;
    ~AddElapsed() { *total += MillisecondsSince(start); }
  } add_elapsed{start, &search_ms_};
  // The grid lives in local coordinates: the node's pose in the grid frame.
  const Rigid2d initial_in_grid = submap.local_pose() * initial_relative_pose;
  float score = 0.0f;
  Rigid2d found;
  if (!matcher.Match(initial_in_grid, points, static_cast<float>(options_.min_score), &score, &found)) {
    return std::nullopt;
  }
  Rigid2d refined;
  refiner_.Match(found.translation(), found, points, submap.grid(), &refined);
  if (options_.max_free_space_fraction < 1.0 &&
      FreeSpaceFraction(submap.grid(), points, refined, options_.free_space_probability) >
          options_.max_free_space_fraction) {
    ++num_rejected_free_space_;
    return std::nullopt;
  }
  return LoopClosureMatch{submap.local_pose().inverse() * refined, score};
}

}  // namespace youbot::autonomy::slam
