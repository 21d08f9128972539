#include "server/autonomy/perception/object_estimator.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include <Eigen/Dense>
#include <opencv2/imgproc.hpp>

#include "server/autonomy/perception/clustering.h"

namespace youbot::autonomy::perception {
namespace {

constexpr double kPi = std::numbers::pi;

double Wrap(double a, double period) {  // into [-period/2, period/2)
  a = std::fmod(a + period / 2, period);
  if (a < 0) a += period;
  return a - period / 2;
}

Eigen::Vector2d Rot(double a, const Eigen::Vector2d& v) {
  const double c = std::cos(a), s = std::sin(a);
  return {c * v.x() - s * v.y(), s * v.x() + c * v.y()};
}

struct Rect2 {
  Eigen::Vector2d center = Eigen::Vector2d::Zero();
  double long_side = 0.0, short_side = 0.0;
  double yaw = 0.0;  // of the long side
};

Rect2 MinAreaRect(const std::vector<Eigen::Vector2d>& pts) {
  Rect2 r;
  if (pts.empty()) return r;
  Eigen::Vector2d m = Eigen::Vector2d::Zero();
  for (const auto& p : pts) m += p;
  m /= static_cast<double>(pts.size());
  if (pts.size() < 3) {
    r.center = m;
    if (pts.size() == 2) {
      r.long_side = (pts[1] - pts[0]).norm();
      r.yaw = std::atan2(pts[1].y() - pts[0].y(), pts[1].x() - pts[0].x());
    }
    return r;
  }
  std::vector<cv::Point2f> cv_pts;
  cv_pts.reserve(pts.size());
  for (const auto& p : pts) cv_pts.emplace_back(static_cast<float>(p.x() - m.x()), static_cast<float>(p.y() - m.y()));
  const cv::RotatedRect rr = cv::minAreaRect(cv_pts);
  cv::Point2f corner[4];
  rr.points(corner);
  const Eigen::Vector2d e1(corner[1].x - corner[0].x, corner[1].y - corner[0].y);
  const Eigen::Vector2d e2(corner[2].x - corner[1].x, corner[2].y - corner[1].y);
  const Eigen::Vector2d& lng = e1.norm() >= e2.norm() ? e1 : e2;
  r.center = m + Eigen::Vector2d(rr.center.x, rr.center.y);
  r.long_side = std::max(e1.norm(), e2.norm());
  r.short_side = std::min(e1.norm(), e2.norm());
  r.yaw = Wrap(std::atan2(lng.y(), lng.x()), kPi);
  return r;
}

// A point of a cross-section: position in the section plane, cap flag (must lie inside the
// outline), and the unit direction towards the sensor in the plane (zero when unknown).
struct SectionPoint {
  Eigen::Vector2d p;
  bool cap = false;
  Eigen::Vector2d view = Eigen::Vector2d::Zero();
  double axial = 0.0;  // coordinate along the object's axis
};

struct SectionModel {
  bool ok = false;
  Eigen::Vector2d center = Eigen::Vector2d::Zero();
  double yaw = 0.0;
  double cost = std::numeric_limits<double>::infinity();  // mean truncated squared residual
  double rms = 0.0;
  int inliers = 0;
  double inlier_fraction = 0.0;
};

constexpr double kBackFacing = -0.25;  // cosine below which a surface point faces away

double SquareResidual(const SectionPoint& s, const Eigen::Vector2d& c, double yaw, double half, double tau) {
  const Eigen::Vector2d q = Rot(-yaw, s.p - c);
  const double dx = std::abs(q.x()) - half, dy = std::abs(q.y()) - half;
  const double outside = std::hypot(std::max(dx, 0.0), std::max(dy, 0.0));
  const double sdf = outside + std::min(std::max(dx, dy), 0.0);
  if (s.cap) return std::max(sdf, 0.0);
  if (s.view.squaredNorm() > 0) {
    const Eigen::Vector2d n_local = dx > dy ? Eigen::Vector2d(q.x() >= 0 ? 1 : -1, 0)
                                            : Eigen::Vector2d(0, q.y() >= 0 ? 1 : -1);
    if (Rot(yaw, n_local).dot(s.view) < kBackFacing) return 3 * tau;
  }
  return sdf;
}

double CircleResidual(const SectionPoint& s, const Eigen::Vector2d& c, double radius, double tau) {
  const Eigen::Vector2d v = s.p - c;
  const double d = v.norm();
  const double sdf = d - radius;
  if (s.cap) return std::max(sdf, 0.0);
  if (s.view.squaredNorm() > 0 && d > 1e-9 && (v / d).dot(s.view) < kBackFacing) return 3 * tau;
  return sdf;
}

template <typename Residual>
void Evaluate(const std::vector<SectionPoint>& pts, double tau, Residual&& res, SectionModel* m) {
  double cost = 0.0, sq = 0.0;
  int inl = 0;
  for (const SectionPoint& s : pts) {
    const double r = res(s);
    cost += std::min(r * r, tau * tau);
    if (std::abs(r) <= tau) {
      ++inl;
      sq += r * r;
    }
  }
  m->cost = pts.empty() ? std::numeric_limits<double>::infinity() : cost / static_cast<double>(pts.size());
  m->inliers = inl;
  m->inlier_fraction = pts.empty() ? 0.0 : static_cast<double>(inl) / static_cast<double>(pts.size());
  m->rms = inl > 0 ? std::sqrt(sq / inl) : 0.0;
}

// Levenberg-Marquardt on the residuals of the current inliers (|r| <= 2 tau), numeric
// Jacobian. x = (cx, cy[, yaw]).
template <int N, typename Residual>
Eigen::Matrix<double, N, 1> Refine(const std::vector<SectionPoint>& pts, Eigen::Matrix<double, N, 1> x, double tau,
                                   Residual&& res) {
  using Vec = Eigen::Matrix<double, N, 1>;
  using Mat = Eigen::Matrix<double, N, N>;
  const auto cost = [&](const Vec& y) {
    double c = 0.0;
    for (const SectionPoint& s : pts) {
      const double r = res(s, y);
      c += std::min(r * r, 4 * tau * tau);
    }
    return c;
  };
  double lambda = 1e-3;
  double current = cost(x);
  for (int it = 0; it < 20; ++it) {
    Mat jtj = Mat::Zero();
    Vec jtr = Vec::Zero();
    for (const SectionPoint& s : pts) {
      const double r = res(s, x);
      if (std::abs(r) > 2 * tau) continue;
      Vec j;
      for (int k = 0; k < N; ++k) {
        Vec y = x;
        const double h = k < 2 ? 1e-5 : 1e-4;
        y(k) += h;
        j(k) = (res(s, y) - r) / h;
      }
      jtj += j * j.transpose();
      jtr += j * r;
    }
    bool accepted = false;
    for (int k = 0; k < 8 && !accepted; ++k) {
      Mat a = jtj;
      a.diagonal() += lambda * (jtj.diagonal().array() + 1e-9).matrix();
      const Vec step = a.ldlt().solve(-jtr);
      if (!step.allFinite()) break;
      const double c = cost(x + step);
      if (c < current) {
        x += step;
        current = c;
        lambda = std::max(lambda * 0.3, 1e-9);
        accepted = true;
        if (step.template head<2>().norm() < 1e-6) return x;
      } else {
        lambda *= 10;
      }
    }
    if (!accepted) break;
  }
  return x;
}

// Candidate centres: from surface points, one model half-size deeper along the view ray
// (or towards the centroid when the view is unknown), plus the centroid itself.
std::vector<Eigen::Vector2d> CenterSeeds(const std::vector<SectionPoint>& pts, double depth, int max_seeds) {
  std::vector<Eigen::Vector2d> seeds;
  Eigen::Vector2d m = Eigen::Vector2d::Zero();
  for (const auto& s : pts) m += s.p;
  m /= std::max<double>(1.0, static_cast<double>(pts.size()));
  seeds.push_back(m);
  std::vector<int> surface;
  for (size_t i = 0; i < pts.size(); ++i) {
    if (!pts[i].cap) surface.push_back(static_cast<int>(i));
  }
  const int n = static_cast<int>(surface.size());
  const int step = std::max(1, n / std::max(1, max_seeds));
  for (int k = 0; k < n; k += step) {
    const SectionPoint& s = pts[static_cast<size_t>(surface[static_cast<size_t>(k)])];
    Eigen::Vector2d dir = -s.view;
    if (dir.squaredNorm() == 0) {
      dir = m - s.p;
      if (dir.norm() < 1e-9) continue;
      dir.normalize();
    }
    seeds.push_back(s.p + depth * dir);
  }
  return seeds;
}

SectionModel FitSquare(const std::vector<SectionPoint>& pts, double half, double tau) {
  SectionModel best;
  if (pts.size() < 3) return best;
  const auto seeds = CenterSeeds(pts, half, 20);
  struct Hyp {
    double cost;
    Eigen::Vector3d x;
  };
  std::vector<Hyp> hyps;
  for (const auto& c : seeds) {
    for (int k = 0; k < 12; ++k) {
      const double yaw = k * (kPi / 2) / 12;
      SectionModel m;
      Evaluate(pts, tau, [&](const SectionPoint& s) { return SquareResidual(s, c, yaw, half, tau); }, &m);
      hyps.push_back({m.cost, Eigen::Vector3d(c.x(), c.y(), yaw)});
    }
  }
  std::partial_sort(hyps.begin(), hyps.begin() + std::min<size_t>(4, hyps.size()), hyps.end(),
                    [](const Hyp& a, const Hyp& b) { return a.cost < b.cost; });
  for (size_t i = 0; i < std::min<size_t>(4, hyps.size()); ++i) {
    const Eigen::Vector3d x = Refine<3>(pts, hyps[i].x, tau, [&](const SectionPoint& s, const Eigen::Vector3d& y) {
      return SquareResidual(s, y.head<2>(), y(2), half, tau);
    });
    SectionModel m;
    Evaluate(pts, tau, [&](const SectionPoint& s) { return SquareResidual(s, x.head<2>(), x(2), half, tau); }, &m);
    if (m.cost < best.cost) {
      best = m;
      best.ok = true;
      best.center = x.head<2>();
      best.yaw = Wrap(x(2), kPi / 2);
    }
  }
  return best;
}

SectionModel FitCircle(const std::vector<SectionPoint>& pts, double radius, double tau) {
  SectionModel best;
  if (pts.size() < 3) return best;
  const auto seeds = CenterSeeds(pts, radius, 20);
  std::vector<std::pair<double, Eigen::Vector2d>> hyps;
  for (const auto& c : seeds) {
    SectionModel m;
    Evaluate(pts, tau, [&](const SectionPoint& s) { return CircleResidual(s, c, radius, tau); }, &m);
    hyps.push_back({m.cost, c});
  }
  std::partial_sort(hyps.begin(), hyps.begin() + std::min<size_t>(4, hyps.size()), hyps.end(),
                    [](const auto& a, const auto& b) { return a.first < b.first; });
  for (size_t i = 0; i < std::min<size_t>(4, hyps.size()); ++i) {
    const Eigen::Vector2d x = Refine<2>(pts, hyps[i].second, tau, [&](const SectionPoint& s, const Eigen::Vector2d& y) {
      return CircleResidual(s, y, radius, tau);
    });
    SectionModel m;
    Evaluate(pts, tau, [&](const SectionPoint& s) { return CircleResidual(s, x, radius, tau); }, &m);
    if (m.cost < best.cost) {
      best = m;
      best.ok = true;
      best.center = x;
    }
  }
  return best;
}

// Section frame: two in-plane axes and the object axis.
struct Frame {
  Eigen::Vector3d u1 = Eigen::Vector3d::UnitX();
  Eigen::Vector3d u2 = Eigen::Vector3d::UnitY();
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();
};

double SolveTilt(double footprint_long, double height, double base) {
  // L(a) = (h - b sin a) tan a + b cos a, increasing from L(0) = b.
  const auto f = [&](double a) { return (height - base * std::sin(a)) * std::tan(a) + base * std::cos(a); };
  if (footprint_long <= base) return 0.0;
  double lo = 0.0, hi = 80.0 * kPi / 180;
  if (f(hi) < footprint_long) return hi;
  for (int i = 0; i < 50; ++i) {
    const double mid = 0.5 * (lo + hi);
    (f(mid) < footprint_long ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}


struct Fit {
  Frame frame;
  std::vector<SectionPoint> section;
  SectionModel square, circle;
  double a_min = 0, a_max = 0;
  const SectionModel& Best() const { return square.cost <= circle.cost ? square : circle; }
};

// Horizontal shift of the section model per metre of height, between the lower and the
// upper half of an upright object's side points: ~0 standing, tan(tilt) leaning. Model
// centres (not centroids) make it insensitive to which faces each half shows.
//
// Each half's centre is only as good as the faces it shows: on a sliver (an object mostly
// hidden behind another) or a short object under noise, the two centres can differ a lot
// while one upright model explains both halves equally well. The drift is therefore only
// evidence of a lean when the model tilted by it explains the points clearly better than
// the upright one; EstimateObject makes that test.
std::optional<Eigen::Vector2d> SectionDrift(const std::vector<SectionPoint>& section, bool box, double half,
                                            double tau) {
  std::vector<double> z;
  for (const auto& s : section) {
    if (!s.cap) z.push_back(s.axial);
  }
  if (z.size() < 16) return std::nullopt;
  std::nth_element(z.begin(), z.begin() + z.size() / 2, z.end());
  const double mid = z[z.size() / 2];
  std::vector<SectionPoint> lo, hi;
  double z_lo = 0, z_hi = 0;
  for (const auto& s : section) {
    if (s.cap) continue;
    if (s.axial < mid) {
      lo.push_back(s);
      z_lo += s.axial;
    } else {
      hi.push_back(s);
      z_hi += s.axial;
    }
  }
  if (lo.size() < 8 || hi.size() < 8) return std::nullopt;
  z_lo /= static_cast<double>(lo.size());
  z_hi /= static_cast<double>(hi.size());
  if (z_hi - z_lo < 0.015) return std::nullopt;
  const SectionModel a = box ? FitSquare(lo, half, tau) : FitCircle(lo, half, tau);
  const SectionModel b = box ? FitSquare(hi, half, tau) : FitCircle(hi, half, tau);
  if (!a.ok || !b.ok) return std::nullopt;
  return Eigen::Vector2d((b.center - a.center) / (z_hi - z_lo));
}

// Section frame of an object whose axis leans by `tilt` towards the horizontal unit
// direction `lean`.
Frame LeanFrame(const Eigen::Vector3d& lean, double tilt) {
  Frame f;
  f.axis = (std::sin(tilt) * lean + std::cos(tilt) * Eigen::Vector3d::UnitZ()).normalized();
  f.u1 = Eigen::Vector3d::UnitZ().cross(lean).normalized();
  f.u2 = f.axis.cross(f.u1).normalized();
  return f;
}

// A lying object: the axis is horizontal and the section (across the axis, in the
// vertical plane) rests on the table: a square on a face or a circle on its side, centred
// one half-base above the top. The axis yaw and the section's lateral position are
// searched; the yaw that best explains the points wins.
Fit FitLying(std::span<const Eigen::Vector3d> points, std::span<const int> indices, double table_height,
             std::span<const Eigen::Vector3d> views, double yaw_guess, const ObjectModelOptions& o) {
  const double half = o.base_size / 2, tau = o.surface_tolerance;
  const double zc = table_height + half;
  const auto build = [&](double yaw, Fit* f) {
    const Eigen::Vector3d axis(std::cos(yaw), std::sin(yaw), 0.0);
    f->frame.axis = axis;
    f->frame.u1 = Eigen::Vector3d(-axis.y(), axis.x(), 0.0);
    f->frame.u2 = Eigen::Vector3d::UnitZ();
    f->a_min = std::numeric_limits<double>::infinity();
    f->a_max = -f->a_min;
    for (int i : indices) {
      const double a = points[static_cast<size_t>(i)].dot(axis);
      f->a_min = std::min(f->a_min, a);
      f->a_max = std::max(f->a_max, a);
    }
    f->section.clear();
    for (int i : indices) {
      const Eigen::Vector3d& p = points[static_cast<size_t>(i)];
      if (p.z() < table_height + o.bottom_margin) continue;
      SectionPoint s;
      s.p = Eigen::Vector2d(p.dot(f->frame.u1), p.z());
      s.axial = p.dot(axis);
      s.cap = s.axial < f->a_min + o.cap_band || s.axial > f->a_max - o.cap_band;
      if (!views.empty()) {
        const Eigen::Vector3d v = views[static_cast<size_t>(i)] - p;
        const Eigen::Vector2d vp(v.dot(f->frame.u1), v.z());
        if (vp.norm() > 1e-6) s.view = vp.normalized();
      }
      f->section.push_back(s);
    }
  };
  // 1-D search of the lateral centre for one model.
  const auto best_t = [&](const std::vector<SectionPoint>& sec, bool box, SectionModel* out) {
    double t_lo = std::numeric_limits<double>::infinity(), t_hi = -t_lo;
    for (const auto& s : sec) {
      t_lo = std::min(t_lo, s.p.x());
      t_hi = std::max(t_hi, s.p.x());
    }
    SectionModel best;
    for (double t = t_lo - half; t <= t_hi + half; t += 0.001) {
      SectionModel m;
      const Eigen::Vector2d c(t, zc);
      Evaluate(sec, tau, [&](const SectionPoint& s) {
        return box ? SquareResidual(s, c, 0.0, half, tau) : CircleResidual(s, c, half, tau);
      }, &m);
      if (m.cost < best.cost) {
        best = m;
        best.ok = true;
        best.center = c;
      }
    }
    *out = best;
  };
  const auto score = [&](double yaw, Fit* f) {
    build(yaw, f);
    best_t(f->section, true, &f->square);
    best_t(f->section, false, &f->circle);
    return std::min(f->square.cost, f->circle.cost);
  };
  Fit best;
  double best_cost = std::numeric_limits<double>::infinity();
  double best_yaw = yaw_guess;
  for (int k = 0; k < 36; ++k) {
    const double yaw = yaw_guess + k * kPi / 36;
    Fit f;
    const double c = score(yaw, &f);
    if (c < best_cost) {
      best_cost = c;
      best = std::move(f);
      best_yaw = yaw;
    }
  }
  const double coarse = best_yaw;
  for (double d = -2.5; d <= 2.5; d += 0.5) {
    const double yaw = coarse + d * kPi / 180;
    Fit f;
    const double c = score(yaw, &f);
    if (c < best_cost) {
      best_cost = c;
      best = std::move(f);
    }
  }
  return best;
}

}  // namespace

const char* ToString(ObjectShape shape) {
  switch (shape) {
    case ObjectShape::kBox:
      return "box";
    case ObjectShape::kCylinder:
      return "cylinder";
    default:
      return "unknown";
  }
}

const char* ToString(ObjectPosture posture) {
  switch (posture) {
    case ObjectPosture::kLying:
      return "lying";
    case ObjectPosture::kTilted:
      return "tilted";
    default:
      return "standing";
  }
}

ObjectEstimate EstimateObject(std::span<const Eigen::Vector3d> points, std::span<const int> indices,
                              double table_height, std::span<const Eigen::Vector3d> views,
                              const ObjectModelOptions& o) {
  ObjectEstimate e;
  e.indices.assign(indices.begin(), indices.end());
  e.points = static_cast<int>(indices.size());
  if (indices.empty()) {
    e.single = false;
    return e;
  }
  const double b = o.base_size;
  double zmax = -std::numeric_limits<double>::infinity();
  std::vector<Eigen::Vector2d> xy;
  xy.reserve(indices.size());
  for (int i : indices) {
    const Eigen::Vector3d& p = points[static_cast<size_t>(i)];
    e.centroid += p;
    zmax = std::max(zmax, p.z());
    xy.push_back(p.head<2>());
  }
  e.centroid /= static_cast<double>(indices.size());
  e.height = zmax - table_height;
  const Rect2 fp = MinAreaRect(xy);
  e.footprint = {fp.long_side, fp.short_side};
  e.footprint_yaw = fp.yaw;

  const auto section_points = [&](const Frame& f, bool lying, double* a_min, double* a_max) {
    *a_min = std::numeric_limits<double>::infinity();
    *a_max = -*a_min;
    for (int i : indices) {
      const double a = points[static_cast<size_t>(i)].dot(f.axis);
      *a_min = std::min(*a_min, a);
      *a_max = std::max(*a_max, a);
    }
    std::vector<SectionPoint> section;
    section.reserve(indices.size());
    for (int i : indices) {
      const Eigen::Vector3d& p = points[static_cast<size_t>(i)];
      if (p.z() < table_height + o.bottom_margin) continue;
      SectionPoint s;
      s.p = Eigen::Vector2d(p.dot(f.u1), p.dot(f.u2));
      const double a = p.dot(f.axis);
      s.axial = a;
      s.cap = lying ? (a < *a_min + o.cap_band || a > *a_max - o.cap_band) : a > *a_max - o.cap_band;
      if (!views.empty()) {
        const Eigen::Vector3d v = views[static_cast<size_t>(i)] - p;
        const Eigen::Vector2d vp(v.dot(f.u1), v.dot(f.u2));
        if (vp.norm() > 1e-6) s.view = vp.normalized();
      }
      section.push_back(s);
    }
    return section;
  };
  const auto fit = [&](const Frame& f, bool lying) {
    Fit r;
    r.frame = f;
    r.section = section_points(f, lying, &r.a_min, &r.a_max);
    r.square = FitSquare(r.section, b / 2, o.surface_tolerance);
    r.circle = FitCircle(r.section, b / 2, o.surface_tolerance);
    return r;
  };

  // Posture: standing when the height is an object height, an upright model explains the
  // points and the section does not drift with height; lying when the height is about one
  // base; tilted otherwise.
  const Eigen::Vector3d dir(std::cos(fp.yaw), std::sin(fp.yaw), 0.0);
  Fit chosen;
  std::optional<Eigen::Vector2d> drift;  // horizontal section shift per metre of height
  if (e.height < o.min_height - o.height_tolerance) {
    e.posture = ObjectPosture::kLying;
  } else {
    chosen = fit(Frame{}, false);
    const bool box = chosen.square.cost <= chosen.circle.cost;
    if (const auto d = SectionDrift(chosen.section, box, b / 2, o.surface_tolerance);
        d && d->norm() > std::tan(o.max_standing_tilt) / 2) {
      // A drift counts only when the model tilted by it explains the points clearly better.
      const Fit tilted = fit(LeanFrame(Eigen::Vector3d(d->x(), d->y(), 0.0).normalized(), std::atan(d->norm())), false);
      if (tilted.Best().cost < o.lean_evidence_ratio * chosen.Best().cost) drift = d;
    }
    const bool leaning = drift && drift->norm() > std::tan(o.max_standing_tilt);
    const bool upright = chosen.Best().inlier_fraction >= o.min_inlier_fraction &&
                         fp.long_side <= b * std::sqrt(2.0) + o.footprint_tolerance && !leaning;
    if (upright) {
      e.posture = ObjectPosture::kStanding;
    } else if (e.height <= b + o.height_tolerance) {
      e.posture = ObjectPosture::kLying;
    } else {
      e.posture = ObjectPosture::kTilted;
    }
  }
  if (e.posture == ObjectPosture::kLying) {
    e.tilt = kPi / 2;
    chosen = FitLying(points, indices, table_height, views, fp.yaw, o);
  } else if (e.posture == ObjectPosture::kTilted) {
    Eigen::Vector3d lean;
    if (drift && drift->norm() > std::tan(o.max_standing_tilt) / 2) {
      e.tilt = std::atan(drift->norm());
      lean = Eigen::Vector3d(drift->x(), drift->y(), 0.0).normalized();
    } else {
      e.tilt = SolveTilt(fp.long_side, e.height, b);
      // Lean direction: the way the top goes (z grows along it).
      double cov = 0.0;
      for (int i : indices) {
        const Eigen::Vector3d d = points[static_cast<size_t>(i)] - e.centroid;
        cov += d.z() * d.dot(dir);
      }
      lean = cov >= 0 ? dir : Eigen::Vector3d(-dir);
    }
    chosen = fit(LeanFrame(lean, e.tilt), false);
    e.footprint_yaw = Wrap(std::atan2(lean.y(), lean.x()), kPi);
  }
  e.axis = chosen.frame.axis;
  const SectionModel& sq = chosen.square;
  const SectionModel& ci = chosen.circle;
  e.box_rms = sq.rms;
  e.cylinder_rms = ci.rms;
  const SectionModel* best = nullptr;
  if (sq.ok || ci.ok) {
    const bool box = sq.cost <= ci.cost;
    best = box ? &sq : &ci;
    e.shape = box ? ObjectShape::kBox : ObjectShape::kCylinder;
    const double hi = std::max(sq.cost, ci.cost), lo = std::min(sq.cost, ci.cost);
    e.shape_confidence = hi > 0 ? 1.0 - lo / hi : 0.0;
    e.inlier_fraction = best->inlier_fraction;
  }
  if (!best || static_cast<int>(chosen.section.size()) < o.min_points) {
    e.shape = ObjectShape::kUnknown;
    e.shape_confidence = 0.0;
  }

  // Centre, yaw and length from the section model and the axial extent.
  const Frame& f = chosen.frame;
  const Eigen::Vector2d sc = best ? best->center : Eigen::Vector2d(e.centroid.dot(f.u1), e.centroid.dot(f.u2));
  if (e.posture == ObjectPosture::kStanding) {
    e.center = Eigen::Vector3d(sc.x(), sc.y(), table_height + e.height / 2);
    e.length = e.height;
    e.yaw = e.shape == ObjectShape::kBox ? sq.yaw : 0.0;
  } else if (e.posture == ObjectPosture::kLying) {
    const double a_mid = 0.5 * (chosen.a_min + chosen.a_max);
    e.center = sc.x() * f.u1 + sc.y() * f.u2 + a_mid * f.axis;
    e.length = chosen.a_max - chosen.a_min;
    e.yaw = Wrap(std::atan2(f.axis.y(), f.axis.x()), kPi);
    e.footprint_yaw = e.yaw;
  } else {
    e.center = Eigen::Vector3d(fp.center.x(), fp.center.y(), table_height + e.height / 2);
    e.length = std::cos(e.tilt) > 1e-3 ? (e.height - b * std::sin(e.tilt)) / std::cos(e.tilt) : e.height;
    e.yaw = e.footprint_yaw;
  }

  // Heights are measured to the highest point. When the top face is not seen (the sensor
  // at or below it, or the rows on it too sparse), the highest sample row lies on average
  // half a row spacing below the true top; the cluster's point spacing estimates that.
  if (e.posture != ObjectPosture::kLying && best) {
    int cap = 0, inside = 0;
    for (const SectionPoint& sp : chosen.section) {
      if (!sp.cap) continue;
      ++cap;
      SectionPoint inner = sp;
      inner.cap = false;
      inner.view = Eigen::Vector2d::Zero();
      const double sdf = best == &sq ? SquareResidual(inner, sq.center, sq.yaw, b / 2, o.surface_tolerance)
                                     : CircleResidual(inner, ci.center, b / 2, o.surface_tolerance);
      if (sdf < -1.5 * o.surface_tolerance) ++inside;
    }
    if (cap == 0 || inside < 0.3 * cap) {
      std::vector<Eigen::Vector3d> cluster;
      cluster.reserve(indices.size());
      for (int i : indices) cluster.push_back(points[static_cast<size_t>(i)]);
      const double half_row = 0.5 * std::min(0.01, MedianNeighbourSpacing(cluster, 0.02));
      e.height += half_row;
      e.center.z() += half_row / 2;
      if (e.posture == ObjectPosture::kStanding) e.length = e.height;
    }
  }

  // One object, or several?
  const double ft = o.footprint_tolerance, ht = o.height_tolerance;
  bool fits = e.height <= o.max_height + ht && e.inlier_fraction >= o.min_inlier_fraction;
  if (e.posture == ObjectPosture::kLying) {
    fits = fits && fp.long_side <= o.max_height + ft && fp.short_side <= b + ft && e.height <= b + ht;
  } else if (e.posture == ObjectPosture::kTilted) {
    fits = fits && fp.short_side <= b + ft && e.length >= o.min_height - ht && e.length <= o.max_height + ht;
  }
  e.single = fits;
  return e;
}

namespace {

// Peels the object whose top is highest out of `indices`: fits one object model to the
// connected top slice and returns the points inside that model's footprint.
std::vector<int> PeelTopObject(std::span<const Eigen::Vector3d> points, const std::vector<int>& indices,
                               double table_height, std::span<const Eigen::Vector3d> views,
                               const ObjectModelOptions& o) {
  const double b = o.base_size;
  const double tau = o.surface_tolerance;
  int top = indices.front();
  for (int i : indices) {
    if (points[static_cast<size_t>(i)].z() > points[static_cast<size_t>(top)].z()) top = i;
  }
  const double zmax = points[static_cast<size_t>(top)].z();
  std::vector<int> slice;
  std::vector<Eigen::Vector3d> sub;
  for (int i : indices) {
    if (points[static_cast<size_t>(i)].z() >= zmax - o.slice_depth) {
      slice.push_back(i);
      sub.push_back(points[static_cast<size_t>(i)]);
    }
  }
  // The connected part of the slice around the highest point.
  const double tol = std::max(0.01, 2.5 * MedianNeighbourSpacing(sub, 0.03));
  std::vector<int> part;
  for (const auto& c : EuclideanClusters(sub, tol, 1)) {
    if (std::find_if(c.begin(), c.end(), [&](int k) { return slice[static_cast<size_t>(k)] == top; }) != c.end()) {
      for (int k : c) part.push_back(slice[static_cast<size_t>(k)]);
      break;
    }
  }
  std::vector<Eigen::Vector2d> part_xy;
  for (int i : part) part_xy.push_back(points[static_cast<size_t>(i)].head<2>());
  const Rect2 pr = MinAreaRect(part_xy);
  const double h = zmax - table_height;

  std::vector<int> members;
  if (h < o.min_height - o.height_tolerance && pr.long_side > b + o.footprint_tolerance) {
    // A lying object: its top strip runs along the axis.
    const Eigen::Vector2d ax(std::cos(pr.yaw), std::sin(pr.yaw)), tr(-ax.y(), ax.x());
    for (int i : indices) {
      const Eigen::Vector2d d = points[static_cast<size_t>(i)].head<2>() - pr.center;
      if (std::abs(d.dot(tr)) <= b / 2 + tau && std::abs(d.dot(ax)) <= pr.long_side / 2 + tau) members.push_back(i);
    }
  } else {
    std::vector<SectionPoint> sec;
    for (int i : part) {
      SectionPoint s;
      s.p = points[static_cast<size_t>(i)].head<2>();
      if (!views.empty()) {
        const Eigen::Vector2d v = views[static_cast<size_t>(i)].head<2>() - s.p;
        if (v.norm() > 1e-6) s.view = v.normalized();
      }
      sec.push_back(s);
    }
    const SectionModel sq = FitSquare(sec, b / 2, tau);
    const SectionModel ci = FitCircle(sec, b / 2, tau);
    const bool box = sq.cost <= ci.cost;
    const double margin = 0.5 * tau;
    for (int i : indices) {
      const SectionPoint s{points[static_cast<size_t>(i)].head<2>(), true, Eigen::Vector2d::Zero(), 0.0};
      const double r = box ? SquareResidual(s, sq.center, sq.yaw, b / 2, tau) : CircleResidual(s, ci.center, b / 2, tau);
      if (r <= margin) members.push_back(i);
    }
  }
  if (static_cast<int>(members.size()) < o.min_points) members = part;
  std::sort(members.begin(), members.end());
  return members;
}

void Decompose(std::span<const Eigen::Vector3d> points, std::vector<int> indices, double table_height,
               std::span<const Eigen::Vector3d> views, const ObjectModelOptions& o, double tolerance,
               int depth, std::vector<ObjectEstimate>* out) {
  if (static_cast<int>(indices.size()) < o.min_points || static_cast<int>(out->size()) >= o.max_objects_per_cluster) {
    return;
  }
  ObjectEstimate whole = EstimateObject(points, indices, table_height, views, o);
  if (whole.single || depth >= o.max_objects_per_cluster || static_cast<int>(indices.size()) < 2 * o.min_points) {
    whole.from_merged = depth > 0;
    out->push_back(std::move(whole));
    return;
  }
  const std::vector<int> members = PeelTopObject(points, indices, table_height, views, o);
  ObjectEstimate e = EstimateObject(points, members, table_height, views, o);
  e.from_merged = true;
  out->push_back(std::move(e));
  std::vector<int> rest;
  std::set_difference(indices.begin(), indices.end(), members.begin(), members.end(), std::back_inserter(rest));
  if (rest.size() == indices.size()) return;
  // What is left may fall apart into separate objects; each part is decomposed again.
  std::vector<Eigen::Vector3d> sub;
  sub.reserve(rest.size());
  for (int i : rest) sub.push_back(points[static_cast<size_t>(i)]);
  for (const auto& c : EuclideanClusters(sub, tolerance, o.min_points)) {
    std::vector<int> part;
    part.reserve(c.size());
    for (int k : c) part.push_back(rest[static_cast<size_t>(k)]);
    std::sort(part.begin(), part.end());
    Decompose(points, std::move(part), table_height, views, o, tolerance, depth + 1, out);
  }
}

}  // namespace

std::vector<ObjectEstimate> SegmentCluster(std::span<const Eigen::Vector3d> points, std::span<const int> indices,
                                           double table_height, std::span<const Eigen::Vector3d> views,
                                           const ObjectModelOptions& o) {
  std::vector<ObjectEstimate> out;
  std::vector<int> sorted(indices.begin(), indices.end());
  std::sort(sorted.begin(), sorted.end());
  std::vector<Eigen::Vector3d> sub;
  sub.reserve(sorted.size());
  for (int i : sorted) sub.push_back(points[static_cast<size_t>(i)]);
  const double tolerance = std::clamp(2.5 * MedianNeighbourSpacing(sub, 0.03), 0.01, 0.03);
  Decompose(points, std::move(sorted), table_height, views, o, tolerance, 0, &out);
  if (out.empty()) {
    out.push_back(EstimateObject(points, indices, table_height, views, o));
  }
  return out;
}

namespace {

std::vector<Eigen::Vector2d> FootprintPolygon(const ObjectEstimate& e, double b) {
  std::vector<Eigen::Vector2d> poly;
  const Eigen::Vector2d c = e.center.head<2>();
  if (e.posture == ObjectPosture::kStanding && e.shape == ObjectShape::kCylinder) {
    for (int k = 0; k < 24; ++k) {
      const double a = 2 * kPi * k / 24;
      poly.push_back(c + b / 2 * Eigen::Vector2d(std::cos(a), std::sin(a)));
    }
    return poly;
  }
  double half_l = b / 2, half_w = b / 2, yaw = e.yaw;
  if (e.posture != ObjectPosture::kStanding) {
    half_l = std::max(b, e.footprint.x()) / 2;
    half_w = std::max(b, e.footprint.y()) / 2;
    yaw = e.footprint_yaw;
  }
  for (const auto& [sx, sy] : {std::pair{1, 1}, {-1, 1}, {-1, -1}, {1, -1}}) {
    poly.push_back(c + Rot(yaw, Eigen::Vector2d(sx * half_l, sy * half_w)));
  }
  return poly;
}

double SegmentDistance(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const Eigen::Vector2d ab = b - a;
  const double t = std::clamp((p - a).dot(ab) / std::max(ab.squaredNorm(), 1e-18), 0.0, 1.0);
  return (p - (a + t * ab)).norm();
}

}  // namespace

double TiltFromTopHeight(double length, double top, double base_size) {
  if (!(length > 0.0) || !(top > length)) return 0.0;
  const double r = std::hypot(length, base_size);
  const double phi = std::atan2(base_size, length);
  return phi - std::acos(std::min(1.0, top / r));
}

PlacedObject FindPlacedObject(std::span<const ObjectEstimate> objects, const Eigen::Vector2d& spot, double radius,
                              std::optional<double> length, const ObjectModelOptions& options) {
  PlacedObject placed;
  const ObjectEstimate* largest = nullptr;
  for (const ObjectEstimate& o : objects) {
    if ((o.center.head<2>() - spot).norm() >= radius) continue;
    placed.seen = true;
    placed.top = std::max(placed.top, o.height);
    if (!largest || o.points > largest->points) largest = &o;
  }
  if (!largest) return placed;
  if (length) placed.tilt = TiltFromTopHeight(*length, placed.top, options.base_size);
  placed.standing = largest->posture == ObjectPosture::kStanding && placed.tilt < options.max_standing_tilt;
  return placed;
}

double FootprintGap(const ObjectEstimate& a, const ObjectEstimate& b, const ObjectModelOptions& o) {
  const auto pa = FootprintPolygon(a, o.base_size), pb = FootprintPolygon(b, o.base_size);
  // Separating-axis test on the edge normals: the largest separation (negative = overlap).
  double sep = -std::numeric_limits<double>::infinity();
  for (const auto* poly : {&pa, &pb}) {
    for (size_t i = 0; i < poly->size(); ++i) {
      const Eigen::Vector2d e = (*poly)[(i + 1) % poly->size()] - (*poly)[i];
      const Eigen::Vector2d n = Eigen::Vector2d(-e.y(), e.x()).normalized();
      double amin = 1e9, amax = -1e9, bmin = 1e9, bmax = -1e9;
      for (const auto& p : pa) {
        amin = std::min(amin, p.dot(n));
        amax = std::max(amax, p.dot(n));
      }
      for (const auto& p : pb) {
        bmin = std::min(bmin, p.dot(n));
        bmax = std::max(bmax, p.dot(n));
      }
      sep = std::max(sep, std::max(bmin - amax, amin - bmax));
    }
  }
  if (sep < 0) return sep;
  double d = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < pa.size(); ++i) {
    for (const auto& p : pb) d = std::min(d, SegmentDistance(p, pa[i], pa[(i + 1) % pa.size()]));
  }
  for (size_t i = 0; i < pb.size(); ++i) {
    for (const auto& p : pa) d = std::min(d, SegmentDistance(p, pb[i], pb[(i + 1) % pb.size()]));
  }
  return d;
}

int MergeDuplicates(std::span<const Eigen::Vector3d> points, double table_height,
                    std::span<const Eigen::Vector3d> views, const ObjectModelOptions& o,
                    std::vector<ObjectEstimate>* objects) {
  int merges = 0;
  for (bool changed = true; changed;) {
    changed = false;
    for (size_t i = 0; i < objects->size() && !changed; ++i) {
      for (size_t j = i + 1; j < objects->size() && !changed; ++j) {
        const ObjectEstimate& a = (*objects)[i];
        const ObjectEstimate& b = (*objects)[j];
        if (a.posture != ObjectPosture::kStanding || b.posture != ObjectPosture::kStanding) continue;
        if (FootprintGap(a, b, o) >= -o.max_overlap) continue;
        std::vector<int> uni = a.indices;
        uni.insert(uni.end(), b.indices.begin(), b.indices.end());
        std::sort(uni.begin(), uni.end());
        uni.erase(std::unique(uni.begin(), uni.end()), uni.end());
        ObjectEstimate merged = EstimateObject(points, uni, table_height, views, o);
        if (!merged.single || merged.posture != ObjectPosture::kStanding) continue;
        (*objects)[i] = std::move(merged);
        objects->erase(objects->begin() + static_cast<std::ptrdiff_t>(j));
        ++merges;
        changed = true;
      }
    }
  }
  return merges;
}

}  // namespace youbot::autonomy::perception
