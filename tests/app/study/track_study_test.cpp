// The `track` study as a user runs it: the quick course (experiments/track_cassie_quick.json, 2 m
// straight and a gentle turn, the LIP) is completed, each row has its time, the times add up to the
// completion time, the result files and the table are written; bad input exits 2 naming the JSON
// pointer. Also the course builder: tiles, heights and rows.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "cli_runner.h"
#include "romopt/common/error.h"
#include "romopt/control/path_follower.h"
#include "romopt/study/track_study.h"

namespace fs = std::filesystem;

TEST(TrackCourse, TilesHeightsAndRows) {
  const nlohmann::json c = {
      {"width", 2.0},
      {"segments",
       {{{"name", "a"}, {"straight", 5.0}, {"speed", 1.0}},
        {{"name", "turn"}, {"turn", M_PI / 2}, {"radius", 1.2}, {"speed", 0.5}},
        {{"name", "down"}, {"straight", 5.0}, {"slope", -0.2}, {"speed", 0.5}},
        {{"name", "s1"}, {"row", "S"}, {"turn", -M_PI / 2}, {"radius", 1.5}, {"speed", 0.5}},
        {{"name", "s2"}, {"row", "S"}, {"turn", M_PI / 2}, {"radius", 1.5}, {"speed", 0.5}},
        {{"name", "up"}, {"straight", 3.0}, {"slope", 0.5}, {"speed", 0.3}}}}};
  const auto course = romopt::study::build_course(c, "c");
  const auto path = romopt::control::Path::from_json(course.path, "p");
  // rows: a, turn, down, S (two segments), up
  ASSERT_EQ(course.rows.size(), 5u);
  EXPECT_EQ(course.rows[3]["name"], "S");
  EXPECT_EQ(course.rows[3]["segments"].size(), 2u);
  // heights along the path: 0 until the ramp, 1 m down after it, 1.5 m up the last ramp
  const auto& t = course.terrain;
  auto z = [&](double s) {
    const auto p = path.point(s);
    return t.height(p.x(), p.y());
  };
  const double s_down = path.segment_end(1), s_up = path.segment_end(4);
  EXPECT_NEAR(z(2.0), 0.0, 1e-12);
  EXPECT_NEAR(z(s_down + 2.5), -0.5, 1e-9);
  EXPECT_NEAR(z(s_up - 0.5), -1.0, 1e-9);
  EXPECT_NEAR(z(s_up + 2.0), -1.0 + 1.0, 1e-9);
  EXPECT_NEAR(z(path.length() + 1.0), 0.5, 1e-9);  // the end pad at the top
  // the ground is there across the width, not beyond
  const auto p = path.point(2.0);
  EXPECT_TRUE(t.covers(p.x(), p.y() + 0.9));
  EXPECT_FALSE(t.covers(p.x(), p.y() + 1.1));
  // bad input: a turn tighter than half the width, a slope on a turn
  auto bad = c;
  bad["segments"][1]["radius"] = 0.9;
  EXPECT_THROW(romopt::study::build_course(bad, "c"), romopt::InputError);
  bad = c;
  bad["segments"][1]["slope"] = 0.1;
  EXPECT_THROW(romopt::study::build_course(bad, "c"), romopt::InputError);
}

#ifdef ROMOPT_HAVE_BULLET

TEST(TrackStudy, QuickCourseIsCompletedWithTimesPerRow) {
  const fs::path d = romopt::test::temp_dir("romopt_track_test_");
  const fs::path out = d / "quick";
  fs::remove_all(out);
  // plots need matplotlib (only /usr/bin/python3 has it); the run itself is what is tested here
  nlohmann::json e = nlohmann::json::parse(std::ifstream(std::string(ROMOPT_SOURCE_DIR) + "/experiments/track_cassie_quick.json"));
  e["settings"]["plot"] = false;
  const fs::path exp = d / "quick.json";
  std::ofstream(exp) << e.dump(2);
  const auto r = romopt::test::romopt("run " + exp.string() + " --out " + out.string() + " --quiet");
  ASSERT_EQ(r.code, 0) << r.out;
  const auto res = nlohmann::json::parse(std::ifstream(out / "result.json"));
  EXPECT_EQ(res["schema"], "romopt.track/1");
  ASSERT_EQ(res["runs"].size(), 1u);
  const auto& run = res["runs"][0];
  EXPECT_EQ(run["status"], "completed");
  EXPECT_FALSE(run["fell"].get<bool>());
  EXPECT_LT(run["max_cross_track"].get<double>(), 0.3);
  ASSERT_EQ(run["rows"].size(), 2u);
  double sum = 0;
  for (const auto& row : run["rows"]) {
    ASSERT_TRUE(row["time"].is_number()) << row.dump();
    EXPECT_GT(row["time"].get<double>(), 0.5);
    sum += row["time"].get<double>();
  }
  EXPECT_NEAR(sum, run["completion_time"].get<double>(), 0.05);
  // 3 m at up to 0.5 m/s, from standing: more than 6 s, less than the 12 s limit
  EXPECT_GT(sum, 6.0);
  EXPECT_LT(sum, 11.0);
  EXPECT_TRUE(fs::exists(out / "track.csv"));
  EXPECT_TRUE(fs::exists(out / "course.json"));
  EXPECT_TRUE(fs::exists(out / "LIP" / "trajectory.csv"));
  EXPECT_TRUE(fs::exists(out / "viewer.html"));  // the runs in one page (the page: tests/core/viewer)
  EXPECT_TRUE(fs::exists(out / "LIP" / "viewer.html"));
  const auto sim = nlohmann::json::parse(std::ifstream(out / "LIP" / "result.json"));
  EXPECT_TRUE(sim["path"]["completed"].get<bool>());
  EXPECT_GT(sim["terrain"]["planes"].size(), 3u);  // pads, the straight and the turn's tiles
}

