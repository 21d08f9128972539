#include "server/autonomy/perception/circle_fit.h"

#include <algorithm>
#include <cmath>
#include <random>

#include <Eigen/Dense>

namespace youbot::autonomy::perception {
namespace {

double WeightAt(std::span<const double> weights, size_t i) {
  return weights.empty() ? 1.0 : weights[i];
}

// Weighted centroid and total weight.
Eigen::Vector2d Centroid(std::span<const Eigen::Vector2d> points, std::span<const double> weights,
                         double* total) {
  Eigen::Vector2d sum = Eigen::Vector2d::Zero();
  double w_sum = 0.0;
  for (size_t i = 0; i < points.size(); ++i) {
    const double w = WeightAt(weights, i);
    sum += w * points[i];
    w_sum += w;
  }
  *total = w_sum;
  return w_sum > 0 ? Eigen::Vector2d(sum / w_sum) : Eigen::Vector2d::Zero();
}

bool Finite(const Circle& c) {
  return std::isfinite(c.center.x()) && std::isfinite(c.center.y()) && std::isfinite(c.radius) &&
         c.radius > 0;
}

std::optional<Circle> CircleFrom3(const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                                  const Eigen::Vector2d& c) {
  const double d = 2.0 * (a.x() * (b.y() - c.y()) + b.x() * (c.y() - a.y()) + c.x() * (a.y() - b.y()));
  const double scale = std::max({(b - a).squaredNorm(), (c - a).squaredNorm(), 1e-12});
  if (std::abs(d) < 1e-9 * scale) return std::nullopt;
  const double a2 = a.squaredNorm(), b2 = b.squaredNorm(), c2 = c.squaredNorm();
  Circle out;
  out.center.x() = (a2 * (b.y() - c.y()) + b2 * (c.y() - a.y()) + c2 * (a.y() - b.y())) / d;
  out.center.y() = (a2 * (c.x() - b.x()) + b2 * (a.x() - c.x()) + c2 * (b.x() - a.x())) / d;
  out.radius = (a - out.center).norm();
  if (!Finite(out)) return std::nullopt;
  return out;
}

double Huber(double r, double delta) {
  const double a = std::abs(r);
  return (delta <= 0 || a <= delta) ? 1.0 : delta / a;
}

// True when the points (about their centroid m) span a line or less.
bool Collinear(std::span<const Eigen::Vector2d> points, const Eigen::Vector2d& m) {
  Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
  for (const Eigen::Vector2d& p : points) cov += (p - m) * (p - m).transpose();
  const Eigen::Vector2d ev = Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(cov).eigenvalues();
  return !(ev(0) > 1e-12 * std::max(ev(1), 1e-300));
}

}  // namespace

std::optional<Circle> FitCircleKasa(std::span<const Eigen::Vector2d> points,
                                    std::span<const double> weights) {
  if (points.size() < 3) return std::nullopt;
  double total = 0.0;
  const Eigen::Vector2d m = Centroid(points, weights, &total);
  if (total <= 0 || Collinear(points, m)) return std::nullopt;
  // Solve u^2 + v^2 + D u + E v + F = 0 in centred coordinates.
  Eigen::Matrix3d ata = Eigen::Matrix3d::Zero();
  Eigen::Vector3d atb = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < points.size(); ++i) {
    const double w = WeightAt(weights, i);
    const Eigen::Vector2d q = points[i] - m;
    const Eigen::Vector3d row(q.x(), q.y(), 1.0);
    ata += w * row * row.transpose();
    atb += w * row * (-q.squaredNorm());
  }
  const Eigen::Vector3d s = ata.ldlt().solve(atb);
  Circle c;
  c.center = m + Eigen::Vector2d(-s(0) / 2, -s(1) / 2);
  const double r2 = s(0) * s(0) / 4 + s(1) * s(1) / 4 - s(2);
  if (!(r2 > 0)) return std::nullopt;
  c.radius = std::sqrt(r2);
  if (!Finite(c)) return std::nullopt;
  return c;
}

