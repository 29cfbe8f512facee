// The proxy plant's parts: its options from JSON, the plant robot's options, the map between the
// springy Cassie and the fixed-spring model, the actuation delay and lag, the motor limits, and
// closed_loop::simulate through a proxy (with the toy simulator, q̈ = B u).
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <random>

#include "romopt/closed_loop/proxy.h"
#include "romopt/closed_loop/simulate.h"
#include "romopt/common/error.h"
#include "romopt/multibody/multibody.h"
#include "romopt/plugin/registry.h"
#include "romopt/robot/robot.h"
#include "toy_simulator.h"

using nlohmann::json;
using romopt::InputError;
using romopt::closed_loop::Actuation;
using romopt::closed_loop::PlantMap;
using romopt::closed_loop::ProxyOptions;

namespace {

std::shared_ptr<romopt::robot::Robot> robot(const std::string& name, const json& options = json::object()) {
  return romopt::plugin::Registry::global().create<romopt::robot::Robot>(name, options);
}

/// The message of the InputError `f` throws ("" when it throws none).
template <class F>
std::string input_error(F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(ProxyOptions, ReadsEveryKeyAndDefaultsToNothing) {
  const auto none = ProxyOptions::from_json(json::object(), "x");
  EXPECT_FALSE(none.enabled());
  const auto p = ProxyOptions::from_json(
      {{"springs", true}, {"motor_limits", true}, {"motor_lag", 0.003}, {"actuation_delay", 0.002}}, "x");
  EXPECT_TRUE(p.springs);
  EXPECT_TRUE(p.motor_limits);
  EXPECT_EQ(p.motor_lag, 0.003);
  EXPECT_EQ(p.actuation_delay, 0.002);
  EXPECT_TRUE(p.enabled());
  EXPECT_EQ(ProxyOptions::from_json(p.to_json(), "x").to_json(), p.to_json());
  EXPECT_TRUE(ProxyOptions::from_json({{"actuation_delay", 0.001}}, "x").enabled());
  // spring compensation: off unless given; {} is its defaults; it round-trips
  EXPECT_FALSE(p.spring_compensation.enabled);
  EXPECT_TRUE(p.to_json()["spring_compensation"].is_null());
  const auto c = ProxyOptions::from_json({{"springs", true}, {"spring_compensation", json::object()}}, "x");
  EXPECT_TRUE(c.spring_compensation.enabled);
  EXPECT_TRUE(c.spring_compensation.link_side);
  EXPECT_EQ(c.spring_compensation.damping, 30.0);
  EXPECT_EQ(c.spring_compensation.torque_feedback, 0.5);
  const auto c2 = ProxyOptions::from_json(
      {{"springs", true}, {"spring_compensation", {{"link_side", false}, {"damping", 12.5}, {"torque_feedback", 0.0}}}}, "x");
  EXPECT_FALSE(c2.spring_compensation.link_side);
  EXPECT_EQ(c2.spring_compensation.damping, 12.5);
  EXPECT_EQ(ProxyOptions::from_json(c2.to_json(), "x").to_json(), c2.to_json());
}

// Cassie's knee spring sits between the knee (the knee motor's joint) and the shin: a series
// spring. The heel spring hangs on the tarsus, whose ankle joint no motor drives: not one.
TEST(SpringCompensation, FindsCassiesKneeSpringsReadsTheLinkSideAndClosesTheTorqueLoop) {
  const auto model = robot("cassie"), plant = robot("cassie", {{"springs", "free"}});
  const auto &ms = model->spec(), &ps = plant->spec();
  romopt::closed_loop::SpringCompensationOptions o;
  o.enabled = true;
  o.damping = 20.0;
  o.torque_feedback = 0.5;
  const romopt::closed_loop::SpringCompensation c(ms, ps, plant->model(), o, "at");
  ASSERT_EQ(c.series().size(), 2u);
  for (const auto& s : c.series()) {
    const std::string side = s.spring.find("left") != std::string::npos ? "left" : "right";
    EXPECT_EQ(s.spring, "knee_joint_" + side);
    EXPECT_EQ(s.joint, "knee_" + side);
    EXPECT_EQ(s.actuator, "knee_" + side + "_motor");
    EXPECT_EQ(s.sign, 1.0);  // the shin turns about the knee's axis (both z, parallel)
    EXPECT_EQ(s.stiffness, 1500.0);
  }
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> d(-0.1, 0.1);
  Eigen::VectorXd pq = ps.neutral_q(), pv = Eigen::VectorXd::Zero(ps.nv);
  for (int i = 7; i < pq.size(); ++i) pq[i] = d(rng);
  for (int i = 0; i < pv.size(); ++i) pv[i] = d(rng);
  const PlantMap map(ms, ps);
  Eigen::VectorXd q = map.model_q(pq), v = map.model_v(pv);
  const Eigen::VectorXd q0 = q, v0 = v;
  c.read(pq, pv, q, v);
  Eigen::VectorXd u = Eigen::VectorXd::LinSpaced(10, -40.0, 50.0);
  const Eigen::VectorXd u0 = u;
  c.command(pq, pv, u);
  std::vector<bool> changed_q(q.size(), false), changed_u(u.size(), false);
  for (const auto& s : c.series()) {
    const double delta = pq[s.spring_q], rate = pv[s.spring_v];
    EXPECT_DOUBLE_EQ(q[s.model_q], q0[s.model_q] + delta);
    EXPECT_DOUBLE_EQ(v[s.model_v], v0[s.model_v] + rate);
    // u + 0.5 (u − τ_spring) + 20 δ̇ with τ_spring = −1500 δ
    EXPECT_NEAR(u[s.model_u], u0[s.model_u] + 0.5 * (u0[s.model_u] + 1500.0 * delta) + 20.0 * rate, 1e-12);
    changed_q[s.model_q] = changed_u[s.model_u] = true;
  }
  for (int i = 0; i < q.size(); ++i)
    if (!changed_q[i]) EXPECT_EQ(q[i], q0[i]) << i;
  for (int i = 0; i < u.size(); ++i)
    if (!changed_u[i]) EXPECT_EQ(u[i], u0[i]) << i;
  // link_side off: the reads are the motor's
  o.link_side = false;
  const romopt::closed_loop::SpringCompensation motor_side(ms, ps, plant->model(), o, "at");
  Eigen::VectorXd q2 = q0, v2 = v0;
  motor_side.read(pq, pv, q2, v2);
  EXPECT_EQ(q2, q0);
  EXPECT_EQ(v2, v0);
  // a plant without series springs (the fixed model as its own plant): an InputError at its pointer
  EXPECT_EQ(input_error([&] {
              romopt::closed_loop::SpringCompensation(ms, ms, model->model(), o, "exp.json:/settings/proxy/spring_compensation");
            }).rfind("exp.json:/settings/proxy/spring_compensation: the plant 'cassie' has no spring in series", 0),
            0u);
}

TEST(ProxyOptions, BadInputNamesItsPointer) {
  const std::string at = "exp.json:/settings/proxy";
  const std::vector<std::pair<json, std::string>> cases = {
      {json::array(), at + ": must be an object"},
      {{{"spring", true}}, at + "/spring: unknown key"},
      {{{"springs", 1}}, at + "/springs: must be true or false"},
      {{{"motor_limits", "yes"}}, at + "/motor_limits: must be true or false"},
      {{{"motor_lag", -0.001}}, at + "/motor_lag: must be a time in [0, 0.1] s"},
      {{{"actuation_delay", 2.0}}, at + "/actuation_delay: must be a time in [0, 0.1] s"},
      {{{"actuation_delay", "2 ms"}}, at + "/actuation_delay: must be a time"},
      {{{"spring_compensation", json::object()}}, at + "/spring_compensation: compensates free springs"},
      {{{"springs", true}, {"spring_compensation", 30}}, at + "/spring_compensation: must be an object"},
      {{{"springs", true}, {"spring_compensation", {{"damping", -1}}}}, at + "/spring_compensation/damping: must be a damping"},
      {{{"springs", true}, {"spring_compensation", {{"torque_feedback", 11}}}}, at + "/spring_compensation/torque_feedback: must be a gain"},
      {{{"springs", true}, {"spring_compensation", {{"link_side", 1}}}}, at + "/spring_compensation/link_side: must be true"},
      {{{"springs", true}, {"spring_compensation", {{"gain", 1}}}}, at + "/spring_compensation/gain: unknown key"},
  };
  for (const auto& [j, message] : cases) {
    const std::string m = input_error([&] { ProxyOptions::from_json(j, at); });
    EXPECT_EQ(m.rfind(message, 0), 0u) << j.dump() << " gave: " << m;
  }
}

TEST(ProxyOptions, ThePlantRobotOptions) {
  ProxyOptions p;
  p.springs = true;
  p.motor_limits = true;
  const json o = romopt::closed_loop::plant_robot_options({{"springs", "fixed"}, {"torque_limits", "urdf"}, {"pelvis_height", 0.9}},
                                                          p, "cassie", "at");
  EXPECT_EQ(o, json({{"springs", "free"}, {"torque_limits", "motor"}, {"pelvis_height", 0.9}}));
  // a robot without the options: the message names the proxy key
  EXPECT_EQ(input_error([&] { romopt::closed_loop::plant_robot_options({{"x", 1}}, p, "five_link", "at"); }).rfind("at/springs: ", 0), 0u);
  p.springs = false;
  EXPECT_EQ(input_error([&] { romopt::closed_loop::plant_robot_options({{"x", 1}}, p, "five_link", "at"); }).rfind("at/motor_limits: ", 0), 0u);
}

TEST(PlantMap, SpringyCassieHasFourMoreJointsAndTheMapRoundTrips) {
  const auto model = robot("cassie"), plant = robot("cassie", {{"springs", "free"}});
  const auto &ms = model->spec(), &ps = plant->spec();
  ASSERT_EQ(ms.nq, 19);
  ASSERT_EQ(ps.nq, 23);
  ASSERT_EQ(ps.nv, 22);
  ASSERT_EQ(ps.nu, 10);
  EXPECT_NEAR(ps.total_mass(), ms.total_mass(), 1e-12);
  for (const char* n : {"knee_joint_left", "knee_joint_right"}) {
    const auto& j = ps.joints[ps.joint_index(n)];
    EXPECT_EQ(j.stiffness, 1500.0);
    EXPECT_EQ(j.spring_reference, 0.0);
    EXPECT_EQ(j.lower, -0.1);
    EXPECT_EQ(j.upper, 0.075);
    EXPECT_EQ(j.damping, 0.1);
  }
  for (const char* n : {"ankle_spring_joint_left", "ankle_spring_joint_right"})
    EXPECT_EQ(ps.joints[ps.joint_index(n)].stiffness, 1250.0);
  EXPECT_TRUE(ps.has_springs());
  EXPECT_FALSE(ms.has_springs());

  const PlantMap map(ms, ps);
  ASSERT_EQ(map.plant_only_joints().size(), 4u);
  EXPECT_EQ(map.model_nq(), 19);
  EXPECT_EQ(map.model_nv(), 18);
  EXPECT_EQ(map.model_nu(), 10);
  std::mt19937 rng(3);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int trial = 0; trial < 5; ++trial) {
    Eigen::VectorXd q = romopt::multibody::randomConfiguration(model->model(), trial), v(ms.nv), u(ms.nu);
    for (int i = 0; i < ms.nv; ++i) v[i] = n(rng);
    for (int i = 0; i < ms.nu; ++i) u[i] = n(rng);
    // model → plant → model is exact; the plant's entries carry the model's by name
    const Eigen::VectorXd pq = map.plant_q(q), pv = map.plant_v(v), pu = map.plant_u(u);
    EXPECT_EQ(map.model_q(pq), q);
    EXPECT_EQ(map.model_v(pv), v);
    for (int i = 0; i < ms.nq; ++i) EXPECT_EQ(pq[ps.joint_index(ms.q_names[i]) >= 0 ? ps.joints[ps.joint_index(ms.q_names[i])].q_index : i], q[i]);
    for (int i = 0; i < ms.nv; ++i) EXPECT_EQ(pv[ps.joint_index(ms.v_names[i]) >= 0 ? ps.joints[ps.joint_index(ms.v_names[i])].v_index : i], v[i]);
    for (int i = 0; i < ms.nu; ++i) EXPECT_EQ(ps.actuators[i].name, ms.actuators[i].name);
    EXPECT_EQ(pu, u);
    for (int j : map.plant_only_joints()) {
      EXPECT_EQ(pq[ps.joints[j].q_index], 0.0) << ps.joints[j].name;  // at rest: the spring's reference
      EXPECT_EQ(pv[ps.joints[j].v_index], 0.0);
    }
    // plant → model → plant drops the springs' deflection and keeps everything else
    Eigen::VectorXd deflected = pq, moving = pv;
    for (int j : map.plant_only_joints()) {
      deflected[ps.joints[j].q_index] = 0.01 * (j + 1);
      moving[ps.joints[j].v_index] = -0.5 * (j + 1);
    }
    EXPECT_EQ(map.model_q(deflected), q);
    EXPECT_EQ(map.model_v(moving), v);
    EXPECT_EQ(map.plant_q(map.model_q(deflected)), pq);
  }
  // the fixed-spring model on itself: the identity
  const PlantMap same(ms, ms);
  EXPECT_TRUE(same.plant_only_joints().empty());
  const Eigen::VectorXd q = model->standing_pose();
  EXPECT_EQ(same.plant_q(q), q);
}

TEST(PlantMap, APlantWithoutTheModelsJointsIsAnInputError) {
  const auto cassie = robot("cassie"), springy = robot("cassie", {{"springs", "free"}}), five = robot("five_link");
  // the springy plant as the model of the fixed one: the spring joints are missing
  EXPECT_NE(input_error([&] { PlantMap(springy->spec(), cassie->spec()); }).find("knee_joint_left"), std::string::npos);
  EXPECT_NE(input_error([&] { PlantMap(cassie->spec(), five->spec()); }).find("base types differ"), std::string::npos);
}

// An estimator on the plant's kinematics gets the plant's coordinates back from what the
// controller read: the model's joints (the link-side knee's deflection taken back out) and the
// springs' own encoders. From exact reads that is the plant's state itself.
TEST(Proxy, ThePlantReadsOfTheControllersReadsAreThePlantsState) {
  const auto model = robot("cassie"), plant = robot("cassie", {{"springs", "free"}});
  for (const bool link_side : {true, false}) {
    ProxyOptions po;
    po.springs = true;
    po.spring_compensation.enabled = true;
    po.spring_compensation.link_side = link_side;
    romopt::closed_loop::Proxy proxy(model->spec(), *plant, po, 5e-4);
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> d(-0.1, 0.1);
    Eigen::VectorXd pq = plant->spec().neutral_q(), pv(plant->nv());
    for (int i = 7; i < pq.size(); ++i) pq[i] = d(rng);
    for (int i = 0; i < pv.size(); ++i) pv[i] = d(rng);
    Eigen::VectorXd q, v, back_q, back_v;
    proxy.model_state(pq, pv, q, v);
    if (link_side) EXPECT_NE(q, proxy.map.model_q(pq));
    proxy.plant_reads(q, v, pq, pv, back_q, back_v);
    EXPECT_LT((back_q - pq).norm(), 1e-15) << link_side;
    EXPECT_LT((back_v - pv).norm(), 1e-15) << link_side;
  }
}

TEST(Actuation, TheDelayShiftsTheCommandByExactlyItsSteps) {
  const double dt = 5e-4;
  for (int d : {0, 1, 4, 7}) {
    Actuation a(2, dt, d * dt, 0.0);
    ASSERT_EQ(a.delay_steps(), d);
    std::vector<Eigen::VectorXd> in, out;
    for (int n = 0; n < 40; ++n) {
      in.push_back(Eigen::Vector2d(std::sin(0.3 * n) + n, -2.0 * n));
      out.push_back(a.step(in.back()));
    }
    for (int n = 0; n < 40; ++n) EXPECT_EQ(out[n], in[std::max(0, n - d)]) << "delay " << d << " step " << n;
    // reset: as new
    a.reset();
    EXPECT_EQ(a.step(in[5]), in[5]);
  }
  // 2 ms at 2 kHz: 4 steps
  EXPECT_EQ(Actuation(10, 5e-4, 0.002, 0.0).delay_steps(), 4);
}

TEST(Actuation, TheLagIsAFirstOrderStepResponse) {
  const double dt = 5e-4, tau = 0.01;
  Actuation a(1, dt, 0.0, tau);
  EXPECT_EQ(a.step(Eigen::VectorXd::Zero(1))[0], 0.0);  // settled at the first command
  for (int n = 1; n <= 100; ++n) {
    const double y = a.step(Eigen::VectorXd::Ones(1))[0];
    EXPECT_NEAR(y, 1.0 - std::exp(-n * dt / tau), 1e-12) << n;
  }
  // with a delay, the lag starts when the command arrives
  Actuation b(1, dt, 2 * dt, tau);
  b.step(Eigen::VectorXd::Zero(1));
  EXPECT_EQ(b.step(Eigen::VectorXd::Ones(1))[0], 0.0);
  EXPECT_EQ(b.step(Eigen::VectorXd::Ones(1))[0], 0.0);
  EXPECT_NEAR(b.step(Eigen::VectorXd::Ones(1))[0], 1.0 - std::exp(-dt / tau), 1e-15);
}

TEST(Actuation, ADelayThatIsNotWholeStepsIsAnInputError) {
  EXPECT_EQ(input_error([] { Actuation(1, 5e-4, 0.0012, 0.0, "f:/settings/proxy"); }).rfind("f:/settings/proxy/actuation_delay: ", 0), 0u);
  EXPECT_EQ(input_error([] { Actuation(1, 5e-4, -5e-4, 0.0, "p"); }).rfind("p/actuation_delay: ", 0), 0u);
  EXPECT_EQ(input_error([] { Actuation(1, 5e-4, 0.0, -1.0, "p"); }).rfind("p/motor_lag: ", 0), 0u);
  EXPECT_EQ(input_error([] { Actuation(1, 5e-4, 0.0015, 0.0); }), "");  // 3 steps (to rounding)
}

namespace {

/// Outputs 0 before t_switch and `level` from then on; records the q it was given.
class StepController : public romopt::control::Controller {
 public:
  StepController(double period, double t_switch, Eigen::VectorXd level) : period_(period), t_(t_switch), level_(std::move(level)) {}
  double period() const override { return period_; }
  void start(const romopt::control::ControllerSetup&) override {}
  romopt::control::CommandCheck set_command(const romopt::control::WalkingCommand& c) override { return {c, {}}; }
  void compute(double t, const Eigen::Ref<const Eigen::VectorXd>& q, const Eigen::Ref<const Eigen::VectorXd>&,
               Eigen::Ref<Eigen::VectorXd> u) override {
    last_q_size = static_cast<int>(q.size());
    if (t >= t_ - 1e-12) u = level_;
    else u.setZero();
  }
  int last_q_size = 0;

