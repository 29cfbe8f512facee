// HybridPlanner: the general-ROM planner (hybrid_planner.h).
#include "romopt/trajopt/hybrid_planner.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>

#include "romopt/common/error.h"
#include "romopt/optim/problem_view.h"
#include "romopt/plugin/registry.h"

namespace romopt::trajopt {

using control::Side;
using Vec = Eigen::VectorXd;

namespace {

Eigen::Matrix3d yaw_rotation(double psi) { return Eigen::AngleAxisd(psi, Eigen::Vector3d::UnitZ()).toRotationMatrix(); }

/// A floating-base configuration given in a frame (origin o, yaw ψ) moved into the world.
Vec from_frame(Vec q, const Eigen::Vector3d& o, double psi) {
  const Eigen::Matrix3d R = yaw_rotation(psi);
  q.segment<4>(3).normalize();
  q.head<3>() = o + R * q.head<3>();
  const Eigen::Quaterniond r = Eigen::Quaterniond(R) * Eigen::Quaterniond(q(6), q(3), q(4), q(5));
  q.segment<4>(3) << r.x(), r.y(), r.z(), r.w();
  return q;
}

double plane_height(const Eigen::Vector3d& n, double d, double x, double y) { return (d - n.x() * x - n.y() * y) / n.z(); }

}  // namespace

control::RomPlan to_rom_plan(const HybridPlan& plan, const HybridPlannerProblem& pr, double t_now) {
  if (pr.n_y() != 3) throw InputError("hybrid planner", "a RomPlan holds 3-dimensional ROMs only");
  control::RomPlan out;
  if (!plan.valid) return out;
  const HybridPlannerParameters& p = plan.parameters;
  const int S = pr.n_strides(), K = pr.knots_per_stride(), nt = pr.n_tau();
  out.valid = true;
  out.x = plan.x;
  out.lambda_g = plan.lambda_g;
  out.lambda_x = plan.lambda_x;
  double t = t_now;
  for (int j = 0; j < S; ++j) {
    control::RomPlan::Stride s;
    s.stance = p.stance[j];
    s.heading = p.heading[j];
    s.foot = j == 0 ? p.origin[0] : plan.footsteps[j - 1];
    s.t_begin = t;
    s.t_end = t + p.durations[j];
    const double h = p.durations[j] / (K - 1);
    s.z = plan.z[j];
    s.zc.resize(6, K - 1);
    s.ydd.resize(3, K);
    for (int k = 0; k < K; ++k) {
      s.t.push_back(t + k * h);
      const Vec tau = nt > 0 ? Vec(plan.x.segment(pr.tau(j, k), nt)) : Vec();
      s.ydd.col(k) = pr.dynamics(s.z.col(k), tau);
    }
    s.t.back() = s.t_end;
    for (int i = 0; i + 1 < K; ++i) s.zc.col(i) = plan.x.segment(pr.midpoint(j, i), 6);
    const Eigen::Vector3d d = yaw_rotation(s.heading).transpose() * (plan.footsteps[j] - s.foot);
    s.step = Eigen::Vector2d(d.x(), s.stance == Side::kRight ? -d.y() : d.y());
    t = s.t_end;
    out.strides.push_back(std::move(s));
  }
  out.final_foot = plan.footsteps[S - 1];
  out.final_heading = p.heading[S];
  return out;
}

nlohmann::json HybridPlannerOptions::default_solver_options(const std::string& solver) {
  nlohmann::json o = {{"tol", 1e-2}, {"constr_viol_tol", 1e-4}, {"print_level", 0}, {"max_iter", 100}};
  // One controller plans a problem of one shape 100 times a second: the set-up Ipopt repeats at
  // every solve (its objects, MUMPS's instance and symbolic analysis) is kept between them.
  if (solver == "ipopt") o.update({{"mumps_permuting_scaling", 0}, {"mumps_scaling", 0}, {"reuse_structure", true}});
  return o;
}

HybridPlannerOptions HybridPlannerOptions::from_json(const nlohmann::json& j, const std::string& where) {
  HybridPlannerOptions o;
  if (!j.is_object()) throw InputError(where, "must be an object");
  static const std::vector<std::string> known = {
      "n_strides", "knots_per_stride", "stride_duration", "min_first_stride", "w_y",           "w_ydot",
      "w_tau",     "w_base_xy",        "w_base",          "w_joints",         "w_velocity",    "w_impulse",
      "min_step_width", "max_step_width", "solver",      "solver_options",   "warm_start", "hessian", "lateral_dynamics", "goal", "accept_violation",
      "first_velocity_weight", "hessian_damping", "accept_point", "footstep_ground", "retry",
      "guard_slack_weight"};
  for (auto it = j.begin(); it != j.end(); ++it)
    if (std::find(known.begin(), known.end(), it.key()) == known.end())
      throw InputError(where + "/" + it.key(), "unknown key");
  auto num = [&](const char* k, double& v, double lo) {
    if (!j.contains(k)) return;
    if (!j[k].is_number() || !(j[k].get<double>() >= lo)) throw InputError(where + "/" + k, "must be a number >= " + std::to_string(lo));
    v = j[k].get<double>();
  };
  auto integer = [&](const char* k, int& v, int lo) {
    if (!j.contains(k)) return;
    if (!j[k].is_number_integer() || j[k].get<int>() < lo) throw InputError(where + "/" + k, "must be an integer >= " + std::to_string(lo));
    v = j[k].get<int>();
  };
  integer("n_strides", o.n_strides, 1);
  integer("knots_per_stride", o.knots_per_stride, 2);
  num("stride_duration", o.stride_duration, 1e-3);
  num("min_first_stride", o.min_first_stride, 1e-4);
  for (const char* k : {"w_y", "w_ydot"}) {
    if (!j.contains(k)) continue;
    const auto& a = j[k];
    if (!a.is_array() || a.empty() || !std::all_of(a.begin(), a.end(), [](const auto& x) { return x.is_number() && x.template get<double>() >= 0; }))
      throw InputError(where + "/" + k, "must be an array of numbers >= 0, one per ROM coordinate");
    (std::string(k) == "w_y" ? o.w_y : o.w_ydot) = a.get<std::vector<double>>();
  }
  for (auto [k, v] : std::vector<std::pair<const char*, double*>>{{"w_tau", &o.w_tau},
                                                                  {"w_base_xy", &o.w_base_xy}, {"w_base", &o.w_base},
                                                                  {"w_joints", &o.w_joints}, {"w_velocity", &o.w_velocity},
                                                                  {"w_impulse", &o.w_impulse}})
    num(k, *v, 0.0);
  num("min_step_width", o.min_step_width, 0.0);
  num("accept_violation", o.accept_violation, 0.0);
  num("first_velocity_weight", o.first_velocity_weight, 0.0);
  num("hessian_damping", o.hessian_damping, 0.0);
  num("guard_slack_weight", o.guard_slack_weight, 0.0);
  num("max_step_width", o.max_step_width, 0.0);
  if (o.max_step_width < o.min_step_width) throw InputError(where + "/max_step_width", "must be >= min_step_width");
  if (j.contains("solver")) {
    if (!j["solver"].is_string()) throw InputError(where + "/solver", "must be an nlp_solver plugin's name");
    o.solver = j["solver"].get<std::string>();
  }
  o.solver_options = default_solver_options(o.solver);
  if (j.contains("solver_options")) {
    if (!j["solver_options"].is_object()) throw InputError(where + "/solver_options", "must be an object");
    o.solver_options.update(j["solver_options"]);
  }
  // a string option with two values
  auto either = [&](const char* k, const char* a, const char* b, std::string& v) {
    if (!j.contains(k)) return;
    if (!j[k].is_string() || (j[k] != a && j[k] != b))
      throw InputError(where + "/" + k, std::string("must be \"") + a + "\" or \"" + b + "\"");
    v = j[k].get<std::string>();
  };
  either("goal", "command", "gait", o.goal);
  either("lateral_dynamics", "rom", "lip", o.lateral_dynamics);
  either("footstep_ground", "stance", "terrain", o.footstep_ground);
  either("accept_point", "last", "best", o.accept_point);
  either("hessian", "quasi_newton", "cost", o.hessian);
  either("retry", "none", "cold", o.retry);
  if (j.contains("warm_start")) {
    if (!j["warm_start"].is_boolean()) throw InputError(where + "/warm_start", "must be true or false");
    o.warm_start = j["warm_start"].get<bool>();
  }
  return o;
}

HybridPlanner::HybridPlanner(std::shared_ptr<const robot::Robot> robot, std::shared_ptr<const rom::Rom> rom,
                             std::shared_ptr<const control::GaitLibrary> library, HybridPlannerOptions options,
                             std::shared_ptr<optim::NlpSolver> solver)
    : robot_(std::move(robot)), rom_(std::move(rom)), library_(std::move(library)), opt_(std::move(options)),
      solver_(std::move(solver)) {
  const std::string where = "hybrid_planner";
  if (!library_) throw InputError(where, "needs the ROM's gait library (make one with the gait_library study)");
  const control::Gait& g0 = library_->gaits().front();
  if (!g0.has_rom_output() || !g0.has_touchdown())
    throw InputError(where + "/gait_library",
                     "has no ROM output or touchdown states: rebuild it with the gait_library study");
  if (g0.rom_y.rows() != rom_->n_y())
    throw InputError(where + "/gait_library", "its ROM output has " + std::to_string(g0.rom_y.rows()) +
                                                  " coordinates, the ROM " + std::to_string(rom_->n_y()));
  if (g0.q_touchdown.size() != robot_->nq() || g0.v_minus.size() != robot_->nv())
    throw InputError(where + "/gait_library", "its touchdown states are not this robot's");
  if (std::abs(library_->duration() - opt_.stride_duration) > 0.01 * opt_.stride_duration)
    throw InputError(where + "/stride_duration", "is " + std::to_string(opt_.stride_duration) +
                                                     " s, the gait library's strides last " +
                                                     std::to_string(library_->duration()) + " s");
  const int ny = rom_->n_y();
  if (opt_.lateral_dynamics == "lip") {
    if (ny != 3) throw InputError(where + "/lateral_dynamics", "\"lip\" needs a 3-dimensional ROM");
    rom_ = std::make_shared<const rom::Rom>(control::RomPlanner::with_lip_lateral_dynamics(*rom_));
  }
  for (auto [w, d3, d] : {std::tuple{&opt_.w_y, std::vector<double>{1.0, 1.0, 10.0}, 1.0},
                          std::tuple{&opt_.w_ydot, std::vector<double>{0.1, 0.1, 1.0}, 0.1}}) {
    if (w->empty()) *w = ny == 3 ? d3 : std::vector<double>(ny, d);
    if (static_cast<int>(w->size()) != ny)
      throw InputError(where + (w == &opt_.w_y ? "/w_y" : "/w_ydot"), "must have one weight per ROM coordinate (" +
                                                                       std::to_string(ny) + ")");
  }
  problem_ = std::make_unique<HybridPlannerProblem>(robot_, rom_, rom_->embedding_signals, opt_.n_strides,
                                                    opt_.knots_per_stride, opt_.guard_slack_weight > 0);
  problem_->set_cost_hessian(opt_.hessian == "cost", opt_.hessian_damping);
  if (!solver_) solver_ = plugin::Registry::global().create<optim::NlpSolver>(opt_.solver, opt_.solver_options, where + "/solver");
}

control::Gait HybridPlanner::gait(const HybridPlannerInput& in) const {
  const Eigen::Vector3d n = in.ground_normal.normalized();
  const Eigen::Vector3d along(std::cos(in.stance_heading), std::sin(in.stance_heading), 0.0);
  control::GaitQuery query;
  query.stride_length = in.forward_velocity * opt_.stride_duration;
  query.turning_rate = in.turning_rate;
  query.ground_incline = std::atan(-n.dot(along) / n.z());
  query.pelvis_height = in.pelvis_height;
  return library_->at(query);
}

HybridPlannerParameters HybridPlanner::parameters(const HybridPlannerInput& in, const control::Gait& g) const {
  const int S = opt_.n_strides, K = opt_.knots_per_stride, ny = rom_->n_y();
  const double T = opt_.stride_duration;
  const auto& spec = robot_->spec();
  HybridPlannerParameters p;
  p.q0 = in.q;
  p.v0 = in.v;
  p.first_velocity_weight = opt_.first_velocity_weight;
  p.ground_normal = in.ground_normal.normalized();
  p.ground_offset = in.ground_offset / in.ground_normal.norm();
  const double t_in = std::clamp(in.time_in_stride, 0.0, T);
  const double s0 = t_in / T;
  for (int j = 0; j < S; ++j) p.durations.push_back(j == 0 ? std::max(T - t_in, opt_.min_first_stride) : T);
  Side side = in.stance;
  double psi = in.stance_heading;
  double t_goal = 0.0;
  Eigen::Vector3d o = problem_->foot_centre(problem_->foot(in.stance), in.q);
  p.z_reg.resize(2 * ny, S * K);
  Vec y, yd;
  for (int j = 0; j <= S; ++j) {
    p.stance.push_back(side);
    p.heading.push_back(psi);
    p.origin.push_back(o);
    if (j == S) break;
    for (int k = 0; k < K; ++k) {
      const double s = j == 0 ? s0 + (1.0 - s0) * k / (K - 1) : static_cast<double>(k) / (K - 1);
      g.sample_rom(s, y, yd);
      p.z_reg.col(j * K + k) << y, yd;
    }
    const bool right = side == Side::kRight;
    Vec qt = right ? spec.mirror_q.apply(g.q_touchdown) : g.q_touchdown;
    p.q_reg.push_back(from_frame(qt, o, psi));
    if (opt_.goal == "command") {  // the measured base carried along by the command until this touchdown
      t_goal += p.durations[j];
      const double psi_mid = in.stance_heading + in.turning_rate * 0.5 * t_goal;
      p.q_reg.back().head<2>() =
          in.q.head<2>() + in.forward_velocity * t_goal * Eigen::Vector2d(std::cos(psi_mid), std::sin(psi_mid));
    }
    p.vm_reg.push_back(right ? spec.mirror_v.apply(g.v_minus) : g.v_minus);
    p.vp_reg.push_back(right ? spec.mirror_v.apply(g.v_plus) : g.v_plus);
    const Eigen::Vector3d step(g.step.x(), right ? -g.step.y() : g.step.y(), 0.0);
    o += yaw_rotation(psi) * step;
    o.z() = plane_height(p.ground_normal, p.ground_offset, o.x(), o.y());
    if (opt_.footstep_ground == "terrain" && in.terrain) {  // the ground under this footstep
      Eigen::Vector3d n;
      double h = o.z();
      in.terrain(o.x(), o.y(), h, n);
      o.z() = h;
      p.landing_normal.push_back(n.normalized());
      p.landing_offset.push_back(p.landing_normal.back().dot(o));
    }
    psi += in.turning_rate * T;
    side = control::other(side);
  }
  p.w_z.resize(2 * ny);
  p.w_z << Eigen::Map<const Vec>(opt_.w_y.data(), ny), Eigen::Map<const Vec>(opt_.w_ydot.data(), ny);
  p.w_tau = opt_.w_tau;
  p.w_q = Vec::Constant(robot_->nq(), opt_.w_joints);
  p.w_q.head<2>().setConstant(opt_.w_base_xy);
  p.w_q.segment<5>(2).setConstant(opt_.w_base);
  p.w_v = Vec::Constant(robot_->nv(), opt_.w_velocity);
  p.w_impulse = opt_.w_impulse;
  p.min_step_width = opt_.min_step_width;
  p.max_step_width = opt_.max_step_width;
  p.guard_slack_weight = opt_.guard_slack_weight;
  p.post_impact_velocity_change = in.post_impact_velocity_change;
  return p;
}

Vec HybridPlanner::cold_start(const HybridPlannerParameters& p) const {
  const HybridPlannerProblem& pr = *problem_;
  const int S = pr.n_strides(), K = pr.knots_per_stride(), nz = 2 * pr.n_y();
  Vec x = Vec::Zero(pr.num_variables());
  for (int j = 0; j < S; ++j) {
    for (int k = 0; k < K; ++k) x.segment(pr.knot(j, k), nz) = p.z_reg.col(j * K + k);
    for (int i = 0; i + 1 < K; ++i)
      x.segment(pr.midpoint(j, i), nz) = 0.5 * (p.z_reg.col(j * K + i) + p.z_reg.col(j * K + i + 1));
    Vec q = p.q_reg[j];
    q.segment<4>(3).normalize();
    x.segment(pr.td_q(j), q.size()) = q;
    x.segment(pr.td_vm(j), p.vm_reg[j].size()) = p.vm_reg[j];
    x.segment(pr.td_vp(j), p.vp_reg[j].size()) = p.vp_reg[j];
  }
  return x;
}

optim::NlpResult HybridPlanner::solve_accepting(const optim::NlpStart& start, bool& converged) const {
  const bool best = opt_.accept_point == "best" && opt_.accept_violation > 0;
  std::optional<optim::BestFeasiblePoint> view;
  if (best) view.emplace(*problem_, opt_.accept_violation);
  optim::NlpResult r = best ? solver_->solve(*view, start) : solver_->solve(*problem_, start);
  converged = r.ok();
  // a solve stopped by its iteration limit or by the solver's time limit (a real-time budget:
  // solver_options time_limit) yields a feasible plan as well
  const bool stopped = r.status == optim::NlpStatus::kIterationLimit || r.status == optim::NlpStatus::kTimeLimit;
  if (!r.ok() && stopped && opt_.accept_violation > 0 && r.x.size() == problem_->num_variables()) {
    const optim::NlpBounds b(*problem_);
    Vec g(problem_->num_constraints());
    if (problem_->constraints(r.x, g)) {
      const double v = std::max({(b.g_lb - g).maxCoeff(), (g - b.g_ub).maxCoeff(), (b.x_lb - r.x).maxCoeff(),
                                 (r.x - b.x_ub).maxCoeff(), 0.0});
      if (v <= opt_.accept_violation) r.status = optim::NlpStatus::kAcceptable;
    }
    if (!r.ok() && best && view->found()) {  // the last iterate is not feasible, an earlier point was
      r.x = view->x();
      r.f = view->objective();
      r.g.resize(problem_->num_constraints());
      problem_->constraints(r.x, r.g);
      r.status = optim::NlpStatus::kAcceptable;
      r.details["accepted_best_point"] = {{"objective", view->objective()}, {"violation", view->violation()}};
    }
  }
  return r;
}

optim::NlpResult HybridPlanner::plan(const HybridPlannerInput& in, HybridPlan& out) {
  out = HybridPlan{};
  const control::Gait g = gait(in);
  const HybridPlannerParameters p = parameters(in, g);
  problem_->set_parameters(p);
  optim::NlpStart start(cold_start(p));
  const int S = opt_.n_strides;
  bool warm = false;  // from the previous plan
  if (opt_.warm_start && last_.valid) {
    warm = last_.stance == in.stance || S > 1;
    if (last_.stance == in.stance) {
      start.x0 = last_.x;
      start.lambda_g = last_.lambda_g;
      start.lambda_x = last_.lambda_x;
    } else if (S > 1) {  // a new stride: the previous plan's stride j + 1 starts stride j
      const int block = problem_->knot(1, 0);
      start.x0.head((S - 1) * block) = last_.x.segment(block, (S - 1) * block);
      start.lambda_g = problem_->shift_constraint_duals(last_.lambda_g);
      start.lambda_x = Vec::Zero(problem_->num_variables());
      start.lambda_x.head((S - 1) * block) = last_.lambda_x.segment(block, (S - 1) * block);
    }
  }
  start.x0.segment(problem_->knot(0, 0), 2 * rom_->n_y()) = problem_->first_knot();  // the measurement
  bool converged = false;
  const auto t0 = std::chrono::steady_clock::now();
  optim::NlpResult r = solve_accepting(start, converged);
  bool retried = false;
  if (!r.ok() && warm && opt_.retry == "cold") {
    // solver_options time_limit is the plan's real-time budget: the retry gets what is left of it
    const double budget = opt_.solver_options.value("time_limit", 0.0);
    const double left = budget - std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (budget > 0 && left <= 0) {
      r.message += " (no time left of the " + std::to_string(budget) + " s budget for the cold retry)";
    } else {
      optim::NlpStart cold(cold_start(p));
      cold.x0.segment(problem_->knot(0, 0), 2 * rom_->n_y()) = problem_->first_knot();
      if (budget > 0) cold.time_limit = left;
      const std::string warm_status = optim::to_string(r.status);
      const int warm_iterations = r.iterations;
      r = solve_accepting(cold, converged);
      r.iterations += warm_iterations;
      retried = true;
      if (!r.ok()) r.message += " (from the cold start, after the warm start's " + warm_status + ")";
    }
  }
  if (!r.ok()) {
    if (r.x.size() == problem_->num_variables()) {
      const auto v = problem_->worst_violation(r.x);
      r.message += "; the largest violation: " + v.text();
      r.details["worst_violation"] = {{"what", v.what}, {"size", std::isnan(v.size) ? nlohmann::json(nullptr) : nlohmann::json(v.size)},
                                      {"stride", v.stride}, {"row", v.row}};
    }
    return r;
  }
  const int K = opt_.knots_per_stride, nz = 2 * rom_->n_y();
  out.valid = true;
  out.parameters = p;
  out.stance = in.stance;
  out.time = in.time_in_stride;
  out.gait = g;
  out.converged = converged;
  out.retried = retried;
  out.x = r.x;
  out.lambda_g = r.lambda_g;
  out.lambda_x = r.lambda_x;
  for (int j = 0; j < S; ++j) {
    Eigen::MatrixXd z(nz, K);
    for (int k = 0; k < K; ++k) z.col(k) = r.x.segment(problem_->knot(j, k), nz);
    out.z.push_back(z);
    const Vec q = r.x.segment(problem_->td_q(j), robot_->nq());
    out.q.push_back(q);
    out.v_minus.push_back(r.x.segment(problem_->td_vm(j), robot_->nv()));
    out.v_plus.push_back(r.x.segment(problem_->td_vp(j), robot_->nv()));
    out.footsteps.push_back(problem_->foot_centre(problem_->foot(p.stance[j + 1]), q));
  }
  last_ = out;
  return r;
}

}  // namespace romopt::trajopt
