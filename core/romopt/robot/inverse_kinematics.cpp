#include "romopt/robot/inverse_kinematics.h"

// Eigen's LLT<Jet> member of multibody::Data<Jet> trips gcc 12's -Wmaybe-uninitialized (a false
// positive in Eigen's default constructor).
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"

#include <ceres/ceres.h>
#include <ceres/dynamic_autodiff_cost_function.h>

#include <Eigen/QR>
#include <cmath>
#include <memory>
#include <sstream>
#include <type_traits>

#include "romopt/common/error.h"
#include "romopt/multibody/kinematics.h"
#include "romopt/robot/robot.h"

namespace romopt::robot {

namespace mb = romopt::multibody;

int InverseKinematics::Term::dim() const {
  switch (kind) {
    case Kind::kPoint:
    case Kind::kOrientation:
    case Kind::kCom:
    case Kind::kComOverPoints: return int(axes[0]) + int(axes[1]) + int(axes[2]);
    case Kind::kAxis:
    case Kind::kDistance: return 1;
    case Kind::kPosture: return static_cast<int>((w_posture.array() != 0.0).count());
  }
  return 0;
}

InverseKinematics::InverseKinematics(const mb::Model& model, Eigen::VectorXd lower, Eigen::VectorXd upper,
                                     IkOptions options)
    : model_(model), lower_(std::move(lower)), upper_(std::move(upper)), options_(options) {
  if (lower_.size() != model.nq || upper_.size() != model.nq)
    throw InputError("inverse kinematics", "bounds must have nq = " + std::to_string(model.nq) + " entries");
}

InverseKinematics::InverseKinematics(const Robot& robot, IkOptions options)
    : InverseKinematics(robot.model(), robot.spec().q_lower, robot.spec().q_upper, options) {}

void InverseKinematics::check_frame(int frame) const {
  if (frame < 0 || frame >= static_cast<int>(model_.frames.size()))
    throw InputError("inverse kinematics", "frame id " + std::to_string(frame) + " is not a frame of model '" +
                                               model_.name + "'");
}

void InverseKinematics::add_point_position(int frame, const Eigen::Vector3d& point, const Eigen::Vector3d& target,
                                           Axes axes, double weight) {
  check_frame(frame);
  Term t;
  t.kind = Kind::kPoint;
  t.frame = frame;
  t.a = point;
  t.target = target;
  t.axes = axes;
  t.weight = weight;
  terms_.push_back(t);
}

void InverseKinematics::add_frame_orientation(int frame, const Eigen::Matrix3d& R_target, Axes axes, double weight) {
  check_frame(frame);
  Term t;
  t.kind = Kind::kOrientation;
  t.frame = frame;
  t.R = R_target;
  t.axes = axes;
  t.weight = weight;
  terms_.push_back(t);
}

void InverseKinematics::add_frame_axis(int frame, const Eigen::Vector3d& axis, const Eigen::Vector3d& dir,
                                       double value, double weight) {
  check_frame(frame);
  Term t;
  t.kind = Kind::kAxis;
  t.frame = frame;
  t.a = axis;
  t.b = dir;
  t.value = value;
  t.weight = weight;
  terms_.push_back(t);
}

void InverseKinematics::add_com_position(const Eigen::Vector3d& target, Axes axes, double weight) {
  Term t;
  t.kind = Kind::kCom;
  t.target = target;
  t.axes = axes;
  t.weight = weight;
  terms_.push_back(t);
}

void InverseKinematics::add_com_over_points(const std::vector<std::pair<int, Eigen::Vector3d>>& points, Axes axes,
                                            double weight, const Eigen::Vector3d& offset) {
  if (points.empty()) throw InputError("inverse kinematics", "add_com_over_points needs at least one point");
  for (const auto& p : points) check_frame(p.first);
  Term t;
  t.kind = Kind::kComOverPoints;
  t.points = points;
  t.axes = axes;
  t.weight = weight;
  t.target = offset;
  terms_.push_back(t);
}

void InverseKinematics::add_distance(int frame_a, const Eigen::Vector3d& point_a, int frame_b,
                                     const Eigen::Vector3d& point_b, double distance, double weight) {
  check_frame(frame_a);
  check_frame(frame_b);
  Term t;
  t.kind = Kind::kDistance;
  t.frame = frame_a;
  t.a = point_a;
  t.frame_b = frame_b;
  t.b = point_b;
  t.value = distance;
  t.weight = weight;
  terms_.push_back(t);
}

void InverseKinematics::add_posture(const Eigen::VectorXd& q_ref, const Eigen::VectorXd& weights) {
  if (q_ref.size() != model_.nq || weights.size() != model_.nv)
    throw InputError("inverse kinematics", "add_posture: q_ref needs nq and weights nv entries");
  Term t;
  t.kind = Kind::kPosture;
  t.q_ref = q_ref;
  t.w_posture = weights;
  t.weight = 1.0;
  terms_.push_back(t);
}

int InverseKinematics::num_constraints() const {
  int m = 0;
  for (const auto& t : terms_)
    if (t.hard()) m += t.dim();
  return m;
}

namespace {

/// Residuals at q = q0 ⊕ δ, row by row in term order; soft rows scaled by √weight, hard rows by
/// hard_scale.
using Jet = ceres::Jet<double, 8>;  // the stride of CostFn below

struct Residuals {
  const InverseKinematics* ik;
  Eigen::VectorXd q0;
  double hard_scale;
  // Workspaces owned by solve(), made once (a Data<Jet> costs ~2 ms to allocate).
  mb::Data<double>* data_d;
  mb::Data<Jet>* data_j;

