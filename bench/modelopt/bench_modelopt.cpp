// Wall time per outer iteration of the model_optimization study against N (samples) and the
// executor (serial; processes and mpi with 1 and 2 workers), and the share of the inner work
// spent on Envelope-Theorem gradients. Runs `romopt run` on the five-link experiment
// (experiments/model_optimization_five_link.json unless --experiment) for a few iterations per
// configuration and reads the per-iteration figures of result.json: wall_seconds (the map()
// over the N jobs), solve_seconds and gradient_seconds (summed over the jobs).
//
// First, the executors' own cost: one map() of N jobs that return a solution-sized payload and do
// nothing else (fork, transfer, collection), for serial and processes.
//
//   bench_modelopt [--experiment FILE] [--iterations K] [--samples 2,4] [--knots N] [--quick]
//                  [--overhead-only]
//   bench_modelopt --split [--experiment FILE] [--iterations K] [--workers W]
//       each iteration's wall time and its split, the experiment run as it is (its samples,
//       knots, executor `processes` with W workers, 2 by default) once with Ipopt's MUMPS and
//       once with block_ldl as the KKT solver, side by side: the median and the largest over the
//       iterations after iteration 0 of the wall time, the R1 and the ROM solves' seconds and the
//       gradients' (each summed over the samples), and the wall time the work does not explain
//       (wall − work / min(W, N): the executor, the step, the outputs and the imbalance).
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "romopt/exec/executor.h"
#include "romopt/plugin/registry.h"
#include <string>
#include <tuple>
#include <vector>

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

