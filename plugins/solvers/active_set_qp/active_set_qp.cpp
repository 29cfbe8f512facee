// Plugin `active_set_qp` (kind qp_solver): the dense Goldfarb–Idnani dual active-set solver of
// core (romopt/optim/qp_goldfarb_idnani.h) behind the QpSolver interface.
#include <memory>

#include "romopt/optim/qp_goldfarb_idnani.h"
#include "romopt/plugin/abi.h"
#include "romopt/plugin/registrar.h"

namespace {

using romopt::plugin::above;
using romopt::plugin::at_least;
using romopt::plugin::OptionType;

void register_active_set_qp(romopt::plugin::Registrar& r) {
  const romopt::optim::GoldfarbIdnaniOptions d;
  r.add<romopt::optim::QpSolver>(
      {.description = "Dense Goldfarb-Idnani dual active-set QP solver (strictly convex H), "
                      "warm start from a previous active set, allocation-free repeated solves",
       .options = {{"max_iterations", OptionType::kInt, d.max_iterations,
                    "most active-set changes per solve", at_least(1)},
                   {"tolerance", OptionType::kNumber, d.tolerance,
                    "scaled primal feasibility tolerance of rows and bounds", above(0).below(1)},
                   {"dependency_tolerance", OptionType::kNumber, d.dependency_tolerance,
                    "relative null-space norm below which a constraint counts as dependent",
                    above(0).below(1)},
                   {"min_pivot", OptionType::kNumber, d.min_pivot,
                    "relative Cholesky pivot of H below which H is not positive definite",
                    above(0).below(1)},
                   {"reuse_factorization", OptionType::kBool, d.reuse_factorization,
                    "reuse the Cholesky factor of H while H is unchanged"}},
       .check_options = {},
       .create =
           [](const romopt::plugin::Options& o) {
             romopt::optim::GoldfarbIdnaniOptions opt;
             opt.max_iterations = o.get<int>("max_iterations");
             opt.tolerance = o.get<double>("tolerance");
             opt.dependency_tolerance = o.get<double>("dependency_tolerance");
             opt.min_pivot = o.get<double>("min_pivot");
             opt.reuse_factorization = o.get<bool>("reuse_factorization");
             return std::make_unique<romopt::optim::GoldfarbIdnaniQp>(opt);
           }});
}

}  // namespace

ROMOPT_PLUGIN("active_set_qp", "qp_solver", "1.0.0", register_active_set_qp)
