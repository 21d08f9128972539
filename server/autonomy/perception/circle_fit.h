// Circle fitting in the plane: algebraic fits (Kasa, Taubin), geometric Gauss-Newton
// refinement (free or fixed radius, optional Huber weights) and RANSAC against outliers.
//
// All functions are pure. Distances are geometric: |‖p - c‖ - r|.
#ifndef YOUBOT_SERVER_AUTONOMY_PERCEPTION_CIRCLE_FIT_H_
#define YOUBOT_SERVER_AUTONOMY_PERCEPTION_CIRCLE_FIT_H_

#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include <Eigen/Core>

namespace youbot::autonomy::perception {

struct Circle {
  Eigen::Vector2d center = Eigen::Vector2d::Zero();
  double radius = 0.0;
};

// Kasa's linear least-squares fit (minimises algebraic distance). Biased towards small
// radii on short arcs; use as an initial guess. Needs >= 3 points not on a line.
std::optional<Circle> FitCircleKasa(std::span<const Eigen::Vector2d> points,
                                    std::span<const double> weights = {});

// Taubin's algebraic fit (Chernov's Newton formulation): nearly unbiased on partial arcs.
std::optional<Circle> FitCircleTaubin(std::span<const Eigen::Vector2d> points,
                                      std::span<const double> weights = {});

struct GeometricFitOptions {
  int max_iterations = 30;
  double tolerance = 1e-7;    // m, stop when the step is smaller
  double huber_delta = 0.0;   // m; > 0 turns on Huber IRLS weights (robust to mild outliers)
};

// Levenberg-damped Gauss-Newton on the geometric distance, radius free.
Circle RefineCircle(std::span<const Eigen::Vector2d> points, const Circle& initial,
                    std::span<const double> weights = {}, const GeometricFitOptions& options = {});

// Same with the radius held at `radius`: only the centre moves.
Eigen::Vector2d RefineCircleCenter(std::span<const Eigen::Vector2d> points,
                                   const Eigen::Vector2d& initial_center, double radius,
                                   std::span<const double> weights = {},
                                   const GeometricFitOptions& options = {});

// RMS geometric distance of the points to the circle (weighted when weights are given).
double CircleRms(std::span<const Eigen::Vector2d> points, const Circle& circle,
                 std::span<const double> weights = {});

struct RansacCircleOptions {
  int iterations = 300;
  double inlier_threshold = 0.01;  // m
  double fixed_radius = 0.0;       // m; > 0 fits the centre only (2-point samples)
  double min_radius = 0.0;         // m, candidates outside [min, max] are rejected
  double max_radius = 1e9;         // m
  int min_inliers = 3;
  uint32_t seed = 1;
};

struct CircleFitResult {
  bool ok = false;
  Circle circle;
  double rms = 0.0;  // m, over the inliers
  std::vector<int> inliers;
};

// RANSAC (3-point, or 2-point with a fixed radius) followed by a geometric refinement on
// the inliers, a re-selection of inliers and a second refinement.
CircleFitResult FitCircleRansac(std::span<const Eigen::Vector2d> points,
                                const RansacCircleOptions& options = {});

}  // namespace youbot::autonomy::perception

#endif  // YOUBOT_SERVER_AUTONOMY_PERCEPTION_CIRCLE_FIT_H_