int shell(const std::string& cmd) {
  const int status = std::system((cmd + " > /dev/null 2>&1").c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

struct Config {
  std::string label;
  json executor;
  std::string launcher;
};

/// Milliseconds per map() of n jobs, each returning `payload` doubles (the median of `reps`).
double map_ms(romopt::exec::Executor& e, int n, int payload, int reps) {
  std::vector<json> in;
  for (int i = 0; i < n; ++i) in.push_back({{"i", i}, {"start", std::vector<double>(payload, 0.5)}});
  std::vector<double> t;
  for (int r = 0; r < reps; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    const auto out = e.map(in, [payload](const json& j) {
      std::vector<double> x = j.at("start").get<std::vector<double>>();
      x[0] = j.at("i").get<int>();
      return json{{"x", x}, {"lambda", std::vector<double>(static_cast<std::size_t>(payload), 0.25)}};
    });
    t.push_back(1e3 * std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    for (const auto& o : out)
      if (!o.ok) std::cerr << "overhead job failed: " << o.error << "\n";
  }
  std::sort(t.begin(), t.end());
  return t[t.size() / 2];
}

void overhead(const std::vector<int>& samples) {
  auto& reg = romopt::plugin::Registry::global();
  const int payload = 2000;  // doubles per x and per λ: about a 20-knot five-link solution
  std::cout << "executor overhead: one map() of N jobs passing " << payload << " doubles in and 2 × " << payload
            << " out, no work (median of 9)\n";
  std::cout << std::left << std::setw(14) << "executor" << std::right << std::setw(4) << "N" << std::setw(14)
            << "map [ms]" << "\n";
  for (int n : samples)
    for (const auto& [label, plugin, options] :
         std::vector<std::tuple<std::string, std::string, json>>{{"serial", "serial", json::object()},
                                                                 {"processes 1", "processes", {{"workers", 1}}},
                                                                 {"processes 2", "processes", {{"workers", 2}}}}) {
      auto e = reg.create<romopt::exec::Executor>(plugin, options);
      std::cout << std::left << std::setw(14) << label << std::right << std::setw(4) << n << std::fixed
                << std::setprecision(2) << std::setw(14) << map_ms(*e, n, payload, 9) << std::endl;
      std::cout.unsetf(std::ios::fixed);
    }
  std::cout << "\n";
}

/// The median and the largest of v (0, 0 when empty).
std::pair<double, double> median_max(std::vector<double> v) {
  if (v.empty()) return {0.0, 0.0};
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return {n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]), v.back()};
}

int split(const std::string& experiment, int iterations, int workers) {
  const fs::path tmp = fs::temp_directory_path() / ("romopt_bench_modelopt_split_" + std::to_string(getpid()));
  fs::create_directories(tmp);
  json base = json::parse(std::ifstream(experiment));
  base["settings"]["iterations"] = iterations;
  base["settings"]["plot"] = false;
  base["executor"] = {{"plugin", "processes"}, {"options", {{"workers", workers}}}};
  const int samples = base["settings"].value("samples", 1);
  std::cout << "model_optimization per iteration: " << experiment << ", " << iterations << " iterations, "
            << samples << " samples, processes with " << workers << " workers\n"
            << "(after iteration 0: median / max over the iterations; R1, ROM and gradient seconds summed over "
               "the samples; other = wall - work / min(workers, samples))\n\n";
  std::cout << std::left << std::setw(11) << "kkt" << std::right << std::setw(20) << "wall [s]" << std::setw(20)
            << "R1 [s]" << std::setw(20) << "ROM [s]" << std::setw(20) << "gradient [ms]" << std::setw(20)
            << "other [s]" << std::setw(12) << "first [s]" << std::setw(9) << "failed" << "\n";
  int status = 0;
  json ref;
  for (const std::string kkt : {"mumps", "block_ldl"}) {
    json e = base;
    e["solver"]["options"]["kkt_solver"] = kkt;
    const fs::path file = tmp / (kkt + ".json"), out = tmp / kkt;
    std::ofstream(file) << e.dump(2);
    const int code = shell(std::string(ROMOPT_CLI) + " run " + file.string() + " --quiet --out " + out.string());
    if (code != 0 || !fs::exists(out / "result.json")) {
      std::cout << std::left << std::setw(11) << kkt << " run failed (exit " << code << ")\n";
      status = 1;
      continue;
    }
    const json r = json::parse(std::ifstream(out / "result.json"));
    std::vector<double> wall, r1, rom, grad, other;
    double first = 0;
    int failed = 0;
    for (const auto& h : r["history"]) {
      failed += static_cast<int>(h["failures"].size());
      const double w = h["wall_seconds"].get<double>();
      if (h["iteration"].get<int>() == 0) {
        first = w;
        continue;
      }
      const double a = h.value("r1_seconds", 0.0), b = h.value("rom_seconds", 0.0), g = h["gradient_seconds"].get<double>();
      wall.push_back(w), r1.push_back(a), rom.push_back(b), grad.push_back(1e3 * g);
      other.push_back(w - (a + b + g) / std::max(1, std::min(workers, samples)));
    }
    std::cout << std::left << std::setw(11) << kkt << std::right << std::fixed << std::setprecision(2);
    for (const auto& v : {wall, r1, rom, grad, other}) {
      const auto [med, mx] = median_max(v);
      std::ostringstream cell;
      cell << std::fixed << std::setprecision(2) << med << " / " << mx;
      std::cout << std::setw(20) << cell.str();
    }
    std::cout << std::setw(12) << first << std::setw(9) << failed;
    if (ref.is_null()) ref = r["history"];
    else {
      // the cost curve beside MUMPS's: the largest difference of the mean normalized cost
      double d = 0;
      for (std::size_t i = 0; i < std::min(ref.size(), r["history"].size()); ++i)
        if (!ref[i]["mean_normalized_cost"].is_null() && !r["history"][i]["mean_normalized_cost"].is_null())
          d = std::max(d, std::abs(ref[i]["mean_normalized_cost"].get<double>() -
                                   r["history"][i]["mean_normalized_cost"].get<double>()));
      std::cout << std::setprecision(2) << std::scientific << "   cost curve vs mumps: max |diff| " << d;
    }
    std::cout << std::endl;
    std::cout.unsetf(std::ios::fixed | std::ios::scientific);
  }
  std::error_code ec;
  fs::remove_all(tmp, ec);
  return status;
}

}  // namespace

int main(int argc, char** argv) {
  std::string experiment = std::string(ROMOPT_SOURCE_DIR) + "/experiments/model_optimization_five_link.json";
  int iterations = 3, knots = 0;
  std::vector<int> samples = {2, 4};
  bool overhead_only = false, split_mode = false;
  int workers = 2;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::cerr << a << " needs a value\n";
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--experiment") experiment = next();
    else if (a == "--iterations") iterations = std::stoi(next());
    else if (a == "--knots") knots = std::stoi(next());
    else if (a == "--overhead-only") overhead_only = true;
    else if (a == "--split") split_mode = true;
    else if (a == "--workers") workers = std::stoi(next());
    else if (a == "--quick") experiment = std::string(ROMOPT_SOURCE_DIR) + "/experiments/model_optimization_five_link_quick.json";
    else if (a == "--samples") {
      samples.clear();
      std::stringstream ss(next());
      std::string item;
      while (std::getline(ss, item, ',')) samples.push_back(std::stoi(item));
    } else {
      std::cerr << "usage: bench_modelopt [--experiment FILE] [--quick] [--iterations K] [--samples 2,4] [--knots N]\n"
                   "       bench_modelopt --split [--experiment FILE] [--iterations K] [--workers W]\n";
      return 2;
    }
  }
  if (split_mode) return split(experiment, iterations, workers);
  overhead(samples);
  if (overhead_only) return 0;
  std::vector<Config> configs = {
      {"serial", {{"plugin", "serial"}}, ""},
      {"processes 1", {{"plugin", "processes"}, {"options", {{"workers", 1}}}}, ""},
      {"processes 2", {{"plugin", "processes"}, {"options", {{"workers", 2}}}}, ""},
  };
