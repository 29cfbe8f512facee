#pragma once
// The plugin's `kkt_solver` option: "mumps" (Ipopt's own, the default) or "block_ldl", the
// project's fixed-pivot block LDLᵀ (kkt/block_ldl.h). Ipopt reaches block_ldl through its
// run-time HSL loader: the plugin loads libromopt_ipopt_kkt.so, which has the SONAME libhsl.so,
// from the folder ipopt/ beside the plugin, and sets `linear_solver ma27` (kkt/ma27_abi.cpp).
#include <coin/IpIpoptApplication.hpp>
#include <string>

#include "romopt/optim/nlp_problem.h"

namespace romopt::plugins::ipopt {

/// The allowed values, for messages and checks.
inline constexpr const char* kKktSolvers = "\"mumps\" or \"block_ldl\"";
bool is_kkt_solver(const std::string& name);

/// For "block_ldl": loads the library (once per process), points Ipopt at it, and gives it the
/// layout of `problem`'s augmented system. Returns false and sets `error` when the library cannot
/// be loaded.
bool use_block_ldl(Ipopt::IpoptApplication& app, const optim::NlpProblem& problem, std::string& error);

/// How many factorizations of this process fell back from block_ldl to MUMPS (0 if not loaded).
long block_ldl_fallbacks();
/// How many analyses block_ldl made again, with the scaled pairing, after an inaccurate
/// factorization (0 if not loaded).
long block_ldl_reanalyses();

}  // namespace romopt::plugins::ipopt
