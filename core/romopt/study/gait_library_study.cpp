#include "romopt/study/gait_library_study.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <optional>
#include <sstream>

#include "romopt/common/error.h"
#include "romopt/io/plot.h"
#include "romopt/io/progress.h"
#include "romopt/multibody/multibody.h"
#include "romopt/optim/nlp_solver.h"
#include "romopt/robot/robot.h"
#include "romopt/trajopt/configuration_map.h"
#include "romopt/trajopt/lip_rom.h"
#include "romopt/trajopt/nominal_gait.h"
#include "romopt/trajopt/walking_solution.h"
#include "romopt/trajopt/warm_start.h"

namespace romopt::study {

namespace mb = romopt::multibody;
using namespace romopt::trajopt;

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
  }
  if (spec.feet[stance].name.find("right") != std::string::npos) {  // into the ROM's left support
    g.y.row(1) *= -1.0;
    g.ydot.row(1) *= -1.0;
    g.yddot.row(1) *= -1.0;
    g.step.y() *= -1.0;
  }
  return g;
}

namespace {

struct Grid {
  std::vector<control::GaitLibrary::Axis> axes;
  std::vector<Task> tasks;  ///< row-major over the axes, the last fastest
};

Grid read_grid(const nlohmann::json& j, const std::string& where) {
  Grid g;
  if (!j.is_object() || j.empty())
    throw InputError(where, "give at least one axis, e.g. {\"stride_length\": [0, 0.2, 0.4]}");
  const auto& known = control::GaitLibrary::parameters();
  for (const auto& name : known) {  // a fixed axis order: the order of parameters()
    if (!j.contains(name)) continue;
    const auto& a = j[name];
    if (!a.is_array() || a.empty() || !std::all_of(a.begin(), a.end(), [](const auto& x) { return x.is_number(); }))
      throw InputError(where + "/" + name, "must be a non-empty array of numbers");
    const auto v = a.get<std::vector<double>>();
    for (size_t i = 0; i < v.size(); ++i)
      if (!std::isfinite(v[i]) || (i > 0 && !(v[i] > v[i - 1])))
        throw InputError(where + "/" + name, "must be finite and strictly increasing");
    g.axes.push_back({name, v});
  }
  for (auto it = j.begin(); it != j.end(); ++it)
    if (std::find(known.begin(), known.end(), it.key()) == known.end())
      throw InputError(where + "/" + it.key(),
                       "unknown axis (known: stride_length, turning_rate, ground_incline, pelvis_height)");
  return g;
}

}  // namespace

