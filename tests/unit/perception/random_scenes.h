// Random table scenes following the scenario generator's rules: EASY tables hold standing
// objects at least 8 cm apart; HARD tables hold objects packed 2 mm apart around one
// near the centre, one or two of them lying, and maybe one leaning on the tallest.
#ifndef YOUBOT_TESTS_UNIT_PERCEPTION_RANDOM_SCENES_H_
#define YOUBOT_TESTS_UNIT_PERCEPTION_RANDOM_SCENES_H_

#include <cmath>
#include <random>
#include <vector>

#include "tests/unit/perception/synthetic_depth.h"

namespace youbot::autonomy::perception::testing {

struct Placed {
  SceneObject object;
  Eigen::Vector2d center;
  Eigen::Vector2d half;  // footprint half sizes along its own axes
  double angle;
  bool standing = true;
};

inline bool Overlap(const Placed& a, const Placed& b, double margin) {
  const Eigen::Vector2d axes[4] = {{std::cos(a.angle), std::sin(a.angle)},
                                   {-std::sin(a.angle), std::cos(a.angle)},
                                   {std::cos(b.angle), std::sin(b.angle)},
                                   {-std::sin(b.angle), std::cos(b.angle)}};
  const Eigen::Vector2d d = b.center - a.center;
  for (const Eigen::Vector2d& n : axes) {
    const double ra = a.half.x() * std::abs(n.dot(axes[0])) + a.half.y() * std::abs(n.dot(axes[1]));
    const double rb = b.half.x() * std::abs(n.dot(axes[2])) + b.half.y() * std::abs(n.dot(axes[3]));
    if (std::abs(d.dot(n)) > ra + rb + margin) return false;
  }
  return true;
}

inline bool InsideDisc(const Placed& f, const Eigen::Vector2d& c, double r) {
  const Eigen::Vector2d ax(std::cos(f.angle), std::sin(f.angle)), ay(-ax.y(), ax.x());
  for (double sx : {-1.0, 1.0}) {
    for (double sy : {-1.0, 1.0}) {
      if ((f.center + sx * f.half.x() * ax + sy * f.half.y() * ay - c).norm() > r) return false;
    }
  }
  return true;
}

class SceneRng {
 public:
  explicit SceneRng(uint32_t seed) : rng_(seed) {}
  double Uniform(double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng_); }
  bool Chance(double p) { return Uniform(0, 1) < p; }
  int Int(int a, int b) { return std::uniform_int_distribution<int>(a, b)(rng_); }

 private:
  std::mt19937 rng_;
};

inline Placed Pose(bool cylinder, double h, const Eigen::Vector2d& xy, double yaw, bool lying) {
  Placed p;
  p.center = xy;
  p.angle = yaw;
  p.standing = !lying;
  p.object = lying ? Lying(cylinder, xy.x(), xy.y(), h, yaw) : Standing(cylinder, xy.x(), xy.y(), h, yaw);
  p.half = lying ? Eigen::Vector2d(0.025, h / 2) : Eigen::Vector2d(0.025, 0.025);
  return p;
}

inline double RandomHeight(SceneRng& rng) { return std::round(rng.Uniform(0.06, 0.12) * 1000) / 1000; }

inline std::vector<Placed> EasyObjects(SceneRng& rng, const Eigen::Vector2d& c, int count) {
  for (int attempt = 0; attempt < 200; ++attempt) {
    std::vector<Placed> placed;
    for (int i = 0; i < count; ++i) {
      for (int tries = 0; tries < 500; ++tries) {
        const double r = std::sqrt(rng.Uniform(0, 1)) * (kTableRadius - 0.07);
        const double a = rng.Uniform(-M_PI, M_PI);
        Placed p = Pose(rng.Chance(0.5), RandomHeight(rng), c + r * Eigen::Vector2d(std::cos(a), std::sin(a)),
                        rng.Uniform(-M_PI, M_PI), false);
        bool ok = InsideDisc(p, c, kTableRadius - 0.05);
        for (const auto& q : placed) ok = ok && !Overlap(p, q, 0.08);
        if (ok) {
          placed.push_back(p);
          break;
        }
      }
    }
    if (static_cast<int>(placed.size()) == count) return placed;
  }
  return {};
}

