// Basis plugin `composite`: the concatenation of other bases, each created through the plugin
// registry from {"plugin": name, "options": {...}} (romopt::rom::CompositeBasis).
#include "romopt/plugin/registrar.h"
#include "romopt/plugin/registry.h"
#include "romopt/rom/bases.h"

namespace {
using romopt::plugin::OptionType;

void check(const nlohmann::json& o, std::vector<romopt::Issue>& issues) {
  if (!o.contains("parts") || !o["parts"].is_array()) return;  // type errors are reported by the host
  const auto& parts = o["parts"];
  if (parts.empty()) issues.push_back({"/parts", "is empty; list at least one {\"plugin\", \"options\"}"});
  for (std::size_t i = 0; i < parts.size(); ++i) {
    const std::string where = "/parts/" + std::to_string(i);
    const auto& p = parts[i];
    if (!p.is_object() || !p.contains("plugin") || !p["plugin"].is_string()) {
      issues.push_back({where, "must be an object {\"plugin\": name, \"options\": {...}}"});
      continue;
    }
    for (const auto& [k, v] : p.items())
      if (k != "plugin" && k != "options") issues.push_back({where + "/" + k, "unknown key; use plugin, options"});
    if (p.contains("options") && !p["options"].is_object())
      issues.push_back({where + "/options", "must be an object"});
  }
}

std::unique_ptr<romopt::rom::Basis> create(const romopt::plugin::Options& o) {
  std::vector<romopt::rom::CompositeBasis::Part> parts;
  const auto& js = o.json().at("parts");
  for (std::size_t i = 0; i < js.size(); ++i) {
    romopt::rom::CompositeBasis::Part p;
    p.plugin = js[i].at("plugin").get<std::string>();
    p.options = js[i].value("options", nlohmann::json::object());
    p.basis = romopt::plugin::Registry::global().create<romopt::rom::Basis>(p.plugin, p.options,
                                                                            "composite/parts/" + std::to_string(i));
    parts.push_back(std::move(p));
  }
  return std::make_unique<romopt::rom::CompositeBasis>(std::move(parts));
}

void register_me(romopt::plugin::Registrar& r) {
  r.add<romopt::rom::Basis>(
      {.description = "Concatenation [phi_1; phi_2; ...] of bases with the same input size",
       .options = {{"parts", OptionType::kArray, nullptr,
                    "array of {\"plugin\": basis name, \"options\": {...}}, concatenated in order"}},
       .check_options = check,
       .create = create});
}
}  // namespace

ROMOPT_PLUGIN("composite", "basis", "1.0.0", register_me)
