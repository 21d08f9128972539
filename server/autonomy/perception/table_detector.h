// Round-table candidates from an occupancy grid: circular Hough transform with
// verification.
//
// A table is a solid cylinder; the planar lidar sees it as arcs of radius ~0.40 m. The
// pipeline (README.md has the details):
//   1. occupied mask (cells >= occupied_threshold);
//   2. wall suppression: long straight segments (probabilistic Hough lines longer than any
//      chord a table can produce) are erased with a band around them;
//   3. upsampling so the table radius spans ~target_radius_pixels, Gaussian blur;
//   4. cv::HoughCircles (HOUGH_GRADIENT) in a radius window, with an adaptive accumulator
//      threshold: halved until at least min_hough candidates appear, then the max_hough
//      best by votes are kept; a fixed-radius ring accumulator on the mask adds seeds when
//      Hough finds too few;
//   5. verification on the original cells: robust fixed-radius least squares on the
//      occupied cells in a band around each candidate, free-radius refinement, arc support
//      (fraction of angular bins with a supporting cell), interior/exterior clutter;
//   6. score, non-maximum suppression (tables cannot overlap), ranking.
#ifndef YOUBOT_SERVER_AUTONOMY_PERCEPTION_TABLE_DETECTOR_H_
#define YOUBOT_SERVER_AUTONOMY_PERCEPTION_TABLE_DETECTOR_H_

#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "server/autonomy/perception/grid_map.h"

namespace youbot::autonomy::perception {

struct TableDetectorOptions {
  double table_radius = 0.40;       // m, nominal
  double radius_tolerance = 0.06;   // m, Hough radius window around the nominal
  int occupied_threshold = 50;      // cell value counted as occupied

  // Wall suppression.
  bool suppress_walls = true;
  double wall_min_length = 0.9;     // m; a table arc never yields a straight run this long
  double wall_max_gap = 0.10;       // m, gap bridged inside one wall segment
  double wall_band = 0.06;          // m either side of a wall line that is erased

  // Hough stage.
  double target_radius_pixels = 16;  // upsample so the radius spans about this many pixels
  double blur_sigma_pixels = 1.5;
  double canny_high = 100;           // HoughCircles param1
  int min_hough_candidates = 6;      // adaptive threshold: at least this many ...
  int max_hough_candidates = 40;     // ... and at most this many
  double start_accumulator = 40;     // first accumulator threshold tried
  double min_accumulator = 6;        // lowest accumulator threshold tried
  int ring_vote_candidates = 12;     // extra seeds from a fixed-radius ring accumulator
                                     // (0 = off); added when Hough finds fewer than
                                     // min_hough_candidates

  // Verification and scoring.
  double support_band = 0.06;        // m, |d - r| of a cell counted as support
  int angular_bins = 72;
  double min_support = 0.2;          // fraction of bins; partial arcs still count
  double max_rms = 0.035;            // m, fixed-radius fit RMS over the band cells
  double max_center_shift = 0.2;     // m between the Hough centre and the refined one
  double max_interior_occupied = 0.25;  // fraction of interior cells that are occupied
  double interior_margin = 0.10;     // m inside the circle where cells must not be occupied
  double exterior_width = 0.15;      // m of ring outside the band that should be clear
  double max_radius_error = 0.08;    // m, free-fit radius vs nominal
  double nms_distance = 0.75;        // m, two centres closer than this are the same table
  int max_results = 10;
};

struct TableCandidate {
  Eigen::Vector2d center = Eigen::Vector2d::Zero();  // m, map frame, fixed-radius fit
  double radius = 0.0;       // m, free-radius fit (nominal when the arc is too short)
  double support = 0.0;      // 0..1, fraction of the circle's angular bins with hits
  double rms = 0.0;          // m, fixed-radius fit residual over the supporting cells
  double interior_occupied = 0.0;  // fraction of interior cells occupied
  double exterior_occupied = 0.0;  // fraction of the outer ring's cells occupied
  int cells = 0;             // supporting cells
  double score = 0.0;        // 0..1, used for ranking
  Eigen::Vector2d hough_center = Eigen::Vector2d::Zero();  // before refinement
};

// Intermediate images and figures, for tests and dashboards.
struct TableDetectorDebug {
  cv::Mat occupied;      // CV_8U, 255 where occupied (grid orientation: row = y)
  cv::Mat walls;         // CV_8U, 255 where suppressed as wall
  cv::Mat hough_input;   // the upsampled, blurred image given to HoughCircles
  double accumulator_threshold = 0.0;
  int hough_candidates = 0;
  int vote_candidates = 0;
};

// Ranked table candidates (best first), each verified against the grid cells.
std::vector<TableCandidate> DetectTableCandidates(const GridMap& map,
                                                  const TableDetectorOptions& options = {},
                                                  TableDetectorDebug* debug = nullptr);

// Same from a CV_8S (or CV_8U with 255 = unknown) image of the cells plus its geometry.
std::vector<TableCandidate> DetectTableCandidates(const cv::Mat& cells, double resolution,
                                                  const Eigen::Vector2d& origin,
                                                  const TableDetectorOptions& options = {},
                                                  TableDetectorDebug* debug = nullptr);

}  // namespace youbot::autonomy::perception

#endif  // YOUBOT_SERVER_AUTONOMY_PERCEPTION_TABLE_DETECTOR_H_
