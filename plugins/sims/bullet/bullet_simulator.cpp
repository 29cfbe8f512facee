#include "bullet_simulator.h"

#include <btBulletDynamicsCommon.h>
#include <BulletDynamics/Featherstone/btMultiBodyConstraintSolver.h>
#include <BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>
#include <BulletDynamics/Featherstone/btMultiBodyGearConstraint.h>
#include <BulletDynamics/Featherstone/btMultiBodyJointLimitConstraint.h>
#include <BulletDynamics/Featherstone/btMultiBodyLinkCollider.h>
#include <BulletDynamics/Featherstone/btMultiBodyMLCPConstraintSolver.h>
#include <BulletDynamics/MLCPSolvers/btDantzigSolver.h>

#include <cmath>
#include <map>

#include "distance_constraint.h"
#include "romopt/common/error.h"
#include "romopt/multibody/model.h"
#include "romopt/robot/robot_spec.h"

namespace romopt::sim::bullet_internal {

namespace {
constexpr double kMaxImpulse = 1e9;  // no artificial cap on constraint impulses (N·s)
}

BulletSimulator::BulletSimulator(const BulletOptions& options) : options_(options) {}

BulletSimulator::~BulletSimulator() { clear_world(); }

std::string BulletSimulator::engine() const {
  const int v = btGetVersion();
  return "bullet " + std::to_string(v / 100) + "." + std::to_string(v % 100) + " (double, btMultiBody)";
}

void BulletSimulator::clear_world() {
  if (world_) {
    for (auto& c : constraints_) world_->removeMultiBodyConstraint(c.get());
    for (auto& c : colliders_) world_->removeCollisionObject(c.object.get());
    for (auto& g : grounds_) world_->removeCollisionObject(g.get());
    if (flywheels_) world_->removeMultiBody(flywheels_.get());
    if (robot_) world_->removeMultiBody(robot_.get());
  }
  constraints_.clear();
  colliders_.clear();
  spheres_.clear();
  flywheels_.reset();
  flywheel_v_.clear();
  robot_.reset();
  grounds_.clear();
  ground_shapes_.clear();
  empty_shape_.reset();
  world_.reset();
  solver_.reset();
  mlcp_.reset();
  broadphase_.reset();
  dispatcher_.reset();
  config_.reset();
}

void BulletSimulator::do_load() {
  clear_world();
  create_world();
  add_terrain();
  robot_.reset(build_multibody(model(), map_));
  world_->addMultiBody(robot_.get());
  add_contact_colliders();
  add_silent_colliders();
  add_loop_closures();
  if (options_.joint_limits) add_joint_limits();
  add_flywheels();
  // allocate every constraint's impulse/Jacobian storage now (Bullet does it lazily on the first
  // solve; do_set_state resets the stored impulses)
  for (auto& c : constraints_) c->finalizeMultiDof();
  tau_ = Eigen::VectorXd::Zero(model().nv);
}

void BulletSimulator::create_world() {
  config_ = std::make_unique<btDefaultCollisionConfiguration>();
  dispatcher_ = std::make_unique<btCollisionDispatcher>(config_.get());
  broadphase_ = std::make_unique<btDbvtBroadphase>();
  if (options_.solver == "dantzig") {
    mlcp_ = std::make_unique<btDantzigSolver>();
    solver_ = std::make_unique<btMultiBodyMLCPConstraintSolver>(mlcp_.get());
  } else {
    solver_ = std::make_unique<btMultiBodyConstraintSolver>();
  }
  world_ = std::make_unique<btMultiBodyDynamicsWorld>(dispatcher_.get(), broadphase_.get(), solver_.get(), config_.get());
  world_->setGravity(to_bt(model().gravity));
  // Islands stay split (Bullet's default): with setSplitIslands(false) Bullet 3.24's island
  // callback passes the count of rigid-body constraints (0) as the count of multibody constraints,
  // i.e. it silently drops every loop closure, joint limit and gear. Instead every link gets a
  // collider (add_silent_colliders), so that every multibody constraint finds its island.

  btContactSolverInfo& info = world_->getSolverInfo();
  info.m_numIterations = options_.solver_iterations;
  info.m_numNonContactInnerIterations = options_.non_contact_iterations;
  info.m_erp = options_.erp;
  info.m_erp2 = options_.contact_erp;
  info.m_globalCfm = options_.contact_cfm;
  info.m_frictionERP = options_.friction_erp;
  info.m_frictionCFM = 0.0;
  info.m_splitImpulse = false;
  info.m_restitution = 0.0;
  info.m_linearSlop = 0.0;
  info.m_leastSquaresResidualThreshold = 0.0;
  // two friction directions per contact (one lets a standing foot slide), solved in the cone;
  // fixed directions (no dependence on the tiny sliding velocity of a resting foot)
  info.m_solverMode = SOLVER_USE_2_FRICTION_DIRECTIONS | SOLVER_DISABLE_VELOCITY_DEPENDENT_FRICTION_DIRECTION |
                      SOLVER_CACHE_FRIENDLY;
  if (options_.warm_start) info.m_solverMode |= SOLVER_USE_WARMSTARTING | SOLVER_USE_ARTICULATED_WARMSTARTING;
}

void BulletSimulator::add_ground(std::unique_ptr<btCollisionShape> shape) {
  auto obj = std::make_unique<btCollisionObject>();
  obj->setCollisionShape(shape.get());
  obj->setFriction(1.0);  // Bullet multiplies the two frictions: the robot's carries μ
  obj->setRestitution(0.0);
  if (options_.contact_stiffness > 0) obj->setContactStiffnessAndDamping(2 * options_.contact_stiffness, 0.5 * options_.contact_damping);
  world_->addCollisionObject(obj.get(), btBroadphaseProxy::StaticFilter,
                             btBroadphaseProxy::AllFilter ^ btBroadphaseProxy::StaticFilter);
  ground_shapes_.push_back(std::move(shape));
  grounds_.push_back(std::move(obj));
}

// One plane without a region is a static plane; a course is one static convex prism per tile (its
// top face the tile's polygon on its plane, 1 m thick below). Either is lowered by the
// contact-sphere radius so that a sphere touches it when its centre (the contact point) is on the
// terrain.
void BulletSimulator::add_terrain() {
  const auto& planes = terrain().planes;
  if (planes.size() == 1 && planes.front().region.empty()) {
    const terrain::TerrainPlane& plane = planes.front();
    add_ground(std::make_unique<btStaticPlaneShape>(to_bt(plane.normal), plane.normal.dot(plane.point) - options_.contact_radius));
  } else {
    constexpr double kThickness = 1.0, kMargin = 1e-3;  // the hull's margin surrounds it: lowered by it too
    for (const auto& plane : planes) {
      auto hull = std::make_unique<btConvexHullShape>();
      const double lower = (options_.contact_radius + kMargin) / plane.normal.z();  // vertical offset of the face
      for (const auto& v : plane.region) {
        const double z = plane.height(v.x(), v.y()) - lower;
        hull->addPoint(btVector3(v.x(), v.y(), z), false);
        hull->addPoint(btVector3(v.x(), v.y(), z - kThickness), false);
      }
      hull->recalcLocalAabb();
      hull->setMargin(kMargin);
      add_ground(std::move(hull));
    }
  }
}

// a compound of small spheres per body carrying contact points
void BulletSimulator::add_contact_colliders() {
  const multibody::Model& model = this->model();
  const robot::RobotSpec& spec = this->spec();
  const auto points = spec.contact_points();
  std::map<int, std::vector<int>> by_body;
  for (int i = 0; i < static_cast<int>(points.size()); ++i) {
    const int frame = model.frameId(points[i].frame, spec.spec_file);
    const int body = model.frames[frame].body;
    if (body < 0)
      throw InputError(where() + ": load", "contact point '" + points[i].name + "' is on a link welded to the world");
    by_body[body].push_back(i);
  }
  spheres_.resize(points.size());
  for (const auto& [body, idx] : by_body) {
    Collider c;
    auto compound = std::make_unique<btCompoundShape>(/*enableDynamicAabbTree=*/false);
    const int link = map_.link_of_body[body];
    for (int i : idx) {
      const auto& f = model.frames[model.frameId(points[i].frame)];
      const btVector3 local = map_.link_point(body, f.p + f.R * points[i].point);
      auto sphere = std::make_unique<btSphereShape>(options_.contact_radius);
      btTransform t;
      t.setIdentity();
      t.setOrigin(local);
      compound->addChildShape(t, sphere.get());
      c.spheres.push_back(std::move(sphere));
      c.contact_indices.push_back(i);
      spheres_[i] = {i, body, local};
    }
    c.shape = std::move(compound);
    c.object = std::make_unique<btMultiBodyLinkCollider>(robot_.get(), link);
    c.object->setCollisionShape(c.shape.get());
    c.object->setFriction(options_.friction);
    c.object->setRestitution(0.0);
    c.object->setRollingFriction(0.0);
    c.object->setSpinningFriction(0.0);
    if (options_.contact_stiffness > 0)
      c.object->setContactStiffnessAndDamping(2 * options_.contact_stiffness, 0.5 * options_.contact_damping);
    if (options_.friction_anchors)
      c.object->setCollisionFlags(c.object->getCollisionFlags() | btCollisionObject::CF_HAS_FRICTION_ANCHOR);
    c.object->setActivationState(DISABLE_DEACTIVATION);
    world_->addCollisionObject(c.object.get(), btBroadphaseProxy::DefaultFilter, btBroadphaseProxy::StaticFilter);
    if (link < 0)
      robot_->setBaseCollider(c.object.get());
    else
      robot_->getLink(link).m_collider = c.object.get();
    colliders_.push_back(std::move(c));
  }
}

void BulletSimulator::add_silent_collider(btMultiBody* body, int link) {
  Collider c;
  c.object = std::make_unique<btMultiBodyLinkCollider>(body, link);
  c.object->setCollisionShape(empty_shape_.get());
  c.object->setActivationState(DISABLE_DEACTIVATION);
  world_->addCollisionObject(c.object.get(), 0, 0);
  if (link < 0)
    body->setBaseCollider(c.object.get());
  else
    body->getLink(link).m_collider = c.object.get();
  colliders_.push_back(std::move(c));
}

// Every other link (and a floating base) gets a collider that collides with nothing: Bullet
// assigns multibody constraints (limits, gears) to islands through the colliders of their links.
void BulletSimulator::add_silent_colliders() {
  empty_shape_ = std::make_unique<btEmptyShape>();
  if (map_.floating && !robot_->getBaseCollider()) add_silent_collider(robot_.get(), -1);
  for (int l = 0; l < robot_->getNumLinks(); ++l)
    if (!robot_->getLink(l).m_collider) add_silent_collider(robot_.get(), l);
}

// rods of fixed length
void BulletSimulator::add_loop_closures() {
  const multibody::Model& model = this->model();
  const robot::RobotSpec& spec = this->spec();
  for (const auto& l : spec.loop_closures) {
    const auto& fa = model.frames[model.frameId(l.frame_a, spec.spec_file)];
    const auto& fb = model.frames[model.frameId(l.frame_b, spec.spec_file)];
    if (fa.body < 0 || fb.body < 0)
      throw InputError(where() + ": load", "loop closure '" + l.name + "' is attached to the world (not supported)");
    auto c = std::make_unique<DistanceConstraint>(robot_.get(), map_.link_of_body[fa.body],
                                                  map_.link_point(fa.body, fa.p + fa.R * l.point_a),
                                                  map_.link_of_body[fb.body],
                                                  map_.link_point(fb.body, fb.p + fb.R * l.point_b), l.distance);
    c->setMaxAppliedImpulse(kMaxImpulse);
    world_->addMultiBodyConstraint(c.get());
    constraints_.push_back(std::move(c));
  }
}

void BulletSimulator::add_joint_limits() {
  for (const auto& j : model().joints) {
    if (j.nv != 1 || j.urdf_type.rfind("planar", 0) == 0) continue;
    if (!std::isfinite(j.lower) && !std::isfinite(j.upper)) continue;
    const double lo = std::isfinite(j.lower) ? j.lower : -1e9, hi = std::isfinite(j.upper) ? j.upper : 1e9;
    auto c = std::make_unique<btMultiBodyJointLimitConstraint>(robot_.get(), map_.link_of_v[j.idx_v], lo, hi);
    c->setMaxAppliedImpulse(kMaxImpulse);
    world_->addMultiBodyConstraint(c.get());
    constraints_.push_back(std::move(c));
  }
}

// Armature: a flywheel of inertia `armature` pinned to the world, geared 1:1 to the joint, so the
// joint sees M + diag(armature) exactly (the flywheel's angular velocity equals q̇ and nothing else
// moves it). All flywheels are links of one fixed-base multibody.
void BulletSimulator::add_flywheels() {
  const multibody::Model& model = this->model();
  flywheel_v_.clear();
  if (options_.armature)
    for (int k = 0; k < model.nv; ++k)
      if (model.v_armature[k] > 0.0 && map_.link_of_v[k] >= 0) flywheel_v_.push_back(k);
  if (flywheel_v_.empty()) return;
  const int n = static_cast<int>(flywheel_v_.size());
  flywheels_ = std::make_unique<btMultiBody>(n, 0.0, btVector3(0, 0, 0), /*fixedBase=*/true, /*canSleep=*/false);
  for (int i = 0; i < n; ++i) {
    const double a = model.v_armature[flywheel_v_[i]];
    flywheels_->setupRevolute(i, 0.0, btVector3(a, a, a), -1, btQuaternion::getIdentity(), btVector3(1, 0, 0),
                              btVector3(0, 0, 0), btVector3(0, 0, 0), true);
  }
  flywheels_->setLinearDamping(0.0);
  flywheels_->setAngularDamping(0.0);
  flywheels_->setMaxCoordinateVelocity(1e6);
  flywheels_->setCanSleep(false);
  flywheels_->finalizeMultiDof();
  world_->addMultiBody(flywheels_.get());
  for (int i = 0; i < n; ++i) {
    add_silent_collider(flywheels_.get(), i);
    auto g = std::make_unique<btMultiBodyGearConstraint>(robot_.get(), map_.link_of_v[flywheel_v_[i]],
                                                         flywheels_.get(), i, btVector3(0, 0, 0),
                                                         btVector3(0, 0, 0), btMatrix3x3::getIdentity(),
                                                         btMatrix3x3::getIdentity());
    g->setGearRatio(-1.0);  // q̇_joint − q̇_flywheel = 0
    g->setErp(0.0);         // velocities only: the flywheel's angle does not matter
    g->setMaxAppliedImpulse(kMaxImpulse);
    world_->addMultiBodyConstraint(g.get());
    constraints_.push_back(std::move(g));
  }
}

void BulletSimulator::do_set_state(const Eigen::VectorXd& q, const Eigen::VectorXd& v) {
  const multibody::Model& model = this->model();
  set_multibody_state(*robot_, model, map_, q, v, scratch_q_, scratch_v_);
  for (size_t i = 0; i < flywheel_v_.size(); ++i) {
    flywheels_->setJointPos(static_cast<int>(i), 0.0);
    flywheels_->setJointVel(static_cast<int>(i), v[flywheel_v_[i]]);
  }
  // forget contacts and warm-start impulses of the previous state (determinism after set_state)
  for (int i = 0; i < dispatcher_->getNumManifolds(); ++i) dispatcher_->getManifoldByIndexInternal(i)->clearManifold();
  for (auto& c : constraints_)
    for (int r = 0; r < c->getNumRows(); ++r) c->internalSetAppliedImpulse(r, 0.0);
  SimState& s = mutable_state();
  s.q = q;
  s.v = v;
  if (model.base == multibody::BaseType::kFloating) last_quat_ = q.segment<4>(3);
  for (size_t i = 0; i < s.contacts.size(); ++i)
    s.contacts[i].position = to_eigen(robot_->localPosToWorld(map_.link_of_body[spheres_[i].body], spheres_[i].local));
}

void BulletSimulator::do_step(const Eigen::VectorXd& u) {
  const multibody::Model& model = this->model();
  const SimState& s = state();
  tau_.noalias() = spec().B * u;
  spring_torque_.setZero(model.nv);
  for (const auto& jt : spec().joints)
    if (jt.stiffness > 0) spring_torque_[jt.v_index] = jt.stiffness * (s.q[jt.q_index] - jt.spring_reference);
  robot_->clearForcesAndTorques();
  for (int k = 0; k < model.nv; ++k) {
    const int link = map_.link_of_v[k];
    if (link < 0) continue;  // the base is not actuated
    // joint damping and springs, explicit (stable: dt · damping / inertia ≪ 1, and dt · √(k / inertia)
    // < 2 with margin: 0.41 at 0.5 ms for the springy Cassie's heel spring, its lightest sprung body
    // alone; the springs are the spec's, the multibody model has none)
    robot_->addJointTorque(link, tau_[k] - model.v_damping[k] * s.v[k] - spring_torque_[k]);
  }
  // a btMultiBody link's frame is at its centre of mass, and applied forces are in the world frame
  for (const auto& f : external_forces()) {
    const int link = map_.link_of_body[f.body];
    if (link < 0)
      robot_->addBaseForce(to_bt(f.force));
    else
      robot_->addLinkForce(link, to_bt(f.force));
  }
  world_->stepSimulation(options_.time_step, 0, options_.time_step);
  read_state();
  read_contacts();
}

void BulletSimulator::read_state() {
  SimState& s = mutable_state();
  get_multibody_state(*robot_, model(), map_, s.q, s.v);
  if (model().base == multibody::BaseType::kFloating) {
    // keep the quaternion's sign continuous
    if (s.q.segment<4>(3).dot(last_quat_) < 0) s.q.segment<4>(3) = -s.q.segment<4>(3);
    last_quat_ = s.q.segment<4>(3);
  }
}

void BulletSimulator::read_contacts() {
  SimState& s = mutable_state();
  for (auto& c : s.contacts) {
    c.in_contact = false;
    c.force.setZero();
  }
  const double inv_dt = 1.0 / options_.time_step;
  for (int m = 0; m < dispatcher_->getNumManifolds(); ++m) {
    const btPersistentManifold* man = dispatcher_->getManifoldByIndexInternal(m);
    const Collider* col = nullptr;
    bool robot_is_a = true;
    for (const auto& c : colliders_) {
      if (man->getBody0() == c.object.get()) col = &c;
      if (man->getBody1() == c.object.get()) {
        col = &c;
        robot_is_a = false;
      }
    }
    if (!col) continue;
    for (int j = 0; j < man->getNumContacts(); ++j) {
      const btManifoldPoint& cp = man->getContactPoint(j);
      if (cp.getDistance() > man->getContactProcessingThreshold()) continue;
      // which sphere: the nearest centre to the contact's point on the robot (link-local)
      const btVector3& local = robot_is_a ? cp.m_localPointA : cp.m_localPointB;
      int best = -1;
      double best_d = 1e300;
      for (int i : col->contact_indices) {
        const double d = (spheres_[i].local - local).length2();
        if (d < best_d) {
          best_d = d;
          best = i;
        }
      }
      if (best < 0) continue;
      const btVector3 impulse = cp.m_normalWorldOnB * cp.m_appliedImpulse +
                                cp.m_lateralFrictionDir1 * cp.m_appliedImpulseLateral1 +
                                cp.m_lateralFrictionDir2 * cp.m_appliedImpulseLateral2;
      const Eigen::Vector3d f = (robot_is_a ? 1.0 : -1.0) * inv_dt * to_eigen(impulse);
      s.contacts[best].force += f;
      if (cp.m_appliedImpulse > 0) s.contacts[best].in_contact = true;
    }
  }
  for (size_t i = 0; i < s.contacts.size(); ++i)
    s.contacts[i].position = to_eigen(robot_->localPosToWorld(map_.link_of_body[spheres_[i].body], spheres_[i].local));
}

}  // namespace romopt::sim::bullet_internal
