// The `simulate` study as a user runs it: Cassie under `osc_balance` in Bullet, a squat command,
// a walking command the controller refuses (clamped, with a message), a fall (exit 1, results
// written), a seeded initial perturbation, and bad input (exit 2 naming the JSON pointer).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <utility>

#include "cli_runner.h"
#include "romopt/viewer/viewer.h"

namespace fs = std::filesystem;

static romopt::test::CliRun run_cli(const std::string& args) { return romopt::test::romopt(args); }


#ifdef ROMOPT_HAVE_BULLET

namespace {

fs::path write_experiment(const std::string& name, const nlohmann::json& settings,
                          const nlohmann::json& controller = {{"plugin", "osc_balance"}}) {
  const fs::path d = romopt::test::temp_dir("romopt_simulate_test_");
  nlohmann::json e = {{"study", "simulate"},
                      {"robot", {{"plugin", "cassie"}}},
                      {"simulator", {{"plugin", "bullet"}}},
                      {"controller", controller},
                      {"settings", settings}};
  const fs::path p = d / (name + ".json");
  std::ofstream(p) << e.dump(2);
  return p;
}

nlohmann::json read(const fs::path& p) { return nlohmann::json::parse(std::ifstream(p)); }

/// Runs `settings` as the experiment `name` into <name>_out, expecting exit 0: the out folder.
fs::path run_ok(const std::string& name, const nlohmann::json& settings) {
  const auto exp = write_experiment(name, settings);
  const fs::path out = exp.parent_path() / (name + "_out");
  fs::remove_all(out);
  const auto r = run_cli("run " + exp.string() + " --out " + out.string() + " --quiet");
  EXPECT_EQ(r.code, 0) << r.out;
  return out;
}

}  // namespace

TEST(SimulateStudy, SquatsAndRefusesToWalk) {
  const auto exp = write_experiment(
      "squat", {{"duration", 2.5},
                {"plot", false},
                {"commands", {{{"t", 0.0}}, {{"t", 0.5}, {"pelvis_height", 0.9}, {"forward_velocity", 0.5}}}}});
  const fs::path out = exp.parent_path() / "squat_out";
  fs::remove_all(out);
  const auto r = run_cli("run " + exp.string() + " --out " + out.string() + " --quiet");
  ASSERT_EQ(r.code, 0) << r.out;
  const auto res = read(out / "result.json");
  EXPECT_EQ(res["schema"], "romopt.simulate/1");
  EXPECT_FALSE(res["fell"].get<bool>());
  EXPECT_NEAR(res["duration_simulated"].get<double>(), 2.5, 1e-9);
  // the walking part of the command was refused with a message, the squat applied
  const auto& c = res["commands"][1];
  EXPECT_EQ(c["applied"]["forward_velocity"].get<double>(), 0.0);
  ASSERT_FALSE(c["messages"].empty());
  EXPECT_NE(c["messages"][0].get<std::string>().find("forward_velocity"), std::string::npos);
  EXPECT_DOUBLE_EQ(c["applied"]["pelvis_height"].get<double>(), 0.9);
  // 2 s at 0.1 m/s from t = 0.5: the pelvis went down (most of) the 10 cm and stayed up
  EXPECT_LT(res["min_pelvis_height"].get<double>(), 0.93);
  EXPECT_GT(res["min_pelvis_height"].get<double>(), 0.85);
  EXPECT_EQ(res["qp_failures"].get<long>(), 0);
  // every OSC tick reports the CoM and pelvis errors: small while squatting slowly
  ASSERT_TRUE(res["tracking_errors"].contains("com")) << res["tracking_errors"].dump();
  EXPECT_EQ(res["tracking_errors"]["com"]["ticks"].get<long>(), res["qp_time"]["count"].get<long>());
  EXPECT_LT(res["tracking_errors"]["com"]["rms"].get<double>(), 0.02);
  EXPECT_GE(res["tracking_errors"]["com"]["max"].get<double>(), res["tracking_errors"]["com"]["rms"].get<double>());
  EXPECT_EQ(res["tracking_errors"].size(), 2u);
  EXPECT_TRUE(res["planner_time"].is_null());
  EXPECT_GT(res["qp_time"]["count"].get<long>(), 2000);
  EXPECT_TRUE(res["footsteps"].empty());
  EXPECT_TRUE(fs::exists(out / "trajectory.csv"));
  ASSERT_TRUE(fs::exists(out / "viewer.html"));
  {  // osc_balance reports no ROM y and no swing target: the page has neither overlay
    std::ifstream in(out / "viewer.html");
    std::stringstream page;
    page << in.rdbuf();
    const auto motion = romopt::viewer::read_page_data(page.str(), "viewer.html")["motions"][0];
    EXPECT_FALSE(motion.contains("rom_y"));
    EXPECT_FALSE(motion.contains("swing_target"));
    EXPECT_FALSE(motion["forces"].empty());  // what it does have
  }
  EXPECT_LT(std::abs(res["speed"]["forward_velocity"].get<double>()), 0.01);
}

