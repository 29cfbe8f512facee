#pragma once
// Left/right symmetrization of a robot: makes a model whose mirror (the spec's mirror_q/v/u and
// mirror_feet, a reflection S = diag(1, −1, 1) through the world x-z plane) is exact to
// round-off, for URDFs written from measured numbers that are only nearly symmetric.
//
// The mirror pairs every body A with a body B = mirror(A) (through the joints: mirror_v maps
// A's joint onto B's; the base is its own image). For an exactly symmetric model there are
// constant improper isometries C_A (the "body mirror maps", x ↦ R x + p with det R = −1) with
//
//     S · T_A(q) = T_B(mirror_q(q)) · C_A      for every q,
//
// where T_A is the body's pose in the world; C_B = C_A⁻¹. `symmetrize` makes this hold:
//  1. Snap placement rotations (every joint origin, every merged-link frame): a rotation that
//     maps a coordinate axis to within `snap_angle` of a coordinate axis (±) is changed so that
//     it does so exactly (URDF angles written 1.570796 become π/2); the other entries are kept
//     and re-orthonormalized.
//  2. Walk the tree from the base (C of the world = S): each pair's joint offsets are replaced
//     by the mean of the offset and the reflected offset of the partner (lateral offsets
//     ±0.135 and ±0.1351 become ±0.13505), so that every C_A is linear (p = 0);
//     C_A = P_B⁻¹ · C_parent(A) · P_A from the placements P; the joint axes are replaced by the
//     mean of the axis and the partner's reflected axis (σ a_B = −R_C a_A for revolute joints,
//     σ a_B = R_C a_A for prismatic ones, σ the sign of the mirror on the coordinate).
//  3. Each pair's inertias become the mean of the body's spatial inertia and the reflected
//     spatial inertia of its partner (mass, first moment and second moment averaged: mass
//     m̄ = (m_A + m_B)/2, com = C·com, I = R_C I R_Cᵀ); a body that is its own image (the
//     pelvis) is averaged with its own reflection (CoM y = 0 and Ixy = Iyz = 0 in the base
//     frame). Since M(q) and h(q, v) are linear in the inertias, on mirror-exact kinematics
//     M_sym(q) = (M(q) + P M(mirror q) Pᵀ) / 2 and likewise for h: the reference model's mirror
//     error is exactly twice its distance to the symmetrized model. Total mass is preserved.
//  4. Contact points (point k of foot f ↔ point k of foot mirror_feet[f]) and loop-closure
//     points (closures paired by their bodies) are averaged with their partners' reflected
//     points (points that are mirror images to round-off keep their numbers); paired
//     loop-closure distances are averaged.
// Armature and damping of mirrored joints and gravity (no y component) must already be
// symmetric; a mismatch, a mirror map that does not fit the tree, or a left/right difference
// beyond the options' bounds (then the model is not "nearly" symmetric, and averaging would hide
// an error) throws romopt::InputError naming the bodies. The result is checked: at random
// states S T_A(q) = T_B(mirror q) C_A must hold to 1e-10 for every body.
//
// Frames of merged links are only snapped, not paired: points on them are symmetrized through
// the spec's points. Joint limits are not touched (the spec parser checks that they mirror).
#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "romopt/multibody/model.h"
#include "romopt/robot/robot_spec.h"

namespace romopt::robot {

/// x ↦ R x + p; for a body mirror map R is orthogonal with det R = −1.
struct MirrorMap {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  Eigen::Vector3d apply(const Eigen::Vector3d& x) const { return R * x + p; }
  MirrorMap inverse() const { return {R.transpose(), -(R.transpose() * p)}; }
};

struct SymmetrizeOptions {
  /// Rotations that map a coordinate axis to within this angle (rad) of a coordinate axis are
  /// snapped to map it exactly.
  double snap_angle = 1e-5;
  /// Largest accepted left/right mismatch of a joint axis after snapping (rad).
  double max_axis_mismatch = 1e-3;
  /// Largest accepted left/right mismatch of a position: joint offset, CoM, point (m).
  double max_offset = 0.01;
  /// Largest accepted |m_A − m_B| / max(m_A, m_B) of a mirror pair.
  double max_relative_mass = 0.05;
};

/// What symmetrization changed in one body (new − reference, in the body frame).
struct BodyChange {
  std::string body;
  double mass = 0;      ///< |Δ mass|, kg
  double com = 0;       ///< ‖Δ com‖, m
  double inertia = 0;   ///< largest |Δ entry| of the rotational inertia about the CoM, kg·m²
  double rotation = 0;  ///< angle of the change of the joint placement's rotation, rad
  double offset = 0;    ///< ‖Δ‖ of the joint placement's offset, m
  double axis = 0;      ///< angle of the change of the joint axis, rad
};

struct SymmetrizeReport {
  std::vector<BodyChange> bodies;  ///< every body, model order
  double max_mass = 0, max_com = 0, max_inertia = 0, max_rotation = 0, max_offset = 0, max_axis = 0;
  std::string max_mass_body, max_com_body, max_inertia_body;
  double max_frame_rotation = 0;  ///< largest snap of a merged-link frame, rad
  double max_point = 0;           ///< largest move of a contact or loop-closure point, m
  double max_distance = 0;        ///< largest change of a loop-closure distance, m
  nlohmann::json to_json() const;
};

struct SymmetrizedRobot {
  RobotSpec spec;          ///< the spec with symmetrized points (spec.symmetrized = true)
  multibody::Model model;  ///< the symmetrized model
  SymmetrizeReport report;
};

/// The symmetrized spec and model (see the file comment). `model` is the spec's model
/// (build_model(spec)). Throws InputError when the robot is not nearly symmetric under its mirror.
SymmetrizedRobot symmetrize(const RobotSpec& spec, const multibody::Model& model,
                            const SymmetrizeOptions& options = {});

/// The mirror image of every body (mirror_body(...)[A] = B) through the spec's mirror_v.
/// Throws InputError when the mirror does not map bodies onto bodies of the same kind, or a
/// body's parent onto the image's parent.
std::vector<int> mirror_bodies(const RobotSpec& spec, const multibody::Model& model);

/// The body mirror maps C_A = T_B(mirror q0)⁻¹ · S · T_A(q0) at q0 = the neutral configuration
/// (constant in q when the model is mirror-exact).
std::vector<MirrorMap> body_mirror_maps(const RobotSpec& spec, const multibody::Model& model);

/// A rotation snapped as in step 1 (the input when no axis is within `snap_angle`).
Eigen::Matrix3d snap_rotation(const Eigen::Matrix3d& R, double snap_angle);

}  // namespace romopt::robot
