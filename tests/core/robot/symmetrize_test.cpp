// Left/right symmetrization (romopt/robot/symmetrize.h) on a small, deliberately asymmetric
// biped: after symmetrize() the mirror holds to round-off in kinematics, M and h.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "romopt/common/error.h"
#include "romopt/multibody/multibody.h"
#include "romopt/robot/robot.h"
#include "romopt/robot/symmetrize.h"

namespace mb = romopt::multibody;
using romopt::InputError;
using romopt::robot::RobotSpec;
using romopt::robot::snap_rotation;
using romopt::robot::symmetrize;

namespace {

// Pelvis with a CoM y offset and products of inertia; hips (roll, origin rpy 0 1.570796 0) at
// y = 0.1 and −0.1001; knees (pitch, origin rpy 1.570796 0 0); leg masses and CoMs differ a bit.
std::string toy_urdf(double right_thigh_mass = 1.01) {
  auto link = [](const std::string& n, double m, const std::string& com, const std::string& I) {
    return "<link name=\"" + n + "\"><inertial><origin xyz=\"" + com + "\" rpy=\"0 0 0\"/><mass value=\"" +
           std::to_string(m) + "\"/><inertia " + I + "/></inertial></link>\n";
  };
  auto joint = [](const std::string& n, const std::string& p, const std::string& c, const std::string& xyz,
                  const std::string& rpy, const std::string& lim) {
    return "<joint name=\"" + n + "\" type=\"revolute\"><parent link=\"" + p + "\"/><child link=\"" + c +
           "\"/><origin xyz=\"" + xyz + "\" rpy=\"" + rpy + "\"/><axis xyz=\"0 0 1\"/><limit " + lim +
           " effort=\"100\" velocity=\"10\"/><dynamics damping=\"0.5\"/></joint>\n";
  };
  const std::string I = R"(ixx="0.02" ixy="0.001" ixz="0.002" iyy="0.03" iyz="0.0005" izz="0.01")";
  return "<?xml version=\"1.0\"?><robot name=\"toy\">\n" +
         link("pelvis", 5.0, "0.01 0.002 0.05", I) +
         link("thigh_l", 1.0, "0.2 0.001 0.003", R"(ixx="0.001" ixy="0.0001" ixz="0.0002" iyy="0.01" iyz="0.00003" izz="0.01")") +
         link("shin_l", 0.5, "0.2 0.01 0.002", R"(ixx="0.0005" ixy="0.00005" ixz="0.00001" iyy="0.005" iyz="0.00002" izz="0.005")") +
         link("thigh_r", right_thigh_mass, "0.2 -0.0012 0.003", R"(ixx="0.0011" ixy="-0.0001" ixz="0.0002" iyy="0.01" iyz="-0.00003" izz="0.01")") +
         link("shin_r", 0.49, "0.2 0.01 -0.0021", R"(ixx="0.0005" ixy="0.00005" ixz="-0.00001" iyy="0.005" iyz="-0.00002" izz="0.0051")") +
         joint("hip_l", "pelvis", "thigh_l", "0 0.1 0", "0 1.570796 0", "lower=\"-0.5\" upper=\"0.6\"") +
         joint("knee_l", "thigh_l", "shin_l", "0.4 0 0", "1.570796 0 0", "lower=\"-2\" upper=\"0\"") +
         joint("hip_r", "pelvis", "thigh_r", "0 -0.1001 0", "0 1.570796 0", "lower=\"-0.6\" upper=\"0.5\"") +
         joint("knee_r", "thigh_r", "shin_r", "0.4 0 0", "1.570796 0 0", "lower=\"-2\" upper=\"0\"") + "</robot>\n";
}

nlohmann::json toy_spec() {
  return nlohmann::json::parse(R"({
    "name": "toy", "urdf": "toy.urdf", "base": {"type": "floating", "link": "pelvis"},
    "actuators": [
      {"name": "hl", "joint": "hip_l", "gear_ratio": 10, "rotor_inertia": 1e-4, "torque_limit": 100},
      {"name": "hr", "joint": "hip_r", "gear_ratio": 10, "rotor_inertia": 1e-4, "torque_limit": 100},
      {"name": "kl", "joint": "knee_l", "torque_limit": 100},
      {"name": "kr", "joint": "knee_r", "torque_limit": 100}],
    "feet": [
      {"name": "left", "frame": "shin_l", "points": [{"name": "lf", "point": [0.4, 0, 0]}]},
      {"name": "right", "frame": "shin_r", "points": [{"name": "rf", "point": [0.4, 0, 0.0004]}]}],
    "loop_closures": [
      {"name": "rod_l", "frame_a": "pelvis", "point_a": [0, 0.1, -0.1], "frame_b": "thigh_l", "point_b": [0.1, 0, 0.02], "distance": 0.05},
      {"name": "rod_r", "frame_a": "thigh_r", "point_a": [0.1, 0, 0.0201], "frame_b": "pelvis", "point_b": [0, -0.1, -0.1], "distance": 0.0502}],
    "mirror": {
      "swap": [["hip_l", "hip_r"], ["knee_l", "knee_r"]],
      "negate_joints": ["hip_l", "hip_r"],
      "negate_base_q": ["y", "qx", "qz"], "negate_base_v": ["vy", "wx", "wz"],
      "swap_feet": [["left", "right"]]},
    "poses": {"stand": {"base": [0, 0, 0.8, 0, 0, 0, 1], "joints": {"knee_l": -0.3, "knee_r": -0.3}}},
    "standing": {"pelvis_height": 0.75, "guess": "stand", "stance_feet": ["left", "right"]}
  })");
}

