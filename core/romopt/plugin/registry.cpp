#include "romopt/plugin/registry.h"

#include <dlfcn.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <sstream>

#include "romopt/common/error.h"

namespace fs = std::filesystem;

namespace romopt::plugin {

const std::vector<std::string>& known_kinds() {
  static const std::vector<std::string> kinds = [] {
    std::vector<std::string> k;
    for (const auto& i : kInterfaces) k.emplace_back(i.kind);
    return k;
  }();
  return kinds;
}

class Registry::HostRegistrar : public Registrar {
 public:
  std::vector<FactoryRecord> records;

 protected:
  void add_record(FactoryRecord rec) override { records.push_back(std::move(rec)); }
};

namespace {
std::string core_library_dir() {
  Dl_info info{};
  if (dladdr(reinterpret_cast<void*>(&known_kinds), &info) && info.dli_fname) {
    std::error_code ec;
    fs::path p = fs::canonical(info.dli_fname, ec);
    if (!ec) return p.parent_path().string();
  }
  return "";
}

bool is_plugin_file(const fs::path& p) {
  const std::string f = p.filename().string();
  return f.rfind("romopt_", 0) == 0 && p.extension() == ".so";
}

std::string canonical_or_same(const std::string& path) {
  std::error_code ec;
  fs::path p = fs::canonical(path, ec);
  return ec ? path : p.string();
}
}  // namespace

std::vector<std::string> Registry::default_search_path() {
  std::vector<std::string> out;
  auto add = [&](const std::string& d) {
    std::error_code ec;
    if (d.empty() || !fs::is_directory(d, ec)) return;
    std::string c = canonical_or_same(d);
    if (std::find(out.begin(), out.end(), c) == out.end()) out.push_back(c);
  };
  // The folder beside the running core library: <build>/lib/romopt/plugins in the build tree,
  // <prefix>/lib/romopt/plugins once installed (so an install never sees the build tree's copies).
  const std::string here = core_library_dir();
  if (!here.empty() && fs::is_directory(here + "/romopt/plugins")) {
    add(here + "/romopt/plugins");
  } else {
#ifdef ROMOPT_BUILD_PLUGIN_DIR
    add(ROMOPT_BUILD_PLUGIN_DIR);
#endif
#ifdef ROMOPT_INSTALL_PLUGIN_DIR
    if (out.empty()) add(ROMOPT_INSTALL_PLUGIN_DIR);
#endif
  }
  if (const char* env = std::getenv("ROMOPT_PLUGIN_PATH")) {
    std::stringstream ss(env);
    std::string item;
    while (std::getline(ss, item, ':')) add(item);
  }
  return out;
}

Registry& Registry::global() {
  static Registry* registry = [] {
    // owned until the search path is loaded: a plugin refused there (an InputError) leaves
    // nothing behind, and the next call tries again
    std::unique_ptr<Registry> r(new Registry());
    r->load_search_path(default_search_path());
    return r.release();
  }();
  return *registry;
}

void Registry::load_search_path(const std::vector<std::string>& folders) {
  std::vector<Issue> issues;
  for (const auto& folder : folders) {
    std::error_code ec;
    std::vector<fs::path> files;
    for (const auto& e : fs::directory_iterator(folder, ec))
      if (e.is_regular_file() && is_plugin_file(e.path())) files.push_back(e.path());
    std::sort(files.begin(), files.end());
    for (const auto& f : files) {
      try {
        load_file(f.string());
      } catch (const InputError& e) {
        for (const auto& i : e.issues()) issues.push_back(i);
      }
    }
  }
  if (!issues.empty()) throw InputError(issues);
}

std::string Registry::load_file(const std::string& path) {
  const std::string canon = canonical_or_same(path);
  if (auto it = loaded_files_.find(canon); it != loaded_files_.end()) return it->second;
  std::error_code ec;
  if (!fs::exists(path, ec)) throw InputError(path, "plugin file not found");
  auto lib = Library::open(canon);
  const auto& info = lib->info();
  const std::string name = info.name, kind = info.kind;
  HostRegistrar registrar;
  try {
    info.register_factories(&registrar);
  } catch (const std::exception& e) {
    throw InputError(canon, "plugin '" + name + "' failed to register: " + e.what());
  }
  if (registrar.records.empty())
    throw InputError(canon, "plugin '" + name + "' registered no factory");
  if (std::none_of(registrar.records.begin(), registrar.records.end(),
                   [&](const FactoryRecord& r) { return r.kind == kind; })) {
    std::string registered;
    for (const auto& rec : registrar.records) registered += (registered.empty() ? "" : ", ") + rec.kind;
    throw InputError(canon, "plugin '" + name + "' declares kind " + kind +
                                " in ROMOPT_PLUGIN(...) but registers factories of kind " +
                                registered + " only; make the two agree");
  }
  for (const auto& rec : registrar.records) {
    auto key = std::make_pair(rec.kind, name);
    if (auto it = entries_.find(key); it != entries_.end())
      throw InputError(canon, "duplicate plugin name '" + name + "' of kind " + rec.kind +
                                  ": also provided by " + it->second.desc.file +
                                  "; remove one of the two files from the search path");
  }
  for (auto& rec : registrar.records) {
    Entry e;
    e.desc = {name, rec.kind, info.version, canon, rec.description, rec.options, rec.open_options};
    e.record = std::move(rec);
    e.library = lib;
    entries_.emplace(std::make_pair(e.desc.kind, name), std::move(e));
  }
  loaded_files_[canon] = name;
  return name;
}

std::vector<PluginDescriptor> Registry::list(const std::string& kind) const {
  std::vector<PluginDescriptor> out;
  for (const auto& [key, e] : entries_)
    if (kind.empty() || key.first == kind) out.push_back(e.desc);
  return out;
}

std::vector<std::string> Registry::names(const std::string& kind) const {
  std::vector<std::string> out;
  for (const auto& [key, e] : entries_)
    if (key.first == kind) out.push_back(key.second);
  return out;
}

bool Registry::has(const std::string& kind, const std::string& name) const {
  return entries_.count({kind, name}) > 0;
}

const PluginDescriptor& Registry::descriptor(const std::string& kind,
                                             const std::string& name_or_path) const {
  std::string name = name_or_path;
  if (auto f = loaded_files_.find(canonical_or_same(name_or_path)); f != loaded_files_.end())
    name = f->second;  // a plugin named by the path of its (already loaded) file
  auto it = entries_.find({kind, name});
  if (it == entries_.end()) throw InputError(unknown_message(kind, name));
  return it->second.desc;
}

std::string Registry::unknown_message(const std::string& kind, const std::string& name) const {
  std::string list;
  for (const auto& n : names(kind)) list += (list.empty() ? "" : ", ") + n;
  return "unknown " + kind + " plugin '" + name + "' (known: " + (list.empty() ? "none" : list) +
         "; plugin folders: " + [] {
           std::string s;
           for (const auto& d : default_search_path()) s += (s.empty() ? "" : ":") + d;
           return s.empty() ? std::string("none") : s;
         }() + ", extend with ROMOPT_PLUGIN_PATH)";
}

std::string Registry::resolve(const std::string& kind, const std::string& name_or_path,
                              const std::string& where) {
  std::string name = name_or_path;
  if (name_or_path.size() > 3 && name_or_path.substr(name_or_path.size() - 3) == ".so") {
    try {
      name = load_file(name_or_path);
    } catch (const InputError& e) {
      std::vector<Issue> issues;
      for (const auto& i : e.issues()) issues.push_back({where + "/plugin", i.str()});
      throw InputError(issues);
    }
    if (!has(kind, name)) {
      const std::string file = canonical_or_same(name_or_path);
      std::string provided;
      for (const auto& [key, e] : entries_)
        if (e.desc.file == file) provided += (provided.empty() ? "" : ", ") + key.first;
      throw InputError(where + "/plugin", name_or_path + ": plugin '" + name + "' provides " +
                                              provided + ", not the " + kind + " asked for here");
    }
  }
  if (!has(kind, name)) throw InputError(where + "/plugin", unknown_message(kind, name));
  return name;
}

nlohmann::json Registry::validate(const std::string& kind, const std::string& name_or_path,
                                  const nlohmann::json& options, const std::string& where,
                                  std::vector<Issue>& issues) {
  std::string name;
  try {
    name = resolve(kind, name_or_path, where);
  } catch (const InputError& e) {
    for (const auto& i : e.issues()) issues.push_back(i);
    return nlohmann::json();
  }
  const Entry& e = entries_.at({kind, name});
  const size_t before = issues.size();
  nlohmann::json filled = validate_options(e.record.options, options, where + "/options",
                                           e.record.open_options, issues);
  if (issues.size() == before && e.record.check_options) {
    std::vector<Issue> extra;
    try {
      e.record.check_options(filled, extra);
    } catch (const std::exception& ex) {
      extra.push_back({"", ex.what()});
    }
    for (auto& i : extra) issues.push_back({where + "/options" + i.where, i.what});
  }
  return filled;
}

std::pair<void*, Registry::Deleter> Registry::create_erased(const std::string& kind,
                                                             const std::string& name_or_path,
                                                             const nlohmann::json& options,
                                                             const std::string& where) {
  std::vector<Issue> issues;
  nlohmann::json filled = validate(kind, name_or_path, options, where, issues);
  if (!issues.empty()) throw InputError(issues);
  const std::string name = resolve(kind, name_or_path, where);
  const Entry& e = entries_.at({kind, name});
  void* obj = nullptr;
  try {
    obj = e.record.create(Options(filled));
  } catch (const std::exception& ex) {
    throw InputError(where.empty() ? e.desc.file : where,
                     kind + " plugin '" + name + "' (" + e.desc.file +
                         "): factory threw: " + ex.what());
  }
  if (!obj)
    throw InputError(e.desc.file, kind + " plugin '" + name + "': factory returned no object");
  auto lib = e.library;
  auto destroy = e.record.destroy;
  return {obj, [lib, destroy](void* p) { destroy(p); }};
}

}  // namespace romopt::plugin
