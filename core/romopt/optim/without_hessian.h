#pragma once

#include "romopt/optim/nlp_problem.h"

namespace romopt::optim {

/// A view of a problem without its second derivatives: everything else is `p`'s, has_hessian()
/// is false, so a solver falls back to its quasi-Newton method (Ipopt: limited-memory BFGS).
/// Where the exact Hessian's negative curvature makes an interior-point method crawl (inertia
/// correction at every iteration), the quasi-Newton model, positive definite by construction,
/// can converge in a fraction of the iterations (docs/trajopt.md, "First-order retry").
class WithoutHessian : public NlpProblem {
 public:
  explicit WithoutHessian(const NlpProblem& p) : p_(p) {}
  int num_variables() const override { return p_.num_variables(); }
  int num_constraints() const override { return p_.num_constraints(); }
  void bounds(VectorRef x_lb, VectorRef x_ub, VectorRef g_lb, VectorRef g_ub) const override {
    p_.bounds(x_lb, x_ub, g_lb, g_ub);
  }
  bool objective(const ConstVectorRef& x, double& f) const override { return p_.objective(x, f); }
  bool gradient(const ConstVectorRef& x, VectorRef grad) const override { return p_.gradient(x, grad); }
  bool constraints(const ConstVectorRef& x, VectorRef g) const override { return p_.constraints(x, g); }
  SparsityPattern jacobian_structure() const override { return p_.jacobian_structure(); }
  bool jacobian(const ConstVectorRef& x, VectorRef values) const override { return p_.jacobian(x, values); }
  bool has_hessian() const override { return false; }
  bool on_iteration(const NlpIteration& it) const override { return p_.on_iteration(it); }
  std::string name() const override { return p_.name(); }

 private:
  const NlpProblem& p_;
};

}  // namespace romopt::optim
