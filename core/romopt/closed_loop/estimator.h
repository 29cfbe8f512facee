#pragma once
// A floating-base state estimator: the base position and linear velocity from the IMU and the
// legs, as hardware has to get them, for a controller that must not see the truth.
//
// The attitude and the angular rate are the IMU's (as Cassie's IMU reports its attitude). The
// base position p and world velocity v are a Kalman filter per world axis on [p, v]:
//   - predicted by the accelerometer: a = R f + g (f the specific force read, base frame),
//     with `process_noise` for what it misses (impacts, the reads' noise);
//   - corrected by leg odometry at every contact point in contact: a stance point does not move,
//     so the base's world velocity is −(that point's velocity with the base's linear velocity
//     zero), from the encoders and the gyro; and the base position is the point's anchor minus
//     the point's offset from the base, the anchor set where the point touched down (its height
//     on the terrain under it, which the controller's planner also knows, so the height does not
//     drift; x and y drift as the legs' kinematics err).
//
//   BaseEstimator est(robot, terrain, options);
//   est.reset(q0, v0);                                        // the start is known (standing)
//   est.update(t, q_read, v_read, sensors.specific_force(), in_contact, q_est, v_est);
#include <Eigen/Core>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "romopt/terrain/terrain.h"

namespace romopt::robot {
class Robot;
}

namespace romopt::closed_loop {

struct EstimatorOptions {
  bool enabled = false;
  double process_noise = 5.0;              ///< σ of the acceleration the accelerometer misses, m/s²
  double kinematic_velocity_noise = 0.05;  ///< σ of one stance point's leg-odometry velocity, m/s
  double kinematic_position_noise = 0.01;  ///< σ of one stance point's leg-odometry position, m

  /// Reads {"process_noise", "kinematic_velocity_noise", "kinematic_position_noise"} (an object,
  /// possibly empty, enables it; null leaves it off). InputError naming `at` + "/key".
  static EstimatorOptions from_json(const nlohmann::json& j, const std::string& at);
  nlohmann::json to_json() const;
};

class BaseEstimator {
 public:
  /// `robot`: the controller's (floating base; InputError otherwise), kept by reference.
  BaseEstimator(const robot::Robot& robot, const terrain::Terrain& terrain, const EstimatorOptions& options);
  ~BaseEstimator();
  /// Starts at (q, v), the state known at the start, with a small covariance.
  void reset(const Eigen::VectorXd& q, const Eigen::VectorXd& v);
  /// One read: `q_read`, `v_read` (the joints, the attitude and the angular rate are used; the
  /// base position and linear velocity in them are ignored), the specific force (base frame),
  /// and per contact point of the robot's spec whether it is in contact. Writes the estimate:
  /// q_est, v_est are the reads with the base position and (base-frame) linear velocity replaced
  /// (they may be q_read, v_read themselves).
  void update(double t, const Eigen::VectorXd& q_read, const Eigen::VectorXd& v_read,
              const Eigen::Vector3d& specific_force, const std::vector<bool>& in_contact, Eigen::VectorXd& q_est,
              Eigen::VectorXd& v_est);
  const EstimatorOptions& options() const { return o_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  EstimatorOptions o_;
};

}  // namespace romopt::closed_loop