std::optional<Circle> FitCircleTaubin(std::span<const Eigen::Vector2d> points,
                                      std::span<const double> weights) {
  if (points.size() < 3) return std::nullopt;
  double total = 0.0;
  const Eigen::Vector2d m = Centroid(points, weights, &total);
  if (total <= 0 || Collinear(points, m)) return std::nullopt;
  double mxx = 0, myy = 0, mxy = 0, mxz = 0, myz = 0, mzz = 0;
  for (size_t i = 0; i < points.size(); ++i) {
    const double w = WeightAt(weights, i) / total;
    const double x = points[i].x() - m.x(), y = points[i].y() - m.y();
    const double z = x * x + y * y;
    mxx += w * x * x;
    myy += w * y * y;
    mxy += w * x * y;
    mxz += w * x * z;
    myz += w * y * z;
    mzz += w * z * z;
  }
  const double mz = mxx + myy;
  const double cov_xy = mxx * myy - mxy * mxy;
  const double var_z = mzz - mz * mz;
  const double a3 = 4 * mz;
  const double a2 = -3 * mz * mz - mzz;
  const double a1 = var_z * mz + 4 * cov_xy * mz - mxz * mxz - myz * myz;
  const double a0 = mxz * (mxz * myy - myz * mxy) + myz * (myz * mxx - mxz * mxy) - var_z * cov_xy;
  const double a22 = a2 + a2, a33 = a3 + a3 + a3;
  double x = 0.0, y = a0;
  for (int iter = 0; iter < 99; ++iter) {
    const double dy = a1 + x * (a22 + a33 * x);
    if (dy == 0) break;
    const double x_new = x - y / dy;
    if (x_new == x || !std::isfinite(x_new)) break;
    const double y_new = a0 + x_new * (a1 + x_new * (a2 + x_new * a3));
    if (std::abs(y_new) >= std::abs(y)) break;
    x = x_new;
    y = y_new;
  }
  const double det = x * x - x * mz + cov_xy;
  if (std::abs(det) < 1e-300) return std::nullopt;
  const double xc = (mxz * (myy - x) - myz * mxy) / det / 2;
  const double yc = (myz * (mxx - x) - mxz * mxy) / det / 2;
  Circle c;
  c.center = m + Eigen::Vector2d(xc, yc);
  c.radius = std::sqrt(xc * xc + yc * yc + mz);
  if (!Finite(c)) return std::nullopt;
  return c;
}

Circle RefineCircle(std::span<const Eigen::Vector2d> points, const Circle& initial,
                    std::span<const double> weights, const GeometricFitOptions& options) {
  if (points.size() < 3) return initial;
  Eigen::Vector3d p(initial.center.x(), initial.center.y(), initial.radius);
  double lambda = 1e-3;
  const auto cost = [&](const Eigen::Vector3d& q) {
    double s = 0.0;
    for (size_t i = 0; i < points.size(); ++i) {
      const double r = (points[i] - q.head<2>()).norm() - q(2);
      const double w = WeightAt(weights, i) * Huber(r, options.huber_delta);
      s += w * r * r;
    }
    return s;
  };
  double current = cost(p);
  for (int iter = 0; iter < options.max_iterations; ++iter) {
    Eigen::Matrix3d jtj = Eigen::Matrix3d::Zero();
    Eigen::Vector3d jtr = Eigen::Vector3d::Zero();
    for (size_t i = 0; i < points.size(); ++i) {
      const Eigen::Vector2d d = points[i] - p.head<2>();
      const double n = d.norm();
      if (n < 1e-12) continue;
      const double r = n - p(2);
      const double w = WeightAt(weights, i) * Huber(r, options.huber_delta);
      const Eigen::Vector3d j(-d.x() / n, -d.y() / n, -1.0);
      jtj += w * j * j.transpose();
      jtr += w * j * r;
    }
    bool accepted = false;
    for (int k = 0; k < 10 && !accepted; ++k) {
      Eigen::Matrix3d a = jtj;
      a.diagonal() += lambda * (jtj.diagonal().array() + 1e-12).matrix();
      const Eigen::Vector3d step = a.ldlt().solve(-jtr);
      if (!step.allFinite()) break;
      const Eigen::Vector3d candidate = p + step;
      const double c = cost(candidate);
      if (c <= current && candidate(2) > 0) {
        p = candidate;
        current = c;
        lambda = std::max(lambda * 0.3, 1e-9);
        accepted = true;
        if (step.norm() < options.tolerance) return Circle{p.head<2>(), p(2)};
      } else {
        lambda *= 10;
      }
    }
    if (!accepted) break;
  }
  return Circle{p.head<2>(), p(2)};
}

