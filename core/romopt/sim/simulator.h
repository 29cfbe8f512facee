#pragma once
// Simulator plugin interface (kind "simulator"): steps the full robot in a physics engine.
// Minimal for now; the closed-loop issue adds robot/terrain loading, controllers and contacts.
#include <Eigen/Core>
#include <string>

namespace romopt::sim {

class Simulator {
 public:
  static constexpr const char* kKind = "simulator";
  virtual ~Simulator() = default;
  /// Engine name and version, e.g. "bullet 3.24 (double)".
  virtual std::string engine() const = 0;
  /// Simulation time step [s].
  virtual double time_step() const = 0;
};

}  // namespace romopt::sim
