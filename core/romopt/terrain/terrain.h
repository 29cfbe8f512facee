#pragma once
// The ground a simulator loads: one plane (flat or inclined), or a course of planar tiles.
//
// A plane is { point p, unit normal n }: the ground surface is n·(x − p) = 0, solid below (the side
// opposite n). Terrain::incline(angle, heading) rises along the horizontal direction `heading`
// (radians from the world x axis) with slope `angle` and passes through the origin.
//
// A course: several planes, each holding over its `region`, a convex polygon in the xy plane
// (counter-clockwise vertices; clockwise ones are reversed by validate()). Regions must not
// overlap; where two regions touch (a vertex of one on the other's boundary) the two planes' heights
// there must agree within `max_step` (m) — a kink is fine, a step only when allowed by a larger
// `max_step`. A single plane may have no region (it holds everywhere, the old form). Outside every
// region the nearest region's plane is used (its extension: a simulator has no ground there).
#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace romopt::terrain {

struct TerrainPlane {
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  ///< unit, pointing out of the ground (n_z > 0)
  /// Convex polygon in xy over which this plane holds (counter-clockwise after validate()); empty:
  /// everywhere (only for a terrain of one plane).
  std::vector<Eigen::Vector2d> region;

  /// z of the plane above (x, y).
  double height(double x, double y) const;
};

struct Terrain {
  /// The planes (tiles of a course), in order along the course.
  std::vector<TerrainPlane> planes{TerrainPlane{}};
  /// Largest height difference allowed where two regions touch, m.
  double max_step = 0.005;

  /// z = height everywhere.
  static Terrain flat(double height = 0.0);
  /// Through the origin, rising with slope `angle` (rad, |angle| < π/2) along the horizontal
  /// direction at `heading` rad from the world x axis: z = tan(angle)·(x cos h + y sin h).
  static Terrain incline(double angle, double heading = 0.0);

  /// Index of the plane under (x, y): the first whose region contains it (within 1e-9 m), else the
  /// nearest region's.
  int plane_at(double x, double y) const;
  /// Ground height below (x, y) and the surface normal there (of the plane under the point).
  double height(double x, double y) const;
  Eigen::Vector3d normal(double x, double y) const;
  /// Signed distance of a world point above the ground (along the normal of the plane under it).
  double distance(const Eigen::Vector3d& p) const;
  /// True when (x, y) lies in a region (or the terrain is a single plane without one).
  bool covers(double x, double y) const;

  /// InputError (naming `where`) unless every plane has a finite point and a finite normal of
  /// nonzero length pointing upwards (n_z > 0); with more than one plane every plane needs a
  /// region: ≥ 3 finite vertices, convex, nonzero area, no two regions overlapping, heights
  /// agreeing within max_step where regions touch. Normals are normalized and regions turned
  /// counter-clockwise in place.
  void validate(const std::string& where = "terrain");

  /// JSON: {"planes": [{"point": [x, y, z], "normal": [x, y, z], "region": [[x, y], ...]}],
  /// "max_step": m} (region and max_step optional) or {"incline": a, "heading": h} or
  /// {"flat": height}.
  static Terrain from_json(const nlohmann::json& j, const std::string& where = "terrain");
  nlohmann::json to_json() const;
};

/// Distance from (x, y) to a convex polygon (0 inside).
double polygon_distance(const std::vector<Eigen::Vector2d>& poly, const Eigen::Vector2d& p);

}  // namespace romopt::terrain
