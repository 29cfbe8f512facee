#pragma once
// An experiment: one JSON file naming a study, the plugins it uses and the study's settings.
//
//   {
//     "study": "trajopt",
//     "description": "optional free text",
//     "robot":  {"plugin": "five_link", "options": {}},
//     "solver": {"plugin": "ipopt", "options": {"tol": 1e-8}},
//     "settings": { ...the study's own settings... }
//   }
//
// Which plugin sections a study takes (and of which kind) and which settings it accepts is
// declared by the study as its StudySchema; the parser is given the schemas of the studies it may
// meet and knows nothing else of them. Validation reports every problem at once with its JSON
// pointer, rejects unknown keys, fills defaults. See docs/experiment.md.
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "romopt/plugin/options.h"
#include "romopt/plugin/registry.h"

namespace romopt::experiment {

/// A plugin section a study takes.
struct SectionSpec {
  std::string key;    ///< the experiment's top-level key, e.g. "solver"
  std::string kind;   ///< the plugin kind, e.g. "nlp_solver"
  bool required = true;
  std::string help;
};

/// What a study declares of its experiments: its name, the plugin sections it takes and its
/// settings.
struct StudySchema {
  std::string name;
  std::vector<SectionSpec> sections;
  plugin::OptionSpecs settings;
};

/// The studies an experiment may name, in the order messages list them.
using StudySchemas = std::vector<const StudySchema*>;

/// A validated reference to a plugin: its name (or .so path), its options with defaults filled,
/// and the JSON pointer of its section (for messages).
struct PluginRef {
  std::string kind;
  std::string plugin;
  nlohmann::json options;
  std::string pointer;  ///< e.g. "/solver"
};

class Experiment {
 public:
  std::string file;         ///< where it was read from ("<string>" if parsed from text)
  nlohmann::json raw;       ///< the file's JSON, unchanged
  std::string study;
  std::string description;
  std::map<std::string, PluginRef> sections;  ///< present sections, by key
  nlohmann::json settings;  ///< the study's settings, validated and with defaults filled

  bool has(const std::string& section) const { return sections.count(section) > 0; }
  const PluginRef& section(const std::string& key) const;

  /// Creates the plugin object of a section through `registry`.
  template <class Interface>
  std::shared_ptr<Interface> create(const std::string& key,
                                    plugin::Registry& registry = plugin::Registry::global()) const {
    const PluginRef& ref = section(key);
    return registry.create<Interface>(ref.plugin, ref.options, file + ":" + ref.pointer);
  }
};

/// Parses and validates against the schema of the study it names, one of `studies`. Throws
/// InputError listing every problem ("file:/pointer: message").
Experiment parse_experiment(const std::string& text, const std::string& file, const StudySchemas& studies,
                            plugin::Registry& registry = plugin::Registry::global());
Experiment load_experiment(const std::string& path, const StudySchemas& studies,
                           plugin::Registry& registry = plugin::Registry::global());

}  // namespace romopt::experiment
