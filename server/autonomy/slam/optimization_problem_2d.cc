#include "server/autonomy/slam/optimization_problem_2d.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <unordered_map>

#include <Eigen/Dense>
#include <Eigen/OrderingMethods>
#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>

namespace youbot::autonomy::slam {
namespace {

using SparseMatrix = Eigen::SparseMatrix<double, Eigen::ColMajor, int>;
using Matrix3 = Eigen::Matrix3d;
using Vector3 = Eigen::Vector3d;

// Where a 3x3 block lives in the CSC value array: entry (r, c) at base + c * stride + r.
struct BlockSlot {
  int base = 0;
  int stride = 0;
};

// A block-sparse symmetric matrix (lower blocks) with a pattern fixed at construction.
class BlockPattern {
 public:
  BlockPattern(int num_blocks, std::vector<std::pair<int, int>> lower_pairs) {
    // Sort by (column, row) for column-major storage.
    std::sort(lower_pairs.begin(), lower_pairs.end(), [](const auto& a, const auto& b) {
      return a.second != b.second ? a.second < b.second : a.first < b.first;
    });
    lower_pairs.erase(std::unique(lower_pairs.begin(), lower_pairs.end()), lower_pairs.end());
    const int n = 3 * num_blocks;
    matrix_.resize(n, n);
    matrix_.resizeNonZeros(static_cast<Eigen::Index>(9 * lower_pairs.size()));
    int* outer = matrix_.outerIndexPtr();
    int* inner = matrix_.innerIndexPtr();
    std::vector<int> count(num_blocks, 0);
    for (const auto& [r, c] : lower_pairs) ++count[c];
    int offset = 0;
    size_t k = 0;
    for (int j = 0; j < num_blocks; ++j) {
      const int stride = 3 * count[j];
      for (int c = 0; c < 3; ++c) outer[3 * j + c] = offset + c * stride;
      for (int p = 0; p < count[j]; ++p, ++k) {
        const int row_block = lower_pairs[k].first;
        const BlockSlot slot{offset + 3 * p, stride};
        slots_.emplace(Key(row_block, j), slot);
        for (int c = 0; c < 3; ++c) {
          for (int r = 0; r < 3; ++r) inner[slot.base + c * stride + r] = 3 * row_block + r;
        }
      }
      offset += 3 * stride;
    }
    outer[n] = offset;
    diagonal_.resize(n);
    for (int i = 0; i < num_blocks; ++i) {
      const BlockSlot s = Slot(i, i);
      for (int d = 0; d < 3; ++d) diagonal_[3 * i + d] = s.base + d * s.stride + d;
    }
  }

  BlockSlot Slot(int row_block, int col_block) const { return slots_.at(Key(row_block, col_block)); }
  SparseMatrix& matrix() { return matrix_; }
  const std::vector<int>& diagonal() const { return diagonal_; }

  void Add(const BlockSlot& slot, const Matrix3& block) {
    double* values = matrix_.valuePtr();
    for (int c = 0; c < 3; ++c) {
      for (int r = 0; r < 3; ++r) values[slot.base + c * slot.stride + r] += block(r, c);
    }
  }

 private:
  static uint64_t Key(int r, int c) { return (static_cast<uint64_t>(r) << 32) | static_cast<uint32_t>(c); }

