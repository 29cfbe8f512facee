#pragma once
// The closed-loop run helper: steps a simulator at its own time step and calls a control function
// at its own rate, holding u between calls (zero-order hold). A controller plugin runs through
// romopt::closed_loop::simulate (romopt/closed_loop/simulate.h).
//
//   auto traj = romopt::sim::simulate(*sim, [&](const SimState& s) { return pd(s); },
//                                     /*control_rate=*/1000.0, /*duration=*/10.0);
//
// Controller calls happen at t0 + k / control_rate (t0: the simulator's time when simulate is
// called), each at the first simulator step at or after that time (to 1e-9 of a step), so a
// rate that divides the simulator's rate gives evenly spaced calls. The first call is at t0.
#include <Eigen/Core>
#include <functional>
#include <vector>

#include "romopt/sim/simulator.h"

namespace romopt::sim {

/// u (nu entries) for the measured state.
using ControlFunction = std::function<Eigen::VectorXd(const SimState& state)>;

struct SimulateOptions {
  /// Record the state every this many simulator steps (and at the start and the end); 0: only
  /// the start and the end.
  int record_every = 1;
  /// Stop early when this returns true for the state after a step (e.g. a fall). Optional.
  std::function<bool(const SimState&)> stop;
  /// The plant's input for each simulator step, given the controller's output held in it (a
  /// plant's delays and actuator dynamics, a map to its actuators: closed_loop::Actuation).
  /// Optional; without it the held output is the input. Called once per step, in order.
  std::function<Eigen::VectorXd(const Eigen::VectorXd& held)> actuation;
};

struct SimulateResult {
  std::vector<double> t;            ///< recorded times
  std::vector<Eigen::VectorXd> q, v;
  std::vector<Eigen::VectorXd> u;   ///< the controller's output held from that sample on
  long steps = 0;                   ///< simulator steps taken
  long controller_calls = 0;
  long clamped_steps = 0;           ///< steps in which some input was clamped
  bool stopped = false;             ///< options.stop ended the run early
};

/// Runs for `duration` seconds (rounded to whole steps). InputError for a control rate that is
/// not positive or exceeds the simulator's rate, a negative or non-finite duration, or a
/// controller that returns a vector of the wrong size (without `actuation`; with it, an
/// actuation output of the wrong size) or with non-finite entries.
SimulateResult simulate(Simulator& sim, const ControlFunction& controller, double control_rate, double duration,
                        const SimulateOptions& options = {});

}  // namespace romopt::sim
