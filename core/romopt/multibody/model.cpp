// Model: URDF parsing (urdfdom), fixed-joint merging, base types.
#include "romopt/multibody/model.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <random>
#include <regex>
#include <sstream>
#include <urdf_parser/urdf_parser.h>

#include "romopt/common/error.h"

namespace romopt::multibody {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

struct Pose3 {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  Pose3 operator*(const Pose3& o) const { return {R * o.R, p + R * o.p}; }
};

Pose3 toPose(const urdf::Pose& u) {
  Pose3 P;
  P.R = Eigen::Quaterniond(u.rotation.w, u.rotation.x, u.rotation.y, u.rotation.z)
            .normalized()
            .toRotationMatrix();
  P.p = Eigen::Vector3d(u.position.x, u.position.y, u.position.z);
  return P;
}

std::string fmt(double x) {
  std::ostringstream s;
  s << x;
  return s.str();
}

/// Order of appearance of <joint ... type=...> elements (comments stripped).
std::map<std::string, std::size_t> jointOrder(const std::string& xml) {
  std::string text;
  text.reserve(xml.size());
  std::size_t pos = 0;
  while (pos < xml.size()) {
    const std::size_t c = xml.find("<!--", pos);
    if (c == std::string::npos) {
      text.append(xml, pos, std::string::npos);
      break;
    }
    text.append(xml, pos, c - pos);
    const std::size_t e = xml.find("-->", c + 4);
    if (e == std::string::npos) break;
    pos = e + 3;
  }
  std::map<std::string, std::size_t> order;
  static const std::regex tag(R"(<joint\b[^>]*>)");
  static const std::regex name(R"(\bname\s*=\s*["']([^"']*)["'])");
  std::size_t k = 0;
  for (auto it = std::sregex_iterator(text.begin(), text.end(), tag); it != std::sregex_iterator();
       ++it) {
    const std::string t = it->str();
    if (t.find("type") == std::string::npos) continue;
    std::smatch mm;
    if (std::regex_search(t, mm, name)) order.emplace(mm[1].str(), k++);
  }
  return order;
}

/// Adds an inertia (mass m, com c, Ic about com, all in body frame) to body b.
void addInertia(Body& b, double m, const Eigen::Vector3d& c, const Eigen::Matrix3d& Ic) {
  const double mt = b.mass + m;
  if (mt <= 0.0) return;
  const Eigen::Vector3d ct = (b.mass * b.com + m * c) / mt;
  auto shift = [](double mm, const Eigen::Vector3d& d) {
    return Eigen::Matrix3d(mm * (d.squaredNorm() * Eigen::Matrix3d::Identity() - d * d.transpose()));
  };
  b.inertia_com = b.inertia_com + shift(b.mass, b.com - ct) + Ic + shift(m, c - ct);
  b.mass = mt;
  b.com = ct;
}

class Builder {
 public:
  Builder(Model& m, const urdf::ModelInterface& u, const ModelOptions& o,
          std::map<std::string, std::size_t> order)
      : model_(m), urdf_(u), opt_(o), order_(std::move(order)) {}

