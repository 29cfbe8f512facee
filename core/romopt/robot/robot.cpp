#include "romopt/robot/robot.h"

#include <Eigen/Geometry>

#include "romopt/common/error.h"
#include "romopt/multibody/kinematics.h"
#include "romopt/robot/inverse_kinematics.h"

namespace romopt::robot {

namespace mb = romopt::multibody;

Robot::~Robot() = default;

Eigen::VectorXd Robot::pose(const std::string& name) const {
  const auto& s = spec();
  auto it = s.poses.find(name);
  if (it == s.poses.end()) {
    std::string names;
    for (const auto& [k, v] : s.poses) names += (names.empty() ? "" : ", ") + k;
    throw InputError(s.spec_file + ":/poses", "robot '" + s.name + "' has no pose '" + name + "' (poses: " + names + ")");
  }
  return it->second;
}

std::vector<int> Robot::contact_frame_ids() const {
  std::vector<int> ids;
  for (const auto& c : spec().contact_points()) ids.push_back(model().frameId(c.frame, spec().spec_file));
  return ids;
}

mb::ConstraintSet Robot::loop_closure_constraints() const {
  mb::ConstraintSet set;
  const auto& s = spec();
  for (const auto& l : s.loop_closures) {
    mb::DistanceConstraint d;
    d.frame_a = model().frameId(l.frame_a, s.spec_file);
    d.point_a = l.point_a;
    d.frame_b = model().frameId(l.frame_b, s.spec_file);
    d.point_b = l.point_b;
    d.distance = l.distance;
    set.distances.push_back(d);
  }
  return set;
}

mb::ConstraintSet Robot::contact_constraints(const std::vector<int>& feet, bool with_loops,
                                             const Eigen::VectorXd& q_anchor) const {
  const auto& s = spec();
  mb::ConstraintSet set = with_loops ? loop_closure_constraints() : mb::ConstraintSet{};
  std::unique_ptr<mb::Data<double>> data;
  if (q_anchor.size() == model().nq) {
    data = std::make_unique<mb::Data<double>>(model());
    mb::forwardKinematics<double>(model(), *data, q_anchor);
  }
  const bool planar = s.base_type == BaseType::kPlanar;
  for (int f : feet) {
    if (f < 0 || f >= static_cast<int>(s.feet.size()))
      throw InputError(s.spec_file, "foot index " + std::to_string(f) + " out of range");
    for (const auto& p : s.feet[f].points) {
      const int fid = model().frameId(p.frame, s.spec_file);
      mb::PointContact c = planar ? mb::PointContact::planar(fid, p.point)
                                  : mb::PointContact{fid, p.point, {true, true, true}, Eigen::Vector3d::Zero()};
      if (data) c.anchor = mb::pointPosition<double>(model(), *data, fid, p.point);
      set.contacts.push_back(c);
    }
  }
  return set;
}

Eigen::VectorXd Robot::standing_pose() const {
  if (!standing_cache_) standing_cache_ = std::make_shared<const Eigen::VectorXd>(standing_pose(spec().standing.pelvis_height));
  return *standing_cache_;
}

Eigen::VectorXd Robot::standing_pose(double pelvis_height) const {
  const IkResult r = solve_standing_pose(*this, pelvis_height);
  if (!r.success)
    throw StudyError("standing pose of robot '" + spec().name + "' at pelvis height " + std::to_string(pelvis_height) +
                     " m not found: " + r.message);
  return r.q;
}

namespace {

/// The standing IK in the ground frame G (the ground is z = 0 there): a floating base at p_base
/// with orientation R_base (a planar one upright at `pelvis_height`), and the CoM `com_offset`
/// from the support's centre on G's x, y. The callers check `pelvis_height`.
IkResult standing_ik(const Robot& robot, double pelvis_height, const Eigen::Vector3d& p_base,
                     const Eigen::Matrix3d& R_base, const Eigen::Vector2d& com_offset, const IkOptions& options) {
  const auto& s = robot.spec();
  const auto& m = robot.model();
  InverseKinematics ik(robot, options);
  Eigen::VectorXd q0 = s.standing.guess.empty() ? s.neutral_q() : robot.pose(s.standing.guess);
  const bool planar = s.base_type == BaseType::kPlanar;
  const bool floating = s.base_type == BaseType::kFloating;
  const int base = m.frameId(s.base_link, s.spec_file);
  if (floating) {
    q0.head<3>() = p_base;
    const Eigen::Quaterniond r(R_base);
    q0.segment<4>(3) << r.x(), r.y(), r.z(), r.w();
    ik.add_point_position(base, Eigen::Vector3d::Zero(), p_base, kXYZ, kHard);
    ik.add_frame_orientation(base, R_base, kXYZ, kHard);
  } else if (planar) {
    q0.head<3>() << 0, pelvis_height, 0;
    ik.add_point_position(base, Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, pelvis_height), {true, false, true}, kHard);
    ik.add_frame_orientation(base, Eigen::Matrix3d::Identity(), {false, true, false}, kHard);
  }
  // Each stance foot on the ground and flat, its centre (mean of its points) under the CoM
  // along x (feet side by side), and the CoM over the middle of the support along y.
  std::vector<std::pair<int, Eigen::Vector3d>> support;
  for (int f : s.standing.stance_feet) {
    const auto& foot = s.feet[f];
    const int fid = m.frameId(foot.frame, s.spec_file);
    std::vector<std::pair<int, Eigen::Vector3d>> pts;
    for (const auto& p : foot.points) {
      ik.add_point_position(fid, p.point, Eigen::Vector3d::Zero(), {false, false, true}, kHard);
      pts.emplace_back(fid, p.point);
      support.emplace_back(fid, p.point);
    }
    if (foot.flat_axis && !planar) ik.add_frame_axis(fid, *foot.flat_axis, Eigen::Vector3d::UnitZ(), 0.0, kHard);
    if (s.base_type != BaseType::kFixed)
      ik.add_com_over_points(pts, {true, false, false}, kHard, Eigen::Vector3d(com_offset.x(), 0, 0));
  }
  if (floating && !support.empty())
    ik.add_com_over_points(support, {false, true, false}, kHard, Eigen::Vector3d(0, com_offset.y(), 0));
  for (const auto& l : s.loop_closures)
    ik.add_distance(m.frameId(l.frame_a, s.spec_file), l.point_a, m.frameId(l.frame_b, s.spec_file), l.point_b,
                    l.distance, kHard);
  // Stay near the guess (this picks the free directions: foot placement, hip yaw, ...).
  Eigen::VectorXd w = Eigen::VectorXd::Zero(m.nv);
  w.tail(m.nv - s.base_nv).setConstant(0.1);
  ik.add_posture(q0, w);
  return ik.solve(q0);
}

}  // namespace

