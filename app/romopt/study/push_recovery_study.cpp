#include "romopt/study/push_recovery_study.h"

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include "romopt/common/error.h"
#include "romopt/io/plot.h"
#include "romopt/study/simulate_study.h"

namespace romopt::study {

namespace {

/// One ROM's run at one impulse: the `simulate` experiment it is.
struct PushRun {
  std::string name, rom, dir;
  int rom_index = 0;
  double impulse = 0;
  experiment::Experiment sub;
};

std::vector<PushRun> push_runs(const experiment::Experiment& exp) {
  const auto& st = exp.settings;
  const std::string at = exp.file + ":/settings";
  // the impulses: magnitudes, increasing, so that "survived every smaller one" reads off the list
  const auto& imp = st["impulses"];
  if (imp.empty()) throw InputError(at + "/impulses", "list at least one impulse (N·s)");
  std::vector<double> impulses;
  for (size_t i = 0; i < imp.size(); ++i) {
    const std::string w = at + "/impulses/" + std::to_string(i);
    if (!imp[i].is_number() || !(imp[i].get<double>() >= 0) || !(imp[i].get<double>() <= 1e4))
      throw InputError(w, "must be an impulse in [0, 1e4] N·s (got " + imp[i].dump() + ")");
    impulses.push_back(imp[i].get<double>());
    if (i > 0 && !(impulses[i] > impulses[i - 1])) throw InputError(w, "the impulses must increase");
  }
  // the push: simulate's push without its force, and a direction
  nlohmann::json push = st["push"];
  if (!push.is_object()) throw InputError(at + "/push", "expected {\"t\": s, \"duration\": s, \"direction\": [x, y, z], ...}");
  for (const char* k : {"force", "impulse"})
    if (push.contains(k))
      throw InputError(at + "/push/" + std::string(k), "the impulses come from `impulses` along `direction`: leave it out");
  Eigen::Vector3d dir(0, 1, 0);
  if (push.contains("direction")) {
    const auto& d = push["direction"];
    bool ok = d.is_array() && d.size() == 3;
    for (size_t k = 0; ok && k < 3; ++k) ok = d[k].is_number() && std::isfinite(d[k].get<double>());
    if (ok) dir = Eigen::Vector3d(d[0].get<double>(), d[1].get<double>(), d[2].get<double>());
    if (!ok || dir.norm() < 1e-9) throw InputError(at + "/push/direction", "expected a nonzero vector [x, y, z]");
    dir.normalize();
    push.erase("direction");
  }
  if (!push.contains("frame")) push["frame"] = "heading";
  // the run: simulate's settings, without their own pushes
  const nlohmann::json& base = st["simulate"];
  if (!base.is_object()) throw InputError(at + "/simulate", "expected the simulate study's settings");
  for (const char* k : {"pushes", "plot"})
    if (base.contains(k)) throw InputError(at + "/simulate/" + std::string(k), "set by the push_recovery study: leave it out");

  const auto& roms = st["roms"];
  if (!roms.is_array() || roms.empty()) throw InputError(at + "/roms", "list at least one ROM");
  std::vector<PushRun> out;
  for (size_t r = 0; r < roms.size(); ++r) {
    const auto& rj = roms[r];
    const std::string w = at + "/roms/" + std::to_string(r);
    if (!rj.is_object() || (rj.contains("rom") && !rj["rom"].is_string()) || (!rj.contains("rom") && !rj.contains("name")))
      throw InputError(w, "expected {\"name\": label, \"rom\": \"lip\" or a ROM file, \"controller\": {options}} "
                          "(without a rom, a name: the controller's options as they are)");
    for (auto it = rj.begin(); it != rj.end(); ++it)
      if (it.key() != "name" && it.key() != "rom" && it.key() != "controller")
        throw InputError(w + "/" + it.key(), "unknown key (known: name, rom, controller)");
    if (rj.contains("name") && !rj["name"].is_string()) throw InputError(w + "/name", "expected a string (the run's label)");
    if (rj.contains("controller") && !rj["controller"].is_object())
      throw InputError(w + "/controller", "expected the controller's options to change for this ROM");
    const std::string rom = rj.value("rom", std::string());
    const std::string name = rj.value("name", rom);
    nlohmann::json controller = exp.raw.at("controller");
    if (!controller.contains("options")) controller["options"] = nlohmann::json::object();
    if (rj.contains("controller")) controller["options"].merge_patch(rj["controller"]);
    if (!rom.empty()) controller["options"]["rom"] = rom;
    for (double j : impulses) {
      nlohmann::json p = push;
      p["impulse"] = {j * dir.x(), j * dir.y(), j * dir.z()};
      nlohmann::json settings = base;
      settings["pushes"] = nlohmann::json::array({p});
      settings["plot"] = false;
      std::ostringstream label;
      label << name << " " << j << " Ns";
      const nlohmann::json e = {{"study", "simulate"},
                                {"description", "push_recovery: " + label.str()},
                                {"robot", exp.raw.at("robot")},
                                {"simulator", exp.raw.at("simulator")},
                                {"controller", controller},
                                {"settings", settings}};
      std::ostringstream dir_name;
      dir_name << folder_name(name) << "/impulse_" << j;
      out.push_back({name, rom, dir_name.str(), static_cast<int>(r), j,
                     study::parse_experiment(e.dump(), exp.file + " (roms/" + std::to_string(r) + ", impulse " +
                                                           std::to_string(j) + " N·s)")});
    }
  }
  return out;
}

}  // namespace

StudySpec push_recovery_study() {
  using plugin::OptionType;
  StudySpec s;
  s.name = "push_recovery";
  s.description = "robustness: each ROM walks a simulate run once per impulse, pushed once; the largest impulse each "
                  "survives (docs/sims.md, \"Pushes\")";
  s.sections = {{"robot", "robot", true, "the robot"},
                {"simulator", "simulator", true, "the physics engine"},
                {"controller", "controller", true, "the walking controller (rom_mpc); its \"rom\" option is set per ROM"}};
  s.settings = {
      {"roms", OptionType::kArray, nlohmann::json::array({{{"name", "LIP"}, {"rom", "lip"}}}),
       "[{\"name\": label, \"rom\": \"lip\" | ROM file (the controller's rom option; none: as it is), \"controller\": "
       "{options for this entry}}, ...]"},
      {"impulses", OptionType::kArray, nlohmann::json::array({0, 5, 10, 15, 20, 25, 30}),
       "the push's impulse magnitudes, N·s, increasing"},
      {"push", OptionType::kObject, nlohmann::json{{"t", 4.0}, {"duration", 0.1}, {"direction", {0, 1, 0}}},
       "simulate's push without its force: {\"t\": s, \"duration\": s, \"direction\": [x, y, z] (unit; default "
       "[0, 1, 0]: to the left), \"frame\": \"heading\" (default) | \"world\", \"body\": name, \"after_touchdown\": s, "
       "\"foot\": name}"},
      {"simulate", OptionType::kObject, nlohmann::json::object(),
       "the simulate study's settings of every run (duration, commands, terrain, proxy, ...; not pushes or plot)"},
      {"stop_at_first_fall", OptionType::kBool, true, "a ROM's larger impulses are not run once it has fallen"},
      {"plot", OptionType::kBool, true, "draw push_recovery.png"},
  };
  s.check = [](const experiment::Experiment& exp) {
    std::vector<experiment::Experiment> subs;
    for (const PushRun& r : push_runs(exp)) subs.push_back(r.sub);
    check_simulate_runs(subs);
  };
  s.run = [](const experiment::Experiment& exp, io::ResultDir& out, const RunContext& ctx) -> int {
    const StudySpec sim = simulate_study();
    const bool stop_at_first_fall = exp.settings["stop_at_first_fall"].get<bool>();
    const std::vector<PushRun> runs = push_runs(exp);
    nlohmann::json results = nlohmann::json::array();
    std::vector<bool> fallen;
    for (const PushRun& r : runs) {
      if (fallen.size() <= static_cast<size_t>(r.rom_index)) fallen.resize(r.rom_index + 1, false);
      if (stop_at_first_fall && fallen[r.rom_index]) continue;
      io::ResultDir sub(out.path(r.dir));
      (void)sim.run(r.sub, sub, ctx);
      sub.commit();
      const nlohmann::json res = nlohmann::json::parse(std::ifstream(out.path(r.dir + "/result.json")));
      const bool fell = res["fell"].get<bool>();
      const nlohmann::json& push = res["pushes"][0];
      // a push the run did not reach (it fell before) is no push survived
      const bool pushed = !push["start"].is_null() || r.impulse == 0;
      const bool survived = !fell && pushed;
      if (!survived) fallen[r.rom_index] = true;
      if (!ctx.quiet)
        std::fprintf(stderr, "push_recovery: %s, %g N·s: %s\n", r.name.c_str(), r.impulse,
                     survived ? "walked on" : fell ? "fell" : "not pushed");
      results.push_back({{"name", r.name},
                         {"rom", r.rom},
                         {"impulse", r.impulse},
                         {"dir", r.dir},
                         {"survived", survived},
                         {"fell", fell},
                         {"fall_time", res["fall_time"]},
                         {"push", push},
                         {"planner_failures", res["planner_failures"]},
                         {"speed", res["speed"]},
                         {"min_pelvis_height", res["min_pelvis_height"]}});
    }
    // per ROM: the largest impulse survived with every smaller one, and the first that was not
    nlohmann::json summary = nlohmann::json::array();
    std::ostringstream csv;
    csv << "name,rom,impulse_Ns,survived,fall_time_s,push_start_s\n";
    for (const auto& r : results)
      csv << r["name"].get<std::string>() << "," << r["rom"].get<std::string>() << "," << r["impulse"].get<double>() << ","
          << (r["survived"].get<bool>() ? 1 : 0) << "," << (r["fall_time"].is_number() ? r["fall_time"].dump() : "")
          << "," << (r["push"]["start"].is_number() ? r["push"]["start"].dump() : "") << "\n";
    for (size_t k = 0; k < fallen.size(); ++k) {
      nlohmann::json largest = nullptr, first_fail = nullptr;
      std::string name, rom;
      for (const PushRun& pr : runs) {
        if (pr.rom_index != static_cast<int>(k)) continue;
        name = pr.name;
        rom = pr.rom;
        const auto it = std::find_if(results.begin(), results.end(),
                                     [&](const nlohmann::json& r) { return r["dir"] == pr.dir; });
        if (it == results.end()) break;  // not run: beyond the first failure
        if (!(*it)["survived"].get<bool>()) {
          first_fail = pr.impulse;
          break;
        }
        largest = pr.impulse;
      }
      summary.push_back({{"name", name}, {"rom", rom}, {"largest_survived", largest}, {"first_failed", first_fail}});
      if (!ctx.quiet)
        std::fprintf(stderr, "push_recovery: %s survives up to %s N·s%s\n", name.c_str(),
                     largest.is_null() ? "none" : largest.dump().c_str(),
                     first_fail.is_null() ? " (every impulse)" : (", falls at " + first_fail.dump() + " N·s").c_str());
    }
    out.write_text("push_recovery.csv", csv.str());
    out.write_json("result.json", {{"schema", "romopt.push_recovery/1"},
                                   {"push", exp.settings["push"]},
                                   {"impulses", exp.settings["impulses"]},
                                   {"runs", results},
                                   {"summary", summary}});
    if (exp.settings["plot"].get<bool>()) io::run_plot("push_recovery.py", {out.dir(), out.path("push_recovery.png")});
    return 0;
  };
  return s;
}

}  // namespace romopt::study
