#pragma once
// Declared plugin options and their validation.
//
// Every plugin factory declares its options (name, type, default, one-line help). The host
// validates an experiment's `options` object against the declaration before anything runs:
// unknown keys and ill-typed values are errors naming the JSON pointer. Defaults are filled in,
// so a factory always receives every declared option.
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "romopt/common/error.h"

namespace romopt::plugin {

enum class OptionType { kBool, kInt, kNumber, kString, kArray, kObject, kAny };

const char* to_string(OptionType t);

class Range;
Range at_least(double v);  ///< [v, ...
Range above(double v);     ///< (v, ...
Range at_most(double v);   ///< ..., v]
Range below(double v);     ///< ..., v)

/// A numeric range: a lower and an upper bound, each optional, each inclusive or exclusive.
/// Built by at_least / above / at_most / below / within, chained:
/// `above(0).at_most(1)` is (0, 1]. A value outside it, or a non-finite one, is bad input.
/// Bounds must be finite: "no upper bound" is the absent bound, never +inf.
class Range {
 public:
  struct Bound {
    double value;
    bool inclusive;
  };
  Range at_least(double v) const { return with_lower(v, true); }
  Range above(double v) const { return with_lower(v, false); }
  Range at_most(double v) const { return with_upper(v, true); }
  Range below(double v) const { return with_upper(v, false); }
  /// Appended to the message of an out-of-range value, e.g. "0: one per core".
  Range note(std::string n) const {
    Range r = *this;
    r.note_ = std::move(n);
    return r;
  }
  const std::optional<Bound>& lower() const { return lower_; }
  const std::optional<Bound>& upper() const { return upper_; }
  const std::string& note() const { return note_; }
  bool empty() const { return !lower_ && !upper_; }
  /// Whether `x` is finite and within both bounds.
  bool contains(double x) const;
  /// e.g. "> 0", ">= 1", "within (0, 1]"
  std::string str() const;

 private:
  friend Range romopt::plugin::at_least(double);
  friend Range romopt::plugin::above(double);
  friend Range romopt::plugin::at_most(double);
  friend Range romopt::plugin::below(double);
  friend struct OptionSpec;
  // No default constructor at all (overload resolution ignores access): `{}` as a spec's fifth
  // argument then still means "no choices" rather than being ambiguous with "no range".
  struct Unbounded {};
  explicit Range(Unbounded) {}
  Range with_lower(double v, bool inclusive) const;
  Range with_upper(double v, bool inclusive) const;
  std::optional<Bound> lower_, upper_;
  std::string note_;
};

/// [lo, hi]
inline Range within(double lo, double hi) { return at_least(lo).at_most(hi); }

struct OptionSpec {
  // A constructor rather than an aggregate, so `{"tol", OptionType::kNumber, 1e-8, "help"}`
  // compiles -Wextra clean without naming `choices`.
  OptionSpec(std::string name_, OptionType type_, nlohmann::json default_value_, std::string help_,
             std::vector<std::string> choices_ = {})
      : name(std::move(name_)), type(type_), default_value(std::move(default_value_)),
        help(std::move(help_)), choices(std::move(choices_)), range(Range::Unbounded{}) {}
  /// A numeric option (kInt, kNumber, or kArray of numbers, checked element by element) with a
  /// declared range: `{"tol", OptionType::kNumber, 1e-8, "help", above(0)}`. A default outside
  /// the range, or a range on another type, is a bug in the declaration: std::logic_error.
  OptionSpec(std::string name_, OptionType type_, nlohmann::json default_value_, std::string help_,
             Range range_);
  std::string name;
  OptionType type = OptionType::kAny;
  nlohmann::json default_value;     ///< null: the option is required
  std::string help;                 ///< one line
  std::vector<std::string> choices; ///< for strings: the allowed values (empty: any)
  Range range;                      ///< for numbers: the allowed values (empty: any)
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

/// Checks a number against a range; returns "" when it is finite and within, else a description
/// such as `must be > 0, got -1`.
std::string check_range(const Range& range, const nlohmann::json& value);

/// Validates `given` (a JSON object or null) against `specs`. Each problem is appended to
/// `issues` with `where_prefix` + "/" + key. When `open` is true, undeclared keys are kept
/// (the plugin checks them itself) instead of rejected. Returns the options with defaults filled.
nlohmann::json validate_options(const OptionSpecs& specs, const nlohmann::json& given,
                                const std::string& where_prefix, bool open,
                                std::vector<Issue>& issues);

}  // namespace romopt::plugin
