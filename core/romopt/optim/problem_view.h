#pragma once

#include "romopt/optim/nlp_problem.h"

namespace romopt::optim {

/// A problem that forwards everything to another one: the base of views that change one thing
/// (WithoutHessian, or a view with its own on_iteration).
class ProblemView : public NlpProblem {
 public:
  explicit ProblemView(const NlpProblem& p) : p_(p) {}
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
  bool has_hessian() const override { return p_.has_hessian(); }
  SparsityPattern hessian_structure() const override { return p_.hessian_structure(); }
  bool hessian(const ConstVectorRef& x, double sigma, const ConstVectorRef& lambda, VectorRef values) const override {
    return p_.hessian(x, sigma, lambda, values);
  }
  bool on_iteration(const NlpIteration& it) const override { return p_.on_iteration(it); }
  std::string name() const override { return p_.name(); }

 protected:
  const NlpProblem& p_;
};

/// A view of a problem without its second derivatives: has_hessian() is false, so a solver falls
/// back to its quasi-Newton method (Ipopt: limited-memory BFGS). Where the exact Hessian's
/// negative curvature makes an interior-point method crawl (inertia correction at every
/// iteration), the quasi-Newton model, positive definite by construction, can converge in a
/// fraction of the iterations (docs/trajopt.md, "First-order retry").
class WithoutHessian : public ProblemView {
 public:
  using ProblemView::ProblemView;
  bool has_hessian() const override { return false; }
  SparsityPattern hessian_structure() const override { return {}; }
  bool hessian(const ConstVectorRef&, double, const ConstVectorRef&, VectorRef) const override { return false; }
};

}  // namespace romopt::optim
