// ProbabilityGrid: a growable 2D occupancy probability grid, as Cartographer's
// mapping/2d/probability_grid.h (with Grid2D and MapLimits folded in).
//
// Cell (x, y) covers [origin + (x, y) * resolution, origin + (x + 1, y + 1) * resolution).
// Values are 15-bit probabilities (probability_values.h); unknown cells read as
// kMinProbability, so scan matchers treat unknown space like free space.
#ifndef YOUBOT_SERVER_AUTONOMY_SLAM_PROBABILITY_GRID_H_
#define YOUBOT_SERVER_AUTONOMY_SLAM_PROBABILITY_GRID_H_

#include <cmath>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "server/autonomy/slam/probability_values.h"

namespace youbot::autonomy::slam {

struct MapLimits {
  double resolution = 0.05;                          // m per cell
  Eigen::Vector2d origin = Eigen::Vector2d::Zero();  // outer corner of cell (0, 0)
  int width = 0;                                     // cells along x
  int height = 0;                                    // cells along y

  Eigen::Array2i CellIndex(const Eigen::Vector2d& point) const {
    return {static_cast<int>(std::floor((point.x() - origin.x()) / resolution)),
            static_cast<int>(std::floor((point.y() - origin.y()) / resolution))};
  }
  Eigen::Vector2d CellCenter(const Eigen::Array2i& cell) const {
    return origin + resolution * Eigen::Vector2d(cell.x() + 0.5, cell.y() + 0.5);
  }
  bool Contains(const Eigen::Array2i& cell) const {
    return cell.x() >= 0 && cell.y() >= 0 && cell.x() < width && cell.y() < height;
  }
};

class ProbabilityGrid {
 public:
  ProbabilityGrid() = default;
  explicit ProbabilityGrid(const MapLimits& limits);

  const MapLimits& limits() const { return limits_; }
  const std::vector<uint16_t>& cells() const { return cells_; }
  int FlatIndex(const Eigen::Array2i& cell) const { return cell.y() * limits_.width + cell.x(); }

  // kMinProbability for unknown cells and cells outside the grid.
  float GetProbability(const Eigen::Array2i& cell) const {
    if (!limits_.Contains(cell)) return kMinProbability;
    return ValueToProbability(cells_[FlatIndex(cell)]);
  }
  float GetCorrespondenceCost(const Eigen::Array2i& cell) const { return 1.0f - GetProbability(cell); }
  bool IsKnown(const Eigen::Array2i& cell) const {
    return limits_.Contains(cell) && cells_[FlatIndex(cell)] != kUnknownValue;
  }
  // Sets a cell inside the grid (grow first).
  void SetProbability(const Eigen::Array2i& cell, float probability);

  // Applies an odds table (probability_values.h) to a cell inside the grid, unless the
  // cell was already updated in this insertion. Returns whether it changed.
  bool ApplyLookupTable(const Eigen::Array2i& cell, const std::vector<uint16_t>& table);
  // Ends an insertion: clears the update markers.
  void FinishUpdate();

  // Grows the grid (doubling, content kept) until it contains `point` with a margin.
  void GrowLimits(const Eigen::Vector2d& point);

  // The smallest grid that holds every known cell (one cell of margin).
  ProbabilityGrid ComputeCroppedGrid() const;

  // Bounds of the known cells, inclusive; empty (min > max) when nothing is known.
  Eigen::Array2i known_min() const { return known_min_; }
  Eigen::Array2i known_max() const { return known_max_; }

 private:
  void MarkKnown(const Eigen::Array2i& cell) {
    known_min_ = known_min_.min(cell);
    known_max_ = known_max_.max(cell);
  }

  MapLimits limits_;
  std::vector<uint16_t> cells_;
  std::vector<int> update_indices_;
  Eigen::Array2i known_min_{1 << 30, 1 << 30};
  Eigen::Array2i known_max_{-(1 << 30), -(1 << 30)};
};

}  // namespace youbot::autonomy::slam

#endif  // YOUBOT_SERVER_AUTONOMY_SLAM_PROBABILITY_GRID_H_
