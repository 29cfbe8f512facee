#include "romopt/sim/pushes.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <map>

#include "romopt/common/error.h"
#include "romopt/multibody/model.h"
#include "romopt/robot/robot_spec.h"

namespace romopt::sim {

namespace {

double number_in(const nlohmann::json& j, const std::string& where, double lo, double hi, bool lo_open,
                 const char* unit) {
  const double x = j.is_number() ? j.get<double>() : std::nan("");
  if (!(std::isfinite(x) && (lo_open ? x > lo : x >= lo) && x <= hi))
    throw InputError(where, std::string("must be a number in ") + (lo_open ? "(" : "[") + std::to_string(lo) + ", " +
                                std::to_string(hi) + "] " + unit + " (got " + j.dump() + ")");
  return x;
}

Eigen::Vector3d vector3(const nlohmann::json& j, const std::string& where, double bound, const char* unit) {
  if (!j.is_array() || j.size() != 3) throw InputError(where, std::string("expected [x, y, z] in ") + unit);
  Eigen::Vector3d v;
  for (int k = 0; k < 3; ++k) {
    if (!j[k].is_number() || !std::isfinite(j[k].get<double>()) || std::abs(j[k].get<double>()) > bound)
      throw InputError(where + "/" + std::to_string(k),
                       "must be a number within ±" + std::to_string(bound) + " " + unit + " (got " + j[k].dump() + ")");
    v[k] = j[k].get<double>();
  }
  return v;
}

}  // namespace

std::vector<Push> parse_pushes(const nlohmann::json& j, const robot::RobotSpec& spec, const multibody::Model& model,
                               const std::string& at) {
  std::vector<Push> out;
  if (j.is_null()) return out;
  if (!j.is_array()) throw InputError(at, "expected a list of pushes [{\"t\": s, \"duration\": s, \"force\": [N, N, N]}, ...]");
  constexpr double kMaxForce = 1e5;  // N: beyond it a number is a unit mistake, not a push
  for (size_t i = 0; i < j.size(); ++i) {
    const std::string w = at + "/" + std::to_string(i);
    const auto& p = j[i];
    if (!p.is_object()) throw InputError(w, "expected {\"t\": s, \"duration\": s, \"force\": [N, N, N], ...}");
    for (auto it = p.begin(); it != p.end(); ++it) {
      static const char* kKeys[] = {"t", "duration", "force", "impulse", "frame", "body", "after_touchdown", "foot"};
      if (std::find(std::begin(kKeys), std::end(kKeys), it.key()) == std::end(kKeys))
        throw InputError(w + "/" + it.key(),
                         "unknown key (known: t, duration, force, impulse, frame, body, after_touchdown, foot)");
    }
    Push push;
    if (p.contains("t")) push.t = number_in(p["t"], w + "/t", 0.0, 1e4, false, "s");
    if (p.contains("duration")) push.duration = number_in(p["duration"], w + "/duration", 0.0, 1.0, true, "s");
    if (p.contains("force") == p.contains("impulse"))
      throw InputError(w, "give either \"force\" (N) or \"impulse\" (N·s, spread over the duration), not both or neither");
    if (p.contains("force")) push.force = vector3(p["force"], w + "/force", kMaxForce, "N");
    else push.force = vector3(p["impulse"], w + "/impulse", kMaxForce * push.duration, "N·s") / push.duration;
    if (p.contains("frame")) {
      if (p["frame"] != "world" && p["frame"] != "heading")
        throw InputError(w + "/frame", "must be \"world\" or \"heading\" (x along the pelvis heading, z up)");
      push.heading_frame = p["frame"] == "heading";
    }
    push.body = -1;
    for (size_t b = 0; b < model.bodies.size() && push.body < 0; ++b)
      if (model.bodies[b].mass > 0) push.body = static_cast<int>(b);  // the base's (a planar base's virtual ones have none)
    if (push.body < 0) throw InputError(w, "robot '" + spec.name + "' has no body with mass to push");
    push.body_name = model.bodies[push.body].name;
    if (p.contains("body")) {
      if (!p["body"].is_string()) throw InputError(w + "/body", "expected a body name");
      push.body_name = p["body"].get<std::string>();
      push.body = -1;
      std::string names;
      for (size_t b = 0; b < model.bodies.size(); ++b) {
        if (model.bodies[b].name == push.body_name) push.body = static_cast<int>(b);
        names += (b ? ", " : "") + model.bodies[b].name;
      }
      if (push.body < 0)
        throw InputError(w + "/body", "robot '" + spec.name + "' has no body '" + push.body_name + "' (its bodies: " + names + ")");
      if (!(model.bodies[push.body].mass > 0))
        throw InputError(w + "/body", "body '" + push.body_name + "' has no mass, so no centre of mass to push at");
    }
    if (p.contains("after_touchdown"))
      push.after_touchdown = number_in(p["after_touchdown"], w + "/after_touchdown", 0.0, 10.0, false, "s");
    if (p.contains("foot")) {
      if (!p.contains("after_touchdown"))
        throw InputError(w + "/foot", "a foot names whose touchdown starts the push: give after_touchdown too");
      if (!p["foot"].is_string()) throw InputError(w + "/foot", "expected a foot name");
      push.foot_name = p["foot"].get<std::string>();
      std::string names;
      for (size_t f = 0; f < spec.feet.size(); ++f) {
        if (spec.feet[f].name == push.foot_name) push.foot = static_cast<int>(f);
        names += (f ? ", " : "") + spec.feet[f].name;
      }
      if (push.foot < 0)
        throw InputError(w + "/foot", "robot '" + spec.name + "' has no foot '" + push.foot_name + "' (its feet: " + names + ")");
    }
    out.push_back(std::move(push));
  }
  return out;
}

PushSchedule::PushSchedule(std::vector<Push> pushes, const robot::RobotSpec& spec, double time_step)
    : pushes_(std::move(pushes)),
      status_(pushes_.size()),
      dt_(time_step),
      floating_(spec.base_type == robot::BaseType::kFloating) {}

void PushSchedule::update(Simulator& sim, const SimState& s, const std::vector<Footstep>& touchdowns) {
  if (pushes_.empty()) return;
  const double eps = 1e-9 * dt_;
  std::map<int, Eigen::Vector3d> total;  // per pushed body, the forces of this step
  for (size_t i = 0; i < pushes_.size(); ++i) {
    const Push& p = pushes_[i];
    Status& st = status_[i];
    total.emplace(p.body, Eigen::Vector3d::Zero());
    double start = p.t;
    if (p.after_touchdown >= 0) {
      if (st.touchdown < 0)
        for (const auto& f : touchdowns)
          if (f.t >= p.t - eps && (p.foot < 0 || f.foot == p.foot)) {
            st.touchdown = f.t;
            break;
          }
      if (st.touchdown < 0) continue;
      start = st.touchdown + p.after_touchdown;
    }
    if (s.time < start - eps || s.time >= start + p.duration - eps) continue;
    if (st.start < 0) {
      st.start = s.time;
      st.world = p.force;
      if (p.heading_frame && floating_) {  // q[3..6] = (qx, qy, qz, qw); a planar robot heads along x
        const Eigen::Matrix3d R = Eigen::Quaterniond(s.q[6], s.q[3], s.q[4], s.q[5]).normalized().toRotationMatrix();
        const double yaw = std::atan2(R(1, 0), R(0, 0));
        st.world = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * p.force;
      }
    }
    ++st.steps;
    st.end = s.time + dt_;
    total[p.body] += st.world;
  }
  for (const auto& [body, f] : total) sim.set_external_force(body, f);
}

nlohmann::json PushSchedule::report() const {
  auto time = [](double x) { return x >= 0 ? nlohmann::json(x) : nlohmann::json(nullptr); };
  auto vec = [](const Eigen::Vector3d& v) { return nlohmann::json{v.x(), v.y(), v.z()}; };
  nlohmann::json out = nlohmann::json::array();
  for (size_t i = 0; i < pushes_.size(); ++i) {
    const Push& p = pushes_[i];
    const Status& st = status_[i];
    out.push_back({{"t", p.t},
                   {"duration", p.duration},
                   {"force", vec(p.force)},
                   {"frame", p.heading_frame ? "heading" : "world"},
                   {"body", p.body_name},
                   {"after_touchdown", p.after_touchdown >= 0 ? nlohmann::json(p.after_touchdown) : nlohmann::json(nullptr)},
                   {"foot", p.foot >= 0 ? nlohmann::json(p.foot_name) : nlohmann::json(nullptr)},
                   {"touchdown", time(st.touchdown)},
                   {"start", time(st.start)},
                   {"end", time(st.end)},
                   {"steps", st.steps},
                   {"force_world", st.start >= 0 ? vec(st.world) : nlohmann::json(nullptr)},
                   {"impulse_world", vec(st.world * (static_cast<double>(st.steps) * dt_))}});
  }
  return out;
}

}  // namespace romopt::sim
