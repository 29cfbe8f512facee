#pragma once
// Errors. Following Drake's split: a broken invariant is a bug (assert/abort); bad user input
// throws InputError with a message that says what was wrong, where (file, JSON pointer, plugin)
// and, where possible, how to fix it. The CLI maps InputError to exit code 2, any other failure
// of a study to exit code 1.
#include <stdexcept>
#include <string>
#include <vector>

namespace romopt {

/// One problem with the user's input. `where` is a location such as "exp.json:/solver/options/tol"
/// or a file path; `what` says what is wrong.
struct Issue {
  std::string where;
  std::string what;
  std::string str() const { return where.empty() ? what : where + ": " + what; }
};

/// Bad input: an experiment, option, file or plugin the user supplied. Carries every issue found.
class InputError : public std::runtime_error {
 public:
  explicit InputError(std::string message);
  explicit InputError(std::vector<Issue> issues);
  InputError(std::string where, std::string what);
  const std::vector<Issue>& issues() const { return issues_; }

 private:
  std::vector<Issue> issues_;
};

/// A study that ran on valid input but failed (a solver that did not converge where it must,
/// a model that produced NaN, ...). Exit code 1.
class StudyError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Exit codes of the `romopt` CLI.
enum ExitCode : int { kExitOk = 0, kExitStudyFailed = 1, kExitBadInput = 2 };

}  // namespace romopt