StudySpec gait_library_study() {
  using plugin::OptionType;
  StudySpec s;
  s.name = "gait_library";
  s.description = "a ROM's own optimal gaits over a task grid (R3 trajectory optimization per task), for the "
                  "planner's regularization";
  s.sections = {{"robot", "robot", true, "the robot that walks"},
                {"solver", "nlp_solver", true, "the NLP solver of the trajectory optimization (e.g. ipopt)"}};
  s.settings = {
      {"rom", OptionType::kString, nullptr, "a ROM file, or \"lip\" (the LIP of the `lip` bases)"},
      {"lip", OptionType::kObject, nlohmann::json::object(),
       "bases of the LIP ROM: {\"embedding_order\": 2, \"dynamics_order\": 2}"},
      {"grid", OptionType::kObject, nullptr,
       "axes: {\"stride_length\": [m...], \"turning_rate\": [rad/s...], \"ground_incline\": [rad...], "
       "\"pelvis_height\": [m...]}, each strictly increasing"},
      {"task", OptionType::kObject, nlohmann::json::object(),
       "the parameters without an axis (duration: the controller's stride_duration)"},
      {"trajopt", OptionType::kObject, nlohmann::json::object(), "transcription and cost options (docs/trajopt.md)"},
      {"plot", OptionType::kBool, true, "draw the gaits"},
  };
  s.run = [](const experiment::Experiment& exp, io::ResultDir& out, const RunContext& ctx) -> int {
    std::shared_ptr<const robot::Robot> robot = exp.create<robot::Robot>("robot");
    auto solver = exp.create<optim::NlpSolver>("solver");
    const std::string at = exp.file + ":/settings";
    WalkingOptions options = WalkingOptions::defaults_for(*robot);
    options.apply_json(exp.settings["trajopt"], *robot, at + "/trajopt");
    const Task base = Task::from_json(exp.settings["task"], at + "/task");
    Grid grid = read_grid(exp.settings["grid"], at + "/grid");
    // the ROM
    const std::string rom_name = exp.settings["rom"].get<std::string>();
    std::shared_ptr<const rom::Rom> rom;
    if (rom_name == "lip") {
      rom = std::make_shared<const rom::Rom>(lip_rom(*robot, LipRomConfig::from_json(exp.settings["lip"], at + "/lip")));
    } else {
      std::filesystem::path path(rom_name);
      if (!std::filesystem::exists(path)) throw InputError(at + "/rom", "ROM file '" + rom_name + "' not found");
      rom = std::make_shared<const rom::Rom>(rom::Rom::load(path.string()));
      if (!rom->robot.empty() && rom->robot != robot->spec().name)
        throw InputError(at + "/rom", "this ROM is for robot '" + rom->robot + "', the experiment's robot is '" +
                                          robot->spec().name + "'");
    }
    // the tasks, row-major
    size_t n = 1;
    for (const auto& a : grid.axes) n *= a.values.size();
    for (size_t i = 0; i < n; ++i) {
      Task t = base;
      size_t rest = i;
      for (int a = static_cast<int>(grid.axes.size()) - 1; a >= 0; --a) {
        const auto& ax = grid.axes[a];
        const double v = ax.values[rest % ax.values.size()];
        rest /= ax.values.size();
        for (int p = 0; p < Task::kNumParameters; ++p)
          if (ax.parameter == Task::parameter_names()[p]) t.set_parameter(p, v);
      }
      grid.tasks.push_back(t);
    }
    for (size_t i = 0; i < n; ++i) WalkingProblem check(robot, grid.tasks[i], options, rom);  // bad tasks: before any solve

    io::Progress progress("gait_library " + robot->spec().name, static_cast<long>(n), ctx.quiet);
    std::vector<control::Gait> gaits;
    nlohmann::json solves = nlohmann::json::array();
    std::optional<WarmStart> previous;
    int failed = 0;
    for (size_t i = 0; i < n; ++i) {
      WalkingProblem problem(robot, grid.tasks[i], options, rom);
      NominalGait nominal(problem);
      const Eigen::VectorXd nominal_q = nominal.configurations();
      optim::NlpStart start = previous ? previous->start_for(problem, nominal_q) : optim::NlpStart(nominal.x());
      std::string start_kind = previous ? "neighbour" : "nominal gait";
      WalkingSolution sol = solve_walking(problem, *solver, start);
      if (!sol.solved && previous) {  // a neighbour's start can lead astray: once more from the nominal gait
        sol = solve_walking(problem, *solver, optim::NlpStart(nominal.x()));
        start_kind = "nominal gait (after the neighbour's start failed)";
      }
      control::Gait g;
      if (sol.solved) {
        previous = WarmStart::of(grid.tasks[i], sol.result, nominal_q);
        g = walking_gait(problem, sol.result.x);
        g.cost = sol.cost;
      } else {
        ++failed;
      }
      gaits.push_back(g);
      nlohmann::json rom_y = nullptr;  // the ROM's own output y along the gait, beside its CoM
      if (sol.solved) rom_y = sol.to_json(problem)["trajectory"]["y"];
      solves.push_back({{"task", grid.tasks[i].to_json()},
                        {"rom_y", rom_y},
                        {"solved", sol.solved},
                        {"status", optim::to_string(sol.result.status)},
                        {"cost", sol.cost},
                        {"iterations", sol.result.iterations},
                        {"seconds", sol.solve_seconds},
                        {"start", start_kind},
                        {"violation", sol.violation.max}});
      std::ostringstream msg;
      msg << "task " << i << ": " << (sol.solved ? "solved" : optim::to_string(sol.result.status)) << ", cost "
          << sol.cost << ", " << sol.solve_seconds << " s";
      progress.update(static_cast<long>(i + 1), msg.str());
    }
    progress.finish();
    nlohmann::json result = {{"schema", "romopt.gait_library_run/1"},
                             {"robot", robot->spec().name},
                             {"rom", rom_name},
                             {"options", options.to_json()},
                             {"solves", solves},
                             {"failed", failed}};
    out.write_json("result.json", result);
    if (failed > 0) {
      std::fprintf(stderr, "gait_library: %d of %zu tasks not solved (result.json); no library written\n", failed, n);
      return kExitStudyFailed;
    }
    control::GaitLibrary lib(grid.axes, std::move(gaits), at + "/grid");
    lib.info = {{"robot", robot->spec().name},
                {"rom", rom_name},
                {"rom_origin", rom->origin},
                {"experiment", exp.file},
                {"task", base.to_json()},
                {"knots", options.knots}};
    const nlohmann::json lj = lib.to_json();
    out.write_json("gait_library.json", lj);
    rom::Rom carried = *rom;
    carried.metadata["gait_library"] = lj;
    out.write_json("rom.json", carried.to_json());
    if (exp.settings["plot"].get<bool>()) io::run_plot("gait_library.py", {out.path("gait_library.json"), out.path("")});
    return 0;
  };
  return s;
}

}  // namespace romopt::study
