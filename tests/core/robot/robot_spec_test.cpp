// The robot spec parser: the project's specs parse; bad input is an InputError naming the file
// and the JSON pointer or URDF element.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "romopt/common/error.h"
#include "romopt/robot/robot.h"
#include "romopt/robot/robot_spec.h"

using nlohmann::json;
using romopt::InputError;
using romopt::robot::RobotSpec;

namespace {

std::string read(const std::string& rel) {
  std::ifstream in(std::string(ROMOPT_SOURCE_DIR) + "/" + rel);
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

struct Files {
  json spec = json::parse(read("plugins/robots/cassie/cassie.spec.json"));
  std::string urdf = read("plugins/robots/cassie/cassie.urdf");
};

RobotSpec parse(const Files& f) { return romopt::robot::parse_robot_spec(f.spec, "cassie.spec.json", f.urdf, "cassie.urdf"); }

/// Expects an InputError whose message contains every one of `needles`.
void expect_error(const Files& f, const std::vector<std::string>& needles) {
  try {
    parse(f);
    FAIL() << "no error; expected one mentioning " << needles[0];
  } catch (const InputError& e) {
    const std::string msg = e.what();
    for (const auto& n : needles) EXPECT_NE(msg.find(n), std::string::npos) << "'" << n << "' not in: " << msg;
  }
}

TEST(RobotSpec, LoadsTheProjectSpecsFromFiles) {
  const RobotSpec c = romopt::robot::load_robot_spec(std::string(ROMOPT_SOURCE_DIR) + "/plugins/robots/cassie/cassie.spec.json");
  EXPECT_EQ(c.name, "cassie");
  EXPECT_EQ(c.nq, 19);
  EXPECT_EQ(c.nv, 18);
  EXPECT_EQ(c.nu, 10);
  EXPECT_EQ(c.q_names[3], "base_qx");
  EXPECT_EQ(c.v_names[5], "base_wz");
  EXPECT_TRUE(c.feet[0].flat_axis.has_value());
  EXPECT_TRUE(c.poses.count("nominal_crouch"));
  const RobotSpec f = romopt::robot::load_robot_spec(std::string(ROMOPT_SOURCE_DIR) + "/plugins/robots/five_link/five_link.spec.json");
  EXPECT_EQ(f.nq, 7);
  EXPECT_EQ(f.nu, 4);
  EXPECT_EQ(f.q_names[2], "base_pitch");
  EXPECT_NEAR(f.total_mass(), 20.0, 1e-12);
  EXPECT_THROW(romopt::robot::load_robot_spec("/nonexistent/x.spec.json"), InputError);
}

TEST(RobotSpec, SignedPermutation) {
  romopt::robot::SignedPermutation p{{1, 0, 2}, {1.0, 1.0, -1.0}};
  const Eigen::Vector3d x(1, 2, 3);
  EXPECT_EQ(p.apply(x), Eigen::Vector3d(2, 1, -3));
  EXPECT_EQ(p.matrix() * x, p.apply(x));
  EXPECT_TRUE(p.is_involution());
  romopt::robot::SignedPermutation bad{{1, 2, 0}, {1.0, 1.0, 1.0}};
  EXPECT_FALSE(bad.is_involution());
}

TEST(RobotSpec, TorqueLimitSelection) {
  Files f;
  RobotSpec s = parse(f);
  s.select_torque_limits("motor");
  EXPECT_NEAR(s.torque_limit[0], 112.5, 1e-12);
  EXPECT_NEAR(s.torque_limit[4], 195.2, 1e-12);
  EXPECT_NEAR(s.torque_limit[9], 45.0, 1e-12);
  s.select_torque_limits("urdf");
  EXPECT_DOUBLE_EQ(s.torque_limit[9], 300.0);
  EXPECT_THROW(s.select_torque_limits("weak"), InputError);
}

TEST(RobotSpecErrors, MissingFrame) {
  Files f;
  f.spec["feet"][0]["frame"] = "toe_lef";
  expect_error(f, {"cassie.spec.json:/feet/0/frame", "toe_lef", "cassie.urdf"});
  Files g;
  g.spec["loop_closures"][1]["frame_b"] = "femur_right";
  expect_error(g, {"cassie.spec.json:/loop_closures/1/frame_b", "femur_right"});
}

TEST(RobotSpecErrors, JointLimitLowerAboveUpper) {
  Files f;
  const std::string from = "lower=\"-0.873\" upper=\"1.396\"";
  const auto at = f.urdf.find(from);
  ASSERT_NE(at, std::string::npos);
  f.urdf.replace(at, from.size(), "lower=\"1.5\" upper=\"1.396\"");
  expect_error(f, {"cassie.urdf", "hip_pitch_left", "lower"});
  Files g;
  g.spec["joints"] = {{"knee_left", {{"lower", -0.5}, {"upper", -1.0}}}};
  expect_error(g, {"cassie.spec.json:/joints/knee_left", "lower"});
}

// Joint springs: the springy Cassie's spec file gives its four springs; stiffness and rest angle
// are checked at their pointers.
TEST(RobotSpec, JointSprings) {
  const RobotSpec s =
      romopt::robot::load_robot_spec(std::string(ROMOPT_SOURCE_DIR) + "/plugins/robots/cassie/cassie_springs.spec.json");
  EXPECT_EQ(s.name, "cassie_springs");
  EXPECT_EQ(s.nq, 23);
  EXPECT_TRUE(s.has_springs());
  int springs = 0;
  for (const auto& jt : s.joints)
    if (jt.stiffness > 0) {
      ++springs;
      EXPECT_EQ(s.stiffness[jt.v_index], jt.stiffness);
      EXPECT_EQ(jt.stiffness, jt.name.rfind("knee_joint", 0) == 0 ? 1500.0 : 1250.0) << jt.name;
    }
  EXPECT_EQ(springs, 4);
  // the mirror swaps the springs too
  const int l = s.joints[s.joint_index("knee_joint_left")].q_index, r = s.joints[s.joint_index("knee_joint_right")].q_index;
  Eigen::VectorXd q = s.neutral_q();
  q[l] = 0.01;
  EXPECT_EQ(s.mirror_q.apply(q)[r], 0.01);
  Files f;
  f.spec["joints"] = {{"knee_left", {{"stiffness", -1.0}}}};
  expect_error(f, {"cassie.spec.json:/joints/knee_left/stiffness", ">= 0"});
  Files g;
  g.spec["joints"] = {{"knee_left", {{"spring_reference", "zero"}}}};
  expect_error(g, {"cassie.spec.json:/joints/knee_left/spring_reference"});
  EXPECT_FALSE(parse(Files{}).has_springs());
}

TEST(RobotSpecErrors, UrdfThatDoesNotParse) {
  Files f;
  f.urdf = "<robot name=\"x\"><link name=\"a\"></robot";
  expect_error(f, {"cassie.urdf", "parse"});
}

TEST(RobotSpecErrors, JointsActuatorsAndMirror) {
  Files a;
  a.spec["actuators"][3]["joint"] = "hip_yaw_middle";
  expect_error(a, {"cassie.spec.json:/actuators/3/joint", "hip_yaw_middle"});
  Files b;
  b.spec["actuators"][0]["gear_ratio"] = -25;
  expect_error(b, {"/actuators/0/gear_ratio", "> 0"});
  Files c;  // hip roll flipped on one side only: not a mirror of the limits
  c.spec["mirror"]["negate_joints"] = {"hip_roll_left", "hip_yaw_left", "hip_yaw_right"};
  expect_error(c, {"cassie.spec.json:/mirror", "hip_roll"});
  Files d;
  d.spec["mirror"]["negate_base_q"] = {"y", "roll"};
  expect_error(d, {"/mirror/negate_base_q/1", "roll"});
  Files e;
  e.spec["mirror"]["swap"][0] = {"hip_roll_left", "hip_yaw_right"};
  expect_error(e, {"/mirror"});
}

TEST(RobotSpecErrors, BaseKeysAndPoses) {
  Files a;
  a.spec["base"]["type"] = "hovering";
  expect_error(a, {"/base/type", "hovering"});
  Files b;
  b.spec["base"]["link"] = "thigh_left";
  expect_error(b, {"/base/link", "pelvis"});
  Files c;
  c.spec["poses"]["nominal_crouch"]["joints"]["knee_left"] = 0.0;
  expect_error(c, {"/poses/nominal_crouch/joints/knee_left", "outside"});
  Files d;
  d.spec["frobnicate"] = true;
  expect_error(d, {"cassie.spec.json:/frobnicate", "unknown key"});
  Files e;
  e.spec.erase("actuators");
  expect_error(e, {"cassie.spec.json:/actuators", "missing"});
  Files g;
  g.spec["loop_closures"][0]["distance"] = -0.5;
  expect_error(g, {"/loop_closures/0/distance"});
  Files h;
  h.spec["feet"][1]["points"][0]["point"] = {0.1, 0.2};
  expect_error(h, {"/feet/1/points/0/point", "3 numbers"});
}

TEST(RobotSpecErrors, EveryProblemIsReportedAtOnce) {
  Files f;
  f.spec["feet"][0]["frame"] = "nope1";
  f.spec["feet"][1]["frame"] = "nope2";
  f.spec["friction_coefficient"] = 0;
  try {
    parse(f);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_GE(e.issues().size(), 3u);
  }
}

}  // namespace
