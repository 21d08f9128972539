// Objects on a table top from the depth points above it: per-object pose, size, shape and
// posture, and the decomposition of clusters that hold several touching objects.
//
// Known object geometry (DESIGN.md): boxes with a 50 x 50 mm base or cylinders 50 mm in
// diameter, 60..120 mm high. The estimator uses it:
//   * posture from the measured height h (top above the table) and the xy footprint (the
//     minimum-area rectangle of the points, long side L): standing when h is a possible
//     object height, L is about one base and the section does not drift with height;
//     lying when h is about one base; otherwise tilted, with the tilt from the drift or
//     solved from L = (h - b sin a) tan a + b cos a. The drift (section centre of the upper
//     half minus the lower half, per metre) is noisy on slivers and short objects, so it
//     only counts when the model tilted by it explains the points clearly better than the
//     upright model (cost ratio below lean_evidence_ratio).
//   * shape from the cross-section perpendicular to the object's axis (xy for a standing
//     object; the vertical plane across the axis for a lying one): a fixed-size square
//     (centre, yaw) and a fixed-radius circle (centre) are fitted with a truncated
//     (MSAC) cost; points on the object's side walls must lie on the model outline and face
//     the sensor, points on its end cap must lie inside. One or two visible faces fit the
//     square, an arc fits the circle. The lower cost wins; the ratio gives a confidence.
//     Model-based centres are unbiased even when only the near faces are visible.
//   * a cluster that is no single object (footprint too large, or the best model explains
//     too few of its points) is peeled: the highest slice of points is fitted with one
//     object model, the points inside that model's footprint are taken out, and so on.
//   * duplicates: two standing estimates whose model footprints overlap deeper than
//     max_overlap cannot be two real objects (objects stand apart or touch; the model
//     centres err by a few mm), so they are one object fitted twice (a peel that left part
//     of an object behind, or a cluster split by a sparse view). They are merged when one
//     standing object explains the points of both.
#ifndef YOUBOT_SERVER_AUTONOMY_PERCEPTION_OBJECT_ESTIMATOR_H_
#define YOUBOT_SERVER_AUTONOMY_PERCEPTION_OBJECT_ESTIMATOR_H_

#include <optional>
#include <span>
#include <vector>

#include <Eigen/Core>