TEST(SimulateStudy, AFallIsReportedWithExitCode1AndResults) {
  // a fall height above the pelvis: the first step counts as a fall
  const auto exp = write_experiment("fall", {{"duration", 1.0}, {"plot", false}, {"fall_height", 2.0}});
  const fs::path out = exp.parent_path() / "fall_out";
  fs::remove_all(out);
  const auto r = run_cli("run " + exp.string() + " --out " + out.string() + " --quiet");
  EXPECT_EQ(r.code, 1) << r.out;
  const auto res = read(out / "result.json");
  EXPECT_TRUE(res["fell"].get<bool>());
  EXPECT_LT(res["duration_simulated"].get<double>(), 0.01);
}

// initial_perturbation: a seeded push of the pelvis's initial linear velocity. The same seed gives
// the same run to the last digit, another seed another push, and the pushed run differs from the
// unperturbed one; bad values are refused at their pointer.
TEST(SimulateStudy, AnInitialPerturbationIsSeededAndChangesTheRun) {
  auto run = [&](const std::string& name, const nlohmann::json& perturbation) {
    nlohmann::json settings = {{"duration", 0.5}, {"plot", false}};
    if (!perturbation.is_null()) settings["initial_perturbation"] = perturbation;
    const auto exp = write_experiment(name, settings);
    const fs::path out = exp.parent_path() / (name + "_out");
    fs::remove_all(out);
    const auto r = run_cli("run " + exp.string() + " --out " + out.string() + " --quiet");
    EXPECT_EQ(r.code, 0) << r.out;
    return read(out / "result.json");
  };
  const double sigma = 0.05;
  const auto a = run("push_a", {{"base_velocity", sigma}, {"seed", 3}});
  const auto b = run("push_b", {{"base_velocity", sigma}, {"seed", 3}});
  const auto c = run("push_c", {{"base_velocity", sigma}, {"seed", 4}});
  const auto none = run("push_none", nullptr);
  ASSERT_TRUE(a["initial_perturbation"].is_object()) << a["initial_perturbation"].dump();
  const auto& pa = a["initial_perturbation"]["applied"];
  ASSERT_EQ(pa.size(), 3u);
  double norm = 0;
  for (const auto& x : pa) {
    EXPECT_LT(std::abs(x.get<double>()), 5 * sigma);
    norm += x.get<double>() * x.get<double>();
  }
  EXPECT_GT(norm, 0.0);
  EXPECT_EQ(a["initial_perturbation"], b["initial_perturbation"]);
  EXPECT_EQ(a["speed"], b["speed"]);
  EXPECT_EQ(a["min_pelvis_height"], b["min_pelvis_height"]);
  EXPECT_NE(c["initial_perturbation"]["applied"], pa);
  EXPECT_TRUE(none["initial_perturbation"].is_null());
  EXPECT_NE(a["speed"], none["speed"]);
  EXPECT_FALSE(a["fell"].get<bool>());
  for (const auto& [bad, pointer] : {std::pair{nlohmann::json{{"base_velocity", -0.1}}, "/settings/initial_perturbation/base_velocity"},
                                     std::pair{nlohmann::json{{"sigma", 0.1}}, "/settings/initial_perturbation/sigma"},
                                     std::pair{nlohmann::json{{"seed", 1.5}}, "/settings/initial_perturbation/seed"}}) {
    const auto exp = write_experiment("bad_push", {{"duration", 0.5}, {"initial_perturbation", bad}});
    for (const std::string& verb : {std::string("validate "), std::string("run ")}) {
      const auto r = run_cli(verb + exp.string() + (verb == "run " ? " --out " + (exp.parent_path() / "z").string() + " --quiet" : ""));
      EXPECT_EQ(r.code, 2) << verb << bad.dump() << ": " << r.out;
      EXPECT_NE(r.out.find(pointer), std::string::npos) << r.out;
    }
  }
}

