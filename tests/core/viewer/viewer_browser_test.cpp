// The viewer pages of real results in a real browser: headless Chromium loads each page (software
// WebGL) through tests/core/viewer/page_check.py, which reports the errors the page caught, the
// page's test hook window.romoptPose(t, i) at every frame of every motion, and a screenshot.
// Every page: no error, a screenshot that is not blank (many colours, most pixels not the
// background's), and the drawn base pose and joint angles equal to the result's own
// configurations within 1e-9 — result.json's knots (trajopt), trajectory.csv's rows (simulate,
// the track's runs) or the page's data where the result keeps no configurations (evaluate's
// gaits, model_optimization's strides).
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "cli_runner.h"
#include "romopt/viewer/viewer.h"
#include "romopt_require.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr double kTol = 1e-9;

const char* chromium() {
#ifdef ROMOPT_CHROMIUM_PATH
  if (fs::exists(ROMOPT_CHROMIUM_PATH)) return ROMOPT_CHROMIUM_PATH;
#endif
  return fs::exists("/usr/bin/chromium") ? "/usr/bin/chromium" : nullptr;
}

#define REQUIRE_BROWSER()                                                                      \
  do {                                                                                         \
    if (!chromium()) ROMOPT_SKIP_MISSING("Chromium (apt-get install chromium)");               \
    if (!romopt::viewer::three_js()) ROMOPT_SKIP_MISSING("three.js (apt-get install libjs-three)"); \
  } while (0)

