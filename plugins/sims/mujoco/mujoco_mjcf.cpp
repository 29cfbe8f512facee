#include "mujoco_mjcf.h"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <cmath>
#include <iomanip>
#include <sstream>

#include "romopt/common/error.h"

namespace romopt::sim::mujoco_internal {

using multibody::BaseType;
using multibody::JointType;
using terrain::Terrain;
using terrain::TerrainPlane;

namespace {

constexpr double kMinInertia = 1e-9;  // kg·m²

struct Xml {
  std::ostringstream s;
  Xml() { s << std::setprecision(17); }
};

std::string vec(const Eigen::Vector3d& v) {
  std::ostringstream s;
  s << std::setprecision(17) << v.x() << ' ' << v.y() << ' ' << v.z();
  return s.str();
}
std::string quat(const Eigen::Matrix3d& R) {
  const Eigen::Quaterniond q(R);
  std::ostringstream s;
  s << std::setprecision(17) << q.w() << ' ' << q.x() << ' ' << q.y() << ' ' << q.z();
  return s.str();
}
std::string list(const std::vector<double>& v) {
  std::ostringstream s;
  s << std::setprecision(17);
  for (size_t i = 0; i < v.size(); ++i) s << (i ? " " : "") << v[i];
  return s.str();
}

bool is_course(const Terrain& terrain) { return terrain.planes.size() > 1 || !terrain.planes.front().region.empty(); }

/// A course's tiles as mesh assets: per tile a convex prism, its top face the tile's polygon on its
/// plane lowered by the contact-sphere radius (a sphere touches it when its centre, the contact
/// point, is on the terrain), 1 m thick below (as the bullet plugin's hulls). MuJoCo collides
/// meshes as their convex hulls, which these prisms are.
void add_ground_assets(std::ostream& x, const Terrain& terrain, const MujocoOptions& o) {
  if (!is_course(terrain)) return;
  constexpr double kThickness = 1.0;
  x << "  <asset>\n";
  for (size_t i = 0; i < terrain.planes.size(); ++i) {
    const TerrainPlane& p = terrain.planes[i];
    const double lower = o.contact_radius / p.normal.normalized().z();  // vertical offset of the face
    std::vector<double> v;
    for (const auto& c : p.region) {
      const double z = p.height(c.x(), c.y()) - lower;
      v.insert(v.end(), {c.x(), c.y(), z, c.x(), c.y(), z - kThickness});
    }
    x << "    <mesh name=\"tile" << i << "\" vertex=\"" << list(v) << "\"/>\n";
  }
  x << "  </asset>\n";
}

/// The ground: one plane geom for a terrain of one plane, lowered by the contact radius; a course
/// is one mesh geom per tile (add_ground_assets).
void add_ground(std::ostream& x, const Terrain& terrain, const MujocoOptions& o) {
  std::ostringstream c;
  c << std::setprecision(17) << "contype=\"0\" conaffinity=\"2\" condim=\"3\" friction=\"" << o.friction
    << " 0 0\" solref=\"" << list(o.contact_solref) << "\" solimp=\"" << list(o.contact_solimp) << "\"";
  const std::string contact = c.str();
  if (is_course(terrain)) {
    for (size_t i = 0; i < terrain.planes.size(); ++i)
      x << "    <geom name=\"ground" << i << "\" type=\"mesh\" mesh=\"tile" << i << "\" " << contact << "/>\n";
    return;
  }
  const TerrainPlane& p = terrain.planes.front();
  const Eigen::Vector3d n = p.normal.normalized();
  const Eigen::Matrix3d R = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), n).toRotationMatrix();
  x << "    <geom name=\"ground0\" type=\"plane\" size=\"0 0 1\" pos=\"" << vec(p.point - o.contact_radius * n)
    << "\" quat=\"" << quat(R) << "\" " << contact << "/>\n";
}

/// What the writers below read, and where their errors point.
struct Source {
  const robot::RobotSpec& spec;
  const multibody::Model& model;
  const MujocoOptions& o;
  const std::string w;
  const bool planar;
  const int first;  ///< the first body written: a planar base's virtual sliders become its joints
};

