#include "romopt/closed_loop/sensors.h"

#include <Eigen/Geometry>
#include <cmath>
#include <sstream>

#include "romopt/common/error.h"

namespace romopt::closed_loop {

using nlohmann::json;

namespace {

struct Key {
  const char* name;
  double SensorOptions::*field;
  double max;  // beyond it a number is a unit mistake, not a sensor
  const char* unit;
};
constexpr Key kKeys[] = {{"encoder_resolution", &SensorOptions::encoder_resolution, 0.1, "rad"},
                         {"encoder_noise", &SensorOptions::encoder_noise, 0.1, "rad"},
                         {"joint_velocity_noise", &SensorOptions::joint_velocity_noise, 10.0, "rad/s"},
                         {"attitude_noise", &SensorOptions::attitude_noise, 0.2, "rad"},
                         {"gyro_noise", &SensorOptions::gyro_noise, 10.0, "rad/s"},
                         {"gyro_bias", &SensorOptions::gyro_bias, 1.0, "rad/s"},
                         {"base_velocity_noise", &SensorOptions::base_velocity_noise, 2.0, "m/s"},
                         {"accelerometer_noise", &SensorOptions::accelerometer_noise, 50.0, "m/s²"}};

std::string known() {
  std::string s;
  for (const auto& k : kKeys) s += std::string(k.name) + ", ";
  return s + "seed";
}

}  // namespace

bool SensorOptions::enabled() const {
  for (const auto& k : kKeys)
    if (this->*k.field > 0.0) return true;
  return false;
}

SensorOptions SensorOptions::from_json(const json& j, const std::string& at) {
  SensorOptions o;
  if (j.is_null()) return o;
  if (!j.is_object()) throw InputError(at, "must be an object {" + known() + "}");
  for (auto it = j.begin(); it != j.end(); ++it) {
    const std::string where = at + "/" + it.key();
    if (it.key() == "seed") {
      if (!it.value().is_number_integer() || it.value().get<long long>() < 0)
        throw InputError(where, "must be an integer >= 0, got " + it.value().dump());
      o.seed = it.value().get<unsigned long>();
      continue;
    }
    const Key* key = nullptr;
    for (const auto& k : kKeys)
      if (it.key() == k.name) key = &k;
    if (!key) throw InputError(where, "unknown key (known: " + known() + ")");
    const double x = it.value().is_number() ? it.value().get<double>() : -1.0;
    if (!(x >= 0.0 && x <= key->max)) {
      std::ostringstream m;
      m << "must be in [0, " << key->max << "] " << key->unit << " (0: none), got " << it.value().dump();
      throw InputError(where, m.str());
    }
    o.*key->field = x;
  }
  return o;
}

json SensorOptions::to_json() const {
  json j = json::object();
  for (const auto& k : kKeys) j[k.name] = this->*k.field;
  j["seed"] = seed;
  return j;
}

Sensors::Sensors(const robot::RobotSpec& model, const SensorOptions& options)
    : o_(options),
      floating_(model.base_type == robot::BaseType::kFloating),
      base_nq_(model.base_nq),
      base_nv_(model.base_nv) {
  reset();
}

double Sensors::gauss(double sigma) {
  if (!(sigma > 0.0)) return 0.0;
  return std::normal_distribution<double>(0.0, sigma)(rng_);
}

void Sensors::reset() {
  rng_.seed(o_.seed);
  for (int k = 0; k < 3; ++k) bias_[k] = gauss(o_.gyro_bias);
  has_last_ = false;
  specific_force_.setZero();
}

void Sensors::measure(const Eigen::VectorXd& q, const Eigen::VectorXd& v, Eigen::VectorXd& q_read,
                      Eigen::VectorXd& v_read, double t) {
  q_read = q;
  v_read = v;
  if (floating_) {  // the accelerometer, from the truth (before any noise is drawn)
    const Eigen::Matrix3d R = Eigen::Quaterniond(q[6], q[3], q[4], q[5]).normalized().toRotationMatrix();
    const Eigen::Vector3d vw = R * v.head<3>();
    const Eigen::Vector3d a = has_last_ && t > last_t_ ? Eigen::Vector3d((vw - last_velocity_) / (t - last_t_))
                                                       : Eigen::Vector3d::Zero();
    specific_force_ = R.transpose() * (a - Eigen::Vector3d(0, 0, -9.81));
    last_velocity_ = vw;
    last_t_ = t;
    has_last_ = true;
  }
  if (!o_.enabled()) return;
  if (floating_) {  // q = [p, qx qy qz qw, ...], v = [base-frame linear, base-frame angular, ...]
    for (int k = 0; k < 3; ++k) specific_force_[k] += gauss(o_.accelerometer_noise);
    if (o_.attitude_noise > 0) {
      const Eigen::Vector3d e(gauss(o_.attitude_noise), gauss(o_.attitude_noise), gauss(o_.attitude_noise));
      const Eigen::Quaterniond truth(q[6], q[3], q[4], q[5]);
      const Eigen::Quaterniond read = (truth * Eigen::Quaterniond(Eigen::AngleAxisd(e.norm(), e.norm() > 0 ? e.normalized()
                                                                                                            : Eigen::Vector3d::UnitX())))
                                          .normalized();
      q_read.segment<4>(3) << read.x(), read.y(), read.z(), read.w();
    }
    for (int k = 0; k < 3; ++k) {
      v_read[k] += gauss(o_.base_velocity_noise);
      v_read[3 + k] += bias_[k] + gauss(o_.gyro_noise);
    }
  }
  for (Eigen::Index i = base_nq_; i < q.size(); ++i) {
    double x = q[i];
    if (o_.encoder_resolution > 0) x = o_.encoder_resolution * std::round(x / o_.encoder_resolution);
    q_read[i] = x + gauss(o_.encoder_noise);
  }
  for (Eigen::Index i = base_nv_; i < v.size(); ++i) v_read[i] += gauss(o_.joint_velocity_noise);
}

}  // namespace romopt::closed_loop
