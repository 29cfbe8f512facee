#include "romopt/study/simulate_study.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <filesystem>
#include <map>
#include <random>
#include <sstream>

#include "romopt/closed_loop/proxy.h"
#include "romopt/common/error.h"
#include "romopt/common/physical_range.h"
#include "romopt/control/controller.h"
#include "romopt/control/path_follower.h"
#include "romopt/io/plot.h"
#include "romopt/io/progress.h"
#include "romopt/multibody/multibody.h"
#include "romopt/plugin/registry.h"
#include "romopt/robot/robot.h"
#include "romopt/sim/gait_analysis.h"
#include "romopt/sim/pushes.h"
#include "romopt/sim/simulate.h"
#include "romopt/sim/simulator.h"
#include "romopt/viewer/viewer.h"

namespace romopt::study {

namespace {

double cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

struct TimedCommand {
  double t = 0;
  control::WalkingCommand command;
};

std::vector<TimedCommand> parse_commands(const nlohmann::json& j, const std::string& where) {
  std::vector<TimedCommand> out;
  for (size_t i = 0; i < j.size(); ++i) {
    const std::string at = where + "/" + std::to_string(i);
    TimedCommand c;
    if (j[i].is_object() && j[i].contains("t")) {
      if (!j[i]["t"].is_number() || !(j[i]["t"].get<double>() >= 0) || !std::isfinite(j[i]["t"].get<double>()))
        throw InputError(at + "/t", "must be a time >= 0 s");
      c.t = j[i]["t"].get<double>();
    }
    c.command = control::command_from_json(j[i], at);
    if (!out.empty() && c.t < out.back().t) throw InputError(at + "/t", "commands must be in time order");
    out.push_back(c);
  }
  if (out.empty() || out.front().t > 0) out.insert(out.begin(), TimedCommand{});
  return out;
}

/// Percentile of the finite entries (NaN when there are none).
double percentile(std::vector<double> x, double p) {
  x.erase(std::remove_if(x.begin(), x.end(), [](double v) { return !std::isfinite(v); }), x.end());
  if (x.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(x.begin(), x.end());
  return x[std::min(x.size() - 1, static_cast<size_t>(p * static_cast<double>(x.size() - 1) + 0.5))];
}

/// RMS and maximum of one output's tracking error over the ticks that tracked it.
struct ErrorStats {
  double sum2 = 0, max = 0;
  long ticks = 0;
  void add(double e) {
    sum2 += e * e;
    max = std::max(max, e);
    ++ticks;
  }
  nlohmann::json to_json() const {
    return {{"rms", std::sqrt(sum2 / static_cast<double>(std::max(ticks, 1L)))}, {"max", max}, {"ticks", ticks}};
  }
};

nlohmann::json timing(const std::vector<double>& x) {
  const double med = percentile(x, 0.5);
  if (!std::isfinite(med)) return nullptr;
  return {{"median_s", med}, {"p99_s", percentile(x, 0.99)}, {"max_s", percentile(x, 1.0)},
          {"count", std::count_if(x.begin(), x.end(), [](double v) { return std::isfinite(v); })}};
}

double yaw_of(const Eigen::VectorXd& q) {
  const Eigen::Matrix3d R = Eigen::Quaterniond(q[6], q[3], q[4], q[5]).toRotationMatrix();
  return std::atan2(R(1, 0), R(0, 0));
}

/// The standing pose at `height` on the ground under the origin: for a floating base on an
/// incline, feet flat on it, pelvis upright and the CoM above the feet (robot::solve_standing_pose
/// on the plane); otherwise the flat pose turned with the ground. Shifted to the ground's height.
Eigen::VectorXd initial_pose(const robot::Robot& robot, double height, const terrain::Terrain& terrain) {
  const Eigen::Vector3d n = terrain.normal(0, 0);
  const Eigen::Matrix3d R = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), n).toRotationMatrix();
  Eigen::VectorXd q;
  if (robot.spec().base_type == robot::BaseType::kFloating && (n - Eigen::Vector3d::UnitZ()).norm() > 1e-12) {
    const auto r = robot::solve_standing_pose(robot, height, R);
    if (!r.success)
      throw StudyError("standing pose of robot '" + robot.spec().name + "' at pelvis height " + std::to_string(height) +
                       " m on the incline not found: " + r.message);
    q = r.q;
  } else {
    q = robot.standing_pose(height);
    q.head<3>() = R * q.head<3>();
    const Eigen::Quaterniond r(R * Eigen::Quaterniond(q[6], q[3], q[4], q[5]).toRotationMatrix());
    q.segment<4>(3) << r.x(), r.y(), r.z(), r.w();
  }
  q[2] += terrain.height(0, 0);
  return q;
}

/// The estimator's errors against the truth over the controller's ticks: base world velocity
/// (RMS per axis, max of the norm), height (RMS, max) and horizontal position (max, last).
struct EstimateErrors {
  Eigen::Vector3d sum2 = Eigen::Vector3d::Zero();
  double v_max = 0, h_sum2 = 0, h_max = 0, xy_max = 0, xy_last = 0;
  long n = 0;
  static Eigen::Vector3d world(const Eigen::VectorXd& q, const Eigen::VectorXd& v) {
    return Eigen::Quaterniond(q[6], q[3], q[4], q[5]).normalized().toRotationMatrix() * v.head<3>();
  }
  void add(const Eigen::VectorXd& q, const Eigen::VectorXd& v, const Eigen::VectorXd& q_est, const Eigen::VectorXd& v_est) {
    const Eigen::Vector3d e = world(q_est, v_est) - world(q, v);
    sum2 += e.cwiseAbs2();
    v_max = std::max(v_max, e.norm());
    const double h = q_est[2] - q[2];
    h_sum2 += h * h;
    h_max = std::max(h_max, std::abs(h));
    xy_last = (q_est.head<2>() - q.head<2>()).norm();
    xy_max = std::max(xy_max, xy_last);
    ++n;
  }
  nlohmann::json to_json() const {
    const double k = 1.0 / static_cast<double>(std::max(n, 1L));
    return {{"base_velocity_rms", {std::sqrt(sum2.x() * k), std::sqrt(sum2.y() * k), std::sqrt(sum2.z() * k)}},
            {"base_velocity_max", v_max},
            {"height_rms", std::sqrt(h_sum2 * k)},
            {"height_max", h_max},
            {"horizontal_position_max", xy_max},
            {"horizontal_position_last", xy_last},
            {"ticks", n}};
  }
};

/// What the controller reads of the plant's state, in its model's coordinates: the proxy's sensors
/// and, when the proxy has an estimator, the base state it estimates from them (started at the
/// known start), with its errors against the truth. The estimator runs on the plant's kinematics:
/// a plant with joints the model lacks (the springs) gives it their encoders, as a robot's
/// estimator knows its own legs, while the controller keeps its model.
class ControllerReads {
 public:
  ControllerReads(closed_loop::Proxy& proxy, const robot::Robot& plant, const terrain::Terrain& terrain,
                  const Eigen::VectorXd& q0, const Eigen::VectorXd& v0)
      : proxy_(proxy) {
    if (!proxy.options.estimator.enabled) return;
    estimator_ = std::make_unique<closed_loop::BaseEstimator>(plant, terrain, proxy.options.estimator);
    estimator_->reset(proxy.map.plant_q(q0), proxy.map.plant_v(v0));
    contact_.assign(plant.spec().contact_points().size(), false);
  }
  /// Reads the truth (q, v: the model's coordinates of the plant's state plant_q, plant_v) at time t.
  void read(double t, const Eigen::VectorXd& q, const Eigen::VectorXd& v, const Eigen::VectorXd& plant_q,
            const Eigen::VectorXd& plant_v, const std::vector<sim::ContactPointState>& contacts) {
    proxy_.sensors.measure(q, v, q_, v_, t);
    if (!estimator_) return;
    for (size_t i = 0; i < contact_.size(); ++i) contact_[i] = contacts[i].in_contact;
    proxy_.plant_reads(q_, v_, plant_q, plant_v, pq_, pv_);
    estimator_->update(t, pq_, pv_, proxy_.sensors.specific_force(), contact_, pq_, pv_);
    q_.head<3>() = pq_.head<3>();  // the base position and linear velocity: the same entries in both
    v_.head<3>() = pv_.head<3>();
    errors_.add(q, v, q_, v_);
  }
  const Eigen::VectorXd& q() const { return q_; }
  const Eigen::VectorXd& v() const { return v_; }
  /// The estimate's errors (null without an estimator).
  nlohmann::json estimator_errors() const { return estimator_ ? errors_.to_json() : nlohmann::json(nullptr); }

