// The standard bases of romopt::rom (core classes): feature families, order, counts and exact
// derivatives vs central differences.
#include <gtest/gtest.h>

#include <Eigen/SVD>
#include <cmath>

#include "basis_check.h"
#include "romopt/common/error.h"
#include "romopt/rom/bases.h"

using namespace romopt::rom;
using romopt::rom::testing::check_basis_at;
using romopt::rom::testing::random_vector;

namespace {
long binom(int n, int k) {
  long r = 1;
  for (int i = 1; i <= k; ++i) r = r * (n - k + i) / i;
  return r;
}
}  // namespace

TEST(MonomialSet, GradedOrderIsDocumented) {
  const auto e = internal::MonomialSet::graded(2, 2);
  const std::vector<std::vector<int>> want = {{0, 0}, {1, 0}, {0, 1}, {2, 0}, {1, 1}, {0, 2}};
  EXPECT_EQ(e, want);
  const auto e3 = internal::MonomialSet::graded(3, 2);
  ASSERT_EQ(e3.size(), 10u);
  EXPECT_EQ(e3[4], (std::vector<int>{2, 0, 0}));
  EXPECT_EQ(e3[5], (std::vector<int>{1, 1, 0}));
  EXPECT_EQ(e3[9], (std::vector<int>{0, 0, 2}));
}

TEST(MonomialBasis, CountsAreBinomial) {
  for (int n : {1, 2, 6, 13})
    for (int order : {0, 1, 2, 4}) {
      MonomialBasis b(n, order);
      EXPECT_EQ(b.size(), binom(n + order, order)) << n << " " << order;
    }
  // Paper: monomials of q7..q19 (13 inputs) up to 2nd / 4th order.
  EXPECT_EQ(MonomialBasis(19, 2, {6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18}).size(), 105);
  EXPECT_EQ(MonomialBasis(6, 4).size(), 210);
}

TEST(MonomialBasis, ValuesMatchExponents) {
  MonomialBasis b(4, 3, {3, 1}, {"a", "b"});
  Eigen::Vector4d x(0.3, -1.7, 9.0, 0.8);
  const Eigen::VectorXd phi = b.values(x);
  const auto& ex = b.exponents();
  for (int k = 0; k < b.size(); ++k)
    EXPECT_NEAR(phi[k], std::pow(x[3], ex[k][0]) * std::pow(x[1], ex[k][1]), 1e-14);
  const auto names = b.feature_names();
  EXPECT_EQ(names[0], "1");
  EXPECT_EQ(names[1], "a");
  EXPECT_EQ(names[2], "b");
  EXPECT_EQ(names[4], "a*b");
  EXPECT_EQ(names[6], "a^3");
  const auto d = b.description();
  EXPECT_EQ(d["exponents"].size(), 10u);
  EXPECT_EQ(d["indices"], (std::vector<int>{3, 1}));
  // Unused inputs have zero Jacobian columns.
  const Eigen::MatrixXd J = b.jacobian_matrix(x);
  EXPECT_EQ(J.col(0).norm(), 0.0);
  EXPECT_EQ(J.col(2).norm(), 0.0);
}

TEST(MonomialBasis, DerivativesMatchFiniteDifferences) {
  std::mt19937 rng(1);
  for (int order : {0, 1, 2, 3, 4}) {
    MonomialBasis b(5, order, {0, 2, 3, 4});
    for (int t = 0; t < 5; ++t) check_basis_at(b, random_vector(5, rng, -1.5, 1.5), random_vector(5, rng, -2, 2));
  }
  // At exact zeros (0^0, 0^1 paths).
  MonomialBasis b(3, 4);
  check_basis_at(b, Eigen::Vector3d(0, 0.5, 0), Eigen::Vector3d(1, -1, 2));
}

