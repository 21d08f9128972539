#include "server/autonomy/perception/clustering.h"

#include <algorithm>
#include <cmath>
#include <unordered_map>

namespace youbot::autonomy::perception {
namespace {

class HashGrid {
 public:
  HashGrid(std::span<const Eigen::Vector3d> points, double cell) : points_(points), cell_(cell) {
    for (size_t i = 0; i < points.size(); ++i) cells_[Key(Cell(points[i]))].push_back(static_cast<int>(i));
  }
  // Calls f(j) for every point j in the 27 cells around point p.
  template <typename F>
  void Neighbours(const Eigen::Vector3d& p, F&& f) const {
    const Eigen::Vector3i c = Cell(p);
    for (int dx = -1; dx <= 1; ++dx) {
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dz = -1; dz <= 1; ++dz) {
          const auto it = cells_.find(Key(c + Eigen::Vector3i(dx, dy, dz)));
          if (it == cells_.end()) continue;
          for (int j : it->second) f(j);
        }
      }
    }
  }

 private:
  Eigen::Vector3i Cell(const Eigen::Vector3d& p) const {
    return {static_cast<int>(std::floor(p.x() / cell_)), static_cast<int>(std::floor(p.y() / cell_)),
            static_cast<int>(std::floor(p.z() / cell_))};
  }
  static int64_t Key(const Eigen::Vector3i& c) {
    return ((static_cast<int64_t>(c.x()) & 0x1FFFFF) << 42) | ((static_cast<int64_t>(c.y()) & 0x1FFFFF) << 21) |
           (static_cast<int64_t>(c.z()) & 0x1FFFFF);
  }
  std::span<const Eigen::Vector3d> points_;
  double cell_;
  std::unordered_map<int64_t, std::vector<int>> cells_;
};

}  // namespace

std::vector<std::vector<int>> EuclideanClusters(std::span<const Eigen::Vector3d> points, double tolerance,
                                                int min_points) {
  std::vector<std::vector<int>> clusters;
  if (points.empty() || !(tolerance > 0)) return clusters;
  const HashGrid grid(points, tolerance);
  const double t2 = tolerance * tolerance;
  std::vector<char> visited(points.size(), 0);
  std::vector<int> queue;
  for (size_t seed = 0; seed < points.size(); ++seed) {
    if (visited[seed]) continue;
    visited[seed] = 1;
    queue.assign(1, static_cast<int>(seed));
    for (size_t head = 0; head < queue.size(); ++head) {
      const Eigen::Vector3d& p = points[static_cast<size_t>(queue[head])];
      grid.Neighbours(p, [&](int j) {
        if (!visited[static_cast<size_t>(j)] && (points[static_cast<size_t>(j)] - p).squaredNorm() <= t2) {
          visited[static_cast<size_t>(j)] = 1;
          queue.push_back(j);
        }
      });
    }
    if (static_cast<int>(queue.size()) >= min_points) {
      std::sort(queue.begin(), queue.end());
      clusters.push_back(queue);
    }
  }
  std::stable_sort(clusters.begin(), clusters.end(),
                   [](const auto& a, const auto& b) { return a.size() > b.size(); });
  return clusters;
}

double MedianNeighbourSpacing(std::span<const Eigen::Vector3d> points, double max_radius) {
  if (points.size() < 2) return 0.0;
  const HashGrid grid(points, max_radius);
  std::vector<double> nn;
  nn.reserve(points.size());
  for (size_t i = 0; i < points.size(); ++i) {
    double best = max_radius * max_radius;
    bool found = false;
    grid.Neighbours(points[i], [&](int j) {
      if (static_cast<size_t>(j) == i) return;
      const double d = (points[static_cast<size_t>(j)] - points[i]).squaredNorm();
      if (d <= best && d > 0) {
        best = d;
        found = true;
      }
    });
    if (found) nn.push_back(std::sqrt(best));
  }
  if (nn.empty()) return 0.0;
  std::nth_element(nn.begin(), nn.begin() + nn.size() / 2, nn.end());
  return nn[nn.size() / 2];
}

double ClusterTolerance(std::span<const Eigen::Vector3d> points, const ClusterOptions& o) {
  double tol = o.tolerance;
  if (o.adaptive) {
    tol = std::max(tol, o.adaptive_factor * MedianNeighbourSpacing(points, o.max_tolerance));
  }
  return std::min(tol, std::max(o.tolerance, o.max_tolerance));
}

}  // namespace youbot::autonomy::perception
