// Pushes (romopt/sim/pushes.h): the JSON's errors, when a push acts (from its time, from a
// touchdown of its foot), its frame and the impulse it delivers, on a toy simulator that records
// the external forces of each step.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <map>

#include "romopt/common/error.h"
#include "romopt/multibody/model.h"
#include "romopt/plugin/registry.h"
#include "romopt/robot/robot.h"
#include "romopt/sim/pushes.h"
#include "toy_simulator.h"

using romopt::InputError;
using romopt::sim::Footstep;
using romopt::sim::PushSchedule;
using romopt::sim::parse_pushes;
using romopt::terrain::Terrain;
using nlohmann::json;

namespace {

/// The toy simulator, recording the external forces each step applied.
class RecordingSimulator : public romopt::test::ToySimulator {
 public:
  std::vector<std::vector<romopt::sim::ExternalForce>> applied;
  std::vector<double> step_start;

 protected:
  void do_step(const Eigen::VectorXd& u) override {
    applied.push_back(external_forces());
    step_start.push_back(state().time);
    ToySimulator::do_step(u);
  }
};

std::shared_ptr<romopt::robot::Robot> cassie() {
  return romopt::plugin::Registry::global().create<romopt::robot::Robot>("cassie");
}

std::string error_of(const json& j, const romopt::robot::Robot& r) {
  try {
    (void)parse_pushes(j, r.spec(), r.model(), "exp.json:/settings/pushes");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

/// Steps `n` times from the state the simulator is in, updating `schedule` before each step, with
/// `touchdowns[k]` the footsteps that step k − 1 completed.
void run(RecordingSimulator& sim, PushSchedule& schedule, int n, const std::map<int, std::vector<Footstep>>& touchdowns = {}) {
  for (int k = 0; k < n; ++k) {
    const auto it = touchdowns.find(k);
    schedule.update(sim, sim.state(), it == touchdowns.end() ? std::vector<Footstep>{} : it->second);
    sim.step(Eigen::VectorXd::Zero(sim.nu()));
  }
}

}  // namespace

TEST(Pushes, BadPushesAreRefusedAtTheirPointer) {
  auto r = cassie();
  auto has = [&](const json& j, const std::string& what) {
    const std::string e = error_of(j, *r);
    EXPECT_NE(e.find(what), std::string::npos) << j.dump() << " → " << e;
  };
  has(json::object(), "exp.json:/settings/pushes");
  has(json::array({1}), "/pushes/0");
  has(json::parse(R"([{"t": 1, "force": [0, 1, 0], "when": 2}])"), "/pushes/0/when: unknown key");
  has(json::parse(R"([{"t": 1}])"), "either \"force\"");
  has(json::parse(R"([{"t": 1, "force": [0, 1, 0], "impulse": [0, 1, 0]}])"), "either \"force\"");
  has(json::parse(R"([{"t": -1, "force": [0, 1, 0]}])"), "/pushes/0/t");
  has(json::parse(R"([{"t": 1, "duration": 0, "force": [0, 1, 0]}])"), "/pushes/0/duration");
  has(json::parse(R"([{"t": 1, "duration": 2, "force": [0, 1, 0]}])"), "/pushes/0/duration");
  has(json::parse(R"([{"t": 1, "force": [0, 1]}])"), "/pushes/0/force");
  has(json::parse(R"([{"t": 1, "force": [0, 1e6, 0]}])"), "/pushes/0/force/1");
  has(json::parse(R"([{"t": 1, "force": [0, 1, 0], "frame": "pelvis"}])"), "/pushes/0/frame");
  has(json::parse(R"([{"t": 1, "force": [0, 1, 0], "body": "torso"}])"), "has no body 'torso' (its bodies: pelvis");
  has(json::parse(R"([{"t": 1, "force": [0, 1, 0], "foot": "left"}])"), "give after_touchdown too");
  has(json::parse(R"([{"t": 1, "force": [0, 1, 0], "after_touchdown": 0.1, "foot": "middle"}])"),
      "has no foot 'middle' (its feet: ");
  has(json::parse(R"([{"t": 1, "force": [0, 1, 0], "after_touchdown": -0.1}])"), "/pushes/0/after_touchdown");
  EXPECT_EQ(error_of(json::parse(R"([{"t": 1, "force": [0, 1, 0], "after_touchdown": 0.1, "foot": "left"}])"), *r), "");
  EXPECT_TRUE(parse_pushes(nullptr, r->spec(), r->model(), "").empty());
}

TEST(Pushes, ATimedPushActsInTheStepsOfItsIntervalAndDeliversItsImpulse) {
  auto r = cassie();
  RecordingSimulator sim;
  sim.load(*r, Terrain::flat());
  const auto pushes = parse_pushes(json::parse(R"([{"t": 0.010, "duration": 0.020, "impulse": [0, 2, 0]}])"),
                                   r->spec(), r->model(), "");
  ASSERT_EQ(pushes.size(), 1u);
  EXPECT_EQ(pushes[0].body, 0);  // the base's body
  EXPECT_NEAR(pushes[0].force.y(), 100.0, 1e-9);
  PushSchedule schedule(pushes, r->spec(), sim.time_step());
  run(sim, schedule, 50);
  int first = -1, count = 0;
  for (size_t k = 0; k < sim.applied.size(); ++k)
    if (!sim.applied[k].empty()) {
      if (first < 0) first = static_cast<int>(k);
      ++count;
      EXPECT_EQ(sim.applied[k][0].body, 0);
      EXPECT_NEAR(sim.applied[k][0].force.y(), 100.0, 1e-9);
    }
  EXPECT_NEAR(sim.step_start[first], 0.010, 1e-12);
  EXPECT_EQ(count, 20);  // the steps starting in [0.010, 0.030)
  EXPECT_TRUE(sim.external_forces().empty());  // removed after it
  const json rep = schedule.report();
  EXPECT_NEAR(rep[0]["start"].get<double>(), 0.010, 1e-12);
  EXPECT_NEAR(rep[0]["end"].get<double>(), 0.030, 1e-12);
  EXPECT_EQ(rep[0]["steps"], 20);
  EXPECT_NEAR(rep[0]["impulse_world"][1].get<double>(), 2.0, 1e-9);
}

TEST(Pushes, APushAfterATouchdownWaitsForItsFootAtOrAfterItsTime) {
  auto r = cassie();
  RecordingSimulator sim;
  sim.load(*r, Terrain::flat());
  const auto pushes = parse_pushes(
      json::parse(R"([{"t": 0.004, "after_touchdown": 0.003, "foot": "right", "duration": 0.002, "force": [10, 0, 0]}])"),
      r->spec(), r->model(), "");
  int right = -1, left = -1;
  for (size_t f = 0; f < r->spec().feet.size(); ++f) (r->spec().feet[f].name == "right" ? right : left) = static_cast<int>(f);
  ASSERT_GE(right, 0);
  ASSERT_GE(left, 0);
  PushSchedule schedule(pushes, r->spec(), sim.time_step());
  const Eigen::Vector3d o = Eigen::Vector3d::Zero();
  Footstep early{0.002, right, o, 0, 0}, other{0.006, left, o, 0, 0}, due{0.012, right, o, 0, 0};
  // the footsteps completed by the step before: before t (ignored), the other foot's, then its own
  run(sim, schedule, 30, {{3, {early}}, {7, {other}}, {13, {due}}});
  std::vector<double> pushed;
  for (size_t k = 0; k < sim.applied.size(); ++k)
    if (!sim.applied[k].empty()) pushed.push_back(sim.step_start[k]);
  ASSERT_EQ(pushed.size(), 2u);
  EXPECT_NEAR(pushed[0], 0.015, 1e-12);
  EXPECT_NEAR(pushed[1], 0.016, 1e-12);
  EXPECT_NEAR(schedule.report()[0]["touchdown"].get<double>(), 0.012, 1e-12);
}

TEST(Pushes, AHeadingFramePushTurnsWithThePelvisAtItsStart) {
  auto r = cassie();
  RecordingSimulator sim;
  sim.load(*r, Terrain::flat());
  Eigen::VectorXd q = r->standing_pose();
  const Eigen::Quaterniond yaw(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()));
  q.segment<4>(3) << yaw.x(), yaw.y(), yaw.z(), yaw.w();
  sim.set_state(q, Eigen::VectorXd::Zero(r->nv()));
  const auto pushes = parse_pushes(json::parse(R"([{"t": 0, "duration": 0.002, "force": [0, 10, 0], "frame": "heading"}])"),
                                   r->spec(), r->model(), "");
  PushSchedule schedule(pushes, r->spec(), sim.time_step());
  run(sim, schedule, 5);
  ASSERT_FALSE(sim.applied[0].empty());
  // facing +y, "to the left" is −x
  EXPECT_NEAR(sim.applied[0][0].force.x(), -10.0, 1e-9);
  EXPECT_NEAR(sim.applied[0][0].force.y(), 0.0, 1e-9);
  EXPECT_EQ(schedule.report()[0]["frame"], "heading");
}
