// Precomputed multi-resolution grids for branch-and-bound scan matching (Hess et al.
// 2016, section V.C), as Cartographer's PrecomputationGrid2D / PrecomputationGridStack2D.
//
// Level h (width w = 2^h) stores, at cell (x, y), the maximum probability over the
// w x w block of the original grid whose lower corner is (x, y):
//   M_h(x, y) = max_{0 <= a, b < w} M(x + a, y + b),
// so that a translation-search node covering offsets [x0, x0 + w) x [y0, y0 + w) can
// bound its best score with one lookup per point. Each level is computed in O(cells)
// with a sliding-window maximum along x, then along y. Values are quantised to 8 bits;
// outside the grid and unknown cells read as kMinProbability.
#ifndef YOUBOT_SERVER_AUTONOMY_SLAM_PRECOMPUTATION_GRID_2D_H_
#define YOUBOT_SERVER_AUTONOMY_SLAM_PRECOMPUTATION_GRID_2D_H_

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "server/autonomy/slam/probability_grid.h"

namespace youbot::autonomy::slam {

class PrecomputationGrid2D {
 public:
  PrecomputationGrid2D(const ProbabilityGrid& grid, int width);

  // The 8-bit value at a cell index of the original grid (0 outside).
  int GetValue(const Eigen::Array2i& cell) const {
    const int x = cell.x() - offset_;
    const int y = cell.y() - offset_;
    if (x < 0 || y < 0 || x >= wide_width_ || y >= wide_height_) return 0;
    return cells_[static_cast<size_t>(y) * wide_width_ + x];
  }
  // Maps an 8-bit value back to a probability.
  static float ToScore(float value) {
    return kMinProbability + value * ((kMaxProbability - kMinProbability) / 255.0f);
  }
  static uint8_t ToValue(float probability);

  int width() const { return width_; }
  size_t memory_bytes() const { return cells_.size(); }

 private:
  int width_;
  int offset_;  // -(width - 1)
  int wide_width_;
  int wide_height_;
  std::vector<uint8_t> cells_;
};

class PrecomputationGridStack2D {
 public:
  PrecomputationGridStack2D(const ProbabilityGrid& grid, int depth);

  // Level `index` has width 2^index.
  const PrecomputationGrid2D& Get(int index) const { return grids_[index]; }
  int max_depth() const { return static_cast<int>(grids_.size()) - 1; }
  size_t memory_bytes() const;

 private:
  std::vector<PrecomputationGrid2D> grids_;
};

}  // namespace youbot::autonomy::slam

#endif  // YOUBOT_SERVER_AUTONOMY_SLAM_PRECOMPUTATION_GRID_2D_H_
