// romopt: task-optimal reduced-order models of legged robots. Dispatches to the subcommands
// registered by the cmd_*.cpp files and maps errors to exit codes (0 ok, 1 study failed,
// 2 bad input).
#include <algorithm>
#include <cstring>
#include <iostream>

#include "command.h"
#include "romopt/common/error.h"

namespace romopt::cli {

std::vector<Command>& commands() {
  static std::vector<Command> c;
  return c;
}

Args::Args(int argc, char** argv, const std::vector<std::string>& value_flags,
           const std::vector<std::string>& bool_flags) {
  auto has = [](const std::vector<std::string>& v, const std::string& s) {
    return std::find(v.begin(), v.end(), s) != v.end();
  };
  for (int i = 0; i < argc; ++i) {
    std::string a = argv[i];
    if (a.rfind("--", 0) == 0 && a.size() > 2) {
      std::string name = a.substr(2), val;
      bool inline_value = false;
      if (auto eq = name.find('='); eq != std::string::npos) {
        val = name.substr(eq + 1);
        name = name.substr(0, eq);
        inline_value = true;
      }
      if (has(value_flags, name)) {
        if (!inline_value) {
          if (i + 1 >= argc) throw InputError("--" + name, "expects a value");
          val = argv[++i];
        }
        values_[name] = val;
      } else if (has(bool_flags, name) && !inline_value) {
        bools_[name] = true;
      } else {
        std::string known;
        for (const auto& f : value_flags) known += " --" + f + " VALUE";
        for (const auto& f : bool_flags) known += " --" + f;
        throw InputError("--" + name, "unknown option (known:" + (known.empty() ? " none" : known) + ")");
      }
    } else {
      positional_.push_back(a);
    }
  }
}

std::optional<std::string> Args::value(const std::string& name) const {
  auto it = values_.find(name);
  if (it == values_.end()) return std::nullopt;
  return it->second;
}

const std::string& Args::require(std::size_t i, const std::string& what) const {
  if (i >= positional_.size()) throw InputError("missing argument: " + what + " (see --help)");
  return positional_[i];
}

}  // namespace romopt::cli

namespace {
void print_help() {
  std::cout << "romopt " << ROMOPT_VERSION
            << " — task-optimal reduced-order models of legged robots\n\n"
               "usage: romopt <command> [options]   (romopt <command> --help for details)\n\n"
               "commands:\n";
  auto cmds = romopt::cli::commands();
  std::sort(cmds.begin(), cmds.end(), [](auto& a, auto& b) { return a.name < b.name; });
  for (const auto& c : cmds) {
    std::cout << "  " << c.name << std::string(c.name.size() < 16 ? 16 - c.name.size() : 1, ' ')
              << c.summary << "\n";
  }
  std::cout << "\nexit codes: 0 success, 1 the study failed, 2 bad input\n"
               "plugins are found in the toolkit's plugin folder and ROMOPT_PLUGIN_PATH (colon-separated)\n";
}
}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || !std::strcmp(argv[1], "--help") || !std::strcmp(argv[1], "-h") ||
      !std::strcmp(argv[1], "help")) {
    if (argc >= 3 && !std::strcmp(argv[1], "help")) {
      for (const auto& c : romopt::cli::commands())
        if (c.name == argv[2]) {
          std::cout << c.usage;
          return 0;
        }
    }
    print_help();
    return argc < 2 ? romopt::kExitBadInput : romopt::kExitOk;
  }
  if (!std::strcmp(argv[1], "--version")) {
    std::cout << "romopt " << ROMOPT_VERSION << "\n";
    return 0;
  }
  const std::string name = argv[1];
  for (const auto& c : romopt::cli::commands()) {
    if (c.name != name) continue;
    for (int i = 2; i < argc; ++i)
      if (!std::strcmp(argv[i], "--help") || !std::strcmp(argv[i], "-h")) {
        std::cout << c.usage;
        return 0;
      }
    try {
      return c.run(argc - 2, argv + 2);
    } catch (const romopt::InputError& e) {
      for (const auto& issue : e.issues()) std::cerr << "error: " << issue.str() << "\n";
      return romopt::kExitBadInput;
    } catch (const std::exception& e) {
      std::cerr << "error: " << e.what() << "\n";
      return romopt::kExitStudyFailed;
    }
  }
  std::cerr << "error: unknown command '" << name << "' (run romopt --help)\n";
  return romopt::kExitBadInput;
}
