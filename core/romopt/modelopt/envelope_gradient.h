#pragma once
// The gradient of the optimal cost of a walking problem with respect to the ROM parameters θ by
// the Envelope Theorem (paper Corollary 1, METHOD.md): with the Lagrangian L = f + λᵀ g (the
// nlp_solver convention) and only the ROM rows of g depending on θ (their bounds do not),
//   ∇θ J*(θ) = ∂L/∂θ (x*, λ*) = Σ_i λ_i ∂g_i(x*, θ)/∂θ.
// Exact at a KKT point; the error is of the order of the solver's tolerance.
#include <Eigen/Core>

#include "romopt/trajopt/walking_problem.h"
#include "romopt/trajopt/walking_solution.h"

namespace romopt::modelopt {

/// λᵀ ∂g/∂θ at (x, λ_g) (sizes n and m of `problem`); size rom()->n_theta(), empty without a ROM.
Eigen::VectorXd envelope_gradient(const trajopt::WalkingProblem& problem, const Eigen::VectorXd& x,
                                  const Eigen::VectorXd& lambda_g);

/// The same at a solution's primal and dual values.
Eigen::VectorXd envelope_gradient(const trajopt::WalkingProblem& problem, const trajopt::WalkingSolution& solution);

}  // namespace romopt::modelopt
