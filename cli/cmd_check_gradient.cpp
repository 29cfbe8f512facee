// romopt check-gradient EXP [--task JSON] [--rom FILE] [--directions K] [--epsilon E] [--seed S]
//                           [--theta-step D] [--active-tol T] [--hessian-step H] [--no-ift] [--no-fd]
//                           [--out FILE]
// Compares, at one θ, the Envelope-Theorem gradient of the optimal walking cost with re-solved
// central finite differences and the implicit-function-theorem sensitivity
// (modelopt/gradient_check.h, docs/modelopt.md "Gradient checks").
#include <cmath>
#include <cstdio>
#include <iostream>
#include <string>

#include "command.h"
#include "romopt/common/error.h"
#include "romopt/experiment/experiment.h"
#include "romopt/io/atomic_file.h"
#include "romopt/modelopt/gradient_check.h"
#include "romopt/study/study.h"
#include "romopt/trajopt/lip_rom.h"

namespace {

using nlohmann::json;
using romopt::InputError;

double parse_number(const romopt::cli::Args& args, const std::string& flag, double fallback, bool positive) {
  const auto v = args.value(flag);
  if (!v) return fallback;
  std::size_t used = 0;
  double x = 0;
  try {
    x = std::stod(*v, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != v->size() || !std::isfinite(x) || (positive && x <= 0))
    throw InputError("--" + flag, "expected a " + std::string(positive ? "positive " : "") + "number, got '" + *v + "'");
  return x;
}

long long parse_integer(const romopt::cli::Args& args, const std::string& flag, long long fallback, long long min) {
  const auto v = args.value(flag);
  if (!v) return fallback;
  std::size_t used = 0;
  long long x = 0;
  try {
    x = std::stoll(*v, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != v->size() || x < min)
    throw InputError("--" + flag, "expected an integer >= " + std::to_string(min) + ", got '" + *v + "'");
  return x;
}

std::string fmt(const char* f, double v) {
  if (std::isnan(v)) return "-";
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

std::string pad(const std::string& s, std::size_t w) { return s.size() >= w ? s : std::string(w - s.size(), ' ') + s; }

int run_check_gradient(int argc, char** argv) {
  romopt::cli::Args args(argc, argv,
                         {"task", "rom", "directions", "epsilon", "seed", "theta-step", "active-tol", "hessian-step", "out"},
                         {"no-ift", "no-fd"});
  const std::string& file = args.require(0, "EXP (a model_optimization experiment JSON file)");
  if (args.positional().size() > 1) throw InputError("check-gradient", "unexpected argument '" + args.positional()[1] + "'");
  const romopt::experiment::Experiment exp = romopt::study::load_experiment(file);
  if (exp.study != "model_optimization")
    throw InputError(file + ":/study", "check-gradient takes a model_optimization experiment, got study '" + exp.study + "'");

  romopt::modelopt::GradientCheckOptions opt;
  opt.directions = static_cast<int>(parse_integer(args, "directions", opt.directions, 1));
  opt.epsilon = parse_number(args, "epsilon", opt.epsilon, true);
  opt.seed = static_cast<std::uint64_t>(parse_integer(args, "seed", static_cast<long long>(opt.seed), 0));
  opt.theta_step = parse_number(args, "theta-step", opt.theta_step, true);
  opt.ift_options.active_tol = parse_number(args, "active-tol", opt.ift_options.active_tol, true);
  opt.ift_options.hessian_step = parse_number(args, "hessian-step", opt.ift_options.hessian_step, true);
  opt.ift = !args.flag("no-ift");
  opt.fd = !args.flag("no-fd");

  const std::string at = file + ":/settings";
  romopt::modelopt::WalkingCase c;
  c.robot = exp.create<romopt::robot::Robot>("robot");
  auto solver = exp.create<romopt::optim::NlpSolver>("solver");
  c.options = romopt::trajopt::WalkingOptions::defaults_for(*c.robot);
  c.options.apply_json(exp.settings["trajopt"], *c.robot, at + "/trajopt");
  const auto dist = romopt::trajopt::TaskDistribution::from_json(exp.settings["tasks"], at + "/tasks", romopt::trajopt::Task{});
  c.task = dist.center();
  if (const auto t = args.value("task")) {
    json j;
    try {
      j = json::parse(*t);
    } catch (const json::parse_error& e) {
      throw InputError("--task", std::string("not valid JSON: ") + e.what());
    }
    if (!j.is_object()) throw InputError("--task", "expected a JSON object, e.g. '{\"stride_length\": 0.25}'");
    c.task = romopt::trajopt::Task::from_json(j, "--task", c.task);
  }
  const auto rom_file = args.value("rom");
  romopt::rom::Rom rom = rom_file ? romopt::rom::Rom::load(*rom_file)
                                  : romopt::trajopt::lip_rom(*c.robot, romopt::trajopt::LipRomConfig::from_json(
                                                                           exp.settings["lip"], at + "/lip"));
  if (rom.n_theta() == 0)
    throw InputError(rom_file ? "--rom " + *rom_file : at + "/lip", "the ROM has no trainable parameters");
  c.problem(rom);  // inconsistent robot/ROM/options: InputError before any solve

  std::cout << "check-gradient " << file << ": robot " << c.robot->spec().name << ", task " << c.task.to_json().dump()
            << ", ROM " << (rom_file ? *rom_file : std::string("LIP (settings/lip)")) << ", n_theta " << rom.n_theta()
            << "\n"
            << "  " << opt.directions << " random unit directions (seed " << opt.seed << "), fd epsilon " << opt.epsilon
            << ", solver " << solver->name() << "\n";
  std::cout.flush();
  const romopt::modelopt::GradientCheck r = romopt::modelopt::check_gradient(c, rom, *solver, opt);
  auto write = [&]() {
    if (const auto out = args.value("out")) {
      json j = r.to_json();
      j["experiment"] = file;
      j["robot"] = c.robot->spec().name;
      j["task"] = c.task.to_json();
      j["rom"] = rom_file ? json(*rom_file) : json("lip");
      romopt::io::write_json_atomic(*out, j);
    }
  };
  if (!r.solved) {
    write();
    std::cerr << "error: " << r.message << "\n";
    return romopt::kExitStudyFailed;
  }
  std::cout << "  J* = " << fmt("%.10g", r.cost) << " (solved in " << fmt("%.3f", r.solve_seconds) << " s, "
            << r.iterations << " iterations); envelope gradient |grad| = " << fmt("%.6g", r.gradient.norm()) << " in "
            << fmt("%.3f", 1e3 * r.envelope_seconds) << " ms\n";
  if (opt.ift) {
    const auto& i = r.ift;
    std::cout << "  IFT: Hessian " << i.hessian;
    if (i.hessian_colors) std::cout << " (" << i.hessian_colors << " colours)";
    std::cout << " " << fmt("%.3f", i.hessian_seconds) << " s; KKT " << i.kkt_size << " x " << i.kkt_size << ", nnz "
              << i.kkt_nnz << ", rank " << i.kkt_rank << ", factorized in " << fmt("%.3f", i.factor_seconds)
              << " s; free variables " << i.free_variables << ", active rows " << i.active_rows << " ("
              << i.active_inequalities << " inequalities), active bounds " << i.active_bounds << ", weakly active "
              << i.weakly_active << "\n";
    if (!r.ift_ok) std::cout << "  IFT failed: " << r.ift_message << "\n";
  }
  std::cout << "\n" << pad("dir", 4) << pad("envelope", 16) << pad("fd", 16) << pad("ift", 16) << pad("env-fd rel", 12)
            << pad("ift-fd rel", 12) << pad("dx-fd rel", 11) << pad("ift t_max", 11) << pad("t_env ms", 10) << pad("t_fd s", 9)
            << pad("t_ift s", 9) << "\n";
  for (std::size_t k = 0; k < r.directions.size(); ++k) {
    const auto& d = r.directions[k];
    const double nan = std::nan("");
    std::cout << pad(std::to_string(k), 4) << pad(fmt("%.9e", d.envelope), 16) << pad(d.fd_ok ? fmt("%.9e", d.fd) : "failed", 16)
              << pad(fmt("%.9e", d.ift), 16)
              << pad(fmt("%.2e", d.fd_ok ? romopt::modelopt::relative_difference(d.envelope, d.fd) : nan), 12)
              << pad(fmt("%.2e", d.fd_ok ? romopt::modelopt::relative_difference(d.ift, d.fd) : nan), 12)
              << pad(fmt("%.2e", d.dx_relative_difference), 11) << pad(fmt("%.2e", d.ift_step_limit), 11)
              << pad(fmt("%.3f", 1e3 * r.envelope_seconds), 10)
              << pad(fmt("%.2f", d.fd_seconds), 9) << pad(opt.ift ? fmt("%.3f", d.ift_seconds) : "-", 9) << "\n";
    if (!d.fd_ok) std::cout << "      " << d.fd_message << "\n";
    else if (opt.fd && d.fd_status != "solved/solved")
      std::cout << "      fd solves: " << d.fd_status << " (acceptable: converged only to the solver's looser tolerance)\n";
  }
  std::cout << "(t_env: the whole gradient, once; t_ift: per direction, after the shared Hessian and factorization;\n"
               " ift t_max: the step along d beyond which the IFT's linear path changes the active set —\n"
               " an fd epsilon above it differences across an active-set change)\n";
  write();
  if (!r.ok()) {
    std::cerr << "error: " << (r.ift_ok || !opt.ift ? "a finite-difference solve did not converge" : r.ift_message)
              << "\n";
    return romopt::kExitStudyFailed;
  }
  return romopt::kExitOk;
}

}  // namespace

ROMOPT_CLI_COMMAND("check-gradient", "compare the envelope gradient with finite differences and the IFT sensitivity",
                   "usage: romopt check-gradient EXP [--task JSON] [--rom FILE] [--directions K] [--epsilon E]\n"
                   "                             [--seed S] [--theta-step D] [--active-tol T] [--hessian-step H]\n"
                   "                             [--no-ift] [--no-fd] [--out FILE]\n\n"
                   "EXP is a model_optimization experiment: its robot, solver, trajopt options, and its ROM at\n"
                   "iteration 0 (the LIP of settings/lip) or --rom FILE; the task is the centre of settings/tasks\n"
                   "with the parameters of --task '{\"stride_length\": 0.25, ...}' replaced. At that θ, along K\n"
                   "random unit directions d (default 3, seed 7), prints three directional derivatives of the\n"
                   "optimal cost J*(θ) and the time each took:\n"
                   "  envelope  the Envelope-Theorem gradient λᵀ∂g/∂θ · d\n"
                   "  fd        (J*(θ+εd) − J*(θ−εd)) / 2ε, both re-solved warm-started (ε = --epsilon, 1e-5)\n"
                   "  ift       ∇f·dx, dx from the KKT system of the active set (implicit function theorem;\n"
                   "            Hessian exact or by coloured finite differences, step --hessian-step 1e-5;\n"
                   "            ∂(∇L)/∂θ·d by a central difference of step --theta-step 1e-6; active within\n"
                   "            --active-tol 1e-6); --no-ift skips it\n"
                   "--no-fd skips the re-solves (envelope and IFT only). \"ift t_max\": the largest step along d\n"
                   "for which the IFT's linear path keeps the active set (an epsilon above it crosses a change).\n"
                   "and the relative differences to fd (dx-fd: the IFT's dx against the re-solved dx*).\n"
                   "--out FILE: the result as JSON (written atomically). Exit 0; 1 if a solve did not converge\n"
                   "or the IFT failed; 2 on bad input.\n",
                   run_check_gradient)
