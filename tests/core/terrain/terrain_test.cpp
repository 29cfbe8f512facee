// Terrain: flat and inclined planes, heights, normals, JSON, validation.
#include <gtest/gtest.h>

#include <cmath>

#include "romopt/common/error.h"
#include "romopt/terrain/terrain.h"

using romopt::InputError;
using romopt::terrain::Terrain;

TEST(Terrain, FlatAndIncline) {
  const Terrain f = Terrain::flat(0.2);
  EXPECT_DOUBLE_EQ(f.height(3.0, -1.0), 0.2);
  EXPECT_DOUBLE_EQ(f.distance(Eigen::Vector3d(1, 2, 1.2)), 1.0);

  const double a = 0.1;
  const Terrain t = Terrain::incline(a);
  EXPECT_NEAR(t.height(1.0, 5.0), std::tan(a), 1e-15);  // rises along +x
  EXPECT_NEAR(t.height(-2.0, 0.0), -2.0 * std::tan(a), 1e-15);
  EXPECT_NEAR(t.normal(0, 0).norm(), 1.0, 1e-15);
  EXPECT_NEAR(t.normal(0, 0).x(), -std::sin(a), 1e-15);
  // a point on the surface has zero distance
  EXPECT_NEAR(t.distance(Eigen::Vector3d(0.7, 0.3, t.height(0.7, 0.3))), 0.0, 1e-15);

  const Terrain h = Terrain::incline(0.2, M_PI / 2);  // rises along +y
  EXPECT_NEAR(h.height(1.0, 0.0), 0.0, 1e-15);
  EXPECT_NEAR(h.height(0.0, 1.0), std::tan(0.2), 1e-15);
}

TEST(Terrain, JsonRoundTrip) {
  const Terrain t = Terrain::from_json({{"incline", 0.1}});
  const Terrain u = Terrain::from_json(t.to_json());
  EXPECT_LT((t.planes[0].normal - u.planes[0].normal).norm(), 1e-15);
  EXPECT_DOUBLE_EQ(Terrain::from_json({{"flat", 0.5}}).height(0, 0), 0.5);
  const Terrain p = Terrain::from_json({{"planes", {{{"point", {0, 0, 1}}, {"normal", {0, 0, 2}}}}}});
  EXPECT_DOUBLE_EQ(p.planes[0].normal.z(), 1.0);  // normalized
}

TEST(Terrain, BadInputIsAnInputError) {
  EXPECT_THROW(Terrain::incline(2.0), InputError);
  EXPECT_THROW(Terrain::incline(NAN), InputError);
  EXPECT_THROW(Terrain::from_json({{"nope", 1}}), InputError);
  EXPECT_THROW(Terrain::from_json({{"planes", {{{"point", {0, 0, 0}}, {"normal", {0, 0, -1}}}}}}), InputError);
  EXPECT_THROW(Terrain::from_json({{"planes", {{{"point", {0, 0}}, {"normal", {0, 0, 1}}}}}}), InputError);
  Terrain two;
  two.planes.push_back({});
  try {  // two planes without regions
    two.validate("exp.json:/terrain");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("region"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("exp.json:/terrain"), std::string::npos) << e.what();
  }
}

namespace {
// A course: 2 m flat along x, then (after a 1×1 m flat corner tile turning to +y) a 20 % downhill
// ramp along +y, 3 m long.
nlohmann::json course_json(double ramp_z0 = 0.0) {
  using J = nlohmann::json;
  const double g = -0.2;  // dz/dy on the ramp
  return J{{"planes",
            J::array({J{{"point", {0, 0, 0}}, {"normal", {0, 0, 1}}, {"region", {{-1, -0.5}, {2, -0.5}, {2, 0.5}, {-1, 0.5}}}},
                      J{{"point", {2, 0, 0}}, {"normal", {0, 0, 1}}, {"region", {{2, -0.5}, {3, -0.5}, {3, 0.5}, {2, 0.5}}}},
                      // clockwise on purpose: validate() turns it
                      J{{"point", {2.5, 0.5, ramp_z0}}, {"normal", {0, -g, 1}}, {"region", {{2, 0.5}, {2, 3.5}, {3, 3.5}, {3, 0.5}}}}})}};
}
}  // namespace

TEST(Terrain, CourseOfTilesHeightsNormalsAndJson) {
  const Terrain t = Terrain::from_json(course_json());
  ASSERT_EQ(t.planes.size(), 3u);
  EXPECT_EQ(t.plane_at(1.0, 0.0), 0);
  EXPECT_EQ(t.plane_at(2.5, 0.0), 1);
  EXPECT_EQ(t.plane_at(2.5, 2.0), 2);
  EXPECT_DOUBLE_EQ(t.height(1.0, 0.2), 0.0);
  EXPECT_NEAR(t.height(2.5, 2.5), -0.2 * 2.0, 1e-12);  // 2 m down the ramp
  EXPECT_NEAR(t.normal(2.5, 2.5).y(), 0.2 / std::sqrt(1.04), 1e-12);
  EXPECT_NEAR(t.normal(0.0, 0.0).z(), 1.0, 1e-15);
  EXPECT_NEAR(t.distance(Eigen::Vector3d(2.5, 2.5, 0.6)), (0.6 + 0.4) / std::sqrt(1.04), 1e-12);
  EXPECT_TRUE(t.covers(2.9, 3.4));
  EXPECT_FALSE(t.covers(5.0, 0.0));
  EXPECT_EQ(t.plane_at(5.0, 0.0), 1);  // outside: the nearest tile
  // clockwise region turned counter-clockwise
  const auto& r = t.planes[2].region;
  EXPECT_GT((r[1] - r[0]).x() * (r[2] - r[1]).y() - (r[1] - r[0]).y() * (r[2] - r[1]).x(), 0.0);
  const Terrain u = Terrain::from_json(t.to_json());
  ASSERT_EQ(u.planes.size(), 3u);
  EXPECT_DOUBLE_EQ(u.height(2.5, 2.5), t.height(2.5, 2.5));
  EXPECT_DOUBLE_EQ(u.max_step, t.max_step);
  // the single-plane forms are unchanged: no region, no max_step in the JSON
  const auto j = Terrain::flat(0.1).to_json();
  EXPECT_FALSE(j.contains("max_step"));
  EXPECT_FALSE(j["planes"][0].contains("region"));
}

TEST(Terrain, CourseValidation) {
  // a 5 cm step where the ramp meets the corner tile
  auto step = course_json(0.05);
  try {
    Terrain::from_json(step, "x.json:/terrain");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("max_step"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("x.json:/terrain/planes/2"), std::string::npos) << e.what();
  }
  step["max_step"] = 0.06;  // allowed explicitly
  EXPECT_NO_THROW(Terrain::from_json(step));
  // overlapping regions
  auto ov = course_json();
  ov["planes"][1]["region"] = {{1.5, -0.5}, {3, -0.5}, {3, 0.5}, {1.5, 0.5}};
  try {
    Terrain::from_json(ov);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("overlaps"), std::string::npos) << e.what();
  }
  // non-convex and degenerate regions
  auto nc = course_json();
  nc["planes"][0]["region"] = {{-1, -0.5}, {2, -0.5}, {0, 0}, {2, 0.5}, {-1, 0.5}};
  EXPECT_THROW(Terrain::from_json(nc), InputError);
  auto two = course_json();
  two["planes"][0]["region"] = {{0, 0}, {1, 0}};
  EXPECT_THROW(Terrain::from_json(two), InputError);
  auto unk = course_json();
  unk["steps"] = 1;
  EXPECT_THROW(Terrain::from_json(unk), InputError);
}