json read_json(const fs::path& p) { return json::parse(std::ifstream(p)); }
std::string read_text(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

/// The page in the browser: page_check.py's report, after the checks every page passes.
json load(const fs::path& page, const fs::path& work) {
  const std::string cmd = "/usr/bin/python3 " + std::string(ROMOPT_SOURCE_DIR) + "/tests/core/viewer/page_check.py " +
                          chromium() + " " + page.string() + " " + work.string() + " 2>/dev/null";
  const auto r = romopt::test::shell(cmd);
  json j;
  try {
    j = json::parse(r.out);
  } catch (const std::exception&) {
    ADD_FAILURE() << page << ": page_check.py said: " << r.out;
    return json::object();
  }
  EXPECT_EQ(r.code, 0) << page << ": " << j.dump().substr(0, 2000);
  if (!j.contains("page")) return json::object();
  EXPECT_TRUE(j["page"]["errors"].empty()) << page << ": " << j["page"]["errors"].dump();
  EXPECT_TRUE(j["console"].empty()) << page << ": " << j["console"].dump();
  EXPECT_TRUE(j["page"]["webgl"].get<bool>()) << page;
  const auto& s = j["screenshot"];
  EXPECT_GT(s["distinct_colours"].get<int>(), 50) << page << ": " << s.dump();
  EXPECT_GT(s["non_background_fraction"].get<double>(), 0.2) << page << ": " << s.dump();
  return j["page"];
}

/// q of a pose as the page drew it, for comparison with the result's q: (base from the drawn
/// base body, joints from the hook's angles by name).
void expect_pose(const json& pose, const Eigen::VectorXd& q, const std::vector<std::string>& q_names,
                 const std::string& base_type, const std::string& where) {
  const auto& p = pose["base"]["position"];
  const auto& o = pose["base"]["quaternion"];
  Eigen::Vector3d pos(p[0].get<double>(), p[1].get<double>(), p[2].get<double>());
  Eigen::Vector4d quat(o[0].get<double>(), o[1].get<double>(), o[2].get<double>(), o[3].get<double>());
  Eigen::Vector3d want_pos;
  Eigen::Vector4d want_quat;
  size_t nbase;
  if (base_type == "floating") {
    want_pos = q.head<3>();
    want_quat = q.segment<4>(3).normalized();
    nbase = 7;
  } else {  // planar: x, z, pitch about y
    want_pos << q[0], 0.0, q[1];
    want_quat << 0.0, std::sin(q[2] / 2), 0.0, std::cos(q[2] / 2);
    nbase = 3;
  }
  if (quat.dot(want_quat) < 0) quat = -quat;  // q and −q are one rotation
  EXPECT_LT((pos - want_pos).cwiseAbs().maxCoeff(), kTol) << where << ": base position " << pos.transpose();
  EXPECT_LT((quat - want_quat).cwiseAbs().maxCoeff(), kTol) << where << ": base orientation " << quat.transpose();
  ASSERT_EQ(pose["joints"].size(), q_names.size() - nbase) << where;
  for (size_t i = nbase; i < q_names.size(); ++i)
    EXPECT_NEAR(pose["joints"][q_names[i]].get<double>(), q[static_cast<long>(i)], kTol) << where << ": " << q_names[i];
}

Eigen::VectorXd vec(const json& a) {
  Eigen::VectorXd v(static_cast<long>(a.size()));
  for (size_t i = 0; i < a.size(); ++i) v[static_cast<long>(i)] = a[i].get<double>();
  return v;
}

/// Where a result keeps no configurations: the hook against the page's own data.
void expect_poses_match_page(const fs::path& page, const json& got) {
  const json d = romopt::viewer::read_page_data(read_text(page), page.string());
  const auto names = d["robot"]["q_names"].get<std::vector<std::string>>();
  ASSERT_EQ(got["motions"].size(), d["motions"].size()) << page;
  for (size_t m = 0; m < d["motions"].size(); ++m) {
    const auto& poses = got["motions"][m]["poses"];
    ASSERT_EQ(poses.size(), d["motions"][m]["t"].size()) << page;
    for (size_t k = 0; k < poses.size(); ++k)
      expect_pose(poses[k], vec(d["motions"][m]["q"][k]), names, d["robot"]["base_type"],
                  page.string() + " motion " + std::to_string(m) + " frame " + std::to_string(k));
  }
}

Eigen::Vector3d vec3(const json& a) { return Eigen::Vector3d(a[0].get<double>(), a[1].get<double>(), a[2].get<double>()); }

/// The overlays rom_mpc reports on a simulate page of the LIP (the quick track's run): the ROM's
/// y and the swing target at every frame, null only before the first plan (the start phase); y
/// on the CoM (the LIP's y is CoM − stance foot); the swing target on the ground within a step
/// of the stance foot (the last touchdown before the frame) and, in the 0.03 s before each
/// touchdown, within 0.1 m of where the foot landed; and the page draws both where its data puts them.
void expect_rom_mpc_overlays(const fs::path& page, const json& got) {
  const json d = romopt::viewer::read_page_data(read_text(page), page.string());
  const auto& m = d["motions"][0];
  const auto& poses = got["motions"][0]["poses"];
  const size_t n = m["t"].size();
  ASSERT_EQ(poses.size(), n);
  ASSERT_TRUE(m.contains("rom_y") && m.contains("swing_target")) << page;
  ASSERT_EQ(m["rom_y"].size(), n);
  ASSERT_EQ(m["swing_target"].size(), n);
  const double start_duration = 0.4;  // rom_mpc's default: no plan before it
  const auto& steps = m["footsteps"];
  size_t with_y = 0, near_stance = 0, before_touchdown = 0;
  double worst_landing = 0;
  for (size_t k = 0; k < n; ++k) {
    const std::string where = page.string() + " frame " + std::to_string(k);
    const double t = m["t"][k].get<double>();
    const auto &y = m["rom_y"][k], &st = m["swing_target"][k];
    EXPECT_EQ(y.is_null(), st.is_null()) << where;
    if (y.is_null()) {
      EXPECT_LT(t, start_duration + 0.02) << where << ": no ROM y after the start phase";
      EXPECT_TRUE(poses[k]["rom_y"].is_null()) << where << ": a hidden marker";
      EXPECT_TRUE(poses[k]["swing_target"].is_null()) << where << ": a hidden ring";
      continue;
    }
    ++with_y;
    EXPECT_LT((vec3(y) - vec3(m["com"][k])).norm(), 1e-4) << where << ": the LIP's y " << y << " is the CoM " << m["com"][k];
    ASSERT_FALSE(poses[k]["rom_y"].is_null()) << where;
    EXPECT_LT((vec3(poses[k]["rom_y"]) - vec3(y)).norm(), 1e-9) << where << ": drawn at " << poses[k]["rom_y"];
    ASSERT_FALSE(poses[k]["swing_target"].is_null()) << where;
    EXPECT_LT((vec3(poses[k]["swing_target"]) - vec3(st) - Eigen::Vector3d(0, 0, 0.01)).norm(), 1e-9)  // 1 cm up
        << where << ": drawn at " << poses[k]["swing_target"];
    const json* stance = nullptr;  // the last touchdown at or before t, and the next one
    const json* next = nullptr;
    for (const auto& s : steps) {
      if (s["t"].get<double>() <= t) stance = &s;
      else if (!next) next = &s;
    }
    // (not in the frame or so after a touchdown: the controller's stance changes on its clock,
    // up to a frame from the touchdown the simulation detects)
    if (stance && t - (*stance)["t"].get<double>() >= 0.03) {
      ++near_stance;
      const Eigen::Vector3d to = vec3(st) - vec3((*stance)["position"]);
      EXPECT_LT(std::abs(to.z()), 0.03) << where << ": " << st << " not on the stance foot's ground";
      EXPECT_GT(to.head<2>().norm(), 0.05) << where << ": " << st << " on the stance foot";
      EXPECT_LT(to.head<2>().norm(), 0.6) << where << ": " << st << " more than a step from the stance foot";
    }
    if (next && next->at("t").get<double>() - t < 0.03) {
      ++before_touchdown;
      worst_landing = std::max(worst_landing, (vec3(st) - vec3((*next)["position"])).head<2>().norm());
    }
  }
  EXPECT_GT(with_y, n / 2) << page;
  EXPECT_GT(near_stance, 20u) << page;
  EXPECT_GE(before_touchdown, 2u) << page;
  EXPECT_LT(worst_landing, 0.1) << page << ": the swing target just before a touchdown is that far from where the foot landed";
}

fs::path write_experiment(const fs::path& dir, const std::string& name, const json& e) {
  const fs::path p = dir / (name + ".json");
  std::ofstream(p) << e.dump(2);
  return p;
}

/// The first 2 s of the quick track (the course is not finished: exit 1); its result folder.
fs::path short_track(const fs::path& d) {
  json e = read_json(fs::path(ROMOPT_SOURCE_DIR) / "experiments/track_cassie_quick.json");
  e["settings"]["duration"] = 2.0;
  e["settings"]["plot"] = false;
  const fs::path out = d / "out";
  fs::remove_all(out);
  const auto r = romopt::test::romopt("run " + write_experiment(d, "track", e).string() + " --out " + out.string() + " --quiet");
  EXPECT_TRUE(r.code == 0 || r.code == 1) << r.out;
  return out;
}

/// A short model optimization of the five-link with its viewer; its result folder.
fs::path short_model_optimization(const fs::path& d) {
  json mo = read_json(fs::path(ROMOPT_SOURCE_DIR) / "experiments/model_optimization_five_link_quick.json");
  mo["settings"]["iterations"] = 2;
  mo["settings"]["viewer"] = {{"task", {{"stride_length", 0.25}, {"duration", 0.4}}}};
  const fs::path out = d / "mo";
  fs::remove_all(out);
  const auto r = romopt::test::romopt("run " + write_experiment(d, "mo", mo).string() + " --out " + out.string() + " --quiet");
  EXPECT_EQ(r.code, 0) << r.out;
  return out;
}

}  // namespace

