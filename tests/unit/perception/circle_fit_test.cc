#include "server/autonomy/perception/circle_fit.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

namespace youbot::autonomy::perception {
namespace {

std::vector<Eigen::Vector2d> Arc(const Eigen::Vector2d& c, double r, double a0, double a1, int n,
                                 double noise, std::mt19937* rng) {
  std::normal_distribution<double> g(0.0, noise);
  std::vector<Eigen::Vector2d> pts;
  for (int i = 0; i < n; ++i) {
    const double a = a0 + (a1 - a0) * i / std::max(1, n - 1);
    const double rr = r + g(*rng);
    pts.emplace_back(c.x() + rr * std::cos(a), c.y() + rr * std::sin(a));
  }
  return pts;
}

TEST(CircleFit, AlgebraicFitsExactOnFullCircle) {
  std::mt19937 rng(1);
  const auto pts = Arc({1.5, -2.0}, 0.4, 0, 2 * M_PI, 60, 0.0, &rng);
  for (const auto& fit : {FitCircleKasa(pts), FitCircleTaubin(pts)}) {
    ASSERT_TRUE(fit.has_value());
    EXPECT_NEAR(fit->center.x(), 1.5, 1e-9);
    EXPECT_NEAR(fit->center.y(), -2.0, 1e-9);
    EXPECT_NEAR(fit->radius, 0.4, 1e-9);
  }
}

TEST(CircleFit, DegenerateInputsFailCleanly) {
  const std::vector<Eigen::Vector2d> line = {{0, 0}, {1, 1}, {2, 2}, {3, 3}};
  const std::vector<Eigen::Vector2d> two = {{0, 0}, {1, 1}};
  EXPECT_FALSE(FitCircleKasa(two).has_value());
  EXPECT_FALSE(FitCircleTaubin(two).has_value());
  EXPECT_FALSE(FitCircleKasa(line).has_value());
  EXPECT_FALSE(FitCircleTaubin(line).has_value());
  EXPECT_FALSE(FitCircleRansac(two).ok);
}

TEST(CircleFit, TaubinAndGeometricOnShortNoisyArc) {
  // A 90 degree arc with 5 mm noise: Kasa shrinks the radius, Taubin and Gauss-Newton not.
  double err_taubin = 0, err_geo = 0;
  for (uint32_t seed = 1; seed <= 20; ++seed) {
    std::mt19937 rng(seed);
    const auto pts = Arc({0.3, 0.2}, 0.4, 0.2, 0.2 + M_PI / 2, 40, 0.005, &rng);
    const auto t = FitCircleTaubin(pts);
    ASSERT_TRUE(t.has_value());
    const Circle g = RefineCircle(pts, *t);
    err_taubin += (t->center - Eigen::Vector2d(0.3, 0.2)).norm();
    err_geo += (g.center - Eigen::Vector2d(0.3, 0.2)).norm();
    EXPECT_NEAR(g.radius, 0.4, 0.03);
  }
  EXPECT_LT(err_taubin / 20, 0.02);
  EXPECT_LT(err_geo / 20, 0.02);
}

TEST(CircleFit, FixedRadiusCenterOnPartialArc) {
  std::mt19937 rng(7);
  const auto pts = Arc({-1, 1}, 0.4, 1.0, 1.0 + M_PI / 3, 30, 0.005, &rng);
  const Eigen::Vector2d c = RefineCircleCenter(pts, {-0.9, 0.95}, 0.4);
  EXPECT_LT((c - Eigen::Vector2d(-1, 1)).norm(), 0.01);
}

TEST(CircleFit, RansacRejectsOutliers) {
  std::mt19937 rng(3);
  auto pts = Arc({2, 3}, 0.4, -1.0, 2.5, 80, 0.003, &rng);
  std::uniform_real_distribution<double> u(1.0, 3.0);
  for (int i = 0; i < 60; ++i) pts.emplace_back(u(rng) + 0.0, u(rng) + 1.0);  // 43% outliers
  // A wall through the scene as well.
  for (int i = 0; i < 40; ++i) pts.emplace_back(1.0 + 0.05 * i, 2.45);

  RansacCircleOptions free;
  free.inlier_threshold = 0.01;
  free.min_radius = 0.2;
  free.max_radius = 0.8;
  const CircleFitResult a = FitCircleRansac(pts, free);
  ASSERT_TRUE(a.ok);
  EXPECT_LT((a.circle.center - Eigen::Vector2d(2, 3)).norm(), 0.01);
  EXPECT_NEAR(a.circle.radius, 0.4, 0.01);
  EXPECT_LT(a.rms, 0.005);

  RansacCircleOptions fixed = free;
  fixed.fixed_radius = 0.4;
  const CircleFitResult b = FitCircleRansac(pts, fixed);
  ASSERT_TRUE(b.ok);
  EXPECT_LT((b.circle.center - Eigen::Vector2d(2, 3)).norm(), 0.005);
  EXPECT_DOUBLE_EQ(b.circle.radius, 0.4);
  EXPECT_GE(b.inliers.size(), 70u);

  // The plain least-squares fit is dragged away by the outliers.
  const auto naive = FitCircleTaubin(pts);
  ASSERT_TRUE(naive.has_value());
  EXPECT_GT((naive->center - Eigen::Vector2d(2, 3)).norm(), 0.05);
}

TEST(CircleFit, HuberRefinementResistsMildOutliers) {
  std::mt19937 rng(11);
  auto pts = Arc({0, 0}, 0.4, 0, 2 * M_PI, 100, 0.003, &rng);
  for (int i = 0; i < 10; ++i) pts.emplace_back(0.55 + 0.01 * i, 0.0);
  GeometricFitOptions o;
  o.huber_delta = 0.01;
  const Circle h = RefineCircle(pts, Circle{{0.02, 0.01}, 0.42}, {}, o);
  EXPECT_LT(h.center.norm(), 0.006);
  EXPECT_NEAR(h.radius, 0.4, 0.006);
}

}  // namespace
}  // namespace youbot::autonomy::perception