TEST(SimulateStudy, BadInputNamesTheJsonPointer) {
  {
    const auto exp = write_experiment("unknown_plugin", {{"duration", 1.0}}, {{"plugin", "no_such_controller"}});
    const auto r = run_cli("run " + exp.string() + " --out " + (exp.parent_path() / "x").string() + " --quiet");
    EXPECT_EQ(r.code, 2) << r.out;
    EXPECT_NE(r.out.find("no_such_controller"), std::string::npos) << r.out;
  }
  {
    const auto exp = write_experiment("bad_command", {{"duration", 1.0}, {"commands", {{{"t", 0.0}, {"speed", 1.0}}}}});
    const auto r = run_cli("run " + exp.string() + " --out " + (exp.parent_path() / "y").string() + " --quiet");
    EXPECT_EQ(r.code, 2) << r.out;
    EXPECT_NE(r.out.find("/settings/commands/0/speed"), std::string::npos) << r.out;
  }
}

// proxy: the plant with its springs free, the motor limits and a 2 ms delay under osc_balance,
// which keeps the fixed-spring model (0.3 s: osc_balance does not keep the springy plant standing
// for long, docs/notes/2026-12-25-proxy.md); the result says what the plant was and how far its
// springs moved. Bad proxy settings are refused by validate and run alike, at their pointer,
// before anything is simulated.
// sensors: the controller reads coarse encoders (0.05 rad counts) and a biased gyro; the records
// are the plant's truth, not the reads, and the result gives the sensors and the bias drawn.
TEST(SimulateStudy, WithSensorsTheControllerReadsThemAndTheRecordsKeepTheTruth) {
  const nlohmann::json proxy = {{"sensors", {{"encoder_resolution", 0.05}, {"gyro_bias", 0.01}, {"seed", 4}}}};
  const fs::path out = run_ok("sensors", {{"duration", 0.3}, {"plot", false}, {"proxy", proxy}});
  ASSERT_TRUE(fs::exists(out / "result.json"));
  const auto res = read(out / "result.json");
  EXPECT_FALSE(res["fell"].get<bool>());
  const auto& p = res["proxy"];
  ASSERT_TRUE(p.is_object()) << res.dump();
  EXPECT_DOUBLE_EQ(p["sensors"]["encoder_resolution"].get<double>(), 0.05);
  EXPECT_EQ(p["sensors"]["seed"], 4);
  ASSERT_EQ(p["gyro_bias_drawn"].size(), 3u);
  EXPECT_GT(std::abs(p["gyro_bias_drawn"][0].get<double>()) + std::abs(p["gyro_bias_drawn"][1].get<double>()), 0.0);
  // the recorded joint angles are the plant's, not multiples of the encoder's count
  std::ifstream in(out / "trajectory.csv");
  std::string header, line;
  std::getline(in, header);
  int off_count = 0, n = 0;
  while (std::getline(in, line)) {
    std::stringstream ss(line);
    std::string cell;
    for (int c = 0; std::getline(ss, cell, ','); ++c)
      if (c >= 2 + 7 && c < 2 + 19) {  // t, command, 7 base q, the 12 joints
        const double x = std::stod(cell);
        ++n;
        if (std::abs(x - 0.05 * std::round(x / 0.05)) > 1e-6) ++off_count;
      }
  }
  EXPECT_GT(n, 100);
  EXPECT_GT(off_count, n / 2);
  // and the controller acted on the reads: the same run without the sensors applies other torques
  const fs::path exact = run_ok("sensors_off", {{"duration", 0.3}, {"plot", false}});
  auto last_line = [](const fs::path& csv) {
    std::ifstream f(csv);
    std::string l, last;
    while (std::getline(f, l)) last = l;
    return last;
  };
  EXPECT_NE(last_line(out / "trajectory.csv"), last_line(exact / "trajectory.csv"));
}

