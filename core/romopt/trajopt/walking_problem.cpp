#include "romopt/trajopt/walking_problem.h"

#include <cmath>
#include <random>

#include "romopt/common/error.h"
#include "romopt/multibody/multibody.h"
#include "romopt/trajopt/walking_blocks.h"

namespace romopt::trajopt {

namespace mb = romopt::multibody;

namespace {

/// "name[k]" (built without operator+ chains, which trip gcc 12's -Wrestrict false positive).
std::string indexed(const char* name, int k) {
  std::string s = name;
  s += '[';
  s += std::to_string(k);
  s += ']';
  return s;
}

Eigen::Matrix3d rot_y(double a) {
  return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitY()).toRotationMatrix();
}
Eigen::Matrix3d rot_z(double a) {
  return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).toRotationMatrix();
}

}  // namespace

WalkingProblem::Workspace::Workspace(const mb::Model& model, const mb::ConstraintSet& stance,
                                     const mb::ConstraintSet& impact, const mb::ConstraintSet& landing)
    : data(model), dws(model), cstance(model, stance), cimpact(model, impact), clanding(model, landing) {}

WalkingProblem::WalkingProblem(std::shared_ptr<const robot::Robot> robot, const Task& task,
                               const WalkingOptions& options, std::shared_ptr<const rom::Rom> rom)
    : robot_(std::move(robot)), task_(task), options_(options), rom_(std::move(rom)), cmap_(robot_->model()) {
  const auto& spec = robot_->spec();
  if (spec.feet.size() != 2)
    throw InputError(spec.spec_file, "walking needs a robot with exactly two feet (robot '" + spec.name + "' has " +
                                         std::to_string(spec.feet.size()) + ")");
  if (options_.stance_foot < 0 || options_.stance_foot > 1) throw InputError("trajopt/stance_foot", "must be 0 or 1");
  swing_foot_ = spec.mirror_feet[options_.stance_foot];
  if (swing_foot_ == options_.stance_foot)
    throw InputError(spec.spec_file, "the mirror map must swap the two feet");
  for (const auto& f : spec.feet)
    if (f.points.size() > 2)
      throw InputError(spec.spec_file, "foot '" + f.name + "': walking supports point and line feet (1 or 2 contact points)");
  N_ = options_.knots;
  h_ = task_.duration / (N_ - 1);
  if (rom_) {
    std::vector<std::string> sig = rom_->embedding_signals;
    if (sig.empty()) sig = {"q"};
    signals_ = std::make_unique<EmbeddingSignals>(*robot_, sig, options_.stance_foot, "rom/embedding_signals");
    if (signals_->size() != rom_->n_q())
      throw InputError("rom", "the ROM's embedding basis takes " + std::to_string(rom_->n_q()) +
                                  " inputs but its embedding_signals give " + std::to_string(signals_->size()) +
                                  " for robot '" + spec.name + "'");
  }
  for (const char* j : {"hip_roll_left", "hip_roll_right", "hip_yaw_left", "hip_yaw_right"}) {
    const int i = spec.joint_index(j);
    if (i >= 0) hip_q_.push_back(spec.joints[i].q_index);
  }
  build_geometry();
  build_layout();
  build_blocks();
  ws_ = std::make_unique<Workspace>(robot_->model(), stance_set_, impact_set_, landing_set_);
  ws_->signals = signals_.get();
  set_threads(options_.resolved_threads());
  build_pattern();
  build_hessian_pattern();
}

WalkingProblem::~WalkingProblem() = default;

std::string WalkingProblem::name() const {
  return "walking(" + robot_->spec().name + ", " + (rom_ ? "rom" : "full model") + ")";
}

