// Was MuJoCo's model generated right? An independent engine check of the MJCF built from the
// robot spec against romopt's multibody (mass, centre of mass, M(q) with armature, bias forces,
// contact points, rod lengths) at random states, through the plugin's own state conversion —
// which the bias check also tests (MuJoCo's free joint: world-frame linear velocity; romopt's:
// base-frame). Then a 10 s stand and MuJoCo's failures as romopt errors.
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <random>

#include "mujoco_simulator.h"
#include "romopt/common/error.h"
#include "romopt/multibody/multibody.h"
#include "romopt/sim/simulate.h"
#include "sim_test_util.h"

using romopt::sim::SimState;
using romopt::terrain::Terrain;
using romopt::sim::mujoco_internal::MujocoOptions;
using romopt::sim::mujoco_internal::MujocoSimulator;
using namespace romopt::sim::testing;
namespace mb = romopt::multibody;

namespace {

/// A random state: joints uniform within their limits, random base pose, random v.
void random_state(const romopt::robot::Robot& robot, unsigned seed, Eigen::VectorXd& q, Eigen::VectorXd& v) {
  q = mb::randomConfiguration(robot.model(), seed);
  std::mt19937 rng(seed + 100);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  v.resize(robot.nv());
  for (int k = 0; k < robot.nv(); ++k) v[k] = U(rng);
}

class MujocoModel : public ::testing::TestWithParam<std::string> {};

}  // namespace

TEST_P(MujocoModel, MassCentreOfMassMassMatrixAndBiasAgreeWithTheMultibodyModel) {
  auto robot = make_robot(GetParam());
  MujocoSimulator sim(MujocoOptions{});
  sim.load(*robot, Terrain::flat());
  const mjModel* m = sim.mj_model();
  mjData* d = sim.mj_data();
  const auto& model = robot->model();
  EXPECT_NEAR(mj_getTotalmass(m), model.totalMass(), 1e-12 * model.totalMass());
  const bool floating = robot->spec().base_type == romopt::robot::BaseType::kFloating;
  const int nv = robot->nv();
  double worst_M = 0, worst_h = 0, worst_c = 0;
  for (unsigned seed = 0; seed < 8; ++seed) {
    Eigen::VectorXd q, v;
    random_state(*robot, seed, q, v);
    mj_resetData(m, d);
    sim.to_mujoco(q, v, d->qpos, d->qvel);
    mj_forward(m, d);
    Eigen::MatrixXd Mmj(nv, nv);
    mj_fullM(m, Mmj.data(), d->qM);  // symmetric: row/column major alike
    const Eigen::Map<const Eigen::VectorXd> hmj(d->qfrc_bias, nv);
    // v_mj = T v with T = diag(R, I) (floating base); τ = Tᵀ τ_mj; v̇_mj = T v̇ + Ṫ v
    Eigen::MatrixXd T = Eigen::MatrixXd::Identity(nv, nv);
    Eigen::VectorXd Tdot_v = Eigen::VectorXd::Zero(nv);
    if (floating) {
      const Eigen::Matrix3d R = Eigen::Quaterniond(q[6], q[3], q[4], q[5]).normalized().toRotationMatrix();
      T.topLeftCorner<3, 3>() = R;
      Tdot_v.head<3>() = R * v.segment<3>(3).cross(v.head<3>());
    }
    mb::Data<double> md(model);
    const Eigen::MatrixXd M = mb::crba<double>(model, md, q);
    Eigen::VectorXd h = mb::bias<double>(model, md, q, v);
    for (int k = 0; k < nv; ++k) h[k] -= model.v_damping[k] * v[k];  // MuJoCo's bias has no damping
    const Eigen::MatrixXd Mt = T.transpose() * Mmj * T;
    const Eigen::VectorXd ht = T.transpose() * (hmj + Mmj * Tdot_v);
    worst_M = std::max(worst_M, (Mt - M).norm() / M.norm());
    worst_h = std::max(worst_h, (ht - h).norm() / h.norm());
    mb::forwardKinematics<double>(model, md, q);
    const Eigen::Vector3d c = mb::centerOfMass<double>(model, md);
    worst_c = std::max(worst_c, (Eigen::Vector3d(d->subtree_com[0], d->subtree_com[1], d->subtree_com[2]) - c).norm());
    // the state conversion round trip (romopt → qpos/qvel → romopt)
    Eigen::VectorXd q2, v2;
    sim.from_mujoco(d->qpos, d->qvel, q2, v2);
    Eigen::VectorXd qn = q;
    if (floating) qn.segment<4>(3).normalize();
    EXPECT_LT((q2 - qn).norm(), 1e-14);
    EXPECT_LT((v2 - v).norm(), 1e-14);
    // the contact spheres sit at the spec's contact points
    sim.set_state(q, v);
    const auto points = robot->spec().contact_points();
    const auto frames = robot->contact_frame_ids();
    for (size_t i = 0; i < points.size(); ++i)
      EXPECT_LT((sim.state().contacts[i].position - mb::pointPosition<double>(model, md, frames[i], points[i].point)).norm(),
                1e-12)
          << points[i].name;
  }
  std::printf("[ %s ] relative error M %.1e, bias %.1e; CoM %.1e m\n", GetParam().c_str(), worst_M, worst_h, worst_c);
  // the five-link's point masses carry 1e-9 kg·m² of inertia in MuJoCo (it needs positive inertia)
  EXPECT_LT(worst_M, 1e-8);
  EXPECT_LT(worst_h, 1e-8);
  EXPECT_LT(worst_c, 1e-12);
}

