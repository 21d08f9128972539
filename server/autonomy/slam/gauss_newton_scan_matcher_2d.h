// GaussNewtonScanMatcher2D: scan-to-submap refinement by Levenberg-Marquardt (damped
// Gauss-Newton) on a bicubically interpolated grid, as Cartographer's CeresScanMatcher2D
// (Hess, Kohler, Rapp, Andor 2016, "Real-Time Loop Closure in 2D LIDAR SLAM", ICRA,
// section IV, eq. (CS)).
//
// Minimises over the pose xi = (x, y, theta):
//   sum_k (w_occ / sqrt(K) * (1 - M_smooth(T_xi p_k)))^2            (points fit the map)
//   + w_t^2 * |t_xi - t_prediction|^2 + w_r^2 * (theta_xi - theta_initial)^2
// with analytic Jacobians; the two regularisers keep the match near the motion
// prediction where the map is ambiguous (long corridors).
#ifndef YOUBOT_SERVER_AUTONOMY_SLAM_GAUSS_NEWTON_SCAN_MATCHER_2D_H_
#define YOUBOT_SERVER_AUTONOMY_SLAM_GAUSS_NEWTON_SCAN_MATCHER_2D_H_

#include "server/autonomy/slam/probability_grid.h"
#include "server/autonomy/slam/range_data.h"
#include "server/autonomy/slam/rigid2d.h"

namespace youbot::autonomy::slam {

struct GaussNewtonScanMatcherOptions {
  double occupied_space_weight = 1.0;
  double translation_weight = 10.0;
  double rotation_weight = 40.0;
  int max_iterations = 20;
  double parameter_tolerance = 1e-6;  // stop when the step is this small (m / rad)
};

struct ScanMatchSummary {
  double initial_cost = 0.0;
  double final_cost = 0.0;
  int iterations = 0;
  // Mean 1 - cost over the points at the final pose, in [kMinProbability, kMaxProbability].
  double mean_probability = 0.0;
};

class GaussNewtonScanMatcher2D {
 public:
  explicit GaussNewtonScanMatcher2D(const GaussNewtonScanMatcherOptions& options = {});

  // points in the tracking frame; poses of the tracking frame in the grid frame.
  void Match(const Eigen::Vector2d& target_translation, const Rigid2d& initial_pose, const PointCloud& points,
             const ProbabilityGrid& grid, Rigid2d* pose_estimate, ScanMatchSummary* summary = nullptr) const;

 private:
  GaussNewtonScanMatcherOptions options_;
};

}  // namespace youbot::autonomy::slam

#endif  // YOUBOT_SERVER_AUTONOMY_SLAM_GAUSS_NEWTON_SCAN_MATCHER_2D_H_
