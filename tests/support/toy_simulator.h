#pragma once
// A toy simulator for the engine-independent tests of romopt::sim::Simulator and the closed loop:
// v̇ = B u by explicit Euler at 1 ms, q advanced by v on the model's configuration space (a floating
// base's quaternion included), no contact; counts its loads.
#include <Eigen/Core>
#include <string>

#include "romopt/multibody/multibody.h"
#include "romopt/sim/simulator.h"

namespace romopt::test {

class ToySimulator : public sim::Simulator {
 public:
  std::string engine() const override { return "toy"; }
  double time_step() const override { return 1e-3; }
  int loads = 0;

 protected:
  void do_load() override { ++loads; }
  void do_set_state(const Eigen::VectorXd& q, const Eigen::VectorXd& v) override {
    mutable_state().q = q;
    mutable_state().v = v;
  }
  void do_step(const Eigen::VectorXd& u) override {
    sim::SimState& s = mutable_state();
    s.v += time_step() * (spec().B * u);
    s.q = multibody::integrate<double>(model(), s.q, s.v, time_step());  // nq ≠ nv on a floating base
  }
};

}  // namespace romopt::test
