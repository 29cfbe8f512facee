#pragma once
// KKT residuals of a QP solution under the sign convention of qp_problem.h. Used by the tests
// and by anyone who wants to check a solver's answer (e.g. a controller's self-check).
#include <Eigen/Core>

#include "romopt/optim/qp_problem.h"
#include "romopt/optim/qp_solver.h"

namespace romopt::optim {

struct QpKktErrors {
  double stationarity = 0.0;     ///< ‖H x + g + A_eqᵀλ_eq + Cᵀλ_in + λ_x‖∞
  double primal = 0.0;           ///< max violation of equalities, rows and bounds
  double dual_sign = 0.0;        ///< max |λ| of a wrong sign (λ > 0 with u = +∞, λ < 0 with l = −∞)
  double complementarity = 0.0;  ///< max |λ_i| · distance of row i to the side λ_i points at
  double max() const;
};

QpKktErrors qp_kkt_errors(const QpProblem& p, const Eigen::VectorXd& x,
                          const Eigen::VectorXd& lambda_eq, const Eigen::VectorXd& lambda_in,
                          const Eigen::VectorXd& lambda_x);
inline QpKktErrors qp_kkt_errors(const QpProblem& p, const QpResult& r) {
  return qp_kkt_errors(p, r.x, r.lambda_eq, r.lambda_in, r.lambda_x);
}

}  // namespace romopt::optim