TEST_P(MujocoModel, RodsHaveTheirLengthAtTheStandingPose) {
  auto robot = make_robot(GetParam());
  const auto& loops = robot->spec().loop_closures;
  if (loops.empty()) GTEST_SKIP() << "no loop closures";
  MujocoSimulator sim(MujocoOptions{});
  sim.load(*robot, Terrain::flat());
  const mjModel* m = sim.mj_model();
  mjData* d = sim.mj_data();
  ASSERT_EQ(m->ntendon, static_cast<int>(loops.size()));
  ASSERT_EQ(m->neq, static_cast<int>(loops.size()));
  mj_resetData(m, d);
  sim.to_mujoco(robot->standing_pose(), Eigen::VectorXd::Zero(robot->nv()), d->qpos, d->qvel);
  mj_forward(m, d);
  for (int i = 0; i < m->ntendon; ++i) {
    EXPECT_NEAR(d->ten_length[i], loops[i].distance, 1e-9) << loops[i].name;
    // the equality's residual: length − length0 − eq_data[0] = 0
    EXPECT_NEAR(d->ten_length[i] - m->tendon_length0[i] - m->eq_data[i * mjNEQDATA], 0.0, 1e-9);
  }
}

INSTANTIATE_TEST_SUITE_P(Mujoco, MujocoModel, ::testing::Values("cassie", "five_link"));