TEST(ViewerBrowser, TrajoptPageDrawsTheSolvedStridesOfResultJson) {
  REQUIRE_BROWSER();
  const fs::path d = romopt::test::temp_dir("romopt_viewer_browser_trajopt_");
  json e = read_json(fs::path(ROMOPT_SOURCE_DIR) / "experiments/trajopt_five_link.json");
  e["settings"]["plot"] = false;
  const fs::path out = d / "out";
  fs::remove_all(out);
  const auto r = romopt::test::romopt("run " + write_experiment(d, "trajopt", e).string() + " --out " + out.string() + " --quiet");
  ASSERT_EQ(r.code, 0) << r.out;
  const json res = read_json(out / "result.json");
  const json got = load(out / "viewer.html", d / "browser");
  ASSERT_EQ(got["motions"].size(), 2u);  // the full model and the LIP
  const auto names = res["q_names"].get<std::vector<std::string>>();
  for (const auto& m : got["motions"]) {
    const std::string setting = m["name"].get<std::string>().substr(0, 2);  // R1 / R2
    const json* solve = nullptr;
    for (const auto& s : res["solves"])
      if (s["setting"] == setting) solve = &s;
    ASSERT_NE(solve, nullptr) << m["name"];
    const auto& tr = (*solve)["trajectory"];
    ASSERT_EQ(m["poses"].size(), tr["t"].size());
    for (size_t k = 0; k < tr["t"].size(); ++k) {
      EXPECT_EQ(m["poses"][k]["t"].get<double>(), tr["t"][k].get<double>());
      expect_pose(m["poses"][k], vec(tr["q"][k]), names, "planar", setting + " knot " + std::to_string(k));
    }
  }
}

