#include "romopt/closed_loop/simulate.h"

#include <cmath>
#include <string>

#include "romopt/common/error.h"

namespace romopt::closed_loop {

sim::SimulateResult simulate(sim::Simulator& sim, control::Controller& controller, double duration,
                             const sim::SimulateOptions& options) {
  const double period = controller.period();
  if (!(period > 0.0) || !std::isfinite(period))
    throw InputError("simulate", "the controller's period must be positive (got " + std::to_string(period) + ")");
  Eigen::VectorXd u(sim.nu());
  sim::ControlFunction f = [&](const sim::SimState& s) {
    u.setZero();
    controller.compute(s.time, s.q, s.v, u);
    return u;
  };
  return sim::simulate(sim, f, 1.0 / period, duration, options);
}

sim::SimulateResult simulate(sim::Simulator& sim, control::Controller& controller, double duration, Proxy& proxy,
                             const sim::SimulateOptions& options) {
  const double period = controller.period();
  if (!(period > 0.0) || !std::isfinite(period))
    throw InputError("simulate", "the controller's period must be positive (got " + std::to_string(period) + ")");
  if (options.actuation) throw InputError("simulate", "a proxy run takes its actuation from the proxy: leave options.actuation empty");
  if (proxy.options.estimator.enabled)
    throw InputError("simulate", "a proxy with an estimator runs in the simulate study, which knows the terrain it needs");
  if (sim.nq() != proxy.map.plant_q(Eigen::VectorXd::Zero(proxy.map.model_nq())).size())
    throw InputError("simulate", "the simulator's robot is not the proxy's plant (" + std::to_string(sim.nq()) + " q entries)");
  Eigen::VectorXd u(proxy.map.model_nu()), q_model, v_model, q_read, v_read;
  sim::ControlFunction f = [&](const sim::SimState& s) {
    u.setZero();
    proxy.model_state(s.q, s.v, q_model, v_model);
    proxy.sensors.measure(q_model, v_model, q_read, v_read, s.time);
    controller.compute(s.time, q_read, v_read, u);
    proxy.compensation.command(s.q, s.v, u);
    return u;
  };
  proxy.actuation.reset();
  proxy.sensors.reset();
  sim::SimulateOptions o = options;
  o.actuation = [&](const Eigen::VectorXd& held) { return proxy.map.plant_u(proxy.actuation.step(held)); };
  return sim::simulate(sim, f, 1.0 / period, duration, o);
}

}  // namespace romopt::closed_loop
