#include "romopt/control/rom_planner.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <random>

#include "romopt/common/error.h"
#include "romopt/plugin/registry.h"
#include "romopt/rom/bases.h"

namespace romopt::control {

namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

double wrap_angle(double a) { return std::remainder(a, 2.0 * M_PI); }

Eigen::Matrix2d rot2(double a) {
  Eigen::Matrix2d R;
  R << std::cos(a), -std::sin(a), std::sin(a), std::cos(a);
  return R;
}

std::string num(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

/// Hermite–Simpson interpolants of one stride at time t (clamped to the stride), ROM coordinates.
PlanSample sample_stride(const RomPlan::Stride& s, double t) {
  PlanSample out;
  const int K = static_cast<int>(s.t.size());
  t = std::clamp(t, s.t.front(), s.t.back());
  int k = 0;
  while (k + 2 < K && t > s.t[k + 1]) ++k;
  const double h = s.t[k + 1] - s.t[k];
  const double u = h > 0 ? std::clamp((t - s.t[k]) / h, 0.0, 1.0) : 0.0;
  const double u2 = u * u, u3 = u2 * u;
  const double h00 = 2 * u3 - 3 * u2 + 1, h10 = u3 - 2 * u2 + u, h01 = -2 * u3 + 3 * u2, h11 = u3 - u2;
  const double d00 = 6 * u2 - 6 * u, d10 = 3 * u2 - 4 * u + 1, d01 = -6 * u2 + 6 * u, d11 = 3 * u2 - 2 * u;
  const Eigen::Vector3d y0 = s.z.col(k).head<3>(), v0 = s.z.col(k).tail<3>();
  const Eigen::Vector3d y1 = s.z.col(k + 1).head<3>(), v1 = s.z.col(k + 1).tail<3>();
  const Eigen::Vector3d a0 = s.ydd.col(k), a1 = s.ydd.col(k + 1);
  out.y = h00 * y0 + h10 * h * v0 + h01 * y1 + h11 * h * v1;
  out.ydot = h00 * v0 + h10 * h * a0 + h01 * v1 + h11 * h * a1;
  out.yddot = h > 0 ? Eigen::Vector3d((d00 * v0 + d01 * v1) / h + d10 * a0 + d11 * a1) : a0;
  return out;
}

int find_stride(const RomPlan& p, double t) {
  int j = 0;
  while (j + 1 < static_cast<int>(p.strides.size()) && t >= p.strides[j].t_end) ++j;
  return j;
}

}  // namespace

const char* to_string(PlanStatus s) {
  switch (s) {
    case PlanStatus::kSolved: return "solved";
    case PlanStatus::kSolverFailed: return "solver_failed";
    case PlanStatus::kBadInput: return "bad_input";
  }
  return "?";
}

// ---------------------------------------------------------------------------------------------
// RomPlan

PlanSample RomPlan::sample_rom(double t) const {
  assert(valid && !strides.empty());
  const int j = find_stride(*this, t);
  PlanSample s = sample_stride(strides[j], t);
  s.stride = j;
  return s;
}

PlanSample RomPlan::sample(double t) const {
  PlanSample s = sample_rom(t);
  const Eigen::Vector3d P = RomPlannerProblem::mirror(strides[s.stride].stance);
  s.y = P.cwiseProduct(s.y);
  s.ydot = P.cwiseProduct(s.ydot);
  s.yddot = P.cwiseProduct(s.yddot);
  return s;
}

std::vector<Eigen::Vector3d> RomPlan::footsteps() const {
  std::vector<Eigen::Vector3d> f;
  for (size_t j = 1; j < strides.size(); ++j) f.push_back(strides[j].foot);
  f.push_back(final_foot);
  return f;
}

std::vector<double> RomPlan::footstep_headings() const {
  std::vector<double> f;
  for (size_t j = 1; j < strides.size(); ++j) f.push_back(strides[j].heading);
  f.push_back(final_heading);
  return f;
}

// ---------------------------------------------------------------------------------------------
// Options

RomPlannerOptions RomPlannerOptions::from_json(const nlohmann::json& j, const std::string& where) {
  RomPlannerOptions o;
  if (j.is_null()) return o;
  if (!j.is_object()) throw InputError(where, "planner options must be a JSON object");
  std::vector<Issue> issues;
  auto num_key = [&](const std::string& k, double& v) {
    if (!j.contains(k)) return;
    if (!j[k].is_number() || !std::isfinite(j[k].get<double>()))
      issues.push_back({where + "/" + k, "must be a finite number"});
    else
      v = j[k].get<double>();
  };
  auto int_key = [&](const std::string& k, int& v) {
    if (!j.contains(k)) return;
    if (!j[k].is_number_integer())
      issues.push_back({where + "/" + k, "must be an integer"});
    else
      v = j[k].get<int>();
  };
  auto bool_key = [&](const std::string& k, bool& v) {
    if (!j.contains(k)) return;
    if (!j[k].is_boolean())
      issues.push_back({where + "/" + k, "must be true or false"});
    else
      v = j[k].get<bool>();
  };
  auto vec_key = [&](const std::string& k, Eigen::Vector3d& v) {
    if (!j.contains(k)) return;
    const auto& a = j[k];
    if (!a.is_array() || a.size() != 3 || !a[0].is_number() || !a[1].is_number() || !a[2].is_number())
      issues.push_back({where + "/" + k, "must be an array of 3 numbers"});
    else
      v = Eigen::Vector3d(a[0].get<double>(), a[1].get<double>(), a[2].get<double>());
  };
  static const std::vector<std::string> known = {
      "n_strides", "knots_per_stride", "stride_duration", "min_first_stride", "com_min", "com_max",
      "max_step_x", "min_step_width", "max_step_width", "max_speed", "w_vx", "w_vy", "w_vz", "w_height",
      "w_step", "w_goal", "w_terminal", "max_forward_speed", "max_lateral_speed", "max_turning_rate", "min_height",
      "max_height", "heading_time_constant", "solver", "solver_options", "exact_hessian", "fd_hessian", "warm_start",
      "lateral_dynamics", "regularization", "w_gait_y", "w_gait_ydot", "w_gait_step"};
  for (auto it = j.begin(); it != j.end(); ++it)
    if (std::find(known.begin(), known.end(), it.key()) == known.end())
      issues.push_back({where + "/" + it.key(), "unknown planner option (known: n_strides, knots_per_stride, "
                                                "stride_duration, weights w_*, limits, solver, solver_options, ...)"});
  int_key("n_strides", o.n_strides);
  int_key("knots_per_stride", o.knots_per_stride);
  num_key("stride_duration", o.stride_duration);
  num_key("min_first_stride", o.min_first_stride);
  vec_key("com_min", o.com_min);
  vec_key("com_max", o.com_max);
  num_key("max_step_x", o.max_step_x);
  num_key("min_step_width", o.min_step_width);
  num_key("max_step_width", o.max_step_width);
  num_key("max_speed", o.max_speed);
  num_key("w_vx", o.w_vx);
  num_key("w_vy", o.w_vy);
  num_key("w_vz", o.w_vz);
  num_key("w_height", o.w_height);
  num_key("w_step", o.w_step);
  num_key("w_goal", o.w_goal);
  num_key("w_terminal", o.w_terminal);
  num_key("max_forward_speed", o.max_forward_speed);
  num_key("max_lateral_speed", o.max_lateral_speed);
  num_key("max_turning_rate", o.max_turning_rate);
  num_key("min_height", o.min_height);
  num_key("max_height", o.max_height);
  num_key("heading_time_constant", o.heading_time_constant);
  vec_key("w_gait_y", o.w_gait_y);
  vec_key("w_gait_ydot", o.w_gait_ydot);
  num_key("w_gait_step", o.w_gait_step);
  if (j.contains("regularization")) {
    const auto& v = j["regularization"];
    if (!v.is_string() || (v != "auto" && v != "command" && v != "gait"))
      issues.push_back({where + "/regularization", "must be \"auto\", \"command\" or \"gait\""});
    else
      o.regularization = v.get<std::string>();
  }
  if (j.contains("solver")) {
    if (!j["solver"].is_string())
      issues.push_back({where + "/solver", "must be a plugin name"});
    else
      o.solver = j["solver"].get<std::string>();
  }
  if (j.contains("lateral_dynamics")) {
    const auto& v = j["lateral_dynamics"];
    if (!v.is_string() || (v.get<std::string>() != "rom" && v.get<std::string>() != "lip"))
      issues.push_back({where + "/lateral_dynamics", "must be \"rom\" or \"lip\""});
    else
      o.lateral_dynamics = v.get<std::string>();
  }
  if (j.contains("solver_options")) {
    if (!j["solver_options"].is_object())
      issues.push_back({where + "/solver_options", "must be a JSON object"});
    else
      o.solver_options.update(j["solver_options"]);
  }
  bool_key("exact_hessian", o.exact_hessian);
  bool_key("fd_hessian", o.fd_hessian);
  bool_key("warm_start", o.warm_start);
  if (!issues.empty()) throw InputError(issues);
  return o;
}

// ---------------------------------------------------------------------------------------------
// RomPlanner

rom::Rom RomPlanner::with_lip_lateral_dynamics(const rom::Rom& rom) {
  const rom::BasisRef& d = rom.dynamics_basis();
  const nlohmann::json lip_options = {{"dimension", 3}};
  std::vector<rom::CompositeBasis::Part> parts{{d.basis, d.plugin, d.options},
                                               {std::make_shared<rom::LipDynamicsBasis>(3), "lip_dynamics", lip_options}};
  const nlohmann::json options = {{"parts", {{{"plugin", d.plugin}, {"options", d.options}},
                                             {{"plugin", "lip_dynamics"}, {"options", lip_options}}}}};
  rom::Rom out(rom.n_y(), rom.n_tau(), rom.embedding_basis(),
               rom::BasisRef{"composite", options, std::make_shared<rom::CompositeBasis>(std::move(parts))},
               rom.trainable());
  out.set_theta_e(rom.theta_e());
  out.set_B(rom.B());
  Eigen::MatrixXd td = Eigen::MatrixXd::Zero(rom.n_y(), out.n_phi_d());
  td.leftCols(rom.n_phi_d()) = rom.theta_d();
  td.row(1).setZero();
  td(1, out.n_phi_d() - 1) = 1.0;  // the appended lip_dynamics part is [g y1/y3, g y2/y3]
  out.set_theta_d(td);
  out.robot = rom.robot;
  out.origin = rom.origin + " (planner: LIP lateral dynamics)";
  out.embedding_signals = rom.embedding_signals;
  out.metadata = rom.metadata;
  return out;
}

void RomPlanner::check_rom(const rom::Rom& rom) {
  const std::string where = "rom_planner: ROM '" + rom.origin + "'";
  if (rom.n_y() != 3 || rom.n_tau() != 0) {
    std::string m = "the planner needs a ROM with n_y = 3 (the CoM relative to the stance foot, as the LIP) and no "
                    "continuous input (n_tau = 0); this one has n_y = ";
    m += std::to_string(rom.n_y());
    m += ", n_tau = ";
    m += std::to_string(rom.n_tau());
    throw InputError(where, m);
  }
  const int ns = rom.n_q();
  if (rom.embedding_signals.empty() ? ns != 3 : rom.embedding_signals.front() != "com_rel_stance_foot")
    throw InputError(where, "the planner needs the embedding 'CoM relative to the stance foot' (Table I Example 5, "
                            "the LIP): the first embedding signal must be com_rel_stance_foot (or, without "
                            "embedding_signals, the embedding input must be that 3-vector)");
  // y = Θe φe(s) must be s[0:3], exactly: check at random points.
  std::mt19937 gen(7);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  Eigen::MatrixXd dphi(rom.n_phi_e(), ns);
  for (int trial = 0; trial < 3; ++trial) {
    Eigen::VectorXd s(ns);
    for (int i = 0; i < ns; ++i) s[i] = U(gen);
    s[2] = 0.9 + 0.2 * U(gen);
    const Eigen::VectorXd y = rom.y(s);
    rom.embedding_basis().basis->jacobian(s, dphi);
    Eigen::MatrixXd J = rom.theta_e() * dphi;
    Eigen::MatrixXd Jref = Eigen::MatrixXd::Zero(3, ns);
    Jref.leftCols(3).setIdentity();
    const double err = std::max((y - s.head(3)).cwiseAbs().maxCoeff(), (J - Jref).cwiseAbs().maxCoeff());
    if (!(err < 1e-9)) {
      std::string m = "the planner needs the embedding y = CoM − stance foot exactly (Θe selecting the "
                      "com_rel_stance_foot features), but Θe φe(s) differs from s[0:3] by ";
      m += num(err);
      m += " (an optimized embedding is not supported: train with trainable = dynamics_only)";
      throw InputError(where, m);
    }
  }
}

RomPlanner::RomPlanner(const rom::Rom& rom, RomPlannerOptions options, std::shared_ptr<optim::NlpSolver> solver)
    : rom_(std::make_shared<rom::Rom>(rom)), opt_(std::move(options)), solver_(std::move(solver)) {
  check_rom(*rom_);
  std::vector<Issue> issues;
  if (opt_.lateral_dynamics == "lip")
    rom_ = std::make_shared<rom::Rom>(with_lip_lateral_dynamics(*rom_));
  else if (opt_.lateral_dynamics != "rom")
    issues.push_back({"rom_planner/lateral_dynamics", "must be \"rom\" or \"lip\""});
  auto need = [&](bool ok, const char* key, const char* what) {
    if (!ok) issues.push_back({std::string("rom_planner/") + key, what});
  };
  need(opt_.n_strides >= 1 && opt_.n_strides <= 20, "n_strides", "must be in 1..20");
  need(opt_.knots_per_stride >= 2 && opt_.knots_per_stride <= 50, "knots_per_stride", "must be in 2..50");
  need(std::isfinite(opt_.stride_duration) && opt_.stride_duration > 0.05, "stride_duration", "must be > 0.05 s");
  need(opt_.min_first_stride > 0 && opt_.min_first_stride < opt_.stride_duration, "min_first_stride",
       "must be in (0, stride_duration)");
  need((opt_.com_min.array() < opt_.com_max.array()).all() && opt_.com_min[2] > 0, "com_min",
       "must be below com_max, with a positive height");
  need(opt_.min_step_width >= 0 && opt_.min_step_width < opt_.max_step_width, "min_step_width",
       "must be in [0, max_step_width)");
  need(opt_.max_step_x > 0, "max_step_x", "must be > 0");
  need(opt_.min_height < opt_.max_height, "min_height", "must be below max_height");
  need(opt_.heading_time_constant > 0, "heading_time_constant", "must be > 0");
  for (double w : {opt_.w_vx, opt_.w_vy, opt_.w_vz, opt_.w_height, opt_.w_step, opt_.w_goal, opt_.w_terminal,
                   opt_.w_gait_step})
    if (!(w >= 0)) issues.push_back({"rom_planner/w_*", "weights must be >= 0"});
  if (!((opt_.w_gait_y.array() >= 0).all() && (opt_.w_gait_ydot.array() >= 0).all()))
    issues.push_back({"rom_planner/w_gait_*", "weights must be >= 0"});
  need(opt_.regularization == "auto" || opt_.regularization == "command" || opt_.regularization == "gait",
       "regularization", "must be \"auto\", \"command\" or \"gait\"");
  if (!issues.empty()) throw InputError(issues);
  problem_ = std::make_unique<RomPlannerProblem>(rom_, opt_.n_strides, opt_.knots_per_stride, opt_.exact_hessian);
  problem_->set_fd_hessian(opt_.fd_hessian);
  if (!solver_)
    solver_ = plugin::Registry::global().create<optim::NlpSolver>(opt_.solver, opt_.solver_options, "rom_planner/solver");
}

PlannerCommand RomPlanner::sanitize(const PlannerCommand& c, double measured_height, double heading,
                                    std::vector<std::string>& warnings) const {
  PlannerCommand o = c;
  auto fix = [&](double& v, double lim, const char* name) {
    if (std::isnan(v)) {
      std::string m = name;
      m += " is NaN: using 0";
      warnings.push_back(m);
      v = 0.0;
    } else if (std::abs(v) > lim) {
      std::string m = name;
      m += " ";
      m += num(v);
      m += " beyond the limit ";
      m += num(lim);
      m += ": clamped";
      warnings.push_back(m);
      v = std::clamp(v, -lim, lim);
    }
  };
  fix(o.vx, opt_.max_forward_speed, "forward velocity");
  fix(o.vy, opt_.max_lateral_speed, "lateral velocity");
  if (std::isfinite(o.heading)) {
    o.turning_rate = wrap_angle(o.heading - heading) / opt_.heading_time_constant;
    o.turning_rate = std::clamp(o.turning_rate, -opt_.max_turning_rate, opt_.max_turning_rate);
  } else {
    if (!std::isnan(o.heading)) warnings.push_back("desired heading is infinite: ignored");
    fix(o.turning_rate, opt_.max_turning_rate, "turning rate");
  }
  if (std::isnan(o.com_height)) {
    o.com_height = std::clamp(measured_height, opt_.min_height, opt_.max_height);
  } else if (!(o.com_height >= opt_.min_height && o.com_height <= opt_.max_height)) {
    std::string m = "CoM height ";
    m += num(o.com_height);
    m += " outside [";
    m += num(opt_.min_height);
    m += ", ";
    m += num(opt_.max_height);
    m += "]: clamped";
    warnings.push_back(m);
    o.com_height = std::isfinite(o.com_height) ? std::clamp(o.com_height, opt_.min_height, opt_.max_height)
                                               : std::clamp(measured_height, opt_.min_height, opt_.max_height);
  }
  return o;
}

RomPlannerParameters RomPlanner::parameters(const PlannerInput& in, const PlannerCommand& cmd) const {
  RomPlannerParameters p;
  const int S = opt_.n_strides;
  const double T = opt_.stride_duration;
  p.durations.assign(S, T);
  p.durations[0] = std::max(T - std::clamp(in.time_in_stride, 0.0, T), opt_.min_first_stride);
  p.stance.resize(S + 1);
  p.heading.resize(S + 1);
  for (int j = 0; j <= S; ++j) {
    p.stance[j] = j % 2 == 0 ? in.stance : other(in.stance);
    p.heading[j] = in.stance_heading + j * cmd.turning_rate * T;
  }
  const Eigen::Vector3d P0 = RomPlannerProblem::mirror(in.stance);
  p.z0.resize(6);
  p.z0.head<3>() = P0.cwiseProduct(in.z0.head<3>());
  p.z0.tail<3>() = P0.cwiseProduct(in.z0.tail<3>());
  p.vx = cmd.vx;
  p.vy = cmd.vy;
  p.height = cmd.com_height;
  p.goal.setZero();
  for (int j = 0; j < S; ++j) {
    const double mid = 0.5 * (p.heading[j] + p.heading[j + 1]) - p.heading[0];
    p.goal += p.durations[j] * rot2(mid) * Eigen::Vector2d(cmd.vx, cmd.vy);
  }
  p.w_vx = opt_.w_vx;
  p.w_vy = opt_.w_vy;
  p.w_vz = opt_.w_vz;
  p.w_height = opt_.w_height;
  p.w_step = opt_.w_step;
  p.w_goal = opt_.w_goal;
  p.w_terminal = opt_.w_terminal;
  // The periodic gait after the last touchdown: half a step behind the new foot, half the
  // minimum step width inside it (ROM coordinates: to the right of a left foot).
  p.terminal = Eigen::Vector2d(-0.5 * cmd.vx * T, -0.5 * opt_.min_step_width);
  p.com_min = opt_.com_min;
  p.com_max = opt_.com_max;
  p.max_step_x = opt_.max_step_x;
  p.min_step_width = opt_.min_step_width;
  p.max_step_width = opt_.max_step_width;
  p.max_speed = opt_.max_speed;
  if (!in.ground_gradient.isZero()) {
    p.ground_slope.resize(S);
    for (int j = 0; j < S; ++j)  // into stride j's frame, then its ROM coordinates
      p.ground_slope[j] = RomPlannerProblem::mirror(p.stance[j]).head<2>().cwiseProduct(
          rot2(p.heading[j]).transpose() * in.ground_gradient);
  }
  p.touchdown_velocity_change = in.touchdown_velocity_change;
  if (uses_gaits()) gait_targets(p, cmd);
  return p;
}

void RomPlanner::set_gait_library(std::shared_ptr<const GaitLibrary> library) {
  if (library && std::abs(library->duration() - opt_.stride_duration) > 0.01 * opt_.stride_duration)
    throw InputError("rom_planner/gait_library", "its gaits last " + num(library->duration()) +
                                                     " s, the planner's strides " + num(opt_.stride_duration) +
                                                     " s: make a library at the controller's stride duration");
  gaits_ = std::move(library);
}

void RomPlanner::gait_targets(RomPlannerParameters& p, const PlannerCommand& cmd) const {
  const int S = opt_.n_strides, K = opt_.knots_per_stride;
  const double T = opt_.stride_duration;
  // The gait of stride j's task, in ROM (left-support) coordinates like the gaits themselves: a
  // right-support stride turns the other way in its mirror image.
  auto gait_of = [&](int j) {
    GaitQuery q;
    q.stride_length = cmd.vx * T;
    q.turning_rate = p.stance[j] == Side::kLeft ? cmd.turning_rate : -cmd.turning_rate;
    Eigen::Vector2d slope = Eigen::Vector2d::Zero();
    if (!p.ground_slope.empty()) slope = p.ground_slope[std::min(j, S - 1)];
    q.ground_incline = std::atan(slope.x());
    q.pelvis_height = cmd.pelvis_height;
    return gaits_->at(q);
  };
  p.z_ref.setZero(RomPlannerProblem::kNz, S * K + 1);
  p.step_ref.assign(S, Eigen::Vector2d::Zero());
  p.w_z_ref << opt_.w_gait_y, opt_.w_gait_ydot;
  p.w_step = opt_.w_gait_step;
  Eigen::Vector3d y, yd;
  for (int j = 0; j < S; ++j) {
    const Gait g = gait_of(j);
    const double begin = j == 0 ? T - p.durations[0] : 0.0;  // stride 0 is the current one's rest
    for (int k = 0; k < K; ++k) {
      g.sample((begin + k * p.durations[j] / (K - 1)) / T, y, yd);
      p.z_ref.col(j * K + k) << y, yd;
    }
    p.step_ref[j] = g.step;
  }
  gait_of(S).sample(0.0, y, yd);
  p.z_ref.col(S * K) << y, yd;
  p.terminal = y.head<2>();
}

Eigen::VectorXd RomPlanner::cold_start(const RomPlannerParameters& p) const {
  const RomPlannerProblem& pr = *problem_;
  Eigen::VectorXd x = Eigen::VectorXd::Zero(pr.num_variables());
  Eigen::VectorXd z = p.z0;
  // Keep the guess inside the box bounds.
  for (int d = 0; d < 3; ++d) z[d] = std::clamp(z[d], p.com_min[d] + 1e-3, p.com_max[d] - 1e-3);
  for (int d = 3; d < 6; ++d) z[d] = std::clamp(z[d], -p.max_speed + 1e-3, p.max_speed - 1e-3);
  const int K = pr.knots_per_stride();
  for (int j = 0; j < pr.n_strides(); ++j) {
    for (int k = 0; k < K; ++k) x.segment<6>(pr.knot(j, k)) = z;
    for (int i = 0; i + 1 < K; ++i) x.segment<6>(pr.midpoint(j, i)) = z;
    x[pr.step(j)] = std::clamp(p.vx * p.durations[j], -p.max_step_x + 1e-3, p.max_step_x - 1e-3);
    x[pr.step(j) + 1] = -0.5 * (p.min_step_width + std::min(p.max_step_width, p.min_step_width + 0.2));
  }
  x.segment<6>(pr.final_knot()) = z;
  if (p.z_ref.size() > 0) {  // the gait regularized toward is the better guess
    for (int j = 0; j < pr.n_strides(); ++j) {
      for (int k = 0; k < K; ++k) x.segment<6>(pr.knot(j, k)) = p.z_ref.col(j * K + k);
      for (int i = 0; i + 1 < K; ++i)
        x.segment<6>(pr.midpoint(j, i)) = 0.5 * (p.z_ref.col(j * K + i) + p.z_ref.col(j * K + i + 1));
      x.segment<2>(pr.step(j)) = p.step_ref[j];
    }
    x.segment<6>(pr.final_knot()) = p.z_ref.col(pr.n_strides() * K);
  }
  x.segment<6>(pr.knot(0, 0)) = p.z0;
  return x;
}

bool RomPlanner::shifted_start(const RomPlannerParameters& p, const PlannerInput& in, optim::NlpStart& start) const {
  if (!opt_.warm_start || !plan_.valid) return false;
  const RomPlannerProblem& pr = *problem_;
  const int S = pr.n_strides(), K = pr.knots_per_stride();
  // Which previous stride is the current one: same side, same touchdown time.
  const double t_td = in.time + p.durations[0];
  int s = -1;
  for (int j = 0; j < S; ++j)
    if (plan_.strides[j].stance == in.stance && std::abs(plan_.strides[j].t_end - t_td) < 0.5 * opt_.stride_duration) {
      s = j;
      break;
    }
  if (s < 0) return false;
  Eigen::VectorXd x = Eigen::VectorXd::Zero(pr.num_variables());
  const int nv = pr.stride_vars();
  for (int j = 0; j < S; ++j) {
    const int src = std::min(j + s, S - 1);
    const RomPlan::Stride& ps = plan_.strides[src];
    if (j == 0) {
      const double h = p.durations[0] / (K - 1);
      for (int k = 0; k < K; ++k) {
        const PlanSample q = sample_stride(ps, in.time + k * h);
        x.segment<3>(pr.knot(0, k)) = q.y;
        x.segment<3>(pr.knot(0, k) + 3) = q.ydot;
      }
      for (int i = 0; i + 1 < K; ++i) {
        const PlanSample q = sample_stride(ps, in.time + (i + 0.5) * h);
        x.segment<3>(pr.midpoint(0, i)) = q.y;
        x.segment<3>(pr.midpoint(0, i) + 3) = q.ydot;
      }
    } else {
      for (int k = 0; k < K; ++k) x.segment<6>(pr.knot(j, k)) = ps.z.col(k);
      for (int i = 0; i + 1 < K; ++i) x.segment<6>(pr.midpoint(j, i)) = ps.zc.col(i);
    }
    x.segment<2>(pr.step(j)) = ps.step;
  }
  x.segment<6>(pr.final_knot()) = plan_.z_final;
  x.segment<6>(pr.knot(0, 0)) = p.z0;
  if (!x.allFinite()) return false;
  start.x0 = x;
  // Duals: the same layout per stride, shifted by s strides.
  if (plan_.lambda_g.size() == pr.num_constraints() && plan_.lambda_x.size() == pr.num_variables()) {
    const int nr = pr.stride_rows();
    Eigen::VectorXd lg(pr.num_constraints()), lx(pr.num_variables());
    for (int j = 0; j < S; ++j) {
      const int src = std::min(j + s, S - 1);
      lg.segment(j * nr, nr) = plan_.lambda_g.segment(src * nr, nr);
      lx.segment(j * nv, nv) = plan_.lambda_x.segment(src * nv, nv);
    }
    lx.tail<6>() = plan_.lambda_x.tail<6>();
    if (lg.allFinite() && lx.allFinite()) {
      start.lambda_g = lg;
      start.lambda_x = lx;
    }
  }
  return true;
}

RomPlan RomPlanner::extract(const RomPlannerParameters& p, const PlannerInput& in, const optim::NlpResult& r) const {
  const RomPlannerProblem& pr = *problem_;
  const int S = pr.n_strides(), K = pr.knots_per_stride();
  RomPlan plan;
  plan.valid = true;
  plan.x = r.x;
  plan.lambda_g = r.lambda_g;
  plan.lambda_x = r.lambda_x;
  double t = in.time;
  Eigen::Vector3d foot = in.stance_foot;
  for (int j = 0; j < S; ++j) {
    RomPlan::Stride s;
    s.stance = p.stance[j];
    s.heading = p.heading[j];
    s.foot = foot;
    s.t_begin = t;
    s.t_end = t + p.durations[j];
    const double h = p.durations[j] / (K - 1);
    s.z.resize(6, K);
    s.zc.resize(6, K - 1);
    s.ydd.resize(3, K);
    for (int k = 0; k < K; ++k) {
      s.t.push_back(t + k * h);
      s.z.col(k) = r.x.segment<6>(pr.knot(j, k));
      s.ydd.col(k) = pr.dynamics(s.z.col(k));
    }
    s.t.back() = s.t_end;
    for (int i = 0; i + 1 < K; ++i) s.zc.col(i) = r.x.segment<6>(pr.midpoint(j, i));
    s.step = r.x.segment<2>(pr.step(j));
    const Eigen::Vector3d P = RomPlannerProblem::mirror(s.stance);
    const Eigen::Vector2d step_local = P.head<2>().cwiseProduct(s.step);
    foot.head<2>() += rot2(s.heading) * step_local;
    t = s.t_end;
    plan.strides.push_back(std::move(s));
  }
  plan.final_foot = foot;
  plan.final_heading = p.heading[S];
  plan.z_final = r.x.segment<6>(pr.final_knot());
  return plan;
}

PlannerResult RomPlanner::plan(const PlannerInput& in) {
  const auto t_start = Clock::now();
  PlannerResult res;
  auto refuse = [&](const std::string& why) {
    res.status = PlanStatus::kBadInput;
    res.message = "rom_planner: " + why + "; keeping the previous plan";
    ++failures_;
    res.total_seconds = seconds_since(t_start);
    return res;
  };
  if (in.z0.size() != 6) return refuse("the measured state z0 must have 6 entries (y, ydot)");
  if (!in.z0.allFinite()) return refuse("the measured state z0 is not finite");
  if (!std::isfinite(in.time) || !std::isfinite(in.time_in_stride)) return refuse("time or time_in_stride is not finite");
  if (!in.stance_foot.allFinite() || !std::isfinite(in.stance_heading))
    return refuse("the stance foot position or heading is not finite");
  if (!in.ground_gradient.allFinite()) return refuse("the ground gradient is not finite");
  if (!in.touchdown_velocity_change.allFinite()) return refuse("the touchdown velocity change is not finite");
  if (!(in.z0[2] > 0.0)) return refuse("the measured CoM is not above the stance foot (z0[2] <= 0)");
  if (opt_.regularization == "gait" && !gaits_)
    return refuse("regularization \"gait\" without a gait library (set_gait_library)");
  const PlannerCommand cmd = sanitize(in.command, in.z0[2], in.stance_heading, res.warnings);
  const RomPlannerParameters p = parameters(in, cmd);
  problem_->set_parameters(p);
  optim::NlpStart start;
  res.warm = shifted_start(p, in, start);
  if (!res.warm) start = optim::NlpStart(cold_start(p));
  const optim::NlpResult r = solver_->solve(*problem_, start);
  ++solves_;
  res.nlp_status = r.status;
  res.iterations = r.iterations;
  res.solve_seconds = r.wall_time;
  if (!r.ok() || !r.x.allFinite()) {
    res.status = PlanStatus::kSolverFailed;
    res.message = "rom_planner: solver ";
    res.message += solver_->name();
    res.message += " returned ";
    res.message += optim::to_string(r.status);
    if (!r.message.empty()) {
      res.message += " (";
      res.message += r.message;
      res.message += ")";
    }
    res.message += "; keeping the previous plan";
    ++failures_;
    res.total_seconds = seconds_since(t_start);
    return res;
  }
  plan_ = extract(p, in, r);
  res.status = PlanStatus::kSolved;
  res.total_seconds = seconds_since(t_start);
  return res;
}

}  // namespace romopt::control
