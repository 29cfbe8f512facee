#include "romopt/closed_loop/estimator.h"

#include <Eigen/Geometry>
#include <cmath>
#include <sstream>

#include "romopt/common/error.h"
#include "romopt/multibody/multibody.h"
#include "romopt/robot/robot.h"

namespace romopt::closed_loop {

using nlohmann::json;

EstimatorOptions EstimatorOptions::from_json(const json& j, const std::string& at) {
  EstimatorOptions o;
  if (j.is_null()) return o;
  if (!j.is_object())
    throw InputError(at, "must be an object {process_noise, kinematic_velocity_noise, kinematic_position_noise} ({}: "
                         "the defaults)");
  o.enabled = true;
  struct Key {
    const char* name;
    double EstimatorOptions::*field;
    double max;
    const char* unit;
  };
  static constexpr Key kKeys[] = {{"process_noise", &EstimatorOptions::process_noise, 100.0, "m/s²"},
                                  {"kinematic_velocity_noise", &EstimatorOptions::kinematic_velocity_noise, 5.0, "m/s"},
                                  {"kinematic_position_noise", &EstimatorOptions::kinematic_position_noise, 1.0, "m"}};
  for (auto it = j.begin(); it != j.end(); ++it) {
    const Key* key = nullptr;
    for (const auto& k : kKeys)
      if (it.key() == k.name) key = &k;
    const std::string where = at + "/" + it.key();
    if (!key) throw InputError(where, "unknown key (known: process_noise, kinematic_velocity_noise, kinematic_position_noise)");
    const double x = it.value().is_number() ? it.value().get<double>() : -1.0;
    if (!(x > 0.0 && x <= key->max)) {
      std::ostringstream m;
      m << "must be in (0, " << key->max << "] " << key->unit << ", got " << it.value().dump();
      throw InputError(where, m.str());
    }
    o.*key->field = x;
  }
  return o;
}

json EstimatorOptions::to_json() const {
  if (!enabled) return nullptr;
  return {{"process_noise", process_noise},
          {"kinematic_velocity_noise", kinematic_velocity_noise},
          {"kinematic_position_noise", kinematic_position_noise}};
}

struct BaseEstimator::Impl {
  Impl(const robot::Robot& r, const terrain::Terrain& t) : robot(r), terrain(t), data(r.model()) {}
  const robot::Robot& robot;
  terrain::Terrain terrain;
  multibody::Data<double> data;
  std::vector<int> frame;
  std::vector<Eigen::Vector3d> point;
  std::vector<bool> was_in_contact;
  std::vector<Eigen::Vector3d> anchor;  ///< where each point touched down (world)
  Eigen::Vector3d p = Eigen::Vector3d::Zero(), v = Eigen::Vector3d::Zero();
  Eigen::Matrix2d P[3];  ///< per world axis, covariance of (p, v)
  double t_last = 0;
  bool started = false;
};

BaseEstimator::BaseEstimator(const robot::Robot& robot, const terrain::Terrain& terrain, const EstimatorOptions& options)
    : impl_(std::make_unique<Impl>(robot, terrain)), o_(options) {
  const auto& spec = robot.spec();
  if (spec.base_type != robot::BaseType::kFloating)
    throw InputError("estimator", "robot '" + spec.name + "' has no floating base to estimate");
  for (const auto& c : spec.contact_points()) {
    impl_->frame.push_back(robot.model().frameId(c.frame, "estimator"));
    impl_->point.push_back(c.point);
  }
}

BaseEstimator::~BaseEstimator() = default;

void BaseEstimator::reset(const Eigen::VectorXd& q, const Eigen::VectorXd& v) {
  Impl& m = *impl_;
  const Eigen::Matrix3d R = Eigen::Quaterniond(q[6], q[3], q[4], q[5]).normalized().toRotationMatrix();
  m.p = q.head<3>();
  m.v = R * v.head<3>();
  for (auto& P : m.P) P = Eigen::Vector2d(1e-6, 1e-6).asDiagonal();
  m.was_in_contact.assign(m.frame.size(), false);
  m.anchor.assign(m.frame.size(), Eigen::Vector3d::Zero());
  m.started = false;
}

void BaseEstimator::update(double t, const Eigen::VectorXd& q_read, const Eigen::VectorXd& v_read,
                           const Eigen::Vector3d& specific_force, const std::vector<bool>& in_contact,
                           Eigen::VectorXd& q_est, Eigen::VectorXd& v_est) {
  Impl& m = *impl_;
  if (in_contact.size() != m.frame.size())
    throw InputError("estimator", "got " + std::to_string(in_contact.size()) + " contact flags for " +
                                      std::to_string(m.frame.size()) + " contact points");
  const Eigen::Matrix3d R = Eigen::Quaterniond(q_read[6], q_read[3], q_read[4], q_read[5]).normalized().toRotationMatrix();
  // predict with the accelerometer
  const double dt = m.started ? std::max(0.0, t - m.t_last) : 0.0;
  m.started = true;
  m.t_last = t;
  const Eigen::Vector3d a = R * specific_force + Eigen::Vector3d(0, 0, -9.81);
  if (dt > 0) {
    m.p += m.v * dt + 0.5 * a * dt * dt;
    m.v += a * dt;
    Eigen::Matrix2d F;
    F << 1, dt, 0, 1;
    const double s2 = o_.process_noise * o_.process_noise;
    Eigen::Matrix2d Q;
    Q << 0.25 * dt * dt * dt * dt, 0.5 * dt * dt * dt, 0.5 * dt * dt * dt, dt * dt;
    for (auto& P : m.P) P = F * P * F.transpose() + s2 * Q;
  }
  // leg odometry: the stance points' velocity with the base's linear velocity zero, and their offset
  Eigen::VectorXd qk = q_read, vk = v_read;
  qk.head<3>() = m.p;
  vk.head<3>().setZero();
  const auto& model = m.robot.model();
  multibody::forwardKinematics<double>(model, m.data, qk, vk);
  Eigen::Vector3d v_sum = Eigen::Vector3d::Zero(), p_sum = Eigen::Vector3d::Zero();
  int n = 0;
  for (size_t i = 0; i < m.frame.size(); ++i) {
    if (!in_contact[i]) {
      m.was_in_contact[i] = false;
      continue;
    }
    const Eigen::Vector3d pos = multibody::pointPosition<double>(model, m.data, m.frame[i], m.point[i]);
    const Eigen::Vector3d r = pos - m.p;  // from the base, world axes
    if (!m.was_in_contact[i]) {           // touched down: anchor it on the ground under it
      m.anchor[i] = pos;
      m.anchor[i].z() = m.terrain.height(pos.x(), pos.y());
      m.was_in_contact[i] = true;
    }
    v_sum -= multibody::pointVelocity<double>(model, m.data, m.frame[i], m.point[i]);
    p_sum += m.anchor[i] - r;
    ++n;
  }
  if (n > 0) {
    const Eigen::Vector3d v_meas = v_sum / n, p_meas = p_sum / n;
    const double rv = o_.kinematic_velocity_noise * o_.kinematic_velocity_noise;
    const double rp = o_.kinematic_position_noise * o_.kinematic_position_noise;
    for (int k = 0; k < 3; ++k) {
      Eigen::Matrix2d& P = m.P[k];
      Eigen::Vector2d x(m.p[k], m.v[k]);
      // velocity, H = [0 1]
      {
        const double S = P(1, 1) + rv;
        const Eigen::Vector2d K = P.col(1) / S;
        x += K * (v_meas[k] - x[1]);
        P -= K * P.row(1);
      }
      // position, H = [1 0]
      {
        const double S = P(0, 0) + rp;
        const Eigen::Vector2d K = P.col(0) / S;
        x += K * (p_meas[k] - x[0]);
        P -= K * P.row(0);
      }
      P = 0.5 * (P + P.transpose());
      m.p[k] = x[0];
      m.v[k] = x[1];
    }
  }
  q_est = q_read;
  q_est.head<3>() = m.p;
  v_est = v_read;
  v_est.head<3>() = R.transpose() * m.v;
}

}  // namespace romopt::closed_loop
