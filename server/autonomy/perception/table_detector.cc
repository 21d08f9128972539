#include "server/autonomy/perception/table_detector.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <opencv2/imgproc.hpp>

#include "server/autonomy/perception/circle_fit.h"

namespace youbot::autonomy::perception {
namespace {

constexpr double kPi = std::numbers::pi;

struct Seed {
  Eigen::Vector2d center;  // m
};

cv::Mat OccupiedMask(const GridMap& map, int threshold) {
  cv::Mat mask(map.height, map.width, CV_8U, cv::Scalar(0));
  for (int r = 0; r < map.height; ++r) {
    auto* row = mask.ptr<uint8_t>(r);
    for (int c = 0; c < map.width; ++c) {
      if (map.At(c, r) >= threshold) row[c] = 255;
    }
  }
  return mask;
}

cv::Mat WallMask(const cv::Mat& occupied, double resolution, const TableDetectorOptions& o) {
  cv::Mat walls(occupied.size(), CV_8U, cv::Scalar(0));
  if (!o.suppress_walls) return walls;
  const double min_len_px = o.wall_min_length / resolution;
  std::vector<cv::Vec4i> lines;
  cv::HoughLinesP(occupied, lines, 1.0, kPi / 360, std::max(5, static_cast<int>(0.5 * min_len_px)),
                  min_len_px, std::max(1.0, o.wall_max_gap / resolution));
  const int thickness = std::max(1, static_cast<int>(std::lround(2 * o.wall_band / resolution)) + 1);
  for (const cv::Vec4i& l : lines) {
    cv::line(walls, {l[0], l[1]}, {l[2], l[3]}, cv::Scalar(255), thickness, cv::LINE_8);
  }
  return walls;
}

// Cells used for verification: occupied, not wall, with their weights.
struct Cells {
  std::vector<Eigen::Vector2d> points;
  std::vector<double> weights;
};

Cells CollectCells(const GridMap& map, const cv::Mat& walls, int threshold) {
  Cells cells;
  for (int r = 0; r < map.height; ++r) {
    const auto* wrow = walls.ptr<uint8_t>(r);
    for (int c = 0; c < map.width; ++c) {
      const int v = map.At(c, r);
      if (v >= threshold && wrow[c] == 0) {
        cells.points.push_back(map.CellCenter(c, r));
        cells.weights.push_back(std::clamp(v / 100.0, 0.2, 1.0));
      }
    }
  }
  return cells;
}

// HoughCircles with an adaptive accumulator threshold. OpenCV reports each circle's
// votes, so one run at a threshold yields every higher threshold's answer too: start at
// `start_accumulator`, halve it while fewer than `min` candidates appear, and keep the
// `max` best by votes (the same as raising the threshold to the max-th vote count).
std::vector<cv::Vec4f> AdaptiveHough(const cv::Mat& image, double min_dist, int min_r, int max_r,
                                     const TableDetectorOptions& o, double* threshold_used) {
  double acc = std::max(o.start_accumulator, o.min_accumulator);
  std::vector<cv::Vec4f> circles;
  for (;;) {
    circles.clear();
    cv::HoughCircles(image, circles, cv::HOUGH_GRADIENT, 1.0, min_dist, o.canny_high, acc, min_r, max_r);
    if (static_cast<int>(circles.size()) >= o.min_hough_candidates || acc <= o.min_accumulator) break;
    acc = std::max(o.min_accumulator, acc * 0.5);
  }
  std::stable_sort(circles.begin(), circles.end(),
                   [](const cv::Vec4f& a, const cv::Vec4f& b) { return a[3] > b[3]; });
  if (static_cast<int>(circles.size()) > o.max_hough_candidates) {
    circles.resize(o.max_hough_candidates);
    acc = circles.back()[3];
  }
  *threshold_used = acc;
  return circles;
}

// Peaks of the mask convolved with a ring of the nominal radius: a fixed-radius circular
// Hough transform, insensitive to edge orientation. Returns centres in pixels.
std::vector<cv::Point2f> RingVotes(const cv::Mat& mask_up, double radius_px, int max_peaks) {
  const int k = static_cast<int>(std::ceil(radius_px + 3));
  cv::Mat ring(2 * k + 1, 2 * k + 1, CV_32F, cv::Scalar(0));
  const double half_width = std::max(1.0, 0.06 * radius_px);
  for (int y = -k; y <= k; ++y) {
    for (int x = -k; x <= k; ++x) {
      const double d = std::hypot(x, y) - radius_px;
      if (std::abs(d) <= half_width) ring.at<float>(y + k, x + k) = 1.0f;
    }
  }
  ring /= cv::sum(ring)[0];
  cv::Mat src, acc;
  mask_up.convertTo(src, CV_32F, 1.0 / 255);
  cv::filter2D(src, acc, CV_32F, ring, cv::Point(-1, -1), 0, cv::BORDER_CONSTANT);
  cv::Mat dil;
  const int nms = std::max(3, static_cast<int>(radius_px) | 1);
  cv::dilate(acc, dil, cv::getStructuringElement(cv::MORPH_RECT, {nms, nms}));
  std::vector<std::pair<float, cv::Point2f>> peaks;
  // The upsampled cells are at least as thick as the ring, so a full circle scores ~1.
  constexpr float floor = 0.1f;
  for (int y = 0; y < acc.rows; ++y) {
    const float* a = acc.ptr<float>(y);
    const float* d = dil.ptr<float>(y);
    for (int x = 0; x < acc.cols; ++x) {
      if (a[x] > floor && a[x] >= d[x]) peaks.push_back({a[x], cv::Point2f(x, y)});
    }
  }
  std::sort(peaks.begin(), peaks.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
  std::vector<cv::Point2f> out;
  for (const auto& [v, p] : peaks) {
    if (static_cast<int>(out.size()) >= max_peaks) break;
    bool near = false;
    for (const cv::Point2f& q : out) near = near || cv::norm(p - q) < radius_px;
    if (!near) out.push_back(p);
  }
  return out;
}

struct Verified {
  bool ok = false;
  TableCandidate candidate;
};

Verified Verify(const GridMap& map, const cv::Mat& walls, const Cells& cells, const Seed& seed,
                const TableDetectorOptions& o) {
  Verified v;
  const double R = o.table_radius;
  const double res = map.resolution;
  const double band = std::max(o.support_band, 0.75 * res);
  // Wide gather around the seed, robust fixed-radius fit, then a tight gather.
  std::vector<Eigen::Vector2d> pts;
  std::vector<double> w;
  const double wide = band + o.max_center_shift;
  for (size_t i = 0; i < cells.points.size(); ++i) {
    const double d = (cells.points[i] - seed.center).norm();
    if (std::abs(d - R) <= wide) {
      pts.push_back(cells.points[i]);
      w.push_back(cells.weights[i]);
    }
  }
  if (pts.size() < 5) return v;
  RansacCircleOptions ro;
  ro.fixed_radius = R;
  ro.inlier_threshold = std::max(0.6 * res, 0.025);
  ro.iterations = 400;
  ro.min_inliers = 5;
  const CircleFitResult rf = FitCircleRansac(pts, ro);
  Eigen::Vector2d c = rf.ok ? rf.circle.center : seed.center;
  if ((c - seed.center).norm() > o.max_center_shift) c = seed.center;

  GeometricFitOptions go;
  go.huber_delta = std::max(0.5 * res, 0.02);
  for (int round = 0; round < 3; ++round) {
    pts.clear();
    w.clear();
    for (size_t i = 0; i < cells.points.size(); ++i) {
      if (std::abs((cells.points[i] - c).norm() - R) <= band) {
        pts.push_back(cells.points[i]);
        w.push_back(cells.weights[i]);
      }
    }
    if (pts.size() < 5) return v;
    c = RefineCircleCenter(pts, c, R, w, go);
  }
  if ((c - seed.center).norm() > o.max_center_shift) return v;

  // Arc support: angular bins, each cell covering its angular width.
  const int bins = std::max(8, std::min(o.angular_bins, static_cast<int>(2 * kPi * R / res)));
  std::vector<char> hit(static_cast<size_t>(bins), 0);
  const double half = 0.5 * res / R;
  for (const Eigen::Vector2d& p : pts) {
    const double a = std::atan2(p.y() - c.y(), p.x() - c.x());
    for (double da : {-half, 0.0, half}) {
      double t = (a + da + kPi) / (2 * kPi);
      t -= std::floor(t);
      hit[static_cast<size_t>(std::min(bins - 1, static_cast<int>(t * bins)))] = 1;
    }
  }
  const double support = static_cast<double>(std::count(hit.begin(), hit.end(), 1)) / bins;

  // Interior and exterior clutter, over the grid cells (walls excluded).
  int interior = 0, interior_occ = 0, exterior = 0, exterior_occ = 0;
  const double r_in = R - o.interior_margin, r_out0 = R + band, r_out1 = R + band + o.exterior_width;
  const Eigen::Vector2d lo = map.ToCell(c - Eigen::Vector2d::Constant(r_out1));
  const Eigen::Vector2d hi = map.ToCell(c + Eigen::Vector2d::Constant(r_out1));
  for (int row = std::max(0, static_cast<int>(std::floor(lo.y()))); row <= std::min(map.height - 1, static_cast<int>(std::ceil(hi.y()))); ++row) {
    for (int col = std::max(0, static_cast<int>(std::floor(lo.x()))); col <= std::min(map.width - 1, static_cast<int>(std::ceil(hi.x()))); ++col) {
      const double d = (map.CellCenter(col, row) - c).norm();
      const bool occ = map.At(col, row) >= o.occupied_threshold && walls.at<uint8_t>(row, col) == 0;
      if (d < r_in) {
        ++interior;
        interior_occ += occ;
      } else if (d > r_out0 && d < r_out1) {
        ++exterior;
        exterior_occ += occ;
      }
    }
  }
  TableCandidate& t = v.candidate;
  t.center = c;
  t.hough_center = seed.center;
  t.support = support;
  t.cells = static_cast<int>(pts.size());
  t.rms = CircleRms(pts, Circle{c, R}, w);
  t.interior_occupied = interior > 0 ? static_cast<double>(interior_occ) / interior : 0.0;
  t.exterior_occupied = exterior > 0 ? static_cast<double>(exterior_occ) / exterior : 0.0;
  t.radius = R;
  if (support >= 0.35 && pts.size() >= 8) {
    const Circle free = RefineCircle(pts, Circle{c, R}, w, go);
    if (std::abs(free.radius - R) <= o.max_radius_error && (free.center - c).norm() < 0.1) {
      t.radius = free.radius;
    }
  }
  // Exterior clutter expressed per unit of circle length: a full occupied ring is 1.
  const double exterior_ring_cells = 2 * kPi * (R + band) / res;
  const double exterior_density = std::min(1.0, exterior_occ / std::max(1.0, exterior_ring_cells));
  const double fit_quality = std::max(0.0, 1.0 - t.rms / o.max_rms);
  t.score = support * std::sqrt(fit_quality) * (1.0 - t.interior_occupied) * (1.0 - 0.5 * exterior_density);
  v.ok = support >= o.min_support && t.rms <= o.max_rms && t.interior_occupied <= o.max_interior_occupied;
  return v;
}

}  // namespace

std::vector<TableCandidate> DetectTableCandidates(const GridMap& map, const TableDetectorOptions& o,
                                                  TableDetectorDebug* debug) {
  std::vector<TableCandidate> out;
  if (!map.Valid() || o.table_radius <= 0) return out;
  const double res = map.resolution;
  const cv::Mat occupied = OccupiedMask(map, o.occupied_threshold);
  const cv::Mat walls = WallMask(occupied, res, o);
  cv::Mat clean = occupied.clone();
  clean.setTo(0, walls);

  // Upsample so the radius spans about target_radius_pixels.
  const double radius_cells = o.table_radius / res;
  const int scale = std::max(1, static_cast<int>(std::ceil(o.target_radius_pixels / radius_cells)));
  cv::Mat up;
  cv::resize(clean, up, cv::Size(), scale, scale, cv::INTER_NEAREST);
  cv::Mat blurred;
  cv::GaussianBlur(up, blurred, cv::Size(0, 0), o.blur_sigma_pixels);
  const double px_per_m = scale / res;
  const auto to_map = [&](double u, double v) {
    return Eigen::Vector2d(map.origin + res * Eigen::Vector2d((u + 0.5) / scale, (v + 0.5) / scale));
  };

  std::vector<Seed> seeds;
  double threshold_used = 0.0;
  const int min_r = std::max(1, static_cast<int>(std::floor((o.table_radius - o.radius_tolerance) * px_per_m)));
  const int max_r = static_cast<int>(std::ceil((o.table_radius + o.radius_tolerance) * px_per_m));
  const std::vector<cv::Vec4f> circles =
      AdaptiveHough(blurred, 0.5 * o.table_radius * px_per_m, min_r, max_r, o, &threshold_used);
  for (const cv::Vec4f& c : circles) seeds.push_back({to_map(c[0], c[1])});
  int ring_count = 0;
  if (o.ring_vote_candidates > 0 && static_cast<int>(circles.size()) < o.min_hough_candidates) {
    for (const cv::Point2f& p : RingVotes(up, o.table_radius * px_per_m, o.ring_vote_candidates)) {
      seeds.push_back({to_map(p.x, p.y)});
      ++ring_count;
    }
  }
  if (debug) {
    debug->occupied = occupied;
    debug->walls = walls;
    debug->hough_input = blurred;
    debug->accumulator_threshold = threshold_used;
    debug->hough_candidates = static_cast<int>(circles.size());
    debug->vote_candidates = ring_count;
  }

  const Cells cells = CollectCells(map, walls, o.occupied_threshold);
  std::vector<TableCandidate> verified;
  for (const Seed& s : seeds) {
    Verified v = Verify(map, walls, cells, s, o);
    if (v.ok) verified.push_back(v.candidate);
  }
  std::sort(verified.begin(), verified.end(),
            [](const TableCandidate& a, const TableCandidate& b) { return a.score > b.score; });
  for (const TableCandidate& c : verified) {
    bool suppressed = false;
    for (const TableCandidate& k : out) suppressed = suppressed || (k.center - c.center).norm() < o.nms_distance;
    if (!suppressed) out.push_back(c);
    if (static_cast<int>(out.size()) >= o.max_results) break;
  }
  return out;
}

std::vector<TableCandidate> DetectTableCandidates(const cv::Mat& cells, double resolution,
                                                  const Eigen::Vector2d& origin,
                                                  const TableDetectorOptions& options,
                                                  TableDetectorDebug* debug) {
  GridMap map;
  map.resolution = resolution;
  map.origin = origin;
  map.width = cells.cols;
  map.height = cells.rows;
  map.cells.resize(static_cast<size_t>(cells.rows) * cells.cols, -1);
  for (int r = 0; r < cells.rows; ++r) {
    for (int c = 0; c < cells.cols; ++c) {
      int v = -1;
      if (cells.type() == CV_8S) {
        v = cells.at<int8_t>(r, c);
      } else if (cells.type() == CV_8U) {
        const int u = cells.at<uint8_t>(r, c);
        v = u == 255 ? -1 : std::min(u, 100);
      }
      map.cells[static_cast<size_t>(r) * cells.cols + c] = static_cast<int8_t>(v);
    }
  }
  return DetectTableCandidates(map, options, debug);
}

}  // namespace youbot::autonomy::perception
