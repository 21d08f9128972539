// Table-top extraction and table circle refinement from a stitched depth cloud.
//
//   1. Top height: mode of a 2 mm z-histogram of the points near the prior disc within
//      nominal_height +- height_search, refined by the mean of the points near the mode.
//   2. Circle: the table's vertical side (points between side_min_z and the top, in a band
//      around the prior circle) and the outer boundary of the top disc (per angular bin,
//      the farthest top point) are fitted together: RANSAC (free radius, bounded), then a
//      Huber-weighted Gauss-Newton refinement. Side points are exact surface samples; top
//      boundary points are biased inwards by the sampling, so they weigh less.
//   3. The centre is then re-fitted with the radius held at the nominal value (the tables
//      are built to it), which is the more accurate centre on a one-sided view; the free
//      fit's radius is reported as measured.
#ifndef YOUBOT_SERVER_AUTONOMY_PERCEPTION_TABLE_TOP_H_
#define YOUBOT_SERVER_AUTONOMY_PERCEPTION_TABLE_TOP_H_

#include <span>
#include <string>

#include <Eigen/Core>

#include "server/autonomy/perception/circle_fit.h"

namespace youbot::autonomy::perception {

struct TableTopOptions {
  double nominal_height = 0.185;   // m
  double height_search = 0.03;     // m either side of the nominal height
  double plane_tolerance = 0.008;  // m, |z - top| of a table-top point
  double nominal_radius = 0.40;    // m
  double search_margin = 0.15;     // m, how far the prior centre may be off
  double side_min_z = 0.02;        // m, lowest side-wall point used
  double side_top_margin = 0.012;  // m below the top where side points stop
  double edge_weight = 0.4;        // weight of top-boundary points relative to side points
  int edge_bins = 180;
  double ransac_threshold = 0.012; // m
  double max_radius_error = 0.05;  // m, a free radius farther from nominal is not trusted
  bool center_from_nominal_radius = true;
  int min_points = 30;
};

struct TableTopEstimate {
  bool ok = false;
  std::string failure;           // why, when !ok
  Circle circle;                 // centre (see center_from_nominal_radius) and measured radius
  Eigen::Vector2d free_center = Eigen::Vector2d::Zero();  // centre of the free-radius fit
  double top_height = 0.0;       // m
  double rms = 0.0;              // m, of the side points about the circle
  int top_points = 0;
  int side_points = 0;
  int edge_points = 0;
  double arc_coverage = 0.0;     // 0..1, fraction of the outline seen (side or edge)
};

TableTopEstimate EstimateTableTop(std::span<const Eigen::Vector3d> points, const Eigen::Vector2d& prior_center,
                                  const TableTopOptions& options = {});

}  // namespace youbot::autonomy::perception

#endif  // YOUBOT_SERVER_AUTONOMY_PERCEPTION_TABLE_TOP_H_