Eigen::Vector2d RefineCircleCenter(std::span<const Eigen::Vector2d> points,
                                   const Eigen::Vector2d& initial_center, double radius,
                                   std::span<const double> weights,
                                   const GeometricFitOptions& options) {
  if (points.empty()) return initial_center;
  Eigen::Vector2d c = initial_center;
  double lambda = 1e-3;
  const auto cost = [&](const Eigen::Vector2d& q) {
    double s = 0.0;
    for (size_t i = 0; i < points.size(); ++i) {
      const double r = (points[i] - q).norm() - radius;
      s += WeightAt(weights, i) * Huber(r, options.huber_delta) * r * r;
    }
    return s;
  };
  double current = cost(c);
  for (int iter = 0; iter < options.max_iterations; ++iter) {
    Eigen::Matrix2d jtj = Eigen::Matrix2d::Zero();
    Eigen::Vector2d jtr = Eigen::Vector2d::Zero();
    for (size_t i = 0; i < points.size(); ++i) {
      const Eigen::Vector2d d = points[i] - c;
      const double n = d.norm();
      if (n < 1e-12) continue;
      const double r = n - radius;
      const double w = WeightAt(weights, i) * Huber(r, options.huber_delta);
      const Eigen::Vector2d j = -d / n;
      jtj += w * j * j.transpose();
      jtr += w * j * r;
    }
    bool accepted = false;
    for (int k = 0; k < 10 && !accepted; ++k) {
      Eigen::Matrix2d a = jtj;
      a.diagonal() += lambda * (jtj.diagonal().array() + 1e-12).matrix();
      const Eigen::Vector2d step = a.ldlt().solve(-jtr);
      if (!step.allFinite()) break;
      const double cc = cost(c + step);
      if (cc <= current) {
        c += step;
        current = cc;
        lambda = std::max(lambda * 0.3, 1e-9);
        accepted = true;
        if (step.norm() < options.tolerance) return c;
      } else {
        lambda *= 10;
      }
    }
    if (!accepted) break;
  }
  return c;
}

double CircleRms(std::span<const Eigen::Vector2d> points, const Circle& circle,
                 std::span<const double> weights) {
  double s = 0.0, w_sum = 0.0;
  for (size_t i = 0; i < points.size(); ++i) {
    const double r = (points[i] - circle.center).norm() - circle.radius;
    const double w = WeightAt(weights, i);
    s += w * r * r;
    w_sum += w;
  }
  return w_sum > 0 ? std::sqrt(s / w_sum) : 0.0;
}

CircleFitResult FitCircleRansac(std::span<const Eigen::Vector2d> points,
                                const RansacCircleOptions& options) {
  CircleFitResult result;
  const bool fixed = options.fixed_radius > 0;
  const size_t sample = fixed ? 2 : 3;
  if (points.size() < std::max<size_t>(sample, static_cast<size_t>(std::max(options.min_inliers, 1)))) {
    return result;
  }
  std::mt19937 rng(options.seed);
  std::uniform_int_distribution<size_t> pick(0, points.size() - 1);
  const double thr = options.inlier_threshold;

  const auto score = [&](const Circle& c) {
    // MSAC: truncated quadratic loss, lower is better.
    double s = 0.0;
    for (const Eigen::Vector2d& p : points) {
      const double r = (p - c.center).norm() - c.radius;
      s += std::min(r * r, thr * thr);
    }
    return s;
  };
  const auto plausible = [&](const Circle& c) {
    return Finite(c) && c.radius >= options.min_radius && c.radius <= options.max_radius;
  };

  std::optional<Circle> best;
  double best_score = std::numeric_limits<double>::infinity();
  const auto consider = [&](const Circle& c) {
    if (!plausible(c)) return;
    const double s = score(c);
    if (s < best_score) {
      best_score = s;
      best = c;
    }
  };
  for (int it = 0; it < options.iterations; ++it) {
    const size_t i = pick(rng), j = pick(rng);
    if (i == j) continue;
    if (fixed) {
      const Eigen::Vector2d a = points[i], b = points[j];
      const double d = (b - a).norm();
      const double r = options.fixed_radius;
      if (d < 1e-9 || d > 2 * r) continue;
      const Eigen::Vector2d mid = (a + b) / 2;
      const Eigen::Vector2d perp = Eigen::Vector2d(-(b - a).y(), (b - a).x()) / d;
      const double h = std::sqrt(std::max(0.0, r * r - d * d / 4));
      consider(Circle{mid + h * perp, r});
      consider(Circle{mid - h * perp, r});
    } else {
      const size_t k = pick(rng);
      if (k == i || k == j) continue;
      if (auto c = CircleFrom3(points[i], points[j], points[k])) consider(*c);
    }
  }
  if (!best) return result;

  Circle c = *best;
  std::vector<Eigen::Vector2d> inl;
  for (int round = 0; round < 2; ++round) {
    result.inliers.clear();
    inl.clear();
    for (size_t i = 0; i < points.size(); ++i) {
      if (std::abs((points[i] - c.center).norm() - c.radius) <= thr) {
        result.inliers.push_back(static_cast<int>(i));
        inl.push_back(points[i]);
      }
    }
    if (static_cast<int>(inl.size()) < std::max(options.min_inliers, static_cast<int>(sample))) {
      result.inliers.clear();
      return result;
    }
    if (fixed) {
      c.center = RefineCircleCenter(inl, c.center, c.radius);
    } else {
      const Circle refined = RefineCircle(inl, c);
      if (plausible(refined)) c = refined;
    }
  }
  result.ok = true;
  result.circle = c;
  result.rms = CircleRms(inl, c);
  return result;
}

}  // namespace youbot::autonomy::perception
