// The Bullet pitfalls, tested rather than hoped away:
//  * a standing Cassie under gravity compensation + joint PD, knocked by a small velocity that the
//    contacts and rods allow, returns to rest and stays put for 10 s: pelvis drift < 1 cm, the
//    closed loop's energy (robot + PD springs) never rises by more than 0.05 J (energy gain on the
//    long leg chains), the toe points slide < 1 mm (slippery feet), the rods hold to 0.1 mm;
//  * in the air (no contact, no torque), the robot's energy does not grow (damping only takes);
//  * on a slope of 0.05 rad the feet stick with μ = 0.1 and slide with μ = 0.03 (friction is
//    modelled, in both directions of the contact plane, and holds below the limit).
//
// The PD (Kp 1000 N·m/rad, Kd 40 N·m·s/rad on every actuated joint, at the simulator's rate) is
// stiff enough for standing on line feet to be stable at all: with Kp ≲ 700 the closed loop has a
// real unstable mode (Kp 200: +2.8 1/s in the project's own rigid-contact linearization, and Bullet
// diverges at that rate), which is physics, not a simulator pitfall (docs/sims.md).
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <random>

#include "romopt/sim/simulate.h"
#include "sim_test_util.h"

using romopt::sim::SimState;
using romopt::terrain::Terrain;
using namespace romopt::sim::testing;
namespace mb = romopt::multibody;

namespace {

/// A velocity the stance contacts and the loop closures allow (J v = 0), of norm `size`.
Eigen::VectorXd feasible_velocity(const romopt::robot::Robot& robot, const Eigen::VectorXd& q, double size,
                                  unsigned seed) {
  const auto cs = robot.contact_constraints(robot.spec().standing.stance_feet, true, q);
  mb::Data<double> d(robot.model());
  mb::ConstraintData<double> cd(robot.model(), cs);
  mb::computeConstraints<double>(robot.model(), d, cs, cd, q);
  const Eigen::MatrixXd N = Eigen::FullPivLU<Eigen::MatrixXd>(cd.J).kernel();
  std::mt19937 rng(seed);
  std::normal_distribution<double> g;
  Eigen::VectorXd c(N.cols());
  for (int i = 0; i < c.size(); ++i) c[i] = g(rng);
  const Eigen::VectorXd v = N * c;
  return size * v / v.norm();
}

struct Stats {
  double drift = 0, offset = 0, energy_gain = 0, slide = 0, rod = 0, final_kinetic = 0, min_normal = 1e300;
};

Stats stand(const std::string& robot_name, const nlohmann::json& robot_options, double duration, double kick) {
  auto robot = make_robot(robot_name, robot_options);
  auto sim = make_sim("bullet");
  sim->load(*robot, Terrain::flat());
  const Eigen::VectorXd q0 = robot->standing_pose();
  const Eigen::VectorXd v0 = feasible_velocity(*robot, q0, kick, 5);
  sim->set_state(q0, v0);
  StandingController pd(*robot, q0, 1000.0, 40.0);
  const double e0 = energy(*robot, q0, v0) + pd.potential(q0);
  const Eigen::Vector3d p0 = base_position(*robot, q0);
  std::vector<Eigen::Vector3d> c0;
  for (const auto& c : sim->state().contacts) c0.push_back(c.position);
  const auto loops = robot->loop_closure_constraints();
  mb::Data<double> d(robot->model());
  mb::ConstraintData<double> cd(robot->model(), loops);
  Stats st;
  long step = 0;
  romopt::sim::SimulateOptions opt;
  opt.record_every = 0;
  opt.stop = [&](const SimState& s) {  // samples every 10 ms (never stops)
    if (++step % 20) return false;
    if (s.time > 1.0) st.drift = std::max(st.drift, (base_position(*robot, s.q) - p0).norm());
    st.energy_gain = std::max(st.energy_gain, energy(*robot, s.q, s.v) + pd.potential(s.q) - e0);
    for (size_t i = 0; i < s.contacts.size(); ++i) {
      st.slide = std::max(st.slide, (s.contacts[i].position - c0[i]).head<2>().norm());
      if (s.time > 0.5) st.min_normal = std::min(st.min_normal, s.contacts[i].force.z());
    }
    if (cd.m > 0) {  // rod lengths from the simulated q, with the project's kinematics
      mb::computeConstraints<double>(robot->model(), d, loops, cd, s.q);
      st.rod = std::max(st.rod, cd.phi.cwiseAbs().maxCoeff());
    }
    return false;
  };
  romopt::sim::simulate(*sim, [&](const SimState& s) { return pd(s); }, 1.0 / sim->time_step(), duration, opt);
  const auto& s = sim->state();
  mb::forwardKinematics<double>(robot->model(), d, s.q, s.v);
  st.final_kinetic = mb::kineticEnergy<double>(robot->model(), d, s.v);
  st.offset = (base_position(*robot, s.q) - p0).norm();
  std::printf("[ %s %.0f s, kick %.2f ] pelvis drift %.2e m (after 1 s), final offset %.2e m, energy gain %.2e J (initial kinetic %.3f J), "
              "foot slide %.2e m, rod error %.2e m, final kinetic %.2e J, min normal force %.1f N\n",
              robot_name.c_str(), duration, kick, st.drift, st.offset, st.energy_gain, energy(*robot, q0, v0) - energy(*robot, q0, 0 * v0),
              st.slide, st.rod, st.final_kinetic, st.min_normal);
  return st;
}

}  // namespace

