#pragma once
// The proxy plant: a simulated robot that is less kind than the controller's model, as hardware
// is. The controller keeps its model (Cassie with fixed springs); the plant may have
//   - its leaf springs free (more joints than the model: PlantMap maps the states and inputs),
//   - the motors' torque limits × gear (the plant robot's torque_limits "motor"),
//   - a first-order lag of each actuator and a transport delay from controller to plant
//     (Actuation, one simulator step at a time),
//   - sensors: the controller reads the state through encoders, an IMU and a base velocity
//     estimate, each with its noise (Sensors, romopt/closed_loop/sensors.h), or the base state
//     from a state estimator on those reads (BaseEstimator, romopt/closed_loop/estimator.h).
//
//   auto p = ProxyOptions::from_json(settings["proxy"], "exp.json:/settings/proxy");
//   auto plant = registry.create<robot::Robot>("cassie", plant_robot_options(options, p));
//   Proxy proxy(robot->spec(), *plant, p, sim->time_step());
//   sim->load(*plant, terrain);
//   sim->set_state(proxy.map.plant_q(q0), proxy.map.plant_v(v0));
//   auto traj = closed_loop::simulate(*sim, *controller, duration, proxy);   // traj in the plant's coordinates
#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "romopt/closed_loop/estimator.h"
#include "romopt/closed_loop/sensors.h"
#include "romopt/closed_loop/spring_compensation.h"
#include "romopt/robot/robot.h"
#include "romopt/robot/robot_spec.h"

namespace romopt::closed_loop {

/// The simulate study's `proxy` settings (docs/sims.md, "The proxy plant").
struct ProxyOptions {
  bool springs = false;         ///< the plant's leaf springs free (robot option springs "free")
  bool motor_limits = false;    ///< the plant clamps at motor limit × gear (robot option torque_limits "motor")
  double motor_lag = 0.0;       ///< time constant of each actuator's first-order lag, s (0: none)
  double actuation_delay = 0.0; ///< controller → plant transport delay, s (whole simulator steps)
  SensorOptions sensors;        ///< what the controller reads of the state (empty: the truth)
  EstimatorOptions estimator;   ///< the base position and velocity estimated from the reads (off: read)
  SpringCompensationOptions spring_compensation;  ///< the controller's side of the free springs (off: none)

  /// True when anything differs from the controller's model.
  bool enabled() const {
    return springs || motor_limits || motor_lag > 0.0 || actuation_delay > 0.0 || sensors.enabled() || estimator.enabled;
  }
  /// Reads {"springs", "motor_limits", "motor_lag", "actuation_delay", "sensors", "estimator",
  /// "spring_compensation"} (each optional).
  /// InputError naming `at` + "/key": an unknown key, a wrong type, a lag or delay not in [0, 0.1] s,
  /// a sensor setting out of its range (SensorOptions::from_json), spring_compensation without
  /// springs.
  static ProxyOptions from_json(const nlohmann::json& j, const std::string& at);
  nlohmann::json to_json() const;
};

/// The plant robot's plugin options: `robot_options` (the controller's robot section's options,
/// defaults filled) with "springs": "free" and "torque_limits": "motor" as `proxy` asks. InputError
/// naming `at` + "/springs" or "/motor_limits" when the robot plugin has no such option.
nlohmann::json plant_robot_options(const nlohmann::json& robot_options, const ProxyOptions& proxy,
                                   const std::string& robot_plugin, const std::string& at);

/// Maps between the plant's coordinates and the controller model's by joint and actuator name: the
/// controller sees the model's joints of the plant (the plant's own joints, e.g. spring
/// deflections, are dropped, as a controller that ignores the springs does) and the plant takes
/// the model's actuator inputs (zero on a plant actuator the model lacks).
class PlantMap {
 public:
  /// InputError (naming both specs) when the base types differ, or a joint or actuator of the
  /// model is not in the plant.
  PlantMap(const robot::RobotSpec& model, const robot::RobotSpec& plant);

  Eigen::VectorXd model_q(const Eigen::VectorXd& plant_q) const;
  Eigen::VectorXd model_v(const Eigen::VectorXd& plant_v) const;
  /// The plant's joints the model lacks at their spring reference (0 without a spring).
  Eigen::VectorXd plant_q(const Eigen::VectorXd& model_q) const;
  /// The plant's joints the model lacks at rest.
  Eigen::VectorXd plant_v(const Eigen::VectorXd& model_v) const;
  Eigen::VectorXd plant_u(const Eigen::VectorXd& model_u) const;

