// The LIP ROM in Table I bases, the ROM constraint's exact Jacobian, and ∂g/∂θ.
#include <gtest/gtest.h>

#include <random>

#include "romopt/multibody/multibody.h"
#include "romopt/plugin/registry.h"
#include "romopt/trajopt/lip_rom.h"
#include "romopt/trajopt/nominal_gait.h"
#include "romopt/trajopt/walking_problem.h"

namespace {

using namespace romopt::trajopt;
namespace mb = romopt::multibody;

std::shared_ptr<const romopt::robot::Robot> make_robot(const std::string& name) {
  return romopt::plugin::Registry::global().create<romopt::robot::Robot>(name);
}

class LipRomTest : public ::testing::TestWithParam<std::tuple<std::string, int>> {};

// For every Table I basis order the initial ROM is exactly the LIP: y = CoM − stance foot,
// ÿ = (g y1/y3, g y2/y3, 0) (3D) or (g y1/y2, 0) (planar).
TEST_P(LipRomTest, IsExactlyTheLip) {
  const auto [name, order] = GetParam();
  auto robot = make_robot(name);
  const romopt::rom::Rom rom = lip_rom(*robot, {order, order, romopt::rom::Trainable::kBoth});
  const EmbeddingSignals sig(*robot, rom.embedding_signals, 0);
  const auto& model = robot->model();
  mb::Data<double> d(model);
  const auto& foot = robot->spec().feet[0];
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const auto& p : foot.points) c += p.point / static_cast<double>(foot.points.size());
  const bool planar = rom.n_y() == 2;
  for (unsigned seed = 1; seed < 4; ++seed) {
    const Eigen::VectorXd q = mb::randomConfiguration(model, seed);
    mb::forwardKinematics<double>(model, d, q);
    const Eigen::Vector3d rel = mb::centerOfMass<double>(model, d) - mb::pointPosition<double>(model, d, model.frameId(foot.frame), c);
    const Eigen::VectorXd y = rom.y(sig.values(q));
    if (planar) {
      EXPECT_NEAR(y(0), rel.x(), 1e-12);
      EXPECT_NEAR(y(1), rel.z(), 1e-12);
    } else {
      EXPECT_LT((y - rel).norm(), 1e-12);
    }
    const Eigen::VectorXd yd = Eigen::VectorXd::Random(rom.n_y());
    const Eigen::VectorXd ydd = rom.ydd(y, yd, Eigen::VectorXd());
    const double g = 9.80665;
    const double h = y(rom.n_y() - 1);
    EXPECT_NEAR(ydd(0), g * y(0) / h, 1e-12);
    if (!planar) {
      EXPECT_NEAR(ydd(1), g * y(1) / h, 1e-12);
    }
    EXPECT_EQ(ydd(rom.n_y() - 1), 0.0);
  }
}

INSTANTIATE_TEST_SUITE_P(TableI, LipRomTest,
                         ::testing::Values(std::make_tuple("cassie", 2), std::make_tuple("cassie", 4),
                                           std::make_tuple("cassie", 0), std::make_tuple("five_link", 2)));

Eigen::VectorXd perturbed_nominal(const WalkingProblem& p, unsigned seed) {
  Eigen::VectorXd x = nominal_gait(p);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-0.03, 0.03);
  for (int i = 0; i < x.size(); ++i) x(i) += u(rng);
  return x;
}

/// The LIP ROM of `robot` in one of the layouts the walking problem takes: θ = [Θe; Θd] ("both")
/// or Θd alone ("dynamics_only"), and n_τ ROM inputs (ÿ = Θd φd + B τ, B dense, so that the τ
/// variables enter every ROM row).
std::shared_ptr<romopt::rom::Rom> rom_layout(const romopt::robot::Robot& robot, romopt::rom::Trainable trainable,
                                             int n_tau) {
  const romopt::rom::Rom lip = lip_rom(robot, {2, 2, trainable});
  auto rom = std::make_shared<romopt::rom::Rom>(lip.n_y(), n_tau, lip.embedding_basis(), lip.dynamics_basis(), trainable);
  rom->embedding_signals = lip.embedding_signals;
  rom->set_theta_e(lip.theta_e());
  rom->set_theta_d(lip.theta_d());
  Eigen::MatrixXd B(lip.n_y(), n_tau);
  for (int i = 0; i < B.size(); ++i) B(i) = 0.3 + 0.1 * i;
  rom->set_B(B);
  return rom;
}

struct RomLayout {
  romopt::rom::Trainable trainable;
  int n_tau;
};