// planar base: bodies 0 (x) and 1 (z) are romopt's massless virtual sliders; they become joints of
// the base body (2)
void check_planar_base(const Source& src) {
  const multibody::Model& model = src.model;
  if (model.nbodies() < 3 || model.bodies[0].mass != 0.0 || model.bodies[1].mass != 0.0)
    throw InputError(src.w, "robot '" + src.spec.name + "': unexpected planar base layout");
  for (int b = 0; b < 3; ++b)
    if (model.bodies[b].p_parent.norm() != 0.0 || !model.bodies[b].R_parent.isIdentity(0.0))
      throw InputError(src.w, "robot '" + src.spec.name + "': the planar base's virtual bodies must have identity placements");
}

Eigen::Vector3d body_point(const Source& src, const std::string& frame, const Eigen::Vector3d& p,
                           const std::string& what, int& body) {
  const auto& f = src.model.frames[src.model.frameId(frame, src.spec.spec_file)];
  body = f.body;
  if (body < 0) throw InputError(src.w, what + " is on a link welded to the world (not supported)");
  if (body < src.first) throw InputError(src.w, what + " is on a virtual planar-base body");
  return Eigen::Vector3d(f.p + f.R * p);
}

/// Per body: its contact geoms and loop-closure sites; names starts over with theirs.
std::vector<std::string> body_extras(const Source& src, MjcfNames& names) {
  const robot::RobotSpec& spec = src.spec;
  const MujocoOptions& o = src.o;
  std::vector<std::string> extras(src.model.nbodies());
  const auto points = spec.contact_points();
  names = {};
  for (size_t i = 0; i < points.size(); ++i) {
    int body = -1;
    const Eigen::Vector3d p = body_point(src, points[i].frame, points[i].point, "contact point '" + points[i].name + "'", body);
    const std::string name = "contact" + std::to_string(i);
    names.contact_geoms.push_back(name);
    std::ostringstream g;
    g << std::setprecision(17) << "<geom name=\"" << name << "\" type=\"sphere\" size=\"" << o.contact_radius
      << "\" pos=\"" << vec(p) << "\" contype=\"2\" conaffinity=\"0\" condim=\"3\" friction=\"" << o.friction
      << " 0 0\" solref=\"" << list(o.contact_solref) << "\" solimp=\"" << list(o.contact_solimp) << "\"/>";
    extras[body] += g.str();
  }
  for (size_t i = 0; i < spec.loop_closures.size(); ++i) {
    const auto& l = spec.loop_closures[i];
    int ba = -1, bb = -1;
    const Eigen::Vector3d pa = body_point(src, l.frame_a, l.point_a, "loop closure '" + l.name + "'", ba);
    const Eigen::Vector3d pb = body_point(src, l.frame_b, l.point_b, "loop closure '" + l.name + "'", bb);
    const std::string name = "loop" + std::to_string(i);
    names.loop_tendons.push_back(name);
    names.loop_lengths.push_back(l.distance);
    extras[ba] += "<site name=\"" + name + "_a\" pos=\"" + vec(pa) + "\" size=\"0.005\"/>";
    extras[bb] += "<site name=\"" + name + "_b\" pos=\"" + vec(pb) + "\" size=\"0.005\"/>";
  }
  return extras;
}

/// <mujoco>, its compiler, option and size elements.
void add_header(std::ostream& x, const Source& src) {
  const MujocoOptions& o = src.o;
  x << "<mujoco model=\"" << src.spec.name << "\">\n"
    << "  <compiler angle=\"radian\" inertiafromgeom=\"false\" boundmass=\"0\" boundinertia=\"0\"/>\n"
    << "  <option timestep=\"" << o.time_step << "\" gravity=\"" << vec(src.model.gravity) << "\" integrator=\""
    << (o.integrator == "euler" ? "Euler" : o.integrator == "rk4" ? "RK4" : "implicit") << "\" solver=\""
    << (o.solver == "newton" ? "Newton" : o.solver == "cg" ? "CG" : "PGS") << "\" iterations=\""
    << o.solver_iterations << "\" tolerance=\"" << o.tolerance << "\" cone=\"" << o.cone << "\" impratio=\""
    << o.impratio << "\" noslip_iterations=\"" << o.noslip_iterations << "\">\n"
    << "    <flag warmstart=\"" << (o.warm_start ? "enable" : "disable") << "\"/>\n"
    << "  </option>\n"
    << "  <size njmax=\"600\" nconmax=\"100\"/>\n";
}

