// InflationCostmap: planning costs from a LogOddsGrid, as in Nav2's inflation layer.
//
// Every cell holds its Euclidean distance to the nearest occupied cell (exact, by the
// Felzenszwalb-Huttenlocher squared distance transform, capped at inflation_radius) and
// a cost:
//   254 kLethal      the cell is occupied
//   255 kUnknown     the cell was never observed
//   253 kInscribed   within lethal_radius of an obstacle (the footprint could touch it),
//                    or within unknown_radius of a cell never observed (it may hide one:
//                    the unseen side of a table, what lies behind the robot at the start)
//   1..252           252 * exp(-cost_scaling_factor * (d - lethal_radius)), d < inflation_radius
//   0   kFree
// lethal_radius is the base's circumscribed radius (half-diagonal 0.337 m) plus a margin:
// wherever the planner may put the robot centre, the base can turn on the spot, and the
// margin absorbs the cell quantization (a wall cell's centre lies up to 0.035 m from the
// wall surface) and the path follower's small departures from the path. Doors of 0.9 m
// and more stay open. circumscribed_cost() is the cost at circumscribed_radius.
//
// Unknown space counts by a per-cell tally of the unknown cells within unknown_radius,
// decremented as cells are observed for the first time (cheap: observation only ever
// removes unknown cells).
//
// Update() works on the changed region only. A new obstacle cell stamps its distance
// disc (radius inflation_radius) into the distance field, a min per cell; a removed one
// makes the distance transform rerun around it: in each 8 x 8 tile holding removals,
// grown by the radius (reading obstacles a further radius out). Costs are then recomputed in the box
// of all changes grown by the radius and in the state-change box.
//
// Growth of the grid (LogOddsGrid::EnsureContains: the old cells keep their place, the
// new ones are unknown) shifts the arrays into the new geometry and recomputes only what
// the new cells can change: distances in the new cells (no new obstacle, so the old
// cells keep theirs), unknown tallies in the new cells and in the old cells within
// unknown_radius of the old edge, costs in both. A geometry that is no whole-cell
// extension of the old one (another resolution, a smaller grid) recomputes all.
#ifndef YOUBOT_SERVER_AUTONOMY_MAPPING_COSTMAP_H_
#define YOUBOT_SERVER_AUTONOMY_MAPPING_COSTMAP_H_

#include <cstdint>
#include <vector>

#include <nlohmann/json.hpp>

#include "server/autonomy/mapping/grid_2d.h"
#include "server/autonomy/mapping/occupancy_grid.h"

namespace youbot::autonomy::mapping {

struct CostmapOptions {
  double lethal_radius = 0.37;         // m, robot centre to obstacle cell centre
  double unknown_radius = 0.37;        // m, robot centre to unknown cell centre (0: off)
  double circumscribed_radius = 0.40;  // m, for reporting (circumscribed_cost)
  double inflation_radius = 0.9;       // m, costs fall to 0 here
  double cost_scaling_factor = 4.5;    // 1/m
};
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(CostmapOptions, lethal_radius, unknown_radius, circumscribed_radius,
                                                inflation_radius, cost_scaling_factor)

class InflationCostmap {
 public:
  static constexpr uint8_t kFree = 0;
  static constexpr uint8_t kInscribed = 253;
  static constexpr uint8_t kLethal = 254;
  static constexpr uint8_t kUnknown = 255;

  explicit InflationCostmap(const CostmapOptions& options = {});

  // Brings the costmap up to date with `grid`, given the boxes of cells whose obstacle
  // status and whose state changed since the last call.
  void Update(const LogOddsGrid& grid, const ObstacleChanges& obstacle_changes, const CellBox& state_changes);
  // Recomputes everything.
  void Rebuild(const LogOddsGrid& grid);
  // Follows the grid's growth (see above); recomputes everything when the grid's new
  // geometry does not extend the costmap's by whole cells. Needs no pending changes:
  // call it right after the growth, before further updates of the grid.
  void Grow(const LogOddsGrid& grid);

  const CostmapOptions& options() const { return options_; }
  const GridGeometry& geometry() const { return geometry_; }
  uint8_t cost(int index) const { return cost_[index]; }
  const std::vector<uint8_t>& costs() const { return cost_; }
  // Distance (m) from the cell centre to the nearest occupied cell centre, capped at the
  // inflation radius.
  float distance(int index) const { return distance_[index]; }
  // The cost at which the base may no longer turn in place.
  uint8_t circumscribed_cost() const { return circumscribed_cost_; }
  // True for a known cell the robot centre may occupy.
  bool IsTraversable(int index) const { return cost_[index] < kInscribed; }
  // The number of unknown cells within unknown_radius of the cell.
  int unknown_near(int index) const { return unknown_count_.empty() ? 0 : unknown_count_[index]; }
  // Cost of a point in metres; kUnknown outside the grid.
  uint8_t CostAt(const Eigen::Vector2d& point) const;
  float DistanceAt(const Eigen::Vector2d& point) const;
  uint64_t version() const { return version_; }

 private:
  void RecomputeDistances(const LogOddsGrid& grid, const CellBox& box);
  void RecomputeCosts(const LogOddsGrid& grid, const CellBox& box);
  void CountUnknown(const LogOddsGrid& grid);
  // Recomputes the unknown tally of the cells in `box`.
  void CountUnknownIn(const LogOddsGrid& grid, const CellBox& box);
  void EnsureKernels();
  uint8_t CostFor(float distance) const;

  CostmapOptions options_;
  GridGeometry geometry_;
  uint64_t grid_geometry_version_ = ~uint64_t{0};
  std::vector<float> distance_;
  std::vector<uint8_t> cost_;
  uint8_t circumscribed_cost_ = 0;
  std::vector<uint8_t> cost_lut_;  // by distance in mm
  struct KernelCell {
    int dx, dy;
    float distance;
  };
  std::vector<KernelCell> kernel_;  // the disc of radius inflation_radius, in cells
  std::vector<Eigen::Vector2i> unknown_kernel_;  // the disc of radius unknown_radius
  std::vector<int> unknown_half_;  // half-width of that disc's row dy, at dy + reach
  std::vector<uint16_t> unknown_count_;
  uint64_t version_ = 0;
  // Scratch for the distance transform.
  std::vector<double> f_, d_, z_, column_;
  std::vector<int> v_;
};

// The squared Euclidean distance transform (Felzenszwalb & Huttenlocher, "Distance
// Transforms of Sampled Functions", 2012) of a width x height row-major grid where
// `obstacle` is nonzero; distances in cells squared, large where there is no obstacle.
std::vector<double> SquaredDistanceTransform(const std::vector<uint8_t>& obstacle, int width, int height);

}  // namespace youbot::autonomy::mapping

#endif  // YOUBOT_SERVER_AUTONOMY_MAPPING_COSTMAP_H_