class LipRomConstraint : public ::testing::TestWithParam<RomLayout> {};

// The ROM rows' Jacobian (third derivatives of the embedding through the basis' motion; the τ
// columns with n_τ > 0) and the θ-Jacobian of those rows (Θd only for dynamics_only) against
// central differences.
TEST_P(LipRomConstraint, JacobiansMatchCentralDifferences) {
  const RomLayout layout = GetParam();
  for (const std::string name : {"five_link", "cassie"}) {
    auto robot = make_robot(name);
    auto rom = rom_layout(*robot, layout.trainable, layout.n_tau);
    ASSERT_EQ(rom->n_theta(), (layout.trainable == romopt::rom::Trainable::kBoth ? rom->n_y() * rom->n_phi_e() : 0) +
                                  rom->n_y() * rom->n_phi_d());
    // move θ off the LIP so every feature matters
    Eigen::VectorXd theta = rom->theta();
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> u(-0.01, 0.01);
    for (int i = 0; i < theta.size(); ++i) theta(i) += u(rng);
    rom->set_theta(theta);
    WalkingOptions o = WalkingOptions::defaults_for(*robot);
    o.knots = 3;
    Task t;
    t.stride_length = 0.2;
    t.duration = 0.4;
    WalkingProblem p(robot, t, o, rom);
    const Eigen::VectorXd x = perturbed_nominal(p, 5);
    const auto rows = p.rom_rows();
    ASSERT_EQ(rows.size(), 3u);
    // x-Jacobian of the ROM rows
    const auto pat = p.jacobian_structure();
    Eigen::VectorXd vals(pat.nnz());
    ASSERT_TRUE(p.jacobian(x, vals));
    Eigen::MatrixXd J = Eigen::MatrixXd::Zero(p.num_constraints(), p.num_variables());
    for (int k = 0; k < pat.nnz(); ++k) J(pat.rows[k], pat.cols[k]) = vals(k);
    Eigen::VectorXd ga(p.num_constraints()), gb(p.num_constraints());
    double worst = 0;
    for (int i = 0; i < x.size(); ++i) {
      const double e = 1e-6;
      Eigen::VectorXd a = x, b = x;
      a(i) += e;
      b(i) -= e;
      ASSERT_TRUE(p.constraints(a, ga));
      ASSERT_TRUE(p.constraints(b, gb));
      for (const auto& [r0, nr] : rows)
        for (int r = r0; r < r0 + nr; ++r) {
          const double fd = (ga(r) - gb(r)) / (2 * e);
          worst = std::max(worst, std::abs(J(r, i) - fd) / std::max(1.0, std::abs(fd)));
        }
    }
    EXPECT_LT(worst, 1e-6) << name;
    // θ-Jacobian
    Eigen::MatrixXd Jt = Eigen::MatrixXd::Zero(p.num_constraints(), rom->n_theta());
    for (const auto& tr : p.rom_parameter_jacobian(x)) Jt(tr.row(), tr.col()) += tr.value();
    worst = 0;
    for (int j = 0; j < rom->n_theta(); j += std::max(1, rom->n_theta() / 60)) {
      const double e = 1e-6;
      auto ra = std::make_shared<romopt::rom::Rom>(*rom), rb = std::make_shared<romopt::rom::Rom>(*rom);
      Eigen::VectorXd ta = theta, tb = theta;
      ta(j) += e;
      tb(j) -= e;
      ra->set_theta(ta);
      rb->set_theta(tb);
      WalkingProblem pa(robot, t, o, ra), pb(robot, t, o, rb);
      ASSERT_TRUE(pa.constraints(x, ga));
      ASSERT_TRUE(pb.constraints(x, gb));
      for (const auto& [r0, nr] : rows)
        for (int r = r0; r < r0 + nr; ++r) {
          const double fd = (ga(r) - gb(r)) / (2 * e);
          worst = std::max(worst, std::abs(Jt(r, j) - fd) / std::max(1.0, std::abs(fd)));
        }
    }
    EXPECT_LT(worst, 1e-6) << name << " (theta)";
  }
}

INSTANTIATE_TEST_SUITE_P(Layouts, LipRomConstraint,
                         ::testing::Values(RomLayout{romopt::rom::Trainable::kBoth, 0},
                                           RomLayout{romopt::rom::Trainable::kDynamicsOnly, 0},
                                           RomLayout{romopt::rom::Trainable::kBoth, 2}),
                         [](const auto& info) {
                           return std::string(info.param.trainable == romopt::rom::Trainable::kBoth ? "Both" : "DynamicsOnly") +
                                  "_tau" + std::to_string(info.param.n_tau);
                         });

}  // namespace

