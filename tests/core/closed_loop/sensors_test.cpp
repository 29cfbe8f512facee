// The proxy's sensors (romopt/closed_loop/sensors.h) on Cassie: exact without options, the JSON's
// errors, encoder quantization, each noise's spread and mean over many reads, a gyro bias held
// over a run and drawn again the same after reset, reproducible by seed, and the attitude error's
// size.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "romopt/closed_loop/proxy.h"
#include "romopt/closed_loop/sensors.h"
#include "romopt/common/error.h"
#include "romopt/plugin/registry.h"
#include "romopt/robot/robot.h"

using romopt::InputError;
using romopt::closed_loop::SensorOptions;
using romopt::closed_loop::Sensors;
using nlohmann::json;

namespace {

std::shared_ptr<romopt::robot::Robot> cassie() {
  return romopt::plugin::Registry::global().create<romopt::robot::Robot>("cassie");
}

struct Moments {
  double mean = 0, sd = 0;
};
Moments moments(const std::vector<double>& x) {
  Moments m;
  for (double e : x) m.mean += e;
  m.mean /= static_cast<double>(x.size());
  for (double e : x) m.sd += (e - m.mean) * (e - m.mean);
  m.sd = std::sqrt(m.sd / static_cast<double>(x.size() - 1));
  return m;
}

}  // namespace

