#include "romopt/sim/simulate.h"

#include <cmath>
#include <string>

#include "romopt/common/error.h"

namespace romopt::sim {

namespace {

void record(SimulateResult& r, const SimState& s, const Eigen::VectorXd& u) {
  r.t.push_back(s.time);
  r.q.push_back(s.q);
  r.v.push_back(s.v);
  r.u.push_back(u);
}

}  // namespace

SimulateResult simulate(Simulator& sim, const ControlFunction& controller, double control_rate, double duration,
                        const SimulateOptions& options) {
  const double dt = sim.time_step();
  const std::string w = "simulate";
  if (!(control_rate > 0.0) || !std::isfinite(control_rate))
    throw InputError(w, "control rate must be a positive number of Hz (got " + std::to_string(control_rate) + ")");
  if (control_rate * dt > 1.0 + 1e-9)
    throw InputError(w, "control rate " + std::to_string(control_rate) + " Hz exceeds the simulator's rate " +
                            std::to_string(1.0 / dt) + " Hz; lower it or the simulator's time_step");
  if (!(duration >= 0.0) || !std::isfinite(duration))
    throw InputError(w, "duration must be finite and >= 0 (got " + std::to_string(duration) + ")");
  if (options.record_every < 0) throw InputError(w, "record_every must be >= 0");
  if (!controller) throw InputError(w, "no controller given");

  const long n_steps = std::lround(duration / dt);
  const double period = 1.0 / control_rate;
  const int nu = sim.nu();

  SimulateResult r;
  Eigen::VectorXd u = Eigen::VectorXd::Zero(nu);  // the controller's (its size once it has answered)
  long calls = 0;  // next call k at t0 + k·period
  for (long n = 0; n <= n_steps; ++n) {
    const SimState& s = sim.state();
    const double t_rel = static_cast<double>(n) * dt;  // time since t0, without summation drift
    if (n < n_steps && t_rel >= static_cast<double>(calls) * period - 1e-9 * dt) {
      u = controller(s);
      if ((!options.actuation && u.size() != nu) || !u.allFinite())
        throw InputError(w, "the controller returned " + std::to_string(u.size()) + " inputs" +
                                (u.size() == nu ? " with a non-finite entry" : std::string()) + " at t = " +
                                std::to_string(s.time) + " (the robot needs " + std::to_string(nu) + " finite inputs)");
      ++r.controller_calls;
      // skip call times that fell inside this step (a rate close to the simulator's)
      while (static_cast<double>(calls) * period - 1e-9 * dt <= t_rel) ++calls;
    }
    if (n == 0 || n == n_steps || (options.record_every > 0 && n % options.record_every == 0)) {
      record(r, s, u);
    }
    if (n == n_steps) break;
    if (options.actuation) {
      const Eigen::VectorXd input = options.actuation(u);
      if (input.size() != nu || !input.allFinite())
        throw InputError(w, "the actuation returned " + std::to_string(input.size()) + " inputs" +
                                (input.size() == nu ? " with a non-finite entry" : std::string()) + " at t = " +
                                std::to_string(s.time) + " (the robot needs " + std::to_string(nu) + " finite inputs)");
      sim.step(input);
    } else {
      sim.step(u);
    }
    ++r.steps;
    if (sim.state().clamped > 0) ++r.clamped_steps;
    if (options.stop && options.stop(sim.state())) {
      r.stopped = true;
      record(r, sim.state(), u);
      break;
    }
  }
  return r;
}

}  // namespace romopt::sim