TEST(MonomialBasis, BadOptionsThrowInputError) {
  EXPECT_THROW(MonomialBasis(3, -1), romopt::InputError);
  EXPECT_THROW(MonomialBasis(3, 2, {0, 3}), romopt::InputError);
  EXPECT_THROW(MonomialBasis(3, 2, {1, 1}), romopt::InputError);
  EXPECT_THROW(MonomialBasis(3, 2, {}, {"a"}), romopt::InputError);
  try {
    MonomialBasis(3, 2, {0, 5});
    FAIL();
  } catch (const romopt::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("indices/1"), std::string::npos) << e.what();
  }
}

TEST(TrigonometricBasis, FamilyAndCount) {
  // One variable, order 2, independent: 1, s, c, s², s·c (no c²).
  TrigonometricBasis b(1, 2);
  ASSERT_EQ(b.size(), 5);
  const double x = 0.7;
  const Eigen::VectorXd phi = b.values(Eigen::VectorXd::Constant(1, x));
  const double s = std::sin(x), c = std::cos(x);
  EXPECT_NEAR(phi[0], 1, 1e-15);
  EXPECT_NEAR(phi[1], s, 1e-15);
  EXPECT_NEAR(phi[2], c, 1e-15);
  EXPECT_NEAR(phi[3], s * s, 1e-15);
  EXPECT_NEAR(phi[4], s * c, 1e-15);
  TrigonometricBasis full(1, 2, {}, false);
  EXPECT_EQ(full.size(), 6);
  // Two variables order 2 independent: graded over 4 variables, 15 minus c0², c1² = 13.
  EXPECT_EQ(TrigonometricBasis(2, 2).size(), 13);
  const auto d = TrigonometricBasis(2, 2).description();
  EXPECT_EQ(d["sin_exponents"].size(), 13u);
  EXPECT_EQ(d["features"][1], "sin(x0)");
}

TEST(TrigonometricBasis, IndependentFamilyHasFullRank) {
  // Sample the features at many points: the matrix of values has full column rank.
  TrigonometricBasis b(2, 3);
  std::mt19937 rng(3);
  Eigen::MatrixXd A(200, b.size());
  for (int r = 0; r < A.rows(); ++r) A.row(r) = b.values(random_vector(2, rng, -3, 3)).transpose();
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(A);
  EXPECT_GT(svd.singularValues().minCoeff() / svd.singularValues().maxCoeff(), 1e-6);
}

TEST(TrigonometricBasis, DerivativesMatchFiniteDifferences) {
  std::mt19937 rng(2);
  for (bool ind : {true, false})
    for (int order : {1, 2, 3}) {
      TrigonometricBasis b(4, order, {1, 3, 0}, ind);
      for (int t = 0; t < 4; ++t) check_basis_at(b, random_vector(4, rng, -3, 3), random_vector(4, rng, -2, 2));
    }
}

TEST(LipDynamicsBasis, ClosedForm3D) {
  const double g = 9.80665;
  LipDynamicsBasis b;
  ASSERT_EQ(b.input_size(), 6);
  ASSERT_EQ(b.size(), 2);
  Eigen::VectorXd z(6), zd(6);
  z << 0.1, -0.05, 0.9, 0.4, 0.2, -0.1;
  zd << 0.4, 0.2, -0.1, 1.0, -0.5, 0.3;
  const Eigen::VectorXd phi = b.values(z);
  EXPECT_NEAR(phi[0], g * 0.1 / 0.9, 1e-14);
  EXPECT_NEAR(phi[1], g * -0.05 / 0.9, 1e-14);
  // d²/dt² (g a/h) with ä = ḧ = 0: g(−2 ȧ ḣ/h² + 2 a ḣ²/h³).
  const Eigen::VectorXd s = b.second_order_term(z, zd);
  EXPECT_NEAR(s[0], g * (-2 * 0.4 * -0.1 / 0.81 + 2 * 0.1 * 0.01 / 0.729), 1e-12);
  const Eigen::MatrixXd J = b.jacobian_matrix(z);
  EXPECT_NEAR(J(0, 0), g / 0.9, 1e-14);
  EXPECT_NEAR(J(0, 2), -g * 0.1 / 0.81, 1e-13);
  EXPECT_EQ(J.rightCols(3).norm(), 0.0);  // no velocity dependence
  std::mt19937 rng(4);
  for (int t = 0; t < 5; ++t) {
    Eigen::VectorXd x = random_vector(6, rng);
    x[2] = 0.6 + 0.5 * std::abs(x[2]);
    check_basis_at(b, x, random_vector(6, rng));
  }
}

