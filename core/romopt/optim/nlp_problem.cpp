#include "romopt/optim/nlp_problem.h"

#include <cmath>
#include <algorithm>
#include <cstdint>
#include <utility>

namespace romopt::optim {

NlpBounds::NlpBounds(const NlpProblem& p)
    : x_lb(Eigen::VectorXd::Zero(p.num_variables())),
      x_ub(Eigen::VectorXd::Zero(p.num_variables())),
      g_lb(Eigen::VectorXd::Zero(p.num_constraints())),
      g_ub(Eigen::VectorXd::Zero(p.num_constraints())) {
  p.bounds(x_lb, x_ub, g_lb, g_ub);
}

namespace {
void check_pattern(const SparsityPattern& s, int rows, int cols, bool lower, const char* what,
                   std::vector<std::string>& out) {
  if (s.rows.size() != s.cols.size()) {
    out.push_back(std::string(what) + " pattern: rows and cols differ in length");
    return;
  }
  // Solvers check every problem they are given, warm re-solves of a real-time planner included:
  // the message is built only for a bad entry, and duplicates are found by one sort.
  auto at = [&](std::size_t k) {
    return std::string(what) + " entry " + std::to_string(k) + " (" + std::to_string(s.rows[k]) + ", " +
           std::to_string(s.cols[k]) + ")";
  };
  std::vector<std::pair<std::int64_t, std::size_t>> keys;
  keys.reserve(s.rows.size());
  for (std::size_t k = 0; k < s.rows.size(); ++k) {
    const int r = s.rows[k], c = s.cols[k];
    if (r < 0 || r >= rows || c < 0 || c >= cols) {
      out.push_back(at(k) + " out of range " + std::to_string(rows) + "x" + std::to_string(cols));
    } else if (lower && c > r) {
      out.push_back(at(k) + " is above the diagonal (declare the lower triangle)");
    } else {
      keys.emplace_back(static_cast<std::int64_t>(r) * cols + c, k);
    }
  }
  std::sort(keys.begin(), keys.end());
  std::vector<std::size_t> duplicates;
  for (std::size_t i = 1; i < keys.size(); ++i)
    if (keys[i].first == keys[i - 1].first) duplicates.push_back(keys[i].second);
  std::sort(duplicates.begin(), duplicates.end());  // reported in entry order, as they are declared
  for (std::size_t k : duplicates) out.push_back(at(k) + " is a duplicate");
}
void check_bounds(const Eigen::VectorXd& lb, const Eigen::VectorXd& ub, const char* what,
                  std::vector<std::string>& out) {
  for (int i = 0; i < lb.size(); ++i) {
    if (std::isnan(lb[i]) || std::isnan(ub[i])) {
      out.push_back(std::string(what) + " bound " + std::to_string(i) + " is NaN");
    } else if (lb[i] > ub[i]) {
      out.push_back(std::string(what) + " bound " + std::to_string(i) + ": lower " +
                    std::to_string(lb[i]) + " > upper " + std::to_string(ub[i]));
    }
  }
}
}  // namespace

std::vector<std::string> check_problem(const NlpProblem& p) {
  std::vector<std::string> out;
  const int n = p.num_variables(), m = p.num_constraints();
  if (n <= 0) out.push_back("no variables (n = " + std::to_string(n) + ")");
  if (m < 0) out.push_back("negative number of constraints");
  if (!out.empty()) return out;
  NlpBounds b(p);
  check_bounds(b.x_lb, b.x_ub, "variable", out);
  check_bounds(b.g_lb, b.g_ub, "constraint", out);
  check_pattern(p.jacobian_structure(), m, n, false, "Jacobian", out);
  if (p.has_hessian()) check_pattern(p.hessian_structure(), n, n, true, "Hessian", out);
  return out;
}

}  // namespace romopt::optim