  SparseMatrix matrix_;
  std::unordered_map<uint64_t, BlockSlot> slots_;
  std::vector<int> diagonal_;
};

// Error and Jacobians of a relative-pose factor.
void RelativeError(const Vector3& a, const Vector3& b, const Rigid2d& z, Vector3* e, Matrix3* ja, Matrix3* jb) {
  const double c = std::cos(a.z());
  const double s = std::sin(a.z());
  const double dx = b.x() - a.x();
  const double dy = b.y() - a.y();
  (*e) << c * dx + s * dy - z.x(), -s * dx + c * dy - z.y(), NormalizeAngle(b.z() - a.z() - z.rotation());
  if (ja != nullptr) {
    *ja << -c, -s, -s * dx + c * dy,  //
        s, -c, -c * dx - s * dy,      //
        0.0, 0.0, -1.0;
    *jb << c, s, 0.0,  //
        -s, c, 0.0,    //
        0.0, 0.0, 1.0;
  }
}

}  // namespace

void OptimizationProblem2D::EvaluateLoss(RobustLoss loss, double scale, double s, double* rho, double* drho) {
  const double b = scale * scale;
  switch (loss) {
    case RobustLoss::kNone:
      *rho = s;
      *drho = 1.0;
      return;
    case RobustLoss::kHuber:
      if (s <= b) {
        *rho = s;
        *drho = 1.0;
      } else {
        const double r = std::sqrt(s);
        *rho = 2.0 * scale * r - b;
        *drho = scale / r;
      }
      return;
    case RobustLoss::kCauchy:
      *rho = b * std::log1p(s / b);
      *drho = 1.0 / (1.0 + s / b);
      return;
  }
}

OptimizationSummary OptimizationProblem2D::Solve(std::vector<Eigen::Vector3d>* poses, const std::vector<bool>& fixed,
                                                 const std::vector<RelativePoseFactor>& relative,
                                                 const std::vector<PositionPriorFactor>& positions,
                                                 const std::vector<YawPriorFactor>& yaws) const {
  const auto start = std::chrono::steady_clock::now();
  OptimizationSummary summary;
  summary.num_factors = static_cast<int>(relative.size() + positions.size() + yaws.size());
  const int n = static_cast<int>(poses->size());
  std::vector<int> index(n, -1);
  int m = 0;
  for (int i = 0; i < n; ++i) {
    if (!(i < static_cast<int>(fixed.size()) && fixed[i])) index[i] = m++;
  }
  summary.num_variables = m;
  auto finish = [&]() {
    summary.wall_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    return summary;
  };
  if (m == 0) return finish();

  std::vector<std::pair<int, int>> pairs;
  pairs.reserve(m + relative.size());
  for (int i = 0; i < m; ++i) pairs.emplace_back(i, i);
  for (const RelativePoseFactor& f : relative) {
    const int a = index[f.from];
    const int b = index[f.to];
    if (a >= 0 && b >= 0 && a != b) pairs.emplace_back(std::max(a, b), std::min(a, b));
  }
  BlockPattern pattern(m, std::move(pairs));
  struct FactorSlots {
    BlockSlot aa, bb, ab;
  };
  std::vector<FactorSlots> slots(relative.size());
  for (size_t k = 0; k < relative.size(); ++k) {
    const int a = index[relative[k].from];
    const int b = index[relative[k].to];
    if (a >= 0) slots[k].aa = pattern.Slot(a, a);
    if (b >= 0) slots[k].bb = pattern.Slot(b, b);
    if (a >= 0 && b >= 0) slots[k].ab = pattern.Slot(std::max(a, b), std::min(a, b));
  }

  // The robust cost 0.5 * sum rho(s) at the given poses.
  auto evaluate = [&](const std::vector<Vector3>& x) {
    double cost = 0.0;
    double rho = 0.0, drho = 1.0;
    for (const RelativePoseFactor& f : relative) {
      Vector3 e;
      RelativeError(x[f.from], x[f.to], f.measurement, &e, nullptr, nullptr);
      const double s = f.translation_weight * f.translation_weight * e.head<2>().squaredNorm() +
                       f.rotation_weight * f.rotation_weight * e.z() * e.z();
      EvaluateLoss(f.loss, f.loss_scale, s, &rho, &drho);
      cost += 0.5 * rho;
    }
    for (const PositionPriorFactor& f : positions) {
      const double s = f.weight * f.weight * (x[f.variable].head<2>() - f.position).squaredNorm();
      EvaluateLoss(f.loss, f.loss_scale, s, &rho, &drho);
      cost += 0.5 * rho;
    }
    for (const YawPriorFactor& f : yaws) {
      const double e = NormalizeAngle(x[f.variable].z() - f.yaw);
      cost += 0.5 * f.weight * f.weight * e * e;
    }
    return cost;
  };

  Eigen::VectorXd gradient(3 * m);
  // Fills the pattern's values with J^T W J and `gradient` with J^T W e at x.
  auto linearize = [&](const std::vector<Vector3>& x) {
    SparseMatrix& h = pattern.matrix();
    std::fill(h.valuePtr(), h.valuePtr() + h.nonZeros(), 0.0);
    gradient.setZero();
    double rho = 0.0, drho = 1.0;
    for (size_t k = 0; k < relative.size(); ++k) {
      const RelativePoseFactor& f = relative[k];
      Vector3 e;
      Matrix3 ja, jb;
      RelativeError(x[f.from], x[f.to], f.measurement, &e, &ja, &jb);
      const Vector3 w2(f.translation_weight * f.translation_weight, f.translation_weight * f.translation_weight,
                       f.rotation_weight * f.rotation_weight);
      const double s = w2.x() * e.head<2>().squaredNorm() + w2.z() * e.z() * e.z();
      EvaluateLoss(f.loss, f.loss_scale, s, &rho, &drho);
      const Vector3 w = drho * w2;
      const int a = index[f.from];
      const int b = index[f.to];
      const Eigen::Matrix3d wja = w.asDiagonal() * ja;
      const Eigen::Matrix3d wjb = w.asDiagonal() * jb;
      if (a >= 0) {
        pattern.Add(slots[k].aa, ja.transpose() * wja);
        gradient.segment<3>(3 * a) += wja.transpose() * e;
      }
      if (b >= 0) {
        pattern.Add(slots[k].bb, jb.transpose() * wjb);
        gradient.segment<3>(3 * b) += wjb.transpose() * e;
      }
      if (a >= 0 && b >= 0) {
        pattern.Add(slots[k].ab, a > b ? Matrix3(ja.transpose() * wjb) : Matrix3(jb.transpose() * wja));
      }
    }
    for (const PositionPriorFactor& f : positions) {
      const int i = index[f.variable];
      if (i < 0) continue;
      const Eigen::Vector2d e = x[f.variable].head<2>() - f.position;
      const double w2 = f.weight * f.weight;
      EvaluateLoss(f.loss, f.loss_scale, w2 * e.squaredNorm(), &rho, &drho);
      Matrix3 block = Matrix3::Zero();
      block(0, 0) = block(1, 1) = drho * w2;
      pattern.Add(pattern.Slot(i, i), block);
      gradient.segment<2>(3 * i) += drho * w2 * e;
    }
    for (const YawPriorFactor& f : yaws) {
      const int i = index[f.variable];
      if (i < 0) continue;
      const double e = NormalizeAngle(x[f.variable].z() - f.yaw);
      const double w2 = f.weight * f.weight;
      Matrix3 block = Matrix3::Zero();
      block(2, 2) = w2;
      pattern.Add(pattern.Slot(i, i), block);
      gradient(3 * i + 2) += w2 * e;
    }
  };

  std::vector<Vector3>& x = *poses;
  double cost = evaluate(x);
  summary.initial_cost = cost;
  double lambda = options_.initial_lambda;
  Eigen::SimplicialLDLT<SparseMatrix, Eigen::Lower, Eigen::AMDOrdering<int>> solver;
  solver.analyzePattern(pattern.matrix());
  std::vector<double> undamped(pattern.matrix().nonZeros());
  std::vector<Vector3> candidate(n);
  for (int iteration = 0; iteration < options_.max_iterations; ++iteration) {
    linearize(x);
    SparseMatrix& h = pattern.matrix();
    std::copy(h.valuePtr(), h.valuePtr() + h.nonZeros(), undamped.begin());
    bool accepted = false;
    double new_cost = cost;
    while (!accepted && lambda < 1e10) {
      std::copy(undamped.begin(), undamped.end(), h.valuePtr());
      for (const int d : pattern.diagonal()) h.valuePtr()[d] += lambda * std::max(undamped[d], 1e-9);
      solver.factorize(h);
      if (solver.info() != Eigen::Success) {
        lambda *= 10.0;
        continue;
      }
      const Eigen::VectorXd step = solver.solve(-gradient);
      for (int i = 0; i < n; ++i) {
        candidate[i] = x[i];
        if (index[i] >= 0) {
          candidate[i] += step.segment<3>(3 * index[i]);
          candidate[i].z() = NormalizeAngle(candidate[i].z());
        }
      }
      new_cost = evaluate(candidate);
      if (std::isfinite(new_cost) && new_cost <= cost) {
        accepted = true;
      } else {
        lambda *= 10.0;
      }
    }
    summary.iterations = iteration + 1;
    if (!accepted) break;
    x.swap(candidate);
    const double change = (cost - new_cost) / std::max(cost, 1e-12);
    cost = new_cost;
    lambda = std::max(lambda * 0.1, 1e-12);
    if (change < options_.function_tolerance) break;
  }
  summary.final_cost = cost;
  return finish();
}

}  // namespace youbot::autonomy::slam