IkResult solve_standing_pose(const Robot& robot, double pelvis_height, const IkOptions& options) {
  if (!(pelvis_height > 0))
    throw InputError(robot.spec().spec_file + ":/standing/pelvis_height", "the pelvis height must be > 0");
  return standing_ik(robot, pelvis_height, Eigen::Vector3d(0, 0, pelvis_height), Eigen::Matrix3d::Identity(),
                     Eigen::Vector2d::Zero(), options);
}

IkResult solve_standing_pose(const Robot& robot, double pelvis_height, const Eigen::Matrix3d& ground_rotation,
                             const IkOptions& options) {
  const auto& s = robot.spec();
  if ((ground_rotation - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() <= 1e-12)  // flat
    return solve_standing_pose(robot, pelvis_height, options);
  if (s.base_type != BaseType::kFloating)
    throw InputError(s.spec_file, "a standing pose on an incline needs a floating base");
  if (!(pelvis_height > 0)) throw InputError(s.spec_file + ":/standing/pelvis_height", "the pelvis height must be > 0");
  // Solved in the ground frame G: the pelvis at Rᵀ (0, 0, h) turned by Rᵀ (upright in the world),
  // the CoM − support centre along the world vertical, Rᵀ e_z · d, with d its vertical distance,
  // found by fixed-point iteration (d changes by millimetres between passes).
  const Eigen::Matrix3d& R = ground_rotation;
  const Eigen::Vector3d up = R.transpose() * Eigen::Vector3d::UnitZ();  // world vertical in G
  const Eigen::Vector3d p_base = R.transpose() * Eigen::Vector3d(0, 0, pelvis_height);
  const auto& m = robot.model();
  std::vector<std::pair<int, Eigen::Vector3d>> support;
  for (int f : s.standing.stance_feet)
    for (const auto& pt : s.feet[f].points) support.emplace_back(m.frameId(s.feet[f].frame, s.spec_file), pt.point);
  double d = pelvis_height;
  IkResult r;
  for (int pass = 0; pass < 6; ++pass) {
    r = standing_ik(robot, pelvis_height, p_base, R.transpose(), d * up.head<2>(), options);
    if (!r.success) break;
    multibody::Data<double> data(m);
    multibody::forwardKinematics<double>(m, data, r.q);
    const Eigen::Vector3d com = multibody::centerOfMass<double>(m, data);
    Eigen::Vector3d centre = Eigen::Vector3d::Zero();
    for (const auto& [frame, pt] : support) centre += multibody::pointPosition<double>(m, data, frame, pt);
    centre /= static_cast<double>(support.size());
    const double d_new = (com - centre).dot(up);  // the CoM's height above the support along the vertical
    const bool done = std::abs(d_new - d) < 1e-9;
    d = d_new;
    if (done) break;
  }
  // to the world: q_world = R ⊕ q_G (base position and orientation turned by R)
  r.q.head<3>() = R * r.q.head<3>();
  const Eigen::Quaterniond qb(R * Eigen::Quaterniond(r.q[6], r.q[3], r.q[4], r.q[5]).toRotationMatrix());
  r.q.segment<4>(3) << qb.x(), qb.y(), qb.z(), qb.w();
  return r;
}

mb::Model build_model(const RobotSpec& spec) {
  mb::ModelOptions opt;
  opt.base = spec.base_type;
  opt.read_damping = true;
  mb::Model model = mb::Model::fromUrdfString(spec.urdf_text, opt, spec.urdf_file);
  for (const auto& j : spec.joints) {
    const int id = model.jointId(j.name, spec.spec_file);
    if (model.joints[id].idx_q != j.q_index || model.joints[id].idx_v != j.v_index)
      throw InputError(spec.spec_file, "joint '" + j.name + "' has a different coordinate in the model");
    model.setDamping(j.name, j.damping);
    model.setArmature(j.name, j.armature);
  }
  if (model.nq != spec.nq || model.nv != spec.nv)
    throw InputError(spec.spec_file, "the model's dimensions differ from the spec's");
  for (const auto& l : spec.links())
    if (!model.hasFrame(l)) throw InputError(spec.spec_file, "link '" + l + "' is not a frame of the model");
  return model;
}

SpecRobot::SpecRobot(RobotSpec spec) : spec_(std::move(spec)), model_(build_model(spec_)) {}

SpecRobot::SpecRobot(RobotSpec spec, mb::Model model) : spec_(std::move(spec)), model_(std::move(model)) {
  if (model_.nq != spec_.nq || model_.nv != spec_.nv)
    throw InputError(spec_.spec_file, "the model's dimensions differ from the spec's");
  for (const auto& j : spec_.joints) {
    const int id = model_.jointId(j.name, spec_.spec_file);
    if (model_.joints[id].idx_q != j.q_index || model_.joints[id].idx_v != j.v_index)
      throw InputError(spec_.spec_file, "joint '" + j.name + "' has a different coordinate in the model");
  }
}

}  // namespace romopt::robot
