#pragma once
// The proxy plant's sensing: what the controller reads of the true state, as a robot's sensors
// give it. Joint encoders quantize and add noise; the IMU's attitude and gyro add noise, the gyro
// a bias drawn once per run, and its accelerometer reads the specific force with noise; the base's
// linear velocity, which hardware gets from a state estimator (BaseEstimator, estimator.h), gets
// the noise of such an estimate when no estimator runs. The base position is passed exact (the
// controllers plan relative to it, and the estimator that would drift it is not built).
//
//   SensorOptions o = SensorOptions::from_json(proxy["sensors"], "exp.json:/settings/proxy/sensors");
//   Sensors sensors(model_spec, o);
//   sensors.measure(q_true, v_true, q_read, v_read);   // every controller call; seeded, reproducible
#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <random>
#include <string>

#include "romopt/robot/robot_spec.h"

namespace romopt::closed_loop {

struct SensorOptions {
  double encoder_resolution = 0.0;   ///< a joint encoder's count, rad (0: exact)
  double encoder_noise = 0.0;        ///< σ of each joint angle read, rad
  double joint_velocity_noise = 0.0; ///< σ of each joint rate read, rad/s
  double attitude_noise = 0.0;       ///< σ of the IMU's attitude error about each base axis, rad
  double gyro_noise = 0.0;           ///< σ of each base angular rate read, rad/s
  double gyro_bias = 0.0;            ///< σ of each gyro axis's bias, drawn once per run, rad/s
  double base_velocity_noise = 0.0;  ///< σ of each base linear velocity component read (base frame), m/s
  double accelerometer_noise = 0.0;  ///< σ of each axis of the IMU's specific force read, m/s²
  unsigned long seed = 0;

  bool enabled() const;
  /// Reads {"encoder_resolution", ..., "seed"} (each optional). InputError naming `at` + "/key": an
  /// unknown key, a wrong type, a value outside its range (the message gives it).
  static SensorOptions from_json(const nlohmann::json& j, const std::string& at);
  nlohmann::json to_json() const;
};

class Sensors {
 public:
  /// `model`: the controller's robot, whose q, v are read.
  Sensors(const robot::RobotSpec& model, const SensorOptions& options);
  /// The controller's reading of the true (q, v): `q_read`, `v_read` (resized). `t`: the time, for
  /// the accelerometer (the truth's base acceleration between two reads).
  void measure(const Eigen::VectorXd& q, const Eigen::VectorXd& v, Eigen::VectorXd& q_read, Eigen::VectorXd& v_read,
               double t = 0.0);
  /// The IMU's specific force at the last read: Rᵀ (a − g) in the base frame (g = (0, 0, −9.81)
  /// m/s², a the base's world acceleration since the read before; 0 at the first read) plus noise.
  const Eigen::Vector3d& specific_force() const { return specific_force_; }
  /// Back to the run's start: the generator reseeded, the gyro bias drawn again (the same).
  void reset();
  const SensorOptions& options() const { return o_; }
  /// The gyro bias of this run (base frame, rad/s).
  const Eigen::Vector3d& gyro_bias() const { return bias_; }

 private:
  SensorOptions o_;
  bool floating_ = false;
  int base_nq_ = 0, base_nv_ = 0;
  std::mt19937_64 rng_;
  Eigen::Vector3d bias_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d specific_force_ = Eigen::Vector3d::Zero(), last_velocity_ = Eigen::Vector3d::Zero();
  double last_t_ = 0.0;
  bool has_last_ = false;
  double gauss(double sigma);
};

}  // namespace romopt::closed_loop
