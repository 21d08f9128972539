// Seeded house generator. Layout, in a canonical frame (u along the corridor, v across):
// outer walls; a corridor across the house; 2-3 rooms on each side of it, each with a door
// onto the corridor, some with doors to their neighbour or a back room; optionally a large
// open room at one end of the corridor. The canonical frame is then rotated/mirrored.
#include "sim/scenario/generator.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <vector>

namespace youbot::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Portable draws: std distributions differ between standard libraries, mt19937 does not.
class Rng {
 public:
  explicit Rng(uint32_t seed) : engine_(seed) {}
  double Uniform(double a, double b) {
    const uint64_t bits = (static_cast<uint64_t>(engine_()) << 32) | engine_();
    return a + (b - a) * (static_cast<double>(bits >> 11) * 0x1.0p-53);
  }
  int Int(int lo, int hi) {  // inclusive
    return lo + static_cast<int>(engine_() % static_cast<uint32_t>(hi - lo + 1));
  }
  bool Chance(double p) { return Uniform(0.0, 1.0) < p; }

 private:
  std::mt19937 engine_;
};

struct Rect {
  double u0, u1, v0, v1;
  double width() const { return u1 - u0; }
  double height() const { return v1 - v0; }
};

struct Door {
  double center, width;
};

struct Layout {
  std::vector<Wall> walls;  // canonical frame
  std::vector<Rect> rooms;  // by wall centre lines; rooms[0] is the corridor
};

class LayoutBuilder {
 public:
  LayoutBuilder(const GeneratorOptions& o, Rng& rng) : o_(o), rng_(rng) {}

  double DoorWidth() { return rng_.Uniform(o_.door_width_min, o_.door_width_max); }

  // A wall along u at v, from u0 to u1, with door gaps.
  void WallU(double v, double u0, double u1, std::vector<Door> doors) { Segmented(true, v, u0, u1, std::move(doors)); }
  // A wall along v at u, from v0 to v1, with door gaps.
  void WallV(double u, double v0, double v1, std::vector<Door> doors) { Segmented(false, u, v0, v1, std::move(doors)); }

  // A door centred somewhere in [a, b], keeping `keep` from both ends; none if it does not fit.
  std::vector<Door> DoorIn(double a, double b, double keep = 0.35) {
    const double w = DoorWidth();
    const double lo = a + keep + w / 2, hi = b - keep - w / 2;
    if (hi < lo) return {};
    return {Door{rng_.Uniform(lo, hi), w}};
  }

  Layout layout;

 private:
  void Segmented(bool along_u, double fixed, double a, double b, std::vector<Door> doors) {
    std::sort(doors.begin(), doors.end(), [](const Door& x, const Door& y) { return x.center < y.center; });
    double cursor = a;
    for (const Door& d : doors) {
      Emit(along_u, fixed, cursor, d.center - d.width / 2);
      cursor = d.center + d.width / 2;
    }
    Emit(along_u, fixed, cursor, b);
  }
  void Emit(bool along_u, double fixed, double a, double b) {
    if (b - a < 0.05) return;
    Wall w;
    w.thickness = o_.wall_thickness;
    w.height = o_.wall_height;
    w.start = along_u ? Eigen::Vector2d(a, fixed) : Eigen::Vector2d(fixed, a);
    w.end = along_u ? Eigen::Vector2d(b, fixed) : Eigen::Vector2d(fixed, b);
    layout.walls.push_back(w);
  }

  const GeneratorOptions& o_;
  Rng& rng_;
};

// Splits [a, b] into n parts of at least min_len each, with random proportions.
std::vector<double> Splits(Rng& rng, double a, double b, int n, double min_len) {
  for (int attempt = 0; attempt < 100; ++attempt) {
    std::vector<double> w(static_cast<size_t>(n));
    double sum = 0;
    for (double& x : w) sum += (x = rng.Uniform(1.0, 1.7));
    std::vector<double> cuts;
    double pos = a;
    bool ok = true;
    for (int i = 0; i < n - 1; ++i) {
      const double len = (b - a) * w[static_cast<size_t>(i)] / sum;
      ok = ok && len >= min_len;
      pos += len;
      cuts.push_back(pos);
    }
    ok = ok && (b - pos) >= min_len;
    if (ok) return cuts;
  }
  std::vector<double> cuts;
  for (int i = 1; i < n; ++i) cuts.push_back(a + (b - a) * i / n);
  return cuts;
}