#ifdef ROMOPT_MPIEXEC
  const std::string mpirun = std::string(ROMOPT_MPIEXEC) + " --allow-run-as-root --oversubscribe -n ";
  configs.push_back({"mpi 1", {{"plugin", "mpi"}}, mpirun + "1"});
  configs.push_back({"mpi 2", {{"plugin", "mpi"}}, mpirun + "2"});
#endif
  const fs::path tmp = fs::temp_directory_path() / ("romopt_bench_modelopt_" + std::to_string(getpid()));
  fs::create_directories(tmp);
  json base = json::parse(std::ifstream(experiment));
  base["settings"]["iterations"] = iterations;
  base["settings"]["plot"] = false;
  if (knots > 0) base["settings"]["trajopt"]["knots"] = knots;
  std::cout << "model_optimization executors: " << experiment << ", " << iterations << " iterations per run";
  if (knots > 0) std::cout << ", " << knots << " knots";
  std::cout << "\n(wall = the map() over the N jobs per iteration; first = iteration 0, the LIP from the nominal "
               "gait; later = mean of the others; gradient share = gradient / solve seconds summed over the jobs)\n\n";
  std::cout << std::left << std::setw(14) << "executor" << std::right << std::setw(4) << "N" << std::setw(9) << "workers"
            << std::setw(12) << "first [s]" << std::setw(12) << "later [s]" << std::setw(12) << "run [s/it]"
            << std::setw(12) << "solve [s]" << std::setw(13) << "grad [ms]" << std::setw(11) << "grad %"
            << std::setw(10) << "failed" << "\n";
  int status = 0;
  for (int n : samples) {
    json ref_theta;
    for (const auto& c : configs) {
      json e = base;
      e["settings"]["samples"] = n;
      e["executor"] = c.executor;
      const std::string tag = std::to_string(n) + "_" + std::to_string(&c - configs.data());
      const fs::path file = tmp / (tag + ".json"), out = tmp / tag;
      std::ofstream(file) << e.dump(2);
      const auto t0 = std::chrono::steady_clock::now();
      const int code = shell((c.launcher.empty() ? "" : c.launcher + " ") + ROMOPT_CLI + " run " + file.string() +
                             " --quiet --out " + out.string());
      const double run_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      if (code != 0 || !fs::exists(out / "result.json")) {
        std::cout << std::left << std::setw(14) << c.label << " N=" << n << ": run failed (exit " << code << ")\n";
        status = 1;
        continue;
      }
      const json r = json::parse(std::ifstream(out / "result.json"));
      double first = 0, later = 0, solve = 0, grad = 0;
      int failed = 0, n_later = 0;
      for (const auto& h : r["history"]) {
        const double w = h["wall_seconds"].get<double>();
        if (h["iteration"].get<int>() == 0) first = w;
        else {
          later += w;
          ++n_later;
        }
        solve += h["solve_seconds"].get<double>();
        grad += h["gradient_seconds"].get<double>();
        failed += static_cast<int>(h["failures"].size());
      }
      const int its = static_cast<int>(r["history"].size());
      std::cout << std::left << std::setw(14) << c.label << std::right << std::setw(4) << n << std::setw(9)
                << r["executor"]["workers"].get<int>() << std::fixed << std::setprecision(2) << std::setw(12) << first
                << std::setw(12) << (n_later ? later / n_later : 0.0) << std::setw(12) << run_s / std::max(1, its)
                << std::setw(12) << solve << std::setprecision(1) << std::setw(13) << 1e3 * grad << std::setprecision(3)
                << std::setw(10) << 100 * grad / std::max(solve, 1e-12) << "%" << std::setw(9) << failed;
      if (ref_theta.is_null()) ref_theta = r["theta"];
      std::cout << (r["theta"] == ref_theta ? "" : "  θ DIFFERS from serial") << std::endl;
      std::cout.unsetf(std::ios::fixed);
    }
  }
  std::error_code ec;
  fs::remove_all(tmp, ec);
  return status;
}
