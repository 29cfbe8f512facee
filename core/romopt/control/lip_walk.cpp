#include "romopt/control/lip_walk.h"

#include <time.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace romopt::control {

namespace {
double thread_cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

/// The ROM-only closed loop shared by walk_lip and walk_rom: the FSM, the footstep switch at
/// touchdown, one plan per tick, and `advance(in, stance, R, foot, p, v)` moving the CoM (world
/// p, v) over dt from the planner's input.
template <class Advance>
std::vector<LipWalkStep> walk(RomPlanner& planner, const PlannerCommand& command, double duration, const LipWalkStart& start,
                              double dt, Advance&& advance) {
  const double T = planner.options().stride_duration;
  WalkingFsm fsm(T, Side::kLeft, 0.0);
  Eigen::Vector3d foot = start.foot, p = start.com, v = Eigen::Vector3d::Zero();
  double psi = 0.0, t = 0.0;
  int stride = 0;
  std::vector<LipWalkStep> steps;
  while (t < duration - 1e-9) {
    const WalkingFsmState st = fsm.state(t);
    if (st.stride != stride) {  // touchdown: the planned footstep becomes the stance foot
      stride = st.stride;
      foot = planner.plan().next_footstep();
      psi = planner.plan().strides[1].heading;
    }
    const Eigen::Matrix3d R = Eigen::AngleAxisd(psi, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    PlannerInput in;
    in.time = t;
    in.time_in_stride = st.time_in_stride;
    in.stance = st.stance;
    in.stance_foot = foot;
    in.stance_heading = psi;
    in.z0.head<3>() = R.transpose() * (p - foot);
    in.z0.tail<3>() = R.transpose() * v;
    in.command = command;
    LipWalkStep s;
    s.t = t;
    const double c0 = thread_cpu_seconds();
    s.result = planner.plan(in);
    s.cpu_seconds = thread_cpu_seconds() - c0;
    advance(in, st.stance, R, foot, p, v);
    t += dt;
    s.com = p;
    s.heading = psi;
    steps.push_back(std::move(s));
  }
  return steps;
}
}  // namespace

std::vector<LipWalkStep> walk_lip(RomPlanner& planner, const PlannerCommand& command, double duration, double dt,
                                  const LipWalkStart& start) {
  const double g = 9.80665;
  return walk(planner, command, duration, start, dt,
              [&](const PlannerInput&, Side, const Eigen::Matrix3d&, const Eigen::Vector3d& foot, Eigen::Vector3d& p,
                  Eigen::Vector3d& v) {
                const double z = p.z() - foot.z(), w = std::sqrt(g / z);
                for (int d = 0; d < 2; ++d) {
                  const double x0 = p[d] - foot[d], v0 = v[d];
                  p[d] = foot[d] + x0 * std::cosh(w * dt) + v0 / w * std::sinh(w * dt);
                  v[d] = x0 * w * std::sinh(w * dt) + v0 * std::cosh(w * dt);
                }
              });
}

std::vector<LipWalkStep> walk_rom(RomPlanner& planner, const PlannerCommand& command, double duration, double dt,
                                  const LipWalkStart& start, int substeps) {
  const rom::Rom& rom = planner.rom();
  const int n = std::max(1, substeps);
  const Eigen::VectorXd tau = Eigen::VectorXd::Zero(rom.n_tau());
  return walk(planner, command, duration, start, dt,
              [&](const PlannerInput& in, Side stance, const Eigen::Matrix3d& R, const Eigen::Vector3d& foot,
                  Eigen::Vector3d& p, Eigen::Vector3d& v) {
                // ÿ in the foot frame, physical coordinates: M g(M y, M ẏ), M the side's mirror
                const Eigen::Vector3d m(1.0, stance == Side::kLeft ? 1.0 : -1.0, 1.0);
                auto f = [&](const Eigen::Matrix<double, 6, 1>& z) {
                  const Eigen::VectorXd y = m.cwiseProduct(z.head<3>()), yd = m.cwiseProduct(z.tail<3>());
                  Eigen::Matrix<double, 6, 1> dz;
                  dz.head<3>() = z.tail<3>();
                  dz.tail<3>() = m.cwiseProduct(Eigen::Vector3d(rom.ydd(y, yd, tau)));
                  return dz;
                };
                Eigen::Matrix<double, 6, 1> z = in.z0;
                const double h = dt / n;
                for (int k = 0; k < n; ++k) {
                  const Eigen::Matrix<double, 6, 1> k1 = f(z), k2 = f(z + 0.5 * h * k1), k3 = f(z + 0.5 * h * k2),
                                                    k4 = f(z + h * k3);
                  z += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
                }
                p = foot + R * z.head<3>();
                v = R * z.tail<3>();
              });
}

}  // namespace romopt::control
