#pragma once
// A simulator run under a controller plugin: the closed loop of the two interfaces, above both
// sim and control (neither knows the other).
//
//   auto c = Registry::global().create<control::Controller>("osc_balance", options);
//   c->start({robot, terrain, q0, v0, 0.0});
//   auto traj = romopt::closed_loop::simulate(*sim, *c, /*duration=*/10.0);
//
// The controller is called every period() with zero-order hold on u, as sim::simulate() calls
// a control function (romopt/sim/simulate.h), whose options and result this takes and returns.
#include "romopt/closed_loop/proxy.h"
#include "romopt/control/controller.h"
#include "romopt/sim/simulate.h"

namespace romopt::closed_loop {

/// Runs `sim` for `duration` seconds with `controller` computing u at 1 / period() Hz. InputError
/// for a period that is not positive and finite, and as sim::simulate().
sim::SimulateResult simulate(sim::Simulator& sim, control::Controller& controller, double duration,
                             const sim::SimulateOptions& options = {});

/// The same with `sim` simulating a proxy plant (loaded with the plant robot of `proxy.map`):
/// the controller gets its sensors' reading (proxy.sensors; reset at the start) of the model's q, v
/// of the plant's state (proxy.map), its output passes
/// proxy.actuation (delay, lag; reset at the start) and is mapped to the plant's actuators every
/// simulator step. The result's q, v are the plant's, its u the controller's. `options.actuation`
/// must be empty (InputError).
sim::SimulateResult simulate(sim::Simulator& sim, control::Controller& controller, double duration, Proxy& proxy,
                             const sim::SimulateOptions& options = {});

}  // namespace romopt::closed_loop
