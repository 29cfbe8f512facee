#include "romopt/control/walking_fsm.h"

#include <algorithm>
#include <cmath>

#include "romopt/common/error.h"

namespace romopt::control {

const char* to_string(Side s) { return s == Side::kLeft ? "left" : "right"; }

WalkingFsm::WalkingFsm(double stride_duration, Side first_stance, double t0)
    : T_(stride_duration), first_(first_stance), t0_(t0) {
  if (!std::isfinite(stride_duration) || stride_duration <= 0.0) {
    std::string m = "walking_fsm: stride_duration must be a finite number > 0 s, got ";
    m += std::to_string(stride_duration);
    throw InputError(m);
  }
  if (!std::isfinite(t0)) throw InputError("walking_fsm: t0 must be finite");
}

WalkingFsmState WalkingFsm::state(double t) const {
  WalkingFsmState s;
  const double u = std::isfinite(t) ? (t - t0_) / T_ : 0.0;
  const int k = u <= 0.0 ? 0 : static_cast<int>(std::floor(u + 1e-9));
  s.stride = k;
  s.stance = (k % 2 == 0) ? first_ : other(first_);
  s.stride_start = t0_ + k * T_;
  const double tin = std::isfinite(t) ? t - s.stride_start : 0.0;
  s.time_in_stride = std::clamp(tin, 0.0, T_);
  s.remaining = T_ - s.time_in_stride;
  if (s.remaining <= 0.0) s.remaining = T_;  // unreachable by construction; keeps (0, T]
  return s;
}

double WalkingFsm::next_touchdown(double t) const {
  const WalkingFsmState s = state(t);
  return s.stride_start + T_;
}

}  // namespace romopt::control