namespace {

// Mirrored signals (paper Appendix B): s_m(q) = s(M q); their tangent derivatives against central
// differences along q ⊕ ε e_k, and v̇-derivatives by linearity.
TEST(EmbeddingSignals, MirroredSignalsAndDerivatives) {
  auto robot = make_robot("cassie");
  const auto& model = robot->model();
  const EmbeddingSignals s(*robot, EmbeddingSignals::paper_signals(*robot), 0);
  const EmbeddingSignals m = s.mirrored();
  const Eigen::VectorXd q = mb::randomConfiguration(model, 9);
  const Eigen::VectorXd v = Eigen::VectorXd::Random(model.nv), vd = Eigen::VectorXd::Random(model.nv);
  SignalMotion a, b;
  m.motion(q, v, vd, a);
  s.motion(robot->mirror_q(q), robot->mirror_v(v), robot->mirror_v(vd), b);
  EXPECT_LT((a.s - b.s).norm(), 1e-14);
  EXPECT_LT((a.sdd - b.sdd).norm(), 1e-12);
  double worst = 0;
  for (int k = 0; k < model.nv; ++k) {
    const double e = 1e-6;
    Eigen::VectorXd dk = Eigen::VectorXd::Zero(model.nv);
    dk(k) = e;
    SignalMotion p, n;
    m.motion(mb::integrate<double>(model, q, dk, 1.0), v, vd, p);
    m.motion(mb::integrate<double>(model, q, -dk, 1.0), v, vd, n);
    worst = std::max(worst, ((p.s - n.s) / (2 * e) - a.ds_dq.col(k)).cwiseAbs().maxCoeff());
    worst = std::max(worst, ((p.sd - n.sd) / (2 * e) - a.dsd_dq.col(k)).cwiseAbs().maxCoeff());
    worst = std::max(worst, ((p.sdd - n.sdd) / (2 * e) - a.dsdd_dq.col(k)).cwiseAbs().maxCoeff());
    m.motion(q, v + dk, vd, p);
    m.motion(q, v - dk, vd, n);
    worst = std::max(worst, ((p.sdd - n.sdd) / (2 * e) - a.dsdd_dv.col(k)).cwiseAbs().maxCoeff());
    worst = std::max(worst, ((p.sd - n.sd) / (2 * e) - a.ds_dq.col(k)).cwiseAbs().maxCoeff());
  }
  EXPECT_LT(worst, 1e-6);
  // the mirrored LIP signal is the CoM relative to the other foot, y flipped
  mb::Data<double> d(model);
  mb::forwardKinematics<double>(model, d, q);
  const auto& foot = robot->spec().feet[1];
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const auto& p : foot.points) c += p.point / static_cast<double>(foot.points.size());
  const Eigen::Vector3d rel = mb::centerOfMass<double>(model, d) - mb::pointPosition<double>(model, d, model.frameId(foot.frame), c);
  EXPECT_NEAR(a.s(0), rel.x(), 1e-3);  // up to the reference model's small asymmetry
  EXPECT_NEAR(a.s(1), -rel.y(), 1e-3);
  EXPECT_NEAR(a.s(2), rel.z(), 1e-3);
}

// The value-only path (a constraint evaluation's) against the full motion, for every signal kind
// and for the mirror.
TEST(EmbeddingSignals, VelocitiesEqualTheMotionsValues) {
  auto robot = make_robot("cassie");
  const auto& model = robot->model();
  const Eigen::VectorXd q = mb::randomConfiguration(model, 4);
  const Eigen::VectorXd v = Eigen::VectorXd::Random(model.nv);
  const EmbeddingSignals all(*robot, {"com_rel_stance_foot", "base_position", "base_height", "joints"}, 1);
  const EmbeddingSignals mirrored = all.mirrored();
  for (const EmbeddingSignals* sig : {&all, &mirrored}) {
    SignalMotion m;
    sig->motion(q, v, Eigen::VectorXd::Zero(model.nv), m);
    Eigen::VectorXd s, sd;
    sig->velocities(q, v, s, sd);
    ASSERT_EQ(s.size(), sig->size());
    EXPECT_LT((s - m.s).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LT((sd - m.sd).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LT((sig->values(q) - m.s).cwiseAbs().maxCoeff(), 1e-12);
  }
}

}  // namespace
