#pragma once
// A loaded plugin library (dlopen handle). Shared: every object created from the library holds a
// reference, so the library stays mapped while any of its objects lives.
#include <memory>
#include <string>

#include "romopt/plugin/abi.h"

namespace romopt::plugin {

/// ROMOPT_PLUGIN_ABI_TAG as romopt_core was built: a plugin's must be the same.
const char* abi_tag();
/// The file name of plugin `name` of primary kind `kind`: `romopt_<kind>_<name>.so`.
std::string plugin_file_name(const std::string& kind, const std::string& name);

class Library {
 public:
  /// Opens `path` with RTLD_NOW | RTLD_LOCAL and resolves the entry symbol; throws InputError
  /// naming the file if it cannot be opened, lacks the symbol, was built for another API version,
  /// ABI tag or interface versions (each differing field or kind with the plugin's value and the
  /// expected one), declares an unknown kind, or its file name is not plugin_file_name() of its
  /// entry's kind and name. Nothing of the plugin runs but its entry function.
  static std::shared_ptr<Library> open(const std::string& path);
  ~Library();
  Library(const Library&) = delete;
  Library& operator=(const Library&) = delete;

  const std::string& path() const { return path_; }
  const romopt_plugin_info& info() const { return *info_; }

 private:
  Library(std::string path, void* handle, const romopt_plugin_info* info)
      : path_(std::move(path)), handle_(handle), info_(info) {}
  std::string path_;
  void* handle_;
  const romopt_plugin_info* info_;
};

}  // namespace romopt::plugin