void WalkingProblem::build_geometry() {
  const auto& spec = robot_->spec();
  const auto& model = robot_->model();
  const bool planar = spec.base_type == robot::BaseType::kPlanar;
  StrideGeometry& g = geometry_;
  g.R_plane = rot_y(-task_.ground_incline);
  const Eigen::Matrix3d Rz = rot_z(planar ? 0.0 : task_.turning_angle());
  g.R_task = g.R_plane * Rz * g.R_plane.transpose();
  g.d = g.R_plane * Eigen::Vector3d(task_.stride_length, 0, 0);

  // Flat-ground anchors from the standing pose: the stance foot's points, the foot centre at x = 0.
  const Eigen::VectorXd q_stand = robot_->standing_pose();
  mb::Data<double> data(model);
  mb::forwardKinematics<double>(model, data, q_stand);
  const auto& foot = spec.feet[options_.stance_foot];
  const auto& swing = spec.feet[swing_foot_];
  const int ff = model.frameId(foot.frame);
  std::vector<Eigen::Vector3d> flat;
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  for (const auto& p : foot.points) {
    flat.push_back(mb::pointPosition<double>(model, data, ff, p.point));
    center += flat.back() / static_cast<double>(foot.points.size());
  }
  for (auto& a : flat) {
    a.x() -= center.x();
    a.z() = 0;
    if (planar) a.y() = 0;
  }
  const Eigen::Vector3d S(1, -1, 1);
  g.stance_anchors.clear();
  g.landing_anchors.clear();
  for (const auto& a : flat) g.stance_anchors.push_back(g.R_plane * a);
  // The swing foot's point k lands on the image of the stance foot's point k.
  for (size_t k = 0; k < swing.points.size(); ++k)
    g.landing_anchors.push_back(g.R_plane * (Eigen::Vector3d(task_.stride_length, 0, 0) +
                                             Rz * S.asDiagonal() * flat[k]));

  // Constraint sets. A line foot's two points leave one redundant row (along the line): the
  // second point drops the world axis closest to the line's direction.
  auto foot_contacts = [&](const robot::FootSpec& f, const std::vector<Eigen::Vector3d>& anchors) {
    std::vector<mb::PointContact> cs;
    const int fid = model.frameId(f.frame);
    for (size_t k = 0; k < f.points.size(); ++k) {
      mb::PointContact c = planar ? mb::PointContact::planar(fid, f.points[k].point)
                                  : mb::PointContact{fid, f.points[k].point, {true, true, true}, anchors[k]};
      c.anchor = anchors[k];
      if (k == 1 && !planar) {
        Eigen::Vector3d line = (anchors[1] - anchors[0]).cwiseAbs();
        int ax;
        line.maxCoeff(&ax);
        c.axes[ax] = false;
      }
      cs.push_back(c);
    }
    return cs;
  };
  const mb::ConstraintSet loops = robot_->loop_closure_constraints();
  stance_set_ = loops;
  stance_set_.contacts = foot_contacts(foot, g.stance_anchors);
  impact_set_ = loops;
  impact_set_.contacts = foot_contacts(swing, g.landing_anchors);
  landing_set_ = mb::ConstraintSet{};
  landing_set_.contacts = impact_set_.contacts;
  m_stance_ = stance_set_.dim();
  m_impact_ = impact_set_.dim();
  n_stance_contact_rows_ = m_stance_ - static_cast<int>(loops.distances.size());

  // Friction pyramid (and unilateral normal) rows on the contact part of λ; CoP margin.
  auto friction_rows = [&](const mb::ConstraintSet& set, int m, bool with_cop) {
    std::vector<Eigen::VectorXd> rows;
    int r = 0;
    std::vector<Eigen::VectorXd> normals;
    for (const auto& c : set.contacts) {
      // F (3 × m): world force of this point from λ.
      Eigen::MatrixXd F = Eigen::MatrixXd::Zero(3, m);
      for (int a = 0; a < 3; ++a)
        if (c.axes[a]) F(a, r++) = 1.0;
      const Eigen::MatrixXd Fp = g.R_plane.transpose() * F;  // ground frame: t1, t2, n
      const Eigen::VectorXd n = Fp.row(2).transpose();
      rows.push_back(n);
      const double mu = options_.friction;
      rows.push_back(mu * n - Fp.row(0).transpose());
      rows.push_back(mu * n + Fp.row(0).transpose());
      if (!planar) {
        rows.push_back(mu * n - Fp.row(1).transpose());
        rows.push_back(mu * n + Fp.row(1).transpose());
      }
      normals.push_back(n);
    }
    if (with_cop && options_.cop_margin >= 0 && normals.size() == 2) {
      const Eigen::VectorXd total = normals[0] + normals[1];
      rows.push_back(normals[0] - options_.cop_margin * total);
      rows.push_back(normals[1] - options_.cop_margin * total);
    }
    Eigen::MatrixXd A(rows.size(), m);
    for (size_t i = 0; i < rows.size(); ++i) A.row(i) = rows[i].transpose();
    return A;
  };
  friction_stance_ = friction_rows(stance_set_, m_stance_, true);
  friction_impact_ = friction_rows(impact_set_, m_impact_, false);
}