// The springy Cassie's MJCF: every spec spring is a MuJoCo joint spring with the spec's stiffness
// and rest angle, and MuJoCo's passive force on it is −k (q − q_ref) − d q̇ at random states (the
// fixed model has none of it).
TEST(MujocoSprings, TheSpringyCassiesSpringsAreMujocosJointSprings) {
  auto robot = make_robot("cassie", {{"springs", "free"}});
  const auto& spec = robot->spec();
  MujocoSimulator sim(MujocoOptions{});
  sim.load(*robot, Terrain::flat());
  const mjModel* m = sim.mj_model();
  mjData* d = sim.mj_data();
  EXPECT_NEAR(mj_getTotalmass(m), robot->model().totalMass(), 1e-9);
  int springs = 0;
  for (unsigned seed = 0; seed < 4; ++seed) {
    Eigen::VectorXd q, v;
    random_state(*robot, seed, q, v);
    mj_resetData(m, d);
    sim.to_mujoco(q, v, d->qpos, d->qvel);
    mj_forward(m, d);
    for (const auto& jt : spec.joints) {
      const int id = mj_name2id(m, mjOBJ_JOINT, jt.name.c_str());
      ASSERT_GE(id, 0) << jt.name;
      const int dof = m->jnt_dofadr[id];
      EXPECT_EQ(m->jnt_stiffness[id], jt.stiffness) << jt.name;
      if (jt.stiffness == 0) continue;
      if (seed == 0) ++springs;
      EXPECT_EQ(m->qpos_spring[m->jnt_qposadr[id]], jt.spring_reference) << jt.name;
      const double expected = -jt.stiffness * (q[jt.q_index] - jt.spring_reference) - jt.damping * v[jt.v_index];
      EXPECT_NEAR(d->qfrc_passive[dof], expected, 1e-9 * (1 + std::abs(expected))) << jt.name << " seed " << seed;
    }
  }
  EXPECT_EQ(springs, 4);
  EXPECT_EQ(spec.stiffness.size(), spec.nv);
  auto fixed = make_robot("cassie");
  EXPECT_FALSE(fixed->spec().has_springs());
}

TEST(MujocoStanding, CassieStandsTenSecondsAndTheRodsHold) {
  // static torques + joint PD (Kp 1000, Kd 40: stable on line feet, docs/sims.md), knocked by a
  // small base velocity; 10 s
  auto robot = make_robot("cassie", {{"pelvis_height", 0.95}});
  MujocoSimulator sim(MujocoOptions{});
  sim.load(*robot, Terrain::flat());
  const Eigen::VectorXd stand = robot->standing_pose();
  Eigen::VectorXd v0 = Eigen::VectorXd::Zero(robot->nv());
  v0[0] = 0.05;
  sim.set_state(stand, v0);
  StandingController pd(*robot, stand, 1000.0, 40.0);
  std::vector<Eigen::Vector3d> toe0;
  double max_dev = 0.0, max_rod = 0.0, min_fz = 1e9;
  const auto r = romopt::sim::simulate(
      sim, [&](const SimState& s) { return pd(s); }, 1.0 / sim.time_step(), 10.0,
      {.record_every = 0, .stop = [&](const SimState& s) {
         max_dev = std::max(max_dev, (s.q.head<3>() - stand.head<3>()).norm());
         const mjModel* m = sim.mj_model();
         for (int i = 0; i < m->ntendon; ++i)
           max_rod = std::max(max_rod, std::abs(sim.mj_data()->ten_length[i] - robot->spec().loop_closures[i].distance));
         if (s.time > 1.0)
           for (const auto& c : s.contacts) min_fz = std::min(min_fz, c.force.z());
         if (toe0.empty() && s.time >= 1.0)
           for (const auto& c : s.contacts) toe0.push_back(c.position);
         return false;
       },
       .actuation = {}});
  EXPECT_EQ(r.steps, 20000);
  const SimState& s = sim.state();
  double slide = 0.0;
  for (size_t i = 0; i < s.contacts.size(); ++i) slide = std::max(slide, (s.contacts[i].position - toe0[i]).head<2>().norm());
  const double ke = energy(*robot, s.q, s.v) - energy(*robot, s.q, Eigen::VectorXd::Zero(robot->nv()));
  std::printf("[ cassie standing 10 s ] pelvis max deviation %.2e m, final %.2e m; rods within %.1e m; toes slide "
              "%.1e m after 1 s; min toe force %.0f N; final kinetic energy %.1e J\n",
              max_dev, (s.q.head<3>() - stand.head<3>()).norm(), max_rod, slide, min_fz, ke);
  EXPECT_LT(max_dev, 0.02);
  EXPECT_LT((s.q.head<3>() - stand.head<3>()).norm(), 0.01);
  EXPECT_LT(max_rod, 1e-3);  // soft equality (equality_solref 2 ms): sub-millimetre
  EXPECT_LT(slide, 1e-4);  // noslip_iterations 10 (without: 0.8 mm in 4 s)
  EXPECT_GT(min_fz, 10.0);
  EXPECT_LT(ke, 1e-3);
}

