// The Bullet pitfalls, tested rather than hoped away: Cassie standing under gravity-compensation
// torques plus a small joint PD for 10 s stays put (pelvis drift, energy, foot sliding, rods).
//
// Tolerances (see docs/sims.md for the measured figures): pelvis drift < 1 cm; mechanical energy
// never above its start by more than 0.05 J (a 0.15 mm rise of the whole robot) — a simulator
// that gains energy on the long leg chains fails this within seconds; contact points slide < 1 mm;
// achilles rods within 0.1 mm of 0.5012 m.
#include <gtest/gtest.h>

#include "romopt/sim/simulate.h"
#include "sim_test_util.h"

using romopt::sim::SimState;
using romopt::sim::Terrain;
using namespace romopt::sim::testing;

namespace {

struct Stats {
  double drift = 0, energy_gain = 0, slide = 0, rod = 0, final_kinetic = 0, min_normal = 1e300;
};

Stats stand(const std::string& robot_name, const nlohmann::json& robot_options, double duration,
            const nlohmann::json& sim_options = nlohmann::json::object()) {
  auto robot = make_robot(robot_name, robot_options);
  auto sim = make_sim("bullet", sim_options);
  sim->load(*robot, Terrain::flat());
  const Eigen::VectorXd q0 = robot->standing_pose();
  sim->set_state(q0, Eigen::VectorXd::Zero(robot->nv()));
  StandingController pd(*robot, q0, 50.0, 2.0);
  const double e0 = energy(*robot, q0, Eigen::VectorXd::Zero(robot->nv()));
  const Eigen::Vector3d p0 = base_position(*robot, q0);
  std::vector<Eigen::Vector3d> c0;
  for (const auto& c : sim->state().contacts) c0.push_back(c.position);
  Stats st;
  const auto loops = robot->loop_closure_constraints();
  romopt::multibody::Data<double> d(robot->model());
  romopt::multibody::ConstraintData<double> cd(robot->model(), loops);
  long step = 0;
  romopt::sim::SimulateOptions opt;
  opt.record_every = 0;
  opt.stop = [&](const SimState& s) {
    if (++step % 20) return false;  // sample every 10 ms
    st.drift = std::max(st.drift, (base_position(*robot, s.q) - p0).norm());
    st.energy_gain = std::max(st.energy_gain, energy(*robot, s.q, s.v) - e0);
    for (size_t i = 0; i < s.contacts.size(); ++i) {
      st.slide = std::max(st.slide, (s.contacts[i].position - c0[i]).head<2>().norm());
      if (s.time > 0.1) st.min_normal = std::min(st.min_normal, s.contacts[i].force.z());
    }
    if (cd.m > 0) {  // rod lengths from the simulated q, with the project's kinematics
      romopt::multibody::computeConstraints<double>(robot->model(), d, loops, cd, s.q);
      st.rod = std::max(st.rod, cd.phi.cwiseAbs().maxCoeff());
    }
    return false;
  };
  romopt::sim::simulate(*sim, [&](const SimState& s) { return pd(s); }, 1000.0, duration, opt);
  const auto& s = sim->state();
  romopt::multibody::forwardKinematics<double>(robot->model(), d, s.q, s.v);
  st.final_kinetic = romopt::multibody::kineticEnergy<double>(robot->model(), d, s.v);
  std::printf("[ %s %.0f s ] pelvis drift %.2e m, energy gain %.2e J, foot slide %.2e m, rod error %.2e m, "
              "final kinetic energy %.2e J, min normal force %.1f N\n",
              robot_name.c_str(), duration, st.drift, st.energy_gain, st.slide, st.rod, st.final_kinetic,
              st.min_normal);
  return st;
}

}  // namespace

TEST(BulletStanding, CassieStandsStillForTenSeconds) {
  const Stats st = stand("cassie", {{"pelvis_height", 0.95}}, 10.0);
  EXPECT_LT(st.drift, 0.01);
  EXPECT_LT(st.energy_gain, 0.05);
  EXPECT_LT(st.slide, 1e-3);
  EXPECT_LT(st.rod, 1e-4);
  EXPECT_LT(st.final_kinetic, 1e-3);
  EXPECT_GT(st.min_normal, 0.0);  // no foot point lifts off
}

TEST(BulletStanding, FiveLinkStandsStill) {
  const Stats st = stand("five_link", {}, 3.0);
  EXPECT_LT(st.drift, 0.01);
  EXPECT_LT(st.energy_gain, 0.05);
  EXPECT_LT(st.slide, 1e-3);
  EXPECT_LT(st.final_kinetic, 1e-3);
}
