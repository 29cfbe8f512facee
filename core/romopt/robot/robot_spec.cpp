#include "romopt/robot/robot_spec.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "romopt/common/error.h"
#include "romopt/multibody/model.h"

namespace romopt::robot {

using nlohmann::json;

const char* to_string(BaseType t) {
  switch (t) {
    case BaseType::kFixed: return "fixed";
    case BaseType::kPlanar: return "planar";
    case BaseType::kFloating: return "floating";
  }
  return "?";
}

Eigen::VectorXd RobotSpec::neutral_q() const {
  Eigen::VectorXd q = Eigen::VectorXd::Zero(nq);
  if (base_type == BaseType::kFloating) q[6] = 1.0;
  return q;
}

bool RobotSpec::has_springs() const {
  for (const auto& jt : joints)
    if (jt.stiffness > 0) return true;
  return false;
}

int RobotSpec::joint_index(const std::string& n) const {
  for (size_t i = 0; i < joints.size(); ++i)
    if (joints[i].name == n) return static_cast<int>(i);
  return -1;
}

int RobotSpec::foot_index(const std::string& n) const {
  for (size_t i = 0; i < feet.size(); ++i)
    if (feet[i].name == n) return static_cast<int>(i);
  return -1;
}

bool RobotSpec::has_link(const std::string& n) const {
  for (const auto& l : links_)
    if (l == n) return true;
  return false;
}

std::vector<ContactPointSpec> RobotSpec::contact_points() const {
  std::vector<ContactPointSpec> out;
  for (const auto& f : feet)
    for (const auto& p : f.points) out.push_back(p);
  return out;
}

void RobotSpec::select_torque_limits(const std::string& which) {
  if (which != "urdf" && which != "motor")
    throw InputError("/torque_limits", "expected \"urdf\" or \"motor\", got \"" + which + "\"");
  for (int i = 0; i < nu; ++i) {
    auto& a = actuators[i];
    if (which == "urdf") {
      a.torque_limit = a.urdf_torque_limit;
    } else {
      if (!a.motor_torque_limit)
        throw InputError(spec_file + ":/actuators/" + std::to_string(i),
                         "actuator '" + a.name +
                             "' has no motor_torque_limit, so torque_limits \"motor\" is not "
                             "available for robot '" + name + "'");
      a.torque_limit = *a.motor_torque_limit * a.gear_ratio;
    }
    torque_limit[i] = a.torque_limit;
  }
}

namespace {

json vec_json(const Eigen::VectorXd& v) {
  json a = json::array();
  for (int i = 0; i < v.size(); ++i) a.push_back(v[i]);
  return a;
}

json num_or_null(double x) { return std::isfinite(x) ? json(x) : json(nullptr); }

}  // namespace

json RobotSpec::summary() const {
  json j;
  j["name"] = name;
  j["description"] = description;
  j["urdf"] = urdf_file;
  j["base"] = {{"type", to_string(base_type)}, {"link", base_link}};
  j["nq"] = nq;
  j["nv"] = nv;
  j["nu"] = nu;
  j["q_names"] = q_names;
  j["v_names"] = v_names;
  j["total_mass"] = total_mass_;
  json js = json::array();
  for (const auto& jt : joints)
    js.push_back({{"name", jt.name},
                  {"type", jt.type},
                  {"q_index", jt.q_index},
                  {"v_index", jt.v_index},
                  {"lower", num_or_null(jt.lower)},
                  {"upper", num_or_null(jt.upper)},
                  {"velocity_limit", num_or_null(jt.velocity_limit)},
                  {"damping", jt.damping},
                  {"armature", jt.armature},
                  {"stiffness", jt.stiffness},
                  {"spring_reference", jt.spring_reference}});
  j["joints"] = js;
  json as = json::array();
  for (const auto& a : actuators) {
    json aj = {{"name", a.name},         {"joint", a.joint},
               {"v_index", a.v_index},   {"gear_ratio", a.gear_ratio},
               {"rotor_inertia", a.rotor_inertia}, {"armature", a.armature()},
               {"torque_limit", num_or_null(a.torque_limit)}};
    if (a.motor_torque_limit) aj["motor_torque_limit"] = *a.motor_torque_limit;
    as.push_back(aj);
  }
  j["actuators"] = as;
  json fs = json::array();
  for (const auto& f : feet) {
    json pts = json::array();
    for (const auto& p : f.points)
      pts.push_back({{"name", p.name}, {"frame", p.frame}, {"point", {p.point.x(), p.point.y(), p.point.z()}}});
    fs.push_back({{"name", f.name}, {"frame", f.frame}, {"points", pts}});
  }
  j["feet"] = fs;
  json ls = json::array();
  for (const auto& l : loop_closures)
    ls.push_back({{"name", l.name},
                  {"frame_a", l.frame_a},
                  {"point_a", {l.point_a.x(), l.point_a.y(), l.point_a.z()}},
                  {"frame_b", l.frame_b},
                  {"point_b", {l.point_b.x(), l.point_b.y(), l.point_b.z()}},
                  {"distance", l.distance}});
  j["loop_closures"] = ls;
  j["friction_coefficient"] = friction_coefficient;
  j["mirror_q"] = {{"index", mirror_q.index}, {"sign", mirror_q.sign}};
  j["mirror_v"] = {{"index", mirror_v.index}, {"sign", mirror_v.sign}};
  json ps = json::object();
  for (const auto& [k, q] : poses) ps[k] = vec_json(q);
  j["poses"] = ps;
  return j;
}

namespace {

/// Collects issues while reading one spec.
struct Reader {
  std::string file;
  std::vector<Issue> issues;