 private:
  closed_loop::Proxy& proxy_;
  std::unique_ptr<closed_loop::BaseEstimator> estimator_;
  std::vector<bool> contact_;
  EstimateErrors errors_;
  Eigen::VectorXd q_, v_, pq_, pv_;
};

/// result.json's `proxy`: null when the plant is the model; the options, the plant, its limits,
/// the delay in steps, the range of each plant-only joint over the run, the sensors' gyro bias and
/// the estimator's errors.
nlohmann::json proxy_report(const closed_loop::ProxyOptions& options, const closed_loop::Proxy& proxy,
                            const robot::RobotSpec& plant, const std::vector<double>& extra_min,
                            const std::vector<double>& extra_max, const ControllerReads& reads) {
  if (!options.enabled()) return nullptr;
  nlohmann::json p = options.to_json();
  p["plant"] = plant.name;
  p["plant_torque_limit"] = std::vector<double>(plant.torque_limit.data(), plant.torque_limit.data() + plant.nu);
  p["delay_steps"] = proxy.actuation.delay_steps();
  if (options.estimator.enabled) p["estimator_errors"] = reads.estimator_errors();
  if (options.sensors.enabled()) {
    const Eigen::Vector3d& b = proxy.sensors.gyro_bias();
    p["gyro_bias_drawn"] = {b.x(), b.y(), b.z()};
  }
  nlohmann::json d = nlohmann::json::object();
  for (size_t i = 0; i < extra_min.size(); ++i)
    d[plant.joints[proxy.map.plant_only_joints()[i]].name] = {{"min", extra_min[i]}, {"max", extra_max[i]}};
  p["plant_joint_range"] = d;
  return p;
}

/// The mean speed over the last `window` s of the recorded base path, along the pelvis heading,
/// and the turning rate, beside the last command (null with too few samples).
nlohmann::json window_speed_json(const std::vector<double>& t_rec, const std::vector<Eigen::VectorXd>& q_rec,
                                 double window, const control::WalkingCommand& current) {
  std::vector<Eigen::Vector3d> p_rec;
  std::vector<double> yaw_rec;
  for (const auto& q : q_rec) {
    p_rec.push_back(q.head<3>());
    yaw_rec.push_back(yaw_of(q));
  }
  const auto w = sim::window_speed(t_rec, p_rec, yaw_rec, window);
  if (!w) return nullptr;
  return {{"window_s", w->window_s},
          {"forward_velocity", w->forward_velocity},
          {"lateral_velocity", w->lateral_velocity},
          {"turning_rate", w->turning_rate},
          {"command_forward_velocity", current.forward_velocity},
          {"command_turning_rate", current.turning_rate}};
}

/// The plugins of a simulate experiment, created: the controller reads its ROM and gait files.
struct SimulatePlugins {
  std::shared_ptr<const robot::Robot> robot;
  std::shared_ptr<sim::Simulator> simulator;
  std::shared_ptr<control::Controller> controller;
};

SimulatePlugins create_plugins(const experiment::Experiment& exp) {
  return {exp.create<robot::Robot>("robot"), exp.create<sim::Simulator>("simulator"),
          exp.create<control::Controller>("controller")};
}

/// The settings as the run uses them: read and checked before anything is simulated.
struct SimulateInput {
  double duration = 0;
  terrain::Terrain terrain;
  std::vector<TimedCommand> commands;
  std::unique_ptr<control::PathFollower> follower;  ///< the path source (empty: the timed commands)
  double off_track = 0, fall_height = 0, record_rate = 0, speed_window = 0;
  bool stop_at_end = true;
  sim::GaitCriteria criteria;
  SimulatePlugins plugins;
  double height = 0;  ///< the initial standing pelvis height
  /// initial_perturbation: each component of the pelvis's initial linear velocity gets N(0, σ²),
  /// drawn from a generator seeded with `perturb_seed` (σ = 0: none)
  double perturb_base_velocity = 0;
  unsigned long perturb_seed = 0;
  /// the proxy plant: what the simulator runs (the controller's robot when the proxy changes
  /// nothing about the robot)
  closed_loop::ProxyOptions proxy;
  std::shared_ptr<const robot::Robot> plant;
  std::vector<sim::Push> pushes;  ///< on the plant's bodies
};

SimulateInput read_simulate(const experiment::Experiment& exp, SimulatePlugins plugins) {
  const auto& st = exp.settings;
  const std::string at = exp.file + ":/settings";
  SimulateInput in;
  in.duration = st["duration"].get<double>();
  if (!(in.duration > 0) || !std::isfinite(in.duration)) throw InputError(at + "/duration", "must be a positive time");
  in.terrain = terrain::Terrain::from_json(st["terrain"], at + "/terrain");
  in.commands = parse_commands(st["commands"], at + "/commands");
  if (!st["path"].empty()) {
    if (!st["commands"].empty()) throw InputError(at + "/commands", "give either `commands` or `path`, not both");
    in.follower = std::make_unique<control::PathFollower>(
        control::Path::from_json(st["path"], at + "/path"),
        control::PathFollowerOptions::from_json(st["path_follower"], at + "/path_follower"));
  }
  in.off_track = st["off_track"].get<double>();
  if (!(in.off_track >= 0) || !std::isfinite(in.off_track))
    throw InputError(at + "/off_track", "must be a distance >= 0 m (0: no check)");
  in.stop_at_end = st["stop_at_end"].get<bool>();
  in.fall_height = st["fall_height"].get<double>();
  constexpr PhysicalRange kFallHeight{-physical_range::kPelvisHeight.hi, physical_range::kPelvisHeight.hi, false, false, "m"};
  if (!kFallHeight.contains(in.fall_height)) throw InputError(at + "/fall_height", kFallHeight.describe());
  in.record_rate = st["record_rate"].get<double>();
  if (!(in.record_rate > 0) || !std::isfinite(in.record_rate)) throw InputError(at + "/record_rate", "must be positive");
  in.speed_window = st["speed_window"].get<double>();
  if (!(in.speed_window > 0) || !std::isfinite(in.speed_window))
    throw InputError(at + "/speed_window", "must be a positive time");
  for (auto it = st["gait_criteria"].begin(); it != st["gait_criteria"].end(); ++it) {
    const std::string k = it.key(), where = at + "/gait_criteria/" + k;
    if (!it.value().is_number()) throw InputError(where, "must be a number");
    const double x = it.value().get<double>();
    if (k == "window") {
      if (!(x >= 1 && x <= 1000)) throw InputError(where, "must be a number of footsteps in [1, 1000]");
      in.criteria.window = static_cast<int>(x);
    } else if (k == "stride_length") in.criteria.stride_length = x;
    else if (k == "side_step") in.criteria.side_step = x;
    else if (k == "pelvis_height") in.criteria.pelvis_height = x;
    else if (k == "pelvis_yaw") in.criteria.pelvis_yaw = x;
    else throw InputError(where, "unknown criterion (known: window, stride_length, side_step, pelvis_height, pelvis_yaw)");
  }
  const auto& ip = st["initial_perturbation"];
  for (auto it = ip.begin(); it != ip.end(); ++it) {
    const std::string where = at + "/initial_perturbation/" + it.key();
    if (it.key() == "base_velocity") {
      const double x = it.value().is_number() ? it.value().get<double>() : -1.0;
      if (!(x >= 0 && x <= 1.0)) throw InputError(where, "must be a standard deviation in [0, 1] m/s");
      in.perturb_base_velocity = x;
    } else if (it.key() == "seed") {
      if (!it.value().is_number_integer() || it.value().get<long long>() < 0)
        throw InputError(where, "must be an integer >= 0");
      in.perturb_seed = it.value().get<unsigned long>();
    } else {
      throw InputError(where, "unknown key (known: base_velocity, seed)");
    }
  }
  in.plugins = std::move(plugins);
  const auto& spec = in.plugins.robot->spec();
  if (spec.base_type != multibody::BaseType::kFloating)
    throw InputError(exp.file + ":/robot", "the simulate study runs floating-base robots");
  in.proxy = closed_loop::ProxyOptions::from_json(st["proxy"], at + "/proxy");
  in.plant = in.plugins.robot;
  if (in.proxy.springs || in.proxy.motor_limits) {
    const auto& r = exp.section("robot");
    in.plant = plugin::Registry::global().create<robot::Robot>(
        r.plugin, closed_loop::plant_robot_options(r.options, in.proxy, r.plugin, at + "/proxy"), at + "/proxy");
  }
  in.pushes = sim::parse_pushes(st["pushes"], in.plant->spec(), in.plant->model(), at + "/pushes");
  // the map between plant and model, and the delay against the simulator's step: checked now
  (void)closed_loop::Proxy(spec, *in.plant, in.proxy, in.plugins.simulator->time_step(), at + "/proxy");
  in.height = spec.standing.pelvis_height;
  if (st["pelvis_height"].get<double>() != 0.0) {
    in.height = st["pelvis_height"].get<double>();
    if (!physical_range::kPelvisHeight.contains(in.height))
      throw InputError(at + "/pelvis_height", physical_range::kPelvisHeight.describe() + " (0: the robot's)");
  }
  return in;
}

}  // namespace

