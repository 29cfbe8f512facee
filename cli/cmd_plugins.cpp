// romopt plugins [--kind K] [--json]: what plugins are installed, with their options.
#include <iostream>

#include "command.h"
#include "romopt/common/error.h"
#include "romopt/plugin/registry.h"

namespace {

nlohmann::json describe(const romopt::plugin::PluginDescriptor& d) {
  nlohmann::json opts = nlohmann::json::array();
  for (const auto& o : d.options) {
    nlohmann::json j{{"name", o.name}, {"type", romopt::plugin::to_string(o.type)},
                     {"default", o.default_value}, {"help", o.help}};
    if (!o.choices.empty()) j["choices"] = o.choices;
    if (!o.range.empty()) {
      nlohmann::json r{{"text", o.range.str()}};
      if (const auto& lo = o.range.lower()) r["min"] = {{"value", lo->value}, {"inclusive", lo->inclusive}};
      if (const auto& hi = o.range.upper()) r["max"] = {{"value", hi->value}, {"inclusive", hi->inclusive}};
      if (!o.range.note().empty()) r["note"] = o.range.note();
      j["range"] = r;
    }
    opts.push_back(j);
  }
  return {{"name", d.name},       {"kind", d.kind},         {"version", d.version},
          {"file", d.file},       {"description", d.description}, {"options", opts},
          {"open_options", d.open_options}};
}

// What a plugin must have been built for to load: the same for every plugin listed.
nlohmann::json host_abi() {
  nlohmann::json interfaces = nlohmann::json::object();
  for (const auto& i : romopt::plugin::kInterfaces) interfaces[i.kind] = i.version;
  return {{"api_version", ROMOPT_PLUGIN_API_VERSION},
          {"abi_tag", romopt::plugin::abi_tag()},
          {"interfaces", interfaces}};
}

int run_plugins(int argc, char** argv) {
  romopt::cli::Args args(argc, argv, {"kind"}, {"json"});
  const std::string kind = args.value("kind").value_or("");
  if (!kind.empty()) {
    const auto& kinds = romopt::plugin::known_kinds();
    if (std::find(kinds.begin(), kinds.end(), kind) == kinds.end()) {
      std::string list;
      for (const auto& k : kinds) list += (list.empty() ? "" : ", ") + k;
      throw romopt::InputError("--kind", "unknown kind '" + kind + "' (one of: " + list + ")");
    }
  }
  auto& reg = romopt::plugin::Registry::global();
  const auto list = reg.list(kind);
  if (args.flag("json")) {
    nlohmann::json out{{"plugins", nlohmann::json::array()},
                       {"search_path", romopt::plugin::Registry::default_search_path()},
                       {"abi", host_abi()}};
    for (const auto& d : list) out["plugins"].push_back(describe(d));
    std::cout << out.dump(2) << "\n";
    return 0;
  }
  if (list.empty()) std::cout << "no plugins found" << (kind.empty() ? "" : " of kind " + kind) << "\n";
  for (const auto& d : list) {
    std::cout << d.kind << " " << d.name << " " << d.version << "  — " << d.description << "\n"
              << "    file: " << d.file << "\n";
    for (const auto& o : d.options) {
      std::cout << "    " << o.name << " (" << romopt::plugin::to_string(o.type) << ", default "
                << (o.default_value.is_null() ? "required" : o.default_value.dump()) << "): " << o.help;
      if (!o.choices.empty()) {
        std::cout << " [";
        for (size_t i = 0; i < o.choices.size(); ++i) std::cout << (i ? "|" : "") << o.choices[i];
        std::cout << "]";
      }
      if (!o.range.empty()) {
        std::cout << " (must be " << o.range.str();
        if (!o.range.note().empty()) std::cout << "; " << o.range.note();
        std::cout << ")";
      }
      std::cout << "\n";
    }
    if (d.open_options) std::cout << "    (also passes the engine's own options through)\n";
  }
  std::cout << "\nA plugin loads only if built for\n    plugin API " << ROMOPT_PLUGIN_API_VERSION
            << "\n    interfaces:";
  const char* sep = " ";
  for (const auto& i : romopt::plugin::kInterfaces) {
    std::cout << sep << i.kind << " " << i.version;
    sep = ", ";
  }
  std::cout << "\n    ABI: " << romopt::plugin::abi_tag() << "\n";
  return 0;
}

}  // namespace

ROMOPT_CLI_COMMAND("plugins", "list the plugins found, with kind, version, file and options",
                   "usage: romopt plugins [--kind KIND] [--json]\n\n"
                   "Lists every plugin on the search path (the toolkit's plugin folder, then\n"
                   "ROMOPT_PLUGIN_PATH). --kind filters (robot, basis, nlp_solver, qp_solver,\n"
                   "simulator, controller, executor); --json prints {\"plugins\": [...],\n"
                   "\"search_path\": [...], \"abi\": {...}}, \"abi\" being what a plugin must\n"
                   "have been built for to load (API version, ABI tag, interface versions).\n",
                   run_plugins)
