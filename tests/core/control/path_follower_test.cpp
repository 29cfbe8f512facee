// The path follower with a kinematic unicycle (no robot): the path's geometry and projection, a
// square path followed within a bound, the command limits respected, the speed scaled down with the
// heading error, segment end times, and bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "romopt/common/error.h"
#include "romopt/control/path_follower.h"

using namespace romopt::control;

namespace {
Path square(double side, double radius, double speed) {
  // four sides with 90° arcs at the corners, counter-clockwise
  nlohmann::json segs = nlohmann::json::array();
  for (int i = 0; i < 4; ++i) {
    segs.push_back({{"name", "side " + std::to_string(i)}, {"straight", side - 2 * radius}, {"speed", speed}});
    segs.push_back({{"name", "corner " + std::to_string(i)}, {"turn", M_PI / 2}, {"radius", radius}, {"speed", speed}});
  }
  return Path::from_json({{"start", {radius, 0.0}}, {"heading", 0.0}, {"segments", segs}}, "square");
}

struct Unicycle {
  double x = 0, y = 0, yaw = 0;
  /// Follows the command with a first-order lag `tau` on each velocity (the walking controller's).
  double vx = 0, vy = 0, w = 0;
  void step(const WalkingCommand& c, double dt, double tau = 0.3) {
    const double a = dt / (tau + dt);
    vx += a * (c.forward_velocity - vx);
    vy += a * (c.lateral_velocity - vy);
    w += a * (c.turning_rate - w);
    x += dt * (std::cos(yaw) * vx - std::sin(yaw) * vy);
    y += dt * (std::sin(yaw) * vx + std::cos(yaw) * vy);
    yaw += dt * w;
  }
};
}  // namespace

TEST(Path, GeometryAndProjection) {
  const Path p = square(4.0, 0.5, 1.0);
  EXPECT_NEAR(p.length(), 4 * (3.0 + 0.5 * M_PI / 2), 1e-12);
  // the path closes: back at the start, heading 2π
  EXPECT_LT((p.point(p.length()) - Eigen::Vector2d(0.5, 0.0)).norm(), 1e-12);
  EXPECT_NEAR(p.heading(p.length()), 2 * M_PI, 1e-12);
  // the first corner's midpoint: centre (3.5, 0.5), 45° around
  const double s_mid = 3.0 + 0.25 * M_PI / 2;
  EXPECT_LT((p.point(s_mid) - Eigen::Vector2d(3.5 + 0.5 * std::sqrt(0.5), 0.5 - 0.5 * std::sqrt(0.5))).norm(), 1e-12);
  EXPECT_NEAR(p.heading(s_mid), M_PI / 4, 1e-12);
  // a point 0.1 m left of the first side
  auto pr = p.project(Eigen::Vector2d(2.0, 0.1), 0.0, 5.0);
  EXPECT_NEAR(pr.s, 1.5, 1e-12);
  EXPECT_NEAR(pr.cross_track, 0.1, 1e-12);
  // inside the first corner (toward its centre: left of the path)
  pr = p.project(Eigen::Vector2d(3.5, 0.5) + 0.3 * Eigen::Vector2d(std::sqrt(0.5), -std::sqrt(0.5)), 0.0, 6.0);
  EXPECT_NEAR(pr.s, s_mid, 1e-9);
  EXPECT_NEAR(pr.cross_track, 0.2, 1e-9);
  EXPECT_EQ(p.segment_at(1.0), 0);
  EXPECT_EQ(p.segment_at(s_mid), 1);
  EXPECT_EQ(p.segments()[3].name, "corner 1");
  // JSON round trip
  const Path q = Path::from_json(p.to_json(), "q");
  EXPECT_NEAR(q.length(), p.length(), 1e-12);
  EXPECT_LT((q.point(7.0) - p.point(7.0)).norm(), 1e-12);
}

TEST(PathFollower, UnicycleFollowsASquareWithinABound) {
  const Path p = square(4.0, 0.3, 0.8);
  PathFollowerOptions o;
  PathFollower f(p, o);
  Unicycle u;
  u.x = 0.3;
  u.y = -0.1;  // starts 10 cm right of the path
  const double dt = o.period;
  double max_cross = 0, t = 0, max_speed_cmd = 0;
  WalkingCommand prev;
  bool limits_ok = true, rates_ok = true;
  for (; t < 60 && !f.finished(); t += dt) {
    const auto c = f.update(t, u.x, u.y, u.yaw);
    if (t > 3.0) max_cross = std::max(max_cross, std::abs(f.cross_track()));  // after the initial offset is removed
    limits_ok = limits_ok && std::abs(c.forward_velocity) <= o.limits.forward_velocity + 1e-12 &&
                std::abs(c.lateral_velocity) <= o.limits.lateral_velocity + 1e-12 &&
                std::abs(c.turning_rate) <= o.limits.turning_rate + 1e-12;
    if (t > 0) {
      rates_ok = rates_ok && c.forward_velocity - prev.forward_velocity <= o.acceleration * dt + 1e-12 &&
                 std::abs(c.turning_rate - prev.turning_rate) <= o.turning_acceleration * dt + 1e-12;
    }
    max_speed_cmd = std::max(max_speed_cmd, c.forward_velocity);
    prev = c;
    u.step(c, dt);
  }
  EXPECT_TRUE(f.finished()) << "progress " << f.progress() << " of " << p.length();
  EXPECT_TRUE(limits_ok);
  EXPECT_TRUE(rates_ok);
  EXPECT_LT(max_cross, 0.25);  // within 25 cm of the path, corners included
  EXPECT_LE(max_speed_cmd, 0.8 + 1e-12);  // the segment speed, scaled down by the small heading error
  EXPECT_GT(max_speed_cmd, 0.79);
  std::printf("square: max cross-track %.3f m, %.2f s for %.2f m\n", max_cross, t, p.length());
  // about the path's length at 0.8 m/s, plus the slow-downs at the corners
  EXPECT_LT(t, p.length() / 0.8 * 1.6);
  EXPECT_GT(t, p.length() / 0.8);
  // segment end times: increasing, the last one the finish
  double last = 0;
  for (double te : f.segment_end_times()) {
    ASSERT_TRUE(std::isfinite(te));
    EXPECT_GT(te, last);
    last = te;
  }
  // at the end: stopped
  const auto c = f.update(t + dt, u.x, u.y, u.yaw);
  EXPECT_LT(c.forward_velocity, 0.1);
}

