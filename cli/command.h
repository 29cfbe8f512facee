#pragma once
// Subcommands of the `romopt` CLI. Each lives in its own cmd_<name>.cpp and registers itself:
//   static int run_foo(const romopt::cli::Args& a);
//   ROMOPT_CLI_COMMAND("foo", "one-line summary", "usage text...", run_foo)
// Return an exit code (romopt::ExitCode); throw romopt::InputError for bad input (exit 2).
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace romopt::cli {

/// Parsed arguments after the subcommand: flags (--name value / --name) and positionals.
class Args {
 public:
  /// `value_flags` take a value; `bool_flags` do not. Anything else starting with "--" is an
  /// error naming the flag.
  Args(int argc, char** argv, const std::vector<std::string>& value_flags,
       const std::vector<std::string>& bool_flags);
  bool flag(const std::string& name) const { return bools_.count(name) > 0; }
  std::optional<std::string> value(const std::string& name) const;
  const std::vector<std::string>& positional() const { return positional_; }
  /// The i-th positional or an InputError naming `what`.
  const std::string& require(std::size_t i, const std::string& what) const;

 private:
  std::map<std::string, std::string> values_;
  std::map<std::string, bool> bools_;
  std::vector<std::string> positional_;
};

struct Command {
  std::string name;
  std::string summary;
  std::string usage;
  int (*run)(int argc, char** argv);
};

std::vector<Command>& commands();

struct CommandRegistration {
  explicit CommandRegistration(Command c) { commands().push_back(std::move(c)); }
};

}  // namespace romopt::cli

#define ROMOPT_CLI_COMMAND(NAME, SUMMARY, USAGE, FN) \
  static ::romopt::cli::CommandRegistration romopt_cli_registration_##FN({NAME, SUMMARY, USAGE, FN});
