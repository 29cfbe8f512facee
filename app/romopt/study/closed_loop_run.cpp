#include "romopt/study/closed_loop_run.h"

#include <chrono>
#include <filesystem>

#include "romopt/common/error.h"
#include "romopt/io/json_file.h"
#include "romopt/io/result_dir.h"
#include "romopt/study/simulate_study.h"

namespace romopt::study {

namespace fs = std::filesystem;
using nlohmann::json;

ClosedLoopSettings parse_closed_loop(const json& j, const std::string& at) {
  ClosedLoopSettings c;
  if (!j.is_object()) throw InputError(at, "must be an object");
  for (auto it = j.begin(); it != j.end(); ++it) {
    const std::string k = it.key(), where = at + "/" + k;
    if (k == "duration" || k == "command_start" || k == "record_rate") {
      if (!it.value().is_number() || !(it.value().get<double>() > 0)) throw InputError(where, "must be a positive number");
      const double x = it.value().get<double>();
      (k == "duration" ? c.duration : k == "command_start" ? c.command_start : c.record_rate) = x;
    } else if (k == "keep_runs") {
      if (!it.value().is_boolean()) throw InputError(where, "must be true or false");
      c.keep_runs = it.value().get<bool>();
    } else if (k == "fall_height" || k == "speed_window" || k == "pelvis_height" || k == "gait_criteria" ||
               k == "initial_perturbation" || k == "proxy" || k == "pushes") {
      c.pass[k] = it.value();  // simulate checks these (its messages name the sub-run)
    } else {
      throw InputError(where, "unknown (known: duration, command_start, record_rate, keep_runs, fall_height, "
                              "speed_window, pelvis_height, gait_criteria, initial_perturbation, proxy, pushes)");
    }
  }
  if (!(c.duration > 2 * c.command_start)) throw InputError(at + "/duration", "must be longer than 2 × command_start");
  return c;
}

json closed_loop_experiment(const experiment::Experiment& exp, const ClosedLoopSettings& cl,
                            const json& controller_options, const trajopt::Task& t, const std::string& description) {
  json controller = {{"plugin", exp.section("controller").plugin}, {"options", exp.section("controller").options}};
  for (auto it = controller_options.begin(); it != controller_options.end(); ++it)
    controller["options"][it.key()] = it.value();
  const double v = t.stride_length / t.duration;
  json settings = cl.pass;
  settings["duration"] = cl.duration;
  settings["record_rate"] = cl.record_rate;
  settings["plot"] = false;
  settings["viewer_three_js"] = "../three.min.js";  // one copy for the kept runs' pages
  settings["terrain"] = t.ground_incline == 0.0 ? json{{"flat", 0.0}} : json{{"incline", t.ground_incline}};
  // stand, half the command from command_start, the whole command from 2 × command_start
  settings["commands"] = json::array({json{{"t", 0.0}},
                                      json{{"t", cl.command_start}, {"forward_velocity", 0.5 * v}, {"turning_rate", 0.5 * t.turning_rate}},
                                      json{{"t", 2 * cl.command_start}, {"forward_velocity", v}, {"turning_rate", t.turning_rate}}});
  // at the task's pelvis height, the height the ROM was trained and C1 solved at: stand there and keep it
  if (t.has_pelvis_height()) {
    if (!settings.contains("pelvis_height")) settings["pelvis_height"] = t.pelvis_height;
    for (auto& c : settings["commands"]) c["pelvis_height"] = t.pelvis_height;
  }
  return {{"study", "simulate"},
          {"description", description},
          {"robot", exp.raw.at("robot")},
          {"simulator", exp.raw.at("simulator")},
          {"controller", controller},
          {"settings", settings}};
}

json closed_loop_job(const json& in, bool keep) {
  json experiment = in.at("experiment");
  const std::string dir = in.at("dir").get<std::string>();
  const auto t0 = std::chrono::steady_clock::now();
  json r;
  {
    fs::create_directories(fs::path(dir).parent_path());
    io::ResultDir rd(dir);
    if (in.contains("controller_rom")) {  // the controller's ROM travels in the input: write it beside the run
      rd.write_json("rom.json", in.at("controller_rom"));
      experiment["controller"]["options"]["rom"] = rd.path("rom.json");
    }
    const std::string text = experiment.dump(2);
    const auto sub = study::parse_experiment(text, in.at("name").get<std::string>());
    rd.write_text("experiment.json", text);
    RunContext ctx;
    ctx.quiet = true;
    simulate_study().run(sub, rd, ctx);
    r = io::read_json_file(rd.path("result.json"));
    rd.commit();
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!keep) fs::remove_all(dir);
  json out = {{"fell", r.at("fell")}, {"fall_time", r.at("fall_time")}, {"speed", r.at("speed")},
              {"periodic_gait", r.at("periodic_gait")}, {"commands", r.at("commands")},
              {"planner_failures", r.at("planner_failures")}, {"wall_seconds", wall}};
  if (keep) out["dir"] = in.at("rel_dir");
  // how well the controller's ROM predicted the measured CoM acceleration (rom_mpc)
  if (r.contains("controller_statistics") && r["controller_statistics"].contains("rom_prediction_error"))
    out["rom_prediction_error"] = r["controller_statistics"]["rom_prediction_error"];
  if (r.at("fell").get<bool>()) {
    out["status"] = "failed";
    out["reason"] = "fell at t = " + r.at("fall_time").dump() + " s";
    out["cost"] = nullptr;
  } else if (r.at("periodic_gait").is_null()) {
    out["status"] = "failed";
    out["reason"] = "no periodic gait found";
    out["cost"] = nullptr;
  } else {
    out["status"] = "ok";
    out["cost"] = r["periodic_gait"]["torque_cost_per_second"];
    out["torque_cost"] = r["periodic_gait"]["torque_cost"];
    // per metre walked at the measured speed: a run that falls short of the commanded speed does
    // not look cheaper for it (none where it hardly walks forward)
    const double v = r["speed"].value("forward_velocity", 0.0), vc = r["speed"].value("command_forward_velocity", 0.0);
    out["cost_per_metre"] = vc > 0 && v > 0.05 * vc ? json(out["cost"].get<double>() / v) : json(nullptr);
  }
  return out;
}

}  // namespace romopt::study