TEST(ViewerBrowser, SimulatePageDrawsTheWalkOfTrajectoryCsv) {
  REQUIRE_BROWSER();
  const fs::path d = romopt::test::temp_dir("romopt_viewer_browser_sim_");
  const fs::path out = short_track(d);
  const json res = read_json(out / "result.json");
  const fs::path run = out / res["runs"][0]["dir"].get<std::string>();
  // the run's page (a simulate result): every frame is a row of trajectory.csv, exactly
  const json got = load(run / "viewer.html", d / "browser-run");
  ASSERT_EQ(got["motions"].size(), 1u);
  std::ifstream csv(run / "trajectory.csv");
  std::string header, line;
  std::getline(csv, header);
  std::vector<std::string> cols;
  for (std::stringstream h(header); std::getline(h, line, ',');) cols.push_back(line);
  std::vector<std::string> names;
  std::vector<size_t> qcol;
  for (size_t c = 0; c < cols.size(); ++c)
    if (cols[c].rfind("q_", 0) == 0) {
      names.push_back(cols[c].substr(2));
      qcol.push_back(c);
    }
  std::map<double, Eigen::VectorXd> rows;
  while (std::getline(csv, line)) {
    std::vector<double> v;
    for (std::stringstream s(line); std::getline(s, header, ',');) v.push_back(std::stod(header));
    Eigen::VectorXd q(static_cast<long>(qcol.size()));
    for (size_t i = 0; i < qcol.size(); ++i) q[static_cast<long>(i)] = v[qcol[i]];
    rows[v[0]] = q;
  }
  const auto& poses = got["motions"][0]["poses"];
  ASSERT_GT(poses.size(), 50u);  // 2 s at the viewer's 50 frames per second
  for (size_t k = 0; k < poses.size(); ++k) {
    const auto it = rows.find(poses[k]["t"].get<double>());
    ASSERT_NE(it, rows.end()) << "frame " << k << " at t = " << poses[k]["t"] << " is no row of trajectory.csv";
    expect_pose(poses[k], it->second, names, "floating", "frame " + std::to_string(k));
  }
  expect_rom_mpc_overlays(run / "viewer.html", got);
}

