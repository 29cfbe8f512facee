// Plugin `osc_balance` (kind controller): holds the robot standing on its feet with the
// operational-space controller (core/romopt/control/operational_space_controller.h) — CoM over
// the centre of the stance feet, pelvis orientation level with the initial heading — and follows
// the commanded pelvis height (a squat) at a limited rate. It does not walk: velocity and turning
// commands are refused (set to 0 with a message). The simplest controller of the closed-loop
// path: it exercises the simulator, the OSC and the `simulate` study without a planner.
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <memory>

#include "romopt/common/error.h"
#include "romopt/control/controller.h"
#include "romopt/control/operational_space_controller.h"
#include "romopt/multibody/multibody.h"
#include "romopt/optim/qp_solver.h"
#include "romopt/plugin/abi.h"
#include "romopt/plugin/registrar.h"
#include "romopt/plugin/registry.h"
#include "romopt/robot/robot.h"

namespace {

using namespace romopt;
using plugin::above;
using plugin::at_least;
using plugin::OptionType;
using plugin::within;

struct BalanceOptions {
  double period = 1e-3;
  double com_weight = 10, com_kp = 100, com_kd = 20;
  double pelvis_weight = 2, pelvis_kp = 200, pelvis_kd = 20;
  double height_rate = 0.1;  ///< m/s: how fast the pelvis height target moves
  std::string qp_solver = "active_set_qp";
  nlohmann::json qp_options = nlohmann::json::object();
};

class OscBalance final : public control::Controller {
 public:
  explicit OscBalance(BalanceOptions o) : o_(std::move(o)) {}
  double period() const override { return o_.period; }

  void start(const control::ControllerSetup& s) override {
    if (!s.robot) throw InputError("osc_balance", "no robot");
    robot_ = s.robot;
    const auto& spec = robot_->spec();
    if (spec.base_type != multibody::BaseType::kFloating)
      throw InputError("osc_balance", "robot '" + spec.name + "' has no floating base: osc_balance balances 3D robots");
    if (s.q0.size() != robot_->nq()) throw InputError("osc_balance", "initial state of the wrong size");
    auto qp = plugin::Registry::global().create<optim::QpSolver>(o_.qp_solver, o_.qp_options, "osc_balance/qp_solver");
    control::OscOptions oo;
    oo.friction = spec.friction_coefficient;
    oo.ground_normal = s.terrain.normal(s.q0[0], s.q0[1]);
    osc_ = std::make_unique<control::OperationalSpaceController>(
        robot_, oo, std::move(qp));
    const auto& m = robot_->model();
    com_ = osc_->add_output(control::com_output(), control::OscGains::uniform(3, o_.com_weight, o_.com_kp, o_.com_kd));
    pelvis_ = osc_->add_output(control::orientation_output(m.frameId(spec.base_link), "pelvis"),
                               control::OscGains::uniform(3, o_.pelvis_weight, o_.pelvis_kp, o_.pelvis_kd));
    feet_ = spec.standing.stance_feet;
    if (feet_.empty())
      for (int f = 0; f < static_cast<int>(spec.feet.size()); ++f) feet_.push_back(f);
    osc_->set_contacts(feet_);
    // the CoM target: over the centre of the stance feet's contact points, at the initial height
    multibody::Data<double> d(m);
    multibody::forwardKinematics<double>(m, d, s.q0);
    const Eigen::Vector3d c = multibody::centerOfMass(m, d);
    Eigen::Vector3d centre = Eigen::Vector3d::Zero();
    int n = 0;
    const auto pts = spec.contact_points();
    const auto frames = robot_->contact_frame_ids();
    for (size_t i = 0; i < pts.size(); ++i)
      if (std::find(feet_.begin(), feet_.end(), pts[i].foot) != feet_.end()) {
        centre += multibody::pointPosition(m, d, frames[i], Eigen::Vector3d(pts[i].point));
        ++n;
      }
    centre /= std::max(n, 1);
    com_target_ = Eigen::Vector3d(centre.x(), centre.y(), c.z());
    pelvis0_ = s.q0[2] - s.terrain.height(s.q0[0], s.q0[1]);
    height_ = pelvis0_;
    command_ = {};
    command_.pelvis_height = pelvis0_;
    // pelvis: level, with the initial heading
    const Eigen::Quaterniond q(s.q0[6], s.q0[3], s.q0[4], s.q0[5]);
    const Eigen::Vector3d x = q.toRotationMatrix().col(0);
    const double yaw = std::atan2(x.y(), x.x());
    const Eigen::Quaterniond level(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()));
    quat_ = Eigen::Vector4d(level.x(), level.y(), level.z(), level.w());
    last_t_ = s.t0;
  }