void WalkingProblem::build_layout() {
  const int nq = robot_->nq(), nv = robot_->nv(), nu = robot_->nu();
  const int ntau = rom_ ? rom_->n_tau() : 0;
  int o = 0;
  auto take = [&](int size) {
    Range r{o, size};
    o += size;
    return r;
  };
  layout_.knots.resize(N_);
  layout_.intervals.resize(N_ - 1);
  for (int k = 0; k < N_; ++k) {
    auto& kn = layout_.knots[k];
    kn.q = take(nq);
    kn.v = take(nv);
    kn.vd = take(nv);
    kn.u = take(nu);
    kn.lambda = take(m_stance_);
    kn.tau = take(ntau);
    if (k + 1 < N_) {
      auto& iv = layout_.intervals[k];
      iv.vd = take(nv);
      iv.lambda = take(m_stance_);
      iv.gamma = take(m_stance_);
    }
  }
  layout_.vplus = take(nv);
  layout_.impulse = take(m_impact_);
  layout_.n = o;
}

void WalkingProblem::build_blocks() {
  const auto& spec = robot_->spec();
  const int nq = robot_->nq(), nv = robot_->nv();
  const bool floating = spec.base_type == robot::BaseType::kFloating;
  const bool planar = spec.base_type == robot::BaseType::kPlanar;
  blocks_.clear();
  int row = 0;
  auto add = [&](BlockKind kind, std::string name, int index, int rows, std::vector<Range> inputs, double lb,
                 double ub) -> Block& {
    Block b;
    b.kind = kind;
    b.name = std::move(name);
    b.index = index;
    b.row = row;
    b.rows = rows;
    b.inputs = std::move(inputs);
    for (const auto& r : b.inputs) b.cols += r.size;
    b.lb = Eigen::VectorXd::Constant(rows, lb);
    b.ub = Eigen::VectorXd::Constant(rows, ub);
    row += rows;
    blocks_.push_back(std::move(b));
    return blocks_.back();
  };
  auto linear = [&](std::string name, int index, Eigen::MatrixXd A, Eigen::VectorXd b, std::vector<Range> inputs,
                    double lb, double ub) {
    Block& bl = add(BlockKind::kLinear, std::move(name), index, static_cast<int>(A.rows()), std::move(inputs), lb, ub);
    bl.A = std::move(A);
    bl.b = std::move(b);
  };
  const double inf = optim::kNlpInfinity;
  const auto& L = layout_;
  for (int k = 0; k < N_; ++k) {
    const auto& kn = L.knots[k];
    add(BlockKind::kDynamics, indexed("dynamics", k), k, nv, {kn.q, kn.v, kn.vd, kn.u, kn.lambda}, 0, 0);
    add(BlockKind::kKinematics, indexed("stance kinematics", k), k, 3 * m_stance_, {kn.q, kn.v, kn.vd}, 0, 0);
    if (floating) add(BlockKind::kQuatNorm, indexed("unit quaternion", k), k, 1, {kn.q}, 0, 0);
    if (rom_) add(BlockKind::kRom, indexed("rom", k), k, rom_->n_y(), {kn.q, kn.v, kn.vd, kn.tau}, 0, 0);
    linear(indexed("friction", k), k, friction_stance_, Eigen::VectorXd::Zero(friction_stance_.rows()), {kn.lambda}, 0, inf);
  }
  const double h = h_;
  for (int k = 0; k + 1 < N_; ++k) {
    const auto& a = L.knots[k];
    const auto& b = L.knots[k + 1];
    const auto& iv = L.intervals[k];
    add(BlockKind::kColQ, indexed("collocation q", k), k, nv, {a.q, a.v, a.vd, b.q, b.v, b.vd, iv.gamma}, 0, 0);
    // v̇_c(interp) − v̇_c = −3/(2h)(v_k − v_k1) − (v̇_k + v̇_k1)/4 − v̇_c
    Eigen::MatrixXd A = Eigen::MatrixXd::Zero(nv, 5 * nv);
    const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(nv, nv);
    A.block(0, 0, nv, nv) = -1.5 / h * I;
    A.block(0, nv, nv, nv) = -0.25 * I;
    A.block(0, 2 * nv, nv, nv) = 1.5 / h * I;
    A.block(0, 3 * nv, nv, nv) = -0.25 * I;
    A.block(0, 4 * nv, nv, nv) = -I;
    linear(indexed("collocation v", k), k, A, Eigen::VectorXd::Zero(nv), {a.v, a.vd, b.v, b.vd, iv.vd}, 0, 0);
    add(BlockKind::kColDynamics, indexed("collocation dynamics", k), k, nv,
        {a.q, a.v, a.vd, b.q, b.v, b.vd, a.u, b.u, iv.vd, iv.lambda}, 0, 0);
    linear(indexed("collocation friction", k), k, friction_stance_, Eigen::VectorXd::Zero(friction_stance_.rows()),
           {iv.lambda}, 0, inf);
  }
  const auto& last = L.knots[N_ - 1];
  const auto& first = L.knots[0];
  add(BlockKind::kLanding, "landing", N_ - 1, landing_set_.dim(), {last.q}, 0, 0);
  add(BlockKind::kImpact, "impact", N_ - 1, nv + m_impact_, {last.q, last.v, L.vplus, L.impulse}, 0, 0);
  linear("impact friction", 0, friction_impact_, Eigen::VectorXd::Zero(friction_impact_.rows()), {L.impulse}, 0, inf);

  // Periodicity x₀ = mirror(T⁻¹ x⁺), q⁺ = q_{N−1}.
  const double tq = options_.periodic_q_tolerance, tv = options_.periodic_v_tolerance;
  if (floating) {
    add(BlockKind::kPeriodicQ, "periodicity q", 0, nv, {first.q, last.q}, -tq, tq);
  } else {
    // planar/fixed: q₀ − P (q_{N−1} − d) with d = the stride's (x, z) translation
    const Eigen::MatrixXd P = spec.mirror_q.matrix();
    Eigen::MatrixXd A(nq, 2 * nq);
    A << Eigen::MatrixXd::Identity(nq, nq), -P;
    Eigen::VectorXd shift = Eigen::VectorXd::Zero(nq);
    if (planar) {
      shift(0) = geometry_.d.x();
      shift(1) = geometry_.d.z();
    }
    linear("periodicity q", 0, A, P * shift, {first.q, last.q}, -tq, tq);
  }
  {
    const Eigen::MatrixXd P = spec.mirror_v.matrix();
    Eigen::MatrixXd A(nv, 2 * nv);
    A << Eigen::MatrixXd::Identity(nv, nv), -P;
    linear("periodicity v", 0, A, Eigen::VectorXd::Zero(nv), {first.v, L.vplus}, -tv, tv);
  }
  if (task_.has_pelvis_height() && spec.base_type != robot::BaseType::kFixed) {
    // n · p_base(q₀) = height (the base origin's distance from the ground plane)
    Eigen::MatrixXd A = Eigen::MatrixXd::Zero(1, nq);
    const Eigen::Vector3d n = geometry_.normal();
    if (floating) {
      A.block(0, 0, 1, 3) = n.transpose();
    } else {
      A(0, 0) = n.x();
      A(0, 1) = n.z();
    }
    linear("pelvis height", 0, A, Eigen::VectorXd::Constant(1, -task_.pelvis_height), {first.q}, 0, 0);
  }
  // The swing foot stays above the ground between lift-off and touchdown, and clears it by
  // swing_clearance at the middle knot.
  // With the swing spline on, the spline sets the swing height instead of the clearance.
  const bool spline = options_.swing_spline.enabled;
  for (int k = 1; k + 1 < N_; ++k) {
    const bool mid = k == N_ / 2 && options_.swing_clearance >= 0 && !spline;
    add(BlockKind::kClearance, indexed("swing foot height", k), k, 1, {L.knots[k].q},
        mid ? options_.swing_clearance : 0.0, inf);
  }
  // The swing foot on the controller's cubic spline (paper §VIII-B), ± tolerance per component.
  if (spline) {
    const double tol = options_.swing_spline.tolerance;
    for (int k = 1; k + 1 < N_; ++k)
      add(BlockKind::kSwingSpline, indexed("swing spline", k), k, planar ? 2 : 3, {first.q, L.knots[k].q}, -tol, tol);
  }

  // The collocation blocks' inner functions F over the collocation point z (Block::inner): one
  // block over z's own coordinates (offsets from 0) per kind, shared by every interval.
  inner_blocks_.clear();
  auto inner = [&](BlockKind kind, std::vector<int> sizes) {
    Block f;
    f.kind = kind;
    f.name = kind == BlockKind::kDynamics ? "collocation point dynamics" : "collocation point velocity";
    f.rows = nv;
    for (int s : sizes) {
      f.inputs.push_back({f.cols, s});
      f.cols += s;
    }
    inner_blocks_.push_back(std::move(f));
    return static_cast<int>(inner_blocks_.size()) - 1;
  };
  const int colq = inner(BlockKind::kColVelocity, {nq, nq, nv, m_stance_});
  const int coldyn = inner(BlockKind::kDynamics, {nq, nv, nv, robot_->nu(), m_stance_});
  for (auto& b : blocks_)
    if (b.kind == BlockKind::kColQ) b.inner = colq;
    else if (b.kind == BlockKind::kColDynamics) b.inner = coldyn;

  m_ = row;
  g_lb_.resize(m_);
  g_ub_.resize(m_);
  for (const auto& b : blocks_) {
    g_lb_.segment(b.row, b.rows) = b.lb;
    g_ub_.segment(b.row, b.rows) = b.ub;
  }
  // A variable may appear twice in one block's inputs only if the block lists it twice; none does.
}

