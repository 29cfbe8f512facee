// The "ipopt" plugin: nlp_solver (Ipopt 3.11 TNLP) and qp_solver (a dense QP through Ipopt).
// Every Ipopt option passes through from the options object and is checked against Ipopt's
// registered options (name, type, range); unknown keys are an error naming the key.
#include "ipopt_nlp_solver.h"
#include "ipopt_options.h"
#include "ipopt_qp_solver.h"
#include "romopt/plugin/abi.h"
#include "romopt/plugin/registrar.h"

namespace {

void register_ipopt(romopt::plugin::Registrar& r) {
  using namespace romopt::plugins::ipopt;
  r.add<romopt::optim::NlpSolver>(
      {.description =
           "Ipopt 3.11 interior-point NLP solver (MUMPS); exact Hessian when the problem has "
           "one, else limited-memory; any Ipopt option may be given",
       .options = declared_options(),
       .open_options = true,
       .check_options = [](const nlohmann::json& o,
                           std::vector<romopt::Issue>& issues) { check_options(o, issues); },
       .create = [](const romopt::plugin::Options& o) {
         return std::make_unique<IpoptNlpSolver>(o.json());
       }});
  r.add<romopt::optim::QpSolver>(
      {.description = "dense QP through Ipopt (for cross-checks; tol 1e-12 by default)",
       .options = declared_options(),
       .open_options = true,
       .check_options = [](const nlohmann::json& o,
                           std::vector<romopt::Issue>& issues) { check_options(o, issues); },
       .create = [](const romopt::plugin::Options& o) {
         return std::make_unique<IpoptQpSolver>(o.json());
       }});
}

}  // namespace

ROMOPT_PLUGIN("ipopt", "nlp_solver", "1.0.0", register_ipopt)
