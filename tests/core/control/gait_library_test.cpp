// The gait library: sampling by cubic Hermite, multilinear interpolation over the task grid,
// JSON round trip, bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "romopt/common/error.h"
#include "romopt/control/gait_library.h"
#include "temp_dir.h"

using namespace romopt;
using namespace romopt::control;

namespace {

/// A gait whose y is the cubic c(t) = a + b t + c t² + d t³ per axis (so the Hermite sampling
/// of (y, ẏ) is exact), offset by `shift` and with step (sx, sy).
Gait cubic_gait(double shift, double sx, double sy, int K = 5, double T = 0.4) {
  Gait g;
  g.duration = T;
  g.y.resize(3, K);
  g.ydot.resize(3, K);
  g.yddot.resize(3, K);
  for (int k = 0; k < K; ++k) {
    const double t = k * T / (K - 1);
    for (int d = 0; d < 3; ++d) {
      const double a = shift + d, b = 0.5 - d, c = 0.3 * d, e = 0.7;
      g.y(d, k) = a + b * t + c * t * t + e * t * t * t;
      g.ydot(d, k) = b + 2 * c * t + 3 * e * t * t;
      g.yddot(d, k) = 2 * c + 6 * e * t;
    }
  }
  g.step = Eigen::Vector2d(sx, sy);
  g.cost = shift;
  return g;
}

GaitLibrary two_axes() {
  std::vector<GaitLibrary::Axis> axes = {{"stride_length", {0.0, 0.2, 0.4}}, {"turning_rate", {-1.0, 1.0}}};
  std::vector<Gait> gaits;
  for (double s : {0.0, 0.2, 0.4})
    for (double w : {-1.0, 1.0}) gaits.push_back(cubic_gait(s + 10 * w, s, w));
  return GaitLibrary(axes, gaits);
}

}  // namespace

TEST(Gait, SamplingIsTheHermiteInterpolantAndExactForCubics) {
  const Gait g = cubic_gait(0.1, 0, 0);
  Eigen::Vector3d y, yd;
  for (double s : {0.0, 0.13, 0.25, 0.5, 0.77, 1.0}) {
    g.sample(s, y, yd);
    const double t = s * g.duration;
    for (int d = 0; d < 3; ++d) {
      const double b = 0.5 - d, c = 0.3 * d, e = 0.7;
      EXPECT_NEAR(y[d], 0.1 + d + b * t + c * t * t + e * t * t * t, 1e-12) << s;
      // ẏ is a quadratic: its Hermite of (ẏ, ÿ) is exact too
      EXPECT_NEAR(yd[d], b + 2 * c * t + 3 * e * t * t, 1e-12) << s;
    }
  }
  g.sample(-1.0, y, yd);  // clamped
  EXPECT_NEAR(y[0], g.y(0, 0), 1e-15);
  g.sample(2.0, y, yd);
  EXPECT_NEAR(y[2], g.y(2, 4), 1e-15);
}

TEST(GaitLibrary, InterpolatesMultilinearlyAndClampsToTheGrid) {
  const GaitLibrary lib = two_axes();
  GaitQuery q;
  q.stride_length = 0.2;
  q.turning_rate = 1.0;  // a grid node: that gait exactly
  Gait g = lib.at(q);
  EXPECT_NEAR((g.y - lib.gaits()[3].y).norm(), 0.0, 1e-14);
  EXPECT_NEAR(g.step.x(), 0.2, 1e-15);
  q.stride_length = 0.3;  // halfway between 0.2 and 0.4; a quarter of the way from −1 to 1
  q.turning_rate = -0.5;
  g = lib.at(q);
  EXPECT_NEAR(g.step.x(), 0.3, 1e-14);
  EXPECT_NEAR(g.step.y(), -0.5, 1e-14);
  EXPECT_NEAR(g.cost, 0.3 + 10 * -0.5, 1e-12);
  const Eigen::MatrixXd expected = 0.375 * lib.gaits()[2].y + 0.125 * lib.gaits()[3].y + 0.375 * lib.gaits()[4].y +
                                   0.125 * lib.gaits()[5].y;
  EXPECT_NEAR((g.y - expected).norm(), 0.0, 1e-12);
  q.stride_length = 9.0;  // beyond the box: clamped to its edge
  q.turning_rate = -9.0;
  EXPECT_NEAR((lib.at(q).y - lib.gaits()[4].y).norm(), 0.0, 1e-14);
  // NaN: the axis' middle
  g = lib.at(GaitQuery{});
  EXPECT_NEAR(g.step.x(), 0.2, 1e-14);
  EXPECT_NEAR(g.step.y(), 0.0, 1e-14);
}

