#pragma once
// The widest values a walking task or command may ask for. They are no robot's limits (a task
// beyond a robot's reach is valid input whose solve fails): beyond them a number is a typo or a
// unit mistake, refused as bad input before a solver or controller sees it.
#include <cmath>
#include <numbers>
#include <sstream>
#include <string>

namespace romopt {

struct PhysicalRange {
  double lo, hi;
  bool lo_open, hi_open;
  const char* unit;

  bool contains(double x) const {
    return std::isfinite(x) && (lo_open ? x > lo : x >= lo) && (hi_open ? x < hi : x <= hi);
  }
  /// e.g. "must be within [-5, 5] m"
  std::string describe() const {
    std::ostringstream o;
    o << "must be within " << (lo_open ? "(" : "[") << lo << ", " << hi << (hi_open ? ")" : "]") << " " << unit;
    return o.str();
  }
};

namespace physical_range {
inline constexpr PhysicalRange kStrideLength{-5.0, 5.0, false, false, "m"};
inline constexpr PhysicalRange kPelvisHeight{0.0, 5.0, true, false, "m"};
inline constexpr PhysicalRange kGroundIncline{-1.2, 1.2, true, true, "rad"};
inline constexpr PhysicalRange kTurningRate{-2 * std::numbers::pi, 2 * std::numbers::pi, false, false, "rad/s"};
inline constexpr PhysicalRange kStrideDuration{0.0, 10.0, true, false, "s"};
inline constexpr PhysicalRange kSpeed{-10.0, 10.0, false, false, "m/s"};
}  // namespace physical_range

}  // namespace romopt
