// ConstraintBuilder2D: loop-closure constraints between a node (a scan) and a finished
// submap, as Cartographer's mapping/internal/constraints/constraint_builder_2d.h
// (Hess et al. 2016, section V.B-C).
//
// For a (node, submap) pair whose current global estimates lie within
// max_constraint_distance, and that the per-submap sampler lets through: (1) express
// the node's pose in the submap's grid frame; (2) branch-and-bound search of the window
// around it (FastCorrelativeScanMatcher2D, precomputed once per submap and cached, LRU);
// (3) reject below min_score; (4) refine with Gauss-Newton on the submap; (5) verify
// free space: reject the match when more than max_free_space_fraction of the node's
// points fall on cells the submap saw as free (p < free_space_probability): a scan of
// another place that aliases onto long straight walls (houses, corridors) scores high on
// the walls it shares but puts its other returns into the submap's known free space;
// (6) emit the relative pose submap -> node. The searches run synchronously; the pose graph bounds
// how many run per added node, which keeps a tick's cost bounded.
#ifndef YOUBOT_SERVER_AUTONOMY_SLAM_CONSTRAINT_BUILDER_2D_H_
#define YOUBOT_SERVER_AUTONOMY_SLAM_CONSTRAINT_BUILDER_2D_H_

#include <limits>
#include <list>
#include <memory>
#include <optional>
#include <utility>

#include "server/autonomy/slam/fast_correlative_scan_matcher_2d.h"
#include "server/autonomy/slam/gauss_newton_scan_matcher_2d.h"
#include "server/autonomy/slam/range_data.h"
#include "server/autonomy/slam/submap_2d.h"

namespace youbot::autonomy::slam {

struct ConstraintBuilderOptions {
  double sampling_ratio = 0.3;           // fraction of (node, submap) pairs searched
  double max_constraint_distance = 15.0; // m, node to submap origin
  double min_score = 0.55;
  AdaptiveVoxelFilterOptions adaptive_voxel_filter{0.9, 100, 50.0};  // the node's points
  // The search window bounds how far a closure may move a node from its current
  // estimate. With a 5 m lidar in a house of straight walls a wide window mostly finds
  // aliases (a 7 m window: nearly half of the accepted closures were metres off), and
  // local SLAM drifts far less than 1.5 m between revisits.
  FastCorrelativeScanMatcherOptions fast_correlative_scan_matcher{1.5, 0.5236, 5, 10.0};
  GaussNewtonScanMatcherOptions gauss_newton_scan_matcher{20.0, 10.0, 1.0, 20, 1e-6};
  int max_cached_submaps = 12;  // precomputed grid stacks kept in memory
  // Free-space verification of a match (step 5); 1 disables it.
  double max_free_space_fraction = 0.05;
  double free_space_probability = 0.45;
  // Reject a match whose translation the scan does not constrain in every direction: the
  // smaller over the larger eigenvalue of sum g g^T over the points' map gradients g at
  // the refined pose (a corridor's walls give ~0: the match may slide along it). 0 = off.
  double min_translation_information_ratio = 0.0;
};

// Keeps `ratio` of the pulses, deterministically (Cartographer's FixedRatioSampler).
class FixedRatioSampler {
 public:
  explicit FixedRatioSampler(double ratio = 1.0) : ratio_(ratio) {}
  bool Pulse() {
    ++pulses_;
    if (static_cast<double>(samples_) / pulses_ < ratio_) {
      ++samples_;
      return true;
    }
    return false;
  }

 private:
  double ratio_;
  long pulses_ = 0;
  long samples_ = 0;
};

struct LoopClosureMatch {
  Rigid2d relative_pose;  // node in the submap frame
  float score = 0.0f;
};

class ConstraintBuilder2D {
 public:
  explicit ConstraintBuilder2D(const ConstraintBuilderOptions& options = {});

  const ConstraintBuilderOptions& options() const { return options_; }

  // Filters a node's returns (tracking frame) into the points used for loop closure.
  PointCloud FilterPoints(const PointCloud& returns) const;

  // Searches around initial_relative_pose (node in submap frame). Returns the refined
  // relative pose when the match scores above min_score.
  // max_linear_window (m) and max_angular_window (rad) narrow the options' window when
  // smaller.
  std::optional<LoopClosureMatch> Match(int submap_id, const Submap2D& submap, const PointCloud& points,
                                        const Rigid2d& initial_relative_pose,
                                        double max_linear_window = std::numeric_limits<double>::infinity(),
                                        double max_angular_window = std::numeric_limits<double>::infinity());

  int num_searches() const { return num_searches_; }
  // Branch-and-bound precomputations (cache misses) and wall time, ms: building them, and
  // the searches themselves (branch and bound, refinement, free-space check).
  int num_precomputations() const { return num_precomputations_; }
  double precomputation_ms() const { return precomputation_ms_; }
  double search_ms() const { return search_ms_; }
  // Matches that scored above min_score but failed the free-space check.
  int num_rejected_free_space() const { return num_rejected_free_space_; }
  // Matches that passed the free-space check but were degenerate in translation.
  int num_rejected_degenerate() const { return num_rejected_degenerate_; }

  // The ratio of min_translation_information_ratio for `points` at `pose` in `grid`.
  static double TranslationInformationRatio(const ProbabilityGrid& grid, const PointCloud& points,
                                            const Rigid2d& pose);

  // The fraction of `points` (tracking frame) that fall, at `pose` (grid frame), on
  // cells of `grid` known to be free (p < free_space_probability).
  static double FreeSpaceFraction(const ProbabilityGrid& grid, const PointCloud& points, const Rigid2d& pose,
                                  double free_space_probability);

 private:
  const FastCorrelativeScanMatcher2D& MatcherFor(int submap_id, const Submap2D& submap);

  ConstraintBuilderOptions options_;
  GaussNewtonScanMatcher2D refiner_;
  std::list<std::pair<int, std::unique_ptr<FastCorrelativeScanMatcher2D>>> cache_;  // most recent first
  int num_searches_ = 0;
  int num_rejected_free_space_ = 0;
  int num_rejected_degenerate_ = 0;
  int num_precomputations_ = 0;
  double precomputation_ms_ = 0.0;
  double search_ms_ = 0.0;
};

}  // namespace youbot::autonomy::slam

#endif  // YOUBOT_SERVER_AUTONOMY_SLAM_CONSTRAINT_BUILDER_2D_H_
