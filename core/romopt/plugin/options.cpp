#include "romopt/plugin/options.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>
#include <set>
#include <stdexcept>

namespace romopt::plugin {

const char* to_string(OptionType t) {
  switch (t) {
    case OptionType::kBool: return "bool";
    case OptionType::kInt: return "int";
    case OptionType::kNumber: return "number";
    case OptionType::kString: return "string";
    case OptionType::kArray: return "array";
    case OptionType::kObject: return "object";
    case OptionType::kAny: return "any";
  }
  return "?";
}

namespace {
const char* article(OptionType t) {
  switch (t) {
    case OptionType::kBool: return "a boolean";
    case OptionType::kInt: return "an integer";
    case OptionType::kNumber: return "a number";
    case OptionType::kString: return "a string";
    case OptionType::kArray: return "an array";
    case OptionType::kObject: return "an object";
    case OptionType::kAny: return "a value";
  }
  return "?";
}

// A bound as a reader expects it: 0, 1, 0.05, 1e-12, not 0.000000 or 1.000000e+00.
std::string format_number(double x) {
  if (std::isnan(x)) return "NaN";
  if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
  if (x == std::floor(x) && std::abs(x) < 1e15) return std::to_string(static_cast<long long>(x));
  char buf[64];
  auto res = std::to_chars(buf, buf + sizeof buf, x, std::chars_format::fixed);
  const std::string fixed(buf, res.ptr);
  res = std::to_chars(buf, buf + sizeof buf, x, std::chars_format::scientific);
  std::string sci(buf, res.ptr);  // 1e-04: drop the exponent's sign if "+" and its leading zeros
  const size_t e = sci.find('e');
  std::string mantissa = sci.substr(0, e), exponent = sci.substr(e + 1);
  const bool negative = exponent[0] == '-';
  exponent = exponent.substr(exponent[0] == '-' || exponent[0] == '+' ? 1 : 0);
  exponent = exponent.substr(std::min(exponent.find_first_not_of('0'), exponent.size() - 1));
  sci = mantissa + "e" + (negative ? "-" : "") + exponent;
  return sci.size() < fixed.size() ? sci : fixed;
}

// A value as the user wrote it; JSON has no spelling for NaN or infinity.
std::string format_value(const nlohmann::json& v) {
  if (v.is_number_float() && !std::isfinite(v.get<double>())) return format_number(v.get<double>());
  return v.dump();
}

// Integers beyond 64 bits (and integral floats such as 1e300) would wrap or be undefined when
// read as the int they declare to be.
bool fits_int64(const nlohmann::json& v) {
  if (v.is_number_unsigned()) return v.get<unsigned long long>() <=
                                     static_cast<unsigned long long>(std::numeric_limits<long long>::max());
  if (v.is_number_integer()) return true;
  const double x = v.get<double>();
  return x >= -9223372036854775808.0 && x < 9223372036854775808.0;
}
}  // namespace

namespace {
void require_nonempty(const Range& r) {
  const auto& lo = r.lower();
  const auto& hi = r.upper();
  if (lo && hi && !(lo->value < hi->value || (lo->value == hi->value && lo->inclusive && hi->inclusive)))
    throw std::logic_error("option range: empty (" + r.str() + ")");
}
}  // namespace

Range Range::with_lower(double v, bool inclusive) const {
  if (!std::isfinite(v)) throw std::logic_error("option range: a lower bound must be finite");
  Range r = *this;
  r.lower_ = Bound{v, inclusive};
  require_nonempty(r);
  return r;
}

Range Range::with_upper(double v, bool inclusive) const {
  if (!std::isfinite(v)) throw std::logic_error("option range: an upper bound must be finite");
  Range r = *this;
  r.upper_ = Bound{v, inclusive};
  require_nonempty(r);
  return r;
}

bool Range::contains(double x) const {
  if (!std::isfinite(x)) return false;
  if (lower_ && !(lower_->inclusive ? x >= lower_->value : x > lower_->value)) return false;
  if (upper_ && !(upper_->inclusive ? x <= upper_->value : x < upper_->value)) return false;
  return true;
}

std::string Range::str() const {
  if (lower_ && upper_)
    return std::string("within ") + (lower_->inclusive ? "[" : "(") + format_number(lower_->value) + ", " +
           format_number(upper_->value) + (upper_->inclusive ? "]" : ")");
  if (lower_) return (lower_->inclusive ? ">= " : "> ") + format_number(lower_->value);
  if (upper_) return (upper_->inclusive ? "<= " : "< ") + format_number(upper_->value);
  return "any number";
}

Range at_least(double v) { return Range(Range::Unbounded{}).at_least(v); }
Range above(double v) { return Range(Range::Unbounded{}).above(v); }
Range at_most(double v) { return Range(Range::Unbounded{}).at_most(v); }
Range below(double v) { return Range(Range::Unbounded{}).below(v); }

std::string check_range(const Range& range, const nlohmann::json& v) {
  if (!v.is_number()) return "expected a number, got " + v.dump();
  if (range.empty()) return "";
  const double x = v.get<double>();
  if (range.contains(x)) return "";
  std::string msg = std::isfinite(x) ? "must be " + range.str() : "must be finite and " + range.str();
  msg += ", got " + format_value(v);
  if (!range.note().empty()) msg += " (" + range.note() + ")";
  return msg;
}

namespace {
// The range problems of a value already of the declared type, each with its pointer.
void check_range_at(const OptionSpec& s, const nlohmann::json& v, const std::string& at,
                    std::vector<Issue>& issues) {
  if (s.range.empty()) return;
  if (s.type == OptionType::kArray) {
    for (size_t i = 0; i < v.size(); ++i) {
      std::string err = check_range(s.range, v[i]);
      if (!err.empty()) issues.push_back({at + "/" + std::to_string(i), err});
    }
    return;
  }
  std::string err = check_range(s.range, v);
  if (!err.empty()) issues.push_back({at, err});
}
}  // namespace

OptionSpec::OptionSpec(std::string name_, OptionType type_, nlohmann::json default_value_,
                       std::string help_, Range range_)
    : name(std::move(name_)), type(type_), default_value(std::move(default_value_)),
      help(std::move(help_)), range(std::move(range_)) {
  if (type != OptionType::kInt && type != OptionType::kNumber && type != OptionType::kArray)
    throw std::logic_error("option " + name + ": a range is declared on a " + to_string(type) +
                           " option (only int, number and array of numbers take one)");
  if (default_value.is_null()) return;
  std::string err = check_type(type, default_value);
  std::vector<Issue> issues;
  if (err.empty()) check_range_at(*this, default_value, "", issues);
  if (!issues.empty()) err = issues.front().str();
  if (!err.empty())
    throw std::logic_error("option " + name + ": the declared default is invalid: " + err);
}

std::string check_type(OptionType type, const nlohmann::json& v) {
  bool ok = false;
  switch (type) {
    case OptionType::kBool: ok = v.is_boolean(); break;
    case OptionType::kInt:
      ok = v.is_number_integer() ||
           (v.is_number_float() && std::isfinite(v.get<double>()) &&
            v.get<double>() == std::floor(v.get<double>()));
      if (ok && !fits_int64(v)) return "expected a 64-bit integer, got " + v.dump();
      break;
    case OptionType::kNumber: ok = v.is_number(); break;
    case OptionType::kString: ok = v.is_string(); break;
    case OptionType::kArray: ok = v.is_array(); break;
    case OptionType::kObject: ok = v.is_object(); break;
    case OptionType::kAny: ok = true; break;
  }
  if (ok) return "";
  return std::string("expected ") + article(type) + ", got " + v.dump();
}

nlohmann::json validate_options(const OptionSpecs& specs, const nlohmann::json& given,
                                const std::string& where, bool open,
                                std::vector<Issue>& issues) {
  nlohmann::json out = nlohmann::json::object();
  if (!given.is_null() && !given.is_object()) {
    issues.push_back({where, "expected an object of options, got " + given.dump()});
    return out;
  }
  std::set<std::string> declared;
  for (const auto& s : specs) {
    declared.insert(s.name);
    const std::string at = where + "/" + s.name;
    if (given.is_object() && given.contains(s.name)) {
      const auto& v = given.at(s.name);
      std::string err = check_type(s.type, v);
      if (!err.empty()) {
        issues.push_back({at, err});
        continue;
      }
      if (s.type == OptionType::kString && !s.choices.empty()) {
        bool found = false;
        std::string list;
        for (const auto& c : s.choices) {
          found = found || v.get<std::string>() == c;
          list += (list.empty() ? "" : ", ") + c;
        }
        if (!found) {
          issues.push_back({at, "unknown value " + v.dump() + " (one of: " + list + ")"});
          continue;
        }
      }
      const size_t before = issues.size();
      check_range_at(s, v, at, issues);
      if (issues.size() != before) continue;
      out[s.name] = (s.type == OptionType::kInt && v.is_number_float())
                        ? nlohmann::json(static_cast<long long>(v.get<double>()))
                        : v;
    } else if (s.default_value.is_null()) {
      issues.push_back({at, std::string("required option missing (") + to_string(s.type) +
                                ": " + s.help + ")"});
    } else {
      out[s.name] = s.default_value;
    }
  }
  if (given.is_object()) {
    for (const auto& [key, value] : given.items()) {
      if (declared.count(key)) continue;
      if (open) {
        out[key] = value;
        continue;
      }
      std::string list;
      for (const auto& s : specs) list += (list.empty() ? "" : ", ") + s.name;
      issues.push_back({where + "/" + key,
                        "unknown option (known: " + (list.empty() ? "none" : list) + ")"});
    }
  }
  return out;
}

}  // namespace romopt::plugin
