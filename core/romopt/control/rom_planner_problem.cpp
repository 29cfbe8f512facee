#include "romopt/control/rom_planner_problem.h"

#include <cassert>
#include <cmath>
#include <cstring>

#include "romopt/common/error.h"

namespace romopt::control {

namespace {
Eigen::Matrix2d rot2(double a) {
  Eigen::Matrix2d R;
  R << std::cos(a), -std::sin(a), std::sin(a), std::cos(a);
  return R;
}
}  // namespace

RomPlannerProblem::RomPlannerProblem(std::shared_ptr<const rom::Rom> rom, int n_strides, int knots_per_stride,
                                     bool exact_hessian)
    : rom_(std::move(rom)), S_(n_strides), K_(knots_per_stride), exact_hessian_(exact_hessian) {
  if (!rom_) throw InputError("rom_planner: no ROM given");
  if (S_ < 1) throw InputError("rom_planner: n_strides must be >= 1");
  if (K_ < 2) throw InputError("rom_planner: knots_per_stride must be >= 2");
  if (rom_->n_y() != kNy || rom_->n_tau() != 0) {
    std::string m = "rom_planner: the ROM must have n_y = 3 (the CoM relative to the stance foot) and n_tau = 0, got n_y = ";
    m += std::to_string(rom_->n_y());
    m += ", n_tau = ";
    m += std::to_string(rom_->n_tau());
    throw InputError(m);
  }
  stride_vars_ = kNz * (2 * K_ - 1) + 2;
  stride_rows_ = 12 * (K_ - 1) + kNz;
  n_ = S_ * stride_vars_ + kNz;
  m_ = S_ * stride_rows_;
  n_points_ = S_ * (2 * K_ - 1);
  point_var_.resize(n_points_);
  for (int j = 0; j < S_; ++j)
    for (int p = 0; p < 2 * K_ - 1; ++p) point_var_[j * (2 * K_ - 1) + p] = j * stride_vars_ + kNz * p;
  g_ = Eigen::MatrixXd::Zero(kNy, n_points_);
  G_.assign(n_points_, Eigen::Matrix<double, 3, 6>::Zero());
  phi_.resize(rom_->n_phi_d());
  dphi_.resize(rom_->n_phi_d(), kNz);
  // Placeholder parameters with generic (nonzero) rotations for the structural patterns.
  RomPlannerParameters p;
  p.durations.assign(S_, 0.4);
  p.stance.resize(S_ + 1);
  p.heading.resize(S_ + 1);
  for (int j = 0; j <= S_; ++j) {
    p.stance[j] = j % 2 == 0 ? Side::kLeft : Side::kRight;
    p.heading[j] = 0.3 * (j + 1);
  }
  p.z0 = Eigen::VectorXd::Zero(kNz);
  p.z0[2] = 0.9;
  assert(p.z_ref.size() == 0 || (p.z_ref.rows() == kNz && p.z_ref.cols() == S_ * K_ + 1));
  assert(p.step_ref.empty() || static_cast<int>(p.step_ref.size()) == S_);
  p_ = p;
  build_cost();
  build_patterns();
}

Eigen::Vector2d RomPlannerProblem::slope(int j) const {
  return j < static_cast<int>(p_.ground_slope.size()) ? p_.ground_slope[j] : Eigen::Vector2d::Zero();
}

void RomPlannerProblem::touchdown_matrix(int j, Eigen::Matrix3d& A) const {
  const Eigen::Vector3d Pj = mirror(p_.stance[j]), Pn = mirror(p_.stance[j + 1]);
  Eigen::Matrix3d Rt = Eigen::Matrix3d::Identity();
  Rt.topLeftCorner<2, 2>() = rot2(p_.heading[j + 1] - p_.heading[j]).transpose();
  A = Pn.asDiagonal() * Rt * Pj.asDiagonal();
}

void RomPlannerProblem::set_parameters(const RomPlannerParameters& p) {
  assert(static_cast<int>(p.durations.size()) == S_);
  assert(static_cast<int>(p.stance.size()) == S_ + 1);
  assert(static_cast<int>(p.heading.size()) == S_ + 1);
  assert(p.z0.size() == kNz);
  assert(p.z_ref.size() == 0 || (p.z_ref.rows() == kNz && p.z_ref.cols() == S_ * K_ + 1));
  assert(p.step_ref.empty() || static_cast<int>(p.step_ref.size()) == S_);
  p_ = p;
  build_cost();
  cache_ok_ = false;
}

void RomPlannerProblem::build_cost() {
  // Rows: velocity (3) + height (1) per free knot (or the 6 of z − z_ref), steps 2 per stride,
  // goal 2, terminal 2.
  const bool gait = p_.z_ref.size() > 0;
  const int free_knots = S_ * K_ - 1 + 1;
  const int rows = (gait ? 6 : 4) * free_knots + 2 * S_ + 2 + 2;
  A_ = Eigen::MatrixXd::Zero(rows, n_);
  b_ = Eigen::VectorXd::Zero(rows);
  w_ = Eigen::VectorXd::Zero(rows);
  int r = 0;
  auto knot_rows = [&](int var, Side side, int column) {
    if (gait) {
      for (int d = 0; d < 6; ++d) {
        A_(r, var + d) = 1.0;
        b_[r] = p_.z_ref(d, column);
        w_[r] = p_.w_z_ref[d];
        ++r;
      }
      return;
    }
    const Eigen::Vector3d P = mirror(side);
    const Eigen::Vector3d v(p_.vx, p_.vy, 0.0);
    const double wv[3] = {p_.w_vx, p_.w_vy, p_.w_vz};
    for (int d = 0; d < 3; ++d) {
      A_(r, var + 3 + d) = 1.0;
      b_[r] = P[d] * v[d];
      w_[r] = wv[d];
      ++r;
    }
    A_(r, var + 2) = 1.0;
    b_[r] = p_.height;
    w_[r] = p_.w_height;
    ++r;
  };
  for (int j = 0; j < S_; ++j)
    for (int k = 0; k < K_; ++k)
      if (j > 0 || k > 0) knot_rows(knot(j, k), p_.stance[j], j * K_ + k);
  knot_rows(final_knot(), p_.stance[S_], S_ * K_);
  for (int j = 0; j < S_; ++j)
    for (int d = 0; d < 2; ++d) {
      A_(r, step(j) + d) = 1.0;
      if (!p_.step_ref.empty()) b_[r] = p_.step_ref[j][d];
      w_[r] = p_.w_step;
      ++r;
    }
  // Goal: Σ_j R(ψ_j − ψ_0) P_j τ_j + R(ψ_S − ψ_0) P_S y_f,xy − P_0 y_0,xy = goal.
  for (int j = 0; j <= S_; ++j) {
    const Eigen::Vector3d P = mirror(p_.stance[j]);
    const Eigen::Matrix2d M = rot2(p_.heading[j] - p_.heading[0]) * P.head<2>().asDiagonal();
    const int col = j < S_ ? step(j) : final_knot();
    A_.block<2, 2>(r, col) = M;
  }
  const Eigen::Vector3d P0 = mirror(p_.stance[0]);
  for (int d = 0; d < 2; ++d) {
    b_[r + d] = p_.goal[d] + P0[d] * p_.z0[d];
    w_[r + d] = p_.w_goal;
  }
  r += 2;
  for (int d = 0; d < 2; ++d) {
    A_(r, final_knot() + d) = 1.0;
    b_[r] = p_.terminal[d];
    w_[r] = p_.w_terminal;
    ++r;
  }
  assert(r == rows);
  H_cost_ = 2.0 * A_.transpose() * w_.asDiagonal() * A_;
}

Eigen::Vector3d RomPlannerProblem::dynamics(const Eigen::Ref<const Eigen::VectorXd>& z) const {
  Eigen::VectorXd phi(rom_->n_phi_d());
  rom_->dynamics_basis().basis->eval(z, phi);
  return rom_->theta_d() * phi;
}

bool RomPlannerProblem::eval_points(const optim::ConstVectorRef& x) const {
  if (cache_ok_ && cached_x_.size() == x.size() &&
      std::memcmp(cached_x_.data(), x.data(), sizeof(double) * x.size()) == 0)
    return true;
  const rom::Basis& basis = *rom_->dynamics_basis().basis;
  const Eigen::MatrixXd& Td = rom_->theta_d();
  for (int p = 0; p < n_points_; ++p) {
    const auto z = x.segment<kNz>(point_var_[p]);
    basis.eval(z, phi_);
    basis.jacobian(z, dphi_);
    g_.col(p).noalias() = Td * phi_;
    G_[p].noalias() = Td * dphi_;
    if (!g_.col(p).allFinite() || !G_[p].allFinite()) {
      cache_ok_ = false;
      return false;
    }
  }
  cached_x_ = x;
  cache_ok_ = true;
  return true;
}

void RomPlannerProblem::bounds(optim::VectorRef x_lb, optim::VectorRef x_ub, optim::VectorRef g_lb,
                               optim::VectorRef g_ub) const {
  x_lb.setConstant(-optim::kNlpInfinity);
  x_ub.setConstant(optim::kNlpInfinity);
  auto state_box = [&](int var) {
    // The first stride's states follow from the measured z0 and the dynamics alone (nothing
    // in the plan acts on them before the first touchdown): a position box there cannot change
    // the plan, only make it infeasible when the measured state leaves it. Only the speed bound.
    if (var >= stride_vars_) {
      x_lb.segment<3>(var) = p_.com_min;
      x_ub.segment<3>(var) = p_.com_max;
    }
    x_lb.segment<3>(var + 3).setConstant(-p_.max_speed);
    x_ub.segment<3>(var + 3).setConstant(p_.max_speed);
  };
  for (int p = 0; p < n_points_; ++p) state_box(point_var_[p]);
  state_box(final_knot());
  x_lb.segment<kNz>(knot(0, 0)) = p_.z0;
  x_ub.segment<kNz>(knot(0, 0)) = p_.z0;
  for (int j = 0; j < S_; ++j) {
    x_lb[step(j)] = -p_.max_step_x;
    x_ub[step(j)] = p_.max_step_x;
    x_lb[step(j) + 1] = -p_.max_step_width;
    x_ub[step(j) + 1] = -p_.min_step_width;
  }
  g_lb.setZero();
  g_ub.setZero();
}

bool RomPlannerProblem::objective(const optim::ConstVectorRef& x, double& f) const {
  const Eigen::VectorXd r = A_ * x - b_;
  f = r.dot(w_.cwiseProduct(r));
  return std::isfinite(f);
}

bool RomPlannerProblem::gradient(const optim::ConstVectorRef& x, optim::VectorRef grad) const {
  const Eigen::VectorXd r = A_ * x - b_;
  grad.noalias() = 2.0 * A_.transpose() * w_.cwiseProduct(r);
  return grad.allFinite();
}

bool RomPlannerProblem::constraints(const optim::ConstVectorRef& x, optim::VectorRef c) const {
  if (!eval_points(x)) return false;
  const int P = 2 * K_ - 1;
  for (int j = 0; j < S_; ++j) {
    const double h = p_.durations[j] / (K_ - 1);
    for (int i = 0; i < K_ - 1; ++i) {
      const int a = knot(j, i), b = knot(j, i + 1), cm = midpoint(j, i);
      const int pa = j * P + i, pb = pa + 1, pc = j * P + K_ + i;
      const int r = j * stride_rows_ + 12 * i;
      for (int d = 0; d < 3; ++d) {
        c[r + d] = x[cm + d] - 0.5 * (x[a + d] + x[b + d]) - h / 8 * (x[a + 3 + d] - x[b + 3 + d]);
        c[r + 3 + d] = x[cm + 3 + d] - 0.5 * (x[a + 3 + d] + x[b + 3 + d]) - h / 8 * (g_(d, pa) - g_(d, pb));
        c[r + 6 + d] = x[b + d] - x[a + d] - h / 6 * (x[a + 3 + d] + 4 * x[cm + 3 + d] + x[b + 3 + d]);
        c[r + 9 + d] = x[b + 3 + d] - x[a + 3 + d] - h / 6 * (g_(d, pa) + 4 * g_(d, pc) + g_(d, pb));
      }
    }
    Eigen::Matrix3d A;
    touchdown_matrix(j, A);
    const int pre = knot(j, K_ - 1), post = j + 1 < S_ ? knot(j + 1, 0) : final_knot();
    const int r = j * stride_rows_ + 12 * (K_ - 1);
    const Eigen::Vector2d sj = slope(j);
    const Eigen::Vector3d ym(x[pre] - x[step(j)], x[pre + 1] - x[step(j) + 1],
                             x[pre + 2] - sj.dot(x.segment<2>(step(j))));
    const Eigen::Vector3d vm = x.segment<3>(pre + 3);
    c.segment<3>(r) = x.segment<3>(post) - A * ym;
    c.segment<3>(r + 3) = x.segment<3>(post + 3) - A * vm - p_.touchdown_velocity_change;
  }
  return c.allFinite();
}

template <class Emit>
void RomPlannerProblem::jacobian_entries(Emit&& emit) const {
  const int P = 2 * K_ - 1;
  for (int j = 0; j < S_; ++j) {
    const double h = p_.durations[j] / (K_ - 1);
    for (int i = 0; i < K_ - 1; ++i) {
      const int a = knot(j, i), b = knot(j, i + 1), cm = midpoint(j, i);
      const int pa = j * P + i, pb = pa + 1, pc = j * P + K_ + i;
      const int r = j * stride_rows_ + 12 * i;
      for (int d = 0; d < 3; ++d) {
        // midpoint, position rows
        emit(r + d, cm + d, 1.0);
        emit(r + d, a + d, -0.5);
        emit(r + d, b + d, -0.5);
        emit(r + d, a + 3 + d, -h / 8);
        emit(r + d, b + 3 + d, h / 8);
        // midpoint, velocity rows
        emit(r + 3 + d, cm + 3 + d, 1.0);
        emit(r + 3 + d, a + 3 + d, -0.5);
        emit(r + 3 + d, b + 3 + d, -0.5);
        for (int e = 0; e < kNz; ++e) {
          emit(r + 3 + d, a + e, -h / 8 * G_[pa](d, e));
          emit(r + 3 + d, b + e, h / 8 * G_[pb](d, e));
        }
        // Simpson, position rows
        emit(r + 6 + d, b + d, 1.0);
        emit(r + 6 + d, a + d, -1.0);
        emit(r + 6 + d, a + 3 + d, -h / 6);
        emit(r + 6 + d, cm + 3 + d, -4 * h / 6);
        emit(r + 6 + d, b + 3 + d, -h / 6);
        // Simpson, velocity rows
        emit(r + 9 + d, b + 3 + d, 1.0);
        emit(r + 9 + d, a + 3 + d, -1.0);
        for (int e = 0; e < kNz; ++e) {
          emit(r + 9 + d, a + e, -h / 6 * G_[pa](d, e));
          emit(r + 9 + d, cm + e, -4 * h / 6 * G_[pc](d, e));
          emit(r + 9 + d, b + e, -h / 6 * G_[pb](d, e));
        }
      }
    }
    Eigen::Matrix3d A;
    touchdown_matrix(j, A);
    const int pre = knot(j, K_ - 1), post = j + 1 < S_ ? knot(j + 1, 0) : final_knot();
    const int r = j * stride_rows_ + 12 * (K_ - 1);
    const Eigen::Vector2d sj = slope(j);
    for (int d = 0; d < 3; ++d) {
      emit(r + d, post + d, 1.0);
      emit(r + 3 + d, post + 3 + d, 1.0);
      for (int e = 0; e < 3; ++e) {
        if ((d == 2) != (e == 2)) continue;  // the xy block and the z entry only
        emit(r + d, pre + e, -A(d, e));
        if (e < 2) emit(r + d, step(j) + e, A(d, e));
        emit(r + 3 + d, pre + 3 + e, -A(d, e));
      }
    }
    for (int e = 0; e < 2; ++e) emit(r + 2, step(j) + e, A(2, 2) * sj[e]);  // the new foot's height (0 when flat)
  }
}

void RomPlannerProblem::build_patterns() {
  jac_index_ = Eigen::MatrixXi::Constant(m_, n_, -1);
  jac_pattern_ = {};
  jacobian_entries([&](int r, int c, double) {
    if (jac_index_(r, c) < 0) {
      jac_index_(r, c) = jac_pattern_.nnz();
      jac_pattern_.add(r, c);
    }
  });
  hess_index_ = Eigen::MatrixXi::Constant(n_, n_, -1);
  hess_pattern_ = {};
  auto add = [&](int r, int c) {
    if (r < c) std::swap(r, c);
    if (hess_index_(r, c) < 0) {
      hess_index_(r, c) = hess_pattern_.nnz();
      hess_pattern_.add(r, c);
    }
  };
  // Cost: the structural pattern of AᵀA (A's structure does not depend on the parameters: the
  // placeholder rotations make every structural entry nonzero).
  Eigen::MatrixXd As = (A_.array() != 0.0).cast<double>().matrix();
  const Eigen::MatrixXd AtA = As.transpose() * As;
  for (int c = 0; c < n_; ++c)
    for (int r = c; r < n_; ++r)
      if (AtA(r, c) != 0.0) add(r, c);
  for (int p = 0; p < n_points_; ++p)
    for (int c = 0; c < kNz; ++c)
      for (int r = c; r < kNz; ++r) add(point_var_[p] + r, point_var_[p] + c);
}

bool RomPlannerProblem::jacobian(const optim::ConstVectorRef& x, optim::VectorRef values) const {
  if (!eval_points(x)) return false;
  values.setZero();
  jacobian_entries([&](int r, int c, double v) { values[jac_index_(r, c)] += v; });
  return values.allFinite();
}

bool RomPlannerProblem::hessian(const optim::ConstVectorRef& x, double sigma, const optim::ConstVectorRef& lambda,
                                optim::VectorRef values) const {
  values.setZero();
  for (int c = 0; c < n_; ++c)
    for (int r = c; r < n_; ++r)
      if (H_cost_(r, c) != 0.0) {
        const int k = hess_index_(r, c);
        assert(k >= 0);
        values[k] += sigma * H_cost_(r, c);
      }
  // Weights of g at each point from the velocity rows' multipliers.
  const int P = 2 * K_ - 1;
  Eigen::MatrixXd w = Eigen::MatrixXd::Zero(kNy, n_points_);
  for (int j = 0; j < S_; ++j) {
    const double h = p_.durations[j] / (K_ - 1);
    for (int i = 0; i < K_ - 1; ++i) {
      const int pa = j * P + i, pb = pa + 1, pc = j * P + K_ + i;
      const int r = j * stride_rows_ + 12 * i;
      for (int d = 0; d < 3; ++d) {
        const double lm = lambda[r + 3 + d], ls = lambda[r + 9 + d];
        w(d, pa) += -h / 8 * lm - h / 6 * ls;
        w(d, pb) += h / 8 * lm - h / 6 * ls;
        w(d, pc) += -4 * h / 6 * ls;
      }
    }
  }
  const rom::Basis& basis = *rom_->dynamics_basis().basis;
  const Eigen::MatrixXd& Td = rom_->theta_d();
  Eigen::VectorXd u(rom_->n_phi_d());
  Eigen::Matrix<double, kNz, 1> e = Eigen::Matrix<double, kNz, 1>::Zero();
  const Eigen::Matrix<double, kNz, 1> zero = Eigen::Matrix<double, kNz, 1>::Zero();
  Eigen::Matrix<double, kNz, kNz> H;
  if (fd_hessian_ && !eval_points(x)) return false;
  for (int p = 0; p < n_points_; ++p) {
    if (w.col(p).isZero(0.0)) continue;
    const auto z = x.segment<kNz>(point_var_[p]);
    u.noalias() = Td.transpose() * w.col(p);
    if (fd_hessian_) {
      // Column j of ∇²(wᵀg) = (G(z + ε e_j) − G(z))ᵀ w / ε.
      const Eigen::Matrix<double, kNz, 1> base = G_[p].transpose() * w.col(p);
      Eigen::Matrix<double, kNz, 1> zp = z;
      for (int dir = 0; dir < kNz; ++dir) {
        const double eps = 1e-7 * std::max(1.0, std::abs(z[dir]));
        zp[dir] = z[dir] + eps;
        basis.jacobian(zp, dphi_);
        zp[dir] = z[dir];
        H.col(dir).noalias() = (dphi_.transpose() * u - base) / eps;
      }
    } else {
      for (int dir = 0; dir < kNz; ++dir) {
        e.setZero();
        e[dir] = 1.0;
        basis.motion(z, e, zero, motion_);
        H.row(dir).noalias() = u.transpose() * motion_.dphidot_dx;
      }
    }
    for (int c = 0; c < kNz; ++c)
      for (int r = c; r < kNz; ++r) values[hess_index_(point_var_[p] + r, point_var_[p] + c)] += 0.5 * (H(r, c) + H(c, r));
  }
  return values.allFinite();
}

}  // namespace romopt::control
