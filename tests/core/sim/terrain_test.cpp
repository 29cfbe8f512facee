// Terrain: flat and inclined planes, heights, normals, JSON, validation.
#include <gtest/gtest.h>

#include <cmath>

#include "romopt/common/error.h"
#include "romopt/sim/terrain.h"

using romopt::InputError;
using romopt::sim::Terrain;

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
  try {
    two.validate("exp.json:/terrain");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("exactly one"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("exp.json:/terrain"), std::string::npos) << e.what();
  }
}
