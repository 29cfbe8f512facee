#include "romopt/modelopt/envelope_gradient.h"

#include <cassert>

namespace romopt::modelopt {

Eigen::VectorXd envelope_gradient(const trajopt::WalkingProblem& problem, const Eigen::VectorXd& x,
                                  const Eigen::VectorXd& lambda_g) {
  if (!problem.rom()) return {};
  assert(x.size() == problem.num_variables());
  assert(lambda_g.size() == problem.num_constraints());
  Eigen::VectorXd grad = Eigen::VectorXd::Zero(problem.rom()->n_theta());
  for (const auto& t : problem.rom_parameter_jacobian(x)) grad[t.col()] += lambda_g[t.row()] * t.value();
  return grad;
}

Eigen::VectorXd envelope_gradient(const trajopt::WalkingProblem& problem, const trajopt::WalkingSolution& solution) {
  return envelope_gradient(problem, solution.result.x, solution.result.lambda_g);
}

}  // namespace romopt::modelopt