  template <class T>
  mb::Data<T>& workspace() const {
    if constexpr (std::is_same_v<T, double>) {
      return *data_d;
    } else {
      static_assert(std::is_same_v<T, Jet>, "Residuals is evaluated with double or Jet<double, 8>");
      return *data_j;
    }
  }

  template <class T>
  bool operator()(T const* const* params, T* out) const {
    const mb::Model& model = ik->model();
    const Eigen::Map<const mb::VectorX<T>> delta(params[0], model.nv);
    const mb::VectorX<T> q0T = q0.template cast<T>();
    const mb::VectorX<T> dT = delta;
    const mb::VectorX<T> q = mb::integrate<T>(model, q0T, dT, T(1));
    mb::Data<T>& data = workspace<T>();
    mb::forwardKinematics<T>(model, data, q);
    bool com_done = false;
    mb::Vector3<T> com;
    auto get_com = [&]() {
      if (!com_done) com = mb::centerOfMass<T>(model, data);
      com_done = true;
      return com;
    };
    int row = 0;
    for (const auto& t : ik->terms()) {
      const T scale = t.hard() ? T(hard_scale) : T(std::sqrt(t.weight));
      auto put_axes = [&](const mb::Vector3<T>& e) {
        for (int k = 0; k < 3; ++k)
          if (t.axes[k]) out[row++] = scale * e[k];
      };
      switch (t.kind) {
        case InverseKinematics::Kind::kPoint: {
          const mb::Vector3<T> p = mb::pointPosition<T>(model, data, t.frame, t.a.template cast<T>());
          put_axes(p - t.target.template cast<T>());
          break;
        }
        case InverseKinematics::Kind::kOrientation: {
          const mb::Pose<T> P = mb::framePose<T>(model, data, t.frame);
          const mb::Matrix3<T> E = t.R.template cast<T>().transpose() * P.R;
          mb::Vector3<T> e;
          e << T(0.5) * (E(2, 1) - E(1, 2)), T(0.5) * (E(0, 2) - E(2, 0)), T(0.5) * (E(1, 0) - E(0, 1));
          put_axes(e);
          break;
        }
        case InverseKinematics::Kind::kAxis: {
          const mb::Pose<T> P = mb::framePose<T>(model, data, t.frame);
          out[row++] = scale * ((P.R * t.a.template cast<T>()).dot(t.b.template cast<T>()) - T(t.value));
          break;
        }
        case InverseKinematics::Kind::kCom: put_axes(get_com() - t.target.template cast<T>()); break;
        case InverseKinematics::Kind::kComOverPoints: {
          mb::Vector3<T> mean = mb::Vector3<T>::Zero();
          for (const auto& [f, p] : t.points) mean += mb::pointPosition<T>(model, data, f, p.template cast<T>());
          mean /= T(static_cast<double>(t.points.size()));
          put_axes(get_com() - mean - t.target.template cast<T>());
          break;
        }
        case InverseKinematics::Kind::kDistance: {
          const mb::Vector3<T> pa = mb::pointPosition<T>(model, data, t.frame, t.a.template cast<T>());
          const mb::Vector3<T> pb = mb::pointPosition<T>(model, data, t.frame_b, t.b.template cast<T>());
          using std::sqrt;
          out[row++] = scale * (sqrt((pa - pb).squaredNorm()) - T(t.value));
          break;
        }
        case InverseKinematics::Kind::kPosture: {
          const mb::VectorX<T> qr = t.q_ref.template cast<T>();
          const mb::VectorX<T> d = mb::difference<T>(model, qr, q);
          for (int k = 0; k < model.nv; ++k)
            if (t.w_posture[k] != 0.0) out[row++] = T(t.w_posture[k]) * d[k];
          break;
        }
      }
    }
    return true;
  }
};

using CostFn = ceres::DynamicAutoDiffCostFunction<Residuals, 8>;

std::unique_ptr<CostFn> make_cost(const InverseKinematics* ik, const Eigen::VectorXd& q0, double hard_scale,
                                  int m, mb::Data<double>* dd, mb::Data<Jet>* dj) {
  auto cost = std::make_unique<CostFn>(new Residuals{ik, q0, hard_scale, dd, dj});
  cost->AddParameterBlock(ik->model().nv);
  cost->SetNumResiduals(m);
  return cost;
}

}  // namespace

/// A linearized step: min ½‖Js dx + rs‖² (when with_targets) or ½‖dx‖² subject to Jc dx = −c
/// and, for the 1-dof coordinates `qv` (q index, v index) the step would push past a bound,
/// dx_i = bound_i − q_i (the active set grown until the step is feasible).
Eigen::VectorXd bounded_step(const Eigen::MatrixXd& Js, const Eigen::VectorXd& rs, const Eigen::MatrixXd& Jc,
                             const Eigen::VectorXd& c, const Eigen::VectorXd& qq,
                             const std::vector<std::pair<int, int>>& qv, const Eigen::VectorXd& lower,
                             const Eigen::VectorXd& upper, bool with_targets) {
  const int nv = static_cast<int>(Jc.cols()), mc = static_cast<int>(Jc.rows());
  std::vector<std::pair<int, double>> active;  // (v index, required dx)
  Eigen::VectorXd dx = Eigen::VectorXd::Zero(nv);
  for (int pass = 0; pass <= static_cast<int>(qv.size()); ++pass) {
    const int na = static_cast<int>(active.size());
    const int mm = mc + na;
    Eigen::MatrixXd K = Eigen::MatrixXd::Zero(nv + mm, nv + mm);
    Eigen::VectorXd rhs = Eigen::VectorXd::Zero(nv + mm);
    if (with_targets) {
      K.topLeftCorner(nv, nv) = Js.transpose() * Js + 1e-12 * Eigen::MatrixXd::Identity(nv, nv);
      rhs.head(nv) = -Js.transpose() * rs;
    } else {
      K.topLeftCorner(nv, nv).setIdentity();
    }
    Eigen::MatrixXd A(mm, nv);
    Eigen::VectorXd b(mm);
    A.topRows(mc) = Jc;
    b.head(mc) = -c;
    for (int k = 0; k < na; ++k) {
      A.row(mc + k).setZero();
      A(mc + k, active[k].first) = 1.0;
      b[mc + k] = active[k].second;
    }
    K.topRightCorner(nv, mm) = A.transpose();
    K.bottomLeftCorner(mm, nv) = A;
    rhs.tail(mm) = b;
    dx = K.completeOrthogonalDecomposition().solve(rhs).head(nv);
    bool added = false;
    for (auto [iq, iv] : qv) {
      bool is_active = false;
      for (const auto& a : active) is_active |= a.first == iv;
      if (is_active) continue;
      const double x = qq[iq] + dx[iv];
      if (x < lower[iq] - 1e-13) active.emplace_back(iv, lower[iq] - qq[iq]), added = true;
      else if (x > upper[iq] + 1e-13) active.emplace_back(iv, upper[iq] - qq[iq]), added = true;
    }
    if (!added) break;
  }
  return dx;
}

namespace {

/// Phase 1 of a solve: the bounded least squares (Ceres) from q0 over δ, the hard rows as
/// residuals of weight penalty_weight, the 1-dof coordinates `qv` within [lower, upper]; q0 ⊕ δ.
Eigen::VectorXd least_squares(const InverseKinematics* ik, const Eigen::VectorXd& q0, int m,
                              const std::vector<std::pair<int, int>>& qv, const Eigen::VectorXd& lower_,
                              const Eigen::VectorXd& upper_, const IkOptions& options_, mb::Data<double>& work_d,
                              mb::Data<Jet>& work_j, int& iterations) {
  const mb::Model& model = ik->model();
  Eigen::VectorXd delta = Eigen::VectorXd::Zero(model.nv);
  ceres::Problem::Options popt;
  popt.cost_function_ownership = ceres::TAKE_OWNERSHIP;
  ceres::Problem problem(popt);
  auto cost = make_cost(ik, q0, std::sqrt(options_.penalty_weight), m, &work_d, &work_j);
  problem.AddResidualBlock(cost.release(), nullptr, delta.data());
  for (auto [iq, iv] : qv) {
    if (std::isfinite(lower_[iq])) problem.SetParameterLowerBound(delta.data(), iv, lower_[iq] - q0[iq]);
    if (std::isfinite(upper_[iq])) problem.SetParameterUpperBound(delta.data(), iv, upper_[iq] - q0[iq]);
  }
  ceres::Solver::Options sopt;
  sopt.linear_solver_type = ceres::DENSE_QR;
  sopt.max_num_iterations = options_.max_iterations;
  sopt.function_tolerance = 1e-16;
  sopt.gradient_tolerance = 1e-16;
  sopt.parameter_tolerance = 1e-14;
  sopt.logging_type = ceres::SILENT;
  sopt.num_threads = 1;
  ceres::Solver::Summary summary;
  ceres::Solve(sopt, &problem, &summary);
  iterations = static_cast<int>(summary.iterations.size());
  Eigen::VectorXd q = mb::integrate<double>(model, q0, delta, 1.0);
  mb::normalize<double>(model, q);
  return q;
}

}  // namespace

IkResult InverseKinematics::solve(const Eigen::VectorXd& q_start) const {
  const mb::Model& model = model_;
  const int nv = model.nv;
  if (q_start.size() != model.nq)
    throw InputError("inverse kinematics", "q0 must have nq = " + std::to_string(model.nq) + " entries");
  int m = 0;
  std::vector<bool> hard_row;
  for (const auto& t : terms_)
    for (int k = 0; k < t.dim(); ++k) {
      hard_row.push_back(t.hard());
      ++m;
    }
  IkResult res;
  if (m == 0) {
    res.q = q_start;
    res.success = true;
    res.message = "no targets";
    return res;
  }

  // Joint (1-dof) coordinates: bounds in q map one to one onto δ.
  std::vector<std::pair<int, int>> qv;  // (q index, v index) of each 1-dof coordinate
  for (const auto& j : model.joints)
    if (j.nq == 1 && j.nv == 1) qv.emplace_back(j.idx_q, j.idx_v);
  Eigen::VectorXd q0 = q_start;
  mb::normalize<double>(model, q0);
  for (auto [iq, iv] : qv) {
    (void)iv;
    q0[iq] = std::min(std::max(q0[iq], lower_[iq]), upper_[iq]);
  }

  mb::Data<double> work_d(model);
  mb::Data<Jet> work_j(model);

  // ---- phase 1: bounded least squares (Ceres), constraints as heavy residuals
  q0 = least_squares(this, q0, m, qv, lower_, upper_, options_, work_d, work_j, res.ceres_iterations);

  // ---- phase 2: Gauss–Newton on the equality-constrained problem
  Eigen::VectorXd q = q0;
  Eigen::VectorXd r(m);
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> Jac(m, nv);
  const int mc = static_cast<int>(std::count(hard_row.begin(), hard_row.end(), true));
  const int ms = m - mc;
  auto evaluate = [&](const Eigen::VectorXd& qq, bool jac) {
    auto cost = make_cost(this, qq, 1.0, m, &work_d, &work_j);
    Eigen::VectorXd zero = Eigen::VectorXd::Zero(nv);
    const double* params[1] = {zero.data()};
    double* jacs[1] = {Jac.data()};
    cost->Evaluate(params, r.data(), jac ? jacs : nullptr);
  };
  auto violation = [&]() {
    double v = 0;
    for (int i = 0; i < m; ++i)
      if (hard_row[i]) v = std::max(v, std::abs(r[i]));
    return v;
  };
  auto split = [&](Eigen::MatrixXd& Js, Eigen::VectorXd& rs, Eigen::MatrixXd& Jc, Eigen::VectorXd& c) {
    Js.resize(ms, nv);
    Jc.resize(mc, nv);
    rs.resize(ms);
    c.resize(mc);
    for (int i = 0, is = 0, ic = 0; i < m; ++i) {
      if (hard_row[i]) {
        Jc.row(ic) = Jac.row(i);
        c[ic++] = r[i];
      } else {
        Js.row(is) = Jac.row(i);
        rs[is++] = r[i];
      }
    }
  };
  Eigen::MatrixXd Js, Jc;
  Eigen::VectorXd rs, c;
  auto step = [&](const Eigen::VectorXd& qq, bool with_targets) {
    return bounded_step(Js, rs, Jc, c, qq, qv, lower_, upper_, with_targets);
  };
  // (a) Gauss–Newton on min ½‖r_soft‖² s.t. c = 0 within the bounds
  for (int it = 0; it < options_.max_refine_iterations; ++it) {
    evaluate(q, true);
    split(Js, rs, Jc, c);
    const Eigen::VectorXd dx = step(q, true);
    const bool done = violation() < options_.constraint_tolerance && dx.lpNorm<Eigen::Infinity>() < 1e-9;
    q = mb::integrate<double>(model, q, dx, 1.0);
    mb::normalize<double>(model, q);
    res.refine_iterations = it + 1;
    if (done) break;
  }
  // (b) if needed, minimum-norm Newton projection onto c = 0 (converges quadratically)
  for (int it = 0; it < 20; ++it) {
    evaluate(q, true);
    if (violation() < 0.1 * options_.constraint_tolerance) break;
    split(Js, rs, Jc, c);
    const Eigen::VectorXd dx = step(q, false);
    q = mb::integrate<double>(model, q, dx, 1.0);
    mb::normalize<double>(model, q);
    ++res.refine_iterations;
  }
  for (auto [iq, iv] : qv) {
    (void)iv;
    if (q[iq] < lower_[iq] - 1e-12 || q[iq] > upper_[iq] + 1e-12) res.within_bounds = false;
  }
  evaluate(q, false);
  res.q = q;
  res.constraint_violation = violation();
  res.target_cost = 0;
  for (int i = 0; i < m; ++i)
    if (!hard_row[i]) res.target_cost += 0.5 * r[i] * r[i];
  res.success = res.within_bounds && res.constraint_violation <= options_.constraint_tolerance;
  std::ostringstream os;
  os << "constraint violation " << res.constraint_violation << ", target cost " << res.target_cost
     << (res.within_bounds ? "" : ", OUT OF BOUNDS") << " (" << res.ceres_iterations << " Ceres + "
     << res.refine_iterations << " Gauss-Newton iterations)";
  res.message = os.str();
  return res;
}

}  // namespace romopt::robot
