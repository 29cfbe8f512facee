#include "romopt/modelopt/step_rule.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "romopt/common/error.h"

namespace romopt::modelopt {

StepRule StepRule::from_json(const nlohmann::json& j, const std::string& where) {
  StepRule r;
  if (j.is_null()) return r;
  if (!j.is_object())
    throw InputError(where, "must be an object {\"h\", \"momentum\", \"normalize\", \"shrink\", \"on_rise\", \"max_backtracks\", \"window\"}");
  std::vector<Issue> issues;
  for (auto it = j.begin(); it != j.end(); ++it) {
    const std::string at = where + "/" + it.key();
    const auto& v = it.value();
    if (it.key() == "normalize") {
      if (!v.is_boolean()) issues.push_back({at, "must be true or false"});
      else r.normalize = v.get<bool>();
      continue;
    }
    if (it.key() == "on_rise") {
      if (!v.is_string() || (v.get<std::string>() != "shrink" && v.get<std::string>() != "backtrack"))
        issues.push_back({at, "must be \"shrink\" (h shrinks for the rest of the run) or \"backtrack\" (the iteration is redone with a shorter step)"});
      else
        r.on_rise = v.get<std::string>();
      continue;
    }
    if (it.key() == "max_backtracks" || it.key() == "window") {
      if (!v.is_number_integer() || v.get<int>() < 1) issues.push_back({at, "must be an integer >= 1"});
      else (it.key() == "window" ? r.window : r.max_backtracks) = v.get<int>();
      continue;
    }
    if (it.key() != "h" && it.key() != "momentum" && it.key() != "shrink") {
      issues.push_back({at, "unknown (known: h, momentum, normalize, shrink, on_rise, max_backtracks, window)"});
      continue;
    }
    if (!v.is_number()) {
      issues.push_back({at, "must be a number"});
      continue;
    }
    const double x = v.get<double>();
    if (it.key() == "h") {
      if (!(x > 0)) issues.push_back({at, "must be > 0"});
      r.h = x;
    } else if (it.key() == "momentum") {
      if (!(x >= 0 && x < 1)) issues.push_back({at, "must be in [0, 1) (0: plain gradient descent)"});
      r.momentum = x;
    } else {
      if (!(x > 0 && x <= 1)) issues.push_back({at, "must be in (0, 1] (1: never shrink)"});
      r.shrink = x;
    }
  }
  if (!issues.empty()) throw InputError(issues);
  return r;
}

nlohmann::json StepRule::to_json() const {
  nlohmann::json j = {{"h", h}, {"momentum", momentum}, {"normalize", normalize}, {"shrink", shrink}, {"on_rise", on_rise}};
  if (on_rise == "backtrack") j["max_backtracks"] = max_backtracks, j["window"] = window;
  return j;
}

nlohmann::json StepState::to_json() const {
  return {{"direction", std::vector<double>(direction.data(), direction.data() + direction.size())},
          {"h", h},
          {"last_cost", std::isnan(last_cost) ? nlohmann::json(nullptr) : nlohmann::json(last_cost)},
          {"last_delta", std::vector<double>(last_delta.data(), last_delta.data() + last_delta.size())},
          {"rejections", rejections},
          {"recent_costs", recent_costs}};
}

StepState StepState::from_json(const nlohmann::json& j) {
  StepState s;
  const auto d = j.at("direction").get<std::vector<double>>();
  s.direction = Eigen::Map<const Eigen::VectorXd>(d.data(), static_cast<Eigen::Index>(d.size()));
  s.h = j.at("h").get<double>();
  s.last_cost = j.at("last_cost").is_null() ? std::numeric_limits<double>::quiet_NaN() : j.at("last_cost").get<double>();
  if (j.contains("last_delta")) {  // absent in checkpoints written before "backtrack" existed
    const auto l = j.at("last_delta").get<std::vector<double>>();
    s.last_delta = Eigen::Map<const Eigen::VectorXd>(l.data(), static_cast<Eigen::Index>(l.size()));
  }
  s.rejections = j.value("rejections", 0);
  if (j.contains("recent_costs")) s.recent_costs = j.at("recent_costs").get<std::vector<double>>();
  else if (!std::isnan(s.last_cost)) s.recent_costs = {s.last_cost};  // a checkpoint from before `window`
  return s;
}

Step take_step(const StepRule& rule, StepState& state, const Eigen::VectorXd& g, double cost) {
  Step s;
  if (state.h < 0) state.h = rule.h;
  // what a rise is judged against: the last accepted cost, or with a backtracking window the
  // mean of the last `window` of them
  double reference = state.last_cost;
  if (rule.on_rise == "backtrack" && rule.window > 1 && !state.recent_costs.empty()) {
    reference = 0;
    for (double c : state.recent_costs) reference += c;
    reference /= static_cast<double>(state.recent_costs.size());
  }
  const bool rose = !std::isnan(reference) && cost > reference && rule.shrink < 1;
  if (rule.on_rise == "backtrack") {
    if (rose && state.rejections < rule.max_backtracks && state.last_delta.size() == g.size()) {
      // reject: back from θ_prev + Δ to θ_prev + shrink·Δ; direction and last cost unchanged
      s.delta = -(1 - rule.shrink) * state.last_delta;
      state.last_delta *= rule.shrink;
      ++state.rejections;
      s.rejected = s.shrunk = true;
      s.h = state.h;
      s.alpha = 0;
      return s;
    }
    state.rejections = 0;
  } else if (rose) {
    state.h *= rule.shrink;
    s.shrunk = true;
  }
  state.last_cost = cost;
  state.recent_costs.push_back(cost);
  const std::size_t keep = static_cast<std::size_t>(std::max(rule.window, 1));
  if (state.recent_costs.size() > keep)
    state.recent_costs.erase(state.recent_costs.begin(), state.recent_costs.end() - static_cast<std::ptrdiff_t>(keep));
  Eigen::VectorXd d = -g;
  if (rule.momentum > 0 && state.direction.size() == g.size()) d += rule.momentum * state.direction;
  state.direction = d;
  const double n = d.norm();
  s.h = state.h;
  s.alpha = (rule.normalize && n > 1) ? state.h / n : state.h;
  s.delta = s.alpha * d;
  state.last_delta = s.delta;
  return s;
}

}  // namespace romopt::modelopt
