#pragma once
// Small URDF models for the multibody tests.
#include <string>

namespace romopt::multibody::test {

inline std::string inertial(double m, const char* xyz, const char* rpy, double ixx, double iyy,
                            double izz, double ixy = 0, double ixz = 0, double iyz = 0) {
  return "<inertial><origin xyz=\"" + std::string(xyz) + "\" rpy=\"" + rpy + "\"/><mass value=\"" +
         std::to_string(m) + "\"/><inertia ixx=\"" + std::to_string(ixx) + "\" iyy=\"" +
         std::to_string(iyy) + "\" izz=\"" + std::to_string(izz) + "\" ixy=\"" +
         std::to_string(ixy) + "\" ixz=\"" + std::to_string(ixz) + "\" iyz=\"" +
         std::to_string(iyz) + "\"/></inertial>";
}

/// Double pendulum about y, fixed base.
inline std::string doublePendulum(double damping = 0.0) {
  const std::string d = "<dynamics damping=\"" + std::to_string(damping) + "\"/>";
  return "<robot name=\"double_pendulum\">"
         "<link name=\"base\">" + inertial(1.0, "0 0 0", "0 0 0", 0.1, 0.1, 0.1) + "</link>"
         "<link name=\"link1\">" + inertial(1.0, "0 0 -0.5", "0 0 0", 0.02, 0.03, 0.01) + "</link>"
         "<link name=\"link2\">" + inertial(0.7, "0 0 -0.4", "0 0 0", 0.015, 0.02, 0.005) + "</link>"
         "<joint name=\"j1\" type=\"continuous\"><parent link=\"base\"/><child link=\"link1\"/>"
         "<origin xyz=\"0 0 0\"/><axis xyz=\"0 1 0\"/>" + d + "</joint>"
         "<joint name=\"j2\" type=\"revolute\"><parent link=\"link1\"/><child link=\"link2\"/>"
         "<origin xyz=\"0 0 -1\"/><axis xyz=\"0 1 0\"/><limit lower=\"-2\" upper=\"2\" effort=\"50\" velocity=\"10\"/>" + d +
         "</joint></robot>";
}

/// Floating base, a branched chain with a fixed joint (with mass), skewed axes, a prismatic joint.
inline std::string floatingChain(double damping = 0.0) {
  const std::string d = "<dynamics damping=\"" + std::to_string(damping) + "\"/>";
  return "<robot name=\"floating_chain\">"
         "<link name=\"base\">" + inertial(3.0, "0.01 0.02 -0.03", "0.1 0.2 0.3", 0.05, 0.06, 0.04, 0.001, 0.002, 0.003) + "</link>"
         "<link name=\"a1\">" + inertial(1.2, "0.1 0 -0.2", "0 0.3 0", 0.02, 0.03, 0.01) + "</link>"
         "<link name=\"a2\">" + inertial(0.8, "0 0.05 -0.25", "0.2 0 0", 0.01, 0.02, 0.015) + "</link>"
         "<link name=\"sensor\">" + inertial(0.3, "0.02 0.01 0", "0 0 0.5", 0.001, 0.002, 0.003) + "</link>"
         "<link name=\"b1\">" + inertial(0.9, "0 0 -0.2", "0 0 0", 0.02, 0.02, 0.01) + "</link>"
         "<link name=\"b2\">" + inertial(0.4, "0.05 0 -0.1", "0 0 0", 0.004, 0.003, 0.002) + "</link>"
         "<joint name=\"ja1\" type=\"revolute\"><parent link=\"base\"/><child link=\"a1\"/>"
         "<origin xyz=\"0.1 0.2 -0.1\" rpy=\"0.3 -0.2 0.1\"/><axis xyz=\"0.3 0.5 0.8\"/><limit lower=\"-1.5\" upper=\"1.5\" effort=\"10\" velocity=\"5\"/>" + d + "</joint>"
         "<joint name=\"ja2\" type=\"revolute\"><parent link=\"a1\"/><child link=\"a2\"/>"
         "<origin xyz=\"0 0 -0.4\" rpy=\"0 0 0.4\"/><axis xyz=\"1 0 0\"/><limit lower=\"-1.5\" upper=\"1.5\" effort=\"10\" velocity=\"5\"/>" + d + "</joint>"
         "<joint name=\"jsensor\" type=\"fixed\"><parent link=\"a2\"/><child link=\"sensor\"/>"
         "<origin xyz=\"0.05 0 -0.3\" rpy=\"0.5 0.1 0\"/></joint>"
         "<joint name=\"jb1\" type=\"prismatic\"><parent link=\"base\"/><child link=\"b1\"/>"
         "<origin xyz=\"-0.1 -0.2 -0.1\"/><axis xyz=\"0 0.6 0.8\"/><limit lower=\"-0.2\" upper=\"0.2\" effort=\"100\" velocity=\"1\"/>" + d + "</joint>"
         "<joint name=\"jb2\" type=\"continuous\"><parent link=\"b1\"/><child link=\"b2\"/>"
         "<origin xyz=\"0 0 -0.35\" rpy=\"0 0.2 0\"/><axis xyz=\"0 0 1\"/>" + d + "</joint>"
         "</robot>";
}

/// FACTS.md's five-link planar walker (torso point mass 10 kg at 0.3 m, inertia 0.5; thighs and
/// shins 0.5 m, 2.5 kg at midpoints, zero inertia).
inline std::string fiveLink() {
  auto leg = [](const std::string& side) {
    return "<link name=\"" + side + "_upper_leg\">" + inertial(2.5, "0 0 -0.25", "0 0 0", 0, 0, 0) + "</link>"
           "<link name=\"" + side + "_lower_leg\">" + inertial(2.5, "0 0 -0.25", "0 0 0", 0, 0, 0) + "</link>"
           "<joint name=\"" + side + "_hip_pin\" type=\"continuous\"><parent link=\"torso\"/><child link=\"" + side + "_upper_leg\"/>"
           "<origin xyz=\"0 0 0\"/><axis xyz=\"0 1 0\"/></joint>"
           "<joint name=\"" + side + "_knee_pin\" type=\"continuous\"><parent link=\"" + side + "_upper_leg\"/><child link=\"" + side + "_lower_leg\"/>"
           "<origin xyz=\"0 0 -0.5\"/><axis xyz=\"0 1 0\"/></joint>";
  };
  return "<robot name=\"five_link\"><link name=\"torso\">" + inertial(10, "0 0 0.3", "0 0 0", 0.5, 0.5, 0.5) +
         "</link>" + leg("left") + leg("right") + "</robot>";
}

}  // namespace romopt::multibody::test