void add_joint(std::ostream& out, const Source& src, int jidx, const std::string& type, const Eigen::Vector3d& axis) {
  const robot::RobotSpec& spec = src.spec;
  const multibody::Model& model = src.model;
  const MujocoOptions& o = src.o;
  const multibody::Joint& j = model.joints[jidx];
  out << "<joint name=\"" << j.name << "\" type=\"" << type << "\" axis=\"" << vec(axis) << "\"";
  const int k = j.idx_v;
  if (o.damping && model.v_damping[k] > 0) out << " damping=\"" << model.v_damping[k] << "\"";
  if (o.armature && model.v_armature[k] > 0) out << " armature=\"" << model.v_armature[k] << "\"";
  // joint springs are the spec's (the multibody model has none); MuJoCo applies them natively
  if (const int js = spec.joint_index(j.name); js >= 0 && spec.joints[js].stiffness > 0)
    out << " stiffness=\"" << spec.joints[js].stiffness << "\" springref=\"" << spec.joints[js].spring_reference << "\"";
  const bool base_joint = j.urdf_type.rfind("planar", 0) == 0;
  if (o.joint_limits && !base_joint && (std::isfinite(j.lower) || std::isfinite(j.upper)))
    out << " limited=\"true\" range=\"" << (std::isfinite(j.lower) ? j.lower : -1e10) << ' '
        << (std::isfinite(j.upper) ? j.upper : 1e10) << "\"";
  else
    out << " limited=\"false\"";
  out << "/>";
}

/// Body b's opening tag with its inertial, joints and extras (its children and </body> follow).
void add_body_open(std::ostream& x, const Source& src, int b, const std::string& extra) {
  const multibody::Model& model = src.model;
  const multibody::Body& body = model.bodies[b];
  if (!(body.mass > 0.0))
    throw InputError(src.w, "body '" + body.name + "' of robot '" + src.spec.name +
                                "' has no mass: MuJoCo needs a positive mass for every moving body");
  x << "<body name=\"" << body.name << "\" pos=\"" << vec(body.p_parent) << "\" quat=\"" << quat(body.R_parent)
    << "\">";
  Eigen::Matrix3d I = 0.5 * (body.inertia_com + body.inertia_com.transpose());
  // MuJoCo needs a positive definite inertia: point masses and thin rods (the five-link's
  // links) get kMinInertia added on the diagonal (1e-9 kg·m², vs. m·l² ≈ 1 of a link)
  if (Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(I, Eigen::EigenvaluesOnly).eigenvalues()[0] < kMinInertia)
    I += kMinInertia * Eigen::Matrix3d::Identity();
  x << "<inertial pos=\"" << vec(body.com) << "\" mass=\"" << body.mass << "\" fullinertia=\"" << I(0, 0) << ' '
    << I(1, 1) << ' ' << I(2, 2) << ' ' << I(0, 1) << ' ' << I(0, 2) << ' ' << I(1, 2) << "\"/>";
  if (body.type == JointType::kFreeFlyer) {
    x << "<freejoint name=\"" << model.joints[body.joint].name << "\"/>";
  } else if (src.planar && b == src.first) {
    add_joint(x, src, model.bodies[0].joint, "slide", model.bodies[0].axis);
    add_joint(x, src, model.bodies[1].joint, "slide", model.bodies[1].axis);
    add_joint(x, src, body.joint, "hinge", body.axis);
  } else {
    add_joint(x, src, body.joint, body.type == JointType::kRevolute ? "hinge" : "slide", body.axis);
  }
  x << extra << "\n";
}

