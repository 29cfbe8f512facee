// `romopt view` (cli/cmd_view.cpp) writes, serves and refuses as its help says: two results
// overlaid in one page (--out), one served on localhost at the printed address, bad input exit 2.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "cli_runner.h"
#include "romopt/multibody/model.h"
#include "romopt/plugin/registry.h"
#include "romopt/robot/robot.h"
#include "romopt/viewer/viewer.h"
#include "romopt_require.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

romopt::viewer::Motion two_frames(const romopt::robot::Robot& r, const std::string& name) {
  romopt::viewer::Motion m;
  m.name = name;
  Eigen::VectorXd q0 = r.standing_pose(), q1 = q0;
  q1[0] += 0.2;
  m.t = {0.0, 0.5};
  m.q = {q0, q1};
  return m;
}

std::string read(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

bool have_three() { return romopt::viewer::three_js().has_value(); }

}  // namespace

TEST(ViewCommand, WritesServesAndRefuses) {
  if (!have_three()) ROMOPT_SKIP_MISSING("three.js (apt-get install libjs-three)");
  const auto r = romopt::plugin::Registry::global().create<romopt::robot::Robot>("five_link");
  const fs::path d = romopt::test::temp_dir("romopt_view_cmd_test_");
  for (const std::string n : {"a", "b"}) {
    romopt::viewer::Scene s;
    s.motions.push_back(two_frames(*r, n));
    fs::create_directories(d / n);
    ASSERT_TRUE(romopt::viewer::write_viewer((d / n / "viewer.html").string(), *r, s));
  }
  // two results overlaid in one page
  const fs::path overlay = d / "overlay.html";
  auto run = romopt::test::romopt("view " + (d / "a").string() + " " + (d / "b").string() + " --out " + overlay.string());
  ASSERT_EQ(run.code, 0) << run.out;
  const json m = romopt::viewer::read_page_data(read(overlay), "overlay");
  ASSERT_EQ(m["motions"].size(), 2u);
  EXPECT_EQ(m["motions"][1]["name"], "b: b");
  // served on localhost: the address is printed and the page comes back
  const std::string served =
      "(" + std::string(ROMOPT_CLI) + " view " + (d / "a").string() + " --port 0 --seconds 10 > " + (d / "addr").string() +
      " 2>/dev/null &) ; for i in $(seq 100); do [ -s " + (d / "addr").string() + " ] && break; sleep 0.1; done; "
      "/usr/bin/python3 -c \"import sys,urllib.request as r; u=open(sys.argv[1]).read().split()[0]; "
      "open(sys.argv[2],'wb').write(r.urlopen(u, timeout=10).read()); "
      "open(sys.argv[3],'wb').write(r.urlopen(u.replace('viewer.html','three.min.js'), timeout=10).read())\" " +
      (d / "addr").string() + " " + (d / "got.html").string() + " " + (d / "got.js").string();
  run = romopt::test::shell(served);
  ASSERT_EQ(run.code, 0) << run.out;
  EXPECT_EQ(read(d / "got.html"), read(d / "a/viewer.html"));
  // a page that shares three.js (e.g. "../three.min.js", evaluate's kept runs) gets the toolkit's copy
  EXPECT_EQ(read(d / "got.js"), *romopt::viewer::three_js());
  EXPECT_EQ(read(d / "addr").rfind("http://127.0.0.1:", 0), 0u);
  // bad input: exit 2 with what is wrong
  run = romopt::test::romopt("view " + (d / "nowhere").string());
  EXPECT_EQ(run.code, 2);
  EXPECT_NE(run.out.find("no such result folder"), std::string::npos) << run.out;
  fs::create_directories(d / "empty");
  run = romopt::test::romopt("view " + (d / "empty").string());
  EXPECT_EQ(run.code, 2);
  EXPECT_NE(run.out.find("no viewer.html"), std::string::npos) << run.out;
  run = romopt::test::romopt("view " + (d / "a").string() + " --port 70000");
  EXPECT_EQ(run.code, 2);
  EXPECT_NE(run.out.find("--port"), std::string::npos) << run.out;
  run = romopt::test::romopt("view");
  EXPECT_EQ(run.code, 2);
  std::ofstream(d / "empty/viewer.html") << "<html></html>";
  run = romopt::test::romopt("view " + (d / "empty").string());
  EXPECT_EQ(run.code, 2);
  EXPECT_NE(run.out.find("not a romopt viewer page"), std::string::npos) << run.out;
}
