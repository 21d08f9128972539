// Checks of a table estimate against a stitched depth cloud, for the transfer behaviour.
//
// The table tops are solid cylinders: from the casing camera (above the top) no ray reaches
// anything below the top inside the rim, and no table-top-height surface lies just outside
// the rim. So a circle that has such points inside (or outside) it is contradicted by the
// scan; the right circle has (almost) none.
//   - `TableContradictions`: those points for a circle and top height.
//   - `RefitTable`: AnalyzeTable from the prior; when the scan contradicts that circle (the
//     prior was farther off than the table-top fit's search margin, 0.15 m), AnalyzeTable
//     again from priors on a grid around it, and the circle the scan contradicts least.
//   - `CheckSpot`: whether a placement spot is on the table top: nothing below the top seen
//     within spot_radius of it, and either the table top seen all round it (in every sector
//     of that disc) or, for a spot the scan does not cover (from a side-on dock the view
//     misses the part of the top nearest the arm), a table circle the scan does not
//     contradict (the spot comes from that circle, rim_margin inside it).
#ifndef YOUBOT_SERVER_AUTONOMY_MISSIONS_TABLE_CHECK_H_
#define YOUBOT_SERVER_AUTONOMY_MISSIONS_TABLE_CHECK_H_

#include <string>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "server/autonomy/perception/depth_cloud.h"
#include "server/autonomy/perception/table_classifier.h"

namespace youbot::autonomy::missions {

struct TableCheckOptions {
  double top_tolerance = 0.01;    // m, |z - top| of a table-top point
  double below_top = 0.03;        // m under the top: a point this low inside the rim contradicts
  double inside_margin = 0.03;    // m inside the rim where low points count
  double outside_margin = 0.03;   // m beyond the rim where table-top-height points count ...
  double outside_band = 0.25;     // m ... up to this far beyond it
  int max_contradictions = 20;    // points; more and the refit searches around the prior
  double search_radius = 0.36;    // m, the farthest prior of the search from the first one
  double search_step = 0.06;      // m between the search's priors
  double max_shift = 0.45;        // m, a refit centre farther than this from the prior is refused
  double spot_radius = 0.05;      // m around a spot where the table top must be seen
  int spot_sectors = 8;           // of that disc, each needs spot_min_points top points
  int spot_min_points = 2;
  int spot_max_low = 3;           // points below the top within spot_radius
};
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(TableCheckOptions, top_tolerance, below_top, inside_margin,
                                                outside_margin, outside_band, max_contradictions, search_radius,
                                                search_step, max_shift, spot_radius, spot_sectors, spot_min_points,
                                                spot_max_low)

// Points of `cloud` that a table top of this circle and height could not produce.
int TableContradictions(const perception::MapCloud& cloud, const Eigen::Vector2d& center, double radius,
                        double top_height, const TableCheckOptions& options = {});

struct TableRefit {
  perception::TableAnalysis analysis;
  int contradictions = 0;     // of the circle returned
  int first_contradictions = 0;  // of the fit from the prior itself
  bool searched = false;      // the prior's own fit was contradicted; the grid was searched
};

TableRefit RefitTable(const perception::MapCloud& cloud, const Eigen::Vector2d& prior,
                      const perception::TableAnalysisOptions& analysis, const TableCheckOptions& options = {});

struct SpotCheck {
  bool ok = false;
  bool seen = false;   // the table top seen all round the spot
  std::string reason;  // when !ok
  int empty_sectors = 0;
  int low_points = 0;
};

// `table_consistent`: the scan does not contradict the table circle the spot was chosen on
// (TableContradictions <= max_contradictions).
SpotCheck CheckSpot(const perception::MapCloud& cloud, const Eigen::Vector2d& spot, double top_height,
                    bool table_consistent, const TableCheckOptions& options = {});

}  // namespace youbot::autonomy::missions

#endif  // YOUBOT_SERVER_AUTONOMY_MISSIONS_TABLE_CHECK_H_
