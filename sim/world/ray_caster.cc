#include "sim/world/ray_caster.h"

#include <algorithm>
#include <cmath>

namespace youbot::sim {

RayCaster::RayCaster(const mjModel* model, const std::array<mjtByte, mjNGROUP>& groups) : model_(model) {
  for (int g = 0; g < model->ngeom; ++g) {
    const int group = model->geom_group[g];
    if (group < 0 || group >= mjNGROUP || !groups[static_cast<size_t>(group)]) continue;
    if (model->geom_rgba[4 * g + 3] == 0.0f) continue;  // mj_ray skips invisible geoms too
    (model->geom_type[g] == mjGEOM_PLANE ? planes_ : geoms_).push_back(g);
  }
  candidates_.reserve(geoms_.size());
}

double RayCaster::RayGeom(const mjData* data, int g, const mjtNum origin[3], const mjtNum dir[3]) const {
  switch (model_->geom_type[g]) {
    case mjGEOM_MESH:
      return mj_rayMesh(model_, data, g, origin, dir);
    case mjGEOM_HFIELD:
      return mj_rayHfield(model_, data, g, origin, dir);
    default:
      return mju_rayGeom(data->geom_xpos + 3 * g, data->geom_xmat + 9 * g, model_->geom_size + 3 * g,
                         origin, dir, model_->geom_type[g]);
  }
}

void RayCaster::Cast(const mjData* data, const Eigen::Vector3d& origin,
                     const std::vector<Eigen::Vector3d>& directions, double max_range,
                     std::vector<double>* distances, std::vector<int>* hit_geoms) {
  candidates_.clear();
  for (int g : geoms_) {
    const Eigen::Vector3d center(data->geom_xpos[3 * g], data->geom_xpos[3 * g + 1], data->geom_xpos[3 * g + 2]);
    const double r = model_->geom_rbound[g];
    const Eigen::Vector3d to = center - origin;
    const double dist = to.norm();
    if (dist - r > max_range) continue;
    if (dist <= r || dist <= 1e-12) {
      candidates_.push_back({g, Eigen::Vector3d::UnitX(), -2.0, 0.0});
    } else {
      candidates_.push_back({g, to / dist, std::sqrt(dist * dist - r * r) / dist - 1e-9, dist - r});
    }
  }
  std::sort(candidates_.begin(), candidates_.end(),
            [](const Candidate& a, const Candidate& b) { return a.near < b.near; });

  const size_t n = directions.size();
  distances->assign(n, max_range);
  if (hit_geoms) hit_geoms->assign(n, -1);
  const mjtNum pnt[3] = {origin.x(), origin.y(), origin.z()};
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d& d = directions[i];
    const mjtNum vec[3] = {d.x(), d.y(), d.z()};
    double best = max_range;
    int best_geom = -1;
    for (int g : planes_) {
      const double x = RayGeom(data, g, pnt, vec);
      if (x >= 0 && x < best) {
        best = x;
        best_geom = g;
      }
    }
    for (const Candidate& c : candidates_) {
      if (c.near >= best) break;  // sorted: no later geom can be nearer
      if (d.dot(c.axis) < c.cos_limit) continue;
      const double x = RayGeom(data, c.geom, pnt, vec);
      if (x >= 0 && x < best) {
        best = x;
        best_geom = c.geom;
      }
    }
    (*distances)[i] = best;
    if (hit_geoms) (*hit_geoms)[i] = best_geom;
  }
}

}  // namespace youbot::sim
