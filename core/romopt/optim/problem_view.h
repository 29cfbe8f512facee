#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <limits>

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

/// A view that remembers, of all the points the solver evaluates the constraints at (iterates and
/// line-search trials), the one with the lowest objective among those that satisfy every
/// constraint and bound to `tolerance`. An iteration that cycles (a Gauss–Newton-like SQP where
/// the curvature it leaves out is large) can end its iteration limit on a poor iterate after
/// passing feasible ones; a caller that accepts a feasible, not yet optimal point at the limit
/// (a real-time MPC) can take the best of those instead of the last.
class BestFeasiblePoint : public ProblemView {
 public:
  BestFeasiblePoint(const NlpProblem& p, double tolerance) : ProblemView(p), bounds_(p), tol_(tolerance) {}
  bool constraints(const ConstVectorRef& x, VectorRef g) const override {
    const bool ok = p_.constraints(x, g);
    if (!ok || !g.allFinite()) return ok;
    const double v = std::max({(bounds_.g_lb - g).maxCoeff(), (g - bounds_.g_ub).maxCoeff(),
                               (bounds_.x_lb - x).maxCoeff(), (x - bounds_.x_ub).maxCoeff(), 0.0});
    double f = 0.0;
    if (v <= tol_ && p_.objective(x, f) && std::isfinite(f) && f < f_) {
      f_ = f;
      violation_ = v;
      x_ = x;
    }
    return ok;
  }
  bool found() const { return x_.size() > 0; }
  const Eigen::VectorXd& x() const { return x_; }   ///< empty until found()
  double objective() const { return f_; }
  double violation() const { return violation_; }

 private:
  NlpBounds bounds_;
  double tol_;
  mutable Eigen::VectorXd x_;
  mutable double f_ = std::numeric_limits<double>::infinity(), violation_ = 0.0;
};

}  // namespace romopt::optim
