#include "romopt/sim/simulator.h"

#include <algorithm>
#include <cmath>

#include "romopt/common/error.h"
#include "romopt/multibody/model.h"
#include "romopt/robot/robot.h"
#include "romopt/robot/robot_spec.h"

namespace romopt::sim {

struct Simulator::Loaded {
  robot::RobotSpec spec;
  multibody::Model model;
  terrain::Terrain terrain;
  std::vector<std::string> actuator_names;
};

Simulator::Simulator() = default;
Simulator::~Simulator() = default;

std::string Simulator::where() const { return "simulator '" + engine() + "'"; }

void Simulator::require_loaded(const char* call) const {
  if (!loaded_)
    throw InputError(where() + ": " + call, "no robot loaded: call load(robot, terrain) first");
}

namespace {

void check_vector(const Eigen::VectorXd& x, int n, const std::string& where, const std::string& what,
                  const std::vector<std::string>& names) {
  if (x.size() != n)
    throw InputError(where, what + " has " + std::to_string(x.size()) + " entries, the robot needs " + std::to_string(n));
  for (int i = 0; i < n; ++i)
    if (!std::isfinite(x[i]))
      throw InputError(where, what + "[" + std::to_string(i) + "]" +
                                  (i < static_cast<int>(names.size()) ? " (" + names[i] + ")" : std::string()) +
                                  " is not finite (" + std::to_string(x[i]) + ")");
}

}  // namespace

void Simulator::load(const robot::Robot& robot, const terrain::Terrain& terrain) {
  auto l = std::make_unique<Loaded>();
  l->spec = robot.spec();
  l->model = robot.model();
  l->terrain = terrain;
  for (const auto& a : l->spec.actuators) l->actuator_names.push_back(a.name);
  l->terrain.validate(where() + ": load: terrain");
  if (l->spec.nq != l->model.nq || l->spec.nv != l->model.nv || l->spec.torque_limit.size() != l->spec.nu)
    throw InputError(where() + ": load", "robot '" + l->spec.name + "' has a spec inconsistent with its model");
  loaded_ = std::move(l);
  state_ = SimState{};
  external_.clear();
  try {
    do_load();
  } catch (...) {
    loaded_.reset();
    throw;
  }
  set_state(loaded_->spec.neutral_q(), Eigen::VectorXd::Zero(loaded_->spec.nv), 0.0);
}

void Simulator::set_state(const Eigen::VectorXd& q_in, const Eigen::VectorXd& v, double time) {
  require_loaded("set_state");
  const auto& s = loaded_->spec;
  const std::string w = where() + ": set_state";
  check_vector(q_in, s.nq, w, "q", s.q_names);
  check_vector(v, s.nv, w, "v", s.v_names);
  if (!std::isfinite(time)) throw InputError(w, "time is not finite");
  Eigen::VectorXd q = q_in;
  if (s.base_type == robot::BaseType::kFloating) {
    const double n = q.segment<4>(3).norm();
    if (n < 1e-6)
      throw InputError(w, "the base quaternion q[3..6] (qx, qy, qz, qw) has norm " + std::to_string(n) +
                              "; give a unit quaternion (identity: 0, 0, 0, 1)");
    q.segment<4>(3) /= n;
  }
  t0_ = time;
  state_.time = time;
  state_.steps = 0;
  state_.u = Eigen::VectorXd::Zero(s.nu);
  state_.clamped = 0;
  if (state_.contacts.empty()) {
    for (const auto& c : s.contact_points()) {
      ContactPointState cs;
      cs.name = c.name;
      cs.foot = c.foot;
      state_.contacts.push_back(cs);
    }
  }
  for (auto& c : state_.contacts) {
    c.in_contact = false;
    c.force.setZero();
  }
  do_set_state(q, v);
}

void Simulator::step(const Eigen::VectorXd& u) {
  require_loaded("step");
  const auto& s = loaded_->spec;
  if (u.size() != s.nu || !u.allFinite()) check_vector(u, s.nu, where() + ": step", "u", loaded_->actuator_names);
  u_clamped_ = u;
  int clamped = 0;
  for (int i = 0; i < s.nu; ++i) {
    const double lim = s.torque_limit[i];
    if (u_clamped_[i] > lim) {
      u_clamped_[i] = lim;
      ++clamped;
    } else if (u_clamped_[i] < -lim) {
      u_clamped_[i] = -lim;
      ++clamped;
    }
  }
  do_step(u_clamped_);
  state_.u = u_clamped_;
  state_.clamped = clamped;
  ++state_.steps;
  state_.time = t0_ + static_cast<double>(state_.steps) * time_step();
}

void Simulator::set_external_force(int body, const Eigen::Vector3d& force) {
  require_loaded("set_external_force");
  const auto& bodies = loaded_->model.bodies;
  const std::string w = where() + ": set_external_force";
  if (body < 0 || body >= static_cast<int>(bodies.size())) {
    std::string names;
    for (size_t i = 0; i < bodies.size(); ++i) names += (i ? ", " : "") + std::to_string(i) + " " + bodies[i].name;
    throw InputError(w, "body " + std::to_string(body) + " is not a body of robot '" + loaded_->spec.name +
                            "' (its bodies: " + names + ")");
  }
  if (!force.allFinite()) throw InputError(w, "the force on body '" + bodies[body].name + "' is not finite");
  if (!(bodies[body].mass > 0))
    throw InputError(w, "body '" + bodies[body].name + "' has no mass, so no centre of mass to push at (a planar base's "
                            "virtual body?)");
  auto it = std::find_if(external_.begin(), external_.end(), [&](const ExternalForce& f) { return f.body == body; });
  if (force.isZero(0.0)) {
    if (it != external_.end()) external_.erase(it);
  } else if (it != external_.end()) {
    it->force = force;
  } else {
    external_.push_back({body, force});
  }
}

const SimState& Simulator::state() const {
  require_loaded("state");
  return state_;
}

const robot::RobotSpec& Simulator::spec() const {
  require_loaded("spec");
  return loaded_->spec;
}
const multibody::Model& Simulator::model() const {
  require_loaded("model");
  return loaded_->model;
}
const terrain::Terrain& Simulator::terrain() const {
  require_loaded("terrain");
  return loaded_->terrain;
}
int Simulator::nq() const { return spec().nq; }
int Simulator::nv() const { return spec().nv; }
int Simulator::nu() const { return spec().nu; }

}  // namespace romopt::sim
