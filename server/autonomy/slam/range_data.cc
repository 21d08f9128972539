#include "server/autonomy/slam/range_data.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <unordered_set>

namespace youbot::autonomy::slam {

PointCloud TransformPointCloud(const PointCloud& points, const Rigid2d& transform) {
  PointCloud out;
  out.reserve(points.size());
  for (const Eigen::Vector2f& p : points) out.push_back(transform * p);
  return out;
}

RangeData TransformRangeData(const RangeData& range_data, const Rigid2d& transform) {
  return RangeData{transform * range_data.origin, TransformPointCloud(range_data.returns, transform),
                   TransformPointCloud(range_data.misses, transform)};
}

RangeData ScanToRangeData(const LidarScan& scan, const RangeDataOptions& options) {
  const Rigid2d mount = Rigid2d::FromVector(scan.mount);
  const double limit = options.max_range > 0.0 ? std::min(options.max_range, scan.range_max) : scan.range_max;
  const double miss_length = std::min(options.missing_data_ray_length, limit);
  RangeData out;
  out.origin = mount.translation().cast<float>();
  out.returns.reserve(scan.ranges.size());
  for (size_t i = 0; i < scan.ranges.size(); ++i) {
    const double range = scan.ranges[i];
    if (!std::isfinite(range) || range < options.min_range) continue;
    const double angle = scan.angle_min + static_cast<double>(i) * scan.angle_increment;
    const Eigen::Vector2d direction(std::cos(angle), std::sin(angle));
    if (range >= limit) {
      if (miss_length > 0.0) out.misses.push_back((mount * Eigen::Vector2d(miss_length * direction)).cast<float>());
    } else {
      out.returns.push_back((mount * Eigen::Vector2d(range * direction)).cast<float>());
    }
  }
  return out;
}

PointCloud VoxelFilter(const PointCloud& points, double resolution) {
  std::unordered_set<uint64_t> seen;
  seen.reserve(points.size() * 2);
  PointCloud out;
  out.reserve(points.size());
  for (const Eigen::Vector2f& p : points) {
    const auto ix = static_cast<int64_t>(std::floor(p.x() / resolution));
    const auto iy = static_cast<int64_t>(std::floor(p.y() / resolution));
    const uint64_t key = (static_cast<uint64_t>(ix) << 32) ^ (static_cast<uint64_t>(iy) & 0xffffffffu);
    if (seen.insert(key).second) out.push_back(p);
  }
  return out;
}

PointCloud AdaptiveVoxelFilter(const PointCloud& points, const AdaptiveVoxelFilterOptions& options) {
  PointCloud in_range;
  in_range.reserve(points.size());
  const float max_sq = static_cast<float>(options.max_range * options.max_range);
  for (const Eigen::Vector2f& p : points) {
    if (p.squaredNorm() <= max_sq) in_range.push_back(p);
  }
  if (static_cast<int>(in_range.size()) <= options.min_num_points) return in_range;
  PointCloud result = VoxelFilter(in_range, options.max_length);
  if (static_cast<int>(result.size()) >= options.min_num_points) return result;
  // Bisect on the voxel size: `high` keeps too few points, `low` enough.
  double high = options.max_length;
  double low = options.max_length / 2.0;
  result = VoxelFilter(in_range, low);
  while (static_cast<int>(result.size()) < options.min_num_points && low > 1e-3) {
    high = low;
    low /= 2.0;
    result = VoxelFilter(in_range, low);
  }
  for (int i = 0; i < 6 && high / low > 1.1; ++i) {
    const double mid = 0.5 * (low + high);
    PointCloud candidate = VoxelFilter(in_range, mid);
    if (static_cast<int>(candidate.size()) >= options.min_num_points) {
      low = mid;
      result = std::move(candidate);
    } else {
      high = mid;
    }
  }
  return result;
}

}  // namespace youbot::autonomy::slam