 private:
  double period_, t_;
  Eigen::VectorXd level_;
};

}  // namespace

TEST(ProxySimulate, TheControllerSeesTheModelAndThePlantGetsItsTorqueTheDelayLater) {
  const auto model = robot("cassie"), plant = robot("cassie", {{"springs", "free"}});
  romopt::test::ToySimulator sim;  // 1 ms steps
  sim.load(*plant, romopt::terrain::Terrain::flat());
  sim.set_state(plant->spec().neutral_q(), Eigen::VectorXd::Zero(plant->nv()));
  ProxyOptions po;
  po.springs = true;
  po.actuation_delay = 0.003;  // 3 steps
  romopt::closed_loop::Proxy proxy(model->spec(), *plant, po, sim.time_step());
  const Eigen::VectorXd level = Eigen::VectorXd::LinSpaced(10, 1.0, 10.0);
  StepController c(0.002, 0.010, level);
  std::vector<double> first_nonzero;
  romopt::sim::SimulateOptions so;
  so.stop = [&](const romopt::sim::SimState& s) {
    if (first_nonzero.empty() && s.u.norm() > 0) first_nonzero.push_back(s.time);
    return false;
  };
  const auto r = romopt::closed_loop::simulate(sim, c, 0.03, proxy, so);
  EXPECT_EQ(c.last_q_size, 19);
  EXPECT_EQ(r.steps, 30);
  // the command switches at 10 ms (the step from 10 to 11 ms): the plant feels it in the step from
  // 13 to 14 ms, so the state after that step (t = 14 ms) is the first with it
  ASSERT_EQ(first_nonzero.size(), 1u);
  EXPECT_NEAR(first_nonzero[0], 0.014, 1e-12);
  EXPECT_EQ(sim.state().u, level);
  // without the delay: the step from 10 to 11 ms
  romopt::closed_loop::Proxy prompt(model->spec(), *plant, ProxyOptions{}, sim.time_step());
  sim.set_state(plant->spec().neutral_q(), Eigen::VectorXd::Zero(plant->nv()));
  first_nonzero.clear();
  StepController c2(0.002, 0.010, level);
  romopt::closed_loop::simulate(sim, c2, 0.03, prompt, so);
  ASSERT_EQ(first_nonzero.size(), 1u);
  EXPECT_NEAR(first_nonzero[0], 0.011, 1e-12);
}

TEST(ProxySimulate, TheMotorLimitsClampAtMotorTorqueTimesGear) {
  const auto plant = robot("cassie", romopt::closed_loop::plant_robot_options({{"springs", "fixed"}, {"torque_limits", "urdf"}},
                                                                             ProxyOptions{true, true, 0.0, 0.0, {}, {}}, "cassie", "at"));
  const auto& ps = plant->spec();
  // hip roll, hip yaw 4.5 × 25; hip pitch, knee 12.2 × 16; toe 0.9 × 50 (N·m at the joint)
  const std::map<std::string, double> expected = {{"hip_roll", 112.5}, {"hip_yaw", 112.5}, {"hip_pitch", 195.2},
                                                  {"knee", 195.2},     {"toe", 45.0}};
  romopt::test::ToySimulator sim;
  sim.load(*plant, romopt::terrain::Terrain::flat());
  sim.set_state(ps.neutral_q(), Eigen::VectorXd::Zero(ps.nv));
  Eigen::VectorXd u = Eigen::VectorXd::Constant(ps.nu, 1000.0);
  for (int i = 1; i < ps.nu; i += 2) u[i] = -1000.0;
  sim.step(u);
  EXPECT_EQ(sim.state().clamped, ps.nu);
  for (int i = 0; i < ps.nu; ++i) {
    const std::string joint = ps.actuators[i].joint, kind = joint.substr(0, joint.rfind('_'));
    ASSERT_TRUE(expected.count(kind)) << joint;
    EXPECT_NEAR(ps.torque_limit[i], expected.at(kind), 1e-12) << joint;
    EXPECT_NEAR(sim.state().u[i], (i % 2 ? -1 : 1) * expected.at(kind), 1e-12) << joint;
  }
  // within the limits: applied unchanged
  const Eigen::VectorXd small = 0.5 * ps.torque_limit;
  sim.step(small);
  EXPECT_EQ(sim.state().clamped, 0);
  EXPECT_EQ(sim.state().u, small);
}