TEST(LipDynamicsBasis, ClosedForm2DAndBadOptions) {
  LipDynamicsBasis b(2, 9.81);
  ASSERT_EQ(b.input_size(), 4);
  ASSERT_EQ(b.size(), 1);
  EXPECT_NEAR(b.values(Eigen::Vector4d(0.2, 0.8, 1, 1))[0], 9.81 * 0.25, 1e-14);
  check_basis_at(b, Eigen::Vector4d(0.2, 0.8, 0.3, -0.2), Eigen::Vector4d(0.3, -0.2, 0.5, 0.1));
  EXPECT_THROW(LipDynamicsBasis(4), romopt::InputError);
  EXPECT_FALSE(std::isfinite(b.values(Eigen::Vector4d(0.2, 0.0, 0, 0))[0]));
}

TEST(CompositeBasis, ConcatenatesParts) {
  auto lip = std::make_shared<LipDynamicsBasis>(3);
  auto mono = std::make_shared<MonomialBasis>(6, 2);
  CompositeBasis c({{lip, "lip_dynamics", {}}, {mono, "monomial", {{"input_size", 6}}}});
  ASSERT_EQ(c.size(), 2 + 28);
  EXPECT_EQ(c.offset(1), 2);
  std::mt19937 rng(5);
  Eigen::VectorXd z = random_vector(6, rng);
  z[2] = 1.0;
  const Eigen::VectorXd zd = random_vector(6, rng);
  EXPECT_EQ(c.values(z).head(2), lip->values(z));
  EXPECT_EQ(c.values(z).tail(28), mono->values(z));
  check_basis_at(c, z, zd);
  const auto names = c.feature_names();
  EXPECT_EQ(names[0], "lip_dynamics:g*y1/y3");
  EXPECT_EQ(names[2], "monomial:1");
  EXPECT_EQ(c.description()["parts"][1]["offset"], 2);
  // Same type twice: prefixed with the part index.
  CompositeBasis c2({{mono, "", {}}, {mono, "", {}}});
  EXPECT_EQ(c2.feature_names()[28], "monomial#1:1");
  EXPECT_THROW(CompositeBasis({{lip, "", {}}, {std::make_shared<MonomialBasis>(5, 1), "", {}}}), romopt::InputError);
  EXPECT_THROW(CompositeBasis(std::vector<CompositeBasis::Part>{}), romopt::InputError);
}

// ---------------------------------------------------------------------------------------------
// motion(): φ̇, φ̈ and their exact derivatives (third derivatives of φ).
using romopt::rom::testing::check_motion_at;
using romopt::rom::testing::rel_err;

namespace {
void check_motion_random(const Basis& b, std::mt19937& rng, int trials, double lo = -1.5, double hi = 1.5) {
  for (int t = 0; t < trials; ++t) {
    SCOPED_TRACE("trial " + std::to_string(t));
    check_motion_at(b, random_vector(b.input_size(), rng, lo, hi), random_vector(b.input_size(), rng, -2, 2),
                    random_vector(b.input_size(), rng, -2, 2));
  }
}
}  // namespace

