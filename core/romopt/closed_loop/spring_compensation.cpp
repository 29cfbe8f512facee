#include "romopt/closed_loop/spring_compensation.h"

#include <cmath>
#include <sstream>

#include "romopt/common/error.h"

namespace romopt::closed_loop {

using nlohmann::json;

namespace {

constexpr double kMaxDamping = 1000.0;
constexpr double kMaxTorqueFeedback = 10.0;

double number_within(const json& x, double lo, double hi, const std::string& where, const std::string& what) {
  const double v = x.is_number() ? x.get<double>() : std::nan("");
  if (!(v >= lo && v <= hi)) {
    std::ostringstream os;
    os << "must be " << what << " in [" << lo << ", " << hi << "], got " << x.dump();
    throw InputError(where, os.str());
  }
  return v;
}

}  // namespace

SpringCompensationOptions SpringCompensationOptions::from_json(const json& j, const std::string& at) {
  SpringCompensationOptions o;
  if (j.is_null()) return o;
  if (!j.is_object()) throw InputError(at, "must be an object {link_side, damping, torque_feedback} ({}: the defaults)");
  o.enabled = true;
  for (auto it = j.begin(); it != j.end(); ++it) {
    const std::string& k = it.key();
    const std::string where = at + "/" + k;
    if (k == "link_side") {
      if (!it.value().is_boolean()) throw InputError(where, "must be true or false");
      o.link_side = it.value().get<bool>();
    } else if (k == "damping") {
      o.damping = number_within(it.value(), 0.0, kMaxDamping, where, "a damping (N·m·s/rad)");
    } else if (k == "torque_feedback") {
      o.torque_feedback = number_within(it.value(), 0.0, kMaxTorqueFeedback, where, "a gain");
    } else {
      throw InputError(where, "unknown key (known: link_side, damping, torque_feedback)");
    }
  }
  return o;
}

json SpringCompensationOptions::to_json() const {
  if (!enabled) return nullptr;
  return {{"link_side", link_side}, {"damping", damping}, {"torque_feedback", torque_feedback}};
}

SpringCompensation::SpringCompensation(const robot::RobotSpec& model, const robot::RobotSpec& plant,
                                       const multibody::Model& plant_model, const SpringCompensationOptions& options,
                                       const std::string& at)
    : options_(options) {
  if (!options.enabled) return;
  for (const auto& js : plant.joints) {
    if (js.stiffness <= 0 || model.joint_index(js.name) >= 0 || !plant_model.hasJoint(js.name)) continue;
    const auto& body = plant_model.bodies[plant_model.joints[plant_model.jointId(js.name)].body];
    if (body.parent < 0) continue;
    const auto& parent = plant_model.bodies[body.parent];
    if (parent.joint < 0) continue;
    const std::string& motor_joint = plant_model.joints[parent.joint].name;
    const int mj = model.joint_index(motor_joint);
    if (mj < 0) continue;
    int mu = -1;
    for (size_t a = 0; a < model.actuators.size(); ++a)
      if (model.actuators[a].joint == motor_joint) mu = static_cast<int>(a);
    if (mu < 0) continue;
    // both axes in the parent body's frame: the spring's placed by its joint frame
    const double c = (body.R_parent * body.axis).dot(parent.axis);
    if (std::abs(std::abs(c) - 1.0) > 1e-6) continue;  // not in series about the joint's axis
    Series s;
    s.spring = js.name;
    s.joint = motor_joint;
    s.actuator = model.actuators[mu].name;
    s.spring_q = js.q_index;
    s.spring_v = js.v_index;
    s.model_q = model.joints[mj].q_index;
    s.model_v = model.joints[mj].v_index;
    s.model_u = mu;
    s.sign = c > 0 ? 1.0 : -1.0;
    s.stiffness = js.stiffness;
    s.reference = js.spring_reference;
    series_.push_back(s);
  }
  if (series_.empty())
    throw InputError(at, "the plant '" + plant.name + "' has no spring in series with an actuated joint of the model '" +
                             model.name + "' to compensate; remove spring_compensation");
}

void SpringCompensation::read(const Eigen::VectorXd& plant_q, const Eigen::VectorXd& plant_v, Eigen::VectorXd& q,
                              Eigen::VectorXd& v) const {
  if (!options_.link_side) return;
  for (const auto& s : series_) {
    q[s.model_q] += s.sign * (plant_q[s.spring_q] - s.reference);
    v[s.model_v] += s.sign * plant_v[s.spring_v];
  }
}

void SpringCompensation::unread(const Eigen::VectorXd& plant_q, const Eigen::VectorXd& plant_v, Eigen::VectorXd& q,
                                Eigen::VectorXd& v) const {
  if (!options_.link_side) return;
  for (const auto& s : series_) {
    q[s.model_q] -= s.sign * (plant_q[s.spring_q] - s.reference);
    v[s.model_v] -= s.sign * plant_v[s.spring_v];
  }
}

void SpringCompensation::command(const Eigen::VectorXd& plant_q, const Eigen::VectorXd& plant_v, Eigen::VectorXd& u) const {
  for (const auto& s : series_) {
    const double deflection = s.sign * (plant_q[s.spring_q] - s.reference), rate = s.sign * plant_v[s.spring_v];
    const double transmitted = -s.stiffness * deflection;
    u[s.model_u] += options_.torque_feedback * (u[s.model_u] - transmitted) + options_.damping * rate;
  }
}

}  // namespace romopt::closed_loop
