#include "romopt/trajopt/gait_library.h"

#include <algorithm>
#include <Eigen/Geometry>
#include <cmath>
#include <optional>
#include <sstream>

#include "romopt/common/error.h"
#include "romopt/io/progress.h"
#include "romopt/multibody/multibody.h"
#include "romopt/optim/nlp_solver.h"
#include "romopt/robot/robot.h"
#include "romopt/trajopt/configuration_map.h"
#include "romopt/trajopt/nominal_gait.h"
#include "romopt/trajopt/walking_solution.h"
#include "romopt/trajopt/warm_start.h"

namespace romopt::trajopt {

namespace mb = romopt::multibody;

control::Gait walking_gait(const WalkingProblem& problem, const Eigen::VectorXd& x) {
  const auto& model = problem.robot().model();
  const auto& spec = problem.robot().spec();
  const int stance = problem.options().stance_foot, swing = problem.swing_foot();
  const ConfigurationMap cm(model);
  mb::Data<double> d(model);
  auto centre = [&](int f) {
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (const auto& p : spec.feet[f].points)
      c += mb::pointPosition<double>(model, d, model.frameId(p.frame), p.point);
    return Eigen::Vector3d(c / static_cast<double>(spec.feet[f].points.size()));
  };
  const auto& knots = problem.layout().knots;
  const int K = static_cast<int>(knots.size());
  control::Gait g;
  g.duration = problem.task().duration;
  g.y.resize(3, K);
  g.ydot.resize(3, K);
  g.yddot.resize(3, K);
  Eigen::Matrix3d Rt = Eigen::Matrix3d::Identity();  // world → the stance foot's heading frame
  Eigen::Vector3d foot = Eigen::Vector3d::Zero();
  for (int k = 0; k < K; ++k) {
    const Eigen::VectorXd q = cm.normalized(knots[k].q.of(x));
    const Eigen::VectorXd v = knots[k].v.of(x), a = knots[k].vd.of(x);
    mb::forwardKinematics<double>(model, d, q, v, a);
    if (k == 0) {
      const auto& pts = spec.feet[stance].points;
      const Eigen::Vector3d line = mb::pointPosition<double>(model, d, model.frameId(pts.front().frame), pts.front().point) -
                                   mb::pointPosition<double>(model, d, model.frameId(pts.back().frame), pts.back().point);
      double yaw = line.head<2>().norm() > 1e-9 ? std::atan2(line.y(), line.x()) : 0.0;
      if (std::cos(yaw) < 0) yaw += M_PI;  // the line may point backwards: the stride goes along +x
      Rt = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix().transpose();
      foot = centre(stance);
    }
    g.y.col(k) = Rt * (mb::centerOfMass<double>(model, d) - foot);
    g.ydot.col(k) = Rt * mb::centerOfMassVelocity<double>(model, d);
    g.yddot.col(k) = Rt * mb::centerOfMassAcceleration<double>(model, d);
    if (k == K - 1) g.step = (Rt * (centre(swing) - foot)).head<2>();
    // the ROM's own output as the trajectory optimization embeds it (its unmirrored signals: the
    // ROM's left-support convention only when the stance foot is the left one)
    if (problem.rom() && problem.signals() && spec.feet[stance].name.find("right") == std::string::npos) {
      if (k == 0) {
        const int ny = problem.rom()->n_y();
        g.rom_y.resize(ny, K);
        g.rom_ydot.resize(ny, K);
        g.rom_yddot.resize(ny, K);
      }
      SignalMotion sm;
      problem.signals()->motion(q, v, a, sm);
      const rom::RomEmbeddingMotion em = problem.rom()->embed_motion(sm.s, sm.sd, sm.sdd);
      g.rom_y.col(k) = em.y;
      g.rom_ydot.col(k) = em.ydot;
      g.rom_yddot.col(k) = em.yddot;
    }
    if (k == K - 1 && spec.base_type == robot::BaseType::kFloating) {
      // the touchdown state, the base in the stance foot's heading frame at its centre
      Eigen::VectorXd qt = q;
      qt.head<3>() = Rt * (q.head<3>() - foot);
      const Eigen::Quaterniond r = Eigen::Quaterniond(Rt) * Eigen::Quaterniond(q(6), q(3), q(4), q(5));
      qt.segment<4>(3) << r.x(), r.y(), r.z(), r.w();
      g.q_touchdown = qt;
      g.v_minus = v;
      g.v_plus = problem.layout().vplus.of(x);
    }
  }
  if (spec.feet[stance].name.find("right") != std::string::npos) {  // into the ROM's left support
    g.y.row(1) *= -1.0;
    g.ydot.row(1) *= -1.0;
    g.yddot.row(1) *= -1.0;
    g.step.y() *= -1.0;
    if (g.has_touchdown()) {
      g.q_touchdown = spec.mirror_q.apply(g.q_touchdown);
      g.v_minus = spec.mirror_v.apply(g.v_minus);
      g.v_plus = spec.mirror_v.apply(g.v_plus);
    }
  }
  return g;
}

GaitGrid read_gait_grid(const nlohmann::json& j, const nlohmann::json& task, const std::string& where) {
  GaitGrid g;
  const std::string at = where + "/grid";
  if (!j.is_object() || j.empty())
    throw InputError(at, "give at least one axis, e.g. {\"stride_length\": [0, 0.2, 0.4]}");
  const auto& known = control::GaitLibrary::parameters();
  for (const auto& name : known) {  // a fixed axis order: the order of parameters()
    if (!j.contains(name)) continue;
    const auto& a = j[name];
    if (!a.is_array() || a.empty() || !std::all_of(a.begin(), a.end(), [](const auto& x) { return x.is_number(); }))
      throw InputError(at + "/" + name, "must be a non-empty array of numbers");
    const auto v = a.get<std::vector<double>>();
    const auto& names = Task::parameter_names();
    const int p = static_cast<int>(std::find(names.begin(), names.end(), name) - names.begin());
    for (size_t i = 0; i < v.size(); ++i) {
      if (!std::isfinite(v[i]) || (i > 0 && !(v[i] > v[i - 1])))
        throw InputError(at + "/" + name, "must be finite and strictly increasing");
      if (const std::string why = Task::parameter_issue(p, v[i]); !why.empty())
        throw InputError(at + "/" + name + "/" + std::to_string(i), why);
    }
    g.axes.push_back({name, v});
  }
  for (auto it = j.begin(); it != j.end(); ++it)
    if (std::find(known.begin(), known.end(), it.key()) == known.end())
      throw InputError(at + "/" + it.key(),
                       "unknown axis (known: stride_length, turning_rate, ground_incline, pelvis_height)");
  g.base = Task::from_json(task.is_null() ? nlohmann::json::object() : task, where + "/task");
  return g;
}

std::vector<Task> GaitGrid::tasks() const {
  size_t n = 1;
  for (const auto& a : axes) n *= a.values.size();
  std::vector<Task> out;
  for (size_t i = 0; i < n; ++i) {
    Task t = base;
    size_t rest = i;
    for (int a = static_cast<int>(axes.size()) - 1; a >= 0; --a) {
      const auto& ax = axes[a];
      const double v = ax.values[rest % ax.values.size()];
      rest /= ax.values.size();
      for (int p = 0; p < Task::kNumParameters; ++p)
        if (ax.parameter == Task::parameter_names()[p]) t.set_parameter(p, v);
    }
    out.push_back(t);
  }
  return out;
}

std::vector<size_t> grid_neighbours(const std::vector<size_t>& dims, size_t i) {
  std::vector<size_t> stride(dims.size(), 1), out;
  for (int a = static_cast<int>(dims.size()) - 2; a >= 0; --a) stride[a] = stride[a + 1] * dims[a + 1];
  for (size_t a = 0; a < dims.size(); ++a) {
    const size_t k = (i / stride[a]) % dims[a];
    if (k > 0) out.push_back(i - stride[a]);
    if (k + 1 < dims[a]) out.push_back(i + stride[a]);
  }
  return out;
}

std::optional<control::GaitLibrary> build_gait_library(std::shared_ptr<const robot::Robot> robot,
                                                       std::shared_ptr<const rom::Rom> rom,
                                                       const WalkingOptions& options, optim::NlpSolver& solver,
                                                       const GaitGrid& grid, bool quiet, nlohmann::json& solves) {
  const std::vector<Task> tasks = grid.tasks();
  const size_t n = tasks.size();
  io::Progress progress("gait_library " + robot->spec().name, static_cast<long>(n), quiet);
  std::vector<control::Gait> gaits(n);
  std::vector<std::optional<WarmStart>> solved(n);  // each solved task's primal-dual solution
  std::optional<WarmStart> previous;
  const size_t first_record = solves.size();
  // The record of task i solved (or not) by `sol`; a solved task keeps its gait and solution.
  auto record = [&](size_t i, const WalkingProblem& problem, const WalkingSolution& sol, const std::string& start_kind,
                    int attempts) {
    nlohmann::json rom_y = nullptr;  // the ROM's own output y along the gait, beside its CoM
    if (sol.solved) {
      const Eigen::VectorXd nominal_q = NominalGait(problem).configurations();
      solved[i] = WarmStart::of(tasks[i], sol.result, nominal_q);
      gaits[i] = walking_gait(problem, sol.result.x);
      gaits[i].cost = sol.cost;
      rom_y = sol.to_json(problem)["trajectory"]["y"];
    }
    return nlohmann::json{{"task", tasks[i].to_json()},
                          {"rom_y", rom_y},
                          {"solved", sol.solved},
                          {"status", optim::to_string(sol.result.status)},
                          {"cost", sol.cost},
                          {"iterations", sol.result.iterations},
                          {"seconds", sol.solve_seconds},
                          {"start", start_kind},
                          {"attempts", attempts},
                          {"violation", sol.violation.max}};
  };
  int failed = 0;
  for (size_t i = 0; i < n; ++i) {
    WalkingProblem problem(robot, tasks[i], options, rom);
    NominalGait nominal(problem);
    const Eigen::VectorXd nominal_q = nominal.configurations();
    optim::NlpStart start = previous ? previous->start_for(problem, nominal_q) : optim::NlpStart(nominal.x());
    std::string start_kind = previous ? "neighbour" : "nominal gait";
    WalkingSolution sol = solve_walking(problem, solver, start);
    int attempts = 1;
    if (!sol.solved && previous) {  // a neighbour's start can lead astray: once more from the nominal gait
      sol = solve_walking(problem, solver, optim::NlpStart(nominal.x()));
      start_kind = "nominal gait (after the neighbour's start failed)";
      ++attempts;
    }
    solves.push_back(record(i, problem, sol, start_kind, attempts));
    if (sol.solved) previous = solved[i];
    else ++failed;
    std::ostringstream msg;
    msg << "task " << i << ": " << (sol.solved ? "solved" : optim::to_string(sol.result.status)) << ", cost "
        << sol.cost << ", " << sol.solve_seconds << " s";
    progress.update(static_cast<long>(i + 1), msg.str());
  }
  progress.finish();
  // Continuation over the grid: a failed task is solved again from each solved grid neighbour
  // (the nearest along its axis first), then, where that fails, through the task halfway to that
  // neighbour; rounds repeat while any task gets solved, so that solutions spread from the
  // solved region into a corner the first pass's row-major chain reached from far away.
  std::vector<size_t> dims;
  for (const auto& a : grid.axes) dims.push_back(a.values.size());
  auto parameter_index = [&](const std::string& name) {
    const auto& names = Task::parameter_names();
    return static_cast<int>(std::find(names.begin(), names.end(), name) - names.begin());
  };
  for (bool more = failed > 0; more;) {
    more = false;
    for (size_t i = 0; i < n; ++i) {
      if (solved[i]) continue;
      std::vector<std::pair<double, size_t>> near;  // (distance in units of the axis' span, neighbour)
      for (size_t j : grid_neighbours(dims, i)) {
        if (!solved[j]) continue;
        double d = 0;
        for (const auto& a : grid.axes) {
          const int p = parameter_index(a.parameter);
          const double span = a.values.back() - a.values.front();
          d += std::abs(tasks[i].parameter(p) - tasks[j].parameter(p)) / (span > 0 ? span : 1.0);
        }
        near.push_back({d, j});
      }
      std::sort(near.begin(), near.end());
      int attempts = solves[first_record + i]["attempts"].get<int>();
      for (const auto& [d, j] : near) {
        WalkingProblem problem(robot, tasks[i], options, rom);
        const Eigen::VectorXd nominal_q = NominalGait(problem).configurations();
        WalkingSolution sol = solve_walking(problem, solver, solved[j]->start_for(problem, nominal_q));
        ++attempts;
        std::string kind = "grid neighbour " + std::to_string(j) + " (retry)";
        if (!sol.solved) {  // through the task halfway to the neighbour
          Task mid = tasks[i];
          for (const auto& a : grid.axes) {
            const int p = parameter_index(a.parameter);
            mid.set_parameter(p, 0.5 * (tasks[i].parameter(p) + tasks[j].parameter(p)));
          }
          WalkingProblem half(robot, mid, options, rom);
          const WalkingSolution hs = solve_walking(half, solver, solved[j]->start_for(half, NominalGait(half).configurations()));
          ++attempts;
          if (hs.solved) {
            const WarmStart via = WarmStart::of(mid, hs.result, NominalGait(half).configurations());
            sol = solve_walking(problem, solver, via.start_for(problem, nominal_q));
            ++attempts;
            kind = "grid neighbour " + std::to_string(j) + " through the task halfway (retry)";
          }
        }
        if (!sol.solved) continue;
        solves[first_record + i] = record(i, problem, sol, kind, attempts);
        --failed;
        more = true;
        if (!quiet) std::fprintf(stderr, "gait_library: task %zu solved from %s\n", i, kind.c_str());
        break;
      }
      if (!solved[i]) solves[first_record + i]["attempts"] = attempts;
    }
  }
  if (failed > 0) return std::nullopt;
  control::GaitLibrary lib(grid.axes, std::move(gaits), "gait_library");
  lib.info = {{"robot", robot->spec().name},
              {"rom_origin", rom->origin},
              {"task", grid.base.to_json()},
              {"knots", options.knots}};
  return lib;
}

}  // namespace romopt::trajopt
