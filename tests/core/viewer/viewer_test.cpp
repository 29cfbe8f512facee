// The viewer's data and page (core/romopt/viewer): every body's pose is the toolkit's forward
// kinematics, the base exactly; the page carries its data and gives it back; pages merge; bad
// input is refused (`romopt view`: tests/cli/view_cli_test.cpp).
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>

#include "cli_runner.h"  // temp_dir
#include "romopt/common/error.h"
#include "romopt/multibody/multibody.h"
#include "romopt/plugin/registry.h"
#include "romopt/robot/robot.h"
#include "romopt/viewer/viewer.h"
#include "romopt_require.h"

namespace fs = std::filesystem;
namespace mb = romopt::multibody;
using nlohmann::json;

namespace {

std::shared_ptr<const romopt::robot::Robot> robot(const std::string& name) {
  return romopt::plugin::Registry::global().create<romopt::robot::Robot>(name);
}

romopt::viewer::Motion two_frames(const romopt::robot::Robot& r, const std::string& name) {
  romopt::viewer::Motion m;
  m.name = name;
  Eigen::VectorXd q0 = r.standing_pose(), q1 = q0;
  q1.tail(r.nq() - (r.model().base == mb::BaseType::kFloating ? 7 : 3)).array() += 0.1;
  q1[0] += 0.2;
  m.t = {0.0, 0.5};
  m.q = {q0, q1};
  m.footsteps.push_back({0.0, r.spec().feet[0].name, Eigen::Vector3d(0.1, 0.0, 0.0)});
  return m;
}

bool have_three() { return romopt::viewer::three_js().has_value(); }

std::string read(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace

TEST(ViewerData, BodyPosesAreTheForwardKinematicsAndTheBaseIsExact) {
  for (const std::string name : {"cassie", "five_link"}) {
    const auto r = robot(name);
    romopt::viewer::Scene s;
    s.motions.push_back(two_frames(*r, "a"));
    const json d = romopt::viewer::scene_json(*r, s);
    const auto& model = r->model();
    ASSERT_EQ(d["robot"]["bodies"].size(), static_cast<size_t>(model.nbodies())) << name;
    const int base = d["robot"]["base_body"].get<int>();
    EXPECT_EQ(model.bodies[base].name, model.root_link) << name;
    mb::Data<double> data(model);
    for (int k = 0; k < 2; ++k) {
      const Eigen::VectorXd& q = s.motions[0].q[k];
      mb::forwardKinematics<double>(model, data, q);
      const auto& links = d["motions"][0]["links"][k];
      ASSERT_EQ(links.size(), static_cast<size_t>(7 * model.nbodies()));
      for (int b = 0; b < model.nbodies(); ++b) {
        const double tol = b == base ? 0.0 : 1e-5 * std::max(1.0, data.op[b].norm());
        for (int i = 0; i < 3; ++i) EXPECT_NEAR(links[7 * b + i].get<double>(), data.op[b][i], tol) << name << " body " << b;
        const Eigen::Quaterniond qb(links[7 * b + 6].get<double>(), links[7 * b + 3].get<double>(),
                                    links[7 * b + 4].get<double>(), links[7 * b + 5].get<double>());
        EXPECT_LT((qb.toRotationMatrix() - data.oR[b]).norm(), b == base ? 1e-14 : 1e-5) << name << " body " << b;
      }
      // the base pose is q's: position (planar: x, 0, z) and orientation
      if (model.base == mb::BaseType::kFloating) {
        for (int i = 0; i < 3; ++i) EXPECT_EQ(links[7 * base + i].get<double>(), q[i]);
      } else {
        EXPECT_EQ(links[7 * base].get<double>(), q[0]);
        EXPECT_EQ(links[7 * base + 2].get<double>(), q[1]);
      }
      // q itself is carried exactly
      for (int i = 0; i < q.size(); ++i) EXPECT_EQ(d["motions"][0]["q"][k][i].get<double>(), q[i]);
    }
    // every moving body with mass is drawn
    for (int b = 0; b < model.nbodies(); ++b)
      if (model.bodies[b].mass > 0.5) {
        EXPECT_FALSE(d["robot"]["bodies"][b]["segments"].empty()) << model.bodies[b].name;
      }
  }
}

TEST(ViewerData, RefusesMotionsThatDoNotFit) {
  const auto r = robot("five_link");
  romopt::viewer::Scene s;
  s.motions.push_back(two_frames(*r, "a"));
  s.motions[0].q[1] = Eigen::VectorXd::Zero(3);
  EXPECT_THROW(romopt::viewer::scene_json(*r, s), romopt::InputError);
  s.motions[0] = two_frames(*r, "a");
  s.motions[0].t = {0.0, 0.0};
  EXPECT_THROW(romopt::viewer::scene_json(*r, s), romopt::InputError);
  s.motions[0] = two_frames(*r, "a");
  s.motions[0].rom_y = {Eigen::Vector3d::Zero()};
  EXPECT_THROW(romopt::viewer::scene_json(*r, s), romopt::InputError);
}

// A frame's overlay point that is NaN (a controller before its first plan) is written as null,
// the others as the point; a motion without the overlay has no such entry.
TEST(ViewerData, AnOverlayPointThatIsNanIsNullAtItsFrame) {
  const auto r = robot("five_link");
  romopt::viewer::Scene s;
  s.motions.push_back(two_frames(*r, "a"));
  const double nan = std::numeric_limits<double>::quiet_NaN();
  s.motions[0].rom_y = {Eigen::Vector3d::Constant(nan), Eigen::Vector3d(0.25, 0.0, 0.75)};
  s.motions[0].swing_target = {Eigen::Vector3d(nan, 0.0, 0.0), Eigen::Vector3d(0.5, 0.0, 0.0)};
  const json d = romopt::viewer::scene_json(*r, s);
  const auto& m = d["motions"][0];
  ASSERT_EQ(m["rom_y"].size(), 2u);
  EXPECT_TRUE(m["rom_y"][0].is_null());
  EXPECT_EQ(m["rom_y"][1], json::array({0.25, 0.0, 0.75}));
  ASSERT_EQ(m["swing_target"].size(), 2u);
  EXPECT_TRUE(m["swing_target"][0].is_null());
  EXPECT_EQ(m["swing_target"][1], json::array({0.5, 0.0, 0.0}));
  s.motions[0] = two_frames(*r, "a");
  const json none = romopt::viewer::scene_json(*r, s);
  EXPECT_FALSE(none["motions"][0].contains("rom_y"));
  EXPECT_FALSE(none["motions"][0].contains("swing_target"));
}

TEST(ViewerPage, CarriesItsDataAndMerges) {
  const auto r = robot("five_link");
  romopt::viewer::Scene s;
  s.title = "a </script> title";  // must not end the data element
  s.motions.push_back(two_frames(*r, "LIP"));
  const json d = romopt::viewer::scene_json(*r, s);
  const std::string page = romopt::viewer::page_html(d, "/* three */");
  EXPECT_EQ(romopt::viewer::read_page_data(page, "page"), d);
  EXPECT_NE(page.find("/* three */"), std::string::npos);
  EXPECT_NE(page.find("window.romoptPose"), std::string::npos);
  EXPECT_NE(romopt::viewer::page_html(d, "").find("<script src=\"three.min.js\"></script>"), std::string::npos);
  EXPECT_THROW(romopt::viewer::read_page_data("<html></html>", "x.html"), romopt::InputError);

  s.motions[0].name = "ROM";
  const json m = romopt::viewer::merge_pages({d, romopt::viewer::scene_json(*r, s)}, {"lip", "rom"});
  ASSERT_EQ(m["motions"].size(), 2u);
  EXPECT_EQ(m["motions"][0]["name"], "lip: LIP");
  EXPECT_EQ(m["motions"][1]["name"], "rom: ROM");
  const auto c = robot("cassie");
  romopt::viewer::Scene sc;
  sc.motions.push_back(two_frames(*c, "c"));
  EXPECT_THROW(romopt::viewer::merge_pages({d, romopt::viewer::scene_json(*c, sc)}, {"a", "b"}), romopt::InputError);
}

TEST(ViewerPage, WrittenWithThreeJsInlinedOrBeside) {
  if (!have_three()) ROMOPT_SKIP_MISSING("three.js (apt-get install libjs-three)");
  const auto r = robot("five_link");
  romopt::viewer::Scene s;
  s.motions.push_back(two_frames(*r, "LIP"));
  const fs::path d = romopt::test::temp_dir("romopt_viewer_test_");
  ASSERT_TRUE(romopt::viewer::write_viewer((d / "viewer.html").string(), *r, s));
  const std::string page = read(d / "viewer.html");
  EXPECT_NE(page.find("REVISION"), std::string::npos);  // three.js itself
  EXPECT_GT(page.size(), 500000u);
  fs::create_directories(d / "gaits");
  ASSERT_TRUE(romopt::viewer::write_viewer((d / "gaits/0_0.html").string(), *r, s, {"three.min.js"}));
  EXPECT_TRUE(fs::exists(d / "gaits/three.min.js"));
  EXPECT_LT(fs::file_size(d / "gaits/0_0.html"), 100000u);
}