// One side of the corridor: rooms between u0 and u1, from the corridor wall at v_near to
// the outer wall at v_far (v_far may be below v_near). Returns nothing; fills the builder.
void BuildSide(LayoutBuilder& b, Rng& rng, double u0, double u1, double v_near, double v_far,
               std::vector<Door>* corridor_doors) {
  constexpr double kMinRoom = 3.6;
  const int max_rooms = std::clamp(static_cast<int>((u1 - u0) / kMinRoom), 1, 3);
  const int n = max_rooms <= 2 ? max_rooms : rng.Int(2, 3);
  std::vector<double> edges{u0};
  for (double c : Splits(rng, u0, u1, n, kMinRoom)) edges.push_back(c);
  edges.push_back(u1);
  const double sign = v_far > v_near ? 1.0 : -1.0;
  const double depth = std::abs(v_far - v_near);

  std::vector<double> back_split(static_cast<size_t>(n), 0.0);  // 0: none, else the split's v
  for (int i = 0; i < n; ++i) {
    const double a = edges[static_cast<size_t>(i)], c = edges[static_cast<size_t>(i) + 1];
    for (const Door& d : b.DoorIn(a, c)) corridor_doors->push_back(d);
    Rect front{a, c, std::min(v_near, v_far), std::max(v_near, v_far)};
    if (depth >= 5.4 && rng.Chance(0.4)) {
      const double vs = v_near + sign * depth * rng.Uniform(0.56, 0.64);
      back_split[static_cast<size_t>(i)] = vs;
      b.WallU(vs, a, c, b.DoorIn(a, c));
      Rect back = front;
      if (sign > 0) {
        front.v1 = vs;
        back.v0 = vs;
      } else {
        front.v0 = vs;
        back.v1 = vs;
      }
      b.layout.rooms.push_back(back);
    }
    b.layout.rooms.push_back(front);
  }
  // Partition walls, sometimes with a door between neighbouring front rooms.
  for (int i = 1; i < n; ++i) {
    const double u = edges[static_cast<size_t>(i)];
    double reach = depth;
    for (int k : {i - 1, i}) {
      if (back_split[static_cast<size_t>(k)] != 0.0) reach = std::min(reach, std::abs(back_split[static_cast<size_t>(k)] - v_near));
    }
    std::vector<Door> doors;
    if (rng.Chance(0.5)) doors = b.DoorIn(0.0, reach, 0.4);
    for (Door& d : doors) d.center = v_near + sign * d.center;
    b.WallV(u, std::min(v_near, v_far), std::max(v_near, v_far), doors);
  }
}

