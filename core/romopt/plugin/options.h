#pragma once
// Declared plugin options and their validation.
//
// Every plugin factory declares its options (name, type, default, one-line help). The host
// validates an experiment's `options` object against the declaration before anything runs:
// unknown keys and ill-typed values are errors naming the JSON pointer. Defaults are filled in,
// so a factory always receives every declared option.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "romopt/common/error.h"

namespace romopt::plugin {

enum class OptionType { kBool, kInt, kNumber, kString, kArray, kObject, kAny };

const char* to_string(OptionType t);

struct OptionSpec {
  // A constructor rather than an aggregate, so `{"tol", OptionType::kNumber, 1e-8, "help"}`
  // compiles -Wextra clean without naming `choices`.
  OptionSpec(std::string name_, OptionType type_, nlohmann::json default_value_, std::string help_,
             std::vector<std::string> choices_ = {})
      : name(std::move(name_)), type(type_), default_value(std::move(default_value_)),
        help(std::move(help_)), choices(std::move(choices_)) {}
  std::string name;
  OptionType type = OptionType::kAny;
  nlohmann::json default_value;     ///< null: the option is required
  std::string help;                 ///< one line
  std::vector<std::string> choices; ///< for strings: the allowed values (empty: any)
};

using OptionSpecs = std::vector<OptionSpec>;

/// Options as a factory sees them: validated, defaults filled.
class Options {
 public:
  Options() : json_(nlohmann::json::object()) {}
  explicit Options(nlohmann::json j) : json_(std::move(j)) {}
  const nlohmann::json& json() const { return json_; }
  bool has(const std::string& key) const { return json_.contains(key); }
  template <class T>
  T get(const std::string& key) const {
    return json_.at(key).get<T>();
  }

 private:
  nlohmann::json json_;
};

/// Checks `value` against the declared type; returns "" when it matches, else a description such
/// as `expected a number, got "x"`.
std::string check_type(OptionType type, const nlohmann::json& value);

/// Validates `given` (a JSON object or null) against `specs`. Each problem is appended to
/// `issues` with `where_prefix` + "/" + key. When `open` is true, undeclared keys are kept
/// (the plugin checks them itself) instead of rejected. Returns the options with defaults filled.
nlohmann::json validate_options(const OptionSpecs& specs, const nlohmann::json& given,
                                const std::string& where_prefix, bool open,
                                std::vector<Issue>& issues);

}  // namespace romopt::plugin