RobotSpec parse(const nlohmann::json& spec = toy_spec(), const std::string& urdf = toy_urdf()) {
  return romopt::robot::parse_robot_spec(spec, "toy.spec.json", urdf, "toy.urdf");
}

Eigen::Matrix3d rpy(double r, double p, double y) {
  return (Eigen::AngleAxisd(y, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(p, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(r, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

double rel(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) { return (a - b).norm() / std::max(1.0, b.norm()); }

TEST(SnapRotation, QuarterTurnsWrittenAs1_570796BecomeExact) {
  const Eigen::Matrix3d R = rpy(1.570796, 1.570796, 0);
  const Eigen::Matrix3d X = snap_rotation(R, 1e-5);
  Eigen::Matrix3d E;
  E << 0, 1, 0, 0, 0, -1, -1, 0, 0;  // Ry(π/2) Rx(π/2)
  EXPECT_EQ(X, E);
  EXPECT_LT((X - R).norm(), 1e-6);
  EXPECT_EQ(snap_rotation(rpy(0, -1.570796, 0), 1e-5), rpy(0, -M_PI / 2, 0).array().round().matrix());
}

TEST(SnapRotation, GenericAnglesAreKeptAndOneSnappedAxisStaysOrthogonal) {
  const Eigen::Matrix3d G = rpy(0.078, 0.00549, 2.7192);
  EXPECT_EQ(snap_rotation(G, 1e-5), G);
  const Eigen::Matrix3d small = rpy(0.004, 0, 0);  // cos within 1e-5 of 1, but a real angle
  EXPECT_EQ(snap_rotation(small, 1e-5), small);
  const Eigen::Matrix3d R = rpy(0, 1.570796, 0.7);
  const Eigen::Matrix3d X = snap_rotation(R, 1e-5);
  EXPECT_LT((X.transpose() * X - Eigen::Matrix3d::Identity()).norm(), 1e-15);
  EXPECT_NEAR(X.determinant(), 1.0, 1e-15);
  EXPECT_LT((X - rpy(0, M_PI / 2, 0.7)).norm(), 1e-15);
  EXPECT_EQ(X(2, 0), -1.0);
  EXPECT_EQ(X(2, 1), 0.0);
  EXPECT_EQ(X(0, 0), 0.0);
}

TEST(Symmetrize, ToyBipedBecomesMirrorExact) {
  const RobotSpec spec = parse();
  const mb::Model ref = romopt::robot::build_model(spec);
  const auto sym = symmetrize(spec, ref);
  const mb::Model& m = sym.model;
  EXPECT_TRUE(sym.spec.symmetrized);
  EXPECT_NEAR(m.totalMass(), ref.totalMass(), 1e-14);
  // pelvis: CoM y = 0, Ixy = Iyz = 0 exactly
  const mb::Body& pelvis = m.bodies[0];
  EXPECT_EQ(pelvis.com.y(), 0.0);
  EXPECT_EQ(pelvis.inertia_com(0, 1), 0.0);
  EXPECT_EQ(pelvis.inertia_com(1, 2), 0.0);
  EXPECT_NEAR(pelvis.com.x(), 0.01, 1e-15);
  // hips at ±0.10005, thighs 1.005 kg
  const int hl = m.joints[m.jointId("hip_l")].body, hr = m.joints[m.jointId("hip_r")].body;
  EXPECT_NEAR(m.bodies[hl].p_parent.y(), 0.10005, 1e-15);
  EXPECT_EQ(m.bodies[hr].p_parent.y(), -m.bodies[hl].p_parent.y());
  EXPECT_NEAR(m.bodies[hl].mass, 1.005, 1e-15);
  EXPECT_EQ(m.bodies[hl].mass, m.bodies[hr].mass);
  EXPECT_NEAR(sym.report.max_mass, 0.005, 1e-12);
  EXPECT_NEAR(sym.report.max_offset, 5e-5, 1e-12);
  EXPECT_GT(sym.report.max_rotation, 3e-7);
  EXPECT_LT(sym.report.max_rotation, 5e-7);
  // points and loop closures averaged with their mirror images
  EXPECT_NEAR(sym.spec.feet[1].points[0].point.z(), 0.0002, 1e-15);
  EXPECT_NEAR(sym.spec.feet[0].points[0].point.z(), -0.0002, 1e-15);
  EXPECT_NEAR(sym.spec.loop_closures[0].distance, 0.0501, 1e-15);
  EXPECT_EQ(sym.spec.loop_closures[1].distance, sym.spec.loop_closures[0].distance);
  EXPECT_NEAR(sym.spec.loop_closures[0].point_b.z(), 0.02005, 1e-15);
  EXPECT_NEAR(sym.spec.loop_closures[1].point_a.z(), 0.02005, 1e-15);  // thigh frames: C = diag(1, −1, 1)

  // the mirror: kinematics of every body and point, M and h
  const romopt::robot::SpecRobot robot(sym.spec, sym.model);
  const Eigen::MatrixXd P = spec.mirror_v.matrix();
  const Eigen::Matrix3d S = Eigen::Vector3d(1, -1, 1).asDiagonal();
  mb::Data<double> d(m), dm(m);
  for (unsigned seed = 0; seed < 5; ++seed) {
    const Eigen::VectorXd q = mb::randomConfiguration(m, seed);
    const Eigen::VectorXd v = Eigen::VectorXd::Random(m.nv);
    const Eigen::VectorXd qm = robot.mirror_q(q), vm = robot.mirror_v(v);
    const Eigen::MatrixXd M = mb::crba<double>(m, d, q);
    const Eigen::MatrixXd Mm = mb::crba<double>(m, dm, qm);
    EXPECT_LT(rel(Mm, P * M * P), 1e-14);
    const Eigen::VectorXd h = mb::bias<double>(m, d, q, v);
    const Eigen::VectorXd hm = mb::bias<double>(m, dm, qm, vm);
    EXPECT_LT(rel(hm, P * h), 1e-14);
    mb::forwardKinematics<double>(m, d, q, v);
    mb::forwardKinematics<double>(m, dm, qm, vm);
    for (int f = 0; f < 2; ++f) {
      const auto& a = sym.spec.feet[f].points[0];
      const auto& b = sym.spec.feet[1 - f].points[0];
      const Eigen::Vector3d pa = mb::pointPosition<double>(m, d, m.frameId(a.frame), a.point);
      const Eigen::Vector3d pb = mb::pointPosition<double>(m, dm, m.frameId(b.frame), b.point);
      EXPECT_LT((pb - S * pa).norm(), 1e-14);
    }
    mb::ConstraintData<double> cd(m, robot.loop_closure_constraints()), cdm(m, robot.loop_closure_constraints());
    mb::computeConstraints<double>(m, d, robot.loop_closure_constraints(), cd, q);
    mb::computeConstraints<double>(m, dm, robot.loop_closure_constraints(), cdm, qm);
    EXPECT_NEAR(cd.phi[0], cdm.phi[1], 1e-14);
    EXPECT_NEAR(cd.phi[1], cdm.phi[0], 1e-14);
  }
}

TEST(Symmetrize, ReferenceMirrorErrorIsTwiceTheDistanceToTheSymmetrizedModel) {
  // M and h are linear in the inertias: on mirror-exact kinematics,
  // M(mirror q) − P M(q) P = 2 P (M_sym(q) − M(q)) P.
  const RobotSpec spec = parse();
  const auto sym = symmetrize(spec, romopt::robot::build_model(spec));
  mb::Model kin = sym.model;  // symmetrized kinematics, reference inertias
  const mb::Model ref = romopt::robot::build_model(spec);
  for (int b = 0; b < kin.nbodies(); ++b) {
    kin.bodies[b].mass = ref.bodies[b].mass;
    kin.bodies[b].com = ref.bodies[b].com;
    kin.bodies[b].inertia_com = ref.bodies[b].inertia_com;
  }
  const Eigen::MatrixXd P = spec.mirror_v.matrix();
  mb::Data<double> d(kin), ds(sym.model);
  for (unsigned seed = 0; seed < 3; ++seed) {
    const Eigen::VectorXd q = mb::randomConfiguration(kin, seed), v = Eigen::VectorXd::Random(kin.nv);
    const Eigen::VectorXd qm = spec.mirror_q.apply(q), vm = spec.mirror_v.apply(v);
    const Eigen::MatrixXd M = mb::crba<double>(kin, d, q), Mm = mb::crba<double>(kin, d, qm);
    const Eigen::MatrixXd Ms = mb::crba<double>(sym.model, ds, q);
    const Eigen::MatrixXd E = Mm - P * M * P;
    EXPECT_GT(E.norm(), 1e-4 * M.norm());  // really asymmetric
    EXPECT_LT((E - 2 * P * (Ms - M) * P).norm(), 1e-13 * M.norm());
    const Eigen::VectorXd h = mb::bias<double>(kin, d, q, v), hm = mb::bias<double>(kin, d, qm, vm);
    const Eigen::VectorXd hs = mb::bias<double>(sym.model, ds, q, v);
    EXPECT_LT(((hm - P * h) - 2 * P * (hs - h)).norm(), 1e-13 * h.norm());
  }
}

TEST(Symmetrize, IsIdempotent) {
  const RobotSpec spec = parse();
  const auto once = symmetrize(spec, romopt::robot::build_model(spec));
  const auto twice = symmetrize(once.spec, once.model);
  EXPECT_LT(twice.report.max_mass, 1e-15);
  EXPECT_LT(twice.report.max_com, 1e-15);
  EXPECT_LT(twice.report.max_inertia, 1e-15);
  EXPECT_EQ(twice.report.max_rotation, 0.0);
  EXPECT_LT(twice.report.max_offset, 1e-15);
  EXPECT_LT(twice.report.max_point, 1e-15);
  EXPECT_EQ(twice.report.max_distance, 0.0);
}

TEST(Symmetrize, RejectsWhatIsNotNearlySymmetric) {
  auto expect_error = [](const RobotSpec& s, const std::string& needle) {
    try {
      symmetrize(s, romopt::robot::build_model(s));
      FAIL() << "no error; expected one mentioning " << needle;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("toy.spec.json"), std::string::npos) << e.what();
    }
  };
  // hip roll not negated: the mirror map's signs do not fit the axes
  nlohmann::json j = toy_spec();
  j["mirror"]["negate_joints"] = nlohmann::json::array();
  auto u = toy_urdf();
  const std::string from = "lower=\"-0.6\" upper=\"0.5\"", to = "lower=\"-0.5\" upper=\"0.6\"";
  u.replace(u.find(from), from.size(), to);
  expect_error(parse(j, u), "not mirror images");
  // a thigh 30 % heavier than the other
  expect_error(parse(toy_spec(), toy_urdf(1.3)), "masses");
  // different rotor inertias on the hips
  j = toy_spec();
  j["actuators"][1]["rotor_inertia"] = 2e-4;
  expect_error(parse(j), "armature or damping");
  // a contact point far from its mirror image
  j = toy_spec();
  j["feet"][1]["points"][0]["point"] = {0.4, 0.05, 0};
  expect_error(parse(j), "contact points");
}

}  // namespace
