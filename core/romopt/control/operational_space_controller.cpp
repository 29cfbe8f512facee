#include "romopt/control/operational_space_controller.h"

#include <chrono>
#include <cmath>

#include "romopt/common/error.h"
#include "romopt/multibody/dynamics.h"
#include "romopt/multibody/kinematics.h"
#include "romopt/robot/robot.h"

namespace romopt::control {

using Clock = std::chrono::steady_clock;

OscGains OscGains::uniform(int dim, double w, double kp, double kd) {
  return {Eigen::VectorXd::Constant(dim, w), Eigen::VectorXd::Constant(dim, kp), Eigen::VectorXd::Constant(dim, kd)};
}

OperationalSpaceController::OperationalSpaceController(std::shared_ptr<const robot::Robot> robot,
                                                       const OscOptions& options,
                                                       std::shared_ptr<optim::QpSolver> qp)
    : robot_(std::move(robot)), options_(options), qp_(std::move(qp)), data_(robot_->model()) {
  if (!qp_) throw InputError("osc", "no QP solver given");
  if (!(options_.friction > 0)) throw InputError("osc/friction", "must be positive");
  if (!(options_.input_weight > 0) || !(options_.vdot_regularization > 0) || !(options_.force_regularization > 0))
    throw InputError("osc", "input_weight, vdot_regularization and force_regularization must be positive "
                            "(the QP solver needs a positive definite Hessian)");
  options_.ground_normal.normalize();
  loops_ = robot_->loop_closure_constraints();
  ldata_ = std::make_unique<multibody::ConstraintData<double>>(robot_->model(), loops_);
  u_prev_ = Eigen::VectorXd::Zero(robot_->nu());
  rebuild_contacts();
}

OperationalSpaceController::~OperationalSpaceController() = default;

int OperationalSpaceController::add_output(std::unique_ptr<OscOutput> output, const OscGains& gains) {
  const int d = output->dim();
  Tracked t;
  t.output = std::move(output);
  t.name = t.output->name();
  t.y_d = Eigen::VectorXd::Zero(t.output->desired_size());
  if (t.output->desired_size() == 4) t.y_d[3] = 1.0;
  t.ydot_d = Eigen::VectorXd::Zero(d);
  t.yddot_d = Eigen::VectorXd::Zero(d);
  outputs_.push_back(std::move(t));
  set_gains(num_outputs() - 1, gains);
  return num_outputs() - 1;
}

void OperationalSpaceController::set_gains(int i, const OscGains& g) {
  auto& t = outputs_.at(i);
  const int d = t.output->dim();
  if (g.W.size() != d || g.Kp.size() != d || g.Kd.size() != d)
    throw InputError("osc/" + t.output->name(), "gains must have " + std::to_string(d) + " entries each");
  if ((g.W.array() < 0).any()) throw InputError("osc/" + t.output->name(), "weights must be non-negative");
  t.gains = g;
}

void OperationalSpaceController::set_target(int i, const Eigen::VectorXd& y_d, const Eigen::VectorXd& ydot_d,
                                            const Eigen::VectorXd& yddot_d) {
  auto& t = outputs_.at(i);
  if (y_d.size() != t.output->desired_size() || ydot_d.size() != t.output->dim() || yddot_d.size() != t.output->dim())
    throw InputError("osc/" + t.output->name(), "target of the wrong size");
  if (!y_d.allFinite() || !ydot_d.allFinite() || !yddot_d.allFinite())
    throw InputError("osc/" + t.output->name(), "target is not finite");
  t.y_d = y_d;
  t.ydot_d = ydot_d;
  t.yddot_d = yddot_d;
  t.active = true;
}

void OperationalSpaceController::set_active(int i, bool active) { outputs_.at(i).active = active; }

void OperationalSpaceController::set_contacts(const std::vector<int>& feet, const std::vector<double>& blend,
                                              const std::vector<Eigen::Vector3d>& normals) {
  const int nf = static_cast<int>(robot_->spec().feet.size());
  for (int f : feet)
    if (f < 0 || f >= nf) throw InputError("osc/contacts", "no foot " + std::to_string(f));
  if (!blend.empty() && blend.size() != feet.size())
    throw InputError("osc/contacts", "one blend per foot");
  size_t points = 0;
  for (int f : feet) points += robot_->spec().feet[f].points.size();
  if (!normals.empty() && normals.size() != feet.size() && normals.size() != points)
    throw InputError("osc/contacts", "one ground normal per foot or per contact point");
  for (const auto& n : normals)
    if (!n.allFinite() || n.norm() < 1e-9) throw InputError("osc/contacts", "a ground normal must be finite and nonzero");
  std::vector<double> b = blend.empty() ? std::vector<double>(feet.size(), 1.0) : blend;
  for (double& x : b) x = std::clamp(std::isfinite(x) ? x : 0.0, 0.0, 1.0);
  const bool same_feet = feet == feet_;
  feet_ = feet;
  blend_ = b;
  if (!same_feet) rebuild_contacts();
  point_blend_.clear();
  point_normal_.clear();
  const bool per_point = !normals.empty() && normals.size() == points && points != feet.size();
  for (size_t k = 0; k < feet_.size(); ++k)
    for (size_t p = 0; p < robot_->spec().feet[feet_[k]].points.size(); ++p) {
      point_blend_.push_back(blend_[k]);
      point_normal_.push_back(normals.empty() ? options_.ground_normal
                                              : Eigen::Vector3d(normals[per_point ? point_normal_.size() : k].normalized()));
    }
}

void OperationalSpaceController::rebuild_contacts() {
  contacts_ = robot_->contact_constraints(feet_, /*with_loop_closures=*/false);
  cdata_ = std::make_unique<multibody::ConstraintData<double>>(robot_->model(), contacts_);
  const int nv = robot_->nv(), nu = robot_->nu();
  const int mc = contacts_.dim(), ml = loops_.dim();
  const int np = static_cast<int>(contacts_.contacts.size());
  int rows_in = 0;
  for (const auto& c : contacts_.contacts) rows_in += c.dim() == 3 ? 5 : 3;
  problem_.resize(nv + nu + mc + ml, nv + ml, rows_in);
  (void)np;
  warm_valid_ = false;
}

const OscTick& OperationalSpaceController::compute(const Eigen::VectorXd& q, const Eigen::VectorXd& v,
                                                   Eigen::VectorXd& u) {
  const auto t0 = Clock::now();
  const auto& model = robot_->model();
  const int nv = robot_->nv(), nu = robot_->nu();
  const int mc = contacts_.dim(), ml = loops_.dim();
  const int iu = nv, il = nv + nu, ill = nv + nu + mc;
  u.resize(nu);
  std::vector<TrackingError> tracking = std::move(tick_.tracking);  // keeps its capacity and names
  tick_ = OscTick{};
  tick_.tracking = std::move(tracking);
  ++ticks_;
  if (q.size() != robot_->nq() || v.size() != nv || !q.allFinite() || !v.allFinite()) {
    tick_.status = optim::QpStatus::kInvalidProblem;
    tick_.message = "state of the wrong size or not finite";
    tick_.tracking.clear();
    tick_.fallback = true;
    ++fallbacks_;
    u = u_prev_;
    return tick_;
  }

  auto& P = problem_;
  P.H.setZero();
  P.g.setZero();
  P.A_eq.setZero();
  P.b_eq.setZero();
  P.C.setZero();

  // dynamics rows: M v̇ − B u − J_cᵀ λ_c − J_lᵀ λ_l = −h
  const Eigen::MatrixXd& M = multibody::crba(model, data_, q);
  P.A_eq.topLeftCorner(nv, nv) = M;
  const Eigen::VectorXd& h = multibody::bias(model, data_, q, v);
  P.b_eq.head(nv) = -h;
  P.A_eq.block(0, iu, nv, nu) = -robot_->B();
  if (mc > 0) {
    multibody::computeConstraints(model, data_, contacts_, *cdata_, q, v);
    P.A_eq.block(0, il, nv, mc) = -cdata_->J.transpose();
    // relaxed contact: W_ε ‖J_c v̇ + J̇_c v‖²
    P.H.topLeftCorner(nv, nv).noalias() += options_.contact_slack_weight * cdata_->J.transpose() * cdata_->J;
    P.g.head(nv).noalias() += options_.contact_slack_weight * cdata_->J.transpose() * cdata_->Jdotv;
  }
  if (ml > 0) {
    multibody::computeConstraints(model, data_, loops_, *ldata_, q, v);
    P.A_eq.block(0, ill, nv, ml) = -ldata_->J.transpose();
    P.A_eq.block(nv, 0, ml, nv) = ldata_->J;
    P.b_eq.segment(nv, ml) = -ldata_->Jdotv;
  }

  // tracking costs
  multibody::forwardKinematics(model, data_, q, v);
  multibody::centerOfMass(model, data_);
  multibody::centerOfMassJacobian(model, data_);
  size_t n_tracked = 0;
  for (auto& t : outputs_) {
    t.output->evaluate(model, data_, q, v, t.value);
    if (!t.active) continue;
    const Eigen::VectorXd e = t.output->error(t.y_d, t.value);
    if (n_tracked == tick_.tracking.size()) tick_.tracking.emplace_back();
    auto& te = tick_.tracking[n_tracked++];
    if (te.output != t.name) te.output = t.name;
    te.error = e.norm();
    const Eigen::VectorXd a_cmd = t.yddot_d + t.gains.Kp.cwiseProduct(e) + t.gains.Kd.cwiseProduct(t.ydot_d - t.value.ydot);
    const Eigen::MatrixXd WJ = t.gains.W.asDiagonal() * t.value.J;
    P.H.topLeftCorner(nv, nv).noalias() += t.value.J.transpose() * WJ;
    P.g.head(nv).noalias() += WJ.transpose() * (t.value.Jdotv - a_cmd);
  }
  tick_.tracking.resize(n_tracked);
  P.H.topLeftCorner(nv, nv).diagonal().array() += options_.vdot_regularization;
  P.H.block(iu, iu, nu, nu).diagonal().array() += options_.input_weight;
  if (mc + ml > 0) P.H.block(il, il, mc + ml, mc + ml).diagonal().array() += options_.force_regularization;

  // contact forces: friction pyramid and blended normal bounds, in each foot's ground frame
  const double mu = options_.friction;
  int row = 0, col = il;
  for (size_t p = 0; p < contacts_.contacts.size(); ++p) {
    const auto& c = contacts_.contacts[p];
    const double fmax = (p < point_blend_.size() ? point_blend_[p] : 1.0) * options_.max_normal_force;
    const Eigen::Vector3d n = p < point_normal_.size() ? point_normal_[p] : options_.ground_normal;
    Eigen::Vector3d t1 = (Eigen::Vector3d::UnitX() - n.x() * n);
    if (t1.norm() < 1e-6) t1 = Eigen::Vector3d::UnitY() - n.y() * n;
    t1.normalize();
    const Eigen::Vector3d t2 = n.cross(t1);
    if (c.dim() == 3) {
      const Eigen::Vector3d dirs[4] = {t1 - mu * n, -t1 - mu * n, t2 - mu * n, -t2 - mu * n};
      for (const auto& d : dirs) {
        P.C.block<1, 3>(row, col) = d.transpose();
        P.l_in[row] = -optim::kQpInfinity;
        P.u_in[row++] = 0.0;
      }
      P.C.block<1, 3>(row, col) = n.transpose();
      P.l_in[row] = 0.0;
      P.u_in[row++] = fmax;
    } else {  // planar: rows are world x and z
      Eigen::Vector2d n2(n.x(), n.z());
      n2.normalize();
      const Eigen::Vector2d t(n2.y(), -n2.x());
      for (const Eigen::Vector2d& d : {Eigen::Vector2d(t - mu * n2), Eigen::Vector2d(-t - mu * n2)}) {
        P.C.block<1, 2>(row, col) = d.transpose();
        P.l_in[row] = -optim::kQpInfinity;
        P.u_in[row++] = 0.0;
      }
      P.C.block<1, 2>(row, col) = n2.transpose();
      P.l_in[row] = 0.0;
      P.u_in[row++] = fmax;
    }
    col += c.dim();
  }
  P.lx.segment(iu, nu) = -robot_->spec().torque_limit;
  P.ux.segment(iu, nu) = robot_->spec().torque_limit;

  const auto tq = Clock::now();
  qp_->solve_into(P, warm_valid_ ? &warm_ : nullptr, result_);
  tick_.qp_seconds = std::chrono::duration<double>(Clock::now() - tq).count();
  tick_.status = result_.status;
  tick_.qp_iterations = result_.iterations;
  if (result_.ok() && result_.x.allFinite()) {
    u = result_.x.segment(iu, nu);
    tick_.vdot = result_.x.head(nv);
    tick_.lambda = result_.x.segment(il, mc + ml);
    warm_.assign(result_);
    warm_valid_ = true;
    u_prev_ = u;
  } else {
    tick_.fallback = true;
    tick_.message = result_.message;
    ++fallbacks_;
    warm_valid_ = false;
    u = u_prev_;
  }
  tick_.total_seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  return tick_;
}

}  // namespace romopt::control
