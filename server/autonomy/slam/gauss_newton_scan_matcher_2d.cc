#include "server/autonomy/slam/gauss_newton_scan_matcher_2d.h"

#include <cmath>

#include <Eigen/Dense>

#include "server/autonomy/slam/interpolated_grid.h"

namespace youbot::autonomy::slam {
namespace {

struct Linearization {
  double cost = 0.0;
  double mean_probability = 0.0;
  Eigen::Matrix3d hessian = Eigen::Matrix3d::Zero();
  Eigen::Vector3d gradient = Eigen::Vector3d::Zero();
};

}  // namespace

GaussNewtonScanMatcher2D::GaussNewtonScanMatcher2D(const GaussNewtonScanMatcherOptions& options)
    : options_(options) {}

void GaussNewtonScanMatcher2D::Match(const Eigen::Vector2d& target_translation, const Rigid2d& initial_pose,
                                     const PointCloud& points, const ProbabilityGrid& grid,
                                     Rigid2d* pose_estimate, ScanMatchSummary* summary) const {
  const InterpolatedCostGrid field(grid);
  const double target_rotation = initial_pose.rotation();
  const double scale = points.empty() ? 0.0 : options_.occupied_space_weight / std::sqrt(points.size());
  const double wt = options_.translation_weight;
  const double wr = options_.rotation_weight;

  // Cost (0.5 * sum of squared residuals) and, when asked, J^T J and J^T r at xi.
  auto linearize = [&](const Eigen::Vector3d& xi, bool with_derivatives) {
    Linearization lin;
    const double c = std::cos(xi.z());
    const double s = std::sin(xi.z());
    double probability_sum = 0.0;
    for (const Eigen::Vector2f& pf : points) {
      const double px = pf.x();
      const double py = pf.y();
      const double qx = c * px - s * py + xi.x();
      const double qy = s * px + c * py + xi.y();
      double gx = 0.0;
      double gy = 0.0;
      const double cost = field.Evaluate(qx, qy, &gx, &gy);
      probability_sum += 1.0 - cost;
      const double r = scale * cost;
      lin.cost += 0.5 * r * r;
      if (with_derivatives) {
        const Eigen::Vector3d j(scale * gx, scale * gy, scale * (gx * (-s * px - c * py) + gy * (c * px - s * py)));
        lin.hessian.noalias() += j * j.transpose();
        lin.gradient += j * r;
      }
    }
    lin.mean_probability = points.empty() ? 0.0 : probability_sum / points.size();
    const Eigen::Vector2d dt = xi.head<2>() - target_translation;
    const double dr = NormalizeAngle(xi.z() - target_rotation);
    lin.cost += 0.5 * (wt * wt * dt.squaredNorm() + wr * wr * dr * dr);
    if (with_derivatives) {
      lin.hessian(0, 0) += wt * wt;
      lin.hessian(1, 1) += wt * wt;
      lin.hessian(2, 2) += wr * wr;
      lin.gradient.head<2>() += wt * wt * dt;
      lin.gradient.z() += wr * wr * dr;
    }
    return lin;
  };

  Eigen::Vector3d xi = initial_pose.ToVector();
  Linearization lin = linearize(xi, true);
  const double initial_cost = lin.cost;
  double lambda = 1e-4;
  int iteration = 0;
  for (; iteration < options_.max_iterations; ++iteration) {
    Eigen::Matrix3d damped = lin.hessian;
    damped.diagonal() *= 1.0 + lambda;
    const Eigen::Vector3d step = damped.ldlt().solve(-lin.gradient);
    if (!step.allFinite()) break;
    const Eigen::Vector3d candidate = xi + step;
    const Linearization trial = linearize(candidate, true);
    if (trial.cost < lin.cost) {
      xi = candidate;
      lin = trial;
      lambda = std::max(1e-9, lambda * 0.1);
      if (step.norm() < options_.parameter_tolerance) break;
    } else {
      lambda *= 10.0;
      if (lambda > 1e6) break;
    }
  }
  *pose_estimate = Rigid2d(xi.head<2>(), xi.z());
  if (summary != nullptr) {
    summary->initial_cost = initial_cost;
    summary->final_cost = lin.cost;
    summary->iterations = iteration;
    summary->mean_probability = lin.mean_probability;
  }
}

}  // namespace youbot::autonomy::slam
