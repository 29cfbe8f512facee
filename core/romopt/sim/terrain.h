#pragma once
// The ground a simulator loads: for now one plane (flat or inclined); the type is a list so that a
// sequence of planes along the walking direction can come later without changing the interface.
//
// A plane is { point p, unit normal n }: the ground surface is n·(x − p) = 0, solid below (the side
// opposite n). Terrain::incline(angle, heading) rises along the horizontal direction `heading`
// (radians from the world x axis) with slope `angle` and passes through the origin.
#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace romopt::sim {

struct TerrainPlane {
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  ///< unit, pointing out of the ground (n_z > 0)
};

struct Terrain {
  /// The planes, in order along the walking direction. Simulators of this version accept exactly
  /// one (a later version: each plane holds from where the previous one ends).
  std::vector<TerrainPlane> planes{TerrainPlane{}};

  /// z = height everywhere.
  static Terrain flat(double height = 0.0);
  /// Through the origin, rising with slope `angle` (rad, |angle| < π/2) along the horizontal
  /// direction at `heading` rad from the world x axis: z = tan(angle)·(x cos h + y sin h).
  static Terrain incline(double angle, double heading = 0.0);

  /// Ground height below (x, y) and the surface normal there (the first plane's, for now).
  double height(double x, double y) const;
  Eigen::Vector3d normal(double x, double y) const;
  /// Signed distance of a world point above the ground (along the normal).
  double distance(const Eigen::Vector3d& p) const;

  /// InputError (naming `where`) unless there is one plane with a finite point and a finite
  /// normal of nonzero length pointing upwards (n_z > 0). Normals are normalized in place.
  void validate(const std::string& where = "terrain");

  /// JSON: {"planes": [{"point": [x, y, z], "normal": [x, y, z]}]} or {"incline": a, "heading": h}
  /// or {"flat": height}.
  static Terrain from_json(const nlohmann::json& j, const std::string& where = "terrain");
  nlohmann::json to_json() const;
};

}  // namespace romopt::sim
