#pragma once
// The `bullet` simulator: Bullet's Featherstone btMultiBody in double precision (see
// docs/sims.md for the modelling choices and the pitfalls it handles).
#include <memory>
#include <string>
#include <vector>

#include "bullet_model.h"
#include "romopt/sim/simulator.h"

class btDefaultCollisionConfiguration;
class btCollisionDispatcher;
class btBroadphaseInterface;
class btMultiBodyConstraintSolver;
class btMultiBodyDynamicsWorld;
class btMultiBodyConstraint;
class btMultiBodyLinkCollider;
class btCollisionObject;
class btCollisionShape;
class btMLCPSolverInterface;

namespace romopt::sim::bullet_internal {


struct BulletOptions {
  double time_step = 5e-4;
  double friction = 0.8;
  int solver_iterations = 50;
  int non_contact_iterations = 1;  ///< inner iterations over the joint rows per solver iteration
  std::string solver = "pgs";      ///< "pgs" (sequential impulses) or "dantzig" (direct MLCP)
  double erp = 0.2;                ///< drift correction of joint limits and loop closures
  double contact_erp = 0.2;
  double contact_cfm = 0.0;
  double contact_stiffness = 0.0;  ///< N/m; > 0: a spring-damper contact instead of ERP/CFM
  double contact_damping = 0.0;    ///< N·s/m (with contact_stiffness)
  bool friction_anchors = true;    ///< positional friction: a standing foot does not creep
  double friction_erp = 0.2;
  double contact_radius = 0.005;   ///< sphere at each contact point, m (the plane is offset by it)
  bool joint_limits = true;
  bool armature = true;            ///< rotor inertia as geared flywheels (else left out)
  bool warm_start = true;
};

class BulletSimulator : public Simulator {
 public:
  explicit BulletSimulator(const BulletOptions& options);
  ~BulletSimulator() override;
  std::string engine() const override;
  double time_step() const override { return options_.time_step; }

 protected:
  void do_load() override;
  void do_set_state(const Eigen::VectorXd& q, const Eigen::VectorXd& v) override;
  void do_step(const Eigen::VectorXd& u) override;

 private:
  struct ContactSphere {
    int index;          ///< into state().contacts
    int body;           ///< model body
    btVector3 local;    ///< centre in link-local coordinates
  };
  struct Collider {
    std::unique_ptr<btMultiBodyLinkCollider> object;
    std::unique_ptr<btCollisionShape> shape;
    std::vector<std::unique_ptr<btCollisionShape>> spheres;
    std::vector<int> contact_indices;  ///< per compound child
  };
  void clear_world();
  // do_load's steps; their order is Bullet's order of objects and constraints
  void create_world();
  void add_terrain();
  void add_ground(std::unique_ptr<btCollisionShape> shape);
  void add_contact_colliders();
  void add_silent_colliders();
  void add_silent_collider(btMultiBody* body, int link);
  void add_loop_closures();
  void add_joint_limits();
  void add_flywheels();
  void read_state();
  void read_contacts();

  BulletOptions options_;
  std::unique_ptr<btDefaultCollisionConfiguration> config_;
  std::unique_ptr<btCollisionDispatcher> dispatcher_;
  std::unique_ptr<btBroadphaseInterface> broadphase_;
  std::unique_ptr<btMLCPSolverInterface> mlcp_;
  std::unique_ptr<btMultiBodyConstraintSolver> solver_;
  std::unique_ptr<btMultiBodyDynamicsWorld> world_;
  std::vector<std::unique_ptr<btCollisionShape>> ground_shapes_;  ///< a plane, or one prism per course tile
  std::unique_ptr<btCollisionShape> empty_shape_;  ///< of the colliders that collide with nothing
  std::vector<std::unique_ptr<btCollisionObject>> grounds_;
  std::unique_ptr<btMultiBody> robot_;
  BodyMap map_;
  std::vector<Collider> colliders_;
  std::vector<ContactSphere> spheres_;
  std::unique_ptr<btMultiBody> flywheels_;  ///< one link per joint with armature
  std::vector<int> flywheel_v_;             ///< velocity index of each flywheel link's joint
  std::vector<std::unique_ptr<btMultiBodyConstraint>> constraints_;
  Eigen::VectorXd tau_;
  Eigen::VectorXd spring_torque_;  ///< the spec's joint springs at the state of the step
  Eigen::Vector4d last_quat_ = Eigen::Vector4d(0, 0, 0, 1);
  btAlignedObjectArray<btQuaternion> scratch_q_;
  btAlignedObjectArray<btVector3> scratch_v_;
};

}  // namespace romopt::sim::bullet_internal
