#pragma once
// Ipopt option pass-through: every key of the plugin's options object that is not one of
// romopt's own (kRomoptKeys) must be a registered Ipopt 3.11 option of the right type.
#include <mutex>
#include <coin/IpIpoptApplication.hpp>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "romopt/common/error.h"
#include "romopt/plugin/options.h"

namespace romopt::plugins::ipopt {

/// Options handled by the plugin itself, not passed to Ipopt.
inline const std::vector<std::string> kRomoptKeys = {"time_limit", "kkt_solver", "reuse_structure"};

/// The declared options (shown by `romopt plugins`); every other Ipopt option is accepted too.
romopt::plugin::OptionSpecs declared_options();

/// Appends an issue ("/<key>") for every unknown key or ill-typed value.
void check_options(const nlohmann::json& options, std::vector<Issue>& issues,
                   const std::string& solver = "ipopt");

/// Sets every Ipopt option of `options` on `app` (already validated). Returns false and sets
/// `error` if Ipopt rejects one.
bool apply_options(Ipopt::IpoptApplication& app, const nlohmann::json& options, std::string& error);

/// Serializes Ipopt solves (MUMPS is not thread-safe).
std::mutex& solve_mutex();

}  // namespace romopt::plugins::ipopt