TEST(TrackStudy, BadInputNamesTheJsonPointer) {
  const fs::path d = romopt::test::temp_dir("romopt_track_test_");
  nlohmann::json e = nlohmann::json::parse(std::ifstream(std::string(ROMOPT_SOURCE_DIR) + "/experiments/track_cassie_quick.json"));
  e["settings"]["course"]["segments"][1]["radius"] = 0.5;  // tighter than half the width
  const fs::path exp = d / "bad.json";
  std::ofstream(exp) << e.dump(2);
  const auto r = romopt::test::romopt("run " + exp.string() + " --out " + (d / "bad_out").string() + " --quiet");
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("/settings/course/segments/1/radius"), std::string::npos) << r.out;

  // a pelvis height that is no height
  e = nlohmann::json::parse(std::ifstream(std::string(ROMOPT_SOURCE_DIR) + "/experiments/track_cassie_quick.json"));
  e["settings"]["pelvis_height"] = 0.1;
  std::ofstream(exp) << e.dump(2);
  const auto h = romopt::test::romopt("run " + exp.string() + " --out " + (d / "bad_out").string() + " --quiet");
  EXPECT_EQ(h.code, 2) << h.out;
  EXPECT_NE(h.out.find("/settings/pelvis_height"), std::string::npos) << h.out;

  // a run's initial_perturbation goes to its simulate run, and is checked there: a valid one
  // validates, a negative spread is refused naming the run and the key
  e = nlohmann::json::parse(std::ifstream(std::string(ROMOPT_SOURCE_DIR) + "/experiments/track_cassie_quick.json"));
  e["settings"]["roms"][0]["initial_perturbation"] = {{"base_velocity", 0.02}, {"seed", 1}};
  std::ofstream(exp) << e.dump(2);
  const auto ok = romopt::test::romopt("validate " + exp.string());
  EXPECT_EQ(ok.code, 0) << ok.out;
  e["settings"]["roms"][0]["initial_perturbation"]["base_velocity"] = -0.02;
  std::ofstream(exp) << e.dump(2);
  for (const std::string& cmd : {"validate " + exp.string(), "run " + exp.string() + " --out " + (d / "bad_out").string() + " --quiet"}) {
    const auto p = romopt::test::romopt(cmd);
    EXPECT_EQ(p.code, 2) << cmd << ": " << p.out;
    EXPECT_NE(p.out.find("(roms/0):/settings/initial_perturbation/base_velocity"), std::string::npos) << p.out;
  }

  // the proxy goes to every run's simulate, and is checked there
  e = nlohmann::json::parse(std::ifstream(std::string(ROMOPT_SOURCE_DIR) + "/experiments/track_cassie_quick.json"));
  e["settings"]["proxy"] = {{"motor_limits", true}, {"actuation_delay", 0.002}};
  std::ofstream(exp) << e.dump(2);
  const auto proxy_ok = romopt::test::romopt("validate " + exp.string());
  EXPECT_EQ(proxy_ok.code, 0) << proxy_ok.out;
  e["settings"]["proxy"]["actuation_delay"] = 0.0012;  // not a whole number of steps
  std::ofstream(exp) << e.dump(2);
  for (const std::string& cmd : {"validate " + exp.string(), "run " + exp.string() + " --out " + (d / "bad_out").string() + " --quiet"}) {
    const auto p = romopt::test::romopt(cmd);
    EXPECT_EQ(p.code, 2) << cmd << ": " << p.out;
    EXPECT_NE(p.out.find("(roms/0):/settings/proxy/actuation_delay"), std::string::npos) << p.out;
  }
}

#endif
