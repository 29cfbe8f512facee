// NLP solver timings: median wall time and thread CPU time of solve() (includes Ipopt's setup
// per call). On a loaded machine the CPU-time column is the meaningful one.
//   bench_nlp [reps_small=200] [reps_large=5] [n_large=5000]
#include <time.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "nlp_test_problems.h"
#include "romopt/optim/nlp_solver.h"
#include "romopt/plugin/registry.h"

using namespace romopt::optim;
using namespace romopt::optim::testing;

namespace {

double thread_cpu_ms() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

struct Stat {
  double median_ms = 0, min_ms = 0, cpu_median_ms = 0;
  int iterations = 0;
  std::string status;
};

Stat run(NlpSolver& s, const NlpProblem& p, const NlpStart& start, int reps) {
  std::vector<double> t, c;
  NlpResult r;
  for (int i = 0; i < reps; ++i) {
    const double c0 = thread_cpu_ms();
    r = s.solve(p, start);
    c.push_back(thread_cpu_ms() - c0);
    t.push_back(r.wall_time * 1e3);
  }
  std::sort(t.begin(), t.end());
  std::sort(c.begin(), c.end());
  return {t[t.size() / 2], t.front(), c[c.size() / 2], r.iterations, to_string(r.status)};
}

void print(const char* what, const Stat& s) {
  std::printf("%-50s wall median %9.3f ms  min %9.3f ms  cpu median %9.3f ms  it %3d  %s\n",
              what, s.median_ms, s.min_ms, s.cpu_median_ms, s.iterations, s.status.c_str());
}

}  // namespace

int main(int argc, char** argv) {
  const int reps_small = argc > 1 ? std::atoi(argv[1]) : 200;
  const int reps_large = argc > 2 ? std::atoi(argv[2]) : 5;
  const int n_large = argc > 3 ? std::atoi(argv[3]) : 5000;
  romopt::plugin::Registry reg;
  try {
    reg.load_search_path({ROMOPT_BUILD_PLUGIN_DIR});
  } catch (const romopt::InputError& e) {
    std::fprintf(stderr, "(some plugins failed to load: %s)\n", e.what());
  }
  auto ipopt = reg.create<NlpSolver>("ipopt");
  auto ipopt_lbfgs = reg.create<NlpSolver>("ipopt", {{"hessian_approximation", "limited-memory"}});

  const TestProblem& hs = problem("hs071");
  TestNlp hs071(hs);
  const NlpResult sol = ipopt->solve(hs071, NlpStart(hs.x0));
  print("ipopt hs071 cold (exact Hessian)", run(*ipopt, hs071, NlpStart(hs.x0), reps_small));
  print("ipopt hs071 warm (primal-dual from solution)",
        run(*ipopt, hs071, NlpStart::from(sol), reps_small));
  print("ipopt hs071 cold (limited-memory)", run(*ipopt_lbfgs, hs071, NlpStart(hs.x0), reps_small));
  if (reg.has("nlp_solver", "nlopt")) {
    auto slsqp = reg.create<NlpSolver>("nlopt");
    print("nlopt(slsqp) hs071 + KKT multiplier recovery", run(*slsqp, hs071, NlpStart(hs.x0), reps_small));
  }

  LuksanVlcek1 lv(n_large);
  char label[96];
  std::snprintf(label, sizeof label, "ipopt luksan_vlcek1 n=%d m=%d (exact Hessian)", n_large, n_large - 2);
  print(label, run(*ipopt, lv, NlpStart(lv.x0()), reps_large));
  const NlpResult lsol = ipopt->solve(lv, NlpStart(lv.x0()));
  std::snprintf(label, sizeof label, "ipopt luksan_vlcek1 n=%d warm", n_large);
  print(label, run(*ipopt, lv, NlpStart::from(lsol), reps_large));
  return 0;
}