TEST(ViewerBrowser, TrackPageDrawsThePathAndViewOverlaysTwoResults) {
  REQUIRE_BROWSER();
  const fs::path d = romopt::test::temp_dir("romopt_viewer_browser_track_");
  const fs::path out = short_track(d);
  const json res = read_json(out / "result.json");
  const fs::path run = out / res["runs"][0]["dir"].get<std::string>();
  // the track's page: the runs with the path and the course's tiles
  const json track = romopt::viewer::read_page_data(read_text(out / "viewer.html"), "track");
  EXPECT_GT(track["path"].size(), 10u);
  EXPECT_GT(track["terrain"]["planes"].size(), 1u);
  const json got_track = load(out / "viewer.html", d / "browser-track");
  EXPECT_EQ(got_track["motions"].size(), 1u);
  expect_poses_match_page(out / "viewer.html", got_track);
  // the run's overlays, as its own page has them
  const json own = romopt::viewer::read_page_data(read_text(run / "viewer.html"), "run");
  ASSERT_EQ(track["motions"].size(), 1u);
  for (const char* overlay : {"rom_y", "swing_target"}) {
    ASSERT_TRUE(track["motions"][0].contains(overlay)) << overlay;
    EXPECT_EQ(track["motions"][0][overlay], own["motions"][0][overlay]) << overlay;
  }
  expect_rom_mpc_overlays(out / "viewer.html", got_track);

  // `romopt view A B`: two results in one page, the second a ghost
  const auto v = romopt::test::romopt("view " + run.string() + " " + run.string() + " --out " + (d / "overlay.html").string());
  ASSERT_EQ(v.code, 0) << v.out;
  const json got_overlay = load(d / "overlay.html", d / "browser-overlay");
  ASSERT_EQ(got_overlay["motions"].size(), 2u);
  expect_poses_match_page(d / "overlay.html", got_overlay);
}

TEST(ViewerBrowser, ModelOptimizationPageDrawsTheLipAndTheOptimizedRom) {
  REQUIRE_BROWSER();
  const fs::path d = romopt::test::temp_dir("romopt_viewer_browser_modelopt_");
  const fs::path mo_out = short_model_optimization(d);
  const json got = load(mo_out / "viewer.html", d / "browser-mo");
  ASSERT_EQ(got["motions"].size(), 2u);
  EXPECT_NE(got["motions"][0]["name"].get<std::string>().find("LIP"), std::string::npos);
  EXPECT_NE(got["motions"][1]["name"].get<std::string>().find("optimized ROM"), std::string::npos);
  expect_poses_match_page(mo_out / "viewer.html", got);
}

TEST(ViewerBrowser, EvaluateGaitPageDrawsEachRomsStride) {
  REQUIRE_BROWSER();
  const fs::path d = romopt::test::temp_dir("romopt_viewer_browser_evaluate_");
  const fs::path mo_out = short_model_optimization(d);
  json ev = read_json(fs::path(ROMOPT_SOURCE_DIR) / "experiments/evaluate_five_link_quick.json");
  ev["settings"]["rom"] = {"lip", (mo_out / "rom.json").string()};
  ev["settings"]["grid"]["x"]["values"] = {0.25};
  ev["settings"]["grid"]["y"] = {{"parameter", "ground_incline"}, {"values", {0.02}}};
  const fs::path ev_out = d / "ev";
  fs::remove_all(ev_out);
  const auto r = romopt::test::romopt("run " + write_experiment(d, "ev", ev).string() + " --out " + ev_out.string() + " --quiet");
  ASSERT_EQ(r.code, 0) << r.out;
  const json res = read_json(ev_out / "result.json");
  ASSERT_TRUE(res.contains("gait_pages")) << res.dump().substr(0, 1000);
  const fs::path page = ev_out / res["gait_pages"]["0_0"].get<std::string>();
  const json got_ev = load(page, d / "browser-ev");
  ASSERT_EQ(got_ev["motions"].size(), 2u);  // the LIP's gait and the ROM's
  expect_poses_match_page(page, got_ev);
}