// The springy plant under osc_balance, whose model has the springs fixed: it falls within about
// 1.2 s (the knee's lightly damped spring mode driven by the OSC); with the spring compensation
// (link-side reads, the torque loop, damping) it stands, the springs settled at their standing
// deflections (knee about −0.045 rad), and trajectory.csv gives each spring's deflection.
TEST(SimulateStudy, TheSpringyPlantStandsWithSpringCompensationAndFallsWithout) {
  const nlohmann::json springs = {{"springs", true}};
  nlohmann::json compensated = springs;
  compensated["spring_compensation"] = nlohmann::json::object();
  const auto e = write_experiment("springs", {{"duration", 2.0}, {"plot", false}, {"proxy", springs}});
  const fs::path fell_out = e.parent_path() / "springs_out";
  EXPECT_EQ(run_cli("run " + e.string() + " --out " + fell_out.string() + " --quiet").code, 1);  // a fall
  const auto fell = read(fell_out / "result.json");
  EXPECT_TRUE(fell["fell"].get<bool>());
  EXPECT_LT(fell["fall_time"].get<double>(), 1.5);
  const fs::path out = run_ok("springs_compensated", {{"duration", 2.0}, {"plot", false}, {"proxy", compensated}});
  const auto stood = read(out / "result.json");
  EXPECT_FALSE(stood["fell"].get<bool>());
  EXPECT_GT(stood["min_pelvis_height"].get<double>(), 0.95);
  EXPECT_TRUE(stood["proxy"]["spring_compensation"]["link_side"].get<bool>()) << stood["proxy"].dump();
  std::ifstream in(out / "trajectory.csv");
  std::string header, line, last;
  std::getline(in, header);
  while (std::getline(in, line)) last = line;
  const auto column = [&](const std::string& name) {
    std::stringstream hs(header), ls(last);
    std::string h, c;
    while (std::getline(hs, h, ',') && std::getline(ls, c, ','))
      if (h == name) return std::stod(c);
    ADD_FAILURE() << "no column " << name;
    return 0.0;
  };
  for (const std::string side : {"left", "right"}) {
    EXPECT_NEAR(column("plant_q_knee_joint_" + side), -0.045, 0.01);
    EXPECT_LT(column("plant_q_ankle_spring_joint_" + side), -0.01);
  }
  // with sensors and the estimator, which runs on the plant's kinematics with the springs'
  // encoders: standing, its base estimate stays within millimetres and centimetres per second
  compensated["sensors"] = {{"joint_velocity_noise", 0.05}, {"accelerometer_noise", 0.05}, {"seed", 2}};
  compensated["estimator"] = nlohmann::json::object();
  const auto est = read(run_ok("springs_estimated", {{"duration", 2.0}, {"plot", false}, {"proxy", compensated}}) / "result.json");
  EXPECT_FALSE(est["fell"].get<bool>());
  const auto& err = est["proxy"]["estimator_errors"];
  ASSERT_TRUE(err.is_object()) << est["proxy"].dump();
  EXPECT_LT(err["height_rms"].get<double>(), 0.001) << err.dump();
  for (int k = 0; k < 3; ++k) EXPECT_LT(err["base_velocity_rms"][k].get<double>(), 0.02) << err.dump();
}

