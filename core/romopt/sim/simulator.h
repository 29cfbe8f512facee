#pragma once
// Simulator plugin interface (kind "simulator"): steps the full robot in a physics engine.
//
//   auto sim = romopt::plugin::Registry::global().create<romopt::sim::Simulator>("bullet",
//                  {{"time_step", 5e-4}});
//   sim->load(*robot, romopt::terrain::Terrain::incline(0.1));
//   sim->set_state(q, v);                     // the project's conventions (robot_spec.h)
//   for (...) sim->step(u);                   // u: nu actuator torques, held for one time step
//   const auto& s = sim->state();             // s.q, s.v, s.time, s.contacts[i].force (world)
//   sim->set_external_force(0, {0, 150, 0});  // a push on body 0 (the pelvis) from the next step on
//
// The base class owns everything engine-independent, so every plugin behaves the same:
//  * input checks — wrong sizes, NaN/inf, no robot loaded, a zero quaternion — throw
//    romopt::InputError naming the call and the entry;
//  * u is clamped to ±spec().torque_limit before the engine sees it (state().u is what was
//    applied, state().clamped how many entries were cut);
//  * the floating-base quaternion is normalized on set_state;
//  * time = time of the last set_state + steps · time_step() (no drift from summing);
//  * contacts are reported per contact point of the spec (RobotSpec::contact_points() order);
//  * external forces (pushes) are checked and kept here; the plugin applies external_forces() in
//    each do_step.
// A plugin implements do_load / do_set_state / do_step and fills the state through
// mutable_state(). It must be deterministic: the same load, set_state and step calls give
// bit-identical states.
#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "romopt/terrain/terrain.h"

namespace romopt::multibody {
class Model;
}
namespace romopt::robot {
class Robot;
struct RobotSpec;
}  // namespace romopt::robot

namespace romopt::sim {

/// One contact point of the robot spec (a toe point of Cassie's line foot, the five-link's foot).
struct ContactPointState {
  std::string name;  ///< the spec's contact point name
  int foot = -1;     ///< index into RobotSpec::feet
  bool in_contact = false;                            ///< the ground pushed on it during the last step
  Eigen::Vector3d position = Eigen::Vector3d::Zero(); ///< world position of the point, now
  Eigen::Vector3d force = Eigen::Vector3d::Zero();    ///< ground force on the robot at the point
                                                      ///< (world frame, N; mean over the last step)
};

struct SimState {
  double time = 0.0;
  Eigen::VectorXd q, v;  ///< robot_spec.h conventions (floating base: [p, qx qy qz qw, joints])
  Eigen::VectorXd u;     ///< nu inputs applied during the last step (after clamping)
  int clamped = 0;       ///< how many entries of the last step's u were clamped to the limits
  std::vector<ContactPointState> contacts;  ///< RobotSpec::contact_points() order
  long steps = 0;        ///< steps since the last set_state
};

/// A force from outside the robot (a push, a tether) on one body of the model: world frame, N,
/// acting at the body's centre of mass (so it adds no torque about it).
struct ExternalForce {
  int body = -1;  ///< index into multibody::Model::bodies
  Eigen::Vector3d force = Eigen::Vector3d::Zero();
};

class Simulator {
 public:
  /// Plugins built against another version of this class are refused: bump "simulator"'s version in
  /// romopt::plugin::kInterfaces (romopt/plugin/abi.h) on any incompatible change to it.
  static constexpr const char* kKind = "simulator";
  Simulator();
  virtual ~Simulator();
  Simulator(const Simulator&) = delete;
  Simulator& operator=(const Simulator&) = delete;

  /// Engine name and version, e.g. "bullet 3.24 (double)".
  virtual std::string engine() const = 0;
  /// Simulation time step [s].
  virtual double time_step() const = 0;

  /// Builds the robot (its spec and model are copied: `robot` need not outlive the simulator)
  /// on the terrain (validated). Replaces a robot loaded before. The state afterwards: the
  /// spec's neutral configuration, zero velocity, time 0.
  void load(const robot::Robot& robot, const terrain::Terrain& terrain);
  bool loaded() const { return loaded_ != nullptr; }

  /// Sets q (nq), v (nv) and the time. InputError on wrong sizes, non-finite entries or a
  /// floating-base quaternion of norm < 1e-6; the quaternion is normalized.
  void set_state(const Eigen::VectorXd& q, const Eigen::VectorXd& v, double time = 0.0);
  /// Advances one time step with u (nu) held: InputError on a wrong size or non-finite entry;
  /// entries beyond ±torque_limit are clamped.
  void step(const Eigen::VectorXd& u);
  /// The state after the last step (or set_state / load).
  const SimState& state() const;

  /// Applies `force` (world frame, N) at the centre of mass of model body `body` in every step
  /// from the next one on, replacing the force set on that body before; a zero force removes it.
  /// Kept across set_state, cleared by load. InputError on a body index out of range (the
  /// message names the model's bodies), a body without mass or a non-finite entry.
  void set_external_force(int body, const Eigen::Vector3d& force);
  void clear_external_forces() { external_.clear(); }
  /// The forces in effect, one entry per body that has one (nonzero), in the order first set.
  const std::vector<ExternalForce>& external_forces() const { return external_; }

  /// The loaded robot's spec and model, and the terrain (InputError when nothing is loaded).
  const robot::RobotSpec& spec() const;
  const multibody::Model& model() const;
  const terrain::Terrain& terrain() const;
  int nq() const;
  int nv() const;
  int nu() const;

 protected:
  /// Build the engine's world from spec(), model(), terrain(). Called by load().
  virtual void do_load() = 0;
  /// Put the engine in state (q, v) (checked; quaternion unit) and fill mutable_state()'s q, v
  /// and contacts (positions; forces zero, nobody in contact).
  virtual void do_set_state(const Eigen::VectorXd& q, const Eigen::VectorXd& v) = 0;
  /// One step with the clamped u and external_forces() applied; fill mutable_state()'s q, v and
  /// contacts. The base sets time, u, clamped and steps.
  virtual void do_step(const Eigen::VectorXd& u) = 0;
  SimState& mutable_state() { return state_; }
  /// The message prefix for errors: "simulator '<engine>'".
  std::string where() const;

 private:
  struct Loaded;
  void require_loaded(const char* call) const;
  std::unique_ptr<Loaded> loaded_;
  SimState state_;
  double t0_ = 0.0;
  Eigen::VectorXd u_clamped_;
  std::vector<ExternalForce> external_;
};

}  // namespace romopt::sim