// The Jacobian pattern: exact for linear blocks; for the others, the entries that are nonzero at
// any of three random points (random configurations within the joint limits, unit quaternions,
// everything else uniform in [-1, 1]) — structural zeros (B, identities, the kinematic tree's
// zeros in M and J, ...) are exact zeros at every point, other entries vanish at random points
// with probability zero.
void WalkingProblem::build_pattern() {
  const auto& model = robot_->model();
  std::vector<Eigen::VectorXd> probes;
  for (unsigned seed = 1; seed <= 3; ++seed) {
    std::mt19937 rng(seed * 104729u);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    Eigen::VectorXd x(layout_.n);
    for (int i = 0; i < x.size(); ++i) x(i) = u(rng);
    int k = 0;
    for (const auto& kn : layout_.knots) x.segment(kn.q.offset, kn.q.size) = mb::randomConfiguration(model, seed * 1000 + k++);
    probes.push_back(std::move(x));
  }
  pattern_ = optim::SparsityPattern{};
  Eigen::VectorXd vals;
  Eigen::MatrixXd J;
  for (auto& b : blocks_) {
    b.pattern.clear();
    if (b.kind == BlockKind::kLinear) {
      for (int r = 0; r < b.rows; ++r)
        for (int c = 0; c < b.cols; ++c)
          if (b.A(r, c) != 0.0) b.pattern.emplace_back(r, c);
    } else {
      Eigen::Array<bool, Eigen::Dynamic, Eigen::Dynamic> mask = Eigen::Array<bool, Eigen::Dynamic, Eigen::Dynamic>::Constant(b.rows, b.cols, false);
      for (const auto& x : probes) {
        eval_block(*ws_, b, x, vals, &J);
        mask = mask || (J.array() != 0.0) || !J.array().isFinite();
      }
      for (int r = 0; r < b.rows; ++r)
        for (int c = 0; c < b.cols; ++c)
          if (mask(r, c)) b.pattern.emplace_back(r, c);
    }
    b.nnz_offset = pattern_.nnz();
    std::vector<int> col(b.cols);
    int c0 = 0;
    for (const auto& r : b.inputs)
      for (int i = 0; i < r.size; ++i) col[c0++] = r.offset + i;
    for (const auto& [r, c] : b.pattern) pattern_.add(b.row + r, col[c]);
  }
}

