#include "romopt/plugin/library.h"

#include <dlfcn.h>

#include <filesystem>
#include <map>
#include <sstream>
#include <string_view>

#include "romopt/common/error.h"

namespace romopt::plugin {

const char* abi_tag() { return ROMOPT_PLUGIN_ABI_TAG; }

namespace {

std::map<std::string, std::string> tag_fields(const std::string& tag) {
  std::map<std::string, std::string> out;
  std::istringstream in(tag);
  std::string field;
  while (in >> field) {
    const auto eq = field.find('=');
    out[field.substr(0, eq)] = eq == std::string::npos ? "" : field.substr(eq + 1);
  }
  return out;
}

std::string join(const std::vector<std::string>& parts) {
  std::string s;
  for (const auto& p : parts) s += (s.empty() ? "" : "; ") + p;
  return s;
}

std::string abi_mismatch(const std::string& plugin_tag) {
  const std::string host_tag = abi_tag();
  if (plugin_tag == host_tag) return "";
  const auto got = tag_fields(plugin_tag), expected = tag_fields(host_tag);
  std::vector<std::string> diffs;
  for (const auto& [key, value] : expected) {
    auto it = got.find(key);
    const std::string g = it == got.end() ? "(none)" : it->second;
    if (g != value) diffs.push_back(key + ": got " + g + ", expected " + value);
  }
  for (const auto& [key, value] : got)
    if (!expected.count(key)) diffs.push_back(key + ": got " + value + ", expected (none)");
  return "ABI mismatch: " + join(diffs) +
         "; rebuild the plugin with this romopt's compiler, C++ standard library, nlohmann_json and "
         "Eigen (and Eigen's alignment settings) (plugin: '" +
         plugin_tag + "', romopt: '" + host_tag + "')";
}

std::string interface_mismatch(const romopt_plugin_interface* interfaces, std::uint32_t count) {
  std::vector<std::string> diffs;
  auto find = [&](std::string_view kind) -> const romopt_plugin_interface* {
    for (std::uint32_t i = 0; i < count; ++i)
      if (interfaces[i].kind && kind == interfaces[i].kind) return &interfaces[i];
    return nullptr;
  };
  for (const auto& host : kInterfaces) {
    const romopt_plugin_interface* p = find(host.kind);
    if (!p)
      diffs.push_back(std::string("kind ") + host.kind + ": got none, expected " +
                      std::to_string(host.version));
    else if (p->version != host.version)
      diffs.push_back(std::string("kind ") + host.kind + ": got " + std::to_string(p->version) +
                      ", expected " + std::to_string(host.version));
  }
  for (std::uint32_t i = 0; i < count; ++i)
    if (!interfaces[i].kind || interface_version(interfaces[i].kind) == 0)
      diffs.push_back(std::string("kind ") + (interfaces[i].kind ? interfaces[i].kind : "(null)") +
                      ": got " + std::to_string(interfaces[i].version) + ", expected none");
  if (diffs.empty()) return "";
  return "interface version mismatch: " + join(diffs) +
         "; rebuild the plugin against this romopt's headers";
}

}  // namespace

std::string plugin_file_name(const std::string& kind, const std::string& name) {
  return "romopt_" + kind + "_" + name + ".so";
}

std::shared_ptr<Library> Library::open(const std::string& path) {
  dlerror();
  void* handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!handle) {
    const char* e = dlerror();
    throw InputError(path, std::string("cannot load plugin library: ") + (e ? e : "unknown error") +
                               " (is it built for this machine, and are its dependencies installed?)");
  }
  // Closes the library unless it is accepted: every refusal below throws.
  std::unique_ptr<void, int (*)(void*)> guard(handle, &dlclose);
  dlerror();
  void* sym = dlsym(handle, ROMOPT_PLUGIN_ENTRY_SYMBOL);
  if (!sym)
    throw InputError(path, std::string("no entry symbol '") + ROMOPT_PLUGIN_ENTRY_SYMBOL +
                               "': is it a romopt plugin? A plugin defines it with "
                               "ROMOPT_PLUGIN(...) from romopt/plugin/abi.h");
  auto entry = reinterpret_cast<romopt_plugin_entry_fn>(sym);
  const romopt_plugin_info* info = entry();
  if (!info) throw InputError(path, "the entry symbol returned no plugin information");
  // api_version and struct_size lead the struct in every version, so they can be read first.
  if (info->api_version != ROMOPT_PLUGIN_API_VERSION)
    throw InputError(path, "plugin API version mismatch: got " + std::to_string(info->api_version) +
                               ", expected " + std::to_string(ROMOPT_PLUGIN_API_VERSION) +
                               "; rebuild the plugin against this romopt");
  if (info->struct_size != sizeof(romopt_plugin_info) || !info->abi_tag || !info->interfaces ||
      !info->name || !info->kind || !info->version || !info->register_factories)
    throw InputError(path, "malformed plugin information (struct size " +
                               std::to_string(info->struct_size) + ", expected " +
                               std::to_string(sizeof(romopt_plugin_info)) +
                               "); rebuild the plugin against this romopt");
  const std::string name = info->name, kind = info->kind;
  const std::string what = "plugin '" + name + "' of kind " + kind + ": ";
  if (const std::string e = abi_mismatch(info->abi_tag); !e.empty())
    throw InputError(path, what + e);
  if (const std::string e = interface_mismatch(info->interfaces, info->interface_count); !e.empty())
    throw InputError(path, what + e);
  if (interface_version(kind.c_str()) == 0) {
    std::string kinds;
    for (const auto& i : kInterfaces) kinds += (kinds.empty() ? "" : ", ") + std::string(i.kind);
    throw InputError(path, what + "unknown kind (one of: " + kinds + ")");
  }
  const std::string expected_file = plugin_file_name(kind, name);
  if (std::filesystem::path(path).filename() != expected_file)
    throw InputError(path, what + "the file name does not match the entry: expected " +
                               expected_file +
                               " (romopt_<kind>_<name>.so, as romopt_add_plugin names it); rename "
                               "the file or correct ROMOPT_PLUGIN(...)");
  guard.release();
  return std::shared_ptr<Library>(new Library(path, handle, info));
}

Library::~Library() {
  if (handle_) dlclose(handle_);
}

}  // namespace romopt::plugin