  void build() {
    const urdf::LinkConstSharedPtr root = urdf_.getRoot();
    if (!root) throw InputError(model_.source, "URDF has no root link");
    model_.root_link = root->name;
    int body = -1;
    if (opt_.base == BaseType::kFloating) {
      body = newBody(root->name, -1, JointType::kFreeFlyer, Eigen::Vector3d::UnitZ(), Pose3{});
      Joint& j = newJoint("floating_base", "floating", body, 7, 6);
      (void)j;
    } else if (opt_.base == BaseType::kPlanar) {
      int bx = newBody(root->name + "_x", -1, JointType::kPrismatic, Eigen::Vector3d::UnitX(),
                       Pose3{});
      newJoint("base_x", "planar_x", bx, 1, 1);
      int bz = newBody(root->name + "_z", bx, JointType::kPrismatic, Eigen::Vector3d::UnitZ(),
                       Pose3{});
      newJoint("base_z", "planar_z", bz, 1, 1);
      body = newBody(root->name, bz, JointType::kRevolute, Eigen::Vector3d::UnitY(), Pose3{});
      newJoint("base_pitch", "planar_pitch", body, 1, 1);
    }
    addLink(*root, body, Pose3{});
    // subtree ranges
    const int nb = model_.nbodies();
    for (int i = 0; i < nb; ++i) model_.bodies[i].subtree_end = i + 1;
    for (int i = nb - 1; i >= 0; --i) {
      const int p = model_.bodies[i].parent;
      if (p >= 0)
        model_.bodies[p].subtree_end =
            std::max(model_.bodies[p].subtree_end, model_.bodies[i].subtree_end);
    }
    model_.v_armature.assign(model_.nv, 0.0);
    model_.v_damping.assign(model_.nv, 0.0);
    model_.v_body.assign(model_.nv, -1);
    for (const Joint& j : model_.joints)
      for (int k = 0; k < j.nv; ++k) {
        model_.v_armature[j.idx_v + k] = j.armature;
        model_.v_damping[j.idx_v + k] = j.damping;
        model_.v_body[j.idx_v + k] = j.body;
      }
  }

 private:
  int newBody(const std::string& name, int parent, JointType type, const Eigen::Vector3d& axis,
              const Pose3& placement) {
    Body b;
    b.name = name;
    b.parent = parent;
    b.type = type;
    b.axis = axis;
    b.R_parent = placement.R;
    b.p_parent = placement.p;
    b.idx_q = model_.nq;
    b.idx_v = model_.nv;
    b.nq = type == JointType::kFreeFlyer ? 7 : 1;
    b.nv = type == JointType::kFreeFlyer ? 6 : 1;
    model_.nq += b.nq;
    model_.nv += b.nv;
    model_.bodies.push_back(b);
    return model_.nbodies() - 1;
  }

  Joint& newJoint(const std::string& name, const std::string& type, int body, int nq, int nv) {
    Joint j;
    j.name = name;
    j.urdf_type = type;
    j.body = body;
    j.idx_q = model_.bodies[body].idx_q;
    j.idx_v = model_.bodies[body].idx_v;
    j.nq = nq;
    j.nv = nv;
    model_.bodies[body].joint = model_.njoints();
    model_.joints.push_back(j);
    return model_.joints.back();
  }

