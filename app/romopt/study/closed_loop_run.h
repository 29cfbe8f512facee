#pragma once
// One closed-loop run of a task (C2): the `simulate` experiment that stands the robot, ramps the
// task's command in and measures its periodic gait, and the job that runs it. Shared by the
// `evaluate` study (C2 landscapes) and model optimization's closed-loop validation.
#include <nlohmann/json.hpp>
#include <string>

#include "romopt/experiment/experiment.h"
#include "romopt/trajopt/task.h"

namespace romopt::study {

struct ClosedLoopSettings {
  double duration = 12.0, command_start = 1.5, record_rate = 20.0;
  bool keep_runs = true;
  nlohmann::json pass = nlohmann::json::object();  ///< settings handed to simulate unchanged
};

/// {duration, command_start, record_rate, keep_runs, fall_height, speed_window, pelvis_height,
/// gait_criteria, initial_perturbation}; `at` is the JSON pointer of the object (for the messages).
ClosedLoopSettings parse_closed_loop(const nlohmann::json& j, const std::string& at);

/// The `simulate` experiment of task `t`: `exp`'s robot, simulator and controller sections, the
/// controller's options overridden by `controller_options` (e.g. {"rom": file}); stand, half the
/// command from command_start, the whole command from 2 × command_start, on the task's incline.
nlohmann::json closed_loop_experiment(const experiment::Experiment& exp, const ClosedLoopSettings& cl,
                                      const nlohmann::json& controller_options, const trajopt::Task& t,
                                      const std::string& description);

/// A job (exec::Job) that runs one closed-loop experiment, written to in["dir"].
///   in:  {experiment, name, dir, rel_dir, controller_rom?: a ROM file's JSON, written into the run's folder
///        and made the controller's "rom" (so the job does not depend on files of the caller)}
///   out: {status, cost (torque per second), cost_per_metre (at the measured forward speed; null
///         below 5 % of the commanded one), torque_cost, fell, fall_time, reason?, speed, periodic_gait, commands,
///         planner_failures, wall_seconds, dir? (rel_dir, when kept), rom_prediction_error?}
nlohmann::json closed_loop_job(const nlohmann::json& in, bool keep);

}  // namespace romopt::study