void check_simulate_runs(const std::vector<experiment::Experiment>& runs) {
  // the same checks as each run's, with each distinct set of plugin sections created once
  std::map<std::string, SimulatePlugins> created;
  for (const auto& exp : runs) {
    const std::string key = nlohmann::json{exp.raw.value("robot", nlohmann::json()), exp.raw.value("simulator", nlohmann::json()),
                                           exp.raw.value("controller", nlohmann::json())}.dump();
    auto it = created.find(key);
    if (it == created.end()) it = created.emplace(key, create_plugins(exp)).first;
    (void)read_simulate(exp, it->second);
  }
}

StudySpec simulate_study() {
  using plugin::OptionType;
  StudySpec s;
  s.name = "simulate";
  s.description = "closed loop: a controller plugin drives the robot in a simulator plugin through a command profile";
  s.sections = {{"robot", "robot", true, "the robot"},
                {"simulator", "simulator", true, "the physics engine (bullet, ...)"},
                {"controller", "controller", true, "the controller (osc_balance, rom_mpc, ...)"}};
  s.settings = {
      {"duration", OptionType::kNumber, 10.0, "simulated time, s"},
      {"terrain", OptionType::kObject, nlohmann::json{{"flat", 0.0}},
       "the ground: {\"flat\": h}, {\"incline\": rad, \"heading\": rad} or {\"planes\": [...]}"},
      {"commands", OptionType::kArray, nlohmann::json::array(),
       "piecewise-constant command profile: [{\"t\": s, \"forward_velocity\": m/s, \"lateral_velocity\": m/s, "
       "\"turning_rate\": rad/s, \"pelvis_height\": m}, ...] (missing entries: 0; pelvis_height: the "
       "controller's default)"},
      {"pelvis_height", OptionType::kNumber, 0.0, "initial standing pelvis height, m (0: the robot's)"},
      {"initial_perturbation", OptionType::kObject, nlohmann::json::object(),
       "a seeded push at the start, {\"base_velocity\": σ, \"seed\": n}: each component of the pelvis's "
       "initial linear velocity gets N(0, σ²) m/s (empty: none). Runs of one task with other seeds are "
       "trials from perturbed starts: near a model's limits a closed-loop outcome turns on small differences"},
      {"fall_height", OptionType::kNumber, 0.6, "the run stops as a fall when the pelvis is lower above the ground, m"},
      {"record_rate", OptionType::kNumber, 200.0, "trajectory samples per second in trajectory.csv"},
      {"speed_window", OptionType::kNumber, 4.0, "mean speed and turning rate over the last this many seconds"},
      {"gait_criteria", OptionType::kObject, nlohmann::json::object(),
       "periodic-gait criteria {window, stride_length, side_step, pelvis_height, pelvis_yaw} (FACTS.md defaults)"},
      {"plot", OptionType::kBool, true, "draw simulate.png"},
      {"path", OptionType::kObject, nlohmann::json::object(),
       "command source instead of `commands` when not empty: a path {\"start\": [x, y], \"heading\": rad, "
       "\"segments\": [{\"straight\": m | \"turn\": rad, \"radius\": m, \"speed\": m/s}, ...]} followed by the "
       "path follower (docs/control.md)"},
      {"path_follower", OptionType::kObject, nlohmann::json::object(), "PathFollowerOptions (docs/control.md)"},
      {"proxy", OptionType::kObject, nlohmann::json::object(),
       "a plant less kind than the controller's model (docs/sims.md, \"The proxy plant\"): {\"springs\": bool (the "
       "robot's leaf springs free; the controller gets its model's q, v), \"motor_limits\": bool (the plant clamps at "
       "motor limit × gear), \"motor_lag\": s (first-order lag of each actuator; 0: none), \"actuation_delay\": s "
       "(controller → plant, whole simulator steps), \"sensors\": {encoder_resolution, encoder_noise, joint_velocity_noise, "
       "attitude_noise, gyro_noise, gyro_bias, base_velocity_noise, accelerometer_noise, seed} (what the controller reads), "
       "\"estimator\": {process_noise, kinematic_velocity_noise, kinematic_position_noise} (the base state estimated from "
       "the reads), \"spring_compensation\": {link_side, torque_feedback, damping} (the controller's side of the "
       "free springs)} (empty: the plant is the model)"},
      {"pushes", OptionType::kArray, nlohmann::json::array(),
       "external forces during the run (docs/sims.md, \"Pushes\"): [{\"t\": s, \"duration\": s, \"force\": [N, N, N] | "
       "\"impulse\": [N·s, N·s, N·s], \"frame\": \"world\" | \"heading\", \"body\": name (the pelvis), "
       "\"after_touchdown\": s (start this long after the first touchdown at or after t), \"foot\": name (whose "
       "touchdown)}, ...]"},
      {"off_track", OptionType::kNumber, 0.0,
       "with a path: the run stops as off-track when the pelvis is farther from the path, m (0: never)"},
      {"stop_at_end", OptionType::kBool, true, "with a path: the run stops when the pelvis passes the path's end"},
      {"viewer_three_js", OptionType::kString, "",
       "where viewer.html gets three.js: \"\" inlines it (the page stands alone), else a relative URL "
       "(e.g. \"../three.min.js\", one copy for many runs; docs/viewer.md)"},
  };
  s.check = [](const experiment::Experiment& exp) { (void)read_simulate(exp, create_plugins(exp)); };
  s.run = [](const experiment::Experiment& exp, io::ResultDir& out, const RunContext& ctx) -> int {
    const auto& st = exp.settings;
    SimulateInput in = read_simulate(exp, create_plugins(exp));
    const double duration = in.duration;
    const terrain::Terrain& terrain = in.terrain;
    const auto& commands = in.commands;
    std::unique_ptr<control::PathFollower> follower = std::move(in.follower);
    const double off_track = in.off_track, fall_height = in.fall_height, record_rate = in.record_rate;
    const double speed_window = in.speed_window, height = in.height;
    const bool stop_at_end = in.stop_at_end;
    const sim::GaitCriteria criteria = in.criteria;
    const std::shared_ptr<const robot::Robot> robot = in.plugins.robot;
    const std::shared_ptr<sim::Simulator> simulator = in.plugins.simulator;
    const std::shared_ptr<control::Controller> controller = in.plugins.controller;
    const auto& spec = robot->spec();
    const Eigen::VectorXd q0 = initial_pose(*robot, height, terrain);
    Eigen::VectorXd v0 = Eigen::VectorXd::Zero(robot->nv());
    nlohmann::json perturbation = nullptr;
    if (in.perturb_base_velocity > 0) {  // v's first three: the floating base's linear velocity (base frame)
      std::mt19937_64 rng(in.perturb_seed);
      std::normal_distribution<double> n(0.0, in.perturb_base_velocity);
      for (int i = 0; i < 3; ++i) v0[i] = n(rng);
      perturbation = {{"base_velocity", in.perturb_base_velocity}, {"seed", in.perturb_seed},
                      {"applied", {v0[0], v0[1], v0[2]}}};
    }
    // the plant: the controller's robot, or the proxy's (docs/sims.md, "The proxy plant")
    const std::shared_ptr<const robot::Robot> plant = in.plant;
    closed_loop::Proxy proxy(spec, *plant, in.proxy, simulator->time_step(), exp.file + ":/settings/proxy");
    simulator->load(*plant, terrain);
    simulator->set_state(proxy.map.plant_q(q0), proxy.map.plant_v(v0));
    // the plant's own joints (the springs): their range over the run
    const auto& plant_spec = plant->spec();
    std::vector<double> extra_min(proxy.map.plant_only_joints().size(), 1e300), extra_max(extra_min.size(), -1e300);
    controller->start({robot, terrain, q0, v0, 0.0});
    ControllerReads reads(proxy, *plant, terrain, q0, v0);
    sim::PushSchedule pushes(in.pushes, plant->spec(), simulator->time_step());
    sim::FootstepDetector touchdowns;
    pushes.update(*simulator, simulator->state(), {});

    // the command profile, with what each command became
    nlohmann::json applied = nlohmann::json::array();
    size_t next_command = 0;
    control::WalkingCommand current;
    auto apply_due = [&](double t) {
      while (next_command < commands.size() && commands[next_command].t <= t + 1e-12) {
        const auto check = controller->set_command(commands[next_command].command);
        current = check.applied;
        nlohmann::json a{{"t", commands[next_command].t},
                         {"requested", control::to_json(commands[next_command].command)},
                         {"applied", control::to_json(check.applied)},
                         {"messages", check.messages}};
        for (const auto& m : check.messages)
          if (!ctx.quiet) std::fprintf(stderr, "simulate: command at t = %.3f s: %s\n", commands[next_command].t, m.c_str());
        applied.push_back(std::move(a));
        ++next_command;
      }
    };

    const auto& model = robot->model();
    multibody::Data<double> data(model);
    const auto points = spec.contact_points();
    const int nfeet = static_cast<int>(spec.feet.size());
    std::vector<double> planner_s, qp_s, t_rec;
    std::map<std::string, ErrorStats> tracking;  // per output name
    std::vector<Eigen::VectorXd> q_rec, v_rec, u_rec, plant_rec;  // plant_rec: the plant-only joints' q
    std::vector<double> cmd_rec;
    std::vector<std::vector<viewer::Motion::Force>> force_rec;  // contact forces per recorded sample
    std::vector<Eigen::Vector3d> rom_y_rec, target_rec;  // the tick's ROM y and swing target (NaN: none)
    std::vector<sim::GaitSample> gait;
    std::vector<double> u2;  // ‖u‖² per control tick
    std::vector<double> tick_t;
    long planner_failures = 0, qp_failures = 0;
    double min_height = 1e300, fall_time = -1;
    // path following
    double next_follow = -1e300, max_cross = 0, off_track_time = -1, finish_time = -1;
    std::vector<double> path_s_rec, cross_rec, lat_rec, turn_rec;
    double last_record = -1e300;
    long last_progress = 0;
    io::Progress progress("simulate " + spec.name, static_cast<long>(std::ceil(duration * 10)), ctx.quiet);
    Eigen::VectorXd u(robot->nu());
    const double rate = 1.0 / controller->period();
    const auto wall0 = std::chrono::steady_clock::now();
    const double cpu0 = cpu_seconds();
    sim::SimulateOptions so;
    so.record_every = 0;
    if (in.proxy.enabled())
      so.actuation = [&](const Eigen::VectorXd& held) { return proxy.map.plant_u(proxy.actuation.step(held)); };
    so.stop = [&](const sim::SimState& s) {
      for (size_t i = 0; i < extra_min.size(); ++i) {
        const double x = s.q[proxy.map.plant_only_q()[i]];
        extra_min[i] = std::min(extra_min[i], x);
        extra_max[i] = std::max(extra_max[i], x);
      }
      const double hgt = s.q[2] - terrain.height(s.q[0], s.q[1]);
      min_height = std::min(min_height, hgt);
      // gait sample every simulator step (contacts are per step)
      sim::GaitSample g;
      g.t = s.time;
      g.foot_contact.assign(nfeet, false);
      g.foot_position.assign(nfeet, Eigen::Vector3d::Zero());
      std::vector<int> count(nfeet, 0);
      for (size_t i = 0; i < s.contacts.size(); ++i) {
        const int f = points[i].foot;
        g.foot_contact[f] = g.foot_contact[f] || s.contacts[i].in_contact;
        g.foot_position[f] += s.contacts[i].position;
        ++count[f];
      }
      for (int f = 0; f < nfeet; ++f) g.foot_position[f] /= std::max(count[f], 1);
      g.pelvis_height = hgt;
      g.pelvis_yaw = yaw_of(s.q);
      pushes.update(*simulator, s, touchdowns.add(g));  // the forces of the next step
      gait.push_back(std::move(g));
      if (hgt < fall_height) {
        fall_time = s.time;
        return true;
      }
      if (follower) {
        // the end first: past the path's end the cross-track error is the distance to its end
        // point, so a run that reaches the end would otherwise be stopped as off the track in the
        // same step (a completed run without a completion time)
        if (follower->finished() && finish_time < 0) finish_time = s.time;
        if (stop_at_end && finish_time >= 0) return true;
        if (off_track > 0 && std::abs(follower->cross_track()) > off_track) {
          off_track_time = s.time;
          return true;
        }
      }
      return false;
    };
    auto control_fn = [&](const sim::SimState& plant_state) -> Eigen::VectorXd {
      // the controller sees its model's coordinates of the plant's state (the springs dropped, or
      // read on the link's side)
      struct {
        double time;
        Eigen::VectorXd q, v;
        const std::vector<sim::ContactPointState>& contacts;
      } s{plant_state.time, {}, {}, plant_state.contacts};
      proxy.model_state(plant_state.q, plant_state.v, s.q, s.v);
      // what the controller and the path follower read (the proxy's sensors, and the estimator's
      // base state from them); the records keep the truth
      reads.read(s.time, s.q, s.v, plant_state.q, plant_state.v, s.contacts);
      const Eigen::VectorXd &q_read = reads.q(), &v_read = reads.v();
      apply_due(s.time);
      if (follower && s.time >= next_follow - 1e-9) {
        next_follow = s.time + follower->options().period;
        const auto check = controller->set_command(follower->update(s.time, q_read[0], q_read[1], yaw_of(q_read)));
        current = check.applied;
        max_cross = std::max(max_cross, std::abs(follower->cross_track()));
      }
      controller->compute(s.time, q_read, v_read, u);
      proxy.compensation.command(plant_state.q, plant_state.v, u);
      const auto tick = controller->last_tick();
      planner_s.push_back(tick.planner_seconds);
      qp_s.push_back(tick.qp_seconds);
      planner_failures += tick.planner_failed;
      qp_failures += tick.qp_failed;
      for (const auto& e : tick.tracking) tracking[e.output].add(e.error);
      u2.push_back(u.squaredNorm());
      tick_t.push_back(s.time);
      if (s.time - last_record >= 1.0 / record_rate - 1e-9) {
        last_record = s.time;
        t_rec.push_back(s.time);
        q_rec.push_back(s.q);
        v_rec.push_back(s.v);
        u_rec.push_back(u);
        plant_rec.emplace_back(plant_state.q(proxy.map.plant_only_q()));
        cmd_rec.push_back(current.forward_velocity);
        std::vector<viewer::Motion::Force> f;
        for (const auto& c : s.contacts)
          if (c.in_contact) f.push_back({c.position, c.force});
        force_rec.push_back(std::move(f));
        rom_y_rec.push_back(tick.rom_y_world);
        target_rec.push_back(tick.swing_target);
        if (follower) {
          path_s_rec.push_back(follower->progress());
          cross_rec.push_back(follower->cross_track());
          lat_rec.push_back(current.lateral_velocity);
          turn_rec.push_back(current.turning_rate);
        }
      }
      if (static_cast<long>(s.time * 10) > last_progress) {
        last_progress = static_cast<long>(s.time * 10);
        progress.update(last_progress, "pelvis " + std::to_string(s.q[2]).substr(0, 5) + " m");
      }
      return u;
    };
    const auto run = sim::simulate(*simulator, control_fn, rate, duration, so);
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
    const double cpu = cpu_seconds() - cpu0;
    const double t_end = simulator->state().time;
    const bool fell = fall_time >= 0;
    progress.finish(fell ? "fell at t = " + std::to_string(fall_time) + " s"
                    : off_track_time >= 0 ? "off the path at t = " + std::to_string(off_track_time) + " s"
                                          : "done");

    const nlohmann::json speed = window_speed_json(t_rec, q_rec, speed_window, current);

    const auto steps = sim::detect_footsteps(gait);
    const auto window = sim::find_periodic_window(steps, criteria);
    nlohmann::json footsteps = nlohmann::json::array();
    for (const auto& f : steps)
      footsteps.push_back({{"t", f.t}, {"foot", spec.feet[f.foot].name},
                           {"position", {f.position.x(), f.position.y(), f.position.z()}},
                           {"pelvis_height", f.pelvis_height}, {"pelvis_yaw", f.pelvis_yaw}});
    nlohmann::json periodic = nullptr;
    if (window) {
      double cost = 0;
      for (size_t i = 0; i + 1 < tick_t.size(); ++i)
        if (tick_t[i] >= window->t_begin && tick_t[i] < window->t_end) cost += u2[i] * (tick_t[i + 1] - tick_t[i]);
      periodic = {{"first_footstep", window->first}, {"last_footstep", window->last},
                  {"t_begin", window->t_begin}, {"t_end", window->t_end},
                  {"stride_length", window->stride_length}, {"side_step", window->side_step},
                  {"torque_cost", cost}, {"torque_cost_per_second", cost / (window->t_end - window->t_begin)}};
    }

    // trajectory.csv
    std::ostringstream csv;
    csv.precision(17);  // round-trip exact: the viewer's pose test compares with these
    csv << "t,command_forward_velocity";
    for (const auto& n : spec.q_names) csv << ",q_" << n;
    for (const auto& n : spec.v_names) csv << ",v_" << n;
    for (const auto& a : spec.actuators) csv << ",u_" << a.name;
    if (follower) csv << ",path_s,cross_track,command_lateral_velocity,command_turning_rate";
    for (int j : proxy.map.plant_only_joints()) csv << ",plant_q_" << plant_spec.joints[j].name;
    csv << "\n";
    for (size_t i = 0; i < t_rec.size(); ++i) {
      csv << t_rec[i] << "," << cmd_rec[i];
      for (int k = 0; k < q_rec[i].size(); ++k) csv << "," << q_rec[i][k];
      for (int k = 0; k < v_rec[i].size(); ++k) csv << "," << v_rec[i][k];
      for (int k = 0; k < u_rec[i].size(); ++k) csv << "," << u_rec[i][k];
      if (follower) csv << "," << path_s_rec[i] << "," << cross_rec[i] << "," << lat_rec[i] << "," << turn_rec[i];
      for (int k = 0; k < plant_rec[i].size(); ++k) csv << "," << plant_rec[i][k];
      csv << "\n";
    }
    out.write_text("trajectory.csv", csv.str());
    nlohmann::json hist_planner = nlohmann::json::array(), hist_qp = nlohmann::json::array();
    for (double x : planner_s)
      if (std::isfinite(x)) hist_planner.push_back(x);
    for (double x : qp_s)
      if (std::isfinite(x)) hist_qp.push_back(x);
    out.write_json("solve_times.json", {{"planner_s", hist_planner}, {"qp_s", hist_qp}});
    nlohmann::json path_result = nullptr;
    if (follower) {
      const auto& p = follower->path();
      nlohmann::json segs = nlohmann::json::array();
      double prev = 0;
      for (size_t i = 0; i < p.segments().size(); ++i) {
        const double te = follower->segment_end_times()[i];
        nlohmann::json g = {{"name", p.segments()[i].name}, {"s_end", p.segment_end(static_cast<int>(i))}};
        g["end_time"] = std::isfinite(te) ? nlohmann::json(te) : nlohmann::json(nullptr);
        g["duration"] = std::isfinite(te) && std::isfinite(prev) ? nlohmann::json(te - prev) : nlohmann::json(nullptr);
        prev = te;
        segs.push_back(std::move(g));
      }
      path_result = {{"path", p.to_json()},
                     {"length", p.length()},
                     {"progress", follower->progress()},
                     {"completed", follower->finished()},
                     {"completion_time", finish_time >= 0 ? nlohmann::json(finish_time) : nlohmann::json(nullptr)},
                     {"off_track", off_track_time >= 0},
                     {"off_track_time", off_track_time >= 0 ? nlohmann::json(off_track_time) : nlohmann::json(nullptr)},
                     {"off_track_bound", off_track},
                     {"max_cross_track", max_cross},
                     {"segments", segs}};
    }
    out.write_json("result.json",
                   {{"schema", "romopt.simulate/1"},
                    {"path", path_result},
                    {"robot", spec.name},
                    {"engine", simulator->engine()},
                    {"controller", exp.section("controller").plugin},
                    {"controller_statistics", controller->statistics()},
                    {"terrain", terrain.to_json()},
                    {"duration_requested", duration},
                    {"duration_simulated", t_end},
                    {"fell", fell},
                    {"fall_time", fell ? nlohmann::json(fall_time) : nlohmann::json(nullptr)},
                    {"min_pelvis_height", min_height},
                    {"commands", applied},
                    {"speed", speed},
                    {"planner_time", timing(planner_s)},
                    {"qp_time", timing(qp_s)},
                    {"planner_failures", planner_failures},
                    {"qp_failures", qp_failures},
                    {"tracking_errors", [&] {
                       nlohmann::json j = nlohmann::json::object();
                       for (const auto& [name, e] : tracking) j[name] = e.to_json();
                       return j;
                     }()},
                    {"controller_calls", run.controller_calls},
                    {"clamped_steps", run.clamped_steps},
                    {"real_time_factor_wall", t_end / std::max(wall, 1e-9)},
                    {"real_time_factor_cpu", t_end / std::max(cpu, 1e-9)},
                    {"footsteps", footsteps},
                    {"periodic_gait", periodic},
                    {"initial_perturbation", perturbation},
                    {"pushes", pushes.report()},
                    {"proxy", proxy_report(in.proxy, proxy, plant_spec, extra_min, extra_max, reads)},
                    {"q_names", spec.q_names},
                    {"actuators", [&] {
                       nlohmann::json a = nlohmann::json::array();
                       for (const auto& x : spec.actuators) a.push_back(x.name);
                       return a;
                     }()}});
    {  // the viewer, at most kViewerRate frames per second of the recorded samples
      constexpr double kViewerRate = 50.0;
      const size_t every = static_cast<size_t>(std::max(1.0, std::ceil(record_rate / kViewerRate - 1e-9)));
      const auto& c = exp.section("controller");
      std::string name = c.plugin;
      if (c.options.contains("rom") && c.options["rom"].is_string()) {
        const std::string rom = c.options["rom"].get<std::string>();
        name += rom == "lip" ? std::string(" LIP") : " " + std::filesystem::path(rom).stem().string();
      }
      viewer::Motion m;
      m.name = name;
      m.info = {{"engine", simulator->engine()}, {"fell", fell}};
      for (size_t i = 0; i < t_rec.size(); i += every) {
        m.t.push_back(t_rec[i]);
        m.q.push_back(q_rec[i]);
        m.forces.push_back(force_rec[i]);
        m.rom_y.push_back(rom_y_rec[i]);
        m.swing_target.push_back(target_rec[i]);
      }
      // a controller that reports neither (NaN throughout): no such overlay
      auto none = [](const std::vector<Eigen::Vector3d>& v) {
        return std::none_of(v.begin(), v.end(), [](const Eigen::Vector3d& p) { return p.allFinite(); });
      };
      if (none(m.rom_y)) m.rom_y.clear();
      if (none(m.swing_target)) m.swing_target.clear();
      for (const auto& f : steps) m.footsteps.push_back({f.t, spec.feet[f.foot].name, f.position});
      viewer::Scene scene;
      scene.title = "simulate " + spec.name + " (" + simulator->engine() + ", " + name + ")";
      scene.terrain = terrain.to_json();
      if (follower) scene.path = viewer::sample_path(follower->path());
      scene.motions.push_back(std::move(m));
      viewer::write_viewer(out.path("viewer.html"), *robot, scene, {st["viewer_three_js"].get<std::string>()});
    }
    if (st["plot"].get<bool>())
      io::run_plot("simulate.py", {out.path("result.json"), out.path("trajectory.csv"), out.path("solve_times.json"),
                                   out.path("simulate.png")});
    return fell || off_track_time >= 0 ? kExitStudyFailed : 0;
  };
  return s;
}

}  // namespace romopt::study
