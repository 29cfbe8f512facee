#include "romopt/plugin/options.h"

#include <cmath>
#include <set>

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
}  // namespace

std::string check_type(OptionType type, const nlohmann::json& v) {
  bool ok = false;
  switch (type) {
    case OptionType::kBool: ok = v.is_boolean(); break;
    case OptionType::kInt:
      ok = v.is_number_integer() ||
           (v.is_number_float() && std::isfinite(v.get<double>()) &&
            v.get<double>() == std::floor(v.get<double>()));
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
