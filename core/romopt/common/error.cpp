#include "romopt/common/error.h"

namespace romopt {
namespace {
std::string join(const std::vector<Issue>& issues) {
  std::string s;
  for (size_t i = 0; i < issues.size(); ++i) {
    if (i) s += "\n";
    s += issues[i].str();
  }
  return s;
}
}  // namespace

InputError::InputError(std::string message)
    : std::runtime_error(message), issues_{{"", std::move(message)}} {}
InputError::InputError(std::vector<Issue> issues)
    : std::runtime_error(join(issues)), issues_(std::move(issues)) {}
InputError::InputError(std::string where, std::string what)
    : InputError(std::vector<Issue>{{std::move(where), std::move(what)}}) {}

}  // namespace romopt
