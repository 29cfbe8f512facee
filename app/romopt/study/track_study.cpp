#include "romopt/study/track_study.h"

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include "romopt/common/error.h"
#include "romopt/control/path_follower.h"
#include "romopt/experiment/experiment.h"
#include "romopt/io/plot.h"
#include "romopt/study/simulate_study.h"
#include "romopt/viewer/viewer.h"

namespace romopt::study {

namespace {

double num(const nlohmann::json& j, const char* key, double def, const std::string& where) {
  if (!j.contains(key)) return def;
  if (!j[key].is_number()) throw InputError(where + "/" + key, "expected a number");
  return j[key].get<double>();
}

}  // namespace

Course build_course(const nlohmann::json& course, const std::string& where) {
  if (!course.is_object() || !course.contains("segments") || !course["segments"].is_array())
    throw InputError(where, "expected {\"width\": m, \"segments\": [...]}");
  for (auto it = course.begin(); it != course.end(); ++it)
    if (it.key() != "width" && it.key() != "segments" && it.key() != "pad" && it.key() != "arc_tile" &&
        it.key() != "start" && it.key() != "heading")
      throw InputError(where + "/" + it.key(), "unknown key (known: width, pad, arc_tile, start, heading, segments)");
  const double width = num(course, "width", 2.0, where), pad = num(course, "pad", 1.5, where);
  const double arc_tile = num(course, "arc_tile", 10.0 * M_PI / 180.0, where);
  if (!(width > 0)) throw InputError(where + "/width", "must be positive");
  if (!(pad >= 0)) throw InputError(where + "/pad", "must be >= 0");
  if (!(arc_tile > 0.01 && arc_tile <= M_PI / 4)) throw InputError(where + "/arc_tile", "must be within (0.01, π/4] rad");
  Course c;
  // the path: the segments without the course's own keys
  nlohmann::json path = {{"segments", nlohmann::json::array()}};
  if (course.contains("start")) path["start"] = course["start"];
  if (course.contains("heading")) path["heading"] = course["heading"];
  for (const auto& g : course["segments"]) {
    nlohmann::json p = g;
    if (p.is_object()) p.erase("slope"), p.erase("row");
    path["segments"].push_back(p);
  }
  const control::Path P = control::Path::from_json(path, where, {});
  c.path = P.to_json();
  // rows
  c.rows = nlohmann::json::array();
  for (size_t i = 0; i < course["segments"].size(); ++i) {
    const auto& g = course["segments"][i];
    std::string row = P.segments()[i].name;
    if (g.contains("row")) {
      if (!g["row"].is_string()) throw InputError(where + "/segments/" + std::to_string(i) + "/row", "expected a string");
      row = g["row"].get<std::string>();
    }
    if (c.rows.empty() || c.rows.back()["name"] != row) c.rows.push_back({{"name", row}, {"segments", nlohmann::json::array()}});
    c.rows.back()["segments"].push_back(i);
  }
  // the tiles
  const double hw = 0.5 * width;
  c.terrain.planes.clear();
  auto tile = [&](const Eigen::Vector2d& a, const Eigen::Vector2d& b, double za, double grade, double ha, double hb,
                  double wa_in, double wb_in) {
    // a quad from the cross-section at a (heading ha) to the one at b (heading hb); the plane
    // rises by `grade` along the direction of the chord a→b, through (a, za)
    const Eigen::Vector2d na(-std::sin(ha), std::cos(ha)), nb(-std::sin(hb), std::cos(hb));
    terrain::TerrainPlane p;
    Eigen::Vector2d t = b - a;
    t.normalize();
    p.point = Eigen::Vector3d(a.x(), a.y(), za);
    p.normal = Eigen::Vector3d(-grade * t.x(), -grade * t.y(), 1.0).normalized();
    p.region = {a - wa_in * na, b - wb_in * nb, b + wb_in * nb, a + wa_in * na};
    c.terrain.planes.push_back(std::move(p));
  };
  double z = 0;
  const auto& S = P.segments();
  // the start pad
  if (pad > 0) {
    const Eigen::Vector2d a = S.front().start, t(std::cos(S.front().heading), std::sin(S.front().heading));
    tile(a - pad * t, a, 0.0, 0.0, S.front().heading, S.front().heading, hw, hw);
  }
  for (size_t i = 0; i < S.size(); ++i) {
    const auto& g = S[i];
    const auto& cj = course["segments"][i];
    const std::string w = where + "/segments/" + std::to_string(i);
    double grade = 0;
    if (cj.contains("slope")) {
      if (!cj["slope"].is_number()) throw InputError(w + "/slope", "expected a number (rise over run)");
      grade = cj["slope"].get<double>();
      if (g.turn != 0.0 && grade != 0.0) throw InputError(w + "/slope", "only a straight may be inclined");
      if (!(std::abs(grade) < 2.0)) throw InputError(w + "/slope", "must be within ±2 (63°)");
    }
    if (g.turn == 0.0) {
      const Eigen::Vector2d a = g.start, b = P.point(g.s0 + g.length);
      tile(a, b, z, grade, g.heading, g.heading, hw, hw);
      z += grade * g.length;
    } else {
      if (g.radius() <= hw + 0.05)
        throw InputError(w + "/radius", "must exceed half the course width (" + std::to_string(hw) + " m) by 5 cm");
      const int n = std::max(1, static_cast<int>(std::ceil(std::abs(g.turn) / arc_tile - 1e-9)));
      for (int k = 0; k < n; ++k) {
        const double s0 = g.s0 + g.length * k / n, s1 = g.s0 + g.length * (k + 1) / n;
        tile(P.point(s0), P.point(s1), z, 0.0, P.heading(s0), P.heading(s1), hw, hw);
      }
    }
  }
  if (pad > 0) {
    const double h = P.heading(P.length());
    const Eigen::Vector2d a = P.point(P.length()), t(std::cos(h), std::sin(h));
    tile(a, a + pad * t, z, 0.0, h, h, hw, hw);
  }
  c.terrain.validate(where + " (its ground)");
  return c;
}

namespace {

/// One ROM's run of the course: its `roms` entry and the `simulate` experiment that walks it.
struct TrackRun {
  nlohmann::json entry;
  std::string name;
  double speed_scale = 1;
  experiment::Experiment sub;  ///< checked by the simulate study's check
};

std::vector<TrackRun> track_runs(const experiment::Experiment& exp, const Course& course) {
  const auto& st = exp.settings;
  const std::string at = exp.file + ":/settings";
  if (!st["roms"].is_array() || st["roms"].empty()) throw InputError(at + "/roms", "list at least one ROM");
  std::vector<TrackRun> out;
  for (size_t r = 0; r < st["roms"].size(); ++r) {
    const auto& rj = st["roms"][r];
    const std::string w = at + "/roms/" + std::to_string(r);
    if (!rj.is_object() || !rj.contains("rom") || !rj["rom"].is_string())
      throw InputError(w, "expected {\"name\": label, \"rom\": \"lip\" or a ROM file}");
    for (auto it = rj.begin(); it != rj.end(); ++it)
      if (it.key() != "name" && it.key() != "rom" && it.key() != "speed_scale" && it.key() != "path_follower" &&
          it.key() != "controller" && it.key() != "initial_perturbation")
        throw InputError(w + "/" + it.key(),
                         "unknown key (known: name, rom, speed_scale, path_follower, controller, initial_perturbation)");
    if (rj.contains("name") && !rj["name"].is_string()) throw InputError(w + "/name", "expected a string (the run's label)");
    const std::string name = rj.value("name", rj["rom"].get<std::string>());
    const double scale = num(rj, "speed_scale", 1.0, w);
    if (!(scale > 0)) throw InputError(w + "/speed_scale", "must be positive");
    nlohmann::json path = course.path;
    for (auto& g : path["segments"]) g["speed"] = g["speed"].get<double>() * scale;
    nlohmann::json follower = st["path_follower"];
    const double height = st["pelvis_height"].get<double>();
    if (height != 0 && !(height > 0.3)) throw InputError(at + "/pelvis_height", "must be 0 (the robot's) or a pelvis height in m");
    if (height > 0) follower["pelvis_height"] = height;
    if (rj.contains("path_follower")) follower.merge_patch(rj["path_follower"]);
    nlohmann::json controller = exp.raw.at("controller");
    if (!controller.contains("options")) controller["options"] = nlohmann::json::object();
    if (rj.contains("controller")) controller["options"].merge_patch(rj["controller"]);
    controller["options"]["rom"] = rj["rom"];
    nlohmann::json e = {{"study", "simulate"},
                        {"description", "track: " + name},
                        {"robot", exp.raw.at("robot")},
                        {"simulator", exp.raw.at("simulator")},
                        {"controller", controller},
                        {"settings",
                         {{"duration", st["duration"]},
                          {"terrain", course.terrain.to_json()},
                          {"path", path},
                          {"path_follower", follower},
                          {"off_track", st["off_track"]},
                          {"fall_height", st["fall_height"]},
                          {"record_rate", st["record_rate"]},
                          {"speed_window", 2.0},
                          {"pelvis_height", height},
                          {"initial_perturbation", rj.value("initial_perturbation", nlohmann::json::object())},
                          {"proxy", st["proxy"]},
                          {"plot", false}}}};
    const auto sub_exp = study::parse_experiment(e.dump(), exp.file + " (roms/" + std::to_string(r) + ")");
    out.push_back({rj, name, scale, sub_exp});
  }
  return out;
}

/// Per row of the course: the time from the previous row's end to this row's last segment's end
/// (null from the first row not reached on), and that end time.
nlohmann::json row_times(const Course& course, const nlohmann::json& path_result) {
  nlohmann::json rows = nlohmann::json::array();
  double prev = 0;
  for (const auto& row : course.rows) {
    const int last = row["segments"].back().get<int>();
    const auto& te = path_result["segments"][last]["end_time"];
    nlohmann::json o = {{"name", row["name"]}};
    if (te.is_number() && std::isfinite(prev)) {
      o["time"] = te.get<double>() - prev;
      o["end_time"] = te;
      prev = te.get<double>();
    } else {
      o["time"] = nullptr;
      o["end_time"] = nullptr;
      prev = std::numeric_limits<double>::quiet_NaN();
    }
    rows.push_back(std::move(o));
  }
  return rows;
}

/// The viewer: every run's walk (its own page, <dir>/viewer.html) in one page, the first solid.
void merge_viewer_pages(const nlohmann::json& runs, io::ResultDir& out) {
  std::vector<nlohmann::json> pages;
  std::vector<std::string> labels;
  for (const auto& r : runs) {
    const std::string page = out.path(r["dir"].get<std::string>() + "/viewer.html");
    if (!std::filesystem::exists(page)) continue;
    std::ifstream in(page);
    std::stringstream text;
    text << in.rdbuf();
    pages.push_back(viewer::read_page_data(text.str(), page));
    labels.push_back(r["name"].get<std::string>());
  }
  if (pages.empty()) return;
  nlohmann::json data = viewer::merge_pages(pages, labels);
  data["title"] = "track: " + data["title"].get<std::string>();
  viewer::write_viewer_data(out.path("viewer.html"), data);
}

/// The table: one line per row, one time per ROM, and the improvement of the last ROM over the
/// first (first time / last time − 1, as the paper's "speed improvement"); written as track.csv.
nlohmann::json write_table(const Course& course, const nlohmann::json& runs, io::ResultDir& out) {
  std::ostringstream csv;
  csv.precision(6);
  csv << "segment";
  for (const auto& r : runs) csv << "," << r["name"].get<std::string>() << "_s";
  if (runs.size() >= 2) csv << ",speed_improvement";
  csv << "\n";
  nlohmann::json table = nlohmann::json::array();
  for (size_t i = 0; i < course.rows.size(); ++i) {
    csv << course.rows[i]["name"].get<std::string>();
    nlohmann::json line = {{"segment", course.rows[i]["name"]}, {"times", nlohmann::json::object()}};
    for (const auto& r : runs) {
      const auto& t = r["rows"][i]["time"];
      csv << ",";
      if (t.is_number()) csv << t.get<double>();
      else csv << "failed";
      line["times"][r["name"].get<std::string>()] = t;
    }
    if (runs.size() >= 2) {
      const auto& a = runs.front()["rows"][i]["time"];
      const auto& b = runs.back()["rows"][i]["time"];
      csv << ",";
      if (a.is_number() && b.is_number() && b.get<double>() > 0) {
        const double imp = a.get<double>() / b.get<double>() - 1.0;
        csv << imp;
        line["speed_improvement"] = imp;
      } else {
        line["speed_improvement"] = nullptr;
      }
    }
    csv << "\n";
    table.push_back(std::move(line));
  }
  out.write_text("track.csv", csv.str());
  return table;
}

}  // namespace

StudySpec track_study() {
  using plugin::OptionType;
  StudySpec s;
  s.name = "track";
  s.description = "the paper's track (Fig. 12, Table IV): each ROM walks a course of straights, turns and slopes under the "
                  "path follower; completion time per segment";
  s.sections = {{"robot", "robot", true, "the robot"},
                {"simulator", "simulator", true, "the physics engine (bullet)"},
                {"controller", "controller", true, "the walking controller (rom_mpc); its \"rom\" option is set per ROM"}};
  s.settings = {
      {"course", OptionType::kObject, nlohmann::json::object(),
       "{\"width\": m, \"pad\": m, \"segments\": [{\"name\", \"row\", \"straight\": m | \"turn\": rad, \"radius\": m, "
       "\"speed\": m/s, \"slope\": rise/run}, ...]} (docs/evaluation_track.md)"},
      {"roms", OptionType::kArray, nlohmann::json::array({{{"name", "LIP"}, {"rom", "lip"}}}),
       "[{\"name\": label, \"rom\": \"lip\" | ROM file, \"speed_scale\": x, \"path_follower\": {...}, "
       "\"initial_perturbation\": {\"base_velocity\": σ, \"seed\": n} (simulate's), "
       "\"controller\": {rom_mpc options}}, ...]"},
      {"duration", OptionType::kNumber, 120.0, "simulated time limit per ROM, s"},
      {"path_follower", OptionType::kObject, nlohmann::json::object(), "PathFollowerOptions for every ROM (docs/control.md)"},
      {"off_track", OptionType::kNumber, 0.6, "a run stops as off-track when the pelvis is farther from the path, m"},
      {"fall_height", OptionType::kNumber, 0.6, "a run stops as a fall when the pelvis is lower above the ground, m"},
      {"record_rate", OptionType::kNumber, 50.0, "trajectory samples per second"},
      {"pelvis_height", OptionType::kNumber, 0.0,
       "m: stand at it and ask for it in every command (0: the robot's standing height and the controller's default); "
       "use the height the optimized ROM was trained at"},
      {"proxy", OptionType::kObject, nlohmann::json::object(),
       "the plant of every run, as simulate's proxy (docs/sims.md, \"The proxy plant\"; empty: the controller's model)"},
      {"plot", OptionType::kBool, true, "draw track.png"},
  };
  s.check = [](const experiment::Experiment& exp) {
    const Course course = build_course(exp.settings["course"], exp.file + ":/settings/course");
    std::vector<experiment::Experiment> runs;
    for (const TrackRun& tr : track_runs(exp, course)) runs.push_back(tr.sub);
    check_simulate_runs(runs);
  };
  s.run = [](const experiment::Experiment& exp, io::ResultDir& out, const RunContext& ctx) -> int {
    const auto& st = exp.settings;
    const std::string at = exp.file + ":/settings";
    const Course course = build_course(st["course"], at + "/course");
    out.write_json("course.json", {{"path", course.path}, {"terrain", course.terrain.to_json()}, {"rows", course.rows}});
    const StudySpec sim = simulate_study();
    nlohmann::json runs = nlohmann::json::array();
    int code = 0;
    for (const TrackRun& tr : track_runs(exp, course)) {
      const nlohmann::json& rj = tr.entry;
      const std::string& name = tr.name;
      const double scale = tr.speed_scale;
      const auto& sub_exp = tr.sub;
      const std::string dir = folder_name(name);
      io::ResultDir sub(out.path(dir));
      if (!ctx.quiet) std::fprintf(stderr, "track: %s (%s)\n", name.c_str(), rj["rom"].get<std::string>().c_str());
      const auto w0 = std::chrono::steady_clock::now();
      const int rc = sim.run(sub_exp, sub, ctx);
      const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
      sub.commit();
      nlohmann::json res = nlohmann::json::parse(std::ifstream(out.path(dir + "/result.json")));
      const auto& pr = res["path"];
      const nlohmann::json rows = row_times(course, pr);
      const bool fell = res["fell"].get<bool>(), off = pr["off_track"].get<bool>();
      const std::string status = pr["completed"].get<bool>() ? "completed" : fell ? "fell" : off ? "off track" : "timed out";
      if (status != "completed") code = kExitStudyFailed;
      runs.push_back({{"name", name},
                      {"rom", rj["rom"]},
                      {"dir", dir},
                      {"status", status},
                      {"exit_code", rc},
                      {"fell", fell},
                      {"fall_time", res["fall_time"]},
                      {"off_track", off},
                      {"off_track_time", pr["off_track_time"]},
                      {"progress", pr["progress"]},
                      {"length", pr["length"]},
                      {"completion_time", pr["completion_time"]},
                      {"max_cross_track", pr["max_cross_track"]},
                      {"duration_simulated", res["duration_simulated"]},
                      {"wall_s", wall},
                      {"real_time_factor_wall", res["real_time_factor_wall"]},
                      {"planner_failures", res["planner_failures"]},
                      {"planner_time", res["planner_time"]},
                      {"speed_scale", scale},
                      {"rows", rows}});
    }
    merge_viewer_pages(runs, out);
    nlohmann::json table = write_table(course, runs, out);
    out.write_json("result.json", {{"schema", "romopt.track/1"},
                                   {"course", {{"rows", course.rows}, {"length", control::Path::from_json(course.path, "").length()}}},
                                   {"runs", runs},
                                   {"table", table}});
    if (st["plot"].get<bool>()) io::run_plot("track.py", {out.dir(), out.path("track.png")});
    return code;
  };
  return s;
}

}  // namespace romopt::study
