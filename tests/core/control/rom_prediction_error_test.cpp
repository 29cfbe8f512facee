// RomPredictionError: the measured-minus-predicted CoM acceleration of the closed loop, on
// trajectories whose dynamics are known in closed form.
#include <gtest/gtest.h>

#include <cmath>

#include "romopt/common/error.h"
#include "romopt/control/rom_prediction_error.h"

using namespace romopt;
using namespace romopt::control;

namespace {

constexpr double kG = 9.80665;

Eigen::Vector3d lip(const Eigen::VectorXd& z) { return {kG * z[0] / z[2], kG * z[1] / z[2], 0.0}; }

/// The LIP's exact motion at height h from (x0, ẋ0), (y0, ẏ0) after time s.
Eigen::VectorXd lip_state(double x0, double vx0, double y0, double vy0, double h, double s) {
  const double w = std::sqrt(kG / h), c = std::cosh(w * s), sh = std::sinh(w * s);
  Eigen::VectorXd z(6);
  z << x0 * c + vx0 / w * sh, y0 * c + vy0 / w * sh, h, x0 * w * sh + vx0 * c, y0 * w * sh + vy0 * c, 0.0;
  return z;
}

}  // namespace

TEST(RomPredictionError, TheLipPredictsTheLipAndAWeakerPendulumDoesNot) {
  // "ROM": a pendulum with half the LIP's stiffness; reference: the LIP. The motion is the LIP's.
  auto weak = [](const Eigen::VectorXd& z) { return Eigen::Vector3d(0.5 * kG * z[0] / z[2], kG * z[1] / z[2], 0.0); };
  RomPredictionError e(weak, RomPredictionError::lip(), 0.03, 0.05);  // the reference: the project's LIP
  const double T = 0.35, dt = 0.01, h = 0.9;
  Eigen::Vector3d sq = Eigen::Vector3d::Zero();
  int expected = 0;
  for (int k = 0; k < 3; ++k)  // three strides, each from its own initial state
    for (int i = 0; i * dt < T - 1e-9; ++i) {
      const double s = i * dt;
      const Eigen::VectorXd z = lip_state(0.05 + 0.01 * k, 0.5, -0.05, 0.2, h, s);
      e.add(k * T + s, k, s, z);
      if (i >= 1 && s - dt >= 0.03 - 1e-12) {  // pairs (s − dt, s) at least 0.03 s into the stride
        ++expected;
        const Eigen::VectorXd za = lip_state(0.05 + 0.01 * k, 0.5, -0.05, 0.2, h, s - dt);
        const double err = 0.5 * kG / h * 0.5 * (za[0] + z[0]);  // LIP minus the weak pendulum
        sq[0] += err * err;
      }
    }
  ASSERT_EQ(e.samples(), expected);
  // the LIP predicts its own motion to the trapezoid's O(dt²)
  EXPECT_LT(e.reference_rms().maxCoeff(), 2e-3);
  EXPECT_LT(e.rom_rms()[1], 2e-3);
  EXPECT_LT(e.rom_rms()[2], 1e-12);
  // the weak pendulum misses half the LIP's x acceleration
  EXPECT_NEAR(e.rom_rms()[0], std::sqrt(sq[0] / expected), 2e-3);
  EXPECT_GT(e.rom_rms()[0], 0.3);
  EXPECT_GT(e.rom_mean()[0], 0.0);  // the motion accelerates more than predicted (x > 0 throughout)
  const nlohmann::json j = e.to_json();
  EXPECT_EQ(j["samples"].get<int>(), expected);
  EXPECT_DOUBLE_EQ(j["rom"]["rms"][0].get<double>(), e.rom_rms()[0]);
  EXPECT_DOUBLE_EQ(j["reference"]["mean"][1].get<double>(), e.reference_mean()[1]);
}

TEST(RomPredictionError, SkipsStanceChangesGapsAndBadStates) {
  RomPredictionError e(lip, lip, 0.0, 0.05);
  Eigen::VectorXd z = lip_state(0.0, 0.3, -0.1, 0.1, 0.9, 0.0);
  e.add(0.00, 0, 0.00, z);
  e.add(0.01, 0, 0.01, lip_state(0.0, 0.3, -0.1, 0.1, 0.9, 0.01));
  EXPECT_EQ(e.samples(), 1);
  e.add(0.02, 1, 0.00, z);  // a new stride: another frame, no pair
  EXPECT_EQ(e.samples(), 1);
  e.add(0.10, 1, 0.08, z);  // 0.08 s later: a gap
  EXPECT_EQ(e.samples(), 1);
  Eigen::VectorXd bad = z;
  bad[3] = std::nan("");
  e.add(0.11, 1, 0.09, bad);  // ignored, and breaks the chain
  e.add(0.12, 1, 0.10, z);
  EXPECT_EQ(e.samples(), 1);
  e.add(0.13, 1, 0.11, z);
  EXPECT_EQ(e.samples(), 2);
  EXPECT_THROW(RomPredictionError(nullptr, lip), InputError);
  EXPECT_THROW(RomPredictionError(lip, lip, 0.0, 0.0), InputError);
}
