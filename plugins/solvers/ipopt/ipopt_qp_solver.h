#pragma once
// romopt::optim::QpSolver on Ipopt (a dense QP as an NLP) — for cross-checks, not speed.
#include <nlohmann/json.hpp>

#include "romopt/optim/qp_solver.h"

namespace romopt::plugins::ipopt {

class IpoptQpSolver : public optim::QpSolver {
 public:
  explicit IpoptQpSolver(nlohmann::json options);
  void solve_into(const optim::QpProblem& problem, const optim::QpWarmStart* warm,
                  optim::QpResult& result) override;
  optim::QpSolverTraits traits() const override;

 private:
  nlohmann::json options_;
};

}  // namespace romopt::plugins::ipopt
