// bench_qp: median and p99 solve time of the dense QP solver on a sequence of QPs shaped like
// the operational-space controller's (issue 7: one QP per 2 kHz tick over (v̇, u, λ, ε)).
//
//   variables   v̇ (22) | u (10) | λ (12 = 4 contact points × 3) | ε (6)          n = 50
//   equalities  12 dynamics rows [M  −B  −J_cᵀ  0] = −h, 2 loop-closure rows [J_h 0 0 0]
//   inequality  16 friction-pyramid rows  λx,y − μλz ≤ 0,  λx,y + μλz ≥ 0
//   bounds      torque limits on u, λz ≥ 0 (others free)
//   cost        ‖J_t v̇ − ÿ_des‖²_W + small regularization of u and λ + large weight on ε
//
// Ticks: the data drift slowly (ÿ_des and the right-hand sides follow sines; in the "H varies"
// cases M, J_t and the rows drift too), as in closed-loop control. Warm cases start from the
// previous tick's active set. Counters: median_us and p99_us of the per-solve wall time,
// cpu_median_us of the per-solve thread CPU time,
// iters (mean active-set changes), active (mean active-set size).
#include <benchmark/benchmark.h>

#include <Eigen/Dense>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <random>
#include <vector>

#include <time.h>

#include "romopt/optim/qp_goldfarb_idnani.h"
#include "romopt/plugin/registry.h"

namespace {

using namespace romopt::optim;

constexpr int kNv = 22, kNu = 10, kNl = 12, kNe = 6, kN = kNv + kNu + kNl + kNe;
constexpr int kDyn = 12, kLoop = 2, kMeq = kDyn + kLoop, kMin = 16;
constexpr int kTicks = 400;

struct OscSequence {
  std::vector<QpProblem> ticks;
};

OscSequence make_sequence(bool h_varies, unsigned seed = 7) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> N01(0.0, 1.0);
  auto randn = [&](int r, int c) {
    Eigen::MatrixXd m(r, c);
    for (int j = 0; j < c; ++j)
      for (int i = 0; i < r; ++i) m(i, j) = N01(rng);
    return m;
  };
  const double mu = 0.8;
  const Eigen::MatrixXd Mq = randn(kNv, kNv);
  const Eigen::MatrixXd M0 = Mq * Mq.transpose() / kNv + Eigen::MatrixXd::Identity(kNv, kNv);
  const Eigen::MatrixXd dM = 0.02 * randn(kNv, kNv);
  const Eigen::MatrixXd B = randn(kDyn, kNu);
  const Eigen::MatrixXd Jc = randn(kNl, kDyn);  // J_cᵀ rows
  const Eigen::MatrixXd Jh = randn(kLoop, kNv);
  const Eigen::MatrixXd Jt0 = randn(16, kNv), dJt = 0.02 * randn(16, kNv);
  const Eigen::VectorXd W = (Eigen::VectorXd::Random(16).array() + 1.5) * 10.0;
  const Eigen::VectorXd ydd0 = 20.0 * randn(16, 1), ydd1 = 5.0 * randn(16, 1);
  const Eigen::VectorXd tau = (Eigen::VectorXd::Random(kNu).array().abs() + 0.5);
  // A feasible point: forces inside the cones, torques inside the limits.
  Eigen::VectorXd xf = randn(kN, 1);
  for (int k = 0; k < 4; ++k) {
    xf[kNv + kNu + 3 * k + 2] = 1.0 + std::abs(N01(rng));
    xf[kNv + kNu + 3 * k + 0] = 0.3 * mu * xf[kNv + kNu + 3 * k + 2] * std::tanh(N01(rng));
    xf[kNv + kNu + 3 * k + 1] = 0.3 * mu * xf[kNv + kNu + 3 * k + 2] * std::tanh(N01(rng));
  }
  for (int i = 0; i < kNu; ++i) xf[kNv + i] = 0.4 * tau[i] * std::tanh(N01(rng));
  const Eigen::VectorXd dxf = 0.05 * randn(kN, 1);

  OscSequence seq;
  seq.ticks.reserve(kTicks);
  for (int t = 0; t < kTicks; ++t) {
    const double ph = 2.0 * M_PI * t / 200.0;  // one "gait cycle" per 200 ticks (0.1 s)
    const double s = h_varies ? std::sin(ph) : 0.0;
    QpProblem p(kN, kMeq, kMin);
    const Eigen::MatrixXd M = M0 + s * dM;
    const Eigen::MatrixXd Jt = Jt0 + s * dJt;
    // Cost.
    p.H.topLeftCorner(kNv, kNv) = Jt.transpose() * W.asDiagonal() * Jt +
                                  1e-3 * Eigen::MatrixXd::Identity(kNv, kNv);
    p.H.block(kNv, kNv, kNu, kNu).diagonal().setConstant(1e-2);
    p.H.block(kNv + kNu, kNv + kNu, kNl, kNl).diagonal().setConstant(1e-3);
    p.H.bottomRightCorner(kNe, kNe).diagonal().setConstant(1e3);
    const Eigen::VectorXd ydd = ydd0 + std::sin(ph) * ydd1;
    p.g.setZero();
    p.g.head(kNv) = -Jt.transpose() * W.asDiagonal() * ydd;
    // Equalities.
    p.A_eq.block(0, 0, kDyn, kNv) = M.topRows(kDyn);
    p.A_eq.block(0, kNv, kDyn, kNu) = -B;
    p.A_eq.block(0, kNv + kNu, kDyn, kNl) = -Jc.transpose();
    p.A_eq.block(0, kNv + kNu + kNl, kDyn, kNe) =
        Eigen::MatrixXd::Identity(kDyn, kNe);  // slack enters the contact rows
    p.A_eq.block(kDyn, 0, kLoop, kNv) = Jh;
    const Eigen::VectorXd x_t = xf + std::sin(ph) * dxf.cwiseProduct(Eigen::VectorXd::Ones(kN));
    p.b_eq = p.A_eq * x_t;
    // Friction pyramid.
    for (int k = 0; k < 4; ++k) {
      const int fx = kNv + kNu + 3 * k, fy = fx + 1, fz = fx + 2;
      for (int a = 0; a < 2; ++a) {
        const int row = 4 * k + 2 * a;
        const int f = a == 0 ? fx : fy;
        p.C(row, f) = 1.0;
        p.C(row, fz) = -mu;
        p.u_in[row] = 0.0;
        p.C(row + 1, f) = 1.0;
        p.C(row + 1, fz) = mu;
        p.l_in[row + 1] = 0.0;
      }
      p.lx[fz] = 0.0;
    }
    for (int i = 0; i < kNu; ++i) {
      p.lx[kNv + i] = -tau[i];
      p.ux[kNv + i] = tau[i];
    }
    seq.ticks.push_back(std::move(p));
  }
  return seq;
}