void WalkingProblem::bounds(optim::VectorRef x_lb, optim::VectorRef x_ub, optim::VectorRef g_lb,
                            optim::VectorRef g_ub) const {
  const auto& spec = robot_->spec();
  x_lb.setConstant(-optim::kNlpInfinity);
  x_ub.setConstant(optim::kNlpInfinity);
  for (const auto& kn : layout_.knots) {
    x_lb.segment(kn.q.offset, kn.q.size) = spec.q_lower;
    x_ub.segment(kn.q.offset, kn.q.size) = spec.q_upper;
    x_lb.segment(kn.u.offset, kn.u.size) = -spec.torque_limit;
    x_ub.segment(kn.u.offset, kn.u.size) = spec.torque_limit;
  }
  g_lb = g_lb_;
  g_ub = g_ub_;
}

// ---- cost --------------------------------------------------------------------------------

std::vector<std::pair<std::string, double>> WalkingProblem::cost_parts(const Eigen::VectorXd& x) const {
  const auto& w = options_.weights;
  double cu = 0, cv = 0, cvd = 0, creg = 0;
  for (int k = 0; k < N_; ++k) {
    const auto& kn = layout_.knots[k];
    const double c = (k == 0 || k == N_ - 1) ? 0.5 * h_ : h_;
    cu += c * w.u * kn.u.of(x).squaredNorm();
    cv += c * w.v * kn.v.of(x).squaredNorm();
    cvd += c * w.vdot * kn.vd.of(x).squaredNorm();
    creg += c * w.lambda * kn.lambda.of(x).squaredNorm();
    for (int i : hip_q_) creg += c * w.hip_roll_yaw * x(kn.q.offset + i) * x(kn.q.offset + i);
    if (k + 1 < N_) creg += w.input_rate * (layout_.knots[k + 1].u.of(x) - kn.u.of(x)).squaredNorm();
  }
  return {{"u", cu}, {"v", cv}, {"vdot", cvd}, {"regularization", creg}};
}