Layout BuildLayout(const GeneratorOptions& o, Rng& rng, double U, double V) {
  LayoutBuilder b(o, rng);
  const double hu = U / 2, hv = V / 2, t = o.wall_thickness;
  // Outer walls, extended by half a thickness so the corners close.
  b.WallU(-hv, -hu - t / 2, hu + t / 2, {});
  b.WallU(hv, -hu - t / 2, hu + t / 2, {});
  b.WallV(-hu, -hv, hv, {});
  b.WallV(hu, -hv, hv, {});

  const double cw = rng.Uniform(1.6, 2.0);
  const double vc = rng.Uniform(-0.12, 0.12) * V;
  const double v_lo = vc - cw / 2, v_hi = vc + cw / 2;
  const bool open_room = rng.Chance(0.5) && U >= 12.0;
  const double u_end = open_room ? hu - rng.Uniform(4.2, 5.2) : hu;

  b.layout.rooms.push_back(Rect{-hu, u_end, v_lo, v_hi});  // the corridor
  std::vector<Door> doors_hi, doors_lo;
  BuildSide(b, rng, -hu, u_end, v_hi, hv, &doors_hi);
  BuildSide(b, rng, -hu, u_end, v_lo, -hv, &doors_lo);
  b.WallU(v_hi, -hu, u_end, doors_hi);
  b.WallU(v_lo, -hu, u_end, doors_lo);
  if (open_room) {
    // The corridor opens fully into the room; the side rooms sometimes get a door into it.
    std::vector<Door> hi = rng.Chance(0.5) ? b.DoorIn(v_hi, hv, 0.4) : std::vector<Door>{};
    std::vector<Door> lo = rng.Chance(0.5) ? b.DoorIn(-hv, v_lo, 0.4) : std::vector<Door>{};
    b.WallV(u_end, v_hi, hv, hi);
    b.WallV(u_end, -hv, v_lo, lo);
    b.layout.rooms.push_back(Rect{u_end, hu, -hv, hv});
  }
  return b.layout;
}

// 2D oriented box footprint of an object on a table.
struct Footprint {
  Eigen::Vector2d center;
  Eigen::Vector2d half;  // along the box's own axes
  double angle;
};

