// Times the operational-space controller (Eq. 17) on Cassie in Bullet: a 10 s squat (CoM height
// sinusoid, double support) at 1 kHz control, 2 kHz simulation. Prints the QP solve time and the
// whole tick (kinematics, dynamics, QP assembly, solve): median, p99, max; the QP's active-set
// changes; and the real-time factor of simulation plus control.
//   bench_osc [--duration S] [--rate HZ]
#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <ctime>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <numeric>
#include <vector>

#include "romopt/control/operational_space_controller.h"
#include "romopt/multibody/multibody.h"
#include "romopt/optim/qp_goldfarb_idnani.h"
#include "romopt/plugin/registry.h"
#include "romopt/robot/robot.h"
#include "romopt/sim/simulate.h"

namespace mb = romopt::multibody;
using namespace romopt::control;

namespace {
double cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}
double pct(std::vector<double> x, double p) {
  std::sort(x.begin(), x.end());
  return x[std::min(x.size() - 1, static_cast<size_t>(p * (x.size() - 1) + 0.5))];
}
}  // namespace

int main(int argc, char** argv) {
  double duration = 10.0, rate = 1000.0;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--duration")) duration = std::atof(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--rate")) rate = std::atof(argv[i + 1]);
  }
  auto& reg = romopt::plugin::Registry::global();
  auto robot = reg.create<romopt::robot::Robot>("cassie", nlohmann::json::object());
  auto sim = reg.create<romopt::sim::Simulator>("bullet", nlohmann::json::object());
  sim->load(*robot, romopt::terrain::Terrain::flat());
  OperationalSpaceController osc(robot, OscOptions{}, std::make_unique<romopt::optim::GoldfarbIdnaniQp>());
  const auto& m = robot->model();
  const int com = osc.add_output(com_output(), OscGains::uniform(3, 10.0, 100.0, 20.0));
  const int pel = osc.add_output(orientation_output(m.frameId(robot->spec().base_link), "pelvis"),
                                 OscGains::uniform(3, 2.0, 200.0, 20.0));
  osc.set_contacts(robot->spec().standing.stance_feet);
  const Eigen::VectorXd q0 = robot->standing_pose();
  mb::Data<double> d(m);
  mb::forwardKinematics<double>(m, d, q0);
  const Eigen::Vector3d c0 = mb::centerOfMass(m, d);
  osc.set_target(pel, q0.segment(3, 4), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
  sim->set_state(q0, Eigen::VectorXd::Zero(robot->nv()));
  std::vector<double> qp, tick;
  std::vector<int> iters;
  const double A = 0.04, w = 2 * M_PI * 0.5;
  Eigen::VectorXd u;
  const auto t0 = std::chrono::steady_clock::now();
  const double cpu0 = cpu_seconds();
  romopt::sim::SimulateOptions so;
  so.record_every = 0;
  romopt::sim::simulate(
      *sim,
      [&](const romopt::sim::SimState& st) {
        const double t = st.time;
        osc.set_target(com, c0 - Eigen::Vector3d(0, 0, A * (1 - std::cos(w * t))),
                       Eigen::Vector3d(0, 0, -A * w * std::sin(w * t)),
                       Eigen::Vector3d(0, 0, -A * w * w * std::cos(w * t)));
        const auto& k = osc.compute(st.q, st.v, u);
        qp.push_back(k.qp_seconds * 1e6);
        tick.push_back(k.total_seconds * 1e6);
        iters.push_back(k.qp_iterations);
        return u;
      },
      rate, duration, so);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const double cpu = cpu_seconds() - cpu0;
  std::printf("bench_osc: Cassie squat in %s, %.0f s, control %.0f Hz, sim %.0f Hz\n", sim->engine().c_str(),
              duration, rate, 1.0 / sim->time_step());
  std::printf("  QP solve   [us]: median %.1f  p99 %.1f  max %.1f\n", pct(qp, 0.5), pct(qp, 0.99), pct(qp, 1.0));
  std::printf("  whole tick [us]: median %.1f  p99 %.1f  max %.1f\n", pct(tick, 0.5), pct(tick, 0.99),
              pct(tick, 1.0));
  std::printf("  QP active-set changes per tick: mean %.2f  max %d\n",
              std::accumulate(iters.begin(), iters.end(), 0.0) / iters.size(),
              *std::max_element(iters.begin(), iters.end()));
  std::printf("  QP failures (fallback to the previous u): %ld of %ld ticks\n", osc.fallbacks(), osc.ticks());
  std::printf("  real-time factor (simulation + control): %.2f x wall, %.2f x CPU time (one core; robust to load)\n",
              duration / wall, duration / cpu);
  std::printf("  (the per-tick times are wall clock: on a loaded machine their p99/max show preemption)\n");
  return 0;
}
