#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "server/autonomy/slam/optimization_problem_2d.h"

namespace youbot::autonomy::slam {
namespace {

// A square loop of 10 m sides, 0.5 m apart, as true poses.
std::vector<Rigid2d> SquareLoop() {
  std::vector<Rigid2d> poses;
  for (int side = 0; side < 4; ++side) {
    const double heading = side * std::numbers::pi / 2;
    const Eigen::Vector2d corner = side == 0   ? Eigen::Vector2d(0, 0)
                                   : side == 1 ? Eigen::Vector2d(10, 0)
                                   : side == 2 ? Eigen::Vector2d(10, 10)
                                               : Eigen::Vector2d(0, 10);
    for (int i = 0; i < 20; ++i) {
      poses.emplace_back(corner + 0.5 * i * Eigen::Vector2d(std::cos(heading), std::sin(heading)), heading);
    }
  }
  return poses;
}

struct NoisyChain {
  std::vector<Eigen::Vector3d> initial;  // dead reckoning
  std::vector<RelativePoseFactor> odometry;
};

NoisyChain MakeChain(const std::vector<Rigid2d>& truth, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> trans(0.0, 0.02);
  std::normal_distribution<double> rot(0.004, 0.004);  // biased: the loop does not close
  NoisyChain chain;
  Rigid2d pose = truth.front();
  chain.initial.push_back(pose.ToVector());
  for (size_t i = 1; i < truth.size(); ++i) {
    const Rigid2d rel = truth[i - 1].inverse() * truth[i];
    const Rigid2d noisy(rel.translation() + Eigen::Vector2d(trans(rng), trans(rng)), rel.rotation() + rot(rng));
    RelativePoseFactor f;
    f.from = static_cast<int>(i - 1);
    f.to = static_cast<int>(i);
    f.measurement = noisy;
    f.translation_weight = 1.0 / 0.02;
    f.rotation_weight = 1.0 / 0.005;
    chain.odometry.push_back(f);
    pose = pose * noisy;
    chain.initial.push_back(pose.ToVector());
  }
  return chain;
}

double MeanError(const std::vector<Eigen::Vector3d>& poses, const std::vector<Rigid2d>& truth) {
  double sum = 0.0;
  for (size_t i = 0; i < truth.size(); ++i) sum += (poses[i].head<2>() - truth[i].translation()).norm();
  return sum / truth.size();
}

RelativePoseFactor Closure(const std::vector<Rigid2d>& truth, int from, int to, RobustLoss loss) {
  RelativePoseFactor f;
  f.from = from;
  f.to = to;
  f.measurement = truth[from].inverse() * truth[to];
  f.translation_weight = 1.0 / 0.05;
  f.rotation_weight = 1.0 / 0.01;
  f.loss = loss;
  f.loss_scale = 2.0;
  return f;
}

TEST(OptimizationProblem, LoopClosureReducesTheDrift) {
  const auto truth = SquareLoop();
  const NoisyChain chain = MakeChain(truth, 7);
  std::vector<bool> fixed(truth.size(), false);
  fixed[0] = true;
  const OptimizationProblem2D problem;

  std::vector<Eigen::Vector3d> open = chain.initial;
  problem.Solve(&open, fixed, chain.odometry, {}, {});
  const double open_error = MeanError(open, truth);
  EXPECT_NEAR(open_error, MeanError(chain.initial, truth), 0.05);  // odometry alone: dead reckoning

  auto factors = chain.odometry;
  factors.push_back(Closure(truth, 0, static_cast<int>(truth.size()) - 1, RobustLoss::kNone));
  factors.push_back(Closure(truth, 5, 75, RobustLoss::kNone));
  std::vector<Eigen::Vector3d> closed = chain.initial;
  const OptimizationSummary summary = problem.Solve(&closed, fixed, factors, {}, {});
  const double closed_error = MeanError(closed, truth);
  EXPECT_LT(summary.final_cost, summary.initial_cost);
  EXPECT_GT(open_error, 0.5);
  EXPECT_LT(closed_error, 0.35 * open_error);
  EXPECT_LT(closed_error, 0.25);
}

TEST(OptimizationProblem, RobustLossRejectsAFalseClosure) {
  const auto truth = SquareLoop();
  const NoisyChain chain = MakeChain(truth, 11);
  std::vector<bool> fixed(truth.size(), false);
  fixed[0] = true;
  const OptimizationProblem2D problem;
  auto run = [&](RobustLoss loss) {
    auto factors = chain.odometry;
    for (const auto& [a, b] : {std::pair{0, 79}, {3, 77}, {8, 72}, {20, 60}}) factors.push_back(Closure(truth, a, b, loss));
    // False: claims pose 40 (far corner) sits 1 m from pose 10.
    RelativePoseFactor wrong = Closure(truth, 10, 40, loss);
    wrong.measurement = Rigid2d(1.0, 0.0, 0.0);
    factors.push_back(wrong);
    std::vector<Eigen::Vector3d> poses = chain.initial;
    problem.Solve(&poses, fixed, factors, {}, {});
    return MeanError(poses, truth);
  };
  const double plain = run(RobustLoss::kNone);
  const double huber = run(RobustLoss::kHuber);
  const double cauchy = run(RobustLoss::kCauchy);
  EXPECT_GT(plain, 1.0);  // the false closure drags the map
  EXPECT_LT(huber, 0.5 * plain);
  EXPECT_LT(cauchy, 0.25);
  EXPECT_LT(cauchy, 0.2 * plain);
}

TEST(OptimizationProblem, PositionAndYawPriorsAnchorAFreeGraph) {
  const auto truth = SquareLoop();
  const NoisyChain chain = MakeChain(truth, 5);
  const std::vector<bool> fixed(truth.size(), false);  // no gauge: the priors must anchor it
  std::vector<PositionPriorFactor> positions;
  for (int i : {0, 30, 60}) positions.push_back({i, truth[i].translation(), 1.0 / 0.05, RobustLoss::kNone, 1.0});
  std::vector<YawPriorFactor> yaws;
  for (size_t i = 0; i < truth.size(); ++i) yaws.push_back({static_cast<int>(i), truth[i].rotation(), 1.0 / 0.01});
  std::vector<Eigen::Vector3d> poses = chain.initial;
  for (auto& p : poses) p += Eigen::Vector3d(3.0, -2.0, 0.0);  // start far off
  OptimizationOptions options;
  options.max_iterations = 30;
  OptimizationProblem2D(options).Solve(&poses, fixed, chain.odometry, positions, yaws);
  EXPECT_LT(MeanError(poses, truth), 0.1);
  for (size_t i = 0; i < truth.size(); ++i) EXPECT_NEAR(NormalizeAngle(poses[i].z() - truth[i].rotation()), 0.0, 0.02);
}

TEST(OptimizationProblem, LossFunctions) {
  double rho, drho;
  OptimizationProblem2D::EvaluateLoss(RobustLoss::kHuber, 2.0, 1.0, &rho, &drho);
  EXPECT_DOUBLE_EQ(rho, 1.0);
  EXPECT_DOUBLE_EQ(drho, 1.0);
  OptimizationProblem2D::EvaluateLoss(RobustLoss::kHuber, 2.0, 16.0, &rho, &drho);
  EXPECT_DOUBLE_EQ(rho, 2.0 * 2.0 * 4.0 - 4.0);
  EXPECT_DOUBLE_EQ(drho, 0.5);
  OptimizationProblem2D::EvaluateLoss(RobustLoss::kCauchy, 1.0, 3.0, &rho, &drho);
  EXPECT_NEAR(rho, std::log(4.0), 1e-12);
  EXPECT_NEAR(drho, 0.25, 1e-12);
}

}  // namespace
}  // namespace youbot::autonomy::slam
