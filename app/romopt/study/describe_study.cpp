#include "romopt/study/describe_study.h"

#include <iostream>


namespace romopt::study {

namespace {
nlohmann::json instantiate(const experiment::Experiment& exp, const std::string& key) {
  const auto& ref = exp.section(key);
  auto obj = plugin::Registry::global().create_untyped(ref.kind, ref.plugin, ref.options,
                                                       exp.file + ":" + ref.pointer);
  const auto& d = plugin::Registry::global().descriptor(ref.kind, ref.plugin);
  return {{"section", key}, {"plugin", d.name}, {"kind", d.kind}, {"version", d.version},
          {"file", d.file}, {"options", ref.options}, {"created", obj != nullptr}};
}
}  // namespace

StudySpec describe_study() {
  StudySpec s;
  s.name = "describe";
  s.description = "load every plugin the experiment names and describe it";
  s.sections = {
      {"robot", "robot", false, "a robot model"},
      {"basis", "basis", false, "a ROM basis"},
      {"solver", "nlp_solver", false, "an NLP solver"},
      {"qp_solver", "qp_solver", false, "a QP solver"},
      {"simulator", "simulator", false, "a simulator"},
      {"controller", "controller", false, "a controller"},
      {"executor", "executor", false, "an executor"},
  };
  s.check = [](const experiment::Experiment&) {};  // no settings; loading the plugins is its work
  s.run = [](const experiment::Experiment& exp, io::ResultDir& out, const RunContext& ctx) -> int {
    nlohmann::json plugins = nlohmann::json::array();
    for (const auto& [key, ref] : exp.sections) plugins.push_back(instantiate(exp, key));
    if (!ctx.quiet)
      for (const auto& p : plugins)
        std::cerr << "loaded " << p["kind"].get<std::string>() << " '" << p["plugin"].get<std::string>()
                  << "' from " << p["file"].get<std::string>() << "\n";
    out.write_json("result.json", {{"schema", "romopt.describe/1"}, {"plugins", plugins}});
    return 0;
  };
  return s;
}

}  // namespace romopt::study
