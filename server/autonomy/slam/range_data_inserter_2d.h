// ProbabilityGridRangeDataInserter2D: inserts one scan into a probability grid, as
// Cartographer's mapping/2d/probability_grid_range_data_inserter_2d.h.
//
// Steps: (1) grow the grid to hold the origin and every end point; (2) every return's
// end cell gets the hit update; (3) every cell a beam crosses before its end (found by
// exact grid traversal, Amanatides & Woo 1987) gets the miss update, and so does every
// cell of a no-hit beam including its end. Hits go first and each cell is updated at
// most once per scan, so a hit cell is never also cleared by a neighbouring beam.
#ifndef YOUBOT_SERVER_AUTONOMY_SLAM_RANGE_DATA_INSERTER_2D_H_
#define YOUBOT_SERVER_AUTONOMY_SLAM_RANGE_DATA_INSERTER_2D_H_

#include <cstdint>
#include <vector>

#include "server/autonomy/slam/probability_grid.h"
#include "server/autonomy/slam/range_data.h"

namespace youbot::autonomy::slam {

struct RangeDataInserterOptions {
  double hit_probability = 0.55;
  double miss_probability = 0.49;
  bool insert_free_space = true;
};

class RangeDataInserter2D {
 public:
  explicit RangeDataInserter2D(const RangeDataInserterOptions& options = {});

  // range_data is in the grid's frame.
  void Insert(const RangeData& range_data, ProbabilityGrid* grid) const;

 private:
  RangeDataInserterOptions options_;
  std::vector<uint16_t> hit_table_;
  std::vector<uint16_t> miss_table_;
};

// Visits the cells on the segment from `begin` to `end` (in cell units, i.e. world
// coordinates minus the grid origin divided by the resolution), in order, from the
// begin cell to the end cell inclusive. visit(x, y) returns false to stop.
template <typename Visit>
void TraverseGrid(double bx, double by, double ex, double ey, Visit&& visit);

}  // namespace youbot::autonomy::slam

#include "server/autonomy/slam/range_data_inserter_2d_impl.h"

#endif  // YOUBOT_SERVER_AUTONOMY_SLAM_RANGE_DATA_INSERTER_2D_H_