  void addLink(const urdf::Link& link, int body, const Pose3& T) {
    Frame f;
    f.name = link.name;
    f.body = body;
    f.R = T.R;
    f.p = T.p;
    model_.frames.push_back(f);
    if (link.inertial) {
      const urdf::Inertial& in = *link.inertial;
      const std::string where = model_.source + ": <link name=\"" + link.name + "\"><inertial>";
      if (!(in.mass >= 0.0) || !std::isfinite(in.mass))
        throw InputError(where, "mass " + fmt(in.mass) + " must be finite and >= 0");
      const Pose3 Pi = T * toPose(in.origin);
      Eigen::Matrix3d I;
      I << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
      if (!I.allFinite()) throw InputError(where, "inertia has non-finite entries");
      const Eigen::Matrix3d Ib = Pi.R * I * Pi.R.transpose();
      if (body >= 0)
        addInertia(model_.bodies[body], in.mass, Pi.p, Ib);
      else
        model_.world_mass += in.mass;
    }
    std::vector<urdf::JointSharedPtr> children = link.child_joints;
    std::stable_sort(children.begin(), children.end(), [&](const auto& a, const auto& b) {
      return rank(a->name) < rank(b->name);
    });
    for (const auto& jp : children) {
      const urdf::Joint& j = *jp;
      const std::string where = model_.source + ": <joint name=\"" + j.name + "\">";
      const urdf::LinkConstSharedPtr child = urdf_.getLink(j.child_link_name);
      if (!child) throw InputError(where, "child link '" + j.child_link_name + "' not found");
      const Pose3 Tj = T * toPose(j.parent_to_joint_origin_transform);
      if (j.type == urdf::Joint::FIXED) {
        addLink(*child, body, Tj);
        continue;
      }
      JointType type;
      if (j.type == urdf::Joint::REVOLUTE || j.type == urdf::Joint::CONTINUOUS)
        type = JointType::kRevolute;
      else if (j.type == urdf::Joint::PRISMATIC)
        type = JointType::kPrismatic;
      else
        throw InputError(where, "joint type not supported (use revolute, continuous, prismatic "
                                "or fixed; set the base type in the model options)");
      Eigen::Vector3d axis(j.axis.x, j.axis.y, j.axis.z);
      if (!(axis.norm() > 1e-12))
        throw InputError(where, "<axis> must be a non-zero vector");
      axis.normalize();
      const int nb = newBody(child->name, body, type, axis, Tj);
      Joint& jj = newJoint(j.name,
                           j.type == urdf::Joint::CONTINUOUS  ? "continuous"
                           : j.type == urdf::Joint::REVOLUTE ? "revolute"
                                                             : "prismatic",
                           nb, 1, 1);
      if (j.limits) {
        if (j.type != urdf::Joint::CONTINUOUS) {
          if (!(j.limits->lower <= j.limits->upper))
            throw InputError(where + "<limit>", "lower limit " + fmt(j.limits->lower) +
                                                    " is greater than upper limit " +
                                                    fmt(j.limits->upper) + "; swap them");
          jj.lower = j.limits->lower;
          jj.upper = j.limits->upper;
        }
        if (j.limits->velocity > 0) jj.velocity_limit = j.limits->velocity;
        if (j.limits->effort > 0) jj.effort_limit = j.limits->effort;
      }
      if (j.dynamics && opt_.read_damping) {
        if (!(j.dynamics->damping >= 0.0))
          throw InputError(where + "<dynamics>", "damping must be >= 0");
        jj.damping = j.dynamics->damping;
      }
      addLink(*child, nb, Pose3{});
    }
  }

  std::size_t rank(const std::string& joint) const {
    auto it = order_.find(joint);
    return it == order_.end() ? std::numeric_limits<std::size_t>::max() : it->second;
  }

  Model& model_;
  const urdf::ModelInterface& urdf_;
  const ModelOptions& opt_;
  std::map<std::string, std::size_t> order_;
};

}  // namespace

Model Model::fromUrdfFile(const std::string& path, const ModelOptions& options) {
  std::ifstream in(path);
  if (!in) throw InputError(path, "cannot open the URDF file");
  std::stringstream ss;
  ss << in.rdbuf();
  return fromUrdfString(ss.str(), options, path);
}

Model Model::fromUrdfString(const std::string& xml, const ModelOptions& options,
                            const std::string& source) {
  urdf::ModelInterfaceSharedPtr u;
  try {
    u = urdf::parseURDF(xml);
  } catch (const std::exception& e) {
    throw InputError(source, std::string("URDF does not parse: ") + e.what());
  }
  if (!u)
    throw InputError(source, "URDF does not parse (malformed XML or a missing/invalid element; "
                             "urdfdom's message is on stderr)");
  Model m;
  m.source = source;
  m.name = u->getName();
  m.base = options.base;
  m.gravity = options.gravity;
  Builder(m, *u, options, jointOrder(xml)).build();
  return m;
}

bool Model::hasFrame(const std::string& n) const {
  for (const Frame& f : frames)
    if (f.name == n) return true;
  return false;
}

bool Model::hasJoint(const std::string& n) const {
  for (const Joint& j : joints)
    if (j.name == n) return true;
  return false;
}

int Model::frameId(const std::string& n, const std::string& where) const {
  for (int i = 0; i < static_cast<int>(frames.size()); ++i)
    if (frames[i].name == n) return i;
  throw InputError(where.empty() ? source : where,
                   "no frame (link) named '" + n + "' in model '" + name + "' (" + source + ")");
}

