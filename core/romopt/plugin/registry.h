#pragma once
// The host side of the plugin system: finds plugin libraries on the search path, loads them and
// creates objects by kind and name with validated options.
//
// Search path, in order: the build tree's plugin folder, the install prefix's plugin folder,
// then each entry of ROMOPT_PLUGIN_PATH (colon-separated). Files named `romopt_*.so` are plugins.
// An experiment may also name a plugin by the path of its `.so` file.
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "romopt/plugin/library.h"
#include "romopt/plugin/registrar.h"

namespace romopt::plugin {

/// What `romopt plugins` lists about one factory.
struct PluginDescriptor {
  std::string name;
  std::string kind;
  std::string version;
  std::string file;
  std::string description;
  OptionSpecs options;
  bool open_options = false;
};

class Registry {
 public:
  /// An empty registry; call load_search_path() or load_file().
  Registry() = default;
  /// The process-wide registry with the default search path loaded on first use.
  static Registry& global();

  /// The default search path (see above), existing folders only.
  static std::vector<std::string> default_search_path();

  /// Loads every `romopt_*.so` in each folder. Errors of individual files are collected and
  /// thrown together as one InputError after all files were tried.
  void load_search_path(const std::vector<std::string>& folders);
  /// Loads one plugin file. Throws InputError naming the file on any problem.
  /// Returns the plugin's name. Loading the same file twice is a no-op.
  std::string load_file(const std::string& path);

  /// Descriptors of every factory, optionally of one kind, sorted by kind then name.
  std::vector<PluginDescriptor> list(const std::string& kind = "") const;
  /// Names known for a kind.
  std::vector<std::string> names(const std::string& kind) const;
  bool has(const std::string& kind, const std::string& name) const;
  /// By name, or by the path of an already loaded plugin file.
  const PluginDescriptor& descriptor(const std::string& kind, const std::string& name_or_path) const;

  /// Validates `options` for plugin `name_or_path` of `kind` and appends problems to `issues`,
  /// each located at `where` (e.g. "exp.json:/solver") + "/options/<key>" or "/plugin".
  /// A name ending in ".so" is loaded from that path first. Returns the filled options.
  nlohmann::json validate(const std::string& kind, const std::string& name_or_path,
                          const nlohmann::json& options, const std::string& where,
                          std::vector<Issue>& issues);

  /// Creates an object. Options are validated first (InputError on any problem). The returned
  /// pointer keeps the plugin library loaded and deletes the object with the plugin's code.
  /// Creates an object of any kind without naming its interface (for generic tools such as the
  /// `describe` study). The pointer keeps the library loaded and deletes with the plugin's code.
  std::shared_ptr<void> create_untyped(const std::string& kind, const std::string& name_or_path,
                                       const nlohmann::json& options = nlohmann::json::object(),
                                       const std::string& where = "") {
    auto [p, deleter] = create_erased(kind, name_or_path, options, where);
    return std::shared_ptr<void>(p, deleter);
  }

  template <class Interface>
  std::shared_ptr<Interface> create(const std::string& name_or_path,
                                    const nlohmann::json& options = nlohmann::json::object(),
                                    const std::string& where = "") {
    auto [p, deleter] = create_erased(Interface::kKind, name_or_path, options, where);
    auto* typed = static_cast<Interface*>(p);
    return std::shared_ptr<Interface>(typed, [deleter](Interface* q) { deleter(q); });
  }

 private:
  struct Entry {
    // Declared first so it is destroyed last: `record` holds std::functions whose code lives in
    // the library.
    std::shared_ptr<Library> library;
    PluginDescriptor desc;
    FactoryRecord record;
  };
  class HostRegistrar;
  using Deleter = std::function<void(void*)>;
  std::pair<void*, Deleter> create_erased(const std::string& kind, const std::string& name_or_path,
                                          const nlohmann::json& options, const std::string& where);
  std::string resolve(const std::string& kind, const std::string& name_or_path,
                      const std::string& where);
  std::string unknown_message(const std::string& kind, const std::string& name) const;

  std::map<std::pair<std::string, std::string>, Entry> entries_;  // (kind, name)
  std::map<std::string, std::string> loaded_files_;                // canonical path -> name
};

/// The kinds a plugin may provide.
const std::vector<std::string>& known_kinds();

}  // namespace romopt::plugin