TEST(Sensors, BadSettingsAreRefusedAtTheirPointer) {
  auto error = [](const json& j) {
    try {
      (void)SensorOptions::from_json(j, "exp.json:/settings/proxy/sensors");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(error(json::array()).find("/proxy/sensors: must be an object"), std::string::npos);
  EXPECT_NE(error({{"gps", 1}}).find("/sensors/gps: unknown key"), std::string::npos);
  EXPECT_NE(error({{"gyro_noise", -1}}).find("/sensors/gyro_noise: must be in [0, 10] rad/s"), std::string::npos);
  EXPECT_NE(error({{"encoder_resolution", 1}}).find("/sensors/encoder_resolution"), std::string::npos);
  EXPECT_NE(error({{"base_velocity_noise", "0.1"}}).find("/sensors/base_velocity_noise"), std::string::npos);
  EXPECT_NE(error({{"seed", -2}}).find("/sensors/seed: must be an integer >= 0"), std::string::npos);
  EXPECT_EQ(error({{"gyro_noise", 0.01}, {"seed", 3}}), "");
  // through the proxy's options, at the proxy's pointer
  try {
    (void)romopt::closed_loop::ProxyOptions::from_json({{"sensors", {{"attitude_noise", 1.0}}}}, "exp.json:/settings/proxy");
    ADD_FAILURE() << "accepted an attitude noise of 1 rad";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("exp.json:/settings/proxy/sensors/attitude_noise"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(romopt::closed_loop::ProxyOptions::from_json({{"sensors", {{"gyro_noise", 0.01}}}}, "").enabled());
}

TEST(Sensors, WithoutOptionsTheReadIsTheTruth) {
  auto r = cassie();
  Sensors s(r->spec(), SensorOptions{});
  const Eigen::VectorXd q = r->standing_pose(), v = Eigen::VectorXd::LinSpaced(r->nv(), -1, 1);
  Eigen::VectorXd qr, vr;
  s.measure(q, v, qr, vr);
  EXPECT_EQ(qr, q);
  EXPECT_EQ(vr, v);
}

TEST(Sensors, EncodersQuantizeAndEachNoiseHasItsSpread) {
  auto r = cassie();
  const auto& spec = r->spec();
  const Eigen::VectorXd q = r->standing_pose(), v = Eigen::VectorXd::LinSpaced(r->nv(), -1, 1);
  Eigen::VectorXd qr, vr;
  {  // quantization alone: each joint read is the nearest count
    SensorOptions o;
    o.encoder_resolution = 1e-3;
    Sensors s(spec, o);
    s.measure(q, v, qr, vr);
    for (int i = spec.base_nq; i < q.size(); ++i) {
      EXPECT_NEAR(qr[i], 1e-3 * std::round(q[i] / 1e-3), 1e-15) << spec.q_names[i];
      EXPECT_LE(std::abs(qr[i] - q[i]), 0.5e-3 + 1e-15);
    }
    EXPECT_EQ(qr.head(spec.base_nq), q.head(spec.base_nq));
    EXPECT_EQ(vr, v);
  }
  SensorOptions o;
  o.encoder_noise = 0.002;
  o.joint_velocity_noise = 0.05;
  o.gyro_noise = 0.01;
  o.gyro_bias = 0.02;
  o.base_velocity_noise = 0.03;
  o.seed = 11;
  Sensors s(spec, o);
  const Eigen::Vector3d bias = s.gyro_bias();
  EXPECT_GT(bias.norm(), 0.0);
  const int n = 4000;
  std::vector<double> joint_q, joint_v, gyro_x, base_vy;
  for (int k = 0; k < n; ++k) {
    s.measure(q, v, qr, vr);
    joint_q.push_back(qr[spec.base_nq + 2] - q[spec.base_nq + 2]);
    joint_v.push_back(vr[spec.base_nv + 3] - v[spec.base_nv + 3]);
    gyro_x.push_back(vr[3] - v[3]);
    base_vy.push_back(vr[1] - v[1]);
    EXPECT_EQ(qr.head<3>(), q.head<3>());  // the base position is passed exact
  }
  // the sample spread within 5 % (4000 draws: its standard error is 1.1 %), the mean within 4 σ/√n
  const double se = 4.0 / std::sqrt(static_cast<double>(n));
  const Moments mq = moments(joint_q), mv = moments(joint_v), mg = moments(gyro_x), mb = moments(base_vy);
  EXPECT_NEAR(mq.sd, 0.002, 0.05 * 0.002);
  EXPECT_NEAR(mq.mean, 0.0, se * 0.002);
  EXPECT_NEAR(mv.sd, 0.05, 0.05 * 0.05);
  EXPECT_NEAR(mb.sd, 0.03, 0.05 * 0.03);
  EXPECT_NEAR(mb.mean, 0.0, se * 0.03);
  EXPECT_NEAR(mg.sd, 0.01, 0.05 * 0.01);
  EXPECT_NEAR(mg.mean, bias.x(), se * 0.01);  // the bias is held over the run
  // reproducible: after reset the same bias and the same reads
  Eigen::VectorXd q1, v1;
  s.reset();
  EXPECT_EQ(s.gyro_bias(), bias);
  s.measure(q, v, q1, v1);
  Sensors t(spec, o);
  Eigen::VectorXd q2, v2;
  t.measure(q, v, q2, v2);
  EXPECT_EQ(q1, q2);
  EXPECT_EQ(v1, v2);
  o.seed = 12;
  Sensors u(spec, o);
  u.measure(q, v, q2, v2);
  EXPECT_NE(v1, v2);
}

TEST(Sensors, TheAttitudeErrorHasItsSpreadAndTheQuaternionStaysUnit) {
  auto r = cassie();
  Eigen::VectorXd q = r->standing_pose();
  const Eigen::Quaterniond truth(Eigen::AngleAxisd(0.7, Eigen::Vector3d(0.2, 0.3, 1).normalized()));
  q.segment<4>(3) << truth.x(), truth.y(), truth.z(), truth.w();
  const Eigen::VectorXd v = Eigen::VectorXd::Zero(r->nv());
  SensorOptions o;
  o.attitude_noise = 0.01;
  Sensors s(r->spec(), o);
  Eigen::VectorXd qr, vr;
  double sum2 = 0;
  const int n = 3000;
  for (int k = 0; k < n; ++k) {
    s.measure(q, v, qr, vr);
    const Eigen::Quaterniond read(qr[6], qr[3], qr[4], qr[5]);
    EXPECT_NEAR(read.norm(), 1.0, 1e-12);
    const double angle = truth.angularDistance(read);
    sum2 += angle * angle;
  }
  // three axes of σ each: the mean squared angle is 3 σ²
  EXPECT_NEAR(std::sqrt(sum2 / n), std::sqrt(3.0) * 0.01, 0.05 * std::sqrt(3.0) * 0.01);
  EXPECT_EQ(vr, v);
}
