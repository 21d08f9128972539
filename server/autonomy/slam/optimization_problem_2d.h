// OptimizationProblem2D: sparse nonlinear least squares over planar poses, the pose-graph
// back end (Hess et al. 2016, section V.A, eq. (SPA); Konolige et al. 2010, "Efficient
// Sparse Pose Adjustment for 2D Mapping"). Replaces Cartographer's Ceres problem with a
// hand-written Levenberg-Marquardt over Eigen's sparse Cholesky.
//
// Variables: poses xi_i = (x, y, theta) in the global frame; some may be fixed (gauge).
// Factors:
//   - relative pose a -> b with measurement z:  e = (R_a^T (t_b - t_a) - t_z,
//     wrap(theta_b - theta_a - theta_z)), weighted by diag(w_t, w_t, w_r);
//   - position prior: e = w_p (t_i - p);  yaw prior: e = w_y wrap(theta_i - yaw).
// Each factor may carry a robust loss rho on its squared whitened error s (Huber or
// Cauchy, Ceres' conventions), applied by iteratively reweighted least squares.
//
// Steps per iteration: (1) linearise every factor (analytic Jacobians); (2) accumulate
// J^T W J and J^T W e into a 3x3-block sparse matrix whose pattern is built once per
// solve; (3) factorise H + lambda diag(H) with SimplicialLDLT and AMD ordering (symbolic
// analysis once per solve); (4) accept the step if the robust cost drops, else raise
// lambda (Levenberg-Marquardt); stop on a small relative cost change.
#ifndef YOUBOT_SERVER_AUTONOMY_SLAM_OPTIMIZATION_PROBLEM_2D_H_
#define YOUBOT_SERVER_AUTONOMY_SLAM_OPTIMIZATION_PROBLEM_2D_H_

#include <vector>

#include <Eigen/Core>

#include "server/autonomy/slam/rigid2d.h"

namespace youbot::autonomy::slam {

enum class RobustLoss { kNone, kHuber, kCauchy };

struct RelativePoseFactor {
  int from = 0;
  int to = 0;
  Rigid2d measurement;             // pose of `to` in the frame of `from`
  double translation_weight = 1.0; // 1 / sigma (1/m)
  double rotation_weight = 1.0;    // 1 / sigma (1/rad)
  RobustLoss loss = RobustLoss::kNone;
  double loss_scale = 1.0;         // in units of the whitened error
};

struct PositionPriorFactor {
  int variable = 0;
  Eigen::Vector2d position = Eigen::Vector2d::Zero();
  double weight = 1.0;  // 1 / sigma (1/m)
  RobustLoss loss = RobustLoss::kNone;
  double loss_scale = 1.0;
};

struct YawPriorFactor {
  int variable = 0;
  double yaw = 0.0;
  double weight = 1.0;  // 1 / sigma (1/rad)
};

struct OptimizationOptions {
  int max_iterations = 10;
  double function_tolerance = 1e-5;  // stop when the relative cost change is below this
  double initial_lambda = 1e-5;
};

struct OptimizationSummary {
  int iterations = 0;
  double initial_cost = 0.0;
  double final_cost = 0.0;
  int num_variables = 0;
  int num_factors = 0;
  double wall_ms = 0.0;
};

class OptimizationProblem2D {
 public:
  explicit OptimizationProblem2D(const OptimizationOptions& options = {}) : options_(options) {}

  // Optimises `poses` in place; poses with fixed[i] stay.
  OptimizationSummary Solve(std::vector<Eigen::Vector3d>* poses, const std::vector<bool>& fixed,
                            const std::vector<RelativePoseFactor>& relative,
                            const std::vector<PositionPriorFactor>& positions,
                            const std::vector<YawPriorFactor>& yaws) const;

  // rho(s) and rho'(s) of a loss at squared whitened error s.
  static void EvaluateLoss(RobustLoss loss, double scale, double s, double* rho, double* drho);

 private:
  OptimizationOptions options_;
};

}  // namespace youbot::autonomy::slam

#endif  // YOUBOT_SERVER_AUTONOMY_SLAM_OPTIMIZATION_PROBLEM_2D_H_
