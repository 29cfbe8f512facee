#pragma once
// romopt::multibody — the immutable rigid-body model (double precision), built from a URDF.
//
// Conventions (see docs/multibody.md):
//  * Bodies are the moving links after merging fixed joints, in URDF tree order (depth-first,
//    children in the order their <joint> elements appear in the file). A parent always has a
//    smaller index than its children. Body -1 is the world.
//  * Floating base: q = [p_world (3), quaternion (qx, qy, qz, qw)], v = [linear velocity of the
//    base origin in the BASE frame (3), angular velocity in the base frame (3)] (Pinocchio's
//    free-flyer). Planar base: q = v = [x, z, pitch] (prismatic x, prismatic z, revolute about
//    y, in that order, as two massless virtual bodies and the base link). Fixed base: none.
//    Joint coordinates follow the base, one per revolute/continuous/prismatic joint.
//  * Gravity (0, 0, -9.80665). Dynamics M(q) v̇ + h(q, v) = τ (= B u + Jᵀ λ),
//    h = Coriolis/centrifugal + gravity + viscous damping; armature adds to diag(M).
#include <Eigen/Core>
#include <limits>
#include <string>
#include <vector>

namespace romopt::multibody {

enum class BaseType { kFixed, kPlanar, kFloating };

/// Kind of the joint that moves a body.
enum class JointType {
  kFreeFlyer,  ///< 6 dof, nq = 7 (floating base)
  kRevolute,   ///< 1 dof about `axis` (also URDF "continuous" and the planar base's pitch)
  kPrismatic,  ///< 1 dof along `axis` (also the planar base's x and z)
};

struct ModelOptions {
  BaseType base = BaseType::kFloating;
  /// Read <dynamics damping> from the URDF into Joint::damping (else 0).
  bool read_damping = true;
  /// Gravity vector in the world frame.
  Eigen::Vector3d gravity = Eigen::Vector3d(0.0, 0.0, -9.80665);
};

/// One moving body (a link, with every link merged into it through fixed joints).
struct Body {
  std::string name;        ///< link name ("<base>_x"/"<base>_z" for the planar virtual bodies)
  int parent = -1;         ///< parent body index, -1 = world
  JointType type = JointType::kRevolute;
  int joint = -1;          ///< index into Model::joints of the joint that moves this body
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();  ///< joint axis in the body frame (unit)
  /// Placement of the joint frame (= this body's frame at q = 0) in the parent body frame.
  Eigen::Matrix3d R_parent = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p_parent = Eigen::Vector3d::Zero();
  /// Inertia of the merged body in its own frame.
  double mass = 0.0;
  Eigen::Vector3d com = Eigen::Vector3d::Zero();                ///< centre of mass, body frame
  Eigen::Matrix3d inertia_com = Eigen::Matrix3d::Zero();        ///< rotational inertia about com
  int idx_q = 0, idx_v = 0, nq = 1, nv = 1;
  int subtree_end = 0;     ///< bodies [this, subtree_end) form this body's subtree
};

/// A joint with coordinates: the base (one entry for floating, three for planar) or a
/// revolute/continuous/prismatic URDF joint.
struct Joint {
  std::string name;
  std::string urdf_type;   ///< "floating", "planar_x", "planar_z", "planar_pitch", "revolute",
                           ///< "continuous", "prismatic"
  int body = -1;           ///< the body it moves
  int idx_q = 0, idx_v = 0, nq = 1, nv = 1;
  double lower = -std::numeric_limits<double>::infinity();  ///< position limits (1-dof only)
  double upper = std::numeric_limits<double>::infinity();
  double velocity_limit = std::numeric_limits<double>::infinity();
  double effort_limit = std::numeric_limits<double>::infinity();
  double damping = 0.0;    ///< viscous damping, τ_damp = damping · q̇ (in h)
  double armature = 0.0;   ///< added to M's diagonal at this joint's velocity index
};

/// A named frame rigidly attached to a body: every URDF link (also those merged through fixed
/// joints) is one. body = -1: attached to the world.
struct Frame {
  std::string name;
  int body = -1;
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();  ///< placement in the body frame
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
};

class Model {
 public:
  /// Parse a URDF file. Throws romopt::InputError naming the file and element on bad input.
  static Model fromUrdfFile(const std::string& path, const ModelOptions& options = {});
  /// Parse URDF XML text; `source` names it in error messages.
  static Model fromUrdfString(const std::string& xml, const ModelOptions& options = {},
                              const std::string& source = "<urdf string>");

  int nq = 0, nv = 0;
  BaseType base = BaseType::kFixed;
  Eigen::Vector3d gravity = Eigen::Vector3d(0.0, 0.0, -9.80665);
  std::string name;                 ///< <robot name>
  std::string root_link;            ///< the URDF root link (the base)
  std::string source;               ///< file path or source name
  std::vector<Body> bodies;
  std::vector<Joint> joints;        ///< in coordinate order (base first)
  std::vector<Frame> frames;        ///< every URDF link, in URDF tree order
  double world_mass = 0.0;          ///< mass welded to the world (fixed base), not in dynamics

  int nbodies() const { return static_cast<int>(bodies.size()); }
  int njoints() const { return static_cast<int>(joints.size()); }
  /// Index of a frame / joint by name; throws InputError naming `where` (and the model) if absent.
  int frameId(const std::string& name, const std::string& where = "") const;
  int jointId(const std::string& name, const std::string& where = "") const;
  bool hasFrame(const std::string& name) const;
  bool hasJoint(const std::string& name) const;

  /// Total mass of the moving bodies.
  double totalMass() const;
  /// Neutral configuration: zeros, identity quaternion (qw = 1).
  Eigen::VectorXd neutral() const;
  /// Position / velocity / effort limits as vectors (nq for positions, nv for the others); the
  /// base's entries are ±inf.
  Eigen::VectorXd lowerPositionLimit() const;
  Eigen::VectorXd upperPositionLimit() const;
  Eigen::VectorXd velocityLimit() const;
  Eigen::VectorXd effortLimit() const;
  /// Armature / damping of every velocity coordinate (nv).
  Eigen::VectorXd armature() const;
  Eigen::VectorXd damping() const;

  /// Setters for use right after parsing (before any Data is made): by joint name (throws
  /// InputError if unknown or not a 1-dof joint).
  void setArmature(const std::string& joint, double value);
  void setDamping(const std::string& joint, double value);

  /// Per velocity index: the armature and damping (kept in sync by the setters).
  std::vector<double> v_armature, v_damping;
  /// Per velocity index: the body whose joint owns it.
  std::vector<int> v_body;
};

/// A random configuration: 1-dof joints uniform within their limits (±π where unlimited),
/// base position uniform in [-1, 1]³, a uniformly random unit quaternion. `seed` chooses it.
Eigen::VectorXd randomConfiguration(const Model& model, unsigned seed);

}  // namespace romopt::multibody
