#include "romopt/closed_loop/proxy.h"

#include <cassert>
#include <cmath>
#include <sstream>

#include "romopt/common/error.h"

namespace romopt::closed_loop {

using nlohmann::json;

namespace {

// A lag or a delay longer than this is not an actuator's: a typo (ms for s) more likely.
constexpr double kMaxTime = 0.1;

std::string num(double x) {
  std::ostringstream os;
  os << x;
  return os.str();
}

}  // namespace

ProxyOptions ProxyOptions::from_json(const json& j, const std::string& at) {
  ProxyOptions p;
  if (j.is_null()) return p;
  if (!j.is_object())
    throw InputError(at, "must be an object {springs, motor_limits, motor_lag, actuation_delay, sensors, estimator, "
                         "spring_compensation}");
  for (auto it = j.begin(); it != j.end(); ++it) {
    const std::string k = it.key(), where = at + "/" + k;
    if (k == "springs" || k == "motor_limits") {
      if (!it.value().is_boolean()) throw InputError(where, "must be true or false");
      (k == "springs" ? p.springs : p.motor_limits) = it.value().get<bool>();
    } else if (k == "motor_lag" || k == "actuation_delay") {
      const double x = it.value().is_number() ? it.value().get<double>() : -1.0;
      if (!(x >= 0.0 && x <= kMaxTime))
        throw InputError(where, "must be a time in [0, " + num(kMaxTime) + "] s (0: none), got " + it.value().dump());
      (k == "motor_lag" ? p.motor_lag : p.actuation_delay) = x;
    } else if (k == "sensors") {
      p.sensors = SensorOptions::from_json(it.value(), where);
    } else if (k == "estimator") {
      p.estimator = EstimatorOptions::from_json(it.value(), where);
    } else if (k == "spring_compensation") {
      p.spring_compensation = SpringCompensationOptions::from_json(it.value(), where);
    } else {
      throw InputError(where, "unknown key (known: springs, motor_limits, motor_lag, actuation_delay, sensors, estimator, "
                              "spring_compensation)");
    }
  }
  if (p.spring_compensation.enabled && !p.springs)
    throw InputError(at + "/spring_compensation", "compensates free springs: set springs to true, or remove it");
  return p;
}

json ProxyOptions::to_json() const {
  return {{"springs", springs},
          {"motor_limits", motor_limits},
          {"motor_lag", motor_lag},
          {"actuation_delay", actuation_delay},
          {"sensors", sensors.enabled() ? sensors.to_json() : nullptr},
          {"estimator", estimator.to_json()},
          {"spring_compensation", spring_compensation.to_json()}};
}

json plant_robot_options(const json& robot_options, const ProxyOptions& proxy, const std::string& robot_plugin,
                         const std::string& at) {
  json o = robot_options.is_object() ? robot_options : json::object();
  if (proxy.springs) {
    if (!o.contains("springs"))
      throw InputError(at + "/springs", "robot plugin '" + robot_plugin +
                                            "' has no springy variant (no option \"springs\"); set springs to false");
    o["springs"] = "free";
  }
  if (proxy.motor_limits) {
    if (!o.contains("torque_limits"))
      throw InputError(at + "/motor_limits", "robot plugin '" + robot_plugin +
                                                 "' has no motor torque limits (no option \"torque_limits\"); set "
                                                 "motor_limits to false");
    o["torque_limits"] = "motor";
  }
  return o;
}

PlantMap::PlantMap(const robot::RobotSpec& model, const robot::RobotSpec& plant) {
  const std::string w = "proxy: the plant '" + plant.name + "' (" + plant.spec_file + ") for the model '" + model.name + "'";
  if (model.base_type != plant.base_type || model.base_nq != plant.base_nq)
    throw InputError(w, "the base types differ (" + std::string(robot::to_string(model.base_type)) + " and " +
                            robot::to_string(plant.base_type) + ")");
  for (int i = 0; i < model.base_nq; ++i) q_of_model_.push_back(i);
  for (int i = 0; i < model.base_nv; ++i) v_of_model_.push_back(i);
  std::vector<bool> used(plant.joints.size(), false);
  for (const auto& jt : model.joints) {
    const int pj = plant.joint_index(jt.name);
    if (pj < 0) throw InputError(w, "the model's joint '" + jt.name + "' is not a joint of the plant");
    used[pj] = true;
    q_of_model_.push_back(plant.joints[pj].q_index);
    v_of_model_.push_back(plant.joints[pj].v_index);
  }
  for (const auto& a : model.actuators) {
    int found = -1;
    for (size_t i = 0; i < plant.actuators.size(); ++i)
      if (plant.actuators[i].name == a.name) found = static_cast<int>(i);
    if (found < 0) throw InputError(w, "the model's actuator '" + a.name + "' is not an actuator of the plant");
    if (plant.actuators[found].joint != a.joint)
      throw InputError(w, "actuator '" + a.name + "' drives '" + a.joint + "' in the model but '" +
                              plant.actuators[found].joint + "' in the plant");
    u_of_model_.push_back(found);
  }
  plant_q_rest_ = plant.neutral_q();
  for (size_t i = 0; i < plant.joints.size(); ++i)
    if (!used[i]) {
      plant_only_.push_back(static_cast<int>(i));
      plant_only_q_.push_back(plant.joints[i].q_index);
      plant_only_v_.push_back(plant.joints[i].v_index);
      plant_q_rest_[plant.joints[i].q_index] = plant.joints[i].stiffness > 0 ? plant.joints[i].spring_reference : 0.0;
    }
  plant_nv_ = plant.nv;
  plant_nu_ = plant.nu;
}

Eigen::VectorXd PlantMap::model_q(const Eigen::VectorXd& plant_q) const {
  assert(plant_q.size() == plant_q_rest_.size());
  Eigen::VectorXd q(q_of_model_.size());
  for (size_t i = 0; i < q_of_model_.size(); ++i) q[static_cast<Eigen::Index>(i)] = plant_q[q_of_model_[i]];
  return q;
}

Eigen::VectorXd PlantMap::model_v(const Eigen::VectorXd& plant_v) const {
  assert(plant_v.size() == plant_nv_);
  Eigen::VectorXd v(v_of_model_.size());
  for (size_t i = 0; i < v_of_model_.size(); ++i) v[static_cast<Eigen::Index>(i)] = plant_v[v_of_model_[i]];
  return v;
}

Eigen::VectorXd PlantMap::plant_q(const Eigen::VectorXd& model_q) const {
  assert(model_q.size() == model_nq());
  Eigen::VectorXd q = plant_q_rest_;
  for (size_t i = 0; i < q_of_model_.size(); ++i) q[q_of_model_[i]] = model_q[static_cast<Eigen::Index>(i)];
  return q;
}

Eigen::VectorXd PlantMap::plant_v(const Eigen::VectorXd& model_v) const {
  assert(model_v.size() == model_nv());
  Eigen::VectorXd v = Eigen::VectorXd::Zero(plant_nv_);
  for (size_t i = 0; i < v_of_model_.size(); ++i) v[v_of_model_[i]] = model_v[static_cast<Eigen::Index>(i)];
  return v;
}

Eigen::VectorXd PlantMap::plant_u(const Eigen::VectorXd& model_u) const {
  assert(model_u.size() == model_nu());
  Eigen::VectorXd u = Eigen::VectorXd::Zero(plant_nu_);
  for (size_t i = 0; i < u_of_model_.size(); ++i) u[u_of_model_[i]] = model_u[static_cast<Eigen::Index>(i)];
  return u;
}

void Proxy::plant_reads(const Eigen::VectorXd& q_read, const Eigen::VectorXd& v_read, const Eigen::VectorXd& plant_q,
                        const Eigen::VectorXd& plant_v, Eigen::VectorXd& pq, Eigen::VectorXd& pv) const {
  Eigen::VectorXd q = q_read, v = v_read;
  compensation.unread(plant_q, plant_v, q, v);
  pq = map.plant_q(q);
  pv = map.plant_v(v);
  for (int i : map.plant_only_q()) pq[i] = plant_q[i];
  for (int i : map.plant_only_v()) pv[i] = plant_v[i];
}

Actuation::Actuation(int nu, double time_step, double delay, double lag, const std::string& at) : nu_(nu) {
  const std::string& w = at;
  if (!(time_step > 0.0) || !std::isfinite(time_step)) throw InputError(w, "time step must be positive");
  if (!(delay >= 0.0) || !std::isfinite(delay)) throw InputError(w + "/actuation_delay", "must be a time >= 0 s");
  if (!(lag >= 0.0) || !std::isfinite(lag)) throw InputError(w + "/motor_lag", "must be a time >= 0 s");
  const double steps = delay / time_step;
  delay_steps_ = static_cast<int>(std::lround(steps));
  if (std::abs(steps - delay_steps_) > 1e-6)
    throw InputError(w + "/actuation_delay", "the delay " + num(delay) + " s is not a whole number of the simulator's " +
                                                 num(time_step) + " s steps (" + num(steps) + "); use a multiple of it");
  alpha_ = lag > 0.0 ? 1.0 - std::exp(-time_step / lag) : 1.0;
  reset();
}

void Actuation::reset() {
  n_ = 0;
  line_.assign(static_cast<size_t>(delay_steps_) + 1, Eigen::VectorXd::Zero(nu_));
  y_ = Eigen::VectorXd::Zero(nu_);
}

Eigen::VectorXd Actuation::step(const Eigen::VectorXd& command) {
  assert(command.size() == nu_);
  const size_t len = line_.size();
  if (n_ == 0) {
    for (auto& x : line_) x = command;  // held at the first command before the run
    y_ = command;
  }
  line_[static_cast<size_t>(n_) % len] = command;
  // the entry written delay_steps_ steps ago (the buffer holds delay_steps_ + 1 of them)
  const Eigen::VectorXd& delayed = line_[static_cast<size_t>(n_ + 1) % len];
  ++n_;
  y_ += alpha_ * (delayed - y_);
  return y_;
}

}  // namespace romopt::closed_loop
