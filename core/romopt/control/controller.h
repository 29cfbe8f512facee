#pragma once
// Controller plugin interface (kind "controller"): maps the measured state to joint inputs at its
// own rate, following a walking command. Implementations: `osc_balance` (stand and squat with
// the operational-space controller), `rom_mpc` (the ROM planner + OSC; issue 7).
//
//   auto c = Registry::global().create<control::Controller>("osc_balance", options);
//   c->start({robot, terrain, q0, v0, 0.0});        // binds it to the robot (InputError if unsupported)
//   auto check = c->set_command(cmd);                // clamps or refuses, never throws
//   c->compute(t, q, v, u);                          // every period()
//   c->last_tick();                                  // solve times, ROM y and swing target of that call
#include <Eigen/Core>
#include <limits>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "romopt/control/walking_command.h"
#include "romopt/terrain/terrain.h"

namespace romopt::robot {
class Robot;
}

namespace romopt::control {

/// What a controller is started with.
struct ControllerSetup {
  std::shared_ptr<const robot::Robot> robot;
  terrain::Terrain terrain;
  Eigen::VectorXd q0, v0;  ///< the initial state (the controller may plan from it)
  double t0 = 0.0;
};

/// One tracked output's position error in a compute() call: ‖y_d − y‖ (m, or rad for joints);
/// for an orientation output the rotation angle between desired and measured, rad.
struct TrackingError {
  std::string output;  ///< the output's name, e.g. "pelvis orientation"
  double error = 0;
};

/// Timing and health of one compute() call.
struct ControllerTick {
  double planner_seconds = std::numeric_limits<double>::quiet_NaN();  ///< NaN: no planner ran
  double qp_seconds = std::numeric_limits<double>::quiet_NaN();       ///< NaN: no QP ran
  bool planner_failed = false;  ///< the planner failed and the previous plan was used
  bool qp_failed = false;       ///< the QP failed and the previous input was held
  std::vector<TrackingError> tracking;  ///< the outputs tracked in this call (empty: not reported)
  /// The ROM's measured y as a world point, as the viewer draws it beside the CoM (docs/viewer.md):
  /// the stance foot's reference point plus y in the stance frame's heading, un-mirrored for right
  /// stance; for a LIP-like ROM (y = CoM − foot) it sits on the CoM. Reported so that a closed-loop
  /// run's page can show what the planner saw, which q alone does not say. NaN: the controller has
  /// no ROM or no plan yet.
  Eigen::Vector3d rom_y_world = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  /// Where the current plan lands the swing foot (world, the foot's reference point), so that a
  /// page can show the planned step against the step taken. NaN: no plan, or no swing foot.
  Eigen::Vector3d swing_target = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
};

class Controller {
 public:
  /// Plugins built against another version of this class are refused: bump "controller"'s version in
  /// romopt::plugin::kInterfaces (romopt/plugin/abi.h) on any incompatible change to it.
  static constexpr const char* kKind = "controller";
  virtual ~Controller() = default;
  /// Control period [s].
  virtual double period() const = 0;
  /// Binds the controller to a robot and terrain; InputError when it cannot control that robot.
  virtual void start(const ControllerSetup& setup) = 0;
  /// The command to follow from now on. Bad entries (NaN, beyond the controller's limits) are
  /// clamped or replaced, with a message each; never throws.
  virtual CommandCheck set_command(const WalkingCommand& command) = 0;
  /// Inputs u (nu) at time t for state (q, v). Never throws for a failed solve (last_tick says).
  virtual void compute(double t, const Eigen::Ref<const Eigen::VectorXd>& q,
                       const Eigen::Ref<const Eigen::VectorXd>& v, Eigen::Ref<Eigen::VectorXd> u) = 0;
  virtual ControllerTick last_tick() const { return {}; }
  /// Controller-specific figures for the result (counts, settings in use).
  virtual nlohmann::json statistics() const { return nlohmann::json::object(); }
};

}  // namespace romopt::control
