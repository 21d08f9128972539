// RayCaster: batches of rays against the world's geoms (everything but the robot), fast.
//
// Same answers as mj_ray with a geomgroup mask, but each batch first keeps only the geoms
// whose bounding sphere lies within range, sorts them by nearest possible hit, and tests a
// ray against a geom only when the ray passes through that geom's bounding sphere.
// Uses the geom poses in mjData as they are (call mj_kinematics first if they are stale).
#ifndef YOUBOT_SIM_WORLD_RAY_CASTER_H_
#define YOUBOT_SIM_WORLD_RAY_CASTER_H_

#include <array>
#include <vector>

#include <Eigen/Core>
#include <mujoco/mujoco.h>

namespace youbot::sim {

class RayCaster {
 public:
  // Rays see geoms whose group is enabled in `groups` (mjNGROUP flags) and that are not
  // fully transparent, as mj_ray does.
  RayCaster(const mjModel* model, const std::array<mjtByte, mjNGROUP>& groups);

  // Casts rays from `origin` along unit `directions`. distances[i] is the distance to the
  // first hit, or max_range when nothing is hit within max_range; geoms[i] is the geom hit
  // or -1. Both outputs are resized to directions.size().
  void Cast(const mjData* data, const Eigen::Vector3d& origin,
            const std::vector<Eigen::Vector3d>& directions, double max_range,
            std::vector<double>* distances, std::vector<int>* geoms = nullptr);

 private:
  struct Candidate {
    int geom;
    Eigen::Vector3d axis;  // unit vector from the origin to the bounding sphere's centre
    double cos_limit;      // rays with dot(dir, axis) below this miss the sphere
    double near;           // lower bound on any hit distance
  };
  double RayGeom(const mjData* data, int geom, const mjtNum origin[3], const mjtNum dir[3]) const;

  const mjModel* model_;
  std::vector<int> geoms_;     // geoms that rays may see, planes excluded
  std::vector<int> planes_;    // plane geoms (unbounded)
  std::vector<Candidate> candidates_;
};

}  // namespace youbot::sim

#endif  // YOUBOT_SIM_WORLD_RAY_CASTER_H_
