#pragma once
// The simulator plugins the conformance suites cover (sim_conformance_test.cpp, sim_course_test.cpp).
// A new simulator plugin adds its name here (SimRegistry.EveryPluginIsCovered checks the registry).
#include <algorithm>
#include <string>
#include <vector>

#include "romopt/plugin/registry.h"
#include "romopt/sim/simulator.h"

namespace romopt::sim::testing {

inline const std::vector<std::string> kSimulators = {"bullet", "mujoco"};

/// Those of kSimulators that this build has; with ROMOPT_REQUIRE_ALL (CI) all of them, so that a
/// simulator plugin that is missing or fails to load fails the suites instead of leaving them out.
inline std::vector<std::string> available_simulators() {
  if (ROMOPT_REQUIRE_ALL) return kSimulators;
  std::vector<std::string> out;
  const auto have = plugin::Registry::global().names(Simulator::kKind);
  for (const auto& s : kSimulators)
    if (std::find(have.begin(), have.end(), s) != have.end()) out.push_back(s);
  return out;
}

}  // namespace romopt::sim::testing
