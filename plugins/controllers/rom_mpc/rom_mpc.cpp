// Plugin `rom_mpc` (kind controller): the paper's Fig. 1 right half / Fig. 9. A time-based FSM
// alternates the stance foot every stride; every `replan_period` the ROM planner (rom_planner.h,
// Eq. 16) plans two strides from the measured ROM state (CoM relative to the stance foot, in the
// stride's heading frame), regularized toward the ROM's own gaits when its file carries a gait
// library; every control tick the operational-space controller (operational_space_controller.h,
// Eq. 17) tracks the plan's y_d (Table II: the second element not tracked), the pelvis
// orientation (level, the commanded heading: `heading_reference`), the swing foot along the
// clamped cubic spline from its lift-off point to the planned footstep (swing_foot_spline.h), the
// swing hip yaw and the swing toe (foot level). At a stance change the old stance foot's forces
// are blended out over `blend_time`. A planner failure keeps the previous plan (counted). With
// `plan_delay` / `plan_delay_measured` a plan is tracked only from a later tick, as a plan made
// off-board arrives (docs/control.md, "Planner latency").
#include <malloc.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <vector>

#include "romopt/common/error.h"
#include "romopt/control/controller.h"
#include "romopt/control/operational_space_controller.h"
#include "romopt/control/rom_planner.h"
#include "romopt/control/rom_prediction_error.h"
#include "romopt/control/swing_foot_spline.h"
#include "romopt/control/walking_fsm.h"
#include "romopt/io/json_file.h"
#include "romopt/multibody/multibody.h"
#include "romopt/optim/qp_solver.h"
#include "romopt/plugin/abi.h"
#include "romopt/plugin/registrar.h"
#include "romopt/plugin/registry.h"
#include "romopt/robot/robot.h"
#include "romopt/trajopt/hybrid_planner.h"
#include "romopt/trajopt/lip_rom.h"
#include "romopt/trajopt/rom_embedding_output.h"

namespace {

using namespace romopt;
using plugin::OptionType;

struct MpcOptions {
  double period = 1e-3;
  double replan_period = 0.01;
  double stride_duration = 0.35;
  std::string rom = "lip";  ///< "lip" or a ROM file
  /// The ROM's own optimal gaits for the planner's regularization (gait_library.h): a library
  /// file or a ROM file that carries one; "" = the ROM file's own, if it has one.
  std::string gait_library;
  /// The LIP's gait library, used when `rom` is "lip" and `gait_library` is empty (so that one
  /// set of options serves the LIP and the ROM files of an evaluate study, each with its own).
  std::string lip_gait_library;
  int lip_embedding_order = 2, lip_dynamics_order = 2;
  nlohmann::json planner = nlohmann::json::object();
  /// "com": the CoM planner (rom_planner.h; an embedding that is the CoM relative to the stance
  /// foot), or "hybrid": the general-ROM planner with the full robot's touchdown states
  /// (hybrid_planner.h; any ROM, with its gait library; the OSC then tracks the ROM's own y).
  std::string planner_type = "com";
  nlohmann::json hybrid_planner = nlohmann::json::object();
  double swing_height = 0.1;
  double blend_time = 0.03;
  /// Where the swing foot's spline starts: "stride" (at the stride's start, so that when the old
  /// stance foot is released after blend_time the spline already asks it to be up and rising) or
  /// "liftoff" (at the blend's end, from where the foot is then, at rest, over the stride's rest).
  std::string swing_start = "stride";
  /// Start phase: in double support the CoM is moved toward the first stance foot, reaching
  /// `start_velocity` at `start_shift` (m) from the feet's centre after `start_duration`, so the
  /// first stride begins near the lateral LIP orbit of a periodic gait instead of at rest.
  double start_duration = 0.4, start_shift = 0.02, start_velocity = 0.12;
  /// Track the commanded CoM height instead of the plan's z (for ROMs whose z is not actuated,
  /// like the LIP's ÿ_z = 0).
  bool regulate_height = true;
  /// The heading every stride's frame, the footsteps and the pelvis follow: "command" (the
  /// commanded turning rate integrated from the first stance foot's heading, the pelvis yaw held on
  /// it with K_p 50) or "foot" (the stance foot's line at the start of each stride, re-measured
  /// every stride, the pelvis yaw only damped, Table II's K_p 0: the heading drifts from the path
  /// in a turn, docs/results.md; with a yaw K_p the re-measured feet and the pelvis turn each
  /// other ever faster).
  std::string heading_reference = "command";
  /// The impact's CoM velocity change at touchdown, learned from the touchdowns: after each one,
  /// the measured ROM velocity `impact_window` s into the stride against the plan made before
  /// it, and the planner's touchdown velocity change moved by this gain times the difference
  /// (0: off, Eq. 15's impact-free touchdown). Per ROM coordinate (x, y, z); one number in the
  /// JSON sets all three. Under "hybrid" the change is the planner's post_impact_velocity_change,
  /// added to its impact map's.
  Eigen::Vector3d impact_adaptation = Eigen::Vector3d::Zero();
  double impact_window = 0.03;
  /// Forward-speed feedback: after each stride the CoM's mean velocity along the heading over
  /// it is compared with the command at the stride's start, and a scale on the forward velocity
  /// the planners are given moves by this gain times the relative shortfall (strides commanded
  /// at least 0.1 m/s; the scale within [0.5, 1.5]; 0: off). It removes a steady speed error
  /// whatever its cause (an impact, a ROM the robot does not follow exactly), so that two ROMs
  /// compared in closed loop walk the commanded speed. A scale, not an offset: the error grows
  /// with the speed, and what was learned at one segment's speed carries over to the next one's.
  double speed_feedback = 0.0;
  /// Planner latency: a plan made from the state at t is tracked from the first control tick at or
  /// after t + plan_delay (a transport delay, s), plus its own measured solve time (wall clock)
  /// when plan_delay_measured; until then the plan before it is tracked. With the measured time
  /// the planner is also busy until its plan is ready (one planner: the next plan starts at the
  /// first re-plan tick after it), and the runs depend on the machine's speed and load.
  double plan_delay = 0.0;
  bool plan_delay_measured = false;
  /// Keep freed heap memory in the process (mallopt) so the planner's solver does not page its
  /// work arrays in and out on every solve. Process-wide.
  bool keep_heap = true;
  std::string qp_solver = "active_set_qp";
  nlohmann::json gains = nlohmann::json::object();
};

Eigen::Matrix3d yaw_rotation(double yaw) { return Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix(); }

class RomMpc final : public control::Controller {
 public:
  explicit RomMpc(MpcOptions o) : o_(std::move(o)) {}
  double period() const override { return o_.period; }