// depth-first, children in model order (keeps MuJoCo's body order = romopt's)
void add_bodies(std::ostream& x, const Source& src, const std::vector<std::string>& extras) {
  const multibody::Model& model = src.model;
  const int nb = model.nbodies(), first = src.first;
  std::vector<std::vector<int>> children(nb);
  for (int b = first + 1; b < nb; ++b)
    if (model.bodies[b].parent >= first) children[model.bodies[b].parent].push_back(b);
  std::vector<std::pair<int, int>> stack;  // (body, 0 = open / 1 = close)
  for (int b = nb - 1; b >= first; --b)
    if (b == first || model.bodies[b].parent < first) stack.push_back({b, 0});
  while (!stack.empty()) {
    auto [b, close] = stack.back();
    stack.pop_back();
    if (close) {
      x << "</body>\n";
      continue;
    }
    add_body_open(x, src, b, extras[b]);
    stack.push_back({b, 1});
    for (auto it = children[b].rbegin(); it != children[b].rend(); ++it) stack.push_back({*it, 0});
  }
}

/// The loop closures' tendons and their equality constraints.
void add_loop_closures(std::ostream& x, const MujocoOptions& o, const MjcfNames& names) {
  if (names.loop_tendons.empty()) return;
  x << "  <tendon>\n";
  for (const auto& n : names.loop_tendons)
    x << "    <spatial name=\"" << n << "\" limited=\"false\"><site site=\"" << n << "_a\"/><site site=\"" << n
      << "_b\"/></spatial>\n";
  x << "  </tendon>\n  <equality>\n";
  for (const auto& n : names.loop_tendons)
    x << "    <tendon name=\"" << n << "\" tendon1=\"" << n << "\" polycoef=\"0 0 0 0 0\" solref=\""
      << list(o.equality_solref) << "\" solimp=\"" << list(o.equality_solimp) << "\"/>\n";
  x << "  </equality>\n";
}

void add_actuators(std::ostream& x, const Source& src, MjcfNames& names) {
  const robot::RobotSpec& spec = src.spec;
  x << "  <actuator>\n";
  for (int i = 0; i < spec.nu; ++i) {
    const auto& a = spec.actuators[i];
    int nnz = 0;
    for (int k = 0; k < spec.nv; ++k) nnz += spec.B(k, i) != 0.0;
    if (nnz != 1 || spec.B(a.v_index, i) == 0.0)
      throw InputError(src.w, "actuator '" + a.name + "' acts on " + std::to_string(nnz) +
                                  " velocity coordinates; the mujoco simulator supports one joint per actuator");
    const std::string name = "act_" + a.name;
    names.actuators.push_back(name);
    x << "    <motor name=\"" << name << "\" joint=\"" << spec.joints[a.joint_index].name << "\" gear=\""
      << spec.B(a.v_index, i) << "\"";
    if (std::isfinite(spec.torque_limit[i]))
      x << " ctrllimited=\"true\" ctrlrange=\"" << -spec.torque_limit[i] << ' ' << spec.torque_limit[i] << "\"";
    else
      x << " ctrllimited=\"false\"";
    x << "/>\n";
  }
  x << "  </actuator>\n";
}

}  // namespace

std::string make_mjcf(const robot::RobotSpec& spec, const multibody::Model& model, const Terrain& terrain,
                      const MujocoOptions& o, const std::string& where, MjcfNames& names) {
  const bool planar = model.base == BaseType::kPlanar;
  const Source src{spec, model, o, where + ": load", planar, planar ? 2 : 0};
  if (planar) check_planar_base(src);
  const std::vector<std::string> extras = body_extras(src, names);

  Xml x;
  add_header(x.s, src);
  add_ground_assets(x.s, terrain, o);
  x.s << "  <worldbody>\n";
  add_ground(x.s, terrain, o);
  add_bodies(x.s, src, extras);
  x.s << "  </worldbody>\n";
  add_loop_closures(x.s, o, names);
  add_actuators(x.s, src, names);
  x.s << "</mujoco>\n";
  return x.s.str();
}

}  // namespace romopt::sim::mujoco_internal