bool WalkingProblem::objective(const optim::ConstVectorRef& x, double& f) const {
  f = 0;
  for (const auto& [name, value] : cost_parts(x)) f += value;
  return std::isfinite(f);
}

bool WalkingProblem::gradient(const optim::ConstVectorRef& x, optim::VectorRef grad) const {
  const auto& w = options_.weights;
  grad.setZero();
  for (int k = 0; k < N_; ++k) {
    const auto& kn = layout_.knots[k];
    const double c = (k == 0 || k == N_ - 1) ? 0.5 * h_ : h_;
    grad.segment(kn.u.offset, kn.u.size) += 2 * c * w.u * kn.u.of(x);
    grad.segment(kn.v.offset, kn.v.size) += 2 * c * w.v * kn.v.of(x);
    grad.segment(kn.vd.offset, kn.vd.size) += 2 * c * w.vdot * kn.vd.of(x);
    grad.segment(kn.lambda.offset, kn.lambda.size) += 2 * c * w.lambda * kn.lambda.of(x);
    for (int i : hip_q_) grad(kn.q.offset + i) += 2 * c * w.hip_roll_yaw * x(kn.q.offset + i);
    if (k + 1 < N_) {
      const auto& nx = layout_.knots[k + 1];
      const Eigen::VectorXd du = nx.u.of(x) - kn.u.of(x);
      grad.segment(nx.u.offset, nx.u.size) += 2 * w.input_rate * du;
      grad.segment(kn.u.offset, kn.u.size) -= 2 * w.input_rate * du;
    }
  }
  return grad.allFinite();
}

// ---- constraints -------------------------------------------------------------------------

bool WalkingProblem::constraints(const optim::ConstVectorRef& x, optim::VectorRef g) const {
  evaluate(x, false);
  if (!ws_->ok) return false;
  g = ws_->g;
  return true;
}

bool WalkingProblem::jacobian(const optim::ConstVectorRef& x, optim::VectorRef values) const {
  evaluate(x, true);
  if (!ws_->ok) return false;
  values = ws_->jac;
  return true;
}

std::vector<WalkingProblem::BlockInfo> WalkingProblem::blocks() const {
  std::vector<BlockInfo> out;
  for (const auto& b : blocks_) out.push_back({b.name, b.row, b.rows});
  return out;
}

std::vector<std::pair<int, int>> WalkingProblem::rom_rows() const {
  std::vector<std::pair<int, int>> out;
  for (const auto& b : blocks_)
    if (b.kind == BlockKind::kRom) out.emplace_back(b.row, b.rows);
  return out;
}

}  // namespace romopt::trajopt
