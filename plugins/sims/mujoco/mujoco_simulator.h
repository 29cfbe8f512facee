#pragma once
// The `mujoco` simulator: MuJoCo 2.2 (headless), the model generated as MJCF from the robot's
// spec and multibody model (mujoco_mjcf.h; docs/sims.md for the modelling choices).
//
// State conversion (robot_spec.h ↔ MuJoCo): floating base q = [p, qx qy qz qw, joints] ↔ the
// freejoint's qpos = [p, qw qx qy qz]; v = [base linear velocity in the BASE frame, angular
// velocity in the base frame, joints] ↔ qvel = [linear velocity of the body origin in the WORLD
// frame, angular velocity in the BODY frame]. Joints map by name.
#include <memory>
#include <string>
#include <vector>

#include "mujoco_mjcf.h"
#include "romopt/sim/simulator.h"

struct mjModel_;
struct mjData_;

namespace romopt::sim::mujoco_internal {

class MujocoSimulator : public Simulator {
 public:
  explicit MujocoSimulator(const MujocoOptions& options);
  ~MujocoSimulator() override;
  std::string engine() const override;
  double time_step() const override { return options_.time_step; }

  /// The engine's model and data (null before load) — for tests and diagnostics.
  const mjModel_* mj_model() const { return m_; }
  mjData_* mj_data() const { return d_; }
  /// The generated MJCF of the loaded robot.
  const std::string& mjcf() const { return mjcf_; }
  /// romopt (q, v) → qpos, qvel and back (exposed for tests).
  void to_mujoco(const Eigen::VectorXd& q, const Eigen::VectorXd& v, double* qpos, double* qvel) const;
  void from_mujoco(const double* qpos, const double* qvel, Eigen::VectorXd& q, Eigen::VectorXd& v) const;

 protected:
  void do_load() override;
  void do_set_state(const Eigen::VectorXd& q, const Eigen::VectorXd& v) override;
  void do_step(const Eigen::VectorXd& u) override;

 private:
  void free_engine();
  void check_warnings(const char* call);
  void read_contacts(bool with_forces);

  MujocoOptions options_;
  mjModel_* m_ = nullptr;
  mjData_* d_ = nullptr;
  std::string mjcf_;
  MjcfNames names_;
  bool floating_ = false;
  int base_qpos_ = 0, base_dof_ = 0;
  std::vector<int> qpos_of_q_, dof_of_v_;  ///< per romopt joint coordinate (after the base)
  std::vector<int> contact_geom_;          ///< per contact point: geom id
  std::vector<int> body_of_model_;         ///< per model body: MuJoCo body id
  std::vector<int> geom_contact_;          ///< per geom: contact point index or -1
  std::vector<int> warnings_;              ///< counts seen so far, per mjtWarning
  bool failed_ = false;                    ///< the engine reset itself after a bad step
};

}  // namespace romopt::sim::mujoco_internal
