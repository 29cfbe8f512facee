#include "romopt/study/gait_library_study.h"

#include <algorithm>
#include <Eigen/Geometry>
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

using namespace romopt::trajopt;

namespace {

/// The settings as the run uses them: read and checked before anything is solved.
struct GaitLibraryInput {
  std::shared_ptr<const robot::Robot> robot;
  std::shared_ptr<optim::NlpSolver> solver;
  WalkingOptions options;
  GaitGrid grid;
  std::string rom_name;
  std::shared_ptr<const rom::Rom> rom;
};

GaitLibraryInput read_gait_library(const experiment::Experiment& exp) {
  GaitLibraryInput in;
  in.robot = exp.create<robot::Robot>("robot");
  in.solver = exp.create<optim::NlpSolver>("solver");
  const std::string at = exp.file + ":/settings";
  in.options = WalkingOptions::defaults_for(*in.robot);
  in.options.apply_json(exp.settings["trajopt"], *in.robot, at + "/trajopt");
  in.grid = read_gait_grid(exp.settings["grid"], exp.settings["task"], at);
  in.rom_name = exp.settings["rom"].get<std::string>();
  if (in.rom_name == "lip") {
    in.rom = std::make_shared<const rom::Rom>(lip_rom(*in.robot, LipRomConfig::from_json(exp.settings["lip"], at + "/lip")));
  } else {
    if (!std::filesystem::exists(in.rom_name)) throw InputError(at + "/rom", "ROM file '" + in.rom_name + "' not found");
    in.rom = std::make_shared<const rom::Rom>(rom::Rom::load(in.rom_name));
    if (!in.rom->robot.empty() && in.rom->robot != in.robot->spec().name)
      throw InputError(at + "/rom", "this ROM is for robot '" + in.rom->robot + "', the experiment's robot is '" +
                                        in.robot->spec().name + "'");
  }
  // the problem's own checks (the robot, the options, the ROM's inputs) do not depend on the task,
  // whose values read_gait_grid checked
  WalkingProblem check(in.robot, in.grid.tasks().front(), in.options, in.rom);
  return in;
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
  s.check = [](const experiment::Experiment& exp) { (void)read_gait_library(exp); };
  s.run = [](const experiment::Experiment& exp, io::ResultDir& out, const RunContext& ctx) -> int {
    const GaitLibraryInput in = read_gait_library(exp);
    const std::shared_ptr<const robot::Robot> robot = in.robot;
    const auto solver = in.solver;
    const WalkingOptions& options = in.options;
    const GaitGrid& grid = in.grid;
    const std::string& rom_name = in.rom_name;
    const std::shared_ptr<const rom::Rom> rom = in.rom;
    const std::vector<Task> tasks = grid.tasks();

    nlohmann::json solves = nlohmann::json::array();
    std::optional<control::GaitLibrary> lib = build_gait_library(robot, rom, options, *solver, grid, ctx.quiet, solves);
    int failed = 0;
    for (const auto& rec : solves) failed += !rec["solved"].get<bool>();
    out.write_json("result.json", {{"schema", "romopt.gait_library_run/1"},
                                   {"robot", robot->spec().name},
                                   {"rom", rom_name},
                                   {"options", options.to_json()},
                                   {"solves", solves},
                                   {"failed", failed}});
    if (!lib) {
      std::fprintf(stderr, "gait_library: %d of %zu tasks not solved (result.json); no library written\n", failed,
                   tasks.size());
      return kExitStudyFailed;
    }
    lib->info["rom"] = rom_name;
    lib->info["experiment"] = exp.file;
    const nlohmann::json lj = lib->to_json();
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
