// `romopt inspect robot|dynamics`: output contents and error handling (exit 2 naming the field).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "cli_runner.h"
#include "romopt/multibody/multibody.h"
#include "romopt/plugin/registry.h"
#include "romopt/robot/robot.h"

namespace mb = romopt::multibody;
using nlohmann::json;

namespace {

using romopt::test::CliRun;

CliRun run(const std::string& args) { return romopt::test::romopt(args); }

std::string write_state(const std::string& name, const json& j) {
  const auto path = romopt::test::temp_dir("romopt_inspect_cli_test_") / name;
  std::ofstream(path) << j.dump();
  return path.string();
}

TEST(InspectCli, RobotJsonSummary) {
  const CliRun r = run("inspect robot cassie --json");
  ASSERT_EQ(r.code, 0) << r.out;
  const json j = json::parse(r.out);
  EXPECT_EQ(j["nq"], 19);
  EXPECT_EQ(j["nv"], 18);
  EXPECT_EQ(j["nu"], 10);
  EXPECT_NEAR(j["total_mass"].get<double>(), 33.0052, 1e-9);
  EXPECT_EQ(j["joints"].size(), 12u);
  EXPECT_EQ(j["joints"][3]["name"], "knee_left");
  EXPECT_DOUBLE_EQ(j["joints"][3]["lower"].get<double>(), -2.862);
  EXPECT_EQ(j["loop_closures"].size(), 2u);
  EXPECT_EQ(j["feet"][0]["points"].size(), 2u);
  const CliRun m = run("inspect robot cassie --json --options '{\"torque_limits\":\"motor\"}'");
  ASSERT_EQ(m.code, 0) << m.out;
  EXPECT_NEAR(json::parse(m.out)["actuators"][0]["torque_limit"].get<double>(), 112.5, 1e-12);
  const CliRun t = run("inspect robot five_link");
  ASSERT_EQ(t.code, 0) << t.out;
  EXPECT_NE(t.out.find("nq 7"), std::string::npos) << t.out;
}

TEST(InspectCli, DynamicsMatchesTheLibrary) {
  auto robot = romopt::plugin::Registry::global().create<romopt::robot::Robot>("cassie");
  const auto& m = robot->model();
  const Eigen::VectorXd q = robot->standing_pose();
  Eigen::VectorXd v = Eigen::VectorXd::LinSpaced(18, -1, 1);
  json st{{"q", std::vector<double>(q.data(), q.data() + q.size())}, {"v", std::vector<double>(v.data(), v.data() + v.size())}};
  const CliRun r = run("inspect dynamics --robot cassie --json --state " + write_state("ok.json", st));
  ASSERT_EQ(r.code, 0) << r.out;
  const json j = json::parse(r.out);
  mb::Data<double> d(m);
  const Eigen::MatrixXd M = mb::crba<double>(m, d, q);
  const Eigen::VectorXd h = mb::bias<double>(m, d, q, v);
  ASSERT_EQ(j["M"].size(), 18u);
  ASSERT_EQ(j["M"][0].size(), 18u);
  for (int a = 0; a < 18; ++a) {
    EXPECT_DOUBLE_EQ(j["bias"][a].get<double>(), h[a]);
    for (int b = 0; b < 18; ++b) EXPECT_DOUBLE_EQ(j["M"][a][b].get<double>(), M(a, b));
  }
  ASSERT_EQ(j["contact_points"].size(), 4u);
  for (const auto& c : j["contact_points"]) {
    EXPECT_NEAR(c["position"][2].get<double>(), 0.0, 1e-9);  // standing: feet on the ground
    EXPECT_EQ(c["jacobian"].size(), 3u);
    EXPECT_EQ(c["jacobian"][0].size(), 18u);
  }
  for (const auto& l : j["loop_closures"]) EXPECT_LT(std::abs(l["residual"].get<double>()), 1e-9);
  EXPECT_EQ(j["com"].size(), 3u);
  EXPECT_FALSE(j.contains("vdot"));
  // with u: vdot = M⁻¹ (B u − h)
  st["u"] = std::vector<double>(10, 1.0);
  const CliRun ru = run("inspect dynamics --robot cassie --json --state " + write_state("u.json", st));
  ASSERT_EQ(ru.code, 0) << ru.out;
  const json ju = json::parse(ru.out);
  const Eigen::VectorXd vdot = M.llt().solve(robot->B() * Eigen::VectorXd::Ones(10) - h);
  for (int a = 0; a < 18; ++a) EXPECT_NEAR(ju["vdot"][a].get<double>(), vdot[a], 1e-9 * (1 + std::abs(vdot[a])));
}

TEST(InspectCli, BadStateFilesNameTheField) {
  struct Case {
    json state;
    std::string needle;
  };
  const std::vector<double> q7 = {0, 1, 0, 0.3, 0.3, 0.3, 0.3}, v7(7, 0.0);
  const std::vector<Case> cases = {
      {{{"q", std::vector<double>(6, 0.0)}, {"v", v7}}, "/q: expected 7 numbers, got 6"},
      {{{"q", q7}}, "/v: required"},
      {{{"q", q7}, {"v", json::array({0, 0, 0, 0, nullptr, 0, 0})}}, "/v/4"},
      {{{"q", q7}, {"v", v7}, {"u", std::vector<double>(3, 0.0)}}, "/u: expected 4 numbers"},
      {{{"q", q7}, {"v", v7}, {"u", std::vector<double>(4, 0.0)}, {"lambda", std::vector<double>(5, 0.0)}},
       "/lambda: expected 4 numbers"},
      {{{"q", q7}, {"v", v7}, {"qdot", v7}}, "/qdot: unknown field"},
  };
  for (size_t i = 0; i < cases.size(); ++i) {
    const CliRun r = run("inspect dynamics --robot five_link --state " + write_state("bad" + std::to_string(i) + ".json", cases[i].state));
    EXPECT_EQ(r.code, 2) << r.out;
    EXPECT_NE(r.out.find(cases[i].needle), std::string::npos) << "case " << i << ": " << r.out;
  }
  // a non-unit quaternion, a missing file, an unknown robot
  std::vector<double> q(19, 0.0);
  q[2] = 1.0;
  q[6] = 2.0;
  CliRun r = run("inspect dynamics --robot cassie --state " + write_state("quat.json", {{"q", q}, {"v", std::vector<double>(18, 0.0)}}));
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find("quaternion"), std::string::npos) << r.out;
  r = run("inspect dynamics --robot cassie --state /nonexistent/state.json");
  EXPECT_EQ(r.code, 2);
  r = run("inspect robot no_such_robot");
  EXPECT_EQ(r.code, 2);
  r = run("inspect dynamics --state x.json");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find("--robot"), std::string::npos) << r.out;
}

}  // namespace