  control::CommandCheck set_command(const control::WalkingCommand& c) override {
    control::CommandLimits lim;
    lim.forward_velocity = lim.lateral_velocity = lim.turning_rate = 0.0;
    auto check = control::check_command(c, lim, command_);
    for (auto& m : check.messages)
      if (m.find("velocity") != std::string::npos || m.find("turning") != std::string::npos)
        m += " (osc_balance stands and squats; it does not walk)";
    if (!std::isfinite(check.applied.pelvis_height)) check.applied.pelvis_height = pelvis0_;
    command_ = check.applied;
    return check;
  }

  void compute(double t, const Eigen::Ref<const Eigen::VectorXd>& q, const Eigen::Ref<const Eigen::VectorXd>& v,
               Eigen::Ref<Eigen::VectorXd> u) override {
    if (!osc_) throw InputError("osc_balance", "compute() before start()");
    // rate-limited pelvis height target; the CoM follows it one to one
    const double dt = std::max(0.0, t - last_t_);
    last_t_ = t;
    const double step = o_.height_rate * dt;
    const double dh = std::clamp(command_.pelvis_height - height_, -step, step);
    height_ += dh;
    const double rate = dt > 0 ? dh / dt : 0.0;
    const Eigen::Vector3d yd = com_target_ + Eigen::Vector3d(0, 0, height_ - pelvis0_);
    osc_->set_target(com_, yd, Eigen::Vector3d(0, 0, rate), Eigen::Vector3d::Zero());
    osc_->set_target(pelvis_, quat_, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
    const Eigen::VectorXd qq = q, vv = v;
    const auto& tick = osc_->compute(qq, vv, u_);
    u = u_;
    tick_ = {};
    tick_.qp_seconds = tick.qp_seconds;
    tick_.qp_failed = tick.fallback;
    tick_.tracking = tick.tracking;
  }

  control::ControllerTick last_tick() const override { return tick_; }
  nlohmann::json statistics() const override {
    return {{"ticks", osc_ ? osc_->ticks() : 0}, {"qp_fallbacks", osc_ ? osc_->fallbacks() : 0}};
  }

 private:
  BalanceOptions o_;
  std::shared_ptr<const robot::Robot> robot_;
  std::unique_ptr<control::OperationalSpaceController> osc_;
  int com_ = -1, pelvis_ = -1;
  std::vector<int> feet_;
  Eigen::Vector3d com_target_ = Eigen::Vector3d::Zero();
  Eigen::Vector4d quat_ = Eigen::Vector4d(0, 0, 0, 1);
  double pelvis0_ = 0, height_ = 0, last_t_ = 0;
  control::WalkingCommand command_;
  control::ControllerTick tick_;
  Eigen::VectorXd u_;
};

void register_osc_balance(plugin::Registrar& r) {
  const BalanceOptions d;
  r.add<control::Controller>(
      {.description = "stands and squats (commanded pelvis height) with the operational-space QP controller: CoM "
                      "over the stance feet, pelvis level; refuses walking commands",
       .options = {{"period", OptionType::kNumber, d.period, "control period, s", within(1e-4, 0.05).note("s")},
                   {"com_weight", OptionType::kNumber, d.com_weight, "OSC weight of the CoM output", at_least(0)},
                   {"com_kp", OptionType::kNumber, d.com_kp, "CoM stiffness, 1/s^2", at_least(0)},
                   {"com_kd", OptionType::kNumber, d.com_kd, "CoM damping, 1/s", at_least(0)},
                   {"pelvis_weight", OptionType::kNumber, d.pelvis_weight, "OSC weight of the pelvis orientation",
                    at_least(0)},
                   {"pelvis_kp", OptionType::kNumber, d.pelvis_kp, "pelvis orientation stiffness, 1/s^2", at_least(0)},
                   {"pelvis_kd", OptionType::kNumber, d.pelvis_kd, "pelvis orientation damping, 1/s", at_least(0)},
                   {"height_rate", OptionType::kNumber, d.height_rate, "speed of the pelvis height target, m/s",
                    above(0)},
                   {"qp_solver", OptionType::kString, d.qp_solver, "qp_solver plugin"},
                   {"qp_options", OptionType::kObject, d.qp_options, "options of the qp_solver plugin"}},
       .check_options = {},
       .create =
           [](const plugin::Options& o) {
             BalanceOptions b;
             b.period = o.get<double>("period");
             b.com_weight = o.get<double>("com_weight");
             b.com_kp = o.get<double>("com_kp");
             b.com_kd = o.get<double>("com_kd");
             b.pelvis_weight = o.get<double>("pelvis_weight");
             b.pelvis_kp = o.get<double>("pelvis_kp");
             b.pelvis_kd = o.get<double>("pelvis_kd");
             b.height_rate = o.get<double>("height_rate");
             b.qp_solver = o.get<std::string>("qp_solver");
             b.qp_options = o.json().at("qp_options");
             return std::make_unique<OscBalance>(b);
           }});
}

}  // namespace

ROMOPT_PLUGIN("osc_balance", "controller", "1.0.0", register_osc_balance)