TEST(GaitLibrary, OneGaitWithoutAxesAndSingleValueAxes) {
  const GaitLibrary none({}, {cubic_gait(1, 0.3, -0.2)});
  EXPECT_NEAR(none.at(GaitQuery{}).step.x(), 0.3, 1e-15);
  const GaitLibrary single({{"pelvis_height", {0.8}}}, {cubic_gait(1, 0.3, -0.2)});
  GaitQuery q;
  q.pelvis_height = 1.0;
  EXPECT_NEAR(single.at(q).step.y(), -0.2, 1e-15);
}

TEST(GaitLibrary, JsonRoundTripAndFiles) {
  GaitLibrary lib = two_axes();
  lib.info = {{"rom", "test"}};
  const GaitLibrary back = GaitLibrary::from_json(lib.to_json(), "test");
  ASSERT_EQ(back.gaits().size(), lib.gaits().size());
  for (size_t i = 0; i < lib.gaits().size(); ++i) {
    EXPECT_EQ(back.gaits()[i].y, lib.gaits()[i].y);
    EXPECT_EQ(back.gaits()[i].yddot, lib.gaits()[i].yddot);
    EXPECT_EQ(back.gaits()[i].step, lib.gaits()[i].step);
  }
  EXPECT_EQ(back.info["rom"], "test");
  EXPECT_EQ(back.axes()[1].parameter, "turning_rate");
  // a ROM file carrying it, and one that does not
  const auto dir = romopt::test::temp_dir("romopt_gait_library_test_");
  const std::string with = (dir / "with.json").string(), without = (dir / "without.json").string();
  std::ofstream(with) << nlohmann::json{{"schema", "romopt.rom/1"}, {"metadata", {{"gait_library", lib.to_json()}}}};
  std::ofstream(without) << nlohmann::json{{"schema", "romopt.rom/1"}, {"metadata", nlohmann::json::object()}};
  EXPECT_EQ(GaitLibrary::load(with).gaits().size(), 6u);
  try {
    GaitLibrary::load(without);
    FAIL() << "a ROM without a library was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("gait_library study"), std::string::npos) << e.what();
  }
}

TEST(GaitLibrary, RefusesBadInputNamingWhere) {
  auto refuses = [](const nlohmann::json& j, const std::string& where) {
    try {
      GaitLibrary::from_json(j, "lib.json:");
      ADD_FAILURE() << "accepted: " << j.dump().substr(0, 200);
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(where), std::string::npos) << e.what();
    }
  };
  const nlohmann::json good = two_axes().to_json();
  nlohmann::json j = good;
  j["axes"][0]["values"] = {0.0, 0.4, 0.2};
  refuses(j, "lib.json:/axes/0/values");
  j = good;
  j["axes"][1]["parameter"] = "speed";
  refuses(j, "lib.json:/axes/1/parameter");
  j = good;
  j["gaits"].erase(j["gaits"].begin());
  refuses(j, "lib.json:/gaits");
  j = good;
  j["gaits"][2]["y"][1] = {1.0, 2.0};
  refuses(j, "lib.json:/gaits/2/y/1");
  j = good;
  j["gaits"][3]["duration"] = 0.5;
  refuses(j, "lib.json:/gaits/3");
  j = good;
  j["gaits"][0]["step"] = "far";
  refuses(j, "lib.json:/gaits/0/step");
  j = good;
  j["schema"] = "romopt.rom/1";
  refuses(j, "lib.json:/schema");
}
