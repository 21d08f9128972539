// ScanInserter: updates a LogOddsGrid with one Hokuyo scan taken at a known pose.
//
// Each ray is traced through every cell it crosses (TraceRay) from the laser to its end. A ray that
// returns a range below `range_max` marks its end cell as a hit and the cells before it
// as misses; a ray at or beyond `range_max` (no return) marks all cells up to
// `range_max` as misses and no hit. As in Cartographer's probability-grid inserter, a
// cell gets at most one update per scan, and hits take precedence over misses, so the
// many rays crossing the cells near the robot do not overweight them.
#ifndef YOUBOT_SERVER_AUTONOMY_MAPPING_SCAN_INSERTER_H_
#define YOUBOT_SERVER_AUTONOMY_MAPPING_SCAN_INSERTER_H_

#include <cstdint>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "server/autonomy/io/robot_io.h"
#include "server/autonomy/mapping/occupancy_grid.h"

namespace youbot::autonomy::mapping {

struct ScanInserterOptions {
  double hit_probability = 0.70;   // log-odds +0.85 per hit
  double miss_probability = 0.42;  // log-odds -0.32 per miss
  double min_range = 0.05;         // m, shorter readings are ignored (self hits, noise)
};
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(ScanInserterOptions, hit_probability, miss_probability,
                                                min_range)

// The scan's ray end points in the map frame, and whether each one is a hit.
struct ScanPoints {
  Eigen::Vector2d origin = Eigen::Vector2d::Zero();  // the laser, map frame
  std::vector<Eigen::Vector2d> ends;
  std::vector<uint8_t> hits;
};

// Projects a scan taken with the base at `pose` (x, y, yaw in the map frame).
// Ranges below min_range or not finite are dropped; no-return rays end at range_max.
ScanPoints ProjectScan(const LidarScan& scan, const Eigen::Vector3d& pose, double min_range);

// The box [min, max] in metres around the laser and every ray end (empty scan: the laser).
std::pair<Eigen::Vector2d, Eigen::Vector2d> ScanBounds(const ScanPoints& points);

class ScanInserter {
 public:
  explicit ScanInserter(const ScanInserterOptions& options = {});

  // Grows the grid to hold the scan, then updates it. Returns true when the grid grew.
  bool Insert(const LidarScan& scan, const Eigen::Vector3d& pose, LogOddsGrid* grid);
  bool Insert(const ScanPoints& points, LogOddsGrid* grid);

 private:
  ScanInserterOptions options_;
  float hit_delta_;
  float miss_delta_;
  std::vector<uint32_t> touched_;  // per cell, the stamp of the last scan that updated it
  uint32_t stamp_ = 0;
  uint64_t geometry_version_ = ~uint64_t{0};
};

}  // namespace youbot::autonomy::mapping

#endif  // YOUBOT_SERVER_AUTONOMY_MAPPING_SCAN_INSERTER_H_
