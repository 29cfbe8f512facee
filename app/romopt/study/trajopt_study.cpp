#include "romopt/study/trajopt_study.h"

#include <filesystem>
#include <iostream>
#include <optional>
#include <sstream>

#include "romopt/common/error.h"
#include "romopt/io/plot.h"
#include "romopt/io/progress.h"
#include "romopt/multibody/multibody.h"
#include "romopt/optim/nlp_solver.h"
#include "romopt/robot/robot.h"
#include "romopt/trajopt/lip_rom.h"
#include "romopt/trajopt/walking_solution.h"
#include "romopt/trajopt/warm_start.h"
#include "romopt/viewer/viewer.h"

namespace romopt::study {

namespace {

using namespace romopt::trajopt;
namespace mb = romopt::multibody;

std::vector<double> vec(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

/// CoM and feet reference points along the solved trajectory (for the plots).
nlohmann::json paths(const WalkingProblem& p, const Eigen::VectorXd& x) {
  const auto& model = p.robot().model();
  const auto& spec = p.robot().spec();
  const ConfigurationMap cm(model);
  mb::Data<double> d(model);
  nlohmann::json com = nlohmann::json::array(), feet = nlohmann::json::array();
  for (size_t f = 0; f < spec.feet.size(); ++f) feet.push_back(nlohmann::json::array());
  for (const auto& kn : p.layout().knots) {
    mb::forwardKinematics<double>(model, d, cm.normalized(kn.q.of(x)));
    com.push_back(vec(mb::centerOfMass<double>(model, d)));
    for (size_t f = 0; f < spec.feet.size(); ++f) {
      Eigen::Vector3d c = Eigen::Vector3d::Zero();
      for (const auto& pt : spec.feet[f].points) c += pt.point / static_cast<double>(spec.feet[f].points.size());
      feet[f].push_back(vec(mb::pointPosition<double>(model, d, model.frameId(spec.feet[f].frame), c)));
    }
  }
  return {{"com", com}, {"feet", feet}};
}

struct RomSetting {
  std::string name;  ///< "none", "lip" or the file as given
  std::string label; ///< R1 / R2 / R3
  std::shared_ptr<const rom::Rom> rom;
};

std::vector<RomSetting> rom_settings(const experiment::Experiment& exp, const robot::Robot& robot) {
  const auto& s = exp.settings["rom"];
  std::vector<std::string> names;
  const std::string at = exp.file + ":/settings/rom";
  if (s.is_string()) names.push_back(s.get<std::string>());
  else if (s.is_array())
    for (size_t i = 0; i < s.size(); ++i) {
      if (!s[i].is_string()) throw InputError(at + "/" + std::to_string(i), "must be \"none\", \"lip\" or a ROM file");
      names.push_back(s[i].get<std::string>());
    }
  if (names.empty()) throw InputError(at, "give \"none\", \"lip\", a ROM file, or a list of these");
  const LipRomConfig cfg = LipRomConfig::from_json(exp.settings["lip"], exp.file + ":/settings/lip");
  std::vector<RomSetting> out;
  for (const auto& n : names) {
    if (n == "none") {
      out.push_back({n, "R1", nullptr});
    } else if (n == "lip") {
      out.push_back({n, "R2", std::make_shared<const rom::Rom>(lip_rom(robot, cfg))});
    } else {
      std::filesystem::path path(n);
      if (path.is_relative()) path = std::filesystem::path(exp.file).parent_path() / path;
      if (!std::filesystem::exists(path)) throw InputError(at, "ROM file '" + path.string() + "' not found");
      auto r = std::make_shared<const rom::Rom>(rom::Rom::load(path.string()));
      if (!r->robot.empty() && r->robot != robot.spec().name)
        throw InputError(path.string(), "this ROM is for robot '" + r->robot + "', the experiment's robot is '" +
                                            robot.spec().name + "'");
      out.push_back({n, "R3", r});
    }
  }
  return out;
}

/// The settings as the run uses them: read and checked before anything is solved.
struct TrajoptInput {
  std::shared_ptr<const robot::Robot> robot;
  std::shared_ptr<optim::NlpSolver> solver;
  WalkingOptions options;
  std::vector<Task> tasks;
  std::vector<RomSetting> roms;
  bool warm = true, shift = true;
};

TrajoptInput read_trajopt(const experiment::Experiment& exp) {
  TrajoptInput in;
  in.robot = exp.create<robot::Robot>("robot");
  in.solver = exp.create<optim::NlpSolver>("solver");
  in.options = WalkingOptions::defaults_for(*in.robot);
  in.options.apply_json(exp.settings["trajopt"], *in.robot, exp.file + ":/settings/trajopt");
  const auto& ts = exp.settings["tasks"];
  for (size_t i = 0; i < ts.size(); ++i)
    in.tasks.push_back(Task::from_json(ts[i], exp.file + ":/settings/tasks/" + std::to_string(i)));
  if (in.tasks.empty()) throw InputError(exp.file + ":/settings/tasks", "give at least one task");
  in.roms = rom_settings(exp, *in.robot);
  // each problem's own checks (the robot, the options, a ROM's inputs) do not depend on the task
  for (const RomSetting& r : in.roms) WalkingProblem check(in.robot, in.tasks.front(), in.options, r.rom);
  in.warm = exp.settings["warm_start"].get<bool>();
  in.shift = exp.settings["warm_start_shift"].get<bool>();
  return in;
}

}  // namespace

StudySpec trajopt_study() {
  using plugin::OptionType;
  StudySpec s;
  s.name = "trajopt";
  s.description = "one walking stride per task by DIRCON, with no ROM (R1), the LIP (R2) or a ROM file (R3)";
  s.sections = {{"robot", "robot", true, "the robot that walks"},
                {"solver", "nlp_solver", true, "the NLP solver of the trajectory optimization (e.g. ipopt)"}};
  s.settings = {
      {"tasks", OptionType::kArray, nlohmann::json::array({nlohmann::json::object()}),
       "tasks: objects with stride_length, pelvis_height, ground_incline, turning_rate, duration "
       "(missing: 0, free, 0, 0, 0.35 s)"},
      {"rom", OptionType::kAny, "none", "\"none\" (R1), \"lip\" (R2), a ROM file (R3), or a list of these"},
      {"lip", OptionType::kObject, nlohmann::json::object(),
       "bases of the LIP ROM: {\"embedding_order\": 2, \"dynamics_order\": 2} (0: the LIP's features only)"},
      {"trajopt", OptionType::kObject, nlohmann::json::object(),
       "transcription and cost options (docs/trajopt.md): knots, weights{u,v,vdot,...}, friction, "
       "swing_clearance, cop_margin, periodic_q_tolerance, periodic_v_tolerance, stance_foot"},
      {"warm_start", OptionType::kBool, true,
       "start each task from the previous task's solution of the same ROM setting"},
      {"warm_start_shift", OptionType::kBool, true,
       "move a warm start's knot configurations by the nominal gait's change between the two tasks "
       "(docs/trajopt.md)"},
      {"plot", OptionType::kBool, true, "draw a figure per solve"},
  };
  s.check = [](const experiment::Experiment& exp) { (void)read_trajopt(exp); };
  s.run = [](const experiment::Experiment& exp, io::ResultDir& out, const RunContext& ctx) -> int {
    const TrajoptInput in = read_trajopt(exp);
    const std::shared_ptr<const robot::Robot> robot = in.robot;
    const auto solver = in.solver;
    const WalkingOptions& options = in.options;
    const std::vector<Task>& tasks = in.tasks;
    const auto& roms = in.roms;
    const bool warm = in.warm, shift = in.shift;

    io::Progress progress("trajopt " + robot->spec().name, static_cast<long>(tasks.size() * roms.size()), ctx.quiet);
    nlohmann::json solves = nlohmann::json::array();
    std::vector<std::optional<WarmStart>> previous(roms.size());
    std::vector<viewer::Scene> scenes(tasks.size());  // per task: its solved strides
    int failed = 0;
    long done = 0;
    for (size_t t = 0; t < tasks.size(); ++t) {
      double full_cost = -1;
      for (size_t r = 0; r < roms.size(); ++r) {
        WalkingProblem problem(robot, tasks[t], options, roms[r].rom);
        optim::NlpStart start;
        std::string start_kind = "nominal gait";
        NominalGait nominal(problem);
        // this task's nominal configurations: the move of its start, and of the next task's
        const Eigen::VectorXd nominal_q = shift ? nominal.configurations() : Eigen::VectorXd();
        if (warm && previous[r] && previous[r]->fits(problem)) {
          start = previous[r]->start_for(problem, nominal_q);
          start_kind = nominal_q.size() > 0 && previous[r]->nominal_q.size() > 0 ? "previous task, shifted"
                                                                                 : "previous task";
        } else {
          start = optim::NlpStart(nominal.x());
        }
        const WalkingSolution sol = solve_walking(problem, *solver, start);
        nlohmann::json j = sol.to_json(problem);
        j["task"] = tasks[t].to_json();
        j["task_index"] = t;
        j["rom"] = roms[r].name;
        j["setting"] = roms[r].label;
        j["start"] = start_kind;
        if (sol.solved) {
          previous[r] = WarmStart::of(tasks[t], sol.result, nominal_q);
          if (!roms[r].rom) full_cost = sol.cost;
          j["paths"] = paths(problem, sol.result.x);
          viewer::Motion m = viewer::stride_motion(
              problem, sol.result.x,
              roms[r].label + " " +
                  (roms[r].name == "none"  ? std::string("full model")
                   : roms[r].name == "lip" ? std::string("LIP")
                                           : std::filesystem::path(roms[r].name).stem().string()));
          m.info = {{"cost", sol.cost}};
          scenes[t].motions.push_back(std::move(m));
          scenes[t].terrain = viewer::stride_terrain(problem);
        } else {
          ++failed;
        }
        if (sol.solved && full_cost > 0) j["cost_ratio_to_full_model"] = sol.cost / full_cost;
        solves.push_back(std::move(j));
        std::ostringstream msg;
        msg << "task " << t << " " << roms[r].label << ": " << (sol.solved ? "solved" : optim::to_string(sol.result.status))
            << ", cost " << sol.cost << ", " << sol.solve_seconds << " s";
        progress.update(++done, msg.str());
      }
    }
    progress.finish();
    const auto& spec = robot->spec();
    nlohmann::json actuators = nlohmann::json::array();
    for (const auto& a : spec.actuators) actuators.push_back(a.name);
    std::vector<std::string> feet;
    for (const auto& f : spec.feet) feet.push_back(f.name);
    out.write_json("result.json", {{"schema", "romopt.trajopt/1"},
                                   {"robot", spec.name},
                                   {"q_names", spec.q_names},
                                   {"v_names", spec.v_names},
                                   {"actuators", actuators},
                                   {"feet", feet},
                                   {"options", options.to_json()},
                                   {"solves", solves},
                                   {"failed", failed}});
    // the viewer: viewer.html for the first task, viewer_task<i>.html for the others
    for (size_t t = 0; t < tasks.size(); ++t) {
      if (scenes[t].motions.empty()) continue;
      scenes[t].title = "trajopt " + spec.name + ": task " + std::to_string(t) + " " + tasks[t].to_json().dump();
      viewer::write_viewer(out.path(t == 0 ? "viewer.html" : "viewer_task" + std::to_string(t) + ".html"), *robot,
                           scenes[t]);
    }
    if (exp.settings["plot"].get<bool>() && failed < static_cast<int>(solves.size()))
      io::run_plot("trajopt.py", {out.path("result.json"), out.path("")});
    if (failed == static_cast<int>(solves.size()))
      std::cerr << "trajopt: no task was solved (see result.json)\n";
    return failed > 0 ? kExitStudyFailed : 0;
  };
  return s;
}

}  // namespace romopt::study