inline std::vector<Placed> HardObjects(SceneRng& rng, const Eigen::Vector2d& c, int count) {
  for (int attempt = 0; attempt < 200; ++attempt) {
    const int lying = count >= 3 ? rng.Int(1, 2) : 0;
    const bool lean = count >= 3 && rng.Chance(0.6);
    const int packed = count - (lean ? 1 : 0);
    std::vector<bool> is_lying(static_cast<size_t>(packed), false);
    for (int k = 0; k < lying; ++k) is_lying[static_cast<size_t>(rng.Int(1, packed - 1))] = true;
    std::vector<Placed> placed;
    const double r0 = rng.Uniform(0, 0.08), a0 = rng.Uniform(-M_PI, M_PI);
    placed.push_back(Pose(rng.Chance(0.5), RandomHeight(rng), c + r0 * Eigen::Vector2d(std::cos(a0), std::sin(a0)),
                          rng.Uniform(-M_PI, M_PI), false));
    bool ok = true;
    for (int i = 1; i < packed && ok; ++i) {
      ok = false;
      for (int tries = 0; tries < 300 && !ok; ++tries) {
        const Placed& anchor = placed[static_cast<size_t>(rng.Int(0, static_cast<int>(placed.size()) - 1))];
        const double dir = rng.Uniform(-M_PI, M_PI);
        const Eigen::Vector2d u(std::cos(dir), std::sin(dir));
        const bool cyl = rng.Chance(0.5);
        const double h = RandomHeight(rng), yaw = rng.Uniform(-M_PI, M_PI);
        for (double s = 0.0; s < 0.2; s += 0.002) {
          Placed p = Pose(cyl, h, anchor.center + s * u, yaw, is_lying[static_cast<size_t>(i)]);
          bool free = true;
          for (const auto& q : placed) free = free && !Overlap(p, q, 0.002);
          if (!free) continue;
          if (InsideDisc(p, c, kTableRadius - 0.04)) {
            placed.push_back(p);
            ok = true;
          }
          break;
        }
      }
    }
    if (!ok) continue;
    if (lean) {
      int best = -1;
      for (size_t i = 0; i < placed.size(); ++i) {
        if (placed[i].standing &&
            (best < 0 || placed[i].object.size.z() > placed[static_cast<size_t>(best)].object.size.z())) {
          best = static_cast<int>(i);
        }
      }
      if (best < 0) continue;
      const SceneObject& support = placed[static_cast<size_t>(best)].object;
      bool leaned = false;
      for (int tries = 0; tries < 300 && !leaned; ++tries) {
        const double theta = rng.Uniform(30.0, 40.0) * M_PI / 180;
        const double h = RandomHeight(rng);
        if (std::tan(theta) < 1.2 * 0.05 / h || h * std::cos(theta) > support.size.z() - 0.01) continue;
        const double yaw0 = placed[static_cast<size_t>(best)].angle;
        const double beta = placed[static_cast<size_t>(best)].object.cylinder ? rng.Uniform(-M_PI, M_PI)
                                                                             : yaw0 + M_PI / 2 * rng.Int(0, 3);
        Placed p;
        p.object = Leaning(rng.Chance(0.5), support, beta, h, theta);
        const Eigen::Vector2d out(std::cos(beta), std::sin(beta));
        const double reach = h * std::sin(theta) + 0.05 * std::cos(theta);
        p.center = support.position.head<2>() + (0.025 + 0.003 + reach / 2) * out;
        p.half = {reach / 2, 0.025};
        p.angle = beta;
        p.standing = false;
        bool free = InsideDisc(p, c, kTableRadius - 0.04);
        for (size_t i = 0; i < placed.size(); ++i) {
          if (static_cast<int>(i) != best) free = free && !Overlap(p, placed[i], 0.002);
        }
        if (free) {
          placed.push_back(p);
          leaned = true;
        }
      }
      if (!leaned) continue;
    }
    return placed;
  }
  return {};
}

inline Scene MakeScene(const Eigen::Vector2d& c, const std::vector<Placed>& placed) {
  Scene s;
  s.table_center = c;
  for (const auto& p : placed) s.objects.push_back(p.object);
  return s;
}

}  // namespace youbot::autonomy::perception::testing

#endif  // YOUBOT_TESTS_UNIT_PERCEPTION_RANDOM_SCENES_H_
