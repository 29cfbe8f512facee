#include "romopt/experiment/experiment.h"

#include "romopt/common/error.h"
#include "romopt/io/json_file.h"

namespace romopt::experiment {

const PluginRef& Experiment::section(const std::string& key) const {
  auto it = sections.find(key);
  if (it == sections.end())
    throw InputError(file + ":/" + key, "the experiment has no '" + key + "' section");
  return it->second;
}

namespace {
std::string type_name(const nlohmann::json& j) { return j.type_name(); }
}  // namespace

Experiment parse_experiment(const std::string& text, const std::string& file, const StudySchemas& studies,
                            plugin::Registry& registry) {
  Experiment exp;
  exp.file = file;
  exp.raw = io::parse_json(text, file);
  const auto& j = exp.raw;
  std::vector<Issue> issues;
  auto at = [&](const std::string& ptr) { return file + ":" + ptr; };

  if (!j.is_object()) throw InputError(at("/"), "expected a JSON object, got " + type_name(j));

  std::string study_names;
  for (const StudySchema* s : studies) study_names += (study_names.empty() ? "" : ", ") + s->name;
  if (!j.contains("study")) {
    throw InputError(at("/study"), "missing: every experiment names its study (one of: " +
                                       study_names + ")");
  }
  if (!j["study"].is_string())
    throw InputError(at("/study"), "expected a string, got " + j["study"].dump());
  exp.study = j["study"].get<std::string>();
  const StudySchema* spec = nullptr;
  for (const StudySchema* s : studies)
    if (!spec && s->name == exp.study) spec = s;
  if (!spec)
    throw InputError(at("/study"), "unknown study '" + exp.study + "' (one of: " + study_names + ")");

  if (j.contains("description")) {
    if (j["description"].is_string()) exp.description = j["description"].get<std::string>();
    else issues.push_back({at("/description"), "expected a string, got " + j["description"].dump()});
  }

  for (const auto& sec : spec->sections) {
    const std::string ptr = "/" + sec.key;
    if (!j.contains(sec.key)) {
      if (sec.required)
        issues.push_back({at(ptr), "missing " + sec.kind + " section: {\"plugin\": NAME, \"options\": {...}} (" +
                                       sec.help + ")"});
      continue;
    }
    const auto& s = j[sec.key];
    if (!s.is_object()) {
      issues.push_back({at(ptr), "expected an object {\"plugin\": NAME, \"options\": {...}}, got " + s.dump()});
      continue;
    }
    for (const auto& [k, v] : s.items())
      if (k != "plugin" && k != "options")
        issues.push_back({at(ptr + "/" + k), "unknown key (a plugin section has \"plugin\" and \"options\")"});
    if (!s.contains("plugin") || !s["plugin"].is_string()) {
      issues.push_back({at(ptr + "/plugin"),
                        s.contains("plugin") ? "expected a string, got " + s["plugin"].dump()
                                             : "missing: the name of a " + sec.kind + " plugin"});
      continue;
    }
    PluginRef ref;
    ref.kind = sec.kind;
    ref.plugin = s["plugin"].get<std::string>();
    ref.pointer = ptr;
    const nlohmann::json given = s.contains("options") ? s["options"] : nlohmann::json::object();
    ref.options = registry.validate(sec.kind, ref.plugin, given, at(ptr), issues);
    exp.sections.emplace(sec.key, std::move(ref));
  }

  for (const auto& [k, v] : j.items()) {
    if (k == "study" || k == "description" || k == "settings") continue;
    bool known = false;
    for (const auto& sec : spec->sections) known = known || sec.key == k;
    if (!known) {
      std::string keys = "study, description, settings";
      for (const auto& sec : spec->sections) keys += ", " + sec.key;
      issues.push_back({at("/" + k), "unknown key for study '" + exp.study + "' (known: " + keys + ")"});
    }
  }

  const nlohmann::json given_settings = j.contains("settings") ? j["settings"] : nlohmann::json::object();
  exp.settings = plugin::validate_options(spec->settings, given_settings, at("/settings"), false, issues);

  if (!issues.empty()) throw InputError(issues);
  return exp;
}

Experiment load_experiment(const std::string& path, const StudySchemas& studies, plugin::Registry& registry) {
  return parse_experiment(io::read_text_file(path), path, studies, registry);
}

}  // namespace romopt::experiment
