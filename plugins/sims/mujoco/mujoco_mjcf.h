#pragma once
// Generating the MJCF model of a robot from romopt's parsed robot spec and multibody::Model (the
// same data every other engine and the optimizers use; no model files are copied).
//
//  * One MuJoCo body per romopt body, placed by the body's joint frame (p_parent, R_parent); its
//    joint (hinge/slide, axis in the body frame) at the body origin; the inertial from the merged
//    body's mass, centre of mass and full inertia. Floating base: a freejoint on the base body.
//    Planar base (romopt: massless virtual x and z bodies + the base): one base body with three
//    joints, slide x, slide z, hinge pitch (MuJoCo composes the joints of a body in order).
//  * Joint damping and armature (the model's v_damping / v_armature = rotor inertia × gear²),
//    position limits, one motor per actuator (gear = the actuator's entry of B, ctrlrange = ±
//    torque limit).
//  * Loop closures (rods of fixed length, e.g. Cassie's achilles rods): a spatial tendon between
//    two sites + a tendon equality constraint. MuJoCo's `connect` pins two points together (zero
//    length, three rows) and cannot hold a 0.5 m rod without an extra rod body (which would add
//    mass and a free spin the model does not have); the tendon equality is the one-row distance
//    constraint ‖p_a − p_b‖ = L. MJCF's polycoef is relative to the tendon's length at qpos0,
//    which the compiler computes: MujocoSimulator sets eq_data[0] = L − tendon_length0 after load.
//  * Contact: a sphere of contact_radius centred at each contact point of the spec (named
//    "contact<i>", RobotSpec::contact_points() order); only these collide, and only with the
//    ground. The ground plane is lowered by the radius so the contact point itself touches it.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "romopt/multibody/model.h"
#include "romopt/robot/robot_spec.h"
#include "romopt/terrain/terrain.h"

namespace romopt::sim::mujoco_internal {

struct MujocoOptions {
  double time_step = 5e-4;
  std::string integrator = "euler";  ///< "euler" (semi-implicit, damping implicit), "implicit", "rk4"
  std::string solver = "newton";     ///< "newton", "cg", "pgs"
  int solver_iterations = 100;
  double tolerance = 1e-10;
  std::string cone = "elliptic";     ///< "elliptic" or "pyramidal"
  double impratio = 1.0;
  int noslip_iterations = 10;       ///< MuJoCo's no-slip post-pass (removes friction creep)
  double friction = 0.8;
  std::vector<double> contact_solref = {0.005, 1.0};           ///< time constant s, damping ratio
  std::vector<double> contact_solimp = {0.95, 0.99, 0.001, 0.5, 2.0};
  std::vector<double> equality_solref = {0.002, 1.0};          ///< the loop closures
  std::vector<double> equality_solimp = {0.95, 0.99, 0.001, 0.5, 2.0};
  double contact_radius = 0.005;
  bool joint_limits = true;
  bool armature = true;
  bool damping = true;
  bool warm_start = true;
};

struct MjcfNames {
  std::vector<std::string> contact_geoms;  ///< per contact point
  std::vector<std::string> loop_tendons;   ///< per loop closure (tendon and equality share it)
  std::vector<double> loop_lengths;
  std::vector<std::string> actuators;      ///< per actuator
};

/// The MJCF text. InputError for what MuJoCo cannot represent (a massless moving body, an
/// actuator acting on more than one joint, more than one terrain plane).
std::string make_mjcf(const robot::RobotSpec& spec, const multibody::Model& model, const terrain::Terrain& terrain,
                      const MujocoOptions& options, const std::string& where, MjcfNames& names);

}  // namespace romopt::sim::mujoco_internal
