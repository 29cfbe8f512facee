// Real-time factor of each simulator plugin: Cassie standing on flat ground under gravity
// compensation + joint PD (the PD evaluated at 1 kHz, i.e. negligible), for several solver
// settings. Prints steps per second of wall and of thread CPU time and the real-time factor
// (simulated seconds per wall second) — on the shared 2-core machines compare runs side by side.
//
//   bench_sims [seconds=5] [plugin=bullet|mujoco|all]
#include <chrono>
#include <cstdio>
#include <ctime>
#include <string>

#include "romopt/plugin/registry.h"
#include "romopt/robot/robot.h"
#include "romopt/robot/statics.h"
#include "romopt/sim/simulate.h"

namespace {

double thread_cpu() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

void run(const std::string& plugin, const nlohmann::json& options, const romopt::robot::Robot& robot,
         double seconds) {
  auto sim = romopt::plugin::Registry::global().create<romopt::sim::Simulator>(plugin, options);
  sim->load(robot, romopt::terrain::Terrain::flat());
  const Eigen::VectorXd q0 = robot.standing_pose();
  sim->set_state(q0, Eigen::VectorXd::Zero(robot.nv()));
  const Eigen::VectorXd u0 = romopt::robot::static_torques(robot, q0, robot.spec().standing.stance_feet).u;
  auto pd = [&](const romopt::sim::SimState& s) {
    Eigen::VectorXd u = u0;
    for (int i = 0; i < robot.nu(); ++i) {
      const auto& a = robot.spec().actuators[i];
      const int iq = robot.spec().joints[a.joint_index].q_index;
      u[i] += 50.0 * (q0[iq] - s.q[iq]) - 2.0 * s.v[a.v_index];
    }
    return u;
  };
  const auto w0 = std::chrono::steady_clock::now();
  const double c0 = thread_cpu();
  const auto r = romopt::sim::simulate(*sim, pd, 1000.0, seconds, {.record_every = 0, .stop = {}, .actuation = {}});
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
  const double cpu = thread_cpu() - c0;
  std::printf("%-8s %-44s dt %.0e  %8.0f steps/s wall  %8.0f steps/s cpu  %6.1f us/step  real-time x%.2f\n",
              plugin.c_str(), options.dump().c_str(), sim->time_step(), r.steps / wall, r.steps / cpu,
              1e6 * cpu / r.steps, seconds / wall);
}

}  // namespace

int main(int argc, char** argv) {
  const double seconds = argc > 1 ? std::stod(argv[1]) : 5.0;
  const std::string plugin = argc > 2 ? argv[2] : "bullet";
  auto robot = romopt::plugin::Registry::global().create<romopt::robot::Robot>("cassie", {{"pelvis_height", 0.95}});
  std::printf("Cassie standing %.1f s per row (nq %d, nv %d)\n", seconds, robot->nq(), robot->nv());
  const bool all = plugin == "all";
  if (!all) run(plugin, nlohmann::json::object(), *robot, seconds);
  if (all) {
    run("bullet", nlohmann::json::object(), *robot, seconds);
    run("mujoco", nlohmann::json::object(), *robot, seconds);
  }
  if (plugin == "mujoco") {
    run(plugin, {{"noslip_iterations", 0}}, *robot, seconds);
    run(plugin, {{"solver", "cg"}}, *robot, seconds);
    run(plugin, {{"cone", "pyramidal"}}, *robot, seconds);
    run(plugin, {{"integrator", "implicit"}}, *robot, seconds);
    run(plugin, {{"armature", false}}, *robot, seconds);
    run(plugin, {{"time_step", 1e-3}}, *robot, seconds);
  }
  if (plugin == "bullet") {
    run(plugin, {{"solver_iterations", 20}}, *robot, seconds);
    run(plugin, {{"solver_iterations", 100}}, *robot, seconds);
    run(plugin, {{"armature", false}}, *robot, seconds);
    run(plugin, {{"solver", "dantzig"}}, *robot, seconds);
    run(plugin, {{"time_step", 1e-3}}, *robot, seconds);
  }
  return 0;
}
