// Euclidean clustering of 3D points, accelerated by a hash grid with cells the size of the
// tolerance (each point only looks at its 27 neighbouring cells).
#ifndef YOUBOT_SERVER_AUTONOMY_PERCEPTION_CLUSTERING_H_
#define YOUBOT_SERVER_AUTONOMY_PERCEPTION_CLUSTERING_H_

#include <span>
#include <vector>

#include <Eigen/Core>

namespace youbot::autonomy::perception {

struct ClusterOptions {
  double tolerance = 0.012;     // m, neighbours closer than this join a cluster
  bool adaptive = true;         // widen the tolerance to the cloud's sampling density
  double adaptive_factor = 2.5; // tolerance >= factor x median nearest-neighbour spacing
  double max_tolerance = 0.03;  // m, cap of the adaptive tolerance (keep < object gaps)
  int min_points = 8;           // smaller clusters are dropped as noise
};

// Point-index lists, largest cluster first.
std::vector<std::vector<int>> EuclideanClusters(std::span<const Eigen::Vector3d> points, double tolerance,
                                                int min_points);

// Median distance from each point to its nearest neighbour (search radius `max_radius`;
// points with no neighbour within it are skipped). 0 when undefined.
double MedianNeighbourSpacing(std::span<const Eigen::Vector3d> points, double max_radius = 0.05);

// The tolerance ClusterOptions asks for on these points.
double ClusterTolerance(std::span<const Eigen::Vector3d> points, const ClusterOptions& options);

}  // namespace youbot::autonomy::perception

#endif  // YOUBOT_SERVER_AUTONOMY_PERCEPTION_CLUSTERING_H_
