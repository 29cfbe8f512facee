#include "romopt/plugin/library.h"

#include <dlfcn.h>

#include "romopt/common/error.h"

namespace romopt::plugin {

std::shared_ptr<Library> Library::open(const std::string& path) {
  dlerror();
  void* handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!handle) {
    const char* e = dlerror();
    throw InputError(path, std::string("cannot load plugin library: ") + (e ? e : "unknown error") +
                               " (is it built for this machine, and are its dependencies installed?)");
  }
  dlerror();
  void* sym = dlsym(handle, ROMOPT_PLUGIN_ENTRY_SYMBOL);
  if (!sym) {
    dlclose(handle);
    throw InputError(path, std::string("no entry symbol '") + ROMOPT_PLUGIN_ENTRY_SYMBOL +
                               "': is it a romopt plugin? A plugin defines it with ROMOPT_PLUGIN(...) "
                               "from romopt/plugin/abi.h");
  }
  auto entry = reinterpret_cast<romopt_plugin_entry_fn>(sym);
  const romopt_plugin_info* info = entry();
  if (!info) {
    dlclose(handle);
    throw InputError(path, "the entry symbol returned no plugin information");
  }
  if (info->api_version != ROMOPT_PLUGIN_API_VERSION) {
    const auto got = info->api_version;
    dlclose(handle);
    throw InputError(path, "plugin API version mismatch: got " + std::to_string(got) +
                               ", expected " + std::to_string(ROMOPT_PLUGIN_API_VERSION) +
                               "; rebuild the plugin against this romopt");
  }
  if (info->struct_size != sizeof(romopt_plugin_info) || !info->name || !info->kind ||
      !info->version || !info->register_factories) {
    dlclose(handle);
    throw InputError(path, "malformed plugin information (struct size " +
                               std::to_string(info->struct_size) + ", expected " +
                               std::to_string(sizeof(romopt_plugin_info)) +
                               "); rebuild the plugin against this romopt");
  }
  return std::shared_ptr<Library>(new Library(path, handle, info));
}

Library::~Library() {
  if (handle_) dlclose(handle_);
}

}  // namespace romopt::plugin