TEST(BulletStanding, CassieKnockedReturnsToRestAndStaysPutForTenSeconds) {
  const Stats st = stand("cassie", {{"pelvis_height", 0.95}}, 10.0, 0.1);
  EXPECT_LT(st.drift, 0.01);
  EXPECT_LT(st.energy_gain, 0.05);
  EXPECT_LT(st.slide, 1e-3);
  EXPECT_LT(st.rod, 1e-4);
  EXPECT_LT(st.offset, 2e-3);
  EXPECT_LT(st.final_kinetic, 1e-5);
  EXPECT_GT(st.min_normal, 0.0);  // no toe point lifts off
}

TEST(BulletStanding, FiveLinkStandsStill) {
  // not knocked: on two point feet at (nearly) one spot the planar walker is an inverted pendulum
  const Stats st = stand("five_link", {}, 3.0, 0.0);
  EXPECT_LT(st.drift, 1e-4);
  EXPECT_LT(st.energy_gain, 1e-3);
  EXPECT_LT(st.slide, 1e-4);
  EXPECT_LT(st.final_kinetic, 1e-6);
}

TEST(BulletStanding, EnergyDoesNotGrowInFlight) {
  auto robot = make_robot("cassie");
  auto sim = make_sim("bullet");
  sim->load(*robot, Terrain::flat());
  Eigen::VectorXd q = robot->standing_pose();
  q[2] += 5.0;
  // a velocity the rods allow, 1 rad/s-ish on every joint
  const auto loops = robot->loop_closure_constraints();
  mb::Data<double> d(robot->model());
  mb::ConstraintData<double> cd(robot->model(), loops);
  mb::computeConstraints<double>(robot->model(), d, loops, cd, q);
  Eigen::VectorXd v = Eigen::VectorXd::LinSpaced(robot->nv(), -1.0, 1.0);
  v -= cd.J.transpose() * (cd.J * cd.J.transpose()).ldlt().solve(cd.J * v);
  sim->set_state(q, v);
  const double e0 = energy(*robot, q, v);
  double gain = -1e300, rod = 0;
  for (int i = 0; i < 4000; ++i) {  // 2 s
    sim->step(Eigen::VectorXd::Zero(robot->nu()));
    if (i % 20) continue;
    const auto& s = sim->state();
    gain = std::max(gain, energy(*robot, s.q, s.v) - e0);
    mb::computeConstraints<double>(robot->model(), d, loops, cd, s.q);
    rod = std::max(rod, cd.phi.cwiseAbs().maxCoeff());
  }
  std::printf("[ cassie in flight 2 s ] max energy change %.2e J of %.2f J kinetic, rod error %.2e m\n", gain,
              e0 - energy(*robot, q, 0 * v), rod);
  EXPECT_LT(gain, 1e-3);
  EXPECT_LT(rod, 1e-4);
}

TEST(BulletStanding, FeetStickBelowTheFrictionLimitAndSlideAbove) {
  auto robot = make_robot("cassie", {{"pelvis_height", 0.95}});
  const double a = 0.05;  // slope, tan a = 0.050
  // the standing pose turned with the slope: the feet flat on it
  Eigen::VectorXd q = robot->standing_pose();
  const Eigen::Matrix3d R = Eigen::AngleAxisd(-a, Eigen::Vector3d::UnitY()).toRotationMatrix();
  q.head<3>() = R * q.head<3>();
  const Eigen::Quaterniond r(R * Eigen::Quaterniond(q[6], q[3], q[4], q[5]).toRotationMatrix());
  q.segment<4>(3) << r.x(), r.y(), r.z(), r.w();
  StandingController pd(*robot, q, 1000.0, 20.0);
  for (double mu : {0.1, 0.03}) {
    auto sim = make_sim("bullet", {{"friction", mu}});
    sim->load(*robot, Terrain::incline(a));
    sim->set_state(q, Eigen::VectorXd::Zero(robot->nv()));
    const Eigen::Vector3d c0 = sim->state().contacts[0].position;
    romopt::sim::simulate(*sim, [&](const SimState& s) { return pd(s); }, 1.0 / sim->time_step(), 2.0,
                          {.record_every = 0, .stop = {}, .actuation = {}});
    const double slide = (sim->state().contacts[0].position - c0).norm();
    std::printf("[ slope %.2f rad, mu %.2f ] toe point moved %.2e m in 2 s\n", a, mu, slide);
    if (mu > std::tan(a))
      EXPECT_LT(slide, 1e-3) << "mu " << mu;
    else
      EXPECT_GT(slide, 0.05) << "mu " << mu;
  }
}
