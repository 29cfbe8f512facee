#include "romopt/optim/nlp_evaluator.h"

#include <cmath>
#include <exception>

namespace romopt::optim {

using CMap = Eigen::Map<const Eigen::VectorXd>;
using Map = Eigen::Map<Eigen::VectorXd>;

NlpEvaluator::NlpEvaluator(const NlpProblem& p)
    : p_(p),
      n_(p.num_variables()),
      m_(p.num_constraints()),
      jac_nnz_(p.jacobian_structure().nnz()),
      hess_nnz_(p.has_hessian() ? p.hessian_structure().nnz() : 0) {}

void NlpEvaluator::reset_failures() {
  failures_ = 0;
  first_ = last_ = NlpEvaluation::kNone;
  first_msg_.clear();
  last_msg_.clear();
}

bool NlpEvaluator::fail(NlpEvaluation e, std::string msg) {
  if (failures_ == 0) {
    first_ = e;
    first_msg_ = msg;
  }
  ++failures_;
  last_ = e;
  last_msg_ = std::move(msg);
  return false;
}

bool NlpEvaluator::check_finite(NlpEvaluation e, const double* v, int size) {
  for (int i = 0; i < size; ++i) {
    if (!std::isfinite(v[i])) {
      return fail(e, std::string(to_string(e)) + " returned " +
                         (std::isnan(v[i]) ? "NaN" : "inf") + " in entry " + std::to_string(i));
    }
  }
  return true;
}

#define ROMOPT_GUARDED(E, CALL)                                                      \
  try {                                                                              \
    if (!(CALL)) return fail(E, std::string(to_string(E)) + " returned false");       \
  } catch (const std::exception& ex) {                                               \
    return fail(E, std::string(to_string(E)) + " threw: " + ex.what());              \
  } catch (...) {                                                                    \
    return fail(E, std::string(to_string(E)) + " threw an unknown exception");       \
  }

bool NlpEvaluator::objective(const double* x, double& f) {
  ROMOPT_GUARDED(NlpEvaluation::kObjective, p_.objective(CMap(x, n_), f));
  return check_finite(NlpEvaluation::kObjective, &f, 1);
}

bool NlpEvaluator::gradient(const double* x, double* grad) {
  Map gm(grad, n_);
  ROMOPT_GUARDED(NlpEvaluation::kGradient, p_.gradient(CMap(x, n_), gm));
  return check_finite(NlpEvaluation::kGradient, grad, n_);
}

bool NlpEvaluator::constraints(const double* x, double* g) {
  if (m_ == 0) return true;
  Map gm(g, m_);
  ROMOPT_GUARDED(NlpEvaluation::kConstraints, p_.constraints(CMap(x, n_), gm));
  return check_finite(NlpEvaluation::kConstraints, g, m_);
}

bool NlpEvaluator::jacobian(const double* x, double* values) {
  if (jac_nnz_ == 0) return true;
  Map vm(values, jac_nnz_);
  ROMOPT_GUARDED(NlpEvaluation::kJacobian, p_.jacobian(CMap(x, n_), vm));
  return check_finite(NlpEvaluation::kJacobian, values, jac_nnz_);
}

bool NlpEvaluator::hessian(const double* x, double sigma, const double* lambda, double* values) {
  if (hess_nnz_ == 0) return true;
  Map vm(values, hess_nnz_);
  static const double kNone = 0.0;
  CMap lm(m_ > 0 ? lambda : &kNone, m_);
  ROMOPT_GUARDED(NlpEvaluation::kHessian, p_.hessian(CMap(x, n_), sigma, lm, vm));
  return check_finite(NlpEvaluation::kHessian, values, hess_nnz_);
}

#undef ROMOPT_GUARDED

}  // namespace romopt::optim