TEST(BasisMotion, Monomial) {
  std::mt19937 rng(11);
  for (int order : {0, 1, 2, 3, 4}) {
    SCOPED_TRACE("order " + std::to_string(order));
    check_motion_random(MonomialBasis(6, order, {4, 0, 2, 5}), rng, 3);
  }
  check_motion_random(MonomialBasis(5, 2), rng, 3);
  check_motion_random(MonomialBasis(3, 5), rng, 2);
  // Exact zeros in x (0^0, 0^1, ...) and in the velocities.
  MonomialBasis b(3, 4);
  check_motion_at(b, Eigen::Vector3d(0, 0.5, 0), Eigen::Vector3d(1, -1, 2), Eigen::Vector3d(0.5, 0, -1));
  check_motion_at(b, Eigen::Vector3d(0.3, 0, -0.7), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
  // Zero velocity and acceleration: φ̇ = φ̈ = 0 and no second derivatives.
  const BasisMotion m = b.motion_at(Eigen::Vector3d(0.3, 0.2, -0.7), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
  EXPECT_EQ(m.phidot.norm(), 0.0);
  EXPECT_EQ(m.phiddot.norm(), 0.0);
  EXPECT_EQ(m.dphidot_dx.norm(), 0.0);
  EXPECT_EQ(m.dphiddot_dx.norm(), 0.0);
}

TEST(BasisMotion, MonomialClosedForm) {
  // φ = a² b along the path: φ̈ = 2ȧ²b + 2aäb + 4aȧḃ + a²b̈.
  MonomialBasis b(2, 3);
  const auto& ex = b.exponents();
  int k = 0;
  while (ex[k] != std::vector<int>{2, 1}) ++k;
  const double a = 0.7, bb = -1.3, ad = 0.4, bd = 0.9, add = -0.6, bdd = 1.1;
  const BasisMotion m = b.motion_at(Eigen::Vector2d(a, bb), Eigen::Vector2d(ad, bd), Eigen::Vector2d(add, bdd));
  EXPECT_NEAR(m.phi[k], a * a * bb, 1e-15);
  EXPECT_NEAR(m.phidot[k], 2 * a * ad * bb + a * a * bd, 1e-15);
  EXPECT_NEAR(m.phiddot[k], 2 * ad * ad * bb + 2 * a * add * bb + 4 * a * ad * bd + a * a * bdd, 1e-14);
  // ∂φ̈/∂a = 2äb + 4ȧḃ + 2ab̈,  ∂φ̈/∂b = 2ȧ² + 2aä.
  EXPECT_NEAR(m.dphiddot_dx(k, 0), 2 * add * bb + 4 * ad * bd + 2 * a * bdd, 1e-14);
  EXPECT_NEAR(m.dphiddot_dx(k, 1), 2 * ad * ad + 2 * a * add, 1e-14);
}

TEST(BasisMotion, Trigonometric) {
  std::mt19937 rng(12);
  for (bool ind : {true, false})
    for (int order : {1, 2, 3, 4}) {
      SCOPED_TRACE("order " + std::to_string(order) + (ind ? " independent" : " full"));
      check_motion_random(TrigonometricBasis(4, order, {1, 3, 0}, ind), rng, 2, -3, 3);
    }
}

TEST(BasisMotion, LipDynamics) {
  std::mt19937 rng(13);
  for (int dim : {2, 3}) {
    LipDynamicsBasis b(dim, 9.81);
    for (int t = 0; t < 4; ++t) {
      Eigen::VectorXd x = random_vector(2 * dim, rng);
      x[dim - 1] = 0.6 + 0.5 * std::abs(x[dim - 1]);
      check_motion_at(b, x, random_vector(2 * dim, rng), random_vector(2 * dim, rng));
    }
  }
}

TEST(BasisMotion, CompositeOfLipAndMonomialStacksParts) {
  auto lip = std::make_shared<LipDynamicsBasis>(3);
  auto mono = std::make_shared<MonomialBasis>(6, 2, std::vector<int>{2, 0, 4});
  auto c = std::make_shared<CompositeBasis>(
      std::vector<CompositeBasis::Part>{{lip, "lip_dynamics", {}}, {mono, "monomial", {}}});
  std::mt19937 rng(14);
  check_motion_random(*c, rng, 4, 0.5, 1.5);
  const Eigen::VectorXd x = random_vector(6, rng, 0.5, 1.5), xd = random_vector(6, rng), xdd = random_vector(6, rng);
  const BasisMotion mc = c->motion_at(x, xd, xdd), ml = lip->motion_at(x, xd, xdd), mm = mono->motion_at(x, xd, xdd);
  EXPECT_EQ(mc.phiddot.head(2), ml.phiddot);
  EXPECT_EQ(mc.phiddot.tail(mono->size()), mm.phiddot);
  EXPECT_EQ(mc.dphiddot_dx.topRows(2), ml.dphiddot_dx);
  EXPECT_EQ(mc.dphiddot_dx.bottomRows(mono->size()), mm.dphiddot_dx);
  // Nested: a composite of composites (per-depth scratch).
  CompositeBasis cc({{c, "composite", {}}, {std::make_shared<TrigonometricBasis>(6, 2, std::vector<int>{1}), "", {}}, {c, "", {}}});
  check_motion_random(cc, rng, 2, 0.5, 1.5);
}

TEST(BasisMotion, MirroredUsesTheSignedPermutation) {
  SignedPermutation M{{2, 0, 1, 4, 3, 5}, {1, -1, 1, -1, 1, -1}};
  auto mono = std::make_shared<MonomialBasis>(6, 4, std::vector<int>{0, 1, 3});
  MirroredBasis mb(mono, M);
  std::mt19937 rng(15);
  check_motion_random(mb, rng, 3);
  const Eigen::VectorXd x = random_vector(6, rng), xd = random_vector(6, rng), xdd = random_vector(6, rng);
  const BasisMotion mm = mb.motion_at(x, xd, xdd), mo = mono->motion_at(M.apply(x), M.apply(xd), M.apply(xdd));
  EXPECT_EQ(mm.phiddot, mo.phiddot);
  EXPECT_LT(rel_err(mm.dphiddot_dx, mo.dphiddot_dx * M.matrix()), 1e-15);
  EXPECT_LT(rel_err(mm.dphiddot_dxdot, mo.dphiddot_dxdot * M.matrix()), 1e-15);
  // A mirrored composite (LIP heights must stay positive: M keeps index 2's sign).
  auto c = std::make_shared<CompositeBasis>(std::vector<CompositeBasis::Part>{
      {std::make_shared<LipDynamicsBasis>(3), "", {}}, {std::make_shared<MonomialBasis>(6, 2), "", {}}});
  MirroredBasis mc(c, SignedPermutation{{1, 0, 2, 4, 3, 5}, {-1, 1, 1, 1, -1, 1}});
  check_motion_random(mc, rng, 3, 0.5, 1.5);
}

namespace {
// A basis that does not implement motion().
class NoMotionBasis final : public Basis {
 public:
  int input_size() const override { return 1; }
  int size() const override { return 1; }
  void eval(const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> phi) const override { phi = x; }
  void jacobian(const Eigen::Ref<const Eigen::VectorXd>&, Eigen::Ref<Eigen::MatrixXd> d) const override { d.setOnes(); }
  void second_order(const Eigen::Ref<const Eigen::VectorXd>&, const Eigen::Ref<const Eigen::VectorXd>&,
                    Eigen::Ref<Eigen::VectorXd> o) const override {
    o.setZero();
  }
  nlohmann::json description() const override {
    return {{"type", "no_motion"}, {"input_size", 1}, {"size", 1}, {"features", {"x0"}}};
  }
};
}  // namespace

TEST(BasisMotion, DefaultThrowsInputErrorNamingTheBasis) {
  NoMotionBasis b;
  const Eigen::VectorXd x = Eigen::VectorXd::Zero(1);
  BasisMotion m;
  try {
    b.motion(x, x, x, m);
    FAIL() << "no exception";
  } catch (const romopt::InputError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("no_motion"), std::string::npos) << msg;
    EXPECT_NE(msg.find("trajectory optimization"), std::string::npos) << msg;
  }
  // Also through a composite (the scratch depth recovers after the throw).
  auto nm = std::make_shared<NoMotionBasis>();
  CompositeBasis c({{std::make_shared<MonomialBasis>(1, 2), "", {}}, {nm, "", {}}});
  EXPECT_THROW(c.motion(x, x, x, m), romopt::InputError);
  check_motion_at(MonomialBasis(1, 3), Eigen::VectorXd::Constant(1, 0.3), Eigen::VectorXd::Constant(1, -0.5),
                  Eigen::VectorXd::Constant(1, 0.8));
}