  void start(const control::ControllerSetup& s) override {
    if (o_.keep_heap) {
      // Ipopt/MUMPS allocate and free their work arrays on every planner solve; with glibc's
      // defaults those go back to the kernel and fault in again each time (≈ 40 % of a warm
      // solve, docs/notes/2026-12-closed-loop.md): keep freed memory in the process instead (process-wide).
      mallopt(M_MMAP_THRESHOLD, 1 << 30);
      mallopt(M_TRIM_THRESHOLD, 1 << 30);
      mallopt(M_TOP_PAD, 64 << 20);
    }
    robot_ = s.robot;
    terrain_ = s.terrain;
    if (!robot_) throw InputError("rom_mpc", "no robot");
    const auto& spec = robot_->spec();
    if (spec.base_type != multibody::BaseType::kFloating || spec.feet.size() != 2)
      throw InputError("rom_mpc", "robot '" + spec.name + "': rom_mpc walks floating-base bipeds (two feet)");
    // the ROM
    if (o_.rom == "lip") {
      trajopt::LipRomConfig c;
      c.embedding_order = o_.lip_embedding_order;
      c.dynamics_order = o_.lip_dynamics_order;
      rom_ = std::make_shared<rom::Rom>(trajopt::lip_rom(*robot_, c));
    } else {
      rom_ = std::make_shared<rom::Rom>(rom::Rom::load(o_.rom));
    }
    std::shared_ptr<control::GaitLibrary> library;
    if (!o_.gait_library.empty())
      library = std::make_shared<control::GaitLibrary>(control::GaitLibrary::load(o_.gait_library));
    else if (o_.rom == "lip" && !o_.lip_gait_library.empty())
      library = std::make_shared<control::GaitLibrary>(control::GaitLibrary::load(o_.lip_gait_library));
    else if (rom_->metadata.contains("gait_library"))
      library = std::make_shared<control::GaitLibrary>(
          control::GaitLibrary::from_json(rom_->metadata["gait_library"], o_.rom + ":/metadata/gait_library"));
    hybrid_.reset();
    planner_.reset();
    prediction_.reset();
    {  // the command limits (the CoM planner's options, whichever planner runs)
      const auto lim = control::RomPlannerOptions::from_json(o_.planner, "rom_mpc/planner");
      limits_.forward_velocity = lim.max_forward_speed;
      limits_.lateral_velocity = lim.max_lateral_speed;
      limits_.turning_rate = lim.max_turning_rate;
    }
    if (o_.planner_type == "hybrid") {
      if (!library)
        throw InputError("rom_mpc/planner_type", "\"hybrid\" needs the ROM's gait library: the ROM file carries none and "
                                                 "the gait_library option is empty (make one with the gait_library study)");
      auto hopt = trajopt::HybridPlannerOptions::from_json(o_.hybrid_planner, "rom_mpc/hybrid_planner");
      hopt.stride_duration = o_.stride_duration;
      hybrid_ = std::make_unique<trajopt::HybridPlanner>(robot_, rom_, library, hopt);
    } else {
      auto popt = control::RomPlannerOptions::from_json(o_.planner, "rom_mpc/planner");
      popt.stride_duration = o_.stride_duration;
      planner_ = std::make_unique<control::RomPlanner>(*rom_, popt);
      if (library) planner_->set_gait_library(library);
      if (popt.regularization == "gait" && !planner_->gait_library())
        throw InputError("rom_mpc/planner/regularization",
                         "\"gait\" needs a gait library: the ROM file carries none and the gait_library option is empty "
                         "(make one with the gait_library study)");
      // how well the planner's ROM, and the LIP, predict the measured CoM acceleration
      const control::RomPlanner* pl = planner_.get();
      prediction_ = std::make_unique<control::RomPredictionError>(
          [pl](const Eigen::VectorXd& z) { return pl->problem().dynamics(z); }, control::RomPredictionError::lip(),
          o_.blend_time);
    }
    hybrid_plan_ = control::RomPlan{};
    pending_.clear();
    delayed_plan_ = control::RomPlan{};
    planner_busy_until_ = -1e300;
    tracked_made_t_ = 0.0, age_min_ = 1e300, age_max_ = 0.0, age_sum_ = 0.0, age_count_ = 0;
    hybrid_solves_ = 0;
    hybrid_iterations_.clear();
    hybrid_unconverged_ = 0;
    hybrid_retried_ = 0;
    failure_kinds_ = nlohmann::json::object();
    failure_log_ = nlohmann::json::array();
    fsm_ = control::WalkingFsm(o_.stride_duration, control::Side::kLeft, s.t0 + o_.start_duration);
    walk_t0_ = s.t0 + o_.start_duration;

    // the OSC and its outputs (Table II)
    auto qp = plugin::Registry::global().create<optim::QpSolver>(o_.qp_solver, nlohmann::json::object(),
                                                                 "rom_mpc/qp_solver");
    control::OscOptions oo;
    oo.friction = spec.friction_coefficient;
    oo.ground_normal = s.terrain.normal(s.q0[0], s.q0[1]);
    osc_ = std::make_unique<control::OperationalSpaceController>(robot_, oo, qp);
    const auto& m = robot_->model();
    auto g = [&](const char* key, Eigen::Vector3d w, Eigen::Vector3d kp, Eigen::Vector3d kd) {
      if (o_.gains.contains(key)) {
        const auto& j = o_.gains[key];
        auto rd = [&](const char* k, Eigen::Vector3d& x) {
          if (j.contains(k)) x = Eigen::Vector3d(j[k][0].get<double>(), j[k][1].get<double>(), j[k][2].get<double>());
        };
        rd("W", w);
        rd("Kp", kp);
        rd("Kd", kd);
      }
      return control::OscGains{w, kp, kd};
    };  // the gains' shape is checked with the options (check_options)
    for (int f = 0; f < 2; ++f) {
      const auto& foot = spec.feet[f];
      const int fr = m.frameId(foot.points.front().frame);
      Eigen::Vector3d mid = Eigen::Vector3d::Zero();
      for (const auto& p : foot.points) mid += p.point;
      mid /= static_cast<double>(foot.points.size());
      foot_frame_[f] = fr;
      foot_point_[f] = mid;
      const auto rom_gains = g("rom", {1.0, 0.0, 10.0}, {20, 0, 50}, {5, 0, 10});
      if (hybrid_) {  // the ROM's own y on this foot's side
        const control::Side side = foot.name.find("right") != std::string::npos ? control::Side::kRight : control::Side::kLeft;
        auto r = std::make_unique<trajopt::RomEmbeddingOutput>(*robot_, rom_, side, "rom (" + foot.name + " stance)");
        emb_out_[f] = r.get();
        rom_idx_[f] = osc_->add_output(std::move(r), rom_gains);
      } else {
        auto r = control::com_relative_point_output(fr, mid, "rom (" + foot.name + " stance)");
        rom_out_[f] = r.get();
        rom_idx_[f] = osc_->add_output(std::move(r), rom_gains);
      }
      swing_idx_[f] = osc_->add_output(control::point_output(fr, mid, foot.name + " swing"),
                                       g("swing_foot", {4, 4, 4}, {150, 150, 200}, {20, 20, 20}));
    }
    com_idx_ = osc_->add_output(control::com_output(), control::OscGains::uniform(3, 10.0, 100.0, 20.0));
    pelvis_idx_ = osc_->add_output(control::orientation_output(m.frameId(spec.base_link), "pelvis"),
                                   g("pelvis", {2, 4, 0.02}, {200, 200, o_.heading_reference == "command" ? 50.0 : 0.0},
                                     {10, 10, 10}));
    // swing hip yaw and toe: the joints whose names contain "hip_yaw" / "toe" and the side's name
    for (int f = 0; f < 2; ++f) {
      const std::string side = spec.feet[f].name.find("left") != std::string::npos ? "left" : "right";
      for (const auto& j : spec.joints) {
        if (j.name.find(side) == std::string::npos) continue;
        if (j.name.find("hip_yaw") != std::string::npos)
          hip_yaw_idx_[f] = osc_->add_output(control::joint_output(j.q_index, j.v_index, j.name),
                                             control::OscGains::uniform(1, 0.5, 40, 0.5));
        if (j.name.find("toe") != std::string::npos && j.name.find("crank") == std::string::npos)
          toe_idx_[f] = osc_->add_output(control::joint_output(j.q_index, j.v_index, j.name),
                                         control::OscGains::uniform(1, 2, 1500, 10)), toe_q_[f] = j.q_index;
      }
    }
    data_ = std::make_unique<multibody::Data<double>>(m);
    multibody::forwardKinematics<double>(m, *data_, s.q0);
    com0_ = multibody::centerOfMass(m, *data_);
    pelvis0_ = s.q0[2] - s.terrain.height(s.q0[0], s.q0[1]);
    {
      const Eigen::Vector3d l = multibody::pointPosition(m, *data_, foot_frame_[left_], foot_point_[left_]);
      const Eigen::Vector3d r = multibody::pointPosition(m, *data_, foot_frame_[1 - left_], foot_point_[1 - left_]);
      feet_centre_ = 0.5 * (l + r);
      com0_height_ = com0_.z() - feet_centre_.z();
      toward_left_ = (l - r);
      toward_left_.z() = 0;
      toward_left_.normalize();
    }
    // how the foot's pitch responds to its toe joint (its sign), at the initial pose
    for (int f = 0; f < 2; ++f) {
      if (toe_idx_[f] < 0) continue;
      Eigen::VectorXd qp = s.q0, qm = s.q0;
      qp[toe_q_[f]] += 1e-4;
      qm[toe_q_[f]] -= 1e-4;
      multibody::forwardKinematics<double>(m, *data_, qp);
      const double pp = foot_pitch(m, *data_, f);
      multibody::forwardKinematics<double>(m, *data_, qm);
      const double pm = foot_pitch(m, *data_, f);
      toe_sign_[f] = (pp - pm) / 2e-4;
    }
    command_ = {};
    touchdown_dv_.setZero();
    impact_pending_ = false;
    speed_scale_ = 1.0;
    heading_set_ = false;
    last_plan_t_ = -1e300;
    stride_ = -1;
    t0_ = s.t0;
  }