TEST(SimulateStudy, AProxyRunReportsItsPlantAndBadProxySettingsAreRefused) {
  const nlohmann::json proxy = {{"springs", true}, {"motor_limits", true}, {"actuation_delay", 0.002}};
  const fs::path out = run_ok("proxy", {{"duration", 0.3}, {"plot", false}, {"proxy", proxy}});
  ASSERT_TRUE(fs::exists(out / "result.json"));
  const auto res = read(out / "result.json");
  EXPECT_FALSE(res["fell"].get<bool>());
  const auto& p = res["proxy"];
  ASSERT_TRUE(p.is_object()) << res.dump();
  EXPECT_EQ(p["plant"], "cassie_springs");
  EXPECT_EQ(p["delay_steps"], 4);  // 2 ms at Bullet's 0.5 ms
  EXPECT_NEAR(p["plant_torque_limit"][0].get<double>(), 112.5, 1e-12);
  ASSERT_EQ(p["plant_joint_range"].size(), 4u) << p.dump();
  for (const auto& [name, range] : p["plant_joint_range"].items()) {
    // loaded by the robot's weight: each spring deflects
    EXPECT_GT(range["max"].get<double>() - range["min"].get<double>(), 1e-3) << name;
  }
  // the recorded motion is the controller's model's coordinates (19 q)
  EXPECT_EQ(res["q_names"].size(), 19u);
  EXPECT_EQ(res["robot"], "cassie");
  // without a proxy, no section
  const auto plain = write_experiment("plain", {{"duration", 0.01}, {"plot", false}});
  ASSERT_EQ(run_cli("run " + plain.string() + " --out " + (plain.parent_path() / "plain_out").string() + " --quiet").code, 0);
  EXPECT_TRUE(read(plain.parent_path() / "plain_out" / "result.json")["proxy"].is_null());

  for (const auto& [bad, pointer] :
       {std::pair{nlohmann::json{{"actuation_delay", 0.0012}}, "/settings/proxy/actuation_delay"},  // 2.4 steps
        std::pair{nlohmann::json{{"actuation_delay", -0.002}}, "/settings/proxy/actuation_delay"},
        std::pair{nlohmann::json{{"motor_lag", 0.5}}, "/settings/proxy/motor_lag"},
        std::pair{nlohmann::json{{"springs", "free"}}, "/settings/proxy/springs"},
        std::pair{nlohmann::json{{"delay", 0.002}}, "/settings/proxy/delay"},
        std::pair{nlohmann::json{{"sensors", {{"gyro_noise", -1}}}}, "/settings/proxy/sensors/gyro_noise"},
        std::pair{nlohmann::json{{"sensors", {{"lidar", 1}}}}, "/settings/proxy/sensors/lidar"},
        std::pair{nlohmann::json{{"spring_compensation", nlohmann::json::object()}}, "/settings/proxy/spring_compensation"}}) {
    const auto e = write_experiment("bad_proxy", {{"duration", 0.5}, {"proxy", bad}});
    for (const std::string& verb : {std::string("validate "), std::string("run ")}) {
      const fs::path o = e.parent_path() / "bad_proxy_out";
      fs::remove_all(o);
      const auto rr = run_cli(verb + e.string() + (verb == "run " ? " --out " + o.string() + " --quiet" : ""));
      EXPECT_EQ(rr.code, 2) << verb << bad.dump() << ": " << rr.out;
      EXPECT_NE(rr.out.find(pointer), std::string::npos) << rr.out;
      EXPECT_FALSE(fs::exists(o / "result.json")) << verb << bad.dump();
    }
  }
}

#else
TEST(SimulateStudy, NeedsBullet) { GTEST_SKIP() << "the bullet simulator plugin is not built"; }
#endif
