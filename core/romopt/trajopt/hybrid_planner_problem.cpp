// HybridPlannerProblem: the general-ROM planner's NLP (hybrid_planner_problem.h).
#include "romopt/trajopt/hybrid_planner_problem.h"

#include <Eigen/Geometry>
#include <cmath>
#include <limits>
#include <cstdio>

#include "romopt/common/error.h"
#include "romopt/multibody/kinematics.h"

namespace romopt::trajopt {

namespace mb = romopt::multibody;
using Mat = Eigen::MatrixXd;
using Vec = Eigen::VectorXd;
using control::Side;

int foot_named(const robot::RobotSpec& spec, const std::string& side) {
  for (size_t f = 0; f < spec.feet.size(); ++f)
    if (spec.feet[f].name.find(side) != std::string::npos) return static_cast<int>(f);
  return -1;
}

Vec configuration_in_frame(const Vec& qh, const Eigen::Vector3d& o, double psi) {
  Vec q = qh;
  const Eigen::Matrix3d Rt = Eigen::AngleAxisd(-psi, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  q.head<3>() = Rt * (qh.head<3>() - o);
  const Eigen::Quaterniond quat(qh(6), qh(3), qh(4), qh(5));
  const Eigen::Quaterniond r = Eigen::Quaterniond(Rt) * quat;
  q(3) = r.x();
  q(4) = r.y();
  q(5) = r.z();
  q(6) = r.w();
  return q;
}

HybridPlannerProblem::HybridPlannerProblem(std::shared_ptr<const robot::Robot> robot,
                                           std::shared_ptr<const rom::Rom> rom,
                                           const std::vector<std::string>& signals, int n_strides,
                                           int knots_per_stride, bool later_guard_slacks)
    : robot_(std::move(robot)),
      rom_(std::move(rom)),
      cmap_(robot_->model()),
      signals_left_(*robot_, signals, std::max(0, foot_named(robot_->spec(), "left")), "hybrid planner"),
      signals_right_(signals_left_.mirrored()),
      S_(n_strides),
      K_(knots_per_stride),
      slacks_(later_guard_slacks),
      data_(robot_->model()),
      dws_(robot_->model()) {
  const auto& spec = robot_->spec();
  const std::string where = "hybrid planner";
  if (spec.base_type != robot::BaseType::kFloating)
    throw InputError(where, "needs a floating-base robot (the planar and fixed bases are not supported)");
  left_foot_ = foot_named(spec, "left");
  right_foot_ = foot_named(spec, "right");
  if (left_foot_ < 0 || right_foot_ < 0 || left_foot_ == right_foot_)
    throw InputError(where, "needs a robot with a foot named '...left...' and one named '...right...'");
  if (S_ < 1) throw InputError(where, "n_strides must be >= 1");
  if (K_ < 2) throw InputError(where, "knots_per_stride must be >= 2");
  if (rom_->n_q() != signals_left_.size())
    throw InputError(where, "the ROM's embedding takes " + std::to_string(rom_->n_q()) + " inputs but its signals give " +
                                std::to_string(signals_left_.size()));
  ny_ = rom_->n_y();
  nz_ = 2 * ny_;
  nt_ = rom_->n_tau();
  nq_ = robot_->nq();
  nv_ = robot_->nv();
  loops_ = robot_->loop_closure_constraints();
  n_loops_ = loops_.dim();
  m_land_ = foot_set(left_foot_, 0.0, true).dim();
  m_stance_ = m_land_;
  rom_vars_ = nz_ * (2 * K_ - 1) + nt_ * (2 * K_ - 1);
  block_ = rom_vars_ + nq_ + 2 * nv_ + m_land_;
  const int n_pos = foot_set(left_foot_, 0.0, false).dim();
  const int n_pts = static_cast<int>(spec.feet[left_foot_].points.size());
  if (static_cast<int>(spec.feet[right_foot_].points.size()) != n_pts)
    throw InputError(where, "needs feet with the same number of contact points");
  n_pts_ = n_pts;
  n_ = S_ * block_ + (slacks_ ? 2 * (S_ - 1) * n_pts_ : 0);
  for (int j = 0; j < S_; ++j) {
    for (int i = 0; i < K_ - 1; ++i) {
      std::vector<std::pair<int, int>> in = {{knot(j, i), nz_}, {knot(j, i + 1), nz_}, {midpoint(j, i), nz_}};
      if (nt_ > 0) {
        in.push_back({tau(j, i), nt_});
        in.push_back({tau(j, i + 1), nt_});
        in.push_back({tau(j, K_ + i), nt_});
      }
      add(Kind::kCollocation, j, i, 2 * nz_, in);
    }
    add(Kind::kPre, j, 0, nz_, {{knot(j, K_ - 1), nz_}, {td_q(j), nq_}, {td_vm(j), nv_}});
    if (j + 1 < S_) add(Kind::kPost, j, 0, nz_, {{knot(j + 1, 0), nz_}, {td_q(j), nq_}, {td_vp(j), nv_}});
    add(Kind::kImpact, j, 0, nv_ + m_land_, {{td_q(j), nq_}, {td_vm(j), nv_}, {td_vp(j), nv_}, {td_impulse(j), m_land_}});
    add(Kind::kStanceVelocity, j, 0, m_stance_, {{td_q(j), nq_}, {td_vm(j), nv_}});
    if (j == 0) add(Kind::kStancePosition, j, 0, n_pos, {{td_q(j), nq_}});
    else add(Kind::kStancePosition, j, 0, n_pos, {{td_q(j), nq_}, {td_q(j - 1), nq_}});
    if (guard_slack(j) >= 0) add(Kind::kGuard, j, 0, n_pts, {{td_q(j), nq_}, {guard_slack(j), 2 * n_pts}});
    else add(Kind::kGuard, j, 0, n_pts, {{td_q(j), nq_}});
    if (n_loops_ > 0) add(Kind::kLoops, j, 0, n_loops_, {{td_q(j), nq_}});
    add(Kind::kQuat, j, 0, 1, {{td_q(j), nq_}});
    add(Kind::kWidth, j, 0, 1, {{td_q(j), nq_}});
  }
}

void HybridPlannerProblem::add(Kind kind, int j, int i, int rows, std::vector<std::pair<int, int>> inputs) {
  Block b;
  b.kind = kind;
  b.j = j;
  b.i = i;
  b.row = m_;
  b.rows = rows;
  b.inputs = std::move(inputs);
  for (const auto& in : b.inputs) b.cols += in.second;
  b.nnz_offset = pattern_.nnz();
  for (int r = 0; r < rows; ++r)
    for (const auto& in : b.inputs)
      for (int c = 0; c < in.second; ++c) pattern_.add(b.row + r, in.first + c);
  m_ += rows;
  blocks_.push_back(std::move(b));
}

mb::ConstraintSet HybridPlannerProblem::foot_set(int foot, double heading, bool loops) const {
  const auto& model = robot_->model();
  const auto& f = robot_->spec().feet[foot];
  mb::ConstraintSet set;
  if (loops) set = loops_;
  std::vector<mb::PointContact> cs;
  const int fid = model.frameId(f.frame);
  for (size_t k = 0; k < f.points.size(); ++k) {
    mb::PointContact c{fid, f.points[k].point, {true, true, true}, Eigen::Vector3d::Zero()};
    // a line foot's two points leave one redundant row: the second drops the axis along the line
    if (k == 1) c.axes[std::abs(std::cos(heading)) >= std::abs(std::sin(heading)) ? 0 : 1] = false;
    cs.push_back(c);
  }
  set.contacts = cs;
  return set;
}

void HybridPlannerProblem::foot_rows(const mb::ConstraintSet& set, const Vec& qh, Vec& p, Mat* J) const {
  mb::ConstraintData<double> cdata(robot_->model(), set);
  mb::computeConstraints<double>(robot_->model(), data_, set, cdata, qh);
  p = cdata.phi;
  if (J) *J = cdata.J;
}

Eigen::Vector3d HybridPlannerProblem::foot_centre(int foot, const Vec& q) const {
  const auto& model = robot_->model();
  const auto& f = robot_->spec().feet[foot];
  mb::forwardKinematics<double>(model, data_, cmap_.normalized(q));
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const auto& p : f.points) c += mb::pointPosition<double>(model, data_, model.frameId(f.frame), p.point);
  return c / static_cast<double>(f.points.size());
}

Vec HybridPlannerProblem::dynamics(const Vec& z, const Vec& tau) const {
  return rom_->ydd(z.head(ny_), z.tail(ny_), tau);
}

void HybridPlannerProblem::embed(int frame, Side side, const Vec& q, const Vec& v, Vec& z, Mat* dq, Mat* dv) const {
  const Vec qf = configuration_in_frame(cmap_.normalized(q), p_.origin[frame], p_.heading[frame]);
  const EmbeddingSignals& sig = side == Side::kLeft ? signals_left_ : signals_right_;
  if (!dq && !dv) {  // values only: the signals without their derivatives in q
    sig.velocities(qf, v, sm_.s, sm_.sd);
    rom_->embed_motion(sm_.s, sm_.sd, Vec::Zero(sm_.s.size()), em_);
    z.resize(nz_);
    z << em_.y, em_.ydot;
    return;
  }
  sig.motion(qf, v, Vec::Zero(nv_), sm_);
  rom_->embed_motion(sm_.s, sm_.sd, Vec::Zero(sm_.s.size()), em_);
  z.resize(nz_);
  z << em_.y, em_.ydot;
  if (dq) {
    Mat D(nz_, nv_);
    D.topRows(ny_) = em_.J * sm_.ds_dq;
    D.bottomRows(ny_) = em_.dydot_ds * sm_.ds_dq + em_.J * sm_.dsd_dq;
    dq->resize(nz_, nq_);
    cmap_.apply_tangent_map(q, D, *dq);
  }
  if (dv) {
    dv->setZero(nz_, nv_);
    dv->bottomRows(ny_) = em_.J * sm_.ds_dq;
  }
}

void HybridPlannerProblem::set_parameters(const HybridPlannerParameters& p) {
  const std::string where = "hybrid planner parameters";
  auto need = [&](bool ok, const std::string& what) {
    if (!ok) throw InputError(where, what);
  };
  need(static_cast<int>(p.durations.size()) == S_, "durations must have n_strides entries");
  for (double d : p.durations) need(std::isfinite(d) && d > 0, "durations must be positive");
  need(static_cast<int>(p.stance.size()) == S_ + 1, "stance must have n_strides + 1 entries");
  for (int j = 0; j < S_; ++j) need(p.stance[j + 1] != p.stance[j], "stance sides must alternate");
  need(static_cast<int>(p.heading.size()) == S_ + 1 && static_cast<int>(p.origin.size()) == S_ + 1,
       "heading and origin must have n_strides + 1 entries");
  need(p.q0.size() == nq_ && p.v0.size() == nv_ && p.q0.allFinite() && p.v0.allFinite(), "q0/v0: wrong size or non-finite");
  need(p.z_reg.rows() == nz_ && p.z_reg.cols() == S_ * K_ && p.z_reg.allFinite(), "z_reg must be 2 n_y x (n_s K), finite");
  need(p.w_z.size() == nz_ && p.w_q.size() == nq_ && p.w_v.size() == nv_, "w_z/w_q/w_v: wrong sizes");
  need(static_cast<int>(p.q_reg.size()) == S_ && static_cast<int>(p.vm_reg.size()) == S_ &&
           static_cast<int>(p.vp_reg.size()) == S_, "q_reg/vm_reg/vp_reg must have n_strides entries");
  for (int j = 0; j < S_; ++j)
    need(p.q_reg[j].size() == nq_ && p.vm_reg[j].size() == nv_ && p.vp_reg[j].size() == nv_ && p.q_reg[j].allFinite() &&
             p.vm_reg[j].allFinite() && p.vp_reg[j].allFinite(), "q_reg/vm_reg/vp_reg: wrong size or non-finite");
  need(p.ground_normal.allFinite() && p.ground_normal.norm() > 1e-9 && std::isfinite(p.ground_offset), "bad ground plane");
  need((p.landing_normal.empty() && p.landing_offset.empty()) ||
           (static_cast<int>(p.landing_normal.size()) == S_ && static_cast<int>(p.landing_offset.size()) == S_),
       "landing_normal/landing_offset must be empty or have n_strides entries");
  for (std::size_t j = 0; j < p.landing_normal.size(); ++j)
    need(p.landing_normal[j].allFinite() && p.landing_normal[j].norm() > 1e-9 && std::isfinite(p.landing_offset[j]),
         "bad landing plane");
  need(p.min_step_width <= p.max_step_width, "min_step_width > max_step_width");
  need(!slacks_ || S_ == 1 || (std::isfinite(p.guard_slack_weight) && p.guard_slack_weight > 0),
       "guard_slack_weight must be > 0 for a problem with later guard slacks");
  need(p.post_impact_velocity_change.size() == 0 ||
           (p.post_impact_velocity_change.size() == ny_ && p.post_impact_velocity_change.allFinite()),
       "post_impact_velocity_change must be empty or n_y finite numbers");
  p_ = p;
  p_.ground_normal.normalize();
  if (p_.landing_normal.empty()) {
    p_.landing_normal.assign(S_, p_.ground_normal);
    p_.landing_offset.assign(S_, p_.ground_offset);
  } else {
    for (int j = 0; j < S_; ++j) {
      const double norm = p_.landing_normal[j].norm();
      p_.landing_normal[j] /= norm;
      p_.landing_offset[j] /= norm;
    }
  }
  embed(0, p_.stance[0], p_.q0, p_.v0, z00_);
  stance_sets_.clear();
  land_sets_.clear();
  stance_pos_sets_.clear();
  for (int j = 0; j < S_; ++j) {
    stance_sets_.push_back(foot_set(foot(p_.stance[j]), p_.heading[j], true));
    land_sets_.push_back(foot_set(foot(p_.stance[j + 1]), p_.heading[j + 1], true));
    stance_pos_sets_.push_back(foot_set(foot(p_.stance[j]), p_.heading[j], false));
  }
  foot_rows(stance_pos_sets_[0], cmap_.normalized(p_.q0), stance_anchor0_, nullptr);
  // the diagonal cost
  w_.setZero(n_);
  xref_.setZero(n_);
  lin_.setZero(n_);
  for (int j = 0; j < S_; ++j) {
    for (int k = 0; k < K_; ++k) {
      if (j == 0 && k == 0) {
        if (p_.first_velocity_weight > 0) {  // the measured ROM velocity as a target, not a bound
          w_.segment(knot(0, 0) + ny_, ny_).setConstant(p_.first_velocity_weight);
          xref_.segment(knot(0, 0), nz_) = z00_;
        }
        continue;
      }
      w_.segment(knot(j, k), nz_) = p_.w_z;
      xref_.segment(knot(j, k), nz_) = p_.z_reg.col(j * K_ + k);
    }
    if (nt_ > 0) w_.segment(tau(j, 0), nt_ * (2 * K_ - 1)).setConstant(p_.w_tau);
    w_.segment(td_q(j), nq_) = p_.w_q;
    xref_.segment(td_q(j), nq_) = p_.q_reg[j];
    w_.segment(td_vm(j), nv_) = p_.w_v;
    xref_.segment(td_vm(j), nv_) = p_.vm_reg[j];
    w_.segment(td_vp(j), nv_) = p_.w_v;
    xref_.segment(td_vp(j), nv_) = p_.vp_reg[j];
    w_.segment(td_impulse(j), m_land_).setConstant(p_.w_impulse);
    if (guard_slack(j) >= 0) lin_.segment(guard_slack(j), 2 * n_pts_).setConstant(p_.guard_slack_weight);
  }
}

void HybridPlannerProblem::bounds(optim::VectorRef x_lb, optim::VectorRef x_ub, optim::VectorRef g_lb,
                                  optim::VectorRef g_ub) const {
  x_lb.setConstant(-optim::kNlpInfinity);
  x_ub.setConstant(optim::kNlpInfinity);
  const Vec qlo = robot_->model().lowerPositionLimit(), qhi = robot_->model().upperPositionLimit();
  for (int j = 0; j < S_; ++j) {
    for (int i = 7; i < nq_; ++i) {
      if (std::isfinite(qlo(i))) x_lb(td_q(j) + i) = qlo(i);
      if (std::isfinite(qhi(i))) x_ub(td_q(j) + i) = qhi(i);
    }
  }
  for (int j = 1; j < S_; ++j)
    if (guard_slack(j) >= 0) x_lb.segment(guard_slack(j), 2 * n_pts_).setZero();
  const int fixed = p_.first_velocity_weight > 0 ? ny_ : nz_;
  x_lb.segment(knot(0, 0), fixed) = z00_.head(fixed);
  x_ub.segment(knot(0, 0), fixed) = z00_.head(fixed);
  g_lb.setZero();
  g_ub.setZero();
  for (const Block& b : blocks_)
    if (b.kind == Kind::kWidth) {
      g_lb(b.row) = -p_.max_step_width;
      g_ub(b.row) = -p_.min_step_width;
    }
}

bool HybridPlannerProblem::objective(const optim::ConstVectorRef& x, double& f) const {
  f = (w_.array() * (x - xref_).array().square()).sum() + lin_.dot(x);
  return true;
}

bool HybridPlannerProblem::gradient(const optim::ConstVectorRef& x, optim::VectorRef grad) const {
  grad = 2.0 * (w_.array() * (x - xref_).array()).matrix() + lin_;
  return true;
}

Vec HybridPlannerProblem::shift_constraint_duals(const Vec& lambda) const {
  Vec out = Vec::Zero(m_);
  for (const Block& b : blocks_)
    for (const Block& a : blocks_)
      if (a.kind == b.kind && a.j == b.j + 1 && a.i == b.i && a.rows == b.rows) {
        out.segment(b.row, b.rows) = lambda.segment(a.row, a.rows);
        break;
      }
  return out;
}

optim::SparsityPattern HybridPlannerProblem::hessian_structure() const {
  optim::SparsityPattern h;
  for (int i = 0; i < n_; ++i) h.add(i, i);
  return h;
}

bool HybridPlannerProblem::hessian(const optim::ConstVectorRef& /*x*/, double sigma, const optim::ConstVectorRef& /*lambda*/,
                                   optim::VectorRef values) const {
  values = 2.0 * sigma * w_;
  if (hessian_damping_ > 0) values.array() += hessian_damping_;
  return true;
}

bool HybridPlannerProblem::constraints(const optim::ConstVectorRef& x, optim::VectorRef g) const {
  const Vec xv = x;
  Vec vals;
  for (const Block& b : blocks_) {
    eval(b, xv, vals, nullptr);
    g.segment(b.row, b.rows) = vals;
  }
  return g.allFinite();
}

bool HybridPlannerProblem::jacobian(const optim::ConstVectorRef& x, optim::VectorRef values) const {
  const Vec xv = x;
  Vec vals;
  Mat J;
  for (const Block& b : blocks_) {
    eval(b, xv, vals, &J);
    int k = b.nnz_offset;
    for (int r = 0; r < b.rows; ++r)
      for (int c = 0; c < b.cols; ++c) values(k++) = J(r, c);
  }
  return values.allFinite();
}

void HybridPlannerProblem::eval(const Block& b, const Vec& x, Vec& vals, Mat* J) const {
  vals.setZero(b.rows);
  if (J) J->setZero(b.rows, b.cols);
  switch (b.kind) {
    case Kind::kCollocation:
      return eval_collocation(b, x, vals, J);
    case Kind::kPre:
    case Kind::kPost:
      return eval_embedding(b, x, vals, J);
    case Kind::kImpact:
      return eval_impact_map(b, x, vals, J);
    case Kind::kStanceVelocity:
      return eval_stance_velocity(b, x, vals, J);
    case Kind::kStancePosition:
      return eval_stance_position(b, x, vals, J);
    case Kind::kGuard:
      return eval_guard(b, x, vals, J);
    case Kind::kLoops:
      return eval_loops(b, x, vals, J);
    case Kind::kQuat:
      return eval_unit_quaternion(b, x, vals, J);
    case Kind::kWidth:
      return eval_legs_apart(b, x, vals, J);
  }
}

void HybridPlannerProblem::eval_collocation(const Block& b, const Vec& x, Vec& vals, Mat* J) const {
  auto in = [&](int i) -> Vec { return x.segment(b.inputs[i].first, b.inputs[i].second); };
  const int ny = ny_, nz = nz_;
  const double h = p_.durations[b.j] / (K_ - 1);
  const Vec zi = in(0), zn = in(1), zc = in(2);
  const Vec ti = nt_ > 0 ? in(3) : Vec(), tn = nt_ > 0 ? in(4) : Vec(), tc = nt_ > 0 ? in(5) : Vec();
  auto y = [&](const Vec& z) { return z.head(ny); };
  auto yd = [&](const Vec& z) { return z.tail(ny); };
  if (!J) {  // values only: ÿ without its derivatives
    const Vec ai = rom_->ydd(y(zi), yd(zi), ti), an = rom_->ydd(y(zn), yd(zn), tn), ac = rom_->ydd(y(zc), yd(zc), tc);
    vals.segment(0, ny) = y(zc) - 0.5 * (y(zi) + y(zn)) - h / 8.0 * (yd(zi) - yd(zn));
    vals.segment(ny, ny) = yd(zc) - 0.5 * (yd(zi) + yd(zn)) - h / 8.0 * (ai - an);
    vals.segment(2 * ny, ny) = y(zn) - y(zi) - h / 6.0 * (yd(zi) + 4.0 * yd(zc) + yd(zn));
    vals.segment(3 * ny, ny) = yd(zn) - yd(zi) - h / 6.0 * (ai + 4.0 * ac + an);
    return;
  }
  const rom::RomDynamicsDerivatives gi = rom_->ydd_derivatives(zi.head(ny), zi.tail(ny), ti);
  const rom::RomDynamicsDerivatives gn = rom_->ydd_derivatives(zn.head(ny), zn.tail(ny), tn);
  const rom::RomDynamicsDerivatives gc = rom_->ydd_derivatives(zc.head(ny), zc.tail(ny), tc);
  vals.segment(0, ny) = y(zc) - 0.5 * (y(zi) + y(zn)) - h / 8.0 * (yd(zi) - yd(zn));
  vals.segment(ny, ny) = yd(zc) - 0.5 * (yd(zi) + yd(zn)) - h / 8.0 * (gi.ydd - gn.ydd);
  vals.segment(2 * ny, ny) = y(zn) - y(zi) - h / 6.0 * (yd(zi) + 4.0 * yd(zc) + yd(zn));
  vals.segment(3 * ny, ny) = yd(zn) - yd(zi) - h / 6.0 * (gi.ydd + 4.0 * gc.ydd + gn.ydd);
  if (J) {
    Mat& A = *J;
    const Mat I = Mat::Identity(ny, ny);
    auto G = [&](const rom::RomDynamicsDerivatives& d) {
      Mat g(ny, nz);
      g << d.d_y, d.d_ydot;
      return g;
    };
    const int ci = 0, cn = nz, cc = 2 * nz;
    // midpoint, positions
    A.block(0, ci, ny, ny) = -0.5 * I;
    A.block(0, ci + ny, ny, ny) = -h / 8.0 * I;
    A.block(0, cn, ny, ny) = -0.5 * I;
    A.block(0, cn + ny, ny, ny) = h / 8.0 * I;
    A.block(0, cc, ny, ny) = I;
    // midpoint, velocities
    A.block(ny, ci, ny, nz) = -h / 8.0 * G(gi);
    A.block(ny, ci + ny, ny, ny) -= 0.5 * I;
    A.block(ny, cn, ny, nz) = h / 8.0 * G(gn);
    A.block(ny, cn + ny, ny, ny) -= 0.5 * I;
    A.block(ny, cc + ny, ny, ny) = I;
    // Simpson, positions
    A.block(2 * ny, ci, ny, ny) = -I;
    A.block(2 * ny, ci + ny, ny, ny) = -h / 6.0 * I;
    A.block(2 * ny, cn, ny, ny) = I;
    A.block(2 * ny, cn + ny, ny, ny) = -h / 6.0 * I;
    A.block(2 * ny, cc + ny, ny, ny) = -4.0 * h / 6.0 * I;
    // Simpson, velocities
    A.block(3 * ny, ci, ny, nz) = -h / 6.0 * G(gi);
    A.block(3 * ny, ci + ny, ny, ny) -= I;
    A.block(3 * ny, cn, ny, nz) = -h / 6.0 * G(gn);
    A.block(3 * ny, cn + ny, ny, ny) += I;
    A.block(3 * ny, cc, ny, nz) = -4.0 * h / 6.0 * G(gc);
    if (nt_ > 0) {
      const int c0 = 3 * nz;
      A.block(ny, c0, ny, nt_) = -h / 8.0 * gi.d_tau;
      A.block(ny, c0 + nt_, ny, nt_) = h / 8.0 * gn.d_tau;
      A.block(3 * ny, c0, ny, nt_) = -h / 6.0 * gi.d_tau;
      A.block(3 * ny, c0 + nt_, ny, nt_) = -h / 6.0 * gn.d_tau;
      A.block(3 * ny, c0 + 2 * nt_, ny, nt_) = -4.0 * h / 6.0 * gc.d_tau;
    }
  }
}

void HybridPlannerProblem::eval_embedding(const Block& b, const Vec& x, Vec& vals, Mat* J) const {
  auto in = [&](int i) -> Vec { return x.segment(b.inputs[i].first, b.inputs[i].second); };
  const int nz = nz_, nv = nv_, nq = nq_;
  const bool pre = b.kind == Kind::kPre;
  const int frame = pre ? b.j : b.j + 1;
  const Vec z = in(0), q = in(1), v = in(2);
  Vec e;
  Mat dq, dv;
  embed(frame, p_.stance[frame], q, v, e, J ? &dq : nullptr, J ? &dv : nullptr);
  vals = z - e;
  if (!pre && p_.post_impact_velocity_change.size() > 0) vals.tail(ny_) -= p_.post_impact_velocity_change;
  if (J) {
    J->block(0, 0, nz, nz).setIdentity();
    J->block(0, nz, nz, nq) = -dq;
    J->block(0, nz + nq, nz, nv) = -dv;
  }
}

void HybridPlannerProblem::eval_impact_map(const Block& b, const Vec& x, Vec& vals, Mat* J) const {
  const auto& model = robot_->model();
  auto in = [&](int i) -> Vec { return x.segment(b.inputs[i].first, b.inputs[i].second); };
  const int nv = nv_, nq = nq_;
  const Vec q = in(0), vm = in(1), vp = in(2), Lam = in(3);
  const Vec qh = cmap_.normalized(q);
  const Vec dv = vp - vm;
  const mb::ConstraintSet& set = land_sets_[b.j];
  const int m = m_land_;
  if (J) {
    mb::rneaDerivatives<double>(model, data_, qh, Vec::Zero(nv), Vec::Zero(nv));
    const Mat dg = data_.dtau_dq;
    const Vec g0 = data_.tau;
    mb::rneaDerivatives<double>(model, data_, qh, Vec::Zero(nv), dv);
    mb::constraintDerivatives(model, dws_, set, qh, vp, Vec::Zero(nv), Lam, cd_);
    vals.head(nv) = (data_.tau - g0) - cd_.J.transpose() * Lam;
    vals.tail(m) = cd_.Jv;
    cmap_.apply_tangent_map(q, data_.dtau_dq - dg - cd_.dJtlambda_dq, J->block(0, 0, nv, nq));
    J->block(0, nq, nv, nv) = -data_.M;
    J->block(0, nq + nv, nv, nv) = data_.M;
    J->block(0, nq + 2 * nv, nv, m) = -cd_.J.transpose();
    cmap_.apply_tangent_map(q, cd_.dJv_dq, J->block(nv, 0, m, nq));
    J->block(nv, nq + nv, m, nv) = cd_.J;
  } else {
    mb::ConstraintData<double> cdata(model, set);
    mb::crba<double>(model, data_, qh);
    mb::computeConstraints<double>(model, data_, set, cdata, qh);
    vals.head(nv) = data_.M * dv - cdata.J.transpose() * Lam;
    vals.tail(m) = cdata.J * vp;
  }
}

void HybridPlannerProblem::eval_stance_velocity(const Block& b, const Vec& x, Vec& vals, Mat* J) const {
  const auto& model = robot_->model();
  auto in = [&](int i) -> Vec { return x.segment(b.inputs[i].first, b.inputs[i].second); };
  const int nv = nv_, nq = nq_;
  const Vec q = in(0), vm = in(1);
  const Vec qh = cmap_.normalized(q);
  const mb::ConstraintSet& set = stance_sets_[b.j];
  mb::constraintDerivatives(model, dws_, set, qh, vm, Vec::Zero(nv), Vec::Zero(set.dim()), cd_);
  vals = cd_.Jv;
  if (J) {
    cmap_.apply_tangent_map(q, cd_.dJv_dq, J->block(0, 0, b.rows, nq));
    J->block(0, nq, b.rows, nv) = cd_.J;
  }
}

void HybridPlannerProblem::eval_stance_position(const Block& b, const Vec& x, Vec& vals, Mat* J) const {
  auto in = [&](int i) -> Vec { return x.segment(b.inputs[i].first, b.inputs[i].second); };
  const int nq = nq_;
  const mb::ConstraintSet& set = stance_pos_sets_[b.j];
  const Vec q = in(0);
  Vec p, pa;
  Mat Jp, Ja;
  foot_rows(set, cmap_.normalized(q), p, J ? &Jp : nullptr);
  if (b.j == 0) {
    vals = p - stance_anchor0_;
  } else {
    const Vec qa = in(1);
    foot_rows(set, cmap_.normalized(qa), pa, J ? &Ja : nullptr);
    vals = p - pa;
    if (J) cmap_.apply_tangent_map(qa, -Ja, J->block(0, nq, b.rows, nq));
  }
  if (J) cmap_.apply_tangent_map(q, Jp, J->block(0, 0, b.rows, nq));
}

void HybridPlannerProblem::eval_guard(const Block& b, const Vec& x, Vec& vals, Mat* J) const {
  const auto& model = robot_->model();
  auto in = [&](int i) -> Vec { return x.segment(b.inputs[i].first, b.inputs[i].second); };
  const int nv = nv_, nq = nq_;
  const Vec q = in(0);
  const Vec qh = cmap_.normalized(q);
  const auto& f = robot_->spec().feet[foot(p_.stance[b.j + 1])];
  const int fid = model.frameId(f.frame);
  mb::forwardKinematics<double>(model, data_, qh);
  Eigen::Matrix3Xd Jpt(3, nv);
  for (int k = 0; k < b.rows; ++k) {
    const Eigen::Vector3d pt = mb::pointPosition<double>(model, data_, fid, f.points[k].point);
    const Eigen::Vector3d& n = p_.landing_normal[b.j];
    vals(k) = n.dot(pt) - p_.landing_offset[b.j];
    if (b.inputs.size() > 1) {  // the elastic guard: s⁺ − s⁻
      const int sp = b.inputs[1].first;
      vals(k) -= x(sp + k) - x(sp + b.rows + k);
      if (J) {
        (*J)(k, nq + k) = -1.0;
        (*J)(k, nq + b.rows + k) = 1.0;
      }
    }
    if (J) {
      mb::pointJacobian<double>(model, data_, fid, f.points[k].point, Jpt);
      const Mat row = n.transpose() * Jpt;
      cmap_.apply_tangent_map(q, row, J->block(k, 0, 1, nq));
    }
  }
}

void HybridPlannerProblem::eval_loops(const Block& b, const Vec& x, Vec& vals, Mat* J) const {
  auto in = [&](int i) -> Vec { return x.segment(b.inputs[i].first, b.inputs[i].second); };
  const int nq = nq_;
  const Vec q = in(0);
  Vec phi;
  Mat Jl;
  foot_rows(loops_, cmap_.normalized(q), phi, J ? &Jl : nullptr);
  vals = phi;
  if (J) cmap_.apply_tangent_map(q, Jl, J->block(0, 0, b.rows, nq));
}

void HybridPlannerProblem::eval_unit_quaternion(const Block& b, const Vec& x, Vec& vals, Mat* J) const {
  auto in = [&](int i) -> Vec { return x.segment(b.inputs[i].first, b.inputs[i].second); };
  const Vec q = in(0);
  vals(0) = q.segment<4>(3).squaredNorm() - 1.0;
  if (J) J->block(0, 3, 1, 4) = 2.0 * q.segment<4>(3).transpose();
}

void HybridPlannerProblem::eval_legs_apart(const Block& b, const Vec& x, Vec& vals, Mat* J) const {
  const auto& model = robot_->model();
  auto in = [&](int i) -> Vec { return x.segment(b.inputs[i].first, b.inputs[i].second); };
  const int nv = nv_, nq = nq_;
  const Vec q = in(0);
  const Vec qh = cmap_.normalized(q);
  mb::forwardKinematics<double>(model, data_, qh);
  const Side st = p_.stance[b.j];
  const double sgn = st == Side::kLeft ? 1.0 : -1.0;
  const Eigen::Vector3d lateral(-std::sin(p_.heading[b.j]), std::cos(p_.heading[b.j]), 0.0);
  Eigen::Matrix3Xd Jpt(3, nv);
  Mat row = Mat::Zero(1, nv);
  for (int which = 0; which < 2; ++which) {
    const auto& f = robot_->spec().feet[which == 0 ? foot(p_.stance[b.j + 1]) : foot(st)];
    const double s = (which == 0 ? 1.0 : -1.0) * sgn / static_cast<double>(f.points.size());
    const int fid = model.frameId(f.frame);
    for (const auto& pt : f.points) {
      vals(0) += s * lateral.dot(mb::pointPosition<double>(model, data_, fid, pt.point));
      if (J) {
        mb::pointJacobian<double>(model, data_, fid, pt.point, Jpt);
        row += s * lateral.transpose() * Jpt;
      }
    }
  }
  if (J) cmap_.apply_tangent_map(q, row, J->block(0, 0, 1, nq));
}

HybridPlannerProblem::Violation HybridPlannerProblem::worst_violation(const Vec& x) const {
  static const char* kinds[] = {"collocation", "pre-impact embedding", "post-impact embedding", "impact map",
                                "stance foot velocity", "stance foot position", "guard", "loop closures",
                                "unit quaternion", "legs apart"};
  const optim::NlpBounds b(*this);
  Vec g(m_);
  Violation worst;
  worst.what = "nothing";
  if (!constraints(x, g)) {
    worst.size = std::numeric_limits<double>::quiet_NaN();
    worst.what = "a non-finite constraint value";
    return worst;
  }
  for (const Block& blk : blocks_)
    for (int r = blk.row; r < blk.row + blk.rows; ++r) {
      const double v = std::max(b.g_lb[r] - g[r], g[r] - b.g_ub[r]);
      if (v > worst.size) worst = {v, kinds[static_cast<int>(blk.kind)], blk.j, r - blk.row};
    }
  for (int i = 0; i < n_; ++i) {
    const double v = std::max(b.x_lb[i] - x[i], x[i] - b.x_ub[i]);
    if (v > worst.size && i < S_ * block_) {  // a slack has no bounds
      const int j = std::min(i / block_, S_ - 1), o = i - td_q(j);  // o < 0: stride j's ROM variables
      const std::string what = o >= 0 && o < nq_                ? "q[" + std::to_string(o) + "]"
                               : o >= nq_ && o < nq_ + nv_       ? "v-[" + std::to_string(o - nq_) + "]"
                               : o >= nq_ + nv_ && o < nq_ + 2 * nv_ ? "v+[" + std::to_string(o - nq_ - nv_) + "]"
                               : o >= nq_ + 2 * nv_               ? "impulse[" + std::to_string(o - nq_ - 2 * nv_) + "]"
                                                                  : "a ROM variable";
      worst = {v, "the bound of " + what, j, -1};
    }
  }
  return worst;
}

std::string HybridPlannerProblem::Violation::text() const {
  if (std::isnan(size)) return what;
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.3g", size);
  std::string s = std::string(buf) + " in " + what;
  if (stride >= 0) s += " (stride/touchdown " + std::to_string(stride) + (row >= 0 ? ", row " + std::to_string(row) : "") + ")";
  return s;
}

}  // namespace romopt::trajopt
