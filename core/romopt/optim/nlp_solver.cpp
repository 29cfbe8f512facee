#include "romopt/optim/nlp_solver.h"

#include <algorithm>
#include <vector>

namespace romopt::optim {

const char* to_string(NlpStatus s) {
  switch (s) {
    case NlpStatus::kSolved: return "solved";
    case NlpStatus::kAcceptable: return "acceptable";
    case NlpStatus::kInfeasible: return "infeasible";
    case NlpStatus::kIterationLimit: return "iteration_limit";
    case NlpStatus::kTimeLimit: return "time_limit";
    case NlpStatus::kEvaluationError: return "evaluation_error";
    case NlpStatus::kInvalidProblem: return "invalid_problem";
    case NlpStatus::kUserStop: return "user_stop";
    case NlpStatus::kFailed: return "failed";
  }
  return "?";
}

const char* to_string(NlpEvaluation e) {
  switch (e) {
    case NlpEvaluation::kNone: return "none";
    case NlpEvaluation::kObjective: return "objective";
    case NlpEvaluation::kGradient: return "gradient";
    case NlpEvaluation::kConstraints: return "constraints";
    case NlpEvaluation::kJacobian: return "jacobian";
    case NlpEvaluation::kHessian: return "hessian";
  }
  return "?";
}

const char* to_string(ProblemClass c) {
  switch (c) {
    case ProblemClass::kUnconstrained: return "unconstrained";
    case ProblemClass::kBounds: return "bounds";
    case ProblemClass::kEqualities: return "equalities";
    case ProblemClass::kInequalities: return "inequalities";
    case ProblemClass::kDegenerate: return "degenerate";
    case ProblemClass::kInfeasible: return "infeasible";
    case ProblemClass::kEvaluationErrors: return "evaluation_errors";
    case ProblemClass::kWarmStart: return "warm_start";
    case ProblemClass::kLarge: return "large";
    case ProblemClass::kExactHessian: return "exact_hessian";
  }
  return "?";
}

NlpStart NlpStart::from(const NlpResult& r) {
  NlpStart s(r.x);
  s.lambda_g = r.lambda_g;
  s.lambda_x = r.lambda_x;
  return s;
}

namespace {
nlohmann::json vec(const Eigen::VectorXd& v) {
  return nlohmann::json(std::vector<double>(v.data(), v.data() + v.size()));
}
}  // namespace

nlohmann::json to_json(const NlpResult& r) {
  nlohmann::json j;
  j["status"] = to_string(r.status);
  j["message"] = r.message;
  if (r.failed_evaluation != NlpEvaluation::kNone)
    j["failed_evaluation"] = to_string(r.failed_evaluation);
  j["x"] = vec(r.x);
  j["f"] = r.f;
  j["g"] = vec(r.g);
  j["lambda_g"] = vec(r.lambda_g);
  j["lambda_x"] = vec(r.lambda_x);
  j["iterations"] = r.iterations;
  j["wall_time"] = r.wall_time;
  j["details"] = r.details;
  return j;
}

bool NlpSolver::supports(ProblemClass c) const {
  const auto v = supported_classes();
  return std::find(v.begin(), v.end(), c) != v.end();
}

bool NlpSolver::supports_all(const std::vector<ProblemClass>& classes) const {
  const auto v = supported_classes();
  for (auto c : classes)
    if (std::find(v.begin(), v.end(), c) == v.end()) return false;
  return true;
}

double max_violation(const NlpBounds& b, const Eigen::VectorXd& x, const Eigen::VectorXd& g) {
  double v = 0.0;
  for (int i = 0; i < x.size(); ++i) {
    if (is_finite_bound(b.x_lb[i])) v = std::max(v, b.x_lb[i] - x[i]);
    if (is_finite_bound(b.x_ub[i])) v = std::max(v, x[i] - b.x_ub[i]);
  }
  for (int i = 0; i < g.size(); ++i) {
    if (is_finite_bound(b.g_lb[i])) v = std::max(v, b.g_lb[i] - g[i]);
    if (is_finite_bound(b.g_ub[i])) v = std::max(v, g[i] - b.g_ub[i]);
  }
  return v;
}

}  // namespace romopt::optim
