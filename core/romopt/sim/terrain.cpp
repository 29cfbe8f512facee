#include "romopt/sim/terrain.h"

#include <cmath>

#include "romopt/common/error.h"

namespace romopt::sim {

Terrain Terrain::flat(double height) {
  Terrain t;
  t.planes = {TerrainPlane{Eigen::Vector3d(0, 0, height), Eigen::Vector3d::UnitZ()}};
  return t;
}

Terrain Terrain::incline(double angle, double heading) {
  if (!std::isfinite(angle) || !std::isfinite(heading) || std::abs(angle) >= M_PI / 2)
    throw InputError("terrain", "incline angle must be finite with |angle| < pi/2 and the heading finite (got angle " +
                                    std::to_string(angle) + ", heading " + std::to_string(heading) + ")");
  Terrain t;
  const Eigen::Vector3d uphill(std::cos(heading), std::sin(heading), 0.0);
  // normal = (−sin a · uphill) + cos a · z
  t.planes = {TerrainPlane{Eigen::Vector3d::Zero(), -std::sin(angle) * uphill + std::cos(angle) * Eigen::Vector3d::UnitZ()}};
  return t;
}

double Terrain::height(double x, double y) const {
  const TerrainPlane& p = planes.front();
  // n·(x − p) = 0  →  z = p_z − (n_x (x − p_x) + n_y (y − p_y)) / n_z
  return p.point.z() - (p.normal.x() * (x - p.point.x()) + p.normal.y() * (y - p.point.y())) / p.normal.z();
}

Eigen::Vector3d Terrain::normal(double, double) const { return planes.front().normal; }

double Terrain::distance(const Eigen::Vector3d& x) const {
  const TerrainPlane& p = planes.front();
  return p.normal.dot(x - p.point);
}

void Terrain::validate(const std::string& where) {
  if (planes.size() != 1)
    throw InputError(where, "exactly one terrain plane is supported for now (got " + std::to_string(planes.size()) +
                                "); sequences of planes are a later extension");
  for (size_t i = 0; i < planes.size(); ++i) {
    auto& p = planes[i];
    const std::string w = where + "/planes/" + std::to_string(i);
    if (!p.point.allFinite()) throw InputError(w + "/point", "must be finite");
    if (!p.normal.allFinite() || p.normal.norm() < 1e-12)
      throw InputError(w + "/normal", "must be a finite nonzero vector");
    p.normal.normalize();
    if (p.normal.z() <= 1e-6)
      throw InputError(w + "/normal", "must point upwards (positive z component): the ground is below the plane");
  }
}

namespace {
Eigen::Vector3d vec3(const nlohmann::json& j, const std::string& where) {
  if (!j.is_array() || j.size() != 3) throw InputError(where, "expected an array of 3 numbers");
  Eigen::Vector3d v;
  for (int k = 0; k < 3; ++k) {
    if (!j[k].is_number()) throw InputError(where + "/" + std::to_string(k), "expected a number");
    v[k] = j[k].get<double>();
  }
  return v;
}
}  // namespace

Terrain Terrain::from_json(const nlohmann::json& j, const std::string& where) {
  if (!j.is_object()) throw InputError(where, "expected an object: {\"flat\": h}, {\"incline\": a, \"heading\": h} or {\"planes\": [...]}");
  Terrain t;
  if (j.contains("planes")) {
    const auto& ps = j.at("planes");
    if (!ps.is_array()) throw InputError(where + "/planes", "expected an array of {\"point\", \"normal\"}");
    t.planes.clear();
    for (size_t i = 0; i < ps.size(); ++i) {
      const std::string w = where + "/planes/" + std::to_string(i);
      if (!ps[i].is_object() || !ps[i].contains("point") || !ps[i].contains("normal"))
        throw InputError(w, "expected {\"point\": [x, y, z], \"normal\": [x, y, z]}");
      t.planes.push_back({vec3(ps[i].at("point"), w + "/point"), vec3(ps[i].at("normal"), w + "/normal")});
    }
  } else if (j.contains("incline")) {
    if (!j.at("incline").is_number()) throw InputError(where + "/incline", "expected a number (rad)");
    const double h = j.value("heading", 0.0);
    t = incline(j.at("incline").get<double>(), h);
  } else if (j.contains("flat")) {
    if (!j.at("flat").is_number()) throw InputError(where + "/flat", "expected a number (height, m)");
    t = flat(j.at("flat").get<double>());
  } else {
    throw InputError(where, "expected one of the keys \"flat\", \"incline\" or \"planes\"");
  }
  t.validate(where);
  return t;
}

nlohmann::json Terrain::to_json() const {
  nlohmann::json ps = nlohmann::json::array();
  for (const auto& p : planes)
    ps.push_back({{"point", {p.point.x(), p.point.y(), p.point.z()}}, {"normal", {p.normal.x(), p.normal.y(), p.normal.z()}}});
  return {{"planes", ps}};
}

}  // namespace romopt::sim
