#pragma once
// romopt::optim::NlpSolver on Ipopt 3.11's C++ TNLP interface.
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "romopt/optim/nlp_solver.h"

namespace romopt::plugins::ipopt {

class IpoptNlpSolver : public optim::NlpSolver {
 public:
  /// `options`: validated plugin options (Ipopt options + time_limit).
  explicit IpoptNlpSolver(nlohmann::json options);
  optim::NlpResult solve(const optim::NlpProblem& problem, const optim::NlpStart& start) override;
  std::vector<optim::ProblemClass> supported_classes() const override;
  std::string name() const override { return "ipopt"; }

 private:
  nlohmann::json options_;
  double time_limit_ = 0.0;
  /// The IpoptApplication, kept across solves: building one registers Ipopt's ~300 options, a
  /// measurable share of a warm real-time re-solve (Ipopt rebuilds the algorithm per problem).
  struct Session;
  std::shared_ptr<Session> session_;
};

}  // namespace romopt::plugins::ipopt
