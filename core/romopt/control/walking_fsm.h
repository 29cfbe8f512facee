#pragma once
// A time-based finite-state machine for walking (paper Fig. 9): strides of a fixed duration T
// alternate left and right support, starting at t0 with a given stance side. Stride k covers
// [t0 + k T, t0 + (k + 1) T); its stance is `first_stance` for even k, the other side for odd k.
// Times before t0 belong to stride 0. The planner (rom_planner.h) and the controller both ask it
// which foot is in stance and how long the current stride has run.
#include <string>

namespace romopt::control {

enum class Side { kLeft, kRight };
const char* to_string(Side s);
inline Side other(Side s) { return s == Side::kLeft ? Side::kRight : Side::kLeft; }

struct WalkingFsmState {
  int stride = 0;               ///< index k of the current stride
  Side stance = Side::kLeft;    ///< the support foot
  double stride_start = 0.0;    ///< t0 + k T
  double time_in_stride = 0.0;  ///< t − stride_start, in [0, T)
  double remaining = 0.0;       ///< T − time_in_stride, in (0, T]: time to the next touchdown
};

class WalkingFsm {
 public:
  /// Throws InputError unless stride_duration is finite and > 0 and t0 is finite.
  explicit WalkingFsm(double stride_duration = 0.4, Side first_stance = Side::kLeft, double t0 = 0.0);

  double stride_duration() const { return T_; }
  Side first_stance() const { return first_; }
  double t0() const { return t0_; }

  /// The state at time t. A time within 1e-9 T before a touchdown already counts as the next
  /// stride (so t accumulated from a fixed control period lands on the touchdown exactly). A
  /// non-finite t gives stride 0.
  WalkingFsmState state(double t) const;
  int stride(double t) const { return state(t).stride; }
  Side stance(double t) const { return state(t).stance; }
  double time_in_stride(double t) const { return state(t).time_in_stride; }
  /// Absolute time of the next touchdown after t.
  double next_touchdown(double t) const;

 private:
  double T_;
  Side first_;
  double t0_;
};

}  // namespace romopt::control
