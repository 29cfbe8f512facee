#include "ipopt_options.h"

#include "ipopt_kkt_solver.h"

#include <algorithm>
#include <cmath>
#include <mutex>
#include <sstream>

namespace romopt::plugins::ipopt {

using romopt::plugin::OptionType;

romopt::plugin::OptionSpecs declared_options() {
  return {
      {"print_level", OptionType::kInt, 0, "Ipopt output verbosity 0..12 (default quiet)", {}},
      {"mumps_mem_percent", OptionType::kInt, 100,
       "MUMPS workspace beyond its estimate, % (Ipopt's default 1000 costs ~20 % of a Cassie solve)", {}},
      {"time_limit", OptionType::kNumber, 0.0,
       "wall-clock limit in seconds, checked every iteration (0: none); see also max_cpu_time",
       {}},
      {"kkt_solver", OptionType::kString, "mumps",
       "the linear solver of Ipopt's KKT systems: \"mumps\" (Ipopt's) or \"block_ldl\" (the project's "
       "fixed-pivot block LDLT, through Ipopt's MA27 loader; faster on the five-link, docs/trajopt.md)",
       {"mumps", "block_ldl"}},
      {"reuse_structure", OptionType::kBool, false,
       "a solve with the previous solve's sparsity, bound pattern and options reuses its Ipopt "
       "algorithm, KKT solver instance and symbolic factorization (Ipopt's ReOptimizeTNLP): "
       "less set-up per solve, but some of Ipopt's state carries over, so a solve's last digits "
       "depend on the solve before it (off: every solve is independent of the ones before)",
       {}},
  };
}

std::mutex& solve_mutex() {
  static std::mutex m;
  return m;
}

namespace {
std::string type_name(Ipopt::RegisteredOptionType t) {
  switch (t) {
    case Ipopt::OT_Number: return "number";
    case Ipopt::OT_Integer: return "integer";
    case Ipopt::OT_String: return "string";
    default: return "unknown";
  }
}
bool is_romopt_key(const std::string& k) {
  return std::find(kRomoptKeys.begin(), kRomoptKeys.end(), k) != kRomoptKeys.end();
}
}  // namespace

void check_options(const nlohmann::json& options, std::vector<Issue>& issues,
                   const std::string& solver) {
  if (options.is_null()) return;
  if (!options.is_object()) {
    issues.push_back({"", "options of solver '" + solver + "' must be a JSON object"});
    return;
  }
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
  Ipopt::SmartPtr<Ipopt::RegisteredOptions> reg = app->RegOptions();
  for (auto it = options.begin(); it != options.end(); ++it) {
    const std::string& key = it.key();
    const nlohmann::json& v = it.value();
    const std::string where = "/" + key;
    if (key == "kkt_solver") {
      if (!v.is_string() || !is_kkt_solver(v.get<std::string>()))
        issues.push_back({where, "'kkt_solver' of solver '" + solver + "' must be " + kKktSolvers + ", got " + v.dump()});
      continue;
    }
    if (key == "reuse_structure") {
      if (!v.is_boolean()) issues.push_back({where, "'reuse_structure' of solver '" + solver + "' must be true or false, got " + v.dump()});
      continue;
    }
    if (key == "warm_start_same_structure") {
      issues.push_back({where, "option 'warm_start_same_structure' of solver '" + solver +
                                   "' is set by the plugin for each solve (see 'reuse_structure')"});
      continue;
    }
    if (is_romopt_key(key)) {
      if (!v.is_number() || v.get<double>() < 0)
        issues.push_back({where, "'" + key + "' must be a number >= 0"});
      continue;
    }
    Ipopt::SmartPtr<const Ipopt::RegisteredOption> opt = reg->GetOption(key);
    if (!Ipopt::IsValid(opt)) {
      issues.push_back({where, "unknown option '" + key + "' for solver '" + solver +
                                   "': not an Ipopt 3.11 option (see the Ipopt options "
                                   "reference or `romopt plugins`)"});
      continue;
    }
    const auto t = opt->Type();
    std::string bad;
    if (t == Ipopt::OT_Number) {
      if (!v.is_number()) bad = "expected a number";
      else if (!opt->IsValidNumberSetting(v.get<double>())) bad = "out of range";
    } else if (t == Ipopt::OT_Integer) {
      if (!v.is_number_integer()) bad = "expected an integer";
      else if (!opt->IsValidIntegerSetting(v.get<int>())) bad = "out of range";
    } else if (t == Ipopt::OT_String) {
      if (v.is_boolean()) {
        if (!opt->IsValidStringSetting(v.get<bool>() ? "yes" : "no")) bad = "expected a string";
      } else if (!v.is_string()) {
        bad = "expected a string";
      } else if (!opt->IsValidStringSetting(v.get<std::string>())) {
        bad = "not an allowed value";
      }
    }
    if (!bad.empty()) {
      std::ostringstream os;
      os << "option '" << key << "' of solver '" << solver << "' (Ipopt " << type_name(t)
         << "): " << bad << ", got " << v.dump();
      issues.push_back({where, os.str()});
    }
  }
}

bool apply_options(Ipopt::IpoptApplication& app, const nlohmann::json& options,
                   std::string& error) {
  Ipopt::SmartPtr<Ipopt::OptionsList> ol = app.Options();
  Ipopt::SmartPtr<Ipopt::RegisteredOptions> reg = app.RegOptions();
  for (auto it = options.begin(); it != options.end(); ++it) {
    const std::string& key = it.key();
    if (is_romopt_key(key)) continue;
    const nlohmann::json& v = it.value();
    Ipopt::SmartPtr<const Ipopt::RegisteredOption> opt = reg->GetOption(key);
    bool ok = false;
    if (!Ipopt::IsValid(opt)) {
      ok = false;
    } else if (opt->Type() == Ipopt::OT_Number && v.is_number()) {
      ok = ol->SetNumericValue(key, v.get<double>());
    } else if (opt->Type() == Ipopt::OT_Integer && v.is_number_integer()) {
      ok = ol->SetIntegerValue(key, v.get<int>());
    } else if (opt->Type() == Ipopt::OT_String && v.is_boolean()) {
      ok = ol->SetStringValue(key, v.get<bool>() ? "yes" : "no");
    } else if (opt->Type() == Ipopt::OT_String && v.is_string()) {
      ok = ol->SetStringValue(key, v.get<std::string>());
    }
    if (!ok) {
      error = "Ipopt rejected option '" + key + "' = " + v.dump();
      return false;
    }
  }
  return true;
}

}  // namespace romopt::plugins::ipopt
