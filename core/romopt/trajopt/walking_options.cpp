#include "romopt/trajopt/walking_options.h"

#include <pthread.h>
#include <sched.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <thread>

#include "romopt/common/error.h"

namespace romopt::trajopt {

WalkingOptions WalkingOptions::defaults_for(const robot::Robot& robot) {
  WalkingOptions o;
  const auto& s = robot.spec();
  o.friction = s.friction_coefficient;
  if (s.base_type == robot::BaseType::kFloating) {
    o.weights = {2e-4, 0.1, 1e-5, 1e-8, 1e-6, 1e-3};
    o.swing_clearance = 0.05;
  } else {
    o.weights = {0.1, 1.0, 0.0, 0.0, 0.0, 0.0};
    o.swing_clearance = 0.02;
  }
  return o;
}

namespace {

double number(const nlohmann::json& v, const std::string& at, double lo, double hi) {
  if (!v.is_number()) throw InputError(at, "must be a number");
  const double x = v.get<double>();
  if (!(x >= lo && x <= hi))
    throw InputError(at, "must be within [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " +
                             std::to_string(x));
  return x;
}

}  // namespace

void WalkingOptions::apply_json(const nlohmann::json& j, const robot::Robot& robot, const std::string& where) {
  if (!j.is_object()) throw InputError(where, "must be an object");
  const double inf = INFINITY;
  for (auto it = j.begin(); it != j.end(); ++it) {
    const std::string& k = it.key();
    const std::string at = where + "/" + k;
    const auto& v = *it;
    if (k == "knots") {
      if (!v.is_number_integer() || v.get<int>() < 3 || v.get<int>() > 200)
        throw InputError(at, "must be an integer in [3, 200]");
      knots = v.get<int>();
    } else if (k == "weights") {
      if (!v.is_object()) throw InputError(at, "must be an object");
      for (auto w = v.begin(); w != v.end(); ++w) {
        const std::string wat = at + "/" + w.key();
        const double x = number(*w, wat, 0, inf);
        if (w.key() == "u") weights.u = x;
        else if (w.key() == "v") weights.v = x;
        else if (w.key() == "vdot") weights.vdot = x;
        else if (w.key() == "lambda") weights.lambda = x;
        else if (w.key() == "input_rate") weights.input_rate = x;
        else if (w.key() == "hip_roll_yaw") weights.hip_roll_yaw = x;
        else throw InputError(wat, "unknown weight (known: u, v, vdot, lambda, input_rate, hip_roll_yaw)");
      }
    } else if (k == "friction") {
      friction = number(v, at, 0, 10);
    } else if (k == "swing_clearance") {
      swing_clearance = number(v, at, -inf, 1.0);
    } else if (k == "cop_margin") {
      cop_margin = number(v, at, -inf, 0.5);
    } else if (k == "periodic_q_tolerance") {
      periodic_q_tolerance = number(v, at, 0, 1);
    } else if (k == "periodic_v_tolerance") {
      periodic_v_tolerance = number(v, at, 0, 10);
    } else if (k == "stance_foot") {
      if (!v.is_string()) throw InputError(at, "must be a foot name of the robot");
      const int f = robot.spec().foot_index(v.get<std::string>());
      if (f < 0) throw InputError(at, "robot '" + robot.spec().name + "' has no foot '" + v.get<std::string>() + "'");
      stance_foot = f;
    } else if (k == "swing_spline") {
      if (v.is_null() || v.is_boolean()) {  // false / null: off; true: on with the defaults
        swing_spline.enabled = v.is_boolean() && v.get<bool>();
        continue;
      }
      if (!v.is_object())
        throw InputError(at, "must be an object {\"height\": m, \"tolerance\": m}, true (defaults) or false / null (off)");
      swing_spline.enabled = true;
      for (auto w = v.begin(); w != v.end(); ++w) {
        const std::string wat = at + "/" + w.key();
        if (w.key() == "height") swing_spline.height = number(*w, wat, 0, 1);
        else if (w.key() == "tolerance") swing_spline.tolerance = number(*w, wat, 0, 1);
        else throw InputError(wat, "unknown swing_spline option (known: height, tolerance)");
      }
    } else if (k == "threads") {
      if (!v.is_number_integer() || v.get<int>() < 0 || v.get<int>() > 64)
        throw InputError(at, "must be an integer in [0, 64] (0: automatic, 1: no threads)");
      threads = v.get<int>();
    } else {
      throw InputError(at, "unknown trajopt option (known: knots, weights, friction, swing_clearance, cop_margin, "
                           "periodic_q_tolerance, periodic_v_tolerance, stance_foot, swing_spline, threads)");
    }
  }
}

namespace {
// Set in every fork()ed child of this process (pthread_atfork): the `processes` executor's workers.
std::atomic<bool> g_forked_child{false};
const bool g_atfork_registered = [] {
  pthread_atfork(nullptr, nullptr, [] { g_forked_child = true; });
  return true;
}();
int env_int(const char* name) {
  const char* s = std::getenv(name);
  return s ? std::atoi(s) : 0;
}
}  // namespace

int WalkingOptions::resolved_threads() const {
  if (threads > 0) return threads;
  if (const int e = env_int("ROMOPT_TRAJOPT_THREADS"); e > 0) return e;
  (void)g_atfork_registered;
  if (g_forked_child) return 1;
  if (env_int("OMPI_COMM_WORLD_LOCAL_SIZE") > 1 || env_int("MPI_LOCALNRANKS") > 1 || env_int("SLURM_NTASKS_PER_NODE") > 1)
    return 1;
  cpu_set_t set;
  CPU_ZERO(&set);
  int n = 0;
  if (sched_getaffinity(0, sizeof(set), &set) == 0) n = CPU_COUNT(&set);
  if (n <= 0) n = static_cast<int>(std::thread::hardware_concurrency());
  return std::clamp(n, 1, 8);
}

nlohmann::json WalkingOptions::to_json() const {
  nlohmann::json j = {{"knots", knots},
          {"weights",
           {{"u", weights.u}, {"v", weights.v}, {"vdot", weights.vdot}, {"lambda", weights.lambda},
            {"input_rate", weights.input_rate}, {"hip_roll_yaw", weights.hip_roll_yaw}}},
          {"friction", friction},
          {"swing_clearance", swing_clearance},
          {"cop_margin", cop_margin},
          {"periodic_q_tolerance", periodic_q_tolerance},
          {"periodic_v_tolerance", periodic_v_tolerance},
          {"stance_foot", stance_foot},
          {"swing_spline", swing_spline.enabled ? nlohmann::json{{"height", swing_spline.height},
                                                                 {"tolerance", swing_spline.tolerance}}
                                                : nlohmann::json(nullptr)}};
  if (threads != 0) j["threads"] = threads;  // only when set: the results do not depend on it
  return j;
}

}  // namespace romopt::trajopt
