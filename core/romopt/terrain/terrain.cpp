#include "romopt/terrain/terrain.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "romopt/common/error.h"

namespace romopt::terrain {

namespace {
constexpr double kInside = 1e-9;  // m: a point this close to a region counts as in it

double cross2(const Eigen::Vector2d& a, const Eigen::Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); }

double signed_area(const std::vector<Eigen::Vector2d>& p) {
  double a = 0;
  for (size_t i = 0; i < p.size(); ++i) a += cross2(p[i], p[(i + 1) % p.size()]);
  return 0.5 * a;
}

double segment_distance(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& p) {
  const Eigen::Vector2d d = b - a;
  const double l2 = d.squaredNorm();
  const double s = l2 > 0 ? std::clamp((p - a).dot(d) / l2, 0.0, 1.0) : 0.0;
  return (a + s * d - p).norm();
}

/// Do the interiors of two convex counter-clockwise polygons overlap by more than `tol` along
/// every separating-axis candidate (edge normals of both)?
bool overlap(const std::vector<Eigen::Vector2d>& a, const std::vector<Eigen::Vector2d>& b, double tol) {
  for (const auto* P : {&a, &b}) {
    for (size_t i = 0; i < P->size(); ++i) {
      const Eigen::Vector2d e = (*P)[(i + 1) % P->size()] - (*P)[i];
      const Eigen::Vector2d n = Eigen::Vector2d(e.y(), -e.x()).normalized();  // outward for CCW
      double amin = 1e300, amax = -1e300, bmin = 1e300, bmax = -1e300;
      for (const auto& v : a) amin = std::min(amin, n.dot(v)), amax = std::max(amax, n.dot(v));
      for (const auto& v : b) bmin = std::min(bmin, n.dot(v)), bmax = std::max(bmax, n.dot(v));
      if (amax <= bmin + tol || bmax <= amin + tol) return false;
    }
  }
  return true;
}
}  // namespace

double polygon_distance(const std::vector<Eigen::Vector2d>& poly, const Eigen::Vector2d& p) {
  if (poly.empty()) return 0.0;
  bool inside = poly.size() >= 3;
  const double orient = signed_area(poly) >= 0 ? 1.0 : -1.0;
  double d = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < poly.size(); ++i) {
    const auto& a = poly[i];
    const auto& b = poly[(i + 1) % poly.size()];
    if (orient * cross2(b - a, p - a) < 0) inside = false;
    d = std::min(d, segment_distance(a, b, p));
  }
  return inside ? 0.0 : d;
}

double TerrainPlane::height(double x, double y) const {
  // n·(x − p) = 0  →  z = p_z − (n_x (x − p_x) + n_y (y − p_y)) / n_z
  return point.z() - (normal.x() * (x - point.x()) + normal.y() * (y - point.y())) / normal.z();
}

Terrain Terrain::flat(double height) {
  Terrain t;
  t.planes = {TerrainPlane{Eigen::Vector3d(0, 0, height), Eigen::Vector3d::UnitZ(), {}}};
  return t;
}

namespace {
/// Why an incline cannot be built ("" when it can): from_json names the entry, incline() the call.
std::string incline_angle_issue(double angle) {
  if (std::isfinite(angle) && std::abs(angle) < M_PI / 2) return "";
  return "incline angle must be finite with |angle| < pi/2 rad (got " + std::to_string(angle) + ")";
}
}  // namespace

Terrain Terrain::incline(double angle, double heading) {
  if (const std::string why = incline_angle_issue(angle); !why.empty()) throw InputError("terrain", why);
  if (!std::isfinite(heading)) throw InputError("terrain", "the incline's heading must be finite");
  Terrain t;
  const Eigen::Vector3d uphill(std::cos(heading), std::sin(heading), 0.0);
  // normal = (−sin a · uphill) + cos a · z
  t.planes = {TerrainPlane{Eigen::Vector3d::Zero(), -std::sin(angle) * uphill + std::cos(angle) * Eigen::Vector3d::UnitZ(), {}}};
  return t;
}

