// Footstep detection and the periodic-gait criteria on synthetic walks.
#include <gtest/gtest.h>

#include <cmath>

#include "romopt/sim/gait_analysis.h"

using namespace romopt::sim;

namespace {

/// A biped walking along a circle (yaw rate w, speed s): alternate feet every T, flight of the
/// swing foot for the whole step (touchdown at the step's end); `jitter` adds a bump to step k.
std::vector<GaitSample> walk(double s, double w, int steps, double T, int bumped = -1, double bump = 0.0) {
  std::vector<GaitSample> out;
  const double dt = 1e-3;
  Eigen::Vector3d feet[2] = {Eigen::Vector3d(0, 0.1, 0), Eigen::Vector3d(0, -0.1, 0)};
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  for (int k = 0; k < steps; ++k) {
    const int swing = k % 2;
    const double yaw_end = w * (k + 1) * T;
    const double yaw_mid = w * (k + 0.5) * T;
    centre += s * T * Eigen::Vector3d(std::cos(yaw_mid), std::sin(yaw_mid), 0);
    const Eigen::Vector3d left(-std::sin(yaw_end), std::cos(yaw_end), 0);
    Eigen::Vector3d land = centre + (swing == 0 ? 0.1 : -0.1) * left;
    if (k == bumped) land += bump * Eigen::Vector3d(std::cos(yaw_end), std::sin(yaw_end), 0);
    for (double t = 0; t < T - 1e-12; t += dt) {
      GaitSample g;
      g.t = k * T + t;
      g.foot_contact = {swing != 0, swing != 1};
      if (t + dt >= T - 1e-12) g.foot_contact = {true, true};  // touchdown at the step's end
      g.foot_position = {feet[0], feet[1]};
      if (t + dt >= T - 1e-12) g.foot_position[swing] = land;
      g.pelvis_height = 0.9;
      g.pelvis_yaw = w * g.t;
      out.push_back(g);
    }
    feet[swing] = land;
  }
  return out;
}

}  // namespace

TEST(GaitAnalysis, DetectsAlternatingTouchdowns) {
  const auto samples = walk(0.5, 0.0, 8, 0.35);
  const auto steps = detect_footsteps(samples);
  ASSERT_EQ(steps.size(), 8u);
  for (size_t i = 0; i < steps.size(); ++i) {
    EXPECT_EQ(steps[i].foot, static_cast<int>(i % 2));
    EXPECT_NEAR(steps[i].t, (i + 1) * 0.35 - 1e-3, 2e-3);
  }
}

TEST(GaitAnalysis, TheFootstepDetectorReportsEachTouchdownInItsOwnSample) {
  auto samples = walk(0.5, 0.0, 4, 0.35);
  // a 10 ms lift of the stance foot mid-step is a flicker, not a flight
  for (size_t i = 100; i < 110; ++i) samples[i].foot_contact[1] = false;
  FootstepDetector d;
  std::vector<double> at;
  for (const auto& g : samples)
    for (const auto& f : d.add(g)) {
      EXPECT_EQ(f.t, g.t);
      at.push_back(f.t);
    }
  ASSERT_EQ(at.size(), 4u);
  for (size_t i = 0; i < at.size(); ++i) EXPECT_NEAR(at[i], (i + 1) * 0.35 - 1e-3, 2e-3);
}

TEST(GaitAnalysis, StraightAndTurningWalksArePeriodic) {
  for (double w : {0.0, 0.3}) {
    const auto steps = detect_footsteps(walk(0.5, w, 10, 0.35));
    const auto win = find_periodic_window(steps, {});
    ASSERT_TRUE(win.has_value()) << "yaw rate " << w;
    EXPECT_EQ(win->last, static_cast<int>(steps.size()) - 1);
    EXPECT_NEAR(win->stride_length, 0.5 * 0.35, 0.01) << "yaw rate " << w;
  }
}

TEST(GaitAnalysis, AStrideVariationBeyondTheCriterionBreaksTheWindow) {
  // step 8 of 10 lands 3 cm further: every window of 4 footsteps containing steps 7→8 or 8→9 with
  // another step of the same parity fails (2 cm)
  const auto steps = detect_footsteps(walk(0.5, 0.0, 10, 0.35, 8, 0.03));
  const auto win = find_periodic_window(steps, {});
  ASSERT_TRUE(win.has_value());
  EXPECT_LT(win->last, 8);
  // and a tolerance above the bump accepts the last window
  GaitCriteria loose;
  loose.stride_length = 0.1;
  EXPECT_EQ(find_periodic_window(steps, loose)->last, 9);
}

TEST(GaitAnalysis, StandingHasNoFootsteps) {
  std::vector<GaitSample> s(100);
  for (int i = 0; i < 100; ++i) {
    s[i].t = i * 1e-3;
    s[i].foot_contact = {true, true};
    s[i].foot_position = {Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  }
  EXPECT_TRUE(detect_footsteps(s).empty());
  EXPECT_FALSE(find_periodic_window({}, {}).has_value());
}

TEST(GaitAnalysis, WindowSpeedCountsTurnsBeyondPi) {
  // a circle of radius 0.4 m at 1.5 rad/s for 5 s (7.5 rad, more than a full turn), heading along
  // the path, sampled at 20 Hz, with a 0.05 m/s drift to the left of the heading
  const double rate = 1.5, r = 0.4, drift = 0.05;
  std::vector<double> t, yaw;
  std::vector<Eigen::Vector3d> p;
  Eigen::Vector3d pos(r, 0, 0.9);
  for (int i = 0; i <= 100; ++i) {
    const double ti = 0.05 * i, psi = M_PI / 2 + rate * ti;
    if (i > 0) {
      const double ym = psi - 0.5 * 0.05 * rate;  // the heading at the middle of the step
      pos += 0.05 * Eigen::Vector3d(rate * r * std::cos(ym) - drift * std::sin(ym),
                                    rate * r * std::sin(ym) + drift * std::cos(ym), 0);
    }
    t.push_back(ti);
    yaw.push_back(std::atan2(std::sin(psi), std::cos(psi)));  // wrapped, as from a quaternion
    p.push_back(pos);
  }
  const auto w = window_speed(t, p, yaw, 4.0);
  ASSERT_TRUE(w.has_value());
  EXPECT_NEAR(w->window_s, 4.0, 1e-9);
  EXPECT_NEAR(w->turning_rate, rate, 1e-9);  // 6 rad in the window, not 6 − 2π
  EXPECT_NEAR(w->forward_velocity, rate * r, 1e-9);  // the steps were built along the mid-step heading
  EXPECT_NEAR(w->lateral_velocity, drift, 1e-9);
  EXPECT_FALSE(window_speed({0.0}, {Eigen::Vector3d::Zero()}, {0.0}, 4.0).has_value());
}