int Model::jointId(const std::string& n, const std::string& where) const {
  for (int i = 0; i < njoints(); ++i)
    if (joints[i].name == n) return i;
  throw InputError(where.empty() ? source : where,
                   "no joint named '" + n + "' in model '" + name + "' (" + source + ")");
}

double Model::totalMass() const {
  double m = 0;
  for (const Body& b : bodies) m += b.mass;
  return m;
}

Eigen::VectorXd Model::neutral() const {
  Eigen::VectorXd q = Eigen::VectorXd::Zero(nq);
  if (base == BaseType::kFloating) q(6) = 1.0;
  return q;
}

Eigen::VectorXd Model::lowerPositionLimit() const {
  Eigen::VectorXd r = Eigen::VectorXd::Constant(nq, -kInf);
  for (const Joint& j : joints)
    if (j.nq == 1) r(j.idx_q) = j.lower;
  return r;
}

Eigen::VectorXd Model::upperPositionLimit() const {
  Eigen::VectorXd r = Eigen::VectorXd::Constant(nq, kInf);
  for (const Joint& j : joints)
    if (j.nq == 1) r(j.idx_q) = j.upper;
  return r;
}

Eigen::VectorXd Model::velocityLimit() const {
  Eigen::VectorXd r = Eigen::VectorXd::Constant(nv, kInf);
  for (const Joint& j : joints)
    if (j.nv == 1) r(j.idx_v) = j.velocity_limit;
  return r;
}

Eigen::VectorXd Model::effortLimit() const {
  Eigen::VectorXd r = Eigen::VectorXd::Constant(nv, kInf);
  for (const Joint& j : joints)
    if (j.nv == 1) r(j.idx_v) = j.effort_limit;
  return r;
}

Eigen::VectorXd Model::armature() const {
  return Eigen::Map<const Eigen::VectorXd>(v_armature.data(), nv);
}

Eigen::VectorXd Model::damping() const {
  return Eigen::Map<const Eigen::VectorXd>(v_damping.data(), nv);
}

void Model::setArmature(const std::string& joint, double value) {
  Joint& j = joints[jointId(joint)];
  if (j.nv != 1) throw InputError(source, "armature of joint '" + joint + "': not a 1-dof joint");
  if (!(value >= 0.0)) throw InputError(source, "armature of joint '" + joint + "' must be >= 0");
  j.armature = value;
  v_armature[j.idx_v] = value;
}

void Model::setDamping(const std::string& joint, double value) {
  Joint& j = joints[jointId(joint)];
  if (j.nv != 1) throw InputError(source, "damping of joint '" + joint + "': not a 1-dof joint");
  if (!(value >= 0.0)) throw InputError(source, "damping of joint '" + joint + "' must be >= 0");
  j.damping = value;
  v_damping[j.idx_v] = value;
}

Eigen::VectorXd randomConfiguration(const Model& model, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::normal_distribution<double> n(0.0, 1.0);
  Eigen::VectorXd q = model.neutral();
  for (const Joint& j : model.joints) {
    if (j.nq == 7) {
      for (int k = 0; k < 3; ++k) q(j.idx_q + k) = u(rng);
      Eigen::Vector4d quat(n(rng), n(rng), n(rng), n(rng));
      q.segment<4>(j.idx_q + 3) = quat.normalized();
      continue;
    }
    double lo = j.lower, hi = j.upper;
    const bool prism = model.bodies[j.body].type == JointType::kPrismatic;
    if (!std::isfinite(lo)) lo = prism ? -1.0 : -M_PI;
    if (!std::isfinite(hi)) hi = prism ? 1.0 : M_PI;
    q(j.idx_q) = lo + (hi - lo) * 0.5 * (u(rng) + 1.0);
  }
  return q;
}

}  // namespace romopt::multibody