  void error(const std::string& ptr, const std::string& what) { issues.push_back({file + ":" + ptr, what}); }

  const json* member(const json& obj, const std::string& key, const std::string& ptr, bool required) {
    if (!obj.is_object()) return nullptr;
    auto it = obj.find(key);
    if (it == obj.end()) {
      if (required) error(ptr + "/" + key, "required key is missing");
      return nullptr;
    }
    return &*it;
  }
  std::optional<std::string> str(const json& obj, const std::string& key, const std::string& ptr, bool required) {
    const json* v = member(obj, key, ptr, required);
    if (!v) return std::nullopt;
    if (!v->is_string()) {
      error(ptr + "/" + key, "expected a string, got " + v->dump());
      return std::nullopt;
    }
    return v->get<std::string>();
  }
  std::optional<double> num(const json& obj, const std::string& key, const std::string& ptr, bool required) {
    const json* v = member(obj, key, ptr, required);
    if (!v) return std::nullopt;
    if (!v->is_number() || !std::isfinite(v->get<double>())) {
      error(ptr + "/" + key, "expected a finite number, got " + v->dump());
      return std::nullopt;
    }
    return v->get<double>();
  }
  std::optional<Eigen::Vector3d> vec3(const json& obj, const std::string& key, const std::string& ptr) {
    const json* v = member(obj, key, ptr, true);
    if (!v) return std::nullopt;
    if (!v->is_array() || v->size() != 3) {
      error(ptr + "/" + key, "expected an array of 3 numbers, got " + v->dump());
      return std::nullopt;
    }
    Eigen::Vector3d p;
    for (int i = 0; i < 3; ++i) {
      if (!(*v)[i].is_number()) {
        error(ptr + "/" + key + "/" + std::to_string(i), "expected a number, got " + (*v)[i].dump());
        return std::nullopt;
      }
      p[i] = (*v)[i].get<double>();
    }
    return p;
  }
  const json* array(const json& obj, const std::string& key, const std::string& ptr, bool required) {
    const json* v = member(obj, key, ptr, required);
    if (!v) return nullptr;
    if (!v->is_array()) {
      error(ptr + "/" + key, "expected an array, got " + v->dump());
      return nullptr;
    }
    return v;
  }
};

std::string join_names(const std::vector<std::string>& names) {
  std::string s;
  for (size_t i = 0; i < names.size(); ++i) s += (i ? ", " : "") + names[i];
  return s;
}

std::vector<std::string> base_q_names(BaseType t) {
  return t == BaseType::kFloating ? std::vector<std::string>{"x", "y", "z", "qx", "qy", "qz", "qw"}
         : t == BaseType::kPlanar ? std::vector<std::string>{"x", "z", "pitch"}
                                  : std::vector<std::string>{};
}

std::vector<std::string> base_v_names(BaseType t) {
  return t == BaseType::kFloating ? std::vector<std::string>{"vx", "vy", "vz", "wx", "wy", "wz"}
         : t == BaseType::kPlanar ? std::vector<std::string>{"vx", "vz", "wy"}
                                  : std::vector<std::string>{};
}

void read_base(Reader& r, const json& j, RobotSpec& s) {
  if (const json* b = r.member(j, "base", "", true)) {
    auto type = r.str(*b, "type", "/base", true);
    if (type) {
      if (*type == "floating") s.base_type = BaseType::kFloating;
      else if (*type == "planar") s.base_type = BaseType::kPlanar;
      else if (*type == "fixed") s.base_type = BaseType::kFixed;
      else r.error("/base/type", "expected \"floating\", \"planar\" or \"fixed\", got \"" + *type + "\"");
    }
    auto link = r.str(*b, "link", "/base", true);
    if (link) {
      s.base_link = *link;
    }
  }
}

void read_model_base(Reader& r, RobotSpec& s, const multibody::Model& model) {
  for (const auto& f : model.frames) s.links_.push_back(f.name);
  s.total_mass_ = model.totalMass() + model.world_mass;
  if (!s.base_link.empty() && s.base_link != model.root_link)
    r.error("/base/link", "the base link must be the URDF's root link '" + model.root_link + "', got '" + s.base_link + "'");
  const std::vector<std::string> base_q_short = base_q_names(s.base_type);
  const std::vector<std::string> base_v_short = base_v_names(s.base_type);
  s.base_nq = static_cast<int>(base_q_short.size());
  s.base_nv = static_cast<int>(base_v_short.size());
  for (const auto& n : base_q_short) s.q_names.push_back("base_" + n);
  for (const auto& n : base_v_short) s.v_names.push_back("base_" + n);
}

// The moving joints in the model's coordinate order, which the indices base_nq + i rely on.
void read_model_joints(Reader& r, RobotSpec& s, const multibody::Model& model) {
  for (const auto& mj : model.joints) {
    if (mj.urdf_type != "revolute" && mj.urdf_type != "continuous" && mj.urdf_type != "prismatic") continue;
    JointSpec js;
    js.name = mj.name;
    js.type = mj.urdf_type;
    js.q_index = mj.idx_q;
    js.v_index = mj.idx_v;
    js.lower = mj.lower;
    js.upper = mj.upper;
    js.velocity_limit = mj.velocity_limit;
    js.effort_limit = mj.effort_limit > 0 ? mj.effort_limit : std::numeric_limits<double>::infinity();
    js.damping = mj.damping;
    if (js.q_index != s.base_nq + static_cast<int>(s.joints.size()) ||
        js.v_index != s.base_nv + static_cast<int>(s.joints.size()))
      r.issues.push_back({s.urdf_file, "unexpected coordinate layout of joint '" + mj.name + "'"});
    s.joints.push_back(js);
    s.q_names.push_back(mj.name);
    s.v_names.push_back(mj.name);
  }
  if (model.nq != s.base_nq + static_cast<int>(s.joints.size()) || model.nv != s.base_nv + static_cast<int>(s.joints.size()))
    r.issues.push_back({s.urdf_file, "the model's coordinates do not match the base type and joints"});
  s.nq = s.base_nq + static_cast<int>(s.joints.size());
  s.nv = s.base_nv + static_cast<int>(s.joints.size());
}

// optional overrides: "joints": {"name": {"lower", "upper", "damping", "velocity_limit", "stiffness",
// "spring_reference"}}
void read_joint_overrides(Reader& r, const json& j, RobotSpec& s) {
  if (const json* jo = r.member(j, "joints", "", false)) {
    if (!jo->is_object()) {
      r.error("/joints", "expected an object mapping joint names to overrides");
    } else {
      for (auto it = jo->begin(); it != jo->end(); ++it) {
        const std::string ptr = "/joints/" + it.key();
        int ji = s.joint_index(it.key());
        if (ji < 0) {
          std::vector<std::string> names;
          for (const auto& jt : s.joints) names.push_back(jt.name);
          r.error(ptr, "no moving joint '" + it.key() + "' in " + s.urdf_file + " (joints: " + join_names(names) + ")");
          continue;
        }
        auto& jt = s.joints[ji];
        if (auto v = r.num(it.value(), "lower", ptr, false)) jt.lower = *v;
        if (auto v = r.num(it.value(), "upper", ptr, false)) jt.upper = *v;
        if (auto v = r.num(it.value(), "damping", ptr, false)) {
          if (*v < 0) r.error(ptr + "/damping", "damping must be >= 0");
          jt.damping = *v;
        }
        if (auto v = r.num(it.value(), "velocity_limit", ptr, false)) jt.velocity_limit = *v;
        if (auto v = r.num(it.value(), "stiffness", ptr, false)) {
          if (!(*v >= 0) || !std::isfinite(*v)) r.error(ptr + "/stiffness", "stiffness must be finite and >= 0 (N·m/rad)");
          jt.stiffness = *v;
        }
        if (auto v = r.num(it.value(), "spring_reference", ptr, false)) {
          if (!std::isfinite(*v)) r.error(ptr + "/spring_reference", "must be finite");
          jt.spring_reference = *v;
        }
        if (!(jt.lower <= jt.upper)) {
          std::ostringstream os;
          os << "joint limit lower (" << jt.lower << ") > upper (" << jt.upper << ")";
          r.error(ptr, os.str());
        }
      }
    }
  }
}

void read_actuators(Reader& r, const json& j, RobotSpec& s) {
  if (const json* acts = r.array(j, "actuators", "", true)) {
    std::set<std::string> used_joints, used_names;
    for (size_t i = 0; i < acts->size(); ++i) {
      const json& a = (*acts)[i];
      const std::string ptr = "/actuators/" + std::to_string(i);
      if (!a.is_object()) {
        r.error(ptr, "expected an object");
        continue;
      }
      ActuatorSpec as;
      as.name = r.str(a, "name", ptr, true).value_or("");
      as.joint = r.str(a, "joint", ptr, true).value_or("");
      if (!as.name.empty() && !used_names.insert(as.name).second) r.error(ptr + "/name", "duplicate actuator name '" + as.name + "'");
      as.joint_index = s.joint_index(as.joint);
      if (as.joint_index < 0) {
        if (!as.joint.empty()) r.error(ptr + "/joint", "no moving joint '" + as.joint + "' in " + s.urdf_file);
        continue;
      }
      if (!used_joints.insert(as.joint).second) r.error(ptr + "/joint", "joint '" + as.joint + "' is actuated twice");
      as.v_index = s.joints[as.joint_index].v_index;
      as.gear_ratio = r.num(a, "gear_ratio", ptr, false).value_or(1.0);
      if (!(as.gear_ratio > 0)) r.error(ptr + "/gear_ratio", "must be > 0");
      as.rotor_inertia = r.num(a, "rotor_inertia", ptr, false).value_or(0.0);
      if (!(as.rotor_inertia >= 0)) r.error(ptr + "/rotor_inertia", "must be >= 0");
      auto tl = r.num(a, "torque_limit", ptr, false);
      as.urdf_torque_limit = tl ? *tl : s.joints[as.joint_index].effort_limit;
      if (!(as.urdf_torque_limit > 0))
        r.error(ptr + "/torque_limit", "must be > 0 (give torque_limit, or an effort in the URDF's <limit>)");
      if (!std::isfinite(as.urdf_torque_limit))
        r.error(ptr + "/torque_limit", "no torque limit: give torque_limit or an effort in the URDF's <limit> of '" + as.joint + "'");
      as.torque_limit = as.urdf_torque_limit;
      if (auto m = r.num(a, "motor_torque_limit", ptr, false)) {
        if (!(*m > 0)) r.error(ptr + "/motor_torque_limit", "must be > 0");
        as.motor_torque_limit = *m;
      }
      s.joints[as.joint_index].armature = as.armature();
      s.actuators.push_back(as);
    }
  }
}

void fill_coordinate_arrays(RobotSpec& s) {
  s.nu = static_cast<int>(s.actuators.size());
  s.B = Eigen::MatrixXd::Zero(s.nv, s.nu);
  s.torque_limit.resize(s.nu);
  for (int i = 0; i < s.nu; ++i) {
    s.B(s.actuators[i].v_index, i) = 1.0;
    s.torque_limit[i] = s.actuators[i].torque_limit;
  }
  s.q_lower = Eigen::VectorXd::Constant(s.nq, -std::numeric_limits<double>::infinity());
  s.q_upper = Eigen::VectorXd::Constant(s.nq, std::numeric_limits<double>::infinity());
  if (s.base_type == BaseType::kFloating) {
    s.q_lower.segment(3, 4).setConstant(-1.0);
    s.q_upper.segment(3, 4).setConstant(1.0);
  }
  s.damping = Eigen::VectorXd::Zero(s.nv);
  s.armature = Eigen::VectorXd::Zero(s.nv);
  s.stiffness = Eigen::VectorXd::Zero(s.nv);
  for (const auto& jt : s.joints) {
    s.stiffness[jt.v_index] = jt.stiffness;
    s.q_lower[jt.q_index] = jt.lower;
    s.q_upper[jt.q_index] = jt.upper;
    s.damping[jt.v_index] = jt.damping;
    s.armature[jt.v_index] = jt.armature;
  }
}

void check_frame(Reader& r, const RobotSpec& s, const std::string& frame, const std::string& ptr) {
  if (frame.empty()) return;
  if (!s.has_link(frame)) r.error(ptr, "frame '" + frame + "' is not a link of " + s.urdf_file);
}

void read_feet(Reader& r, const json& j, RobotSpec& s) {
  if (const json* feet = r.array(j, "feet", "", true)) {
    std::set<std::string> names, point_names;
    for (size_t i = 0; i < feet->size(); ++i) {
      const json& f = (*feet)[i];
      const std::string ptr = "/feet/" + std::to_string(i);
      FootSpec fs;
      fs.name = r.str(f, "name", ptr, true).value_or("");
      if (!fs.name.empty() && !names.insert(fs.name).second) r.error(ptr + "/name", "duplicate foot name '" + fs.name + "'");
      fs.frame = r.str(f, "frame", ptr, true).value_or("");
      check_frame(r, s, fs.frame, ptr + "/frame");
      if (const json* pts = r.array(f, "points", ptr, true)) {
        if (pts->empty()) r.error(ptr + "/points", "a foot needs at least one contact point");
        for (size_t k = 0; k < pts->size(); ++k) {
          const std::string pptr = ptr + "/points/" + std::to_string(k);
          ContactPointSpec c;
          c.name = r.str((*pts)[k], "name", pptr, true).value_or("");
          if (!c.name.empty() && !point_names.insert(c.name).second)
            r.error(pptr + "/name", "duplicate contact point name '" + c.name + "'");
          c.frame = fs.frame;
          c.point = r.vec3((*pts)[k], "point", pptr).value_or(Eigen::Vector3d::Zero());
          c.foot = static_cast<int>(i);
          fs.points.push_back(c);
        }
      }
      if (r.member(f, "flat_axis", ptr, false)) {
        if (auto ax = r.vec3(f, "flat_axis", ptr)) {
          if (ax->norm() < 1e-12) r.error(ptr + "/flat_axis", "must be a non-zero vector");
          else fs.flat_axis = ax->normalized();
        }
      }
      s.feet.push_back(fs);
    }
  }
}

void read_loop_closures(Reader& r, const json& j, RobotSpec& s) {
  if (const json* lcs = r.array(j, "loop_closures", "", false)) {
    for (size_t i = 0; i < lcs->size(); ++i) {
      const json& l = (*lcs)[i];
      const std::string ptr = "/loop_closures/" + std::to_string(i);
      LoopClosureSpec lc;
      lc.name = r.str(l, "name", ptr, true).value_or("");
      lc.frame_a = r.str(l, "frame_a", ptr, true).value_or("");
      lc.frame_b = r.str(l, "frame_b", ptr, true).value_or("");
      check_frame(r, s, lc.frame_a, ptr + "/frame_a");
      check_frame(r, s, lc.frame_b, ptr + "/frame_b");
      lc.point_a = r.vec3(l, "point_a", ptr).value_or(Eigen::Vector3d::Zero());
      lc.point_b = r.vec3(l, "point_b", ptr).value_or(Eigen::Vector3d::Zero());
      lc.distance = r.num(l, "distance", ptr, true).value_or(1.0);
      if (!(lc.distance > 0)) r.error(ptr + "/distance", "must be > 0");
      s.loop_closures.push_back(lc);
    }
  }
}

void read_mirror_joints(Reader& r, const json& m, RobotSpec& s) {
  if (const json* sw = r.array(m, "swap", "/mirror", false)) {
    std::set<std::string> seen;
    for (size_t i = 0; i < sw->size(); ++i) {
      const std::string ptr = "/mirror/swap/" + std::to_string(i);
      const json& pr = (*sw)[i];
      if (!pr.is_array() || pr.size() != 2 || !pr[0].is_string() || !pr[1].is_string()) {
        r.error(ptr, "expected a pair of joint names, got " + pr.dump());
        continue;
      }
      int a = s.joint_index(pr[0]), b = s.joint_index(pr[1]);
      for (int k = 0; k < 2; ++k) {
        const std::string n = pr[k];
        if ((k ? b : a) < 0) r.error(ptr + "/" + std::to_string(k), "no moving joint '" + n + "' in " + s.urdf_file);
        else if (!seen.insert(n).second) r.error(ptr + "/" + std::to_string(k), "joint '" + n + "' is swapped twice");
      }
      if (a < 0 || b < 0) continue;
      const auto& ja = s.joints[a];
      const auto& jb = s.joints[b];
      s.mirror_q.index[ja.q_index] = jb.q_index;
      s.mirror_q.index[jb.q_index] = ja.q_index;
      s.mirror_v.index[ja.v_index] = jb.v_index;
      s.mirror_v.index[jb.v_index] = ja.v_index;
    }
  }
  if (const json* ng = r.array(m, "negate_joints", "/mirror", false)) {
    for (size_t i = 0; i < ng->size(); ++i) {
      const std::string ptr = "/mirror/negate_joints/" + std::to_string(i);
      int a = (*ng)[i].is_string() ? s.joint_index((*ng)[i]) : -1;
      if (a < 0) {
        r.error(ptr, "no moving joint " + (*ng)[i].dump() + " in " + s.urdf_file);
        continue;
      }
      s.mirror_q.sign[s.joints[a].q_index] = -1.0;
      s.mirror_v.sign[s.joints[a].v_index] = -1.0;
    }
  }
}

void read_mirror_base(Reader& r, const json& m, const char* key, const std::vector<std::string>& names, BaseType base,
                      SignedPermutation& p) {
  const json* ng = r.array(m, key, "/mirror", false);
  if (!ng) return;
  for (size_t i = 0; i < ng->size(); ++i) {
    const std::string ptr = std::string("/mirror/") + key + "/" + std::to_string(i);
    int found = -1;
    for (size_t k = 0; k < names.size(); ++k)
      if ((*ng)[i].is_string() && (*ng)[i].get<std::string>() == names[k]) found = static_cast<int>(k);
    if (found < 0) {
      r.error(ptr, "not a base coordinate of a " + std::string(to_string(base)) + " base: " + (*ng)[i].dump() +
                       " (one of: " + join_names(names) + ")");
      continue;
    }
    p.sign[found] = -1.0;
  }
}

void read_mirror_feet(Reader& r, const json& m, RobotSpec& s) {
  if (const json* sf = r.array(m, "swap_feet", "/mirror", false)) {
    for (size_t i = 0; i < sf->size(); ++i) {
      const std::string ptr = "/mirror/swap_feet/" + std::to_string(i);
      const json& pr = (*sf)[i];
      int a = -1, b = -1;
      if (pr.is_array() && pr.size() == 2 && pr[0].is_string() && pr[1].is_string()) {
        a = s.foot_index(pr[0]);
        b = s.foot_index(pr[1]);
      }
      if (a < 0 || b < 0) {
        r.error(ptr, "expected a pair of foot names, got " + pr.dump());
        continue;
      }
      s.mirror_feet[a] = b;
      s.mirror_feet[b] = a;
    }
  }
}

void read_mirror(Reader& r, const json& j, RobotSpec& s) {
  s.mirror_q.index.resize(s.nq);
  s.mirror_q.sign.assign(s.nq, 1.0);
  s.mirror_v.index.resize(s.nv);
  s.mirror_v.sign.assign(s.nv, 1.0);
  for (int i = 0; i < s.nq; ++i) s.mirror_q.index[i] = i;
  for (int i = 0; i < s.nv; ++i) s.mirror_v.index[i] = i;
  s.mirror_feet.resize(s.feet.size());
  for (size_t i = 0; i < s.feet.size(); ++i) s.mirror_feet[i] = static_cast<int>(i);
  if (const json* m = r.member(j, "mirror", "", true)) {
    read_mirror_joints(r, *m, s);
    read_mirror_base(r, *m, "negate_base_q", base_q_names(s.base_type), s.base_type, s.mirror_q);
    read_mirror_base(r, *m, "negate_base_v", base_v_names(s.base_type), s.base_type, s.mirror_v);
    read_mirror_feet(r, *m, s);
    if (!s.mirror_q.is_involution() || !s.mirror_v.is_involution())
      r.error("/mirror", "the mirror map must be its own inverse");
    // The mirror must map each joint's range onto its image's range.
    for (const auto& jt : s.joints) {
      const int qi = jt.q_index;
      const auto& img = s.joints[s.mirror_q.index[qi] - s.base_nq];
      const double sg = s.mirror_q.sign[qi];
      const double lo = sg > 0 ? jt.lower : -jt.upper, hi = sg > 0 ? jt.upper : -jt.lower;
      if (std::abs(lo - img.lower) > 1e-9 * (1 + std::abs(lo)) || std::abs(hi - img.upper) > 1e-9 * (1 + std::abs(hi)))
        r.error("/mirror", "the mirror maps the range of '" + jt.name + "' onto a different range than '" + img.name +
                               "' has (check the swap pairs, negate_joints and the joint limits)");
    }
  }
}

// mirror of u: through the actuated joints.
void mirror_inputs(Reader& r, RobotSpec& s) {
  s.mirror_u.index.resize(s.nu);
  s.mirror_u.sign.assign(s.nu, 1.0);
  for (int i = 0; i < s.nu; ++i) {
    const int vi = s.actuators[i].v_index;
    const int vimg = s.mirror_v.index[vi];
    int k = -1;
    for (int m = 0; m < s.nu; ++m)
      if (s.actuators[m].v_index == vimg) k = m;
    if (k < 0) {
      r.error("/mirror", "actuated joint '" + s.actuators[i].joint + "' mirrors onto an unactuated joint");
      s.mirror_u.index[i] = i;
      continue;
    }
    s.mirror_u.index[i] = k;
    s.mirror_u.sign[i] = s.mirror_v.sign[vi];
  }
}

Eigen::VectorXd read_pose(Reader& r, const json& p, const std::string& ptr, const RobotSpec& s) {
  Eigen::VectorXd q = s.neutral_q();
  if (const json* base = r.array(p, "base", ptr, s.base_nq > 0)) {
    if (static_cast<int>(base->size()) != s.base_nq) {
      r.error(ptr + "/base",
              "expected " + std::to_string(s.base_nq) + " numbers (" + join_names(base_q_names(s.base_type)) + ")");
    } else {
      for (int k = 0; k < s.base_nq; ++k) {
        if (!(*base)[k].is_number()) r.error(ptr + "/base/" + std::to_string(k), "expected a number");
        else q[k] = (*base)[k].get<double>();
      }
      if (s.base_type == BaseType::kFloating && std::abs(q.segment(3, 4).norm() - 1.0) > 1e-9)
        r.error(ptr + "/base", "the quaternion (qx qy qz qw) must have unit norm");
    }
  }
  if (const json* jv = r.member(p, "joints", ptr, false)) {
    if (!jv->is_object()) r.error(ptr + "/joints", "expected an object mapping joint names to positions");
    else
      for (auto jt = jv->begin(); jt != jv->end(); ++jt) {
        int ji = s.joint_index(jt.key());
        if (ji < 0) r.error(ptr + "/joints/" + jt.key(), "no moving joint '" + jt.key() + "' in " + s.urdf_file);
        else if (!jt.value().is_number()) r.error(ptr + "/joints/" + jt.key(), "expected a number");
        else q[s.joints[ji].q_index] = jt.value().get<double>();
      }
  }
  for (const auto& jt : s.joints) {
    const double x = q[jt.q_index];
    if (x < jt.lower || x > jt.upper) {
      std::ostringstream os;
      os << "joint '" << jt.name << "' = " << x << " is outside its limits [" << jt.lower << ", " << jt.upper
         << "] (unlisted joints are 0)";
      r.error(ptr + "/joints/" + jt.name, os.str());
    }
  }
  return q;
}

void read_poses(Reader& r, const json& j, RobotSpec& s) {
  if (const json* ps = r.member(j, "poses", "", false)) {
    if (!ps->is_object()) r.error("/poses", "expected an object mapping pose names to poses");
    else
      for (auto it = ps->begin(); it != ps->end(); ++it)
        s.poses[it.key()] = read_pose(r, it.value(), "/poses/" + it.key(), s);
  }
}

void read_standing(Reader& r, const json& j, RobotSpec& s) {
  if (const json* st = r.member(j, "standing", "", false)) {
    s.standing.pelvis_height = r.num(*st, "pelvis_height", "/standing", false).value_or(1.0);
    if (!(s.standing.pelvis_height > 0)) r.error("/standing/pelvis_height", "must be > 0");
    s.standing.guess = r.str(*st, "guess", "/standing", false).value_or("");
    if (!s.standing.guess.empty() && !s.poses.count(s.standing.guess))
      r.error("/standing/guess", "no pose '" + s.standing.guess + "' in /poses");
    if (const json* sf = r.array(*st, "stance_feet", "/standing", false))
      for (size_t i = 0; i < sf->size(); ++i) {
        int fi = (*sf)[i].is_string() ? s.foot_index((*sf)[i]) : -1;
        if (fi < 0) r.error("/standing/stance_feet/" + std::to_string(i), "no foot " + (*sf)[i].dump() + " in /feet");
        else s.standing.stance_feet.push_back(fi);
      }
  }
  if (s.standing.stance_feet.empty())
    for (size_t i = 0; i < s.feet.size(); ++i) s.standing.stance_feet.push_back(static_cast<int>(i));
}

// unknown top-level keys are mistakes
void check_known_keys(Reader& r, const json& j) {
  static const std::set<std::string> known = {"name", "description", "urdf", "base", "joints", "actuators", "feet",
                                              "loop_closures", "friction_coefficient", "mirror", "poses", "standing"};
  for (auto it = j.begin(); it != j.end(); ++it)
    if (!known.count(it.key())) r.error("/" + it.key(), "unknown key (known: " + join_names({known.begin(), known.end()}) + ")");
}

}  // namespace

// Section by section in a fixed order: later sections use what earlier ones filled, and the order
// of the issues (the first one reported) follows it.
RobotSpec parse_robot_spec(const json& j, const std::string& spec_file, const std::string& urdf_text,
                           const std::string& urdf_file) {
  Reader r{spec_file, {}};
  RobotSpec s;
  s.spec_file = spec_file;
  s.urdf_file = urdf_file;
  s.urdf_text = urdf_text;
  s.source = j;
  if (!j.is_object()) throw InputError(spec_file, "a robot spec must be a JSON object");

  s.name = r.str(j, "name", "", true).value_or("");
  s.description = r.str(j, "description", "", false).value_or("");
  r.str(j, "urdf", "", true);

  read_base(r, j, s);
  // The URDF, read by the multibody library (which checks it: parse errors, limits, inertias).
  multibody::ModelOptions mopt;
  mopt.base = s.base_type;
  mopt.read_damping = true;
  const multibody::Model model = multibody::Model::fromUrdfString(urdf_text, mopt, urdf_file);
  read_model_base(r, s, model);
  read_model_joints(r, s, model);
  read_joint_overrides(r, j, s);
  read_actuators(r, j, s);
  fill_coordinate_arrays(s);
  read_feet(r, j, s);
  read_loop_closures(r, j, s);

  s.friction_coefficient = r.num(j, "friction_coefficient", "", false).value_or(1.0);
  if (!(s.friction_coefficient > 0)) r.error("/friction_coefficient", "must be > 0");

  read_mirror(r, j, s);
  mirror_inputs(r, s);
  read_poses(r, j, s);
  read_standing(r, j, s);
  check_known_keys(r, j);

  if (!r.issues.empty()) throw InputError(r.issues);
  return s;
}

RobotSpec parse_robot_spec_text(const std::string& spec_text, const std::string& spec_file,
                                const std::string& urdf_text, const std::string& urdf_file) {
  json j;
  try {
    j = json::parse(spec_text);
  } catch (const json::parse_error& e) {
    throw InputError(spec_file, std::string("not valid JSON: ") + e.what());
  }
  return parse_robot_spec(j, spec_file, urdf_text, urdf_file);
}

namespace {
std::string read_text(const std::string& path, const std::string& what) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "cannot read the " + what + " (does the file exist?)");
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}
}  // namespace

RobotSpec load_robot_spec(const std::string& spec_path) {
  const std::string text = read_text(spec_path, "robot spec");
  json j;
  try {
    j = json::parse(text);
  } catch (const json::parse_error& e) {
    throw InputError(spec_path, std::string("not valid JSON: ") + e.what());
  }
  if (!j.is_object() || !j.contains("urdf") || !j["urdf"].is_string())
    throw InputError(spec_path + ":/urdf", "required key is missing (the URDF file, relative to the spec)");
  const std::filesystem::path urdf_path =
      std::filesystem::path(spec_path).parent_path() / j["urdf"].get<std::string>();
  return parse_robot_spec(j, spec_path, read_text(urdf_path.string(), "URDF named in " + spec_path + ":/urdf"),
                          urdf_path.string());
}

}  // namespace romopt::robot
