#pragma once
// A loaded plugin library (dlopen handle). Shared: every object created from the library holds a
// reference, so the library stays mapped while any of its objects lives.
#include <memory>
#include <string>

#include "romopt/plugin/abi.h"

namespace romopt::plugin {

class Library {
 public:
  /// Opens `path` with RTLD_NOW | RTLD_LOCAL and resolves the entry symbol; throws InputError
  /// naming the file if it cannot be opened, lacks the symbol, or was built for another API.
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
