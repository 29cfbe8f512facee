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

}  // namespace romopt::closed_loop
