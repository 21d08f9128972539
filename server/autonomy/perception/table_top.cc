#include "server/autonomy/perception/table_top.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

namespace youbot::autonomy::perception {
namespace {

constexpr double kPi = std::numbers::pi;

int Bin(double angle, int bins) {
  double t = (angle + kPi) / (2 * kPi);
  t -= std::floor(t);
  return std::min(bins - 1, static_cast<int>(t * bins));
}

}  // namespace

TableTopEstimate EstimateTableTop(std::span<const Eigen::Vector3d> points, const Eigen::Vector2d& prior,
                                  const TableTopOptions& o) {
  TableTopEstimate est;
  const double R = o.nominal_radius;
  const double reach = R + o.search_margin;

  // 1. Top height from a z histogram.
  constexpr double kBin = 0.002;
  const double z_lo = o.nominal_height - o.height_search;
  const int nbins = std::max(1, static_cast<int>(std::ceil(2 * o.height_search / kBin)));
  std::vector<int> hist(static_cast<size_t>(nbins), 0);
  for (const Eigen::Vector3d& p : points) {
    if ((p.head<2>() - prior).norm() > reach) continue;
    const int b = static_cast<int>(std::floor((p.z() - z_lo) / kBin));
    if (b >= 0 && b < nbins) ++hist[static_cast<size_t>(b)];
  }
  int best = 0;
  for (int b = 0; b < nbins; ++b) {
    const int s = hist[static_cast<size_t>(b)] + (b > 0 ? hist[static_cast<size_t>(b - 1)] : 0) +
                  (b + 1 < nbins ? hist[static_cast<size_t>(b + 1)] : 0);
    const int sb = hist[static_cast<size_t>(best)] + (best > 0 ? hist[static_cast<size_t>(best - 1)] : 0) +
                   (best + 1 < nbins ? hist[static_cast<size_t>(best + 1)] : 0);
    if (s > sb) best = b;
  }
  const double mode = z_lo + (best + 0.5) * kBin;
  double z_sum = 0.0;
  int z_n = 0;
  for (const Eigen::Vector3d& p : points) {
    if ((p.head<2>() - prior).norm() <= reach && std::abs(p.z() - mode) <= o.plane_tolerance / 2) {
      z_sum += p.z();
      ++z_n;
    }
  }
  if (z_n < o.min_points) {
    est.failure = "too few table-top points near the expected height";
    return est;
  }
  est.top_height = z_sum / z_n;

  // 2. Side points and top points.
  std::vector<Eigen::Vector2d> side, top;
  for (const Eigen::Vector3d& p : points) {
    const double d = (p.head<2>() - prior).norm();
    if (d > reach) continue;
    if (std::abs(p.z() - est.top_height) <= o.plane_tolerance) {
      top.push_back(p.head<2>());
    } else if (p.z() >= o.side_min_z && p.z() <= est.top_height - o.side_top_margin &&
               d >= R - o.search_margin) {
      side.push_back(p.head<2>());
    }
  }
  est.top_points = static_cast<int>(top.size());

  // Top boundary: farthest top point per angular bin around a centre estimate.
  const auto boundary = [&](const Eigen::Vector2d& c) {
    std::vector<int> far(static_cast<size_t>(o.edge_bins), -1);
    std::vector<double> far_d(static_cast<size_t>(o.edge_bins), 0.0);
    for (size_t i = 0; i < top.size(); ++i) {
      const Eigen::Vector2d v = top[i] - c;
      const int b = Bin(std::atan2(v.y(), v.x()), o.edge_bins);
      const double d = v.norm();
      if (d > far_d[static_cast<size_t>(b)]) {
        far_d[static_cast<size_t>(b)] = d;
        far[static_cast<size_t>(b)] = static_cast<int>(i);
      }
    }
    std::vector<Eigen::Vector2d> edge;
    for (int b = 0; b < o.edge_bins; ++b) {
      if (far[static_cast<size_t>(b)] >= 0 && far_d[static_cast<size_t>(b)] > R - o.search_margin) {
        edge.push_back(top[static_cast<size_t>(far[static_cast<size_t>(b)])]);
      }
    }
    return edge;
  };

  Eigen::Vector2d c = prior;
  std::vector<Eigen::Vector2d> edge = boundary(c);
  std::vector<Eigen::Vector2d> all;
  std::vector<double> w;
  const auto gather = [&](double band) {
    all.clear();
    w.clear();
    for (const auto& p : side) {
      if (std::abs((p - c).norm() - R) <= band) {
        all.push_back(p);
        w.push_back(1.0);
      }
    }
    const size_t n_side = all.size();
    for (const auto& p : edge) {
      if (std::abs((p - c).norm() - R) <= band) {
        all.push_back(p);
        w.push_back(o.edge_weight);
      }
    }
    return n_side;
  };
  gather(o.search_margin + 0.05);
  if (static_cast<int>(all.size()) < 8) {
    est.failure = "too few points on the table's outline";
    return est;
  }
  RansacCircleOptions ro;
  ro.inlier_threshold = o.ransac_threshold;
  ro.min_radius = R - o.max_radius_error;
  ro.max_radius = R + o.max_radius_error;
  ro.iterations = 400;
  ro.min_inliers = 8;
  CircleFitResult rf = FitCircleRansac(all, ro);
  if (!rf.ok) {
    ro.fixed_radius = R;
    rf = FitCircleRansac(all, ro);
  }
  if (rf.ok && (rf.circle.center - prior).norm() <= o.search_margin) c = rf.circle.center;

  // Refine: re-extract the boundary around the better centre, then robust fits.
  GeometricFitOptions go;
  go.huber_delta = 0.005;
  Circle free{c, R};
  size_t n_side = 0;
  for (int round = 0; round < 2; ++round) {
    edge = boundary(c);
    n_side = gather(0.02);
    if (all.size() < 8) {
      est.failure = "too few points on the table's outline";
      return est;
    }
    free = RefineCircle(all, Circle{c, free.radius}, w, go);
    if (std::abs(free.radius - R) > o.max_radius_error || (free.center - prior).norm() > o.search_margin) {
      free.radius = R;
      free.center = RefineCircleCenter(all, c, R, w, go);
    }
    c = free.center;
  }
  est.free_center = free.center;
  est.circle.radius = free.radius;
  est.circle.center = o.center_from_nominal_radius ? RefineCircleCenter(all, free.center, R, w, go) : free.center;
  est.side_points = static_cast<int>(n_side);
  est.edge_points = static_cast<int>(all.size() - n_side);
  std::span<const Eigen::Vector2d> side_inl(all.data(), n_side);
  est.rms = n_side > 0 ? CircleRms(side_inl, est.circle) : CircleRms(all, est.circle);

  constexpr int kCoverBins = 72;
  std::vector<char> seen(kCoverBins, 0);
  for (const auto& p : all) {
    const Eigen::Vector2d v = p - est.circle.center;
    seen[static_cast<size_t>(Bin(std::atan2(v.y(), v.x()), kCoverBins))] = 1;
  }
  est.arc_coverage = static_cast<double>(std::count(seen.begin(), seen.end(), 1)) / kCoverBins;
  est.ok = true;
  return est;
}

}  // namespace youbot::autonomy::perception
