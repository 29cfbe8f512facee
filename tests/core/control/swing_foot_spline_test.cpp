// The swing-foot spline: its defining properties (interpolation, clamped ends, C² at the apex),
// the unique two-piece cubic solved independently, derivatives against central differences, and
// the linear weights a, b, c.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <random>

#include "romopt/common/error.h"
#include "romopt/control/swing_foot_spline.h"

namespace {

using romopt::control::swing_foot_spline_weights;
using romopt::control::SwingFootSpline;
using V3 = Eigen::Vector3d;

SwingFootSpline example() {
  return SwingFootSpline(V3(-0.2, 0.13, 0.01), V3(0.25, 0.1, 0.06), V3(-0.1, 0.0, 1.0), 0.07, 0.35);
}

TEST(SwingFootSpline, InterpolatesAndIsClamped) {
  const SwingFootSpline s = example();
  const double T = s.duration();
  const V3 mid = 0.5 * (s.start() + s.end()) + s.height() * s.normal();
  EXPECT_NEAR(s.normal().norm(), 1.0, 1e-15);
  EXPECT_LT((s.position(0) - s.start()).norm(), 1e-14);
  EXPECT_LT((s.position(T / 2) - mid).norm(), 1e-14);
  EXPECT_LT((s.position(T) - s.end()).norm(), 1e-14);
  EXPECT_LT(s.velocity(0).norm(), 1e-14);
  EXPECT_LT(s.velocity(T).norm(), 1e-14);
  // the C² condition's mid-point velocity
  EXPECT_LT((s.velocity(T / 2) - 1.5 / T * (s.end() - s.start())).norm(), 1e-13);
  // outside [0, T] it holds the end points
  EXPECT_LT((s.position(-1) - s.start()).norm(), 1e-15);
  EXPECT_LT((s.position(T + 1) - s.end()).norm(), 1e-15);
  EXPECT_EQ(s.velocity(T + 1).norm(), 0.0);
  EXPECT_EQ(s.acceleration(-1).norm(), 0.0);
}

TEST(SwingFootSpline, IsTwiceContinuouslyDifferentiableAtTheApex) {
  const SwingFootSpline s = example();
  // the one-sided limits at T/2, from either piece by a first-order Taylor step (error O(e²))
  const double H = s.duration() / 2, e = 1e-7;
  const V3 p_left = s.position(H - e) + e * s.velocity(H - e), p_right = s.position(H + e) - e * s.velocity(H + e);
  const V3 v_left = s.velocity(H - e) + e * s.acceleration(H - e), v_right = s.velocity(H + e) - e * s.acceleration(H + e);
  EXPECT_LT((p_left - p_right).norm(), 1e-11);
  EXPECT_LT((v_left - v_right).norm(), 1e-9);
  EXPECT_LT((s.acceleration(H - e) - s.acceleration(H + e)).norm(), 1e-4);  // jerk jumps: O(e)
  // and the third derivative does jump (it is a spline, not one cubic)
  const V3 jerk_left = (s.acceleration(H - e) - s.acceleration(H - 3 * e)) / (2 * e);
  const V3 jerk_right = (s.acceleration(H + 3 * e) - s.acceleration(H + e)) / (2 * e);
  EXPECT_GT((jerk_left - jerk_right).norm(), 1.0);
}

// The two cubics c0 + c1 t + c2 t² + c3 t³ (t from 0 on each piece) solved from the eight
// conditions, per component; the spline must be the same function.
TEST(SwingFootSpline, EqualsTheUniqueClampedC2Spline) {
  const SwingFootSpline s = example();
  const double T = s.duration(), H = T / 2;
  const V3 mid = 0.5 * (s.start() + s.end()) + s.height() * s.normal();
  Eigen::Matrix<double, 8, 8> A = Eigen::Matrix<double, 8, 8>::Zero();
  auto val = [](double t) { return Eigen::RowVector4d(1, t, t * t, t * t * t); };
  auto der = [](double t) { return Eigen::RowVector4d(0, 1, 2 * t, 3 * t * t); };
  auto dd = [](double t) { return Eigen::RowVector4d(0, 0, 2, 6 * t); };
  A.block<1, 4>(0, 0) = val(0);
  A.block<1, 4>(1, 0) = der(0);
  A.block<1, 4>(2, 0) = val(H);
  A.block<1, 4>(3, 4) = val(0);
  A.block<1, 4>(4, 0) = der(H);
  A.block<1, 4>(4, 4) = -der(0);
  A.block<1, 4>(5, 0) = dd(H);
  A.block<1, 4>(5, 4) = -dd(0);
  A.block<1, 4>(6, 4) = val(H);
  A.block<1, 4>(7, 4) = der(H);
  for (int d = 0; d < 3; ++d) {
    Eigen::Matrix<double, 8, 1> rhs;
    rhs << s.start()(d), 0, mid(d), mid(d), 0, 0, s.end()(d), 0;
    const Eigen::Matrix<double, 8, 1> c = A.fullPivLu().solve(rhs);
    for (double t = 0; t <= T + 1e-12; t += T / 37) {
      const bool first = t < H;
      const double tl = first ? t : t - H;
      const auto coef = c.segment<4>(first ? 0 : 4);
      EXPECT_NEAR(s.position(t)(d), val(tl) * coef, 1e-12) << "t " << t;
      EXPECT_NEAR(s.velocity(t)(d), der(tl) * coef, 1e-11) << "t " << t;
      EXPECT_NEAR(s.acceleration(t)(d), dd(tl) * coef, 1e-9) << "t " << t;
    }
  }
}

TEST(SwingFootSpline, DerivativesMatchCentralDifferences) {
  const SwingFootSpline s = example();
  const double T = s.duration(), e = 1e-6;
  for (double t = 0.01; t < T - 0.005; t += 0.0123) {
    if (std::abs(t - T / 2) < 2 * e) continue;
    const V3 v_fd = (s.position(t + e) - s.position(t - e)) / (2 * e);
    const V3 a_fd = (s.velocity(t + e) - s.velocity(t - e)) / (2 * e);
    EXPECT_LT((s.velocity(t) - v_fd).norm(), 1e-7) << "t " << t;
    EXPECT_LT((s.acceleration(t) - a_fd).norm(), 1e-5) << "t " << t;
  }
}

TEST(SwingFootSpline, WeightsGiveTheSplineAndItsDerivatives) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  const double T = 0.4;
  for (int trial = 0; trial < 5; ++trial) {
    const V3 p0(u(rng), u(rng), u(rng)), p1(u(rng), u(rng), u(rng)), n = V3(u(rng), u(rng), 1).normalized();
    const double h = 0.1 * u(rng);
    const SwingFootSpline s(p0, p1, n, h, T);
    for (double t = 0; t <= T; t += T / 13) {
      const auto w = swing_foot_spline_weights(t, T);
      EXPECT_NEAR(w.p.a + w.p.b, 1.0, 1e-14);  // translation invariance
      EXPECT_NEAR(w.v.a + w.v.b, 0.0, 1e-12);
      EXPECT_NEAR(w.a.a + w.a.b, 0.0, 1e-9);
      EXPECT_LT((w.p.a * p0 + w.p.b * p1 + w.p.c * h * n - s.position(t)).norm(), 1e-14);
      EXPECT_LT((w.v.a * p0 + w.v.b * p1 + w.v.c * h * n - s.velocity(t)).norm(), 1e-12);
      EXPECT_LT((w.a.a * p0 + w.a.b * p1 + w.a.c * h * n - s.acceleration(t)).norm(), 1e-10);
    }
  }
}

TEST(SwingFootSpline, InPlaceStepPeaksAtTheApexHeight) {
  const V3 p(0.1, 0.2, 0.0), n(0, 0, 1);
  const SwingFootSpline s(p, p, n, 0.05, 0.35);
  double top = -1;
  for (double t = 0; t <= 0.35; t += 0.35 / 101) {
    const V3 x = s.position(t);
    EXPECT_NEAR(x.x(), p.x(), 1e-15);
    EXPECT_GE(x.z(), -1e-15);
    top = std::max(top, x.z());
  }
  EXPECT_NEAR(s.position(0.175).z(), 0.05, 1e-15);
  EXPECT_LE(top, 0.05 + 1e-15);
}

TEST(SwingFootSpline, BadInputThrows) {
  EXPECT_THROW(SwingFootSpline(V3::Zero(), V3::Ones(), V3::Zero(), 0.1, 0.3), romopt::InputError);
  EXPECT_THROW(SwingFootSpline(V3::Zero(), V3::Ones(), V3::UnitZ(), 0.1, 0.0), romopt::InputError);
  EXPECT_THROW(swing_foot_spline_weights(0.1, -1.0), romopt::InputError);
}

}  // namespace