int Terrain::plane_at(double x, double y) const {
  if (planes.size() <= 1) return 0;
  const Eigen::Vector2d p(x, y);
  int best = 0;
  double best_d = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < planes.size(); ++i) {
    if (planes[i].region.empty()) return static_cast<int>(i);
    const double d = polygon_distance(planes[i].region, p);
    if (d <= kInside) return static_cast<int>(i);
    if (d < best_d) best_d = d, best = static_cast<int>(i);
  }
  return best;
}

double Terrain::height(double x, double y) const { return planes[plane_at(x, y)].height(x, y); }

Eigen::Vector3d Terrain::normal(double x, double y) const { return planes[plane_at(x, y)].normal; }

double Terrain::distance(const Eigen::Vector3d& x) const {
  const TerrainPlane& p = planes[plane_at(x.x(), x.y())];
  return p.normal.dot(x - p.point);
}

bool Terrain::covers(double x, double y) const {
  for (const auto& p : planes)
    if (p.region.empty() || polygon_distance(p.region, Eigen::Vector2d(x, y)) <= kInside) return true;
  return false;
}

void Terrain::validate(const std::string& where) {
  if (planes.empty()) throw InputError(where + "/planes", "needs at least one plane");
  if (!std::isfinite(max_step) || max_step < 0) throw InputError(where + "/max_step", "must be a finite height >= 0 m");
  for (size_t i = 0; i < planes.size(); ++i) {
    auto& p = planes[i];
    const std::string w = where + "/planes/" + std::to_string(i);
    if (!p.point.allFinite()) throw InputError(w + "/point", "must be finite");
    if (!p.normal.allFinite() || p.normal.norm() < 1e-12)
      throw InputError(w + "/normal", "must be a finite nonzero vector");
    p.normal.normalize();
    if (p.normal.z() <= 1e-6)
      throw InputError(w + "/normal", "must point upwards (positive z component): the ground is below the plane");
    if (p.region.empty()) {
      if (planes.size() > 1)
        throw InputError(w + "/region", "a terrain of several planes needs a region (convex polygon [[x, y], ...]) per plane");
      continue;
    }
    if (p.region.size() < 3) throw InputError(w + "/region", "needs at least 3 vertices [[x, y], ...]");
    for (size_t k = 0; k < p.region.size(); ++k)
      if (!p.region[k].allFinite()) throw InputError(w + "/region/" + std::to_string(k), "must be finite");
    const double area = signed_area(p.region);
    if (std::abs(area) < 1e-9) throw InputError(w + "/region", "has zero area");
    if (area < 0) std::reverse(p.region.begin(), p.region.end());
    const size_t n = p.region.size();
    for (size_t k = 0; k < n; ++k) {
      const Eigen::Vector2d e0 = p.region[(k + 1) % n] - p.region[k], e1 = p.region[(k + 2) % n] - p.region[(k + 1) % n];
      if (cross2(e0, e1) < -1e-12 * std::max(1.0, e0.norm() * e1.norm()))
        throw InputError(w + "/region/" + std::to_string((k + 1) % n), "the region must be convex (this vertex is a reflex corner)");
    }
  }
  // overlaps and steps
  for (size_t i = 0; i < planes.size(); ++i) {
    for (size_t j = i + 1; j < planes.size(); ++j) {
      const auto& a = planes[i];
      const auto& b = planes[j];
      if (a.region.empty() || b.region.empty()) continue;
      const std::string w = where + "/planes/" + std::to_string(j) + "/region";
      if (overlap(a.region, b.region, 1e-7))
        throw InputError(w, "overlaps the region of plane " + std::to_string(i) + " (regions may touch, not overlap)");
      auto check = [&](const TerrainPlane& on, const TerrainPlane& other) {
        for (const auto& v : on.region) {
          if (polygon_distance(other.region, v) > 1e-6) continue;
          const double step = std::abs(on.height(v.x(), v.y()) - other.height(v.x(), v.y()));
          if (step > max_step) {
            std::string m = "planes ";
            m += std::to_string(i);
            m += " and ";
            m += std::to_string(j);
            m += " meet at (";
            m += std::to_string(v.x());
            m += ", ";
            m += std::to_string(v.y());
            m += ") with a step of ";
            m += std::to_string(step);
            m += " m, more than max_step ";
            m += std::to_string(max_step);
            m += " m (move the planes or raise \"max_step\" to allow the step)";
            throw InputError(w, m);
          }
        }
      };
      check(a, b);
      check(b, a);
    }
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
std::vector<Eigen::Vector2d> polygon(const nlohmann::json& j, const std::string& where) {
  if (!j.is_array()) throw InputError(where, "expected an array of [x, y] vertices");
  std::vector<Eigen::Vector2d> out;
  for (size_t k = 0; k < j.size(); ++k) {
    const std::string w = where + "/" + std::to_string(k);
    if (!j[k].is_array() || j[k].size() != 2 || !j[k][0].is_number() || !j[k][1].is_number())
      throw InputError(w, "expected [x, y]");
    out.emplace_back(j[k][0].get<double>(), j[k][1].get<double>());
  }
  return out;
}
}  // namespace

Terrain Terrain::from_json(const nlohmann::json& j, const std::string& where) {
  if (!j.is_object()) throw InputError(where, "expected an object: {\"flat\": h}, {\"incline\": a, \"heading\": h} or {\"planes\": [...]}");
  Terrain t;
  if (j.contains("planes")) {
    const auto& ps = j.at("planes");
    if (!ps.is_array()) throw InputError(where + "/planes", "expected an array of {\"point\", \"normal\"[, \"region\"]}");
    for (auto it = j.begin(); it != j.end(); ++it)
      if (it.key() != "planes" && it.key() != "max_step")
        throw InputError(where + "/" + it.key(), "unknown key (known with \"planes\": max_step)");
    if (j.contains("max_step")) {
      if (!j.at("max_step").is_number()) throw InputError(where + "/max_step", "expected a number (m)");
      t.max_step = j.at("max_step").get<double>();
    }
    t.planes.clear();
    for (size_t i = 0; i < ps.size(); ++i) {
      const std::string w = where + "/planes/" + std::to_string(i);
      if (!ps[i].is_object() || !ps[i].contains("point") || !ps[i].contains("normal"))
        throw InputError(w, "expected {\"point\": [x, y, z], \"normal\": [x, y, z]} (and optionally \"region\": [[x, y], ...])");
      TerrainPlane p{vec3(ps[i].at("point"), w + "/point"), vec3(ps[i].at("normal"), w + "/normal"), {}};
      if (ps[i].contains("region")) p.region = polygon(ps[i].at("region"), w + "/region");
      t.planes.push_back(std::move(p));
    }
  } else if (j.contains("incline")) {
    if (!j.at("incline").is_number()) throw InputError(where + "/incline", "expected a number (rad)");
    if (j.contains("heading") && !j.at("heading").is_number()) throw InputError(where + "/heading", "expected a number (rad)");
    const double a = j.at("incline").get<double>(), h = j.value("heading", 0.0);
    if (const std::string why = incline_angle_issue(a); !why.empty()) throw InputError(where + "/incline", why);
    if (!std::isfinite(h)) throw InputError(where + "/heading", "must be finite");
    t = incline(a, h);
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
  for (const auto& p : planes) {
    nlohmann::json o = {{"point", {p.point.x(), p.point.y(), p.point.z()}}, {"normal", {p.normal.x(), p.normal.y(), p.normal.z()}}};
    if (!p.region.empty()) {
      nlohmann::json r = nlohmann::json::array();
      for (const auto& v : p.region) r.push_back({v.x(), v.y()});
      o["region"] = r;
    }
    ps.push_back(std::move(o));
  }
  nlohmann::json out = {{"planes", ps}};
  if (planes.size() > 1) out["max_step"] = max_step;
  return out;
}

}  // namespace romopt::terrain
