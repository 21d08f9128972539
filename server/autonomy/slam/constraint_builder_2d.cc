#include "server/autonomy/slam/constraint_builder_2d.h"

#include <algorithm>
#include <chrono>

#include <Eigen/Eigenvalues>

#include "server/autonomy/slam/interpolated_grid.h"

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

double ConstraintBuilder2D::TranslationInformationRatio(const ProbabilityGrid& grid, const PointCloud& points,
                                                        const Rigid2d& pose) {
  const InterpolatedCostGrid field(grid);
  Eigen::Matrix2d information = Eigen::Matrix2d::Zero();
  for (const Eigen::Vector2f& p : points) {
    const Eigen::Vector2d q = pose * Eigen::Vector2d(p.cast<double>());
    Eigen::Vector2d g;
    field.Evaluate(q.x(), q.y(), &g.x(), &g.y());
    information.noalias() += g * g.transpose();
  }
  const Eigen::Vector2d eigenvalues = Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(information).eigenvalues();
  return eigenvalues.y() > 0.0 ? eigenvalues.x() / eigenvalues.y() : 0.0;
}

std::optional<LoopClosureMatch> ConstraintBuilder2D::Match(int submap_id, const Submap2D& submap,
                                                           const PointCloud& points,
                                                           const Rigid2d& initial_relative_pose,
                                                           double max_linear_window, double max_angular_window) {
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
  const FastCorrelativeScanMatcherOptions& window = options_.fast_correlative_scan_matcher;
  if (!matcher.MatchInWindow(initial_in_grid, points, std::min(window.linear_search_window, max_linear_window),
                             std::min(window.angular_search_window, max_angular_window),
                             static_cast<float>(options_.min_score), &score, &found)) {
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
  if (options_.min_translation_information_ratio > 0.0 &&
      TranslationInformationRatio(submap.grid(), points, refined) < options_.min_translation_information_ratio) {
    ++num_rejected_degenerate_;
    return std::nullopt;
  }
  return LoopClosureMatch{submap.local_pose().inverse() * refined, score};
}

}  // namespace youbot::autonomy::slam
