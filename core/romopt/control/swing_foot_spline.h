#pragma once
// The swing foot's path: the clamped cubic spline the closed-loop controller tracks and the
// trajectory optimization may be constrained to (paper §VIII-B). One implementation for both.
//
// Through (0, p0), (T/2, (p0 + p1)/2 + h n), (T, p1), zero velocity at t = 0 and t = T, C² at
// T/2 (two cubic Hermite pieces; the C² condition gives the mid-point velocity 3(p1 − p0)/(2T)).
// It is linear in (p0, p1, h):  p(t) = a(t) p0 + b(t) p1 + c(t) h n, with a + b = 1, so the
// weights a, b, c and their time derivatives give exact Jacobians with respect to the end points.
// On [0, T] the formulas hold up to the ends (one-sided second derivatives at 0 and T); outside
// [0, T] the spline holds its end point (value p0 before 0, p1 after T, derivatives 0).
#include <Eigen/Core>

namespace romopt::control {

/// p(t) = a p0 + b p1 + c h n for one of value, first or second time derivative.
struct SplineWeights {
  double a = 0, b = 0, c = 0;
};

/// Weights of the value and its first and second time derivatives at time t of a spline of
/// duration T (> 0).
struct SwingFootSplineWeights {
  SplineWeights p, v, a;
};
SwingFootSplineWeights swing_foot_spline_weights(double t, double duration);

class SwingFootSpline {
 public:
  /// start p0, end p1, ground normal n (normalized here; must be nonzero), apex height h above
  /// the start–end midpoint along n, duration T > 0. Throws InputError otherwise.
  SwingFootSpline(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1, const Eigen::Vector3d& normal, double height,
                  double duration);

  Eigen::Vector3d position(double t) const;
  Eigen::Vector3d velocity(double t) const;
  Eigen::Vector3d acceleration(double t) const;

  const Eigen::Vector3d& start() const { return p0_; }
  const Eigen::Vector3d& end() const { return p1_; }
  const Eigen::Vector3d& normal() const { return n_; }
  double height() const { return h_; }
  double duration() const { return T_; }

 private:
  Eigen::Vector3d combine(const SplineWeights& w) const { return w.a * p0_ + w.b * p1_ + (w.c * h_) * n_; }
  Eigen::Vector3d p0_, p1_, n_;
  double h_, T_;
};

}  // namespace romopt::control