TEST(PathFollower, SlowsDownWithHeadingErrorAndStepsAgainstCrossTrack) {
  const Path p = Path::from_json({{"segments", {{{"straight", 10.0}, {"speed", 1.0}}}}}, "p");
  PathFollowerOptions o;
  o.acceleration = 100;  // no rate limits in this check
  o.turning_acceleration = 100;
  // aligned, on the path: full speed, no turning, no sideways step
  PathFollower a(p, o);
  a.update(0, 1, 0, 0);
  auto c = a.update(o.period, 1, 0, 0);
  EXPECT_NEAR(c.forward_velocity, 1.0, 1e-12);
  EXPECT_NEAR(c.turning_rate, 0.0, 1e-12);
  EXPECT_NEAR(c.lateral_velocity, 0.0, 1e-12);
  // heading 0.6 rad off to the left: slower, turning right
  PathFollower b(p, o);
  b.update(0, 1, 0, 0.6);
  c = b.update(o.period, 1, 0, 0.6);
  EXPECT_LT(c.forward_velocity, 0.8);
  EXPECT_GT(c.forward_velocity, 0.2);
  EXPECT_LT(c.turning_rate, 0.0);
  // 0.2 m to the left of the path: steps right, turns right
  PathFollower d(p, o);
  d.update(0, 1, 0.2, 0);
  c = d.update(o.period, 1, 0.2, 0);
  EXPECT_LT(c.lateral_velocity, 0.0);
  EXPECT_GE(c.lateral_velocity, -o.limits.lateral_velocity);
  EXPECT_LT(c.turning_rate, 0.0);
  // far behind the heading (backwards): the minimum fraction, the turning rate at its limit
  PathFollower e(p, o);
  e.update(0, 1, 0, M_PI - 0.1);
  c = e.update(o.period, 1, 0, M_PI - 0.1);
  EXPECT_NEAR(c.forward_velocity, o.min_speed_fraction, 1e-12);
  EXPECT_NEAR(std::abs(c.turning_rate), o.limits.turning_rate, 1e-12);
}

TEST(PathFollower, BadInputIsAnInputError) {
  using romopt::InputError;
  EXPECT_THROW(Path::from_json({{"segments", nlohmann::json::array()}}, "p"), InputError);
  EXPECT_THROW(Path::from_json({{"segments", {{{"straight", -1.0}, {"speed", 1.0}}}}}, "p"), InputError);
  EXPECT_THROW(Path::from_json({{"segments", {{{"turn", 1.0}, {"speed", 1.0}}}}}, "p"), InputError);  // no radius
  EXPECT_THROW(Path::from_json({{"segments", {{{"straight", 1.0}}}}}, "p"), InputError);             // no speed
  EXPECT_THROW(Path::from_json({{"segments", {{{"straight", 1.0}, {"speed", 1.0}, {"slope", 0.2}}}}}, "p"), InputError);
  EXPECT_NO_THROW(Path::from_json({{"segments", {{{"straight", 1.0}, {"speed", 1.0}, {"slope", 0.2}}}}}, "p", {"slope"}));
  try {
    Path::from_json({{"segments", {{{"straight", 1.0}, {"speed", 1.0}}, {{"turn", 1.0}, {"radius", 0.0}, {"speed", 1.0}}}}}, "e.json:/path");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("e.json:/path/segments/1/radius"), std::string::npos) << e.what();
  }
  EXPECT_THROW(PathFollowerOptions::from_json({{"lookahed", 1.0}}, "o"), InputError);
  EXPECT_THROW(PathFollowerOptions::from_json({{"lookahead", 0.0}}, "o"), InputError);
  EXPECT_NO_THROW(PathFollowerOptions::from_json({{"lookahead", 0.8}, {"limits", {{"turning_rate", 0.5}}}}, "o"));
}

TEST(PathFollower, AsksForThePelvisHeightWhenGiven) {
  const Path p = Path::from_json({{"segments", {{{"straight", 10.0}, {"speed", 1.0}}}}}, "p");
  PathFollower by_default(p, PathFollowerOptions{});
  EXPECT_TRUE(std::isnan(by_default.update(0, 1, 0, 0).pelvis_height));  // the controller's default
  const PathFollowerOptions o = PathFollowerOptions::from_json({{"pelvis_height", 0.8}}, "o");
  PathFollower low(p, o);
  EXPECT_DOUBLE_EQ(low.update(0, 1, 0, 0).pelvis_height, 0.8);
  EXPECT_DOUBLE_EQ(low.update(o.period, 1, 0.1, 0.2).pelvis_height, 0.8);  // every command, moving or not
  EXPECT_THROW(PathFollowerOptions::from_json({{"pelvis_height", 0.1}}, "o"), romopt::InputError);
}
