#pragma once
// The outer step of Algorithm 1 (FACTS.md, METHOD.md): direction d_k = −ḡ_k + β d_{k−1}
// (momentum β, 0 = plain gradient descent), step θ ← θ + α d_k with α = h/‖d_k‖ when
// normalize and ‖d_k‖ > 1, else α = h. When the mean cost of an iteration is higher than the
// previous (accepted) iteration's, `on_rise` says what happens:
//   "shrink"     h ← shrink·h for the rest of the run (FACTS.md's wording): the sample mean rises
//                by chance about every other iteration, so h halves for good every few
//                iterations and θ stops moving (docs/modelopt.md, "Step rules");
//   "backtrack"  the iteration is rejected (its gradient unused) and θ goes back along the last
//                step, which is shortened by `shrink` (θ_prev + shrink·Δ); the next accepted
//                iteration steps with h again. At most `max_backtracks` rejections in a row, then
//                the iteration is accepted anyway. This is how the authors' code shrinks: the
//                shorter step is a redo of one iteration, not a smaller h from then on. The
//                default, with `window` 10.
//                With `window` k > 1 a rise is judged against the mean of the last k accepted
//                iterations' costs, not the last one's: each iteration draws new samples, and
//                their mean cost rises by chance about every other iteration.
//   {"h": 1e-3, "momentum": 0.8, "normalize": true, "shrink": 0.5}     the authors' rule
//   {"h": 1e-3, "momentum": 0, "normalize": false, "shrink": 1}         plain
#include <Eigen/Core>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace romopt::modelopt {

struct StepRule {
  double h = 1e-3;
  double momentum = 0.8;
  bool normalize = true;
  double shrink = 0.5;  ///< in (0, 1]; 1: never shrink
  std::string on_rise = "backtrack";  ///< "shrink" or "backtrack" (above)
  int max_backtracks = 3;          ///< "backtrack": rejections in a row before accepting anyway
  int window = 10;                 ///< "backtrack": the accepted costs a rise is judged against (above)

  /// Missing keys keep the defaults above; InputError naming `where` for bad values/keys.
  static StepRule from_json(const nlohmann::json& j, const std::string& where);
  nlohmann::json to_json() const;
};

/// What the rule remembers between iterations (checkpointed).
struct StepState {
  Eigen::VectorXd direction;  ///< d_{k−1} (empty before the first step)
  double h = -1;              ///< current h (< 0: not started, take the rule's)
  double last_cost = std::numeric_limits<double>::quiet_NaN();  ///< previous (accepted) mean cost
  Eigen::VectorXd last_delta;  ///< the last accepted step Δ ("backtrack": shortened on each rejection)
  int rejections = 0;          ///< "backtrack": rejections since the last accepted iteration
  std::vector<double> recent_costs;  ///< "backtrack": the last `window` accepted mean costs, oldest first
  nlohmann::json to_json() const;
  static StepState from_json(const nlohmann::json& j);
};

struct Step {
  Eigen::VectorXd delta;  ///< α d
  double alpha = 0;       ///< α
  double h = 0;           ///< h used
  bool shrunk = false;    ///< h was shrunk ("shrink") or the last step shortened ("backtrack")
  bool rejected = false;  ///< "backtrack": this iteration was rejected; delta moves θ back
};

/// The step for the mean gradient `g` at an iteration whose mean cost is `cost`; updates `state`.
/// θ ← θ + delta in every case (a rejection's delta is −(1 − shrink)·Δ).
Step take_step(const StepRule& rule, StepState& state, const Eigen::VectorXd& g, double cost);

}  // namespace romopt::modelopt