// Thread CPU time in µs: unlike wall time, not inflated when other processes preempt this one
// (the development machine is shared).
double thread_cpu_us() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec * 1e6 + ts.tv_nsec * 1e-3;
}

const OscSequence& sequence(bool h_varies) {
  static const OscSequence fixed = make_sequence(false);
  static const OscSequence varying = make_sequence(true);
  return h_varies ? varying : fixed;
}

void report(benchmark::State& state, std::vector<double>& us, std::vector<double>& cpu,
            double iters, double active, long solves, long failures) {
  std::sort(us.begin(), us.end());
  std::sort(cpu.begin(), cpu.end());
  if (us.empty()) return;
  state.counters["cpu_median_us"] = cpu[cpu.size() / 2];
  state.counters["median_us"] = us[us.size() / 2];
  state.counters["p99_us"] = us[std::min(us.size() - 1, us.size() * 99 / 100)];
  state.counters["iters"] = iters / solves;
  state.counters["active"] = active / solves;
  state.counters["failures"] = static_cast<double>(failures);
}

// Arguments: warm (0/1), H varies (0/1).
void BM_OscQp(benchmark::State& state) {
  const bool warm = state.range(0) != 0;
  const bool h_varies = state.range(1) != 0;
  const OscSequence& seq = sequence(h_varies);
  GoldfarbIdnaniQp solver;
  QpResult r;
  QpWarmStart ws;
  solver.solve_into(seq.ticks[0], nullptr, r);
  ws.assign(r);
  std::vector<double> us, cpu;
  us.reserve(1 << 20);
  cpu.reserve(1 << 20);
  double iters = 0, active = 0;
  long solves = 0, failures = 0;
  size_t t = 1;
  for (auto _ : state) {
    const QpProblem& p = seq.ticks[t];
    const double c0 = thread_cpu_us();
    const auto t0 = std::chrono::steady_clock::now();
    solver.solve_into(p, warm ? &ws : nullptr, r);
    const auto t1 = std::chrono::steady_clock::now();
    cpu.push_back(thread_cpu_us() - c0);
    benchmark::DoNotOptimize(r.x.data());
    if (warm) ws.assign(r);
    us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
    iters += r.iterations;
    active += r.active_set.size();
    failures += !r.ok();
    ++solves;
    t = (t + 1) % seq.ticks.size();
    if (t == 0) {
      // Wrap around: restart the sequence from a consistent warm start.
      state.PauseTiming();
      solver.solve_into(seq.ticks[0], nullptr, r);
      ws.assign(r);
      t = 1;
      state.ResumeTiming();
    }
  }
  report(state, us, cpu, iters, active, solves, failures);
}
BENCHMARK(BM_OscQp)
    ->ArgNames({"warm", "H_varies"})
    ->Args({0, 0})
    ->Args({1, 0})
    ->Args({0, 1})
    ->Args({1, 1})
    ->Unit(benchmark::kMicrosecond);

// The same QP through the registry's plugins (active_set_qp, and ipopt for scale), cold.
void BM_OscQpPlugin(benchmark::State& state, const char* name) {
  std::shared_ptr<QpSolver> solver;
  try {
    solver = romopt::plugin::Registry::global().create<QpSolver>(name);
  } catch (const std::exception& e) {
    state.SkipWithError(e.what());
    return;
  }
  const OscSequence& seq = sequence(true);
  QpResult r;
  std::vector<double> us, cpu;
  double iters = 0, active = 0;
  long solves = 0, failures = 0;
  size_t t = 0;
  for (auto _ : state) {
    const double c0 = thread_cpu_us();
    const auto t0 = std::chrono::steady_clock::now();
    solver->solve_into(seq.ticks[t], nullptr, r);
    const auto t1 = std::chrono::steady_clock::now();
    cpu.push_back(thread_cpu_us() - c0);
    us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
    iters += r.iterations;
    active += r.active_set.size();
    failures += !r.ok();
    ++solves;
    t = (t + 1) % seq.ticks.size();
  }
  report(state, us, cpu, iters, active, solves, failures);
}
BENCHMARK_CAPTURE(BM_OscQpPlugin, active_set_qp, "active_set_qp")->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_OscQpPlugin, ipopt, "ipopt")
    ->Unit(benchmark::kMicrosecond)
    ->Iterations(200);

}  // namespace

BENCHMARK_MAIN();