  control::CommandCheck set_command(const control::WalkingCommand& c) override {
    auto check = control::check_command(c, limits_, command_);
    command_ = check.applied;
    return check;
  }

  void compute(double t, const Eigen::Ref<const Eigen::VectorXd>& qr, const Eigen::Ref<const Eigen::VectorXd>& vr,
               Eigen::Ref<Eigen::VectorXd> u) override {
    if (!osc_) throw InputError("rom_mpc", "compute() before start()");
    tick_ = {};
    const Eigen::VectorXd q = qr, v = vr;
    const auto& m = robot_->model();
    auto& d = *data_;
    multibody::forwardKinematics<double>(m, d, q, v);
    const Eigen::Vector3d com = multibody::centerOfMass(m, d);
    const Eigen::Vector3d comv = multibody::centerOfMassVelocity(m, d);
    auto foot_pos = [&](int f) { return multibody::pointPosition(m, d, foot_frame_[f], foot_point_[f]); };
    // the friction cones: the terrain's normal under each contact point of the feet in contact
    auto normals = [&](std::initializer_list<int> feet) {
      std::vector<Eigen::Vector3d> n;
      for (int f : feet)
        for (const auto& pt : robot_->spec().feet[f].points) {
          const Eigen::Vector3d p = multibody::pointPosition(m, d, m.frameId(pt.frame), Eigen::Vector3d(pt.point));
          n.push_back(terrain_.normal(p.x(), p.y()));
        }
      return n;
    };
    const double pyaw = yaw_of(q);
    auto foot_yaw = [&](int f) {
      const Eigen::Vector3d dir = foot_line(m, d, f);
      if (dir.head<2>().norm() < 1e-9) return 0.0;
      double yaw = std::atan2(dir.y(), dir.x());
      // the foot's line may point backwards: take the direction closest to the pelvis heading
      if (std::cos(yaw - pyaw) < 0) yaw += M_PI;
      return std::atan2(std::sin(yaw), std::cos(yaw));
    };
    if (t < walk_t0_ - 1e-9) {  // start phase: double support, the CoM shifted toward the first stance foot
      const double T = o_.start_duration, s01 = std::clamp((t - t0_) / T, 0.0, 1.0);
      // cubic Hermite from (0, 0) to (shift, velocity) along the lateral direction
      const double h01 = -2 * s01 * s01 * s01 + 3 * s01 * s01, h11 = s01 * s01 * s01 - s01 * s01;
      const double y = h01 * o_.start_shift + h11 * T * o_.start_velocity;
      const double dh01 = (-6 * s01 * s01 + 6 * s01) / T, dh11 = (3 * s01 * s01 - 2 * s01) / T;
      const double yd = dh01 * o_.start_shift + dh11 * T * o_.start_velocity;
      const double ddh01 = (-12 * s01 + 6) / (T * T), ddh11 = (6 * s01 - 2) / (T * T);
      const double ydd = ddh01 * o_.start_shift + ddh11 * T * o_.start_velocity;
      Eigen::Vector3d target = com0_;
      target.head<2>() = feet_centre_.head<2>() + y * toward_left_.head<2>();
      osc_->set_contacts({0, 1}, {}, normals({0, 1}));
      for (int i = 0; i < osc_->num_outputs(); ++i) osc_->set_active(i, false);
      osc_->set_target(com_idx_, target, yd * toward_left_, ydd * toward_left_);
      osc_->set_target(pelvis_idx_, level(foot_yaw(left_)), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
      finish(q, v, u);
      return;
    }
    osc_->set_active(com_idx_, false);
    if (!heading_set_) {  // the commanded heading starts at the first stance foot's
      heading_ = foot_yaw(left_);
      heading_set_ = true;
    } else {
      heading_ += command_.turning_rate * (t - heading_t_);
    }
    heading_t_ = t;
    const auto st = fsm_.state(t);
    const int stance = st.stance == control::Side::kLeft ? left_ : 1 - left_;
    const int swing = 1 - stance;
    if (st.stride != stride_) {  // a new stride: the swing foot lifts off from where it is
      if (adapting() && have_plan() && stride_ >= 0) {
        // what the plan made before the touchdown expects a little into the new stride
        impact_prediction_ = current_plan().sample_rom(st.stride_start + o_.impact_window).ydot;
        impact_pending_ = true;
      }
      if (o_.speed_feedback > 0) {
        if (stride_ >= 0 && t > speed_t_ + 1e-6 && std::abs(speed_command_) >= 0.1) {
          const Eigen::Vector2d along(std::cos(speed_heading_), std::sin(speed_heading_));
          const double v_mean = along.dot((com - speed_com_).head<2>()) / (t - speed_t_);
          speed_scale_ = std::clamp(speed_scale_ + o_.speed_feedback * (speed_command_ - v_mean) / speed_command_, 0.5, 1.5);
        }
        speed_com_ = com;
        speed_t_ = t;
        speed_heading_ = heading_;
        speed_command_ = command_.forward_velocity;
      }
      stride_ = st.stride;
      liftoff_ = foot_pos(swing);
      liftoff_t_ = st.stride_start;
      lifted_ = o_.swing_start == "stride";
      stance_yaw_ = o_.heading_reference == "command" ? heading_ : foot_yaw(stance);
      stride_start_ = st.stride_start;
    }
    // re-plan
    if (hybrid_ && t - last_plan_t_ >= o_.replan_period - 1e-9 && t >= planner_busy_until_ - 1e-9) {
      last_plan_t_ = t;
      trajopt::HybridPlannerInput in;
      in.q = q;
      in.v = v;
      in.stance = st.stance;
      in.time_in_stride = st.time_in_stride;
      in.stance_heading = stance_yaw_;
      in.forward_velocity = speed_scale_ * command_.forward_velocity;
      in.turning_rate = command_.turning_rate;
      in.pelvis_height = std::isfinite(command_.pelvis_height) ? command_.pelvis_height : pelvis0_;
      const Eigen::Vector3d sf = foot_pos(stance);
      in.ground_normal = terrain_.normal(sf.x(), sf.y());
      in.ground_offset = in.ground_normal.dot(Eigen::Vector3d(sf.x(), sf.y(), terrain_.height(sf.x(), sf.y())));
      in.terrain = [this](double x, double y, double& h, Eigen::Vector3d& n) {
        h = terrain_.height(x, y);
        n = terrain_.normal(x, y);
      };
      if (adapting()) in.post_impact_velocity_change = touchdown_dv_;
      const auto t_start = std::chrono::steady_clock::now();
      std::string failure;
      bool ok = false;
      try {
        trajopt::HybridPlan plan;
        const optim::NlpResult r = hybrid_->plan(in, plan);
        ok = r.ok() && plan.valid;
        hybrid_iterations_.push_back(r.iterations);
        if (ok) {
          hybrid_plan_ = trajopt::to_rom_plan(plan, hybrid_->problem(), t);
          hybrid_gait_ = plan.gait;
          if (!delaying()) tracked_made_t_ = t;
          hybrid_unconverged_ += !plan.converged;
          hybrid_retried_ += plan.retried;
        } else {
          failure = "hybrid planner: " + std::string(optim::to_string(r.status)) + " " + r.message;
          const nlohmann::json worst = r.details.is_object() ? r.details.value("worst_violation", nlohmann::json()) : nullptr;
          count_failure(std::string(optim::to_string(r.status)), r.message, worst, t, st.time_in_stride, r.iterations);
        }
      } catch (const std::exception& e) {
        failure = std::string("hybrid planner: ") + e.what();
        count_failure("exception", e.what(), nullptr, t, st.time_in_stride, 0);
      }
      if (adapting() && impact_pending_ && st.time_in_stride >= o_.impact_window - 1e-9 &&
          hybrid_->problem().first_knot().size() == 6) {
        // the measured ROM velocity (the plan's first knot: the embedding of the measured state)
        // against what the plan before the touchdown expected; the next plans use the update
        impact_pending_ = false;
        const Eigen::Vector3d miss = hybrid_->problem().first_knot().tail<3>() - impact_prediction_;
        touchdown_dv_ = (touchdown_dv_ + o_.impact_adaptation.cwiseProduct(miss)).cwiseMax(-0.5).cwiseMin(0.5);
      }
      ++hybrid_solves_;
      tick_.planner_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
      if (delaying()) send(ok ? &hybrid_plan_ : nullptr, t, tick_.planner_seconds);
      tick_.planner_failed = !ok;
      planner_failures_ += !ok;
      if (!ok) {
        last_failure_ = failure + " at t = " + std::to_string(t);
        if (!first_failure_set_) {
          first_failure_ = last_failure_;
          first_failure_set_ = true;
        }
      }
    }
    if (planner_ && t - last_plan_t_ >= o_.replan_period - 1e-9 && t >= planner_busy_until_ - 1e-9) {
      last_plan_t_ = t;
      control::PlannerInput in;
      in.time = t;
      in.time_in_stride = st.time_in_stride;
      in.stance = st.stance;
      in.stance_foot = foot_pos(stance);
      in.stance_heading = stance_yaw_;
      const Eigen::Matrix3d Rh = yaw_rotation(stance_yaw_);
      in.z0.resize(6);
      in.z0 << Rh.transpose() * (com - in.stance_foot), Rh.transpose() * comv;
      {
        Eigen::VectorXd zr = in.z0;  // ROM coordinates: right support mirrored
        if (st.stance == control::Side::kRight) zr[1] = -zr[1], zr[4] = -zr[4];
        prediction_->add(t, st.stride, st.time_in_stride, zr);
        if (impact_pending_ && st.time_in_stride >= o_.impact_window - 1e-9) {
          impact_pending_ = false;
          const Eigen::Vector3d miss = zr.tail<3>() - impact_prediction_;
          touchdown_dv_ = (touchdown_dv_ + o_.impact_adaptation.cwiseProduct(miss)).cwiseMax(-0.5).cwiseMin(0.5);
        }
      }
      in.touchdown_velocity_change = touchdown_dv_;
      in.command.vx = speed_scale_ * command_.forward_velocity;
      in.command.vy = command_.lateral_velocity;
      in.command.turning_rate = command_.turning_rate;
      in.command.com_height = com_height_target();
      in.command.pelvis_height = std::isfinite(command_.pelvis_height) ? command_.pelvis_height : pelvis0_;
      {  // the ground's slope under the stance foot: the planned footsteps land on it
        const Eigen::Vector3d n = terrain_.normal(in.stance_foot.x(), in.stance_foot.y());
        in.ground_gradient = Eigen::Vector2d(-n.x() / n.z(), -n.y() / n.z());
      }
      const auto r = planner_->plan(in);
      tick_.planner_seconds = r.total_seconds;
      if (delaying()) send(r.ok() ? &planner_->plan() : nullptr, t, r.total_seconds);
      else if (r.ok()) tracked_made_t_ = t;
      tick_.planner_failed = !r.ok();
      planner_failures_ += !r.ok();
      if (!r.ok()) {
        last_failure_ = r.message;
        last_failure_ += " at t = ";
        last_failure_ += std::to_string(t);
        if (!first_failure_set_) {
          first_failure_ = last_failure_;
          first_failure_set_ = true;
        }
      }
    }
    if (delaying()) receive(t);
    if (!have_plan()) {  // nothing to track yet: hold with the OSC on both feet
      osc_->set_contacts({0, 1}, {}, normals({0, 1}));
      for (int i = 0; i < osc_->num_outputs(); ++i) osc_->set_active(i, false);
      osc_->set_target(pelvis_idx_, level(stance_yaw_), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
      finish(q, v, u);
      return;
    }
    const auto& plan = current_plan();
    {
      const double age = t - tracked_made_t_;
      age_min_ = std::min(age_min_, age), age_max_ = std::max(age_max_, age), age_sum_ += age, ++age_count_;
    }
    // the hybrid planner's y is the ROM's own, tracked in ROM coordinates (its output mirrors the
    // right side's signals); the CoM planner's is the CoM, tracked in physical coordinates
    auto sample = hybrid_ ? plan.sample_rom(t) : plan.sample(t);
    if (o_.regulate_height && hybrid_) {
      // a ROM without an input cannot climb back within a stride that starts from a sunk
      // measured state, and its plan follows the measurement down: hold the gait's height
      Eigen::VectorXd gy, gyd;
      (delaying() ? delayed_gait_ : hybrid_gait_).sample_rom(std::clamp(st.time_in_stride / o_.stride_duration, 0.0, 1.0), gy, gyd);
      sample.y.z() = gy(2);
      sample.ydot.z() = gyd(2);
      sample.yddot.z() = 0.0;
    }
    if (o_.regulate_height && !hybrid_) {
      // the LIP's ÿ_z = 0 leaves the planned height where the measured state puts it (the plan
      // starts at the measurement), so errors would accumulate: hold the commanded CoM height
      sample.y.z() = com_height_target();
      sample.ydot.z() = 0.0;
      sample.yddot.z() = 0.0;
    }
    // contacts: the stance foot, the old stance foot blended out at the start of a stride
    const double s_in = st.time_in_stride;
    if (s_in < o_.blend_time)
      osc_->set_contacts({stance, swing}, {1.0, 1.0 - s_in / o_.blend_time}, normals({stance, swing}));
    else
      osc_->set_contacts({stance}, {}, normals({stance}));
    // ROM output of the stance foot, in its heading frame; y₂ is not tracked (W = 0)
    Eigen::Vector3d y_origin = foot_pos(stance);  // the output's frame, for the tick's rom_y_world
    double y_yaw = stance_yaw_;
    if (hybrid_) {
      const auto& s0 = plan.strides[std::min<size_t>(sample.stride, plan.strides.size() - 1)];
      emb_out_[stance]->set_frame(s0.foot, s0.heading);
      y_origin = s0.foot, y_yaw = s0.heading;
    } else {
      rom_out_[stance]->set_rotation(yaw_rotation(stance_yaw_));
    }
    osc_->set_active(rom_idx_[swing], false);
    osc_->set_target(rom_idx_[stance], sample.y, sample.ydot, sample.yddot);
    // pelvis heading: from the stance foot's heading to the next footstep's over the stride (a
    // turning plan turns the footsteps; the pelvis and the swing hip yaw follow them)
    const double T_stride = std::max(plan.touchdown_time() - stride_start_, 1e-3);
    const auto headings = plan.footstep_headings();
    const double next_heading = headings.empty() ? stance_yaw_ : headings.front();
    const double dpsi = std::atan2(std::sin(next_heading - stance_yaw_), std::cos(next_heading - stance_yaw_));
    const double frac = std::clamp((t - stride_start_) / T_stride, 0.0, 1.0);
    if (o_.heading_reference == "command")
      osc_->set_target(pelvis_idx_, level(heading_), Eigen::Vector3d(0, 0, command_.turning_rate), Eigen::Vector3d::Zero());
    else
      osc_->set_target(pelvis_idx_, level(stance_yaw_ + frac * dpsi), Eigen::Vector3d(0, 0, dpsi / T_stride),
                       Eigen::Vector3d::Zero());
    // the swing foot along the spline to the planned footstep
    osc_->set_active(swing_idx_[stance], false);
    Eigen::Vector3d target = plan.next_footstep();
    // onto the terrain under it, as high above it as the stance foot's point is (the CoM planner
    // places the footstep on the plane of the stance foot's slope, the hybrid one on the plane
    // under the stance foot: no change on flat ground)
    const Eigen::Vector3d sf = foot_pos(stance);
    target.z() = terrain_.height(target.x(), target.y()) + sf.z() - terrain_.height(sf.x(), sf.y());
    tick_.swing_target = target;
    if (s_in >= o_.blend_time) {
      if (!lifted_) {  // swing_start "liftoff": the spline starts now, from here
        lifted_ = true;
        liftoff_ = foot_pos(swing);
        liftoff_t_ = t;
      }
      const double T = plan.touchdown_time() - liftoff_t_;
      const control::SwingFootSpline spline(liftoff_, target, Eigen::Vector3d::UnitZ(), o_.swing_height,
                                            std::max(T, 1e-3));
      const double ts = t - liftoff_t_;
      osc_->set_target(swing_idx_[swing], spline.position(ts), spline.velocity(ts), spline.acceleration(ts));
    } else {
      osc_->set_active(swing_idx_[swing], false);
    }
    // swing hip yaw straight; swing toe: keep the foot level (feedback on the foot's pitch)
    for (int f = 0; f < 2; ++f) {
      if (hip_yaw_idx_[f] >= 0) {
        if (f == swing)
        {
          // the swing foot's heading: the next footstep's, relative to the pelvis (hip yaw axis ≈ pelvis z)
          Eigen::VectorXd hy(1);
          hy[0] = std::atan2(std::sin(next_heading - pyaw), std::cos(next_heading - pyaw));
          osc_->set_target(hip_yaw_idx_[f], hy, Eigen::VectorXd::Zero(1), Eigen::VectorXd::Zero(1));
        }
        else
          osc_->set_active(hip_yaw_idx_[f], false);
      }
      if (toe_idx_[f] >= 0) {
        if (f == swing) {
          const double pitch = foot_pitch(m, d, f);
          // the ground's pitch along the foot under it (0 on flat ground): land the foot flat on a slope
          Eigen::Vector3d dir = foot_line(m, d, f);
          dir.z() = 0;
          double ground_pitch = 0;
          if (dir.norm() > 1e-9) {
            dir.normalize();
            const Eigen::Vector3d fp = foot_pos(f);
            const Eigen::Vector3d n = terrain_.normal(fp.x(), fp.y());
            ground_pitch = std::atan(-(n.x() * dir.x() + n.y() * dir.y()) / n.z());
          }
          Eigen::VectorXd qd(1);
          qd[0] = q[toe_q_[f]] - (pitch - ground_pitch) / toe_sign_[f];
          osc_->set_target(toe_idx_[f], qd, Eigen::VectorXd::Zero(1), Eigen::VectorXd::Zero(1));
        } else {
          osc_->set_active(toe_idx_[f], false);
        }
      }
    }
    finish(q, v, u);
    {  // the measured y (evaluated by the OSC) as a world point: its frame's origin plus y in the
      // frame's heading, the hybrid output's right-support y un-mirrored (the CoM planner's is the CoM)
      Eigen::Vector3d y = osc_->last_value(rom_idx_[stance]).y;
      if (hybrid_ && st.stance == control::Side::kRight) y.y() = -y.y();
      tick_.rom_y_world = y_origin + yaw_rotation(y_yaw) * y;
    }
  }

  control::ControllerTick last_tick() const override { return tick_; }
  nlohmann::json statistics() const override {
    return {{"planner_solves", planner_ ? planner_->solves() : hybrid_solves_},
            {"planner_type", o_.planner_type},
            {"planner_failures", planner_failures_},
            {"qp_fallbacks", osc_ ? osc_->fallbacks() : 0},
            {"rom", o_.rom},
            {"regularization", hybrid_ || (planner_ && planner_->uses_gaits()) ? "gait" : "command"},
            {"first_planner_failure", first_failure_},
            {"last_planner_failure", last_failure_},
            {"stride_duration", o_.stride_duration},
            {"touchdown_velocity_change", {touchdown_dv_.x(), touchdown_dv_.y(), touchdown_dv_.z()}},
            {"speed_scale", speed_scale_},
            {"planner_failure_kinds", failure_kinds_},
            {"planner_failure_log", failure_log_},
            {"planner_unconverged_accepted", hybrid_unconverged_},
            {"planner_cold_retries_succeeded", hybrid_retried_},
            {"planner_iterations", iteration_summary()},
            {"plan_age", age_count_ == 0 ? nlohmann::json() : nlohmann::json{{"min", age_min_}, {"max", age_max_},
                                                                               {"mean", age_sum_ / age_count_}}},
            {"rom_prediction_error", prediction_ ? prediction_->to_json() : nlohmann::json()}};
  }

 private:
  bool adapting() const { return o_.impact_adaptation.maxCoeff() > 0; }
  /// The plan tracked now: the newest one, or with a planner latency the newest one arrived.
  bool have_plan() const {
    if (delaying()) return delayed_plan_.valid;
    return hybrid_ ? hybrid_plan_.valid : planner_->has_plan();
  }
  const control::RomPlan& current_plan() const {
    if (delaying()) return delayed_plan_;
    return hybrid_ ? hybrid_plan_ : planner_->plan();
  }
  bool delaying() const { return o_.plan_delay > 0 || o_.plan_delay_measured; }
  /// A plan made from the state at t in `seconds` (null: the planner failed, nothing is sent).
  void send(const control::RomPlan* plan, double t, double seconds) {
    const double solve = o_.plan_delay_measured ? seconds : 0.0;
    if (o_.plan_delay_measured) planner_busy_until_ = t + solve;
    if (plan) pending_.push_back({t, t + o_.plan_delay + solve, *plan, hybrid_gait_});
  }
  /// The plans that have arrived by t: the newest of them is tracked from now on.
  void receive(double t) {
    while (!pending_.empty() && pending_.front().ready <= t + 1e-9) {
      delayed_plan_ = std::move(pending_.front().plan);
      tracked_made_t_ = pending_.front().made;
      delayed_gait_ = std::move(pending_.front().gait);
      pending_.pop_front();
    }
  }
  void finish(const Eigen::VectorXd& q, const Eigen::VectorXd& v, Eigen::Ref<Eigen::VectorXd> u) {
    const auto& k = osc_->compute(q, v, u_);
    u = u_;
    tick_.qp_seconds = k.qp_seconds;
    tick_.qp_failed = k.fallback;
    tick_.tracking = k.tracking;
  }
  /// CoM height above the stance foot to hold: the initial one, moved with a commanded pelvis height.
  double com_height_target() const {
    return com0_height_ + (std::isfinite(command_.pelvis_height) ? command_.pelvis_height - pelvis0_ : 0.0);
  }
  static double yaw_of(const Eigen::VectorXd& q) {
    const Eigen::Matrix3d R = Eigen::Quaterniond(q[6], q[3], q[4], q[5]).toRotationMatrix();
    return std::atan2(R(1, 0), R(0, 0));
  }
  static Eigen::VectorXd level(double yaw) {
    const Eigen::Quaterniond r(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()));
    return Eigen::Vector4d(r.x(), r.y(), r.z(), r.w());
  }
  /// Foot f's line, front minus rear contact point, in the world (after forward kinematics).
  Eigen::Vector3d foot_line(const multibody::Model& m, const multibody::Data<double>& d, int f) const {
    const auto& pts = robot_->spec().feet[f].points;
    return multibody::pointPosition(m, d, foot_frame_[f], Eigen::Vector3d(pts.front().point)) -
           multibody::pointPosition(m, d, foot_frame_[f], Eigen::Vector3d(pts.back().point));
  }
  /// The pitch of foot f's line above the horizontal.
  double foot_pitch(const multibody::Model& m, const multibody::Data<double>& d, int f) const {
    const Eigen::Vector3d dir = foot_line(m, d, f);
    return std::atan2(dir.z(), dir.head<2>().norm());
  }

  MpcOptions o_;
  std::shared_ptr<const robot::Robot> robot_;
  terrain::Terrain terrain_;
  std::shared_ptr<rom::Rom> rom_;
  std::unique_ptr<control::RomPlanner> planner_;
  std::unique_ptr<trajopt::HybridPlanner> hybrid_;
  /// The command limits: the planner options' max_forward_speed etc. (before start: 1.5, 0.5, 1.5).
  control::CommandLimits limits_ = [] {
    control::CommandLimits l;
    l.forward_velocity = 1.5;
    l.lateral_velocity = 0.5;
    l.turning_rate = 1.5;
    return l;
  }();
  control::RomPlan hybrid_plan_;
  control::Gait hybrid_gait_;
  /// Planner latency (plan_delay): the plans on their way, in the order made, and the one tracked.
  struct PendingPlan {
    double made = 0.0;   ///< the time of the state it was planned from
    double ready = 0.0;  ///< when it arrives
    control::RomPlan plan;
    control::Gait gait;
  };
  std::deque<PendingPlan> pending_;
  control::RomPlan delayed_plan_;
  control::Gait delayed_gait_;
  double planner_busy_until_ = -1e300;
  /// The tracked plan's age (now minus the time of the state it was planned from) over the ticks
  /// that tracked one: min, max, sum, count.
  double tracked_made_t_ = 0.0, age_min_ = 1e300, age_max_ = 0.0, age_sum_ = 0.0;
  long age_count_ = 0;
  long hybrid_solves_ = 0;
  trajopt::RomEmbeddingOutput* emb_out_[2] = {nullptr, nullptr};
  std::unique_ptr<control::RomPredictionError> prediction_;
  control::WalkingFsm fsm_{0.35};
  std::unique_ptr<control::OperationalSpaceController> osc_;
  std::unique_ptr<multibody::Data<double>> data_;
  control::ComRelativePointOutput* rom_out_[2] = {nullptr, nullptr};
  int rom_idx_[2] = {-1, -1}, swing_idx_[2] = {-1, -1}, hip_yaw_idx_[2] = {-1, -1}, toe_idx_[2] = {-1, -1};
  int toe_q_[2] = {0, 0};
  double toe_sign_[2] = {1.0, 1.0};
  int pelvis_idx_ = -1, com_idx_ = -1;
  double walk_t0_ = 0, pelvis0_ = 0, com0_height_ = 0.85;
  Eigen::Vector3d com0_ = Eigen::Vector3d::Zero(), feet_centre_ = Eigen::Vector3d::Zero(),
                  toward_left_ = Eigen::Vector3d::UnitY();
  int foot_frame_[2] = {-1, -1};
  Eigen::Vector3d foot_point_[2];
  int left_ = 0;
  control::WalkingCommand command_;
  double last_plan_t_ = -1e300, stride_start_ = 0, stance_yaw_ = 0, t0_ = 0;
  int stride_ = -1;
  Eigen::Vector3d liftoff_ = Eigen::Vector3d::Zero();
  double liftoff_t_ = 0;  ///< when the swing spline starts (swing_start)
  bool lifted_ = true;
  Eigen::Vector3d touchdown_dv_ = Eigen::Vector3d::Zero(), impact_prediction_ = Eigen::Vector3d::Zero();
  bool impact_pending_ = false;
  double speed_scale_ = 1, speed_t_ = 0, speed_heading_ = 0, speed_command_ = 0;  ///< speed_feedback's state
  Eigen::Vector3d speed_com_ = Eigen::Vector3d::Zero();
  double heading_ = 0, heading_t_ = 0;  ///< the commanded heading (heading_reference "command") and its time
  bool heading_set_ = false;
  long planner_failures_ = 0;
  /// Why the general planner failed: count per "status" or "status: the most violated constraint's
  /// kind or variable" (HybridPlannerProblem::Violation::what), and the solver's
  /// iterations per plan, failed ones included: they tell an iteration limit on a feasible
  /// problem from an infeasible one.
  nlohmann::json failure_kinds_ = nlohmann::json::object();
  std::vector<int> hybrid_iterations_;
  long hybrid_unconverged_ = 0;
  long hybrid_retried_ = 0;  ///< plans the cold retry gave after the warm start failed (hybrid_planner retry)
  nlohmann::json failure_log_ = nlohmann::json::array();  ///< the first kFailureLog failures: t, phase, kind
  static constexpr size_t kFailureLog = 200;
  /// `worst`: the planner's details["worst_violation"] (null when it gave none).
  void count_failure(const std::string& status, const std::string& message, const nlohmann::json& worst, double t,
                     double time_in_stride, int iterations) {
    std::string key = status;
    if (worst.is_object() && worst.contains("what")) key += ": " + worst["what"].get<std::string>();
    failure_kinds_[key] = failure_kinds_.value(key, 0) + 1;
    if (failure_log_.size() < kFailureLog)
      failure_log_.push_back({{"t", t}, {"time_in_stride", time_in_stride}, {"iterations", iterations}, {"why", message}});
  }
  nlohmann::json iteration_summary() const {
    if (hybrid_iterations_.empty()) return nullptr;
    std::vector<int> it = hybrid_iterations_;
    std::sort(it.begin(), it.end());
    const auto at = [&](double f) { return it[std::min(it.size() - 1, static_cast<size_t>(f * it.size()))]; };
    return {{"median", at(0.5)}, {"p99", at(0.99)}, {"max", it.back()}};
  }
  std::string first_failure_, last_failure_;
  bool first_failure_set_ = false;
  control::ControllerTick tick_;
  Eigen::VectorXd u_;
};

/// impact_adaptation's gains: one number for all three ROM coordinates or one per coordinate,
/// each within [0, 1]; nullopt otherwise.
std::optional<Eigen::Vector3d> impact_gains(const nlohmann::json& j) {
  Eigen::Vector3d g;
  if (j.is_number()) {
    g.setConstant(j.get<double>());
  } else if (j.is_array() && j.size() == 3 && std::all_of(j.begin(), j.end(), [](const auto& x) { return x.is_number(); })) {
    for (int i = 0; i < 3; ++i) g(i) = j[i].get<double>();
  } else {
    return std::nullopt;
  }
  if (!(g.minCoeff() >= 0 && g.maxCoeff() <= 1)) return std::nullopt;
  return g;
}

/// What check_hybrid_library reads of one JSON file: its n_y (a ROM file's; 3 if none), whether it
/// is a ROM file, whether it carries a gait library in its metadata, and whether the library it
/// stands for (a ROM file's metadata's, else the file itself) has the ROM output and touchdown
/// states the general planner needs.
struct LibraryFileFacts {
  bool is_rom = false, has_library = false, library_ok = false;
  int ny = 3;
};

/// The facts of `path`, parsed once per process and file version (size and modification time):
/// an evaluate study checks the same controller options for every task, and the ROM files and
/// gait libraries are megabytes of JSON. Throws (with the file's name) where the file cannot be
/// read or its library has no gaits.
LibraryFileFacts library_file_facts(const std::string& path) {
  static std::mutex mutex;
  static std::map<std::string, std::pair<std::string, LibraryFileFacts>> cache;
  std::error_code ec;
  const auto size = std::filesystem::file_size(path, ec);
  const auto mtime = ec ? std::filesystem::file_time_type{} : std::filesystem::last_write_time(path, ec);
  const std::string version = ec ? std::string() : std::to_string(size) + "/" + std::to_string(mtime.time_since_epoch().count());
  {
    std::lock_guard<std::mutex> lock(mutex);
    const auto it = cache.find(path);
    if (!version.empty() && it != cache.end() && it->second.first == version) return it->second.second;
  }
  const nlohmann::json j = io::read_json_file(path);
  LibraryFileFacts f;
  f.is_rom = j.value("schema", "") == "romopt.rom/1";
  f.ny = j.value("n_y", 3);
  f.has_library = j.contains("metadata") && j["metadata"].contains("gait_library");
  if (f.has_library || !f.is_rom) {
    const auto& g0 = (f.has_library ? j["metadata"]["gait_library"] : j).at("gaits").at(0);
    f.library_ok = g0.contains("rom") && g0.contains("touchdown");
  }
  if (!version.empty()) {
    std::lock_guard<std::mutex> lock(mutex);
    cache[path] = {version, f};
  }
  return f;
}

/// What the general planner needs before any work starts: a gait library with the ROM's output
/// and touchdown states (from gait_library, the LIP's lip_gait_library, or the ROM file's own)
/// and per-coordinate weights of the ROM's dimension.
void check_hybrid_library(const nlohmann::json& o, const trajopt::HybridPlannerOptions& ho, std::vector<Issue>& issues) {
  const std::string rom = o.at("rom").get<std::string>();
  int ny = 3;
  std::optional<LibraryFileFacts> lib;
  std::string where;
  try {
    if (!o.at("gait_library").get<std::string>().empty()) {
      where = "/gait_library";
      lib = library_file_facts(o.at("gait_library").get<std::string>());
      if (lib->is_rom && !lib->has_library) {
        issues.push_back({where, "cannot read the gait library: " + o.at("gait_library").get<std::string>() +
                                     " is a ROM file that carries none (make one with the gait_library study)"});
        return;
      }
    } else if (rom == "lip") {
      where = "/lip_gait_library";
      if (o.at("lip_gait_library").get<std::string>().empty()) {
        issues.push_back({"/planner_type", "\"hybrid\" with rom \"lip\" needs lip_gait_library (the LIP's gaits, e.g. "
                                           "models/gait_library_cassie_lip.json) or gait_library"});
        return;
      }
      lib = library_file_facts(o.at("lip_gait_library").get<std::string>());
    }
    if (rom != "lip") {
      const LibraryFileFacts r = library_file_facts(rom);
      ny = r.ny;
      if (!lib) {
        where = "/rom";
        if (!r.has_library) {
          issues.push_back({"/planner_type", "\"hybrid\" needs the ROM's gait library: " + rom +
                                                 " carries none and gait_library is empty (make one with the gait_library study)"});
          return;
        }
        lib = r;
      }
    }
    if (lib && !lib->library_ok)
      issues.push_back({where, "the gait library has no ROM output or touchdown states (rebuild it with the gait_library study)"});
  } catch (const std::exception& e) {
    issues.push_back({where.empty() ? "/rom" : where, std::string("cannot read the gait library: ") + e.what()});
    return;
  }
  for (auto [key, w] : {std::pair{"/hybrid_planner/w_y", &ho.w_y}, std::pair{"/hybrid_planner/w_ydot", &ho.w_ydot}})
    if (!w->empty() && static_cast<int>(w->size()) != ny)
      issues.push_back({key, "must have one weight per ROM coordinate (" + std::to_string(ny) + ")"});
}

void register_rom_mpc(plugin::Registrar& r) {
  const MpcOptions d;
  r.add<control::Controller>(
      {.description = "walks with the ROM MPC planner (Eq. 16) and the operational-space QP controller (Eq. 17): "
                      "time-based FSM, swing-foot splines, Table II gains",
       .options = {{"period", OptionType::kNumber, d.period, "OSC control period, s"},
                   {"replan_period", OptionType::kNumber, d.replan_period, "planner period, s"},
                   {"stride_duration", OptionType::kNumber, d.stride_duration, "stride duration, s"},
                   {"rom", OptionType::kString, d.rom, "\"lip\" or a ROM file (CoM-relative-to-stance-foot embedding)"},
                   {"gait_library", OptionType::kString, d.gait_library,
                    "the ROM's optimal gaits for the planner's regularization: a gait_library result or a ROM file "
                    "carrying one (\"\": the ROM file's own, if any; docs/control.md)"},
                   {"lip_gait_library", OptionType::kString, d.lip_gait_library,
                    "the LIP's gait library when rom is \"lip\" and gait_library is empty (a gait_library result)"},
                   {"lip_embedding_order", OptionType::kInt, d.lip_embedding_order, "LIP bases: embedding order"},
                   {"lip_dynamics_order", OptionType::kInt, d.lip_dynamics_order, "LIP bases: dynamics order"},
                   {"planner", OptionType::kObject, d.planner, "RomPlannerOptions (docs/control.md)"},
                   {"planner_type", OptionType::kString, d.planner_type,
                    "\"com\" (the CoM planner, Eq. 16) or \"hybrid\" (the general-ROM planner with full-order touchdown "
                    "states, paper §IX; any ROM with a gait library carrying touchdown states)"},
                   {"hybrid_planner", OptionType::kObject, d.hybrid_planner, "HybridPlannerOptions (docs/control.md)"},
                   {"swing_height", OptionType::kNumber, d.swing_height, "swing-foot apex height, m"},
                   {"blend_time", OptionType::kNumber, d.blend_time, "force blending at a stance change, s"},
                   {"swing_start", OptionType::kString, d.swing_start,
                    "where the swing foot's spline starts: \"stride\" (at the stride's start) or \"liftoff\" (at the "
                    "end of blend_time, from the foot at rest); docs/control.md"},
                   {"start_duration", OptionType::kNumber, d.start_duration,
                    "start phase in double support before the first stride, s"},
                   {"start_shift", OptionType::kNumber, d.start_shift,
                    "CoM shift toward the first stance foot at the end of the start phase, m"},
                   {"start_velocity", OptionType::kNumber, d.start_velocity,
                    "CoM velocity toward the first stance foot at the end of the start phase, m/s"},
                   {"regulate_height", OptionType::kBool, d.regulate_height,
                    "track the commanded CoM height instead of the plan's (LIP: its z is not actuated)"},
                   {"heading_reference", OptionType::kString, d.heading_reference,
                    "\"command\" (the commanded turning rate integrated; pelvis yaw K_p 50) or \"foot\" (each stride's frame "
                    "and the pelvis from the stance foot's measured heading; yaw K_p 0, Table II); docs/control.md"},
                   {"impact_adaptation", OptionType::kAny, 0.0,
                    "gain of the learned touchdown velocity change, one number or [x, y, z] per ROM coordinate, each in "
                    "[0, 1] (0: the impact-free touchdown of Eq. 15; docs/control.md)"},
                   {"speed_feedback", OptionType::kNumber, d.speed_feedback,
                    "gain per stride of the scale on the planners' forward velocity that makes the walked speed the "
                    "commanded one, in [0, 1] (0: off; docs/control.md)"},
                   {"plan_delay", OptionType::kNumber, d.plan_delay,
                    "planner latency: a plan is tracked from this long after the state it was planned from, s "
                    "(a transport delay; 0: at once; docs/control.md)"},
                   {"plan_delay_measured", OptionType::kBool, d.plan_delay_measured,
                    "add each plan's own measured solve time (wall clock) to plan_delay and keep the planner busy "
                    "until then (runs then depend on the machine's speed)"},
                   {"impact_window", OptionType::kNumber, d.impact_window,
                    "how far into a stride the impact's velocity change is measured, s"},
                   {"keep_heap", OptionType::kBool, d.keep_heap,
                    "keep freed heap memory in the process (mallopt; faster planner solves; process-wide)"},
                   {"qp_solver", OptionType::kString, d.qp_solver, "qp_solver plugin"},
                   {"gains", OptionType::kObject, d.gains,
                    "per output (rom, swing_foot, pelvis): {\"W\": [3], \"Kp\": [3], \"Kd\": [3]} (defaults: Table II's, "
                    "except rom W 1/0/10, Kp 20/0/50, Kd 5/0/10, swing_foot Kd 20 and, with heading_reference \"command\", "
                    "the pelvis yaw Kp 50: docs/control.md)"}},
       .check_options =
           [](const nlohmann::json& o, std::vector<Issue>& issues) {
             const double p = o.at("period").get<double>();
             if (!(p >= 1e-4 && p <= 0.01)) issues.push_back({"/period", "must be within [1e-4, 0.01] s"});
             if (!(o.at("replan_period").get<double>() >= p)) issues.push_back({"/replan_period", "must be >= period"});
             if (!(o.at("stride_duration").get<double>() > 0.1)) issues.push_back({"/stride_duration", "must be > 0.1 s"});
             if (!(o.at("start_duration").get<double>() >= 0)) issues.push_back({"/start_duration", "must be >= 0 s"});
             for (auto it = o.at("gains").begin(); it != o.at("gains").end(); ++it) {
               const std::string at = "/gains/" + it.key();
               if (it.key() != "rom" && it.key() != "swing_foot" && it.key() != "pelvis") {
                 issues.push_back({at, "unknown output (known: rom, swing_foot, pelvis)"});
                 continue;
               }
               if (!it->is_object()) {
                 issues.push_back({at, "must be an object {\"W\": [3], \"Kp\": [3], \"Kd\": [3]}"});
                 continue;
               }
               for (auto g = it->begin(); g != it->end(); ++g) {
                 const bool three = g->is_array() && g->size() == 3 &&
                                    std::all_of(g->begin(), g->end(), [](const nlohmann::json& x) { return x.is_number(); });
                 if (g.key() != "W" && g.key() != "Kp" && g.key() != "Kd")
                   issues.push_back({at + "/" + g.key(), "unknown gain (known: W, Kp, Kd)"});
                 else if (!three)
                   issues.push_back({at + "/" + g.key(), "must be an array of 3 numbers"});
               }
             }
             if (!(o.at("blend_time").get<double>() >= 0)) issues.push_back({"/blend_time", "must be >= 0 s"});
             const std::string ss = o.at("swing_start").get<std::string>();
             if (ss != "stride" && ss != "liftoff") issues.push_back({"/swing_start", "must be \"stride\" or \"liftoff\""});
             const std::string pt = o.at("planner_type").get<std::string>();
             if (pt != "com" && pt != "hybrid") issues.push_back({"/planner_type", "must be \"com\" or \"hybrid\""});
             try {
               const auto ho = trajopt::HybridPlannerOptions::from_json(o.at("hybrid_planner"), "/hybrid_planner");
               if (pt == "hybrid") check_hybrid_library(o, ho, issues);
             } catch (const InputError& e) {
               if (e.issues().empty()) issues.push_back({"/hybrid_planner", e.what()});
               for (const auto& i : e.issues()) issues.push_back(i);
             }
             const std::string hr = o.at("heading_reference").get<std::string>();
             if (hr != "foot" && hr != "command") issues.push_back({"/heading_reference", "must be \"foot\" or \"command\""});
             const double iw = o.at("impact_window").get<double>();
             if (!impact_gains(o.at("impact_adaptation")))
               issues.push_back({"/impact_adaptation", "must be a number or an array of 3 numbers, each within [0, 1]"});
             const double sf = o.at("speed_feedback").get<double>();
             if (!(sf >= 0 && sf <= 1)) issues.push_back({"/speed_feedback", "must be within [0, 1]"});
             const double pd = o.at("plan_delay").get<double>();
             if (!(pd >= 0 && pd <= 1)) issues.push_back({"/plan_delay", "must be within [0, 1] s"});
             if (!(iw > 0 && iw < o.at("stride_duration").get<double>()))
               issues.push_back({"/impact_window", "must be within (0, stride_duration) s"});
           },
       .create =
           [](const plugin::Options& o) {
             MpcOptions m;
             m.period = o.get<double>("period");
             m.replan_period = o.get<double>("replan_period");
             m.stride_duration = o.get<double>("stride_duration");
             m.rom = o.get<std::string>("rom");
             m.gait_library = o.get<std::string>("gait_library");
             m.lip_gait_library = o.get<std::string>("lip_gait_library");
             m.lip_embedding_order = o.get<int>("lip_embedding_order");
             m.lip_dynamics_order = o.get<int>("lip_dynamics_order");
             m.planner = o.json().at("planner");
             m.planner_type = o.get<std::string>("planner_type");
             m.hybrid_planner = o.json().at("hybrid_planner");
             m.swing_height = o.get<double>("swing_height");
             m.blend_time = o.get<double>("blend_time");
             m.swing_start = o.get<std::string>("swing_start");
             m.qp_solver = o.get<std::string>("qp_solver");
             m.start_duration = o.get<double>("start_duration");
             m.regulate_height = o.get<bool>("regulate_height");
             m.keep_heap = o.get<bool>("keep_heap");
             m.impact_adaptation = *impact_gains(o.json().at("impact_adaptation"));
             m.heading_reference = o.get<std::string>("heading_reference");
             m.impact_window = o.get<double>("impact_window");
             m.speed_feedback = o.get<double>("speed_feedback");
             m.plan_delay = o.get<double>("plan_delay");
             m.plan_delay_measured = o.get<bool>("plan_delay_measured");
             m.start_shift = o.get<double>("start_shift");
             m.start_velocity = o.get<double>("start_velocity");
             m.gains = o.json().at("gains");
             return std::make_unique<RomMpc>(m);
           }});
}

}  // namespace

ROMOPT_PLUGIN("rom_mpc", "controller", "0.1.0", register_rom_mpc)
