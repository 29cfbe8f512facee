#pragma once
// Guarded evaluation of an NlpProblem for solver implementations: each call catches exceptions,
// treats `false` and non-finite outputs as failures, and records the first failure (which
// evaluation, and why) so the solver can report kEvaluationError naming it.
#include <string>

#include "romopt/optim/nlp_problem.h"
#include "romopt/optim/nlp_solver.h"

namespace romopt::optim {

class NlpEvaluator {
 public:
  explicit NlpEvaluator(const NlpProblem& p);

  const NlpProblem& problem() const { return p_; }
  int n() const { return n_; }
  int m() const { return m_; }
  int jac_nnz() const { return jac_nnz_; }
  int hess_nnz() const { return hess_nnz_; }

  // Raw-pointer forms (solver callbacks hand out raw arrays). All return false on failure.
  bool objective(const double* x, double& f);
  bool gradient(const double* x, double* grad);
  bool constraints(const double* x, double* g);
  bool jacobian(const double* x, double* values);
  bool hessian(const double* x, double sigma, const double* lambda, double* values);

  int failures() const { return failures_; }
  NlpEvaluation first_failure() const { return first_; }
  NlpEvaluation last_failure() const { return last_; }
  /// e.g. "gradient returned NaN in entry 0" or "constraints threw: <what>".
  const std::string& first_failure_message() const { return first_msg_; }
  const std::string& last_failure_message() const { return last_msg_; }
  void reset_failures();

 private:
  bool fail(NlpEvaluation e, std::string msg);
  bool check_finite(NlpEvaluation e, const double* v, int size);
  const NlpProblem& p_;
  int n_, m_, jac_nnz_, hess_nnz_;
  int failures_ = 0;
  NlpEvaluation first_ = NlpEvaluation::kNone, last_ = NlpEvaluation::kNone;
  std::string first_msg_, last_msg_;
};

}  // namespace romopt::optim
