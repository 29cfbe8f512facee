#include "romopt/optim/qp_kkt.h"

#include <algorithm>
#include <cmath>

namespace romopt::optim {

double QpKktErrors::max() const {
  return std::max({stationarity, primal, dual_sign, complementarity});
}

namespace {

// Contribution of one two-sided row with value v, bounds [l, u] and multiplier lam.
void row_errors(double v, double l, double u, double lam, QpKktErrors& e) {
  e.primal = std::max({e.primal, l - v, v - u});
  if (lam > 0.0) {
    if (std::isinf(u)) e.dual_sign = std::max(e.dual_sign, lam);
    else e.complementarity = std::max(e.complementarity, lam * std::abs(u - v));
  } else if (lam < 0.0) {
    if (std::isinf(l)) e.dual_sign = std::max(e.dual_sign, -lam);
    else e.complementarity = std::max(e.complementarity, -lam * std::abs(v - l));
  }
}

}  // namespace

QpKktErrors qp_kkt_errors(const QpProblem& p, const Eigen::VectorXd& x,
                          const Eigen::VectorXd& lambda_eq, const Eigen::VectorXd& lambda_in,
                          const Eigen::VectorXd& lambda_x) {
  QpKktErrors e;
  const Eigen::Index n = p.g.size();
  Eigen::VectorXd grad = p.H * x + p.g;
  if (p.A_eq.rows() > 0) {
    grad += p.A_eq.transpose() * lambda_eq;
    e.primal = (p.A_eq * x - p.b_eq).cwiseAbs().maxCoeff();
  }
  if (p.C.rows() > 0) {
    grad += p.C.transpose() * lambda_in;
    const Eigen::VectorXd cx = p.C * x;
    for (Eigen::Index i = 0; i < cx.size(); ++i)
      row_errors(cx[i], p.l_in[i], p.u_in[i], lambda_in[i], e);
  }
  if (lambda_x.size() == n) grad += lambda_x;
  if (p.lx.size() == n && p.ux.size() == n) {
    for (Eigen::Index j = 0; j < n; ++j) row_errors(x[j], p.lx[j], p.ux[j], lambda_x[j], e);
  } else if (lambda_x.size() == n) {
    e.dual_sign = std::max(e.dual_sign, n ? lambda_x.cwiseAbs().maxCoeff() : 0.0);
  }
  e.stationarity = n ? grad.cwiseAbs().maxCoeff() : 0.0;
  return e;
}

}  // namespace romopt::optim