TEST(MujocoErrors, ADivergedStateIsARomoptErrorNotAnAbort) {
  auto robot = make_robot("five_link");
  MujocoSimulator sim(MujocoOptions{});
  sim.load(*robot, Terrain::flat());
  Eigen::VectorXd v = Eigen::VectorXd::Zero(robot->nv());
  v[3] = 1e12;  // MuJoCo's bad-qvel check (> 1e10) resets its data
  sim.set_state(robot->standing_pose(), v);
  try {
    sim.step(Eigen::VectorXd::Zero(robot->nu()));
    FAIL() << "no error";
  } catch (const romopt::StudyError& e) {
    EXPECT_NE(std::string(e.what()).find("mujoco"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("qvel"), std::string::npos) << e.what();
  }
  EXPECT_THROW(sim.step(Eigen::VectorXd::Zero(robot->nu())), romopt::InputError);  // until set_state
  sim.set_state(robot->standing_pose(), Eigen::VectorXd::Zero(robot->nv()));
  sim.step(Eigen::VectorXd::Zero(robot->nu()));
  EXPECT_TRUE(sim.state().q.allFinite());
}

TEST(MujocoErrors, MujocosErrorHandlerThrowsInsteadOfExiting) {
  // MuJoCo's default mju_error exit()s the process; the plugin's handler throws through the engine
  MujocoSimulator sim(MujocoOptions{});  // installs the handlers
  EXPECT_THROW(mju_error("a test error"), romopt::StudyError);
  mju_warning("a test warning");  // remembered, not printed or logged to MUJOCO_LOG.TXT
}

TEST(MujocoErrors, BadOptionsAreInputErrorsAndTheModelIsGenerated) {
  EXPECT_THROW(make_sim("mujoco", {{"integrator", "verlet"}}), romopt::InputError);
  EXPECT_THROW(make_sim("mujoco", {{"contact_solref", {0.0, 1.0}}}), romopt::InputError);
  EXPECT_THROW(make_sim("mujoco", {{"equality_solref", {0.01}}}), romopt::InputError);
  EXPECT_THROW(make_sim("mujoco", {{"contact_solimp", {0.9, 0.95}}}), romopt::InputError);
  EXPECT_THROW(make_sim("mujoco", {{"time_step", 0.1}}), romopt::InputError);
  auto robot = make_robot("cassie");
  MujocoSimulator sim(MujocoOptions{});
  sim.load(*robot, Terrain::incline(0.1));
  EXPECT_NE(sim.mjcf().find("<freejoint"), std::string::npos);
  EXPECT_NE(sim.mjcf().find("<spatial"), std::string::npos);
  EXPECT_EQ(sim.mj_model()->nu, robot->nu());
  EXPECT_EQ(sim.mj_model()->ngeom, 1 + static_cast<int>(robot->spec().contact_points().size()));
  EXPECT_EQ(sim.engine().rfind("mujoco 2.", 0), 0u) << sim.engine();
  romopt::terrain::Terrain two = Terrain::flat();
  two.planes.push_back(two.planes.front());
  EXPECT_THROW(sim.load(*robot, two), romopt::InputError);  // two planes without regions
  // a course: one mesh (convex prism) per tile
  two.planes[0].region = {{-1, 0}, {1, 0}, {1, 1}, {-1, 1}};
  two.planes[1].region = {{-1, -1}, {1, -1}, {1, 0}, {-1, 0}};
  sim.load(*robot, two);
  EXPECT_EQ(sim.mj_model()->nmesh, 2);
  EXPECT_EQ(sim.mj_model()->ngeom, 2 + static_cast<int>(robot->spec().contact_points().size()));
}
