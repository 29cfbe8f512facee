#include "romopt/sim/gait_analysis.h"

#include <algorithm>
#include <cmath>

namespace romopt::sim {

std::vector<Footstep> FootstepDetector::add(const GaitSample& s) {
  const size_t nf = s.foot_contact.size();
  if (!started_) {
    started_ = true;
    lift_.assign(nf, -1.0);
    for (size_t f = 0; f < nf; ++f)
      if (!s.foot_contact[f]) lift_[f] = s.t;
  }
  std::vector<Footstep> steps;
  for (size_t f = 0; f < nf; ++f) {
    if (!s.foot_contact[f]) {
      if (lift_[f] < 0) lift_[f] = s.t;
    } else if (lift_[f] >= 0) {
      if (s.t - lift_[f] >= min_flight_)
        steps.push_back({s.t, static_cast<int>(f), s.foot_position[f], s.pelvis_height, s.pelvis_yaw});
      lift_[f] = -1.0;
    }
  }
  return steps;
}

std::vector<Footstep> detect_footsteps(const std::vector<GaitSample>& samples, double min_flight) {
  FootstepDetector d(min_flight);
  std::vector<Footstep> steps;
  for (const auto& s : samples)
    for (auto& f : d.add(s)) steps.push_back(std::move(f));
  return steps;
}

namespace {
double wrap(double a) { return std::atan2(std::sin(a), std::cos(a)); }
}  // namespace

std::optional<PeriodicWindow> find_periodic_window(const std::vector<Footstep>& steps, const GaitCriteria& c) {
  const int n = static_cast<int>(steps.size());
  if (c.window < 2) return std::nullopt;
  for (int first = n - c.window; first >= 0; --first) {
    const int last = first + c.window - 1;
    bool alternating = true;
    std::vector<double> fwd, lat, height, dyaw;
    for (int i = first; i <= last; ++i) {
      height.push_back(steps[i].pelvis_height);
      if (i == first) continue;
      const auto& a = steps[i - 1];
      const auto& b = steps[i];
      if (a.foot == b.foot) alternating = false;
      const Eigen::Vector3d d = b.position - a.position;
      const double ca = std::cos(a.pelvis_yaw), sa = std::sin(a.pelvis_yaw);
      fwd.push_back(ca * d.x() + sa * d.y());
      lat.push_back(std::abs(-sa * d.x() + ca * d.y()));
      dyaw.push_back(wrap(b.pelvis_yaw - a.pelvis_yaw));
    }
    if (!alternating) continue;
    auto spread_all = [](const std::vector<double>& x) {
      const auto [lo, hi] = std::minmax_element(x.begin(), x.end());
      return *hi - *lo;
    };
    // steps of the same parity (left-to-right, right-to-left) are compared with each other: in a
    // turn the outer foot's steps are longer than the inner foot's by design
    auto spread = [&](const std::vector<double>& x) {
      double r = 0;
      for (size_t p = 0; p < 2; ++p) {
        std::vector<double> y;
        for (size_t i = p; i < x.size(); i += 2) y.push_back(x[i]);
        if (!y.empty()) r = std::max(r, spread_all(y));
      }
      return r;
    };
    if (spread(fwd) < c.stride_length && spread(lat) < c.side_step && spread_all(height) < c.pelvis_height &&
        spread(dyaw) < c.pelvis_yaw) {
      PeriodicWindow w;
      w.first = first;
      w.last = last;
      w.t_begin = steps[first].t;
      w.t_end = steps[last].t;
      for (double x : fwd) w.stride_length += x / fwd.size();
      for (double x : lat) w.side_step += x / lat.size();
      return w;
    }
  }
  return std::nullopt;
}

std::optional<WindowSpeed> window_speed(const std::vector<double>& t, const std::vector<Eigen::Vector3d>& position,
                                        const std::vector<double>& yaw, double window) {
  if (t.size() < 2) return std::nullopt;
  const double t1 = t.back(), t0 = std::max(t.front(), t1 - window);
  size_t i0 = 0;
  while (i0 + 1 < t.size() && t[i0] < t0) ++i0;
  const double dt = t.back() - t[i0];
  if (!(dt > 0)) return std::nullopt;
  double fwd = 0, lat = 0, dyaw = 0;
  for (size_t i = i0 + 1; i < t.size(); ++i) {
    const Eigen::Vector3d d = position[i] - position[i - 1];
    const double dy = std::remainder(yaw[i] - yaw[i - 1], 2.0 * M_PI);
    const double y = yaw[i - 1] + 0.5 * dy;  // the heading in the middle of the step
    fwd += std::cos(y) * d.x() + std::sin(y) * d.y();
    lat += -std::sin(y) * d.x() + std::cos(y) * d.y();
    dyaw += dy;
  }
  WindowSpeed w;
  w.window_s = dt;
  w.forward_velocity = fwd / dt;
  w.lateral_velocity = lat / dt;
  w.turning_rate = dyaw / dt;
  return w;
}

}  // namespace romopt::sim
