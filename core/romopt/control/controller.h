#pragma once
// Controller plugin interface (kind "controller"): maps the measured state to joint inputs.
// Minimal for now; the closed-loop issue adds the ROM MPC planner and the OSC.
#include <Eigen/Core>

namespace romopt::control {

class Controller {
 public:
  static constexpr const char* kKind = "controller";
  virtual ~Controller() = default;
  /// Control period [s].
  virtual double period() const = 0;
  /// Inputs u at time t for state (q, v).
  virtual void compute(double t, const Eigen::Ref<const Eigen::VectorXd>& q,
                       const Eigen::Ref<const Eigen::VectorXd>& v, Eigen::Ref<Eigen::VectorXd> u) = 0;
};

}  // namespace romopt::control
