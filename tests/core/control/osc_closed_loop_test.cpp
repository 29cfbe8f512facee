// The operational-space controller on Cassie in the Bullet simulator (double support):
//  * standing: CoM and pelvis orientation held after a kick, 3 s; no QP failure;
//  * squatting: the CoM height follows a 0.5 Hz, 4 cm sinusoid;
//  * the QP's contact forces balance gravity and respect the friction pyramid.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "romopt/control/operational_space_controller.h"
#include "romopt/multibody/multibody.h"
#include "romopt/optim/qp_goldfarb_idnani.h"
#include "romopt/plugin/registry.h"
#include "romopt/robot/robot.h"
#include "romopt/sim/simulate.h"

namespace mb = romopt::multibody;
using namespace romopt::control;

#ifdef ROMOPT_HAVE_BULLET

namespace {

struct Setup {
  std::shared_ptr<romopt::robot::Robot> robot;
  std::unique_ptr<OperationalSpaceController> osc;
  int com = -1, pelvis = -1;
  Eigen::Vector3d com0;
  Eigen::VectorXd quat0;
  Eigen::VectorXd q0;
};

Setup make_setup() {
  Setup s;
  s.robot = romopt::plugin::Registry::global().create<romopt::robot::Robot>("cassie", nlohmann::json::object());
  s.osc = std::make_unique<OperationalSpaceController>(s.robot, OscOptions{},
                                                      std::make_unique<romopt::optim::GoldfarbIdnaniQp>());
  const auto& m = s.robot->model();
  s.com = s.osc->add_output(com_output(), OscGains::uniform(3, 10.0, 100.0, 20.0));
  s.pelvis = s.osc->add_output(orientation_output(m.frameId(s.robot->spec().base_link), "pelvis"),
                               OscGains::uniform(3, 2.0, 200.0, 20.0));
  s.osc->set_contacts(s.robot->spec().standing.stance_feet);
  s.q0 = s.robot->standing_pose();
  mb::Data<double> d(m);
  mb::forwardKinematics<double>(m, d, s.q0);
  s.com0 = mb::centerOfMass(m, d);
  s.quat0 = s.q0.segment(3, 4);
  s.osc->set_target(s.com, s.com0, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
  s.osc->set_target(s.pelvis, s.quat0, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
  return s;
}

std::shared_ptr<romopt::sim::Simulator> bullet(const romopt::robot::Robot& robot) {
  auto sim = romopt::plugin::Registry::global().create<romopt::sim::Simulator>("bullet", nlohmann::json::object());
  sim->load(robot, romopt::terrain::Terrain::flat());
  return sim;
}

Eigen::Vector3d com_of(const romopt::robot::Robot& robot, const Eigen::VectorXd& q) {
  mb::Data<double> d(robot.model());
  mb::forwardKinematics<double>(robot.model(), d, q);
  return mb::centerOfMass(robot.model(), d);
}

}  // namespace

TEST(OscClosedLoop, CassieStandsAfterAKick) {
  auto s = make_setup();
  auto sim = bullet(*s.robot);
  Eigen::VectorXd v0 = Eigen::VectorXd::Zero(s.robot->nv());
  v0[0] = 0.05;  // a small push of the pelvis (the contacts take it up)
  v0[1] = -0.03;
  sim->set_state(s.q0, v0);
  double max_qp = 0;
  int failures = 0;
  double max_com_err_late = 0, min_pelvis_z = 1e9;
  Eigen::VectorXd u;
  auto r = romopt::sim::simulate(
      *sim,
      [&](const romopt::sim::SimState& st) {
        const auto& tick = s.osc->compute(st.q, st.v, u);
        failures += tick.fallback;
        max_qp = std::max(max_qp, tick.qp_seconds);
        const double e = (com_of(*s.robot, st.q) - s.com0).norm();
        if (st.time > 2.0) max_com_err_late = std::max(max_com_err_late, e);
        min_pelvis_z = std::min(min_pelvis_z, st.q[2]);
        return u;
      },
      1000.0, 3.0);
  EXPECT_EQ(failures, 0);
  EXPECT_LT(max_com_err_late, 0.01) << "CoM not held";
  EXPECT_GT(min_pelvis_z, s.q0[2] - 0.05);
  const Eigen::VectorXd& qf = r.q.back();
  const Eigen::Quaterniond qa(qf[6], qf[3], qf[4], qf[5]), qb(s.quat0[3], s.quat0[0], s.quat0[1], s.quat0[2]);
  EXPECT_LT(qa.angularDistance(qb), 0.02);
  EXPECT_LT(r.v.back().norm(), 0.05);
}

TEST(OscClosedLoop, CassieSquatsAlongACoMSinusoid) {
  auto s = make_setup();
  auto sim = bullet(*s.robot);
  sim->set_state(s.q0, Eigen::VectorXd::Zero(s.robot->nv()));
  const double A = 0.04, w = 2 * M_PI * 0.5;
  double sq = 0;
  int n = 0, failures = 0;
  Eigen::VectorXd u;
  romopt::sim::simulate(
      *sim,
      [&](const romopt::sim::SimState& st) {
        const double t = st.time;
        // starts at zero velocity: z = z0 − A (1 − cos ωt)
        const Eigen::Vector3d yd = s.com0 - Eigen::Vector3d(0, 0, A * (1 - std::cos(w * t)));
        const Eigen::Vector3d yd_dot(0, 0, -A * w * std::sin(w * t));
        const Eigen::Vector3d yd_ddot(0, 0, -A * w * w * std::cos(w * t));
        s.osc->set_target(s.com, yd, yd_dot, yd_ddot);
        const auto& tick = s.osc->compute(st.q, st.v, u);
        failures += tick.fallback;
        if (t > 1.0) {
          sq += (com_of(*s.robot, st.q) - yd).squaredNorm();
          ++n;
        }
        return u;
      },
      1000.0, 4.0);
  EXPECT_EQ(failures, 0);
  EXPECT_LT(std::sqrt(sq / n), 0.005) << "CoM RMS tracking error";
}

TEST(OscClosedLoop, ContactForcesBalanceGravityWithinFriction) {
  auto s = make_setup();
  Eigen::VectorXd u;
  const auto& tick = s.osc->compute(s.q0, Eigen::VectorXd::Zero(s.robot->nv()), u);
  ASSERT_TRUE(romopt::optim::QpStatus::kSolved == tick.status) << tick.message;
  const double mg = s.robot->model().totalMass() * 9.80665;
  const int npts = static_cast<int>(s.robot->contact_constraints(s.robot->spec().standing.stance_feet, false).contacts.size());
  Eigen::Vector3d total = Eigen::Vector3d::Zero();
  for (int p = 0; p < npts; ++p) {
    const Eigen::Vector3d f = tick.lambda.segment<3>(3 * p);
    total += f;
    EXPECT_GE(f.z(), -1e-9);
    EXPECT_LE(std::abs(f.x()), 0.8 * f.z() + 1e-9);
    EXPECT_LE(std::abs(f.y()), 0.8 * f.z() + 1e-9);
  }
  // at rest: the ground carries the weight up to the CoM acceleration the QP trades for lower
  // torques (the weighted costs are soft: W_u ‖u‖² against W_com ‖ÿ_com‖²; about 1 mm/s² here)
  mb::Data<double> d(s.robot->model());
  mb::forwardKinematics<double>(s.robot->model(), d, s.q0);
  mb::centerOfMass(s.robot->model(), d);
  const Eigen::Vector3d com_acc = mb::centerOfMassJacobian(s.robot->model(), d) * tick.vdot;
  EXPECT_LT(com_acc.norm(), 0.01);
  EXPECT_NEAR(total.z(), mg * (1 + com_acc.z() / 9.80665), 1e-6 * mg);
  EXPECT_NEAR(total.x(), s.robot->model().totalMass() * com_acc.x(), 1e-6 * mg);
}

TEST(OscQp, ForceBlendingBoundsAFootsNormalForce) {
  auto robot = romopt::plugin::Registry::global().create<romopt::robot::Robot>("cassie", nlohmann::json::object());
  OperationalSpaceController osc(robot, OscOptions{}, std::make_unique<romopt::optim::GoldfarbIdnaniQp>());
  const Eigen::VectorXd q0 = robot->standing_pose();
  const int com = osc.add_output(com_output(), OscGains::uniform(3, 10.0, 100.0, 20.0));
  const int pelvis = osc.add_output(orientation_output(robot->model().frameId(robot->spec().base_link), "pelvis"),
                                    OscGains::uniform(3, 2.0, 200.0, 20.0));
  {
    mb::Data<double> d(robot->model());
    mb::forwardKinematics<double>(robot->model(), d, q0);
    osc.set_target(com, mb::centerOfMass(robot->model(), d), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
    osc.set_target(pelvis, q0.segment(3, 4), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
  }
  const auto feet = robot->spec().standing.stance_feet;
  ASSERT_EQ(feet.size(), 2u);
  Eigen::VectorXd u;
  const double mg = robot->model().totalMass() * 9.80665;
  for (double blend : {1.0, 0.2, 0.0}) {
    osc.set_contacts(feet, {1.0, blend});
    const auto& tick = osc.compute(q0, Eigen::VectorXd::Zero(robot->nv()), u);
    ASSERT_EQ(tick.status, romopt::optim::QpStatus::kSolved) << tick.message;
    const int per_foot = static_cast<int>(robot->spec().feet[feet[1]].points.size());
    double fz = 0;
    for (int p = 0; p < per_foot; ++p) fz += tick.lambda[3 * (per_foot + p) + 2];
    EXPECT_LE(fz, blend * per_foot * OscOptions{}.max_normal_force + 1e-6) << "blend " << blend;
    if (blend == 0.0) {
      EXPECT_NEAR(fz, 0.0, 1e-9);
    }
    double fz_all = 0;
    for (int p = 0; p < 2 * per_foot; ++p) fz_all += tick.lambda[3 * p + 2];
    // with some force allowed on both feet the weight is carried (with none, the CoM between the
    // feet cannot be held on one line foot: the QP lets it accelerate)
    if (blend > 0) {
      EXPECT_NEAR(fz_all, mg, 0.01 * mg) << "blend " << blend;
    }
  }
}

TEST(OscQp, EachFootsFrictionConeIsAboutItsOwnGroundNormal) {
  // One foot on ground tilted by 0.8 rad about x (beyond the cone's half-angle atan 0.8 = 0.67
  // rad, so a vertical force is outside that foot's cone), the other flat: every contact force
  // lies in the pyramid about its own foot's normal.
  auto robot = romopt::plugin::Registry::global().create<romopt::robot::Robot>("cassie", nlohmann::json::object());
  OperationalSpaceController osc(robot, OscOptions{}, std::make_unique<romopt::optim::GoldfarbIdnaniQp>());
  const Eigen::VectorXd q0 = robot->standing_pose();
  const int com = osc.add_output(com_output(), OscGains::uniform(3, 10.0, 100.0, 20.0));
  {
    mb::Data<double> d(robot->model());
    mb::forwardKinematics<double>(robot->model(), d, q0);
    osc.set_target(com, mb::centerOfMass(robot->model(), d), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
  }
  const auto feet = robot->spec().standing.stance_feet;
  const Eigen::Vector3d tilted(0.0, -std::sin(0.8), std::cos(0.8)), flat = Eigen::Vector3d::UnitZ();
  EXPECT_THROW(osc.set_contacts(feet, {}, {tilted}), romopt::InputError);
  osc.set_contacts(feet, {}, {tilted, flat});
  Eigen::VectorXd u;
  const auto& tick = osc.compute(q0, Eigen::VectorXd::Zero(robot->nv()), u);
  ASSERT_EQ(tick.status, romopt::optim::QpStatus::kSolved) << tick.message;
  const int per_foot = static_cast<int>(robot->spec().feet[feet[0]].points.size());
  const double mu = OscOptions{}.friction;
  double tilted_normal_force = 0;
  for (int p = 0; p < 2 * per_foot; ++p) {
    const Eigen::Vector3d f = tick.lambda.segment<3>(3 * p);
    const Eigen::Vector3d n = p < per_foot ? tilted : flat;
    const Eigen::Vector3d t1 = (Eigen::Vector3d::UnitX() - n.x() * n).normalized(), t2 = n.cross(t1);
    EXPECT_GE(n.dot(f), -1e-6) << p;
    EXPECT_LE(std::abs(t1.dot(f)), mu * n.dot(f) + 1e-6) << p;
    EXPECT_LE(std::abs(t2.dot(f)), mu * n.dot(f) + 1e-6) << p;
    if (p < per_foot) tilted_normal_force += n.dot(f);
  }
  // the tilted foot still pushes (along its own normal), so the check is not empty
  EXPECT_GT(tilted_normal_force, 1.0);
}

#else
TEST(OscClosedLoop, NeedsBullet) { GTEST_SKIP() << "the bullet simulator plugin is not built"; }
#endif