namespace youbot::autonomy::perception {

enum class ObjectShape { kUnknown, kBox, kCylinder };
enum class ObjectPosture { kStanding, kLying, kTilted };

const char* ToString(ObjectShape shape);
const char* ToString(ObjectPosture posture);

struct ObjectModelOptions {
  double base_size = 0.05;            // m, box side and cylinder diameter
  double min_height = 0.06;           // m, shortest standing object
  double max_height = 0.12;           // m, tallest standing object
  double height_tolerance = 0.007;    // m
  double footprint_tolerance = 0.012; // m on the footprint's long side
  double surface_tolerance = 0.005;   // m, inlier distance of the section fits
  double cap_band = 0.006;            // m; points this close to the top (or axial ends) are cap points
  double bottom_margin = 0.012;       // m above the table top ignored (contact, table noise)
  double min_inlier_fraction = 0.7;   // a single object's best model explains at least this
  double max_standing_tilt = 0.17;    // rad (10 deg); more section drift per height is tilted
  double lean_evidence_ratio = 0.7;   // a drift counts when the tilted model's cost is below
                                      // this fraction of the upright model's
  double slice_depth = 0.015;         // m, top slice used when peeling merged clusters
  double max_overlap = 0.015;         // m; standing footprints overlapping deeper are one object
  int min_points = 8;
  int max_objects_per_cluster = 12;
};

struct ObjectEstimate {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();    // m, map frame, centre of the object's volume
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();  // of its points
  double height = 0.0;      // m, top above the table
  double length = 0.0;      // m, along the object's axis (standing: = height)
  Eigen::Vector2d footprint = Eigen::Vector2d::Zero();  // m, long and short side of the xy rectangle
  double footprint_yaw = 0.0;  // rad, direction of the footprint's long side
  double yaw = 0.0;         // rad; box: face normal in [-pi/4, pi/4); lying: axis in [-pi/2, pi/2)
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();  // object's own axis (unit, z up when standing)
  ObjectShape shape = ObjectShape::kUnknown;
  double shape_confidence = 0.0;  // 0..1
  double box_rms = 0.0;           // m, section fit residuals over the inliers
  double cylinder_rms = 0.0;
  double inlier_fraction = 0.0;   // of the better model
  ObjectPosture posture = ObjectPosture::kStanding;
  double tilt = 0.0;              // rad between the object's axis and vertical
  bool single = true;             // consistent with exactly one object
  bool from_merged = false;       // peeled out of a cluster of touching objects
  int points = 0;
  std::vector<int> indices;       // into the point array given
};

// Estimates one object from its points (a cluster). `views` is empty or holds, for every
// point, the position of the sensor that saw it (map frame); it tells which faces of a
// model can have been visible.
ObjectEstimate EstimateObject(std::span<const Eigen::Vector3d> points, std::span<const int> indices,
                              double table_height, std::span<const Eigen::Vector3d> views,
                              const ObjectModelOptions& options = {});

// Estimates every object of a cluster: one, or several when the cluster is not a single
// object (then each result has from_merged = true).
std::vector<ObjectEstimate> SegmentCluster(std::span<const Eigen::Vector3d> points, std::span<const int> indices,
                                           double table_height, std::span<const Eigen::Vector3d> views,
                                           const ObjectModelOptions& options = {});

// Merges duplicate estimates (see the header comment): pairs of standing estimates whose
// footprints overlap deeper than max_overlap, when the union of their points is one
// standing object. Returns the number of merges.
int MergeDuplicates(std::span<const Eigen::Vector3d> points, double table_height,
                    std::span<const Eigen::Vector3d> views, const ObjectModelOptions& options,
                    std::vector<ObjectEstimate>* objects);

// Smallest xy distance between the outlines of two estimated objects (negative when they
// overlap). Uses the model footprints (square or circle), so it does not depend on which
// faces the sensor saw.
double FootprintGap(const ObjectEstimate& a, const ObjectEstimate& b, const ObjectModelOptions& options = {});

// Tilt (rad) of an object with a known axis length and a square or round base of
// `base_size` whose top stands `top` above the table: solves
// length cos a + base_size sin a = top on the branch where the top still rises with the
// tilt (a <= atan(base_size / length)). 0 when top <= length; the branch's end when top is
// above its highest point. Tells a slightly tilted object of known height from an upright
// one when few faces are seen (its footprint and section drift then look upright).
double TiltFromTopHeight(double length, double top, double base_size);

// What a scan shows of an object set down at a known spot.
struct PlacedObject {
  bool seen = false;      // some estimate lies within the radius of the spot
  bool standing = false;  // upright by its posture and, when its length is known, by its top
  double top = 0.0;       // m, highest top above the table of the estimates there
  double tilt = 0.0;      // rad, from the top and the known length (0 when not known)
};

// The object at `spot` (map xy) among `objects`: every estimate within `radius` is a piece
// of it (a tilted object can be peeled into several). The piece with the most points gives
// its posture; with `length` (its axis length, measured when it was picked standing) the
// highest top gives its tilt (TiltFromTopHeight), and above max_standing_tilt it is not
// standing.
PlacedObject FindPlacedObject(std::span<const ObjectEstimate> objects, const Eigen::Vector2d& spot, double radius,
                              std::optional<double> length, const ObjectModelOptions& options = {});

}  // namespace youbot::autonomy::perception

#endif  // YOUBOT_SERVER_AUTONOMY_PERCEPTION_OBJECT_ESTIMATOR_H_
