// Submaps, as Cartographer's mapping/2d/submap_2d.h.
//
// A Submap2D is a probability grid built from a fixed number of consecutive scans in
// the local (odometry/scan-matching) frame. Its pose is the local position of the scan
// that started it, with zero rotation; the grid itself is stored in local coordinates.
//
// ActiveSubmaps2D keeps two submaps that overlap: every scan goes into both. A new submap
// starts each time the newer one holds `num_range_data` scans; the older one is then
// finished after 2 * num_range_data scans and handed to the pose graph for loop closure.
// Scans are matched against the older (more complete) one.
#ifndef YOUBOT_SERVER_AUTONOMY_SLAM_SUBMAP_2D_H_
#define YOUBOT_SERVER_AUTONOMY_SLAM_SUBMAP_2D_H_

#include <memory>
#include <vector>

#include "server/autonomy/slam/probability_grid.h"
#include "server/autonomy/slam/range_data.h"
#include "server/autonomy/slam/range_data_inserter_2d.h"
#include "server/autonomy/slam/rigid2d.h"

namespace youbot::autonomy::slam {

struct SubmapsOptions {
  int num_range_data = 45;     // scans per submap before the next one starts
  double resolution = 0.05;    // m per cell
  double initial_size = 20.0;  // m, the initial grid side; grids grow as needed
  RangeDataInserterOptions range_data_inserter;
};

class Submap2D {
 public:
  Submap2D(const Eigen::Vector2d& origin, const SubmapsOptions& options);

  // The submap's pose in the local frame (translation only).
  const Rigid2d& local_pose() const { return local_pose_; }
  int num_range_data() const { return num_range_data_; }
  bool finished() const { return finished_; }
  // The grid, in local-frame coordinates.
  const ProbabilityGrid& grid() const { return grid_; }

  // range_data is in the local frame.
  void InsertRangeData(const RangeData& range_data, const RangeDataInserter2D& inserter);
  // Freezes the submap and crops its grid to the known cells.
  void Finish();

 private:
  Rigid2d local_pose_;
  ProbabilityGrid grid_;
  int num_range_data_ = 0;
  bool finished_ = false;
};

class ActiveSubmaps2D {
 public:
  explicit ActiveSubmaps2D(const SubmapsOptions& options);

  // Inserts range data (local frame) and returns the submaps it went into, older first.
  // The first of them may have just been finished.
  std::vector<std::shared_ptr<const Submap2D>> InsertRangeData(const RangeData& range_data);

  // The active submaps, older first (empty before the first scan).
  std::vector<std::shared_ptr<const Submap2D>> submaps() const;

 private:
  void AddSubmap(const Eigen::Vector2d& origin);

  SubmapsOptions options_;
  RangeDataInserter2D inserter_;
  std::vector<std::shared_ptr<Submap2D>> submaps_;
};

}  // namespace youbot::autonomy::slam

#endif  // YOUBOT_SERVER_AUTONOMY_SLAM_SUBMAP_2D_H_