bool Overlap(const Footprint& a, const Footprint& b, double margin) {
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

bool InsideDisc(const Footprint& f, const Eigen::Vector2d& c, double r) {
  const Eigen::Vector2d ax(std::cos(f.angle), std::sin(f.angle)), ay(-ax.y(), ax.x());
  for (double sx : {-1.0, 1.0}) {
    for (double sy : {-1.0, 1.0}) {
      if ((f.center + sx * f.half.x() * ax + sy * f.half.y() * ay - c).norm() > r) return false;
    }
  }
  return true;
}

struct Placed {
  Object object;
  Footprint footprint;
  bool standing = true;
};

constexpr std::array<std::array<float, 4>, 10> kPalette{{{0.85f, 0.15f, 0.15f, 1},
                                                         {0.15f, 0.65f, 0.20f, 1},
                                                         {0.15f, 0.35f, 0.85f, 1},
                                                         {0.95f, 0.80f, 0.10f, 1},
                                                         {0.95f, 0.50f, 0.10f, 1},
                                                         {0.60f, 0.25f, 0.75f, 1},
                                                         {0.10f, 0.75f, 0.80f, 1},
                                                         {0.90f, 0.40f, 0.65f, 1},
                                                         {0.55f, 0.35f, 0.20f, 1},
                                                         {0.95f, 0.95f, 0.95f, 1}}};

constexpr double kObjectWidth = 0.05;

Object NewObject(Rng& rng, const Table& table) {
  Object o;
  o.shape = rng.Chance(0.5) ? ObjectShape::kBox : ObjectShape::kCylinder;
  o.size = Eigen::Vector3d(kObjectWidth, kObjectWidth, std::round(rng.Uniform(0.06, 0.12) * 1000) / 1000);
  o.rgba = kPalette[static_cast<size_t>(rng.Int(0, static_cast<int>(kPalette.size()) - 1))];
  o.table = table.name;
  return o;
}

// Sets pose and footprint of a standing (or lying) object centred at xy with yaw.
Placed Pose(Object o, const Table& table, const Eigen::Vector2d& xy, double yaw, bool lying) {
  Placed p;
  const double w = o.size.x(), h = o.size.z();
  if (lying) {
    o.rpy = Eigen::Vector3d(kPi / 2, 0, yaw);
    o.position = Eigen::Vector3d(xy.x(), xy.y(), table.height + w / 2);
    p.footprint = Footprint{xy, Eigen::Vector2d(w / 2, h / 2), yaw};
  } else {
    o.rpy = Eigen::Vector3d(0, 0, yaw);
    o.position = Eigen::Vector3d(xy.x(), xy.y(), table.height + h / 2);
    p.footprint = Footprint{xy, Eigen::Vector2d(w / 2, w / 2), yaw};
  }
  p.standing = !lying;
  p.object = std::move(o);
  return p;
}

bool Free(const Footprint& f, const std::vector<Placed>& placed, double margin, int skip = -1) {
  for (size_t i = 0; i < placed.size(); ++i) {
    if (static_cast<int>(i) != skip && Overlap(f, placed[i].footprint, margin)) return false;
  }
  return true;
}

std::vector<Placed> EasyObjects(Rng& rng, const Table& table, int count) {
  for (int attempt = 0; attempt < 200; ++attempt) {
    std::vector<Placed> placed;
    for (int i = 0; i < count; ++i) {
      for (int tries = 0; tries < 500; ++tries) {
        const double r = std::sqrt(rng.Uniform(0, 1)) * (table.radius - 0.07);
        const double a = rng.Uniform(-kPi, kPi);
        Placed p = Pose(NewObject(rng, table), table, table.center + r * Eigen::Vector2d(std::cos(a), std::sin(a)),
                        rng.Uniform(-kPi, kPi), false);
        if (InsideDisc(p.footprint, table.center, table.radius - 0.05) && Free(p.footprint, placed, 0.08)) {
          placed.push_back(std::move(p));
          break;
        }
      }
    }
    if (static_cast<int>(placed.size()) == count) return placed;
  }
  return {};
}

// A standing object leaning against `support`, tilted by theta towards it.
bool Lean(Rng& rng, const Table& table, const Placed& support, int support_index, std::vector<Placed>* placed) {
  constexpr double kGap = 0.003;
  const Object& a = support.object;
  for (int tries = 0; tries < 300; ++tries) {
    Object o = NewObject(rng, table);
    o.shape = ObjectShape::kBox;  // a leaning cylinder's rim creeps on the table in MuJoCo
    const double theta = rng.Uniform(30.0, 40.0) * kPi / 180;
    const double w = o.size.x(), h = o.size.z();
    // Leans onto the support only if its centre of mass is past the pivot: tan(theta) > w/h.
    if (std::tan(theta) < 1.2 * w / h || h * std::cos(theta) > a.size.z() - 0.01) continue;
    const double beta = a.shape == ObjectShape::kBox ? support.footprint.angle + kPi / 2 * rng.Int(0, 3)
                                                     : rng.Uniform(-kPi, kPi);
    const Eigen::Vector2d out(std::cos(beta), std::sin(beta));
    const Eigen::Vector2d face = support.footprint.center + (a.size.x() / 2) * out;
    const Eigen::Vector2d pivot = face + (kGap + h * std::sin(theta)) * out;
    const Eigen::Vector2d center = pivot + (w / 2 * std::cos(theta) - h / 2 * std::sin(theta)) * out;
    const double reach = h * std::sin(theta) + w * std::cos(theta);
    Placed p;
    p.footprint = Footprint{face + (kGap + reach / 2) * out, Eigen::Vector2d(reach / 2, w / 2), beta};
    if (!InsideDisc(p.footprint, table.center, table.radius - 0.04) || !Free(p.footprint, *placed, 0.002, support_index)) {
      continue;
    }
    o.rpy = Eigen::Vector3d(0, theta, std::remainder(beta + kPi, 2 * kPi));
    o.position = Eigen::Vector3d(center.x(), center.y(),
                                 table.height + w / 2 * std::sin(theta) + h / 2 * std::cos(theta));
    p.object = std::move(o);
    p.standing = false;
    placed->push_back(std::move(p));
    return true;
  }
  return false;
}

std::vector<Placed> HardObjects(Rng& rng, const Table& table, int count) {
  constexpr double kGap = 0.002;
  for (int attempt = 0; attempt < 200; ++attempt) {
    const int lying = count >= 3 ? rng.Int(1, 2) : 0;
    const bool lean = count >= 3 && rng.Chance(0.6);
    const int packed = count - (lean ? 1 : 0);
    std::vector<bool> is_lying(static_cast<size_t>(packed), false);
    for (int k = 0; k < lying; ++k) is_lying[static_cast<size_t>(rng.Int(1, packed - 1))] = true;

    std::vector<Placed> placed;
    const double r0 = rng.Uniform(0, 0.08), a0 = rng.Uniform(-kPi, kPi);
    placed.push_back(Pose(NewObject(rng, table), table, table.center + r0 * Eigen::Vector2d(std::cos(a0), std::sin(a0)),
                          rng.Uniform(-kPi, kPi), false));
    bool ok = true;
    for (int i = 1; i < packed && ok; ++i) {
      ok = false;
      for (int tries = 0; tries < 300 && !ok; ++tries) {
        const Placed& anchor = placed[static_cast<size_t>(rng.Int(0, static_cast<int>(placed.size()) - 1))];
        const double dir = rng.Uniform(-kPi, kPi);
        const Eigen::Vector2d u(std::cos(dir), std::sin(dir));
        const Object o = NewObject(rng, table);
        const double yaw = rng.Uniform(-kPi, kPi);
        // Slide out from the anchor until it no longer overlaps anything: touching, or nearly.
        for (double s = 0.0; s < 0.2; s += 0.002) {
          Placed p = Pose(o, table, anchor.footprint.center + s * u, yaw, is_lying[static_cast<size_t>(i)]);
          if (!Free(p.footprint, placed, kGap)) continue;
          if (InsideDisc(p.footprint, table.center, table.radius - 0.04)) {
            placed.push_back(std::move(p));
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
        if (placed[i].standing && (best < 0 || placed[i].object.size.z() > placed[static_cast<size_t>(best)].object.size.z())) {
          best = static_cast<int>(i);
        }
      }
      if (best < 0 || !Lean(rng, table, placed[static_cast<size_t>(best)], best, &placed)) continue;
    }
    return placed;
  }
  return {};
}

}  // namespace

double DistanceToWall(const Wall& w, const Eigen::Vector2d& p) {
  const Eigen::Vector2d d = w.end - w.start;
  const double len = d.norm();
  if (len <= 0) return (p - w.start).norm();
  const Eigen::Vector2d ux = d / len, uy(-ux.y(), ux.x());
  const Eigen::Vector2d q = p - w.start;
  const double along = q.dot(ux), across = q.dot(uy);
  const double dx = std::max({0.0, -along, along - len});
  const double dy = std::max(0.0, std::abs(across) - w.thickness / 2);
  return std::hypot(dx, dy);
}

Scenario GenerateHouse(uint32_t seed, const GeneratorOptions& options) {
  Rng rng(seed);
  GeneratorOptions o = options;
  o.width = std::clamp(o.width, 8.0, 60.0);
  o.depth = std::clamp(o.depth, 8.0, 60.0);
  o.wall_thickness = std::clamp(o.wall_thickness, 0.02, 0.5);
  o.door_width_min = std::max(o.door_width_min, 0.9);
  o.door_width_max = std::max(o.door_width_max, o.door_width_min);
  o.objects_per_table = std::clamp(o.objects_per_table, 0, 20);

  Scenario s;
  s.name = "house_" + std::to_string(seed);
  s.localization = o.localization;
  s.noise = o.noise;
  s.noise.seed = seed;

  const bool swap = rng.Chance(0.5);
  const double mirror_u = rng.Chance(0.5) ? -1.0 : 1.0, mirror_v = rng.Chance(0.5) ? -1.0 : 1.0;
  const double U = swap ? o.depth : o.width, V = swap ? o.width : o.depth;
  const auto to_world = [&](const Eigen::Vector2d& c) {
    const Eigen::Vector2d m(mirror_u * c.x(), mirror_v * c.y());
    return swap ? Eigen::Vector2d(m.y(), m.x()) : m;
  };

  Layout layout = BuildLayout(o, rng, U, V);
  for (Wall w : layout.walls) {
    w.start = to_world(w.start);
    w.end = to_world(w.end);
    s.walls.push_back(w);
  }
  const auto clear_of_walls = [&](const Eigen::Vector2d& p, double clearance) {
    for (const Wall& w : s.walls) {
      if (DistanceToWall(w, p) < clearance) return false;
    }
    return true;
  };

  // Tables: in distinct rooms where they fit, in a random order of kinds.
  const Table defaults;
  const double keep = defaults.radius + o.table_clearance + o.wall_thickness / 2 + 0.02;
  std::vector<size_t> candidates;
  for (size_t i = 1; i < layout.rooms.size(); ++i) {
    const Rect& r = layout.rooms[i];
    if (r.width() > 2 * keep + 0.05 && r.height() > 2 * keep + 0.05) candidates.push_back(i);
  }
  for (size_t i = candidates.size(); i > 1; --i) {
    std::swap(candidates[i - 1], candidates[static_cast<size_t>(rng.Int(0, static_cast<int>(i) - 1))]);
  }
  std::array<TableKind, 3> kinds{TableKind::kEmpty, TableKind::kEasy, TableKind::kHard};
  for (size_t i = 2; i > 0; --i) std::swap(kinds[i], kinds[static_cast<size_t>(rng.Int(0, static_cast<int>(i)))]);
  for (int k = 0; k < 3; ++k) {
    Table t;
    t.name = "table_" + std::to_string(k + 1);
    t.kind = kinds[static_cast<size_t>(k)];
    bool placed = false;
    for (int tries = 0; tries < 2000 && !placed; ++tries) {
      // Prefer a room of its own; fall back to sharing a large room.
      const size_t room = candidates.empty() ? 0
                          : (tries < 1000 && static_cast<size_t>(k) < candidates.size())
                              ? candidates[static_cast<size_t>(k)]
                              : candidates[static_cast<size_t>(rng.Int(0, static_cast<int>(candidates.size()) - 1))];
      const Rect& r = layout.rooms[room];
      const Eigen::Vector2d c(rng.Uniform(r.u0 + keep, std::max(r.u0 + keep, r.u1 - keep)),
                              rng.Uniform(r.v0 + keep, std::max(r.v0 + keep, r.v1 - keep)));
      t.center = to_world(c);
      bool ok = clear_of_walls(t.center, t.radius + o.table_clearance);
      for (const Table& other : s.tables) {
        ok = ok && (other.center - t.center).norm() > t.radius + other.radius + 2 * o.table_clearance;
      }
      placed = ok;
    }
    s.tables.push_back(t);
  }

  // Objects.
  int serial = 0;
  for (const Table& t : s.tables) {
    std::vector<Placed> placed;
    if (t.kind == TableKind::kEasy) placed = EasyObjects(rng, t, o.objects_per_table);
    if (t.kind == TableKind::kHard) placed = HardObjects(rng, t, o.objects_per_table);
    for (Placed& p : placed) {
      p.object.name = "object_" + std::to_string(++serial);
      s.objects.push_back(std::move(p.object));
    }
  }

  // Robot start: anywhere in the house (the corridor included), clear of walls and tables.
  for (int tries = 0; tries < 5000; ++tries) {
    const Rect& r = layout.rooms[static_cast<size_t>(rng.Int(0, static_cast<int>(layout.rooms.size()) - 1))];
    const double m = o.start_clearance + o.wall_thickness / 2;
    if (r.width() <= 2 * m || r.height() <= 2 * m) continue;
    const Eigen::Vector2d p = to_world(Eigen::Vector2d(rng.Uniform(r.u0 + m, r.u1 - m), rng.Uniform(r.v0 + m, r.v1 - m)));
    bool ok = clear_of_walls(p, o.start_clearance);
    for (const Table& t : s.tables) ok = ok && (p - t.center).norm() > t.radius + 1.0;
    if (ok) {
      s.robot_start = Eigen::Vector3d(p.x(), p.y(), rng.Uniform(-kPi, kPi));
      break;
    }
  }
  return s;
}

}  // namespace youbot::sim