  /// Indices into the plant spec's `joints` of the joints the model lacks.
  const std::vector<int>& plant_only_joints() const { return plant_only_; }
  /// Their indices in the plant's q and v.
  const std::vector<int>& plant_only_q() const { return plant_only_q_; }
  const std::vector<int>& plant_only_v() const { return plant_only_v_; }
  int model_nq() const { return static_cast<int>(q_of_model_.size()); }
  int model_nv() const { return static_cast<int>(v_of_model_.size()); }
  int model_nu() const { return static_cast<int>(u_of_model_.size()); }

 private:
  std::vector<int> q_of_model_, v_of_model_, u_of_model_;  ///< plant index of each model entry
  Eigen::VectorXd plant_q_rest_;                           ///< plant q with every plant-only joint at rest
  int plant_nv_ = 0, plant_nu_ = 0;
  std::vector<int> plant_only_, plant_only_q_, plant_only_v_;
};

/// The path of the actuator inputs to the plant, advanced once per simulator step: the command
/// held in step n reaches the plant in step n + delay_steps() (a transport delay), then passes a
/// first-order lag y += (1 − e^(−dt/τ)) (x − y) (the exact discretization of τ ẏ = x − y for x held
/// over the step). Before the first command has travelled the delay, the plant gets the first
/// command, and the lag starts settled at it: the plant was held at it before the run.
class Actuation {
 public:
  /// InputError naming `at` + "/actuation_delay" when `delay` is negative or not a whole number of
  /// steps of `time_step` (to 1e-6 of a step), `at` + "/motor_lag" when `lag` is negative.
  Actuation(int nu, double time_step, double delay, double lag, const std::string& at = "proxy");
  /// The plant's input for this step, given the command held in it.
  Eigen::VectorXd step(const Eigen::VectorXd& command);
  /// Back to before the first step.
  void reset();
  int delay_steps() const { return delay_steps_; }
  /// The lag's factor per step (1: no lag).
  double lag_factor() const { return alpha_; }

 private:
  int nu_ = 0, delay_steps_ = 0;
  double alpha_ = 1.0;
  std::vector<Eigen::VectorXd> line_;  ///< ring buffer of the last delay_steps_ + 1 commands
  long n_ = 0;                         ///< steps taken
  Eigen::VectorXd y_;                  ///< the lag's output
};

/// Both halves, as closed_loop::simulate takes them.
struct Proxy {
  /// `at`: where the options came from (for the messages). The plant robot's model finds the
  /// springs to compensate (options.spring_compensation).
  Proxy(const robot::RobotSpec& model, const robot::Robot& plant, const ProxyOptions& options, double time_step,
        const std::string& at = "proxy")
      : options(options),
        map(model, plant.spec()),
        actuation(map.model_nu(), time_step, options.actuation_delay, options.motor_lag, at),
        sensors(model, options.sensors),
        compensation(model, plant.spec(), plant.model(), options.spring_compensation, at + "/spring_compensation") {}
  ProxyOptions options;
  PlantMap map;
  Actuation actuation;  ///< on the model's inputs (mapped to the plant's after it)
  Sensors sensors;      ///< on the model's q, v (mapped from the plant's before it)
  SpringCompensation compensation;  ///< between the plant's state and the model's reads, and on the output

  /// The model's coordinates of the plant's state, as the controller's robot reads them (the
  /// springs dropped, or read on the link's side: compensation), before the sensors.
  void model_state(const Eigen::VectorXd& plant_q, const Eigen::VectorXd& plant_v, Eigen::VectorXd& q,
                   Eigen::VectorXd& v) const {
    q = map.model_q(plant_q);
    v = map.model_v(plant_v);
    compensation.read(plant_q, plant_v, q, v);
  }
  /// The plant's coordinates of what the controller read (q_read, v_read: the model's, after the
  /// sensors), for an estimator on the plant's kinematics: the model's joints as read (a series
  /// spring's link-side deflection taken back out of its motor joint), the plant's own joints
  /// (the springs) from their encoders, here exact (plant_q, plant_v).
  void plant_reads(const Eigen::VectorXd& q_read, const Eigen::VectorXd& v_read, const Eigen::VectorXd& plant_q,
                   const Eigen::VectorXd& plant_v, Eigen::VectorXd& pq, Eigen::VectorXd& pv) const;
};

}  // namespace romopt::closed_loop
