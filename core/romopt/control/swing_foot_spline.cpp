#include "romopt/control/swing_foot_spline.h"

#include <cmath>
#include <string>

#include "romopt/common/error.h"

namespace romopt::control {

namespace {

void check_duration(double T) {
  if (!(T > 0) || !std::isfinite(T)) {
    std::string m = "the duration must be a positive number, got ";
    m += std::to_string(T);
    throw InputError("swing_foot_spline", m);
  }
}

}  // namespace

// Two cubic Hermite pieces of length H = T/2 in s ∈ [0, 1]:
//   H00 = 2s³ − 3s² + 1, H10 = s³ − 2s² + s, H01 = −2s³ + 3s², H11 = s³ − s²
// (value, slope·H at the start; value, slope·H at the end). Mid-point value (p0 + p1)/2 + h n,
// mid-point slope·H = (3/4)(p1 − p0), end slopes 0:
//   first piece:  a = H00 + H01/2 − ¾H11,  b = H01/2 + ¾H11,       c = H01
//   second piece: a = H00/2 − ¾H10,        b = H00/2 + ¾H10 + H01, c = H00
SwingFootSplineWeights swing_foot_spline_weights(double t, double duration) {
  check_duration(duration);
  SwingFootSplineWeights w;
  if (t < 0) {
    w.p = {1, 0, 0};
    return w;
  }
  if (t > duration) {
    w.p = {0, 1, 0};
    return w;
  }
  const double H = 0.5 * duration;
  const bool first = t < H;
  const double s = first ? t / H : (t - H) / H;
  const double s2 = s * s, s3 = s2 * s;
  // basis values, d/ds, d²/ds²
  const double h00[3] = {2 * s3 - 3 * s2 + 1, 6 * s2 - 6 * s, 12 * s - 6};
  const double h10[3] = {s3 - 2 * s2 + s, 3 * s2 - 4 * s + 1, 6 * s - 4};
  const double h01[3] = {-2 * s3 + 3 * s2, -6 * s2 + 6 * s, -12 * s + 6};
  const double h11[3] = {s3 - s2, 3 * s2 - 2 * s, 6 * s - 2};
  const double scale[3] = {1.0, 1.0 / H, 1.0 / (H * H)};
  SplineWeights* out[3] = {&w.p, &w.v, &w.a};
  for (int d = 0; d < 3; ++d) {
    SplineWeights& o = *out[d];
    if (first) {
      o.a = h00[d] + 0.5 * h01[d] - 0.75 * h11[d];
      o.b = 0.5 * h01[d] + 0.75 * h11[d];
      o.c = h01[d];
    } else {
      o.a = 0.5 * h00[d] - 0.75 * h10[d];
      o.b = 0.5 * h00[d] + 0.75 * h10[d] + h01[d];
      o.c = h00[d];
    }
    o.a *= scale[d];
    o.b *= scale[d];
    o.c *= scale[d];
  }
  return w;
}

SwingFootSpline::SwingFootSpline(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1, const Eigen::Vector3d& normal,
                                 double height, double duration)
    : p0_(p0), p1_(p1), h_(height), T_(duration) {
  check_duration(duration);
  const double len = normal.norm();
  if (!(len > 0) || !std::isfinite(len)) throw InputError("swing_foot_spline", "the ground normal must be a nonzero vector");
  if (!std::isfinite(height)) throw InputError("swing_foot_spline", "the apex height must be finite");
  n_ = normal / len;
}

Eigen::Vector3d SwingFootSpline::position(double t) const { return combine(swing_foot_spline_weights(t, T_).p); }
Eigen::Vector3d SwingFootSpline::velocity(double t) const { return combine(swing_foot_spline_weights(t, T_).v); }
Eigen::Vector3d SwingFootSpline::acceleration(double t) const { return combine(swing_foot_spline_weights(t, T_).a); }

}  // namespace romopt::control
