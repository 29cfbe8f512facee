// Bullet vs MuJoCo, open loop: from the same standing state (Cassie, pelvis 0.95 m, on flat
// ground) the same torque sequence — the static standing torques plus a small sinusoid on every
// actuator — for 0.2 s in both engines. The two engines model contact differently (Bullet: rigid
// velocity-level contact with ERP drift correction and friction anchors; MuJoCo: soft contact
// that sinks in under load), so the trajectories differ by what the contact model and the
// open loop's instability (line feet, no feedback) make of that; the test reports the
// differences and bounds them (see the bound's comment).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "romopt/robot/statics.h"
#include "sim_test_util.h"

using romopt::terrain::Terrain;
using namespace romopt::sim::testing;

namespace {

struct Traj {
  std::vector<Eigen::VectorXd> q;
  double min_contact_z = 0.0;  ///< lowest contact point (penetration below the ground: < 0)
};

Traj run(const std::string& engine, const romopt::robot::Robot& robot, const Eigen::VectorXd& q0,
         const Eigen::VectorXd& u0, double amplitude, double duration) {
  auto sim = make_sim(engine);
  sim->load(robot, Terrain::flat());
  sim->set_state(q0, Eigen::VectorXd::Zero(robot.nv()));
  Traj t;
  const int n = static_cast<int>(std::lround(duration / sim->time_step()));
  for (int k = 0; k < n; ++k) {
    const double time = sim->state().time;
    Eigen::VectorXd u = u0;
    for (int i = 0; i < u.size(); ++i)
      u[i] += amplitude * robot.spec().torque_limit[i] * std::sin(2.0 * M_PI * 5.0 * time + 0.7 * i);
    sim->step(u);
    t.q.push_back(sim->state().q);
    for (const auto& c : sim->state().contacts) t.min_contact_z = std::min(t.min_contact_z, c.position.z());
  }
  return t;
}

}  // namespace

TEST(CrossSim, OpenLoopTorquesGiveCloseTrajectoriesInBulletAndMujoco) {
  auto robot = make_robot("cassie", {{"pelvis_height", 0.95}});
  const Eigen::VectorXd q0 = robot->standing_pose();
  const Eigen::VectorXd u0 = romopt::robot::static_torques(*robot, q0, robot->spec().standing.stance_feet).u;
  const auto& s = robot->spec();
  for (double amplitude : {0.0, 0.02}) {
    const Traj b = run("bullet", *robot, q0, u0, amplitude, 0.2), m = run("mujoco", *robot, q0, u0, amplitude, 0.2);
    ASSERT_EQ(b.q.size(), m.q.size());
    double dq = 0.0, dp = 0.0, moved = 0.0;
    std::string worst_joint;
    for (size_t k = 0; k < b.q.size(); ++k) {
      dp = std::max(dp, (b.q[k].head<3>() - m.q[k].head<3>()).norm());
      moved = std::max(moved, (b.q[k] - q0).tail(s.nv - 6).cwiseAbs().maxCoeff());
      for (const auto& j : s.joints) {
        if (j.v_index < s.base_nv) continue;
        const double d = std::abs(b.q[k][j.q_index] - m.q[k][j.q_index]);
        if (d > dq) {
          dq = d;
          worst_joint = j.name;
        }
      }
    }
    std::printf("[ open loop 0.2 s, sinusoid %.0f %% of the torque limits ] max |Δq_joint| %.2e rad (%s), max |Δp_base| "
                "%.2e m; joints moved up to %.2e rad (bullet); lowest contact point: bullet %.2e m, mujoco %.2e m\n",
                100 * amplitude, dq, worst_joint.c_str(), dp, moved, b.min_contact_z, m.min_contact_z);
    // Bound (measured 2026-12-14: 7.4e-4 rad and 1.7e-5 m with the sinusoid, whose torques move
    // the joints by 0.17 rad; 3.9e-4 rad and 1.4e-5 m without; MuJoCo's pyramidal cone: 2.6e-3 rad,
    // 6e-5 m): joint angles within 1e-2 rad, i.e. 6 % of the motion the torques cause, and the
    // base within 1 mm, about 7x how deep MuJoCo's soft contact sinks in under the robot's weight
    // (0.14 mm; Bullet's rigid contact: < 1e-6 m).
    // A modelling error (mass, armature, rod length, a joint axis, the free joint's velocity
    // convention) shows up at the size of the motion itself within 0.2 s.
    EXPECT_LT(dp, 1e-3);
    EXPECT_LT(dq, 1e-2);
    if (amplitude > 0) {
      EXPECT_GT(moved, 0.05);  // the sinusoid did move the robot
    }
  }
}
